//! Modes: eigenvalues of `J(speed)` as frequency, damping ratio and a label naming the states
//! (or state groups) that dominate the eigenvector, at one speed or tracked across a speed sweep.

use crate::core::CoreError;
use std::borrow::Cow;

use ctc_runtime::nalgebra::Complex;
use ctc_runtime::{Model, ModelInfo};
use serde::{Deserialize, Serialize};

use super::participation::ParticipationWorkspace;
pub use super::participation::participation;
use super::track::{Predictor, Tracker};
use super::{LinearError, kmh};
use crate::core::eigen::{EigenBatch, EigenSolver, descending, modulus};
use crate::core::lanes::LANES;
use crate::core::linearize::{DEFAULT_EQUILIBRIUM_TOL, Linearizer, inf_norm};
use crate::core::speed_form::SpeedForm;

/// One mode at one speed: a real eigenvalue, or a complex pair `m ± jn` reported once, by its
/// member with `Im ≥ 0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeSummary {
    /// The mode's identity: in a sweep ([`eigen_sweep`]) the tracked slot, the same for the same
    /// physical mode at every speed; at a single speed ([`modal_analysis`]) the position in
    /// the descending-real-part order.
    pub id: usize,
    /// `Re λ` [1/s].
    pub re: f64,
    /// `Im λ` [rad/s], `≥ 0`.
    pub im: f64,
    /// The damped natural frequency `|Im λ| / 2π` (Hz) (0 for a real eigenvalue).
    pub frequency_hz: f64,
    /// The damping ratio `ζ = −Re λ / |λ|` (1 for a stable real eigenvalue, −1 for an unstable
    /// one), or `None` (JSON `null`) for a neutral eigenvalue, `|λ| ≤ neutral_tol · ‖J‖∞` (see
    /// [`EigenSettings::neutral_tol`] and [`is_neutral`]: the test the stability verdict uses),
    /// such as the zero eigenvalue of a rigid-body or cyclic state (a heading): there `−Re λ / |λ|`
    /// is the sign of rounding noise, ±1 at random, and no damping at all.
    pub damping_ratio: Option<f64>,
    /// The state group (or, for states in no group, the state) with the largest participation
    /// in the mode; see [`participation`].
    pub label: Cow<'static, str>,
    /// That group's share of the participation, in `(0, 1]`.
    pub share: f64,
}

/// The eigen-analysis at one speed of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedPoint {
    /// The speed [model units, m/s for the shipped models].
    pub speed: f64,
    /// `3.6 · speed`, the speed in km/h if the model's speed is in m/s.
    pub speed_kmh: f64,
    /// All `n` eigenvalues `[re, im]`, in tracked-slot order (slot `k` is the same branch at
    /// every speed of the sweep; conjugates included).
    pub eigenvalues: Vec<[f64; 2]>,
    /// The modes (real eigenvalues and one member per complex pair), ordered by `id`.
    pub modes: Vec<ModeSummary>,
    /// `max Re λ` over all eigenvalues.
    pub max_real: f64,
    /// Whether the stability margin is negative: every eigenvalue has `Re λ < 0`, except
    /// neutral ones (see [`EigenSettings::neutral_tol`]).
    pub stable: bool,
}

/// One mode at one speed with its eigenvector and participation factors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    /// Eigenvalue, frequency, damping and label.
    #[serde(flatten)]
    pub summary: ModeSummary,
    /// The right eigenvector `v` (`J v = λ v`) as `[re, im]` per state, of unit 2-norm with its
    /// largest entry real and positive.
    pub vector: Vec<[f64; 2]>,
    /// The normalised participation factor of each state, summing to 1; see [`participation`].
    pub participation: Vec<f64>,
}

/// The full modal analysis at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModalAnalysis {
    /// The speed.
    pub speed: f64,
    /// `3.6 · speed`.
    pub speed_kmh: f64,
    /// The state names, in vector order.
    pub states: Vec<String>,
    /// The modes, by descending real part.
    pub modes: Vec<Mode>,
    /// `max Re λ` over all eigenvalues.
    pub max_real: f64,
    /// Whether every non-neutral eigenvalue has `Re λ < 0`.
    pub stable: bool,
}

