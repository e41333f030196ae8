//! The one walk over the expressions of a derived system, shared by the Rust emitter
//! ([`crate::emit`]) and the C emitter ([`crate::emit_c`]): common subexpressions bound once
//! ([`crate::cse`]), sums and products taken apart into terms and factors in one fixed order,
//! negative powers moved to a denominator. Only the spelling differs between the targets: it
//! is the [`Syntax`] trait, so the two emitters evaluate the same operations in the same
//! order by construction.

use crate::cse::{self, Plan};
use crate::expr::{ExprId, Func, Graph, Node, SymId};
use std::collections::{BTreeSet, HashMap};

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
    let mut w = Walk::new(g, roots, syntax);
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
}

impl<'a, S: Syntax> Walk<'a, S> {
    fn new(g: &'a Graph, roots: &[ExprId], syntax: S) -> Self {
        Self {
            g,
            plan: cse::plan(g, roots),
            temps: HashMap::new(),
            used: BTreeSet::new(),
            syntax,
        }
    }

    /// The bindings of shared subexpressions, in order.
    fn bindings(&mut self) -> Vec<S::Stmt> {
        let bound = self.plan.bound.clone();
        let mut out = Vec::with_capacity(bound.len());
        for id in bound {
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
                let p = self.expr(*pos);
                let n = self.expr(*neg);
                let z = if zero == pos {
                    AtZero::Pos
                } else if zero == neg {
                    AtZero::Neg
                } else {
                    AtZero::Own(self.expr(*zero))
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
        fs.sort_by_key(|&f| {
            let base = match g.node(f) {
                Node::Pow(b, e) if g.as_num(*e).is_some_and(|k| k < 0.0) => *b,
                _ => f,
            };
            match (g.node(base), self.temps.get(&base)) {
                (Node::Sym(s), _) => (0, s.0 as usize),
                (_, Some(_)) => (1, base.index()),
                _ => (2, base.index()),
            }
        });
        for &f in &fs {
            if !self.temps.contains_key(&f)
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
