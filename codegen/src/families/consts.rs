//! The integer const expressions of the families pass: `const` overrides, the values of
//! indices and range bounds (numbers, `const`s, loop indices) and their diagnostics.

use super::*;
use crate::ast::*;
use crate::diag::Diagnostics;
use crate::lower::did_you_mean;
use proc_macro2::Ident;

/// Replaces the value of each overridden `const`; an override of a name that is no `const`
/// is an error on the override's name.
pub(super) fn apply_overrides(
    consts: &mut [(Ident, Expr)],
    overrides: &[(Ident, Expr)],
    diags: &mut Diagnostics,
) {
    for (id, value) in overrides {
        let name = id.to_string();
        if let Some((_, e)) = consts.iter_mut().find(|(c, _)| *c == name) {
            *e = value.clone();
            continue;
        }
        let hint = match did_you_mean(
            &name,
            consts
                .iter()
                .map(|(c, _)| c.to_string())
                .collect::<Vec<_>>()
                .iter()
                .map(String::as_str),
        ) {
            Some(best) => format!("did you mean `{best}`? "),
            None => String::new(),
        };
        let list = if consts.is_empty() {
            "the model declares none".to_string()
        } else {
            let names: Vec<String> = consts.iter().map(|(c, _)| format!("`{c}`")).collect();
            format!("its consts are {}", names.join(", "))
        };
        diags.error(
            id.span(),
            format!(
                "`{name}` is not a `const` of the model, so it cannot be given a value here: \
                 {hint}Only a `const NAME = ...;` of the model can be overridden ({list})"
            ),
        );
    }
}
impl Expander<'_> {
    pub(super) fn var(&self, name: &str) -> Option<i64> {
        self.scope
            .iter()
            .rev()
            .find(|(v, _)| v == name)
            .map(|&(_, k)| k)
    }

    /// The bounds of a range, checked (at most [`MAX_RANGE`] members; `lo > hi` is empty).
    pub(super) fn range(&mut self, r: &Range) -> Option<(i64, i64)> {
        let lo = self.index(&r.lo).ok();
        let hi = self.index(&r.hi).ok();
        let (lo, hi) = (lo?, hi?);
        if hi.saturating_sub(lo) >= MAX_RANGE {
            self.diags.error(
                r.lo.span,
                format!(
                    "the range {lo}..={hi} has more than {MAX_RANGE} members: is a bound \
                     mistyped?"
                ),
            );
            return None;
        }
        Some((lo, hi))
    }

    /// The value of an index or bound: an integer const expression, ≥ 0.
    pub(super) fn index(&mut self, e: &Expr) -> Result<i64, Reported> {
        let v = self.eval(e)?;
        let bad = v.fract() != 0.0 || !v.is_finite() || !(0.0..=1e9).contains(&v);
        if bad && !self.once(std::ptr::from_ref(e).addr()) {
            return Err(Reported);
        }
        if v.fract() != 0.0 || !v.is_finite() {
            self.diags.error(
                e.span,
                format!(
                    "this index is {v}, not an integer: indices and range bounds are integer \
                     const expressions (`N + 1`, `2 * N`); make the consts integers"
                ),
            );
            return Err(Reported);
        }
        if v < 0.0 {
            self.diags.error(
                e.span,
                format!(
                    "this index is {v}: indices are non-negative integers (the member's name \
                     ends in the index); shift the range so it starts at 0 or above"
                ),
            );
            return Err(Reported);
        }
        if v > 1e9 {
            self.diags.error(
                e.span,
                format!("this index is {v}: indices are at most 1000000000"),
            );
            return Err(Reported);
        }
        Ok(v as i64)
    }

    /// The value of a const expression (numbers, consts, loop variables, `+ - * / ^`).
    fn eval(&mut self, e: &Expr) -> Result<f64, Reported> {
        crate::grow(|| self.eval_inner(e))
    }

    fn eval_inner(&mut self, e: &Expr) -> Result<f64, Reported> {
        match &e.kind {
            ExprKind::Num(v) => Ok(*v),
            ExprKind::Error => Err(Reported),
            ExprKind::Neg(a) => Ok(-self.eval(a)?),
            ExprKind::Bin(op, a, b) => {
                let a = self.eval(a);
                let b = self.eval(b);
                let (a, b) = (a?, b?);
                Ok(match op {
                    BinOp::Add => a + b,
                    BinOp::Sub => a - b,
                    BinOp::Mul => a * b,
                    BinOp::Div => a / b,
                    BinOp::Pow => a.powf(b),
                })
            }
            ExprKind::Ident(id) => self.ident_value(id, e),
            ExprKind::Call(..) | ExprKind::If(..) | ExprKind::Index(..) | ExprKind::Sum(..) => {
                if !self.once(std::ptr::from_ref(e).addr()) {
                    return Err(Reported);
                }
                self.diags.error(
                    e.span,
                    "an index or range bound must be an integer const expression (numbers, \
                     consts and loop indices with `+ - * / ^`): compute it in a `const`",
                );
                Err(Reported)
            }
        }
    }

    fn ident_value(&mut self, id: &Ident, e: &Expr) -> Result<f64, Reported> {
        let s = id.to_string();
        if let Some(k) = self.var(&s) {
            return Ok(k as f64);
        }
        if let Some(e) = self.consts.get(&s).cloned() {
            if let Some(v) = self.const_vals.get(&s) {
                return v.ok_or(Reported);
            }
            if self.in_progress.contains(&s) {
                self.diags.error(
                    id.span(),
                    format!("`const {s}` is defined in terms of itself"),
                );
                return Err(Reported);
            }
            self.in_progress.push(s.clone());
            let v = self.eval(&e).ok();
            self.in_progress.pop();
            self.const_vals.insert(s, v);
            return v.ok_or(Reported);
        }
        if !self.once(std::ptr::from_ref(e).addr()) {
            return Err(Reported);
        }
        let msg = match self.names.get(&s) {
            Some((what, _)) => format!(
                "`{s}` is {what}, not a const: indices and range bounds are integer const \
                 expressions; declare `const {s} = ...;` or use a number"
            ),
            None => {
                let mut cands: Vec<&str> = self.consts.keys().map(String::as_str).collect();
                cands.sort_unstable();
                cands.extend(self.scope.iter().map(|(v, _)| v.as_str()));
                let hint = match did_you_mean(&s, cands.into_iter()) {
                    Some(best) => format!("did you mean `{best}`? "),
                    None => String::new(),
                };
                format!(
                    "`{s}` is not defined: {hint}indices and range bounds are integer const \
                     expressions (numbers, `const`s, loop indices); declare `const {s} = ...;`"
                )
            }
        };
        self.diags.error(id.span(), msg);
        Err(Reported)
    }
}

/// `lo..=hi`, a range as written in the source.
pub(super) fn range_text(lo: i64, hi: i64) -> String {
    format!("{lo}..={hi}")
}
