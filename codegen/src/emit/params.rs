//! The `Params` struct of a model and its methods: names, conversions from arrays, slices
//! and `(name, value)` pairs, access by name, and `validate` (the model's `require`s).

use super::{Ctx, body};
use crate::expr::{ExprId, Node};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::quote;

/// The `Params` struct and its `impl`.
pub(super) fn items(cx: &Ctx<'_>, serde_feature: bool) -> TokenStream {
    let Ctx {
        params_ty,
        np,
        param_idents,
        param_strs,
        ..
    } = cx;
    let name = cx.name;
    let field_docs: Vec<String> = cx
        .def()
        .params
        .iter()
        .map(|d| {
            if d.doc.is_empty() {
                format!(" Parameter `{}`.", d.name)
            } else {
                format!(" {}", d.doc.replace('\n', "\n "))
            }
        })
        .collect();
    let serde = if serde_feature {
        quote!(#[cfg_attr(feature = "serde", derive(::serde::Serialize, ::serde::Deserialize))])
    } else {
        quote!()
    };
    let idx: Vec<Literal> = (0..param_idents.len())
        .map(Literal::usize_unsuffixed)
        .collect();
    let params_doc = format!(" Parameters of [`{name}`], in declaration order.");
    let validate_body = validate(cx);
    let vis = if cx.def().public {
        quote!(pub)
    } else {
        quote!()
    };
    quote! {
        #[doc = #params_doc]
        #[derive(::core::clone::Clone, ::core::marker::Copy, ::core::fmt::Debug, ::core::cmp::PartialEq)]
        #serde
        #[allow(non_snake_case)]
        #vis struct #params_ty {
            #(#[doc = #field_docs] pub #param_idents: f64,)*
        }

        #[allow(non_snake_case, unused_parens, clippy::all)]
        impl #params_ty {
            /// Parameter names, in declaration order.
            pub const NAMES: [&'static str; #np] = [#(#param_strs),*];

            /// From values in declaration order.
            pub fn from_array(a: [f64; #np]) -> Self {
                Self { #(#param_idents: a[#idx]),* }
            }

            /// The values in declaration order.
            pub fn to_array(&self) -> [f64; #np] {
                [#(self.#param_idents),*]
            }

            /// From a slice in declaration order.
            ///
            /// # Panics
            /// If `s` does not have exactly one value per parameter.
            pub fn from_slice(s: &[f64]) -> Self {
                match <[f64; #np] as ::core::convert::TryFrom<&[f64]>>::try_from(s) {
                    ::core::result::Result::Ok(a) => Self::from_array(a),
                    ::core::result::Result::Err(_) => ::core::panic!(
                        "{} takes {} parameter values, got {}", ::core::stringify!(#params_ty), #np, s.len()
                    ),
                }
            }

            /// The index of the parameter called `name`.
            pub fn index_of(name: &str) -> ::core::option::Option<usize> {
                match name {
                    #(#param_strs => ::core::option::Option::Some(#idx),)*
                    _ => ::core::option::Option::None,
                }
            }

            /// The value of the parameter called `name`.
            pub fn get(&self, name: &str) -> ::core::option::Option<f64> {
                match name {
                    #(#param_strs => ::core::option::Option::Some(self.#param_idents),)*
                    _ => ::core::option::Option::None,
                }
            }

            /// Sets the parameter called `name`.
            pub fn set(&mut self, name: &str, value: f64) -> ::core::result::Result<(), ::ctc_runtime::ParamNameError> {
                match name {
                    #(#param_strs => self.#param_idents = value,)*
                    _ => return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Unknown(name.into())),
                }
                ::core::result::Result::Ok(())
            }

            /// From `(name, value)` pairs: every parameter exactly once.
            pub fn from_pairs(pairs: &[(&str, f64)]) -> ::core::result::Result<Self, ::ctc_runtime::ParamNameError> {
                let mut vals: [::core::option::Option<f64>; #np] = [::core::option::Option::None; #np];
                for &(name, value) in pairs {
                    let i = match Self::index_of(name) {
                        ::core::option::Option::Some(i) => i,
                        ::core::option::Option::None => return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Unknown(name.into())),
                    };
                    if vals[i].is_some() {
                        return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Duplicate(name.into()));
                    }
                    vals[i] = ::core::option::Option::Some(value);
                }
                let mut a = [0.0; #np];
                for i in 0..#np {
                    match vals[i] {
                        ::core::option::Option::Some(v) => a[i] = v,
                        ::core::option::Option::None => return ::core::result::Result::Err(::ctc_runtime::ParamNameError::Missing(Self::NAMES[i])),
                    }
                }
                ::core::result::Result::Ok(Self::from_array(a))
            }

            /// Checks the model's `require` conditions; the first violated one is the error.
            /// Non-finite values fail every condition they enter.
            pub fn validate(&self) -> ::core::result::Result<(), ::ctc_runtime::ParamError> {
                #validate_body
                ::core::result::Result::Ok(())
            }
        }

    }
}

/// The checks of the model's `require` conditions, in order: each returns the first violated
/// one as a `ParamError`.
fn validate(cx: &Ctx<'_>) -> TokenStream {
    let (l, g, names, params_ty) = (cx.l, cx.g, &cx.names, &cx.params_ty);
    let mut out = TokenStream::new();
    for r in &l.requires {
        let b = body(g, names, &[r.lhs, r.rhs]);
        let (pf, pl): (Vec<&Ident>, Vec<&Ident>) = l
            .params
            .iter()
            .zip(&l.def.params)
            .filter(|(s, _)| b.used.contains(s))
            .map(|(s, d)| (&d.name, &names[s]))
            .unzip();
        let bind = if pf.is_empty() {
            quote!()
        } else {
            quote!(let #params_ty { #(#pf: #pl,)* .. } = *self;)
        };
        let lets = &b.lets;
        // Comparisons bind looser than arithmetic; only an `if` operand needs parentheses.
        let paren = |id: ExprId, ts: &TokenStream| {
            if matches!(g.node(id), Node::Switch { .. }) {
                quote!((#ts))
            } else {
                ts.clone()
            }
        };
        let (lhs, rhs) = (paren(r.lhs, &b.roots[0]), paren(r.rhs, &b.roots[1]));
        let op = match r.op {
            crate::ast::CmpOp::Ge => quote!(>=),
            crate::ast::CmpOp::Gt => quote!(>),
            crate::ast::CmpOp::Le => quote!(<=),
            crate::ast::CmpOp::Lt => quote!(<),
        };
        let pname = l.def.params[r.param].name.to_string();
        let pid = &l.def.params[r.param].name;
        let text = &r.text;
        let reason = &r.reason;
        out.extend(quote! {
            {
                #bind
                #(#lets)*
                if !(#lhs #op #rhs) {
                    return ::core::result::Result::Err(::ctc_runtime::ParamError {
                        param: #pname,
                        value: self.#pid,
                        condition: #text,
                        reason: #reason,
                    });
                }
            }
        });
    }
    out
}