/// Settings of the eigen-analysis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EigenSettings {
    /// Weight `w` of the eigenvector distance `1 − MAC` in the tracking cost (0: eigenvalues
    /// only). Default 1.
    pub mac_weight: f64,
    /// Eigenvalues with `|λ| ≤ neutral_tol · ‖J‖∞` count as neutral (rigid-body states such
    /// as a lateral position) and are ignored by the stability verdict. Default 1e-8, above the
    /// `√ε` error of a defective zero eigenvalue.
    pub neutral_tol: f64,
    /// `f(0, 0)` must satisfy `‖f‖∞ ≤ equilibrium_tol · max(1, ‖J‖∞)`. Default 1e-9.
    pub equilibrium_tol: f64,
    /// How [`eigen_sweep_with`] obtains the left eigenvectors for the participation factors
    /// (and so the labels and shares). Default [`LeftVectors::Schur`]. [`modal_analysis_with`]
    /// always uses [`LeftVectors::Inverse`].
    pub left_vectors: LeftVectors,
    /// Where [`eigen_sweep_with`] takes `J(V)` from. Default [`JacobianSource::Auto`].
    pub jacobian: JacobianSource,
    /// Whether [`eigen_sweep_with`], on the speed-form path, solves four consecutive speeds at
    /// once where the CPU has AVX (default `true`, about twice as fast). Their eigenvalues
    /// equal the one-at-a-time solves' to rounding; `false` gives the one-at-a-time results,
    /// the same bits on every CPU.
    pub batch: bool,
}

/// Where a sweep takes the Jacobian `J(V)` at each speed from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianSource {
    /// From the speed form `J(V) = J₀ + J₁/V + J₂·V` (see `core::speed_form`: for a mass
    /// matrix `A` free of the speed and a linearised `B(V)` affine in `V` and `1/V`, `J = −A⁻¹B`
    /// has these three terms), fitted from the model at three speeds of the list and accepted
    /// only if it reproduces the model's Jacobian to [`SWEEP_FIT_TOL`] at every
    /// [`FORM_CHECK_EVERY`]-th speed of the list and at its quartiles: then each speed costs
    /// `3n²` flops instead of a model Jacobian (with its mass-matrix solve). The model's
    /// `require` conditions are still checked at every speed, and the equilibrium (`V(0, 0) =
    /// 0` exactly) at every speed, or once where the model promises that `V` does not read the
    /// speed (`Model::nonlinear_reads`). Where the CPU has AVX, four consecutive speeds are
    /// solved at once (`core::eigen::EigenBatch`: their eigenvalues equal the one-by-one
    /// solves' to rounding, not bit for bit). Used for lists of at least [`FORM_MIN_SPEEDS`] positive speeds and models
    /// without neutral eigenvalues at the fit speeds (a rigid-body state: its eigenvalue is zero
    /// up to rounding, and that rounding, which the form's last bits would change, is its
    /// reported `Re λ`, `Im λ`); whenever the form does not apply (a
    /// speed-dependent `A`, the speed inside nonlinear terms, an equilibrium remainder that is
    /// not exactly zero, any error), the sweep is the [`JacobianSource::Model`] one, errors
    /// included.
    #[default]
    Auto,
    /// From the model's Jacobian at every speed (the reference).
    Model,
}

/// The fewest speeds for which [`JacobianSource::Auto`] fits the speed form (the fit and its
/// checks cost `3 + ⌈m / FORM_CHECK_EVERY⌉ + 3` model Jacobians).
pub const FORM_MIN_SPEEDS: usize = 32;

/// [`JacobianSource::Auto`] checks the fitted form against the model at every this many
/// speeds of the list.
pub const FORM_CHECK_EVERY: usize = 128;

