//! Checking and lowering: names resolved, `let`s substituted, user `fn`s inlined, `der()` taken
//! by the chain rule, each equation turned into a residual `lhs − rhs` in the expression graph.
//!
//! Every check reports on the user's token and the lowering goes on, so all errors of a model
//! come out in one build: undefined or duplicate names, `der()` of an input, nonlinear use of a
//! derivative or an unknown, wrong arity, unknown or recursive functions, a bad `speed`,
//! equation count, unused unknowns, `require`s that involve states, division by zero,
//! constants that are not finite numbers (`ln(0)`) and folds that overflow, duplicate function
//! arguments. Long sums are collected at once, and a function called again with the same
//! arguments is not inlined again, so the work stays near linear in the model's size.

use crate::ast::*;
use crate::diag::Diagnostics;
use crate::diff::Differentiator;
use crate::expr::{DepCache, ExprId, Func, Graph, Node, SymId};
use proc_macro2::{Ident, Span};
use std::collections::HashMap;

/// What a name declared at model level is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// `params`
    Param,
    /// `states`
    State,
    /// `inputs`
    Input,
    /// `unknowns`
    Unknown,
    /// `const`
    Const,
    /// `let`
    Let,
    /// `fn`
    Fn,
}

impl Role {
    fn noun(self) -> &'static str {
        match self {
            Role::Param => "a parameter",
            Role::State => "a state",
            Role::Input => "an input",
            Role::Unknown => "an unknown",
            Role::Const => "a const",
            Role::Let => "a `let`",
            Role::Fn => "a function",
        }
    }
}

/// A `require` condition on parameters, lowered.
#[derive(Clone, Debug)]
pub struct Requirement {
    /// Left side.
    pub lhs: ExprId,
    /// Operator.
    pub op: CmpOp,
    /// Right side.
    pub rhs: ExprId,
    /// The condition in terms of the model's parameters, e.g. `d1r_C <= 1`.
    pub text: String,
    /// Why, as written.
    pub reason: String,
    /// Index of the parameter it names (the first one in the condition).
    pub param: usize,
}

/// A checked model, lowered into the expression graph.
#[derive(Clone, Debug)]
pub struct Lowered {
    /// The syntax tree (names, docs, spans).
    pub def: ModelDef,
    /// Index of the speed parameter.
    pub speed: Option<usize>,
    /// The expression graph.
    pub graph: Graph,
    /// Symbols of the states, in order.
    pub states: Vec<SymId>,
    /// Symbols of `der(state)`, in state order.
    pub ders: Vec<SymId>,
    /// Symbols of the inputs.
    pub inputs: Vec<SymId>,
    /// Symbols of the parameters.
    pub params: Vec<SymId>,
    /// Symbols of the unknowns.
    pub unknowns: Vec<SymId>,
    /// Residual `lhs − rhs` of each equation, in source order.
    pub residuals: Vec<ExprId>,
    /// The `require` conditions (model level and instantiated from `fn`s), deduplicated.
    pub requires: Vec<Requirement>,
    /// State groups, by state index.
    pub groups: Vec<(String, Vec<usize>)>,
}

