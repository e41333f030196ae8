//! The flow of a model, `x(t) = φ(t, x₀)`, computed with the error-controlled Dormand–Prince
//! integrators of the `ode_solvers` crate, alone (time responses) or together with its
//! variational equations (periodic orbits).
//!
//! # Why `ode_solvers`
//! The car–trailer models are small (4–8 states), smooth away from the damper's switching
//! point, and not stiff (the fastest ESTM eigenvalue is a roll mode of |λ| ≈ 15–20 s⁻¹ with
//! time scales of interest of 0.1–60 s), so an explicit embedded Runge–Kutta pair with step-size
//! control is the efficient and standard choice. `ode_solvers` 0.6 is a faithful port of
//! Hairer's DOPRI5 and DOP853 (Hairer, Nørsett & Wanner, *Solving ODEs I*), works directly on
//! `nalgebra` vectors (it shares our single nalgebra 0.34), has continuous (dense) output,
//! a per-step hook to stop an integration, stiffness detection and typed errors, and no other
//! heavy dependencies. `diffsol` targets stiff problems and DAEs (BDF, SDIRK, sparse Jacobians,
//! forward sensitivities); its implicit machinery buys nothing on a non-stiff 8-state ODE and
//! would pull a second linear-algebra stack into the build.
//!
//! Two uses:
//! * **Time responses** use DOPRI5 (order 5(4)) with its continuous output model: the state is
//!   exact at every accepted step (so the divergence test sees every step, never an
//!   interpolated value) and a 4th-order interpolant gives the samples on a fixed time grid
//!   even across restarts at input discontinuities.
//! * **Shooting** needs only the end point of the flow and of the variational equations, at
//!   tight tolerance; DOP853 (order 8(5,3)) takes far fewer steps there.
//!
//! Both integrators are instantiated on statically sized vectors for the common state counts
//! (2, 3, 4, 8) and on `DVector` otherwise, so the ESTM's time responses do not allocate per
//! stage.

use std::cell::{Cell, RefCell};

use ctc_runtime::{Model, Prepared};
use nalgebra::{DVector, DefaultAllocator, Dim, OVector, U1, allocator::Allocator};
use ode_solvers::continuous_output_model::ContinuousOutputModel;
use ode_solvers::dop_shared::{IntegrationError, OutputType};
use ode_solvers::{Dop853, Dopri5, System};
use serde::{Deserialize, Serialize};

use super::input::Input;

/// Error-control settings of an integration: a step is accepted when the estimated local error
/// `eᵢ` satisfies `√(mean (eᵢ / (atol + rtol·|xᵢ|))²) ≤ 1`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (in the states' SI units).
    pub atol: f64,
    /// Maximum number of steps per integration segment.
    pub max_steps: u32,
}

impl Tolerances {
    /// Tolerances `rtol`, `atol` with the default step budget.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Tolerances {
            rtol,
            atol,
            max_steps: 1_000_000,
        }
    }
}

/// The ODE `ẋ = f(x, u(t))` of a model under an open-loop input, with a divergence guard that
/// stops the integration at the first accepted step whose state is non-finite or beyond the
/// per-state bounds.
pub(crate) struct Plain<'a> {
    /// The model prepared at the run's parameters ([`Model::prepare`]): every stage of every
    /// step evaluates `f` at the same parameter set.
    pub prepared: &'a dyn Prepared,
    pub input: Input,
    /// Input buffer (`nu` entries; only the first is driven).
    pub u: RefCell<Vec<f64>>,
    /// Per-state bound on `|xᵢ|` (∞ where unbounded); `None` disables the guard.
    pub bounds: Option<&'a [f64]>,
    /// Set to the time of the first step that violated the guard.
    pub tripped: &'a Cell<Option<f64>>,
}

impl Plain<'_> {
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let mut u = self.u.borrow_mut();
        if let Some(u0) = u.first_mut() {
            *u0 = self.input.value(t);
        }
        self.prepared.rhs(x, &u, dx);
    }
}

