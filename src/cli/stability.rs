//! The linear-stability commands: `ctc analyze`, `ctc critical`, `ctc sweep`, `ctc map`. Each
//! resolves its inputs, calls [`ctc::linear`], then prints a summary or JSON and, with `--out`,
//! writes CSV tables, SVG plots, the JSON and the parameters used.

use std::collections::BTreeMap;

use ctc::core::{KMH_PER_MS, kmh};
use ctc::linear::{
    self, CriticalSettings, CriticalSpeeds, Crossing, CrossingKind, Direction, HurwitzReport,
    Progress, Region, SpeedPoint, StabilityMap,
};
use ctc::output::{Cell, CsvTable, OutDir};
use ctc::plot::{self, Curve, LineChart, LocusBranch, MapGrid, Secondary, VLine, Zone};
use serde::Serialize;

use super::args::{AnalyzeArgs, CriticalArgs, MapArgs, SweepArgs};
use super::hi::{Grid, Setup, parse_axis, parse_range, parse_variant, resolve_model};
use super::text::{Table, fixed, num, short, sig};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// The most grid cells `ctc map` evaluates, over the base map and its variants together (an
/// eigenvalue problem each; 10,000 ESTM cells take about 3 s in a debug build).
pub const MAX_MAP_CELLS: usize = 1_000_000;

/// The most values `ctc sweep --values` may have: each is a whole critical-speed search (some
/// hundred eigenvalue problems), so this is about the work of the largest map.
pub const MAX_SWEEP_VALUES: usize = 10_000;

/// The default critical-speed search range [m/s].
const DEFAULT_RANGE: (f64, f64) = (1.0, 100.0);

// ---------------------------------------------------------------------------------------------
// ctc analyze

/// `ctc analyze --json` (and `analysis.json` in `--out`).
#[derive(Serialize)]
struct AnalyzeJson<'a> {
    model: &'a str,
    speed_param: &'a str,
    points: &'a [SpeedPoint],
    /// The first destabilising crossing in the speed range (the first crossing whenever the
    /// system is stable at the lowest speed), or null.
    critical: Option<&'a Crossing>,
    crossings: &'a [Crossing],
    stable_at_min: bool,
    stable_at_max: bool,
    hurwitz: &'a [HurwitzCheck],
}

/// Routh–Hurwitz against the eigenvalues at one speed.
#[derive(Serialize)]
struct HurwitzCheck {
    speed: f64,
    hurwitz_stable: bool,
    eigen_stable: bool,
    agree: bool,
    violated: Vec<String>,
}

