//! The linear-stability commands: `ctc analyze`, `ctc critical`, `ctc sweep`, `ctc map`. Each
//! resolves its inputs, calls [`ctc::linear`], then prints a summary or JSON and, with `--out`,
//! writes CSV tables, SVG plots, the JSON and the parameters used.

use ctc::core::{KMH_PER_MS, kmh};
use ctc::linear::{self, Crossing, CrossingKind, Direction, Progress, Region};
use ctc::output::{Cell, CsvTable, OutDir};
use ctc::plot::{self, Curve, LineChart, LocusBranch, MapGrid, Secondary, VLine, Zone};
use ctc::report::{self, AnalyzeReport, MapReport, ModeCurve, SweepReport};

use super::args::{AnalyzeArgs, CriticalArgs, MapArgs, SweepArgs};
use super::hi::{Setup, parse_axis, parse_grid, parse_grid_or_single, parse_range, parse_variant};
use super::text::{Table, fixed, num, short, sig};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// The most grid cells `ctc map` evaluates, over the base map and its variants together (an
/// eigenvalue problem each; 10,000 ESTM cells take about 3 s in a debug build).
pub const MAX_MAP_CELLS: usize = 1_000_000;

/// The most values `ctc sweep --values` may have: each is a whole critical-speed search (some
/// hundred eigenvalue problems), so this is about the work of the largest map.
pub const MAX_SWEEP_VALUES: usize = 10_000;

// ---------------------------------------------------------------------------------------------
// ctc analyze

