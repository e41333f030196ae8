//! The one walk over the expressions of a derived system, shared by the Rust emitter
//! ([`crate::emit`]) and the C emitter ([`crate::emit_c`]): common subexpressions bound once
//! ([`crate::cse`]), sums and products taken apart into terms and factors in one fixed order,
//! negative powers moved to a denominator. Only the spelling differs between the targets: it
//! is the [`Syntax`] trait, so the two emitters evaluate the same operations in the same
//! order by construction. (A syntax with blocks, Rust, writes the bindings used only in branches
//! of a conditional inside those branches, [`Syntax::scoped`]: it runs fewer of them, never
//! others.)
//! The same walk also emits the staged bodies of a prepared model ([`body_staged`]).

use crate::cse::{self, Plan};
use crate::expr::{ExprId, Func, Graph, Node, SymId};
use std::collections::{BTreeSet, HashMap};

/// The nodes of `roots` that depend on the parameters only (`is_param` of every symbol they
/// read) and are worth computing once per parameter set: the largest such subexpressions, not
/// numbers, symbols or negated symbols, in increasing id. A negative power that `key` (the
/// plan of the unstaged body) does not bind is written as a denominator of its product, not as
/// a value, so it is not one of them (its base may be).
pub(crate) fn parameter_only(
    g: &Graph,
    roots: &[ExprId],
    key: &Plan,
    is_param: &dyn Fn(SymId) -> bool,
) -> Vec<ExprId> {
    let Some(max) = roots.iter().max() else {
        return Vec::new();
    };
    let len = max.index() + 1;
    // Children have smaller ids than their parents (hash-consing interns bottom-up).
    let mut pure = vec![false; len];
    for i in 0..len {
        let id = ExprId::from_index(i);
        pure[i] = match g.node(id) {
            Node::Num(_) => true,
            Node::Sym(s) => is_param(*s),
            _ => g.children(id).iter().all(|c| pure[c.index()]),
        };
    }
    let leaf = |id: ExprId| match g.node(id) {
        Node::Num(_) | Node::Sym(_) => true,
        Node::Mul(fs) => {
            fs.len() == 2 && g.is_num(fs[0], -1.0) && matches!(g.node(fs[1]), Node::Sym(_))
        }
        _ => false,
    };
    let denominator = |id: ExprId| {
        matches!(g.node(id), Node::Pow(_, e) if g.as_num(*e).is_some_and(|k| k < 0.0))
            && !key.is_bound(id)
    };
    let mut seen = vec![false; len];
    let mut stack: Vec<ExprId> = roots.to_vec();
    let mut out = Vec::new();
    while let Some(id) = stack.pop() {
        if std::mem::replace(&mut seen[id.index()], true) {
            continue;
        }
        if pure[id.index()] && !leaf(id) && !denominator(id) {
            out.push(id);
            continue;
        }
        stack.extend(g.children(id).iter().copied());
    }
    out.sort();
    out
}

/// Precedence of an emitted expression, for minimal parentheses (the same ladder in Rust and
/// in C).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Prec {
    /// A conditional (`if` in Rust, `?:` in C): parenthesised whenever it is an operand.
    Cond,
    /// `a + b`
    Sum,
    /// `a * b`
    Product,
    /// `-a`
    Unary,
    /// names, literals, calls
    Atom,
}

/// An emitted expression and how tightly it binds.
#[derive(Clone, Debug)]
pub(crate) struct Code<T> {
    /// The expression in the target syntax.
    pub text: T,
    /// Its precedence.
    pub prec: Prec,
}

/// The value a switch takes where its condition is zero.
pub(crate) enum AtZero<T> {
    /// The positive branch (`c >= 0`).
    Pos,
    /// The negative branch (`c > 0`, else the negative one).
    Neg,
    /// A value of its own.
    Own(T),
}

