//! The figures of the nonlinear analysis: time responses, phase portraits (pairs of states
//! derived from the model, [`phase_pairs`]) and bifurcation diagrams (limit-cycle amplitude
//! against speed, stable branches solid, unstable dashed).

use std::path::Path;

use ctc_runtime::Model;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{PlotError, axis_range, palette};
use crate::core::kmh;
use crate::nonlinear::{Cycles, Simulation};

type Result<T> = std::result::Result<T, PlotError>;

fn draw_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError::Draw {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// The axis of a figure of the nonlinear analysis: the finite values padded by 5 % of their
/// span ([`axis_range`]), `[-1, 1]` if none is finite.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    axis_range(values, 0.05).unwrap_or((-1.0, 1.0))
}

fn series_of(sim: &Simulation, name: &str, path: &Path) -> Result<Vec<f64>> {
    sim.series(name).ok_or_else(|| PlotError::UnknownSeries {
        path: path.to_owned(),
        name: name.to_string(),
        known: sim
            .states
            .iter()
            .chain(&sim.outputs)
            .chain(&sim.inputs)
            .cloned()
            .collect::<Vec<_>>()
            .join(", "),
    })
}

fn speed_title(sim: &Simulation) -> String {
    match sim.speed {
        Some(v) => format!("{}, v = {v} ({:.1} km/h)", sim.model, kmh(v)),
        None => sim.model.clone(),
    }
}

/// Whether state `rate` is named as the time derivative of state `x`: `dx`, `x_dot` or `xd`.
fn is_rate_of(rate: &str, x: &str) -> bool {
    rate.strip_prefix('d') == Some(x)
        || rate.strip_suffix("_dot") == Some(x)
        || rate.strip_suffix('d') == Some(x)
}

/// The phase-portrait pairs `(horizontal, vertical)` of a model, derived from its state names
/// and state groups, never from particular names:
///
/// - a *coordinate* is a state whose rate is also a state ([`is_rate_of`]: `theta_h` and
///   `dtheta_h`, `n` and `n_dot`, `y` and `yd`); a *velocity* is a state that is neither a
///   coordinate nor a rate (`vy1`, `r1`);
/// - a model of coordinates and rates only gets one portrait per coordinate, `(x, rate)`;
/// - otherwise: the first coordinate with its rate, then the first velocity against every
///   other velocity, and against the rate of the first coordinate of every state group that
///   does not hold the first coordinate (the groups of the model's source, `group NAME { … }`).
///
/// For the ESTM this is `(theta_h, dtheta_h), (vy1, r1), (vy1, dphi1)`, Zhang et al.'s Fig. 5;
/// a model with neither gets consecutive pairs `(x₀, x₁), (x₂, x₃), …`.
pub fn phase_pairs(model: &dyn Model) -> Vec<(String, String)> {
    let info = model.info();
    let states = info.states;
    let rate = |x: &str| states.iter().find(|r| is_rate_of(r, x)).copied();
    let coords: Vec<(&str, &str)> = states
        .iter()
        .filter_map(|x| rate(x).map(|r| (*x, r)))
        .collect();
    let velocities: Vec<&str> = states
        .iter()
        .copied()
        .filter(|s| !coords.iter().any(|(x, r)| s == x || s == r))
        .collect();
    let pair = |(a, b): (&str, &str)| (a.to_owned(), b.to_owned());
    if velocities.is_empty() && !coords.is_empty() {
        return coords.into_iter().map(pair).collect();
    }
    let (Some(&first), Some(&v)) = (coords.first(), velocities.first()) else {
        return states
            .chunks(2)
            .filter(|c| c.len() == 2)
            .map(|c| pair((c[0], c[1])))
            .collect();
    };
    let mut pairs = vec![pair(first)];
    pairs.extend(velocities[1..].iter().map(|w| pair((v, w))));
    for g in info.groups {
        // Every group holding the first coordinate is already drawn by its portrait (the
        // ESTM's `yaw` and `articulation` both hold `theta_h`).
        if g.states.contains(&first.0) {
            continue;
        }
        if let Some((_, r)) = coords.iter().find(|(x, _)| g.states.contains(x)) {
            pairs.push(pair((v, r)));
        }
    }
    pairs
}

