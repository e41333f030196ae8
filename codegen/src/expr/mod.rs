//! The hash-consed expression graph: an arena of canonical nodes with simplifying constructors.
//!
//! **Invariant:** every child id of a node is smaller than the node's own id (children before
//! parents), so a pass over ids in increasing order is a topological pass. Equal expressions
//! (after the canonicalisation done by the constructors) share one id.
//!
//! Canonical forms, kept by the constructors [`Graph::add`], [`Graph::mul`], [`Graph::pow`]:
//! - sums are flat n-ary [`Node::Add`] with at most one numeric term (first), like terms
//!   collected (`2 x + 3 x → 5 x`), other terms sorted by id;
//! - products are flat n-ary [`Node::Mul`] with at most one numeric coefficient (first), like
//!   factors collected into powers (`x x^2 → x^3`), other factors sorted by id; a number times a
//!   sum is distributed (`2 (x + y) → 2 x + 2 y`);
//! - a sum of more than [`MAX_MERGED_TERMS`] terms is not merged into an enclosing sum, nor a
//!   number distributed over it: it stays one term (`c S`, collected like any other), so that a
//!   chain of `let`s each adding to a long sum costs work linear in its length, not quadratic;
//! - `x − y` is `x + (−1) y`, `x / y` is `x y^−1`, `sqrt(x)` is `x^0.5`;
//! - numeric subexpressions are folded when the result is finite.
//!
//! **Invariant:** a [`Node::Num`] is finite. A fold that would overflow (or give NaN) is not
//! done: the node is kept unfolded and [`Graph::take_overflow`] reports it, so the lowering
//! can put a diagnostic on the user's expression; no constructor panics.

use std::collections::{BTreeMap, HashMap};
use std::fmt;

/// The most terms of a sum that is merged into an enclosing sum (or has a number distributed
/// over it); a longer one stays one term of the enclosing sum.
pub const MAX_MERGED_TERMS: usize = 64;

/// The id of a node in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(u32);

impl ExprId {
    /// The index of the node in the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// The id of the node at `index` (for passes over the arena in id order).
    pub fn from_index(index: usize) -> Self {
        ExprId(u32::try_from(index).expect("expression id overflow"))
    }
}

/// The id of a symbol (a name) in a [`Graph`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymId(pub u32);

/// Elementary functions of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// atan
    Atan,
    /// exp
    Exp,
    /// natural logarithm
    Ln,
    /// absolute value
    Abs,
    /// sign: −1, 0, 1
    Sign,
}

impl Func {
    /// The function's DSL name.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Atan => "atan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Sign => "sign",
        }
    }

    /// The function called `name` in the DSL, if any (`sqrt` is a power, not a `Func`).
    pub fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "atan" => Func::Atan,
            "exp" => Func::Exp,
            "ln" => Func::Ln,
            "abs" => Func::Abs,
            "sign" => Func::Sign,
            _ => return None,
        })
    }

    /// Evaluates the function at `x`.
    pub fn eval(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Atan => x.atan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Abs => x.abs(),
            Func::Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    x * 0.0
                }
            }
        }
    }
}

/// A node of the graph. Children are ids of earlier nodes.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A finite number, stored as its bits (never −0.0 or NaN).
    Num(u64),
    /// A symbol: a state, a derivative of a state, an input, a parameter, an unknown.
    Sym(SymId),
    /// A sum of at least two terms.
    Add(Box<[ExprId]>),
    /// A product of at least two factors.
    Mul(Box<[ExprId]>),
    /// `base ^ exponent`.
    Pow(ExprId, ExprId),
    /// `f(arg)`.
    Call(Func, ExprId),
    /// Piecewise by the sign of `c`: `pos` where `c > 0`, `zero` where `c = 0`, `neg` where
    /// `c < 0`. An `if x >= y { a } else { b }` is `Switch { c: x − y, pos: a, zero: a, neg: b }`.
    Switch {
        /// The switching function.
        c: ExprId,
        /// The value where `c > 0`.
        pos: ExprId,
        /// The value where `c = 0`.
        zero: ExprId,
        /// The value where `c < 0`.
        neg: ExprId,
    },
}

