//! The harness of `properties.rs`: the random expression trees [`E`], their direct evaluation
//! with a running rounding-error bound ([`ev`]), the strategies and the seeded runner ([`run`]).

use codegen::expr::SymId;
use codegen::text::parse_expr;
use codegen::{ExprId, Graph};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::cell::Cell;

/// The symbols of the generated trees.
pub const NAMES: [&str; 3] = ["x", "y", "z"];
/// The unit roundoff of `f64`.
pub const U: f64 = f64::EPSILON / 2.0;
/// Allowed difference between two evaluations, in units of the direct tree's error bound.
pub const ROUNDING_FACTOR: f64 = 64.0;
/// A switching argument must exceed its error bound by this factor for a point to be used.
pub const SWITCH_MARGIN: f64 = 1e6;
/// Direct values above this are not compared (overflow territory for `exp(exp(..))`).
pub const HUGE: f64 = 1e8;
/// The fraction of generated points each property must actually check.
pub const MIN_CHECKED: f64 = 0.6;
/// Test cases per property (each with several points).
pub const CASES: u32 = 512;

/// Functions of one argument that are defined everywhere.
#[derive(Clone, Copy, Debug)]
pub enum F1 {
    Sin,
    Cos,
    Atan,
    Exp,
    Abs,
    Sign,
}

/// The comparison of an `if`.
#[derive(Clone, Copy, Debug)]
pub enum Cmp {
    Ge,
    Gt,
    Le,
    Lt,
}

/// An unsimplified expression tree.
#[derive(Clone, Debug)]
pub enum E {
    /// `NAMES[i]`.
    Sym(usize),
    /// A non-negative literal.
    Num(f64),
    Neg(Box<E>),
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    /// `a / b`, `b` positive by construction.
    Div(Box<E>, Box<E>),
    /// `a ^ k`; `a` positive by construction when `k < 0`.
    Powi(Box<E>, i32),
    /// `a ^ r`, `a` positive by construction.
    Powf(Box<E>, f64),
    /// `a ^ b`, `a` positive and `b` bounded by construction.
    PowSym(Box<E>, Box<E>),
    Call(F1, Box<E>),
    /// `ln(a)`, `a` positive by construction.
    Ln(Box<E>),
    /// `sqrt(a)`, `a` positive by construction.
    Sqrt(Box<E>),
    /// `if l cmp r { a } else { b }`.
    If(Cmp, Box<E>, Box<E>, Box<E>, Box<E>),
}

pub fn bx(e: E) -> Box<E> {
    Box::new(e)
}

/// A positive expression built from `e`: `1 + e^2`, `exp(e)`, `0.5 + abs(e)` or the product
/// `(−(1 + e^2)) (−(0.5 + abs(e)))` of two negative factors (which a rewrite such as
/// `(a b)^r = a^r b^r` must not split for non-integer `r`).
pub fn positive(e: E, kind: u8) -> E {
    let square = |e: E| E::Add(bx(E::Num(1.0)), bx(E::Powi(bx(e), 2)));
    let abs = |e: E| E::Add(bx(E::Num(0.5)), bx(E::Call(F1::Abs, bx(e))));
    match kind % 4 {
        0 => square(e),
        1 => E::Call(F1::Exp, bx(e)),
        2 => abs(e),
        _ => E::Mul(bx(E::Neg(bx(square(e.clone())))), bx(E::Neg(bx(abs(e))))),
    }
}