/// The largest `max_ij |J_form − J_model|` that [`JacobianSource::Auto`] accepts at a check
/// speed, relative to `‖J_model‖∞` there.
pub const SWEEP_FIT_TOL: f64 = 1e-13;

/// How the left eigenvectors `w_k` (`w_kᵀ J = λ_k w_kᵀ`) of the participation factors (see
/// [`participation`]) are computed in a sweep. Both give the same factors up to rounding
/// (`tests/linear_sweep_paths.rs` checks labels and shares on the shipped models).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LeftVectors {
    /// From the real Schur form `T = QᵀJQ` of the QR iteration that also gives the right
    /// eigenvectors: forward substitution `zᵀ(T − λI) = 0`, then `w = Q z` (LAPACK `dtrevc`'s
    /// left case), `O(n³/6 + n³)` for all modes. At a speed where some eigenvalue is
    /// ill-conditioned (`|wᵀv| <` [`WELL_CONDITIONED`] for unit `v`, `w`, e.g. near two roots
    /// merging), the factors come from [`LeftVectors::Inverse`] instead, so the two methods
    /// also agree where `V` is singular and the energy shares are used.
    #[default]
    Schur,
    /// As the rows of `V⁻¹` (LU factorisation of the right-eigenvector matrix with partial
    /// pivoting, `O(n³)` complex), exactly as [`participation`] computes them: the reference.
    Inverse,
}

/// The smallest reciprocal eigenvalue condition number `|wᵀv|` (unit `v`, `w`) for which
/// [`LeftVectors::Schur`] uses its own left eigenvectors. Above it, `‖V⁻¹‖₂ ≤ √n / 10⁻³`, so
/// every LU pivot of `V` is at least `10⁻³ / n^{3/2}`, far above the singularity threshold
/// `n ε` of [`participation`]: both methods then compute the same factors.
pub const WELL_CONDITIONED: f64 = 1e-3;

impl Default for EigenSettings {
    fn default() -> Self {
        Self {
            mac_weight: 1.0,
            neutral_tol: DEFAULT_NEUTRAL_TOL,
            equilibrium_tol: DEFAULT_EQUILIBRIUM_TOL,
            left_vectors: LeftVectors::default(),
            jacobian: JacobianSource::default(),
            batch: true,
        }
    }
}

/// The default [`EigenSettings::neutral_tol`].
pub const DEFAULT_NEUTRAL_TOL: f64 = 1e-8;

impl EigenSettings {
    pub(crate) fn check(&self) -> Result<(), LinearError> {
        check_nonneg("mac_weight", self.mac_weight)?;
        check_nonneg("neutral_tol", self.neutral_tol)?;
        check_nonneg("equilibrium_tol", self.equilibrium_tol)
    }
}

pub(crate) fn check_nonneg(name: &'static str, value: f64) -> Result<(), LinearError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(LinearError::Core(CoreError::InvalidSetting {
            name,
            value,
            reason: "must be finite and >= 0",
        }))
    }
}

/// The modes of `J(speed)` with eigenvectors and participation factors, by descending real
/// part.
pub fn modal_analysis(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
) -> Result<ModalAnalysis, LinearError> {
    modal_analysis_with(model, params, speed, &EigenSettings::default())
}

