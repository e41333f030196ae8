//! The nonlinear commands: `ctc simulate` (a time response of the full model) and `ctc cycles`
//! (the Hopf point and the branch of limit cycles born there), over [`ctc::nonlinear`], whose
//! own plotting functions draw their figures.

use ctc::core::kmh;
use ctc::nonlinear::{
    self, ContinuationSettings, Cycles, HopfKind, Input, NamedValues, NonlinearError, SimSettings,
    SimSummary, Simulation,
};
use ctc::output::{Cell, CsvTable, OutDir};
use ctc::params::parse_assignment;
use serde::Serialize;

use super::args::{CyclesArgs, SimulateArgs};
use super::hi::{Setup, parse_range};
use super::text::{Table, fixed, num, short};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// The most samples `ctc simulate` writes (`--t-end / --dt + 1`): a million rows of the CSV,
/// some 150 MB for the ESTM, so a slip of the `--dt` exponent cannot fill the disk.
pub const MAX_SAMPLES: usize = 1_000_000;

/// The most orbits `ctc cycles --max-points` may ask for (each is a shooting solve).
pub const MAX_ORBITS: usize = 1_000;

/// `ctc simulate --json` (and `simulation.json` in `--out`): the library's summary plus what
/// was asked for.
#[derive(Serialize)]
struct SimulateJson<'a> {
    speed_param: &'a str,
    input: Input,
    x0: NamedValues,
    samples: usize,
    #[serde(flatten)]
    summary: SimSummary,
}

