//! The text summary and the `--out` files (JSON, CSV, SVG) of `ctc hopf-curve`.

use super::RenderError;
use super::output::{Cell, CsvTable, OutDir};
use super::plot::{Criticality, HopfCurveChart, hopf_curve_chart};
use super::text::{Table, fixed, short};
use crate::core::kmh;
use crate::nonlinear::{CurveKind, SafeBound};
use crate::report::HopfCurveReport;

/// The word for a point's kind.
fn kind_word(k: CurveKind) -> &'static str {
    match k {
        CurveKind::Subcritical => "subcritical",
        CurveKind::Supercritical => "supercritical",
        CurveKind::Degenerate => "degenerate",
        CurveKind::Divergent => "divergent",
        CurveKind::None => "none",
    }
}

/// The word for what bounds a safe speed.
fn bound_word(b: SafeBound) -> &'static str {
    match b {
        SafeBound::Fold => "fold",
        SafeBound::Hopf => "hopf",
        SafeBound::NotReached => "not_reached",
    }
}

/// `x` with `digits` decimals, `-` for none.
fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "-".into(), |v| fixed(v, digits))
}

/// The summary of `ctc hopf-curve`: the curve as a table, the Bautin points, the folds, the
/// safe speeds with the band's amplitudes.
pub fn hopf_curve_text(r: &HopfCurveReport) -> String {
    let c = &r.curve;
    let mut s = format!("model `{}`: Hopf curve along `{}`\n", r.model, c.param);
    let mut t = Table::new(&[
        "value",
        "speed [m/s]",
        "[km/h]",
        "freq [Hz]",
        "l1",
        "type",
        "safe speed [m/s]",
        "bound",
        "amplitude there",
    ]);
    for pt in &c.points {
        let safe = c.safe_speed.iter().find(|x| x.value == pt.value);
        t.row(vec![
            short(pt.value),
            opt(pt.speed, 4),
            opt(pt.speed.map(kmh), 2),
            opt(pt.frequency_hz, 4),
            pt.first_lyapunov_coefficient
                .map_or_else(|| "-".into(), |l| format!("{l:.3e}")),
            kind_word(pt.kind).into(),
            opt(safe.map(|x| x.speed), 5),
            safe.map_or("-", |x| bound_word(x.bound)).into(),
            safe.map_or_else(|| "-".into(), |x| format!("{:.4e}", x.amplitude)),
        ]);
    }
    s.push_str(&t.render());
    for b in &c.bautin {
        s.push_str(&format!(
            "Bautin point (l1 = 0) at {} = {:.8}, speed {} m/s, l2 sign {}: {}\n",
            c.param,
            b.value,
            fixed(b.speed, 4),
            b.l2_sign.map_or("undecided".into(), |x| x.to_string()),
            b.criterion
        ));
    }
    for f in &c.folds {
        s.push_str(&format!(
            "Fold of the Hopf curve at {} = {:.8}, speed {} m/s ({} -> {} crossings)\n",
            c.param,
            f.value,
            fixed(f.speed, 4),
            f.crossings[0],
            f.crossings[1]
        ));
    }
    for x in c.safe_speed.iter().filter(|x| !x.band.is_empty()) {
        let band: Vec<String> = x
            .band
            .iter()
            .map(|[v, a]| format!("{} m/s: {:.4}", fixed(*v, 5), a))
            .collect();
        s.push_str(&format!(
            "{} = {}: unstable cycle amplitude in the band {}\n",
            c.param,
            short(x.value),
            band.join(", ")
        ));
    }
    s
}

/// The files of `ctc hopf-curve --out`: `hopf_curve.json`, `params.toml`, `hopf_curve.csv`
/// (one row per value, with its safe speed) and `hopf_curve.svg`.
pub fn write_hopf_curve(
    out: &mut OutDir,
    params_toml: &str,
    r: &HopfCurveReport,
) -> Result<(), RenderError> {
    let c = &r.curve;
    out.write_json("hopf_curve.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let mut t = CsvTable::new([
        "value",
        "speed",
        "frequency_hz",
        "first_lyapunov_coefficient",
        "type",
        "safe_speed",
        "bound",
        "fold_amplitude",
    ]);
    let num = |x: Option<f64>| Cell::from(x.unwrap_or(f64::NAN));
    for pt in &c.points {
        let safe = c.safe_speed.iter().find(|x| x.value == pt.value);
        t.push(vec![
            pt.value.into(),
            num(pt.speed),
            num(pt.frequency_hz),
            num(pt.first_lyapunov_coefficient),
            Cell::from(kind_word(pt.kind)),
            num(safe.map(|x| x.speed)),
            Cell::from(safe.map_or("", |x| bound_word(x.bound))),
            num(safe.map(|x| x.amplitude)),
        ]);
    }
    out.write_csv("hopf_curve.csv", &t)?;
    hopf_curve_chart(&out.path("hopf_curve.svg")?, &chart(r))?;
    Ok(())
}

/// The figure's data: runs of equal criticality (each run joined to the next at the Bautin
/// point between them), the safe speeds, the band, the Bautin points.
pub fn chart(r: &HopfCurveReport) -> HopfCurveChart {
    let c = &r.curve;
    let mut segments: Vec<(Vec<(f64, f64)>, Criticality)> = Vec::new();
    for pt in &c.points {
        let kind = match pt.kind {
            CurveKind::Subcritical => Criticality::Subcritical,
            CurveKind::Supercritical => Criticality::Supercritical,
            CurveKind::Degenerate => Criticality::Degenerate,
            CurveKind::Divergent | CurveKind::None => continue,
        };
        let Some(v) = pt.speed else { continue };
        match segments.last_mut() {
            Some((pts, k)) if *k == kind => pts.push((pt.value, v)),
            last => {
                // Join at the Bautin point between the runs, if there is one.
                let start = last.and_then(|(pts, _)| {
                    let prev = *pts.last()?;
                    let b = c
                        .bautin
                        .iter()
                        .find(|b| (b.value - prev.0) * (b.value - pt.value) <= 0.0)?;
                    pts.push((b.value, b.speed));
                    Some((b.value, b.speed))
                });
                segments.push((start.into_iter().chain([(pt.value, v)]).collect(), kind));
            }
        }
    }
    HopfCurveChart {
        title: format!("{}: Hopf curve and safe speed along {}", r.model, c.param),
        x_label: c.param.clone(),
        segments,
        safe: c.safe_speed.iter().map(|x| (x.value, x.speed)).collect(),
        band: c
            .safe_speed
            .iter()
            .map(|x| (x.value, x.speed, x.hopf_speed))
            .collect(),
        bautin: c.bautin.iter().map(|b| (b.value, b.speed)).collect(),
        divergent: c
            .points
            .iter()
            .filter(|p| p.kind == CurveKind::Divergent)
            .filter_map(|p| Some((p.value, p.speed?)))
            .collect(),
        folds: c.folds.iter().map(|f| (f.value, f.speed)).collect(),
        values: c.points.iter().map(|p| p.value).collect(),
    }
}