/// [`modal_analysis`] with explicit settings.
pub fn modal_analysis_with(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
    settings: &EigenSettings,
) -> Result<ModalAnalysis, LinearError> {
    settings.check()?;
    let mut lin = Linearizer::new(model, params, settings.equilibrium_tol)?;
    let n = lin.n();
    let info = lin.info();
    let mut solver = EigenSolver::new(n, true);
    let j = lin.eval(speed)?;
    let jnorm = inf_norm(j, n);
    let zero = neutral_threshold(jnorm, settings.neutral_tol);
    solver
        .solve(j)
        .map_err(|_| LinearError::Core(CoreError::NoConvergence { speed: Some(speed) }))?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| descending(solver.values[a], solver.values[b]));
    let values: Vec<Complex<f64>> = order.iter().map(|&k| solver.values[k]).collect();
    let vectors: Vec<Complex<f64>> = order
        .iter()
        .flat_map(|&k| solver.vectors[k * n..(k + 1) * n].iter().copied())
        .collect();
    let part = participation(&vectors, n);
    let groups = Groups::new(info);
    let mut modes = Vec::new();
    for k in 0..n {
        if values[k].im < 0.0 {
            continue;
        }
        let p = &part[k * n..(k + 1) * n];
        modes.push(Mode {
            summary: summary(k, values[k], p, &groups, zero),
            vector: vectors[k * n..(k + 1) * n]
                .iter()
                .map(|c| [c.re, c.im])
                .collect(),
            participation: p.to_vec(),
        });
    }
    let (max_real, stable) = verdict(&values, jnorm, settings.neutral_tol);
    Ok(ModalAnalysis {
        speed,
        speed_kmh: kmh(speed),
        states: info.states.iter().map(|s| s.to_string()).collect(),
        modes,
        max_real,
        stable,
    })
}

/// Eigen-analysis at every speed of `speeds` (in the given order, typically increasing), with
/// modes tracked from each speed to the next (see [`EigenSettings::mac_weight`]).
pub fn eigen_sweep(
    model: &dyn Model,
    params: &[f64],
    speeds: &[f64],
) -> Result<Vec<SpeedPoint>, LinearError> {
    eigen_sweep_with(model, params, speeds, &EigenSettings::default())
}

/// [`eigen_sweep`] with explicit settings. Runs on the calling thread (tracking is sequential);
/// allocation is per returned point only.
pub fn eigen_sweep_with(
    model: &dyn Model,
    params: &[f64],
    speeds: &[f64],
    settings: &EigenSettings,
) -> Result<Vec<SpeedPoint>, LinearError> {
    settings.check()?;
    if speeds.is_empty() {
        return Err(LinearError::InvalidRange {
            what: "speed list".into(),
            reason: "no speeds given".into(),
        });
    }
    let mut lin = Linearizer::new(model, params, settings.equilibrium_tol)?;
    if settings.jacobian == JacobianSource::Auto
        && let Some(form) = sweep_form(&mut lin, speeds, settings.neutral_tol)
        && let Ok(Some(points)) = sweep_on(&mut lin, Some(&form), speeds, settings)
    {
        return Ok(points);
    }
    sweep_on(&mut lin, None, speeds, settings).map(|p| p.expect("the model path always decides"))
}

/// The speed form of `J` for a sweep over `speeds` (see [`JacobianSource::Auto`]), or `None`
/// where it does not apply: too few speeds, a speed that is not finite and positive, a model
/// whose Jacobian is not of the form, a neutral eigenvalue (`|λ| ≤ max(neutral_tol,`
/// [`DEFAULT_NEUTRAL_TOL`]`) · ‖J‖∞`) at a fit speed, or any error at the fit and check speeds.
fn sweep_form(lin: &mut Linearizer<'_>, speeds: &[f64], neutral_tol: f64) -> Option<SpeedForm> {
    if speeds.len() < FORM_MIN_SPEEDS || !speeds.iter().all(|&v| v > 0.0 && v.is_finite()) {
        return None;
    }
    let mut sorted = speeds.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    let last = sorted.len().checked_sub(1).filter(|&l| l >= 4)?;
    let fit = [sorted[0], sorted[last / 2], sorted[last]];
    let mut check = vec![sorted[last / 4], sorted[3 * last / 4]];
    check.extend(speeds.iter().step_by(FORM_CHECK_EVERY).copied());
    check.push(speeds[speeds.len() - 1]);
    let form = SpeedForm::fit_with(lin, fit, &check, SWEEP_FIT_TOL, true).ok()??;
    // A neutral eigenvalue (a rigid-body state: zero up to rounding) is reported by its rounding
    // noise (`re`, `im`, and the sign that decided its damping ratio ±1 before neutral modes
    // got none): the form's `J`, equal to the model's to rounding but not bit for bit, would
    // redraw it. Such models keep the model path.
    let n = lin.n();
    let mut solver = EigenSolver::new(n, false);
    for v in fit {
        let j = lin.eval(v).ok()?;
        // At least the default threshold, whatever the verdict's setting: the flip is a
        // matter of the rounding of `J`, not of the stability verdict.
        let zero = neutral_tol.max(DEFAULT_NEUTRAL_TOL) * inf_norm(j, n);
        solver.solve(j).ok()?;
        if solver.values.iter().any(|&l| is_neutral(l, zero)) {
            return None;
        }
    }
    Some(form)
}

