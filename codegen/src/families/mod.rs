//! Indexed families, expanded AST → AST before lowering: `name[a..=b]` in a declaration list
//! declares `name{a}`, …, `name{b}`; `name[e]` in an expression or a `let` name is the
//! identifier `name{value of e}`; `for i in a..=b { … }` repeats its statements; `sum(i in
//! a..=b, e)` is the sum of its summand (0 over an empty range); bounds and indices are integer
//! const expressions (`N + 1`, `2 * N`). A `const` can be given another value from outside
//! ([`ModelSource::overrides`]: `include "file.ctc" with N = 4 as Name4;`, or a tool's
//! `--const N=4`), so one template serves several sizes.
//!
//! Generated items keep the spans of the template tokens they come from, so every later
//! diagnostic points at the user's source. The pass matches every item and statement kind
//! exhaustively: a new kind of model item does not compile until it is handled here.

mod consts;

use crate::ast::*;
use crate::diag::Diagnostics;
use crate::lower::did_you_mean;
use consts::{apply_overrides, range_text};
use proc_macro2::{Ident, Span};
use std::collections::{HashMap, HashSet};

/// The longest range a family, `for` or `sum` may have (a guard against a typo such as
/// `1..=10000000` costing minutes and gigabytes before an error).
pub const MAX_RANGE: i64 = 100_000;

/// Expands the families, `for`s and `sum`s of `src` and applies its const overrides; errors go
/// to `diags` on the user's tokens (what they hit becomes a placeholder that later passes do
/// not report again).
pub fn expand(src: ModelSource, diags: &mut Diagnostics) -> ModelSource {
    let ModelSource {
        fns,
        model,
        includes,
        overrides,
        incomplete,
    } = src;
    let ModelDef {
        doc,
        public,
        name,
        params,
        speed,
        mut consts,
        states,
        inputs,
        unknowns,
        groups,
        fns: model_fns,
        lets,
        requires,
        equations,
        coordinates,
        energies,
        fors,
        outputs,
        body_span,
    } = model;
    apply_overrides(&mut consts, &overrides, diags);
    let mut x = Expander::new(&consts, diags);
    x.note_plain(&params, "a parameter");
    x.note_plain(&states, "a state");
    x.note_plain(&inputs, "an input");
    x.note_plain(&unknowns, "an unknown");
    x.note_plain(&coordinates, "a coordinate");
    for (id, _) in &consts {
        x.declared(id, "a const");
    }
    for l in lets.iter().filter(|l| l.index.is_none()) {
        x.declared(&l.name, "a `let`");
    }
    for f in fns.iter().chain(&model_fns) {
        x.declared(&f.name, "a function");
    }
    let params = x.decl_list(params, "a parameter");
    let states = x.decl_list(states, "a state");
    let inputs = x.decl_list(inputs, "an input");
    let unknowns = x.decl_list(unknowns, "an unknown");
    let coordinates = x.decl_list(coordinates, "a coordinate");
    let groups = groups
        .into_iter()
        .map(|(g, ds)| (g, x.group_list(ds)))
        .collect();
    // The names every `let` defines, so that an index naming nothing is known before any
    // expression is expanded.
    x.collect_let_names(&lets, &fors);
    let consts = consts
        .into_iter()
        .map(|(id, e)| {
            let e = x.expr(&e);
            (id, e)
        })
        .collect();
    let fns = fns.into_iter().map(|f| x.fn_def(f)).collect();
    let model_fns = model_fns.into_iter().map(|f| x.fn_def(f)).collect();
    let outputs = outputs
        .into_iter()
        .map(|o| OutputDef {
            value: x.expr(&o.value),
            ..o
        })
        .collect();
    let out = x.top_level(lets, requires, equations, energies, fors);
    ModelSource {
        fns,
        model: ModelDef {
            doc,
            public,
            name,
            params,
            speed,
            consts,
            states,
            inputs,
            unknowns,
            groups,
            fns: model_fns,
            lets: out.lets,
            requires: out.requires,
            equations: out.equations,
            coordinates,
            energies: out.energies,
            fors: vec![],
            outputs,
            body_span,
        },
        includes,
        overrides: vec![],
        incomplete: incomplete || x.incomplete,
    }
}

/// The statements a model-level expansion produces, in source order.
#[derive(Default)]
struct Statements {
    lets: Vec<Let>,
    requires: Vec<Require>,
    equations: Vec<Equation>,
    energies: Vec<Energy>,
}

/// A value of a const expression that could not be had: the reason is already reported.
struct Reported;

