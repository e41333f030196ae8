//! The Routh–Hurwitz criterion for any order: the characteristic polynomial of `J` (Householder
//! reduction to Hessenberg form, then La Budde's recursion), the Hurwitz determinants
//! `H_1 … H_n`, and a verdict checked against the eigenvalues.

use ctc_runtime::Model;
use ctc_runtime::nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::LinearError;
use crate::core::eigen::{check_matrix, eigenvalues};
use crate::core::linearize::jacobian;

/// The characteristic polynomial `det(sI − J) = a_0 sⁿ + a_1 sⁿ⁻¹ + … + a_n` of the square
/// matrix `j`, as `[a_0 = 1, a_1, …, a_n]`.
///
/// Method: `J` is reduced by Householder reflections to an upper Hessenberg matrix `H = QᵀJQ`
/// (orthogonal, so backward stable), whose characteristic polynomial is built by La Budde's
/// recursion over its leading principal submatrices (R. Rehman, I. Ipsen, "La Budde's method
/// for computing characteristic polynomials", 2011): with `p_0 = 1`, diagonal `α_i = h_ii` and
/// subdiagonal `β_i = h_i,i−1`,
///
/// `p_i(s) = (s − α_i) p_{i−1}(s) − Σ_{m=1}^{i−1} h_{i−m,i} β_i β_{i−1} ⋯ β_{i−m+1} p_{i−m−1}(s)`,
///
/// `O(n³)` in all. (Faddeev–LeVerrier is avoided: it is numerically unstable.) Note
/// `a_n = det(−J) = (−1)ⁿ det J` and `a_1 = −tr J`.
pub fn characteristic_polynomial(j: &DMatrix<f64>) -> Result<Vec<f64>, LinearError> {
    let n = check_matrix(j)?;
    if n == 0 {
        return Ok(vec![1.0]);
    }
    let h = j.clone().hessenberg().h();
    // polys[k]: the characteristic polynomial of the leading k × k block, ascending powers.
    let mut polys: Vec<Vec<f64>> = Vec::with_capacity(n + 1);
    polys.push(vec![1.0]);
    for i in 0..n {
        let prev = &polys[i];
        let mut next = vec![0.0; i + 2];
        for (k, &c) in prev.iter().enumerate() {
            next[k + 1] += c;
            next[k] -= h[(i, i)] * c;
        }
        let mut beta = 1.0;
        for m in 1..=i {
            beta *= h[(i - m + 1, i - m)];
            let w = h[(i - m, i)] * beta;
            if w != 0.0 {
                for (k, &c) in polys[i - m].iter().enumerate() {
                    next[k] -= w * c;
                }
            }
        }
        polys.push(next);
    }
    Ok(polys[n].iter().rev().copied().collect())
}

/// The Hurwitz determinants `H_1, …, H_n` of `a_0 sⁿ + … + a_n` (`a = [a_0, …, a_n]`,
/// `a_0 ≠ 0`): `H_k` is the leading `k × k` minor of the Hurwitz matrix `M_ij = a_{2j−i}`
/// (1-based, `a_k = 0` outside `0..=n`), e.g. for `n = 4`: `H_1 = a_1`, `H_2 = a_1a_2 − a_0a_3`,
/// `H_3 = a_1a_2a_3 − a_1²a_4 − a_0a_3²`, `H_4 = a_4 H_3`.
///
/// The minors are computed by LU with partial pivoting on the rescaled polynomial
/// `b_k = a_k / (a_0 σᵏ)`, `σ = max_k |a_k/a_0|^{1/k}` (roots divided by `σ`, so of order 1),
/// and scaled back, `H_k(a) = a_0ᵏ σ^{k(k+1)/2} H_k(b)`; this may overflow to `±∞` for a huge
/// `σ` and high order, but never changes a sign.
pub fn hurwitz_determinants(a: &[f64]) -> Result<Vec<f64>, LinearError> {
    let (scaled, a0, sigma) = rescale(a)?;
    let d = scaled_determinants(&scaled);
    Ok(d.iter()
        .enumerate()
        .map(|(k, &dk)| {
            let k = (k + 1) as i32;
            dk * a0.powi(k) * sigma.powi(k * (k + 1) / 2)
        })
        .collect())
}

/// Whether all roots of `a_0 sⁿ + … + a_n` have negative real parts, by Routh–Hurwitz: after
/// making `a_0 > 0`, iff every `a_k > 0` and every `H_k > 0` (signs taken on the rescaled
/// polynomial of [`hurwitz_determinants`]). A root on the imaginary axis gives "not stable".
pub fn hurwitz_stable(a: &[f64]) -> Result<bool, LinearError> {
    Ok(violations(a)?.is_empty())
}

/// The Routh–Hurwitz verdict on `J` beside the eigenvalue verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HurwitzReport {
    /// `[a_0 = 1, a_1, …, a_n]` of `det(sI − J)`.
    pub coefficients: Vec<f64>,
    /// `[H_1, …, H_n]`.
    pub determinants: Vec<f64>,
    /// The conditions that fail, as `"a3"` (`a_3 ≤ 0`) or `"H3"` (`H_3 ≤ 0`), in order; a
    /// failing `H_{n−1}` signals an oscillatory (Hopf) instability, a failing `a_n` a divergent
    /// one.
    pub violated: Vec<String>,
    /// The Hurwitz verdict: `violated` is empty.
    pub hurwitz_stable: bool,
    /// The eigenvalue verdict: `max Re λ < 0` over all eigenvalues (no neutral tolerance).
    pub eigen_stable: bool,
    /// `max Re λ`.
    pub max_real: f64,
    /// `hurwitz_stable == eigen_stable`. The two can disagree only within rounding of the
    /// stability boundary (or with an eigenvalue that is zero to working precision).
    pub agree: bool,
}

