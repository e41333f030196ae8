//! Blocks, conditions and expressions: the precedence-climbing parser (see the [module
//! docs](super)) and literals.

use super::cursor::Cursor;
use super::{MAX_NESTING, parse_binding, parse_require};
use crate::ast::*;
use crate::diag::Diagnostics;
use proc_macro2::{Delimiter, Span, TokenStream, TokenTree};

pub(super) fn parse_block(
    ts: TokenStream,
    span: Span,
    diags: &mut Diagnostics,
    depth: u32,
) -> Option<Block> {
    let mut c = Cursor::nested(ts, depth);
    let mut lets = Vec::new();
    let mut requires = Vec::new();
    loop {
        if c.peek_ident("let") {
            c.next();
            if let Some((name, value)) = parse_binding(&mut c, diags, "let") {
                lets.push(Let {
                    name,
                    index: None,
                    value,
                });
            }
            continue;
        }
        if c.peek_require() {
            let s = c.span();
            c.next();
            if let Some(r) = parse_require(&mut c, diags, s) {
                requires.push(r);
            }
            continue;
        }
        break;
    }
    if c.at_end() {
        diags.error(span, "this block has no value: end it with an expression");
        return None;
    }
    let value = parse_expr(&mut c, diags, 0)?;
    if !c.at_end() {
        let s = c.span();
        diags.error(
            s,
            "unexpected token after the block's value (a missing operator?)",
        );
        return None;
    }
    Some(Block {
        lets,
        requires,
        value: Box::new(value),
    })
}

