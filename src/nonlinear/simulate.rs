//! Time responses of the full nonlinear model `ẋ = f(x, u(t); p)` from a named initial state
//! under an open-loop steering input, with divergence detection, a serde summary and a CSV
//! writer.

use crate::core::CoreError;
use std::cell::{Cell, RefCell};
use std::io::Write;

use ctc_runtime::Model;
use nalgebra::{Const, DefaultAllocator, Dim, Dyn, allocator::Allocator};
use serde::{Deserialize, Serialize};

use super::error::{NonlinearError, Result};
use super::flow::{Plain, Tolerances, dopri5_segment, error_time, to_ovector, within};
use super::input::Input;
use super::model::{articulation_state, check_params, snake_name, speed_of, state_index};
use super::named::NamedValues;
use crate::output::{Cell as CsvCell, csv_line};

/// When a time response counts as diverged.
///
/// The integration stops at the first accepted step whose state has a non-finite entry or an
/// entry beyond its bound: `|xᵢ| > bounds[i]`. Defaults: the articulation angle (the first
/// state of the model's `group articulation { … }`) is bounded by π/2 rad (the trailer at right angles to the car: jack-knifed, far
/// beyond the small-angle models' validity), every other state by 10³ (SI units: m/s, rad,
/// rad/s — values no vehicle reaches). An integrator failure (step-size underflow, step
/// budget exhausted, stiffness) also counts as divergence, at the time it happened.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DivergenceBounds {
    /// The bound on the articulation angle [rad].
    pub articulation: f64,
    /// The bound on every other state.
    pub any_state: f64,
    /// Per-state overrides `(state name, bound)`, applied last.
    pub overrides: Vec<(String, f64)>,
}

impl Default for DivergenceBounds {
    fn default() -> Self {
        DivergenceBounds {
            articulation: std::f64::consts::FRAC_PI_2,
            any_state: 1e3,
            overrides: Vec::new(),
        }
    }
}

impl DivergenceBounds {
    /// The per-state bounds for `model`, in state order.
    pub fn resolve(&self, model: &dyn Model) -> Result<Vec<f64>> {
        let positive = |name, v: f64| {
            if v.is_nan() || v <= 0.0 {
                Err(NonlinearError::Core(CoreError::InvalidSetting {
                    name,
                    value: v,
                    reason: "a divergence bound must be positive",
                }))
            } else {
                Ok(v)
            }
        };
        let mut b = vec![positive("any_state bound", self.any_state)?; model.info().n()];
        if let Some(k) = articulation_state(model) {
            b[k] = positive("articulation bound", self.articulation)?;
        }
        for (name, v) in &self.overrides {
            b[state_index(model, name)?] = positive("state bound", *v)?;
        }
        Ok(b)
    }
}

/// Settings of a time response.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    /// End time [s].
    pub t_end: f64,
    /// Output sample interval [s] (the integrator picks its own steps).
    pub dt: f64,
    /// Error control.
    pub tol: Tolerances,
    /// Divergence test.
    pub bounds: DivergenceBounds,
}

impl Default for SimSettings {
    /// 10 s sampled every 10 ms, `rtol = 10⁻⁸`, `atol = 10⁻¹⁰`, default bounds.
    fn default() -> Self {
        SimSettings {
            t_end: 10.0,
            dt: 0.01,
            tol: Tolerances::new(1e-8, 1e-10),
            bounds: DivergenceBounds::default(),
        }
    }
}

impl SimSettings {
    fn validate(&self) -> Result<()> {
        let bad = |name, value, requirement| {
            Err(NonlinearError::Core(CoreError::InvalidSetting {
                name,
                value,
                reason: requirement,
            }))
        };
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return bad("t_end", self.t_end, "must be a positive number of seconds");
        }
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= self.t_end) {
            return bad("dt", self.dt, "must be positive and at most t_end");
        }
        if self.t_end / self.dt > 1e7 {
            return bad(
                "dt",
                self.dt,
                "gives more than 10^7 samples; use a larger dt",
            );
        }
        if !(self.tol.rtol.is_finite() && self.tol.rtol > 0.0) {
            return bad("rtol", self.tol.rtol, "must be positive");
        }
        if !(self.tol.atol.is_finite() && self.tol.atol > 0.0) {
            return bad("atol", self.tol.atol, "must be positive");
        }
        Ok(())
    }
}