/// `ctc simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<(), CliError> {
    let setup = Setup::resolve(&args.model)?;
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
    let x0 = initial_state(&setup, &args.x0)?;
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
    let out = open_out(&args.out)?;
    let sim = nonlinear::simulate(setup.model, params.values(), &x0, input, &settings)?;
    let info = setup.model.info();
    let report = SimulateJson {
        speed_param: setup.speed,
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
    };
    let written = match out {
        Some(mut out) => {
            write_simulation(&mut out, &setup, &params, &sim, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let mut s = format!(
        "model `{}` at {} = {} m/s ({} km/h), input {}, {} samples to t = {} s: {}\n\n",
        setup.name,
        setup.speed,
        short(speed),
        fixed(kmh(speed), 1),
        describe_input(&input),
        sim.len(),
        short(t_end),
        match sim.diverged_at {
            Some(t) => format!("DIVERGED at t = {} s", fixed(t, 3)),
            None => "completed".into(),
        }
    );
    let mut t = Table::new(&["state", "initial", "final", "max |x|"]);
    let last = sim.state_row(sim.len() - 1);
    for (i, name) in info.states.iter().enumerate() {
        t.row(vec![
            name.to_string(),
            short(x0[i]),
            format!("{:.4e}", last[i]),
            format!("{:.4e}", sim.max_abs[i]),
        ]);
    }
    s.push_str(&t.render());
    s.push_str(&written_text(written.as_deref()));
    print(&s)
}

fn write_simulation(
    out: &mut OutDir,
    setup: &Setup,
    params: &ctc::params::ParamSet<'static>,
    sim: &Simulation,
    report: &SimulateJson,
) -> Result<(), CliError> {
    out.write_json("simulation.json", report)?;
    out.write("params.toml", params.to_toml().as_bytes())?;
    let mut csv = Vec::new();
    sim.write_csv(&mut csv).map_err(CliError::Stdout)?;
    out.write("trajectory.csv", &csv)?;
    let info = setup.model.info();
    let names: Vec<&str> = info.states.iter().chain(info.outputs).copied().collect();
    nonlinear::plot_time_responses(sim, &names, &out.path("time_response.svg")?)?;
    let pairs = nonlinear::default_phase_pairs(setup.model);
    if !pairs.is_empty() {
        nonlinear::plot_phase_portraits(&[sim], &pairs, &out.path("phase_portrait.svg")?)?;
    }
    Ok(())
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

fn describe_input(input: &Input) -> String {
    match *input {
        Input::None => "none".into(),
        Input::SteerPulse { amp, duration } => {
            format!(
                "steering pulse {} rad for {} s",
                short(amp),
                short(duration)
            )
        }
        Input::SteerSine {
            amp,
            freq_hz,
            cycles,
        } => format!(
            "steering sine {} rad at {} Hz for {} cycles",
            short(amp),
            short(freq_hz),
            short(cycles)
        ),
    }
}

/// `ctc cycles --json`: the library's [`Cycles`] plus the model and the folds.
#[derive(Serialize)]
struct CyclesJson<'a> {
    model: &'a str,
    speed_param: &'a str,
    /// Speeds where the branch turns back, with the amplitude there: `[[speed, amplitude], …]`.
    folds: Vec<[f64; 2]>,
    #[serde(flatten)]
    cycles: &'a Cycles,
}

/// `ctc cycles`.
pub fn cycles(args: &CyclesArgs) -> Result<(), CliError> {
    let setup = Setup::resolve(&args.model)?;
    let mut settings = ContinuationSettings::default();
    if let Some(spec) = &args.range {
        let (lo, hi) = parse_range("--range", spec)?;
        setup.check_values(setup.speed, &[lo, hi], "--range", spec)?;
        settings.hopf.v_min = lo;
        settings.hopf.v_max = hi;
    }
    if let Some(n) = args.max_points {
        if !(2..=MAX_ORBITS).contains(&n) {
            return Err(CliError::Usage(format!(
                "--max-points {n}: give a number of orbits from 2 to {MAX_ORBITS}"
            )));
        }
        settings.max_points = n;
    }
    if let Some(a) = args.max_amplitude {
        if !(a.is_finite() && a > 0.0) {
            return Err(CliError::Usage(format!(
                "--max-amplitude {}: give a positive number",
                num(a)
            )));
        }
        settings.max_amplitude = a;
    }
    if let Some(s) = &args.state {
        setup.state_index(s, "--state")?;
        settings.amplitude_state = Some(s.clone());
    }
    let out = open_out(&args.out)?;
    let cyc = nonlinear::cycles(setup.model, setup.params.values(), &settings)?;
    let report = CyclesJson {
        model: setup.name,
        speed_param: setup.speed,
        folds: cyc.folds().into_iter().map(|(v, a)| [v, a]).collect(),
        cycles: &cyc,
    };
    let written = match out {
        Some(mut out) => {
            out.write_json("cycles.json", &report)?;
            out.write("params.toml", setup.params.to_toml().as_bytes())?;
            let mut t = CsvTable::new(["speed", "speed_kmh", "amplitude", "period", "stable"]);
            for b in &cyc.branch {
                t.push(vec![
                    b.speed.into(),
                    kmh(b.speed).into(),
                    b.amplitude.into(),
                    b.period.into(),
                    Cell::Text(b.stable.map_or("undecided".into(), |v| v.to_string())),
                ]);
            }
            out.write_csv("branch.csv", &t)?;
            nonlinear::plot_bifurcation(&[(setup.name, &cyc)], &out.path("bifurcation.svg")?)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let h = &cyc.hopf;
    let mut s = format!(
        "model `{}`: Hopf point at {} = {} m/s ({} km/h), {} Hz, {} (l1 = {:.3e})\n",
        setup.name,
        setup.speed,
        fixed(h.speed, 3),
        fixed(kmh(h.speed), 2),
        fixed(h.frequency_hz, 4),
        match h.kind {
            HopfKind::Subcritical => "subcritical: unstable cycles below it",
            HopfKind::Supercritical => "supercritical: stable cycles above it",
            HopfKind::Degenerate => "degenerate",
        },
        h.first_lyapunov_coefficient
    );
    s.push_str(&format!(
        "Branch of limit cycles ({} orbits, amplitude of `{}`; stopped: {}):\n",
        cyc.branch.len(),
        cyc.amplitude_state,
        cyc.stop
    ));
    let mut t = Table::new(&["speed [m/s]", "[km/h]", "amplitude", "period [s]", "stable"]);
    for b in &cyc.branch {
        t.row(vec![
            fixed(b.speed, 3),
            fixed(kmh(b.speed), 2),
            format!("{:.4e}", b.amplitude),
            fixed(b.period, 4),
            match b.stable {
                Some(true) => "yes",
                Some(false) => "no",
                None => "undecided",
            }
            .into(),
        ]);
    }
    s.push_str(&t.render());
    if let Some(w) = &cyc.warning {
        s.push_str(&format!("Warning: {w}\n"));
    }
    for [v, a] in &report.folds {
        s.push_str(&format!(
            "Fold (turning point) at {} m/s = {} km/h, amplitude {:.4e}\n",
            fixed(*v, 3),
            fixed(kmh(*v), 2),
            a
        ));
    }
    s.push_str(&written_text(written.as_deref()));
    print(&s)
}

/// 2 for errors in what the user asked for, 1 for numerical failures.
pub fn exit_code(e: &NonlinearError) -> u8 {
    match e {
        NonlinearError::Core(e) => super::core_exit_code(e),
        NonlinearError::UnknownState { .. }
        | NonlinearError::BadInitialState(_)
        | NonlinearError::NoInputs { .. } => 2,
        _ => 1,
    }
}
