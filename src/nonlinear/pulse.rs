//! The virtual pulse-steer test (ISO 9815): a steering pulse from straight running, then the
//! damping of the decaying oscillation by the amplitude-ratio method, beside the linear damping
//! ratio of the snaking mode; over speeds, the speed at which the damping extrapolates to zero.
//!
//! The amplitude-ratio evaluation ([`amplitude_ratio_damping`]) takes the extrema between sign
//! changes of the signal (each refined by a parabola through the three samples around it) while
//! they exceed 5 % of the first, and the mean ratio `Ā` of peaks one full period apart (two
//! extrema apart, same sign): `D = ln Ā / √(4π² + ln² Ā)`, the logarithmic decrement
//! `δ = 2πζ/√(1 − ζ²)` solved for `ζ`. With fewer than 6 peaks it uses half periods, the ratio
//! of consecutive `|peaks|`: `D = ln Ā / √(π² + ln² Ā)`. For a linear system whose signal is
//! dominated by one oscillatory mode, `D` is that mode's `ζ = −Re λ / |λ|`.
//!
//! See `docs/pulse-test.md` for the procedure's source and measured numbers.

use std::f64::consts::PI;

use ctc_runtime::Model;
use serde::{Deserialize, Serialize};

use super::error::NonlinearError;
use super::input::Input;
use super::model::{articulation_rate_state, articulation_state, check_params, with_speed};
use super::simulate::{SimSettings, Simulation, simulate};
use crate::linear::LinearError;

/// Peaks are used while `|peak|` exceeds this fraction of the first one.
pub const PEAK_THRESHOLD: f64 = 0.05;

/// With at least this many peaks the full-period ratios are used, else half periods.
pub const FULL_PERIOD_MIN_PEAKS: usize = 6;

/// Standard gravity [m/s²], to express a target lateral acceleration in g.
pub const G: f64 = 9.80665;

/// Why a pulse test could not be evaluated. Every message is one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PulseError {
    /// The simulation (or a model check) failed.
    #[error(transparent)]
    Nonlinear(#[from] NonlinearError),
    /// The linear analysis failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// The time and value samples do not fit together.
    #[error("pulse-test samples: {0}")]
    BadSamples(String),
    /// Fewer than two peaks: no ratio can be formed.
    #[error(
        "signal `{signal}` has {found} peak(s) above 5 % of the first; at least 2 are needed (use a longer run or a larger pulse)"
    )]
    TooFewPeaks {
        /// The signal evaluated.
        signal: String,
        /// The number of peaks found.
        found: usize,
    },
    /// The requested signal is neither a state nor an output of the model.
    #[error("model `{model}` has no state or output `{name}`; its states are: {known}")]
    UnknownSignal {
        /// The model's name.
        model: &'static str,
        /// The name given.
        name: String,
        /// The model's states, comma separated.
        known: String,
    },
    /// No signal was named and the model has no articulation angle state.
    #[error(
        "model `{model}` declares no articulation angle (`group articulation {{ angle, rate }}`); name a signal"
    )]
    NoArticulation {
        /// The model's name.
        model: &'static str,
    },
    /// The Jacobian at this speed has no complex eigenvalue pair.
    #[error("the linearisation at speed {speed} has no oscillatory mode")]
    NoOscillatoryMode {
        /// The speed.
        speed: f64,
    },
    /// The car's lateral acceleration cannot be formed from the model's states.
    #[error(
        "model `{model}` has no car lateral velocity and yaw rate states (v/vy1 and r/r1) to form the lateral acceleration; use an amplitude instead"
    )]
    NoLateralAcceleration {
        /// The model's name.
        model: &'static str,
    },
    /// A setting is out of range.
    #[error("pulse test: {0}")]
    BadSetting(String),
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, PulseError>;

/// Which ratios the damping was computed from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DampingMethod {
    /// Peaks one full period apart (at least [`FULL_PERIOD_MIN_PEAKS`] peaks).
    Full,
    /// Consecutive peaks, half a period apart (fewer peaks).
    Half,
}

/// The amplitude-ratio damping of one sampled signal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PulseDamping {
    /// Full or half periods.
    pub method: DampingMethod,
    /// Number of peaks used.
    pub peaks: usize,
    /// The mean amplitude ratio `Ā` (> 1 when decaying).
    pub mean_ratio: f64,
    /// The damping `D` (a damping ratio; negative when the oscillation grows).
    pub damping: f64,
    /// The refined peaks `[t, y]` used.
    pub peak_points: Vec<[f64; 2]>,
}

