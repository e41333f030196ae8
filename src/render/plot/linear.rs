//! The figures of the linear analysis: quantities against speed (damping ratio as in Zhang et
//! al.'s Fig. 3, real part, frequency), root loci coloured by speed, critical speed against a
//! parameter, and two-parameter stability maps with stable / oscillatory / divergent regions
//! and the boundary curves of several variants (Pacejka's Fig. 1.30).

use std::path::Path;

use plotters::prelude::*;

use crate::core::kmh;

use super::{
    LEGEND_WIDTH, LineChart, PlotError, Swatch, axis_range, draw, edges, legend_panel, palette,
    pieces, scaled, speed_color, tick,
};

pub fn line_chart(path: &Path, chart: &LineChart) -> Result<(), PlotError> {
    let xs = chart
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .chain(chart.vlines.iter().map(|v| v.x));
    let ys = chart
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1));
    let ys: Vec<f64> = if chart.zero_line {
        ys.chain([0.0]).collect()
    } else {
        ys.collect()
    };
    let Some(xr) = axis_range(xs, 0.0) else {
        return Err(PlotError::NoData {
            path: path.to_owned(),
        });
    };
    // Curves without a finite value (e.g. no critical speed anywhere in a sweep) still give a
    // chart, with a note, so a run's set of files does not depend on its results.
    let (yr, empty) = match axis_range(ys, 0.05) {
        Some(yr) => (yr, false),
        None => ((0.0, 1.0), true),
    };
    draw(path, (900 + LEGEND_WIDTH, 600), |root| {
        let (main, side) = root.split_horizontally(900);
        let mut entries = Vec::new();
        let mut builder = ChartBuilder::on(&main);
        builder
            .caption(&chart.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70);
        if chart.top_axis.is_some() {
            builder.top_x_label_area_size(45);
        }
        if chart.right_axis.is_some() {
            builder.right_y_label_area_size(70);
        }
        let (tf, rf) = (
            chart.top_axis.as_ref().map_or(1.0, |s| s.factor),
            chart.right_axis.as_ref().map_or(1.0, |s| s.factor),
        );
        // The secondary coordinates take over the top and right label areas, so the primary
        // mesh (drawn after) labels only the bottom and left.
        let mut ctx = builder
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?
            .set_secondary_coord(scaled(xr, tf), scaled(yr, rf));
        ctx.configure_mesh()
            .x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
            .y_label_formatter(&|v| tick(*v, yr.1 - yr.0))
            .light_line_style(BLACK.mix(0.06))
            .draw()?;
        if chart.top_axis.is_some() || chart.right_axis.is_some() {
            let fx = |v: &f64| tick(*v, tf * (xr.1 - xr.0));
            let fy = |v: &f64| tick(*v, rf * (yr.1 - yr.0));
            let mut sec = ctx.configure_secondary_axes();
            sec.x_label_formatter(&fx).y_label_formatter(&fy);
            if let Some(s) = &chart.top_axis {
                sec.x_desc(&s.label);
            }
            if let Some(s) = &chart.right_axis {
                sec.y_desc(&s.label);
            }
            sec.draw()?;
        }
        if chart.zero_line {
            ctx.draw_series(LineSeries::new(
                [(xr.0, 0.0), (xr.1, 0.0)],
                BLACK.stroke_width(1),
            ))?;
        }
        for (i, c) in chart.curves.iter().enumerate() {
            let color = palette(c.color.unwrap_or(i)).to_rgba();
            let style = color.stroke_width(2);
            if !c.label.is_empty() {
                entries.push((Swatch::Line(color), c.label.clone()));
            }
            for piece in pieces(&c.points) {
                ctx.draw_series(LineSeries::new(piece.iter().copied(), style))?;
                if chart.markers {
                    ctx.draw_series(piece.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
                }
            }
        }
        for (i, v) in chart.vlines.iter().enumerate() {
            let color = RGBColor(120, 0, 0).mix(0.9);
            let style = ShapeStyle {
                color,
                filled: false,
                stroke_width: 1,
            };
            ctx.draw_series(DashedLineSeries::new(
                [(v.x, yr.0), (v.x, yr.1)],
                6 + 2 * i as u32,
                4,
                style,
            ))?;
            entries.push((Swatch::Dashed(color), v.label.clone()));
        }
        if empty {
            let style = ("sans-serif", 18).into_font().color(&BLACK);
            let at = ((xr.0 + xr.1) / 2.0, 0.5);
            ctx.draw_series([Text::new("no finite values to show", at, style)])?;
        }
        legend_panel(&side, &entries)?;
        Ok(())
    })
}

/// One branch of a root locus: eigenvalue `re + j im` at each speed.
#[derive(Clone, Debug, PartialEq)]
pub struct LocusBranch {
    /// Legend text (e.g. the mode label).
    pub label: String,
    /// `(speed, re, im)` points in speed order.
    pub points: Vec<(f64, f64, f64)>,
}

