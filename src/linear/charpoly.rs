//! The characteristic polynomial and its two Hurwitz boundary functions, `a_m` (divergence) and
//! `H_{m−1}` (Hopf), of a square matrix with its structurally neutral states deflated, in
//! reusable buffers: the inner loop of the fast critical-speed search ([`super::fast`]).
//!
//! Deflation: if column `c` of `J` is zero, `e_c` is a right eigenvector with `λ = 0`, and
//! after moving `c` first `J` is block triangular, `[[0, ∗], [0, J']]`; if row `c` is zero the
//! same holds with a left eigenvector. Either way the other eigenvalues are those of `J'`, `J`
//! without row and column `c`, and this is repeated until no zero row or column is left (a
//! heading angle that only feeds a lateral position is removed after the position). These are
//! the neutral modes that are zero at every speed (rigid-body states): they are neither a
//! crossing nor a loss of stability, and removing them makes `a_m` of the rest a function
//! that changes sign exactly where a real eigenvalue passes through zero.

/// Buffers for the characteristic polynomial of the deflated `m × m` part of an `n × n` matrix.
#[derive(Clone, Debug)]
pub(crate) struct CharPoly {
    n: usize,
    /// The kept states, in order.
    keep: Vec<usize>,
    /// Hessenberg work matrix, `m × m` column-major.
    h: Vec<f64>,
    /// Householder vector.
    v: Vec<f64>,
    /// La Budde's polynomials `p_0 … p_m`, `p_i` at `i·(m+1)`, ascending powers.
    polys: Vec<f64>,
    /// `[a_0 = 1, a_1, …, a_m]` of the last [`CharPoly::compute`].
    pub(crate) a: Vec<f64>,
    /// Hurwitz-matrix work, `m × m` column-major.
    hw: Vec<f64>,
    /// `det(−J')` by LU, of the last [`CharPoly::compute`].
    det: f64,
}

/// The Routh–Hurwitz quantities of one polynomial, on the rescaled coefficients
/// `b_k = a_k / σᵏ` (roots divided by `σ`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Verdict {
    /// All roots in the open left half plane: every `b_k > 0` and every leading Hurwitz minor
    /// `> 0` (the Routh pivots, LU without pivoting).
    pub(crate) stable: bool,
    /// `|a_m − det(−J')| / |a_m|`, `a_m` from the polynomial and `det(−J')` by an LU
    /// factorisation of `J'` itself: two independent computations of the same number, whose
    /// disagreement shows a polynomial whose signs are not to be trusted (a near-neutral
    /// eigenvalue, rounding-level coefficients).
    pub(crate) an_error: f64,
    /// `b_m`, whose zero is a real root through zero.
    pub(crate) an: f64,
    /// `D_{m−1}`, the `(m−1)`-th leading minor of the Hurwitz matrix of `b` (1 for `m ≤ 1`),
    /// by LU with partial pivoting: zero iff two roots sum to zero (Orlando), i.e. where a
    /// complex pair crosses the imaginary axis.
    pub(crate) hopf: f64,
}

impl CharPoly {
    /// Buffers for `n × n` matrices whose rows and columns in `neutral` are removed.
    pub(crate) fn new(n: usize, neutral: &[usize]) -> Self {
        let keep: Vec<usize> = (0..n).filter(|i| !neutral.contains(i)).collect();
        let m = keep.len();
        Self {
            n,
            keep,
            h: vec![0.0; m * m],
            v: vec![0.0; m],
            polys: vec![0.0; (m + 1) * (m + 1)],
            a: vec![0.0; m + 1],
            hw: vec![0.0; m * m],
            det: 1.0,
        }
    }

    /// `det(sI − J')` of the kept part `J'` of the column-major `n × n` matrix `j`, into
    /// [`CharPoly::a`]: Householder reduction to Hessenberg form, then La Budde's recursion
    /// (see [`super::characteristic_polynomial`]), `O(m³)`.
    pub(crate) fn compute(&mut self, j: &[f64]) {
        let (n, m) = (self.n, self.keep.len());
        for (c, &kc) in self.keep.iter().enumerate() {
            for (r, &kr) in self.keep.iter().enumerate() {
                self.h[r + c * m] = j[kr + kc * n];
            }
        }
        self.hw.copy_from_slice(&self.h);
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        self.det = sign * lu_det(&mut self.hw, m);
        hessenberg(&mut self.h, &mut self.v, m);
        la_budde(&self.h, &mut self.polys, m);
        for k in 0..=m {
            // a_k is the coefficient of s^{m−k}.
            self.a[k] = self.polys[m * (m + 1) + (m - k)];
        }
    }

