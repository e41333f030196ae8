//! The text summaries and the `--out` files (JSON, CSV, SVG) of the nonlinear reports:
//! `simulate` and `cycles`.

use ctc_runtime::Model;

use super::RenderError;
use super::output::{Cell, CsvTable, OutDir};
use super::plot;
use super::text::{Table, fixed, short};
use crate::core::kmh;
use crate::nonlinear::{HopfKind, Input, Simulation};
use crate::report::{CyclesReport, SimulateReport};

/// The summary of `ctc simulate`: the run, and each state's initial, final and peak value.
pub fn simulate_text(
    model: &dyn Model,
    name: &str,
    sim: &Simulation,
    x0: &[f64],
    r: &SimulateReport,
) -> String {
    let speed = r.summary.speed.unwrap_or(f64::NAN);
    let mut s = format!(
        "model `{}` at {} = {} m/s ({} km/h), input {}, {} samples to t = {} s: {}\n\n",
        name,
        r.speed_param,
        short(speed),
        fixed(kmh(speed), 1),
        describe_input(&r.input),
        sim.len(),
        short(r.summary.t_end),
        match sim.diverged_at {
            Some(t) => format!("DIVERGED at t = {} s", fixed(t, 3)),
            None => "completed".into(),
        }
    );
    if let Some(j) = &r.jackknife {
        s.push_str(&format!(
            "JACK-KNIFE: the articulation angle `{}` passed 90 deg at t = {} s ({} = {} rad)\n\n",
            j.state,
            fixed(j.t, 3),
            j.state,
            fixed(j.angle, 4)
        ));
    }
    let mut t = Table::new(&["state", "initial", "final", "max |x|"]);
    let last = sim.state_row(sim.len() - 1);
    for (i, name) in model.info().states.iter().enumerate() {
        t.row(vec![
            name.to_string(),
            short(x0[i]),
            format!("{:.4e}", last[i]),
            format!("{:.4e}", sim.max_abs[i]),
        ]);
    }
    s.push_str(&t.render());
    s
}

/// The files of `ctc simulate --out`: `simulation.json`, `params.toml`, `trajectory.csv`, the
/// time responses of every state and output, and the phase portraits ([`plot::phase_pairs`]).
pub fn write_simulation(
    out: &mut OutDir,
    model: &dyn Model,
    params_toml: &str,
    sim: &Simulation,
    report: &SimulateReport,
) -> Result<(), RenderError> {
    out.write_json("simulation.json", report)?;
    out.write("params.toml", params_toml.as_bytes())?;
    let mut csv = Vec::new();
    sim.write_csv(&mut csv)
        .map_err(|source| super::output::OutputError::File {
            path: "trajectory.csv".into(),
            source,
        })?;
    out.write("trajectory.csv", &csv)?;
    let info = model.info();
    let names: Vec<&str> = info.states.iter().chain(info.outputs).copied().collect();
    plot::plot_time_responses(sim, &names, &out.path("time_response.svg")?)?;
    let pairs = plot::phase_pairs(model);
    if !pairs.is_empty() {
        plot::plot_phase_portraits(&[sim], &pairs, &out.path("phase_portrait.svg")?)?;
    }
    Ok(())
}

/// The input in words: `none`, `steering pulse 0.2 rad for 0.5 s`, ….
pub fn describe_input(input: &Input) -> String {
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

/// The files of `ctc cycles --out`: `cycles.json`, `params.toml`, `branch.csv` and the
/// bifurcation diagram.
pub fn write_cycles(
    out: &mut OutDir,
    params_toml: &str,
    report: &CyclesReport,
) -> Result<(), RenderError> {
    let cyc = &report.cycles;
    out.write_json("cycles.json", report)?;
    out.write("params.toml", params_toml.as_bytes())?;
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
    plot::plot_bifurcation(
        &[(report.model.as_str(), cyc)],
        &out.path("bifurcation.svg")?,
    )?;
    Ok(())
}

/// The summary of `ctc cycles`: the Hopf point, the branch as a table, the folds.
pub fn cycles_text(report: &CyclesReport) -> String {
    let cyc = &report.cycles;
    let h = &cyc.hopf;
    let mut s = format!(
        "model `{}`: Hopf point at {} = {} m/s ({} km/h), {} Hz, {} (l1 = {:.3e})\n",
        report.model,
        report.speed_param,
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
    for r in &cyc.reduced {
        let drift = r
            .drift_per_period
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()));
        let dir: Vec<String> = r
            .direction
            .0
            .iter()
            .filter(|(_, v)| v.abs() > 1e-12)
            .map(|(k, v)| format!("{k} {}", short(*v)))
            .collect();
        s.push_str(&format!(
            "Reduced by a symmetry: cyclic coordinate `{}` dropped (direction {}); its drift per period is at most {:.3e} on this branch\n",
            r.state,
            dir.join(", "),
            drift
        ));
    }
    let ev = &report.events;
    for (what, list) in [
        ("Period doubling", &ev.period_doublings),
        ("Neimark-Sacker bifurcation", &ev.neimark_sacker),
    ] {
        for e in list {
            s.push_str(&format!(
                "{what} at {} m/s, amplitude {:.4e} (multiplier {:.4} {:+.4}i, orbits {} and {})\n",
                fixed(e.speed, 3),
                e.amplitude,
                e.multiplier[0],
                e.multiplier[1],
                e.between[0],
                e.between[1]
            ));
        }
    }
    if let Some(w) = &ev.multiplier_warning {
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
    s
}
