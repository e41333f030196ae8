//! The reports of `ctc sensitivity`: the sensitivity of the critical speed to every parameter
//! ([`SensitivityReport`]) and, at a given speed, of every mode's eigenvalue
//! ([`ModeSensitivityReport`]).

use ctc_runtime::Model;
use serde::Serialize;

use crate::linear::{self, CriticalSettings, Crossing, LinearError, ParamSensitivity};

/// The reason every parameter's value is `null` when there is no critical speed in the range.
pub const REASON_NO_CROSSING: &str = "no critical speed in the searched range";

/// `ctc sensitivity --json` (and `sensitivity.json` in `--out`): the critical speed and its
/// sensitivity to every parameter, ranked by `|elasticity|`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensitivityReport {
    /// The model's name.
    pub model: String,
    /// The critical speed, as `ctc critical` reports it (the first destabilising crossing), or
    /// null.
    pub critical: Option<Crossing>,
    /// One entry per parameter, by decreasing `|elasticity|` (the `null` ones last, in the
    /// model's order).
    pub parameters: Vec<ParamSensitivity>,
}

/// The sensitivities of the critical speed of `model` (named `name`) at `params`, the
/// crossings searched over `range` as `ctc critical` searches them.
pub fn sensitivity(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    range: (f64, f64),
) -> Result<SensitivityReport, LinearError> {
    let settings = CriticalSettings {
        speed_min: range.0,
        speed_max: range.1,
        ..CriticalSettings::default()
    };
    let critical = linear::critical_speeds(model, params, &settings)?
        .first()
        .cloned();
    let mut parameters = match &critical {
        Some(c) => linear::critical_sensitivities(model, params, c)?,
        None => model
            .info()
            .params
            .iter()
            .zip(params)
            .map(|(p, &value)| ParamSensitivity {
                name: p.name.to_owned(),
                value,
                dvcrit_dp: None,
                elasticity: None,
                reason: Some(REASON_NO_CROSSING.to_owned()),
            })
            .collect(),
    };
    rank(&mut parameters);
    Ok(SensitivityReport {
        model: name.to_owned(),
        critical,
        parameters,
    })
}

/// Sorts by decreasing `|elasticity|`, the `None` ones last (stable: ties keep the model's
/// order).
fn rank(ps: &mut [ParamSensitivity]) {
    ps.sort_by(|a, b| match (a.elasticity, b.elasticity) {
        (Some(x), Some(y)) => y.abs().total_cmp(&x.abs()),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    });
}

/// `ctc sensitivity --speed V --json`: the derivative of every mode's eigenvalue with respect
/// to every parameter at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeSensitivityReport {
    /// The model's name.
    pub model: String,
    /// The speed [m/s].
    pub speed: f64,
    /// The same in km/h.
    pub speed_kmh: f64,
    /// One entry per mode (a real eigenvalue, or the `Im λ > 0` member of a complex pair: the
    /// other member's derivatives are the complex conjugates), by descending real part.
    pub modes: Vec<ModeSensitivity>,
}

/// The sensitivities of one mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeSensitivity {
    /// The eigenvalue `[re, im]` [1/s, rad/s].
    pub eigenvalue: [f64; 2],
    /// The mode's label.
    pub label: String,
    /// `dλ/dp` for every parameter, in the model's order (the speed's is `∂λ/∂V`).
    pub derivatives: Vec<EigenDerivative>,
}

/// `dλ/dp` of one mode for one parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EigenDerivative {
    /// The parameter.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// `d Re λ/dp` [1/s per unit of the parameter].
    pub dre_dp: f64,
    /// `d Im λ/dp` [rad/s per unit of the parameter].
    pub dim_dp: f64,
}

/// The eigenvalue sensitivities of `model` (named `name`) at `params` and `speed`.
pub fn mode_sensitivity(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    speed: f64,
) -> Result<ModeSensitivityReport, LinearError> {
    let info = model.info();
    let speed_index = linear::speed_index(model)?;
    let modes = linear::eigenvalue_sensitivities(model, params, speed)?
        .into_iter()
        .filter(|e| e.eigenvalue[1] >= 0.0)
        .map(|e| ModeSensitivity {
            eigenvalue: e.eigenvalue,
            label: e.label,
            derivatives: info
                .params
                .iter()
                .enumerate()
                .zip(&e.derivatives)
                .map(|((k, p), d)| EigenDerivative {
                    name: p.name.to_owned(),
                    value: if k == speed_index { speed } else { params[k] },
                    dre_dp: d[0],
                    dim_dp: d[1],
                })
                .collect(),
        })
        .collect();
    Ok(ModeSensitivityReport {
        model: name.to_owned(),
        speed,
        speed_kmh: linear::kmh(speed),
        modes,
    })
}