/// Whether `x` is finite and within `bounds`.
pub(crate) fn within(x: &[f64], bounds: &[f64]) -> bool {
    x.iter()
        .zip(bounds)
        .all(|(v, b)| v.is_finite() && v.abs() <= *b)
}

impl<D: Dim> System<f64, OVector<f64, D>> for Plain<'_>
where
    DefaultAllocator: Allocator<D>,
{
    fn system(&self, t: f64, y: &OVector<f64, D>, dy: &mut OVector<f64, D>) {
        self.eval(t, y.as_slice(), dy.as_mut_slice());
    }

    fn solout(&mut self, t: f64, y: &OVector<f64, D>, _dy: &OVector<f64, D>) -> bool {
        match self.bounds {
            Some(b) if !within(y.as_slice(), b) => {
                self.tripped.set(Some(t));
                true
            }
            _ => false,
        }
    }
}

/// One DOPRI5 segment with continuous output: the accepted steps `(t, x)`, the interpolant,
/// and the integrator's error if it stopped early.
pub(crate) struct Segment<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    pub t: Vec<f64>,
    pub x: Vec<OVector<f64, D>>,
    pub dense: ContinuousOutputModel<f64, OVector<f64, D>>,
    pub error: Option<IntegrationError>,
}

/// Integrates `sys` from `(t0, x0)` to `t1` with DOPRI5 and continuous output.
pub(crate) fn dopri5_segment<D, F>(
    sys: F,
    t0: f64,
    t1: f64,
    x0: OVector<f64, D>,
    tol: &Tolerances,
) -> Segment<D>
where
    D: Dim,
    F: System<f64, OVector<f64, D>>,
    DefaultAllocator: Allocator<D>,
{
    // Hairer's DOPRI5 defaults (safety 0.9, β = 0.04, step ratio in [0.2, 10]), with our step
    // budget.
    let mut stepper = Dopri5::from_param(
        sys,
        t0,
        t1,
        t1 - t0,
        x0,
        tol.rtol,
        tol.atol,
        0.9,
        0.04,
        0.2,
        10.0,
        t1 - t0,
        0.0,
        tol.max_steps,
        1000,
        OutputType::Continuous,
    );
    let mut dense = ContinuousOutputModel::new();
    let error = stepper
        .integrate_with_continuous_output_model(&mut dense)
        .err();
    let (t, x) = stepper.results().get();
    Segment {
        t: t.clone(),
        x: x.clone(),
        dense,
        error,
    }
}

/// Integrates `sys` from `(0, y0)` to `t1` with DOP853 and returns the end state (or the
/// integrator's error and the time it reached).
pub(crate) fn dop853_end<D, F>(
    sys: F,
    t1: f64,
    y0: OVector<f64, D>,
    tol: &Tolerances,
) -> Result<OVector<f64, D>, (f64, String)>
where
    D: Dim,
    F: System<f64, OVector<f64, D>>,
    DefaultAllocator: Allocator<D>,
{
    let mut stepper = Dop853::from_param(
        sys,
        0.0,
        t1,
        t1,
        y0,
        tol.rtol,
        tol.atol,
        0.9,
        0.0,
        0.333,
        6.0,
        t1,
        0.0,
        tol.max_steps,
        1000,
        OutputType::Sparse,
    );
    match stepper.integrate() {
        Ok(_) => {
            let (t, y) = stepper.results().get();
            match (t.last(), y.last()) {
                (Some(&tl), Some(yl)) if (tl - t1).abs() <= 1e-9 * t1.abs().max(1.0) => {
                    Ok(yl.clone())
                }
                (Some(&tl), _) => Err((tl, "integration stopped before its end".into())),
                _ => Err((0.0, "no integration step was taken".into())),
            }
        }
        Err(e) => Err((error_time(&e), e.to_string())),
    }
}

