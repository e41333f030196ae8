//! Reduction of a model by a continuous symmetry (a cyclic coordinate), so that the Hopf
//! analysis and the continuation of limit cycles run on a system whose periodic orbits are
//! isolated.
//!
//! A neutral eigenvalue 0 of `J(0) = ∂f/∂x` at the Hopf speed has a null vector `e`. When the
//! vector field does not change along `e` — `J(x) e = 0` at every state, so
//! `f(x + s e) = f(x)` for all `s` — the model has a one-parameter symmetry: a cyclic coordinate
//! (`e` a unit vector: a state on which no derivative depends, such as a heading) or a cyclic
//! coordinate in disguise (Lagrange's car–caravan `pacejka_lagrange`: shifting the heading `ψ`
//! by `s` and the lateral velocity `Ẏ` by `V s` leaves the body-frame slip velocities, hence
//! every derivative, unchanged). The test is numerical and exact to rounding:
//! `‖J(x) e‖∞ ≤ 10⁻⁹ ‖J(x)‖∞ ‖e‖∞` at `x = 0` and at [`PROBES`] seeded pseudo-random states.
//!
//! Choosing one state `k` with `e_k ≠ 0` (normalised to `e_k = 1`) splits every state as
//! `x = E z + s e`, with `E` the embedding of the `n − 1` remaining states `z` (`x_k = 0`).
//! Then `ẋ = f(E z)` gives the reduced system and the drift along the symmetry:
//!
//! ```text
//! ż_i = f_i(E z) − e_i f_k(E z)   (i ≠ k),        ṡ = f_k(E z).
//! ```
//!
//! A periodic orbit of the reduced system is a relative periodic orbit of the full one: after
//! one period the full state has moved by `Δs e`, `Δs = ∫₀ᵀ f_k(E z(t)) dt` (the heading drift
//! per period: 0 on an orbit symmetric under the model's mirror symmetry). `k` is chosen
//! among the states whose row of `J(0)` is a unit row (a position whose derivative is a state,
//! as `der(ψ) = r`), the one with the largest `|e_k|`; if there is none, the largest `|e_k|`.
//!
//! A neutral mode that is not a symmetry (a curve of equilibria such as the straight runs of
//! `car_trailer_large_angle` at any heading, where `Ẏ = V tan ψ₀` because the forward speed is
//! prescribed in the ground frame) is not reduced: [`find_hopf`](super::find_hopf) keeps its
//! named refusal.

use std::sync::Mutex;

use ctc_runtime::{Model, ModelInfo, ParamError, StateGroup};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::continuation::{ContinuationSettings, Cycles, continue_from_hopf};
use super::error::{NonlinearError, Result};
use super::flow::sample_orbit;
use super::hopf::{HopfPoint, HopfSettings, hopf_at, neutral_eigenvalue};
use super::linalg::C64;
use super::model::{jacobian0, rhs0, with_speed};
use super::named::NamedValues;

/// Number of pseudo-random states (besides the equilibrium) at which the symmetry is tested.
pub const PROBES: usize = 4;

/// Half-width of the box `[−w, w]ⁿ` the probe states are drawn from (small enough to stay in
/// every shipped model's domain, large enough that a coupling through a nonlinearity shows).
const PROBE_WIDTH: f64 = 0.1;

/// Relative tolerance of the symmetry test `‖J(x) e‖∞ ≤ tol ‖J(x)‖∞ ‖e‖∞`.
const SYMMETRY_TOL: f64 = 1e-9;

/// A coordinate dropped by the reduction, as `ctc cycles` reports it:
/// `{"state", "direction": {STATE: e_i, …}, "drift_per_period": [...], "amplitude": [...]}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReducedCoordinate {
    /// The dropped state `x_k` (held at 0 in the reduced system).
    pub state: String,
    /// The symmetry direction `e` at the Hopf speed, every state by name, normalised to
    /// `e_k = 1`: shifting the full state by `s e` changes no derivative.
    pub direction: NamedValues,
    /// Per branch point (same order as `branch`): `Δs = ∫₀ᵀ f_k dt`, how far the orbit moves
    /// along the symmetry in one period (for a heading: the heading change per period, rad).
    pub drift_per_period: Vec<f64>,
    /// Per branch point: half peak-to-peak of `s(t) − Δs t / T` over one period, the dropped
    /// coordinate's own oscillation.
    pub amplitude: Vec<f64>,
}