/// The extrema of `y(t)` between consecutive sign changes, each refined by the vertex of the
/// parabola through the three samples around the largest `|y|` of its half-wave. Only
/// half-waves closed by sign changes on both sides count (the partial ones at the ends are
/// dropped). Returns `[t, y]` per peak.
pub fn half_wave_peaks(t: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    let n = t.len().min(y.len());
    // Indices k where the sign differs between k-1 and k (a zero sample counts as negative).
    let pos = |v: f64| v > 0.0;
    let crossings: Vec<usize> = (1..n).filter(|&k| pos(y[k - 1]) != pos(y[k])).collect();
    let mut peaks = Vec::new();
    for w in crossings.windows(2) {
        let (a, b) = (w[0], w[1]);
        let Some(k) = (a..b).max_by(|&i, &j| y[i].abs().total_cmp(&y[j].abs())) else {
            continue;
        };
        peaks.push(refine(t, y, k));
    }
    peaks
}

/// The vertex of the parabola through samples `k − 1, k, k + 1`, or the sample itself at an
/// end of the record, for a flat triple, or when the vertex falls outside the triple.
fn refine(t: &[f64], y: &[f64], k: usize) -> [f64; 2] {
    if k == 0 || k + 1 >= t.len().min(y.len()) {
        return [t[k], y[k]];
    }
    let (h1, h2) = (t[k - 1] - t[k], t[k + 1] - t[k]);
    let (d1, d2) = (y[k - 1] - y[k], y[k + 1] - y[k]);
    let det = h1 * h2 * (h1 - h2);
    if det == 0.0 {
        return [t[k], y[k]];
    }
    let a = (d1 * h2 - d2 * h1) / det;
    let b = (d2 * h1 * h1 - d1 * h2 * h2) / det;
    if a == 0.0 || !a.is_finite() || !b.is_finite() {
        return [t[k], y[k]];
    }
    let tau = -b / (2.0 * a);
    if tau < h1 || tau > h2 {
        return [t[k], y[k]];
    }
    [t[k] + tau, y[k] - b * b / (4.0 * a)]
}

/// The amplitude-ratio damping of a sampled decaying oscillation `y(t)` (see the module
/// documentation): peaks between sign changes while `|peak| > 5 %` of the first; full periods
/// with at least 6 peaks, else half periods.
pub fn amplitude_ratio_damping(t: &[f64], y: &[f64]) -> Result<PulseDamping> {
    amplitude_ratio_damping_named(t, y, "signal")
}

fn amplitude_ratio_damping_named(t: &[f64], y: &[f64], name: &str) -> Result<PulseDamping> {
    if t.len() != y.len() {
        return Err(PulseError::BadSamples(format!(
            "{} times but {} values",
            t.len(),
            y.len()
        )));
    }
    if t.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(PulseError::BadSamples("a sample is not finite".into()));
    }
    if t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(PulseError::BadSamples(
            "the times must be strictly increasing".into(),
        ));
    }
    let all = half_wave_peaks(t, y);
    let first = all.first().map_or(0.0, |p| p[1].abs());
    let peaks: Vec<[f64; 2]> = all
        .into_iter()
        .take_while(|p| p[1].abs() > PEAK_THRESHOLD * first)
        .collect();
    if peaks.len() < 2 {
        return Err(PulseError::TooFewPeaks {
            signal: name.to_string(),
            found: peaks.len(),
        });
    }
    let (method, step, angle) = if peaks.len() >= FULL_PERIOD_MIN_PEAKS {
        (DampingMethod::Full, 2, 2.0 * PI)
    } else {
        (DampingMethod::Half, 1, PI)
    };
    let ratios: Vec<f64> = peaks
        .windows(step + 1)
        .map(|w| w[0][1].abs() / w[step][1].abs())
        .collect();
    let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
    let l = mean_ratio.ln();
    let damping = l / (angle * angle + l * l).sqrt();
    Ok(PulseDamping {
        method,
        peaks: peaks.len(),
        mean_ratio,
        damping,
        peak_points: peaks,
    })
}