/// `ctc analyze`.
pub fn analyze(args: &AnalyzeArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let (model, p) = (setup.model, setup.params.values());
    let (grid, spec) = match (&args.speeds, args.speed) {
        (Some(s), _) => (Grid::parse_or_single("--speeds", s)?, s.clone()),
        (None, Some(v)) => {
            let spec = num(v);
            if !v.is_finite() {
                return Err(CliError::Usage(format!(
                    "--speed {spec}: give a finite speed in m/s"
                )));
            }
            (Grid { lo: v, hi: v, n: 1 }, spec)
        }
        (None, None) => {
            let g = default_speeds(&setup)?;
            let spec = format!("{}:{}:{}", g.lo, g.hi, g.n);
            (g, spec)
        }
    };
    let speeds = grid.values();
    setup.check_values(setup.speed, &speeds, "--speeds", &spec)?;
    let out = open_out(&args.out)?;

    let points = linear::eigen_sweep(model, p, &speeds)?;
    let crit = if grid.n == 1 {
        // A single speed: no range to search, no crossing; stable as the point is.
        let stable = points.first().is_some_and(|pt| pt.stable);
        CriticalSpeeds {
            crossings: Vec::new(),
            oscillatory: Vec::new(),
            divergent: Vec::new(),
            speed_min: grid.lo,
            speed_max: grid.hi,
            stable_at_min: stable,
            stable_at_max: stable,
        }
    } else {
        let settings = CriticalSettings {
            speed_min: grid.lo,
            speed_max: grid.hi,
            samples: grid.n.max(100),
            ..CriticalSettings::default()
        };
        linear::critical_speeds(model, p, &settings)?
    };
    let hurwitz = hurwitz_checks(&setup, &points, &crit)?;
    let report = AnalyzeJson {
        model: setup.name,
        speed_param: setup.speed,
        points: &points,
        critical: crit.first(),
        crossings: &crit.crossings,
        stable_at_min: crit.stable_at_min,
        stable_at_max: crit.stable_at_max,
        hurwitz: &hurwitz,
    };

    let written = match out {
        Some(mut out) => {
            write_analysis(&mut out, &setup, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let mut s = format!(
        "model `{}`, speed parameter `{}`: {} speeds from {} to {} m/s ({} to {} km/h)\n\n",
        setup.name,
        setup.speed,
        grid.n,
        short(grid.lo),
        short(grid.hi),
        fixed(kmh(grid.lo), 1),
        fixed(kmh(grid.hi), 1)
    );
    s.push_str(&critical_text(&crit));
    s.push_str("\nModes at selected speeds (complex pairs once, Im λ ≥ 0):\n");
    let mut t = Table::new(&[
        "speed [m/s]",
        "[km/h]",
        "mode",
        "Re λ [1/s]",
        "Im λ [rad/s]",
        "f [Hz]",
        "ζ [-]",
    ]);
    for i in sample_indices(points.len(), 5) {
        let pt = &points[i];
        for m in &pt.modes {
            t.row(vec![
                fixed(pt.speed, 2),
                fixed(pt.speed_kmh, 1),
                m.label.to_string(),
                fixed(m.re, 4),
                fixed(m.im, 4),
                fixed(m.frequency_hz, 4),
                fixed(m.damping_ratio, 4),
            ]);
        }
    }
    s.push_str(&t.render());
    let agree = hurwitz.iter().filter(|h| h.agree).count();
    s.push_str(&format!(
        "\nRouth–Hurwitz: {} with the eigenvalues at {agree} of {} speeds checked{}.\n",
        if agree == hurwitz.len() {
            "agrees"
        } else {
            "DISAGREES"
        },
        hurwitz.len(),
        hurwitz
            .iter()
            .filter(|h| !h.agree)
            .map(|h| format!(" (disagrees at {} m/s)", sig(h.speed, 6)))
            .collect::<String>()
    ));
    s.push_str(&written_text(written.as_deref()));
    print(&s)
}

/// A range around the critical speed: from a third of it to twice it, rounded outward to
/// multiples of 5 m/s, 251 points; 1 to 100 m/s if there is no critical speed there.
fn default_speeds(setup: &Setup) -> Result<Grid, CliError> {
    let c = linear::critical_speed(setup.model, setup.params.values())?;
    Ok(match c {
        Some(c) => {
            let lo = ((c.speed / 3.0 / 5.0).floor() * 5.0).max(DEFAULT_RANGE.0);
            let hi = ((2.0 * c.speed / 5.0).ceil() * 5.0).max(lo + 5.0);
            Grid { lo, hi, n: 251 }
        }
        None => Grid {
            lo: DEFAULT_RANGE.0,
            hi: DEFAULT_RANGE.1,
            n: 199,
        },
    })
}

/// Routh–Hurwitz at the table speeds and on both sides of every crossing (2 % away).
fn hurwitz_checks(
    setup: &Setup,
    points: &[SpeedPoint],
    crit: &CriticalSpeeds,
) -> Result<Vec<HurwitzCheck>, CliError> {
    let mut speeds: Vec<f64> = sample_indices(points.len(), 5)
        .map(|i| points[i].speed)
        .collect();
    for c in &crit.crossings {
        for v in [0.98 * c.speed, 1.02 * c.speed] {
            if v >= crit.speed_min && v <= crit.speed_max {
                speeds.push(v);
            }
        }
    }
    speeds.sort_by(f64::total_cmp);
    speeds
        .into_iter()
        .map(|v| {
            let r: HurwitzReport = linear::hurwitz_at(setup.model, setup.params.values(), v)?;
            Ok(HurwitzCheck {
                speed: v,
                hurwitz_stable: r.hurwitz_stable,
                eigen_stable: r.eigen_stable,
                agree: r.agree,
                violated: r.violated,
            })
        })
        .collect()
}

fn write_analysis(out: &mut OutDir, setup: &Setup, r: &AnalyzeJson) -> Result<(), CliError> {
    out.write_json("analysis.json", r)?;
    out.write("params.toml", setup.params.to_toml().as_bytes())?;
    let n = setup.model.info().n();
    let mut header = vec!["speed".to_owned(), "speed_kmh".to_owned()];
    for k in 0..n {
        header.push(format!("re_{k}"));
        header.push(format!("im_{k}"));
    }
    let mut eig = CsvTable::new(header);
    let mut modes = CsvTable::new([
        "speed",
        "speed_kmh",
        "mode",
        "label",
        "re",
        "im",
        "frequency_hz",
        "damping_ratio",
        "share",
    ]);
    for pt in r.points {
        let mut row = vec![Cell::Num(pt.speed), Cell::Num(pt.speed_kmh)];
        row.extend(
            pt.eigenvalues
                .iter()
                .flat_map(|e| [Cell::Num(e[0]), Cell::Num(e[1])]),
        );
        eig.push(row);
        for m in &pt.modes {
            modes.push(vec![
                pt.speed.into(),
                pt.speed_kmh.into(),
                m.id.into(),
                m.label.as_ref().into(),
                m.re.into(),
                m.im.into(),
                m.frequency_hz.into(),
                m.damping_ratio.into(),
                m.share.into(),
            ]);
        }
    }
    out.write_csv("eigenvalues.csv", &eig)?;
    out.write_csv("modes.csv", &modes)?;
    out.write_csv("critical.csv", &crossings_csv(r.crossings))?;

    let curves = mode_curves(r.points);
    let vlines: Vec<VLine> = r
        .crossings
        .iter()
        .map(|c| VLine {
            x: c.speed,
            label: format!(
                "{} {} m/s = {} km/h",
                kind_str(c.kind),
                sig(c.speed, 4),
                sig(c.speed_kmh, 4)
            ),
        })
        .collect();
    let title = |what: &str| format!("{what} vs speed — {}", setup.name);
    let chart =
        |what: &str, y: &str, f: &dyn Fn(&ModeCurve) -> Option<Curve>, zero: bool| LineChart {
            curves: curves.iter().filter_map(f).collect(),
            vlines: vlines.clone(),
            zero_line: zero,
            ..LineChart::vs_speed(title(what), y)
        };
    // Damping ratio and frequency for the oscillatory modes (a real mode's ζ is ±1).
    let damping = chart(
        "Damping ratio",
        "damping ratio ζ [-]",
        &|m| {
            m.oscillatory()
                .then(|| m.curve(|s| (s.im > 0.0).then_some(s.damping_ratio)))
        },
        true,
    );
    plot::line_chart(&out.path("damping_ratio.svg")?, &damping)?;
    let real = chart(
        "Real part",
        "Re λ [1/s]",
        &|m| Some(m.curve(|s| Some(s.re))),
        true,
    );
    plot::line_chart(&out.path("real_part.svg")?, &real)?;
    let freq = chart(
        "Frequency",
        "damped natural frequency [Hz]",
        &|m| {
            m.oscillatory()
                .then(|| m.curve(|s| (s.im > 0.0).then_some(s.frequency_hz)))
        },
        false,
    );
    plot::line_chart(&out.path("frequency.svg")?, &freq)?;
    let mut branches = Vec::new();
    for m in &curves {
        let pts = |sign: f64| -> Vec<(f64, f64, f64)> {
            m.points
                .iter()
                .map(|(v, s)| match s {
                    Some(s) => (*v, s.re, sign * s.im),
                    None => (*v, f64::NAN, f64::NAN),
                })
                .collect()
        };
        branches.push(LocusBranch {
            label: m.label.clone(),
            points: pts(1.0),
        });
        if m.oscillatory() {
            branches.push(LocusBranch {
                label: String::new(),
                points: pts(-1.0),
            });
        }
    }
    plot::root_locus(
        &out.path("root_locus.svg")?,
        &title("Root locus"),
        &branches,
    )?;
    Ok(())
}

/// One tracked mode across the sweep: its summary at each speed (None where the slot is not a
/// mode there, e.g. two real eigenvalues that merged into a pair) and a legend label.
struct ModeCurve {
    label: String,
    /// Palette index, the same in every chart.
    color: usize,
    points: Vec<(f64, Option<linear::ModeSummary>)>,
}

impl ModeCurve {
    fn oscillatory(&self) -> bool {
        self.points
            .iter()
            .any(|(_, s)| s.as_ref().is_some_and(|s| s.im > 0.0))
    }
    fn curve(&self, f: impl Fn(&linear::ModeSummary) -> Option<f64>) -> Curve {
        Curve::new(
            self.label.clone(),
            self.points
                .iter()
                .map(|(v, s)| (*v, s.as_ref().and_then(&f).unwrap_or(f64::NAN)))
                .collect(),
        )
        .with_color(self.color)
    }
}

/// Groups the modes by tracked id. Each curve is labelled by its most frequent label, numbered
/// by mean frequency when several modes share a label ("yaw 1", "yaw 2").
fn mode_curves(points: &[SpeedPoint]) -> Vec<ModeCurve> {
    let mut by_id: BTreeMap<usize, Vec<(f64, Option<linear::ModeSummary>)>> = BTreeMap::new();
    for pt in points {
        for m in &pt.modes {
            by_id.entry(m.id).or_default();
        }
    }
    for pt in points {
        for (id, list) in by_id.iter_mut() {
            list.push((pt.speed, pt.modes.iter().find(|m| m.id == *id).cloned()));
        }
    }
    let mut curves: Vec<(String, f64, ModeCurve)> = by_id
        .into_values()
        .map(|points| {
            let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
            let mut fsum = 0.0;
            let mut fnum = 0usize;
            for s in points.iter().filter_map(|(_, s)| s.as_ref()) {
                *counts.entry(s.label.as_ref()).or_default() += 1;
                fsum += s.frequency_hz;
                fnum += 1;
            }
            let label = counts
                .iter()
                .max_by_key(|(_, c)| **c)
                .map_or("mode", |(l, _)| l)
                .to_owned();
            let mean_f = if fnum > 0 { fsum / fnum as f64 } else { 0.0 };
            (
                label.clone(),
                mean_f,
                ModeCurve {
                    label,
                    color: 0,
                    points,
                },
            )
        })
        .collect();
    curves.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    // Number the modes sharing a label and a character (oscillatory or real) by frequency.
    let keys: Vec<(String, bool, f64)> = curves
        .iter()
        .map(|(l, f, c)| (l.clone(), c.oscillatory(), *f))
        .collect();
    curves
        .into_iter()
        .enumerate()
        .map(|(i, (label, f, mut curve))| {
            let osc = curve.oscillatory();
            let same = |l: &String, o: bool| *l == label && o == osc;
            if keys.iter().filter(|(l, o, _)| same(l, *o)).count() > 1 {
                let k = keys
                    .iter()
                    .filter(|(l, o, g)| same(l, *o) && *g < f)
                    .count()
                    + 1;
                curve.label = format!("{label} {k}");
            }
            if !osc {
                curve.label.push_str(" (real)");
            }
            curve.color = i;
            curve
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// ctc critical

/// `ctc critical --json`.
#[derive(Serialize)]
struct CriticalJson<'a> {
    model: &'a str,
    speed_param: &'a str,
    range: [f64; 2],
    crossings: &'a [Crossing],
    /// The first destabilising crossing, or null.
    critical: Option<&'a Crossing>,
    stable_at_min: bool,
    stable_at_max: bool,
}

/// `ctc critical`.
pub fn critical(args: &CriticalArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let (lo, hi) = resolve_range(&setup, args.range.as_deref())?;
    let settings = CriticalSettings {
        speed_min: lo,
        speed_max: hi,
        ..CriticalSettings::default()
    };
    let crit = linear::critical_speeds(setup.model, setup.params.values(), &settings)?;
    if args.json {
        return print_json(&CriticalJson {
            model: setup.name,
            speed_param: setup.speed,
            range: [lo, hi],
            crossings: &crit.crossings,
            critical: crit.first(),
            stable_at_min: crit.stable_at_min,
            stable_at_max: crit.stable_at_max,
        });
    }
    print(&format!(
        "model `{}`, speed parameter `{}`, searched {} to {} m/s ({} to {} km/h)\n\n{}",
        setup.name,
        setup.speed,
        short(lo),
        short(hi),
        fixed(kmh(lo), 1),
        fixed(kmh(hi), 1),
        critical_text(&crit)
    ))
}

fn resolve_range(setup: &Setup, spec: Option<&str>) -> Result<(f64, f64), CliError> {
    let (lo, hi) = match spec {
        Some(s) => parse_range("--range", s)?,
        None => DEFAULT_RANGE,
    };
    let spec = spec.map_or_else(|| format!("{lo}:{hi}"), str::to_owned);
    setup.check_values(setup.speed, &[lo, hi], "--range", &spec)?;
    Ok((lo, hi))
}

fn critical_text(crit: &CriticalSpeeds) -> String {
    let mut s = String::new();
    if crit.crossings.is_empty() {
        s.push_str(&format!(
            "No stability change in the range: the system is {} throughout.\n",
            if crit.stable_at_min {
                "stable"
            } else {
                "unstable"
            }
        ));
        return s;
    }
    s.push_str("Stability changes (max Re λ crosses 0):\n");
    let mut t = Table::new(&[
        "speed [m/s]",
        "[km/h]",
        "kind",
        "direction",
        "f [Hz]",
        "mode",
    ]);
    for c in &crit.crossings {
        t.row(vec![
            fixed(c.speed, 3),
            fixed(c.speed_kmh, 2),
            kind_str(c.kind).to_owned(),
            direction_str(c.direction).to_owned(),
            fixed(c.frequency_hz, 4),
            c.label.clone(),
        ]);
    }
    s.push_str(&t.render());
    match crit.first() {
        Some(c) => s.push_str(&format!(
            "Critical speed: {} m/s = {} km/h ({}, {} Hz, {} mode)\n",
            fixed(c.speed, 3),
            fixed(c.speed_kmh, 2),
            kind_str(c.kind),
            fixed(c.frequency_hz, 3),
            c.label
        )),
        None => s.push_str("No destabilising crossing in the range.\n"),
    }
    s
}

fn crossings_csv(crossings: &[Crossing]) -> CsvTable {
    let mut t = CsvTable::new([
        "speed",
        "speed_kmh",
        "kind",
        "direction",
        "frequency_hz",
        "re",
        "im",
        "label",
    ]);
    for c in crossings {
        t.push(vec![
            c.speed.into(),
            c.speed_kmh.into(),
            kind_str(c.kind).into(),
            direction_str(c.direction).into(),
            c.frequency_hz.into(),
            c.eigenvalue[0].into(),
            c.eigenvalue[1].into(),
            c.label.as_str().into(),
        ]);
    }
    t
}

fn kind_str(k: CrossingKind) -> &'static str {
    match k {
        CrossingKind::Oscillatory => "oscillatory",
        CrossingKind::Divergent => "divergent",
    }
}

fn direction_str(d: Direction) -> &'static str {
    match d {
        Direction::Destabilising => "destabilising",
        Direction::Restabilising => "restabilising",
    }
}

// ---------------------------------------------------------------------------------------------
// ctc sweep

/// `ctc sweep --json`.
#[derive(Serialize)]
struct SweepJson<'a> {
    model: &'a str,
    speed_param: &'a str,
    param: &'a str,
    range: [f64; 2],
    points: &'a [linear::SweepPoint],
}

/// `ctc sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let param = setup.param_name(&args.param, "--param")?;
    if param == setup.speed {
        return Err(CliError::Usage(format!(
            "--param {param}: that is the speed parameter; a sweep gives the critical speed against another parameter (for quantities against speed use `ctc analyze --speeds`)"
        )));
    }
    let grid = Grid::parse("--values", &args.values)?;
    if grid.n > MAX_SWEEP_VALUES {
        return Err(CliError::Usage(format!(
            "--values `{}`: {} values, more than the {MAX_SWEEP_VALUES} a sweep may have (each is a critical-speed search); use a smaller N",
            args.values, grid.n
        )));
    }
    let values = grid.values();
    setup.check_values(param, &values, "--values", &args.values)?;
    let (lo, hi) = resolve_range(&setup, args.range.as_deref())?;
    let out = open_out(&args.out)?;
    let settings = CriticalSettings {
        speed_min: lo,
        speed_max: hi,
        ..CriticalSettings::default()
    };
    let sw = linear::critical_speed_sweep_with(
        setup.model,
        setup.params.values(),
        param,
        &values,
        &settings,
        Progress::Bar,
    )?;
    let report = SweepJson {
        model: setup.name,
        speed_param: setup.speed,
        param,
        range: [lo, hi],
        points: &sw.points,
    };
    let written = match out {
        Some(mut out) => {
            write_sweep(&mut out, &setup, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let mut s = format!(
        "model `{}`: critical speed against `{param}`, speeds searched {} to {} m/s\n\n",
        setup.name,
        short(lo),
        short(hi)
    );
    let mut t = Table::new(&[
        &setup.axis_label(param),
        "critical [m/s]",
        "[km/h]",
        "kind",
        "f [Hz]",
        "oscillatory [m/s]",
        "divergent [m/s]",
        "at lowest speed",
    ]);
    let opt = |c: &Option<Crossing>| c.as_ref().map_or("-".to_owned(), |c| fixed(c.speed, 3));
    for pt in &sw.points {
        t.row(vec![
            short(pt.value),
            opt(&pt.critical),
            pt.critical
                .as_ref()
                .map_or("-".into(), |c| fixed(c.speed_kmh, 2)),
            pt.critical
                .as_ref()
                .map_or("-".into(), |c| kind_str(c.kind).into()),
            pt.critical
                .as_ref()
                .map_or("-".into(), |c| fixed(c.frequency_hz, 3)),
            opt(&pt.oscillatory),
            opt(&pt.divergent),
            if pt.stable_at_min {
                "stable"
            } else {
                "unstable"
            }
            .to_owned(),
        ]);
    }
    s.push_str(&t.render());
    s.push_str(&written_text(written.as_deref()));
    print(&s)
}

fn write_sweep(out: &mut OutDir, setup: &Setup, r: &SweepJson) -> Result<(), CliError> {
    out.write_json("sweep.json", r)?;
    out.write("params.toml", setup.params.to_toml().as_bytes())?;
    let mut t = CsvTable::new([
        r.param,
        "critical_speed",
        "critical_speed_kmh",
        "kind",
        "frequency_hz",
        "oscillatory_speed",
        "divergent_speed",
        "stable_at_min",
    ]);
    let speed = |c: &Option<Crossing>| Cell::Num(c.as_ref().map_or(f64::NAN, |c| c.speed));
    for pt in r.points {
        t.push(vec![
            pt.value.into(),
            speed(&pt.critical),
            Cell::Num(pt.critical.as_ref().map_or(f64::NAN, |c| c.speed_kmh)),
            pt.critical.as_ref().map_or("", |c| kind_str(c.kind)).into(),
            Cell::Num(pt.critical.as_ref().map_or(f64::NAN, |c| c.frequency_hz)),
            speed(&pt.oscillatory),
            speed(&pt.divergent),
            pt.stable_at_min.to_string().into(),
        ]);
    }
    out.write_csv("sweep.csv", &t)?;
    let curve = |label: &str, f: &dyn Fn(&linear::SweepPoint) -> &Option<Crossing>| {
        Curve::new(
            label,
            r.points
                .iter()
                .map(|pt| (pt.value, f(pt).as_ref().map_or(f64::NAN, |c| c.speed)))
                .collect(),
        )
    };
    let chart = LineChart {
        title: format!("Critical speed vs {} — {}", r.param, setup.name),
        x_label: setup.axis_label(r.param),
        y_label: "critical speed [m/s]".into(),
        // Only the kinds that occur, so the legend lists nothing absent.
        curves: {
            let all = [
                curve("oscillatory (snaking)", &|p| &p.oscillatory).with_color(0),
                curve("divergent", &|p| &p.divergent).with_color(1),
            ];
            let some: Vec<Curve> = all
                .iter()
                .filter(|c| c.points.iter().any(|p| p.1.is_finite()))
                .cloned()
                .collect();
            if some.is_empty() { all.to_vec() } else { some }
        },
        right_axis: Some(Secondary {
            label: "critical speed [km/h]".into(),
            factor: KMH_PER_MS,
        }),
        markers: true,
        ..LineChart::default()
    };
    plot::line_chart(&out.path("critical_speed.svg")?, &chart)?;
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// ctc map

/// One map in `ctc map --json`: the base parameters or a variant.
#[derive(Serialize)]
struct MapVariant {
    label: String,
    overrides: Vec<String>,
    regions: Vec<Vec<Region>>,
    max_real: Vec<Vec<f64>>,
}

/// `ctc map --json`.
#[derive(Serialize)]
struct MapJson<'a> {
    model: &'a str,
    speed_param: &'a str,
    x: &'a linear::Axis,
    y: &'a linear::Axis,
    /// `regions[iy][ix]` of the base parameters.
    regions: &'a [Vec<Region>],
    max_real: &'a [Vec<f64>],
    variants: &'a [MapVariant],
}

/// `ctc map`.
pub fn map(args: &MapArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let axis = |flag: &str, spec: &str| -> Result<linear::Axis, CliError> {
        let (name, grid) = parse_axis(flag, spec)?;
        let name = setup.param_name(&name, flag)?;
        let values = grid.values();
        setup.check_values(name, &values, flag, spec)?;
        Ok(linear::Axis::new(name, values))
    };
    let (x, y) = (axis("--x", &args.x)?, axis("--y", &args.y)?);
    let maps = 1 + args.variant.len();
    let cells = x.values.len().saturating_mul(y.values.len());
    let total = cells.saturating_mul(maps);
    if total > MAX_MAP_CELLS {
        let count = if maps > 1 {
            format!("{cells} cells × {maps} maps (the base and each --variant) = {total} cells")
        } else {
            format!("{cells} cells")
        };
        return Err(CliError::Usage(format!(
            "--x {} × --y {}: {count}, more than the {MAX_MAP_CELLS} a map may have; use fewer values in --x or --y",
            args.x, args.y
        )));
    }
    if x.param == y.param {
        return Err(CliError::Usage(format!(
            "--x and --y both vary `{}`; choose two different parameters",
            x.param
        )));
    }
    let mut variants = Vec::new();
    for spec in &args.variant {
        let overrides = parse_variant(spec)?;
        let mut p = setup.params.clone();
        for o in &overrides {
            p.apply_override(o)
                .map_err(|e| CliError::Usage(format!("--variant {spec}: {e}")))?;
        }
        p.validate()
            .map_err(|e| CliError::Usage(format!("--variant {spec}: {e}")))?;
        let probe = Setup {
            params: p,
            ..setup.clone()
        };
        probe.check_values(&x.param, &x.values, "--x", &args.x)?;
        probe.check_values(&y.param, &y.values, "--y", &args.y)?;
        variants.push((spec.clone(), overrides, probe.params));
    }
    let out = open_out(&args.out)?;
    let settings = linear::MapSettings::default();
    let base = linear::stability_map_with(
        setup.model,
        setup.params.values(),
        &x,
        &y,
        &settings,
        Progress::Bar,
    )?;
    let mut maps = Vec::new();
    for (label, overrides, p) in variants {
        let m =
            linear::stability_map_with(setup.model, p.values(), &x, &y, &settings, Progress::Bar)?;
        maps.push(MapVariant {
            label,
            overrides,
            regions: m.regions,
            max_real: m.max_real,
        });
    }
    let report = MapJson {
        model: setup.name,
        speed_param: setup.speed,
        x: &base.x,
        y: &base.y,
        regions: &base.regions,
        max_real: &base.max_real,
        variants: &maps,
    };
    let written = match out {
        Some(mut out) => {
            write_map(&mut out, &setup, &base, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let mut s = format!(
        "model `{}`: stability map over {} ({} values) × {} ({} values)\n\n",
        setup.name,
        setup.axis_label(&x.param),
        x.values.len(),
        setup.axis_label(&y.param),
        y.values.len()
    );
    s.push_str(&region_summary("base parameters", &base.regions));
    for v in &maps {
        s.push_str(&region_summary(&format!("variant {}", v.label), &v.regions));
    }
    if x.values.len() <= 100 && y.values.len() <= 60 {
        s.push_str(&format!(
            "\nBase map ('.' stable, 'o' oscillatory, 'd' divergent, 'x' both); {} up, {} right:\n",
            y.param, x.param
        ));
        for row in base.regions.iter().rev() {
            s.push_str("  ");
            s.extend(row.iter().map(|r| match r {
                Region::Stable => '.',
                Region::Oscillatory => 'o',
                Region::Divergent => 'd',
                Region::OscillatoryDivergent => 'x',
            }));
            s.push('\n');
        }
    }
    s.push_str(&written_text(written.as_deref()));
    print(&s)
}

fn region_summary(what: &str, regions: &[Vec<Region>]) -> String {
    let total = regions.iter().map(Vec::len).sum::<usize>().max(1) as f64;
    let count = |f: fn(&Region) -> bool| {
        100.0 * regions.iter().flatten().filter(|r| f(r)).count() as f64 / total
    };
    format!(
        "  {what}: stable {:.1} %, oscillatory {:.1} %, divergent {:.1} %, both {:.1} %\n",
        count(|r| *r == Region::Stable),
        count(|r| *r == Region::Oscillatory),
        count(|r| *r == Region::Divergent),
        count(|r| *r == Region::OscillatoryDivergent)
    )
}

fn write_map(
    out: &mut OutDir,
    setup: &Setup,
    base: &StabilityMap,
    r: &MapJson,
) -> Result<(), CliError> {
    out.write_json("map.json", r)?;
    out.write("params.toml", setup.params.to_toml().as_bytes())?;
    let mut t = CsvTable::new([
        "variant",
        base.x.param.as_str(),
        base.y.param.as_str(),
        "region",
        "max_real",
    ]);
    let all = std::iter::once(("base", &base.regions, &base.max_real)).chain(
        r.variants
            .iter()
            .map(|v| (v.label.as_str(), &v.regions, &v.max_real)),
    );
    let mut grids = Vec::new();
    for (label, regions, max_real) in all {
        for (iy, yv) in base.y.values.iter().enumerate() {
            for (ix, xv) in base.x.values.iter().enumerate() {
                t.push(vec![
                    label.into(),
                    (*xv).into(),
                    (*yv).into(),
                    region_str(regions[iy][ix]).into(),
                    max_real[iy][ix].into(),
                ]);
            }
        }
        grids.push(MapGrid {
            label: if label == "base" {
                "base parameters".into()
            } else {
                label.to_owned()
            },
            xs: base.x.values.clone(),
            ys: base.y.values.clone(),
            zones: regions
                .iter()
                .map(|row| row.iter().map(|z| zone(*z)).collect())
                .collect(),
            max_real: max_real.clone(),
        });
    }
    out.write_csv("map.csv", &t)?;
    plot::stability_map(
        &out.path("stability_map.svg")?,
        &format!("Stability map — {}", setup.name),
        &setup.axis_label(&base.x.param),
        &setup.axis_label(&base.y.param),
        &grids,
    )?;
    Ok(())
}

fn region_str(r: Region) -> &'static str {
    match r {
        Region::Stable => "stable",
        Region::Oscillatory => "oscillatory",
        Region::Divergent => "divergent",
        Region::OscillatoryDivergent => "oscillatory_divergent",
    }
}

fn zone(r: Region) -> Zone {
    match r {
        Region::Stable => Zone::Stable,
        Region::Oscillatory => Zone::Oscillatory,
        Region::Divergent => Zone::Divergent,
        Region::OscillatoryDivergent => Zone::Both,
    }
}

// ---------------------------------------------------------------------------------------------
// shared

/// `count` indices spread evenly over `0..len` (first and last included), without repeats.
fn sample_indices(len: usize, count: usize) -> impl Iterator<Item = usize> {
    let mut v: Vec<usize> = if len <= count {
        (0..len).collect()
    } else {
        (0..count)
            .map(|k| (k * (len - 1) + (count - 1) / 2) / (count - 1))
            .collect()
    };
    v.dedup();
    v.into_iter()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_indices_cover_both_ends() {
        assert_eq!(
            sample_indices(251, 5).collect::<Vec<_>>(),
            vec![0, 63, 125, 188, 250]
        );
        assert_eq!(sample_indices(3, 5).collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(sample_indices(0, 5).count(), 0);
    }
}
