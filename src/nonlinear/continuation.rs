//! Continuation in speed of the branch of periodic orbits born at a Hopf point:
//! pseudo-arclength continuation of single-shooting solutions, started from the Hopf normal
//! form, with each orbit's stability from its Floquet multipliers.

use crate::core::CoreError;
use ctc_runtime::Model;
use serde::{Deserialize, Serialize};

use super::error::{NonlinearError, Result};
use super::floquet::Floquet;
use super::flow::{sample_orbit, variational_flow};
use super::hopf::{HopfPoint, HopfSettings, find_hopf};
use super::linalg::{dot, norm, norm_inf, solve};
use super::model::{articulation_state, check_params, rhs0, speed_index, state_index, with_speed};
use super::shooting::{PeriodicOrbit, ShootingSettings, amplitudes};

/// Settings of the branch continuation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinuationSettings {
    /// Flow tolerances, Newton tolerance and samples per period.
    pub shooting: ShootingSettings,
    /// The Hopf search (speed range, finite-difference step).
    pub hopf: HopfSettings,
    /// The state whose amplitude the branch reports (default: the articulation angle, the
    /// first state of the model's `group articulation { … }`, else the state with the largest entry of the critical eigenvector).
    pub amplitude_state: Option<String>,
    /// The amplitude of that state on the first orbit, predicted by the normal form.
    pub first_amplitude: f64,
    /// Largest pseudo-arclength step (Euclidean norm over `(x₀, T, v)` in SI units).
    pub max_step: f64,
    /// Smallest step before giving up.
    pub min_step: f64,
    /// Newton iterations per continuation step before the step is halved.
    pub max_iter: usize,
    /// Stop after this many orbits.
    pub max_points: usize,
    /// Stop when the reported amplitude exceeds this.
    pub max_amplitude: f64,
    /// Stop when the period exceeds this multiple of `2π/ω` (approach to a homoclinic orbit).
    pub max_period_factor: f64,
}

impl Default for ContinuationSettings {
    /// First amplitude 10⁻³, steps in [10⁻⁷, 0.25], 8 Newton iterations per step, up to 120
    /// orbits, amplitude up to 0.5, period up to 20 × 2π/ω, within the Hopf search's speed
    /// range.
    fn default() -> Self {
        ContinuationSettings {
            shooting: ShootingSettings::default(),
            hopf: HopfSettings::default(),
            amplitude_state: None,
            first_amplitude: 1e-3,
            max_step: 0.25,
            min_step: 1e-7,
            max_iter: 8,
            max_points: 120,
            max_amplitude: 0.5,
            max_period_factor: 20.0,
        }
    }
}

/// One orbit of the branch, in the serde form
/// `{"speed", "amplitude", "period", "stable", "floquet": [[re, im], …]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// The speed.
    pub speed: f64,
    /// Half peak-to-peak amplitude of the branch's amplitude state.
    pub amplitude: f64,
    /// The period [s].
    pub period: f64,
    /// Whether all non-trivial Floquet multipliers are inside the unit circle: `true`/`false`,
    /// or `null` (`None`) when that is undecided because a non-trivial multiplier lies within
    /// the multipliers' accuracy of the unit circle ([`Floquet::stable`]; e.g. on the centre
    /// family of cycles of a linear model).
    pub stable: Option<bool>,
    /// The Floquet multipliers `[re, im]`, by decreasing modulus.
    pub floquet: Vec<[f64; 2]>,
}

/// The limit cycles of a model: its Hopf point and the continued branch,
/// `{"hopf": {...}, "branch": [...], "amplitude_state", "stop", "warning"}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cycles {
    /// The Hopf point the branch starts at.
    pub hopf: HopfPoint,
    /// The orbits in continuation order (starting next to the Hopf point).
    pub branch: Vec<BranchPoint>,
    /// The state whose amplitude is reported.
    pub amplitude_state: String,
    /// Why the continuation stopped.
    pub stop: String,
    /// `null`, or what limits the reading of the branch: the number of orbits whose stability
    /// is undecided (`stable: null`) and why.
    pub warning: Option<String>,
    /// The coordinates dropped by a symmetry reduction (`reduce.rs`: a cyclic coordinate such
    /// as a heading), with their drift per period; empty (and not serialised) for a model
    /// without a neutral mode. When present, `floquet` and the monodromy matrices are the
    /// reduced system's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reduced: Vec<super::reduce::ReducedCoordinate>,
    /// The full orbits (initial points, monodromy matrices, all amplitudes).
    #[serde(skip)]
    pub orbits: Vec<PeriodicOrbit>,
}

