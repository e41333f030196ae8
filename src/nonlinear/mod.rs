//! Nonlinear dynamics of any [`ctc_runtime::Model`]: time responses, periodic orbits (limit
//! cycles) by shooting, Floquet multipliers, Hopf points with their first Lyapunov
//! coefficient, continuation of the branch of limit cycles born at a Hopf point, and plots.
//!
//! Everything takes a `&dyn Model` and its parameter slice `p` (in `ModelInfo::params`
//! order); the speed is the model's `speed` parameter (set it with [`with_speed`]). Results are
//! serde-serialisable; errors are [`NonlinearError`] (one line each, never a panic on bad
//! input).
//!
//! # API summary (stable; the CLI's `ctc simulate` and `ctc cycles` are built on it)
//!
//! **Time responses** (`simulate.rs`, `input.rs`)
//! - [`simulate`]`(model, p, x0, input, &SimSettings) -> Simulation` — the full nonlinear
//!   model from `x0` under an [`Input`] (`None`, `SteerPulse { amp, duration }`,
//!   `SteerSine { amp, freq_hz, cycles }` on the model's first input), DOPRI5 with continuous
//!   output (see `flow.rs` for why `ode_solvers`). [`SimSettings`]: `t_end`, `dt` (sample
//!   interval), `tol` ([`Tolerances`]: `rtol`, `atol`, `max_steps`), `bounds`
//!   ([`DivergenceBounds`]: articulation angle π/2 rad, any state 10³, per-state overrides).
//! - [`initial_state`]`(model, &[("theta_h", 0.05)]) -> Vec<f64>` — a state by name.
//! - [`Simulation`]: `t`, row-major `x` (states), `u` (inputs), `y` (outputs, e.g. `Fyh`),
//!   `status` ([`Status::Completed`] / [`Status::Diverged`]), `diverged_at`, `divergence`
//!   ([`Divergence`]: bound, non-finite, integrator), `max_abs`; `series(name)`,
//!   `write_csv(w)` (header `t,STATES…,OUTPUTS…,INPUTS…`), `summary()` → [`SimSummary`],
//!   serialised as `{"model", "speed", "status": "completed"|"diverged", "t_end",
//!   "diverged_at": null|t, "final": {STATE: v}, "max_abs": {STATE: v}}`. A diverged run is
//!   not an error, and no row is ever NaN.
//!
//! **Periodic orbits** (`shooting.rs`, `floquet.rs`)
//! - [`periodic_orbit`]`(model, p, &OrbitGuess { x0, period }, &ShootingSettings) ->
//!   PeriodicOrbit` — Newton on `φ(T, x₀) = x₀` plus a phase condition; the monodromy matrix
//!   from the variational equations with the model's Jacobian. [`PeriodicOrbit`]: `x0`,
//!   `period`, `monodromy`, `floquet` ([`Floquet`]: `multipliers` `[re, im]`, `trivial`,
//!   `trivial_error`, `tolerance`, `neutral`, `stable: Option<bool>`), `amplitude` per state
//!   (half peak-to-peak).
//!
//! **Hopf points** (`hopf.rs`)
//! - [`find_hopf`]`(model, p, &HopfSettings) -> HopfPoint` — the lowest speed in
//!   `[v_min, v_max]` where `max Re λ(J(0))` crosses zero from below through a complex pair,
//!   with [`first_lyapunov`] (Kuznetsov's formula, multilinear forms by Richardson-extrapolated
//!   central differences of the Jacobian) and transversality. [`HopfPoint`] serialises as
//!   `{"speed", "frequency_hz", "first_lyapunov_coefficient", "type":
//!   "subcritical"|"supercritical"|"degenerate", "dalpha_dv", "l1_error"}`;
//!   `predicted_amplitude(state, v)` is the normal form's cycle amplitude.
//!
//! **Limit-cycle branches** (`continuation.rs`)
//! - [`cycles`]`(model, p, &ContinuationSettings) -> Cycles` = [`find_hopf`] +
//!   [`continue_from_hopf`]: pseudo-arclength continuation in speed of shooting solutions,
//!   stability from Floquet multipliers. [`Cycles`] serialises as `{"hopf": {…}, "branch":
//!   [{"speed", "amplitude", "period", "stable": true|false|null, "floquet": [[re, im], …]},
//!   …], "amplitude_state", "stop", "warning": null|"…"}` (`stable: null` where a non-trivial
//!   multiplier is within the multipliers' accuracy of the unit circle, counted in
//!   `warning`); `orbits` (not serialised) holds the full orbits, `folds()` the turning points
//!   (saddle-node bifurcations of cycles) by a parabola in the orbit index, [`refined_folds`]
//!   the same turning points refined on the branch (what `ctc cycles` reports).
//!
//! **Plots** (`plots.rs`, SVG)
//! - [`plot_time_responses`]`(&sim, &["theta_h", "Fyh"], path)`,
//!   [`plot_phase_portraits`]`(&[&sim, …], &pairs, path)` with [`default_phase_pairs`]
//!   (ESTM: `dtheta_h` vs `theta_h`, `r1` vs `vy1`, `dphi1` vs `vy1`),
//!   [`plot_bifurcation`]`(&[("estm", &cycles), …], path)` (stable solid, unstable dashed).
//!
//! **Two-parameter bifurcations** (`hopf_curve.rs`, `cycle_fold.rs`; docs/bifurcations.md)
//! - [`hopf_curve`]`(model, p, param, values, &HopfCurveSettings) -> HopfCurve` — the Hopf
//!   point at each value of one parameter ([`find_hopf`]), Bautin points (Brent on `l₁`),
//!   folds of the curve, and each value's [`safe_speed`] (the fold of cycles, refined by
//!   [`refine_fold`]).
//!
//! Helpers: [`check_params`], [`speed_index`], [`speed_of`], [`state_index`],
//! [`articulation_state`], [`articulation_rate_state`], [`snake_name`], [`amplitudes`], [`spectral_abscissa`], [`hopf_at`].

