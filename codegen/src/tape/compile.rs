//! Compilation of expressions into a [`Program`]: the register [`Layout`] and the
//! [`Compiler`], the Rust emitter's term walk with instructions instead of tokens (constants
//! folded, only the taken branch of a piecewise term run).

use super::program::{Cond, Op, Program, Reg, SUB, Val};
use crate::cse::{self, Plan};
use crate::emit::walk::coef_factors;
use crate::expr::{ExprId, Func, Graph, Node, SymId};
use std::collections::HashMap;

/// Register numbers of the symbols: parameters, states, inputs, derivatives, unknowns, in that
/// order from register 0; temporaries follow.
#[derive(Clone, Debug)]
pub(super) struct Layout {
    pub(super) np: usize,
    pub(super) n: usize,
    pub(super) nu: usize,
    pub(super) ny: usize,
    pub(super) regs: HashMap<SymId, Reg>,
}

impl Layout {
    pub(super) fn p(&self) -> usize {
        0
    }
    pub(super) fn x(&self) -> usize {
        self.np
    }
    pub(super) fn u(&self) -> usize {
        self.np + self.n
    }
    pub(super) fn xd(&self) -> usize {
        self.np + self.n + self.nu
    }
    pub(super) fn y(&self) -> usize {
        self.np + 2 * self.n + self.nu
    }
    pub(super) fn fixed(&self) -> usize {
        self.y() + self.ny
    }
}

/// The compiler of one function: the emitter's [`crate::emit`] `Emitter`, with instructions
/// instead of tokens.
pub(super) struct Compiler<'a> {
    g: &'a Graph,
    layout: &'a Layout,
    plan: Plan,
    temps: HashMap<ExprId, Val>,
    ops: Vec<Op>,
    args: Vec<Reg>,
    next: Reg,
    uses_ders: bool,
}

impl<'a> Compiler<'a> {
    pub(super) fn new(g: &'a Graph, layout: &'a Layout, roots: &[ExprId]) -> Self {
        Self {
            g,
            layout,
            plan: cse::plan(g, roots),
            temps: HashMap::new(),
            ops: Vec::new(),
            args: Vec::new(),
            next: u32::try_from(layout.fixed()).expect("register overflow"),
            uses_ders: false,
        }
    }

    /// Compiles a whole function: its shared subexpressions, then each root.
    pub(super) fn program(g: &Graph, layout: &Layout, roots: &[(usize, ExprId)]) -> Program {
        let ids: Vec<ExprId> = roots.iter().map(|r| r.1).collect();
        let mut c = Compiler::new(g, layout, &ids);
        for id in c.plan.bound.clone() {
            let v = c.node(id);
            c.temps.insert(id, v);
        }
        let outs = roots.iter().map(|&(i, id)| (i, c.expr(id))).collect();
        Program {
            nregs: c.next as usize,
            ops: c.ops,
            args: c.args,
            outs,
            uses_ders: c.uses_ders,
        }
    }

    pub(super) fn fresh(&mut self) -> Reg {
        let r = self.next;
        assert!(r < SUB, "register overflow");
        self.next += 1;
        r
    }

    /// `v` in a register (a constant is loaded into a fresh one).
    pub(super) fn reg(&mut self, v: Val) -> Reg {
        match v {
            Val::R(r) => r,
            Val::K(k) => {
                let d = self.fresh();
                self.ops.push(Op::Const { d, k });
                d
            }
        }
    }

    pub(super) fn unary(&mut self, a: Val, fold: fn(f64) -> f64, op: fn(Reg, Reg) -> Op) -> Val {
        match a {
            Val::K(k) => Val::K(fold(k)),
            Val::R(a) => {
                let d = self.fresh();
                self.ops.push(op(d, a));
                Val::R(d)
            }
        }
    }

    /// Appends operand registers to the side table; returns `(at, len)`.
    pub(super) fn operands(&mut self, regs: &[Reg]) -> (u32, u32) {
        let at = u32::try_from(self.args.len()).expect("program too long");
        self.args.extend_from_slice(regs);
        (at, regs.len() as u32)
    }

