//! Two-parameter stability maps (e.g. Pacejka's Fig. 1.30: caravan axle stiffness `C3` against
//! speed `V`): the stability verdict on a grid, with unstable cells classified as oscillatory
//! or divergent, computed in parallel.

use crate::core::CoreError;
use ctc_runtime::Model;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::modes::{DEFAULT_NEUTRAL_TOL, check_nonneg, contribution};
use super::progress::{Progress, Reporter};
use super::{LinearError, linspace};
use crate::core::eigen::EigenSolver;
use crate::core::linearize::{
    DEFAULT_EQUILIBRIUM_TOL, Linearizer, inf_norm, param_index, speed_index,
};

/// One axis of a map: a parameter (possibly the speed) and its values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The parameter's name.
    pub param: String,
    /// Its values, in plotting order.
    pub values: Vec<f64>,
}

impl Axis {
    /// An axis over the given values.
    pub fn new(param: impl Into<String>, values: Vec<f64>) -> Self {
        Self {
            param: param.into(),
            values,
        }
    }

    /// `count ≥ 2` equally spaced values from `lo` to `hi` inclusive (`lo < hi`, finite).
    pub fn linspace(
        param: impl Into<String>,
        lo: f64,
        hi: f64,
        count: usize,
    ) -> Result<Self, LinearError> {
        let param = param.into();
        let values = linspace(lo, hi, count, &format!("axis `{param}`"))?;
        Ok(Self { param, values })
    }
}

/// The stability of one map cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Region {
    /// Every eigenvalue has `Re λ < 0` (up to neutral ones, see
    /// [`super::EigenSettings::neutral_tol`]).
    Stable,
    /// Only complex pairs have `Re λ ≥ 0` (snaking).
    Oscillatory,
    /// Only real eigenvalues have `λ ≥ 0` (growth without oscillation). This includes, beyond
    /// Pacejka's divergence boundary `a_n = 0` (a real root through zero), cells where an
    /// unstable complex pair has split into two unstable real roots; the boundaries themselves
    /// are [`super::CriticalSpeeds::oscillatory`] and [`super::CriticalSpeeds::divergent`].
    Divergent,
    /// Both a complex pair and a real eigenvalue are unstable.
    OscillatoryDivergent,
}

impl Region {
    /// Whether a complex pair is unstable.
    pub fn is_oscillatory(self) -> bool {
        matches!(self, Region::Oscillatory | Region::OscillatoryDivergent)
    }
    /// Whether a real eigenvalue is unstable.
    pub fn is_divergent(self) -> bool {
        matches!(self, Region::Divergent | Region::OscillatoryDivergent)
    }
}

/// A stability map over `x × y`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StabilityMap {
    /// The horizontal axis.
    pub x: Axis,
    /// The vertical axis.
    pub y: Axis,
    /// `regions[iy][ix]`: the region at `(x.values[ix], y.values[iy])`.
    pub regions: Vec<Vec<Region>>,
    /// `max_real[iy][ix]`: `max Re λ` over all eigenvalues there.
    pub max_real: Vec<Vec<f64>>,
}

/// Settings of a stability map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MapSettings {
    /// See [`super::EigenSettings::neutral_tol`] (default 1e-8).
    pub neutral_tol: f64,
    /// See [`super::EigenSettings::equilibrium_tol`] (default 1e-9).
    pub equilibrium_tol: f64,
}

impl Default for MapSettings {
    fn default() -> Self {
        Self {
            neutral_tol: DEFAULT_NEUTRAL_TOL,
            equilibrium_tol: DEFAULT_EQUILIBRIUM_TOL,
        }
    }
}

/// The stability map of `model` over the parameters `x.param` and `y.param` (either may be the
/// speed parameter; the other parameters, and the speed if neither axis is it, come from
/// `params`), with default settings and no progress report.
pub fn stability_map(
    model: &dyn Model,
    params: &[f64],
    x: &Axis,
    y: &Axis,
) -> Result<StabilityMap, LinearError> {
    stability_map_with(
        model,
        params,
        x,
        y,
        &MapSettings::default(),
        Progress::Silent,
    )
}