/// The tree as DSL text, every compound subexpression parenthesised.
pub fn render(e: &E) -> String {
    match e {
        E::Sym(i) => NAMES[*i].to_string(),
        E::Num(v) => format!("{v:?}"),
        E::Neg(a) => format!("(-{})", render(a)),
        E::Add(a, b) => format!("({} + {})", render(a), render(b)),
        E::Sub(a, b) => format!("({} - {})", render(a), render(b)),
        E::Mul(a, b) => format!("({} * {})", render(a), render(b)),
        E::Div(a, b) => format!("({} / {})", render(a), render(b)),
        E::Powi(a, k) => format!("({}^{k})", render(a)),
        E::Powf(a, r) => format!("({}^{r:?})", render(a)),
        E::PowSym(a, b) => format!("({}^{})", render(a), render(b)),
        E::Call(f, a) => {
            let name = match f {
                F1::Sin => "sin",
                F1::Cos => "cos",
                F1::Atan => "atan",
                F1::Exp => "exp",
                F1::Abs => "abs",
                F1::Sign => "sign",
            };
            format!("{name}({})", render(a))
        }
        E::Ln(a) => format!("ln({})", render(a)),
        E::Sqrt(a) => format!("sqrt({})", render(a)),
        E::If(c, l, r, a, b) => {
            let op = match c {
                Cmp::Ge => ">=",
                Cmp::Gt => ">",
                Cmp::Le => "<=",
                Cmp::Lt => "<",
            };
            format!(
                "(if {} {op} {} {{ {} }} else {{ {} }})",
                render(l),
                render(r),
                render(a),
                render(b)
            )
        }
    }
}

/// `e` with symbol `var` replaced by `s`.
pub fn replace(e: &E, var: usize, s: &E) -> E {
    let r = |a: &E| bx(replace(a, var, s));
    match e {
        E::Sym(i) if *i == var => s.clone(),
        E::Sym(_) | E::Num(_) => e.clone(),
        E::Neg(a) => E::Neg(r(a)),
        E::Add(a, b) => E::Add(r(a), r(b)),
        E::Sub(a, b) => E::Sub(r(a), r(b)),
        E::Mul(a, b) => E::Mul(r(a), r(b)),
        E::Div(a, b) => E::Div(r(a), r(b)),
        E::Powi(a, k) => E::Powi(r(a), *k),
        E::Powf(a, k) => E::Powf(r(a), *k),
        E::PowSym(a, b) => E::PowSym(r(a), r(b)),
        E::Call(f, a) => E::Call(*f, r(a)),
        E::Ln(a) => E::Ln(r(a)),
        E::Sqrt(a) => E::Sqrt(r(a)),
        E::If(c, l, rr, a, b) => E::If(*c, r(l), r(rr), r(a), r(b)),
    }
}

/// A value with a first-order bound on its rounding error, its derivative in the direction of
/// one symbol (forward mode, used to choose finite-difference steps), and the magnitude of its
/// polynomial expansion.
#[derive(Clone, Copy, Debug)]
pub struct Val {
    pub v: f64,
    /// First-order bound on the rounding error of `v`.
    pub err: f64,
    /// `∂v/∂(symbol Trace::dir)`.
    pub dv: f64,
    /// The value of the tree with sums, products and positive integer powers expanded and every
    /// term replaced by its absolute value (other nodes count as atoms of magnitude `|v|`): the
    /// scale of the rounding error of an evaluation in expanded form, as `linear::Splitter`
    /// produces.
    pub mag: f64,
}

/// What a direct evaluation records besides the value.
pub struct Trace {
    /// The symbol (index into [`NAMES`]) that `Val::dv` differentiates by.
    pub dir: usize,
    /// `(value, error bound)` of every `if` condition `l − r` and every argument of `sign` and
    /// `abs`, in tree order (both branches of an `if` are evaluated, so the list has the same
    /// length at every point).
    pub kinks: Vec<(f64, f64)>,
    /// The largest `|dv|` of any subexpression whose value reaches the result (not in the
    /// branch an `if` does not take).
    pub max_slope: f64,
    /// Whether the subexpression being evaluated reaches the result.
    pub live: bool,
}

impl Trace {
    pub fn new(dir: usize) -> Self {
        Self {
            dir,
            kinks: Vec::new(),
            max_slope: 0.0,
            live: true,
        }
    }

    /// Whether every switching argument is clearly away from zero.
    pub fn separated(&self) -> bool {
        self.kinks.iter().all(|&(c, e)| c.abs() > SWITCH_MARGIN * e)
    }

