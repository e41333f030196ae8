//! Eigenvectors by inverse iteration on the Hessenberg form, for the sweeps: the eigenvalues
//! come from the values-only Francis QR of [`Schur`] (no accumulation of the transformations),
//! the right and left eigenvectors from one complex LU factorisation of `H − λI` per
//! eigenvalue (pair), back-transformed by the stored Householder reflectors and the balancing.
//!
//! For `B = D⁻¹ J D` (balancing, `D` a diagonal of powers of 2) and `H = Qᵀ B Q` (Hessenberg,
//! `Q = P₁ ⋯ P_{n−2}` Householder reflectors):
//!
//! - right: `(H − λI) x = b` gives `v = D Q x` (`J v = λ v`);
//! - left: `(H − λI)ᵀ y = c` gives `w = D⁻¹ Q y` (`wᵀ J = λ wᵀ`, from `yᵀ Qᵀ B Q = λ yᵀ`).
//!
//! With `H − λI = G⁻¹ U` (Gaussian elimination with partial pivoting between neighbouring
//! rows, `G = E_{n−2} P_{n−2} ⋯ E₀ P₀`), the right solve is `x = U⁻¹ G b` and the left one
//! `y = Gᵀ U⁻ᵀ c`, both with residual exactly the right-hand side (to the rounding of the
//! solve). An iterate is accepted when that residual is small against the solution:
//! `‖b‖∞ ≤` [`BACKWARD_TOL`]` · n · ε · ‖H‖ · ‖x‖∞` — then `x` is an exact eigenvector of a
//! matrix within that distance of `H` (the inverse-iteration criterion of LAPACK `dlaein`); a
//! zero pivot is replaced by `ε ‖H‖` as there.
//!
//! Anything this cannot vouch for returns `false`, and the caller runs the full `hqr2` with
//! back substitution instead: eigenvalues closer than [`SEPARATION`]` · ‖H‖` to another one
//! (near-multiple, where a vector is ill-determined and inverse iteration from one start
//! vector gives mixtures), an ill-conditioned eigenvalue (`|wᵀv| <` [`WELL_CONDITIONED`]
//! `‖w‖` for unit `v`: the participation factors then need `V⁻¹` of the QR vectors), an
//! iterate that does not grow in [`MAX_STEPS`] steps, a non-finite entry, a zero matrix.
//!
//! The eigenvalues are bit for bit those of the full decomposition: without vectors the QR
//! sweeps update only the active block, whose entries are computed by the same operations.

use ctc_runtime::nalgebra::Complex;

use super::{NotConverged, Schur};
use crate::core::eigen::normalise;
use crate::linear::WELL_CONDITIONED;

type C = Complex<f64>;

/// Eigenvalues `λ_i ≠ λ_j` with `|λ_i − λ_j| ≤ SEPARATION · ‖H‖` (conjugates included) send
/// the solve to the full `hqr2`.
pub(crate) const SEPARATION: f64 = 1e-3;

/// The accepted backward error of an inverse-iteration vector, in units of `n · ε · ‖H‖`.
pub(crate) const BACKWARD_TOL: f64 = 16.0;

/// Inverse-iteration steps per vector before giving up.
pub(crate) const MAX_STEPS: usize = 3;

/// Workspace of the inverse-iteration eigenvectors for `n × n` problems.
pub(crate) struct Inverse {
    n: usize,
    /// `H` after the Hessenberg reduction (row-major), with the reflectors below the
    /// subdiagonal, as `orthes` leaves it.
    hess: Vec<f64>,
    /// The reflectors' leading entries, as `orthes` leaves them.
    ort: Vec<f64>,
    /// `U` of `H − λI = G⁻¹ U`, row-major.
    lu: Vec<C>,
    /// `1 / U_ii`.
    inv_diag: Vec<C>,
    /// The multipliers of `E_k = I − l_k e_{k+1} e_kᵀ`.
    mult: Vec<C>,
    /// Whether rows `k, k + 1` were swapped before step `k` (`P_k`).
    swap: Vec<bool>,
    x: Vec<C>,
}

