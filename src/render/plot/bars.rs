//! Bar charts: the tornado chart of sensitivities (one horizontal bar per parameter, ranked)
//! and the histogram of a sampled quantity (e.g. the critical speed of a Monte Carlo run).

use std::path::Path;

use plotters::prelude::*;

use super::{PlotError, axis_range, draw, palette, tick};

/// One bar of a tornado chart: a name and its signed value.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    /// The bar's label (a parameter name).
    pub label: String,
    /// Its signed length (e.g. an elasticity); non-finite bars are left out.
    pub value: f64,
}

/// A tornado chart: the bars in the order given (largest first, drawn at the top), each from 0
/// to its value, positive ones in the first palette colour, negative ones in the second.
pub fn tornado(path: &Path, title: &str, x_label: &str, bars: &[Bar]) -> Result<(), PlotError> {
    let bars: Vec<&Bar> = bars.iter().filter(|b| b.value.is_finite()).collect();
    let Some(xr) = axis_range(bars.iter().map(|b| b.value).chain([0.0]), 0.08) else {
        return Err(PlotError::NoData {
            path: path.to_owned(),
        });
    };
    if bars.is_empty() {
        return Err(PlotError::NoData {
            path: path.to_owned(),
        });
    }
    let n = bars.len();
    let height = (120 + 28 * n as u32).clamp(300, 2400);
    draw(path, (900, height), |root| {
        let mut ctx = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(110)
            .build_cartesian_2d(xr.0..xr.1, 0.0..n as f64)?;
        // Bar i (0 = first) occupies the band [n − i − 1, n − i], drawn with a margin.
        let label_of = |y: f64| -> String {
            let i = n as f64 - y - 0.5;
            if (i - i.round()).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                bars[i as usize].label.clone()
            } else {
                String::new()
            }
        };
        ctx.configure_mesh()
            .x_desc(x_label)
            .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
            .y_labels(2 * n + 1)
            .y_label_formatter(&|v| label_of(*v))
            .disable_y_mesh()
            .light_line_style(BLACK.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()?;
        for (i, b) in bars.iter().enumerate() {
            let top = (n - i) as f64 - 0.15;
            let bottom = (n - i - 1) as f64 + 0.15;
            let color = if b.value >= 0.0 {
                palette(0)
            } else {
                palette(1)
            };
            ctx.draw_series([Rectangle::new(
                [(0.0, bottom), (b.value, top)],
                color.filled(),
            )])?;
        }
        ctx.draw_series(LineSeries::new(
            [(0.0, 0.0), (0.0, n as f64)],
            BLACK.stroke_width(1),
        ))?;
        Ok(())
    })
}

/// A histogram: `counts[i]` samples in `[edges[i], edges[i + 1])`, with optional labelled
/// vertical lines (e.g. the mean, a limit).
pub fn histogram(
    path: &Path,
    title: &str,
    x_label: &str,
    edges: &[f64],
    counts: &[usize],
    lines: &[(f64, String)],
) -> Result<(), PlotError> {
    let no_data = || PlotError::NoData {
        path: path.to_owned(),
    };
    if counts.is_empty() || edges.len() != counts.len() + 1 {
        return Err(no_data());
    }
    let xr = axis_range(edges.iter().copied().chain(lines.iter().map(|l| l.0)), 0.02)
        .ok_or_else(no_data)?;
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.08;
    draw(path, (900, 600), |root| {
        let mut ctx = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, 0.0..top)?;
        ctx.configure_mesh()
            .x_desc(x_label)
            .y_desc("samples")
            .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
            .y_label_formatter(&|v| tick(*v, top))
            .light_line_style(BLACK.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()?;
        for (i, &c) in counts.iter().enumerate() {
            ctx.draw_series([Rectangle::new(
                [(edges[i], 0.0), (edges[i + 1], c as f64)],
                palette(0).mix(0.8).filled(),
            )])?;
        }
        for (k, (x, label)) in lines.iter().enumerate() {
            let color = palette(k + 1);
            ctx.draw_series(LineSeries::new(
                [(*x, 0.0), (*x, top)],
                color.stroke_width(2),
            ))?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        }
        if !lines.is_empty() {
            ctx.configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK.mix(0.3))
                .draw()?;
        }
        Ok(())
    })
}
