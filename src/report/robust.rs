//! The report of `ctc robust`: the distribution of the critical speed over Monte Carlo samples
//! of the varied parameters ([`RobustReport`]).

use ctc_runtime::Model;
use serde::Serialize;

use crate::core::kmh;
use crate::linear::{
    self, CriticalSettings, LinearError, MonteCarlo, Outcome, Progress, Variation,
};

/// Summary statistics of the critical speed [km/h] over the samples that have one.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CriticalStats {
    /// The sample mean.
    pub mean: f64,
    /// The sample standard deviation (`n − 1` in the denominator; 0 for one sample).
    pub sd: f64,
    /// The 1 % quantile (linear interpolation between order statistics).
    pub q01: f64,
    /// The 5 % quantile.
    pub q05: f64,
    /// The median.
    pub q50: f64,
    /// The 95 % quantile.
    pub q95: f64,
    /// The 99 % quantile.
    pub q99: f64,
}

/// `ctc robust --json` (and `robust.json` in `--out`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustReport {
    /// The model's name.
    pub model: String,
    /// The number of samples drawn.
    pub samples: usize,
    /// The samples whose values satisfy the model's `require` conditions.
    pub valid: usize,
    /// The samples that violate a `require` condition (counted, not analysed).
    pub invalid: usize,
    /// The critical speed over the valid samples that have one, or null if none has.
    pub critical_kmh: Option<CriticalStats>,
    /// The fraction of the valid samples whose critical speed is below `--limit-kmh` (a sample
    /// without a critical speed in the range is not below it), or null without a limit or
    /// without valid samples.
    pub p_below_limit: Option<f64>,
    /// The valid samples without a critical speed in the searched range.
    pub no_crossing: usize,
    /// The critical speed of every sample that has one [km/h], in sample order (not in the
    /// JSON; for the histogram and the CSV).
    #[serde(skip)]
    pub values_kmh: Vec<f64>,
    /// The raw samples (not in the JSON; for the CSV).
    #[serde(skip)]
    pub run: MonteCarlo,
}

/// The quantile `q ∈ [0, 1]` of the sorted `xs` (linear interpolation, Hyndman–Fan type 7).
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    let h = (xs.len() - 1) as f64 * q;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(xs.len() - 1);
    xs[lo] + frac * (xs[hi] - xs[lo])
}

/// The statistics of `xs` (not empty).
pub fn stats(xs: &[f64]) -> CriticalStats {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = if xs.len() > 1 {
        (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    CriticalStats {
        mean,
        sd,
        q01: quantile(&sorted, 0.01),
        q05: quantile(&sorted, 0.05),
        q50: quantile(&sorted, 0.50),
        q95: quantile(&sorted, 0.95),
        q99: quantile(&sorted, 0.99),
    }
}

/// The Monte Carlo run of `model` (named `name`) at `params` with `variations`, `samples`
/// samples from `seed`, each critical speed searched over `range`; `limit_kmh` for
/// `p_below_limit`.
#[allow(clippy::too_many_arguments)]
pub fn robust(
    model: &dyn Model,
    name: &str,
    params: &[f64],
    variations: &[Variation],
    (samples, seed): (usize, u64),
    range: (f64, f64),
    limit_kmh: Option<f64>,
    progress: Progress<'_>,
) -> Result<RobustReport, LinearError> {
    let settings = CriticalSettings {
        speed_min: range.0,
        speed_max: range.1,
        ..CriticalSettings::default()
    };
    let run = linear::monte_carlo(
        model, params, variations, samples, seed, &settings, progress,
    )?;
    let invalid = run
        .outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Invalid))
        .count();
    let no_crossing = run
        .outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::NoCrossing))
        .count();
    let values_kmh: Vec<f64> = run
        .outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Critical(v) => Some(kmh(*v)),
            _ => None,
        })
        .collect();
    let valid = samples - invalid;
    let p_below_limit = match limit_kmh {
        Some(l) if valid > 0 => {
            Some(values_kmh.iter().filter(|&&v| v < l).count() as f64 / valid as f64)
        }
        _ => None,
    };
    Ok(RobustReport {
        model: name.to_owned(),
        samples,
        valid,
        invalid,
        critical_kmh: (!values_kmh.is_empty()).then(|| stats(&values_kmh)),
        p_below_limit,
        no_crossing,
        values_kmh,
        run,
    })
}
