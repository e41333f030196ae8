//! The text summaries and the `--out` files of the sensitivity reports: `sensitivity`,
//! `sensitivity --speed` and `robust`.

use super::*;
use crate::core::kmh;
use crate::linear;
use crate::report;

/// The summary of `ctc sensitivity`: the critical speed, then a row per parameter (ranked by
/// `|elasticity|`) with `dV_c/dp` and the elasticity, and the parameters that cannot move it.
pub fn sensitivity_text(model: &dyn Model, r: &report::SensitivityReport) -> String {
    let Some(c) = &r.critical else {
        return format!(
            "model `{}`: no critical speed in the searched range, so no sensitivities\n",
            r.model
        );
    };
    let mut s = format!(
        "model `{}`: critical speed {} m/s ({} km/h), {} ({}, {} Hz)\n\n",
        r.model,
        fixed(c.speed, 3),
        fixed(c.speed_kmh, 1),
        kind_str(c.kind),
        c.label,
        fixed(c.frequency_hz, 3)
    );
    let mut t = Table::new(&["parameter", "value", "dVc/dp [m/s per unit]", "elasticity"]);
    let mut fixed_params = Vec::new();
    for p in &r.parameters {
        match (p.dvcrit_dp, p.elasticity) {
            (Some(d), Some(e)) => t.row(vec![
                axis_label(model, &p.name),
                sig(p.value, 6),
                sig(d, 4),
                sig(e, 4),
            ]),
            _ => fixed_params.push(p),
        }
    }
    s.push_str(&t.render());
    s.push_str(
        "\nelasticity: the change of the critical speed in % per 1 % change of the parameter\n",
    );
    for p in fixed_params {
        s.push_str(&format!(
            "{}: not moved ({})\n",
            p.name,
            p.reason.as_deref().unwrap_or("")
        ));
    }
    s
}

/// The most bars of the tornado chart (the largest elasticities; the CSV and JSON have all).
pub const TORNADO_BARS: usize = 20;

