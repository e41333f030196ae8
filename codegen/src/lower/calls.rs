//! Lowering of names and calls: identifiers, `let`s and `const`s (with cycle checks), calls of
//! built-ins and user functions (inlined, with arity and recursion checks), `der()` by the
//! chain rule, `require`s, and the check of functions nothing calls.

use super::suggest::{did_you_mean, find_ident};
use super::walk::{Lower, span_key};
use super::{Requirement, plural};
use crate::ast::*;
use crate::expr::{DepCache, ExprId, Func, SymId};
use proc_macro2::{Ident, Span};
use std::collections::HashMap;

#[derive(Clone, Copy)]
/// What a model-level name stands for in an expression.
pub(super) enum Global {
    Sym(SymId),
    Input(SymId),
    Let(usize),
    Const(usize),
}

/// How far a `let` or `const` has been lowered.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum LetState {
    Todo,
    InProgress,
    Done(Option<ExprId>),
}

impl Lower<'_, '_> {
    /// Lowers the body of every user function that no equation, `let` or `require` called,
    /// with its arguments as fresh symbols, so its errors (undefined names, recursion, ...) are
    /// reported like those of used code; the graph is then restored, so nothing of it remains.
    pub(super) fn check_uncalled_fns(&mut self) {
        let saved = self.g.clone();
        self.inline.checking_uncalled = true;
        for name in self.inline.fn_names.clone() {
            if self.inline.called.contains(&name) {
                continue;
            }
            let f = self.scope.fns[&name];
            let mut scope = HashMap::new();
            for a in &f.args {
                let sym = self.g.sym_id(&format!("{name}({a})"));
                scope.insert(a.to_string(), self.g.sym(sym));
            }
            let outer = std::mem::replace(&mut self.scope.scopes, vec![scope]);
            self.inline.fn_stack.push(name.clone());
            let _ = self.block(&f.body);
            self.inline.fn_stack.pop();
            self.scope.scopes = outer;
        }
        self.inline.checking_uncalled = false;
        self.g = saved;
        self.refresh_deps();
    }

    pub(super) fn require(&mut self, r: &Require) {
        if self.inline.checking_uncalled {
            return;
        }
        let l = self.expr(&r.cond.lhs);
        let rr = self.expr(&r.cond.rhs);
        let (Some(l), Some(rr)) = (l, rr) else {
            return;
        };
        if self.x(l) || self.x(rr) || self.u(l) || self.u(rr) {
            let mut syms = self.syms.states.clone();
            syms.extend(&self.syms.z_syms);
            syms.extend(&self.syms.inputs);
            let both = self.g.sub(l, rr);
            let first = self.first_sym_in(both, &syms);
            let named = first.map(|s| self.g.sym_name(s).to_string());
            let what = match (first, &named) {
                (Some(s), Some(n)) if self.g.is_der(s) => format!("the derivative `{n}`"),
                (Some(s), Some(n)) if self.syms.states.contains(&s) => format!("the state `{n}`"),
                (Some(s), Some(n)) if self.syms.inputs.contains(&s) => format!("the input `{n}`"),
                (_, Some(n)) => format!("the unknown `{n}`"),
                _ => "a state, input or unknown".to_string(),
            };
            // At the name as written, when the condition spells it out (not through a `let`).
            let span = match &named {
                Some(n) => find_ident(&r.cond.lhs, n)
                    .or_else(|| find_ident(&r.cond.rhs, n))
                    .unwrap_or(r.span),
                None => r.span,
            };
            self.err(
                span,
                format!(
                    "`require {}` involves {what}, but a `require` is checked on the parameters \
                     alone, before any state is known: state it in terms of parameters and \
                     constants only, or remove it",
                    r.cond.text
                ),
            );
            return;
        }
        if self
            .requires
            .iter()
            .any(|q| q.lhs == l && q.rhs == rr && q.op == r.cond.op)
        {
            return;
        }
        let param = self.first_param(l).or_else(|| self.first_param(rr));
        let Some(param) = param else {
            self.err(
                r.span,
                format!(
                    "`require {}` names no parameter, so it would always hold or always fail: \
                     state it in terms of a parameter, or remove it",
                    r.cond.text
                ),
            );
            return;
        };
        let text = format!(
            "{} {} {}",
            self.g.show(l),
            r.cond.op.as_str(),
            self.g.show(rr)
        );
        self.requires.push(Requirement {
            lhs: l,
            op: r.cond.op,
            rhs: rr,
            text,
            reason: r.reason.clone(),
            param,
        });
    }