/// Whether a time response ran to its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Integrated to `t_end` within the bounds.
    Completed,
    /// Stopped early; see [`Simulation::divergence`].
    Diverged,
}

/// Why a time response stopped early.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Divergence {
    /// A state went beyond its bound.
    Bound {
        /// The first state found beyond its bound.
        state: String,
        /// Its value.
        value: f64,
        /// The bound.
        bound: f64,
    },
    /// A state became NaN or infinite.
    NonFinite {
        /// The first non-finite state.
        state: String,
    },
    /// The integrator gave up.
    Integrator {
        /// Its message.
        message: String,
    },
}

/// A time response: the trajectory sampled on the grid `t = 0, dt, 2dt, …` (plus `t_end` if
/// it is not on the grid), stopped before the first sample past a divergence, so every row is
/// finite and within the bounds. The first row is always the initial state at `t = 0`; when
/// that is itself beyond the bounds, the run diverged at `t = 0` and that row is its only one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    /// The model's snake-case name.
    pub model: String,
    /// The value of the speed parameter, if the model has one.
    pub speed: Option<f64>,
    /// The input applied.
    pub input: Input,
    /// State names (the column order of [`Simulation::x`]).
    pub states: Vec<String>,
    /// Input names (the column order of [`Simulation::u`]).
    pub inputs: Vec<String>,
    /// Output names (the column order of [`Simulation::y`]).
    pub outputs: Vec<String>,
    /// Sample times [s].
    pub t: Vec<f64>,
    /// States, row-major: `x[k·n + i]` is state `i` at `t[k]`.
    pub x: Vec<f64>,
    /// Inputs, row-major, `nu` per row.
    pub u: Vec<f64>,
    /// Outputs `y(x, u)` (e.g. the hitch force `Fyh`), row-major, `ny` per row.
    pub y: Vec<f64>,
    /// The requested end time.
    pub t_end: f64,
    /// Completed or diverged.
    pub status: Status,
    /// The time of the first step that diverged.
    pub diverged_at: Option<f64>,
    /// Why it diverged.
    pub divergence: Option<Divergence>,
    /// `max |xᵢ|` over every accepted integration step and sample before divergence.
    pub max_abs: Vec<f64>,
    /// Accepted integration steps.
    pub steps: usize,
}

/// The serde summary of a [`Simulation`]:
/// `{"model", "speed", "status", "t_end", "diverged_at", "final": {STATE: value},
/// "max_abs": {STATE: value}}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimSummary {
    /// The model's snake-case name.
    pub model: String,
    /// The speed parameter's value (`null` if the model has none).
    pub speed: Option<f64>,
    /// `"completed"` or `"diverged"`.
    pub status: Status,
    /// The requested end time [s].
    pub t_end: f64,
    /// When it diverged (`null` if it did not).
    pub diverged_at: Option<f64>,
    /// The states at the last valid sample.
    #[serde(rename = "final")]
    pub final_state: NamedValues,
    /// `max |xᵢ|` per state over the valid part of the response.
    pub max_abs: NamedValues,
}