    /// The side of zero of every switching argument.
    pub fn signature(&self) -> Vec<bool> {
        self.kinks.iter().map(|&(c, _)| c > 0.0).collect()
    }
}

/// Evaluates `e` directly at `env` (values of `x, y, z`).
pub fn ev(e: &E, env: &[f64; 3], t: &mut Trace) -> Val {
    let r = ev_node(e, env, t);
    if t.live {
        t.max_slope = t.max_slope.max(r.dv.abs());
    }
    r
}

pub fn ev_node(e: &E, env: &[f64; 3], t: &mut Trace) -> Val {
    let leaf = |v: f64, dv: f64| Val {
        v,
        err: U * v.abs(),
        dv,
        mag: v.abs(),
    };
    match e {
        E::Sym(i) => leaf(env[*i], if *i == t.dir { 1.0 } else { 0.0 }),
        E::Num(v) => leaf(*v, 0.0),
        E::Neg(a) => {
            let a = ev(a, env, t);
            Val {
                v: -a.v,
                err: a.err,
                dv: -a.dv,
                mag: a.mag,
            }
        }
        E::Add(a, b) | E::Sub(a, b) => {
            let (a, b2) = (ev(a, env, t), ev(b, env, t));
            let sign = if matches!(e, E::Add(..)) { 1.0 } else { -1.0 };
            Val {
                v: a.v + sign * b2.v,
                err: a.err + b2.err + U * (a.v.abs() + b2.v.abs()),
                dv: a.dv + sign * b2.dv,
                mag: a.mag + b2.mag,
            }
        }
        E::Mul(a, b) => {
            let (a, b) = (ev(a, env, t), ev(b, env, t));
            let v = a.v * b.v;
            Val {
                v,
                err: b.v.abs() * a.err + a.v.abs() * b.err + U * v.abs(),
                dv: a.dv * b.v + a.v * b.dv,
                mag: a.mag * b.mag,
            }
        }
        E::Div(a, b) => {
            let (a, b) = (ev(a, env, t), ev(b, env, t));
            let v = a.v / b.v;
            Val {
                v,
                // |a| e_b / b², written so that b² cannot overflow.
                err: (a.err + v.abs() * b.err) / b.v.abs() + U * v.abs(),
                dv: (a.dv - v * b.dv) / b.v,
                mag: a.mag / b.v.abs(),
            }
        }
        E::Powi(a, n) => {
            let a = ev(a, env, t);
            let v = a.v.powi(*n);
            let n = f64::from(*n);
            // The slope n a^(n−1) is 0 at a = 0 (n ≥ 2 there: negative powers take positive bases).
            let (err, dv) = if a.v == 0.0 {
                (0.0, 0.0)
            } else {
                relative(n * v, a)
            };
            Val {
                v,
                err: err + (n.abs() + 1.0) * U * v.abs(),
                dv,
                mag: if n > 0.0 { a.mag.powf(n) } else { v.abs() },
            }
        }
        E::Powf(a, r) => {
            let a = ev(a, env, t);
            let v = a.v.powf(*r);
            let (err, dv) = relative(r * v, a);
            Val {
                v,
                err: err + 2.0 * U * v.abs(),
                dv,
                mag: v.abs(),
            }
        }
        E::PowSym(a, b) => {
            let (a, b) = (ev(a, env, t), ev(b, env, t));
            let v = a.v.powf(b.v);
            let (ea, da) = relative(v * b.v, a);
            let db = v * a.v.ln();
            Val {
                v,
                err: ea + db.abs() * b.err + 2.0 * U * v.abs(),
                dv: da + db * b.dv,
                mag: v.abs(),
            }
        }
        E::Call(f, a) => {
            let a = ev(a, env, t);
            let (v, slope) = match f {
                F1::Sin => (a.v.sin(), a.v.cos()),
                F1::Cos => (a.v.cos(), -a.v.sin()),
                F1::Atan => (a.v.atan(), 1.0 / (1.0 + a.v * a.v)),
                F1::Exp => (a.v.exp(), a.v.exp()),
                F1::Abs => {
                    t.kinks.push((a.v, a.err));
                    (a.v.abs(), a.v.signum())
                }
                F1::Sign => {
                    t.kinks.push((a.v, a.err));
                    let s = if a.v > 0.0 {
                        1.0
                    } else if a.v < 0.0 {
                        -1.0
                    } else {
                        0.0
                    };
                    (s, 0.0)
                }
            };
            Val {
                v,
                err: slope.abs() * a.err + U * v.abs(),
                dv: slope * a.dv,
                mag: v.abs(),
            }
        }
        E::Ln(a) => {
            let a = ev(a, env, t);
            let v = a.v.ln();
            Val {
                v,
                err: a.err / a.v.abs() + U * v.abs(),
                dv: a.dv / a.v,
                mag: v.abs(),
            }
        }
        E::Sqrt(a) => {
            let a = ev(a, env, t);
            let v = a.v.sqrt();
            Val {
                v,
                err: a.err / (2.0 * v) + U * v,
                dv: a.dv / (2.0 * v),
                mag: v.abs(),
            }
        }
        E::If(c, l, r, a, b) => {
            let (l, r) = (ev(l, env, t), ev(r, env, t));
            t.kinks
                .push((l.v - r.v, l.err + r.err + U * (l.v.abs() + r.v.abs())));
            let take_a = match c {
                Cmp::Ge => l.v >= r.v,
                Cmp::Gt => l.v > r.v,
                Cmp::Le => l.v <= r.v,
                Cmp::Lt => l.v < r.v,
            };
            let live = t.live;
            t.live = live && take_a;
            let a = ev(a, env, t);
            t.live = live && !take_a;
            let b = ev(b, env, t);
            t.live = live;
            let r = if take_a { a } else { b };
            Val {
                mag: r.v.abs(),
                ..r
            }
        }
    }
}