    pub(super) fn first_param(&self, e: ExprId) -> Option<usize> {
        // Depth-first, left to right, so the first parameter as displayed is named.
        let first = self.first_sym_in(e, &self.syms.params)?;
        self.syms.params.iter().position(|&p| p == first)
    }

    pub(super) fn ident(&mut self, id: &Ident) -> Option<ExprId> {
        let s = id.to_string();
        for scope in self.scope.scopes.iter().rev() {
            if let Some(&v) = scope.get(&s) {
                return Some(v);
            }
        }
        match self.scope.globals.get(&s).copied() {
            Some(Global::Sym(sym)) | Some(Global::Input(sym)) => Some(self.g.sym(sym)),
            Some(Global::Let(i)) => self.let_value(i, id.span()),
            Some(Global::Const(i)) => self.const_value(i, id.span()),
            None => {
                if self.scope.fns.contains_key(&s) || Func::from_name(&s).is_some() || s == "sqrt" {
                    self.err(
                        id.span(),
                        format!("`{s}` is a function, not a value: call it as `{s}(...)`"),
                    );
                    return None;
                }
                let best = if self.scope.scopes.iter().all(|sc| sc.is_empty()) {
                    let names = &self.report.all_names;
                    self.report
                        .suggested
                        .entry(s.clone())
                        .or_insert_with(|| did_you_mean(&s, names.iter().map(String::as_str)))
                        .clone()
                } else {
                    // Local names (function arguments, block `let`s) first, sorted for
                    // determinism.
                    let mut cands: Vec<&str> = Vec::new();
                    for sc in self.scope.scopes.iter().rev() {
                        let mut local: Vec<&str> = sc.keys().map(String::as_str).collect();
                        local.sort();
                        cands.extend(local);
                    }
                    cands.extend(self.report.all_names.iter().map(String::as_str));
                    did_you_mean(&s, cands.into_iter())
                };
                let hint = match best {
                    Some(best) => format!("did you mean `{best}`? Otherwise declare"),
                    None => "declare".to_string(),
                };
                self.err(
                    id.span(),
                    format!(
                        "`{s}` is not defined: {hint} it in `params {{ ... }}`, `states {{ ... }}`, \
                         `inputs {{ ... }}` or `unknowns {{ ... }}`, or define it with `let` or `const`"
                    ),
                );
                None
            }
        }
    }

    pub(super) fn let_value(&mut self, i: usize, use_span: Span) -> Option<ExprId> {
        match self.scope.let_vals[i] {
            LetState::Done(v) => v,
            LetState::InProgress => {
                let first = self
                    .scope
                    .let_stack
                    .iter()
                    .position(|&j| j == i)
                    .unwrap_or(0);
                let mut chain: Vec<String> = self.scope.let_stack[first..]
                    .iter()
                    .map(|&j| self.m.lets[j].name.to_string())
                    .collect();
                chain.push(self.m.lets[i].name.to_string());
                self.err(
                    use_span,
                    format!(
                        "`{}` is defined in terms of itself ({}): break this cycle of `let`s",
                        self.m.lets[i].name,
                        chain.join(" → ")
                    ),
                );
                self.scope.let_vals[i] = LetState::Done(None);
                None
            }
            LetState::Todo => {
                self.scope.let_vals[i] = LetState::InProgress;
                // A model-level let sees no function-local names, and is no virtual work.
                let saved = std::mem::take(&mut self.scope.scopes);
                let in_vw = std::mem::take(&mut self.lag.in_virtual_work);
                let m = self.m;
                self.scope.let_stack.push(i);
                let v = self.expr(&m.lets[i].value);
                self.scope.let_stack.pop();
                self.scope.scopes = saved;
                self.lag.in_virtual_work = in_vw;
                if self.scope.let_vals[i] == LetState::InProgress {
                    self.scope.let_vals[i] = LetState::Done(v);
                }
                v
            }
        }
    }

