//! The outputs: the eliminated unknowns, back-substituted in reverse elimination order.

use super::{Ctx, body};
use proc_macro2::{Ident, TokenStream};
use quote::quote;
use std::collections::BTreeSet;

/// `outputs`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { ny, .. } = cx;
    let xup = cx.xup();
    let (sys, l, names) = (cx.sys, cx.l, &cx.names);
    let mut out_stmts = Vec::new();
    let mut out_used = BTreeSet::new();
    for e in sys.outputs.iter().rev() {
        let b = body(cx.g, names, &[e.value]);
        out_used.extend(b.used.iter().copied());
        let id = &names[&l.unknowns[e.unknown]];
        let lets = &b.lets;
        let v = &b.roots[0];
        if lets.is_empty() {
            out_stmts.push(quote!(let #id = #v;));
        } else {
            out_stmts.push(quote!(let #id = { #(#lets)* #v };));
        }
    }
    for &s in &l.unknowns {
        out_used.remove(&s);
    }
    let y_bind = cx.bind(&out_used, true, true, true);
    let y_idents: Vec<&Ident> = l.unknowns.iter().map(|s| &names[s]).collect();
    let needs_xd = l.ders.iter().any(|s| out_used.contains(s));
    let xd_stmt = if needs_xd {
        quote!(let __xd = Self::rhs(x, u, p);)
    } else {
        quote!()
    };
    let doc_y =
        " The eliminated unknowns (outputs), in declaration order, at the state `x` and input `u`.";
    quote! {
            #[doc = #doc_y]
            pub fn outputs(
                #xup
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #ny> {
                #xd_stmt
                #y_bind
                #(#out_stmts)*
                ::ctc_runtime::nalgebra::SVector::<f64, #ny>::from([#(#y_idents),*])
            }
    }
}