/// `model` with the symmetry coordinate `k` dropped: the `n − 1` states `z`, the right-hand
/// side `ż_i = f_i(E z) − e_i f_k(E z)`. It implements [`Model`] as `A = I`, `B = 0`,
/// `V = ż` (so every analysis of a `&dyn Model` runs on it unchanged); the direction `e`
/// depends on the parameters (for `pacejka_lagrange` it is `(V, 1, 0, 0, 0)`) and is
/// recomputed from the null vector of `J(0)` for each parameter set (a few are cached).
/// Unlike a generated model its evaluations allocate.
pub struct Reduced<'a> {
    model: &'a dyn Model,
    k: usize,
    info: &'static ModelInfo,
    cache: Mutex<Vec<(Vec<f64>, Vec<f64>)>>,
}

/// The reduction of `model` at speed `v` (parameters `p`) if `J(0)` has a neutral eigenvalue
/// there ([`neutral_eigenvalue`]) whose mode is a symmetry; `None` if there is no neutral
/// eigenvalue or it is not a symmetry.
pub(crate) fn symmetry_at<'a>(
    model: &'a dyn Model,
    p: &[f64],
    v: f64,
) -> Result<Option<Reduced<'a>>> {
    if neutral_eigenvalue(model, p, v)?.is_none() {
        return Ok(None);
    }
    Reduced::detect(model, &with_speed(model, p, v)?)
}

