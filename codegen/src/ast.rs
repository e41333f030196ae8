//! The typed syntax tree of a model, as the user wrote it; every name keeps its token (and so
//! its span) for diagnostics.

use proc_macro2::{Ident, Span};

/// A whole model source: shared functions and one model.
#[derive(Clone, Debug)]
pub struct ModelSource {
    /// Top-level `fn` items (from the file or its includes), shared by the model.
    pub fns: Vec<FnDef>,
    /// The model.
    pub model: ModelDef,
    /// Files that were included (for rebuild tracking), as given to the resolver.
    pub includes: Vec<String>,
    /// New values for the model's `const`s (`include "file" with N = 4;`, or given by a tool),
    /// applied by [`crate::families::expand`].
    pub overrides: Vec<(Ident, Expr)>,
    /// Whether the expansion dropped statements after an error (a `for` or a family whose
    /// range is bad), so that the equation count is not checked (it would only repeat that
    /// error).
    pub incomplete: bool,
}

/// `pub model Name { ... }`.
#[derive(Clone, Debug)]
pub struct ModelDef {
    /// Doc comment lines.
    pub doc: Vec<String>,
    /// Whether `pub` was written.
    pub public: bool,
    /// The model's name.
    pub name: Ident,
    /// The declarations and equations, in source order.
    pub params: Vec<Decl>,
    /// `speed NAME;`
    pub speed: Option<Ident>,
    /// `const NAME = expr;`
    pub consts: Vec<(Ident, Expr)>,
    /// `states { ... }`
    pub states: Vec<Decl>,
    /// `inputs { ... }`
    pub inputs: Vec<Decl>,
    /// `unknowns { ... }`
    pub unknowns: Vec<Decl>,
    /// `group NAME { states }` (a list entry may be a family `name[a..=b]`)
    pub groups: Vec<(Ident, Vec<Decl>)>,
    /// `fn` items inside the model.
    pub fns: Vec<FnDef>,
    /// `let NAME = expr;`
    pub lets: Vec<Let>,
    /// `require COND, "reason";`
    pub requires: Vec<Require>,
    /// `lhs == rhs;`
    pub equations: Vec<Equation>,
    /// `coordinates { ... }`: the generalised coordinates of a model written from energies
    /// (each brings a velocity state `q_dot`).
    pub coordinates: Vec<Decl>,
    /// `kinetic`, `potential`, `dissipation` and `virtual_work` statements, in source order.
    pub energies: Vec<Energy>,
    /// `for i in a..=b { ... }` at model level, each with where it stands among the other
    /// statements; [`crate::families`] expands them (empty after the expansion).
    pub fors: Vec<(StmtPos, For)>,
    /// `output NAME = expr;`: named outputs, in source order.
    pub outputs: Vec<OutputDef>,
    /// The span of the section keyword of each declaration list, for "where" diagnostics.
    pub body_span: Span,
}

/// A declared name with its doc comment.
#[derive(Clone, Debug)]
pub struct Decl {
    /// Doc comment text (lines joined by newlines).
    pub doc: String,
    /// The name.
    pub name: Ident,
    /// `name[a..=b]`: the family's index range (`None` for a plain name); the expansion
    /// ([`crate::families`]) turns a family into its members `name{a}`, …, `name{b}`.
    pub range: Option<Box<Range>>,
}

/// `/// doc [unit]` then `output NAME = expr;`: a named output `y = g(x, ẋ, u; p)`, an
/// expression over states, inputs, parameters, unknowns, `let`s and `der(state)`.
#[derive(Clone, Debug)]
pub struct OutputDef {
    /// Doc comment text (lines joined by newlines), often `description [unit]`.
    pub doc: String,
    /// The output's name.
    pub name: Ident,
    /// Its value.
    pub value: Expr,
}

/// An inclusive integer range `lo..=hi` (of a family, a `for` or a `sum`).
#[derive(Clone, Debug)]
pub struct Range {
    /// The first index (an integer const expression).
    pub lo: Expr,
    /// The last index (an integer const expression).
    pub hi: Expr,
}

/// `for var in lo..=hi { body }`: the body repeated for each index.
#[derive(Clone, Debug)]
pub struct For {
    /// The loop variable.
    pub var: Ident,
    /// The index range.
    pub range: Range,
    /// The repeated statements, in order.
    pub body: Vec<Stmt>,
}

