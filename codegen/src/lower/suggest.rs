//! "Did you mean": the closest declared name to a misspelt one, by edit distance, and where a
//! name is used in an expression.

use crate::ast::*;
use proc_macro2::Span;

/// The span of the first use of the name `name` in `e` (not looking into `let`s or `fn`s).
pub(super) fn find_ident(e: &Expr, name: &str) -> Option<Span> {
    crate::grow(|| find_ident_in(e, name))
}

fn find_ident_in(e: &Expr, name: &str) -> Option<Span> {
    match &e.kind {
        ExprKind::Ident(id) if id == name => Some(id.span()),
        ExprKind::Num(_) | ExprKind::Ident(_) | ExprKind::Error => None,
        ExprKind::Index(_, a) => find_ident(a, name),
        ExprKind::Sum(s) => find_ident(&s.body, name),
        ExprKind::Neg(a) => find_ident(a, name),
        ExprKind::Bin(_, a, b) => find_ident(a, name).or_else(|| find_ident(b, name)),
        ExprKind::Call(_, args) => args.iter().find_map(|a| find_ident(a, name)),
        ExprKind::If(c, t, f) => find_ident(&c.lhs, name)
            .or_else(|| find_ident(&c.rhs, name))
            .or_else(|| find_ident(&t.value, name))
            .or_else(|| find_ident(&f.value, name)),
    }
}

/// The closest of `cands` to `name` by edit distance, if close enough to be a likely typo.
pub fn did_you_mean<'a>(name: &str, cands: impl Iterator<Item = &'a str>) -> Option<String> {
    let mut best: Option<(usize, &str)> = None;
    let lower = name.to_lowercase();
    let n = name.chars().count();
    for c in cands {
        if c == name {
            continue;
        }
        let k = c.chars().count();
        let limit = (n.max(k) / 3).max(1);
        // The distance is at least the difference in length (ASCII lower-cases to as many
        // characters).
        if name.is_ascii() && c.is_ascii() && n.abs_diff(k) > limit {
            continue;
        }
        let d = levenshtein(&lower, &c.to_lowercase());
        // An edit as long as the shorter name replaces it wholesale (`V` → `m`): no typo.
        if d <= limit && d < n.min(k) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c.to_string())
}

thread_local! {
    static COMPARED: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// How many pairs of names "did you mean" has compared on this thread: a work count, so that
/// tests can check the suggestions cost work linear in a model's size.
pub fn names_compared() -> u64 {
    COMPARED.with(|c| c.get())
}

fn levenshtein(a: &str, b: &str) -> usize {
    COMPARED.with(|c| c.set(c.get() + 1));
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, &cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
