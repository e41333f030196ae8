//! The text summaries and the `--out` files (JSON, CSV, SVG) of the linear-stability reports:
//! `analyze`, `critical`, `sensitivity`, `sweep`, `map`.

mod frequency;
mod sensitivity;

use ctc_runtime::Model;

use super::output::{Cell, CsvTable, OutDir};
use super::plot::{self, Curve, LineChart, LocusBranch, MapGrid, Secondary, VLine, Zone};
use super::text::{Table, fixed, short, sig};
use super::{RenderError, axis_label};
use crate::core::{KMH_PER_MS, kmh};
use crate::linear::{self, Crossing, CrossingKind, Direction, Region};
use crate::report::{
    self, AnalyzeReport, CriticalReport, Grid, MapReport, ModeCurve, SweepReport, sample_indices,
};

pub use frequency::*;
pub use sensitivity::*;

/// The summary of `ctc analyze` over the speeds `grid`: the crossings, the modes at five
/// speeds, the Routh–Hurwitz verdict.
pub fn analyze_text(r: &AnalyzeReport, grid: &Grid) -> String {
    let mut s = format!(
        "model `{}`, speed parameter `{}`: {} speeds from {} to {} m/s ({} to {} km/h)\n\n",
        r.model,
        r.speed_param,
        grid.n,
        short(grid.lo),
        short(grid.hi),
        fixed(kmh(grid.lo), 1),
        fixed(kmh(grid.hi), 1)
    );
    s.push_str(&critical_text(
        &r.crossings,
        r.critical.as_ref(),
        r.stable_at_min,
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
    for i in sample_indices(r.points.len(), 5) {
        let pt = &r.points[i];
        for m in &pt.modes {
            t.row(vec![
                fixed(pt.speed, 2),
                fixed(pt.speed_kmh, 1),
                m.label.to_string(),
                fixed(m.re, 4),
                fixed(m.im, 4),
                fixed(m.frequency_hz, 4),
                m.damping_ratio
                    .map_or_else(|| "neutral".to_owned(), |z| fixed(z, 4)),
            ]);
        }
    }
    s.push_str(&t.render());
    let hurwitz = &r.hurwitz;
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
    s
}

/// The summary of `ctc critical`.
pub fn critical_summary(r: &CriticalReport) -> String {
    let [lo, hi] = r.range;
    format!(
        "model `{}`, speed parameter `{}`, searched {} to {} m/s ({} to {} km/h)\n\n{}",
        r.model,
        r.speed_param,
        short(lo),
        short(hi),
        fixed(kmh(lo), 1),
        fixed(kmh(hi), 1),
        critical_text(&r.crossings, r.critical.as_ref(), r.stable_at_min)
    )
}

/// The summary of `ctc sweep`: a row per value.
pub fn sweep_text(model: &dyn Model, r: &SweepReport) -> String {
    let [lo, hi] = r.range;
    let param = r.param.as_str();
    let mut s = format!(
        "model `{}`: critical speed against `{param}`, speeds searched {} to {} m/s\n\n",
        r.model,
        short(lo),
        short(hi)
    );
    let mut t = Table::new(&[
        &axis_label(model, param),
        "critical [m/s]",
        "[km/h]",
        "kind",
        "f [Hz]",
        "oscillatory [m/s]",
        "divergent [m/s]",
        "at lowest speed",
    ]);
    let opt = |c: &Option<Crossing>| c.as_ref().map_or("-".to_owned(), |c| fixed(c.speed, 3));
    for pt in &r.points {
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
    s
}

/// The summary of `ctc map`: the shares of each region, and the base map as characters when it
/// is small enough.
pub fn map_text(model: &dyn Model, r: &MapReport) -> String {
    let (x, y) = (&r.x, &r.y);
    let mut s = format!(
        "model `{}`: stability map over {} ({} values) × {} ({} values)\n\n",
        r.model,
        axis_label(model, &x.param),
        x.values.len(),
        axis_label(model, &y.param),
        y.values.len()
    );
    s.push_str(&region_summary("base parameters", &r.regions));
    for v in &r.variants {
        s.push_str(&region_summary(&format!("variant {}", v.label), &v.regions));
    }
    if x.values.len() <= 100 && y.values.len() <= 60 {
        s.push_str(&format!(
            "\nBase map ('.' stable, 'o' oscillatory, 'd' divergent, 'x' both); {} up, {} right:\n",
            y.param, x.param
        ));
        for row in r.regions.iter().rev() {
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
    s
}

/// The crossings as a table and the critical speed (the first destabilising crossing).
pub fn critical_text(
    crossings: &[Crossing],
    first: Option<&Crossing>,
    stable_at_min: bool,
) -> String {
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

/// The files of `ctc analyze --out`: `analysis.json`, `params.toml`, the eigenvalue, mode and
/// crossing tables (CSV) and the damping-ratio, real-part, frequency and root-locus figures.
pub fn write_analysis(
    out: &mut OutDir,
    model: &dyn Model,
    params_toml: &str,
    r: &AnalyzeReport,
) -> Result<(), RenderError> {
    out.write_json("analysis.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let n = model.info().n();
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
    let title = |what: &str| format!("{what} vs speed — {}", r.model);
    let chart =
        |what: &str, y: &str, f: &dyn Fn(&ModeCurve) -> Option<Curve>, zero: bool| LineChart {
            curves: curves.iter().filter_map(f).collect(),
            vlines: vlines.clone(),
            zero_line: zero,
            ..LineChart::vs_speed(title(what), y)
        };
    // Damping ratio and frequency for the oscillatory modes (a real mode's ζ is ±1), neutral
    // ones (no damping ratio) left out.
    let damping = chart(
        "Damping ratio",
        "damping ratio ζ [-]",
        &|m| {
            m.oscillatory()
                .then(|| mode_curve(m, |s| s.damping_ratio.filter(|_| s.im > 0.0)))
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

/// The files of `ctc sweep --out`: `sweep.json`, `params.toml`, `sweep.csv` and the figure of
/// the critical speeds against the parameter.
pub fn write_sweep(
    out: &mut OutDir,
    model: &dyn Model,
    params_toml: &str,
    r: &SweepReport,
) -> Result<(), RenderError> {
    out.write_json("sweep.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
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
        title: format!("Critical speed vs {} — {}", r.param, r.model),
        x_label: axis_label(model, &r.param),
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

/// The files of `ctc map --out`: `map.json`, `params.toml`, `map.csv` (every cell of every
/// map) and the stability-map figure.
pub fn write_map(
    out: &mut OutDir,
    model: &dyn Model,
    params_toml: &str,
    r: &MapReport,
) -> Result<(), RenderError> {
    let base = r;
    out.write_json("map.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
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
        &format!("Stability map — {}", r.model),
        &axis_label(model, &base.x.param),
        &axis_label(model, &base.y.param),
        &grids,
    )?;
    Ok(())
}

/// The chart curve of mode `m`'s quantity `f`, in the mode's colour.
fn mode_curve(m: &ModeCurve, f: impl Fn(&linear::ModeSummary) -> Option<f64>) -> Curve {
    Curve::new(m.label.clone(), m.values(f)).with_color(m.color)
}

/// The crossings as a CSV table (`critical.csv`).
pub fn crossings_csv(crossings: &[Crossing]) -> CsvTable {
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

/// `"oscillatory"` or `"divergent"`, as in the JSON.
pub fn kind_str(k: CrossingKind) -> &'static str {
    match k {
        CrossingKind::Oscillatory => "oscillatory",
        CrossingKind::Divergent => "divergent",
    }
}

/// `"destabilising"` or `"restabilising"`, as in the JSON.
pub fn direction_str(d: Direction) -> &'static str {
    match d {
        Direction::Destabilising => "destabilising",
        Direction::Restabilising => "restabilising",
    }
}

/// One line: the shares of the map's cells in each region.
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

/// A region as in the JSON (`"oscillatory_divergent"`).
pub fn region_str(r: Region) -> &'static str {
    match r {
        Region::Stable => "stable",
        Region::Oscillatory => "oscillatory",
        Region::Divergent => "divergent",
        Region::OscillatoryDivergent => "oscillatory_divergent",
    }
}

/// The figure's zone of a region.
fn zone(r: Region) -> Zone {
    match r {
        Region::Stable => Zone::Stable,
        Region::Oscillatory => Zone::Oscillatory,
        Region::Divergent => Zone::Divergent,
        Region::OscillatoryDivergent => Zone::Both,
    }
}