    /// `k * f₀ * f₁ * …`, multiplied left to right (with `k = 1` exactly the product of the
    /// factors, as `1 · f₀ = f₀`).
    pub(super) fn product(&mut self, mut k: f64, fs: &[Val]) -> Val {
        let mut fs = fs;
        // Leading constants fold in the same order the emitted code multiplies them.
        while let Some((&Val::K(c), rest)) = fs.split_first() {
            k *= c;
            fs = rest;
        }
        if fs.is_empty() {
            return Val::K(k);
        }
        let regs: Vec<Reg> = fs.iter().map(|&f| self.reg(f)).collect();
        let d = self.fresh();
        let op = match (k, &regs[..]) {
            (1.0, &[a]) => return Val::R(a),
            (-1.0, &[a]) => Op::Neg { d, a },
            (k, &[a]) => Op::MulK { d, a, k },
            (1.0, &[a, b]) => Op::Mul { d, a, b },
            (k, regs) => {
                let (at, len) = self.operands(regs);
                Op::Prod { d, k, at, len }
            }
        };
        self.ops.push(op);
        Val::R(d)
    }

    /// `t₀ ± t₁ ± …`, left to right (`true` subtracts; the first term is never subtracted).
    pub(super) fn sum(&mut self, ts: &[(Val, bool)]) -> Val {
        let Some((&(first, _), rest)) = ts.split_first() else {
            return Val::K(0.0);
        };
        if rest.is_empty() {
            return first;
        }
        if let Val::K(k) = first
            && rest.iter().all(|t| matches!(t.0, Val::K(_)))
        {
            let v = rest.iter().fold(k, |acc, &(t, sub)| {
                let Val::K(t) = t else { unreachable!() };
                if sub { acc - t } else { acc + t }
            });
            return Val::K(v);
        }
        let regs: Vec<Reg> = rest
            .iter()
            .map(|&(t, sub)| self.reg(t) | if sub { SUB } else { 0 })
            .collect();
        let d = self.fresh();
        let op = match (first, &regs[..]) {
            (Val::K(k), &[a]) if a & SUB == 0 => Op::AddK { d, a, k },
            (Val::R(a), &[b]) if b & SUB == 0 => Op::Add { d, a, b },
            (Val::R(a), &[b]) => Op::Sub { d, a, b: b & !SUB },
            (Val::K(k), regs) => {
                let (at, len) = self.operands(regs);
                Op::SumK { d, k, at, len }
            }
            (Val::R(a), regs) => {
                let mut all = vec![a];
                all.extend_from_slice(regs);
                let (at, len) = self.operands(&all);
                Op::Sum { d, at, len }
            }
        };
        self.ops.push(op);
        Val::R(d)
    }

    /// `a / b`.
    pub(super) fn div(&mut self, a: Val, b: Val) -> Val {
        match (a, b) {
            (Val::K(x), Val::K(y)) => Val::K(x / y),
            (Val::K(k), Val::R(a)) => {
                let d = self.fresh();
                self.ops.push(Op::KDiv { d, k, a });
                Val::R(d)
            }
            (a, b) => {
                let (a, b) = (self.reg(a), self.reg(b));
                let d = self.fresh();
                self.ops.push(Op::Div { d, a, b });
                Val::R(d)
            }
        }
    }

    pub(super) fn powi(&mut self, a: Val, n: i32) -> Val {
        match (a, n) {
            (Val::K(k), _) => Val::K(k.powi(n)),
            (Val::R(a), 2) => {
                let d = self.fresh();
                self.ops.push(Op::Sq { d, a });
                Val::R(d)
            }
            (Val::R(a), n) => {
                let d = self.fresh();
                self.ops.push(Op::Powi { d, a, n });
                Val::R(d)
            }
        }
    }

    pub(super) fn sqrt(&mut self, a: Val) -> Val {
        self.unary(a, f64::sqrt, |d, a| Op::Sqrt { d, a })
    }

    pub(super) fn powf(&mut self, a: Val, b: Val) -> Val {
        match (a, b) {
            (Val::K(x), Val::K(y)) => Val::K(x.powf(y)),
            (Val::R(a), Val::K(k)) => {
                let d = self.fresh();
                self.ops.push(Op::PowfK { d, a, k });
                Val::R(d)
            }
            (a, b) => {
                let (a, b) = (self.reg(a), self.reg(b));
                let d = self.fresh();
                self.ops.push(Op::Powf { d, a, b });
                Val::R(d)
            }
        }
    }

