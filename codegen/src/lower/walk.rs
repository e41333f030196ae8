//! Lowering of expressions: the [`Lower`] state (split by concern into symbols, dependency
//! caches, scopes, inlining and reporting) and the walk over equations, sums, products,
//! `if`s and blocks, with the linearity and finiteness checks made on the way.

use super::calls::{Global, LetState};
use super::{Declared, PAIRWISE_SUM_TERMS, Requirement, Symbols};
use crate::ast::*;
use crate::diag::Diagnostics;
use crate::expr::{DepCache, ExprId, Graph, Node, SymId};
use proc_macro2::Span;
use std::collections::HashMap;

/// Which nodes depend on which kind of symbol, cached.
pub(super) struct Deps {
    /// On a derivative or unknown.
    pub z: DepCache,
    /// On a state, derivative or unknown.
    pub x: DepCache,
    /// On an input.
    pub u: DepCache,
    /// On any symbol (the others are constants).
    pub any: DepCache,
}

impl Deps {
    pub(super) fn new(g: &Graph, syms: &Symbols) -> Self {
        let z = syms.z_syms.clone();
        let mut xs = syms.states.clone();
        xs.extend(&syms.ders);
        xs.extend(&syms.z_syms);
        let u = syms.inputs.clone();
        Self {
            z: DepCache::new(g, move |s| z.contains(&s)),
            x: DepCache::new(g, move |s| xs.contains(&s)),
            u: DepCache::new(g, move |s| u.contains(&s)),
            any: DepCache::any_symbol(),
        }
    }
}

/// What names mean where the lowering is: model-level names, user functions, the local
/// scopes of blocks and function bodies, and the values of `let`s and `const`s.
pub(super) struct Scope<'a> {
    pub globals: HashMap<String, Global>,
    pub fns: HashMap<String, &'a FnDef>,
    pub scopes: Vec<HashMap<String, ExprId>>,
    pub let_vals: Vec<LetState>,
    pub const_vals: Vec<LetState>,
    /// The model-level `let`s being lowered, outermost first (for cycle messages).
    pub let_stack: Vec<usize>,
}

/// The inlining of user functions.
pub(super) struct Inlining {
    /// The functions being inlined, outermost first.
    pub fn_stack: Vec<String>,
    /// The name token of each user-function call being inlined, outermost first.
    pub call_sites: Vec<Span>,
    /// Inlined calls: (function, argument values, outermost call site) → value, so a
    /// function called again with the same arguments is not inlined again (a chain of
    /// functions that each call the previous one twice stays linear, not exponential).
    pub inlined: HashMap<(String, Vec<ExprId>, SpanKey), Option<ExprId>>,
    /// User functions inlined at least once.
    pub called: Vec<String>,
    /// Whether an uncalled function's body is being checked (its `require`s are skipped).
    pub checking_uncalled: bool,
    /// User functions, in declaration order (for "did you mean").
    pub fn_names: Vec<String>,
}

/// What has been reported and suggested.
pub(super) struct Reporting {
    /// Diagnostics already recorded, by place and text: a function inlined at several calls
    /// reports an error in its body once.
    pub reported: Vec<(SpanKey, String)>,
    /// "Did you mean" of an undefined name outside any function or block (whose candidates
    /// are the same every time): a name used undefined in each of thousands of `let`s is
    /// compared with the declared names once, not once per use.
    pub suggested: HashMap<String, Option<String>>,
    /// Declared names, in declaration order (for "did you mean").
    pub all_names: Vec<String>,
}

/// The state of lowering one model.
pub(super) struct Lower<'a, 'd> {
    pub g: Graph,
    pub diags: &'d mut Diagnostics,
    pub m: &'a ModelDef,
    pub syms: Symbols,
    pub deps: Deps,
    pub scope: Scope<'a>,
    pub inline: Inlining,
    pub report: Reporting,
    /// The `require` conditions found so far, deduplicated.
    pub requires: Vec<Requirement>,
    /// The variations of a model written from energies.
    pub lag: super::lagrange::LagrangeScope,
    /// Whether an output is being lowered: an output `y = g(x, ẋ, u)` may use the
    /// derivatives nonlinearly (it is evaluated, not solved for), so no linearity error.
    pub in_output: bool,
    /// The value of each `output`, in source order (`None`: it did not lower), filled by
    /// [`Lower::lower_all`].
    pub output_values: Vec<Option<ExprId>>,
}

