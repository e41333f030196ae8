//! `ctc pulse-test`: the virtual pulse-steer test (ISO 9815) over speeds, the damping by the
//! amplitude-ratio method beside the linear ζ of the snaking mode, and the zero-damping speed:
//! the flags resolved by [`super::hi::resolve_pulse`], the report by
//! [`ctc::report::pulse_test`], rendered here (text, `pulse.json`, `pulse.csv`, an SVG chart).

use ctc::nonlinear::pulse::{DampingMethod, PulseError};
use ctc::render::output::{Cell, CsvTable};
use ctc::render::plot::{Curve, LineChart, VLine, line_chart};
use ctc::report::{self, PulseReport};

use super::args::PulseTestArgs;
use super::hi::{Setup, resolve_model, resolve_pulse};
use super::{CliError, finish, open_out, print, print_json, written_text};
use ctc::render::text::num;

/// A library error as a CLI error: bad requests exit 2, failed evaluations 1.
fn cli_error(e: PulseError) -> CliError {
    match e {
        PulseError::Nonlinear(e) => CliError::Nonlinear(e),
        PulseError::Linear(e) => CliError::Linear(e),
        other => CliError::Usage(other.to_string()),
    }
}

/// `ctc pulse-test`.
pub fn pulse_test(args: &PulseTestArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let request = resolve_pulse(&setup, args)?;
    let out = open_out(&args.out)?;
    let report = report::pulse_test(setup.model, setup.name, setup.params.values(), &request)
        .map_err(cli_error)?;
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

/// `pulse.json`, `pulse.csv` and `pulse_damping.svg` into the output directory.
fn write_files(
    out: &mut ctc::render::output::OutDir,
    name: &str,
    report: &PulseReport,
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
fn summary(name: &str, report: &PulseReport) -> String {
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