mod continuation;
mod cycle_events;
mod cycle_fold;
mod error;
mod floquet;
mod flow;
mod hopf;
mod hopf_curve;
mod input;
mod linalg;
mod model;
mod named;
mod plots;
pub mod pulse;
mod reduce;
mod shooting;
mod simulate;

pub use continuation::{BranchPoint, ContinuationSettings, Cycles, continue_from_hopf, cycles};
pub use cycle_events::{CycleEvent, CycleEvents, cycle_events};
pub use cycle_fold::{SafeBound, SafeSpeed, refine_fold, refined_folds, safe_speed};
pub use error::{NonlinearError, Result};
pub use floquet::Floquet;
pub use flow::Tolerances;
pub use hopf::{
    HopfKind, HopfPoint, HopfSettings, Lyapunov, find_hopf, first_lyapunov, first_lyapunov_along,
    hopf_at, spectral_abscissa,
};
pub use hopf_curve::{
    BautinPoint, CurveFold, CurveKind, CurvePoint, HopfCurve, HopfCurveSettings, hopf_curve,
};
pub use input::Input;
pub use linalg::C64;
pub use model::{
    ARTICULATION_GROUP, articulation_rate_state, articulation_state, check_params, initial_state,
    snake_name, speed_index, speed_of, state_index, with_speed,
};
pub use named::NamedValues;
pub use plots::{default_phase_pairs, plot_bifurcation, plot_phase_portraits, plot_time_responses};
pub use reduce::{Reduced, ReducedCoordinate};
pub use shooting::{OrbitGuess, PeriodicOrbit, ShootingSettings, amplitudes, periodic_orbit};
pub use simulate::{
    Divergence, DivergenceBounds, SimSettings, SimSummary, Simulation, Status, simulate,
};