/// Where a span is, comparable (`Span` itself is not).
pub(super) type SpanKey = (usize, usize, usize, usize);

pub(super) fn span_key(s: Span) -> SpanKey {
    let (a, b) = (s.start(), s.end());
    (a.line, a.column, b.line, b.column)
}

impl<'a, 'd> Lower<'a, 'd> {
    /// The lowering state of model `m`, with the names `decl` declared.
    pub fn new(
        g: Graph,
        diags: &'d mut Diagnostics,
        m: &'a ModelDef,
        decl: &Declared<'a>,
        syms: Symbols,
    ) -> Self {
        let mut globals: HashMap<String, Global> = HashMap::new();
        for (d, &s) in m.params.iter().zip(&syms.params) {
            globals.insert(d.name.to_string(), Global::Sym(s));
        }
        for (d, &s) in m.states.iter().zip(&syms.states) {
            globals.insert(d.name.to_string(), Global::Sym(s));
        }
        for (d, &s) in m.inputs.iter().zip(&syms.inputs) {
            globals.insert(d.name.to_string(), Global::Input(s));
        }
        for (d, &s) in m.unknowns.iter().zip(&syms.unknowns) {
            globals.insert(d.name.to_string(), Global::Sym(s));
        }
        for (i, l) in m.lets.iter().enumerate() {
            globals.insert(l.name.to_string(), Global::Let(i));
        }
        for (i, (id, _)) in m.consts.iter().enumerate() {
            globals.insert(id.to_string(), Global::Const(i));
        }
        let deps = Deps::new(&g, &syms);
        let mut g = g;
        let lag = super::lagrange::LagrangeScope {
            deltas: m
                .coordinates
                .iter()
                .map(|q| g.sym_id(&format!("delta({})", q.name)))
                .collect(),
            in_virtual_work: false,
        };
        Self {
            lag,
            g,
            diags,
            m,
            syms,
            deps,
            scope: Scope {
                globals,
                fns: decl.fns.clone(),
                scopes: Vec::new(),
                let_vals: vec![LetState::Todo; m.lets.len()],
                const_vals: vec![LetState::Todo; m.consts.len()],
                let_stack: Vec::new(),
            },
            inline: Inlining {
                fn_stack: Vec::new(),
                call_sites: Vec::new(),
                inlined: HashMap::new(),
                called: Vec::new(),
                checking_uncalled: false,
                fn_names: decl.fn_names.clone(),
            },
            report: Reporting {
                reported: Vec::new(),
                suggested: HashMap::new(),
                all_names: decl.order.clone(),
            },
            requires: Vec::new(),
            in_output: false,
            output_values: Vec::new(),
        }
    }

    /// Lowers the equations (to residuals `lhs − rhs`), the model's `require`s, every `let`
    /// and `const` (so errors in unused ones are reported too) and the bodies of functions
    /// nothing calls. Returns the residuals and whether some equation did not lower (then
    /// checks over all equations are skipped rather than guessed).
    pub fn lower_all(&mut self) -> (Vec<ExprId>, bool) {
        let m = self.m;
        let mut residuals = Vec::new();
        let mut incomplete = false;
        for eq in &m.equations {
            let l = self.expr(&eq.lhs);
            let r = self.expr(&eq.rhs);
            match (l, r) {
                (Some(l), Some(r)) => residuals.push(self.g.sub(l, r)),
                _ => incomplete = true,
            }
        }
        // After the equations, so a `let` they use is checked for linearity there; one only
        // an output uses may use the derivatives nonlinearly.
        self.in_output = true;
        self.output_values = m.outputs.iter().map(|o| self.expr(&o.value)).collect();
        self.in_output = false;
        for r in &m.requires {
            self.require(r);
        }
        for (i, l) in m.lets.iter().enumerate() {
            self.let_value(i, l.name.span());
        }
        for (i, (id, _)) in m.consts.iter().enumerate() {
            self.const_value(i, id.span());
        }
        // Likewise check the functions no equation calls, then forget what that added.
        // (Outputs are lowered before, so a function only an output calls counts as called.)
        self.check_uncalled_fns();
        (residuals, incomplete)
    }