impl Cycles {
    /// The speeds where the branch turns back (folds, saddle-node bifurcations of cycles):
    /// interior extrema of speed along the branch, each located by the vertex of the parabola
    /// through the three points around it, with the amplitude interpolated there. A reversal
    /// by less than `10⁻¹⁰ · max(|v|, 1)` on either side is the Newton noise of a branch at
    /// constant speed (the centre family of a linear model), not a fold. The parabola is in
    /// the orbit index, not the arclength, so near a fold (where the amplitude changes fastest
    /// along the branch) it places the amplitude poorly: [`super::refined_folds`] refines each
    /// of these on the branch and falls back to this.
    pub fn folds(&self) -> Vec<(f64, f64)> {
        self.fold_indices()
            .into_iter()
            .map(|k| self.parabola_fold(k))
            .collect()
    }

    /// The indices `k` of the orbits at interior extrema of speed along the branch (the
    /// orbit `k` of each fold, with orbits on both sides), by the test of [`Cycles::folds`].
    pub fn fold_indices(&self) -> Vec<usize> {
        let b = &self.branch;
        (1..b.len().saturating_sub(1))
            .filter(|&k| {
                let (d0, d1) = (b[k].speed - b[k - 1].speed, b[k + 1].speed - b[k].speed);
                let noise = 1e-10 * b[k].speed.abs().max(1.0);
                d0 * d1 < 0.0 && d0.abs() > noise && d1.abs() > noise
            })
            .collect()
    }

    /// The fold next to orbit `k` (an index of [`Cycles::fold_indices`]) by the vertex of the
    /// parabola through the speeds of orbits `k − 1, k, k + 1` in their index, with the
    /// amplitude interpolated linearly there: `(speed, amplitude)`.
    pub(super) fn parabola_fold(&self, k: usize) -> (f64, f64) {
        let b = &self.branch;
        // Parabola v(s) through (s−1, s0, s1) with s = arclength-like index.
        let (va, vb, vc) = (b[k - 1].speed, b[k].speed, b[k + 1].speed);
        let curv = va - 2.0 * vb + vc;
        let (v, t) = if curv != 0.0 {
            let t = (va - vc) / (2.0 * curv);
            (vb - (vc - va) * (vc - va) / (8.0 * curv), t)
        } else {
            (vb, 0.0)
        };
        let amp = if t < 0.0 {
            b[k].amplitude + t * (b[k].amplitude - b[k - 1].amplitude)
        } else {
            b[k].amplitude + t * (b[k + 1].amplitude - b[k].amplitude)
        };
        (v, amp)
    }
}

/// Finds the first Hopf point of `x = 0` in speed and continues the branch of periodic orbits
/// born there. See [`continue_from_hopf`].
///
/// A neutral mode at the Hopf speed (a real eigenvalue within `10⁻⁹ max(1, max|λ|)` of 0)
/// makes the orbits a family along the neutral direction, and the shooting's Newton matrix
/// singular. If the mode is a symmetry (a cyclic coordinate, [`super::Reduced`]) the branch is
/// continued on the reduced system and the dropped coordinate reported in [`Cycles::reduced`];
/// any other neutral mode (a curve of equilibria) is refused with
/// [`NonlinearError::NeutralMode`] by [`find_hopf`].
pub fn cycles(model: &dyn Model, p: &[f64], settings: &ContinuationSettings) -> Result<Cycles> {
    let hopf = find_hopf(model, p, &settings.hopf)?;
    if let Some(r) = super::reduce::symmetry_at(model, p, hopf.speed)? {
        return r.cycles(p, hopf.speed, settings);
    }
    continue_from_hopf(model, p, &hopf, settings)
}

