//! SVG figures (plotters, SVG backend): one plotting layer for every analysis, with one palette
//! ([`palette`]), one axis-range helper ([`axis_range`]) and one error type ([`PlotError`]).
//!
//! - [`linear`](self::linear): quantities against speed, root loci, critical speed against a
//!   parameter, stability maps ([`line_chart`], [`root_locus`], [`stability_map`]).
//! - [`bars`](self::bars): the tornado chart of sensitivities and histograms ([`tornado`],
//!   [`histogram`]).
//! - [`bifurcations`](self::bifurcations): the Hopf curve against a parameter with the
//!   safe-speed curve ([`hopf_curve_chart`]).
//! - [`dynamics`](self::dynamics): time responses, phase portraits and bifurcation diagrams
//!   of the nonlinear analysis ([`plot_time_responses`], [`plot_phase_portraits`],
//!   [`plot_bifurcation`]), with the phase pairs derived from the model ([`phase_pairs`]).
//!
//! The functions take plain data ([`Curve`], [`LocusBranch`], [`MapGrid`], a simulation, a
//! branch of cycles) so they do not depend on how it was computed. Non-finite points break a
//! curve instead of reaching the backend. Every function writes one file and returns a
//! [`PlotError`] instead of panicking.

pub mod bars;
pub mod bifurcations;
pub mod dynamics;
pub mod linear;

pub use bars::{Bar, histogram, tornado};
pub use bifurcations::{Criticality, HopfCurveChart, hopf_curve_chart};
pub use dynamics::{phase_pairs, plot_bifurcation, plot_phase_portraits, plot_time_responses};
pub use linear::{LocusBranch, MapGrid, Zone, line_chart, root_locus, stability_map, zero_contour};

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::RGBAColor;

use crate::core::KMH_PER_MS;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Nothing finite to plot.
    #[error("plot `{}` has no finite data to draw", path.display())]
    NoData {
        /// The file.
        path: PathBuf,
    },
    /// A series asked for by name is not in the data (a state, input or output name).
    #[error("plot `{}`: no series `{name}`; the data has {known}", path.display())]
    UnknownSeries {
        /// The file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// The names there are, comma-separated.
        known: String,
    },
    /// The backend failed (usually an I/O error writing the file).
    #[error("cannot draw plot `{}`: {message}", path.display())]
    Draw {
        /// The file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// A labelled polyline `(x, y)`; a non-finite point splits it into separate pieces.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend text (empty: no legend entry).
    pub label: String,
    /// The points in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Index into the colour palette; `None`: the curve's position in the chart. Give it to
    /// keep one quantity's colour the same across several charts.
    pub color: Option<usize>,
}

impl Curve {
    /// A curve from a label and points, coloured by its position.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            color: None,
        }
    }

    /// The same curve with palette colour `index`.
    pub fn with_color(mut self, index: usize) -> Self {
        self.color = Some(index);
        self
    }
}

/// Colour `i` of a ten-colour qualitative palette (matplotlib's "tab10"), repeating.
pub fn palette(i: usize) -> RGBColor {
    const TAB10: [(u8, u8, u8); 10] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
        (188, 189, 34),
        (23, 190, 207),
    ];
    let (r, g, b) = TAB10[i % TAB10.len()];
    RGBColor(r, g, b)
}

/// A labelled vertical line, e.g. at a critical speed.
#[derive(Clone, Debug, PartialEq)]
pub struct VLine {
    /// Where.
    pub x: f64,
    /// Legend text.
    pub label: String,
}

/// A second axis showing the primary one scaled by a factor (e.g. km/h = 3.6 · m/s).
#[derive(Clone, Debug, PartialEq)]
pub struct Secondary {
    /// Its description, e.g. `"speed [km/h]"`.
    pub label: String,
    /// secondary = factor · primary.
    pub factor: f64,
}

/// A line chart: curves over a common x axis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineChart {
    /// Caption.
    pub title: String,
    /// Horizontal axis description with unit.
    pub x_label: String,
    /// Vertical axis description with unit.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
    /// Vertical marker lines.
    pub vlines: Vec<VLine>,
    /// Draw the line `y = 0` (the stability boundary for damping ratio or real part).
    pub zero_line: bool,
    /// A top axis in other units (e.g. km/h).
    pub top_axis: Option<Secondary>,
    /// A right axis in other units (e.g. a critical speed in km/h).
    pub right_axis: Option<Secondary>,
    /// Draw point markers as well as lines (for sparse data such as sweeps).
    pub markers: bool,
}