impl<'a> Reduced<'a> {
    /// The reduction of `model` at parameters `p` if `J(0)` has a one-dimensional null space
    /// spanned by a symmetry direction (module docs); `None` otherwise.
    pub fn detect(model: &'a dyn Model, p: &[f64]) -> Result<Option<Reduced<'a>>> {
        let n = model.info().n();
        let Some(e) = null_vector(model, p) else {
            return Ok(None);
        };
        if !probe_states(n).iter().all(|x| annihilates(model, p, x, &e)) {
            return Ok(None);
        }
        let j0 = jacobian0(model, &vec![0.0; n], p);
        let big = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let unit_row = |i: usize| {
            let row: Vec<f64> = (0..n).map(|c| j0[i + c * n]).collect();
            row.iter().filter(|&&v| v == 1.0).count() == 1
                && row.iter().filter(|&&v| v != 0.0).count() == 1
        };
        let pick = |prefer: bool| {
            (0..n)
                .filter(|&i| e[i].abs() > 1e-6 * big && (!prefer || unit_row(i)))
                .max_by(|&i, &j| e[i].abs().total_cmp(&e[j].abs()))
        };
        let Some(k) = pick(true).or_else(|| pick(false)) else {
            return Ok(None);
        };
        Ok(Some(Reduced {
            model,
            k,
            info: reduced_info(model.info(), k),
            cache: Mutex::new(Vec::new()),
        }))
    }

    /// The index of the dropped state in the full model.
    pub fn dropped(&self) -> usize {
        self.k
    }

    /// The full state `E z` (the dropped coordinate at 0).
    pub fn embed(&self, z: &[f64]) -> Vec<f64> {
        let mut x = z.to_vec();
        x.insert(self.k, 0.0);
        x
    }

    /// The symmetry direction `e` (with `e_k = 1`) at parameters `p`.
    pub fn direction(&self, p: &[f64]) -> Vec<f64> {
        let mut cache = self.cache.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, e)) = cache.iter().find(|(q, _)| q.as_slice() == p) {
            return e.clone();
        }
        let e = null_vector(self.model, p).map_or_else(
            || vec![f64::NAN; self.model.info().n()],
            |e| {
                let ek = e[self.k];
                e.iter().map(|v| v / ek).collect()
            },
        );
        if cache.len() >= 4 {
            cache.remove(0);
        }
        cache.push((p.to_vec(), e.clone()));
        e
    }

    /// Rows `i ≠ k` of `m − e m_k` for a column-major `n × cols` matrix `m` of the full model
    /// (`f` when `cols = 1`, `∂f/∂u`), restricted to the columns `keep` of `m`.
    fn project(&self, m: &[f64], cols: &[usize], e: &[f64], out: &mut [f64]) {
        let n = e.len();
        let rows = n - 1;
        for (c_out, &c) in cols.iter().enumerate() {
            for (i_out, i) in (0..n).filter(|&i| i != self.k).enumerate() {
                out[i_out + c_out * rows] = m[i + c * n] - e[i] * m[self.k + c * n];
            }
        }
    }

    /// The Hopf point of the reduced system at the critical speed `v_h`, with the critical
    /// eigenvector lifted to the full state (`q = E q_z + c e`, `c = (J E q_z)_k / iω`, an
    /// eigenvector of the full `J(0)`), so that [`HopfPoint::predicted_amplitude`] indexes the
    /// full model's states.
    pub fn hopf_at(&self, p: &[f64], v_h: f64, settings: &HopfSettings) -> Result<HopfPoint> {
        self.lift(p, hopf_at(self, p, v_h, settings)?)
    }

    /// The reduced system's Hopf point `h` with its eigenvectors lifted to the full state (see
    /// [`Reduced::hopf_at`]).
    fn lift(&self, p: &[f64], mut h: HopfPoint) -> Result<HopfPoint> {
        let v_h = h.speed;
        let ph = with_speed(self.model, p, v_h)?;
        let n = self.model.info().n();
        let e = self.direction(&ph);
        let j = jacobian0(self.model, &vec![0.0; n], &ph);
        if let Some(ly) = h.lyapunov.as_mut() {
            let qz: Vec<C64> = ly.q.iter().map(|z| C64::new(z[0], z[1])).collect();
            let mut q = qz.clone();
            q.insert(self.k, C64::new(0.0, 0.0));
            let jq_k: C64 = (0..n).map(|c| q[c] * j[self.k + c * n]).sum();
            let c = jq_k / C64::new(0.0, ly.omega);
            for (qi, ei) in q.iter_mut().zip(&e) {
                *qi += c * ei;
            }
            ly.q = q.iter().map(|z| [z.re, z.im]).collect();
            ly.p.insert(self.k, [0.0, 0.0]);
        }
        Ok(h)
    }

    /// The branch of limit cycles of the reduced system born at the Hopf speed `v_h`, mapped
    /// back to the full model: orbits' initial points and amplitudes over every state, the
    /// dropped coordinate's drift and oscillation per period in [`Cycles::reduced`]. The
    /// Floquet multipliers and monodromy matrices are the reduced system's (the symmetry's
    /// multiplier 1 is left out).
    pub fn cycles(&self, p: &[f64], v_h: f64, settings: &ContinuationSettings) -> Result<Cycles> {
        let full = self.model.info();
        if settings.amplitude_state.as_deref() == Some(full.states[self.k]) {
            return Err(NonlinearError::DroppedState {
                state: full.states[self.k].to_owned(),
            });
        }
        let hopf = hopf_at(self, p, v_h, &settings.hopf)?;
        let mut cyc = continue_from_hopf(self, p, &hopf, settings)?;
        let mut coord = ReducedCoordinate {
            state: full.states[self.k].to_owned(),
            direction: NamedValues(
                full.states
                    .iter()
                    .map(|s| s.to_string())
                    .zip(self.direction(&with_speed(self.model, p, v_h)?))
                    .collect(),
            ),
            drift_per_period: Vec::new(),
            amplitude: Vec::new(),
        };
        for orbit in &mut cyc.orbits {
            let pv = with_speed(self.model, p, orbit.speed.unwrap_or(v_h))?;
            let (drift, amp) = self.drift(&pv, &orbit.x0, orbit.period, settings)?;
            coord.drift_per_period.push(drift);
            coord.amplitude.push(amp);
            orbit.x0 = self.embed(&orbit.x0);
            orbit.amplitude.insert(self.k, amp);
        }
        cyc.hopf = self.lift(p, hopf)?;
        cyc.reduced = vec![coord];
        Ok(cyc)
    }

    /// `(Δs, amplitude)` of the dropped coordinate over the orbit of the reduced system from
    /// `z0` with period `t`: `ṡ = f_k(E z)` integrated by the trapezoidal rule on the orbit's
    /// equally spaced samples (for a periodic integrand the rule converges geometrically).
    fn drift(
        &self,
        p: &[f64],
        z0: &[f64],
        t: f64,
        settings: &ContinuationSettings,
    ) -> Result<(f64, f64)> {
        let m = settings.shooting.samples.max(256);
        let nz = z0.len();
        let pts = sample_orbit(self, p, z0, t, m, &settings.shooting.tol)
            .map_err(|(t, message)| NonlinearError::Integration { t, message })?;
        let rate: Vec<f64> = pts
            .chunks(nz)
            .map(|z| rhs0(self.model, &self.embed(z), p)[self.k])
            .collect();
        let h = t / m as f64;
        let drift = h * (rate[..m].iter().sum::<f64>());
        // s(t) − Δs t/T at the samples, by the cumulative trapezoidal rule.
        let (mut s, mut lo, mut hi) = (0.0, 0.0f64, 0.0f64);
        for i in 1..=m {
            s += 0.5 * h * (rate[i - 1] + rate[i]);
            let d = s - drift * i as f64 / m as f64;
            lo = lo.min(d);
            hi = hi.max(d);
        }
        Ok((drift, 0.5 * (hi - lo)))
    }
}

