//! The reports of the nonlinear commands: `simulate` (a time response's summary) and `cycles`
//! (the Hopf point and the branch of limit cycles).

use ctc_runtime::Model;
use serde::Serialize;

use crate::nonlinear::{
    ContinuationSettings, CycleEvents, Cycles, Divergence, Input, NamedValues, SimSummary,
    Simulation, articulation_state, cycle_events, refined_folds,
};

/// `ctc simulate --json` (and `simulation.json` in `--out`): the library's summary of the run
/// ([`SimSummary`], flattened into this object) plus what was asked for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimulateReport {
    /// The name of the model's speed parameter.
    pub speed_param: String,
    /// The input applied (`{"kind": "none"}`, a steering pulse or sine; angles in rad).
    pub input: Input,
    /// The initial state, every state by name.
    pub x0: NamedValues,
    /// How many samples the time response has (`t_end / dt + 1` unless it diverged).
    pub samples: usize,
    /// Present only when the articulation angle passed 90°: the jack-knife.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jackknife: Option<Jackknife>,
    /// The run's summary: model, speed, status, end time, divergence, final and peak states.
    #[serde(flatten)]
    pub summary: SimSummary,
}

/// A jack-knife: the articulation angle (the first state of the model's `group articulation`)
/// reached `|θ| ≥ π/2`, the trailer at right angles to the car,
/// `{"state", "t", "angle"}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Jackknife {
    /// The articulation state.
    pub state: String,
    /// When it passed 90° [s]: when the run stopped at its bound (π/2 by default, found at
    /// the end of an integrator step, `diverged_at`), `|θ|` interpolated linearly to π/2
    /// between the last sample and that step; else the first sample with `|θ| ≥ π/2`.
    pub t: f64,
    /// Its value where the run found it past 90° [rad].
    pub angle: f64,
}

/// The jack-knife of `sim`, if its articulation angle passed 90°.
fn jackknife(model: &dyn Model, sim: &Simulation) -> Option<Jackknife> {
    let k = articulation_state(model)?;
    let name = model.info().states[k];
    let right_angle = std::f64::consts::FRAC_PI_2;
    if let (Some(Divergence::Bound { state, value, .. }), Some(t)) =
        (&sim.divergence, sim.diverged_at)
        && state == name
        && value.abs() >= right_angle
        && !sim.is_empty()
    {
        // The run found it at the end of an integrator step; the crossing lies between the
        // last sample and that state: linear interpolation of |θ| to π/2.
        let last = sim.len() - 1;
        let (t0, a0) = (sim.t[last], sim.state_row(last)[k].abs());
        let w = ((right_angle - a0) / (value.abs() - a0)).clamp(0.0, 1.0);
        return Some(Jackknife {
            state: state.clone(),
            t: t0 + w * (t - t0),
            angle: *value,
        });
    }
    (0..sim.len())
        .find(|&i| sim.state_row(i)[k].abs() >= right_angle)
        .map(|i| Jackknife {
            state: name.to_owned(),
            t: sim.t[i],
            angle: sim.state_row(i)[k],
        })
}

/// The report of simulation `sim` of `model` from the initial state `x0` under `input`.
pub fn simulate(model: &dyn Model, sim: &Simulation, x0: &[f64], input: Input) -> SimulateReport {
    let info = model.info();
    SimulateReport {
        speed_param: info.speed.unwrap_or_default().to_owned(),
        input,
        x0: NamedValues(
            info.states
                .iter()
                .map(|s| s.to_string())
                .zip(x0.iter().copied())
                .collect(),
        ),
        samples: sim.len(),
        jackknife: jackknife(model, sim),
        summary: sim.summary(),
    }
}

/// `ctc cycles --json` (and `cycles.json` in `--out`): the library's [`Cycles`] (flattened into
/// this object) plus the model and the folds of the branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CyclesReport {
    /// The model's name.
    pub model: String,
    /// The name of the model's speed parameter.
    pub speed_param: String,
    /// Speeds where the branch turns back, with the amplitude there: `[[speed, amplitude], …]`
    /// (m/s and the amplitude state's unit), each refined on the branch ([`refined_folds`],
    /// the refinement of the safe speed of `ctc hopf-curve`).
    pub folds: Vec<[f64; 2]>,
    /// Period doublings and Neimark–Sacker bifurcations along the branch, from the orbits'
    /// Floquet multipliers and their accuracy ([`cycle_events`]).
    #[serde(flatten)]
    pub events: CycleEvents,
    /// The Hopf point, the branch, the amplitude state and why the continuation stopped.
    #[serde(flatten)]
    pub cycles: Cycles,
}

/// The report of the limit cycles `cycles` of `model` (named `name`) at parameters `p`,
/// continued with `settings` (which the refinement of the folds reuses).
pub fn cycles(
    model: &dyn Model,
    name: &str,
    p: &[f64],
    settings: &ContinuationSettings,
    cycles: Cycles,
) -> CyclesReport {
    CyclesReport {
        model: name.to_owned(),
        speed_param: model.info().speed.unwrap_or_default().to_owned(),
        folds: refined_folds(model, p, &cycles, settings)
            .into_iter()
            .map(|(v, a)| [v, a])
            .collect(),
        events: cycle_events(
            &cycles.branch,
            &cycles
                .orbits
                .iter()
                .map(|o| o.floquet.tolerance)
                .collect::<Vec<_>>(),
        ),
        cycles,
    }
}