/// The state of the expansion.
struct Expander<'d> {
    /// The model's consts by name (their expressions, after overrides).
    consts: HashMap<String, Expr>,
    /// Const values found so far (`None`: not an integer-valued number, already reported).
    const_vals: HashMap<String, Option<f64>>,
    /// Consts being evaluated (cycle guard).
    in_progress: Vec<String>,
    /// Loop and summation variables in scope, innermost last.
    scope: Vec<(String, i64)>,
    /// Every model-level name declared or generated, with what it is and where.
    names: HashMap<String, (&'static str, Span)>,
    /// Declared names in order (deterministic "did you mean").
    order: Vec<String>,
    /// The names that indexed `let`s define (found before expansion).
    let_names: HashSet<String>,
    /// The names indexed `let`s defined so far in the expansion.
    lets_defined: HashSet<String>,
    /// The indices each family base name was declared with.
    families: HashMap<String, Vec<i64>>,
    /// The template nodes (by address) already reported, so an error inside a `for` is
    /// reported once, not once per index.
    reported: HashSet<usize>,
    /// Whether statements were dropped after an error (a `for` whose range failed).
    incomplete: bool,
    /// Family bases whose range failed: their members are not reported as undeclared.
    broken: HashSet<String>,
    /// Depth of `fn` bodies and `if` blocks being expanded: there local names exist that this
    /// pass does not track, so an index naming nothing is left to lowering.
    local: usize,
    diags: &'d mut Diagnostics,
}

impl<'d> Expander<'d> {
    fn new(consts: &[(Ident, Expr)], diags: &'d mut Diagnostics) -> Self {
        Self {
            consts: consts
                .iter()
                .map(|(id, e)| (id.to_string(), e.clone()))
                .collect(),
            const_vals: HashMap::new(),
            in_progress: Vec::new(),
            scope: Vec::new(),
            names: HashMap::new(),
            order: Vec::new(),
            families: HashMap::new(),
            let_names: HashSet::new(),
            lets_defined: HashSet::new(),
            reported: HashSet::new(),
            incomplete: false,
            broken: HashSet::new(),
            local: 0,
            diags,
        }
    }

    /// Whether the template node at `key` is reported for the first time (then it is marked).
    fn once(&mut self, key: usize) -> bool {
        self.reported.insert(key)
    }

    /// Records a plain (not generated) declared name; duplicates among plain names are
    /// lowering's to report.
    fn declared(&mut self, id: &Ident, what: &'static str) {
        let s = id.to_string();
        if !self.names.contains_key(&s) {
            self.order.push(s.clone());
            self.names.insert(s, (what, id.span()));
        }
    }

    fn note_plain(&mut self, ds: &[Decl], what: &'static str) {
        for d in ds.iter().filter(|d| d.range.is_none()) {
            self.declared(&d.name, what);
        }
    }

    /// Records a generated name; `false` (after an error on `template`) if it collides with
    /// another declaration.
    fn generated(&mut self, name: &str, template: Span, what: &'static str, written: &str) -> bool {
        if let Some((prev, _)) = self.names.get(name) {
            self.diags.error(
                template,
                format!(
                    "{written} defines `{name}`, which is already declared as {prev}: rename \
                     the family or the other `{name}`, or change the range so they do not \
                     overlap"
                ),
            );
            return false;
        }
        self.order.push(name.to_string());
        self.names.insert(name.to_string(), (what, template));
        true
    }

    /// The members of one declaration list, families expanded. This one function serves
    /// every list (`params`, `states`, `inputs`, `unknowns`, and any list a model item adds).
    fn decl_list(&mut self, ds: Vec<Decl>, what: &'static str) -> Vec<Decl> {
        let mut out = Vec::with_capacity(ds.len());
        for d in ds {
            let Some(range) = d.range else {
                out.push(d);
                continue;
            };
            let Some((lo, hi)) = self.range(&range) else {
                self.broken.insert(d.name.to_string());
                self.incomplete = true;
                continue;
            };
            let base = d.name.to_string();
            let written = format!("`{base}[{}]`", range_text(lo, hi));
            for k in lo..=hi {
                let member = format!("{base}{k}");
                self.families.entry(base.clone()).or_default().push(k);
                if self.generated(&member, d.name.span(), what, &written) {
                    out.push(Decl {
                        doc: d.doc.clone(),
                        name: Ident::new(&member, d.name.span()),
                        range: None,
                    });
                }
            }
        }
        out
    }