/// How one target spells the operations of the walk.
pub(crate) trait Syntax {
    /// An expression's text.
    type Text: Clone + Default;
    /// A statement (a binding of a temporary).
    type Stmt;
    /// A number literal (a negative one with a leading minus).
    fn num(&mut self, v: f64) -> Self::Text;
    /// The local name of symbol `s`.
    fn sym(&mut self, s: SymId) -> Self::Text;
    /// `c`, parenthesised if it binds looser than `min`.
    fn wrap(&self, c: Code<Self::Text>, min: Prec) -> Self::Text;
    /// `first ± t₁ ± t₂ …`, each of `rest` `(negated, term)`.
    fn sum(&mut self, first: Self::Text, rest: Vec<(bool, Self::Text)>) -> Self::Text;
    /// `n₁ * n₂ …`, divided by the product of `den` when it is not empty (parenthesised when it
    /// has more than one factor).
    fn product(&mut self, num: Vec<Self::Text>, den: Vec<Self::Text>) -> Self::Text;
    /// The negation of a product.
    fn negate_product(&mut self, t: Self::Text) -> Self::Text;
    /// `base` to the integer power `k` (`|k| ≤ i32::MAX`).
    fn powi(&mut self, base: Code<Self::Text>, k: f64) -> Self::Text;
    /// The square root of `base`.
    fn sqrt(&mut self, base: Code<Self::Text>) -> Self::Text;
    /// `base` to the power `exponent`.
    fn powf(&mut self, base: Code<Self::Text>, exponent: Self::Text) -> Self::Text;
    /// `f(arg)`.
    fn call(&mut self, f: Func, arg: Code<Self::Text>) -> Self::Text;
    /// `pos` where `c > 0`, `neg` where `c < 0`, `zero` at zero.
    fn switch(
        &mut self,
        c: Code<Self::Text>,
        pos: Code<Self::Text>,
        neg: Code<Self::Text>,
        zero: AtZero<Code<Self::Text>>,
    ) -> Self::Text;
    /// Binds `value` to a new temporary: its name and the statements to write (in order).
    fn bind(&mut self, value: Self::Text) -> (Self::Text, Vec<Self::Stmt>);
    /// Statements still to write after the roots (partial results the roots need).
    fn finish(&mut self) -> Vec<Self::Stmt>;
    /// Whether a branch of a conditional may hold statements ([`Syntax::block`]): then every
    /// binding whose uses all lie in branches of a conditional is written in those branches
    /// ([`scopes`]), and evaluated only when one of them is taken. `false` (the default): every
    /// binding comes first.
    fn scoped(&self) -> bool {
        false
    }
    /// A branch of a conditional that first runs `stmts` (only called when
    /// [`Syntax::scoped`]).
    fn block(&mut self, stmts: Vec<Self::Stmt>, value: Self::Text) -> Self::Text {
        debug_assert!(stmts.is_empty(), "a syntax without blocks");
        value
    }
    /// Puts back statements taken with [`Syntax::finish`] (partial results of the expression
    /// a branch interrupted).
    fn resume(&mut self, pending: Vec<Self::Stmt>) {
        debug_assert!(pending.is_empty(), "a syntax without blocks");
    }
}

/// A branch of a conditional: the switch node and which branch (0 positive, 1 negative,
/// 2 its own zero value).
type Branch = (ExprId, u8);

