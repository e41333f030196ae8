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

mod arith;
mod eval;
mod show;

pub use eval::{DepCache, pow_eval};
pub use show::Show;

use std::collections::HashMap;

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

/// What a symbol of a [`Graph`] stands for: a name as declared, or the time derivative of
/// another symbol (`der(x)`, made by [`Graph::der_sym_id`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SymKind {
    /// A name: a parameter, state, input or unknown.
    Name,
    /// The time derivative of the symbol given.
    Der(SymId),
}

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
    /// What each symbol stands for, by symbol index.
    kinds: Vec<SymKind>,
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

    /// What symbol `s` stands for.
    pub fn sym_kind(&self, s: SymId) -> SymKind {
        self.kinds[s.0 as usize]
    }

    /// Whether symbol `s` is a time derivative.
    pub fn is_der(&self, s: SymId) -> bool {
        matches!(self.sym_kind(s), SymKind::Der(_))
    }

    /// The symbol called `name`, created on first use.
    pub fn sym_id(&mut self, name: &str) -> SymId {
        self.sym_of_kind(name, SymKind::Name)
    }

    /// The symbol of the time derivative of `of` (displayed `der(name)`), created on first use.
    pub fn der_sym_id(&mut self, of: SymId) -> SymId {
        let name = format!("der({})", self.sym_name(of));
        self.sym_of_kind(&name, SymKind::Der(of))
    }

    fn sym_of_kind(&mut self, name: &str, kind: SymKind) -> SymId {
        if let Some(&s) = self.sym_map.get(name) {
            return s;
        }
        let s = SymId(self.names.len() as u32);
        self.names.push(name.to_string());
        self.kinds.push(kind);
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

    /// A display wrapper for `id`.
    pub fn show(&self, id: ExprId) -> Show<'_> {
        Show { g: self, id }
    }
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
