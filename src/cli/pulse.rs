//! `ctc pulse-test`: the virtual pulse-steer test (ISO 9815) over speeds, the damping by the
//! amplitude-ratio method beside the linear ζ of the snaking mode, and the zero-damping speed
//! ([`ctc::nonlinear::pulse`]).

use ctc::nonlinear::pulse::{
    self, DampingMethod, Excitation, PulseError, PulseSettings, PulseSweep,
};
use ctc::render::output::{Cell, CsvTable};
use ctc::render::plot::{Curve, LineChart, VLine, line_chart};
use serde::Serialize;

use super::args::PulseTestArgs;
use super::hi::{Setup, resolve_model};
use super::{CliError, finish, open_out, print, print_json, written_text};
use ctc::render::text::num;

/// The most speeds a sweep may ask for (each is a simulation of `--t-end` seconds).
pub const MAX_SPEEDS: usize = 200;

/// `ctc pulse-test --json` (and `pulse.json` in `--out`).
#[derive(Serialize)]
struct PulseJson<'a> {
    model: &'a str,
    signal: String,
    points: Vec<PointJson>,
    zero_damping_speed: Option<f64>,
}

#[derive(Serialize)]
struct PointJson {
    speed: f64,
    damping: f64,
    method: DampingMethod,
    peaks: usize,
    linear_zeta: f64,
    min_unit_damping: Option<f64>,
    amp: f64,
    peak_ay: Option<f64>,
}

/// A library error as a CLI error: bad requests exit 2, failed evaluations 1.
fn cli_error(e: PulseError) -> CliError {
    match e {
        PulseError::Nonlinear(e) => CliError::Nonlinear(e),
        PulseError::Linear(e) => CliError::Linear(e),
        other => CliError::Usage(other.to_string()),
    }
}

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

/// What `ctc pulse-test` runs: the speeds, the test's settings, and the target lateral
/// acceleration [g] if the pulse is to be scaled to it.
struct PulseRequest {
    speeds: Vec<f64>,
    base: PulseSettings,
    target: Option<f64>,
    duration: f64,
}