/// Where each bound node of `plan` that lies inside a branch is written: its branch scopes.
/// A node's uses each lie in a scope (the list of the switch branches around it, where a use
/// in a branch slot of a switch — the zero slot counted as the branch it equals — is in the
/// switch's scope plus that branch); it is written once, in the longest common prefix of those
/// scopes, unless the uses below that prefix all lie in different branches of one switch: then
/// it is written in each of those branches (placed again, recursively, within each). Branches
/// of one switch exclude each other, so such a node is still evaluated at most once per
/// evaluation, and only when a branch that needs it is taken (the ESTM's `∂R/∂x` uses a
/// damper side in its switch's `> 0` branch and in its zero branch, the mean of the one-sided
/// derivatives). A node that would be written in more than [`MAX_COPIES`] branches is written
/// once, in the common prefix. Nodes with `given` values have no uses of their own children.
fn scopes(
    g: &Graph,
    roots: &[ExprId],
    plan: &Plan,
    given: &dyn Fn(ExprId) -> bool,
) -> HashMap<ExprId, Vec<Vec<Branch>>> {
    let Some(max) = roots.iter().max() else {
        return HashMap::new();
    };
    let len = max.index() + 1;
    // The scopes of each node's uses (deduplicated), then, once its parents are done (they
    // have larger ids), where it is written.
    let mut uses: Vec<Vec<Vec<Branch>>> = vec![Vec::new(); len];
    fn add(slot: &mut Vec<Vec<Branch>>, t: Vec<Branch>) {
        if !slot.contains(&t) {
            slot.push(t);
        }
    }
    for &r in roots {
        add(&mut uses[r.index()], Vec::new());
    }
    let mut placed: HashMap<ExprId, Vec<Vec<Branch>>> = HashMap::new();
    for i in (0..len).rev() {
        if uses[i].is_empty() {
            continue;
        }
        let id = ExprId::from_index(i);
        let here = if plan.is_bound(id) {
            let mut here = placement(&uses[i]);
            // Copies within copies multiply (a chain of switches each using its child in two
            // branches, as the derivative of nested `if`s does at their zero branches, would
            // be written 2^depth times): past a few, the node is written once, in the common
            // prefix.
            if here.len() > MAX_COPIES {
                here = vec![common_prefix(&uses[i])];
            }
            here
        } else {
            // Written inline, inside each use.
            std::mem::take(&mut uses[i])
        };
        if !given(id) {
            for s in &here {
                let inner = |b: u8| {
                    let mut t = s.clone();
                    t.push((id, b));
                    t
                };
                match g.node(id) {
                    Node::Switch { c, pos, zero, neg } => {
                        add(&mut uses[c.index()], s.clone());
                        add(&mut uses[pos.index()], inner(0));
                        add(&mut uses[neg.index()], inner(1));
                        let z = if zero == pos {
                            0
                        } else if zero == neg {
                            1
                        } else {
                            2
                        };
                        add(&mut uses[zero.index()], inner(z));
                    }
                    _ => {
                        for c in g.children(id) {
                            add(&mut uses[c.index()], s.clone());
                        }
                    }
                }
            }
        }
        if plan.is_bound(id) && here.iter().any(|s| !s.is_empty()) {
            placed.insert(id, here);
        }
    }
    placed
}

/// The most copies of one binding [`scopes`] writes in the branches of switches.
const MAX_COPIES: usize = 8;

/// The longest common prefix of the scopes `uses` (not empty).
fn common_prefix(uses: &[Vec<Branch>]) -> Vec<Branch> {
    uses[1..].iter().fold(uses[0].clone(), |p, t| {
        p.iter()
            .zip(t)
            .take_while(|(a, b)| a == b)
            .map(|(a, _)| *a)
            .collect()
    })
}

/// Where a bound node with uses in the scopes `uses` is written (see [`scopes`]).
fn placement(uses: &[Vec<Branch>]) -> Vec<Vec<Branch>> {
    let prefix = common_prefix(uses);
    let k = prefix.len();
    // Below the prefix: the branch of the next switch each use lies in (`None`: a use at the
    // prefix itself, e.g. in the switch's condition or outside any branch).
    let next: Vec<Option<Branch>> = uses.iter().map(|t| t.get(k).copied()).collect();
    let one_switch = next
        .iter()
        .all(|b| matches!((b, next[0]), (Some((sw, _)), Some((sw0, _))) if *sw == sw0));
    if !one_switch || uses.len() < 2 {
        return vec![prefix];
    }
    let mut branches: Vec<Branch> = next.into_iter().flatten().collect();
    branches.sort_by_key(|&(sw, b)| (sw.index(), b));
    branches.dedup();
    branches
        .into_iter()
        .flat_map(|br| {
            let group: Vec<Vec<Branch>> = uses.iter().filter(|t| t[k] == br).cloned().collect();
            placement(&group)
        })
        .collect()
}

/// The entries of a matrix that are not the number 0 (the ones an emitter writes), with their
/// `(row, column)` positions, in row-major order.
pub(crate) fn nonzero_entries(
    g: &Graph,
    entries: &[Vec<ExprId>],
) -> (Vec<ExprId>, Vec<(usize, usize)>) {
    let mut roots = Vec::new();
    let mut pos = Vec::new();
    for (i, row) in entries.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            if !g.is_num(e, 0.0) {
                roots.push(e);
                pos.push((i, j));
            }
        }
    }
    (roots, pos)
}