impl Inverse {
    pub(crate) fn new(n: usize) -> Self {
        let zero = C::new(0.0, 0.0);
        Self {
            n,
            hess: vec![0.0; n * n],
            ort: vec![0.0; n],
            lu: vec![zero; n * n],
            inv_diag: vec![zero; n],
            mult: vec![zero; n],
            swap: vec![false; n],
            x: vec![zero; n],
        }
    }

    /// Decomposes the column-major, finite `n × n` matrix `a`: the eigenvalues into `values`
    /// (as `EigenSolver` orders them: a pair adjacent, `+Im` first), unit right eigenvectors
    /// (largest entry real and positive) into `vectors` (column-major) and left ones into
    /// `schur.left` (which [`Schur::compute_left`] must have sized), conjugate pairs conjugate.
    /// `Ok(false)` when the result is not vouched for (see the module docs): the buffers are
    /// then scratch and the caller decomposes again with [`Schur::solve`].
    pub(crate) fn solve(
        &mut self,
        schur: &mut Schur,
        a: &[f64],
        values: &mut [C],
        vectors: &mut [C],
    ) -> Result<bool, NotConverged> {
        let n = self.n;
        debug_assert_eq!(schur.left.len(), n * n);
        for i in 0..n {
            for j in 0..n {
                schur.h[i * n + j] = a[i + j * n];
            }
        }
        match n {
            2 => schur.reduce::<2>(&mut self.hess, &mut self.ort)?,
            3 => schur.reduce::<3>(&mut self.hess, &mut self.ort)?,
            4 => schur.reduce::<4>(&mut self.hess, &mut self.ort)?,
            5 => schur.reduce::<5>(&mut self.hess, &mut self.ort)?,
            6 => schur.reduce::<6>(&mut self.hess, &mut self.ort)?,
            7 => schur.reduce::<7>(&mut self.hess, &mut self.ort)?,
            8 => schur.reduce::<8>(&mut self.hess, &mut self.ort)?,
            _ => schur.reduce::<0>(&mut self.hess, &mut self.ort)?,
        }
        let (re, im) = (&schur.re[..n], &schur.im[..n]);
        let mut k = 0;
        while k < n {
            if im[k] == 0.0 || k + 1 == n {
                values[k] = C::new(re[k], 0.0);
                k += 1;
            } else {
                values[k] = C::new(re[k], im[k]);
                values[k + 1] = C::new(re[k], -im[k]);
                k += 2;
            }
        }
        let hnorm = self.hnorm();
        if !(hnorm > 0.0 && hnorm.is_finite()) || !separated(&values[..n], SEPARATION * hnorm) {
            return Ok(false);
        }
        let eps3 = f64::EPSILON * hnorm;
        let tol = BACKWARD_TOL * n as f64 * eps3;
        let mut k = 0;
        while k < n {
            let lambda = values[k];
            let pair = lambda.im != 0.0;
            self.factor(lambda, eps3);
            let v = &mut vectors[k * n..(k + 1) * n];
            if !self.right(tol, v) {
                return Ok(false);
            }
            self.transform(v);
            for (c, &d) in v.iter_mut().zip(&schur.scale[..n]) {
                *c *= d;
            }
            normalise(v);
            let w = &mut schur.left[k * n..(k + 1) * n];
            if !self.left(tol, w) {
                return Ok(false);
            }
            self.transform(w);
            for (c, &d) in w.iter_mut().zip(&schur.scale[..n]) {
                *c /= d;
            }
            // |wᵀv| / ‖w‖ for unit v; written so that a NaN fails the test.
            let (dot, size) = v
                .iter()
                .zip(w.iter())
                .fold((C::new(0.0, 0.0), 0.0), |(d, s), (a, b)| {
                    (d + a * b, s + b.norm_sqr())
                });
            if !(dot.norm() >= WELL_CONDITIONED * size.sqrt() && size.is_finite()) {
                return Ok(false);
            }
            if pair {
                let (first, second) = vectors[k * n..(k + 2) * n].split_at_mut(n);
                for (s, f) in second.iter_mut().zip(first.iter()) {
                    *s = f.conj();
                }
                let (first, second) = schur.left[k * n..(k + 2) * n].split_at_mut(n);
                for (s, f) in second.iter_mut().zip(first.iter()) {
                    *s = f.conj();
                }
                k += 2;
            } else {
                k += 1;
            }
        }
        Ok(true)
    }