/// `ctc pulse-test`.
pub fn pulse_test(args: &PulseTestArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let request = resolve_pulse(&setup, args)?;
    let out = open_out(&args.out)?;
    let report = run(&setup, &request)?;
    let written = match out {
        Some(mut out) => {
            write_files(&mut out, setup.name, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let mut text = summary(setup.name, &report);
    text.push_str(&written_text(written.as_deref()));
    print(&text)
}

/// Every flag check of `ctc pulse-test`.
fn resolve_pulse(setup: &Setup, args: &PulseTestArgs) -> Result<PulseRequest, CliError> {
    let grid = super::hi::parse_grid_or_single("--speeds", &args.speeds)?;
    if grid.n > MAX_SPEEDS {
        return Err(CliError::Usage(format!(
            "--speeds {}: at most {MAX_SPEEDS} speeds",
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
        let rate = ctc::nonlinear::articulation_state(setup.model)
            .map(|k| info.states[k])
            .and_then(|a| {
                [format!("d{a}"), format!("{a}_dot")]
                    .into_iter()
                    .find(|s| info.state_index(s).is_some())
            })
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
        target,
        duration,
    })
}

/// The pulse test at every speed of the request, and the zero-damping speed.
fn run<'a>(setup: &Setup<'a>, request: &PulseRequest) -> Result<PulseJson<'a>, CliError> {
    let PulseRequest {
        speeds,
        base,
        target,
        duration,
    } = request;
    let (target, duration) = (*target, *duration);
    let p = setup.params.values();
    let mut points = Vec::with_capacity(speeds.len());
    let mut amps = Vec::with_capacity(speeds.len());
    for &v in speeds {
        let mut s = base.clone();
        if let Some(g) = target {
            let a =
                pulse::amp_for_target_ay(setup.model, p, v, g * pulse::G, &s).map_err(cli_error)?;
            s.excitation = Excitation::SteerPulse { amp: a, duration };
        }
        amps.push(match s.excitation {
            Excitation::SteerPulse { amp, .. } => amp,
            Excitation::Initial { value, .. } => value,
        });
        points.push(pulse::pulse_test_with(setup.model, p, v, &s).map_err(cli_error)?);
    }
    let vs: Vec<f64> = points.iter().map(|r| r.speed).collect();
    let ds: Vec<f64> = points.iter().map(|r| r.signal.damping.damping).collect();
    let sweep = PulseSweep {
        zero_damping_speed: pulse::zero_damping_speed(&vs, &ds),
        points,
    };
    let report = PulseJson {
        model: setup.name,
        signal: sweep
            .points
            .first()
            .map(|r| r.signal.signal.clone())
            .unwrap_or_default(),
        points: sweep
            .points
            .iter()
            .zip(&amps)
            .map(|(r, &amp)| PointJson {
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
    };
    Ok(report)
}

/// `pulse.json`, `pulse.csv` and `pulse_damping.svg` into the output directory.
fn write_files(
    out: &mut ctc::render::output::OutDir,
    name: &str,
    report: &PulseJson,
) -> Result<(), CliError> {
    out.write_json("pulse.json", &report)?;
    let mut table = CsvTable::new([
        "speed",
        "damping",
        "method",
        "peaks",
        "linear_zeta",
        "min_unit_damping",
        "amp",
    ]);
    for pt in &report.points {
        table.push(vec![
            Cell::from(pt.speed),
            Cell::from(pt.damping),
            Cell::from(match pt.method {
                DampingMethod::Full => "full",
                DampingMethod::Half => "half",
            }),
            Cell::from(pt.peaks),
            Cell::from(pt.linear_zeta),
            Cell::from(pt.min_unit_damping.unwrap_or(f64::NAN)),
            Cell::from(pt.amp),
        ]);
    }
    out.write_csv("pulse.csv", &table)?;
    let mut chart = LineChart::vs_speed(
        format!("{}: pulse-test damping vs speed", name),
        "damping ratio [-]",
    );
    chart.curves = vec![
        Curve::new(
            format!("D ({})", report.signal),
            report.points.iter().map(|p| (p.speed, p.damping)).collect(),
        ),
        Curve::new(
            "linear ζ (snaking mode)",
            report
                .points
                .iter()
                .map(|p| (p.speed, p.linear_zeta))
                .collect(),
        ),
    ];
    chart.zero_line = true;
    chart.markers = true;
    if let Some(z) = report.zero_damping_speed {
        chart.vlines.push(VLine {
            x: z,
            label: format!("D = 0 at {} m/s", num(z)),
        });
    }
    line_chart(&out.path("pulse_damping.svg")?, &chart)?;
    Ok(())
}

/// The summary table on stdout.
fn summary(name: &str, report: &PulseJson) -> String {
    let mut text = format!(
        "{}: pulse test, damping of `{}` by the amplitude-ratio method (ISO 9815)\n",
        name, report.signal
    );
    text.push_str("  speed [m/s]   D          method  peaks  linear zeta  min D (yaw rates)\n");
    for pt in &report.points {
        text.push_str(&format!(
            "  {:<12}  {:<9.5}  {:<6}  {:<5}  {:<11.5}  {}\n",
            num(pt.speed),
            pt.damping,
            match pt.method {
                DampingMethod::Full => "full",
                DampingMethod::Half => "half",
            },
            pt.peaks,
            pt.linear_zeta,
            pt.min_unit_damping
                .map_or_else(|| "-".to_string(), |d| format!("{d:.5}"))
        ));
    }
    match report.zero_damping_speed {
        Some(z) => text.push_str(&format!(
            "zero-damping speed: {} m/s ({} km/h)\n",
            num(z),
            num(3.6 * z)
        )),
        None => text.push_str("zero-damping speed: not reached (D does not fall towards 0)\n"),
    }
    text
}