/// The time at which an `ode_solvers` integration failed.
pub(crate) fn error_time(e: &IntegrationError) -> f64 {
    match *e {
        IntegrationError::MaxNumStepReached { x, .. } => x,
        IntegrationError::StepSizeUnderflow { x } => x,
        IntegrationError::StiffnessDetected { x } => x,
    }
}

/// The unforced model with its variational equations: the augmented state is
/// `z = [x; vec Φ; s]` with
///
/// ```text
/// ẋ = f(x; p),   Φ̇ = J(x; p) Φ,   ṡ = J(x; p) s + ∂f/∂pₖ (x; p),
/// x(0) = x₀,     Φ(0) = I,        s(0) = 0,
/// ```
///
/// so that `Φ(T) = ∂φ(T, x₀)/∂x₀` (the monodromy matrix on a periodic orbit) and
/// `s(T) = ∂φ(T, x₀)/∂pₖ`. `J` is the model's own (generated, exact) Jacobian; `∂f/∂pₖ` is a
/// central difference `(f(p + h eₖ) − f(p − h eₖ)) / 2h` with `h = 10⁻⁶ max(|pₖ|, 1)`, whose
/// truncation error `O(h²)` is far below the shooting tolerance. `Φ` is stored column-major.
pub(crate) struct Variational<'a> {
    pub model: &'a dyn Model,
    /// The model prepared at `p` (`f` and `J` of every stage; the perturbed `f(p ± h eₖ)` go
    /// through `model`).
    pub prepared: Box<dyn Prepared + 'a>,
    pub p: RefCell<Vec<f64>>,
    /// Index `k` of the parameter for `s`, or `None` to integrate `[x; vec Φ]` only.
    pub param: Option<usize>,
    pub n: usize,
    pub u: Vec<f64>,
    pub jac: RefCell<Vec<f64>>,
    pub fp: RefCell<(Vec<f64>, Vec<f64>)>,
}

impl<'a> Variational<'a> {
    pub fn new(model: &'a dyn Model, p: &[f64], param: Option<usize>) -> Self {
        let n = model.info().n();
        Variational {
            model,
            prepared: model.prepare(p),
            p: RefCell::new(p.to_vec()),
            param,
            n,
            u: vec![0.0; model.info().nu()],
            jac: RefCell::new(vec![0.0; n * n]),
            fp: RefCell::new((vec![0.0; n], vec![0.0; n])),
        }
    }

    /// Length of the augmented state.
    pub fn dim(&self) -> usize {
        let n = self.n;
        n + n * n + if self.param.is_some() { n } else { 0 }
    }

    /// The initial augmented state `[x₀; vec I; 0]`.
    pub fn initial(&self, x0: &[f64]) -> DVector<f64> {
        let n = self.n;
        let mut z = DVector::zeros(self.dim());
        z.as_mut_slice()[..n].copy_from_slice(x0);
        for i in 0..n {
            z[n + i + i * n] = 1.0;
        }
        z
    }
}

impl System<f64, DVector<f64>> for Variational<'_> {
    fn system(&self, _t: f64, z: &DVector<f64>, dz: &mut DVector<f64>) {
        let n = self.n;
        let z = z.as_slice();
        let dz = dz.as_mut_slice();
        let (x, rest) = z.split_at(n);
        let (dx, drest) = dz.split_at_mut(n);
        let mut p = self.p.borrow_mut();
        self.prepared.rhs(x, &self.u, dx);
        let mut jac = self.jac.borrow_mut();
        self.prepared.jacobian(x, &self.u, &mut jac);
        // Columns of Φ (and s) are multiplied by J one at a time: d(col) = J col.
        let cols = rest.len() / n;
        for c in 0..cols {
            let src = &rest[c * n..(c + 1) * n];
            let dst = &mut drest[c * n..(c + 1) * n];
            dst.fill(0.0);
            for (j, &v) in src.iter().enumerate() {
                if v != 0.0 {
                    let jcol = &jac[j * n..(j + 1) * n];
                    for (d, &a) in dst.iter_mut().zip(jcol) {
                        *d += a * v;
                    }
                }
            }
        }
        if let Some(k) = self.param {
            let pk = p[k];
            let h = 1e-6 * pk.abs().max(1.0);
            let mut fp = self.fp.borrow_mut();
            let (fplus, fminus) = &mut *fp;
            p[k] = pk + h;
            self.model.rhs(x, &self.u, &p, fplus);
            p[k] = pk - h;
            self.model.rhs(x, &self.u, &p, fminus);
            p[k] = pk;
            let ds = &mut drest[n * n..];
            for i in 0..n {
                ds[i] += (fplus[i] - fminus[i]) / (2.0 * h);
            }
        }
    }
}

