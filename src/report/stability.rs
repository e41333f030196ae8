//! The reports of the linear-stability commands (`analyze`, `critical`, `sweep`, `map`), their
//! builders, and the policies they apply: the default speed range, the Routh–Hurwitz
//! cross-check speeds.

use ctc_runtime::Model;
use serde::Serialize;

use super::Grid;
use crate::linear::{
    self, CriticalSettings, CriticalSpeeds, Crossing, LinearError, Progress, Region, SpeedPoint,
    SweepPoint,
};

/// The default critical-speed search range `(from, to)` [m/s]: 1 to 100 m/s (3.6 to 360
/// km/h); zero speed is singular for tyre models.
pub const DEFAULT_RANGE: (f64, f64) = (1.0, 100.0);

/// The model's speed parameter, `""` for a model without one (the analyses have already
/// refused such a model when a report is built).
fn speed_param(model: &dyn Model) -> String {
    model.info().speed.unwrap_or_default().to_owned()
}

// ---------------------------------------------------------------------------------------------
// analyze

/// `ctc analyze --json` (and `analysis.json` in `--out`): eigenvalues and modes against speed,
/// the crossings of the stability boundary in the range, and the Routh–Hurwitz cross-check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnalyzeReport {
    /// The model's name (snake case, as `ctc models` lists it).
    pub model: String,
    /// The name of the model's speed parameter (e.g. `vx`).
    pub speed_param: String,
    /// The eigen-analysis at each speed of the grid, by increasing speed.
    pub points: Vec<SpeedPoint>,
    /// The first destabilising crossing in the speed range (the first crossing whenever the
    /// system is stable at the lowest speed), or null.
    pub critical: Option<Crossing>,
    /// Every crossing of `max Re λ = 0` in the range, by increasing speed.
    pub crossings: Vec<Crossing>,
    /// Whether the system is stable at the lowest speed of the grid.
    pub stable_at_min: bool,
    /// Whether the system is stable at the highest speed of the grid.
    pub stable_at_max: bool,
    /// Routh–Hurwitz against the eigenvalues at the speeds of [`hurwitz_checks`].
    pub hurwitz: Vec<HurwitzCheck>,
}

/// Routh–Hurwitz against the eigenvalues at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HurwitzCheck {
    /// The speed [m/s].
    pub speed: f64,
    /// The Hurwitz verdict: every coefficient and Hurwitz determinant positive.
    pub hurwitz_stable: bool,
    /// The eigenvalue verdict: `max Re λ < 0`.
    pub eigen_stable: bool,
    /// `hurwitz_stable == eigen_stable`.
    pub agree: bool,
    /// The failing conditions, `"a3"` (`a_3 ≤ 0`) or `"H3"` (`H_3 ≤ 0`), in order.
    pub violated: Vec<String>,
}

/// The default speeds of `ctc analyze`: from a third of the critical speed to twice it, rounded
/// outward to multiples of 5 m/s (at least [`DEFAULT_RANGE`]'s lower end and 5 m/s wide), 251
/// points; [`DEFAULT_RANGE`] in 199 points if there is no critical speed there.
pub fn default_speed_grid(model: &dyn Model, params: &[f64]) -> Result<Grid, LinearError> {
    Ok(match linear::critical_speed(model, params)? {
        Some(c) => {
            let lo = ((c.speed / 3.0 / 5.0).floor() * 5.0).max(DEFAULT_RANGE.0);
            let hi = ((2.0 * c.speed / 5.0).ceil() * 5.0).max(lo + 5.0);
            Grid { lo, hi, n: 251 }
        }
        None => Grid {
            lo: DEFAULT_RANGE.0,
            hi: DEFAULT_RANGE.1,
            n: 199,
        },
    })
}

