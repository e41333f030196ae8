//! The figure of a two-parameter bifurcation analysis: the Hopf curve (critical speed against a
//! parameter; supercritical segments solid, subcritical dashed), the safe-speed curve (the fold
//! of cycles) beside it, the band between them shaded, and the Bautin points marked.

use std::path::Path;

use plotters::prelude::*;

use super::{LEGEND_WIDTH, PlotError, Swatch, axis_range, draw, legend_panel, palette, tick};

/// The data of [`hopf_curve_chart`], plain numbers: `(parameter value, speed)` pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HopfCurveChart {
    /// Caption.
    pub title: String,
    /// The horizontal axis (the parameter, with its unit).
    pub x_label: String,
    /// Runs of the Hopf curve of one criticality: the points and the kind (solid
    /// supercritical, dashed subcritical, thin degenerate: `l₁ = 0`, e.g. a linear model).
    pub segments: Vec<(Vec<(f64, f64)>, Criticality)>,
    /// Points whose first loss of stability is divergent (a real eigenvalue), marked ×.
    pub divergent: Vec<(f64, f64)>,
    /// Folds of the curve, marked ◇.
    pub folds: Vec<(f64, f64)>,
    /// Every parameter value (the horizontal range when nothing else is finite).
    pub values: Vec<f64>,
    /// The safe speed at each value with one.
    pub safe: Vec<(f64, f64)>,
    /// `(value, safe speed, Hopf speed)`: the band shaded between the two speeds.
    pub band: Vec<(f64, f64, f64)>,
    /// The Bautin points.
    pub bautin: Vec<(f64, f64)>,
}

/// How a run of the Hopf curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criticality {
    /// `l₁ < 0`: solid.
    Supercritical,
    /// `l₁ > 0`: dashed.
    Subcritical,
    /// `l₁ = 0` within its error: thin.
    Degenerate,
}

/// Draws `chart` as an SVG file at `path`; a chart without any finite speed still gets its
/// axes and a note, so the files of a run do not depend on its results.
pub fn hopf_curve_chart(path: &Path, chart: &HopfCurveChart) -> Result<(), PlotError> {
    let all: Vec<(f64, f64)> = chart
        .segments
        .iter()
        .flat_map(|(s, _)| s.iter().copied())
        .chain(chart.safe.iter().copied())
        .chain(chart.bautin.iter().copied())
        .collect();
    let no_data = || PlotError::NoData {
        path: path.to_owned(),
    };
    let all: Vec<(f64, f64)> = all
        .into_iter()
        .chain(chart.divergent.iter().copied())
        .chain(chart.folds.iter().copied())
        .collect();
    let xr = axis_range(
        all.iter().map(|p| p.0).chain(chart.values.iter().copied()),
        0.02,
    )
    .ok_or_else(no_data)?;
    let (yr, empty) = match axis_range(all.iter().map(|p| p.1), 0.08) {
        Some(yr) => (yr, false),
        None => ((0.0, 1.0), true),
    };
    draw(path, (900 + LEGEND_WIDTH, 600), |root| {
        let (main, side) = root.split_horizontally(900);
        let mut ctx = ChartBuilder::on(&main)
            .caption(&chart.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
        ctx.configure_mesh()
            .x_desc(&chart.x_label)
            .y_desc("speed [m/s]")
            .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
            .y_label_formatter(&|v| tick(*v, yr.1 - yr.0))
            .light_line_style(BLACK.mix(0.06))
            .draw()?;
        let mut entries = Vec::new();
        // The band's colour: palette colour 1 at a quarter strength over white.
        let RGBColor(r, g, b) = palette(1);
        let light = |c: u8| (255.0 - 0.25 * (255.0 - f64::from(c))).round() as u8;
        let band_color = RGBColor(light(r), light(g), light(b));
        let band: Vec<_> = chart
            .band
            .iter()
            .filter(|b| b.0.is_finite() && b.1.is_finite() && b.2.is_finite())
            .collect();
        for w in band.windows(2) {
            let (a, b) = (w[0], w[1]);
            ctx.draw_series([Polygon::new(
                vec![(a.0, a.1), (b.0, b.1), (b.0, b.2), (a.0, a.2)],
                band_color.filled(),
            )])?;
        }
        if !band.is_empty() {
            entries.push((
                Swatch::Patch(band_color),
                "band: snaking after a large enough disturbance".to_owned(),
            ));
        }
        let hopf = palette(0).to_rgba();
        let mut seen = [false; 3];
        for (pts, kind) in &chart.segments {
            let pts = pts.iter().copied();
            match kind {
                Criticality::Subcritical => {
                    ctx.draw_series(DashedLineSeries::new(pts, 7, 5, hopf.stroke_width(2)))?;
                    seen[1] = true;
                }
                Criticality::Supercritical => {
                    ctx.draw_series(LineSeries::new(pts, hopf.stroke_width(2)))?;
                    seen[0] = true;
                }
                Criticality::Degenerate => {
                    ctx.draw_series(LineSeries::new(pts, hopf.stroke_width(1)))?;
                    seen[2] = true;
                }
            }
        }
        for (k, label) in [
            "Hopf speed, supercritical",
            "Hopf speed, subcritical",
            "Hopf speed, degenerate (l1 = 0)",
        ]
        .iter()
        .enumerate()
        {
            if seen[k] {
                let swatch = if k == 1 {
                    Swatch::Dashed(hopf)
                } else {
                    Swatch::Line(hopf)
                };
                entries.push((swatch, (*label).to_owned()));
            }
        }
        if !chart.divergent.is_empty() {
            let c = palette(7).to_rgba();
            ctx.draw_series(
                chart
                    .divergent
                    .iter()
                    .map(|&p| Cross::new(p, 5, c.stroke_width(2))),
            )?;
            entries.push((Swatch::Line(c), "divergent first crossing".to_owned()));
        }
        if !chart.folds.is_empty() {
            let c = palette(4).to_rgba();
            ctx.draw_series(
                chart
                    .folds
                    .iter()
                    .map(|&p| TriangleMarker::new(p, 7, c.filled())),
            )?;
            entries.push((Swatch::Line(c), "fold of the Hopf curve".to_owned()));
        }
        if empty {
            let style = ("sans-serif", 18).into_font().color(&BLACK);
            let at = ((xr.0 + xr.1) / 2.0, 0.5);
            ctx.draw_series([Text::new("no critical speed in the range", at, style)])?;
        }
        if !chart.safe.is_empty() {
            let c = palette(3).to_rgba();
            ctx.draw_series(LineSeries::new(
                chart.safe.iter().copied(),
                c.stroke_width(2),
            ))?;
            ctx.draw_series(chart.safe.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
            entries.push((Swatch::Line(c), "safe speed (fold of cycles)".to_owned()));
        }
        if !chart.bautin.is_empty() {
            let c = palette(2).to_rgba();
            ctx.draw_series(chart.bautin.iter().map(|&p| Circle::new(p, 6, c.filled())))?;
            entries.push((Swatch::Line(c), "Bautin point (l1 = 0)".to_owned()));
        }
        legend_panel(&side, &entries)?;
        Ok(())
    })
}