/// The sweep with `J` from `form` (if given) or from the model. With a form, `Ok(None)` when
/// the form cannot decide a speed (a violated `require`, a remainder `V(0, 0)` that is not
/// exactly zero, a non-finite entry, no convergence): the model path then runs the whole
/// sweep and reports what it finds. With a form, [`LANES`] consecutive speeds are solved at
/// once ([`EigenBatch`]), their shift predictions all from the speeds before them; where the
/// batch's lanes part, those speeds are solved one by one.
fn sweep_on(
    lin: &mut Linearizer<'_>,
    form: Option<&SpeedForm>,
    speeds: &[f64],
    settings: &EigenSettings,
) -> Result<Option<Vec<SpeedPoint>>, LinearError> {
    let n = lin.n();
    let mut solver = EigenSolver::new(n, true);
    let use_left = settings.left_vectors == LeftVectors::Schur && solver.compute_left();
    let mut rec = Recorder {
        n,
        groups: Groups::new(lin.info()),
        tracker: Tracker::new(n, settings.mac_weight),
        part_ws: ParticipationWorkspace::new(n),
        predictor: Predictor::new(n),
        use_left,
        settings,
        out: Vec::with_capacity(speeds.len()),
    };
    let mut buf = vec![0.0; if form.is_some() { n * n } else { 0 }];
    let mut batch = form
        .filter(|_| settings.batch)
        .and_then(|_| EigenBatch::new(n, WELL_CONDITIONED));
    let mut lanes = vec![vec![0.0; n * n]; if batch.is_some() { LANES } else { 0 }];
    let mut shifts = Vec::with_capacity(n);
    let mut i = 0;
    while i < speeds.len() {
        if let (Some(b), Some(form), Some(chunk)) = (batch.as_mut(), form, speeds.get(i..i + LANES))
        {
            for ((lane, &speed), j) in chunk.iter().enumerate().zip(lanes.iter_mut()) {
                if !form_jacobian(lin, form, speed, j) {
                    return Ok(None);
                }
                rec.predictor.predict(speed, &mut shifts);
                b.set_predictions(lane, &shifts);
            }
            if b.solve(std::array::from_fn(|lane| lanes[lane].as_slice())) {
                if !b.unpack_into(0, &mut solver) {
                    // Not a compact solver after all: single solves from here on.
                    batch = None;
                    continue;
                }
                for (lane, &speed) in chunk.iter().enumerate() {
                    if lane > 0 {
                        b.unpack_into(lane, &mut solver);
                    }
                    rec.record(speed, &solver, inf_norm(&lanes[lane], n));
                }
                i += LANES;
                continue;
            }
        }
        let speed = speeds[i];
        let j = match form {
            None => lin.eval(speed)?,
            Some(form) => {
                if !form_jacobian(lin, form, speed, &mut buf) {
                    return Ok(None);
                }
                &buf
            }
        };
        let jnorm = inf_norm(j, n);
        if let Some(shifts) = solver.predictions() {
            rec.predictor.predict(speed, shifts);
        }
        if solver.solve(j).is_err() {
            return match form {
                Some(_) => Ok(None),
                None => Err(LinearError::Core(CoreError::NoConvergence {
                    speed: Some(speed),
                })),
            };
        }
        rec.record(speed, &solver, jnorm);
        i += 1;
    }
    Ok(Some(rec.out))
}

