//! The right-hand side `ẋ = f(x, u; p) = −A⁻¹ R(x, u; p)`, solved with the mass matrix's
//! block structure.

use super::Ctx;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `rhs`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { n, .. } = cx;
    let xup = cx.xup();
    let solve_rhs = cx.solve("__r", &Literal::usize_unsuffixed(1));
    let doc_rhs =
        " The right-hand side `ẋ = f(x, u; p) = −A⁻¹ R(x, u; p)`; NaN if `A` is singular.";
    quote! {
            #[doc = #doc_rhs]
            pub fn rhs(
                #xup
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                let __r = Self::residual(x, u, p);
                #solve_rhs
            }

    }
}