    /// Records an error, once per place and text.
    pub(super) fn err(&mut self, span: Span, message: impl Into<String>) {
        self.err_range(span, span, message);
    }

    /// Records an error underlining `span` to `end`, once per place and text.
    pub(super) fn err_range(&mut self, span: Span, end: Span, message: impl Into<String>) {
        let message = message.into();
        let key = (span_key(span), message);
        if !self.report.reported.contains(&key) {
            self.diags.error_range(span, end, key.1.clone());
            self.report.reported.push(key);
        }
    }

    /// Forgets what the dependency caches and the inlined calls know (after the graph was
    /// restored to an earlier state).
    pub(super) fn refresh_deps(&mut self) {
        self.deps = Deps::new(&self.g, &self.syms);
        self.inline.inlined.clear();
    }

    pub(super) fn z(&mut self, e: ExprId) -> bool {
        self.deps.z.depends(&self.g, e)
    }

    pub(super) fn x(&mut self, e: ExprId) -> bool {
        self.deps.x.depends(&self.g, e)
    }

    pub(super) fn u(&mut self, e: ExprId) -> bool {
        self.deps.u.depends(&self.g, e)
    }

    /// The first derivative/unknown symbol `e` depends on, by name, for messages.
    pub(super) fn z_name(&self, e: ExprId) -> String {
        self.first_sym_in(e, &self.syms.z_syms)
            .map_or_else(|| "a derivative".to_string(), |s| self.g.sym_name(s).into())
    }

    /// Whether the first derivative or unknown in `e` is a derivative.
    pub(super) fn z_is_der(&self, e: ExprId) -> bool {
        self.first_sym_in(e, &self.syms.z_syms)
            .is_some_and(|s| self.g.is_der(s))
    }

    /// The first (depth-first, left to right) of `syms` that `e` depends on.
    pub(super) fn first_sym_in(&self, e: ExprId, syms: &[SymId]) -> Option<SymId> {
        let mut stack = vec![e];
        let mut seen = std::collections::HashSet::new();
        while let Some(i) = stack.pop() {
            if !seen.insert(i) {
                continue;
            }
            if let Node::Sym(s) = self.g.node(i)
                && syms.contains(s)
            {
                return Some(*s);
            }
            let mut kids = self.g.children(i);
            kids.reverse();
            stack.extend(kids);
        }
        None
    }

    /// Reports that the derivative or unknown in `e` enters nonlinearly; `how` completes
    /// "`der(v)` ..." (e.g. "is raised to a power"). Inside an inlined `fn`, the error is put on
    /// the outermost call, where the user's equation is.
    pub(super) fn nonlinear(&mut self, (span, end): (Span, Span), e: ExprId, how: &str) {
        if self.in_output {
            return;
        }
        let name = self.z_name(e);
        let kind = if self.z_is_der(e) {
            "the derivatives of the states"
        } else {
            "the unknowns"
        };
        let (span, end, inlined) = match self.inline.call_sites.first() {
            Some(&call) => (
                call,
                call,
                format!(
                    " in the body of `{}`, called",
                    self.inline.fn_stack.join("` → `")
                ),
            ),
            None => (span, end, String::new()),
        };
        self.err_range(
            span,
            end,
            format!(
                "`{name}` {how}{inlined} here, but every equation must be linear in {kind}: use \
                 `{name}` only as a term of a sum, or times a factor free of derivatives and \
                 unknowns (like `m * {name}`)"
            ),
        );
    }