pub(super) fn parse_cond(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Cond> {
    let start = c.pos;
    let lhs = parse_expr(c, diags, 0)?;
    let s = c.span();
    let op = if c.peek_eqeq() {
        diags.error(
            s,
            "`==` cannot be a condition (exact equality of reals); use `>=`, `>`, `<=` or `<`",
        );
        c.next();
        c.next();
        CmpOp::Ge
    } else if c.peek_punct2('>', '=') {
        c.next();
        c.next();
        CmpOp::Ge
    } else if c.peek_punct2('<', '=') {
        c.next();
        c.next();
        CmpOp::Le
    } else if c.eat_punct('>') {
        CmpOp::Gt
    } else if c.eat_punct('<') {
        CmpOp::Lt
    } else {
        diags.error(s, "expected a comparison (`>=`, `>`, `<=`, `<`)");
        return None;
    };
    let rhs = parse_expr(c, diags, 0)?;
    let text = c.text_since(start);
    Some(Cond { lhs, op, rhs, text })
}

pub(super) fn binop(c: &Cursor) -> Option<(BinOp, u8)> {
    match c.peek() {
        Some(TokenTree::Punct(p)) => match p.as_char() {
            '+' => Some((BinOp::Add, 1)),
            '-' => Some((BinOp::Sub, 1)),
            '*' => Some((BinOp::Mul, 2)),
            '/' => Some((BinOp::Div, 2)),
            _ => None,
        },
        _ => None,
    }
}

/// Precedence climbing: `+ -` (1) below `* /` (2) below unary minus below `^`.
pub(super) fn parse_expr(c: &mut Cursor, diags: &mut Diagnostics, min: u8) -> Option<Expr> {
    let mut lhs = parse_unary(c, diags)?;
    while let Some((op, prec)) = binop(c) {
        if prec < min {
            break;
        }
        c.next();
        let rhs = parse_expr(c, diags, prec + 1)?;
        let (span, end) = (lhs.span, rhs.end);
        lhs = Expr {
            kind: ExprKind::Bin(op, Box::new(lhs), Box::new(rhs)),
            span,
            end,
        };
    }
    Some(lhs)
}

/// Every operand: one level deeper than the expression it is part of.
pub(super) fn parse_unary(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    nested(c, diags, parse_unary_inner)
}

/// Runs `f` one nesting level deeper, or reports the [`MAX_NESTING`] limit on the next token.
pub(super) fn nested(
    c: &mut Cursor,
    diags: &mut Diagnostics,
    f: fn(&mut Cursor, &mut Diagnostics) -> Option<Expr>,
) -> Option<Expr> {
    if c.depth > MAX_NESTING {
        let s = c.span();
        diags.error(
            s,
            format!(
                "expression nested deeper than {MAX_NESTING} levels (of parentheses, calls, \
                 `if`s, unary minus or powers); split it with `let`"
            ),
        );
        return None;
    }
    c.depth += 1;
    let r = crate::grow(|| f(c, diags));
    c.depth -= 1;
    r
}

pub(super) fn parse_unary_inner(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    if c.peek_punct('-') {
        let span = c.span();
        c.next();
        let e = parse_unary(c, diags)?;
        let end = e.end;
        return Some(Expr {
            kind: ExprKind::Neg(Box::new(e)),
            span,
            end,
        });
    }
    parse_pow(c, diags)
}

pub(super) fn parse_pow(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    let base = parse_primary(c, diags)?;
    if c.eat_punct('^') {
        // Right-associative; the exponent may carry a unary minus (`x^-1`).
        let exp = parse_unary(c, diags)?;
        let (span, end) = (base.span, exp.end);
        return Some(Expr {
            kind: ExprKind::Bin(BinOp::Pow, Box::new(base), Box::new(exp)),
            span,
            end,
        });
    }
    Some(base)
}

pub(super) fn parse_primary(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    crate::grow(|| parse_primary_inner(c, diags))
}

pub(super) fn parse_primary_inner(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Expr> {
    let span = c.span();
    if c.peek_punct(';') {
        // Not consumed: error recovery skips to this `;`, not past the next statement.
        diags.error(
            span,
            "expected an expression before `;`: an operand is missing",
        );
        return None;
    }
    match c.next() {
        Some(TokenTree::Literal(l)) => match number_literal(&l) {
            Some(v) => Some(Expr {
                kind: ExprKind::Num(v),
                span,
                end: span,
            }),
            None => {
                diags.error(span, format!("`{l}` is not a number"));
                None
            }
        },
        Some(TokenTree::Ident(id)) if id == "if" => {
            let cond = parse_cond(c, diags)?;
            let then = match c.next() {
                Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                    parse_block(g.stream(), g.span(), diags, c.depth)?
                }
                _ => {
                    diags.error(span, "expected `{ value }` after the `if` condition");
                    return None;
                }
            };
            if !c.eat_ident("else") {
                diags.error(
                    span,
                    "an `if` needs an `else`: both branches must give a value",
                );
                return None;
            }
            let els = if c.peek_ident("if") {
                let s = c.span();
                let mut e = nested(c, diags, parse_primary)?;
                Block {
                    lets: vec![],
                    requires: vec![],
                    value: Box::new(Expr {
                        kind: e.take_kind(),
                        span: s,
                        end: e.end,
                    }),
                }
            } else {
                match c.next() {
                    Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                        parse_block(g.stream(), g.span(), diags, c.depth)?
                    }
                    _ => {
                        diags.error(span, "expected `{ value }` after `else`");
                        return None;
                    }
                }
            };
            Some(Expr {
                kind: ExprKind::If(Box::new(cond), then, els),
                span,
                end: c.span_prev(),
            })
        }
        Some(TokenTree::Ident(id)) => {
            if let Some(TokenTree::Group(g)) = c.peek()
                && g.delimiter() == Delimiter::Bracket
            {
                // `name[e]`: a member of a family.
                let g = g.clone();
                c.next();
                let index = parse_bracketed(&g, diags, c.depth)?;
                return Some(Expr {
                    kind: ExprKind::Index(id, Box::new(index)),
                    span,
                    end: g.span_close(),
                });
            }
            if id == "sum"
                && let Some(TokenTree::Group(g)) = c.peek()
                && g.delimiter() == Delimiter::Parenthesis
                && is_sum_args(g)
            {
                let g = g.clone();
                c.next();
                let sum = parse_sum(&g, diags, c.depth)?;
                return Some(Expr {
                    kind: ExprKind::Sum(Box::new(sum)),
                    span,
                    end: g.span_close(),
                });
            }
            if let Some(TokenTree::Group(g)) = c.peek()
                && g.delimiter() == Delimiter::Parenthesis
            {
                let g = g.clone();
                c.next();
                let args = parse_args(g.stream(), g.span(), diags, c.depth)?;
                return Some(Expr {
                    kind: ExprKind::Call(id, args),
                    span,
                    end: g.span_close(),
                });
            }
            Some(Expr {
                kind: ExprKind::Ident(id),
                span,
                end: span,
            })
        }
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis => {
            let mut inner = Cursor::nested(g.stream(), c.depth);
            if inner.at_end() {
                diags.error(g.span(), "empty parentheses");
                return None;
            }
            let mut e = parse_expr(&mut inner, diags, 0)?;
            if !inner.at_end() {
                let s = inner.span();
                diags.error(s, "unexpected token in parentheses (a missing operator?)");
                return None;
            }
            Some(Expr {
                kind: e.take_kind(),
                span: g.span_open(),
                end: g.span_close(),
            })
        }
        Some(t) => {
            diags.error(t.span(), format!("expected an expression, found `{t}`"));
            None
        }
        None => {
            diags.error(
                c.span_prev(),
                "expected an expression here, but the statement ended",
            );
            None
        }
    }
}