/// The arena of hash-consed expression nodes and the symbol table.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    map: HashMap<Node, ExprId>,
    names: Vec<String>,
    sym_map: HashMap<String, SymId>,
    /// Whether a fold was skipped because its result was not finite, since the last
    /// [`Graph::take_overflow`].
    overflow: bool,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind `id`.
    pub fn node(&self, id: ExprId) -> &Node {
        &self.nodes[id.index()]
    }

    /// The name of a symbol.
    pub fn sym_name(&self, s: SymId) -> &str {
        &self.names[s.0 as usize]
    }

    /// The symbol called `name`, created on first use.
    pub fn sym_id(&mut self, name: &str) -> SymId {
        if let Some(&s) = self.sym_map.get(name) {
            return s;
        }
        let s = SymId(self.names.len() as u32);
        self.names.push(name.to_string());
        self.sym_map.insert(name.to_string(), s);
        s
    }

    /// The expression for the symbol called `name`.
    pub fn symbol(&mut self, name: &str) -> ExprId {
        let s = self.sym_id(name);
        self.intern(Node::Sym(s))
    }

    /// The expression for symbol `s`.
    pub fn sym(&mut self, s: SymId) -> ExprId {
        self.intern(Node::Sym(s))
    }

    fn intern(&mut self, node: Node) -> ExprId {
        if let Some(&id) = self.map.get(&node) {
            return id;
        }
        let id = ExprId(u32::try_from(self.nodes.len()).expect("expression graph overflow"));
        self.nodes.push(node.clone());
        self.map.insert(node, id);
        id
    }

    /// Whether a constructor kept a node unfolded because folding it would give a number that
    /// is not finite (overflow, division by zero, NaN) since the last call; clears the flag.
    pub fn take_overflow(&mut self) -> bool {
        std::mem::take(&mut self.overflow)
    }

    /// The number `v`; `None` if `v` is not finite.
    pub fn try_num(&mut self, v: f64) -> Option<ExprId> {
        if !v.is_finite() {
            return None;
        }
        let v = if v == 0.0 { 0.0 } else { v };
        Some(self.intern(Node::Num(v.to_bits())))
    }

    /// The number `v`.
    ///
    /// # Panics
    /// If `v` is not finite (callers fold only when the result is finite).
    pub fn num(&mut self, v: f64) -> ExprId {
        self.try_num(v)
            .expect("non-finite constant in expression graph")
    }

    /// The value of `id` if it is a number.
    pub fn as_num(&self, id: ExprId) -> Option<f64> {
        match self.node(id) {
            Node::Num(b) => Some(f64::from_bits(*b)),
            _ => None,
        }
    }

    /// Whether `id` is the number `v`.
    pub fn is_num(&self, id: ExprId, v: f64) -> bool {
        self.as_num(id) == Some(v)
    }

    /// `0`.
    pub fn zero(&mut self) -> ExprId {
        self.num(0.0)
    }

    /// `1`.
    pub fn one(&mut self) -> ExprId {
        self.num(1.0)
    }

    /// Splits a term into its numeric coefficient and the rest: `3 x y → (3, x y)`.
    fn split_coef(&mut self, id: ExprId) -> (f64, Option<ExprId>) {
        match self.node(id).clone() {
            Node::Num(b) => (f64::from_bits(b), None),
            Node::Mul(fs) => match self.as_num(fs[0]) {
                Some(c) => {
                    let rest = if fs.len() == 2 {
                        fs[1]
                    } else {
                        self.intern(Node::Mul(fs[1..].into()))
                    };
                    (c, Some(rest))
                }
                None => (1.0, Some(id)),
            },
            _ => (1.0, Some(id)),
        }
    }

    /// The sum of `terms`, canonical and simplified.
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        let mut constant = 0.0;
        // Collected like terms: rest → coefficient, in a BTreeMap so the order is by id.
        let mut collected: BTreeMap<ExprId, f64> = BTreeMap::new();
        let mut stack: Vec<(f64, ExprId)> = terms.iter().rev().map(|&t| (1.0, t)).collect();
        while let Some((scale, t)) = stack.pop() {
            if let Some(ts) = self.flat_terms(t) {
                for &s in ts.iter().rev() {
                    stack.push((scale, s));
                }
                continue;
            }
            let (c, rest) = self.split_coef(t);
            let c = c * scale;
            match rest {
                None => constant += c,
                Some(r) => {
                    // A number times a sum, inside a sum: distribute.
                    if let Some(ts) = self.flat_terms(r) {
                        for &s in ts.iter().rev() {
                            stack.push((c, s));
                        }
                    } else {
                        *collected.entry(r).or_insert(0.0) += c;
                    }
                }
            }
        }
        let mut out = Vec::with_capacity(collected.len() + 1);
        if constant != 0.0 {
            match self.try_num(constant) {
                Some(n) => out.push(n),
                None => return self.add_unfolded(terms),
            }
        }
        for (r, c) in collected {
            if c == 0.0 {
                continue;
            }
            if c == 1.0 {
                out.push(r);
            } else {
                let cn = match self.try_num(c) {
                    Some(n) => n,
                    None => return self.add_unfolded(terms),
                };
                out.push(self.mul(&[cn, r]));
            }
        }
        match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => {
                // Keep the numeric term first, the others sorted by id.
                let (nums, mut rest): (Vec<ExprId>, Vec<ExprId>) =
                    out.into_iter().partition(|&t| self.as_num(t).is_some());
                rest.sort();
                let mut all = nums;
                all.extend(rest);
                if all.len() == 1 {
                    return all[0];
                }
                self.intern(Node::Add(all.into()))
            }
        }
    }

    /// The terms of `id` if it is a sum short enough to be merged into an enclosing sum (or to
    /// have a number distributed over it), see [`MAX_MERGED_TERMS`].
    fn flat_terms(&self, id: ExprId) -> Option<Vec<ExprId>> {
        match self.node(id) {
            Node::Add(ts) if ts.len() <= MAX_MERGED_TERMS => Some(ts.to_vec()),
            _ => None,
        }
    }

    /// A sum whose folding overflowed: kept as written (sorted), so no infinity enters.
    fn add_unfolded(&mut self, terms: &[ExprId]) -> ExprId {
        self.overflow = true;
        let mut ts = terms.to_vec();
        ts.sort();
        if ts.len() == 1 {
            return ts[0];
        }
        self.intern(Node::Add(ts.into()))
    }

    /// A product whose folding overflowed: kept as written (sorted), so no infinity enters.
    fn mul_unfolded(&mut self, factors: &[ExprId]) -> ExprId {
        self.overflow = true;
        let mut fs = factors.to_vec();
        fs.sort();
        if fs.len() == 1 {
            return fs[0];
        }
        self.intern(Node::Mul(fs.into()))
    }

    /// `a − b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `−a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        let m1 = self.num(-1.0);
        self.mul(&[m1, a])
    }

    /// The product of `factors`, canonical and simplified.
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        let mut coef = 1.0;
        // base → numeric exponent (summed); symbolic powers are kept as factors of exponent 1.
        let mut collected: BTreeMap<ExprId, f64> = BTreeMap::new();
        let mut stack: Vec<ExprId> = factors.iter().rev().copied().collect();
        while let Some(f) = stack.pop() {
            match self.node(f).clone() {
                Node::Num(b) => coef *= f64::from_bits(b),
                Node::Mul(fs) => stack.extend(fs.iter().rev().copied()),
                Node::Pow(b, e) if self.as_num(e).is_some() => {
                    *collected.entry(b).or_insert(0.0) += self.as_num(e).unwrap_or(1.0);
                }
                _ => *collected.entry(f).or_insert(0.0) += 1.0,
            }
        }
        if coef == 0.0 {
            return self.zero();
        }
        if !coef.is_finite() {
            return self.mul_unfolded(factors);
        }
        let mut rest = Vec::with_capacity(collected.len());
        for (b, e) in collected {
            if e == 0.0 {
                continue;
            }
            let p = if e == 1.0 {
                b
            } else {
                let Some(en) = self.try_num(e) else {
                    return self.mul_unfolded(factors);
                };
                self.pow(b, en)
            };
            // A power may have folded to a number or produced a product (e.g. (2 x)^2).
            match self.node(p).clone() {
                Node::Num(v) => coef *= f64::from_bits(v),
                Node::Mul(fs) => {
                    for &g in fs.iter() {
                        match self.as_num(g) {
                            Some(v) => coef *= v,
                            None => rest.push(g),
                        }
                    }
                }
                _ => rest.push(p),
            }
        }
        if coef == 0.0 {
            return self.zero();
        }
        if !coef.is_finite() {
            return self.mul_unfolded(factors);
        }
        rest.sort();
        if rest.is_empty() {
            return self.num(coef);
        }
        if coef == 1.0 && rest.len() == 1 {
            return rest[0];
        }
        // A number times a single sum: distribute.
        if coef != 1.0
            && rest.len() == 1
            && let Some(ts) = self.flat_terms(rest[0])
        {
            let c = self.num(coef);
            let scaled: Vec<ExprId> = ts.iter().map(|&t| self.mul(&[c, t])).collect();
            return self.add(&scaled);
        }
        // A sum among several factors is kept monic (its leading term has coefficient 1), its
        // content moved into the coefficient: `(2 x + 2 y) z` and `2 (x + y) z` are one
        // node, and so are `(y − x) z` and `−((x − y) z)`.
        if rest.len() >= 2 {
            for i in 0..rest.len() {
                if let Node::Add(ts) = self.node(rest[i]).clone()
                    && let Some(k) = self.sum_content(&ts)
                    && let Some(ck) = self.try_num(coef * k)
                {
                    // Divide each coefficient (not multiply by 1/k), so the first is exactly 1.
                    let mut monic = Vec::with_capacity(ts.len());
                    for &t in ts.iter() {
                        let (c, r) = self.split_coef(t);
                        // Finite: checked by `sum_content`.
                        let q = self.num(c / k);
                        monic.push(match r {
                            Some(r) => self.mul(&[q, r]),
                            None => q,
                        });
                    }
                    let mut fs = rest.clone();
                    fs[i] = self.add(&monic);
                    fs.push(ck);
                    return self.mul(&fs);
                }
            }
        }
        let mut all = Vec::with_capacity(rest.len() + 1);
        if coef != 1.0 {
            all.push(self.num(coef));
        }
        all.extend(rest);
        if all.len() == 1 {
            return all[0];
        }
        self.intern(Node::Mul(all.into()))
    }

    /// The coefficient of the leading term of a sum — the non-numeric term whose non-numeric
    /// part has the smallest id, a choice that scaling the sum does not change — when it is
    /// not 1 and the sum divided by it has finite coefficients.
    fn sum_content(&mut self, ts: &[ExprId]) -> Option<f64> {
        let mut lead: Option<(ExprId, f64)> = None;
        for &t in ts {
            if let (c, Some(r)) = self.split_coef(t)
                && lead.is_none_or(|(lr, _)| r < lr)
            {
                lead = Some((r, c));
            }
        }
        let (_, k) = lead?;
        if k == 1.0 || k == 0.0 || !k.is_finite() {
            return None;
        }
        let finite = ts.iter().all(|&t| {
            let c = match self.node(t) {
                Node::Num(b) => f64::from_bits(*b),
                Node::Mul(fs) => self.as_num(fs[0]).unwrap_or(1.0),
                _ => 1.0,
            };
            (c / k).is_finite()
        });
        finite.then_some(k)
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let m1 = self.num(-1.0);
        let inv = self.pow(b, m1);
        self.mul(&[a, inv])
    }

    /// `base ^ exp`, simplified.
    pub fn pow(&mut self, base: ExprId, exp: ExprId) -> ExprId {
        let e = self.as_num(exp);
        if e == Some(0.0) {
            return self.one();
        }
        if e == Some(1.0) {
            return base;
        }
        if let (Some(b), Some(e)) = (self.as_num(base), e) {
            match self.try_num(b.powf(e)) {
                Some(n) => return n,
                None => self.overflow = true,
            }
        }
        if self.is_num(base, 1.0) {
            return base;
        }
        if let Some(e) = e {
            match self.node(base).clone() {
                // (x^a)^e = x^(a e) for integer e (safe for all real x).
                Node::Pow(b, a) if e.fract() == 0.0 => {
                    if let Some(a) = self.as_num(a) {
                        let Some(ae) = self.try_num(a * e) else {
                            self.overflow = true;
                            return self.intern(Node::Pow(base, exp));
                        };
                        return self.pow(b, ae);
                    }
                    let ae = self.mul(&[a, exp]);
                    return self.intern(Node::Pow(b, ae));
                }
                // (c x y)^e = c^e x^e y^e for integer e.
                Node::Mul(fs) if e.fract() == 0.0 => {
                    let before = std::mem::take(&mut self.overflow);
                    let parts: Vec<ExprId> = fs.iter().map(|&f| self.pow(f, exp)).collect();
                    let p = self.mul(&parts);
                    if self.overflow {
                        // Not distributed: a factor's power overflows, (c x)^e stays as written.
                        return self.intern(Node::Pow(base, exp));
                    }
                    self.overflow = before;
                    return p;
                }
                _ => {}
            }
        }
        self.intern(Node::Pow(base, exp))
    }

    /// `f(arg)`, folded when `arg` is a number.
    pub fn call(&mut self, f: Func, arg: ExprId) -> ExprId {
        if let Some(a) = self.as_num(arg) {
            match self.try_num(f.eval(a)) {
                Some(n) => return n,
                None => self.overflow = true,
            }
        }
        match (f, self.node(arg).clone()) {
            (Func::Abs, Node::Call(Func::Abs, _)) => arg,
            (Func::Sign, Node::Call(Func::Sign, _)) => arg,
            (Func::Exp, Node::Call(Func::Ln, x)) => x,
            _ => self.intern(Node::Call(f, arg)),
        }
    }

    /// The piecewise expression [`Node::Switch`], folded when `c` is a number or all branches
    /// are equal.
    pub fn switch(&mut self, c: ExprId, pos: ExprId, zero: ExprId, neg: ExprId) -> ExprId {
        if let Some(v) = self.as_num(c) {
            return if v > 0.0 {
                pos
            } else if v < 0.0 {
                neg
            } else {
                zero
            };
        }
        if pos == zero && zero == neg {
            return pos;
        }
        self.intern(Node::Switch { c, pos, zero, neg })
    }

    /// The children of `id`.
    pub fn children(&self, id: ExprId) -> Vec<ExprId> {
        match self.node(id) {
            Node::Num(_) | Node::Sym(_) => vec![],
            Node::Add(ts) | Node::Mul(ts) => ts.to_vec(),
            Node::Pow(a, b) => vec![*a, *b],
            Node::Call(_, a) => vec![*a],
            Node::Switch { c, pos, zero, neg } => vec![*c, *pos, *zero, *neg],
        }
    }

    /// Evaluates `roots` with symbol values from `env`, sharing work across roots.
    pub fn eval_many(&self, roots: &[ExprId], env: &dyn Fn(SymId) -> f64) -> Vec<f64> {
        let Some(&max) = roots.iter().max() else {
            return vec![];
        };
        // Mark what is reachable, then evaluate in id (topological) order.
        let mut need = vec![false; max.index() + 1];
        for &r in roots {
            need[r.index()] = true;
        }
        for i in (0..need.len()).rev() {
            if need[i] {
                for c in self.children(ExprId(i as u32)) {
                    need[c.index()] = true;
                }
            }
        }
        let mut val = vec![0.0; need.len()];
        for i in 0..need.len() {
            if !need[i] {
                continue;
            }
            val[i] = match self.node(ExprId(i as u32)) {
                Node::Num(b) => f64::from_bits(*b),
                Node::Sym(s) => env(*s),
                Node::Add(ts) => ts.iter().map(|t| val[t.index()]).sum(),
                Node::Mul(ts) => ts.iter().map(|t| val[t.index()]).product(),
                Node::Pow(a, b) => pow_eval(val[a.index()], val[b.index()]),
                Node::Call(f, a) => f.eval(val[a.index()]),
                Node::Switch { c, pos, zero, neg } => {
                    let cv = val[c.index()];
                    if cv > 0.0 {
                        val[pos.index()]
                    } else if cv < 0.0 {
                        val[neg.index()]
                    } else {
                        val[zero.index()]
                    }
                }
            };
        }
        roots.iter().map(|r| val[r.index()]).collect()
    }

    /// Evaluates `id` with symbol values from `env`.
    pub fn eval(&self, id: ExprId, env: &dyn Fn(SymId) -> f64) -> f64 {
        self.eval_many(&[id], env)[0]
    }

    /// Replaces symbols by expressions (`map` gives the replacement of a symbol, or `None` to
    /// keep it) in every root, rebuilding through the simplifying constructors.
    pub fn substitute(
        &mut self,
        roots: &[ExprId],
        map: &dyn Fn(SymId) -> Option<ExprId>,
    ) -> Vec<ExprId> {
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        roots
            .iter()
            .map(|&r| self.subst_rec(r, map, &mut memo))
            .collect()
    }

    fn subst_rec(
        &mut self,
        id: ExprId,
        map: &dyn Fn(SymId) -> Option<ExprId>,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        if let Some(&r) = memo.get(&id) {
            return r;
        }
        crate::grow(|| self.subst_node(id, map, memo))
    }

    fn subst_node(
        &mut self,
        id: ExprId,
        map: &dyn Fn(SymId) -> Option<ExprId>,
        memo: &mut HashMap<ExprId, ExprId>,
    ) -> ExprId {
        let out = match self.node(id).clone() {
            Node::Num(_) => id,
            Node::Sym(s) => map(s).unwrap_or(id),
            Node::Add(ts) => {
                let ts: Vec<ExprId> = ts.iter().map(|&t| self.subst_rec(t, map, memo)).collect();
                self.add(&ts)
            }
            Node::Mul(ts) => {
                let ts: Vec<ExprId> = ts.iter().map(|&t| self.subst_rec(t, map, memo)).collect();
                self.mul(&ts)
            }
            Node::Pow(a, b) => {
                let a = self.subst_rec(a, map, memo);
                let b = self.subst_rec(b, map, memo);
                self.pow(a, b)
            }
            Node::Call(f, a) => {
                let a = self.subst_rec(a, map, memo);
                self.call(f, a)
            }
            Node::Switch { c, pos, zero, neg } => {
                let c = self.subst_rec(c, map, memo);
                let pos = self.subst_rec(pos, map, memo);
                let zero = self.subst_rec(zero, map, memo);
                let neg = self.subst_rec(neg, map, memo);
                self.switch(c, pos, zero, neg)
            }
        };
        memo.insert(id, out);
        out
    }

    /// A display wrapper for `id`.
    pub fn show(&self, id: ExprId) -> Show<'_> {
        Show { g: self, id }
    }
}