/// A statement that a `for` repeats.
#[derive(Clone, Debug)]
pub enum Stmt {
    /// `let NAME = expr;` (also `let NAME[e] = expr;`)
    Let(Let),
    /// `require COND, "reason";`
    Require(Require),
    /// `lhs == rhs;`
    Equation(Equation),
    /// `kinetic`, `potential`, `dissipation` or `virtual_work EXPR;`
    Energy(Energy),
    /// A nested `for`.
    For(For),
}

/// Where a model-level `for` stands: how many `let`s, `require`s and equations precede it, so
/// that its expansion is spliced in source order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StmtPos {
    /// `let`s before it.
    pub lets: usize,
    /// `require`s before it.
    pub requires: usize,
    /// Equations before it.
    pub equations: usize,
    /// Energy statements (`kinetic`, `potential`, …) before it.
    pub energies: usize,
}

/// `sum(var in lo..=hi, body)`.
#[derive(Clone, Debug)]
pub struct Sum {
    /// The summation index.
    pub var: Ident,
    /// Its range (empty: the sum is 0).
    pub range: Range,
    /// The summand.
    pub body: Expr,
}

/// `fn name(args) { lets; requires; value }`.
#[derive(Clone, Debug)]
pub struct FnDef {
    /// The function's name.
    pub name: Ident,
    /// Parameter names.
    pub args: Vec<Ident>,
    /// The body.
    pub body: Block,
}

/// `let name = value;`
#[derive(Clone, Debug)]
pub struct Let {
    /// The defined name.
    pub name: Ident,
    /// `let name[e] = ...`: the index (the name defined is `name{value of e}`).
    pub index: Option<Box<Expr>>,
    /// Its value.
    pub value: Expr,
}

/// `require cond, "reason";` — a condition on parameters.
#[derive(Clone, Debug)]
pub struct Require {
    /// The condition.
    pub cond: Cond,
    /// Why it is required (may be empty).
    pub reason: String,
    /// The `require` keyword's span.
    pub span: Span,
}

/// `lhs == rhs;`
#[derive(Clone, Debug)]
pub struct Equation {
    /// Left-hand side.
    pub lhs: Expr,
    /// Right-hand side.
    pub rhs: Expr,
    /// The span of the equation's first token.
    pub span: Span,
}

/// Which sum an energy statement adds to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnergyKind {
    /// `kinetic EXPR;`: adds to the kinetic energy T.
    Kinetic,
    /// `potential EXPR;`: adds to the potential energy U.
    Potential,
    /// `dissipation EXPR;`: adds to the dissipation function D.
    Dissipation,
    /// `virtual_work EXPR;`: adds to the virtual work δW (linear in the `delta(...)` terms).
    VirtualWork,
}

impl EnergyKind {
    /// The keyword as written.
    pub fn keyword(self) -> &'static str {
        match self {
            EnergyKind::Kinetic => "kinetic",
            EnergyKind::Potential => "potential",
            EnergyKind::Dissipation => "dissipation",
            EnergyKind::VirtualWork => "virtual_work",
        }
    }

    /// The kind whose keyword is `word`.
    pub fn from_keyword(word: &str) -> Option<Self> {
        Some(match word {
            "kinetic" => EnergyKind::Kinetic,
            "potential" => EnergyKind::Potential,
            "dissipation" => EnergyKind::Dissipation,
            "virtual_work" => EnergyKind::VirtualWork,
            _ => return None,
        })
    }
}

/// `kinetic EXPR;` (or `potential`, `dissipation`, `virtual_work`): one term of an energy of
/// a model written from Lagrange's equations.
#[derive(Clone, Debug)]
pub struct Energy {
    /// Which energy it adds to.
    pub kind: EnergyKind,
    /// The term.
    pub value: Expr,
    /// The keyword's span.
    pub span: Span,
}

/// A block: `let`s and `require`s, then a value.
#[derive(Clone, Debug)]
pub struct Block {
    /// Local definitions, in order.
    pub lets: Vec<Let>,
    /// Requirements on the arguments (instantiated per call).
    pub requires: Vec<Require>,
    /// The block's value.
    pub value: Box<Expr>,
}

