//! Expressions from text: the DSL's expression syntax parsed straight into a [`Graph`], every
//! identifier a free symbol. For tests (`check("(x + 0) * 1", "x")`) and tools.

use crate::ast::{BinOp, CmpOp, Expr, ExprKind};
use crate::diag::Diagnostics;
use crate::expr::{ExprId, Func, Graph};
use std::str::FromStr;

/// Parses `s` (DSL expression syntax: `+ - * / ^`, built-in functions, `if c >= 0 { a } else
/// { b }`) into `g`. Identifiers become symbols of the same name.
pub fn parse_expr(g: &mut Graph, s: &str) -> Result<ExprId, String> {
    let ts = proc_macro2::TokenStream::from_str(s).map_err(|e| e.to_string())?;
    let mut diags = Diagnostics::new();
    let e = crate::parse::parse_standalone_expr(ts, &mut diags);
    match e {
        Some(e) if !diags.has_errors() => lower_free(g, &e),
        _ => Err(diags
            .list()
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("; ")),
    }
}

/// [`parse_expr`] for tests.
///
/// # Panics
/// If `s` does not parse.
pub fn parse_in(g: &mut Graph, s: &str) -> ExprId {
    parse_expr(g, s).unwrap_or_else(|e| panic!("cannot parse `{s}`: {e}"))
}

fn lower_free(g: &mut Graph, e: &Expr) -> Result<ExprId, String> {
    Ok(match &e.kind {
        ExprKind::Num(v) => g.num(*v),
        ExprKind::Error => return Err("the expression does not parse".into()),
        ExprKind::Index(..) | ExprKind::Sum(..) => {
            return Err("indexed names and `sum` are not supported in free expressions".into());
        }
        ExprKind::Ident(id) => g.symbol(&id.to_string()),
        ExprKind::Neg(a) => {
            let a = lower_free(g, a)?;
            g.neg(a)
        }
        ExprKind::Bin(op, a, b) => {
            let a = lower_free(g, a)?;
            let b = lower_free(g, b)?;
            match op {
                BinOp::Add => g.add(&[a, b]),
                BinOp::Sub => g.sub(a, b),
                BinOp::Mul => g.mul(&[a, b]),
                BinOp::Div => g.div(a, b),
                BinOp::Pow => g.pow(a, b),
            }
        }
        ExprKind::Call(f, args) => {
            let name = f.to_string();
            if args.len() != 1 {
                return Err(format!("`{name}` takes one argument"));
            }
            let a = lower_free(g, &args[0])?;
            if name == "sqrt" {
                let h = g.num(0.5);
                g.pow(a, h)
            } else {
                let func = Func::from_name(&name).ok_or(format!("unknown function `{name}`"))?;
                g.call(func, a)
            }
        }
        ExprKind::If(c, t, f) => {
            if !t.lets.is_empty() || !f.lets.is_empty() {
                return Err("`let` inside `if` is not supported in free expressions".into());
            }
            let l = lower_free(g, &c.lhs)?;
            let r = lower_free(g, &c.rhs)?;
            let (sw, zero_pos) = match c.op {
                CmpOp::Ge => (g.sub(l, r), true),
                CmpOp::Gt => (g.sub(l, r), false),
                CmpOp::Le => (g.sub(r, l), true),
                CmpOp::Lt => (g.sub(r, l), false),
            };
            let a = lower_free(g, &t.value)?;
            let b = lower_free(g, &f.value)?;
            g.switch(sw, a, if zero_pos { a } else { b }, b)
        }
    })
}