#[cfg(feature = "dual")]
impl Graph {
    /// Evaluates `roots` over num-dual numbers (forward-mode automatic differentiation), with
    /// the same branch rules as [`Graph::eval_many`] (switching on the real part).
    pub fn eval_many_dual<D: num_dual::DualNum<Primitive = f64> + Copy>(
        &self,
        roots: &[ExprId],
        env: &dyn Fn(SymId) -> D,
    ) -> Vec<D> {
        let Some(&max) = roots.iter().max() else {
            return vec![];
        };
        let mut need = vec![false; max.index() + 1];
        for &r in roots {
            need[r.index()] = true;
        }
        for i in (0..need.len()).rev() {
            if need[i] {
                for c in self.children(ExprId(i as u32)) {
                    need[c.index()] = true;
                }
            }
        }
        let mut val: Vec<D> = vec![D::zero(); need.len()];
        for i in 0..need.len() {
            if !need[i] {
                continue;
            }
            val[i] = match self.node(ExprId(i as u32)) {
                Node::Num(b) => D::from(f64::from_bits(*b)),
                Node::Sym(s) => env(*s),
                Node::Add(ts) => ts.iter().fold(D::zero(), |a, t| a + val[t.index()]),
                Node::Mul(ts) => ts.iter().fold(D::one(), |a, t| a * val[t.index()]),
                Node::Pow(a, b) => {
                    let (x, y) = (val[a.index()], val[b.index()]);
                    let yr = y.re();
                    if self.as_num(*b).is_some() && yr.fract() == 0.0 {
                        x.powi(yr as i32)
                    } else if self.as_num(*b).is_some() {
                        x.powf(yr)
                    } else {
                        x.powd(y)
                    }
                }
                Node::Call(f, a) => {
                    let x = val[a.index()];
                    match f {
                        Func::Sin => x.sin(),
                        Func::Cos => x.cos(),
                        Func::Tan => x.tan(),
                        Func::Atan => x.atan(),
                        Func::Exp => x.exp(),
                        Func::Ln => x.ln(),
                        Func::Abs => x.abs(),
                        Func::Sign => D::from(Func::Sign.eval(x.re())),
                    }
                }
                Node::Switch { c, pos, zero, neg } => {
                    let cv = val[c.index()].re();
                    if cv > 0.0 {
                        val[pos.index()]
                    } else if cv < 0.0 {
                        val[neg.index()]
                    } else {
                        val[zero.index()]
                    }
                }
            };
        }
        roots.iter().map(|r| val[r.index()]).collect()
    }
}

