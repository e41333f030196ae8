//! Identifier rules of the DSL, which make a clash between a user's name and a name of the
//! emitted Rust impossible by construction rather than by a list of special cases.
//!
//! Every name a model declares — the model itself, its parameters, states, inputs, unknowns,
//! `const`s, `let`s, groups, functions, their arguments and local `let`s — is a plain ASCII
//! identifier `[A-Za-z][A-Za-z0-9_]*` that is not a Rust keyword:
//!
//! - A leading `_` (including `_` alone) is reserved for generated code. The emitter binds a
//!   user's name `k` only as the local `_k` (a field of `Params` keeps the name `k`), and its
//!   own temporaries (`__t0`, `__m`, `__r`, `__dr`, `__xd`, the derivatives `__d_v`) begin with
//!   two underscores; so no user local can equal another or an emitted one.
//! - The emitter's other names — function arguments `x`, `u`, `p` and helpers such as `a`, `s`,
//!   `name`, `value` — are never user names, since user names only appear prefixed as locals.
//!   Those of them that are patterns cannot be captured by the model's own unit struct either,
//!   because the model name must begin with an ASCII capital (as a Rust type's name does), which
//!   also keeps it off `f64`, `usize`, `str` and other lower-case built-in names.
//! - Non-ASCII names are rejected: names are typed into parameter files and `--set` flags and
//!   head CSV columns, and Unicode normalisation (rustc's NFC of identifiers) would make names
//!   that look different equal in Rust but not in the generator, while confusable letters
//!   (Latin `a`, Cyrillic `а`) would look equal and be different.
//! - Rust keywords (strict and reserved, `Self` among them) cannot name anything: most names
//!   become fields, and the model name a type.

use crate::ast::{Block, Expr, ExprKind, ModelSource};
use crate::diag::Diagnostics;
use proc_macro2::Ident;

/// Rust keywords, strict and reserved (any edition), which cannot be identifiers.
const RUST_KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// Whether `name` is a Rust keyword (strict or reserved), which cannot name a field.
pub fn is_rust_keyword(name: &str) -> bool {
    RUST_KEYWORDS.contains(&name)
}

/// Whether `name` obeys the DSL's identifier rules (as any declared name but the model's).
pub fn is_valid(name: &str) -> bool {
    problem(name, "a name").is_none()
}

/// Whether `name` can name a model (a valid name beginning with an ASCII capital).
pub fn is_valid_model_name(name: &str) -> bool {
    is_valid(name) && name.starts_with(|c: char| c.is_ascii_uppercase())
}

/// What is wrong with `name` as the name of `what` (e.g. "a parameter"), with the fix.
fn problem(name: &str, what: &str) -> Option<String> {
    if let Some(raw) = name.strip_prefix("r#") {
        return Some(format!(
            "`{name}` is a raw identifier, which cannot name {what}: the names of a model are \
             plain identifiers; rename it (e.g. `{raw}_`)"
        ));
    }
    if name.starts_with('_') {
        let fix = name.trim_start_matches('_');
        let fix = if fix.is_empty() || !fix.starts_with(|c: char| c.is_ascii_alphabetic()) {
            String::new()
        } else {
            format!(" (e.g. `{fix}`)")
        };
        return Some(format!(
            "`{name}` cannot name {what}: names beginning with `_` are reserved for the generated \
             code; rename it{fix}"
        ));
    }
    if !name.is_ascii() {
        return Some(format!(
            "`{name}` cannot name {what}: names must be ASCII (letters, digits, `_`), so that \
             they can be typed in parameter files and flags and two names that look alike are \
             the same name; spell it out (e.g. `theta` for `θ`)"
        ));
    }
    if is_rust_keyword(name) {
        return Some(format!(
            "`{name}` is a Rust keyword and cannot name {what}: rename it"
        ));
    }
    None
}

