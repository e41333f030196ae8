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

mod build;
mod compile;
mod outputs;
mod program;

pub use program::Program;

use crate::ast::CmpOp;
use crate::derive::System;
use crate::diag::Diagnostics;
use compile::{Compiler, Layout, matrix_program, vector_program};
use ctc_runtime::{Model, ModelInfo, ParamError};
use proc_macro2::TokenStream;
use std::cell::RefCell;
use std::path::Path;
use std::str::FromStr;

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
    /// `∂A/∂p_k` (roots `k·n² + i + j·n`) and `∂B_eff/∂p_k` (the same plus `np·n²`) at the
    /// equilibrium: the emitted `param_derivatives`.
    param_derivs: Program,
    /// The output partials `∂g/∂x`, `∂g/∂ẋ`, `∂g/∂u` (`ny × n`, `ny × n`, `ny × nu`,
    /// column-major roots), the emitted `output_*_partials`.
    out_partials: [Program; 3],
    /// Whether some output depends on a derivative (then the output Jacobians add
    /// `∂g/∂ẋ · ∂f/∂x`).
    out_uses_ders: bool,
    /// In evaluation order: the unknowns in reverse elimination order, then the named
    /// outputs in source order.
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
        Self::from_source_with(src, file, &[])
    }

    /// [`RuntimeModel::from_source`] with new values for some of the model's `const`s
    /// (`--const N=4`: one template, several sizes).
    pub fn from_source_with(
        src: &str,
        file: &Path,
        consts: &[(String, f64)],
    ) -> Result<RuntimeModel, Diagnostics> {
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
        let sys = crate::derive_source_with(tokens, &mut resolve, consts)?;
        Ok(Self::from_system(&sys))
    }

    /// Compiles a derived system (the one the emitters consume): the register layout, one
    /// program per emitted function, the outputs and checks, and the leaked [`ModelInfo`].
    pub fn from_system(sys: &System) -> RuntimeModel {
        let l = &sys.lowered;
        let g = &l.graph;
        let layout = build::layout(l);
        let (n, ny) = (layout.n, layout.ny);
        let mass = matrix_program(g, &layout, &sys.a, n);
        let linear = matrix_program(g, &layout, &sys.b, n);
        let nonlinear = vector_program(g, &layout, &sys.v);
        let residual = vector_program(g, &layout, &sys.rem);
        let jac_x = matrix_program(g, &layout, &sys.drem_dx, n);
        let jac_u = matrix_program(g, &layout, &sys.drem_du, n);
        let param_derivs = param_derivative_program(sys, &layout);
        let oj = &sys.output_jacobians;
        let out_partials = [
            matrix_program(g, &layout, &oj.dx, ny),
            matrix_program(g, &layout, &oj.dxd, ny),
            matrix_program(g, &layout, &oj.du, ny),
        ];
        let outputs = build::output_steps(sys, &layout);
        let (checks, requires) = build::checks(l, &layout);
        let crate::derive::MassBlocks {
            unit,
            other_rows,
            other_cols,
        } = sys.mass.clone();
        let progs = [
            &mass,
            &linear,
            &nonlinear,
            &residual,
            &jac_x,
            &jac_u,
            &param_derivs,
        ];
        let nregs = progs
            .into_iter()
            .chain(&out_partials)
            .map(|p| p.nregs)
            .chain(outputs.iter().map(|o| o.prog.nregs))
            .chain(checks.iter().map(|c| c.prog.nregs))
            .fold(layout.fixed(), usize::max);
        RuntimeModel {
            info: build::model_info(l),
            layout,
            mass,
            linear,
            nonlinear,
            residual,
            jac_x,
            jac_u,
            param_derivs,
            out_uses_ders: oj.uses_ders(g),
            out_partials,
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
            ("param_derivatives", self.param_derivs.len()),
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
        // The last `ny·n + n·m`: the output Jacobians' `∂g/∂ẋ` and `∂f/∂x` (or `∂f/∂u`).
        self.nregs + n + n * n + n * m + nd * nd + nd * m + self.layout.ny * n + n * m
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

/// The emitted `param_derivatives` as one program: root `k·n² + i + j·n` is `∂A_ij/∂p_k`, the
/// same plus `np·n²` is `∂(B_eff)_ij/∂p_k` (the emitter's roots, in its order, so the same CSE).
fn param_derivative_program(sys: &System, layout: &Layout) -> Program {
    let (n, np) = (layout.n, layout.np);
    let len = np * n * n;
    let g = &sys.lowered.graph;
    let roots: Vec<(usize, crate::expr::ExprId)> = sys
        .param_derivatives
        .nonzero(g)
        .into_iter()
        .map(|(which, k, i, j, e)| (which * len + k * n * n + i + j * n, e))
        .collect();
    Compiler::program(g, layout, &roots)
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

    fn output_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) -> bool {
        self.output_total(outputs::Wrt::States, x, u, p, out);
        true
    }

    fn output_input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) -> bool {
        self.output_total(outputs::Wrt::Inputs, x, u, p, out);
        true
    }

    fn param_derivatives(&self, p: &[f64], da: &mut [f64], db: &mut [f64]) -> bool {
        let Layout { n, np, .. } = self.layout;
        let len = np * n * n;
        assert_eq!(p.len(), np, "{}: {np} parameters expected", self.info.name);
        assert_eq!(da.len(), len, "{}: {len} entries expected", self.info.name);
        assert_eq!(db.len(), len, "{}: {len} entries expected", self.info.name);
        with_scratch(self.nregs + 2 * len, |s| {
            let (r, out) = s.split_at_mut(self.nregs);
            r[..np].copy_from_slice(p);
            out.fill(0.0);
            self.param_derivs.eval_into(r, out);
            da.copy_from_slice(&out[..len]);
            db.copy_from_slice(&out[len..]);
        });
        true
    }
}
