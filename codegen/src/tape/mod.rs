//! Run-time evaluation of a derived model: the [`System`] compiled once into flat register
//! programs ("tapes"), wrapped as [`RuntimeModel`], an implementation of `ctc_runtime::Model`
//! for a model file read while the program runs.
//!
//! Each function the Rust emitter ([`crate::emit`]) writes — `mass_matrix`, `linear_matrix`,
//! `nonlinear`, `residual`, `residual_jacobian`, `residual_input_jacobian`, each output, each
//! `require` — becomes one [`Program`]: a `Vec` of instructions over `f64` registers, with the
//! same roots, the same common subexpressions ([`crate::cse::plan`] on the same roots), and the
//! same arithmetic in the same order as the emitted code: a term `c · f₁ · f₂ / (d₁ · d₂)` with
//! its factors in the emitter's display order, sums left to right, integer powers by `powi`,
//! `x^0.5` by `sqrt`, a piecewise term by the emitted `if` chain (only the taken branch runs, as
//! in the emitted code), constants folded while compiling. The solve with `A` is the emitter's
//! block solve (unit rows read off, the other block by LU with partial pivoting in the same
//! operation order as nalgebra's `LU`, which `ctc_runtime::solve_mass` uses). So a run-time
//! model evaluates what the generated code evaluates, in the same floating-point operations;
//! `codegen/tests/tape.rs` checks it against the generated crate for every shipped model.
//!
//! Evaluation walks the instruction vector once per call (no recursion over the graph). The
//! registers and solve buffers live in one per-thread scratch vector, grown on first use, so no
//! call allocates after a thread's first (the model itself stays `Sync` for rayon).
//!
//! A [`RuntimeModel`]'s [`ModelInfo`] and the `require` texts are leaked (`Box::leak`) once, when
//! the model is built: `ctc_runtime::Model::info` returns `&'static` data, and a model loaded at
//! run time is expected to live until the process ends. Building many models in one process
//! leaks a few kilobytes per model.

use crate::ast::CmpOp;
use crate::cse::{self, Plan};
use crate::derive::System;
use crate::diag::Diagnostics;
use crate::expr::{ExprId, Func, Graph, Node, SymId};
use ctc_runtime::{Model, ModelInfo, ParamError, ParamInfo, StateGroup};
use proc_macro2::TokenStream;
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;
use std::str::FromStr;

/// A register index.
type Reg = u32;

/// The flag on an operand of [`Op::Sum`] that subtracts it.
const SUB: u32 = 1 << 31;

/// The comparison a conditional skip tests against zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cond {
    /// `c >= 0`
    Ge,
    /// `c > 0`
    Gt,
    /// `c < 0`
    Lt,
}

impl Cond {
    #[inline]
    fn holds(self, c: f64) -> bool {
        match self {
            Cond::Ge => c >= 0.0,
            Cond::Gt => c > 0.0,
            Cond::Lt => c < 0.0,
        }
    }
}

/// One instruction: `d` is the destination register, `a`, `b` operands, `k` an immediate.
#[rustfmt::skip]
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Const { d: Reg, k: f64 },
    Move { d: Reg, a: Reg },
    Add { d: Reg, a: Reg, b: Reg },
    Sub { d: Reg, a: Reg, b: Reg },
    Mul { d: Reg, a: Reg, b: Reg },
    Div { d: Reg, a: Reg, b: Reg },
    /// `k + a`
    AddK { d: Reg, a: Reg, k: f64 },
    /// `k * a`
    MulK { d: Reg, a: Reg, k: f64 },
    Neg { d: Reg, a: Reg },
    /// `k / a`
    KDiv { d: Reg, k: f64, a: Reg },
    /// `k * r[args[at]] * r[args[at + 1]] * …` (`len` operands), left to right.
    Prod { d: Reg, k: f64, at: u32, len: u32 },
    /// `r[args[at]] ± r[args[at + 1]] ± …`, left to right; an operand with [`SUB`] set is
    /// subtracted.
    Sum { d: Reg, at: u32, len: u32 },
    /// `k ± r[args[at]] ± …`, likewise.
    SumK { d: Reg, k: f64, at: u32, len: u32 },
    /// `a.powi(2)`, which is `a * a` exactly.
    Sq { d: Reg, a: Reg },
    Powi { d: Reg, a: Reg, n: i32 },
    Sqrt { d: Reg, a: Reg },
    Powf { d: Reg, a: Reg, b: Reg },
    PowfK { d: Reg, a: Reg, k: f64 },
    Sin { d: Reg, a: Reg },
    Cos { d: Reg, a: Reg },
    Tan { d: Reg, a: Reg },
    Atan { d: Reg, a: Reg },
    Exp { d: Reg, a: Reg },
    Ln { d: Reg, a: Reg },
    Abs { d: Reg, a: Reg },
    Sign { d: Reg, a: Reg },
    /// Unless `cond(r[c])`, continue at instruction `to`.
    SkipUnless { c: Reg, cond: Cond, to: u32 },
    /// Continue at instruction `to`.
    Jump { to: u32 },
}