    pub(super) fn const_value(&mut self, i: usize, use_span: Span) -> Option<ExprId> {
        match self.scope.const_vals[i] {
            LetState::Done(v) => v,
            LetState::InProgress => {
                self.err(use_span, "this `const` is defined in terms of itself");
                None
            }
            LetState::Todo => {
                self.scope.const_vals[i] = LetState::InProgress;
                let saved = std::mem::take(&mut self.scope.scopes);
                let m = self.m;
                let (id, e) = &m.consts[i];
                let v = self.expr(e);
                self.scope.scopes = saved;
                let v = match v {
                    Some(v) if self.g.as_num(v).is_some() => Some(v),
                    Some(_) => {
                        self.err(
                            id.span(),
                            format!("`const {id}` must be a number (or arithmetic of numbers and other consts); use `let` for expressions of parameters"),
                        );
                        None
                    }
                    None => None,
                };
                self.scope.const_vals[i] = LetState::Done(v);
                v
            }
        }
    }

    /// A call: a built-in (`der`, `delta` in a model from energies, `sqrt`, the functions of
    /// `Func`) with its arity and linearity checks, else a user `fn` ([`Self::user_call`]).
    pub(super) fn call(
        &mut self,
        name: &Ident,
        args: &[Expr],
        span: Span,
        end: Span,
    ) -> Option<ExprId> {
        let s = name.to_string();
        let builtin_arity = |n: usize, this: &mut Self| {
            if args.len() != n {
                this.err(
                    name.span(),
                    format!(
                        "`{s}` takes {n} argument{} but this call gives {}: call it as `{s}(x)`",
                        plural(n),
                        args.len()
                    ),
                );
                false
            } else {
                true
            }
        };
        if s == "der" {
            if !builtin_arity(1, self) {
                return None;
            }
            return self.der(&args[0], span);
        }
        if s == "delta" && !self.m.coordinates.is_empty() {
            if !builtin_arity(1, self) {
                return None;
            }
            if !self.lag.in_virtual_work {
                self.err_range(
                    span,
                    end,
                    "`delta()` is a variation, which only a `virtual_work` statement may contain \
                     (not a `let`, an energy or a condition): move this term into \
                     `virtual_work ... * delta(...);`",
                );
                return None;
            }
            return self.variation(&args[0]);
        }
        if s == "sqrt" {
            if !builtin_arity(1, self) {
                return None;
            }
            let a = self.expr(&args[0])?;
            if self.z(a) {
                self.nonlinear((span, end), a, "is inside `sqrt`");
            }
            let half = self.g.num(0.5);
            return Some(self.g.pow(a, half));
        }
        if let Some(f) = Func::from_name(&s) {
            if !builtin_arity(1, self) {
                return None;
            }
            let a = self.expr(&args[0])?;
            if self.z(a) {
                self.nonlinear((span, end), a, &format!("is inside `{s}`"));
            }
            return Some(self.g.call(f, a));
        }
        self.user_call(name, args)
    }