/// The files of `ctc sensitivity --out`: `sensitivity.json`, `params.toml`, `sensitivity.csv`
/// (a row per parameter, ranked) and the tornado chart of the [`TORNADO_BARS`] largest
/// elasticities, `tornado.svg` (when there is a critical speed).
pub fn write_sensitivity(
    out: &mut OutDir,
    params_toml: &str,
    r: &report::SensitivityReport,
) -> Result<(), RenderError> {
    out.write_json("sensitivity.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let mut t = CsvTable::new(["parameter", "value", "dvcrit_dp", "elasticity", "reason"]);
    for p in &r.parameters {
        t.push(vec![
            p.name.as_str().into(),
            p.value.into(),
            Cell::Num(p.dvcrit_dp.unwrap_or(f64::NAN)),
            Cell::Num(p.elasticity.unwrap_or(f64::NAN)),
            p.reason.clone().unwrap_or_default().into(),
        ]);
    }
    out.write_csv("sensitivity.csv", &t)?;
    if let Some(c) = &r.critical {
        let bars: Vec<plot::Bar> = r
            .parameters
            .iter()
            .filter_map(|p| {
                p.elasticity.map(|e| plot::Bar {
                    label: p.name.clone(),
                    value: e,
                })
            })
            .take(TORNADO_BARS)
            .collect();
        if !bars.is_empty() {
            plot::tornado(
                &out.path("tornado.svg")?,
                &format!(
                    "Elasticity of the critical speed ({} km/h), largest {} — {}",
                    fixed(c.speed_kmh, 1),
                    bars.len(),
                    r.model
                ),
                "elasticity (p / Vc) · dVc/dp  [% per %]",
                &bars,
            )?;
        }
    }
    Ok(())
}

/// The summary of `ctc sensitivity --speed V`: per mode, its eigenvalue and the parameters with
/// the largest `|d Re λ/dp · p|` (the change of the real part per unit relative change).
pub fn mode_sensitivity_text(r: &report::ModeSensitivityReport) -> String {
    let mut s = format!(
        "model `{}` at {} m/s ({} km/h): eigenvalue derivatives dλ/dp\n",
        r.model,
        short(r.speed),
        fixed(r.speed_kmh, 1)
    );
    for m in &r.modes {
        s.push_str(&format!(
            "\n{} λ = {} {} {}j\n",
            m.label,
            sig(m.eigenvalue[0], 5),
            if m.eigenvalue[1] < 0.0 { "-" } else { "+" },
            sig(m.eigenvalue[1].abs(), 5)
        ));
        let mut ds: Vec<&report::EigenDerivative> = m.derivatives.iter().collect();
        ds.sort_by(|a, b| {
            (b.dre_dp * b.value)
                .abs()
                .total_cmp(&(a.dre_dp * a.value).abs())
        });
        let mut t = Table::new(&["parameter", "dRe/dp", "dIm/dp", "p·dRe/dp"]);
        for d in ds.iter().take(5) {
            t.row(vec![
                d.name.clone(),
                sig(d.dre_dp, 4),
                sig(d.dim_dp, 4),
                sig(d.dre_dp * d.value, 4),
            ]);
        }
        s.push_str(&t.render());
    }
    s
}

/// The files of `ctc sensitivity --speed V --out`: `mode_sensitivity.json`, `params.toml` and
/// `mode_sensitivity.csv` (a row per mode and parameter).
pub fn write_mode_sensitivity(
    out: &mut OutDir,
    params_toml: &str,
    r: &report::ModeSensitivityReport,
) -> Result<(), RenderError> {
    out.write_json("mode_sensitivity.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let mut t = CsvTable::new(["mode", "re", "im", "parameter", "value", "dre_dp", "dim_dp"]);
    for m in &r.modes {
        for d in &m.derivatives {
            t.push(vec![
                m.label.as_str().into(),
                m.eigenvalue[0].into(),
                m.eigenvalue[1].into(),
                d.name.as_str().into(),
                d.value.into(),
                d.dre_dp.into(),
                d.dim_dp.into(),
            ]);
        }
    }
    out.write_csv("mode_sensitivity.csv", &t)?;
    Ok(())
}

/// The summary of `ctc robust`.
pub fn robust_text(r: &report::RobustReport, limit_kmh: Option<f64>) -> String {
    let mut s = format!(
        "model `{}`: {} samples, {} valid, {} invalid (violate a require), {} without a critical speed in the range\n",
        r.model, r.samples, r.valid, r.invalid, r.no_crossing
    );
    match &r.critical_kmh {
        Some(c) => {
            s.push_str(&format!(
                "critical speed [km/h]: mean {}, sd {}\n  quantiles 1 % {}, 5 % {}, 50 % {}, 95 % {}, 99 % {}\n",
                fixed(c.mean, 2),
                fixed(c.sd, 2),
                fixed(c.q01, 2),
                fixed(c.q05, 2),
                fixed(c.q50, 2),
                fixed(c.q95, 2),
                fixed(c.q99, 2)
            ));
        }
        None => s.push_str("no sample has a critical speed in the range\n"),
    }
    if let (Some(l), Some(p)) = (limit_kmh, r.p_below_limit) {
        s.push_str(&format!(
            "P(critical speed < {} km/h) = {}\n",
            short(l),
            sig(p, 4)
        ));
    }
    s
}

/// The files of `ctc robust --out`: `robust.json`, `params.toml`, `samples.csv` (the values
/// drawn and the critical speed of every sample) and `histogram.svg` of the critical speeds.
pub fn write_robust(
    out: &mut OutDir,
    params_toml: &str,
    variations: &[linear::Variation],
    limit_kmh: Option<f64>,
    r: &report::RobustReport,
) -> Result<(), RenderError> {
    out.write_json("robust.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let mut header: Vec<String> = vec!["sample".into()];
    header.extend(variations.iter().map(|v| v.param.clone()));
    header.extend(["outcome".into(), "critical_speed_kmh".into()]);
    let mut t = CsvTable::new(header);
    for (i, (o, d)) in r.run.outcomes.iter().zip(&r.run.draws).enumerate() {
        let mut row: Vec<Cell> = vec![Cell::Int(i as i64)];
        row.extend(d.iter().map(|&v| Cell::Num(v)));
        let (what, v) = match o {
            linear::Outcome::Critical(v) => ("critical", kmh(*v)),
            linear::Outcome::NoCrossing => ("no_crossing", f64::NAN),
            linear::Outcome::Invalid => ("invalid", f64::NAN),
        };
        row.push(what.into());
        row.push(Cell::Num(v));
        t.push(row);
    }
    out.write_csv("samples.csv", &t)?;
    if let Some(c) = &r.critical_kmh {
        let xs = &r.values_kmh;
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let bins = ((xs.len() as f64).sqrt().ceil() as usize).clamp(5, 60);
        let width = if hi > lo {
            (hi - lo) / bins as f64
        } else {
            1.0
        };
        let edges: Vec<f64> = (0..=bins).map(|i| lo + width * i as f64).collect();
        let mut counts = vec![0usize; bins];
        for &x in xs {
            let b = (((x - lo) / width) as usize).min(bins - 1);
            counts[b] += 1;
        }
        let mut lines = vec![(c.mean, format!("mean {} km/h", fixed(c.mean, 1)))];
        if let Some(l) = limit_kmh {
            lines.push((l, format!("limit {} km/h", short(l))));
        }
        plot::histogram(
            &out.path("histogram.svg")?,
            &format!("Critical speed over {} samples — {}", xs.len(), r.model),
            "critical speed [km/h]",
            &edges,
            &counts,
            &lines,
        )?;
    }
    Ok(())
}