impl Op {
    /// The destination register, for the instructions that write one.
    fn dst_mut(&mut self) -> Option<&mut Reg> {
        match self {
            Op::Const { d, .. }
            | Op::Move { d, .. }
            | Op::Add { d, .. }
            | Op::Sub { d, .. }
            | Op::Mul { d, .. }
            | Op::Div { d, .. }
            | Op::AddK { d, .. }
            | Op::MulK { d, .. }
            | Op::Neg { d, .. }
            | Op::KDiv { d, .. }
            | Op::Prod { d, .. }
            | Op::Sum { d, .. }
            | Op::SumK { d, .. }
            | Op::Sq { d, .. }
            | Op::Powi { d, .. }
            | Op::Sqrt { d, .. }
            | Op::Powf { d, .. }
            | Op::PowfK { d, .. }
            | Op::Sin { d, .. }
            | Op::Cos { d, .. }
            | Op::Tan { d, .. }
            | Op::Atan { d, .. }
            | Op::Exp { d, .. }
            | Op::Ln { d, .. }
            | Op::Abs { d, .. }
            | Op::Sign { d, .. } => Some(d),
            Op::SkipUnless { .. } | Op::Jump { .. } => None,
        }
    }
}

/// A compile-time value: a register or a folded constant.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Val {
    R(Reg),
    K(f64),
}

/// `v + r[a]`, or `v − r[a & !SUB]` when `a` has the [`SUB`] flag.
#[inline(always)]
fn signed_add(v: f64, a: u32, r: &[f64]) -> f64 {
    if a & SUB == 0 {
        v + r[a as usize]
    } else {
        v - r[(a & !SUB) as usize]
    }
}

/// One compiled function: its instructions and where its roots end up.
#[derive(Clone, Debug, Default)]
pub struct Program {
    ops: Vec<Op>,
    /// Operand lists of the n-ary instructions.
    args: Vec<u32>,
    /// `(output index, value)` for every root.
    outs: Vec<(usize, Val)>,
    /// Highest register written, plus one.
    nregs: usize,
    /// Whether it reads the derivative registers (`ẋ`), which must then hold `f(x, u)`.
    uses_ders: bool,
}

