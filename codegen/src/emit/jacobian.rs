//! The Jacobians: `∂F/∂x` and `∂F/∂u` of `F = A ẋ + R`, and `∂f/∂x = −A⁻¹ ∂F/∂x`,
//! `∂f/∂u = −A⁻¹ ∂F/∂u`.

use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// `residual_jacobian`, `residual_input_jacobian`, `jacobian` and `input_jacobian`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { n, nu, .. } = cx;
    let xup = cx.xup();
    let sys = cx.sys;
    let (solve_jac, solve_ju) = (cx.solve("__dr", n), cx.solve("__dr", nu));
    let (jx_bind, jx_body) = cx.matrix_fn(&sys.drem_dx, n, n, true);
    let (ju_bind, ju_body) = cx.matrix_fn(&sys.drem_du, n, nu, true);
    let doc_j = " The Jacobian `∂f/∂x = −A⁻¹ ∂F/∂x` (`F = A ẋ + R`, `ẋ` held; `∂R/∂x` when `A` is \
                 constant); NaN if `A` is singular. At a switching point of a piecewise term it \
                 uses the mean of the one-sided derivatives.";
    let doc_ju = " The input Jacobian `∂f/∂u = −A⁻¹ ∂F/∂u`; NaN if `A` is singular.";
    quote! {
            /// `∂F/∂x` for `F = A ẋ + R` with `ẋ` held at `f(x, u)`; `∂R/∂x` when `A` is constant.
            pub fn residual_jacobian(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #jx_bind
                #jx_body
            }

            /// `∂F/∂u`, likewise.
            pub fn residual_input_jacobian(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #nu> {
                #ju_bind
                #ju_body
            }

            #[doc = #doc_j]
            pub fn jacobian(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                let __dr = Self::residual_jacobian(x, u, p);
                #solve_jac
            }

            #[doc = #doc_ju]
            pub fn input_jacobian(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #nu> {
                let __dr = Self::residual_input_jacobian(x, u, p);
                #solve_ju
            }

    }
}
