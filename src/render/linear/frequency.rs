//! The text summary and the `--out` files of `ctc frequency`: `frequency.json`, `params.toml`,
//! `frequency.csv` (a row per speed and frequency), the Bode plots (`bode_magnitude.svg`,
//! `bode_phase.svg`: one curve per speed against log₁₀ f) and, with the rearward
//! amplification, `rearward_amplification.csv` and `rearward_amplification.svg` (the peak
//! against speed).

use super::*;
use crate::linear::frequency::StaticGainStatus;
use crate::report::FrequencyReport;

/// The status of a static gain in words.
fn status_str(s: StaticGainStatus) -> &'static str {
    match s {
        StaticGainStatus::Steady => "steady state",
        StaticGainStatus::Unstable => "unstable: no steady state",
        StaticGainStatus::NeutralMode => "neutral mode: J is singular, no static gain",
    }
}

/// The summary of `ctc frequency`: per speed the static gain, the peak magnitude and its
/// frequency; then the rearward amplification's peak per speed.
pub fn frequency_text(r: &FrequencyReport) -> String {
    let mut s = format!(
        "model `{}`: frequency response of output `{}` to input `{}`\n\n",
        r.model, r.output, r.input
    );
    let mut t = Table::new(&[
        "speed [m/s]",
        "[km/h]",
        "static gain",
        "peak |H|",
        "at [Hz]",
        "note",
    ]);
    for p in &r.points {
        let (at, peak) =
            p.magnitude
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (i, m)| if m > b.1 { (i, m) } else { b },
                );
        t.row(vec![
            fixed(p.speed, 2),
            fixed(p.speed_kmh, 1),
            p.static_gain.map_or_else(|| "—".to_owned(), |g| sig(g, 5)),
            sig(peak, 5),
            sig(p.freqs_hz[at], 4),
            status_str(p.static_gain_status).to_owned(),
        ]);
    }
    s.push_str(&t.render());
    if let Some(ra) = &r.rearward_amplification {
        s.push_str("\nRearward amplification |H_ay2 / H_ay1| (ISO 14791, frequency domain):\n");
        let mut t = Table::new(&["speed [m/s]", "[km/h]", "peak RA", "at [Hz]"]);
        for a in ra {
            t.row(vec![
                fixed(a.speed, 2),
                fixed(a.speed_kmh, 1),
                sig(a.peak, 5),
                sig(a.peak_hz, 4),
            ]);
        }
        s.push_str(&t.render());
    }
    s
}

/// The files of `ctc frequency --out` (see the [module docs](self)).
pub fn write_frequency(
    out: &mut OutDir,
    params_toml: &str,
    r: &FrequencyReport,
) -> Result<(), RenderError> {
    out.write_json("frequency.json", r)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let mut t = CsvTable::new(["speed", "freq_hz", "magnitude", "magnitude_db", "phase_deg"]);
    for p in &r.points {
        for (k, &f) in p.freqs_hz.iter().enumerate() {
            t.push(vec![
                p.speed.into(),
                f.into(),
                p.magnitude[k].into(),
                p.magnitude_db[k].into(),
                p.phase_deg[k].into(),
            ]);
        }
    }
    out.write_csv("frequency.csv", &t)?;
    let bode = |values: &dyn Fn(&linear::frequency::BodePoint) -> &[f64]| -> Vec<Curve> {
        r.points
            .iter()
            .map(|p| {
                let pts = p
                    .freqs_hz
                    .iter()
                    .zip(values(p))
                    .map(|(f, v)| (f.log10(), *v))
                    .collect();
                Curve::new(format!("{} km/h", fixed(p.speed_kmh, 1)), pts)
            })
            .collect()
    };
    let x_label = "log₁₀ (frequency [Hz])";
    let title = |what: &str| format!("{what} of {} / {} — {}", r.output, r.input, r.model);
    plot::line_chart(
        &out.path("bode_magnitude.svg")?,
        &LineChart {
            title: title("Bode magnitude"),
            x_label: x_label.into(),
            y_label: "20 log₁₀ |H| [dB]".into(),
            curves: bode(&|p| &p.magnitude_db),
            ..LineChart::default()
        },
    )?;
    plot::line_chart(
        &out.path("bode_phase.svg")?,
        &LineChart {
            title: title("Bode phase"),
            x_label: x_label.into(),
            y_label: "phase [deg]".into(),
            curves: bode(&|p| &p.phase_deg),
            ..LineChart::default()
        },
    )?;
    if let Some(ra) = &r.rearward_amplification {
        let mut t = CsvTable::new(["speed", "speed_kmh", "peak", "peak_hz"]);
        for a in ra {
            t.push(vec![
                a.speed.into(),
                a.speed_kmh.into(),
                a.peak.into(),
                a.peak_hz.into(),
            ]);
        }
        out.write_csv("rearward_amplification.csv", &t)?;
        let mut chart = LineChart::vs_speed(
            format!("Rearward amplification peak |a_y2 / a_y1| — {}", r.model),
            "peak RA [-]",
        );
        chart.curves = vec![Curve::new(
            "peak of |H_ay2 / H_ay1|",
            ra.iter().map(|a| (a.speed, a.peak)).collect(),
        )];
        chart.markers = ra.len() < 30;
        plot::line_chart(&out.path("rearward_amplification.svg")?, &chart)?;
    }
    Ok(())
}