    /// `σ = max_k |a_k|^{1/k}` of the last polynomial (1 if all vanish or it overflows).
    pub(crate) fn sigma(&self) -> f64 {
        let s = self
            .a
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, c)| c.abs().powf(1.0 / k as f64))
            .fold(0.0, f64::max);
        if s > 0.0 && s.is_finite() { s } else { 1.0 }
    }

    /// The [`Verdict`] on the last polynomial, rescaled by `sigma`.
    pub(crate) fn verdict(&mut self, sigma: f64) -> Verdict {
        let m = self.keep.len();
        let mut scale = 1.0;
        for c in self.a.iter_mut() {
            *c /= scale;
            scale *= sigma;
        }
        let b = &self.a;
        let coef = |k: isize| {
            if k >= 0 && (k as usize) <= m {
                b[k as usize]
            } else {
                0.0
            }
        };
        let mut stable = b.iter().skip(1).all(|&c| c > 0.0);
        let fill = |hw: &mut [f64], size: usize| {
            for c in 0..size {
                for r in 0..size {
                    hw[r + c * size] = coef(2 * (c as isize + 1) - (r as isize + 1));
                }
            }
        };
        if stable {
            fill(&mut self.hw, m);
            for p in routh_pivots(&mut self.hw, m) {
                if !positive(p) {
                    stable = false;
                    break;
                }
            }
        }
        let hopf = if m <= 1 {
            1.0
        } else {
            fill(&mut self.hw, m - 1);
            lu_det(&mut self.hw, m - 1)
        };
        let an = self.a[m];
        // Undo the scaling so that `a` stays the polynomial of the matrix.
        let mut scale = 1.0;
        for c in self.a.iter_mut() {
            *c *= scale;
            scale *= sigma;
        }
        let an_error = (self.a[m] - self.det).abs() / self.a[m].abs();
        Verdict {
            stable,
            an_error,
            an,
            hopf,
        }
    }
}

/// `x > 0` (false for NaN).
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

/// `x ≤ y` (false for NaN).
pub(crate) fn at_most(x: f64, y: f64) -> bool {
    x <= y
}

/// Reduces the column-major `m × m` matrix `h` to upper Hessenberg form in place by Householder
/// similarity transformations (`v`: `m` entries of work).
fn hessenberg(h: &mut [f64], v: &mut [f64], m: usize) {
    for k in 0..m.saturating_sub(2) {
        let len = m - k - 1;
        let mut norm2 = 0.0;
        for i in 0..len {
            v[i] = h[(k + 1 + i) + k * m];
            norm2 += v[i] * v[i];
        }
        if norm2 == 0.0 {
            continue;
        }
        let alpha = -norm2.sqrt().copysign(v[0]);
        v[0] -= alpha;
        let vv = norm2 - 2.0 * alpha * (v[0] + alpha) + alpha * alpha;
        // vᵀv = ‖x‖² − 2αx₀ + α² with x₀ = v[0] + α.
        if vv == 0.0 {
            continue;
        }
        let beta = 2.0 / vv;
        // From the left, rows k+1.., columns k..
        for c in k..m {
            let col = &mut h[c * m..(c + 1) * m];
            let s: f64 = (0..len).map(|i| v[i] * col[k + 1 + i]).sum::<f64>() * beta;
            for i in 0..len {
                col[k + 1 + i] -= s * v[i];
            }
        }
        // From the right, columns k+1.., every row.
        for r in 0..m {
            let s: f64 = (0..len).map(|i| h[r + (k + 1 + i) * m] * v[i]).sum::<f64>() * beta;
            for i in 0..len {
                h[r + (k + 1 + i) * m] -= s * v[i];
            }
        }
        h[(k + 1) + k * m] = alpha;
        for i in 1..len {
            h[(k + 1 + i) + k * m] = 0.0;
        }
    }
}

/// La Budde's recursion on the upper Hessenberg `h` (`m × m`, column-major): `polys[i·(m+1)..]`
/// becomes the characteristic polynomial of the leading `i × i` block, ascending powers.
fn la_budde(h: &[f64], polys: &mut [f64], m: usize) {
    let w = m + 1;
    polys.fill(0.0);
    polys[0] = 1.0;
    for i in 0..m {
        let (done, rest) = polys.split_at_mut((i + 1) * w);
        let next = &mut rest[..w];
        let prev = &done[i * w..i * w + i + 1];
        let hii = h[i + i * m];
        for (k, &c) in prev.iter().enumerate() {
            next[k + 1] += c;
            next[k] -= hii * c;
        }
        let mut beta = 1.0;
        for q in 1..=i {
            beta *= h[(i - q + 1) + (i - q) * m];
            let wgt = h[(i - q) + i * m] * beta;
            if wgt != 0.0 {
                let older = &done[(i - q) * w..(i - q) * w + (i - q) + 1];
                for (k, &c) in older.iter().enumerate() {
                    next[k] -= wgt * c;
                }
            }
        }
    }
}

/// The pivots of the LU factorisation without pivoting of the column-major `m × m` matrix `a`
/// (destroyed), up to and including the first non-positive one: their running products are
/// the leading principal minors.
fn routh_pivots(a: &mut [f64], m: usize) -> impl Iterator<Item = f64> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        if k == m {
            return None;
        }
        let p = a[k + k * m];
        if p > 0.0 {
            for r in k + 1..m {
                let l = a[r + k * m] / p;
                if l != 0.0 {
                    for c in k + 1..m {
                        a[r + c * m] -= l * a[k + c * m];
                    }
                }
            }
        }
        k += 1;
        Some(p)
    })
}

