//! Linear stability analysis of any [`ctc_runtime::Model`] about its equilibrium `x = 0, u = 0`:
//! eigenvalues and modes against speed, critical speeds, Routh–Hurwitz, parameter sweeps and
//! two-parameter stability maps.
//!
//! # API summary
//!
//! Every function takes `model: &dyn Model` and `params: &[f64]` (the full parameter slice in
//! [`ModelInfo::params`](ctc_runtime::ModelInfo::params) order; its speed entry is replaced by
//! the speed analysed) and returns `Result<_, LinearError>`. High-level calls use default
//! settings; each has a `…_with` (or settings-taking) low-level twin with explicit tolerances.
//! All result types are `serde`-serialisable.
//!
//! | call | result |
//! |---|---|
//! | [`jacobian`]`(model, params, speed)` | `J = ∂f/∂x` at `x = 0, u = 0` (checked) |
//! | [`eigen`]`(&J)`, [`eigenvalues`]`(&J)` | eigenpairs of any real matrix (own Francis QR below 24 states, faer above) |
//! | [`modal_analysis`]`(model, params, speed)` / [`modal_analysis_with`] | [`ModalAnalysis`]: modes with vectors, participation |
//! | [`eigen_sweep`]`(model, params, &speeds)` / [`eigen_sweep_with`] | `Vec<`[`SpeedPoint`]`>`: tracked modes per speed |
//! | [`critical_speed`]`(model, params)` | `Option<`[`Crossing`]`>`: the first destabilising crossing in 1–100 m/s |
//! | [`critical_speeds`]`(model, params, &`[`CriticalSettings`]`)` | [`CriticalSpeeds`]: every crossing of `max Re λ` (both directions), plus the oscillatory (Hopf) and divergent boundaries on their own |
//! | [`characteristic_polynomial`]`(&J)`, [`hurwitz_determinants`]`(&a)`, [`hurwitz_stable`]`(&a)` | Routh–Hurwitz pieces |
//! | [`hurwitz`]`(&J)`, [`hurwitz_at`]`(model, params, speed)` | [`HurwitzReport`]: verdict vs the eigenvalues |
//! | [`critical_speed_sweep`]`(model, params, "lh2", &values)` / [`critical_speed_sweep_with`] | [`ParamSweep`]: critical speeds vs a parameter (rayon) |
//! | [`eigenvalue_sensitivities`]`(model, params, speed)` | `Vec<`[`EigenvalueSensitivity`]`>`: `dλ/dp` of every eigenvalue for every parameter, from the symbolic `∂A/∂p`, `∂B_eff/∂p` |
//! | [`critical_sensitivities`]`(model, params, &crossing)` | `Vec<`[`ParamSensitivity`]`>`: `dV_c/dp` and the elasticity for every parameter |
//! | [`monte_carlo`]`(model, params, &variations, samples, seed, &settings, progress)` | [`MonteCarlo`]: the critical speed of each random sample (per-sample ChaCha8 streams: thread-count independent; rayon) |
//! | [`frequency::state_space`]`(model, params, speed)`, [`frequency::bode`], [`frequency::rearward_amplification`] | the linearisation with outputs, `H(jω) = C (jωI − J)⁻¹ G + D`, Bode data, static gain, rearward amplification |
//! | [`stability_map`]`(model, params, &x, &y)` / [`stability_map_with`] | [`StabilityMap`]: [`Region`] per cell (rayon) |
//!
//! The sweeps and maps take a [`Progress`]: silent, an indicatif bar on stderr (drawn only on a
//! terminal), or a callback. Nothing else prints.
//!
//! # Conventions
//!
//! * Speeds are in the model's units (m/s for the shipped models); `speed_kmh = 3.6 · speed`.
//! * A complex pair `m ± jn` is one mode, reported by its `Im ≥ 0` member; frequency
//!   `|n| / 2π` Hz, damping ratio `ζ = −m / √(m² + n²)`.
//! * Mode labels come from participation factors (unit-independent), summed per declared
//!   state group; see [`participation`].
//! * Stable means every non-neutral eigenvalue has `Re λ < 0`; eigenvalues with
//!   `|λ| ≤ neutral_tol · ‖J‖∞` (rigid-body states) are neutral and do not count as unstable
//!   (see `EigenSettings::neutral_tol`).
//! * Critical speeds are refined by Brent's method on the margin (the crossing eigenvalue's
//!   real part), then on `det J` for divergences, to `rel_tol · V` (default 1e-12).
//! * Errors, never NaN: a non-finite Jacobian entry, a parameter set the model rejects, a
//!   model without speed parameter, an empty range or a bad setting is a [`LinearError`].

mod charpoly;
mod critical;
mod error;
mod fast;
pub mod frequency;
mod hurwitz;
mod map;
mod modes;
mod participation;
mod progress;
mod robust;
mod root;
pub(crate) use root::brent;
mod sensitivity;
mod sweep;
pub(crate) mod track;

pub use crate::core::{DEFAULT_EQUILIBRIUM_TOL, jacobian, param_index, speed_index};
pub use crate::core::{Eigen, eigen, eigenvalues};
pub use critical::{
    CriticalSettings, CriticalSpeeds, Crossing, CrossingKind, Direction, critical_speed,
    critical_speeds,
};
pub use ctc_runtime::nalgebra::Complex;
pub use error::LinearError;
pub use hurwitz::{
    HurwitzReport, characteristic_polynomial, hurwitz, hurwitz_at, hurwitz_determinants,
    hurwitz_stable,
};
pub use map::{Axis, MapSettings, Region, StabilityMap, stability_map, stability_map_with};
pub use modes::{
    DEFAULT_NEUTRAL_TOL, EigenSettings, FORM_CHECK_EVERY, FORM_MIN_SPEEDS, JacobianSource,
    LeftVectors, ModalAnalysis, Mode, ModeSummary, SWEEP_FIT_TOL, SpeedPoint, WELL_CONDITIONED,
    damping_ratio, eigen_sweep, eigen_sweep_with, frequency_hz, is_neutral, modal_analysis,
    modal_analysis_with, neutral_threshold, participation,
};
pub use progress::Progress;
pub use robust::{Dist, MonteCarlo, Outcome, Variation, draw, monte_carlo};
pub use sensitivity::{
    EigenvalueSensitivity, ParamSensitivity, REASON_ABSENT, REASON_SPEED, REASON_TANGENT,
    critical_sensitivities, eigenvalue_sensitivities,
};
pub use sweep::{ParamSweep, SweepPoint, critical_speed_sweep, critical_speed_sweep_with};

pub use crate::core::kmh;

/// `count ≥ 2` equally spaced values from `lo` to `hi` inclusive; `lo < hi`, both finite.
/// `what` names the range in the error.
pub fn linspace(lo: f64, hi: f64, count: usize, what: &str) -> Result<Vec<f64>, LinearError> {
    let bad = |reason: String| LinearError::InvalidRange {
        what: what.to_owned(),
        reason,
    };
    if !lo.is_finite() || !hi.is_finite() {
        return Err(bad(format!("bounds {lo} .. {hi} are not finite")));
    }
    if lo >= hi {
        return Err(bad(format!(
            "lower bound {lo} is not below upper bound {hi}"
        )));
    }
    if count < 2 {
        return Err(bad(format!("{count} points; need at least 2")));
    }
    let step = (hi - lo) / (count - 1) as f64;
    Ok((0..count)
        .map(|i| {
            if i + 1 == count {
                hi
            } else {
                lo + step * i as f64
            }
        })
        .collect())
}
