//! The prepared model (`<Name>Prepared`, from `<Name>::prepare(&p)`): staged evaluation at one
//! parameter set.
//!
//! `prepare` computes, once, every parameter-only subexpression of the bodies of `residual`,
//! `residual_jacobian`, `residual_input_jacobian` and `outputs` ([`super::walk::parameter_only`],
//! e.g. `1 / vx`, `w1 · B`, a whole entry of `∂R/∂x` that is an entry of `B(p)`) into an array
//! `__h`, and, when `A` depends on the parameters only, the mass matrix and the LU factorisation
//! of its non-kinematic block ([`ctc_runtime::MassFactor`]). The prepared type's `rhs`,
//! `jacobian`, `input_jacobian` and `outputs` then perform the unprepared functions' remaining
//! operations, in the same order on the same operands (each staged body is keyed to the plan of
//! the unprepared one, see [`super::walk::Stage`]), and solve with the stored factorisation
//! ([`ctc_runtime::MassFactor::solve`]): the results are the unprepared ones bitwise. A model
//! whose `A` depends on the state keeps the unprepared solve (`A(x, u)` is factorised at each
//! call).

use super::{Ctx, Staging, outputs};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

/// The prepared struct, `prepare`, its evaluation methods and its `ctc_runtime::Prepared` impl.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx {
        name,
        params_ty,
        n,
        nu,
        ny,
        ..
    } = cx;
    let vis = if cx.def().public {
        quote!(pub)
    } else {
        quote!()
    };
    let sys = cx.sys;
    let prepared_ty: Ident = format_ident!("{}Prepared", name);
    let mut st = Staging::default();
    let (r_bind, r_body) = cx.vector_fn_staged(&sys.rem, Some(&mut st));
    let (jx_bind, jx_body) = cx.matrix_fn_staged(&sys.drem_dx, n, n, true, Some(&mut st));
    let (ju_bind, ju_body) = cx.matrix_fn_staged(&sys.drem_du, n, nu, true, Some(&mut st));
    let y_body = outputs::outputs_body(cx, Some(&mut st));
    let k = Literal::usize_unsuffixed(st.count);
    let prep = &st.prep;
    let constant_mass = !sys.state_dependent_mass;
    let Mass {
        fields: mass_fields,
        init: mass_init,
        vals: mass_vals,
        solves: [solve_rhs, solve_jac, solve_ju],
    } = mass(cx);
    let xu = quote! {
        x: &::ctc_runtime::nalgebra::SVector<f64, #n>,
        u: &::ctc_runtime::nalgebra::SVector<f64, #nu>,
    };
    let h_mut = if st.count > 0 { quote!(mut) } else { quote!() };
    let doc_ty = format!(
        " [`{name}`] prepared at one parameter set ([`{name}::prepare`]): the parameter-only \
         subexpressions of its functions{}, computed once; `rhs`, `jacobian`, `input_jacobian` \
         and `outputs` through it equal [`{name}`]'s at the same parameters bitwise.",
        if constant_mass {
            " and the factorised non-kinematic block of its constant mass matrix"
        } else {
            " (its mass matrix depends on the state and is factorised at each call)"
        }
    );
    let doc_prepare = format!(
        " Prepares the model at the parameters `p`: computes what depends on `p` only once \
         ([`{prepared_ty}`])."
    );
    let trait_impl = prepared_impl(cx, &prepared_ty);
    quote! {
        #[doc = #doc_ty]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug)]
        #vis struct #prepared_ty {
            /// The parameters.
            p: #params_ty,
            /// The parameter-only subexpressions of the functions' bodies.
            __h: [f64; #k],
            #mass_fields
        }

        #[allow(non_snake_case, unused_variables, unused_parens, clippy::all)]
        impl #name {
            #[doc = #doc_prepare]
            pub fn prepare(p: &#params_ty) -> #prepared_ty {
                let #h_mut __h = [0.0f64; #k];
                #(#prep)*
                #mass_init
                #prepared_ty { p: *p, __h, #mass_vals }
            }
        }

        #[allow(non_snake_case, unused_variables, unused_parens, clippy::all)]
        impl #prepared_ty {
            /// The parameters it was prepared at.
            pub fn params(&self) -> &#params_ty {
                &self.p
            }

            /// The residual `R(x, u; p) = B x − V` (bitwise the unprepared `residual`).
            pub fn residual(&self, #xu) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                let (p, __h) = (&self.p, &self.__h);
                #r_bind
                #r_body
            }

            /// The right-hand side `ẋ = f(x, u; p) = −A⁻¹ R(x, u; p)`; NaN if `A` is singular.
            pub fn rhs(&self, #xu) -> ::ctc_runtime::nalgebra::SVector<f64, #n> {
                let __r = self.residual(x, u);
                #solve_rhs
            }

            /// `∂F/∂x` for `F = A ẋ + R` (bitwise the unprepared `residual_jacobian`).
            pub fn residual_jacobian(&self, #xu) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                let (p, __h) = (&self.p, &self.__h);
                #jx_bind
                #jx_body
            }

            /// `∂F/∂u` (bitwise the unprepared `residual_input_jacobian`).
            pub fn residual_input_jacobian(&self, #xu) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #nu> {
                let (p, __h) = (&self.p, &self.__h);
                #ju_bind
                #ju_body
            }

            /// The Jacobian `∂f/∂x = −A⁻¹ ∂F/∂x`; NaN if `A` is singular.
            pub fn jacobian(&self, #xu) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #n> {
                let __dr = self.residual_jacobian(x, u);
                #solve_jac
            }

            /// The input Jacobian `∂f/∂u = −A⁻¹ ∂F/∂u`; NaN if `A` is singular.
            pub fn input_jacobian(&self, #xu) -> ::ctc_runtime::nalgebra::SMatrix<f64, #n, #nu> {
                let __dr = self.residual_input_jacobian(x, u);
                #solve_ju
            }

            /// The outputs (eliminated unknowns, then named outputs) at `x`, `u`.
            pub fn outputs(&self, #xu) -> ::ctc_runtime::nalgebra::SVector<f64, #ny> {
                let (p, __h) = (&self.p, &self.__h);
                #y_body
            }
        }

        #trait_impl
    }
}

