//! The parameter derivatives of the linearisation at the equilibrium: `∂A/∂p_k` and
//! `∂B_eff/∂p_k` for every parameter (see [`crate::derive::ParamDerivatives`]), written sparsely
//! (only the entries that are not the number 0).

use super::{Ctx, body};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `PARAM_DERIVATIVES_LEN` and `param_derivatives`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { params_ty, .. } = cx;
    let n = cx.l.states.len();
    let len = Literal::usize_unsuffixed(cx.l.params.len() * n * n);
    let entries = cx.sys.param_derivatives.nonzero(cx.g);
    let roots: Vec<_> = entries.iter().map(|e| e.4).collect();
    let b = body(cx.g, &cx.names, &roots);
    let binds = cx.bind(&b.used, false, false, false);
    let lets = &b.lets;
    let sets = entries
        .iter()
        .zip(&b.roots)
        .map(|(&(which, k, i, j, _), code)| {
            let at = Literal::usize_unsuffixed(k * n * n + i + j * n);
            if which == 0 {
                quote!(da[#at] = #code;)
            } else {
                quote!(db[#at] = #code;)
            }
        });
    let doc = " The parameter derivatives at the equilibrium `x = 0, u = 0`: `∂A/∂p_k` into \
               `da[k·n²..]` and `∂B_eff/∂p_k` into `db[k·n²..]` (each `n × n` column-major), \
               `B_eff = ∂(A ẋ + R)/∂x` there, so that `J = −A⁻¹ B_eff`. Only the entries that \
               are not structurally zero are computed; the others are set to 0.";
    quote! {
            /// The length of each slice of [`Self::param_derivatives`]: `np · n²`.
            pub const PARAM_DERIVATIVES_LEN: usize = #len;

            #[doc = #doc]
            ///
            /// # Panics
            /// If a slice is not [`Self::PARAM_DERIVATIVES_LEN`] long.
            pub fn param_derivatives(p: &#params_ty, da: &mut [f64], db: &mut [f64]) {
                ::core::assert_eq!(da.len(), Self::PARAM_DERIVATIVES_LEN);
                ::core::assert_eq!(db.len(), Self::PARAM_DERIVATIVES_LEN);
                da.fill(0.0);
                db.fill(0.0);
                #binds
                #(#lets)*
                #(#sets)*
            }

    }
}