impl Simulation {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples (never the case for a result of [`simulate`]: the
    /// initial state at `t = 0` is always there, also when the run diverged at once).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The state row at sample `k`.
    pub fn state_row(&self, k: usize) -> &[f64] {
        let n = self.states.len();
        &self.x[k * n..(k + 1) * n]
    }

    /// The time history of a state, input or output, by name.
    pub fn series(&self, name: &str) -> Option<Vec<f64>> {
        let pick = |names: &[String], data: &[f64]| {
            names.iter().position(|s| s == name).map(|i| {
                let w = names.len();
                data.iter().skip(i).step_by(w).copied().collect()
            })
        };
        if name == "t" {
            return Some(self.t.clone());
        }
        pick(&self.states, &self.x)
            .or_else(|| pick(&self.outputs, &self.y))
            .or_else(|| pick(&self.inputs, &self.u))
    }

    /// The serde summary.
    pub fn summary(&self) -> SimSummary {
        let last = if self.is_empty() {
            vec![f64::NAN; 0]
        } else {
            self.state_row(self.len() - 1).to_vec()
        };
        SimSummary {
            model: self.model.clone(),
            speed: self.speed,
            status: self.status,
            t_end: self.t_end,
            diverged_at: self.diverged_at,
            final_state: NamedValues::new(&self.states, &last),
            max_abs: NamedValues::new(&self.states, &self.max_abs),
        }
    }

    /// Writes the trajectory as CSV: a header `t,STATES…,OUTPUTS…,INPUTS…` and one row per
    /// sample, numbers in Rust's shortest round-trip format ([`crate::output::csv_line`]).
    pub fn write_csv<W: Write>(&self, mut w: W) -> std::io::Result<()> {
        let mut line = String::new();
        let names = std::iter::once("t")
            .chain(self.states.iter().map(String::as_str))
            .chain(self.outputs.iter().map(String::as_str))
            .chain(self.inputs.iter().map(String::as_str));
        csv_line(&mut line, names.map(CsvCell::from));
        w.write_all(line.as_bytes())?;
        let (n, ny, nu) = (self.states.len(), self.outputs.len(), self.inputs.len());
        for k in 0..self.len() {
            line.clear();
            let row = std::iter::once(&self.t[k])
                .chain(&self.x[k * n..(k + 1) * n])
                .chain(&self.y[k * ny..(k + 1) * ny])
                .chain(&self.u[k * nu..(k + 1) * nu]);
            csv_line(&mut line, row.map(|&v| CsvCell::Num(v)));
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    }
}

/// Integrates the nonlinear model from `x0` under `input` (on the first model input) with
/// parameters `p`, and samples the response.
///
/// Integration: DOPRI5 with continuous output (see [`super::flow`]), restarted at the input's
/// discontinuities; outputs via [`Model::outputs`] at every sample.
///
/// # Errors
/// Bad parameters (length, non-finite, `require` conditions), an initial state of the wrong
/// length or with non-finite entries, a steering input on a model without inputs, or bad
/// settings. Divergence is **not** an error: it is reported in the result's
/// [`Simulation::status`].
pub fn simulate(
    model: &dyn Model,
    p: &[f64],
    x0: &[f64],
    input: Input,
    settings: &SimSettings,
) -> Result<Simulation> {
    let info = model.info();
    check_params(model, p)?;
    input.validate()?;
    settings.validate()?;
    if !input.is_none() && info.nu() == 0 {
        return Err(NonlinearError::NoInputs {
            model: info.name,
            input: input.to_string(),
        });
    }
    if x0.len() != info.n() {
        return Err(NonlinearError::BadInitialState(format!(
            "model `{}` has {} states, but {} values were given",
            info.name,
            info.n(),
            x0.len()
        )));
    }
    if let Some((i, v)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(NonlinearError::BadInitialState(format!(
            "`{}` = {v} is not finite",
            info.states[i]
        )));
    }
    let bounds = settings.bounds.resolve(model)?;
    let n = info.n();
    let run = match n {
        2 => run_dim(Const::<2>, model, p, x0, input, settings, &bounds),
        3 => run_dim(Const::<3>, model, p, x0, input, settings, &bounds),
        4 => run_dim(Const::<4>, model, p, x0, input, settings, &bounds),
        8 => run_dim(Const::<8>, model, p, x0, input, settings, &bounds),
        _ => run_dim(Dyn(n), model, p, x0, input, settings, &bounds),
    };
    let divergence = run.divergence(model, &bounds);
    let (nu, ny) = (info.nu(), info.ny());
    let mut u = vec![0.0; nu];
    let mut us = Vec::with_capacity(run.t.len() * nu);
    let mut ys = Vec::with_capacity(run.t.len() * ny);
    let mut y = vec![0.0; ny];
    for (k, &t) in run.t.iter().enumerate() {
        if let Some(u0) = u.first_mut() {
            *u0 = input.value(t);
        }
        model.outputs(&run.x[k * n..(k + 1) * n], &u, p, &mut y);
        us.extend_from_slice(&u);
        // An output can only be non-finite where the model is (a singular mass matrix), which
        // `check_params` rules out for valid parameter sets; map it to NaN-free rows anyway.
        ys.extend(y.iter().map(|v| if v.is_finite() { *v } else { 0.0 }));
    }
    Ok(Simulation {
        model: snake_name(model),
        speed: speed_of(model, p),
        input,
        states: info.states.iter().map(|s| s.to_string()).collect(),
        inputs: info.inputs.iter().map(|s| s.to_string()).collect(),
        outputs: info.outputs.iter().map(|s| s.to_string()).collect(),
        t: run.t,
        x: run.x,
        u: us,
        y: ys,
        t_end: settings.t_end,
        status: if run.stopped.is_some() {
            Status::Diverged
        } else {
            Status::Completed
        },
        diverged_at: run.stopped.as_ref().map(|s| s.0),
        divergence,
        max_abs: run.max_abs,
        steps: run.steps,
    })
}

/// The raw result of an integration: samples, and where and why it stopped early.
struct Run {
    t: Vec<f64>,
    x: Vec<f64>,
    max_abs: Vec<f64>,
    steps: usize,
    /// `(time, offending state or None, integrator message or None)`.
    stopped: Option<(f64, Option<Vec<f64>>, Option<String>)>,
}

impl Run {
    fn divergence(&self, model: &dyn Model, bounds: &[f64]) -> Option<Divergence> {
        let (_, state, message) = self.stopped.as_ref()?;
        if let Some(m) = message {
            return Some(Divergence::Integrator { message: m.clone() });
        }
        let x = state.as_ref()?;
        let names = model.info().states;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Some(Divergence::NonFinite {
                state: names[i].to_string(),
            });
        }
        let i = x.iter().zip(bounds).position(|(v, b)| v.abs() > *b)?;
        Some(Divergence::Bound {
            state: names[i].to_string(),
            value: x[i],
            bound: bounds[i],
        })
    }
}

fn run_dim<D: Dim>(
    d: D,
    model: &dyn Model,
    p: &[f64],
    x0: &[f64],
    input: Input,
    settings: &SimSettings,
    bounds: &[f64],
) -> Run
where
    DefaultAllocator: Allocator<D>,
{
    let n = x0.len();
    let t_end = settings.t_end;
    let dt = settings.dt;
    // The sample grid: k·dt for k = 0..=K, then t_end if it is not on the grid.
    let k_last = ((t_end / dt) * (1.0 + 1e-12)).floor() as usize;
    let mut grid: Vec<f64> = (0..=k_last).map(|k| k as f64 * dt).collect();
    if t_end - grid[k_last] > 1e-9 * dt {
        grid.push(t_end);
    } else {
        grid[k_last] = t_end;
    }
    let mut cuts: Vec<f64> = input
        .breakpoints()
        .into_iter()
        .filter(|b| *b > 0.0 && *b < t_end)
        .collect();
    cuts.push(t_end);

    let mut run = Run {
        t: Vec::with_capacity(grid.len()),
        x: Vec::with_capacity(grid.len() * n),
        max_abs: x0.iter().map(|v| v.abs()).collect(),
        steps: 0,
        stopped: None,
    };
    // The initial state is the first sample (finite, checked by `simulate`); beyond the
    // bounds, the run diverged at t = 0 and nothing is integrated.
    run.t.push(grid[0]);
    run.x.extend_from_slice(x0);
    if !within(x0, bounds) {
        run.stopped = Some((0.0, Some(x0.to_vec()), None));
        return run;
    }
    let mut next = 1; // next grid index to sample
    let mut t0 = 0.0;
    let mut xs = to_ovector(d, x0);
    // Prepared once for the whole run (every segment, step and stage is at `p`).
    let prepared = model.prepare(p);
    for &t1 in &cuts {
        let tripped = Cell::new(None);
        let sys = Plain {
            prepared: &*prepared,
            input,
            u: RefCell::new(vec![0.0; model.info().nu()]),
            bounds: Some(bounds),
            tripped: &tripped,
        };
        let seg = dopri5_segment(sys, t0, t1, xs.clone(), &settings.tol);
        // The accepted steps (the first entry is the segment's initial state).
        let mut valid_until = t1;
        for (t, x) in seg.t.iter().zip(&seg.x).skip(1) {
            if !within(x.as_slice(), bounds) {
                valid_until = *t;
                run.stopped = Some((*t, Some(x.as_slice().to_vec()), None));
                break;
            }
            run.steps += 1;
            for (m, v) in run.max_abs.iter_mut().zip(x.iter()) {
                *m = m.max(v.abs());
            }
        }
        if run.stopped.is_none() {
            if let Some(t) = tripped.get() {
                // The guard fired on a step the loop above accepted only if bounds disagree;
                // keep the guard's time.
                valid_until = t;
                run.stopped = Some((t, None, None));
            } else if let Some(e) = &seg.error {
                valid_until = error_time(e);
                run.stopped = Some((valid_until, None, Some(e.to_string())));
            }
        }
        // Samples in [t0, t1] (the last segment's end is t_end, on the grid).
        while next < grid.len() && grid[next] <= t1 + 1e-12 * t1.abs().max(1.0) {
            let t = grid[next];
            if run.stopped.is_some() && t >= valid_until {
                break;
            }
            let x = if t >= t1 {
                seg.x.last().cloned()
            } else {
                seg.dense.evaluate(t)
            };
            match x {
                Some(x) if within(x.as_slice(), bounds) => {
                    for (m, v) in run.max_abs.iter_mut().zip(x.iter()) {
                        *m = m.max(v.abs());
                    }
                    run.t.push(t);
                    run.x.extend_from_slice(x.as_slice());
                }
                _ => {
                    if run.stopped.is_none() {
                        run.stopped = Some((t, x.map(|x| x.as_slice().to_vec()), None));
                    }
                    break;
                }
            }
            next += 1;
        }
        if run.stopped.is_some() {
            break;
        }
        match seg.x.last() {
            Some(x) => xs = x.clone(),
            None => break,
        }
        t0 = t1;
    }
    run
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registry::Registry;

    #[test]
    fn initial_state_beyond_the_bounds_is_a_run_diverged_at_t0() {
        // Guards issue 9 item 9: `--x0 vy1=1e5` gave a run with no samples, and the CLI
        // panicked on the last sample (exit 101) or reported `"samples": 0` with exit 0.
        for entry in Registry::shipped().entries() {
            let p = entry.params(None, &[]).unwrap();
            let info = entry.model.info();
            let mut x0 = vec![0.0; info.n()];
            x0[0] = 1e5;
            let sim = simulate(
                entry.model,
                p.values(),
                &x0,
                Input::None,
                &SimSettings::default(),
            )
            .unwrap();
            assert_eq!(sim.status, Status::Diverged, "{}", entry.name);
            assert_eq!(sim.diverged_at, Some(0.0), "{}", entry.name);
            assert_eq!(
                (sim.len(), sim.state_row(0)),
                (1, &x0[..]),
                "{}",
                entry.name
            );
            assert_eq!(sim.max_abs[0], 1e5);
            assert!(
                matches!(&sim.divergence, Some(Divergence::Bound { state, value, .. })
                    if *state == info.states[0] && *value == 1e5),
                "{}: {:?}",
                entry.name,
                sim.divergence
            );
            assert!(sim.y.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn integrator_failing_at_t0_keeps_the_initial_sample() {
        // Guards issue 9 item 9: at `--speed 1e308` the integrator fails in its first step,
        // and the run had no sample at all; the initial state is always the first.
        for entry in Registry::shipped().entries() {
            let info = entry.model.info();
            let Some(speed) = info.speed else { continue };
            let mut p = entry.params(None, &[]).unwrap();
            p.set(speed, 1e308).unwrap();
            let x0 = vec![0.0; info.n()];
            let sim = simulate(
                entry.model,
                p.values(),
                &x0,
                Input::None,
                &SimSettings::default(),
            )
            .unwrap();
            assert!(!sim.is_empty(), "{}", entry.name);
            assert_eq!(
                (sim.t[0], sim.state_row(0)),
                (0.0, &x0[..]),
                "{}",
                entry.name
            );
            assert!(sim.x.iter().chain(&sim.y).all(|v| v.is_finite()));
            if let Some(t) = sim.diverged_at {
                assert!(t.is_finite() && t >= 0.0, "{}: {t}", entry.name);
            }
        }
    }
}