/// Time histories of the named states, outputs or inputs of a simulation, one panel each,
/// stacked, against time. A diverged run is marked by a vertical line at `diverged_at`.
pub fn plot_time_responses(sim: &Simulation, names: &[&str], path: &Path) -> Result<()> {
    let data: Vec<Vec<f64>> = names
        .iter()
        .map(|n| series_of(sim, n, path))
        .collect::<Result<_>>()?;
    let rows = names.len().max(1);
    let root = SVGBackend::new(path, (900, 60 + 200 * rows as u32)).into_drawing_area();
    let err = draw_err(path);
    root.fill(&WHITE).map_err(&err)?;
    let status = match sim.diverged_at {
        Some(t) => format!(" — diverged at t = {t:.3} s"),
        None => String::new(),
    };
    let root = root
        .titled(&format!("{}{status}", speed_title(sim)), ("sans-serif", 20))
        .map_err(&err)?;
    let panels = root.split_evenly((rows, 1));
    let t_max = sim.t_end;
    for (k, (panel, (name, ys))) in panels.iter().zip(names.iter().zip(&data)).enumerate() {
        let (lo, hi) = range(ys.iter().copied());
        let mut chart = ChartBuilder::on(panel)
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, lo..hi)
            .map_err(&err)?;
        chart
            .configure_mesh()
            .x_desc(if k + 1 == rows { "t [s]" } else { "" })
            .y_desc(*name)
            .draw()
            .map_err(&err)?;
        chart
            .draw_series(LineSeries::new(
                sim.t.iter().copied().zip(ys.iter().copied()),
                palette(k).stroke_width(2),
            ))
            .map_err(&err)?;
        if let Some(t) = sim.diverged_at {
            chart
                .draw_series(LineSeries::new([(t, lo), (t, hi)], RED.stroke_width(1)))
                .map_err(&err)?;
        }
    }
    root.present().map_err(&err)
}

/// Phase portraits: a grid with one row per pair `(horizontal, vertical)` of state names and
/// one column per simulation (e.g. three speeds, as in Zhang et al. Fig. 5). The initial state
/// is marked with a circle.
pub fn plot_phase_portraits(
    sims: &[&Simulation],
    pairs: &[(String, String)],
    path: &Path,
) -> Result<()> {
    let (rows, cols) = (pairs.len().max(1), sims.len().max(1));
    let root =
        SVGBackend::new(path, (40 + 330 * cols as u32, 40 + 300 * rows as u32)).into_drawing_area();
    let err = draw_err(path);
    root.fill(&WHITE).map_err(&err)?;
    let cells = root.split_evenly((rows, cols));
    for (r, (xn, yn)) in pairs.iter().enumerate() {
        for (c, sim) in sims.iter().enumerate() {
            let xs = series_of(sim, xn, path)?;
            let ys = series_of(sim, yn, path)?;
            draw_phase(&cells[r * cols + c], sim, xn, yn, &xs, &ys, c).map_err(&err)?;
        }
    }
    root.present().map_err(&err)
}

fn draw_phase(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    sim: &Simulation,
    xn: &str,
    yn: &str,
    xs: &[f64],
    ys: &[f64],
    c: usize,
) -> std::result::Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let (xlo, xhi) = range(xs.iter().copied());
    let (ylo, yhi) = range(ys.iter().copied());
    let caption = match (sim.speed, sim.diverged_at) {
        (Some(v), Some(t)) => format!("v = {v} m/s (diverged, t = {t:.1} s)"),
        (Some(v), None) => format!("v = {v} m/s"),
        (None, _) => sim.model.clone(),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(56)
        .build_cartesian_2d(xlo..xhi, ylo..yhi)?;
    chart
        .configure_mesh()
        .x_desc(xn)
        .y_desc(yn)
        .x_labels(5)
        .y_labels(5)
        .draw()?;
    chart.draw_series(LineSeries::new(
        xs.iter().copied().zip(ys.iter().copied()),
        palette(c).stroke_width(1),
    ))?;
    if let (Some(&x0), Some(&y0)) = (xs.first(), ys.first()) {
        chart.draw_series([Circle::new((x0, y0), 4, BLACK.filled())])?;
    }
    Ok(())
}