/// `(|c / a| · a.err, (c / a) · a.dv)` for a slope `c / a`, computed as `c · (x / a)` so that a
/// tiny `c` over a huge `a` does not underflow to zero before it meets a huge `x`.
pub fn relative(c: f64, a: Val) -> (f64, f64) {
    ((c * (a.err / a.v)).abs(), c * (a.dv / a.v))
}

/// Whether a direct value is usable as a reference: finite, not huge, and with at least six
/// correct digits by its error bound (relative to `max(1, |v|)`).
pub fn usable(d: Val) -> bool {
    d.v.is_finite() && d.err.is_finite() && d.v.abs() < HUGE && d.err <= 1e-6 * d.v.abs().max(1.0)
}

/// A leaf: a symbol or a small non-negative literal.
pub fn leaf() -> impl Strategy<Value = E> {
    prop_oneof![
        3 => (0..3usize).prop_map(E::Sym),
        1 => prop::sample::select(vec![0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0]).prop_map(E::Num),
    ]
}

/// Random trees of depth at most [`DEPTH`]: at every level a leaf with probability 1/4, else
/// a node over subtrees of the next level.
pub fn expr() -> BoxedStrategy<E> {
    tree(DEPTH)
}

/// Maximum depth of a generated tree (a `positive(..)` wrapper adds nodes, not a level).
pub const DEPTH: u32 = 5;