    pub(super) fn call(&mut self, f: Func, a: Val) -> Val {
        let op: fn(Reg, Reg) -> Op = match f {
            Func::Sin => |d, a| Op::Sin { d, a },
            Func::Cos => |d, a| Op::Cos { d, a },
            Func::Tan => |d, a| Op::Tan { d, a },
            Func::Atan => |d, a| Op::Atan { d, a },
            Func::Exp => |d, a| Op::Exp { d, a },
            Func::Ln => |d, a| Op::Ln { d, a },
            Func::Abs => |d, a| Op::Abs { d, a },
            Func::Sign => |d, a| Op::Sign { d, a },
        };
        match a {
            // `Func::eval` is the emitted method call (and `ctc_runtime::sign` for `sign`).
            Val::K(k) => Val::K(f.eval(k)),
            Val::R(a) => {
                let d = self.fresh();
                self.ops.push(op(d, a));
                Val::R(d)
            }
        }
    }

    /// `d = v` (a branch's result into the switch's register). A result that the branch's
    /// last instruction computed into a register of its own (`v ≥ first.0`, the first register
    /// the branch allocated), in a branch without jumps (from instruction `first.1`; a nested
    /// `if` writes its result from several places), is computed into `d` instead.
    pub(super) fn assign(&mut self, d: Reg, v: Val, first: (Reg, usize)) {
        match v {
            Val::R(a) => {
                let straight = self.ops[first.1..]
                    .iter()
                    .all(|o| !matches!(o, Op::SkipUnless { .. } | Op::Jump { .. }));
                if a >= first.0
                    && straight
                    && let Some(dst) = self.ops.last_mut().and_then(Op::dst_mut)
                    && *dst == a
                {
                    *dst = d;
                } else {
                    self.ops.push(Op::Move { d, a });
                }
            }
            Val::K(k) => self.ops.push(Op::Const { d, k }),
        }
    }

    pub(super) fn expr(&mut self, id: ExprId) -> Val {
        if let Some(&v) = self.temps.get(&id) {
            return v;
        }
        self.node(id)
    }