/// A bifurcation diagram: the amplitude of each branch's amplitude state against speed,
/// stable orbits as solid lines, unstable ones dashed; the straight-running equilibrium
/// (amplitude 0) solid where stable (below the first branch's Hopf speed) and dashed above it,
/// with each Hopf point marked. `branches` are `(label, cycles)` pairs, e.g. one per model.
pub fn plot_bifurcation(branches: &[(&str, &Cycles)], path: &Path) -> Result<()> {
    let err = draw_err(path);
    let all_v = branches.iter().flat_map(|(_, c)| {
        c.branch
            .iter()
            .map(|b| b.speed)
            .chain(std::iter::once(c.hopf.speed))
    });
    let (vlo, vhi) = range(all_v);
    let amax = branches
        .iter()
        .flat_map(|(_, c)| c.branch.iter().map(|b| b.amplitude))
        .filter(|a| a.is_finite())
        .fold(0.0_f64, f64::max);
    let amax = if amax > 0.0 { 1.08 * amax } else { 1.0 };
    let state = branches
        .first()
        .map_or("amplitude", |(_, c)| c.amplitude_state.as_str());
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Limit cycles: amplitude vs speed (solid stable, dashed unstable)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(vlo..vhi, -0.02 * amax..amax)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("speed [m/s]")
        .y_desc(format!("amplitude of {state} (half peak-to-peak)"))
        .draw()
        .map_err(&err)?;
    for (k, (label, c)) in branches.iter().enumerate() {
        let col = palette(k);
        let v_h = c.hopf.speed;
        // The equilibrium: stable up to the (first branch's) Hopf point, unstable after it.
        if k == 0 {
            chart
                .draw_series(LineSeries::new(
                    [(vlo, 0.0), (v_h, 0.0)],
                    BLACK.stroke_width(2),
                ))
                .map_err(&err)?;
            chart
                .draw_series(DashedLineSeries::new(
                    [(v_h, 0.0), (vhi, 0.0)],
                    6,
                    4,
                    BLACK.stroke_width(2),
                ))
                .map_err(&err)?;
        }
        chart
            .draw_series([Circle::new((v_h, 0.0), 5, col.filled())])
            .map_err(&err)?
            .label(format!(
                "{label}: Hopf at {v_h:.3} m/s ({:?}, l1 = {:.3e})",
                c.hopf.kind, c.hopf.first_lyapunov_coefficient
            ))
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
        // The branch, from the Hopf point on, split where stability changes.
        let mut pts: Vec<(f64, f64, bool)> = vec![(
            v_h,
            0.0,
            c.branch.first().is_some_and(|b| b.stable == Some(true)),
        )];
        pts.extend(
            c.branch
                .iter()
                .filter(|b| b.speed.is_finite() && b.amplitude.is_finite())
                .map(|b| (b.speed, b.amplitude, b.stable == Some(true))),
        );
        let mut start = 0;
        let mut first_solid = true;
        let mut first_dashed = true;
        while start + 1 < pts.len() {
            let stable = pts[start + 1].2;
            let mut end = start + 1;
            while end + 1 < pts.len() && pts[end + 1].2 == stable {
                end += 1;
            }
            let seg: Vec<(f64, f64)> = pts[start..=end].iter().map(|p| (p.0, p.1)).collect();
            if stable {
                let s = chart
                    .draw_series(LineSeries::new(seg, col.stroke_width(2)))
                    .map_err(&err)?;
                if first_solid {
                    s.label(format!("{label}: stable cycles"))
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], col));
                    first_solid = false;
                }
            } else {
                let s = chart
                    .draw_series(DashedLineSeries::new(seg, 6, 4, col.stroke_width(2)))
                    .map_err(&err)?;
                if first_dashed {
                    // A dashed legend sample: two short strokes.
                    s.label(format!("{label}: unstable cycles"))
                        .legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new([(0, 0), (7, 0)], col)
                                + PathElement::new([(12, 0), (20, 0)], col)
                        });
                    first_dashed = false;
                }
            }
            start = end;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(&err)?;
    root.present().map_err(&err)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs_of(name: &str) -> Vec<(String, String)> {
        phase_pairs(ctc_models::by_name(name).expect("shipped model"))
    }

    fn owned(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    #[test]
    fn phase_pairs_of_the_estm_are_zhangs_figure_5() {
        // Guards the derivation of the phase pairs from state names and groups: the ESTM's
        // result is the one the hard-coded ESTM names gave before (articulation angle and its
        // rate, lateral velocity against yaw rate and against the car's roll rate).
        let estm = owned(&[("theta_h", "dtheta_h"), ("vy1", "r1"), ("vy1", "dphi1")]);
        for name in ["estm", "estm_mft", "estm_printed"] {
            assert_eq!(pairs_of(name), estm, "{name}");
        }
    }

    #[test]
    fn phase_pairs_of_models_without_velocities_are_each_coordinate_with_its_rate() {
        // Guards the second-order case: `y`/`yd` and `psi`/`psid` are recognised as
        // coordinate–rate pairs, one portrait each.
        assert_eq!(
            pairs_of("trailer_ex14"),
            owned(&[("y", "yd"), ("psi", "psid")])
        );
        // Pacejka's model: the articulation angle with its rate (`n_dot`), then the lateral
        // velocity against the yaw rate.
        assert_eq!(
            pairs_of("pacejka_stm"),
            owned(&[("n", "n_dot"), ("v", "r")])
        );
    }
}