/// Checks `src` and lowers it; `None` if any error was recorded in `diags`.
pub fn lower(src: &ModelSource, diags: &mut Diagnostics) -> Option<Lowered> {
    let m = &src.model;
    let start = diags.count();
    // Identifier rules (reserved `_` prefix, ASCII, keywords, model name): crate::names.
    crate::names::check(src, diags);
    let mut g = Graph::new();
    let mut names: HashMap<String, (Role, Span)> = HashMap::new();
    // Declared names in declaration order, so "did you mean" picks deterministically.
    let mut order: Vec<String> = Vec::new();
    let mut declare = |id: &Ident, role: Role, diags: &mut Diagnostics| {
        let s = id.to_string();
        if let Some((prev, _)) = names.get(&s) {
            let msg = if *prev == role {
                format!(
                    "`{s}` is declared twice as {}: remove one of them",
                    role.noun()
                )
            } else {
                format!(
                    "`{s}` is declared twice: it is already {}, and here {}; give each a \
                     distinct name",
                    prev.noun(),
                    role.noun()
                )
            };
            diags.error(id.span(), msg);
        } else {
            order.push(s.clone());
            names.insert(s, (role, id.span()));
        }
    };
    for d in &m.params {
        declare(&d.name, Role::Param, diags);
    }
    for d in &m.states {
        declare(&d.name, Role::State, diags);
    }
    for d in &m.inputs {
        declare(&d.name, Role::Input, diags);
    }
    for d in &m.unknowns {
        declare(&d.name, Role::Unknown, diags);
    }
    for (id, _) in &m.consts {
        declare(id, Role::Const, diags);
    }
    for l in &m.lets {
        declare(&l.name, Role::Let, diags);
    }
    let mut fns: HashMap<String, &FnDef> = HashMap::new();
    let mut fn_names: Vec<String> = Vec::new();
    for f in src.fns.iter().chain(&m.fns) {
        if Func::from_name(&f.name.to_string()).is_some()
            || BUILTINS.contains(&f.name.to_string().as_str())
        {
            diags.error(
                f.name.span(),
                format!(
                    "`{}` is a built-in function and cannot be redefined: give your function \
                     another name",
                    f.name
                ),
            );
            continue;
        }
        declare(&f.name, Role::Fn, diags);
        for (i, a) in f.args.iter().enumerate() {
            if f.args[..i].iter().any(|b| b == a) {
                diags.error(
                    a.span(),
                    format!(
                        "`{a}` is the name of two arguments of `{}`: give each argument a \
                         distinct name",
                        f.name
                    ),
                );
            }
        }
        if let std::collections::hash_map::Entry::Vacant(e) = fns.entry(f.name.to_string()) {
            fn_names.push(f.name.to_string());
            e.insert(f);
        }
    }
    let all_names = order;

    // Symbols, in a fixed order: parameters, states, derivatives, inputs, unknowns.
    let params: Vec<SymId> = m
        .params
        .iter()
        .map(|d| g.sym_id(&d.name.to_string()))
        .collect();
    let states: Vec<SymId> = m
        .states
        .iter()
        .map(|d| g.sym_id(&d.name.to_string()))
        .collect();
    let ders: Vec<SymId> = m
        .states
        .iter()
        .map(|d| g.sym_id(&format!("der({})", d.name)))
        .collect();
    let inputs: Vec<SymId> = m
        .inputs
        .iter()
        .map(|d| g.sym_id(&d.name.to_string()))
        .collect();
    let unknowns: Vec<SymId> = m
        .unknowns
        .iter()
        .map(|d| g.sym_id(&d.name.to_string()))
        .collect();

    let speed = match &m.speed {
        None => None,
        Some(id) => {
            let s = id.to_string();
            match m.params.iter().position(|d| d.name == s) {
                Some(i) => Some(i),
                None => {
                    let msg = match names.get(&s) {
                        Some((role, _)) => format!(
                            "`speed {s};` names {} `{s}`, but the speed must be one of the \
                             `params` (the analysis sweeps it): move `{s}` to `params {{ ... }}` \
                             or name the speed parameter here",
                            role.noun()
                        ),
                        None => {
                            let params = m.params.iter().map(|d| d.name.to_string());
                            let params: Vec<String> = params.collect();
                            let hint = match did_you_mean(&s, params.iter().map(String::as_str)) {
                                Some(best) => format!("did you mean `{best}`? Otherwise "),
                                None => String::new(),
                            };
                            format!(
                                "`speed {s};` names `{s}`, which is not declared: {hint}add \
                                 `{s}` to `params {{ ... }}` (the speed must be a parameter)"
                            )
                        }
                    };
                    diags.error(id.span(), msg);
                    None
                }
            }
        }
    };

    let mut globals: HashMap<String, Global> = HashMap::new();
    for (i, d) in m.params.iter().enumerate() {
        globals.insert(d.name.to_string(), Global::Sym(params[i]));
    }
    for (i, d) in m.states.iter().enumerate() {
        globals.insert(d.name.to_string(), Global::Sym(states[i]));
    }
    for (i, d) in m.inputs.iter().enumerate() {
        globals.insert(d.name.to_string(), Global::Input(inputs[i]));
    }
    for (i, d) in m.unknowns.iter().enumerate() {
        globals.insert(d.name.to_string(), Global::Sym(unknowns[i]));
    }
    for (i, l) in m.lets.iter().enumerate() {
        globals.insert(l.name.to_string(), Global::Let(i));
    }
    for (i, (id, _)) in m.consts.iter().enumerate() {
        globals.insert(id.to_string(), Global::Const(i));
    }

    let z_syms: Vec<SymId> = ders.iter().chain(&unknowns).copied().collect();
    let mut lw = Lower {
        g,
        diags,
        m,
        globals,
        fns,
        fn_stack: Vec::new(),
        scopes: Vec::new(),
        let_vals: vec![LetState::Todo; m.lets.len()],
        const_vals: vec![LetState::Todo; m.consts.len()],
        states: states.clone(),
        ders: ders.clone(),
        inputs: inputs.clone(),
        params: params.clone(),
        z_syms: z_syms.clone(),
        zdep: None,
        xdep: None,
        udep: None,
        anysym: DepCache::any_symbol(),
        inlined: HashMap::new(),
        requires: Vec::new(),
        all_names,
        suggested: HashMap::new(),
        fn_names,
        call_sites: Vec::new(),
        reported: Vec::new(),
        called: Vec::new(),
        checking_uncalled: false,
        let_stack: Vec::new(),
    };
    lw.refresh_deps();

    let mut residuals = Vec::new();
    // Whether some equation did not parse or lower: then checks over all equations (does an
    // unknown appear?) are skipped rather than guessed.
    let mut incomplete = false;
    for eq in &m.equations {
        let l = lw.expr(&eq.lhs);
        let r = lw.expr(&eq.rhs);
        match (l, r) {
            (Some(l), Some(r)) => residuals.push(lw.g.sub(l, r)),
            _ => incomplete = true,
        }
    }
    for r in &m.requires {
        lw.require(r);
    }
    // Lower every let and const, so errors in unused ones are reported too.
    for i in 0..m.lets.len() {
        lw.let_value(i, m.lets[i].name.span());
    }
    for i in 0..m.consts.len() {
        lw.const_value(i, m.consts[i].0.span());
    }
    // Likewise check the functions no equation calls, then forget what that added.
    lw.check_uncalled_fns();

    let n_eq = m.equations.len();
    // Distinct names, so a name declared twice (already an error) does not also skew the count.
    let distinct = |ds: &[Decl]| {
        let mut v: Vec<String> = ds.iter().map(|d| d.name.to_string()).collect();
        v.sort();
        v.dedup();
        v.len()
    };
    let (n_states, n_unknowns) = (distinct(&m.states), distinct(&m.unknowns));
    let n_need = n_states + n_unknowns;
    if n_eq != n_need {
        lw.diags.error(
            m.name.span(),
            format!(
                "model `{}` has {} equation{} but needs {}: one per state ({} state{}) plus one per \
                 unknown ({} unknown{}); {}",
                m.name,
                n_eq,
                plural(n_eq),
                n_need,
                n_states,
                plural(n_states),
                n_unknowns,
                plural(n_unknowns),
                if n_eq < n_need {
                    match n_need - n_eq {
                        1 => "add the missing equation".to_string(),
                        k => format!("add the {k} missing equations"),
                    }
                } else {
                    match n_eq - n_need {
                        1 => "remove the extra equation, or declare the state or unknown it \
                              determines"
                            .to_string(),
                        k => format!(
                            "remove the {k} extra equations, or declare the states or unknowns \
                             they determine"
                        ),
                    }
                }
            ),
        );
    }
    if m.states.is_empty() {
        lw.diags.error(
            m.name.span(),
            "the model declares no states: add `states { ... }`",
        );
    }
    // Every unknown must appear (known only when every equation lowered).
    for (i, d) in m.unknowns.iter().enumerate().filter(|_| !incomplete) {
        let s = unknowns[i];
        let mut dep = DepCache::new(&lw.g, |t| t == s);
        if !residuals.iter().any(|&r| dep.depends(&lw.g, r)) {
            lw.diags.error(
                d.name.span(),
                format!(
                    "unknown `{}` appears in no equation, so nothing determines it: use it \
                     (linearly) in the equations it enters, or remove it from `unknowns`",
                    d.name
                ),
            );
        }
    }

    let requires = lw.requires;
    let g = lw.g;
    let groups = m
        .groups
        .iter()
        .filter_map(|(name, sts)| {
            let mut idx = Vec::new();
            for s in sts {
                match m.states.iter().position(|d| d.name == *s) {
                    Some(i) => idx.push(i),
                    None => {
                        let what = match names.get(&s.to_string()) {
                            Some((role, _)) => format!("{}, not a state", role.noun()),
                            None => "not declared".to_string(),
                        };
                        diags.error(
                            s.span(),
                            format!(
                                "group `{name}` lists `{s}`, which is {what}: a group lists \
                                 states only"
                            ),
                        );
                        return None;
                    }
                }
            }
            Some((name.to_string(), idx))
        })
        .collect();
    if diags.count() > start {
        return None;
    }
    Some(Lowered {
        def: m.clone(),
        speed,
        graph: g,
        states,
        ders,
        inputs,
        params,
        unknowns,
        residuals,
        requires,
        groups,
    })
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// Sums of at most this many terms are added up pairwise, as written; longer ones at once.
const PAIRWISE_SUM_TERMS: usize = 32;

/// Names the DSL reserves for built-ins.
const BUILTINS: &[&str] = &["der", "sqrt"];

pub use crate::names::is_rust_keyword;

#[derive(Clone, Copy)]
enum Global {
    Sym(SymId),
    Input(SymId),
    Let(usize),
    Const(usize),
}

#[derive(Clone, Copy, PartialEq)]
enum LetState {
    Todo,
    InProgress,
    Done(Option<ExprId>),
}

struct Lower<'a, 'd> {
    g: Graph,
    diags: &'d mut Diagnostics,
    m: &'a ModelDef,
    globals: HashMap<String, Global>,
    fns: HashMap<String, &'a FnDef>,
    fn_stack: Vec<String>,
    scopes: Vec<HashMap<String, ExprId>>,
    let_vals: Vec<LetState>,
    const_vals: Vec<LetState>,
    states: Vec<SymId>,
    ders: Vec<SymId>,
    inputs: Vec<SymId>,
    params: Vec<SymId>,
    z_syms: Vec<SymId>,
    zdep: Option<DepCache>,
    xdep: Option<DepCache>,
    udep: Option<DepCache>,
    /// Which nodes depend on any symbol (the others are constants).
    anysym: DepCache,
    /// Inlined calls: (function, argument values, outermost call site) → value, so a
    /// function called again with the same arguments is not inlined again (a chain of
    /// functions that each call the previous one twice stays linear, not exponential).
    inlined: HashMap<(String, Vec<ExprId>, SpanKey), Option<ExprId>>,
    requires: Vec<Requirement>,
    /// Declared names, in declaration order (for "did you mean").
    all_names: Vec<String>,
    /// User functions, in declaration order (for "did you mean").
    fn_names: Vec<String>,
    /// "Did you mean" of an undefined name outside any function or block (whose candidates are
    /// the same every time): a name used undefined in each of thousands of `let`s is compared
    /// with the declared names once, not once per use.
    suggested: HashMap<String, Option<String>>,
    /// The name token of each user-function call being inlined, outermost first.
    call_sites: Vec<Span>,
    /// Diagnostics already recorded, by place and text: a function inlined at several calls
    /// reports an error in its body once.
    reported: Vec<(SpanKey, String)>,
    /// User functions inlined at least once.
    called: Vec<String>,
    /// Whether an uncalled function's body is being checked (its `require`s are skipped).
    checking_uncalled: bool,
    /// The model-level `let`s being lowered, outermost first (for cycle messages).
    let_stack: Vec<usize>,
}

/// Where a span is, comparable (`Span` itself is not).
type SpanKey = (usize, usize, usize, usize);

fn span_key(s: Span) -> SpanKey {
    let (a, b) = (s.start(), s.end());
    (a.line, a.column, b.line, b.column)
}

impl Lower<'_, '_> {
    /// Records an error, once per place and text.
    fn err(&mut self, span: Span, message: impl Into<String>) {
        self.err_range(span, span, message);
    }

    /// Records an error underlining `span` to `end`, once per place and text.
    fn err_range(&mut self, span: Span, end: Span, message: impl Into<String>) {
        let message = message.into();
        let key = (span_key(span), message);
        if !self.reported.contains(&key) {
            self.diags.error_range(span, end, key.1.clone());
            self.reported.push(key);
        }
    }

    fn refresh_deps(&mut self) {
        let z = self.z_syms.clone();
        self.zdep = Some(DepCache::new(&self.g, move |s| z.contains(&s)));
        let mut xs = self.states.clone();
        xs.extend(&self.ders);
        xs.extend(&self.z_syms);
        self.xdep = Some(DepCache::new(&self.g, move |s| xs.contains(&s)));
        let u = self.inputs.clone();
        self.udep = Some(DepCache::new(&self.g, move |s| u.contains(&s)));
        self.anysym = DepCache::any_symbol();
        self.inlined.clear();
    }

    fn z(&mut self, e: ExprId) -> bool {
        self.zdep.as_mut().expect("deps").depends(&self.g, e)
    }

    fn x(&mut self, e: ExprId) -> bool {
        self.xdep.as_mut().expect("deps").depends(&self.g, e)
    }

    fn u(&mut self, e: ExprId) -> bool {
        self.udep.as_mut().expect("deps").depends(&self.g, e)
    }

    /// The first derivative/unknown symbol `e` depends on, by name, for messages.
    fn z_name(&self, e: ExprId) -> String {
        self.first_sym_in(e, &self.z_syms)
            .unwrap_or_else(|| "a derivative".to_string())
    }

    /// The first (depth-first, left to right) of `syms` that `e` depends on, by name.
    fn first_sym_in(&self, e: ExprId, syms: &[SymId]) -> Option<String> {
        let mut stack = vec![e];
        let mut seen = std::collections::HashSet::new();
        while let Some(i) = stack.pop() {
            if !seen.insert(i) {
                continue;
            }
            if let Node::Sym(s) = self.g.node(i)
                && syms.contains(s)
            {
                return Some(self.g.sym_name(*s).to_string());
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
    fn nonlinear(&mut self, (span, end): (Span, Span), e: ExprId, how: &str) {
        let name = self.z_name(e);
        let kind = if name.starts_with("der(") {
            "the derivatives of the states"
        } else {
            "the unknowns"
        };
        let (span, end, inlined) = match self.call_sites.first() {
            Some(&call) => (
                call,
                call,
                format!(" in the body of `{}`, called", self.fn_stack.join("` → `")),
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

    fn expr(&mut self, e: &Expr) -> Option<ExprId> {
        let v = crate::grow(|| self.expr_node(e))?;
        self.check_finite(e, v)
    }

    /// `v`, the value of `e`, unless it is a constant that is not a finite number (`ln(0)`,
    /// `1 / 0`, `sqrt(-1)`, `2^2^2^2^2`) or folding its numbers overflowed (`(1e200 * a)^2`):
    /// then an error on `e`, the innermost expression where it happens.
    fn check_finite(&mut self, e: &Expr, v: ExprId) -> Option<ExprId> {
        let overflow = self.g.take_overflow();
        if self.g.as_num(v).is_none() && !self.anysym.depends(&self.g, v) {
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
    fn sum(&mut self, e: &Expr) -> Option<ExprId> {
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
    fn product(&mut self, e: &Expr) -> Option<ExprId> {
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

    fn expr_node(&mut self, e: &Expr) -> Option<ExprId> {
        match &e.kind {
            // A placeholder for what did not parse (already reported): no value.
            ExprKind::Num(_) if crate::parse::is_placeholder(e) => None,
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
        }
    }

    /// The switching function `c` of a condition (true where `c > 0`) and whether `c = 0`
    /// counts as true.
    fn cond(&mut self, c: &Cond) -> Option<(ExprId, bool)> {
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

    fn block(&mut self, b: &Block) -> Option<ExprId> {
        self.scopes.push(HashMap::new());
        let mut ok = true;
        for l in &b.lets {
            match self.expr(&l.value) {
                Some(v) => {
                    self.scopes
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
        self.scopes.pop();
        if ok { v } else { None }
    }

    /// Lowers the body of every user function that no equation, `let` or `require` called,
    /// with its arguments as fresh symbols, so its errors (undefined names, recursion, ...) are
    /// reported like those of used code; the graph is then restored, so nothing of it remains.
    fn check_uncalled_fns(&mut self) {
        let saved = self.g.clone();
        self.checking_uncalled = true;
        for name in self.fn_names.clone() {
            if self.called.contains(&name) {
                continue;
            }
            let f = self.fns[&name];
            let mut scope = HashMap::new();
            for a in &f.args {
                let sym = self.g.sym_id(&format!("{name}({a})"));
                scope.insert(a.to_string(), self.g.sym(sym));
            }
            let outer = std::mem::replace(&mut self.scopes, vec![scope]);
            self.fn_stack.push(name.clone());
            let _ = self.block(&f.body);
            self.fn_stack.pop();
            self.scopes = outer;
        }
        self.checking_uncalled = false;
        self.g = saved;
        self.refresh_deps();
    }

    fn require(&mut self, r: &Require) {
        if self.checking_uncalled {
            return;
        }
        let l = self.expr(&r.cond.lhs);
        let rr = self.expr(&r.cond.rhs);
        let (Some(l), Some(rr)) = (l, rr) else {
            return;
        };
        if self.x(l) || self.x(rr) || self.u(l) || self.u(rr) {
            let mut syms = self.states.clone();
            syms.extend(&self.z_syms);
            syms.extend(&self.inputs);
            let both = self.g.sub(l, rr);
            let named = self.first_sym_in(both, &syms);
            let what = match named.clone() {
                Some(s) if s.starts_with("der(") => format!("the derivative `{s}`"),
                Some(s) if self.states.iter().any(|&t| self.g.sym_name(t) == s) => {
                    format!("the state `{s}`")
                }
                Some(s) if self.inputs.iter().any(|&t| self.g.sym_name(t) == s) => {
                    format!("the input `{s}`")
                }
                Some(s) => format!("the unknown `{s}`"),
                None => "a state, input or unknown".to_string(),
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

    fn first_param(&self, e: ExprId) -> Option<usize> {
        // Depth-first, left to right, so the first parameter as displayed is named.
        let name = self.first_sym_in(e, &self.params)?;
        self.params.iter().position(|&p| self.g.sym_name(p) == name)
    }

    fn ident(&mut self, id: &Ident) -> Option<ExprId> {
        let s = id.to_string();
        for scope in self.scopes.iter().rev() {
            if let Some(&v) = scope.get(&s) {
                return Some(v);
            }
        }
        match self.globals.get(&s).copied() {
            Some(Global::Sym(sym)) | Some(Global::Input(sym)) => Some(self.g.sym(sym)),
            Some(Global::Let(i)) => self.let_value(i, id.span()),
            Some(Global::Const(i)) => self.const_value(i, id.span()),
            None => {
                if self.fns.contains_key(&s) || Func::from_name(&s).is_some() || s == "sqrt" {
                    self.err(
                        id.span(),
                        format!("`{s}` is a function, not a value: call it as `{s}(...)`"),
                    );
                    return None;
                }
                let best = if self.scopes.iter().all(|sc| sc.is_empty()) {
                    let names = &self.all_names;
                    self.suggested
                        .entry(s.clone())
                        .or_insert_with(|| did_you_mean(&s, names.iter().map(String::as_str)))
                        .clone()
                } else {
                    // Local names (function arguments, block `let`s) first, sorted for
                    // determinism.
                    let mut cands: Vec<&str> = Vec::new();
                    for sc in self.scopes.iter().rev() {
                        let mut local: Vec<&str> = sc.keys().map(String::as_str).collect();
                        local.sort();
                        cands.extend(local);
                    }
                    cands.extend(self.all_names.iter().map(String::as_str));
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

    fn let_value(&mut self, i: usize, use_span: Span) -> Option<ExprId> {
        match self.let_vals[i] {
            LetState::Done(v) => v,
            LetState::InProgress => {
                let first = self.let_stack.iter().position(|&j| j == i).unwrap_or(0);
                let mut chain: Vec<String> = self.let_stack[first..]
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
                self.let_vals[i] = LetState::Done(None);
                None
            }
            LetState::Todo => {
                self.let_vals[i] = LetState::InProgress;
                // A model-level let sees no function-local names.
                let saved = std::mem::take(&mut self.scopes);
                let m = self.m;
                self.let_stack.push(i);
                let v = self.expr(&m.lets[i].value);
                self.let_stack.pop();
                self.scopes = saved;
                if self.let_vals[i] == LetState::InProgress {
                    self.let_vals[i] = LetState::Done(v);
                }
                v
            }
        }
    }

    fn const_value(&mut self, i: usize, use_span: Span) -> Option<ExprId> {
        match self.const_vals[i] {
            LetState::Done(v) => v,
            LetState::InProgress => {
                self.err(use_span, "this `const` is defined in terms of itself");
                None
            }
            LetState::Todo => {
                self.const_vals[i] = LetState::InProgress;
                let saved = std::mem::take(&mut self.scopes);
                let m = self.m;
                let (id, e) = &m.consts[i];
                let v = self.expr(e);
                self.scopes = saved;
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
                self.const_vals[i] = LetState::Done(v);
                v
            }
        }
    }

    fn call(&mut self, name: &Ident, args: &[Expr], span: Span, end: Span) -> Option<ExprId> {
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
        let Some(f) = self.fns.get(&s).copied() else {
            let builtins = [
                "sin", "cos", "tan", "atan", "exp", "ln", "sqrt", "abs", "sign", "der",
            ];
            let cands = builtins
                .into_iter()
                .chain(self.fn_names.iter().map(String::as_str));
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
        if let Some(first) = self.fn_stack.iter().position(|f| *f == s) {
            let chain = self.fn_stack[first..].join(" → ");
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
            span_key(self.call_sites.first().copied().unwrap_or(name.span())),
        );
        if let Some(&v) = self.inlined.get(&key) {
            return v;
        }
        let mut scope = HashMap::new();
        for (a, v) in f.args.iter().zip(vals) {
            scope.insert(a.to_string(), v);
        }
        // A function body sees its arguments and the model's names, not the caller's locals.
        let saved = std::mem::replace(&mut self.scopes, vec![scope]);
        if !self.called.contains(&s) {
            self.called.push(s.clone());
        }
        self.fn_stack.push(s);
        self.call_sites.push(name.span());
        let v = self.block(&f.body);
        self.call_sites.pop();
        self.fn_stack.pop();
        self.scopes = saved;
        self.inlined.insert(key, v);
        v
    }

    fn der(&mut self, arg: &Expr, span: Span) -> Option<ExprId> {
        let e = self.expr(arg)?;
        if self.u(e) {
            let mut name = String::new();
            for &s in &self.inputs {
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
            let msg = if name.starts_with("der(") {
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
        let mut terms = Vec::new();
        for i in 0..self.states.len() {
            let mut d = Differentiator::new(self.states[i]);
            let de = d.diff(&mut self.g, e);
            if !self.g.is_num(de, 0.0) {
                let ds = self.g.sym(self.ders[i]);
                terms.push(self.g.mul(&[de, ds]));
            }
        }
        let _ = span;
        Some(self.g.add(&terms))
    }
}

/// The span of the first use of the name `name` in `e` (not looking into `let`s or `fn`s).
fn find_ident(e: &Expr, name: &str) -> Option<Span> {
    crate::grow(|| find_ident_in(e, name))
}

fn find_ident_in(e: &Expr, name: &str) -> Option<Span> {
    match &e.kind {
        ExprKind::Ident(id) if id == name => Some(id.span()),
        ExprKind::Num(_) | ExprKind::Ident(_) => None,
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