impl Program {
    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether the program has no instructions (all its roots are constants or symbols).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Runs the instructions on the register file.
    #[inline]
    fn run(&self, r: &mut [f64]) {
        let ops = &self.ops[..];
        let args = &self.args[..];
        let mut pc = 0usize;
        while let Some(&op) = ops.get(pc) {
            pc += 1;
            match op {
                Op::Const { d, k } => r[d as usize] = k,
                Op::Move { d, a } => r[d as usize] = r[a as usize],
                Op::Add { d, a, b } => r[d as usize] = r[a as usize] + r[b as usize],
                Op::Sub { d, a, b } => r[d as usize] = r[a as usize] - r[b as usize],
                Op::Mul { d, a, b } => r[d as usize] = r[a as usize] * r[b as usize],
                Op::Div { d, a, b } => r[d as usize] = r[a as usize] / r[b as usize],
                Op::AddK { d, a, k } => r[d as usize] = k + r[a as usize],
                Op::MulK { d, a, k } => r[d as usize] = k * r[a as usize],
                Op::Neg { d, a } => r[d as usize] = -r[a as usize],
                Op::KDiv { d, k, a } => r[d as usize] = k / r[a as usize],
                Op::Prod { d, k, at, len } => {
                    let mut v = k;
                    for &a in &args[at as usize..(at + len) as usize] {
                        v *= r[a as usize];
                    }
                    r[d as usize] = v;
                }
                Op::Sum { d, at, len } => {
                    let ops = &args[at as usize..(at + len) as usize];
                    let mut v = r[ops[0] as usize];
                    for &a in &ops[1..] {
                        v = signed_add(v, a, r);
                    }
                    r[d as usize] = v;
                }
                Op::SumK { d, k, at, len } => {
                    let mut v = k;
                    for &a in &args[at as usize..(at + len) as usize] {
                        v = signed_add(v, a, r);
                    }
                    r[d as usize] = v;
                }
                Op::Sq { d, a } => {
                    let v = r[a as usize];
                    r[d as usize] = v * v
                }
                Op::Powi { d, a, n } => r[d as usize] = r[a as usize].powi(n),
                Op::Sqrt { d, a } => r[d as usize] = r[a as usize].sqrt(),
                Op::Powf { d, a, b } => r[d as usize] = r[a as usize].powf(r[b as usize]),
                Op::PowfK { d, a, k } => r[d as usize] = r[a as usize].powf(k),
                Op::Sin { d, a } => r[d as usize] = r[a as usize].sin(),
                Op::Cos { d, a } => r[d as usize] = r[a as usize].cos(),
                Op::Tan { d, a } => r[d as usize] = r[a as usize].tan(),
                Op::Atan { d, a } => r[d as usize] = r[a as usize].atan(),
                Op::Exp { d, a } => r[d as usize] = r[a as usize].exp(),
                Op::Ln { d, a } => r[d as usize] = r[a as usize].ln(),
                Op::Abs { d, a } => r[d as usize] = r[a as usize].abs(),
                Op::Sign { d, a } => r[d as usize] = ctc_runtime::sign(r[a as usize]),
                Op::SkipUnless { c, cond, to } => {
                    if !cond.holds(r[c as usize]) {
                        pc = to as usize;
                    }
                }
                Op::Jump { to } => pc = to as usize,
            }
        }
    }

    #[inline]
    fn value(r: &[f64], v: Val) -> f64 {
        match v {
            Val::R(i) => r[i as usize],
            Val::K(k) => k,
        }
    }

    /// Runs the program and writes its roots into `out` (entries it has no root for are left
    /// as they are; callers zero matrices first).
    #[inline]
    fn eval_into(&self, r: &mut [f64], out: &mut [f64]) {
        self.run(r);
        for &(i, v) in &self.outs {
            out[i] = Self::value(r, v);
        }
    }
}

/// Register numbers of the symbols: parameters, states, inputs, derivatives, unknowns, in that
/// order from register 0; temporaries follow.
#[derive(Clone, Debug)]
struct Layout {
    np: usize,
    n: usize,
    nu: usize,
    ny: usize,
    regs: HashMap<SymId, Reg>,
}

impl Layout {
    fn p(&self) -> usize {
        0
    }
    fn x(&self) -> usize {
        self.np
    }
    fn u(&self) -> usize {
        self.np + self.n
    }
    fn xd(&self) -> usize {
        self.np + self.n + self.nu
    }
    fn y(&self) -> usize {
        self.np + 2 * self.n + self.nu
    }
    fn fixed(&self) -> usize {
        self.y() + self.ny
    }
}

