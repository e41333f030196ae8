//! Display of expressions in DSL syntax.

use super::{ExprId, Graph, Node};
use std::fmt;

/// Displays an expression in DSL syntax (`x + 2 * y^2`, `sin(x)`, `if x > 0 { .. }`).
pub struct Show<'a> {
    pub(super) g: &'a Graph,
    pub(super) id: ExprId,
}

impl fmt::Display for Show<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_expr(self.g, self.id, 0, f)
    }
}

fn fmt_num(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v}")
    }
}

/// Writes `id` at precedence context `prec` (0 top, 1 sum operand, 2 product operand,
/// 3 power base).
fn write_expr(g: &Graph, id: ExprId, prec: u8, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    crate::grow(|| write_node(g, id, prec, f))
}

fn write_node(g: &Graph, id: ExprId, prec: u8, f: &mut fmt::Formatter<'_>) -> fmt::Result {
    match g.node(id) {
        Node::Num(b) => {
            let v = f64::from_bits(*b);
            if v < 0.0 && prec > 0 {
                write!(f, "({})", fmt_num(v))
            } else {
                write!(f, "{}", fmt_num(v))
            }
        }
        Node::Sym(s) => write!(f, "{}", g.sym_name(*s)),
        Node::Add(ts) => {
            if prec > 1 {
                write!(f, "(")?;
            }
            for (i, &t) in ts.iter().enumerate() {
                let (c, rest) = peek_coef(g, t);
                if i == 0 {
                    write_term(g, c, rest, t, f)?;
                } else if c < 0.0 {
                    write!(f, " - ")?;
                    write_term(g, -c, rest, t, f)?;
                } else {
                    write!(f, " + ")?;
                    write_term(g, c, rest, t, f)?;
                }
            }
            if prec > 1 {
                write!(f, ")")?;
            }
            Ok(())
        }
        Node::Mul(ts) => {
            if prec > 2 {
                write!(f, "(")?;
            }
            if g.as_num(ts[0]) == Some(-1.0) {
                write!(f, "-")?;
                write_factors(g, &ts[1..], f)?;
            } else {
                write_factors(g, ts, f)?;
            }
            if prec > 2 {
                write!(f, ")")?;
            }
            Ok(())
        }
        Node::Pow(a, b) => {
            if prec > 2 {
                write!(f, "(")?;
            }
            write_expr(g, *a, 3, f)?;
            write!(f, "^")?;
            write_expr(g, *b, 3, f)?;
            if prec > 2 {
                write!(f, ")")?;
            }
            Ok(())
        }
        Node::Call(func, a) => {
            write!(f, "{}(", func.name())?;
            write_expr(g, *a, 0, f)?;
            write!(f, ")")
        }
        Node::Switch { c, pos, zero, neg } => {
            let op = if zero == pos {
                ">="
            } else if zero == neg {
                ">"
            } else {
                "?"
            };
            write!(f, "(if ")?;
            write_expr(g, *c, 0, f)?;
            write!(f, " {op} 0 {{ ")?;
            write_expr(g, *pos, 0, f)?;
            write!(f, " }} else {{ ")?;
            write_expr(g, *neg, 0, f)?;
            if op == "?" {
                write!(f, " }} at 0 {{ ")?;
                write_expr(g, *zero, 0, f)?;
            }
            write!(f, " }})")
        }
    }
}

fn peek_coef(g: &Graph, t: ExprId) -> (f64, Option<Vec<ExprId>>) {
    match g.node(t) {
        Node::Num(b) => (f64::from_bits(*b), None),
        Node::Mul(fs) => match g.as_num(fs[0]) {
            Some(c) => (c, Some(fs[1..].to_vec())),
            None => (1.0, Some(fs.to_vec())),
        },
        _ => (1.0, Some(vec![t])),
    }
}

fn write_term(
    g: &Graph,
    c: f64,
    rest: Option<Vec<ExprId>>,
    whole: ExprId,
    f: &mut fmt::Formatter<'_>,
) -> fmt::Result {
    match rest {
        None => write!(f, "{}", fmt_num(c)),
        Some(fs) => {
            if c == 1.0 {
                if fs.len() == 1 {
                    write_expr(g, fs[0], 1, f)
                } else {
                    write_factors(g, &fs, f)
                }
            } else if c == -1.0 {
                write!(f, "-")?;
                write_factors(g, &fs, f)
            } else if c < 0.0 && fs.is_empty() {
                write_expr(g, whole, 1, f)
            } else {
                write!(f, "{} * ", fmt_num(c))?;
                write_factors(g, &fs, f)
            }
        }
    }
}

fn write_factors(g: &Graph, fs: &[ExprId], f: &mut fmt::Formatter<'_>) -> fmt::Result {
    for (i, &x) in fs.iter().enumerate() {
        if i > 0 {
            write!(f, " * ")?;
        }
        write_expr(g, x, 2, f)?;
    }
    Ok(())
}
