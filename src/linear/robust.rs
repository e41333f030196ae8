//! Tolerances by Monte Carlo: the distribution of the critical speed when parameters vary
//! randomly. Each sample draws its values from its own random stream, seeded by
//! `(seed, sample index)` (ChaCha8, a portable and reproducible generator), so the results are
//! the same for a given seed whatever the number of threads and the order in which rayon runs
//! the samples.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Uniform};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use ctc_runtime::Model;

use super::critical::CriticalSolver;
use super::fast::FastCritical;
use super::progress::Reporter;
use super::{CriticalSettings, LinearError, Progress};
use crate::core::{CoreError, param_index, speed_index};

/// The distribution of one varied parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Dist {
    /// Uniform on `[lo, hi)`, `lo < hi`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// Normal with mean `mean` and standard deviation `sd > 0`.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
}

impl Dist {
    /// Checks the parameters (finite; `lo < hi`; `sd > 0`).
    pub fn check(&self) -> Result<(), String> {
        match *self {
            Dist::Uniform { lo, hi } if lo.is_finite() && hi.is_finite() && lo < hi => Ok(()),
            Dist::Uniform { lo, hi } => Err(format!(
                "uniform:{lo}:{hi} needs finite bounds with LO < HI"
            )),
            Dist::Normal { mean, sd } if mean.is_finite() && sd.is_finite() && sd > 0.0 => Ok(()),
            Dist::Normal { mean, sd } => Err(format!(
                "normal:{mean}:{sd} needs a finite mean and a finite SD > 0"
            )),
        }
    }

    /// The mean of the distribution.
    pub fn mean(&self) -> f64 {
        match *self {
            Dist::Uniform { lo, hi } => 0.5 * (lo + hi),
            Dist::Normal { mean, .. } => mean,
        }
    }
}

/// One varied parameter and its distribution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variation {
    /// The parameter (not the speed).
    pub param: String,
    /// Its distribution.
    pub dist: Dist,
}

/// What one sample gave.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Outcome {
    /// The critical speed [m/s].
    Critical(f64),
    /// No destabilising crossing in the searched range.
    NoCrossing,
    /// The drawn parameters violate one of the model's `require` conditions.
    Invalid,
}

/// The samples of a Monte Carlo run, in sample order, with the values drawn for each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonteCarlo {
    /// The outcome of each sample.
    pub outcomes: Vec<Outcome>,
    /// The values drawn for each sample, one per variation in the order given.
    pub draws: Vec<Vec<f64>>,
}

/// The values of sample `index` for `variations`: its own ChaCha8 stream (seed `seed`, stream
/// `index`), drawn in the order of the variations.
pub fn draw(seed: u64, index: u64, variations: &[Variation]) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    variations
        .iter()
        .map(|v| match v.dist {
            Dist::Uniform { lo, hi } => Uniform::new(lo, hi).map_or(lo, |d| d.sample(&mut rng)),
            Dist::Normal { mean, sd } => Normal::new(mean, sd).map_or(mean, |d| d.sample(&mut rng)),
        })
        .collect()
}

/// `samples` Monte Carlo samples of the critical speed of `model` (the other parameters from
/// `params`), the varied parameters drawn by [`draw`], each critical speed found as
/// [`super::critical_speeds`] finds it with `settings`; in parallel on the current rayon pool.
/// A sample whose values violate a `require` is [`Outcome::Invalid`] (counted, not dropped);
/// any other failure of a sample is the error (the first in sample order).
pub fn monte_carlo(
    model: &dyn Model,
    params: &[f64],
    variations: &[Variation],
    samples: usize,
    seed: u64,
    settings: &CriticalSettings,
    progress: Progress<'_>,
) -> Result<MonteCarlo, LinearError> {
    let speed = speed_index(model)?;
    let mut indices = Vec::with_capacity(variations.len());
    for v in variations {
        let k = param_index(model, &v.param)?;
        if k == speed {
            return Err(LinearError::BadAxis {
                param: v.param.clone(),
                reason: "it is the speed parameter, which the critical-speed search varies itself",
            });
        }
        v.dist.check().map_err(|reason| LinearError::InvalidRange {
            what: format!("distribution of `{}`", v.param),
            reason,
        })?;
        indices.push(k);
    }
    // Check the nominal set once up front so that errors do not depend on the thread schedule.
    CriticalSolver::new(model, params, settings)?;
    let reporter = Reporter::start(progress, samples, "samples");
    let results = (0..samples as u64)
        .into_par_iter()
        .map_init(
            || (FastCritical::new(model, params, settings), params.to_vec()),
            |(solver, p), i| {
                let solver = solver.as_mut().map_err(|e| e.clone())?;
                let values = draw(seed, i, variations);
                p.copy_from_slice(params);
                for (&k, &x) in indices.iter().zip(&values) {
                    p[k] = x;
                }
                p[speed] = settings.speed_min;
                let outcome = if values.iter().any(|v| !v.is_finite()) || model.validate(p).is_err()
                {
                    Outcome::Invalid
                } else {
                    for (&k, &x) in indices.iter().zip(&values) {
                        solver.set_param(k, x)?;
                    }
                    match solver.first() {
                        Ok(found) => {
                            found.map_or(Outcome::NoCrossing, |c| Outcome::Critical(c.speed))
                        }
                        // A `require` that depends on the speed, violated inside the range.
                        Err(LinearError::Core(CoreError::Invalid { .. })) => Outcome::Invalid,
                        Err(e) => return Err(e),
                    }
                };
                reporter.tick();
                Ok((outcome, values))
            },
        )
        .collect::<Result<Vec<_>, LinearError>>()?;
    let (outcomes, draws) = results.into_iter().unzip();
    Ok(MonteCarlo { outcomes, draws })
}
