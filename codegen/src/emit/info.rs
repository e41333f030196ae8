//! The model's constants (`N`, `NU`, `NY`, `NP`, the name tables and `INFO`) and its
//! `ctc_runtime::Model` implementation, which forwards to the statically sized functions.

use super::Ctx;
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The associated constants of the model's unit struct.
pub(super) fn consts(cx: &Ctx<'_>) -> TokenStream {
    let Ctx {
        name,
        n,
        nu,
        ny,
        np,
        ..
    } = cx;
    let (l, def) = (cx.l, cx.def());
    let (param_strs, state_strs) = (&cx.param_strs, &cx.state_strs);
    let input_strs: Vec<String> = def.inputs.iter().map(|d| d.name.to_string()).collect();
    let output_strs: Vec<String> = def
        .unknowns
        .iter()
        .map(|d| d.name.to_string())
        .chain(l.outputs.iter().map(|o| o.name.clone()))
        .collect();
    let output_docs: Vec<String> = def
        .unknowns
        .iter()
        .map(|d| d.doc.clone())
        .chain(l.outputs.iter().map(|o| o.doc.clone()))
        .collect();
    let param_docs: Vec<String> = def.params.iter().map(|d| d.doc.clone()).collect();
    let model_doc: String = def
        .doc
        .iter()
        .map(|l| format!(" {l}"))
        .collect::<Vec<_>>()
        .join("\n");
    let speed = match l.speed {
        Some(i) => {
            let s = &param_strs[i];
            quote!(::core::option::Option::Some(#s))
        }
        None => quote!(::core::option::Option::None),
    };
    let groups: Vec<TokenStream> = l
        .groups
        .iter()
        .map(|(gname, idx)| {
            let sts: Vec<&String> = idx.iter().map(|&i| &state_strs[i]).collect();
            quote!(::ctc_runtime::StateGroup { name: #gname, states: &[#(#sts),*] })
        })
        .collect();
    let doc_n = format!(" Number of states ({}).", l.states.len());
    quote! {
            #[doc = #doc_n]
            pub const N: usize = #n;
            /// Number of inputs.
            pub const NU: usize = #nu;
            /// Number of outputs (eliminated unknowns, then named outputs).
            pub const NY: usize = #ny;
            /// Number of parameters.
            pub const NP: usize = #np;
            /// State names, in state-vector order.
            pub const STATES: [&'static str; #n] = [#(#state_strs),*];
            /// Input names.
            pub const INPUTS: [&'static str; #nu] = [#(#input_strs),*];
            /// Output names.
            pub const OUTPUTS: [&'static str; #ny] = [#(#output_strs),*];
            /// The doc comment of each output (often `description [unit]`), as [`Self::OUTPUTS`].
            pub const OUTPUT_DOCS: [&'static str; #ny] = [#(#output_docs),*];
            /// The speed parameter, if any.
            pub const SPEED: ::core::option::Option<&'static str> = #speed;
            /// Names and metadata.
            pub const INFO: ::ctc_runtime::ModelInfo = ::ctc_runtime::ModelInfo {
                name: ::core::stringify!(#name),
                doc: #model_doc,
                states: &[#(#state_strs),*],
                inputs: &[#(#input_strs),*],
                params: &[#(::ctc_runtime::ParamInfo { name: #param_strs, doc: #param_docs }),*],
                outputs: &[#(#output_strs),*],
                speed: #speed,
                groups: &[#(#groups),*],
            };

    }
}

/// `impl ctc_runtime::Model` for the model's unit struct.
pub(super) fn model_impl(cx: &Ctx<'_>) -> TokenStream {
    let Ctx {
        name,
        params_ty,
        n,
        nu,
        ..
    } = cx;
    // The parameters the remainder's body reads: exactly those `nonlinear` destructures.
    let used = super::body(cx.g, &cx.names, &cx.sys.v).used;
    let reads: Vec<Literal> = (cx.l.params.iter().enumerate())
        .filter(|(_, s)| used.contains(s))
        .map(|(i, _)| Literal::usize_unsuffixed(i))
        .collect();
    quote! {
        impl ::ctc_runtime::Model for #name {
            fn info(&self) -> &'static ::ctc_runtime::ModelInfo {
                &Self::INFO
            }
            fn validate(&self, p: &[f64]) -> ::core::result::Result<(), ::ctc_runtime::ParamError> {
                #params_ty::from_slice(p).validate()
            }
            fn mass_matrix(&self, p: &[f64], out: &mut [f64]) {
                out.copy_from_slice(#name::mass_matrix(&#params_ty::from_slice(p)).as_slice());
            }
            fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
                out.copy_from_slice(#name::linear_matrix(&#params_ty::from_slice(p)).as_slice());
            }
            fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::nonlinear(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::rhs(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::jacobian(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::input_jacobian(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn outputs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::outputs(&x, &u, &#params_ty::from_slice(p)).as_slice());
            }
            fn output_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) -> bool {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::output_jacobian(&x, &u, &#params_ty::from_slice(p)).as_slice());
                true
            }
            fn output_input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) -> bool {
                let (x, u) = (::ctc_runtime::nalgebra::SVector::<f64, #n>::from_column_slice(x), ::ctc_runtime::nalgebra::SVector::<f64, #nu>::from_column_slice(u));
                out.copy_from_slice(#name::output_input_jacobian(&x, &u, &#params_ty::from_slice(p)).as_slice());
                true
            }
            fn prepare(&self, p: &[f64]) -> ::std::boxed::Box<dyn ::ctc_runtime::Prepared + '_> {
                ::std::boxed::Box::new(#name::prepare(&#params_ty::from_slice(p)))
            }
            fn param_derivatives(&self, p: &[f64], da: &mut [f64], db: &mut [f64]) -> bool {
                #name::param_derivatives(&#params_ty::from_slice(p), da, db);
                true
            }
            fn nonlinear_reads(&self, param: usize) -> bool {
                let reads: &[usize] = &[#(#reads),*];
                reads.contains(&param)
            }
        }
    }
}
