//! The report of `ctc hopf-curve`: the Hopf point continued in (parameter, speed), its Bautin
//! points and folds, and the safe speed of every value ([`crate::nonlinear::hopf_curve`]).

use ctc_runtime::Model;
use serde::Serialize;

use crate::nonlinear::{HopfCurve, HopfCurveSettings, NonlinearError, hopf_curve as curve};

/// `ctc hopf-curve --json` (and `hopf_curve.json` in `--out`): the model's name and the
/// library's [`HopfCurve`] flattened into this object, `{"model", "param", "points", "bautin",
/// "folds", "safe_speed"}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HopfCurveReport {
    /// The model's name.
    pub model: String,
    /// The parameter, the points, Bautin points, folds and safe speeds.
    #[serde(flatten)]
    pub curve: HopfCurve,
}

/// The Hopf curve of `model` (named `name`) at parameters `p` over `values` of parameter
/// `param` (an index into `p`).
///
/// # Errors
/// Those of [`crate::nonlinear::hopf_curve`].
pub fn hopf_curve(
    model: &dyn Model,
    name: &str,
    p: &[f64],
    param: usize,
    values: &[f64],
    settings: &HopfCurveSettings,
) -> Result<HopfCurveReport, NonlinearError> {
    Ok(HopfCurveReport {
        model: name.to_owned(),
        curve: curve(model, p, param, values, settings)?,
    })
}
