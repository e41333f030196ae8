//! Symbolic differentiation of graph expressions, including piecewise (`if`) expressions.
//!
//! Rules: sums and products term by term, `u^c → c u^(c−1) u'`, `u^v → u^v (v' ln u + v u'/u)`,
//! `sin' = cos`, `cos' = −sin`, `tan' = 1 + tan²`, `atan'(u) = u'/(1 + u²)`, `exp' = exp`,
//! `ln'(u) = u'/u`, `abs'(u) = sign(u) u'`, `sign' = 0`. A piecewise expression is
//! differentiated branch by branch, and at its switching point (`c = 0`) the derivative is the
//! mean of the two one-sided derivatives: `d/dx Switch(c; p, z, n) = Switch(c; p', (p' + n')/2, n')`.
//! That is the rule the damper moment `w (F(w ω) − F(−w ω))` of an asymmetric damper needs at
//! ω = 0 (docs/models.md §2).

use crate::expr::{ExprId, Func, Graph, Node, SymId};
use std::collections::HashMap;

/// Derivatives with respect to one symbol, memoised per node.
pub struct Differentiator {
    var: SymId,
    memo: HashMap<ExprId, ExprId>,
}

impl Differentiator {
    /// Differentiation with respect to `var`.
    pub fn new(var: SymId) -> Self {
        Self {
            var,
            memo: HashMap::new(),
        }
    }

    /// `∂e/∂var`.
    pub fn diff(&mut self, g: &mut Graph, e: ExprId) -> ExprId {
        if let Some(&d) = self.memo.get(&e) {
            return d;
        }
        let d = crate::grow(|| self.diff_node(g, e));
        self.memo.insert(e, d);
        d
    }

    fn diff_node(&mut self, g: &mut Graph, e: ExprId) -> ExprId {
        match g.node(e).clone() {
            Node::Num(_) => g.zero(),
            Node::Sym(s) => {
                if s == self.var {
                    g.one()
                } else {
                    g.zero()
                }
            }
            Node::Add(ts) => {
                let ds: Vec<ExprId> = ts.iter().map(|&t| self.diff(g, t)).collect();
                g.add(&ds)
            }
            Node::Mul(fs) => {
                let mut terms = Vec::with_capacity(fs.len());
                for i in 0..fs.len() {
                    let di = self.diff(g, fs[i]);
                    if g.is_num(di, 0.0) {
                        continue;
                    }
                    let mut prod: Vec<ExprId> = fs
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(_, &f)| f)
                        .collect();
                    prod.push(di);
                    terms.push(g.mul(&prod));
                }
                g.add(&terms)
            }
            Node::Pow(u, v) => {
                let du = self.diff(g, u);
                let dv = self.diff(g, v);
                if g.is_num(dv, 0.0)
                    && let Node::Call(Func::Abs, w) = g.node(u).clone()
                {
                    // |w|^c: c sign(w) |w|^(c-1) w', written piecewise so that at w = 0 it is
                    // the mean of the one-sided derivatives, 0, instead of 0 · ∞ = NaN when
                    // c < 1 (the Magic Formula's |z|^H with H < 1, where z'(0) = 0 as well).
                    let dw = self.diff(g, w);
                    let m1 = g.num(-1.0);
                    let vm1 = g.add(&[v, m1]);
                    let p = g.pow(u, vm1);
                    let np = g.neg(p);
                    let zero = g.zero();
                    let s = g.switch(w, p, zero, np);
                    g.mul(&[v, s, dw])
                } else if g.is_num(dv, 0.0) {
                    // c u^(c-1) u'
                    let m1 = g.num(-1.0);
                    let vm1 = g.add(&[v, m1]);
                    let p = g.pow(u, vm1);
                    g.mul(&[v, p, du])
                } else {
                    // u^v (v' ln u + v u' / u)
                    let ln_u = g.call(Func::Ln, u);
                    let a = g.mul(&[dv, ln_u]);
                    let b0 = g.mul(&[v, du]);
                    let b = g.div(b0, u);
                    let s = g.add(&[a, b]);
                    g.mul(&[e, s])
                }
            }
            Node::Call(f, u) => {
                let du = self.diff(g, u);
                if g.is_num(du, 0.0) {
                    g.zero()
                } else {
                    let outer = match f {
                        Func::Sin => g.call(Func::Cos, u),
                        Func::Cos => {
                            let s = g.call(Func::Sin, u);
                            g.neg(s)
                        }
                        Func::Tan => {
                            let t = g.call(Func::Tan, u);
                            let two = g.num(2.0);
                            let t2 = g.pow(t, two);
                            let one = g.one();
                            g.add(&[one, t2])
                        }
                        Func::Atan => {
                            let two = g.num(2.0);
                            let u2 = g.pow(u, two);
                            let one = g.one();
                            let den = g.add(&[one, u2]);
                            let m1 = g.num(-1.0);
                            g.pow(den, m1)
                        }
                        Func::Exp => e,
                        Func::Ln => {
                            let m1 = g.num(-1.0);
                            g.pow(u, m1)
                        }
                        Func::Abs => g.call(Func::Sign, u),
                        Func::Sign => g.zero(),
                    };
                    g.mul(&[outer, du])
                }
            }
            Node::Switch {
                c,
                pos,
                zero: _,
                neg,
            } => {
                let dp = self.diff(g, pos);
                let dn = self.diff(g, neg);
                let half = g.num(0.5);
                let s = g.add(&[dp, dn]);
                let mean = g.mul(&[half, s]);
                g.switch(c, dp, mean, dn)
            }
        }
    }
}

/// `∂e/∂var` (one-off; use [`Differentiator`] to share work across many expressions).
pub fn diff(g: &mut Graph, e: ExprId, var: SymId) -> ExprId {
    Differentiator::new(var).diff(g, e)
}