/// [`stability_map`] with explicit settings and progress (one tick per row of `y`). Rows are
/// computed in parallel on rayon's global pool, eigenvalues only; the first error (in row
/// order) is returned.
pub fn stability_map_with(
    model: &dyn Model,
    params: &[f64],
    x: &Axis,
    y: &Axis,
    settings: &MapSettings,
    progress: Progress<'_>,
) -> Result<StabilityMap, LinearError> {
    check_nonneg("neutral_tol", settings.neutral_tol)?;
    let ix = param_index(model, &x.param)?;
    let iy = param_index(model, &y.param)?;
    if ix == iy {
        return Err(LinearError::BadAxis {
            param: x.param.clone(),
            reason: "both axes of a map vary it; choose two different parameters",
        });
    }
    for axis in [x, y] {
        if axis.values.is_empty() {
            return Err(LinearError::InvalidRange {
                what: format!("axis `{}`", axis.param),
                reason: "no values given".into(),
            });
        }
    }
    let is = speed_index(model)?;
    Linearizer::new(model, params, settings.equilibrium_tol)?;
    let reporter = Reporter::start(progress, y.values.len(), "stability map");
    let rows = y
        .values
        .par_iter()
        .map_init(
            || {
                let lin = Linearizer::new(model, params, settings.equilibrium_tol);
                let n = model.info().n();
                (lin, EigenSolver::new(n, false))
            },
            |(lin, solver), &yv| {
                let lin = lin.as_mut().map_err(|e| e.clone())?;
                let row = cells(lin, solver, ix, iy, is, &x.values, yv, settings.neutral_tol)?;
                reporter.tick();
                Ok(row)
            },
        )
        .collect::<Result<Vec<_>, LinearError>>()?;
    let (regions, max_real) = rows.into_iter().unzip();
    Ok(StabilityMap {
        x: x.clone(),
        y: y.clone(),
        regions,
        max_real,
    })
}

/// One row of the map: `y = yv` fixed, every `x`.
#[allow(clippy::too_many_arguments)]
fn cells(
    lin: &mut Linearizer<'_>,
    solver: &mut EigenSolver,
    ix: usize,
    iy: usize,
    is: usize,
    xs: &[f64],
    yv: f64,
    neutral_tol: f64,
) -> Result<(Vec<Region>, Vec<f64>), LinearError> {
    let n = lin.n();
    let mut speed = f64::NAN;
    if iy == is {
        speed = yv;
    } else {
        lin.set_param(iy, yv)?;
    }
    let mut regions = Vec::with_capacity(xs.len());
    let mut max_real = Vec::with_capacity(xs.len());
    for &xv in xs {
        if ix == is {
            speed = xv;
        } else {
            lin.set_param(ix, xv)?;
        }
        let v = if speed.is_nan() { lin.speed() } else { speed };
        let j = lin.eval(v)?;
        let zero = neutral_tol * inf_norm(j, n);
        solver
            .solve(j)
            .map_err(|_| LinearError::Core(CoreError::NoConvergence { speed: Some(v) }))?;
        solver.predict_from_last();
        let (mut osc, mut div, mut top) = (false, false, f64::NEG_INFINITY);
        for l in &solver.values {
            top = top.max(l.re);
            if contribution(*l, zero) >= 0.0 {
                if l.im != 0.0 {
                    osc = true;
                } else {
                    div = true;
                }
            }
        }
        regions.push(match (osc, div) {
            (false, false) => Region::Stable,
            (true, false) => Region::Oscillatory,
            (false, true) => Region::Divergent,
            (true, true) => Region::OscillatoryDivergent,
        });
        max_real.push(top);
    }
    Ok((regions, max_real))
}