/// The analysis of `model` (named `name`) with parameters `params` at the speeds of `grid`:
/// eigenvalues and modes at every speed; the crossings searched over `[lo, hi]` with at least
/// 100 samples (none for a single speed, whose stability is that of the point); Routh–Hurwitz
/// as [`hurwitz_checks`] places it.
pub fn analyze(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    grid: &Grid,
) -> Result<AnalyzeReport, LinearError> {
    let points = linear::eigen_sweep(model, params, &grid.values())?;
    let crit = if grid.n == 1 {
        // A single speed: no range to search, no crossing; stable as the point is.
        let stable = points.first().is_some_and(|pt| pt.stable);
        CriticalSpeeds {
            crossings: Vec::new(),
            oscillatory: Vec::new(),
            divergent: Vec::new(),
            speed_min: grid.lo,
            speed_max: grid.hi,
            stable_at_min: stable,
            stable_at_max: stable,
        }
    } else {
        let settings = CriticalSettings {
            speed_min: grid.lo,
            speed_max: grid.hi,
            samples: grid.n.max(100),
            ..CriticalSettings::default()
        };
        linear::critical_speeds(model, params, &settings)?
    };
    let hurwitz = hurwitz_checks(model, params, &points, &crit)?;
    Ok(AnalyzeReport {
        model: name.to_owned(),
        speed_param: speed_param(model),
        critical: crit.first().cloned(),
        crossings: crit.crossings,
        stable_at_min: crit.stable_at_min,
        stable_at_max: crit.stable_at_max,
        points,
        hurwitz,
    })
}

/// The Routh–Hurwitz cross-check policy: at five speeds spread over the table
/// ([`sample_indices`], the speeds the text summary shows) and on both sides of every crossing
/// (2 % below and above it, where inside the searched range), by increasing speed.
pub fn hurwitz_checks(
    model: &dyn Model,
    params: &[f64],
    points: &[SpeedPoint],
    crit: &CriticalSpeeds,
) -> Result<Vec<HurwitzCheck>, LinearError> {
    let mut speeds: Vec<f64> = sample_indices(points.len(), 5)
        .map(|i| points[i].speed)
        .collect();
    for c in &crit.crossings {
        for v in [0.98 * c.speed, 1.02 * c.speed] {
            if v >= crit.speed_min && v <= crit.speed_max {
                speeds.push(v);
            }
        }
    }
    speeds.sort_by(f64::total_cmp);
    speeds
        .into_iter()
        .map(|v| {
            let r = linear::hurwitz_at(model, params, v)?;
            Ok(HurwitzCheck {
                speed: v,
                hurwitz_stable: r.hurwitz_stable,
                eigen_stable: r.eigen_stable,
                agree: r.agree,
                violated: r.violated,
            })
        })
        .collect()
}

/// `count` indices spread evenly over `0..len` (first and last included), without repeats.
pub fn sample_indices(len: usize, count: usize) -> impl Iterator<Item = usize> {
    let mut v: Vec<usize> = if len <= count {
        (0..len).collect()
    } else {
        (0..count)
            .map(|k| (k * (len - 1) + (count - 1) / 2) / (count - 1))
            .collect()
    };
    v.dedup();
    v.into_iter()
}

// ---------------------------------------------------------------------------------------------
// critical

/// `ctc critical --json`: the crossings of the stability boundary in a speed range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalReport {
    /// The model's name.
    pub model: String,
    /// The name of the model's speed parameter.
    pub speed_param: String,
    /// The searched speed range `[from, to]` [m/s].
    pub range: [f64; 2],
    /// Every crossing of `max Re λ = 0` in the range, by increasing speed.
    pub crossings: Vec<Crossing>,
    /// The first destabilising crossing, or null.
    pub critical: Option<Crossing>,
    /// Whether the system is stable at the lower end of the range.
    pub stable_at_min: bool,
    /// Whether the system is stable at the upper end of the range.
    pub stable_at_max: bool,
}

/// The crossings of `model` over the speeds `range` (default search settings otherwise).
pub fn critical(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    range: (f64, f64),
) -> Result<CriticalReport, LinearError> {
    let settings = CriticalSettings {
        speed_min: range.0,
        speed_max: range.1,
        ..CriticalSettings::default()
    };
    let crit = linear::critical_speeds(model, params, &settings)?;
    Ok(CriticalReport {
        model: name.to_owned(),
        speed_param: speed_param(model),
        range: [range.0, range.1],
        critical: crit.first().cloned(),
        crossings: crit.crossings,
        stable_at_min: crit.stable_at_min,
        stable_at_max: crit.stable_at_max,
    })
}

