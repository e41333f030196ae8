//! The resolvers of the nonlinear commands (`simulate`, `cycles`, `pulse-test`): the
//! initial state, the input, the integration and continuation settings, the pulse request.

use super::*;

/// The most samples `ctc simulate` writes (`--t-end / --dt + 1`): a million rows of the CSV,
/// some 150 MB for the ESTM, so a slip of the `--dt` exponent cannot fill the disk.
pub const MAX_SAMPLES: usize = 1_000_000;

/// The most orbits `ctc cycles --max-points` may ask for (each is a shooting solve).
pub const MAX_ORBITS: usize = 1_000;

/// What `ctc simulate` runs: the parameters (with the speed set), the initial state, the input
/// and the integration settings.
pub struct SimulationRequest<'m> {
    /// The parameters, the speed parameter set to `--speed`.
    pub params: ParamSet<'m>,
    /// The full initial state.
    pub x0: Vec<f64>,
    /// The input.
    pub input: Input,
    /// End time and sample interval.
    pub settings: SimSettings,
}

/// The flags of `ctc simulate`: `--speed` (admissible), `--x0`, `--input` (only for a model
/// with inputs), `--t-end`, `--dt` (at most [`MAX_SAMPLES`] samples).
pub fn resolve_simulation<'m>(
    setup: &Setup<'m>,
    args: &SimulateArgs,
) -> Result<SimulationRequest<'m>, CliError> {
    let speed = match args.speed {
        Some(v) if !v.is_finite() => {
            return Err(CliError::Usage(format!(
                "--speed {v}: give a finite speed in m/s"
            )));
        }
        Some(v) => {
            let spec = num(v);
            setup.check_values(setup.speed, &[v], "--speed", &spec)?;
            v
        }
        None => setup.params.get(setup.speed).unwrap_or(f64::NAN),
    };
    let mut params = setup.params.clone();
    params
        .set(setup.speed, speed)
        .map_err(|e| CliError::Usage(format!("--speed: {e}")))?;
    let x0 = initial_state(setup, &args.x0)?;
    let input = parse_input(args.input.as_deref().unwrap_or("none"))?;
    if !input.is_none() && setup.model.info().nu() == 0 {
        return Err(CliError::Usage(format!(
            "--input: model `{}` has no inputs; use `--input none` and an initial state (--x0)",
            setup.name
        )));
    }
    let t_end = match args.t_end {
        Some(t) if t.is_finite() && t > 0.0 => t,
        Some(t) => {
            return Err(CliError::Usage(format!(
                "--t-end {}: give a positive, finite end time in seconds",
                num(t)
            )));
        }
        None => SimSettings::default().t_end,
    };
    let dt = match args.dt {
        Some(dt) if dt.is_finite() && dt > 0.0 && dt <= t_end => dt,
        Some(dt) => {
            return Err(CliError::Usage(format!(
                "--dt {}: give a positive sample interval no longer than --t-end ({} s)",
                num(dt),
                num(t_end)
            )));
        }
        None => SimSettings::default().dt.min(t_end),
    };
    // `t_end / dt` may overflow to inf, which fails this test too.
    if t_end / dt >= MAX_SAMPLES as f64 {
        return Err(CliError::Usage(format!(
            "--t-end {} with --dt {} gives {} samples, more than the {MAX_SAMPLES} allowed; use a larger --dt or a shorter --t-end",
            num(t_end),
            num(dt),
            num((t_end / dt).floor() + 1.0)
        )));
    }
    let settings = SimSettings {
        t_end,
        dt,
        ..SimSettings::default()
    };
    Ok(SimulationRequest {
        params,
        x0,
        input,
        settings,
    })
}

/// The flags of `ctc cycles`: `--range`, `--max-points` (2 to [`MAX_ORBITS`]),
/// `--max-amplitude`, `--state`.
pub fn resolve_cycles(setup: &Setup, args: &CyclesArgs) -> Result<ContinuationSettings, CliError> {
    let mut settings = continuation_settings(
        setup,
        args.search.range.as_deref(),
        args.max_points,
        args.max_amplitude,
    )?;
    if let Some(s) = &args.state {
        setup.state_index(s, "--state")?;
        settings.amplitude_state = Some(s.clone());
    }
    Ok(settings)
}

/// The continuation's flags shared by `ctc cycles` and `ctc hopf-curve`: `--range`,
/// `--max-points` (2 to [`MAX_ORBITS`]), `--max-amplitude`.
pub fn continuation_settings(
    setup: &Setup,
    range: Option<&str>,
    max_points: Option<usize>,
    max_amplitude: Option<f64>,
) -> Result<ContinuationSettings, CliError> {
    let mut settings = ContinuationSettings::default();
    if let Some(spec) = range {
        let (lo, hi) = parse_range("--range", spec)?;
        setup.check_values(setup.speed, &[lo, hi], "--range", spec)?;
        settings.hopf.v_min = lo;
        settings.hopf.v_max = hi;
    }
    if let Some(n) = max_points {
        if !(2..=MAX_ORBITS).contains(&n) {
            return Err(CliError::Usage(format!(
                "--max-points {n}: give a number of orbits from 2 to {MAX_ORBITS}"
            )));
        }
        settings.max_points = n;
    }
    if let Some(a) = max_amplitude {
        if !(a.is_finite() && a > 0.0) {
            return Err(CliError::Usage(format!(
                "--max-amplitude {}: give a positive number",
                num(a)
            )));
        }
        settings.max_amplitude = a;
    }
    Ok(settings)
}