    /// `Σ |h_ij|` over the Hessenberg part (`j ≥ i − 1`), the size `hqr2` uses.
    fn hnorm(&self) -> f64 {
        let n = self.n;
        let mut norm = 0.0;
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                norm += self.hess[i * n + j].abs();
            }
        }
        norm
    }

    /// `H − λI = G⁻¹ U` by elimination with partial pivoting between rows `k` and `k + 1`
    /// (the only non-zero below the diagonal of column `k`); a zero pivot becomes `eps3`.
    fn factor(&mut self, lambda: C, eps3: f64) {
        let n = self.n;
        let (h, lu) = (&self.hess[..n * n], &mut self.lu[..n * n]);
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                lu[i * n + j] = C::new(h[i * n + j], 0.0);
            }
            lu[i * n + i] -= lambda;
        }
        let nonzero = |c: C| {
            if c.re == 0.0 && c.im == 0.0 {
                C::new(eps3, 0.0)
            } else {
                c
            }
        };
        for k in 0..n.saturating_sub(1) {
            let (a, b) = (lu[k * n + k], lu[(k + 1) * n + k]);
            let swap = b.re.abs() + b.im.abs() > a.re.abs() + a.im.abs();
            self.swap[k] = swap;
            if swap {
                let (top, bottom) = lu.split_at_mut((k + 1) * n);
                top[k * n + k..(k + 1) * n].swap_with_slice(&mut bottom[k..n]);
            }
            let piv = nonzero(lu[k * n + k]);
            lu[k * n + k] = piv;
            let inv = C::new(1.0, 0.0) / piv;
            self.inv_diag[k] = inv;
            let l = lu[(k + 1) * n + k] * inv;
            self.mult[k] = l;
            let (top, bottom) = lu.split_at_mut((k + 1) * n);
            for (b, &a) in bottom[k + 1..n]
                .iter_mut()
                .zip(&top[k * n + k + 1..(k + 1) * n])
            {
                *b -= l * a;
            }
        }
        if n > 0 {
            let piv = nonzero(lu[(n - 1) * n + n - 1]);
            lu[(n - 1) * n + n - 1] = piv;
            self.inv_diag[n - 1] = C::new(1.0, 0.0) / piv;
        }
    }

    /// The right vector `x` of the Hessenberg matrix into `out` (unscaled), `false` if no
    /// iterate is accepted.
    fn right(&mut self, tol: f64, out: &mut [C]) -> bool {
        let n = self.n;
        let x = &mut self.x[..n];
        x.fill(C::new(1.0, 0.0));
        for _ in 0..MAX_STEPS {
            // x ← G x, then U x = (G x); the residual (H − λI) x is the old x, ‖·‖∞ = 1.
            for k in 0..n.saturating_sub(1) {
                if self.swap[k] {
                    x.swap(k, k + 1);
                }
                let t = self.mult[k] * x[k];
                x[k + 1] -= t;
            }
            for i in (0..n).rev() {
                let row = &self.lu[i * n..(i + 1) * n];
                let mut s = x[i];
                for (a, b) in row[i + 1..].iter().zip(&x[i + 1..]) {
                    s -= a * b;
                }
                x[i] = s * self.inv_diag[i];
            }
            let size = inf_norm(x);
            if !size.is_finite() {
                return false;
            }
            let inv = 1.0 / size;
            x.iter_mut().for_each(|c| *c *= inv);
            if 1.0 <= tol * size {
                out.copy_from_slice(x);
                return true;
            }
        }
        false
    }

    /// The left vector `y` of the Hessenberg matrix (`yᵀ (H − λI) = 0`) into `out`
    /// (unscaled), `false` if no iterate is accepted.
    fn left(&mut self, tol: f64, out: &mut [C]) -> bool {
        let n = self.n;
        let y = &mut self.x[..n];
        y.fill(C::new(1.0, 0.0));
        for _ in 0..MAX_STEPS {
            // Uᵀ z = y (forward), then y ← Gᵀ z: (H − λI)ᵀ y is the old y, ‖·‖∞ = 1.
            for i in 0..n {
                let mut s = y[i];
                for (j, &z) in y[..i].iter().enumerate() {
                    s -= self.lu[j * n + i] * z;
                }
                y[i] = s * self.inv_diag[i];
            }
            for k in (0..n.saturating_sub(1)).rev() {
                let t = self.mult[k] * y[k + 1];
                y[k] -= t;
                if self.swap[k] {
                    y.swap(k, k + 1);
                }
            }
            let size = inf_norm(y);
            if !size.is_finite() {
                return false;
            }
            let inv = 1.0 / size;
            y.iter_mut().for_each(|c| *c *= inv);
            if 1.0 <= tol * size {
                out.copy_from_slice(y);
                return true;
            }
        }
        false
    }

    /// `x ← Q x` with `Q = P₁ ⋯ P_{n−2}` the reflectors of `orthes` (the last one first), as
    /// `orthes` accumulates them: `P_m = I + u uᵀ / (u_m h_{m,m−1})`, `u = (ort_m,
    /// h_{m+1,m−1}, …, h_{n−1,m−1})`.
    fn transform(&self, x: &mut [C]) {
        let n = self.n;
        let h = &self.hess[..n * n];
        let high = n.saturating_sub(1);
        for m in (1..high).rev() {
            let sub = h[m * n + m - 1];
            if sub == 0.0 {
                continue;
            }
            let u0 = self.ort[m];
            let mut g = x[m] * u0;
            for i in m + 1..=high {
                g += x[i] * h[i * n + m - 1];
            }
            // Two divisions avoid a possible underflow.
            let g = (g / u0) / sub;
            x[m] += g * u0;
            for i in m + 1..=high {
                x[i] += g * h[i * n + m - 1];
            }
        }
    }
}

impl Schur {
    /// Balancing, Hessenberg reduction without accumulation (copied into `hess`, `ort`
    /// before the QR overwrites it) and the values-only QR iteration, for order `N`.
    fn reduce<const N: usize>(
        &mut self,
        hess: &mut [f64],
        ort: &mut [f64],
    ) -> Result<(), NotConverged> {
        self.balance::<N>();
        self.orthes::<N>(false);
        hess.copy_from_slice(&self.h[..hess.len()]);
        ort.copy_from_slice(&self.ort[..ort.len()]);
        self.hqr2::<N>(false)
    }
}

/// `max_i (|Re x_i| + |Im x_i|)`.
fn inf_norm(x: &[C]) -> f64 {
    x.iter()
        .map(|c| c.re.abs() + c.im.abs())
        .fold(0.0, f64::max)
}

/// Whether all eigenvalues are more than `gap` apart (conjugate members included).
fn separated(values: &[C], gap: f64) -> bool {
    for (i, a) in values.iter().enumerate() {
        for b in &values[i + 1..] {
            // Written so that a NaN fails the test.
            if !((a - b).norm_sqr() > gap * gap) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
#[path = "inverse_tests.rs"]
mod tests;