// ---------------------------------------------------------------------------------------------
// sweep

/// `ctc sweep --json` (and `sweep.json` in `--out`): the critical speeds against a parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepReport {
    /// The model's name.
    pub model: String,
    /// The name of the model's speed parameter.
    pub speed_param: String,
    /// The swept parameter.
    pub param: String,
    /// The speed range `[from, to]` [m/s] searched at every value.
    pub range: [f64; 2],
    /// One critical-speed search per value, in the order of the values.
    pub points: Vec<SweepPoint>,
}

/// The critical speeds of `model` over `range` at each of `values` of `param`.
pub fn sweep(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    param: &str,
    values: &[f64],
    range: (f64, f64),
    progress: Progress<'_>,
) -> Result<SweepReport, LinearError> {
    let settings = CriticalSettings {
        speed_min: range.0,
        speed_max: range.1,
        ..CriticalSettings::default()
    };
    let sw = linear::critical_speed_sweep_with(model, params, param, values, &settings, progress)?;
    Ok(SweepReport {
        model: name.to_owned(),
        speed_param: speed_param(model),
        param: param.to_owned(),
        range: [range.0, range.1],
        points: sw.points,
    })
}

// ---------------------------------------------------------------------------------------------
// map

/// One map of `ctc map --json` besides the base one: the parameters with overrides.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapVariant {
    /// The variant as given (`--variant f=2.0,mc=1600`).
    pub label: String,
    /// Its overrides, `NAME=VALUE` each.
    pub overrides: Vec<String>,
    /// `regions[iy][ix]` of this variant.
    pub regions: Vec<Vec<Region>>,
    /// `max_real[iy][ix]`: `max Re λ` [1/s] there.
    pub max_real: Vec<Vec<f64>>,
}

/// `ctc map --json` (and `map.json` in `--out`): stability over two parameters.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MapReport {
    /// The model's name.
    pub model: String,
    /// The name of the model's speed parameter.
    pub speed_param: String,
    /// The horizontal axis: a parameter and its values.
    pub x: linear::Axis,
    /// The vertical axis.
    pub y: linear::Axis,
    /// `regions[iy][ix]` of the base parameters, at `(x.values[ix], y.values[iy])`.
    pub regions: Vec<Vec<Region>>,
    /// `max_real[iy][ix]`: `max Re λ` [1/s] over all eigenvalues there (base parameters).
    pub max_real: Vec<Vec<f64>>,
    /// The maps of the variants, in the order given.
    pub variants: Vec<MapVariant>,
}

/// The stability map of `model` over `x × y` for the base `params` and for each variant
/// `(label, overrides, parameter values)`.
pub fn map(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    (x, y): (&linear::Axis, &linear::Axis),
    variants: Vec<(String, Vec<String>, Vec<f64>)>,
    progress: Progress<'_>,
) -> Result<MapReport, LinearError> {
    let settings = linear::MapSettings::default();
    let base = linear::stability_map_with(model, params, x, y, &settings, progress)?;
    let mut maps = Vec::with_capacity(variants.len());
    for (label, overrides, p) in variants {
        let m = linear::stability_map_with(model, &p, x, y, &settings, progress)?;
        maps.push(MapVariant {
            label,
            overrides,
            regions: m.regions,
            max_real: m.max_real,
        });
    }
    Ok(MapReport {
        model: name.to_owned(),
        speed_param: speed_param(model),
        x: base.x,
        y: base.y,
        regions: base.regions,
        max_real: base.max_real,
        variants: maps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_indices_cover_both_ends() {
        assert_eq!(
            sample_indices(251, 5).collect::<Vec<_>>(),
            vec![0, 63, 125, 188, 250]
        );
        assert_eq!(sample_indices(3, 5).collect::<Vec<_>>(), vec![0, 1, 2]);
        assert_eq!(sample_indices(0, 5).count(), 0);
    }
}