/// `J(speed)` from the speed form into `j` (column-major), after the checks the model path
/// makes at every speed: the `require` conditions, the equilibrium `V(0, 0) = 0` exactly, and
/// finite entries; `false` where one fails (the form cannot decide that speed).
fn form_jacobian(lin: &mut Linearizer<'_>, form: &SpeedForm, speed: f64, j: &mut [f64]) -> bool {
    if lin.validate_at(speed).is_err() || !lin.remainder_vanishes() {
        return false;
    }
    form.eval(speed, j);
    j.iter().all(|x| x.is_finite())
}

/// The per-speed bookkeeping of a sweep after the eigen-solve: tracking, shift prediction,
/// participation, the mode summaries and the verdict.
struct Recorder<'a> {
    n: usize,
    groups: Groups,
    tracker: Tracker,
    part_ws: ParticipationWorkspace,
    predictor: Predictor,
    use_left: bool,
    settings: &'a EigenSettings,
    out: Vec<SpeedPoint>,
}

impl Recorder<'_> {
    /// Records the point at `speed` from the eigen-decomposition in `solver` of a `J` with
    /// `‖J‖∞ = jnorm`.
    fn record(&mut self, speed: f64, solver: &EigenSolver, jnorm: f64) {
        let n = self.n;
        let zero = neutral_threshold(jnorm, self.settings.neutral_tol);
        let order = self.tracker.next(&solver.values, &solver.vectors);
        self.predictor.push(speed, &solver.values, order);
        let part = if let (true, Some(p)) = (self.use_left, solver.participation()) {
            p
        } else if self.use_left
            && self
                .part_ws
                .compute_from_left(&solver.vectors, solver.left(), &solver.values)
        {
            &self.part_ws.p
        } else {
            self.part_ws.compute(&solver.vectors, Some(&solver.values))
        };
        // Sized exactly: a `filter` gives `collect` no length, and it would grow the Vec.
        let count = solver.values.iter().filter(|l| l.im >= 0.0).count();
        let mut modes = Vec::with_capacity(count);
        let groups = &self.groups;
        modes.extend(
            order
                .iter()
                .enumerate()
                .filter(|&(_, &k)| solver.values[k].im >= 0.0)
                .map(|(slot, &k)| {
                    let p = &part[k * n..(k + 1) * n];
                    summary(slot, solver.values[k], p, groups, zero)
                }),
        );
        let (max_real, stable) = verdict(&solver.values, jnorm, self.settings.neutral_tol);
        self.out.push(SpeedPoint {
            speed,
            speed_kmh: kmh(speed),
            eigenvalues: order
                .iter()
                .map(|&k| [solver.values[k].re, solver.values[k].im])
                .collect(),
            modes,
            max_real,
            stable,
        });
    }
}

/// `(max Re λ, stable)`: the largest real part over all eigenvalues, and whether the margin
/// `max c(λ)` (see [`contribution`]) is negative.
pub(crate) fn verdict(values: &[Complex<f64>], jnorm: f64, neutral_tol: f64) -> (f64, bool) {
    let max_real = values
        .iter()
        .map(|c| c.re)
        .fold(f64::NEG_INFINITY, f64::max);
    (max_real, margin(values, jnorm, neutral_tol) < 0.0)
}