/// The most speeds a pulse-test sweep may ask for (each is a simulation of `--t-end` seconds).
pub const MAX_PULSE_SPEEDS: usize = 200;

/// `v` if positive and finite, else the usage error of `flag`.
fn positive(flag: &str, v: f64) -> Result<f64, CliError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::Usage(format!(
            "{flag} {}: give a positive, finite number",
            num(v)
        )))
    }
}

/// Every flag check of `ctc pulse-test`: `--speeds` (at most [`MAX_PULSE_SPEEDS`]),
/// `--duration`, `--t-end`, `--signal`, `--amp`/`--target-ay` (not for a model without inputs,
/// which is disturbed by an initial articulation rate instead).
pub fn resolve_pulse(setup: &Setup, args: &PulseTestArgs) -> Result<PulseRequest, CliError> {
    let grid = parse_grid_or_single("--speeds", &args.speeds)?;
    if grid.n > MAX_PULSE_SPEEDS {
        return Err(CliError::Usage(format!(
            "--speeds {}: at most {MAX_PULSE_SPEEDS} speeds",
            args.speeds
        )));
    }
    let speeds = grid.values();
    setup.check_values(setup.speed, &speeds, "--speeds", &args.speeds)?;
    let duration = positive("--duration", args.duration.unwrap_or(0.5))?;
    let t_end = positive("--t-end", args.t_end.unwrap_or(60.0))?;
    if t_end <= duration || t_end / 0.005 > 2e6 {
        return Err(CliError::Usage(format!(
            "--t-end {}: give more than the pulse length ({} s) and at most 10000 s",
            num(t_end),
            num(duration)
        )));
    }
    let info = setup.model.info();
    if let Some(s) = &args.signal
        && info.state_index(s).is_none()
        && !info.outputs.contains(&s.as_str())
    {
        return Err(CliError::Usage(format!(
            "--signal {s}: model `{}` has no such state or output; its states are: {}",
            setup.name,
            info.states.join(", ")
        )));
    }
    let amp = args.amp.map(|a| positive("--amp", a)).transpose()?;
    let target = args
        .target_ay
        .map(|g| positive("--target-ay", g))
        .transpose()?;
    let excitation = if info.nu() == 0 {
        if amp.is_some() || target.is_some() {
            return Err(CliError::Usage(format!(
                "--amp/--target-ay: model `{}` has no inputs; it is disturbed by an initial articulation rate instead",
                setup.name
            )));
        }
        let rate = ctc::nonlinear::articulation_rate_state(setup.model)
            .map(|k| info.states[k].to_string())
            .ok_or_else(|| {
                CliError::Usage(format!(
                    "model `{}` has no inputs and no articulation rate state to disturb",
                    setup.name
                ))
            })?;
        Excitation::Initial {
            state: rate,
            value: 0.01,
        }
    } else {
        Excitation::SteerPulse {
            amp: amp.unwrap_or(0.01),
            duration,
        }
    };
    let base = PulseSettings {
        excitation,
        signal: args.signal.clone(),
        t_end,
        dt: 0.005,
    };
    Ok(PulseRequest {
        speeds,
        base,
        target_ay: target,
        duration,
    })
}

/// `--x0 NAME=VALUE` entries as a full initial state (the rest zero).
fn initial_state(setup: &Setup, specs: &[String]) -> Result<Vec<f64>, CliError> {
    let mut values = Vec::with_capacity(specs.len());
    for spec in specs {
        let (name, value) = parse_assignment(spec).ok_or_else(|| {
            CliError::Usage(format!(
                "malformed --x0 `{spec}`; write --x0 STATE=VALUE, e.g. --x0 vy1=0.1"
            ))
        })?;
        setup.state_index(name, "--x0")?;
        let value = match value.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(CliError::Usage(format!(
                    "--x0 {spec}: `{value}` is not a finite number"
                )));
            }
        };
        values.push((name, value));
    }
    Ok(nonlinear::initial_state(setup.model, &values)?)
}

/// Parses `none`, `steer-pulse:AMP:DURATION` or `steer-sine:AMP:FREQ_HZ:CYCLES`.
fn parse_input(spec: &str) -> Result<Input, CliError> {
    let bad = |what: &str| {
        CliError::Usage(format!(
            "--input `{spec}`: {what}; write none, steer-pulse:AMP:DURATION or steer-sine:AMP:FREQ_HZ:CYCLES"
        ))
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let nums = |k: usize| -> Result<Vec<f64>, CliError> {
        if parts.len() != k + 1 {
            return Err(bad(&format!("`{}` takes {k} numbers", parts[0])));
        }
        parts[1..]
            .iter()
            .map(|s| match s.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(&format!("`{s}` is not a finite number"))),
            })
            .collect()
    };
    let input = match parts[0] {
        "none" if parts.len() == 1 => Input::None,
        "steer-pulse" => {
            let v = nums(2)?;
            Input::SteerPulse {
                amp: v[0],
                duration: v[1],
            }
        }
        "steer-sine" => {
            let v = nums(3)?;
            Input::SteerSine {
                amp: v[0],
                freq_hz: v[1],
                cycles: v[2],
            }
        }
        _ => return Err(bad("unknown input")),
    };
    input.validate().map_err(|e| bad(&e.to_string()))?;
    Ok(input)
}