/// Checks every identifier `src` declares, reporting each violation on its token.
pub fn check(src: &ModelSource, diags: &mut Diagnostics) {
    let m = &src.model;
    let name = m.name.to_string();
    if let Some(msg) = problem(&name, "a model") {
        diags.error(m.name.span(), msg);
    } else if !name.starts_with(|c: char| c.is_ascii_uppercase()) {
        let mut fix: Vec<char> = name.chars().collect();
        fix[0] = fix[0].to_ascii_uppercase();
        let fix: String = fix.into_iter().collect();
        diags.error(
            m.name.span(),
            format!(
                "`{name}` cannot name a model: the model becomes a Rust type, whose name must \
                 begin with an ASCII capital letter; rename it (e.g. `{fix}`)"
            ),
        );
    }
    let mut one = |id: &Ident, what: &str| {
        if let Some(msg) = problem(&id.to_string(), what) {
            diags.error(id.span(), msg);
        }
    };
    for d in &m.params {
        one(&d.name, "a parameter");
    }
    for d in &m.states {
        one(&d.name, "a state");
    }
    for d in &m.coordinates {
        one(&d.name, "a coordinate");
    }
    for o in &m.outputs {
        one(&o.name, "an output");
    }
    for d in &m.inputs {
        one(&d.name, "an input");
    }
    for d in &m.unknowns {
        one(&d.name, "an unknown");
    }
    for (id, _) in &m.consts {
        one(id, "a const");
    }
    for l in &m.lets {
        one(&l.name, "a `let`");
    }
    for (id, _) in &m.groups {
        one(id, "a group");
    }
    // Function bodies and `if` branches may hold `let`s too: found without recursion, so
    // nesting depth costs no stack.
    let mut stack: Vec<&Expr> = Vec::new();
    let mut blocks: Vec<&Block> = Vec::new();
    for f in src.fns.iter().chain(&m.fns) {
        one(&f.name, "a function");
        for a in &f.args {
            one(a, "a function argument");
        }
        blocks.push(&f.body);
    }
    for e in &m.equations {
        stack.extend([&e.lhs, &e.rhs]);
    }
    stack.extend(m.lets.iter().map(|l| &l.value));
    stack.extend(m.energies.iter().map(|e| &e.value));
    stack.extend(m.consts.iter().map(|(_, e)| e));
    stack.extend(m.requires.iter().flat_map(|r| [&r.cond.lhs, &r.cond.rhs]));
    loop {
        if let Some(b) = blocks.pop() {
            for l in &b.lets {
                one(&l.name, "a `let`");
                stack.push(&l.value);
            }
            stack.extend(b.requires.iter().flat_map(|r| [&r.cond.lhs, &r.cond.rhs]));
            stack.push(&b.value);
        } else if let Some(e) = stack.pop() {
            match &e.kind {
                ExprKind::Num(_) | ExprKind::Ident(_) | ExprKind::Error => {}
                ExprKind::Call(_, args) => stack.extend(args),
                ExprKind::Neg(a) | ExprKind::Index(_, a) => stack.push(a),
                ExprKind::Sum(s) => stack.extend([&s.range.lo, &s.range.hi, &s.body]),
                ExprKind::Bin(_, a, b) => stack.extend([&**a, &**b]),
                ExprKind::If(c, t, f) => {
                    stack.extend([&c.lhs, &c.rhs]);
                    blocks.extend([t, f]);
                }
            }
        } else {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards the rules themselves: reserved prefix, ASCII, keywords, model capitals.
    #[test]
    fn identifier_rules_reject_reserved_prefix_non_ascii_and_keywords() {
        for ok in [
            "k", "t0", "m", "d_v", "None", "Some", "Ok", "Err", "f64", "x_",
        ] {
            assert!(is_valid(ok), "{ok}");
        }
        for bad in [
            "_", "_t0", "__m", "_d_v", "θ", "é", "type", "Self", "r#type",
        ] {
            assert!(!is_valid(bad), "{bad}");
        }
        for ok in ["E", "Estm", "F64", "Type"] {
            assert!(is_valid_model_name(ok), "{ok}");
        }
        for bad in [
            "type", "Self", "fn", "if", "f64", "usize", "str", "estm", "_E",
        ] {
            assert!(!is_valid_model_name(bad), "{bad}");
        }
    }

    /// Guards issue 9 item 4: two parameters that differ only in Unicode normalisation (`é`
    /// precomposed, `e` + U+0301) are one field for rustc, which normalises identifiers, but
    /// two names for the generator, which does not; both are rejected, in both paths.
    #[test]
    fn params_differing_only_in_normalisation_are_rejected() {
        use std::str::FromStr;
        let src = "model Accent { params { \u{e9}, e\u{301} } states { x } der(x) == -x; }";
        let ts = proc_macro2::TokenStream::from_str(src).expect("tokenizes");
        let mut diags = Diagnostics::new();
        let mut no_includes = |p: &str| Err(format!("no includes (asked for {p})"));
        let parsed = crate::parse::parse_source(ts, &mut no_includes, &mut diags);
        let parsed = parsed.expect("parses");
        assert!(crate::lower::lower(&parsed, &mut diags).is_none());
        let text = diags.to_string();
        assert_eq!(text.matches("names must be ASCII").count(), 2, "{text}");
    }
}