/// The mass-matrix parts of a prepared model.
struct Mass {
    /// The struct's fields holding the factorised `A(p)` (none if `A` depends on the state).
    fields: TokenStream,
    /// `prepare`'s statements computing them.
    init: TokenStream,
    /// The field names, for the struct literal.
    vals: TokenStream,
    /// `−A⁻¹ R` of `rhs`, `jacobian` and `input_jacobian` (`R` bound to `__r`, `__dr`,
    /// `__dr`).
    solves: [TokenStream; 3],
}

/// [`Mass`]: a constant `A(p)` is factorised once ([`ctc_runtime::MassFactor`]), a
/// state-dependent one at each call.
fn mass(cx: &Ctx<'_>) -> Mass {
    let Ctx { name, n, nu, .. } = cx;
    let sys = cx.sys;
    let nd = Literal::usize_unsuffixed(sys.mass.other_rows.len());
    let constant_mass = !sys.state_dependent_mass;
    let (fields, init, vals) = if constant_mass {
        (
            quote! {
                /// The mass matrix `A(p)` with its non-kinematic block factorised.
                __f: ::ctc_runtime::MassFactor<#n, #nd>,
            },
            quote! {
                let __f = ::ctc_runtime::MassFactor::<#n, #nd>::new(&#name::mass_matrix(p), &#name::OTHER_ROWS, &#name::OTHER_COLS);
            },
            quote!(__f,),
        )
    } else {
        (quote!(), quote!(), quote!())
    };
    // `−A⁻¹ R`: the factor negates `R` as it reads it (bitwise the solve of `−R`).
    let solve = |r: &str, m: &dyn quote::ToTokens| {
        if constant_mass {
            let r = Ident::new(r, proc_macro2::Span::call_site());
            quote! {
                self.__f.solve_negated::<#m>(&#r, &#name::UNIT_ROWS, &#name::OTHER_ROWS, &#name::OTHER_COLS)
            }
        } else {
            cx.solve_with(
                r,
                m,
                &quote!(#name::mass_matrix_at(x, u, &self.p)),
                &quote!(#name),
            )
        }
    };
    let one = Literal::usize_unsuffixed(1);
    Mass {
        fields,
        init,
        vals,
        solves: [solve("__r", &one), solve("__dr", n), solve("__dr", nu)],
    }
}

/// `impl ctc_runtime::Prepared` for the prepared type: the slice methods forwarding to its
/// statically sized ones.
fn prepared_impl(cx: &Ctx<'_>, prepared_ty: &Ident) -> TokenStream {
    let Ctx { n, nu, .. } = cx;
    let slices = quote! {
        let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
    };
    quote! {
        impl ::ctc_runtime::Prepared for #prepared_ty {
            fn rhs(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
                #slices
                out.copy_from_slice(#prepared_ty::rhs(self, &x, &u).as_slice());
            }
            fn jacobian(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
                #slices
                out.copy_from_slice(#prepared_ty::jacobian(self, &x, &u).as_slice());
            }
            fn input_jacobian(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
                #slices
                out.copy_from_slice(#prepared_ty::input_jacobian(self, &x, &u).as_slice());
            }
            fn outputs(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
                #slices
                out.copy_from_slice(#prepared_ty::outputs(self, &x, &u).as_slice());
            }
        }
    }
}