    /// A `group`'s list: members of a family are states declared elsewhere, so nothing is
    /// declared here.
    fn group_list(&mut self, ds: Vec<Decl>) -> Vec<Decl> {
        let mut out = Vec::with_capacity(ds.len());
        for d in ds {
            let Some(range) = d.range else {
                out.push(d);
                continue;
            };
            let Some((lo, hi)) = self.range(&range) else {
                continue;
            };
            for k in lo..=hi {
                out.push(Decl {
                    doc: d.doc.clone(),
                    name: Ident::new(&format!("{}{k}", d.name), d.name.span()),
                    range: None,
                });
            }
        }
        out
    }

    /// Records the names the model-level `let`s and those in `for`s define (errors are
    /// reported later, when the statements are expanded).
    fn collect_let_names(&mut self, lets: &[Let], fors: &[(StmtPos, For)]) {
        let mut sink = Diagnostics::new();
        let saved = std::mem::replace(self.diags, std::mem::take(&mut sink));
        for l in lets.iter().filter(|l| l.index.is_some()) {
            self.note_let(l);
        }
        for (_, f) in fors {
            self.note_for(f);
        }
        *self.diags = saved;
        // Const values and errors found here went into the sink: find them again.
        self.const_vals.clear();
        self.reported.clear();
    }

    fn note_let(&mut self, l: &Let) {
        if let Some(name) = self.let_name(l) {
            let s = name.to_string();
            if let Some(k) = self.index_of(l) {
                self.families.entry(l.name.to_string()).or_default().push(k);
            }
            if !self.names.contains_key(&s) && self.let_names.insert(s.clone()) {
                self.order.push(s);
            }
        }
    }

    fn index_of(&mut self, l: &Let) -> Option<i64> {
        let e = l.index.as_deref()?;
        self.index(e).ok()
    }

    fn note_for(&mut self, f: &For) {
        let Some((lo, hi)) = self.range(&f.range) else {
            return;
        };
        for k in lo..=hi {
            self.scope.push((f.var.to_string(), k));
            for s in &f.body {
                match s {
                    Stmt::Let(l) => self.note_let(l),
                    Stmt::For(inner) => self.note_for(inner),
                    Stmt::Require(_) | Stmt::Equation(_) | Stmt::Energy(_) => {}
                }
            }
            self.scope.pop();
        }
    }

    /// The name a `let` defines: its own, or `name{index}`.
    fn let_name(&mut self, l: &Let) -> Option<Ident> {
        match l.index.as_deref() {
            None => Some(l.name.clone()),
            Some(e) => {
                let k = self.index(e).ok()?;
                Some(Ident::new(&format!("{}{k}", l.name), l.name.span()))
            }
        }
    }

    /// The model-level statements, expanded, each `for`'s in its place in the source order.
    fn top_level(
        &mut self,
        lets: Vec<Let>,
        requires: Vec<Require>,
        equations: Vec<Equation>,
        energies: Vec<Energy>,
        fors: Vec<(StmtPos, For)>,
    ) -> Statements {
        let mut out = Statements::default();
        let (mut lets, mut requires, mut equations, mut energies) = (
            lets.into_iter(),
            requires.into_iter(),
            equations.into_iter(),
            energies.into_iter(),
        );
        let mut taken = [0usize; 4];
        let all = StmtPos {
            lets: usize::MAX,
            requires: usize::MAX,
            equations: usize::MAX,
            energies: usize::MAX,
        };
        let fors = fors.into_iter().map(|(at, f)| (at, Some(f)));
        for (at, f) in fors.chain([(all, None)]) {
            let [tl, tr, te, tn] = &mut taken;
            self.top_level_until(&mut lets, tl, at.lets, &mut out, Stmt::Let);
            self.top_level_until(&mut requires, tr, at.requires, &mut out, Stmt::Require);
            self.top_level_until(&mut equations, te, at.equations, &mut out, Stmt::Equation);
            self.top_level_until(&mut energies, tn, at.energies, &mut out, Stmt::Energy);
            if let Some(f) = f {
                self.stmt(&Stmt::For(f), &mut out);
            }
        }
        out
    }

    /// Moves the model-level items of `items` into `out`, expanded, until `taken` (how many
    /// were moved so far) reaches `until`.
    fn top_level_until<T>(
        &mut self,
        items: &mut impl Iterator<Item = T>,
        taken: &mut usize,
        until: usize,
        out: &mut Statements,
        wrap: fn(T) -> Stmt,
    ) {
        while *taken < until {
            let Some(item) = items.next() else { break };
            self.stmt(&wrap(item), out);
            *taken += 1;
        }
    }