/// An expression with the spans of its first and last tokens.
///
/// Cloned and dropped without deep recursion, so a tree nested thousands deep (a long chain
/// of unary minus, `x^x^…`, a sum of thousands of terms) does not overflow the stack.
#[derive(Debug)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it starts.
    pub span: Span,
    /// Where it ends (its last token), so a diagnostic can underline the whole expression.
    pub end: Span,
}

impl Expr {
    /// Takes the kind out, leaving a childless placeholder (for [`Drop`]).
    pub(crate) fn take_kind(&mut self) -> ExprKind {
        std::mem::replace(&mut self.kind, ExprKind::Num(0.0))
    }
}

impl Clone for Expr {
    fn clone(&self) -> Self {
        crate::grow(|| Expr {
            kind: self.kind.clone(),
            span: self.span,
            end: self.end,
        })
    }
}

impl Drop for Expr {
    fn drop(&mut self) {
        // Children are detached onto a stack and dropped one level at a time.
        let mut stack = vec![self.take_kind()];
        while let Some(kind) = stack.pop() {
            match kind {
                ExprKind::Num(_) | ExprKind::Ident(_) | ExprKind::Error => {}
                ExprKind::Neg(mut a) | ExprKind::Index(_, mut a) => stack.push(a.take_kind()),
                ExprKind::Sum(sum) => {
                    let Sum {
                        mut range,
                        mut body,
                        ..
                    } = *sum;
                    stack.push(range.lo.take_kind());
                    stack.push(range.hi.take_kind());
                    stack.push(body.take_kind());
                }
                ExprKind::Bin(_, mut a, mut b) => {
                    stack.push(a.take_kind());
                    stack.push(b.take_kind());
                }
                ExprKind::Call(_, args) => {
                    stack.extend(args.into_iter().map(|mut a| a.take_kind()));
                }
                ExprKind::If(c, t, f) => {
                    let Cond {
                        mut lhs, mut rhs, ..
                    } = *c;
                    stack.push(lhs.take_kind());
                    stack.push(rhs.take_kind());
                    for b in [t, f] {
                        let Block {
                            lets,
                            requires,
                            mut value,
                        } = b;
                        stack.push(value.take_kind());
                        for mut l in lets {
                            stack.push(l.value.take_kind());
                        }
                        for r in requires {
                            let Cond {
                                mut lhs, mut rhs, ..
                            } = r.cond;
                            stack.push(lhs.take_kind());
                            stack.push(rhs.take_kind());
                        }
                    }
                }
            }
        }
    }
}

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^` (power)
    Pow,
}

/// Comparison operators in `if` conditions and `require`s.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CmpOp {
    /// `>=`
    Ge,
    /// `>`
    Gt,
    /// `<=`
    Le,
    /// `<`
    Lt,
}

impl CmpOp {
    /// The operator as written.
    pub fn as_str(self) -> &'static str {
        match self {
            CmpOp::Ge => ">=",
            CmpOp::Gt => ">",
            CmpOp::Le => "<=",
            CmpOp::Lt => "<",
        }
    }
}

/// `lhs op rhs`.
#[derive(Clone, Debug)]
pub struct Cond {
    /// Left side.
    pub lhs: Expr,
    /// Operator.
    pub op: CmpOp,
    /// Right side.
    pub rhs: Expr,
    /// The condition as written, for messages.
    pub text: String,
}

/// Expression kinds.
#[derive(Clone, Debug)]
pub enum ExprKind {
    /// A number literal.
    Num(f64),
    /// A name.
    Ident(Ident),
    /// `name(args)`: a built-in, `der`, or a user `fn`.
    Call(Ident, Vec<Expr>),
    /// `-e`
    Neg(Box<Expr>),
    /// `a op b`
    Bin(BinOp, Box<Expr>, Box<Expr>),
    /// `if cond { a } else { b }`
    If(Box<Cond>, Block, Block),
    /// `name[e]`: the identifier `name{value of e}` (resolved by [`crate::families`]).
    Index(Ident, Box<Expr>),
    /// `sum(i in a..=b, e)` (expanded by [`crate::families`]).
    Sum(Box<Sum>),
    /// An expression that did not parse (its error is already recorded): it has no value, and
    /// the checks that follow report nothing about it.
    Error,
}