/// A term as (numeric coefficient, other factors).
pub(crate) fn coef_factors(g: &Graph, t: ExprId) -> (f64, Vec<ExprId>) {
    match g.node(t) {
        Node::Num(b) => (f64::from_bits(*b), vec![]),
        Node::Mul(fs) => match g.as_num(fs[0]) {
            Some(c) => (c, fs[1..].to_vec()),
            None => (1.0, fs.to_vec()),
        },
        _ => (1.0, vec![t]),
    }
}

/// Straight-line code for a set of roots: the bindings and each root's expression.
pub(crate) struct Body<S: Syntax> {
    /// The bindings of shared subexpressions (and partial results), in order.
    pub lets: Vec<S::Stmt>,
    /// Each root's expression.
    pub roots: Vec<Code<S::Text>>,
    /// The symbols the code reads.
    pub used: BTreeSet<SymId>,
    /// The syntax, with what it recorded (helpers needed, ...).
    pub syntax: S,
}

/// Emits the code of `roots` in the syntax `syntax`.
pub(crate) fn body<S: Syntax>(g: &Graph, roots: &[ExprId], syntax: S) -> Body<S> {
    body_staged(g, roots, syntax, None)
}

/// How a staged body (a function of a prepared model) relates to the unstaged one.
pub(crate) struct Stage<'p, T> {
    /// The plan of the unstaged body of the same roots ([`cse::plan`]): it decides the order of
    /// the factors of every product and which negative powers are written as denominators,
    /// which are the only choices of the walk that change rounding, so the staged body
    /// performs the unstaged body's operations on the same operands.
    pub key: &'p Plan,
    /// Nodes whose values were computed beforehand (by a body of them keyed to the same plan),
    /// with the text that reads each.
    pub given: Vec<(ExprId, T)>,
}

/// [`body`] with a [`Stage`]: the given nodes are read by their texts, every other node is
/// evaluated as the unstaged body of `stage.key` evaluates it. With `given` empty and `roots`
/// some nodes of that body, it computes their values (bitwise the unstaged ones); with `given`
/// those values, it computes the rest.
pub(crate) fn body_staged<S: Syntax>(
    g: &Graph,
    roots: &[ExprId],
    syntax: S,
    stage: Option<Stage<'_, S::Text>>,
) -> Body<S> {
    let mut w = match stage {
        None => Walk::new(g, roots, syntax),
        Some(st) => {
            let given: HashMap<ExprId, S::Text> = st.given.into_iter().collect();
            let plan = cse::plan_with(g, roots, &|id| given.contains_key(&id), Some(st.key));
            let mut w = Walk {
                g,
                plan,
                temps: given,
                used: BTreeSet::new(),
                syntax,
                key: Some(st.key.clone()),
                by_scope: HashMap::new(),
                cur: Vec::new(),
                branched: Default::default(),
            };
            w.place(roots);
            w
        }
    };
    let mut lets = w.bindings();
    let roots = roots.iter().map(|&r| w.expr(r)).collect();
    lets.append(&mut w.syntax.finish());
    Body {
        lets,
        roots,
        used: w.used,
        syntax: w.syntax,
    }
}

/// The walk over a set of roots in one target syntax.
struct Walk<'a, S: Syntax> {
    g: &'a Graph,
    plan: Plan,
    temps: HashMap<ExprId, S::Text>,
    used: BTreeSet<SymId>,
    syntax: S,
    /// The plan deciding factor order and denominators (a staged body's [`Stage::key`]);
    /// `None`: the walk's own plan.
    key: Option<Plan>,
    /// The bindings that belong in a branch ([`scopes`]), by branch scope, in id order (empty
    /// unless the syntax is [`Syntax::scoped`]); a node may belong in several branches of one
    /// switch.
    by_scope: HashMap<Vec<Branch>, Vec<ExprId>>,
    /// The branch scope being written.
    cur: Vec<Branch>,
    /// The bindings of `by_scope`.
    branched: std::collections::HashSet<ExprId>,
}

impl<'a, S: Syntax> Walk<'a, S> {
    fn new(g: &'a Graph, roots: &[ExprId], syntax: S) -> Self {
        let mut w = Self {
            g,
            plan: cse::plan(g, roots),
            temps: HashMap::new(),
            used: BTreeSet::new(),
            syntax,
            key: None,
            by_scope: HashMap::new(),
            cur: Vec::new(),
            branched: Default::default(),
        };
        w.place(roots);
        w
    }