    pub(super) fn expr(&mut self, e: &Expr) -> Option<ExprId> {
        let v = crate::grow(|| self.expr_node(e))?;
        self.check_finite(e, v)
    }

    /// `v`, the value of `e`, unless it is a constant that is not a finite number (`ln(0)`,
    /// `1 / 0`, `sqrt(-1)`, `2^2^2^2^2`) or folding its numbers overflowed (`(1e200 * a)^2`):
    /// then an error on `e`, the innermost expression where it happens.
    pub(super) fn check_finite(&mut self, e: &Expr, v: ExprId) -> Option<ExprId> {
        let overflow = self.g.take_overflow();
        if self.g.as_num(v).is_none() && !self.deps.any.depends(&self.g, v) {
            let val = self.g.eval(v, &|_| f64::NAN);
            self.err_range(
                e.span,
                e.end,
                format!(
                    "this constant expression is not a finite number (it evaluates to {val}): \
                     check for a division by zero, `ln` of a number that is not positive, \
                     `sqrt` or a fractional power of a negative number, or a result beyond \
                     ±1.8e308"
                ),
            );
            return None;
        }
        if overflow {
            self.err_range(
                e.span,
                e.end,
                "the numbers in this expression overflow when multiplied out (a coefficient or \
                 exponent beyond ±1.8e308): rescale the constants or parameters so that they \
                 stay within the range of f64",
            );
            return None;
        }
        Some(v)
    }