/// Continues the branch of periodic orbits born at `hopf` by pseudo-arclength continuation.
///
/// Unknowns `y = (x₀, T, v)` (`v` the speed). Each step solves, by Newton's method,
///
/// ```text
/// φ(T, x₀; v) − x₀ = 0                         periodicity (n equations)
/// ⟨x₀ − x̃₀, f(x̃₀; ṽ)⟩ = 0                      phase: x₀ on the plane through the predictor x̃₀
/// ⟨y − yₖ, τₖ⟩ − Δs = 0                         pseudo-arclength
/// ```
///
/// with Jacobian rows `[M − I, f(φ), ∂φ/∂v]`, `[f(x̃₀)ᵀ, 0, 0]`, `τₖᵀ`, where the monodromy
/// `M` and `∂φ/∂v` come from the variational equations (see the `flow` module). The tangent
/// `τₖ₊₁` solves the same bordered system with the last row `τₖᵀ` and right-hand side
/// `(0, …, 0, 1)`, so it keeps its orientation through folds.
///
/// Start: with `q` the critical eigenvector (rotated so the amplitude state's entry is real),
/// the first predictor is `x₀ = 2ρ Re q`, `T = 2π/ω`, `v = v_H − ω l₁ ρ² / α'(v_H)`, with `ρ`
/// such that the amplitude state's amplitude is `first_amplitude`; the first "previous point"
/// is the Hopf point `(0, 2π/ω, v_H)` with tangent `(Re q/‖Re q‖, 0, 0)`.
///
/// Step control: `Δs` grows ×1.5 after a step that converged in ≤ 3 iterations, shrinks ×0.7
/// after one that needed ≥ 6, and is halved (then retried) after a failure, within
/// `[min_step, max_step]`.
///
/// # Errors
/// Bad parameters or settings, or a failure of the very first orbit. Later failures end the
/// branch (see [`Cycles::stop`]).
pub fn continue_from_hopf(
    model: &dyn Model,
    p: &[f64],
    hopf: &HopfPoint,
    settings: &ContinuationSettings,
) -> Result<Cycles> {
    check_params(model, p)?;
    let info = model.info();
    let n = info.n();
    let kv = speed_index(model)?;
    let ly = hopf.lyapunov.as_ref().ok_or(NonlinearError::NoHopf {
        model: info.name,
        v_min: settings.hopf.v_min,
        v_max: settings.hopf.v_max,
        detail: "the Hopf point carries no normal-form data; compute it with find_hopf".into(),
    })?;
    let start = Start::new(model, hopf, ly, settings)?;
    let (amp_idx, t_h, nq, rho) = (start.amp_idx, start.t_h, start.nq, start.rho);
    let m = n + 2;
    let mut y_prev = vec![0.0; m];
    y_prev[n] = t_h;
    y_prev[n + 1] = hopf.speed;
    let mut tau = vec![0.0; m];
    for (t, &x) in tau.iter_mut().zip(&start.re_q) {
        *t = x / nq;
    }
    let mut ds = 2.0 * rho * nq;
    // The first predictor carries the normal form's speed offset.
    let mut first_pred = Some(start.predictor(hopf.speed, rho));
    let mut branch = Vec::new();
    let mut orbits = Vec::new();
    let stop;
    loop {
        if branch.len() >= settings.max_points {
            stop = format!("reached max_points = {}", settings.max_points);
            break;
        }
        let pred: Vec<f64> = match first_pred.take() {
            Some(y) => y,
            None => (0..m).map(|i| y_prev[i] + ds * tau[i]).collect(),
        };
        match corrector(model, p, kv, &y_prev, &tau, ds, &pred, settings) {
            Ok((y, iters)) => {
                let (point, orbit, tangent) =
                    describe(model, p, kv, &y, &tau, amp_idx, iters, settings)?;
                let end = end_of_branch(&point, &start, settings, info.states[amp_idx]);
                branch.push(point);
                orbits.push(orbit);
                y_prev = y;
                tau = tangent;
                if iters <= 3 {
                    ds = (ds * 1.5).min(settings.max_step);
                } else if iters >= 6 {
                    ds = (ds * 0.7).max(settings.min_step);
                }
                if let Some(reason) = end {
                    stop = reason;
                    break;
                }
            }
            Err(e) => {
                if branch.is_empty() && ds < 1e-3 * 2.0 * rho * nq {
                    return Err(e);
                }
                ds *= 0.5;
                if ds < settings.min_step {
                    stop = format!(
                        "step size fell below min_step = {} after: {e}",
                        settings.min_step
                    );
                    break;
                }
                if branch.is_empty() {
                    // Retry the first point closer to the Hopf point.
                    first_pred = Some(start.predictor(hopf.speed, ds / (2.0 * nq)));
                }
            }
        }
    }
    let undecided = branch.iter().filter(|b| b.stable.is_none()).count();
    let warning = (undecided > 0).then(|| {
        format!(
            "the stability of {undecided} of {} orbits is undecided: a non-trivial Floquet \
             multiplier lies within the multipliers' accuracy of the unit circle (a centre \
             family of cycles, as a linear model has)",
            branch.len()
        )
    });
    Ok(Cycles {
        hopf: hopf.clone(),
        branch,
        amplitude_state: info.states[amp_idx].to_string(),
        stop,
        warning,
        reduced: Vec::new(),
        orbits,
    })
}