/// The determinant of the column-major `m × m` matrix `a` (destroyed), by LU with partial
/// pivoting.
fn lu_det(a: &mut [f64], m: usize) -> f64 {
    let mut det = 1.0;
    for k in 0..m {
        let p = (k..m)
            .max_by(|&x, &y| a[x + k * m].abs().total_cmp(&a[y + k * m].abs()))
            .unwrap_or(k);
        if a[p + k * m] == 0.0 {
            return 0.0;
        }
        if p != k {
            for c in 0..m {
                a.swap(k + c * m, p + c * m);
            }
            det = -det;
        }
        let piv = a[k + k * m];
        det *= piv;
        for r in k + 1..m {
            let l = a[r + k * m] / piv;
            if l != 0.0 {
                for c in k + 1..m {
                    a[r + c * m] -= l * a[k + c * m];
                }
            }
        }
    }
    det
}

/// The structurally neutral states of the column-major `n × n` pattern `pattern` (an entry is
/// zero iff it is zero at every speed): repeatedly remove a state whose column or row is zero
/// within the states still kept (see the module documentation).
pub(crate) fn neutral_states(pattern: &[f64], n: usize) -> Vec<usize> {
    let mut removed = vec![false; n];
    let mut out = Vec::new();
    loop {
        let kept = |i: usize, removed: &[bool]| !removed[i];
        let found = (0..n).find(|&c| {
            kept(c, &removed)
                && ((0..n).all(|r| removed[r] || pattern[r + c * n] == 0.0)
                    || (0..n).all(|k| removed[k] || pattern[c + k * n] == 0.0))
        });
        match found {
            Some(c) => {
                removed[c] = true;
                out.push(c);
            }
            None => return out,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ctc_runtime::nalgebra::DMatrix;

    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// The buffers give the same polynomial as the allocating
    /// [`super::super::characteristic_polynomial`], and the verdict the same stability as the
    /// eigenvalues, on random matrices n = 1…10.
    #[test]
    fn buffered_polynomial_equals_the_reference_and_the_eigenvalues() {
        let mut rnd = uniform(3);
        for n in 1..=10 {
            for _ in 0..20 {
                let j = DMatrix::from_fn(n, n, |_, _| rnd());
                let mut cp = CharPoly::new(n, &[]);
                cp.compute(j.as_slice());
                let want = super::super::characteristic_polynomial(&j).unwrap();
                let scale = want.iter().fold(1.0_f64, |s, c| s.max(c.abs()));
                for (g, w) in cp.a.iter().zip(&want) {
                    assert!(
                        (g - w).abs() <= 1e-12 * scale,
                        "n {n}: {:?} vs {want:?}",
                        cp.a
                    );
                }
                let sigma = cp.sigma();
                let v = cp.verdict(sigma);
                let max_re = crate::core::eigenvalues(&j)
                    .unwrap()
                    .iter()
                    .map(|l| l.re)
                    .fold(f64::NEG_INFINITY, f64::max);
                if max_re.abs() > 1e-9 {
                    assert_eq!(v.stable, max_re < 0.0, "n {n}: {v:?}, max Re {max_re}");
                }
            }
        }
    }

    /// A stable matrix shifted through the imaginary axis: `hopf` changes sign where a complex
    /// pair crosses, `an` where a real root crosses.
    #[test]
    fn boundary_functions_change_sign_at_the_crossings() {
        // Block diagonal: a pair s ± 2j and a real root t.
        let at = |s: f64, t: f64| {
            DMatrix::from_row_slice(3, 3, &[s, 2.0, 0.0, -2.0, s, 0.0, 0.0, 0.0, t])
        };
        let eval = |s, t| {
            let mut cp = CharPoly::new(3, &[]);
            cp.compute(at(s, t).as_slice());
            cp.verdict(1.0)
        };
        let (before, after) = (eval(-0.1, -1.0), eval(0.1, -1.0));
        assert!(before.stable && !after.stable);
        assert!(
            before.hopf > 0.0 && after.hopf < 0.0,
            "{before:?} {after:?}"
        );
        assert!(before.an > 0.0 && after.an > 0.0);
        let (before, after) = (eval(-0.1, -0.1), eval(-0.1, 0.1));
        assert!(before.stable && !after.stable);
        assert!(before.an > 0.0 && after.an < 0.0, "{before:?} {after:?}");
        assert!(before.hopf > 0.0 && after.hopf > 0.0);
    }

    /// A lateral position whose column is zero and a heading that feeds only it are both
    /// deflated; the rest is not.
    #[test]
    fn neutral_chain_is_deflated() {
        // States (y, psi, v): y' = v + psi, psi' = v, v' = -v.
        let j = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0]);
        let mut neutral = neutral_states(j.as_slice(), 3);
        neutral.sort_unstable();
        assert_eq!(neutral, vec![0, 1]);
        let mut cp = CharPoly::new(3, &neutral);
        cp.compute(j.as_slice());
        assert_eq!(cp.a, vec![1.0, 1.0]);
    }
}