    /// A sum or difference `a ± b ± c ...`: the left-nested chain is walked without
    /// recursion. A long chain is lowered as one n-ary sum, its terms collected once (n log n;
    /// adding n terms one at a time stores every partial sum, n² in all); a short one
    /// (at most [`PAIRWISE_SUM_TERMS`] terms) is added up pairwise as written, the order the
    /// shipped models' emitted code was generated in.
    pub(super) fn sum(&mut self, e: &Expr) -> Option<ExprId> {
        let mut operands: Vec<(bool, &Expr)> = Vec::new();
        let mut cur = e;
        while let ExprKind::Bin(op @ (BinOp::Add | BinOp::Sub), a, b) = &cur.kind {
            operands.push((*op == BinOp::Sub, b));
            cur = a;
        }
        operands.push((false, cur));
        operands.reverse();
        if operands.len() <= PAIRWISE_SUM_TERMS {
            let mut acc = self.expr(cur);
            for &(negated, t) in &operands[1..] {
                let y = self.expr(t);
                acc = match (acc, y) {
                    (Some(x), Some(y)) if negated => Some(self.g.sub(x, y)),
                    (Some(x), Some(y)) => Some(self.g.add(&[x, y])),
                    _ => None,
                };
            }
            return acc;
        }
        let mut terms = Vec::with_capacity(operands.len());
        let mut ok = true;
        for (negated, t) in operands {
            match self.expr(t) {
                Some(v) if negated => terms.push(self.g.neg(v)),
                Some(v) => terms.push(v),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        Some(self.g.add(&terms))
    }

    /// A product or quotient `a * b / c ...`: the left-nested chain walked without recursion,
    /// each factor checked and multiplied in as it comes (as written, left to right).
    pub(super) fn product(&mut self, e: &Expr) -> Option<ExprId> {
        let mut operands: Vec<(BinOp, &Expr, &Expr)> = Vec::new();
        let mut cur = e;
        while let ExprKind::Bin(op @ (BinOp::Mul | BinOp::Div), a, b) = &cur.kind {
            operands.push((*op, b, cur));
            cur = a;
        }
        operands.reverse();
        let first = self.expr(cur);
        let mut acc = first;
        for (op, b, whole) in operands {
            let y = self.expr(b);
            let (Some(x), Some(y)) = (acc, y) else {
                acc = None;
                continue;
            };
            let v = match op {
                BinOp::Mul => {
                    if self.z(x) && self.z(y) {
                        let other = self.z_name(x);
                        self.nonlinear(
                            (whole.span, whole.end),
                            y,
                            &format!("is multiplied by `{other}`"),
                        );
                    }
                    self.g.mul(&[x, y])
                }
                _ => {
                    if self.z(y) {
                        self.nonlinear((b.span, b.end), y, "is in a denominator");
                    }
                    if self.g.is_num(y, 0.0) {
                        self.err_range(
                            b.span,
                            b.end,
                            "division by zero: this denominator is 0; divide by an expression \
                             that is not identically zero",
                        );
                        acc = None;
                        continue;
                    }
                    self.g.div(x, y)
                }
            };
            acc = self.check_finite(whole, v);
        }
        acc
    }

    pub(super) fn expr_node(&mut self, e: &Expr) -> Option<ExprId> {
        match &e.kind {
            // A placeholder for what did not parse (already reported): no value.
            ExprKind::Error => None,
            ExprKind::Num(v) => Some(self.g.num(*v)),
            ExprKind::Ident(id) => self.ident(id),
            ExprKind::Neg(a) => {
                let a = self.expr(a)?;
                Some(self.g.neg(a))
            }
            ExprKind::Bin(BinOp::Add | BinOp::Sub, _, _) => self.sum(e),
            ExprKind::Bin(BinOp::Mul | BinOp::Div, _, _) => self.product(e),
            ExprKind::Bin(BinOp::Pow, a, b) => {
                let x = self.expr(a);
                let y = self.expr(b);
                let (x, y) = (x?, y?);
                if self.z(x) && !self.g.is_num(y, 1.0) {
                    self.nonlinear((e.span, e.end), x, "is raised to a power");
                } else if self.z(y) {
                    self.nonlinear((b.span, b.end), y, "is in an exponent");
                }
                Some(self.g.pow(x, y))
            }
            ExprKind::If(cond, then, els) => {
                let (c, zero_is_pos) = self.cond(cond)?;
                if self.z(c) {
                    self.nonlinear((cond.lhs.span, cond.rhs.end), c, "is in an `if` condition");
                }
                let t = self.block(then);
                let f = self.block(els);
                let (t, f) = (t?, f?);
                for (v, sp) in [
                    (t, (then.value.span, then.value.end)),
                    (f, (els.value.span, els.value.end)),
                ] {
                    if self.z(v) {
                        self.nonlinear(sp, v, "is inside an `if` branch (a piecewise function)");
                    }
                }
                let zero = if zero_is_pos { t } else { f };
                Some(self.g.switch(c, t, zero, f))
            }
            ExprKind::Call(name, args) => self.call(name, args, e.span, e.end),
            // Written out by `crate::families::expand` before lowering; a tree that skipped
            // the expansion gets an error, not a panic.
            ExprKind::Index(..) | ExprKind::Sum(..) => {
                self.err(
                    e.span,
                    "internal: an indexed name or `sum` reached lowering unexpanded (call                      `families::expand` first)",
                );
                None
            }
        }
    }

    /// The switching function `c` of a condition (true where `c > 0`) and whether `c = 0`
    /// counts as true.
    pub(super) fn cond(&mut self, c: &Cond) -> Option<(ExprId, bool)> {
        let l = self.expr(&c.lhs);
        let r = self.expr(&c.rhs);
        let (l, r) = (l?, r?);
        Some(match c.op {
            CmpOp::Ge => (self.g.sub(l, r), true),
            CmpOp::Gt => (self.g.sub(l, r), false),
            CmpOp::Le => (self.g.sub(r, l), true),
            CmpOp::Lt => (self.g.sub(r, l), false),
        })
    }

    pub(super) fn block(&mut self, b: &Block) -> Option<ExprId> {
        self.scope.scopes.push(HashMap::new());
        let mut ok = true;
        for l in &b.lets {
            match self.expr(&l.value) {
                Some(v) => {
                    self.scope
                        .scopes
                        .last_mut()
                        .expect("scope")
                        .insert(l.name.to_string(), v);
                }
                None => ok = false,
            }
        }
        for r in &b.requires {
            self.require(r);
        }
        let v = self.expr(&b.value);
        self.scope.scopes.pop();
        if ok { v } else { None }
    }
}
