//! The mass matrix `A` (at the equilibrium and at a state) and the constants of its block
//! structure (the unit rows found by [`crate::derive::mass_blocks`]).

use super::Ctx;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `UNIT_ROWS`, `OTHER_ROWS`, `OTHER_COLS` and the mass-matrix functions.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx {
        params_ty, n, nu, ..
    } = cx;
    let xup = cx.xup();
    let sys = cx.sys;
    let mb = &sys.mass;
    let (nt, nd) = (
        Literal::usize_unsuffixed(mb.unit.len()),
        Literal::usize_unsuffixed(mb.other_rows.len()),
    );
    let unit_rows = mb.unit.iter().map(|&(i, c)| {
        let (i, c) = (Literal::usize_unsuffixed(i), Literal::usize_unsuffixed(c));
        quote!((#i, #c))
    });
    let other_rows = mb.other_rows.iter().map(|&i| Literal::usize_unsuffixed(i));
    let other_cols = mb.other_cols.iter().map(|&i| Literal::usize_unsuffixed(i));
    let (a_bind, a_body) = cx.matrix_fn(&sys.a, n, n, sys.state_dependent_mass);
    let doc_a = if sys.state_dependent_mass {
        " The mass matrix `A(x, u; p)` of `A ẋ + B x = V(x, u)`: row `i` holds the coefficients \
         of the derivatives in reduced equation `i`; it depends on the state."
    } else {
        " The mass matrix `A(p)` of `A ẋ + B x = V(x, u)`: row `i` holds the coefficients of \
         the derivatives in reduced equation `i`."
    };
    let mass_fns = if sys.state_dependent_mass {
        quote! {
            /// The mass matrix at the equilibrium `x = 0, u = 0` (this model's `A` depends on
            /// the state: see [`Self::mass_matrix_at`]).
            pub fn mass_matrix(p: &#params_ty) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                Self::mass_matrix_at(
                    &::ctc_runtime::nalgebra::SVector::<f64, #n>::zeros(),
                    &::ctc_runtime::nalgebra::SVector::<f64, #nu>::zeros(),
                    p,
                )
            }

            #[doc = #doc_a]
            pub fn mass_matrix_at(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #a_bind
                #a_body
            }
        }
    } else {
        quote! {
            #[doc = #doc_a]
            pub fn mass_matrix(p: &#params_ty) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                #a_bind
                #a_body
            }

            /// The mass matrix at a state: the same as [`Self::mass_matrix`] for this model,
            /// whose `A` depends on the parameters only.
            pub fn mass_matrix_at(
                #xup
            ) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                Self::mass_matrix(p)
            }
        }
    };
    quote! {
            /// The rows `(i, c)` of `A` that are unit rows `e_cᵀ` (kinematic equations
            /// `ẋ_c = …`), solved without factorisation in `rhs` and the Jacobians.
            const UNIT_ROWS: [(usize, usize); #nt] = [#(#unit_rows),*];
            /// The other rows of `A`, whose block (with [`Self::OTHER_COLS`]) is factorised.
            const OTHER_ROWS: [usize; #nd] = [#(#other_rows),*];
            /// The columns of `A` that no unit row pins.
            const OTHER_COLS: [usize; #nd] = [#(#other_cols),*];

            #mass_fns
    }
}