/// How the oscillation is excited.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Excitation {
    /// A rectangular pulse on the model's first input (the steering-wheel angle) from straight
    /// running; the damping is evaluated after the pulse ends.
    SteerPulse {
        /// Pulse height [rad].
        amp: f64,
        /// Pulse length [s].
        duration: f64,
    },
    /// For a model without inputs: the free motion from straight running disturbed in one
    /// state (e.g. the articulation rate), the state a short pulse would leave behind.
    Initial {
        /// The state disturbed.
        state: String,
        /// Its initial value.
        value: f64,
    },
}

/// Settings of one pulse test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PulseSettings {
    /// The excitation.
    pub excitation: Excitation,
    /// The signal whose damping is reported (default: the articulation angle).
    pub signal: Option<String>,
    /// Simulated time [s].
    pub t_end: f64,
    /// Sample interval [s].
    pub dt: f64,
}

impl PulseSettings {
    /// A steering pulse of `amp` rad for `duration` s, `t_end` s simulated, 5 ms samples.
    pub fn steer_pulse(amp: f64, duration: f64, t_end: f64) -> Self {
        PulseSettings {
            excitation: Excitation::SteerPulse { amp, duration },
            signal: None,
            t_end,
            dt: 0.005,
        }
    }
}

/// The damping of one named signal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SignalDamping {
    /// The signal's name (`r2 = r1 - dtheta_h` style names for derived yaw rates).
    pub signal: String,
    /// Its damping.
    #[serde(flatten)]
    pub damping: PulseDamping,
}

/// The result of one pulse test at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PulseResult {
    /// The speed.
    pub speed: f64,
    /// The damping of the chosen signal.
    pub signal: SignalDamping,
    /// The damping of each unit's yaw rate (those that could be evaluated).
    pub yaw_rates: Vec<SignalDamping>,
    /// The smallest yaw-rate damping over the units, if any could be evaluated.
    pub min_unit_damping: Option<f64>,
    /// The damping ratio `ζ = −Re λ / |λ|` of the snaking mode of the linearisation at this
    /// speed (see [`snaking_mode`]).
    pub linear_zeta: f64,
    /// That mode's damped frequency [Hz].
    pub linear_frequency_hz: f64,
    /// The car's peak `|a_y|` [m/s²], where it can be formed.
    pub peak_ay: Option<f64>,
    /// Whether the simulation reached its end (false: it diverged; the samples before count).
    pub completed: bool,
}

/// The damping ratio and frequency [Hz] of the snaking mode of the linearisation at `speed`:
/// among the oscillatory modes (`Im λ > 0`, not neutral), the one with the largest participation of the
/// articulation angle (without an articulation state: the largest `Re λ`, the mode that
/// crosses at the Hopf point). Not simply the smallest `ζ`: on the ESTM at 19 m/s a roll mode
/// has `ζ = 0.272` below the snaking mode's 0.311, and the pulse response shows the latter.
pub fn snaking_mode(model: &dyn Model, params: &[f64], speed: f64) -> Result<(f64, f64)> {
    let ma = crate::linear::modal_analysis(model, params, speed)?;
    let art = articulation_state(model);
    let key = |m: &crate::linear::Mode| match art {
        Some(k) => m.participation.get(k).copied().unwrap_or(0.0),
        None => m.summary.re,
    };
    ma.modes
        .iter()
        .filter(|m| m.summary.im > 0.0)
        .filter_map(|m| Some((m, m.summary.damping_ratio?)))
        .max_by(|a, b| key(a.0).total_cmp(&key(b.0)))
        .map(|(m, zeta)| (zeta, m.summary.frequency_hz))
        .ok_or(PulseError::NoOscillatoryMode { speed })
}

/// The yaw-rate signals of the units: states named `r` or `r<digits>`, and, when the model has
/// one yaw-rate state and an articulation rate state (the second state of its
/// `group articulation { angle, rate }`), the trailer's `r1 − d(angle)` (the articulation angle is car yaw minus trailer yaw, as in
/// the shipped models). Returns `(name, series)`.
pub fn yaw_rate_signals(model: &dyn Model, sim: &Simulation) -> Vec<(String, Vec<f64>)> {
    let info = model.info();
    let is_yaw_rate = |s: &str| {
        s.strip_prefix('r')
            .is_some_and(|d| d.chars().all(|c| c.is_ascii_digit()))
    };
    let mut out: Vec<(String, Vec<f64>)> = info
        .states
        .iter()
        .filter(|s| is_yaw_rate(s))
        .filter_map(|s| sim.series(s).map(|v| (s.to_string(), v)))
        .collect();
    if out.len() == 1
        && let Some(k) = articulation_rate_state(model)
    {
        let rate = info.states[k];
        if let Some(dr) = sim.series(rate) {
            let (r1name, r1) = &out[0];
            let r2: Vec<f64> = r1.iter().zip(&dr).map(|(a, b)| a - b).collect();
            out.push((format!("{r1name} - {rate}"), r2));
        }
    }
    out
}