pub(super) fn parse_args(
    ts: TokenStream,
    span: Span,
    diags: &mut Diagnostics,
    depth: u32,
) -> Option<Vec<Expr>> {
    let mut c = Cursor::nested(ts, depth);
    let mut out = Vec::new();
    while !c.at_end() {
        out.push(parse_expr(&mut c, diags, 0)?);
        if c.at_end() {
            break;
        }
        if !c.eat_punct(',') {
            let s = c.span();
            diags.error(s, "expected `,` between arguments");
            return None;
        }
    }
    let _ = span;
    Some(out)
}

/// The one expression inside `[ ... ]` (an index).
pub(super) fn parse_bracketed(
    g: &proc_macro2::Group,
    diags: &mut Diagnostics,
    depth: u32,
) -> Option<Expr> {
    let mut inner = Cursor::nested(g.stream(), depth);
    if inner.at_end() {
        diags.error(
            g.span(),
            "empty index: write the member's index, e.g. `m[1]` or `m[i + 1]`",
        );
        return None;
    }
    let e = parse_expr(&mut inner, diags, 0)?;
    if !inner.at_end() {
        let s = inner.span();
        diags.error(
            s,
            "unexpected token in this index (one integer expression, e.g. `m[i + 1]`)",
        );
        return None;
    }
    Some(e)
}

/// An inclusive range `lo..=hi` at the cursor.
pub(super) fn parse_range(c: &mut Cursor, diags: &mut Diagnostics) -> Option<Range> {
    let lo = parse_expr(c, diags, 0)?;
    if !c.eat_dotdoteq() {
        let s = c.span();
        if !c.peek_dotdot() {
            diags.error(
                s,
                "expected `..=` in this range: write `a..=b`, e.g. `1..=N`",
            );
            return None;
        }
        diags.error(
            s,
            "ranges are inclusive and written `a..=b` (`1..=N` is 1, 2, …, N): add `=` after \
             `..`",
        );
        // Recovered as Rust's `a..b`, `a..=b-1`, so the members used give no follow-on errors.
        c.next();
        c.next();
        let hi = parse_expr(c, diags, 0)?;
        let (span, end) = (hi.span, hi.end);
        let one = Expr {
            kind: ExprKind::Num(1.0),
            span,
            end,
        };
        let hi = Expr {
            kind: ExprKind::Bin(BinOp::Sub, Box::new(hi), Box::new(one)),
            span,
            end,
        };
        return Some(Range { lo, hi });
    }
    let hi = parse_expr(c, diags, 0)?;
    Some(Range { lo, hi })
}

/// Whether the arguments of `sum( ... )` are `i in ...` (else `sum` is an ordinary call).
fn is_sum_args(g: &proc_macro2::Group) -> bool {
    let mut it = g.stream().into_iter();
    matches!(
        (it.next(), it.next()),
        (Some(TokenTree::Ident(_)), Some(TokenTree::Ident(k))) if k == "in"
    )
}

