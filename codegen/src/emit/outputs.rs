//! The outputs: the eliminated unknowns, back-substituted in reverse elimination order, then
//! the named `output`s (which may use the unknowns and `der(state)`), in source order.

use super::{Ctx, Staging, body};
use proc_macro2::{Ident, TokenStream};
use quote::quote;
use std::collections::BTreeSet;

/// `outputs`.
pub(super) fn items(cx: &Ctx<'_>) -> TokenStream {
    let Ctx { ny, .. } = cx;
    let xup = cx.xup();
    let outputs = outputs_body(cx, None);
    let doc_y = " The outputs at the state `x` and input `u`: the eliminated unknowns in declaration \
         order, then the named `output`s in source order.";
    quote! {
            #[doc = #doc_y]
            pub fn outputs(
                #xup
            ) -> ::ctc_runtime::nalgebra::SVector<f64, #ny> {
                #outputs
            }
    }
}

/// The body of `outputs` (of the prepared model, with `p` and `__h` bound, when `staging` is
/// given).
pub(super) fn outputs_body(cx: &Ctx<'_>, mut staging: Option<&mut Staging>) -> TokenStream {
    let Ctx { ny, .. } = cx;
    let (sys, l, names) = (cx.sys, cx.l, &cx.names);
    let mut out_stmts = Vec::new();
    let mut out_used = BTreeSet::new();
    let unknowns = sys
        .outputs
        .iter()
        .rev()
        .map(|e| (e.value, l.unknowns[e.unknown]));
    let named = l.outputs.iter().map(|o| (o.value, o.sym));
    for (value, sym) in unknowns.chain(named) {
        let b = match staging.as_deref_mut() {
            Some(st) => st.body(cx, &[value]),
            None => body(cx.g, names, &[value]),
        };
        out_used.extend(b.used.iter().copied());
        let id = &names[&sym];
        let lets = &b.lets;
        let v = &b.roots[0];
        if lets.is_empty() {
            out_stmts.push(quote!(let #id = #v;));
        } else {
            out_stmts.push(quote!(let #id = { #(#lets)* #v };));
        }
    }
    for &s in l.unknowns.iter().chain(l.outputs.iter().map(|o| &o.sym)) {
        out_used.remove(&s);
    }
    let y_bind = cx.bind(&out_used, true, true, true);
    let y_idents: Vec<&Ident> = l
        .unknowns
        .iter()
        .chain(l.outputs.iter().map(|o| &o.sym))
        .map(|s| &names[s])
        .collect();
    let needs_xd = l.ders.iter().any(|s| out_used.contains(s));
    let xd_stmt = match (needs_xd, staging.is_some()) {
        (false, _) => quote!(),
        (true, false) => quote!(let __xd = Self::rhs(x, u, p);),
        (true, true) => quote!(let __xd = self.rhs(x, u);),
    };
    quote! {
        #xd_stmt
        #y_bind
        #(#out_stmts)*
        ::ctc_runtime::nalgebra::SVector::<f64, #ny>::from([#(#y_idents),*])
    }
}