/// The car's lateral acceleration `a_y = v̇ + V r` at every sample, from the first state named
/// `vy1` or `v` (lateral velocity, body axes) and `r1` or `r` (yaw rate), with `v̇` from the
/// model's right-hand side; `None` when the model lacks them or a speed.
pub fn car_lateral_acceleration(
    model: &dyn Model,
    p: &[f64],
    sim: &Simulation,
) -> Option<Vec<f64>> {
    let info = model.info();
    let iv = ["vy1", "v"].iter().find_map(|s| info.state_index(s))?;
    let ir = ["r1", "r"].iter().find_map(|s| info.state_index(s))?;
    let speed = super::model::speed_of(model, p)?;
    let (n, nu) = (info.n(), info.nu());
    let mut f = vec![0.0; n];
    let prepared = model.prepare(p);
    Some(
        (0..sim.len())
            .map(|k| {
                let x = sim.state_row(k);
                let u = &sim.u[k * nu..(k + 1) * nu];
                prepared.rhs(x, u, &mut f);
                f[iv] + speed * x[ir]
            })
            .collect(),
    )
}

/// The pulse test at one speed: a steering pulse of `amp` rad for `duration` s from straight
/// running, `t_end` s simulated; the damping of `signal` (default the articulation angle) and
/// of each unit's yaw rate, with the linear ζ of the snaking mode. A model without inputs is an
/// error (use [`pulse_test_with`] and [`Excitation::Initial`]).
pub fn pulse_test(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
    amp: f64,
    duration: f64,
    signal: Option<&str>,
    t_end: f64,
) -> Result<PulseResult> {
    let mut s = PulseSettings::steer_pulse(amp, duration, t_end);
    s.signal = signal.map(str::to_string);
    pulse_test_with(model, params, speed, &s)
}

