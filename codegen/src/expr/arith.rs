//! The simplifying constructors of the graph: sums, products, powers, calls and switches in
//! their canonical forms (see the [module docs](super)).

use super::{ExprId, Func, Graph, MAX_MERGED_TERMS, Node};
use std::collections::BTreeMap;

impl Graph {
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
}