impl LineChart {
    /// A chart against speed in m/s with a km/h top axis: `title`, y axis `y_label`.
    pub fn vs_speed(title: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: "speed [m/s]".into(),
            y_label: y_label.into(),
            top_axis: Some(Secondary {
                label: "speed [km/h]".into(),
                factor: KMH_PER_MS,
            }),
            ..Self::default()
        }
    }
}

/// Draws `chart` as an SVG file at `path`.
type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Opens an SVG of `size` at `path`, fills it white, runs `f` and writes the file.
fn draw(
    path: &Path,
    size: (u32, u32),
    f: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> DrawResult,
) -> Result<(), PlotError> {
    let err = |e: Box<dyn std::error::Error>| PlotError::Draw {
        path: path.to_owned(),
        message: e.to_string(),
    };
    let root = SVGBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.into()))?;
    f(&root).map_err(err)?;
    root.present().map_err(|e| err(e.into()))
}

/// Width [px] of the legend panel right of a chart.
const LEGEND_WIDTH: u32 = 250;

/// What a legend entry shows beside its text.
#[derive(Clone, Copy)]
enum Swatch {
    /// A solid line.
    Line(RGBAColor),
    /// A dashed line.
    Dashed(RGBAColor),
    /// A filled patch (a map region).
    Patch(RGBColor),
}

/// Draws the legend entries top-down in `area` (a panel beside the chart, so the legend never
/// hides data); long labels wrap at about 30 characters.
fn legend_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[(Swatch, String)],
) -> DrawResult {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    let mut y = 60;
    for (swatch, label) in entries {
        let (x0, x1, ym) = (8, 36, y + 8);
        match *swatch {
            Swatch::Line(c) => {
                area.draw(&PathElement::new(
                    vec![(x0, ym), (x1, ym)],
                    c.stroke_width(2),
                ))?;
            }
            Swatch::Dashed(c) => {
                for k in 0..3 {
                    let a = x0 + 10 * k;
                    area.draw(&PathElement::new(
                        vec![(a, ym), (a + 6, ym)],
                        c.stroke_width(1),
                    ))?;
                }
            }
            Swatch::Patch(c) => {
                area.draw(&Rectangle::new([(x0, y + 2), (x1, y + 14)], c.filled()))?;
            }
        }
        for line in wrap(label, 30) {
            area.draw(&Text::new(line, (x1 + 8, y), font.clone()))?;
            y += 17;
        }
        y += 6;
    }
    Ok(())
}

/// `s` broken at spaces into lines of at most about `width` characters.
fn wrap(s: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in s.split(' ') {
        let last = lines.last_mut().expect("never empty");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_owned());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}

/// `[lo, hi]` of the finite values, widened by `pad` of the span on each side, and made
/// non-degenerate (a single value `v` gets `v ± max(|v|/10, 1)`), its ends finite also for
/// values near ±f64::MAX. `None` if nothing is finite.
pub fn axis_range(values: impl IntoIterator<Item = f64>, pad: f64) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return None;
    }
    let degenerate = hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE);
    let d = if degenerate {
        (hi.abs() / 10.0).max(1.0)
    } else {
        pad * (hi - lo)
    };
    let (a, b) = (lo - d, hi + d);
    if a.is_finite() && b.is_finite() && (b - a).is_finite() {
        return Some((a, b));
    }
    Some(finite_axis(lo, hi, if degenerate { 0.1 } else { pad }))
}

/// An axis around `[lo, hi]` for values near ±f64::MAX, where the span or the padding of
/// [`axis_range`] overflows (plotters never finishes an axis to infinity): padded by `pad` of the
/// span in half-span arithmetic (`pad` of |value| for a single value), clamped to the finite
/// range, and halved if even its length overflows (the outermost values are then clipped).
fn finite_axis(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    let d = if hi > lo {
        2.0 * pad * (hi / 2.0 - lo / 2.0)
    } else {
        pad * hi.abs()
    };
    let (a, b) = ((lo - d).max(f64::MIN), (hi + d).min(f64::MAX));
    if (b - a).is_finite() {
        (a, b)
    } else {
        (a / 2.0, b / 2.0)
    }
}

