//! The report of `ctc frequency`: the Bode data of one input/output pair at each speed, and
//! the rearward amplification where the model has the two lateral accelerations (outputs
//! `ay1` and `ay2`, [`crate::linear::frequency::RA_OUTPUTS`]).

use ctc_runtime::Model;
use serde::Serialize;

use crate::linear::frequency::{
    self, BodePoint, FrequencyError, RearwardAmplification, ra_outputs, state_space,
};

/// The default frequency range [Hz] and number of log-spaced points.
pub const DEFAULT_FREQS: (f64, f64, usize) = (0.05, 5.0, 200);

/// What `ctc frequency` computes: indices into the model's inputs and outputs, the speeds, the
/// frequencies [Hz].
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyRequest {
    /// The input's index.
    pub input: usize,
    /// The output's index.
    pub output: usize,
    /// The speeds.
    pub speeds: Vec<f64>,
    /// The frequencies [Hz], ascending and positive.
    pub freqs_hz: Vec<f64>,
}

/// `ctc frequency --json` (and `frequency.json` in `--out`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrequencyReport {
    /// The model's name.
    pub model: String,
    /// The input's name.
    pub input: String,
    /// The output's name.
    pub output: String,
    /// The Bode data at each speed.
    pub points: Vec<BodePoint>,
    /// The rearward amplification at each speed (input to `ay2` over input to `ay1`); `None`
    /// (absent from the JSON) when the model lacks either output.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rearward_amplification: Option<Vec<RearwardAmplification>>,
}

/// The frequency response of `model` (named `name`) at `params` for `req`.
pub fn frequency(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    req: &FrequencyRequest,
) -> Result<FrequencyReport, FrequencyError> {
    let info = model.info();
    let ra = ra_outputs(model);
    let mut points = Vec::with_capacity(req.speeds.len());
    let mut amps = Vec::new();
    for &speed in &req.speeds {
        let ss = state_space(model, params, speed)?;
        points.push(frequency::bode(
            &ss,
            speed,
            req.output,
            req.input,
            &req.freqs_hz,
        )?);
        if let Some(pair) = ra {
            amps.push(frequency::rearward_amplification(
                &ss,
                speed,
                pair,
                req.input,
                &req.freqs_hz,
            )?);
        }
    }
    Ok(FrequencyReport {
        model: name.to_owned(),
        input: info.inputs[req.input].to_owned(),
        output: info.outputs[req.output].to_owned(),
        points,
        rearward_amplification: ra.map(|_| amps),
    })
}
