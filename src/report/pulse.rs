//! The report of `ctc pulse-test`: the virtual pulse-steer test (ISO 9815) over speeds, the
//! damping by the amplitude-ratio method beside the linear ζ of the snaking mode, and the
//! zero-damping speed ([`crate::nonlinear::pulse`]).

use ctc_runtime::Model;
use serde::Serialize;

use crate::nonlinear::pulse::{
    self, DampingMethod, Excitation, PulseError, PulseSettings, PulseSweep,
};

/// What a pulse test over speeds runs: the speeds, the test's settings, and the target lateral
/// acceleration [g] if the pulse is to be scaled to it (then the pulse lasts `duration` s).
#[derive(Clone, Debug, PartialEq)]
pub struct PulseRequest {
    /// The speeds, m/s.
    pub speeds: Vec<f64>,
    /// The settings of each test (excitation, signal, end time, sampling).
    pub base: PulseSettings,
    /// Scale the steering pulse at each speed so that the car's peak lateral acceleration is
    /// this many g.
    pub target_ay: Option<f64>,
    /// The pulse length [s] of a pulse scaled to `target_ay`.
    pub duration: f64,
}

/// `ctc pulse-test --json` (and `pulse.json` in `--out`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PulseReport {
    /// The model's name.
    pub model: String,
    /// The signal whose damping is reported (by default the articulation angle).
    pub signal: String,
    /// One point per speed, by increasing speed.
    pub points: Vec<PulsePoint>,
    /// The speed where the damping of `signal` reaches zero (interpolated), if it does.
    pub zero_damping_speed: Option<f64>,
}

/// One speed of a [`PulseReport`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PulsePoint {
    /// The speed, m/s.
    pub speed: f64,
    /// The damping `D` of the signal by the amplitude-ratio method.
    pub damping: f64,
    /// Which peak ratios `D` comes from (`"full"` or `"half"` periods).
    pub method: DampingMethod,
    /// How many peaks were used.
    pub peaks: usize,
    /// The linear damping ratio ζ of the snaking mode at this speed.
    pub linear_zeta: f64,
    /// The smallest damping among the units' yaw rates, if the model has any.
    pub min_unit_damping: Option<f64>,
    /// The excitation's size: the steering pulse's height [rad], or the initial articulation
    /// rate [rad/s] of a model without inputs.
    pub amp: f64,
    /// The car's peak lateral acceleration [m/s²], if the model has the states to compute it.
    pub peak_ay: Option<f64>,
}

/// The pulse test of `model` (named `name`) with parameters `params` at every speed of
/// `request`, and the zero-damping speed.
///
/// # Errors
/// The first failing test's [`PulseError`].
pub fn pulse_test(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    request: &PulseRequest,
) -> Result<PulseReport, PulseError> {
    let mut points = Vec::with_capacity(request.speeds.len());
    let mut amps = Vec::with_capacity(request.speeds.len());
    for &v in &request.speeds {
        let mut s = request.base.clone();
        if let Some(g) = request.target_ay {
            let amp = pulse::amp_for_target_ay(model, params, v, g * pulse::G, &s)?;
            s.excitation = Excitation::SteerPulse {
                amp,
                duration: request.duration,
            };
        }
        amps.push(match s.excitation {
            Excitation::SteerPulse { amp, .. } => amp,
            Excitation::Initial { value, .. } => value,
        });
        points.push(pulse::pulse_test_with(model, params, v, &s)?);
    }
    let vs: Vec<f64> = points.iter().map(|r| r.speed).collect();
    let ds: Vec<f64> = points.iter().map(|r| r.signal.damping.damping).collect();
    let sweep = PulseSweep {
        zero_damping_speed: pulse::zero_damping_speed(&vs, &ds),
        points,
    };
    Ok(PulseReport {
        model: name.to_owned(),
        signal: sweep
            .points
            .first()
            .map(|r| r.signal.signal.clone())
            .unwrap_or_default(),
        points: sweep
            .points
            .iter()
            .zip(&amps)
            .map(|(r, &amp)| PulsePoint {
                speed: r.speed,
                damping: r.signal.damping.damping,
                method: r.signal.damping.method,
                peaks: r.signal.damping.peaks,
                linear_zeta: r.linear_zeta,
                min_unit_damping: r.min_unit_damping,
                amp,
                peak_ay: r.peak_ay,
            })
            .collect(),
        zero_damping_speed: sweep.zero_damping_speed,
    })
}