    pub(super) fn node(&mut self, id: ExprId) -> Val {
        let g = self.g;
        match g.node(id) {
            Node::Num(b) => Val::K(f64::from_bits(*b)),
            Node::Sym(s) => {
                let r = self.layout.regs[s];
                let xd = self.layout.xd() as Reg;
                if (xd..xd + self.layout.n as Reg).contains(&r) {
                    self.uses_ders = true;
                }
                Val::R(r)
            }
            Node::Add(ts) => {
                let mut terms = Vec::with_capacity(ts.len());
                for (i, &t) in ts.iter().enumerate() {
                    // A bound term is used by name (with its sign inside the binding).
                    if let Some(&v) = self.temps.get(&t) {
                        terms.push((v, false));
                        continue;
                    }
                    let (c, fs) = coef_factors(g, t);
                    if i > 0 && c < 0.0 {
                        let v = self.term(-c, &fs);
                        terms.push((v, true));
                    } else {
                        let v = self.term(c, &fs);
                        terms.push((v, false));
                    }
                }
                self.sum(&terms)
            }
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
                match g.as_num(*e) {
                    // As emitted: `powi` for integer exponents within `i32`, `sqrt` for 0.5.
                    Some(k) if k.fract() == 0.0 && k.abs() <= i32::MAX as f64 => {
                        self.powi(base, k as i32)
                    }
                    Some(0.5) => self.sqrt(base),
                    _ => {
                        let ex = self.expr(*e);
                        self.powf(base, ex)
                    }
                }
            }
            Node::Call(f, a) => {
                let arg = self.expr(*a);
                self.call(*f, arg)
            }
            Node::Switch { c, pos, zero, neg } => {
                let cv = self.expr(*c);
                if let Val::K(k) = cv {
                    // The emitted `if` chain with a constant condition.
                    let take = if zero == pos {
                        if k >= 0.0 { *pos } else { *neg }
                    } else if zero == neg {
                        if k > 0.0 { *pos } else { *neg }
                    } else if k > 0.0 {
                        *pos
                    } else if k < 0.0 {
                        *neg
                    } else {
                        *zero
                    };
                    return self.expr(take);
                }
                let c = self.reg(cv);
                let d = self.fresh();
                // `if c >= 0 { pos } else { neg }`, `if c > 0 { pos } else { neg }`, or
                // `if c > 0 { pos } else if c < 0 { neg } else { zero }`: only the taken
                // branch's own instructions run, as in the emitted code.
                let (test, rest) = if zero == pos {
                    (Cond::Ge, vec![*neg])
                } else if zero == neg {
                    (Cond::Gt, vec![*neg])
                } else {
                    (Cond::Gt, vec![*neg, *zero])
                };
                let mut ends = Vec::new();
                let skip = self.ops.len();
                self.ops.push(Op::Jump { to: 0 });
                let first = (self.next, self.ops.len());
                let v = self.expr(*pos);
                self.assign(d, v, first);
                ends.push(self.ops.len());
                self.ops.push(Op::Jump { to: 0 });
                self.patch_skip(skip, c, test);
                if let [n, z] = rest[..] {
                    let skip = self.ops.len();
                    self.ops.push(Op::Jump { to: 0 });
                    let first = (self.next, self.ops.len());
                    let v = self.expr(n);
                    self.assign(d, v, first);
                    ends.push(self.ops.len());
                    self.ops.push(Op::Jump { to: 0 });
                    self.patch_skip(skip, c, Cond::Lt);
                    let first = (self.next, self.ops.len());
                    let v = self.expr(z);
                    self.assign(d, v, first);
                } else {
                    let first = (self.next, self.ops.len());
                    let v = self.expr(rest[0]);
                    self.assign(d, v, first);
                }
                let end = self.here();
                for e in ends {
                    self.ops[e] = Op::Jump { to: end };
                }
                Val::R(d)
            }
        }
    }

    pub(super) fn here(&self) -> u32 {
        u32::try_from(self.ops.len()).expect("program too long")
    }

    /// Makes the placeholder at `at` skip to here unless `cond(c)`.
    pub(super) fn patch_skip(&mut self, at: usize, c: Reg, cond: Cond) {
        let to = self.here();
        self.ops[at] = Op::SkipUnless { c, cond, to };
    }

    /// `c * f1 * f2 / (d1 * d2)`, as the emitter's `term`: numerator factors in display order,
    /// then the denominators from negative powers.
    pub(super) fn term(&mut self, c: f64, fs: &[ExprId]) -> Val {
        let g = self.g;
        let mut num: Vec<Val> = Vec::new();
        let mut den: Vec<Val> = Vec::new();
        if c.abs() != 1.0 || fs.is_empty() {
            num.push(Val::K(c.abs()));
        }
        let mut fs = fs.to_vec();
        fs.sort_by_key(|&f| {
            let base = match g.node(f) {
                Node::Pow(b, e) if g.as_num(*e).is_some_and(|k| k < 0.0) => *b,
                _ => f,
            };
            match (g.node(base), self.temps.contains_key(&base)) {
                (Node::Sym(s), _) => (0, s.0 as usize),
                (_, true) => (1, base.index()),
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
                    base
                } else if k.fract() == 0.0 && -k <= i32::MAX as f64 {
                    self.powi(base, -k as i32)
                } else if k == -0.5 {
                    self.sqrt(base)
                } else {
                    self.powf(base, Val::K(-k))
                };
                den.push(d);
                continue;
            }
            let v = self.expr(f);
            num.push(v);
        }
        // `-(c · f₀ · …)` is `(−c) · f₀ · …` exactly (rounding is symmetric), and likewise
        // `-(n / d)` is `(−n) / d`.
        let sign = if c < 0.0 { -1.0 } else { 1.0 };
        let numer = match num.split_first() {
            Some((&Val::K(k), rest)) => self.product(sign * k, rest),
            Some(_) => self.product(sign, &num),
            None => Val::K(sign),
        };
        if den.is_empty() {
            return numer;
        }
        let denom = self.product(1.0, &den);
        self.div(numer, denom)
    }
}

/// A matrix function's program: the non-zero entries, at column-major positions.
pub(super) fn matrix_program(
    g: &Graph,
    layout: &Layout,
    entries: &[Vec<ExprId>],
    rows: usize,
) -> Program {
    let mut roots = Vec::new();
    for (i, row) in entries.iter().enumerate() {
        for (j, &e) in row.iter().enumerate() {
            if !g.is_num(e, 0.0) {
                roots.push((i + j * rows, e));
            }
        }
    }
    Compiler::program(g, layout, &roots)
}

pub(super) fn vector_program(g: &Graph, layout: &Layout, entries: &[ExprId]) -> Program {
    let roots: Vec<(usize, ExprId)> = entries.iter().copied().enumerate().collect();
    Compiler::program(g, layout, &roots)
}