/// `ctc analyze`.
pub fn analyze(args: &AnalyzeArgs) -> Result<(), CliError> {
    let setup = Setup::resolve(&args.model)?;
    let (model, p) = (setup.model, setup.params.values());
    let (grid, spec) = match (&args.speeds, args.speed) {
        (Some(s), _) => (parse_grid_or_single("--speeds", s)?, s.clone()),
        (None, Some(v)) => {
            let spec = num(v);
            if !v.is_finite() {
                return Err(CliError::Usage(format!(
                    "--speed {spec}: give a finite speed in m/s"
                )));
            }
            (report::Grid { lo: v, hi: v, n: 1 }, spec)
        }
        (None, None) => {
            let g = report::default_speed_grid(model, p)?;
            let spec = format!("{}:{}:{}", g.lo, g.hi, g.n);
            (g, spec)
        }
    };
    setup.check_values(setup.speed, &grid.values(), "--speeds", &spec)?;
    let out = open_out(&args.out)?;

    let report = report::analyze(model, setup.name, p, &grid)?;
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
    s.push_str(&critical_text(
        &report.crossings,
        report.critical.as_ref(),
        report.stable_at_min,
    ));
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
    for i in report::sample_indices(report.points.len(), 5) {
        let pt = &report.points[i];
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
    let hurwitz = &report.hurwitz;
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

fn write_analysis(out: &mut OutDir, setup: &Setup, r: &AnalyzeReport) -> Result<(), CliError> {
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
    for pt in &r.points {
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
    out.write_csv("critical.csv", &crossings_csv(&r.crossings))?;

    let curves = report::mode_curves(&r.points);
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
                .then(|| mode_curve(m, |s| (s.im > 0.0).then_some(s.damping_ratio)))
        },
        true,
    );
    plot::line_chart(&out.path("damping_ratio.svg")?, &damping)?;
    let real = chart(
        "Real part",
        "Re λ [1/s]",
        &|m| Some(mode_curve(m, |s| Some(s.re))),
        true,
    );
    plot::line_chart(&out.path("real_part.svg")?, &real)?;
    let freq = chart(
        "Frequency",
        "damped natural frequency [Hz]",
        &|m| {
            m.oscillatory()
                .then(|| mode_curve(m, |s| (s.im > 0.0).then_some(s.frequency_hz)))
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

/// The chart curve of mode `m`'s quantity `f`, in the mode's colour.
fn mode_curve(m: &ModeCurve, f: impl Fn(&linear::ModeSummary) -> Option<f64>) -> Curve {
    Curve::new(m.label.clone(), m.values(f)).with_color(m.color)
}

// ---------------------------------------------------------------------------------------------
// ctc critical

/// `ctc critical`.
pub fn critical(args: &CriticalArgs) -> Result<(), CliError> {
    let setup = Setup::resolve(&args.model)?;
    let (lo, hi) = resolve_range(&setup, args.range.as_deref())?;
    let report = report::critical(setup.model, setup.name, setup.params.values(), (lo, hi))?;
    if args.json {
        return print_json(&report);
    }
    print(&format!(
        "model `{}`, speed parameter `{}`, searched {} to {} m/s ({} to {} km/h)\n\n{}",
        setup.name,
        setup.speed,
        short(lo),
        short(hi),
        fixed(kmh(lo), 1),
        fixed(kmh(hi), 1),
        critical_text(
            &report.crossings,
            report.critical.as_ref(),
            report.stable_at_min
        )
    ))
}

fn resolve_range(setup: &Setup, spec: Option<&str>) -> Result<(f64, f64), CliError> {
    let (lo, hi) = match spec {
        Some(s) => parse_range("--range", s)?,
        None => report::DEFAULT_RANGE,
    };
    let spec = spec.map_or_else(|| format!("{lo}:{hi}"), str::to_owned);
    setup.check_values(setup.speed, &[lo, hi], "--range", &spec)?;
    Ok((lo, hi))
}

/// The crossings as a table and the critical speed (the first destabilising crossing).
fn critical_text(crossings: &[Crossing], first: Option<&Crossing>, stable_at_min: bool) -> String {
    let mut s = String::new();
    if crossings.is_empty() {
        s.push_str(&format!(
            "No stability change in the range: the system is {} throughout.\n",
            if stable_at_min { "stable" } else { "unstable" }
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
    for c in crossings {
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
    match first {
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

/// `ctc sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let setup = Setup::resolve(&args.model)?;
    let param = setup.param_name(&args.param, "--param")?;
    if param == setup.speed {
        return Err(CliError::Usage(format!(
            "--param {param}: that is the speed parameter; a sweep gives the critical speed against another parameter (for quantities against speed use `ctc analyze --speeds`)"
        )));
    }
    let grid = parse_grid("--values", &args.values)?;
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
    let report = report::sweep(
        setup.model,
        setup.name,
        setup.params.values(),
        param,
        &values,
        (lo, hi),
        Progress::Bar,
    )?;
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
    for pt in &report.points {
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

fn write_sweep(out: &mut OutDir, setup: &Setup, r: &SweepReport) -> Result<(), CliError> {
    out.write_json("sweep.json", r)?;
    out.write("params.toml", setup.params.to_toml().as_bytes())?;
    let mut t = CsvTable::new([
        r.param.as_str(),
        "critical_speed",
        "critical_speed_kmh",
        "kind",
        "frequency_hz",
        "oscillatory_speed",
        "divergent_speed",
        "stable_at_min",
    ]);
    let speed = |c: &Option<Crossing>| Cell::Num(c.as_ref().map_or(f64::NAN, |c| c.speed));
    for pt in &r.points {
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
        x_label: setup.axis_label(&r.param),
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

/// `ctc map`.
pub fn map(args: &MapArgs) -> Result<(), CliError> {
    let setup = Setup::resolve(&args.model)?;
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
    let variants = variants
        .into_iter()
        .map(|(label, overrides, p)| (label, overrides, p.values().to_vec()))
        .collect();
    let report = report::map(
        setup.model,
        setup.name,
        setup.params.values(),
        (&x, &y),
        variants,
        Progress::Bar,
    )?;
    let written = match out {
        Some(mut out) => {
            write_map(&mut out, &setup, &report)?;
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
    s.push_str(&region_summary("base parameters", &report.regions));
    for v in &report.variants {
        s.push_str(&region_summary(&format!("variant {}", v.label), &v.regions));
    }
    if x.values.len() <= 100 && y.values.len() <= 60 {
        s.push_str(&format!(
            "\nBase map ('.' stable, 'o' oscillatory, 'd' divergent, 'x' both); {} up, {} right:\n",
            y.param, x.param
        ));
        for row in report.regions.iter().rev() {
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

fn write_map(out: &mut OutDir, setup: &Setup, r: &MapReport) -> Result<(), CliError> {
    let base = r;
    out.write_json("map.json", r)?;
    out.write("params.toml", setup.params.to_toml().as_bytes())?;
    let mut t = CsvTable::new([
        "variant",
        base.x.param.as_str(),
        base.y.param.as_str(),
        "region",
        "max_real",
    ]);
    let all = std::iter::once(("base", &r.regions, &r.max_real)).chain(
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