/// [`pulse_test`] with explicit settings.
pub fn pulse_test_with(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
    settings: &PulseSettings,
) -> Result<PulseResult> {
    let info = model.info();
    let p = with_speed(model, params, speed)?;
    check_params(model, &p)?;
    let signal_name = match &settings.signal {
        Some(s) => s.clone(),
        None => articulation_state(model)
            .map(|k| info.states[k].to_string())
            .ok_or(PulseError::NoArticulation { model: info.name })?,
    };
    if info.state_index(&signal_name).is_none() && !info.outputs.contains(&signal_name.as_str()) {
        return Err(PulseError::UnknownSignal {
            model: info.name,
            name: signal_name,
            known: info.states.join(", "),
        });
    }
    let mut x0 = vec![0.0; info.n()];
    let (input, t_start) = match &settings.excitation {
        Excitation::SteerPulse { amp, duration } => (
            Input::SteerPulse {
                amp: *amp,
                duration: *duration,
            },
            *duration,
        ),
        Excitation::Initial { state, value } => {
            x0 = super::model::initial_state(model, &[(state.as_str(), *value)])?;
            (Input::None, 0.0)
        }
    };
    if !(settings.t_end.is_finite() && settings.t_end > t_start) {
        return Err(PulseError::BadSetting(format!(
            "the simulated time {} s must exceed the pulse length {t_start} s",
            settings.t_end
        )));
    }
    let sim = simulate(
        model,
        &p,
        &x0,
        input,
        &SimSettings {
            t_end: settings.t_end,
            dt: settings.dt,
            ..SimSettings::default()
        },
    )?;
    let k0 = sim
        .t
        .iter()
        .position(|&t| t >= t_start)
        .unwrap_or(sim.t.len());
    let tail = |v: &[f64]| v[k0..].to_vec();
    let t = tail(&sim.t);
    let y = sim.series(&signal_name).expect("checked above");
    let signal = SignalDamping {
        damping: amplitude_ratio_damping_named(&t, &tail(&y), &signal_name)?,
        signal: signal_name,
    };
    let yaw_rates: Vec<SignalDamping> = yaw_rate_signals(model, &sim)
        .into_iter()
        .filter_map(|(name, v)| {
            amplitude_ratio_damping_named(&t, &tail(&v), &name)
                .ok()
                .map(|d| SignalDamping {
                    signal: name,
                    damping: d,
                })
        })
        .collect();
    let min_unit_damping = yaw_rates
        .iter()
        .map(|s| s.damping.damping)
        .min_by(f64::total_cmp);
    let (linear_zeta, linear_frequency_hz) = snaking_mode(model, &p, speed)?;
    let peak_ay = car_lateral_acceleration(model, &p, &sim)
        .map(|a| a.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
    Ok(PulseResult {
        speed,
        signal,
        yaw_rates,
        min_unit_damping,
        linear_zeta,
        linear_frequency_hz,
        peak_ay,
        completed: sim.status == super::simulate::Status::Completed,
    })
}

/// The pulse height that makes the car's peak `|a_y|` reach `target_ay` [m/s²]: a first run
/// at `amp0`, then up to 4 secant/proportional corrections to 0.1 %.
pub fn amp_for_target_ay(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
    target_ay: f64,
    settings: &PulseSettings,
) -> Result<f64> {
    if !(target_ay.is_finite() && target_ay > 0.0) {
        return Err(PulseError::BadSetting(format!(
            "target lateral acceleration {target_ay} must be positive"
        )));
    }
    let Excitation::SteerPulse {
        amp: amp0,
        duration,
    } = settings.excitation
    else {
        return Err(PulseError::BadSetting(
            "a target lateral acceleration needs a steering pulse".into(),
        ));
    };
    let info = model.info();
    let p = with_speed(model, params, speed)?;
    let peak = |amp: f64| -> Result<f64> {
        let sim = simulate(
            model,
            &p,
            &vec![0.0; info.n()],
            Input::SteerPulse { amp, duration },
            &SimSettings {
                t_end: settings.t_end,
                dt: settings.dt,
                ..SimSettings::default()
            },
        )?;
        car_lateral_acceleration(model, &p, &sim)
            .map(|a| a.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
            .ok_or(PulseError::NoLateralAcceleration { model: info.name })
    };
    let mut amp = if amp0 > 0.0 { amp0 } else { 0.01 };
    for _ in 0..5 {
        let a = peak(amp)?;
        if a.is_nan() || a <= 0.0 {
            return Err(PulseError::NoLateralAcceleration { model: info.name });
        }
        if ((a - target_ay) / target_ay).abs() < 1e-3 {
            break;
        }
        amp *= target_ay / a;
    }
    Ok(amp)
}

/// The pulse test over speeds, with the speed at which the damping reaches zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PulseSweep {
    /// One result per speed, by increasing speed.
    pub points: Vec<PulseResult>,
    /// See [`zero_damping_speed`] (on the chosen signal's damping).
    pub zero_damping_speed: Option<f64>,
}

/// [`pulse_test_with`] at each speed, and the zero-damping speed of the chosen signal.
pub fn pulse_sweep(
    model: &dyn Model,
    params: &[f64],
    speeds: &[f64],
    settings: &PulseSettings,
) -> Result<PulseSweep> {
    let points = speeds
        .iter()
        .map(|&v| pulse_test_with(model, params, v, settings))
        .collect::<Result<Vec<_>>>()?;
    let v: Vec<f64> = points.iter().map(|p| p.speed).collect();
    let d: Vec<f64> = points.iter().map(|p| p.signal.damping.damping).collect();
    Ok(PulseSweep {
        zero_damping_speed: zero_damping_speed(&v, &d),
        points,
    })
}

/// The speed at which `D(speed)` reaches zero: linear interpolation across the first sign
/// change from `D > 0` to `D ≤ 0`, or, when every `D > 0`, the least-squares line through the
/// last (up to) 3 points extrapolated to zero (only if it falls with speed). `speeds` must be
/// increasing.
pub fn zero_damping_speed(speeds: &[f64], damping: &[f64]) -> Option<f64> {
    let n = speeds.len().min(damping.len());
    for k in 1..n {
        let (d0, d1) = (damping[k - 1], damping[k]);
        if d0 > 0.0 && d1 <= 0.0 {
            let (v0, v1) = (speeds[k - 1], speeds[k]);
            return Some(v0 + (v1 - v0) * d0 / (d0 - d1));
        }
    }
    if n < 2 || damping[..n].iter().any(|&d| d <= 0.0) {
        return None;
    }
    let m = n.min(3);
    let (xs, ys) = (&speeds[n - m..n], &damping[n - m..n]);
    let xm = xs.iter().sum::<f64>() / m as f64;
    let ym = ys.iter().sum::<f64>() / m as f64;
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - xm) * (y - ym)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - xm) * (x - xm)).sum();
    let slope = sxy / sxx;
    (slope < 0.0 && slope.is_finite()).then(|| xm - ym / slope)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `e^{−ζωt} sin(ω√(1−ζ²) t)` sampled every `dt` up to `t_end`.
    fn damped_sine(zeta: f64, omega: f64, dt: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let t: Vec<f64> = (0..=(t_end / dt).round() as usize)
            .map(|k| k as f64 * dt)
            .collect();
        let y = t
            .iter()
            .map(|&t| (-zeta * omega * t).exp() * (wd * t).sin())
            .collect();
        (t, y)
    }

    #[test]
    fn pulse_damped_sine_full_period_branch_gives_its_zeta() {
        // Guards the full-period branch: many peaks, D = ln Ā/√(4π²+ln²Ā) recovers ζ.
        let (t, y) = damped_sine(0.05, 2.0 * PI * 1.3, 0.005, 30.0);
        let d = amplitude_ratio_damping(&t, &y).unwrap();
        assert_eq!(d.method, DampingMethod::Full);
        assert!(d.peaks >= 6, "{} peaks", d.peaks);
        assert!((d.damping - 0.05).abs() < 1e-3, "D = {}", d.damping);
    }

    #[test]
    fn pulse_damped_sine_half_period_branch_gives_its_zeta() {
        // Guards the half-period branch: fewer than 6 peaks, π in place of 2π recovers ζ.
        let (t, y) = damped_sine(0.3, 2.0 * PI * 0.8, 0.005, 20.0);
        let d = amplitude_ratio_damping(&t, &y).unwrap();
        assert_eq!(d.method, DampingMethod::Half);
        assert!(d.peaks >= 2 && d.peaks < 6, "{} peaks", d.peaks);
        assert!((d.damping - 0.3).abs() < 1e-3, "D = {}", d.damping);
    }

    #[test]
    fn pulse_peaks_stop_below_five_percent_of_the_first() {
        // Guards the 5 % rule: no peak used is at or below 5 % of the first.
        let (t, y) = damped_sine(0.1, 2.0 * PI, 0.01, 40.0);
        let d = amplitude_ratio_damping(&t, &y).unwrap();
        let first = d.peak_points[0][1].abs();
        assert!(d.peak_points.iter().all(|p| p[1].abs() > 0.05 * first));
        // ζ = 0.1: a half-period ratio of e^{π·0.1/√0.99} = 1.371; ln 20 / ln 1.371 = 9.5.
        assert_eq!(d.peaks, 10);
    }

    #[test]
    fn pulse_parabola_refines_the_peak_between_samples() {
        // Guards the parabola refinement: a coarse grid still gives the peak value of a sine.
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.07).collect();
        let y: Vec<f64> = t.iter().map(|&t| (2.0 * t).sin()).collect();
        let peaks = half_wave_peaks(&t, &y);
        assert!(peaks.len() > 3);
        for p in &peaks {
            assert!((p[1].abs() - 1.0).abs() < 1e-3, "peak {p:?}");
        }
    }

    #[test]
    fn pulse_too_few_peaks_is_an_error_not_nan() {
        // Guards the one-peak case: an error naming the count, never a NaN damping.
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|&t| (3.0 * t).sin()).collect();
        assert!(matches!(
            amplitude_ratio_damping(&t, &y),
            Err(PulseError::TooFewPeaks { found: 0, .. })
        ));
    }

    #[test]
    fn pulse_zero_damping_speed_interpolates_and_extrapolates() {
        // Guards both branches of the zero-damping speed: across a sign change and by the fit.
        let v = [10.0, 20.0, 30.0, 40.0];
        assert_eq!(zero_damping_speed(&v, &[0.3, 0.2, 0.1, -0.1]), Some(35.0));
        let z = zero_damping_speed(&v, &[0.4, 0.3, 0.2, 0.1]).unwrap();
        assert!((z - 50.0).abs() < 1e-9, "{z}");
        assert_eq!(zero_damping_speed(&v, &[0.1, 0.2, 0.3, 0.4]), None);
    }
}