/// The start of a branch at a Hopf point: the amplitude state, the critical eigenvector's real
/// part rotated so that state's entry is real and positive, and the normal form's first orbit.
struct Start {
    /// Index of the amplitude state.
    amp_idx: usize,
    /// `Re q` after the rotation: `x₀ = 2ρ Re q` is where the amplitude state peaks.
    re_q: Vec<f64>,
    /// `‖Re q‖`.
    nq: f64,
    /// The period `2π/ω` at the Hopf point.
    t_h: f64,
    /// `ρ` of the first orbit, whose amplitude state has amplitude `first_amplitude`.
    rho: f64,
    /// The normal form's speed offset `−ω l₁ ρ² / α'(v_H)` of the first orbit (0 at a
    /// degenerate Hopf point).
    dv: f64,
}

impl Start {
    /// The start of the branch at `hopf` with normal-form data `ly`.
    fn new(
        model: &dyn Model,
        hopf: &HopfPoint,
        ly: &super::hopf::Lyapunov,
        settings: &ContinuationSettings,
    ) -> Result<Start> {
        let q = &ly.q;
        let n = model.info().n();
        let amp_idx = match &settings.amplitude_state {
            Some(name) => state_index(model, name)?,
            None => articulation_state(model).unwrap_or_else(|| {
                (0..n)
                    .max_by(|&i, &j| q[i][0].hypot(q[i][1]).total_cmp(&q[j][0].hypot(q[j][1])))
                    .unwrap_or(0)
            }),
        };
        if !(settings.first_amplitude.is_finite() && settings.first_amplitude > 0.0) {
            return Err(NonlinearError::Core(CoreError::InvalidSetting {
                name: "first_amplitude",
                value: settings.first_amplitude,
                reason: "must be positive",
            }));
        }
        let qk = nalgebra::Complex::new(q[amp_idx][0], q[amp_idx][1]);
        if qk.norm() == 0.0 {
            return Err(NonlinearError::Core(CoreError::InvalidSetting {
                name: "amplitude_state",
                value: 0.0,
                reason: "the critical mode does not move this state; choose another",
            }));
        }
        let rot = qk.conj() / qk.norm();
        let re_q: Vec<f64> = q
            .iter()
            .map(|z| (nalgebra::Complex::new(z[0], z[1]) * rot).re)
            .collect();
        let omega = ly.omega;
        let rho = settings.first_amplitude / (2.0 * qk.norm());
        let dv = if hopf.kind == super::hopf::HopfKind::Degenerate || hopf.dalpha_dv == 0.0 {
            0.0
        } else {
            -omega * ly.l1 * rho * rho / hopf.dalpha_dv
        };
        Ok(Start {
            amp_idx,
            nq: norm(&re_q),
            re_q,
            t_h: 2.0 * std::f64::consts::PI / omega,
            rho,
            dv,
        })
    }

