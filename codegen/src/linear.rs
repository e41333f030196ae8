//! Linear extraction: an expression `f` split as `K + Σ_j L_j v_j + N` over chosen variables
//! `v`, where `K` and `L_j` do not depend on `v` and `N` holds everything else (products of the
//! variables and non-polynomial functions of them, whose value at `v = 0` is kept in `N`, so
//! `K` is exactly the part free of `v`).
//!
//! Used twice: over (der(states), unknowns) to read off the coefficient matrix of an equation
//! (where `N` must be zero), and over the states to read off `B` (the `L_j`) and `V` (`−K − N`).

use crate::expr::{DepCache, ExprId, Graph, Node, SymId};
use std::collections::HashMap;

/// `f = constant + Σ_j linear[j] · v_j + nonlinear`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Split {
    /// The part free of the variables.
    pub constant: ExprId,
    /// The coefficient of each variable in the part linear in them.
    pub linear: Vec<ExprId>,
    /// Everything else.
    pub nonlinear: ExprId,
}

/// Splits expressions over a fixed list of variables, memoised per node.
pub struct Splitter {
    vars: Vec<SymId>,
    dep: DepCache,
    memo: HashMap<ExprId, Split>,
}

impl Splitter {
    /// A splitter over `vars` (symbols of `g`).
    pub fn new(g: &Graph, vars: &[SymId]) -> Self {
        let v = vars.to_vec();
        Self {
            vars: vars.to_vec(),
            dep: DepCache::new(g, move |s| v.contains(&s)),
            memo: HashMap::new(),
        }
    }

    /// Whether `e` depends on any of the variables.
    pub fn depends(&mut self, g: &Graph, e: ExprId) -> bool {
        self.dep.depends(g, e)
    }

    /// The split of `e`.
    pub fn split(&mut self, g: &mut Graph, e: ExprId) -> Split {
        if let Some(s) = self.memo.get(&e) {
            return s.clone();
        }
        let s = crate::grow(|| self.split_node(g, e));
        self.memo.insert(e, s.clone());
        s
    }

    fn split_node(&mut self, g: &mut Graph, e: ExprId) -> Split {
        let n = self.vars.len();
        let zero = g.zero();
        if !self.dep.depends(g, e) {
            Split {
                constant: e,
                linear: vec![zero; n],
                nonlinear: zero,
            }
        } else {
            match g.node(e).clone() {
                Node::Sym(sym) => {
                    let mut linear = vec![zero; n];
                    let j = self
                        .vars
                        .iter()
                        .position(|&v| v == sym)
                        .expect("dependent symbol");
                    linear[j] = g.one();
                    Split {
                        constant: zero,
                        linear,
                        nonlinear: zero,
                    }
                }
                Node::Add(ts) => {
                    let parts: Vec<Split> = ts.iter().map(|&t| self.split(g, t)).collect();
                    let k: Vec<ExprId> = parts.iter().map(|p| p.constant).collect();
                    let nl: Vec<ExprId> = parts.iter().map(|p| p.nonlinear).collect();
                    let linear = (0..n)
                        .map(|j| {
                            let c: Vec<ExprId> = parts.iter().map(|p| p.linear[j]).collect();
                            g.add(&c)
                        })
                        .collect();
                    Split {
                        constant: g.add(&k),
                        linear,
                        nonlinear: g.add(&nl),
                    }
                }
                Node::Mul(fs) => {
                    let (dep, indep): (Vec<ExprId>, Vec<ExprId>) =
                        fs.iter().partition(|&&f| self.dep.depends(g, f));
                    let c = g.mul(&indep);
                    let mut acc = self.split(g, dep[0]);
                    for &f in &dep[1..] {
                        let b = self.split(g, f);
                        acc = self.product(g, &acc, &b);
                    }
                    scale(g, &acc, c)
                }
                Node::Pow(b, p) => match g.as_num(p) {
                    Some(k) if k.fract() == 0.0 && (2.0..=4.0).contains(&k) => {
                        let sb = self.split(g, b);
                        let mut acc = sb.clone();
                        for _ in 1..(k as usize) {
                            acc = self.product(g, &acc, &sb);
                        }
                        acc
                    }
                    _ => Split {
                        constant: zero,
                        linear: vec![zero; n],
                        nonlinear: e,
                    },
                },
                _ => Split {
                    constant: zero,
                    linear: vec![zero; n],
                    nonlinear: e,
                },
            }
        }
    }

    /// `(K1 + L1·v + N1)(K2 + L2·v + N2)`: `K = K1 K2`, `L = K1 L2 + K2 L1`, the rest in `N`.
    fn product(&mut self, g: &mut Graph, a: &Split, b: &Split) -> Split {
        let n = self.vars.len();
        let constant = g.mul(&[a.constant, b.constant]);
        let linear = (0..n)
            .map(|j| {
                let x = g.mul(&[a.constant, b.linear[j]]);
                let y = g.mul(&[b.constant, a.linear[j]]);
                g.add(&[x, y])
            })
            .collect();
        let va = self.var_part(g, a);
        let vb = self.var_part(g, b);
        let t1 = g.mul(&[a.constant, b.nonlinear]);
        let t2 = g.mul(&[b.constant, a.nonlinear]);
        let t3 = g.mul(&[va, vb]);
        let nonlinear = g.add(&[t1, t2, t3]);
        Split {
            constant,
            linear,
            nonlinear,
        }
    }

    /// `L·v + N`: the part that vanishes with the variables' polynomial part.
    fn var_part(&mut self, g: &mut Graph, s: &Split) -> ExprId {
        let mut terms = vec![s.nonlinear];
        for (j, &l) in s.linear.iter().enumerate() {
            let v = g.sym(self.vars[j]);
            terms.push(g.mul(&[l, v]));
        }
        g.add(&terms)
    }
}

fn scale(g: &mut Graph, s: &Split, c: ExprId) -> Split {
    Split {
        constant: g.mul(&[s.constant, c]),
        linear: s.linear.iter().map(|&l| g.mul(&[l, c])).collect(),
        nonlinear: g.mul(&[s.nonlinear, c]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::parse_in;

    #[test]
    fn splits_polynomial_and_nonlinear_parts() {
        let mut g = Graph::new();
        let e = parse_in(&mut g, "a * x + b * (x + y) * (1 + x) + sin(y) + c");
        let x = g.sym_id("x");
        let y = g.sym_id("y");
        let mut s = Splitter::new(&g, &[x, y]);
        let sp = s.split(&mut g, e);
        let expect_k = parse_in(&mut g, "c");
        let expect_lx = parse_in(&mut g, "a + b");
        let expect_ly = parse_in(&mut g, "b");
        let expect_n = parse_in(&mut g, "b * x * (x + y) + sin(y)");
        assert_eq!(sp.constant, expect_k, "{}", g.show(sp.constant));
        assert_eq!(sp.linear[0], expect_lx, "{}", g.show(sp.linear[0]));
        assert_eq!(sp.linear[1], expect_ly, "{}", g.show(sp.linear[1]));
        assert_eq!(sp.nonlinear, expect_n, "{}", g.show(sp.nonlinear));
    }
}
