//! Evaluation of graph expressions (over `f64`, and over dual numbers with the `dual`
//! feature), substitution of symbols, and the dependency cache.

#[cfg(feature = "dual")]
use super::Func;
use super::{ExprId, Graph, Node, SymId};
use std::collections::HashMap;

impl Graph {
    /// Evaluates `roots` with symbol values from `env`, sharing work across roots.
    pub fn eval_many(&self, roots: &[ExprId], env: &dyn Fn(SymId) -> f64) -> Vec<f64> {
        // Mark what is reachable, then evaluate in id (topological) order.
        let need = self.reachable(roots);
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
                    val[taken_branch(val[c.index()], [*pos, *zero, *neg]).index()]
                }
            };
        }
        roots.iter().map(|r| val[r.index()]).collect()
    }

    /// Evaluates `id` with symbol values from `env`.
    pub fn eval(&self, id: ExprId, env: &dyn Fn(SymId) -> f64) -> f64 {
        self.eval_many(&[id], env)[0]
    }

    /// `need[i]`: whether node `i` is reachable from `roots` (length: the largest root + 1;
    /// empty without roots). Children have smaller ids than their parents, so one pass from
    /// the top down marks them all.
    fn reachable(&self, roots: &[ExprId]) -> Vec<bool> {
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
        need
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
        let need = self.reachable(roots);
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
                    val[taken_branch(val[c.index()].re(), [*pos, *zero, *neg]).index()]
                }
            };
        }
        roots.iter().map(|r| val[r.index()]).collect()
    }
}

/// The branch a `Switch` on the value `c` takes, of `[pos, zero, neg]`: `pos` for `c > 0`, `neg`
/// for `c < 0`, and `zero` otherwise (NaN included), the three-way branch of the emitted code.
fn taken_branch(c: f64, [pos, zero, neg]: [ExprId; 3]) -> ExprId {
    if c > 0.0 {
        pos
    } else if c < 0.0 {
        neg
    } else {
        zero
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