/// `i in a..=b, EXPR` inside `sum( ... )`.
fn parse_sum(g: &proc_macro2::Group, diags: &mut Diagnostics, depth: u32) -> Option<Sum> {
    let mut c = Cursor::nested(g.stream(), depth);
    let var = c.ident(diags, "the summation index")?;
    c.next(); // `in`, checked by is_sum_args
    let range = parse_range(&mut c, diags)?;
    if !c.eat_punct(',') {
        let s = c.span();
        diags.error(
            s,
            "expected `,` after the range: `sum(i in 1..=N, expression)`",
        );
        return None;
    }
    if c.at_end() {
        diags.error(
            g.span_close(),
            "`sum` needs a summand after the range: `sum(i in 1..=N, expression)`",
        );
        return None;
    }
    let body = parse_expr(&mut c, diags, 0)?;
    if !c.at_end() {
        let s = c.span();
        diags.error(
            s,
            "unexpected token after the summand (a missing operator?)",
        );
        return None;
    }
    Some(Sum { var, range, body })
}

/// The value of a string literal token, if it is one (plain `"..."` only).
pub(super) fn string_literal(l: &proc_macro2::Literal) -> Option<String> {
    let s = l.to_string();
    let inner = s.strip_prefix('"')?.strip_suffix('"')?;
    // Undo the escapes `Literal`'s Display may write (it differs between the compiler's and
    // proc-macro2's own lexer, e.g. `\'`), so doc texts are the same on both paths.
    let mut out = String::with_capacity(inner.len());
    let mut chars = inner.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next()? {
            'n' => out.push('\n'),
            't' => out.push('\t'),
            'r' => out.push('\r'),
            '0' => out.push('\0'),
            'u' => {
                let hex: String = chars.by_ref().skip(1).take_while(|&h| h != '}').collect();
                out.push(char::from_u32(u32::from_str_radix(&hex, 16).ok()?)?);
            }
            '\n' => {
                // A line continuation: skip the newline and leading white space.
                let rest: String = chars.clone().collect();
                let trimmed = rest.trim_start();
                let skip = rest.chars().count() - trimmed.chars().count();
                for _ in 0..skip {
                    chars.next();
                }
            }
            other => out.push(other),
        }
    }
    Some(out)
}

/// The value of a number literal token (`2`, `0.5`, `1e-3`, `9.81_f64`).
pub(super) fn number_literal(l: &proc_macro2::Literal) -> Option<f64> {
    let s = l.to_string().replace('_', "");
    let s = s
        .strip_suffix("f64")
        .or_else(|| s.strip_suffix("f32"))
        .unwrap_or(&s);
    if s.starts_with('"') || s.starts_with('\'') || s.starts_with('b') {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Keywords that begin a statement in a model body.
pub(super) const STATEMENT_KEYWORDS: &[&str] = &[
    "params",
    "states",
    "inputs",
    "unknowns",
    "speed",
    "group",
    "const",
    "let",
    "fn",
    "require",
    "for",
    "coordinates",
    "kinetic",
    "potential",
    "dissipation",
    "virtual_work",
];

/// An expression that stands for one that did not parse (its error is already recorded): an
/// [`ExprKind::Error`] node. Placeholders keep the names and the number of equations of a
/// broken model right, so the checks that follow report no follow-on errors;
/// [`is_placeholder`] tells them apart.
pub(super) fn placeholder_expr(span: Span) -> Expr {
    Expr {
        kind: ExprKind::Error,
        span,
        end: span,
    }
}

/// Whether `e` is the placeholder of an expression that did not parse.
pub fn is_placeholder(e: &Expr) -> bool {
    matches!(e.kind, ExprKind::Error)
}

/// Parses a whole token stream as one expression (for [`crate::text`]).
pub(crate) fn parse_standalone_expr(ts: TokenStream, diags: &mut Diagnostics) -> Option<Expr> {
    let mut c = Cursor::new(ts);
    let e = parse_expr(&mut c, diags, 0)?;
    if !c.at_end() {
        let s = c.span();
        diags.error(s, "unexpected token after the expression");
        return None;
    }
    Some(e)
}