    /// The predictor `y = (2r Re q, 2π/ω, v_H + dv (r/ρ)²)` of a first orbit of size `r`
    /// (`r = ρ` the normal form's first orbit; smaller on a retry), `v_h` the Hopf speed.
    fn predictor(&self, v_h: f64, r: f64) -> Vec<f64> {
        let mut y: Vec<f64> = self.re_q.iter().map(|&x| 2.0 * r * x).collect();
        y.push(self.t_h);
        y.push(
            v_h + if self.dv == 0.0 {
                0.0
            } else {
                self.dv * (r / self.rho) * (r / self.rho)
            },
        );
        y
    }
}

/// Why the branch ends at `point`, if it does: its speed left the search range, the amplitude
/// of the amplitude state (`amp_name`) exceeded `max_amplitude`, or the period exceeded
/// `max_period_factor × 2π/ω`.
fn end_of_branch(
    point: &BranchPoint,
    start: &Start,
    settings: &ContinuationSettings,
    amp_name: &str,
) -> Option<String> {
    let (v, amp, period) = (point.speed, point.amplitude, point.period);
    let v_range = (settings.hopf.v_min, settings.hopf.v_max);
    if v < v_range.0 || v > v_range.1 {
        return Some(format!(
            "speed {v} left the range [{}, {}]",
            v_range.0, v_range.1
        ));
    }
    if amp > settings.max_amplitude {
        return Some(format!(
            "amplitude {amp} of {amp_name} exceeded max_amplitude = {}",
            settings.max_amplitude
        ));
    }
    if period > settings.max_period_factor * start.t_h {
        return Some(format!(
            "period {period} s exceeded {} × 2π/ω (approaching a homoclinic orbit?)",
            settings.max_period_factor
        ));
    }
    None
}

/// The bordered shooting matrix `[[M − I, f(φ), ∂φ/∂v], [gᵀ, 0, 0], [τᵀ]]` (column-major,
/// `(n+2) × (n+2)`) and the end state `φ(T, x₀; v)`.
fn bordered(
    model: &dyn Model,
    p: &[f64],
    kv: usize,
    y: &[f64],
    g: &[f64],
    tau: &[f64],
    settings: &ContinuationSettings,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let n = y.len() - 2;
    let m = n + 2;
    let (period, v) = (y[n], y[n + 1]);
    if !(period.is_finite() && period > 0.0 && v.is_finite()) {
        return Err(NonlinearError::Core(CoreError::InvalidSetting {
            name: "period",
            value: period,
            reason: "the continuation reached a non-positive period",
        }));
    }
    let pv = with_speed(model, p, v)?;
    let vf = variational_flow(
        model,
        &pv,
        Some(kv),
        &y[..n],
        period,
        &settings.shooting.tol,
    )
    .map_err(|(t, message)| NonlinearError::Integration { t, message })?;
    let fend = rhs0(model, &vf.x, &pv);
    let s = vf.s.unwrap_or_else(|| vec![0.0; n]);
    let mut a = vec![0.0; m * m];
    for j in 0..n {
        for i in 0..n {
            a[i + j * m] = vf.phi[i + j * n] - if i == j { 1.0 } else { 0.0 };
        }
        a[n + j * m] = g[j];
    }
    for i in 0..n {
        a[i + n * m] = fend[i];
        a[i + (n + 1) * m] = s[i];
    }
    for j in 0..m {
        a[n + 1 + j * m] = tau[j];
    }
    Ok((a, vf.x))
}