/// The compiler of one function: the emitter's [`crate::emit`] `Emitter`, with instructions
/// instead of tokens.
struct Compiler<'a> {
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
    fn new(g: &'a Graph, layout: &'a Layout, roots: &[ExprId]) -> Self {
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
    fn program(g: &Graph, layout: &Layout, roots: &[(usize, ExprId)]) -> Program {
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

    fn fresh(&mut self) -> Reg {
        let r = self.next;
        assert!(r < SUB, "register overflow");
        self.next += 1;
        r
    }

    /// `v` in a register (a constant is loaded into a fresh one).
    fn reg(&mut self, v: Val) -> Reg {
        match v {
            Val::R(r) => r,
            Val::K(k) => {
                let d = self.fresh();
                self.ops.push(Op::Const { d, k });
                d
            }
        }
    }

    fn unary(&mut self, a: Val, fold: fn(f64) -> f64, op: fn(Reg, Reg) -> Op) -> Val {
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
    fn operands(&mut self, regs: &[Reg]) -> (u32, u32) {
        let at = u32::try_from(self.args.len()).expect("program too long");
        self.args.extend_from_slice(regs);
        (at, regs.len() as u32)
    }

    /// `k * f₀ * f₁ * …`, multiplied left to right (with `k = 1` exactly the product of the
    /// factors, as `1 · f₀ = f₀`).
    fn product(&mut self, mut k: f64, fs: &[Val]) -> Val {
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
    fn sum(&mut self, ts: &[(Val, bool)]) -> Val {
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
    fn div(&mut self, a: Val, b: Val) -> Val {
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

    fn powi(&mut self, a: Val, n: i32) -> Val {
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

    fn sqrt(&mut self, a: Val) -> Val {
        self.unary(a, f64::sqrt, |d, a| Op::Sqrt { d, a })
    }

    fn powf(&mut self, a: Val, b: Val) -> Val {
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

    fn call(&mut self, f: Func, a: Val) -> Val {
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
    fn assign(&mut self, d: Reg, v: Val, first: (Reg, usize)) {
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

    fn expr(&mut self, id: ExprId) -> Val {
        if let Some(&v) = self.temps.get(&id) {
            return v;
        }
        self.node(id)
    }

    fn node(&mut self, id: ExprId) -> Val {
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

    fn here(&self) -> u32 {
        u32::try_from(self.ops.len()).expect("program too long")
    }

    /// Makes the placeholder at `at` skip to here unless `cond(c)`.
    fn patch_skip(&mut self, at: usize, c: Reg, cond: Cond) {
        let to = self.here();
        self.ops[at] = Op::SkipUnless { c, cond, to };
    }

    /// `c * f1 * f2 / (d1 * d2)`, as the emitter's `term`: numerator factors in display order,
    /// then the denominators from negative powers.
    fn term(&mut self, c: f64, fs: &[ExprId]) -> Val {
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

/// A term as (numeric coefficient, other factors), as the emitter splits it.
fn coef_factors(g: &Graph, t: ExprId) -> (f64, Vec<ExprId>) {
    match g.node(t) {
        Node::Num(b) => (f64::from_bits(*b), vec![]),
        Node::Mul(fs) => match g.as_num(fs[0]) {
            Some(c) => (c, fs[1..].to_vec()),
            None => (1.0, fs.to_vec()),
        },
        _ => (1.0, vec![t]),
    }
}

/// A matrix function's program: the non-zero entries, at column-major positions.
fn matrix_program(g: &Graph, layout: &Layout, entries: &[Vec<ExprId>], rows: usize) -> Program {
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

fn vector_program(g: &Graph, layout: &Layout, entries: &[ExprId]) -> Program {
    let roots: Vec<(usize, ExprId)> = entries.iter().copied().enumerate().collect();
    Compiler::program(g, layout, &roots)
}

/// One `require` condition, compiled.
#[derive(Clone, Debug)]
struct Check {
    /// Roots 0 (left side) and 1 (right side).
    prog: Program,
    op: CmpOp,
    param: usize,
    info: RequireInfo,
}

/// A `require` condition as the model source states it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RequireInfo {
    /// The parameter it is about (the first one it names).
    pub param: &'static str,
    /// The condition, e.g. `"m1 > 0"`.
    pub condition: &'static str,
    /// Why, as written.
    pub reason: &'static str,
}

/// One eliminated unknown: its program (root 0) and its register.
#[derive(Clone, Debug)]
struct OutputStep {
    prog: Program,
    reg: usize,
}

/// A model derived at run time and evaluated by register programs: the same numbers as the
/// generated code for the same source (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct RuntimeModel {
    info: &'static ModelInfo,
    layout: Layout,
    mass: Program,
    linear: Program,
    nonlinear: Program,
    residual: Program,
    jac_x: Program,
    jac_u: Program,
    /// In evaluation order (reverse elimination order).
    outputs: Vec<OutputStep>,
    checks: Vec<Check>,
    requires: &'static [RequireInfo],
    state_dependent_mass: bool,
    unit: Vec<(usize, usize)>,
    other_rows: Vec<usize>,
    other_cols: Vec<usize>,
    /// Register file length.
    nregs: usize,
}

fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn leak_slice<T>(v: Vec<T>) -> &'static [T] {
    Box::leak(v.into_boxed_slice())
}

thread_local! {
    /// The per-thread registers and solve buffers of every run-time model.
    static SCRATCH: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// Calls `f` with `len` scratch values (contents unspecified): the thread's buffer, or a fresh
/// one if it is in use (a model evaluated from inside another's evaluation; never here).
fn with_scratch<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    SCRATCH.with(|s| match s.try_borrow_mut() {
        Ok(mut v) => {
            if v.len() < len {
                v.resize(len, 0.0);
            }
            f(&mut v[..len])
        }
        Err(_) => f(&mut vec![0.0; len]),
    })
}

impl RuntimeModel {
    /// Derives the model in `src` (the text of the file `file`; `include`s are resolved
    /// relative to the file's directory, as the generator resolves them) and compiles it.
    ///
    /// # Errors
    /// The diagnostics of the source (a tokenizer error, an unreadable include, any error of
    /// the model), as the macro and the generator report them.
    pub fn from_source(src: &str, file: &Path) -> Result<RuntimeModel, Diagnostics> {
        let tokens = TokenStream::from_str(src).map_err(|e| {
            let mut d = Diagnostics::new();
            d.error(
                e.span(),
                format!("this file cannot be read as model source: {e}"),
            );
            d
        })?;
        let dir = file
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let mut resolve = crate::generate::file_resolver(dir);
        let sys = crate::derive_source(tokens, &mut resolve)?;
        Ok(Self::from_system(&sys))
    }

    /// Compiles a derived system (the one the emitters consume).
    pub fn from_system(sys: &System) -> RuntimeModel {
        let l = &sys.lowered;
        let g = &l.graph;
        let def = &l.def;
        let (n, nu, ny, np) = (
            l.states.len(),
            l.inputs.len(),
            l.unknowns.len(),
            l.params.len(),
        );
        let mut regs = HashMap::new();
        let mut layout = Layout {
            np,
            n,
            nu,
            ny,
            regs: HashMap::new(),
        };
        for (k, &s) in l.params.iter().enumerate() {
            regs.insert(s, (layout.p() + k) as Reg);
        }
        for (k, &s) in l.states.iter().enumerate() {
            regs.insert(s, (layout.x() + k) as Reg);
        }
        for (k, &s) in l.inputs.iter().enumerate() {
            regs.insert(s, (layout.u() + k) as Reg);
        }
        for (k, &s) in l.ders.iter().enumerate() {
            regs.insert(s, (layout.xd() + k) as Reg);
        }
        for (k, &s) in l.unknowns.iter().enumerate() {
            regs.insert(s, (layout.y() + k) as Reg);
        }
        layout.regs = regs;

        let mass = matrix_program(g, &layout, &sys.a, n);
        let linear = matrix_program(g, &layout, &sys.b, n);
        let nonlinear = vector_program(g, &layout, &sys.v);
        let residual = vector_program(g, &layout, &sys.rem);
        let jac_x = matrix_program(g, &layout, &sys.drem_dx, n);
        let jac_u = matrix_program(g, &layout, &sys.drem_du, n);
        let outputs: Vec<OutputStep> = sys
            .outputs
            .iter()
            .rev()
            .map(|e| OutputStep {
                prog: Compiler::program(g, &layout, &[(0, e.value)]),
                reg: layout.y() + e.unknown,
            })
            .collect();

        let mut requires = Vec::new();
        let checks: Vec<Check> = l
            .requires
            .iter()
            .map(|r| {
                let info = RequireInfo {
                    param: leak(def.params[r.param].name.to_string()),
                    condition: leak(r.text.clone()),
                    reason: leak(r.reason.clone()),
                };
                requires.push(info);
                Check {
                    prog: Compiler::program(g, &layout, &[(0, r.lhs), (1, r.rhs)]),
                    op: r.op,
                    param: r.param,
                    info,
                }
            })
            .collect();

        // Unit rows of A, found by the emitters' own rule, so the tape solves the same block.
        let crate::emit::MassBlocks {
            unit,
            other_rows,
            other_cols,
        } = crate::emit::mass_blocks(g, &sys.a);

        let names = |ds: &[crate::ast::Decl]| -> &'static [&'static str] {
            leak_slice(ds.iter().map(|d| leak(d.name.to_string())).collect())
        };
        let states = names(&def.states);
        let groups: Vec<StateGroup> = l
            .groups
            .iter()
            .map(|(gname, idx)| StateGroup {
                name: leak(gname.clone()),
                states: leak_slice(idx.iter().map(|&i| states[i]).collect()),
            })
            .collect();
        let params: Vec<ParamInfo> = def
            .params
            .iter()
            .map(|d| ParamInfo {
                name: leak(d.name.to_string()),
                doc: leak(d.doc.clone()),
            })
            .collect();
        let speed = l.speed.map(|i| params[i].name);
        let doc = def
            .doc
            .iter()
            .map(|l| format!(" {l}"))
            .collect::<Vec<_>>()
            .join("\n");
        let info: &'static ModelInfo = Box::leak(Box::new(ModelInfo {
            name: leak(def.name.to_string()),
            doc: leak(doc),
            states,
            inputs: names(&def.inputs),
            params: leak_slice(params),
            outputs: names(&def.unknowns),
            speed,
            groups: leak_slice(groups),
        }));

        let progs = [&mass, &linear, &nonlinear, &residual, &jac_x, &jac_u];
        let nregs = progs
            .iter()
            .map(|p| p.nregs)
            .chain(outputs.iter().map(|o| o.prog.nregs))
            .chain(checks.iter().map(|c| c.prog.nregs))
            .fold(layout.fixed(), usize::max);
        RuntimeModel {
            info,
            layout,
            mass,
            linear,
            nonlinear,
            residual,
            jac_x,
            jac_u,
            outputs,
            checks,
            requires: leak_slice(requires),
            state_dependent_mass: sys.state_dependent_mass,
            unit,
            other_rows,
            other_cols,
            nregs,
        }
    }

    /// The `require` conditions, in the order [`Model::validate`] checks them.
    pub fn requires(&self) -> &'static [RequireInfo] {
        self.requires
    }

    /// Whether `A` depends on the states or inputs.
    pub fn state_dependent_mass(&self) -> bool {
        self.state_dependent_mass
    }

    /// Instruction counts of the programs, by function name (for benchmarks and docs).
    pub fn program_sizes(&self) -> Vec<(&'static str, usize)> {
        vec![
            ("mass_matrix", self.mass.len()),
            ("linear_matrix", self.linear.len()),
            ("nonlinear", self.nonlinear.len()),
            ("residual", self.residual.len()),
            ("residual_jacobian", self.jac_x.len()),
            ("residual_input_jacobian", self.jac_u.len()),
            (
                "outputs",
                self.outputs.iter().map(|o| o.prog.len()).sum::<usize>(),
            ),
        ]
    }

    /// Scratch length: registers, `A`, the right-hand sides and the block solve's buffers.
    fn scratch_len(&self) -> usize {
        let n = self.layout.n;
        let m = n.max(self.layout.nu).max(1);
        let nd = self.other_rows.len();
        self.nregs + n + n * n + n * m + nd * nd + nd * m
    }

    fn check_lengths(&self, x: &[f64], u: &[f64], p: &[f64]) {
        let Layout { n, nu, np, .. } = self.layout;
        assert_eq!(x.len(), n, "{}: {n} states expected", self.info.name);
        assert_eq!(u.len(), nu, "{}: {nu} inputs expected", self.info.name);
        assert_eq!(p.len(), np, "{}: {np} parameters expected", self.info.name);
    }

    /// Splits the scratch into registers (with `p`, `x`, `u` loaded) and the rest.
    fn load<'s>(
        &self,
        s: &'s mut [f64],
        x: &[f64],
        u: &[f64],
        p: &[f64],
    ) -> (&'s mut [f64], &'s mut [f64]) {
        let (r, rest) = s.split_at_mut(self.nregs);
        let l = &self.layout;
        r[l.p()..l.p() + l.np].copy_from_slice(p);
        r[l.x()..l.x() + l.n].copy_from_slice(x);
        r[l.u()..l.u() + l.nu].copy_from_slice(u);
        (r, rest)
    }

    /// `A` at the loaded state into `a` (column-major, zeros first).
    fn eval_mass(&self, r: &mut [f64], a: &mut [f64]) {
        a.fill(0.0);
        self.mass.eval_into(r, a);
    }

    /// `ẋ = −A⁻¹ R` at the loaded state into `xd`; `a` receives `A`.
    fn eval_rhs(&self, r: &mut [f64], work: &mut [f64], xd: &mut [f64]) {
        let n = self.layout.n;
        let (a, work) = work.split_at_mut(n * n);
        let (rr, work) = work.split_at_mut(n);
        self.residual.eval_into(r, rr);
        for v in rr.iter_mut() {
            *v = -*v;
        }
        self.eval_mass(r, a);
        self.solve(a, rr, 1, work, xd);
    }

    /// Writes `f(x, u)` into the derivative registers (for programs that read `ẋ`).
    fn load_ders(&self, r: &mut [f64], work: &mut [f64]) {
        let n = self.layout.n;
        let (xd, work) = work.split_at_mut(n);
        self.eval_rhs(r, work, xd);
        let at = self.layout.xd();
        r[at..at + n].copy_from_slice(xd);
    }

    /// `X = −A⁻¹ D` for a residual Jacobian program `prog` with `m` columns.
    fn eval_jacobian(
        &self,
        prog: &Program,
        m: usize,
        r: &mut [f64],
        work: &mut [f64],
        out: &mut [f64],
    ) {
        let n = self.layout.n;
        if prog.uses_ders {
            self.load_ders(r, work);
        }
        let (a, work) = work.split_at_mut(n * n);
        let (d, work) = work.split_at_mut(n * m);
        d.fill(0.0);
        prog.eval_into(r, d);
        for v in d.iter_mut() {
            *v = -*v;
        }
        self.eval_mass(r, a);
        self.solve(a, d, m, work, out);
    }

    /// The block solve `A X = R` of `ctc_runtime::solve_mass` (`R` is `n × m`, column-major),
    /// with nalgebra's LU with partial pivoting written out in the same operation order. All
    /// NaN when the block is singular.
    fn solve(&self, a: &[f64], rr: &[f64], m: usize, work: &mut [f64], out: &mut [f64]) {
        let n = self.layout.n;
        let nd = self.other_rows.len();
        let (ade, work) = work.split_at_mut(nd * nd);
        let rd = &mut work[..nd * m];
        for (j, &col) in self.other_cols.iter().enumerate() {
            for (i, &row) in self.other_rows.iter().enumerate() {
                ade[i + j * nd] = a[row + col * n];
            }
        }
        for k in 0..m {
            for (i, &row) in self.other_rows.iter().enumerate() {
                rd[i + k * nd] = self.unit.iter().fold(rr[row + k * n], |acc, &(t, c)| {
                    acc - a[row + c * n] * rr[t + k * n]
                });
            }
        }
        if nd > 0 && !lu_solve(ade, rd, nd, m) {
            out[..n * m].fill(f64::NAN);
            return;
        }
        for k in 0..m {
            for &(t, c) in &self.unit {
                out[c + k * n] = rr[t + k * n];
            }
            for (j, &col) in self.other_cols.iter().enumerate() {
                out[col + k * n] = rd[j + k * nd];
            }
        }
    }

    /// The residual `R(x, u; p) = B x − V`, so that `A ẋ + R = 0` (`n` entries).
    pub fn residual(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        with_scratch(self.scratch_len(), |s| {
            let (r, _) = self.load(s, x, u, p);
            self.residual.eval_into(r, out);
        })
    }

    /// The mass matrix `A(x, u; p)` at a state (column-major); the same as
    /// [`Model::mass_matrix`] when `A` depends on the parameters only.
    pub fn mass_matrix_at(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        with_scratch(self.scratch_len(), |s| {
            let (r, _) = self.load(s, x, u, p);
            self.eval_mass(r, out);
        })
    }
}

/// Solves `L U X = P B` in place of `b` (`nd × m`, column-major) after factorising `a`
/// (`nd × nd`, column-major) in place, exactly as nalgebra's `LU::new` and `LU::solve_mut` do
/// (pivot: the first entry of largest modulus; multipliers scaled by the reciprocal of the
/// pivot; `y ← −p·l + y` updates; row swaps applied to `b` in pivot order). `false` when a
/// pivot of `U` is zero.
fn lu_solve(a: &mut [f64], b: &mut [f64], nd: usize, m: usize) -> bool {
    for i in 0..nd {
        let mut piv = i;
        let mut max = a[i + i * nd].abs();
        for r in i + 1..nd {
            let v = a[r + i * nd].abs();
            if v > max {
                max = v;
                piv = r;
            }
        }
        let diag = a[piv + i * nd];
        if diag == 0.0 {
            continue;
        }
        if piv != i {
            for k in 0..nd {
                a.swap(i + k * nd, piv + k * nd);
            }
            for k in 0..m {
                b.swap(i + k * nd, piv + k * nd);
            }
        }
        let inv = 1.0 / diag;
        for r in i + 1..nd {
            a[r + i * nd] *= inv;
        }
        for k in i + 1..nd {
            let pk = -a[i + k * nd];
            for r in i + 1..nd {
                a[r + k * nd] += pk * a[r + i * nd];
            }
        }
    }
    for k in 0..m {
        let col = &mut b[k * nd..(k + 1) * nd];
        // Unit lower triangle.
        for i in 0..nd - 1 {
            let c = -col[i];
            for r in i + 1..nd {
                col[r] += c * a[r + i * nd];
            }
        }
        // Upper triangle.
        for i in (0..nd).rev() {
            let diag = a[i + i * nd];
            if diag == 0.0 {
                return false;
            }
            let c = col[i] / diag;
            col[i] = c;
            for r in 0..i {
                col[r] += -c * a[r + i * nd];
            }
        }
    }
    true
}

impl Model for RuntimeModel {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }

    fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
        assert_eq!(
            p.len(),
            self.layout.np,
            "{}: {} parameters expected",
            self.info.name,
            self.layout.np
        );
        with_scratch(self.scratch_len(), |s| {
            let (r, _) = s.split_at_mut(self.nregs);
            r[..p.len()].copy_from_slice(p);
            let mut sides = [0.0; 2];
            for c in &self.checks {
                c.prog.eval_into(r, &mut sides);
                let [lhs, rhs] = sides;
                // Non-finite values fail every condition they enter (NaN compares false).
                let ok = match c.op {
                    CmpOp::Ge => lhs >= rhs,
                    CmpOp::Gt => lhs > rhs,
                    CmpOp::Le => lhs <= rhs,
                    CmpOp::Lt => lhs < rhs,
                };
                if !ok {
                    return Err(ParamError {
                        param: c.info.param,
                        value: p[c.param],
                        condition: c.info.condition,
                        reason: c.info.reason,
                    });
                }
            }
            Ok(())
        })
    }

    fn mass_matrix(&self, p: &[f64], out: &mut [f64]) {
        let Layout { n, nu, .. } = self.layout;
        // A(x, u; p) at the equilibrium x = 0, u = 0, as the generated `mass_matrix`.
        with_scratch(self.scratch_len() + n + nu, |s| {
            let (zeros, s) = s.split_at_mut(n + nu);
            zeros.fill(0.0);
            let (x, u) = zeros.split_at(n);
            self.check_lengths(x, u, p);
            let (r, _) = self.load(s, x, u, p);
            self.eval_mass(r, out);
        })
    }

    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        assert_eq!(out.len(), self.layout.n * self.layout.n);
        assert_eq!(p.len(), self.layout.np);
        with_scratch(self.scratch_len(), |s| {
            let (r, _) = s.split_at_mut(self.nregs);
            r[..p.len()].copy_from_slice(p);
            out.fill(0.0);
            self.linear.eval_into(r, out);
        })
    }

    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        assert_eq!(out.len(), self.layout.n);
        with_scratch(self.scratch_len(), |s| {
            let (r, _) = self.load(s, x, u, p);
            self.nonlinear.eval_into(r, out);
        })
    }

    fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        assert_eq!(out.len(), self.layout.n);
        with_scratch(self.scratch_len(), |s| {
            let (r, work) = self.load(s, x, u, p);
            self.eval_rhs(r, work, out);
        })
    }

    fn jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        let n = self.layout.n;
        assert_eq!(out.len(), n * n);
        with_scratch(self.scratch_len(), |s| {
            let (r, work) = self.load(s, x, u, p);
            self.eval_jacobian(&self.jac_x, n, r, work, out);
        })
    }

    fn input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        let Layout { n, nu, .. } = self.layout;
        assert_eq!(out.len(), n * nu);
        with_scratch(self.scratch_len(), |s| {
            let (r, work) = self.load(s, x, u, p);
            self.eval_jacobian(&self.jac_u, nu, r, work, out);
        })
    }

    fn outputs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.check_lengths(x, u, p);
        let l = &self.layout;
        assert_eq!(out.len(), l.ny);
        with_scratch(self.scratch_len(), |s| {
            let (r, work) = self.load(s, x, u, p);
            if self.outputs.iter().any(|o| o.prog.uses_ders) {
                self.load_ders(r, work);
            }
            let mut v = [0.0];
            for o in &self.outputs {
                o.prog.eval_into(r, &mut v);
                r[o.reg] = v[0];
            }
            out.copy_from_slice(&r[l.y()..l.y() + l.ny]);
        })
    }
}