/// The end point of the flow with its sensitivities: `x(T)`, `Φ(T) = ∂x(T)/∂x₀` (column-major)
/// and, if asked for, `s(T) = ∂x(T)/∂pₖ`.
pub(crate) struct VarFlow {
    pub x: Vec<f64>,
    pub phi: Vec<f64>,
    pub s: Option<Vec<f64>>,
}

/// Integrates the variational equations of the unforced model over `[0, period]`.
pub(crate) fn variational_flow(
    model: &dyn Model,
    p: &[f64],
    param: Option<usize>,
    x0: &[f64],
    period: f64,
    tol: &Tolerances,
) -> Result<VarFlow, (f64, String)> {
    let sys = Variational::new(model, p, param);
    let n = sys.n;
    let z0 = sys.initial(x0);
    let z = dop853_end(sys, period, z0, tol)?;
    let z = z.as_slice();
    if !z.iter().all(|v| v.is_finite()) {
        return Err((period, "non-finite state or sensitivity".into()));
    }
    Ok(VarFlow {
        x: z[..n].to_vec(),
        phi: z[n..n + n * n].to_vec(),
        s: param.map(|_| z[n + n * n..].to_vec()),
    })
}

/// Samples the unforced flow from `x0` at `samples + 1` equally spaced times on `[0, period]`
/// (row-major, `n` values per sample), using DOPRI5's continuous output.
pub(crate) fn sample_orbit(
    model: &dyn Model,
    p: &[f64],
    x0: &[f64],
    period: f64,
    samples: usize,
    tol: &Tolerances,
) -> Result<Vec<f64>, (f64, String)> {
    let n = model.info().n();
    let tripped = Cell::new(None);
    let prepared = model.prepare(p);
    let sys = Plain {
        prepared: &*prepared,
        input: Input::None,
        u: RefCell::new(vec![0.0; model.info().nu()]),
        bounds: None,
        tripped: &tripped,
    };
    let x0v = DVector::from_column_slice(x0);
    let seg = dopri5_segment(sys, 0.0, period, x0v, tol);
    if let Some(e) = seg.error {
        return Err((error_time(&e), e.to_string()));
    }
    let mut out = Vec::with_capacity((samples + 1) * n);
    for k in 0..=samples {
        let t = period * k as f64 / samples as f64;
        let x = if k == 0 {
            DVector::from_column_slice(x0)
        } else if k == samples {
            seg.x
                .last()
                .cloned()
                .unwrap_or_else(|| DVector::from_column_slice(x0))
        } else {
            seg.dense
                .evaluate(t)
                .ok_or((t, "no continuous output at this time".to_string()))?
        };
        out.extend_from_slice(x.as_slice());
    }
    if !out.iter().all(|v| v.is_finite()) {
        return Err((period, "non-finite state".into()));
    }
    Ok(out)
}

/// Builds an `OVector` of dimension `d` from a slice.
pub(crate) fn to_ovector<D: Dim>(d: D, x: &[f64]) -> OVector<f64, D>
where
    DefaultAllocator: Allocator<D>,
{
    OVector::<f64, D>::from_column_slice_generic(d, U1, x)
}
