//! The tape itself: registers, instructions ([`Op`]) and a compiled function ([`Program`]),
//! run by one walk over its instruction vector.

/// A register index.
pub(super) type Reg = u32;

/// The flag on an operand of [`Op::Sum`] that subtracts it.
pub(super) const SUB: u32 = 1 << 31;

/// The comparison a conditional skip tests against zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Cond {
    /// `c >= 0`
    Ge,
    /// `c > 0`
    Gt,
    /// `c < 0`
    Lt,
}

impl Cond {
    #[inline]
    pub(super) fn holds(self, c: f64) -> bool {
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
pub(super) enum Op {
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
    pub(super) fn dst_mut(&mut self) -> Option<&mut Reg> {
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
pub(super) enum Val {
    R(Reg),
    K(f64),
}

/// `v + r[a]`, or `v − r[a & !SUB]` when `a` has the [`SUB`] flag.
#[inline(always)]
pub(super) fn signed_add(v: f64, a: u32, r: &[f64]) -> f64 {
    if a & SUB == 0 {
        v + r[a as usize]
    } else {
        v - r[(a & !SUB) as usize]
    }
}

/// One compiled function: its instructions and where its roots end up.
#[derive(Clone, Debug, Default)]
pub struct Program {
    pub(super) ops: Vec<Op>,
    /// Operand lists of the n-ary instructions.
    pub(super) args: Vec<u32>,
    /// `(output index, value)` for every root.
    pub(super) outs: Vec<(usize, Val)>,
    /// Highest register written, plus one.
    pub(super) nregs: usize,
    /// Whether it reads the derivative registers (`ẋ`), which must then hold `f(x, u)`.
    pub(super) uses_ders: bool,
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
    pub(super) fn run(&self, r: &mut [f64]) {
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
    pub(super) fn value(r: &[f64], v: Val) -> f64 {
        match v {
            Val::R(i) => r[i as usize],
            Val::K(k) => k,
        }
    }

    /// Runs the program and writes its roots into `out` (entries it has no root for are left
    /// as they are; callers zero matrices first).
    #[inline]
    pub(super) fn eval_into(&self, r: &mut [f64], out: &mut [f64]) {
        self.run(r);
        for &(i, v) in &self.outs {
            out[i] = Self::value(r, v);
        }
    }
}
