//! The reports of the nonlinear commands: `simulate` (a time response's summary) and `cycles`
//! (the Hopf point and the branch of limit cycles).

use ctc_runtime::Model;
use serde::Serialize;

use crate::nonlinear::{Cycles, Input, NamedValues, SimSummary, Simulation};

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
    /// The run's summary: model, speed, status, end time, divergence, final and peak states.
    #[serde(flatten)]
    pub summary: SimSummary,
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
    /// (m/s and the amplitude state's unit).
    pub folds: Vec<[f64; 2]>,
    /// The Hopf point, the branch, the amplitude state and why the continuation stopped.
    #[serde(flatten)]
    pub cycles: Cycles,
}

/// The report of the limit cycles `cycles` of `model` (named `name`).
pub fn cycles(model: &dyn Model, name: &str, cycles: Cycles) -> CyclesReport {
    CyclesReport {
        model: name.to_owned(),
        speed_param: model.info().speed.unwrap_or_default().to_owned(),
        folds: cycles.folds().into_iter().map(|(v, a)| [v, a]).collect(),
        cycles,
    }
}
