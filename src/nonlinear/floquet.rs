//! Floquet multipliers of a periodic orbit — the eigenvalues of its monodromy matrix — and the
//! orbit's stability.

use serde::{Deserialize, Serialize};

use super::error::Result;
use super::linalg::{C64, eigenvalues};

/// The Floquet multipliers `μᵢ` of a periodic orbit `x(t + T) = x(t)`: the eigenvalues of the
/// monodromy matrix `M = ∂φ(T, x₀)/∂x₀`.
///
/// One multiplier of an autonomous system's orbit is exactly 1 (perturbations along the orbit
/// neither grow nor decay); it is identified as the multiplier closest to 1. The orbit is
/// (linearly, orbitally) **stable** when every other multiplier lies strictly inside the unit
/// circle, `|μᵢ| < 1`, and unstable when one lies outside.
///
/// The decision is three-valued, because the multipliers are only known to their accuracy
/// ([`Floquet::tolerance`]): a non-trivial multiplier with `||μ| − 1| ≤ tolerance` is
/// **neutral** — its side of the unit circle is noise (a centre family of cycles, as every
/// cycle of a linear model is, has such a multiplier `1 ± 10⁻¹³`). Then `stable` is `None`
/// (undecided), unless another multiplier is confidently outside (`|μ| > 1 + tolerance`), which
/// makes the orbit unstable whatever the neutral one does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Floquet {
    /// The multipliers as `[re, im]`, sorted by decreasing modulus (ties: by decreasing real
    /// part, then decreasing imaginary part).
    pub multipliers: Vec<[f64; 2]>,
    /// Index into `multipliers` of the trivial multiplier (the one closest to 1).
    pub trivial: usize,
    /// `|μ_trivial − 1|`: how well the numerics reproduce the exact unit multiplier.
    pub trivial_error: f64,
    /// The largest modulus among the non-trivial multipliers (0 for a 1-state system).
    pub max_nontrivial: f64,
    /// The multipliers' accuracy, `10 · max(trivial_error, 100 ε)` (`ε` the machine epsilon):
    /// the error of the exactly known trivial multiplier measures that of the others, with a
    /// margin of 10 and a floor of `100 ε` for the rounding of the eigenvalue solver.
    pub tolerance: f64,
    /// The number of non-trivial multipliers within `tolerance` of the unit circle.
    pub neutral: usize,
    /// `Some(true)`: every non-trivial multiplier is inside the unit circle by more than
    /// `tolerance`; `Some(false)`: one is outside by more than `tolerance`; `None`: undecided
    /// (some are neutral, none is confidently outside). Serialised as `true`/`false`/`null`.
    pub stable: Option<bool>,
}

impl Floquet {
    /// The multipliers of the column-major `n × n` monodromy matrix `m`.
    pub fn from_monodromy(m: &[f64], n: usize) -> Result<Floquet> {
        let mut mu: Vec<C64> = eigenvalues(m, n)?;
        mu.sort_by(|a, b| {
            b.norm()
                .total_cmp(&a.norm())
                .then(b.re.total_cmp(&a.re))
                .then(b.im.total_cmp(&a.im))
        });
        let one = C64::new(1.0, 0.0);
        let trivial = (0..mu.len())
            .min_by(|&i, &j| (mu[i] - one).norm().total_cmp(&(mu[j] - one).norm()))
            .unwrap_or(0);
        let max_nontrivial = mu
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != trivial)
            .fold(0.0_f64, |m, (_, z)| m.max(z.norm()));
        let trivial_error = mu.get(trivial).map_or(f64::INFINITY, |z| (z - one).norm());
        let tolerance = 10.0 * trivial_error.max(100.0 * f64::EPSILON);
        let nontrivial = || {
            mu.iter()
                .enumerate()
                .filter(|(i, _)| *i != trivial)
                .map(|(_, z)| z.norm())
        };
        let neutral = nontrivial()
            .filter(|r| (r - 1.0).abs() <= tolerance)
            .count();
        let stable = if nontrivial().any(|r| r > 1.0 + tolerance) {
            Some(false)
        } else if neutral > 0 {
            None
        } else {
            Some(true)
        };
        Ok(Floquet {
            multipliers: mu.iter().map(|z| [z.re, z.im]).collect(),
            trivial,
            trivial_error,
            max_nontrivial,
            tolerance,
            neutral,
            stable,
        })
    }
}