/// A tick label on an axis spanning `span`: at most 6 decimals, trailing zeros dropped, never
/// `-0`.
fn tick(v: f64, span: f64) -> String {
    // Rounding noise at a tick that should be 0 (e.g. -5.55e-17 on a [-0.3, 0.2] axis).
    let v = if v.abs() < 1e-9 * span { 0.0 } else { v };
    if v.abs() >= 1e6 || (v != 0.0 && v.abs() < 1e-4) {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn scaled((lo, hi): (f64, f64), k: f64) -> std::ops::Range<f64> {
    (k * lo)..(k * hi)
}

/// The maximal runs of finite points.
fn pieces(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    points
        .split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|s| !s.is_empty())
        .map(<[_]>::to_vec)
        .collect()
}

/// Cell edges for grid values `v` (increasing): midpoints between neighbours, and the ends
/// extended by half a step.
fn edges(v: &[f64]) -> Vec<f64> {
    match v.len() {
        0 => vec![],
        1 => vec![v[0] - 0.5, v[0] + 0.5],
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(v[0] - (v[1] - v[0]) / 2.0);
            e.extend(v.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(v[n - 1] + (v[n - 1] - v[n - 2]) / 2.0);
            e
        }
    }
}

/// A perceptually ordered colour for `s` in `[lo, hi]`: viridis-like, dark blue to yellow.
fn speed_color(s: f64, (lo, hi): (f64, f64)) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let t = if hi > lo {
        ((s - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn svg(path: &Path) -> String {
        let s = std::fs::read_to_string(path).unwrap();
        assert!(
            s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
            "not an SVG"
        );
        s
    }

    #[test]
    fn line_chart_draws_labels_units_and_breaks_at_nan() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("z.svg");
        let speeds: Vec<f64> = (0..=50).map(|i| 10.0 + i as f64).collect();
        let mut chart = LineChart::vs_speed("Damping ratio", "damping ratio ζ [-]");
        chart.zero_line = true;
        chart.curves.push(Curve::new(
            "yaw 1",
            speeds.iter().map(|&v| (v, 0.3 - v / 100.0)).collect(),
        ));
        let mut roll: Vec<(f64, f64)> = speeds.iter().map(|&v| (v, 0.2)).collect();
        roll[10].1 = f64::NAN;
        chart.curves.push(Curve::new("roll 1", roll));
        chart.vlines.push(VLine {
            x: 30.0,
            label: "critical 30 m/s".into(),
        });
        line_chart(&path, &chart).unwrap();
        let s = svg(&path);
        for text in [
            "Damping ratio",
            "speed [m/s]",
            "speed [km/h]",
            "yaw 1",
            "roll 1",
            "critical",
        ] {
            assert!(s.contains(text), "missing {text}");
        }
        assert!(!s.contains("NaN"));
    }

    #[test]
    fn empty_data_is_an_error_not_a_panic() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e.svg");
        let chart = LineChart::vs_speed("t", "y");
        assert!(matches!(
            line_chart(&path, &chart),
            Err(PlotError::NoData { .. })
        ));
        let chart = LineChart {
            curves: vec![Curve::new("c", vec![(f64::NAN, 1.0)])],
            ..LineChart::vs_speed("t", "y")
        };
        assert!(line_chart(&path, &chart).is_err());
        // x values but no finite y: a chart with a note, not an error.
        let chart = LineChart {
            curves: vec![Curve::new("c", vec![(1.0, f64::NAN), (2.0, f64::NAN)])],
            ..LineChart::vs_speed("t", "y")
        };
        line_chart(&path, &chart).unwrap();
        assert!(svg(&path).contains("no finite values"));
        assert!(root_locus(&path, "t", &[]).is_err());
        assert!(stability_map(&path, "t", "x", "y", &[]).is_err());
    }

    #[test]
    fn unwritable_path_is_an_error() {
        let chart = LineChart {
            curves: vec![Curve::new("c", vec![(0.0, 1.0), (1.0, 2.0)])],
            ..LineChart::vs_speed("t", "y")
        };
        let e = line_chart(Path::new("/nonexistent/dir/p.svg"), &chart).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/dir/p.svg"), "{e}");
    }

    #[test]
    fn root_locus_and_map_draw() {
        let dir = tempfile::tempdir().unwrap();
        let branch = LocusBranch {
            label: "yaw".into(),
            points: (0..40)
                .map(|i| {
                    let v = 10.0 + i as f64;
                    (v, -2.0 + v / 20.0, 6.0 + v / 10.0)
                })
                .collect(),
        };
        let path = dir.path().join("locus.svg");
        root_locus(&path, "Root locus", &[branch]).unwrap();
        let s = svg(&path);
        assert!(s.contains("Re λ [1/s]") && s.contains("km/h"));

        let xs: Vec<f64> = (0..21).map(|i| i as f64 * 5e3).collect();
        let ys: Vec<f64> = (0..26).map(|i| i as f64 * 2.0).collect();
        let margin: Vec<Vec<f64>> = ys
            .iter()
            .map(|&v| xs.iter().map(|&c| v - 20.0 - c / 5e3).collect())
            .collect();
        let zones = margin
            .iter()
            .map(|r| {
                r.iter()
                    .map(|&m| {
                        if m < 0.0 {
                            Zone::Stable
                        } else {
                            Zone::Oscillatory
                        }
                    })
                    .collect()
            })
            .collect();
        let g = MapGrid {
            label: "variant A".into(),
            xs,
            ys,
            zones,
            max_real: margin,
        };
        let path = dir.path().join("map.svg");
        stability_map(
            &path,
            "Map",
            "C3 [N/rad]",
            "V [m/s]",
            &[
                g.clone(),
                MapGrid {
                    label: "variant B".into(),
                    ..g
                },
            ],
        )
        .unwrap();
        let s = svg(&path);
        assert!(s.contains("variant A") && s.contains("variant B") && s.contains("stable"));
    }

    #[test]
    fn zero_contour_of_a_plane_lies_on_its_zero_line() {
        // v = x + 2y - 3 on an uneven grid: every segment end satisfies x + 2y = 3 exactly
        // (linear interpolation is exact for a linear function).
        let xs = [0.0, 0.5, 1.7, 2.0, 3.1];
        let ys = [0.0, 0.4, 1.0, 1.9];
        let v: Vec<Vec<f64>> = ys
            .iter()
            .map(|&y| xs.iter().map(|&x| x + 2.0 * y - 3.0).collect())
            .collect();
        let segs = zero_contour(&xs, &ys, &v);
        assert!(!segs.is_empty());
        for (a, b) in &segs {
            for p in [a, b] {
                assert!((p.0 + 2.0 * p.1 - 3.0).abs() < 1e-12, "{p:?}");
            }
        }
        // The contour runs from y = 1.5 at x = 0 to x = 3 at y = 0: its total length is the
        // length of that line segment inside the grid.
        let len: f64 = segs
            .iter()
            .map(|(a, b)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
            .sum();
        assert!((len - (9.0f64 + 2.25).sqrt()).abs() < 1e-12, "{len}");
    }

    #[test]
    fn zero_contour_of_a_circle_is_closed_and_near_the_circle() {
        let g: Vec<f64> = (0..41).map(|i| -2.0 + i as f64 * 0.1).collect();
        // r² = 1.05 passes through no grid node (105 is no sum of two squares), so no
        // contour point sits exactly on a corner, where four cells would share it.
        let v: Vec<Vec<f64>> = g
            .iter()
            .map(|&y| g.iter().map(|&x| x * x + y * y - 1.05).collect())
            .collect();
        let segs = zero_contour(&g, &g, &v);
        // Closed: every endpoint occurs exactly twice.
        let mut ends: Vec<(i64, i64)> = segs
            .iter()
            .flat_map(|(a, b)| [a, b])
            .map(|p| ((p.0 * 1e9).round() as i64, (p.1 * 1e9).round() as i64))
            .collect();
        ends.sort();
        for chunk in ends.chunk_by(|a, b| a == b) {
            assert_eq!(chunk.len(), 2, "{chunk:?}");
        }
        // Interpolation error of r² - 1 on a 0.1 grid is below h²/4 in r².
        for (a, _) in &segs {
            assert!((a.0 * a.0 + a.1 * a.1 - 1.05).abs() < 0.0025 + 1e-12);
        }
    }

    #[test]
    fn ranges_are_padded_and_never_degenerate() {
        assert_eq!(axis_range([1.0, 3.0, f64::NAN], 0.0), Some((1.0, 3.0)));
        assert_eq!(axis_range([2.0, 2.0], 0.1), Some((1.0, 3.0)));
        assert_eq!(axis_range([f64::NAN], 0.1), None);
        // Guards the fuzzer's find: a span beyond f64 gave an infinite axis, and plotters
        // never finished drawing it.
        for values in [
            [-f64::MAX, f64::MAX],
            [f64::MAX, f64::MAX],
            [-f64::MAX, 0.0],
        ] {
            let (lo, hi) = axis_range(values, 0.05).unwrap();
            assert!(lo < hi && (hi - lo).is_finite(), "{values:?}: {lo} {hi}");
        }
        assert_eq!(edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(tick(-0.0, 1.0), "0");
        assert_eq!(tick(-5.55e-17, 0.5), "0");
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(60.0, 50.0), "60");
        assert_eq!(tick(100000.0, 1e5), "100000");
        assert_eq!(tick(1.2e6, 1e6), "1.20e6");
    }
}