    /// Groups the bindings that belong in a branch by their scope (when the syntax has blocks).
    fn place(&mut self, roots: &[ExprId]) {
        if !self.syntax.scoped() {
            return;
        }
        let temps = &self.temps;
        let sc = scopes(self.g, roots, &self.plan, &|id| temps.contains_key(&id));
        for &id in &self.plan.bound {
            for s in sc.get(&id).into_iter().flatten() {
                self.by_scope.entry(s.clone()).or_default().push(id);
                self.branched.insert(id);
            }
        }
    }

    /// The expression of branch `b` of switch `sw`, `e`, with the bindings that belong in it
    /// written first (as a block) when the syntax has blocks.
    fn branch(&mut self, sw: ExprId, b: u8, e: ExprId) -> Code<S::Text> {
        if !self.syntax.scoped() {
            return self.expr(e);
        }
        let mut key = self.cur.clone();
        key.push((sw, b));
        let ids = self.by_scope.remove(&key).unwrap_or_default();
        let saved = self.syntax.finish();
        let outer = std::mem::replace(&mut self.cur, key);
        let mut stmts = Vec::new();
        for &id in &ids {
            let code = self.node(id).text;
            let (name, mut st) = self.syntax.bind(code);
            stmts.append(&mut st);
            self.temps.insert(id, name);
        }
        let v = self.expr(e);
        stmts.append(&mut self.syntax.finish());
        // Its names are out of scope after the branch (a node written in several branches of
        // one switch is written again in the next).
        for id in &ids {
            self.temps.remove(id);
        }
        self.cur = outer;
        self.syntax.resume(saved);
        if stmts.is_empty() {
            v
        } else {
            Code {
                text: self.syntax.block(stmts, v.text),
                prec: Prec::Cond,
            }
        }
    }

    /// Whether the keying plan binds `id` (the unstaged walk's "`id` is a temporary").
    fn key_bound(&self, id: ExprId) -> bool {
        self.key.as_ref().unwrap_or(&self.plan).is_bound(id)
    }

    /// The bindings of shared subexpressions, in order.
    fn bindings(&mut self) -> Vec<S::Stmt> {
        let bound = self.plan.bound.clone();
        let mut out = Vec::with_capacity(bound.len());
        for id in bound {
            if self.branched.contains(&id) {
                continue;
            }
            let code = self.node(id).text;
            let (name, mut stmts) = self.syntax.bind(code);
            out.append(&mut stmts);
            self.temps.insert(id, name);
        }
        out
    }

    fn expr(&mut self, id: ExprId) -> Code<S::Text> {
        if let Some(t) = self.temps.get(&id) {
            return Code {
                text: t.clone(),
                prec: Prec::Atom,
            };
        }
        self.node(id)
    }

    fn atom(text: S::Text) -> Code<S::Text> {
        Code {
            text,
            prec: Prec::Atom,
        }
    }

    fn node(&mut self, id: ExprId) -> Code<S::Text> {
        let g = self.g;
        match g.node(id) {
            Node::Num(b) => {
                let v = f64::from_bits(*b);
                Code {
                    text: self.syntax.num(v),
                    prec: if v < 0.0 { Prec::Unary } else { Prec::Atom },
                }
            }
            Node::Sym(s) => {
                self.used.insert(*s);
                Self::atom(self.syntax.sym(*s))
            }
            Node::Add(ts) => self.sum(ts),
            Node::Mul(_) => {
                let (c, fs) = coef_factors(g, id);
                self.term(c, &fs)
            }
            Node::Pow(b, e) => {
                if let Some(k) = g.as_num(*e)
                    && k < 0.0
                {
                    return self.term(1.0, &[id]);
                }
                let base = self.expr(*b);
                let text = match g.as_num(*e) {
                    // Rust's `powi` takes an `i32`: a larger integer power is a general power,
                    // never truncated.
                    Some(k) if k.fract() == 0.0 && k.abs() <= i32::MAX as f64 => {
                        self.syntax.powi(base, k)
                    }
                    Some(0.5) => self.syntax.sqrt(base),
                    _ => {
                        let ex = self.expr(*e).text;
                        self.syntax.powf(base, ex)
                    }
                };
                Self::atom(text)
            }
            Node::Call(f, a) => {
                let arg = self.expr(*a);
                Self::atom(self.syntax.call(*f, arg))
            }
            Node::Switch { c, pos, zero, neg } => {
                let cc = self.expr(*c);
                let p = self.branch(id, 0, *pos);
                let n = self.branch(id, 1, *neg);
                let z = if zero == pos {
                    AtZero::Pos
                } else if zero == neg {
                    AtZero::Neg
                } else {
                    AtZero::Own(self.branch(id, 2, *zero))
                };
                Code {
                    text: self.syntax.switch(cc, p, n, z),
                    prec: Prec::Cond,
                }
            }
        }
    }