impl Model for Reduced<'_> {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }

    fn validate(&self, p: &[f64]) -> std::result::Result<(), ParamError> {
        self.model.validate(p)
    }

    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        let n = self.info.n();
        out.fill(0.0);
        for i in 0..n {
            out[i + i * n] = 1.0;
        }
    }

    fn linear_matrix(&self, _p: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }

    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.rhs(x, u, p, out);
    }

    fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.model.info().n();
        let mut f = vec![0.0; n];
        self.model.rhs(&self.embed(x), u, p, &mut f);
        self.project(&f, &[0], &self.direction(p), out);
    }

    fn jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.model.info().n();
        let mut j = vec![0.0; n * n];
        self.model.jacobian(&self.embed(x), u, p, &mut j);
        let cols: Vec<usize> = (0..n).filter(|&c| c != self.k).collect();
        self.project(&j, &cols, &self.direction(p), out);
    }

    fn input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let (n, nu) = (self.model.info().n(), u.len());
        let mut b = vec![0.0; n * nu];
        self.model.input_jacobian(&self.embed(x), u, p, &mut b);
        let cols: Vec<usize> = (0..nu).collect();
        self.project(&b, &cols, &self.direction(p), out);
    }

    fn outputs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.model.outputs(&self.embed(x), u, p, out);
    }
}

/// The unit null vector of `J(0)` at `p` when its null space is one-dimensional: the right
/// singular vector of the smallest singular value `σ₁ ≤ 10⁻⁹ σ_max`, the next one above
/// `10⁻⁶ σ_max`. `None` otherwise (no neutral mode, or several).
fn null_vector(model: &dyn Model, p: &[f64]) -> Option<Vec<f64>> {
    let n = model.info().n();
    let j = jacobian0(model, &vec![0.0; n], p);
    if n < 2 || !j.iter().all(|v| v.is_finite()) {
        return None;
    }
    let svd = DMatrix::from_column_slice(n, n, &j).svd(false, true);
    let v_t = svd.v_t?;
    let s = &svd.singular_values;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| s[a].total_cmp(&s[b]));
    let top = s[order[n - 1]];
    (s[order[0]] <= 1e-9 * top && s[order[1]] > 1e-6 * top)
        .then(|| v_t.row(order[0]).iter().copied().collect())
}

/// Whether `‖J(x) e‖∞ ≤ 10⁻⁹ ‖J(x)‖∞ ‖e‖∞` (all finite).
fn annihilates(model: &dyn Model, p: &[f64], x: &[f64], e: &[f64]) -> bool {
    let n = e.len();
    let j = jacobian0(model, x, p);
    let je = (0..n)
        .map(|i| (0..n).map(|c| j[i + c * n] * e[c]).sum::<f64>().abs())
        .fold(0.0, f64::max);
    let j_inf = (0..n)
        .map(|i| (0..n).map(|c| j[i + c * n].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let e_inf = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    je.is_finite() && j_inf.is_finite() && je <= SYMMETRY_TOL * j_inf * e_inf
}

/// `x = 0` and [`PROBES`] states with entries uniform in `[−PROBE_WIDTH, PROBE_WIDTH]`, from a
/// fixed seed (a splitmix64 sequence: the same states on every run and platform).
fn probe_states(n: usize) -> Vec<Vec<f64>> {
    let mut seed: u64 = 0x5eed_c7c0_2026_1221;
    let mut next = || {
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out = vec![vec![0.0; n]];
    for _ in 0..PROBES {
        out.push((0..n).map(|_| PROBE_WIDTH * (2.0 * next() - 1.0)).collect());
    }
    out
}

/// The `ModelInfo` of `info` without state `k` (also removed from its groups), leaked once per
/// (model, `k`): the [`Model`] trait hands out `&'static ModelInfo`.
fn reduced_info(info: &'static ModelInfo, k: usize) -> &'static ModelInfo {
    type Entry = (usize, usize, &'static ModelInfo);
    static MADE: Mutex<Vec<Entry>> = Mutex::new(Vec::new());
    let key = std::ptr::from_ref(info) as usize;
    let mut made = MADE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, _, r)) = made.iter().find(|(m, kk, _)| *m == key && *kk == k) {
        return r;
    }
    let dropped = info.states[k];
    let states: Vec<&'static str> = info
        .states
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != k)
        .map(|(_, s)| *s)
        .collect();
    let groups: Vec<StateGroup> = info
        .groups
        .iter()
        .map(|g| StateGroup {
            name: g.name,
            states: Box::leak(
                g.states
                    .iter()
                    .copied()
                    .filter(|s| *s != dropped)
                    .collect::<Vec<_>>()
                    .into_boxed_slice(),
            ),
        })
        .collect();
    let r: &'static ModelInfo = Box::leak(Box::new(ModelInfo {
        states: Box::leak(states.into_boxed_slice()),
        groups: Box::leak(groups.into_boxed_slice()),
        ..*info
    }));
    made.push((key, k, r));
    r
}