    /// Expands one statement into `out`.
    fn stmt(&mut self, s: &Stmt, out: &mut Statements) {
        match s {
            Stmt::Let(l) => {
                let Some(name) = self.let_name(l) else {
                    // The index is reported; its uses are placeholders already.
                    return;
                };
                if !self.scope.is_empty() && l.index.is_none() {
                    // Reported once, and defined once (by the first index), so its uses
                    // give no follow-on errors.
                    if !self.once(std::ptr::from_ref(l).addr()) {
                        return;
                    }
                    let var = &self.scope[self.scope.len() - 1].0;
                    self.diags.error(
                        l.name.span(),
                        format!(
                            "this `let {}` is inside `for {var}`, so it would be defined once \
                             per index: name it by the index, `let {}[{var}] = ...;`",
                            l.name, l.name
                        ),
                    );
                    let value = self.expr(&l.value);
                    out.lets.push(Let {
                        name,
                        index: None,
                        value,
                    });
                    return;
                }
                if l.index.is_some() && !self.let_defined(l, &name) {
                    return;
                }
                let value = self.expr(&l.value);
                out.lets.push(Let {
                    name,
                    index: None,
                    value,
                });
            }
            Stmt::Require(r) => {
                let cond = self.cond(&r.cond);
                out.requires.push(Require {
                    cond,
                    reason: r.reason.clone(),
                    span: r.span,
                });
            }
            Stmt::Equation(e) => {
                let lhs = self.expr(&e.lhs);
                let rhs = self.expr(&e.rhs);
                out.equations.push(Equation {
                    lhs,
                    rhs,
                    span: e.span,
                });
            }
            Stmt::Energy(e) => {
                let value = self.expr(&e.value);
                out.energies.push(Energy {
                    kind: e.kind,
                    value,
                    span: e.span,
                });
            }
            Stmt::For(f) => {
                let Some((lo, hi)) = self.range(&f.range) else {
                    // What the body would have generated is unknown: no counts are checked.
                    self.incomplete = true;
                    return;
                };
                self.check_var(&f.var);
                for k in lo..=hi {
                    self.scope.push((f.var.to_string(), k));
                    for s in &f.body {
                        self.stmt(s, out);
                    }
                    self.scope.pop();
                }
            }
        }
    }

    /// Records the name `name` that the indexed `let` `l` defines; `false` (after an error on
    /// its name) if it is declared otherwise or was defined before by the same `let`.
    fn let_defined(&mut self, l: &Let, name: &Ident) -> bool {
        let s = name.to_string();
        let written = format!("`let {}[...]`", l.name);
        if let Some((prev, _)) = self.names.get(&s) {
            self.diags.error(
                l.name.span(),
                format!(
                    "{written} defines `{s}`, which is already declared as {prev}: rename the                      `let` family or the other `{s}`"
                ),
            );
            return false;
        }
        if !self.lets_defined.insert(s.clone()) {
            self.diags.error(
                l.name.span(),
                format!(
                    "{written} defines `{s}` more than once (its index takes the same value                      twice, e.g. in an inner `for` whose index it does not use): index it by                      every loop variable it varies with"
                ),
            );
            return false;
        }
        true
    }

    /// A loop or summation variable must not hide a model-level name.
    fn check_var(&mut self, var: &Ident) {
        let s = var.to_string();
        if let Some((what, _)) = self.names.get(&s) {
            self.diags.error(
                var.span(),
                format!(
                    "the index `{s}` hides {what} `{s}`: give the index another name (`i`, \
                     `j`, `k`)"
                ),
            );
        }
    }

    fn fn_def(&mut self, f: FnDef) -> FnDef {
        self.local += 1;
        let body = self.block(&f.body);
        self.local -= 1;
        FnDef {
            name: f.name,
            args: f.args,
            body,
        }
    }

    fn block(&mut self, b: &Block) -> Block {
        self.local += 1;
        let lets = b
            .lets
            .iter()
            .filter_map(|l| {
                let name = self.let_name(l)?;
                let value = self.expr(&l.value);
                Some(Let {
                    name,
                    index: None,
                    value,
                })
            })
            .collect();
        let requires = b
            .requires
            .iter()
            .map(|r| Require {
                cond: self.cond(&r.cond),
                reason: r.reason.clone(),
                span: r.span,
            })
            .collect();
        let value = Box::new(self.expr(&b.value));
        self.local -= 1;
        Block {
            lets,
            requires,
            value,
        }
    }

    fn cond(&mut self, c: &Cond) -> Cond {
        Cond {
            lhs: self.expr(&c.lhs),
            op: c.op,
            rhs: self.expr(&c.rhs),
            text: self.cond_text(c),
        }
    }

    /// The condition's text with the loop variables' values (for the messages of `require`s
    /// repeated by a `for`).
    fn cond_text(&self, c: &Cond) -> String {
        if self.scope.is_empty() {
            return c.text.clone();
        }
        let vals: Vec<String> = self
            .scope
            .iter()
            .map(|(v, k)| format!("{v} = {k}"))
            .collect();
        format!("{} (with {})", c.text, vals.join(", "))
    }

