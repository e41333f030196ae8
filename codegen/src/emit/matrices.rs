//! The linear matrix `B(p)`, the remainder `V(x, u; p)` and the residual `R = B x − V`.

use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// `linear_matrix`, `nonlinear` and `residual`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { params_ty, n, .. } = cx;
    let xup = cx.xup();
    let sys = cx.sys;
    let (b_bind, b_body) = cx.matrix_fn(&sys.b, n, n, false);
    let (v_bind, v_body) = cx.vector_fn(&sys.v);
    let (r_bind, r_body) = cx.vector_fn(&sys.rem);
    let doc_b = " The linear matrix `B(p)`: the coefficients of the states in the part of the \
                 equations that is linear in them.";
    let doc_v = " The remainder `V(x, u; p)`: inputs and nonlinear terms, moved to the right.";
    let doc_r = " The residual `R(x, u; p) = B x − V`, so that `A ẋ + R = 0`.";
    quote! {
            #[doc = #doc_b]
            pub fn linear_matrix(p: &#params_ty) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #b_bind
                #b_body
            }

            #[doc = #doc_v]
            pub fn nonlinear(
                #xup
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                #v_bind
                #v_body
            }

            #[doc = #doc_r]
            pub fn residual(
                #xup
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                #r_bind
                #r_body
            }

    }
}