    /// A call of a user `fn`: resolved (with "did you mean" for an unknown name), its arity and
    /// recursion checked, then inlined with its arguments bound (once per argument values and
    /// outermost call site).
    fn user_call(&mut self, name: &Ident, args: &[Expr]) -> Option<ExprId> {
        let s = name.to_string();
        let Some(f) = self.scope.fns.get(&s).copied() else {
            self.unknown_function(name);
            return None;
        };
        if crate::parse::is_placeholder(&f.body.value) {
            // Its definition did not parse (already reported).
            return None;
        }
        if args.len() != f.args.len() {
            let list: Vec<String> = f.args.iter().map(|a| a.to_string()).collect();
            self.err(
                name.span(),
                format!(
                    "`{s}` takes {} argument{} but this call gives {}: call it as `{s}({})`",
                    f.args.len(),
                    plural(f.args.len()),
                    args.len(),
                    list.join(", "),
                ),
            );
            return None;
        }
        if let Some(first) = self.inline.fn_stack.iter().position(|f| *f == s) {
            let chain = self.inline.fn_stack[first..].join(" → ");
            self.err(
                name.span(),
                format!(
                    "`{s}` is recursive ({chain} → {s}): functions are inlined at each call, so a \
                     function may not call itself, directly or through other functions; rewrite \
                     `{s}` without this call"
                ),
            );
            return None;
        }
        let mut vals = Vec::with_capacity(args.len());
        for a in args {
            vals.push(self.expr(a));
        }
        let vals: Option<Vec<ExprId>> = vals.into_iter().collect();
        let vals = vals?;
        // Errors in the body go to the outermost call, so that is part of the key.
        let key = (
            s.clone(),
            vals.clone(),
            span_key(
                self.inline
                    .call_sites
                    .first()
                    .copied()
                    .unwrap_or(name.span()),
            ),
        );
        if let Some(&v) = self.inline.inlined.get(&key) {
            return v;
        }
        let mut scope = HashMap::new();
        for (a, v) in f.args.iter().zip(vals) {
            scope.insert(a.to_string(), v);
        }
        // A function body sees its arguments and the model's names, not the caller's locals.
        let saved = std::mem::replace(&mut self.scope.scopes, vec![scope]);
        if !self.inline.called.contains(&s) {
            self.inline.called.push(s.clone());
        }
        self.inline.fn_stack.push(s);
        self.inline.call_sites.push(name.span());
        let v = self.block(&f.body);
        self.inline.call_sites.pop();
        self.inline.fn_stack.pop();
        self.scope.scopes = saved;
        self.inline.inlined.insert(key, v);
        v
    }

    /// Reports a call of a function that is neither built in nor defined, with "did you mean".
    fn unknown_function(&mut self, name: &Ident) {
        let s = name.to_string();
        let builtins = [
            "sin", "cos", "tan", "atan", "exp", "ln", "sqrt", "abs", "sign", "der",
        ];
        let cands = builtins
            .into_iter()
            .chain(self.inline.fn_names.iter().map(String::as_str));
        let hint = match did_you_mean(&s, cands) {
            Some(best) => format!("did you mean `{best}`? Otherwise define"),
            None => "define".to_string(),
        };
        self.err(
            name.span(),
            format!(
                "unknown function `{s}`: {hint} it with `fn {s}(...) {{ ... }}`; the built-in \
                 functions are {}",
                builtins.join(", ")
            ),
        );
    }

    pub(super) fn der(&mut self, arg: &Expr, span: Span) -> Option<ExprId> {
        let e = self.expr(arg)?;
        if self.u(e) {
            let mut name = String::new();
            for &s in &self.syms.inputs {
                let mut d = DepCache::new(&self.g, |t| t == s);
                if d.depends(&self.g, e) {
                    name = self.g.sym_name(s).to_string();
                    break;
                }
            }
            self.err_range(
                arg.span,
                arg.end,
                format!(
                    "`der()` of an input: `{name}` is an input, so its derivative is not known; \
                     make it a state with its own equation, or pass its derivative as another input"
                ),
            );
            return None;
        }
        if self.z(e) {
            let name = self.z_name(e);
            let msg = if self.z_is_der(e) {
                format!(
                    "`der()` of an expression that contains `{name}`: second derivatives are not \
                     supported; introduce a state for the first derivative (a state `w` with \
                     `{name} == w;`) and take `der(w)`"
                )
            } else {
                format!(
                    "`der()` of the unknown `{name}`: unknowns are solved for algebraically and \
                     have no derivative; make `{name}` a state with its own equation if its \
                     derivative is needed"
                )
            };
            self.err_range(arg.span, arg.end, msg);
            return None;
        }
        let d = self.time_derivative(e);
        let _ = span;
        Some(d)
    }
}