    /// `e` with loop variables replaced by their values, `name[e]` by the identifier and
    /// `sum`s written out.
    fn expr(&mut self, e: &Expr) -> Expr {
        crate::grow(|| self.expr_inner(e))
    }

    fn expr_inner(&mut self, e: &Expr) -> Expr {
        let at = |kind| Expr {
            kind,
            span: e.span,
            end: e.end,
        };
        match &e.kind {
            ExprKind::Num(v) => at(ExprKind::Num(*v)),
            ExprKind::Error => at(ExprKind::Error),
            ExprKind::Ident(id) => match self.var(&id.to_string()) {
                Some(k) => at(ExprKind::Num(k as f64)),
                None => at(ExprKind::Ident(id.clone())),
            },
            ExprKind::Neg(a) => at(ExprKind::Neg(Box::new(self.expr(a)))),
            ExprKind::Bin(op, a, b) => {
                let a = self.expr(a);
                let b = self.expr(b);
                at(ExprKind::Bin(*op, Box::new(a), Box::new(b)))
            }
            ExprKind::Call(name, args) => {
                let args = args.iter().map(|a| self.expr(a)).collect();
                at(ExprKind::Call(name.clone(), args))
            }
            ExprKind::If(c, t, f) => {
                let c = self.cond(c);
                let t = self.block(t);
                let f = self.block(f);
                at(ExprKind::If(Box::new(c), t, f))
            }
            ExprKind::Index(name, idx) => match self.index(idx) {
                Ok(k) => self.member(name, k, e),
                Err(Reported) => at(ExprKind::Error),
            },
            ExprKind::Sum(sum) => {
                let Some((lo, hi)) = self.range(&sum.range) else {
                    return at(ExprKind::Error);
                };
                self.check_var(&sum.var);
                let mut acc: Option<Expr> = None;
                for k in lo..=hi {
                    self.scope.push((sum.var.to_string(), k));
                    let term = self.expr(&sum.body);
                    self.scope.pop();
                    acc = Some(match acc {
                        None => term,
                        Some(a) => Expr {
                            span: a.span,
                            end: term.end,
                            kind: ExprKind::Bin(BinOp::Add, Box::new(a), Box::new(term)),
                        },
                    });
                }
                match acc {
                    Some(mut s) => {
                        // One parenthesised term, like `(a1 + a2)` written out.
                        Expr {
                            kind: s.take_kind(),
                            span: e.span,
                            end: e.end,
                        }
                    }
                    None => at(ExprKind::Num(0.0)),
                }
            }
        }
    }

    /// `name[k]` in an expression: the identifier `name{k}`, if something of that name exists.
    fn member(&mut self, name: &Ident, k: i64, e: &Expr) -> Expr {
        let member = format!("{name}{k}");
        let at = |kind| Expr {
            kind,
            span: e.span,
            end: e.end,
        };
        if self.local > 0 || self.names.contains_key(&member) || self.let_names.contains(&member) {
            return at(ExprKind::Ident(Ident::new(&member, name.span())));
        }
        let base = name.to_string();
        if self.broken.contains(&base) || !self.once(std::ptr::from_ref(e).addr()) {
            return at(ExprKind::Error);
        }
        let msg = match self.families.get(&base) {
            Some(ks) => {
                let (lo, hi) = (ks.iter().min().copied(), ks.iter().max().copied());
                let range = match (lo, hi) {
                    (Some(lo), Some(hi)) => range_text(lo, hi),
                    _ => String::new(),
                };
                format!(
                    "`{base}[{k}]` is `{member}`, which is not declared: the family `{base}` \
                     has the indices {range}; correct the index or widen the family's range"
                )
            }
            None => {
                let hint = match did_you_mean(&member, self.order.iter().map(String::as_str))
                    .or_else(|| {
                        let fams: Vec<&str> = self.families.keys().map(String::as_str).collect();
                        let mut fams = fams;
                        fams.sort_unstable();
                        did_you_mean(&base, fams.into_iter()).map(|b| format!("{b}[{k}]"))
                    }) {
                    Some(best) => format!("did you mean `{best}`? "),
                    None => String::new(),
                };
                format!(
                    "`{base}[{k}]` is `{member}`, which is not declared: {hint}Declare a family \
                     `{base}[a..=b]` (or `let {base}[i] = ...;`), or use a declared name"
                )
            }
        };
        self.diags.error(e.span, msg);
        at(ExprKind::Error)
    }
}