    /// A sum: each term with its sign; a bound term is used by name (with its sign inside the
    /// binding).
    fn sum(&mut self, ts: &[ExprId]) -> Code<S::Text> {
        let mut first = S::Text::default();
        let mut rest = Vec::with_capacity(ts.len().saturating_sub(1));
        for (i, &t) in ts.iter().enumerate() {
            if let Some(name) = self.temps.get(&t) {
                if i == 0 {
                    first = name.clone();
                } else {
                    rest.push((false, name.clone()));
                }
                continue;
            }
            let (c, fs) = coef_factors(self.g, t);
            if i == 0 {
                let term = self.term(c, &fs);
                first = self.syntax.wrap(term, Prec::Sum);
            } else if c < 0.0 {
                let term = self.term(-c, &fs);
                rest.push((true, self.syntax.wrap(term, Prec::Product)));
            } else {
                let term = self.term(c, &fs);
                rest.push((false, self.syntax.wrap(term, Prec::Product)));
            }
        }
        Code {
            text: self.syntax.sum(first, rest),
            prec: Prec::Sum,
        }
    }

    /// `c * f1 * f2 / (d1 * d2)`: numerator factors, then denominators from negative powers.
    fn term(&mut self, c: f64, fs: &[ExprId]) -> Code<S::Text> {
        let g = self.g;
        let mut num = Vec::new();
        let mut den = Vec::new();
        if c.abs() != 1.0 || fs.is_empty() {
            num.push(self.syntax.num(c.abs()));
        }
        // Display order: symbols in declaration order (parameters, states, derivatives,
        // inputs, unknowns — the order they were interned), then temporaries, then the rest.
        let mut fs = fs.to_vec();
        // (Bound: by the keying plan, the same as "a temporary" in an unstaged walk.)
        fs.sort_by_key(|&f| {
            let base = match g.node(f) {
                Node::Pow(b, e) if g.as_num(*e).is_some_and(|k| k < 0.0) => *b,
                _ => f,
            };
            match g.node(base) {
                Node::Sym(s) => (0, s.0 as usize),
                _ if self.key_bound(base) => (1, base.index()),
                _ => (2, base.index()),
            }
        });
        for &f in &fs {
            // A negative power is a denominator unless it is a temporary (of the keying plan;
            // while its own binding is written it is not one yet).
            if !(self.key_bound(f) && self.temps.contains_key(&f))
                && let Node::Pow(b, e) = g.node(f)
                && let Some(k) = g.as_num(*e)
                && k < 0.0
            {
                let base = self.expr(*b);
                let d = if k == -1.0 {
                    self.syntax.wrap(base, Prec::Unary)
                } else if k.fract() == 0.0 && -k <= i32::MAX as f64 {
                    // Integer powers beyond `i32` go to the general power below.
                    self.syntax.powi(base, -k)
                } else if k == -0.5 {
                    self.syntax.sqrt(base)
                } else {
                    let kk = self.syntax.num(-k);
                    self.syntax.powf(base, kk)
                };
                den.push(d);
                continue;
            }
            let code = self.expr(f);
            num.push(self.syntax.wrap(code, Prec::Unary));
        }
        if num.is_empty() {
            num.push(self.syntax.num(1.0));
        }
        let single = num.len() == 1 && den.is_empty();
        let mut text = self.syntax.product(num, den);
        if c < 0.0 {
            text = self.syntax.negate_product(text);
        }
        Code {
            text,
            prec: if single { Prec::Unary } else { Prec::Product },
        }
    }
}