/// Draws a root locus (Re λ horizontal, Im λ vertical, both in the units given by
/// `x_label`/`y_label`): each branch a thin grey line with points coloured by speed (dark blue
/// at the lowest speed to yellow at the highest), its start marked with a square; a colour bar
/// on the right gives the speed scale in m/s and km/h.
pub fn root_locus(path: &Path, title: &str, branches: &[LocusBranch]) -> Result<(), PlotError> {
    let pts = || branches.iter().flat_map(|b| b.points.iter());
    let (Some(xr), Some(yr), Some(sr)) = (
        axis_range(pts().map(|p| p.1).chain([0.0]), 0.05),
        axis_range(pts().map(|p| p.2), 0.05),
        axis_range(pts().map(|p| p.0), 0.0),
    ) else {
        return Err(PlotError::NoData {
            path: path.to_owned(),
        });
    };
    draw(path, (1000, 700), |root| {
        let (main, bar) = root.split_horizontally(1000 - 170);
        let mut ctx = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
        ctx.configure_mesh()
            .x_desc("Re λ [1/s]")
            .y_desc("Im λ [rad/s]")
            .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
            .y_label_formatter(&|v| tick(*v, yr.1 - yr.0))
            .light_line_style(BLACK.mix(0.06))
            .draw()?;
        ctx.draw_series(LineSeries::new(
            [(0.0, yr.0), (0.0, yr.1)],
            BLACK.stroke_width(1),
        ))?;
        for b in branches {
            let line: Vec<(f64, f64)> = b.points.iter().map(|p| (p.1, p.2)).collect();
            for piece in pieces(&line) {
                ctx.draw_series(LineSeries::new(piece, BLACK.mix(0.25)))?;
            }
            ctx.draw_series(
                b.points
                    .iter()
                    .filter(|p| p.1.is_finite() && p.2.is_finite())
                    .map(|p| Circle::new((p.1, p.2), 2, speed_color(p.0, sr).filled())),
            )?;
            if let Some(p) = b.points.iter().find(|p| p.1.is_finite() && p.2.is_finite()) {
                ctx.draw_series([Rectangle::new(
                    [(p.1, p.2), (p.1, p.2)],
                    BLACK.stroke_width(1),
                )])?;
                let style = ("sans-serif", 13).into_font().color(&BLACK);
                if p.2 >= 0.0 && !b.label.is_empty() {
                    ctx.draw_series([Text::new(b.label.clone(), (p.1, p.2), style)])?;
                }
            }
        }
        // The colour bar, labelled in m/s and km/h.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(57)
            .margin_right(5)
            .y_label_area_size(0)
            .right_y_label_area_size(125)
            .build_cartesian_2d(0.0..1.0, sr.0..sr.1)?;
        cb.configure_mesh()
            .disable_x_axis()
            .disable_x_mesh()
            .disable_y_mesh()
            .y_desc("speed")
            .y_label_formatter(&|v| {
                format!(
                    "{} m/s ({} km/h)",
                    tick(*v, sr.1 - sr.0),
                    tick(kmh(*v), kmh(sr.1 - sr.0))
                )
            })
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()?;
        let n = 100;
        let h = (sr.1 - sr.0) / n as f64;
        cb.draw_series((0..n).map(|i| {
            let lo = sr.0 + h * i as f64;
            Rectangle::new(
                [(0.0, lo), (1.0, lo + h)],
                speed_color(lo + h / 2.0, sr).filled(),
            )
        }))?;
        Ok(())
    })
}

/// The stability of one map cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Zone {
    /// All eigenvalues in the left half plane.
    Stable,
    /// An unstable complex pair (snaking).
    Oscillatory,
    /// An unstable real eigenvalue.
    Divergent,
    /// Both.
    Both,
}

impl Zone {
    fn color(self) -> RGBColor {
        match self {
            Zone::Stable => RGBColor(214, 239, 214),
            Zone::Oscillatory => RGBColor(250, 205, 180),
            Zone::Divergent => RGBColor(190, 210, 245),
            Zone::Both => RGBColor(215, 190, 235),
        }
    }
    fn name(self) -> &'static str {
        match self {
            Zone::Stable => "stable",
            Zone::Oscillatory => "oscillatory unstable",
            Zone::Divergent => "divergent unstable",
            Zone::Both => "oscillatory + divergent",
        }
    }
}

/// A map over a grid: `zones[iy][ix]` and the stability margin `max_real[iy][ix]`
/// (`max Re λ`) at `(xs[ix], ys[iy])`.
#[derive(Clone, Debug, PartialEq)]
pub struct MapGrid {
    /// Legend text of this grid's boundary curve (e.g. `"f = 1.7 m, mc = 1200 kg"`).
    pub label: String,
    /// Horizontal grid values, increasing.
    pub xs: Vec<f64>,
    /// Vertical grid values, increasing.
    pub ys: Vec<f64>,
    /// Region per cell.
    pub zones: Vec<Vec<Zone>>,
    /// `max Re λ` per cell (its zero contour is the stability boundary).
    pub max_real: Vec<Vec<f64>>,
}