pub fn tree(depth: u32) -> BoxedStrategy<E> {
    if depth == 0 {
        return leaf().boxed();
    }
    let inner = tree(depth - 1);
    let pos = (inner.clone(), any::<u8>()).prop_map(|(e, k)| positive(e, k));
    let arith = prop_oneof![
        inner.clone().prop_map(|a| E::Neg(bx(a))),
        (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Add(bx(a), bx(b))),
        (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Sub(bx(a), bx(b))),
        (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Mul(bx(a), bx(b))),
        (inner.clone(), pos.clone()).prop_map(|(a, b)| E::Div(bx(a), bx(b))),
    ];
    let powers = prop_oneof![
        (inner.clone(), prop::sample::select(vec![2, 3])).prop_map(|(a, k)| E::Powi(bx(a), k)),
        (pos.clone(), prop::sample::select(vec![-1, -2])).prop_map(|(a, k)| E::Powi(bx(a), k)),
        (
            pos.clone(),
            prop::sample::select(vec![0.5, -0.5, 1.5, -1.5, 2.5, 0.25])
        )
            .prop_map(|(a, r)| E::Powf(bx(a), r)),
        (pos.clone(), inner.clone(), any::<bool>()).prop_map(|(a, b, s)| {
            let f = if s { F1::Sin } else { F1::Atan };
            E::PowSym(bx(a), bx(E::Call(f, bx(b))))
        }),
    ];
    let funcs = prop_oneof![
        (
            prop::sample::select(vec![F1::Sin, F1::Cos, F1::Atan, F1::Exp, F1::Abs, F1::Sign]),
            inner.clone()
        )
            .prop_map(|(f, a)| E::Call(f, bx(a))),
        pos.clone().prop_map(|a| E::Ln(bx(a))),
        pos.clone().prop_map(|a| E::Sqrt(bx(a))),
    ];
    let ifs = (
        prop::sample::select(vec![Cmp::Ge, Cmp::Gt, Cmp::Le, Cmp::Lt]),
        inner.clone(),
        inner.clone(),
        inner.clone(),
        inner,
    )
        .prop_map(|(c, l, r, a, b)| E::If(c, bx(l), bx(r), bx(a), bx(b)));
    let node = prop_oneof![4 => arith, 3 => powers, 3 => funcs, 1 => ifs];
    prop_oneof![1 => leaf(), 3 => node].boxed()
}

/// A few points of `[-2, 2]³`.
pub fn points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(prop::array::uniform3(-2.0..2.0f64), 4)
}

/// A parsed tree: the graph, the tree's id and the symbols of `x, y, z`.
pub struct Parsed {
    pub g: Graph,
    pub id: ExprId,
    pub syms: [SymId; 3],
}

pub fn parse(e: &E) -> Result<Parsed, TestCaseError> {
    let mut g = Graph::new();
    let syms = NAMES.map(|n| g.sym_id(n));
    let text = render(e);
    let id = parse_expr(&mut g, &text)
        .map_err(|m| TestCaseError::fail(format!("`{text}` does not parse: {m}")))?;
    Ok(Parsed { g, id, syms })
}

/// The environment of `Graph::eval` for a point (NaN for any other symbol).
pub fn env(syms: &[SymId; 3], p: &[f64; 3]) -> impl Fn(SymId) -> f64 {
    let (syms, p) = (*syms, *p);
    move |s| syms.iter().position(|&t| t == s).map_or(f64::NAN, |i| p[i])
}

/// Counts of checked and skipped points of one property.
#[derive(Default)]
pub struct Tally {
    pub checked: Cell<u32>,
    pub skipped: Cell<u32>,
}

impl Tally {
    pub fn check(&self) {
        self.checked.set(self.checked.get() + 1);
    }
    pub fn skip(&self) {
        self.skipped.set(self.skipped.get() + 1);
    }
}

/// Runs `test` on `CASES` seeded cases of `strategy`, then asserts that at least
/// `MIN_CHECKED` of the points were checked.
pub fn run<S: Strategy>(
    name: &str,
    seed: u8,
    strategy: S,
    test: impl Fn(S::Value, &Tally) -> Result<(), TestCaseError>,
) {
    let config = Config {
        failure_persistence: None,
        ..Config::with_cases(CASES)
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let tally = Tally::default();
    if let Err(e) = runner.run(&strategy, |v| test(v, &tally)) {
        panic!("property `{name}` (seed {seed}): {e}");
    }
    let (c, s) = (tally.checked.get(), tally.skipped.get());
    let frac = f64::from(c) / f64::from(c + s).max(1.0);
    eprintln!("property `{name}`: {CASES} cases, {c} points checked, {s} skipped");
    assert!(
        frac >= MIN_CHECKED,
        "property `{name}`: only {c} of {} points were checked; the generator produces too \
         many points near switching points or overflow",
        c + s
    );
}
