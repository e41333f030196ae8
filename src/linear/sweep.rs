//! Critical speeds against a parameter (e.g. the paper's Fig. 4: critical speed vs drawbar
//! length `lh2` or trailer mass `m2`), one critical-speed search per value, in parallel.

use ctc_runtime::Model;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::LinearError;
use super::critical::{CriticalSettings, CriticalSolver, Crossing, CrossingKind};
use super::progress::{Progress, Reporter};
use crate::core::linearize::{param_index, speed_index};

/// The critical speeds at one value of the swept parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// The parameter value.
    pub value: f64,
    /// The critical speed: the first destabilising crossing, if any.
    pub critical: Option<Crossing>,
    /// The first destabilising oscillatory boundary (Hopf point), if any, whether or not
    /// the system was already unstable there (see [`super::CriticalSpeeds`]).
    pub oscillatory: Option<Crossing>,
    /// The first destabilising divergent boundary, if any.
    pub divergent: Option<Crossing>,
    /// Every crossing of the overall margin in the speed range, by increasing speed.
    pub crossings: Vec<Crossing>,
    /// Whether the system is stable at the lower end of the speed range.
    pub stable_at_min: bool,
}

/// Critical speeds against one parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamSweep {
    /// The swept parameter's name.
    pub param: String,
    /// One point per value, in the order given.
    pub points: Vec<SweepPoint>,
}

/// The critical speeds of `model` for each value of parameter `param` (the other parameters
/// from `params`), with [`CriticalSettings::default`] and no progress report.
pub fn critical_speed_sweep(
    model: &dyn Model,
    params: &[f64],
    param: &str,
    values: &[f64],
) -> Result<ParamSweep, LinearError> {
    critical_speed_sweep_with(
        model,
        params,
        param,
        values,
        &CriticalSettings::default(),
        Progress::Silent,
    )
}

/// [`critical_speed_sweep`] with explicit settings and progress reporting. The values are
/// processed in parallel on rayon's global pool; the first error (in value order) is returned.
/// `param` must not be the speed parameter.
pub fn critical_speed_sweep_with(
    model: &dyn Model,
    params: &[f64],
    param: &str,
    values: &[f64],
    settings: &CriticalSettings,
    progress: Progress<'_>,
) -> Result<ParamSweep, LinearError> {
    let index = param_index(model, param)?;
    if index == speed_index(model)? {
        return Err(LinearError::BadAxis {
            param: param.to_owned(),
            reason: "it is the speed parameter, which a critical-speed search varies itself",
        });
    }
    if values.is_empty() {
        return Err(LinearError::InvalidRange {
            what: format!("values of `{param}`"),
            reason: "no values given".into(),
        });
    }
    // Check everything once up front so that errors do not depend on the thread schedule.
    CriticalSolver::new(model, params, settings)?;
    let reporter = Reporter::start(progress, values.len(), "critical speeds");
    let points = values
        .par_iter()
        .map_init(
            || CriticalSolver::new(model, params, settings),
            |solver, &value| {
                let solver = solver.as_mut().map_err(|e| e.clone())?;
                solver.set_param(index, value)?;
                let found = solver.solve()?;
                reporter.tick();
                Ok(SweepPoint {
                    value,
                    critical: found.first().cloned(),
                    oscillatory: found.first_of(CrossingKind::Oscillatory).cloned(),
                    divergent: found.first_of(CrossingKind::Divergent).cloned(),
                    stable_at_min: found.stable_at_min,
                    crossings: found.crossings,
                })
            },
        )
        .collect::<Result<Vec<_>, LinearError>>()?;
    Ok(ParamSweep {
        param: param.to_owned(),
        points,
    })
}