/// Newton's method for one pseudo-arclength step from `y_prev` along `tau`, starting at
/// `pred`. Returns the solution and the iterations used.
#[allow(clippy::too_many_arguments)]
pub(super) fn corrector(
    model: &dyn Model,
    p: &[f64],
    kv: usize,
    y_prev: &[f64],
    tau: &[f64],
    ds: f64,
    pred: &[f64],
    settings: &ContinuationSettings,
) -> Result<(Vec<f64>, usize)> {
    let m = y_prev.len();
    let n = m - 2;
    let x_pred = &pred[..n];
    let g = rhs0(model, x_pred, &with_speed(model, p, pred[n + 1])?);
    if norm(&g) == 0.0 {
        return Err(NonlinearError::TrivialOrbit { size: norm(x_pred) });
    }
    let size_pred = norm_inf(x_pred);
    let tol = settings.shooting.newton_tol;
    let mut y = pred.to_vec();
    let mut residual = f64::INFINITY;
    for it in 1..=settings.max_iter {
        let (a, xend) = bordered(model, p, kv, &y, &g, tau, settings)?;
        let mut r = vec![0.0; m];
        for i in 0..n {
            r[i] = -(xend[i] - y[i]);
        }
        let dx: Vec<f64> = (0..n).map(|i| y[i] - x_pred[i]).collect();
        r[n] = -dot(&dx, &g);
        let dy: Vec<f64> = (0..m).map(|i| y[i] - y_prev[i]).collect();
        r[n + 1] = -(dot(&dy, tau) - ds);
        residual = norm_inf(&r[..n]);
        let delta = solve(&a, m, &r, "the continuation Newton step")?;
        for i in 0..m {
            y[i] += delta[i];
        }
        let size = norm_inf(&y[..n]);
        if size <= 1e-3 * size_pred {
            return Err(NonlinearError::TrivialOrbit { size });
        }
        if norm_inf(&delta[..n]) <= tol * size
            && delta[n].abs() <= tol * y[n].abs()
            && delta[n + 1].abs() <= tol * y[n + 1].abs().max(1.0)
        {
            return Ok((y, it));
        }
    }
    Err(NonlinearError::NoConvergence {
        iterations: settings.max_iter,
        residual,
    })
}

/// The branch point, full orbit and new tangent at a converged continuation solution `y`.
#[allow(clippy::too_many_arguments)]
pub(super) fn describe(
    model: &dyn Model,
    p: &[f64],
    kv: usize,
    y: &[f64],
    tau_prev: &[f64],
    amp_idx: usize,
    iterations: usize,
    settings: &ContinuationSettings,
) -> Result<(BranchPoint, PeriodicOrbit, Vec<f64>)> {
    let m = y.len();
    let n = m - 2;
    let (period, v) = (y[n], y[n + 1]);
    let pv = with_speed(model, p, v)?;
    let g = rhs0(model, &y[..n], &pv);
    let (a, xend) = bordered(model, p, kv, y, &g, tau_prev, settings)?;
    let mut e = vec![0.0; m];
    e[n + 1] = 1.0;
    let t = solve(&a, m, &e, "the continuation tangent")?;
    let tn = norm(&t);
    let tangent: Vec<f64> = t.iter().map(|v| v / tn).collect();
    // Recover M from the bordered matrix's upper-left block.
    let mut mono = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            mono[i + j * n] = a[i + j * m] + if i == j { 1.0 } else { 0.0 };
        }
    }
    let floquet = Floquet::from_monodromy(&mono, n)?;
    let pts = sample_orbit(
        model,
        &pv,
        &y[..n],
        period,
        settings.shooting.samples.max(8),
        &settings.shooting.tol,
    )
    .map_err(|(t, message)| NonlinearError::Integration { t, message })?;
    let amplitude = amplitudes(&pts, n);
    let residual = norm_inf(&(0..n).map(|i| xend[i] - y[i]).collect::<Vec<_>>());
    let point = BranchPoint {
        speed: v,
        amplitude: amplitude[amp_idx],
        period,
        stable: floquet.stable,
        floquet: floquet.multipliers.clone(),
    };
    let orbit = PeriodicOrbit {
        speed: Some(v),
        x0: y[..n].to_vec(),
        period,
        monodromy: mono,
        floquet,
        amplitude,
        iterations,
        residual,
    };
    Ok((point, orbit, tangent))
}