/// The stability margin `max_k c(λ_k)`; see [`contribution`].
pub(crate) fn margin(values: &[Complex<f64>], jnorm: f64, neutral_tol: f64) -> f64 {
    let zero = neutral_threshold(jnorm, neutral_tol);
    values
        .iter()
        .map(|&c| contribution(c, zero))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The contribution of eigenvalue `λ` to the stability margin, with the neutral threshold
/// `ζ₀ = neutral_tol · ‖J‖∞`:
///
/// `c(λ) = Re λ − max(0, ζ₀ − |λ|)`,
///
/// which is `Re λ` outside the neutral disc `|λ| ≤ ζ₀`, `−ζ₀` for a real `λ ∈ [−ζ₀, 0]` (a
/// rigid-body eigenvalue that is zero up to rounding never counts as unstable), and continuous
/// in `λ`, so a real eigenvalue passing through zero still makes the margin change sign
/// continuously (at `λ = ζ₀/2`; the crossing search then polishes on `det J`).
pub(crate) fn contribution(l: Complex<f64>, zero: f64) -> f64 {
    l.re - (zero - modulus(l)).max(0.0)
}

/// The radius `ζ₀ = neutral_tol · ‖J‖∞` of the neutral disc of the stability verdict (see
/// [`is_neutral`]).
pub fn neutral_threshold(jnorm: f64, neutral_tol: f64) -> f64 {
    neutral_tol * jnorm
}

/// Whether eigenvalue `λ` is neutral, `|λ| ≤ ζ₀` with `ζ₀ =` [`neutral_threshold`]: in the
/// disc where the stability margin subtracts `ζ₀ − |λ|` from `Re λ`, so that a rigid-body
/// eigenvalue, zero up to rounding, is not a stability loss. Its damping ratio is not reported
/// (see [`ModeSummary::damping_ratio`]).
pub fn is_neutral(l: Complex<f64>, zero: f64) -> bool {
    modulus(l) <= zero
}

/// The label groups of a model: its declared state groups, then one singleton group per state
/// in no declared group (all states, if the model declares none).
pub(crate) struct Groups {
    groups: Vec<(&'static str, Vec<usize>)>,
}

impl Groups {
    pub(crate) fn new(info: &ModelInfo) -> Self {
        let mut groups: Vec<(&'static str, Vec<usize>)> = info
            .groups
            .iter()
            .map(|g| {
                let members = g
                    .states
                    .iter()
                    .filter_map(|s| info.state_index(s))
                    .collect();
                (g.name, members)
            })
            .filter(|(_, m): &(&str, Vec<usize>)| !m.is_empty())
            .collect();
        for (i, s) in info.states.iter().enumerate() {
            if !groups.iter().any(|(_, m)| m.contains(&i)) {
                groups.push((s, vec![i]));
            }
        }
        Self { groups }
    }

    /// The group with the largest summed participation `p` (first one on a tie) and its share.
    pub(crate) fn dominant(&self, p: &[f64]) -> (&'static str, f64) {
        let mut best = ("", f64::NEG_INFINITY);
        for (name, members) in &self.groups {
            let share: f64 = members.iter().map(|&i| p[i]).sum();
            if share > best.1 {
                best = (name, share);
            }
        }
        best
    }
}

/// The summary of eigenvalue `l` with participation column `p`; `zero` is the neutral threshold
/// ([`neutral_threshold`]) of its Jacobian.
pub(crate) fn summary(
    id: usize,
    l: Complex<f64>,
    p: &[f64],
    groups: &Groups,
    zero: f64,
) -> ModeSummary {
    let (label, share) = groups.dominant(p);
    ModeSummary {
        id,
        re: l.re,
        im: l.im,
        frequency_hz: frequency_hz(l),
        damping_ratio: (!is_neutral(l, zero)).then(|| damping_ratio(l)),
        label: Cow::Borrowed(label),
        share,
    }
}

/// `|Im λ| / 2π` (Hz).
pub fn frequency_hz(l: Complex<f64>) -> f64 {
    l.im.abs() / std::f64::consts::TAU
}

/// `ζ = −Re λ / |λ|`, and 0 for `λ = 0`. The formula only: a mode summary reports no damping
/// ratio for a neutral eigenvalue ([`is_neutral`]), whose `ζ` here is ±1 by the sign of noise.
pub fn damping_ratio(l: Complex<f64>) -> f64 {
    // √(re² + im²) unless that could overflow or underflow, then `hypot`.
    let r = match modulus(l) {
        r if (1e-150..=1e150).contains(&r) => r,
        _ => l.norm(),
    };
    if r == 0.0 { 0.0 } else { -l.re / r }
}

#[cfg(test)]
#[path = "modes_tests.rs"]
mod tests;
