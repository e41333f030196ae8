//! Participation factors: how much each state takes part in each mode, from the right and
//! left eigenvectors (the left ones as rows of `V⁻¹`, or given), independent of state units.

use super::modes::WELL_CONDITIONED;
use crate::core::eigen::{modulus, participation_from_left};
use ctc_runtime::nalgebra::Complex;

/// The normalised participation factors of every mode: for right eigenvectors `v_k` (the
/// columns of `V`, column-major `vectors`) and left eigenvectors `w_k` (the rows of `V⁻¹`),
///
/// `p_ik = |v_ik · w_ki| / Σ_i |v_ik · w_ki|`,
///
/// returned column-major (`p[i + k·n]`). Participation factors are the standard measure of how
/// much state `i` takes part in mode `k`; unlike the raw eigenvector they do not depend on the
/// units of the states (a diagonal rescaling `x_i → s_i x_i` multiplies `v_ik` by `s_i` and
/// `w_ki` by `1/s_i`), so a lateral velocity in m/s and a roll angle in rad compare fairly.
/// When `V` is singular to working precision (a defective eigenvalue), the energy shares
/// `|v_ik|² / ‖v_k‖²` are used instead.
pub fn participation(vectors: &[Complex<f64>], n: usize) -> Vec<f64> {
    ParticipationWorkspace::new(n)
        .compute(vectors, None)
        .to_vec()
}

/// Buffers for [`participation`]: an LU factorisation `P V = L U` with partial pivoting, and the
/// left eigenvectors `w_k` (rows of `V⁻¹`) from `Vᵀ w_k = e_k`, i.e. `Uᵀ Lᵀ P w_k = e_k`.
pub(crate) struct ParticipationWorkspace {
    n: usize,
    /// The participation columns of the last computation.
    pub(crate) p: Vec<f64>,
    lu: Vec<Complex<f64>>,
    perm: Vec<usize>,
    inv_diag: Vec<Complex<f64>>,
    w: Vec<Complex<f64>>,
}

impl ParticipationWorkspace {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            p: vec![0.0; n * n],
            lu: vec![Complex::new(0.0, 0.0); n * n],
            perm: vec![0; n],
            inv_diag: vec![Complex::new(0.0, 0.0); n],
            w: vec![Complex::new(0.0, 0.0); n],
        }
    }

    /// `P V = L U` in `lu` (row-major, unit lower `L`); `false` if `V` is singular to working
    /// precision.
    fn factor(&mut self, vectors: &[Complex<f64>]) -> bool {
        let n = self.n;
        let lu = &mut self.lu;
        let mut big: f64 = 0.0;
        for i in 0..n {
            for k in 0..n {
                lu[i * n + k] = vectors[i + k * n];
                big = big.max(lu[i * n + k].norm_sqr());
            }
            self.perm[i] = i;
        }
        let tiny = (n as f64 * f64::EPSILON) * big.sqrt();
        for c in 0..n {
            let (piv, mag) = (c..n)
                .map(|r| (r, lu[r * n + c].norm_sqr()))
                .fold((c, -1.0), |best, x| if x.1 > best.1 { x } else { best });
            if mag.is_nan() || mag.sqrt() <= tiny {
                return false;
            }
            if piv != c {
                for k in 0..n {
                    lu.swap(c * n + k, piv * n + k);
                }
                self.perm.swap(c, piv);
            }
            let inv = Complex::new(1.0, 0.0) / lu[c * n + c];
            for r in c + 1..n {
                let f = lu[r * n + c] * inv;
                lu[r * n + c] = f;
                if f != Complex::new(0.0, 0.0) {
                    for k in c + 1..n {
                        let t = lu[c * n + k];
                        lu[r * n + k] -= f * t;
                    }
                }
            }
        }
        true
    }

    /// The participation columns from unit right (`vectors`) and any-scale left (`left`)
    /// eigenvectors, `p_ik = |v_ik w_ik| / Σ_i |v_ik w_ik|`, for the eigenvalues with
    /// `Im ≥ 0` (the others are left stale), into `p`. Returns `false` (leaving `p` partly
    /// written) if some eigenvalue's reciprocal condition number `|w_kᵀ v_k| / ‖w_k‖` is
    /// below [`WELL_CONDITIONED`]:
    /// then `V` may be singular to working precision, where [`Self::compute`] switches to
    /// energy shares, and that decision is left to it.
    pub(crate) fn compute_from_left(
        &mut self,
        vectors: &[Complex<f64>],
        left: &[Complex<f64>],
        values: &[Complex<f64>],
    ) -> bool {
        // (A single `f64` lane never parts.)
        participation_from_left(self.n, vectors, left, values, WELL_CONDITIONED, &mut self.p)
            .unwrap_or(false)
    }

    /// The participation columns; with `values`, only those of the eigenvalues with `Im ≥ 0`
    /// (the others are left stale).
    pub(crate) fn compute(
        &mut self,
        vectors: &[Complex<f64>],
        values: Option<&[Complex<f64>]>,
    ) -> &[f64] {
        let n = self.n;
        let ok = self.factor(vectors);
        if ok {
            for i in 0..n {
                self.inv_diag[i] = Complex::new(1.0, 0.0) / self.lu[i * n + i];
            }
        }
        for k in 0..n {
            if values.is_some_and(|l| l[k].im < 0.0) {
                continue;
            }
            if ok {
                // Uᵀ y = e_k (forward), Lᵀ z = y (backward, unit diagonal); w = Pᵀ z, so
                // w_k[perm[i]] = z[i].
                let (lu, w) = (&self.lu, &mut self.w);
                // Uᵀ is lower triangular and e_k vanishes above k, so y (and the sums) start
                // at row k.
                w[..k].fill(Complex::new(0.0, 0.0));
                for i in k..n {
                    let mut acc = if i == k {
                        Complex::new(1.0, 0.0)
                    } else {
                        Complex::new(0.0, 0.0)
                    };
                    for m in k..i {
                        acc -= lu[m * n + i] * w[m];
                    }
                    w[i] = acc * self.inv_diag[i];
                }
                for i in (0..n).rev() {
                    let mut acc = w[i];
                    for m in i + 1..n {
                        acc -= lu[m * n + i] * w[m];
                    }
                    w[i] = acc;
                }
                let col = &mut self.p[k * n..(k + 1) * n];
                for i in 0..n {
                    // Row k of V⁻¹ at column perm[i] is z[i].
                    let state = self.perm[i];
                    col[state] = modulus(vectors[state + k * n] * self.w[i]);
                }
            } else {
                let col = &mut self.p[k * n..(k + 1) * n];
                for i in 0..n {
                    col[i] = vectors[i + k * n].norm_sqr();
                }
            }
            let col = &mut self.p[k * n..(k + 1) * n];
            let sum: f64 = col.iter().sum();
            if sum > 0.0 && sum.is_finite() {
                col.iter_mut().for_each(|c| *c /= sum);
            } else {
                // A zero or overflowing column: fall back to equal shares rather than NaN.
                col.iter_mut().for_each(|c| *c = 1.0 / n as f64);
            }
        }
        &self.p
    }
}
