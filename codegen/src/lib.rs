//! The symbolic engine of ctc-dynamics: a model written in the DSL in, plain Rust for
//! `A(p) ẋ + B(p) x = V(x, u; p)`, the right-hand side, Jacobians and outputs out.
//!
//! Pipeline, one module per stage: [`parse`] (tokens → [`ast`]) → [`lower`] (names, `let`s,
//! `fn`s, `der()`, checks → residuals in the hash-consed [`expr`] graph) → [`derive`]
//! ([`linear`] extraction, [`eliminate`] unknowns, [`diff`] Jacobians) → [`emit`] (with [`cse`]);
//! [`names`] holds the identifier rules that keep user names apart from emitted ones.
//! The `model!` macro calls [`expand`]; the file generator ([`generate`]) calls the same and
//! formats the result.
//!
//! **Invariant:** this crate never depends on `proc_macro`; it works on `proc_macro2` tokens,
//! so it is unit-tested like any library and shared by the macro and the generator.

#![warn(clippy::too_many_lines)]

pub mod ast;
pub mod cse;
pub mod derive;
pub mod diag;
pub mod diff;
pub mod eliminate;
pub mod emit;
pub mod emit_c;
pub mod equations;
pub mod expr;
pub mod families;
pub mod generate;
pub mod linear;
pub mod lower;
pub mod names;
pub mod output_jacobian;
pub mod parse;
pub mod tape;
pub mod text;

pub use diag::{Diagnostic, Diagnostics};
pub use emit::EmitOptions;
pub use expr::{ExprId, Graph};
pub use parse::Resolver;

use proc_macro2::TokenStream;
use quote::quote;

/// The result of expanding a model: the emitted items, or the diagnostics and a harmless
/// fallback (the model's unit struct and `Params`, when the names parsed), so that a user sees
/// only the real errors.
pub enum Expansion {
    /// The model's items.
    Ok(TokenStream),
    /// Errors, with fallback items.
    Err(Diagnostics, TokenStream),
}

/// Expands a model source into Rust items. `resolve` reads `include "file";`s.
pub fn expand(input: TokenStream, resolve: &mut Resolver<'_>, opts: &EmitOptions) -> Expansion {
    let mut diags = Diagnostics::new();
    let Some(src) = parse::parse_source(input, resolve, &mut diags) else {
        return Expansion::Err(diags, TokenStream::new());
    };
    let fallback = fallback(&src.model);
    if diags.has_errors() {
        // Still check names etc., so every error comes out in one build.
        let _ = lower::lower(&src, &mut diags);
        return Expansion::Err(diags, fallback);
    }
    let Some(lowered) = lower::lower(&src, &mut diags) else {
        return Expansion::Err(diags, fallback);
    };
    let Some(sys) = derive::derive(lowered, &mut diags) else {
        return Expansion::Err(diags, fallback);
    };
    Expansion::Ok(emit::emit(&sys, opts))
}

/// Derives a model's system without emitting it (for tools and tests).
pub fn derive_source(
    input: TokenStream,
    resolve: &mut Resolver<'_>,
) -> Result<derive::System, Diagnostics> {
    derive_source_with(input, resolve, &[])
}

/// [`derive_source`] with new values for some of the model's `const`s (`--const N=4`).
pub fn derive_source_with(
    input: TokenStream,
    resolve: &mut Resolver<'_>,
    consts: &[(String, f64)],
) -> Result<derive::System, Diagnostics> {
    let mut diags = Diagnostics::new();
    let src = parse::parse_source_with(input, resolve, consts, &mut diags);
    let sys = src
        .filter(|_| !diags.has_errors())
        .and_then(|s| lower::lower(&s, &mut diags))
        .and_then(|l| derive::derive(l, &mut diags));
    match sys {
        Some(s) if !diags.has_errors() => Ok(s),
        _ => Err(diags),
    }
}

/// Runs `f` with enough stack for one more level of a recursive pass (parser, lowering,
/// differentiation, splitting, display): when less than 128 KiB is left, a new 4 MiB segment
/// is allocated, so deeply nested input never overflows the compiler's stack.
pub(crate) fn grow<R>(f: impl FnOnce() -> R) -> R {
    stacker::maybe_grow(128 * 1024, 4 * 1024 * 1024, f)
}

fn fallback(m: &ast::ModelDef) -> TokenStream {
    let name = &m.name;
    // A model name Rust cannot take gets no fallback items (they would add errors of their own).
    if !names::is_valid_model_name(&name.to_string()) {
        return TokenStream::new();
    }
    let params = quote::format_ident!("{}Params", name);
    // Only names that can be fields, once each, so the fallback adds no error of its own.
    let mut seen = std::collections::HashSet::new();
    let fields: Vec<_> = m
        .params
        .iter()
        .map(|d| &d.name)
        .filter(|n| names::is_valid(&n.to_string()) && seen.insert(n.to_string()))
        .collect();
    let vis = if m.public { quote!(pub) } else { quote!() };
    quote! {
        #[allow(dead_code)]
        #vis struct #name;
        #[allow(dead_code, non_snake_case)]
        #vis struct #params { #(pub #fields: f64,)* }
    }
}