/// The Routh–Hurwitz analysis of the square matrix `j`.
pub fn hurwitz(j: &DMatrix<f64>) -> Result<HurwitzReport, LinearError> {
    let coefficients = characteristic_polynomial(j)?;
    let determinants = hurwitz_determinants(&coefficients)?;
    let violated = violations(&coefficients)?;
    let values = eigenvalues(j)?;
    let max_real = values
        .iter()
        .map(|c| c.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let eigen_stable = max_real < 0.0;
    let hurwitz_stable = violated.is_empty();
    Ok(HurwitzReport {
        coefficients,
        determinants,
        violated,
        hurwitz_stable,
        eigen_stable,
        max_real,
        agree: hurwitz_stable == eigen_stable,
    })
}

/// [`hurwitz`] of the model's Jacobian at the equilibrium at `speed` (see
/// [`crate::core::jacobian()`]).
pub fn hurwitz_at(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
) -> Result<HurwitzReport, LinearError> {
    hurwitz(&jacobian(model, params, speed)?)
}

/// The failing Routh–Hurwitz conditions of `a` (see [`HurwitzReport::violated`]).
fn violations(a: &[f64]) -> Result<Vec<String>, LinearError> {
    let (b, _, _) = rescale(a)?;
    let d = scaled_determinants(&b);
    let mut out: Vec<String> = (1..b.len())
        .filter(|&k| !is_positive(b[k]))
        .map(|k| format!("a{k}"))
        .collect();
    out.extend(
        d.iter()
            .enumerate()
            .filter(|(_, v)| !is_positive(**v))
            .map(|(k, _)| format!("H{}", k + 1)),
    );
    Ok(out)
}

/// `x > 0` (false for NaN).
fn is_positive(x: f64) -> bool {
    x.partial_cmp(&0.0) == Some(std::cmp::Ordering::Greater)
}

/// `(b, a_0, σ)` with `b_k = a_k / (a_0 σᵏ)` (so `b_0 = 1`) and `σ = max_k |a_k/a_0|^{1/k}`
/// (1 if all `a_k`, `k ≥ 1`, vanish).
fn rescale(a: &[f64]) -> Result<(Vec<f64>, f64, f64), LinearError> {
    if a.is_empty() {
        return Err(LinearError::InvalidPolynomial {
            reason: "no coefficients",
        });
    }
    if a.iter().any(|c| !c.is_finite()) {
        return Err(LinearError::InvalidPolynomial {
            reason: "a coefficient is not finite",
        });
    }
    let a0 = a[0];
    if a0 == 0.0 {
        return Err(LinearError::InvalidPolynomial {
            reason: "the leading coefficient a_0 is zero",
        });
    }
    let sigma = a
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, c)| (c / a0).abs().powf(1.0 / k as f64))
        .fold(0.0, f64::max);
    let sigma = if sigma > 0.0 && sigma.is_finite() {
        sigma
    } else {
        1.0
    };
    let mut scale = 1.0;
    let b = a
        .iter()
        .map(|c| {
            let v = c / (a0 * scale);
            scale *= sigma;
            v
        })
        .collect();
    Ok((b, a0, sigma))
}

/// The leading principal minors `D_1 … D_n` of the Hurwitz matrix of `b` (`b_0 = 1`).
fn scaled_determinants(b: &[f64]) -> Vec<f64> {
    let n = b.len() - 1;
    let coef = |k: i64| {
        if k >= 0 && (k as usize) <= n {
            b[k as usize]
        } else {
            0.0
        }
    };
    let m = DMatrix::from_fn(n, n, |i, j| coef(2 * (j as i64 + 1) - (i as i64 + 1)));
    (1..=n)
        .map(|k| m.view((0, 0), (k, k)).clone_owned().determinant())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pacejka (1.118): for n = 4, H_3 = a1 a2 a3 − a1² a4 − a0 a3².
    #[test]
    fn fourth_order_determinants_match_the_closed_form() {
        let a = [2.0, 3.0, 5.0, 7.0, 11.0];
        let h = hurwitz_determinants(&a).unwrap();
        let h1 = a[1];
        let h2 = a[1] * a[2] - a[0] * a[3];
        let h3 = a[1] * a[2] * a[3] - a[1] * a[1] * a[4] - a[0] * a[3] * a[3];
        let expect = [h1, h2, h3, a[4] * h3];
        for (got, want) in h.iter().zip(expect) {
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "{h:?} vs {expect:?}"
            );
        }
    }

    /// A 2 × 2 matrix: det(sI − J) = s² − tr(J) s + det(J).
    #[test]
    fn two_by_two_polynomial() {
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        let a = characteristic_polynomial(&j).unwrap();
        assert_eq!(a.len(), 3);
        assert!((a[0] - 1.0).abs() < 1e-15);
        assert!((a[1] + 5.0).abs() < 1e-13);
        assert!((a[2] + 2.0).abs() < 1e-13);
    }

    #[test]
    fn leading_zero_is_an_error() {
        assert!(matches!(
            hurwitz_determinants(&[0.0, 1.0]),
            Err(LinearError::InvalidPolynomial { .. })
        ));
        assert!(matches!(
            hurwitz_determinants(&[]),
            Err(LinearError::InvalidPolynomial { .. })
        ));
    }
}
