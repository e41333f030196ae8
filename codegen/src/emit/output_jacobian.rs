//! The output Jacobians: the partials `∂g/∂x`, `∂g/∂ẋ`, `∂g/∂u` of the closed-form outputs
//! `y = g(x, ẋ, u)` ([`crate::output_jacobian`]) and the total derivatives through
//! `ẋ = f(x, u)`: `dy/dx = ∂g/∂x + ∂g/∂ẋ · ∂f/∂x`, `dy/du = ∂g/∂u + ∂g/∂ẋ · ∂f/∂u`.
//!
//! The product is written out as loops (`k` ascending, added to the partial), not as
//! nalgebra's matrix product, so the run-time tape can repeat the same operations.

use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// `output_state_partials`, `output_derivative_partials`, `output_input_partials`,
/// `output_jacobian` and `output_input_jacobian`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { n, nu, ny, .. } = cx;
    let xup = cx.xup();
    let oj = &cx.sys.output_jacobians;
    let (gx_bind, gx_body) = cx.matrix_fn(&oj.dx, ny, n, true);
    let (gd_bind, gd_body) = cx.matrix_fn(&oj.dxd, ny, n, true);
    let (gu_bind, gu_body) = cx.matrix_fn(&oj.du, ny, nu, true);
    let total = |partial: TokenStream, f: TokenStream, cols: &dyn quote::ToTokens| {
        if oj.uses_ders(cx.g) {
            quote! {
                let mut __m = #partial;
                let __gd = Self::output_derivative_partials(x, u, p);
                let __f = #f;
                for __i in 0..#ny {
                    for __j in 0..#cols {
                        let mut __s = __m[(__i, __j)];
                        for __k in 0..#n {
                            __s += __gd[(__i, __k)] * __f[(__k, __j)];
                        }
                        __m[(__i, __j)] = __s;
                    }
                }
                __m
            }
        } else {
            partial
        }
    };
    let jx = total(
        quote!(Self::output_state_partials(x, u, p)),
        quote!(Self::jacobian(x, u, p)),
        n,
    );
    let ju = total(
        quote!(Self::output_input_partials(x, u, p)),
        quote!(Self::input_jacobian(x, u, p)),
        nu,
    );
    quote! {
            /// `∂g/∂x` of the outputs `y = g(x, ẋ, u)` with `ẋ` held (at `ẋ = f(x, u)`).
            pub fn output_state_partials(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #ny, #n> {
                #gx_bind
                #gx_body
            }

            /// `∂g/∂ẋ` of the outputs `y = g(x, ẋ, u)` (at `ẋ = f(x, u)`).
            pub fn output_derivative_partials(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #ny, #n> {
                #gd_bind
                #gd_body
            }

            /// `∂g/∂u` of the outputs `y = g(x, ẋ, u)` with `ẋ` held (at `ẋ = f(x, u)`).
            pub fn output_input_partials(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #ny, #nu> {
                #gu_bind
                #gu_body
            }

            /// The output Jacobian `dy/dx = ∂g/∂x + ∂g/∂ẋ · ∂f/∂x` (the total derivative through
            /// `ẋ = f(x, u)`; `C` of the linearisation); NaN if `A` is singular.
            pub fn output_jacobian(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #ny, #n> {
                #jx
            }

            /// The output input Jacobian `dy/du = ∂g/∂u + ∂g/∂ẋ · ∂f/∂u` (`D` of the
            /// linearisation); NaN if `A` is singular.
            pub fn output_input_jacobian(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #ny, #nu> {
                #ju
            }
    }
}