/// Draws a stability map: the cells of `grids[0]` coloured by region, and for every grid the
/// boundary `max Re λ = 0` (linearly interpolated marching squares) as a labelled curve —
/// Pacejka's Fig. 1.30 with one curve per variant.
pub fn stability_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    grids: &[MapGrid],
) -> Result<(), PlotError> {
    let no_data = || PlotError::NoData {
        path: path.to_owned(),
    };
    let g0 = grids.first().ok_or_else(no_data)?;
    let (Some(xr), Some(yr)) = (
        axis_range(grids.iter().flat_map(|g| g.xs.iter().copied()), 0.0),
        axis_range(grids.iter().flat_map(|g| g.ys.iter().copied()), 0.0),
    ) else {
        return Err(no_data());
    };
    draw(path, (900 + LEGEND_WIDTH, 650), |root| {
        let (main, side) = root.split_horizontally(900);
        let mut ctx = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)?;
        // Cells: each grid point owns the rectangle between the midpoints to its neighbours.
        let ex = edges(&g0.xs);
        let ey = edges(&g0.ys);
        let mut seen = Vec::new();
        for (iy, row) in g0.zones.iter().enumerate().take(g0.ys.len()) {
            for (ix, z) in row.iter().enumerate().take(g0.xs.len()) {
                let c = z.color();
                ctx.draw_series([Rectangle::new(
                    [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                    c.filled(),
                )])?;
                if !seen.contains(z) {
                    seen.push(*z);
                }
            }
        }
        ctx.configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .x_label_formatter(&|v| tick(*v, xr.1 - xr.0))
            .y_label_formatter(&|v| tick(*v, yr.1 - yr.0))
            .light_line_style(BLACK.mix(0.0))
            .bold_line_style(BLACK.mix(0.12))
            .draw()?;
        seen.sort_by_key(|z| *z as u8);
        let mut entries: Vec<(Swatch, String)> = seen
            .iter()
            .map(|z| (Swatch::Patch(z.color()), z.name().to_owned()))
            .collect();
        for (i, g) in grids.iter().enumerate() {
            let color = if grids.len() == 1 {
                BLACK.to_rgba()
            } else {
                palette(i).to_rgba()
            };
            let style = color.stroke_width(2);
            for s in zero_contour(&g.xs, &g.ys, &g.max_real) {
                ctx.draw_series(LineSeries::new([s.0, s.1], style))?;
            }
            let label = if g.label.is_empty() {
                "stability boundary"
            } else {
                &g.label
            };
            entries.push((Swatch::Line(color), label.to_owned()));
        }
        legend_panel(&side, &entries)?;
        Ok(())
    })
}

/// Segments of the contour `v = 0` of the grid function `v[iy][ix]` over `xs × ys`, by
/// marching squares with linear interpolation along cell edges. A cell whose four corners
/// straddle zero in the saddle pattern is resolved by the sign of the centre (mean) value.
/// Non-finite corners skip the cell.
pub fn zero_contour(xs: &[f64], ys: &[f64], v: &[Vec<f64>]) -> Vec<((f64, f64), (f64, f64))> {
    let mut segs = Vec::new();
    let at = |ix: usize, iy: usize| {
        v.get(iy)
            .and_then(|r| r.get(ix))
            .copied()
            .unwrap_or(f64::NAN)
    };
    for iy in 0..ys.len().saturating_sub(1) {
        for ix in 0..xs.len().saturating_sub(1) {
            // Corners counter-clockwise: (x0,y0), (x1,y0), (x1,y1), (x0,y1).
            let c = [(ix, iy), (ix + 1, iy), (ix + 1, iy + 1), (ix, iy + 1)];
            let val: Vec<f64> = c.iter().map(|&(i, j)| at(i, j)).collect();
            if val.iter().any(|x| !x.is_finite()) {
                continue;
            }
            let pos = |k: usize| val[k] >= 0.0;
            // Crossing points on the edges k -> k+1.
            let mut cross = Vec::new();
            for k in 0..4 {
                let k1 = (k + 1) % 4;
                if pos(k) != pos(k1) {
                    let t = val[k] / (val[k] - val[k1]);
                    let (p0, p1) = ((xs[c[k].0], ys[c[k].1]), (xs[c[k1].0], ys[c[k1].1]));
                    cross.push((k, (p0.0 + t * (p1.0 - p0.0), p0.1 + t * (p1.1 - p0.1))));
                }
            }
            match cross.len() {
                2 => segs.push((cross[0].1, cross[1].1)),
                4 => {
                    // Saddle: corners 0 and 2 share a sign. If the centre has that sign, they
                    // are connected through it, so the segments cut off corners 1 and 3.
                    let centre = val.iter().sum::<f64>() / 4.0;
                    if (centre >= 0.0) == pos(0) {
                        segs.push((cross[0].1, cross[1].1));
                        segs.push((cross[2].1, cross[3].1));
                    } else {
                        segs.push((cross[3].1, cross[0].1));
                        segs.push((cross[1].1, cross[2].1));
                    }
                }
                _ => {}
            }
        }
    }
    segs
}