/// `a ^ b` as the emitted code computes it (`powi` for integer exponents).
pub fn pow_eval(a: f64, b: f64) -> f64 {
    if b.fract() == 0.0 && b.abs() <= i32::MAX as f64 {
        a.powi(b as i32)
    } else if b == 0.5 {
        a.sqrt()
    } else {
        a.powf(b)
    }
}

/// Which nodes depend on a set of symbols; extended lazily as the graph grows.
#[derive(Clone, Debug)]
pub struct DepCache {
    syms: Vec<bool>,
    /// Whether every symbol counts, also those created after the cache.
    all: bool,
    flags: Vec<bool>,
}

impl DepCache {
    /// A cache for "depends on any symbol `s` with `pred(s)`", over the symbols that exist now.
    pub fn new(g: &Graph, pred: impl Fn(SymId) -> bool) -> Self {
        let syms = (0..g.names.len()).map(|i| pred(SymId(i as u32))).collect();
        Self {
            syms,
            all: false,
            flags: Vec::new(),
        }
    }

    /// A cache for "depends on any symbol at all" (its negation: a constant expression).
    pub fn any_symbol() -> Self {
        Self {
            syms: Vec::new(),
            all: true,
            flags: Vec::new(),
        }
    }

    /// Whether `id` depends on one of the cache's symbols.
    pub fn depends(&mut self, g: &Graph, id: ExprId) -> bool {
        while self.flags.len() <= id.index() {
            let i = self.flags.len();
            let f = match g.node(ExprId(i as u32)) {
                Node::Num(_) => false,
                Node::Sym(s) => self.all || self.syms.get(s.0 as usize).copied().unwrap_or(false),
                _ => g
                    .children(ExprId(i as u32))
                    .iter()
                    .any(|c| self.flags[c.index()]),
            };
            self.flags.push(f);
        }
        self.flags[id.index()]
    }
}

/// Displays an expression in DSL syntax (`x + 2 * y^2`, `sin(x)`, `if x > 0 { .. }`).
pub struct Show<'a> {
    g: &'a Graph,
    id: ExprId,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn like_terms_collect_and_cancel() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let y = g.symbol("y");
        let a = g.add(&[x, y]);
        let b = g.sub(a, y);
        assert_eq!(b, x);
        let two = g.num(2.0);
        let tx = g.mul(&[two, x]);
        let s = g.add(&[x, tx]);
        assert_eq!(g.show(s).to_string(), "3 * x");
        let xx = g.mul(&[x, x, x]);
        assert_eq!(g.show(xx).to_string(), "x^3");
        let inv = g.div(xx, x);
        assert_eq!(g.show(inv).to_string(), "x^2");
    }

    #[test]
    fn numbers_distribute_over_sums() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let y = g.symbol("y");
        let s = g.add(&[x, y]);
        let two = g.num(2.0);
        let p = g.mul(&[two, s]);
        let two_x = g.mul(&[two, x]);
        let two_y = g.mul(&[two, y]);
        let q = g.add(&[two_x, two_y]);
        assert_eq!(p, q);
    }
}
