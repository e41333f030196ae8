//! Steering inputs for time responses: none, a rectangular steer pulse, or a steer sine of a
//! whole number of cycles, applied to the model's first input (the ESTM's steering-wheel
//! angle `delta_H`); all other inputs stay zero.

use crate::core::CoreError;
use std::fmt;

use serde::{Deserialize, Serialize};

use super::error::{NonlinearError, Result};

/// An open-loop input history `u₀(t)` on the model's first input (SI units: rad for a steering
/// angle, s, Hz). The input is zero for `t < 0` and after it ends.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Input {
    /// No input: `u₀(t) = 0`; the response is the free motion from the initial state.
    None,
    /// A rectangular pulse: `u₀(t) = amp` for `0 ≤ t < duration`, else 0.
    SteerPulse {
        /// Pulse height (e.g. rad of steering-wheel angle).
        amp: f64,
        /// Pulse length [s].
        duration: f64,
    },
    /// A sine of `cycles` whole periods: `u₀(t) = amp · sin(2π f t)` for
    /// `0 ≤ t < cycles / f`, else 0 (so the input is continuous where it ends).
    SteerSine {
        /// Amplitude (e.g. rad of steering-wheel angle).
        amp: f64,
        /// Frequency `f` [Hz].
        freq_hz: f64,
        /// Number of periods.
        cycles: f64,
    },
}

impl Input {
    /// Checks that the numbers are finite and durations, frequencies and cycle counts
    /// positive.
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value: f64, requirement| {
            Err(NonlinearError::Core(CoreError::InvalidSetting {
                name,
                value,
                reason: requirement,
            }))
        };
        match *self {
            Input::None => Ok(()),
            Input::SteerPulse { amp, duration } => {
                if !amp.is_finite() {
                    return bad("steer-pulse AMP", amp, "must be finite");
                }
                if !(duration.is_finite() && duration > 0.0) {
                    return bad(
                        "steer-pulse DURATION",
                        duration,
                        "must be a positive number of seconds",
                    );
                }
                Ok(())
            }
            Input::SteerSine {
                amp,
                freq_hz,
                cycles,
            } => {
                if !amp.is_finite() {
                    return bad("steer-sine AMP", amp, "must be finite");
                }
                if !(freq_hz.is_finite() && freq_hz > 0.0) {
                    return bad(
                        "steer-sine FREQ_HZ",
                        freq_hz,
                        "must be a positive frequency in Hz",
                    );
                }
                if !(cycles.is_finite() && cycles > 0.0) {
                    return bad(
                        "steer-sine CYCLES",
                        cycles,
                        "must be a positive number of cycles",
                    );
                }
                Ok(())
            }
        }
    }

    /// The input value `u₀(t)`.
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Input::None => 0.0,
            Input::SteerPulse { amp, duration } => {
                if (0.0..duration).contains(&t) {
                    amp
                } else {
                    0.0
                }
            }
            Input::SteerSine {
                amp,
                freq_hz,
                cycles,
            } => {
                if (0.0..cycles / freq_hz).contains(&t) {
                    amp * (2.0 * std::f64::consts::PI * freq_hz * t).sin()
                } else {
                    0.0
                }
            }
        }
    }

    /// The time after which the input is zero for good (0 for [`Input::None`]).
    pub fn end(&self) -> f64 {
        match *self {
            Input::None => 0.0,
            Input::SteerPulse { duration, .. } => duration,
            Input::SteerSine {
                freq_hz, cycles, ..
            } => cycles / freq_hz,
        }
    }

    /// The instants where `u₀` jumps (the integrator is restarted there so no step straddles
    /// a discontinuity).
    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Input::None => Vec::new(),
            Input::SteerPulse { duration, .. } => vec![duration],
            // The sine is continuous at its end, but its slope jumps; a restart keeps the
            // error estimate honest there too.
            Input::SteerSine { .. } => vec![self.end()],
        }
    }

    /// Whether this is [`Input::None`].
    pub fn is_none(&self) -> bool {
        matches!(self, Input::None)
    }
}

impl fmt::Display for Input {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Input::None => write!(f, "none"),
            Input::SteerPulse { amp, duration } => write!(f, "steer-pulse {amp} {duration}"),
            Input::SteerSine {
                amp,
                freq_hz,
                cycles,
            } => write!(f, "steer-sine {amp} {freq_hz} {cycles}"),
        }
    }
}
