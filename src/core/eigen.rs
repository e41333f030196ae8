//! Eigenvalues and eigenvectors of a real square matrix, through faer's non-symmetric
//! eigendecomposition (Householder Hessenberg reduction, Francis double-shift QR, back
//! substitution on the real Schur form), with workspace reused across calls.

use ctc_runtime::nalgebra::{Complex, DMatrix};
use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{ComputeEigenvectors, evd_real, evd_scratch};
use faer::{Mat, MatRef, Par};

use super::CoreError;
use super::lanes::{Diverged, L4, LANES, Real, cx, lanes_available};
use super::schur::{LARGE, Schur};

/// An eigendecomposition `J V = V Λ` of a real matrix `J`.
#[derive(Clone, Debug, PartialEq)]
pub struct Eigen {
    /// The eigenvalues `λ_k`, sorted by descending real part, then descending imaginary part
    /// (so a complex pair appears as `m + jn` followed by `m − jn`).
    pub values: Vec<Complex<f64>>,
    /// The right eigenvectors: column `k` is `v_k` with `J v_k = λ_k v_k`, of unit 2-norm and
    /// with its largest-magnitude entry real and positive. A conjugate pair has conjugate
    /// vectors.
    pub vectors: DMatrix<Complex<f64>>,
}

/// The eigendecomposition of the square matrix `j`; see [`Eigen`] for the normalisation and
/// ordering.
///
/// Fails on a non-square matrix, a non-finite entry, or (very rarely) when the QR iteration does
/// not converge. A defective matrix still returns `n` vectors, some of them (nearly) parallel.
pub fn eigen(j: &DMatrix<f64>) -> Result<Eigen, CoreError> {
    let n = check_matrix(j)?;
    let mut solver = EigenSolver::new(n, true);
    solver
        .solve(j.as_slice())
        .map_err(|_| CoreError::NoConvergence { speed: None })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| descending(solver.values[a], solver.values[b]));
    let values = order.iter().map(|&k| solver.values[k]).collect();
    let vectors = DMatrix::from_fn(n, n, |r, c| solver.vectors[r + order[c] * n]);
    Ok(Eigen { values, vectors })
}

/// The eigenvalues of the square matrix `j` (no vectors), sorted as in [`Eigen::values`].
pub fn eigenvalues(j: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, CoreError> {
    let n = check_matrix(j)?;
    let mut solver = EigenSolver::new(n, false);
    solver
        .solve(j.as_slice())
        .map_err(|_| CoreError::NoConvergence { speed: None })?;
    let mut values = solver.values;
    values.sort_by(|&a, &b| descending(a, b));
    Ok(values)
}

/// `|c|` as `√(re² + im²)`: faster than `Complex::norm` (which calls `hypot`) and exact
/// enough for the finite, moderate magnitudes of eigenvalues.
#[inline]
pub(crate) fn modulus(c: Complex<f64>) -> f64 {
    c.norm_sqr().sqrt()
}

/// Orders eigenvalues by descending real part, then descending imaginary part.
pub(crate) fn descending(a: Complex<f64>, b: Complex<f64>) -> std::cmp::Ordering {
    b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im))
}

/// Checks that `j` is square and finite; returns its order.
pub(crate) fn check_matrix(j: &DMatrix<f64>) -> Result<usize, CoreError> {
    let (rows, cols) = j.shape();
    if rows != cols {
        return Err(CoreError::NotSquare { rows, cols });
    }
    if let Some(k) = j.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::NonFiniteMatrix {
            row: k % rows,
            col: k / rows,
            value: j[k],
        });
    }
    Ok(rows)
}

/// The QR iteration did not converge.
#[derive(Debug)]
pub(crate) struct NoConvergence;

/// A reusable eigen-solver for `n × n` real matrices: every call to [`EigenSolver::solve`]
/// reuses the same workspace, so a sweep allocates once. Below [`LARGE`] states it runs the
/// compact Francis-QR solver of [`super::schur`] (a few µs for `n = 8`), from there on faer.
pub(crate) struct EigenSolver {
    n: usize,
    with_vectors: bool,
    backend: Backend,
    /// The eigenvalues of the last solve, in the solver's order (pairs adjacent, `+Im` first).
    pub(crate) values: Vec<Complex<f64>>,
    /// The right eigenvectors of the last solve (if requested), column-major `n × n`, each of
    /// unit 2-norm with its largest entry real and positive.
    pub(crate) vectors: Vec<Complex<f64>>,
    /// The participation columns of the last solve from its left vectors
    /// ([`participation_from_left`]), if it came from an [`EigenBatch`] that computed them and
    /// every mode passed its checks there; else `None` (compute them from the vectors).
    participation: Option<Vec<f64>>,
}

enum Backend {
    Small(Schur),
    Faer {
        mem: MemBuffer,
        s_re: Diag<f64>,
        s_im: Diag<f64>,
        u: Mat<f64>,
    },
}

impl EigenSolver {
    /// A solver for `n × n` matrices; `with_vectors` selects whether right eigenvectors are
    /// computed.
    pub(crate) fn new(n: usize, with_vectors: bool) -> Self {
        Self::with_backend(n, with_vectors, n >= LARGE)
    }

    /// As [`EigenSolver::new`], choosing the backend explicitly (for the tests that compare
    /// the two).
    pub(crate) fn with_backend(n: usize, with_vectors: bool, use_faer: bool) -> Self {
        let backend = if use_faer {
            let right = if with_vectors {
                ComputeEigenvectors::Yes
            } else {
                ComputeEigenvectors::No
            };
            let req = evd_scratch::<f64>(
                n,
                ComputeEigenvectors::No,
                right,
                Par::Seq,
                Default::default(),
            );
            let un = if with_vectors { n } else { 0 };
            Backend::Faer {
                mem: MemBuffer::new(req),
                s_re: Diag::zeros(n),
                s_im: Diag::zeros(n),
                u: Mat::zeros(un, un),
            }
        } else {
            Backend::Small(Schur::new(n))
        };
        Self {
            n,
            with_vectors,
            backend,
            values: vec![Complex::new(0.0, 0.0); n],
            vectors: vec![Complex::new(0.0, 0.0); if with_vectors { n * n } else { 0 }],
            participation: None,
        }
    }

    /// Makes every later solve also compute the left eigenvectors ([`EigenSolver::left`]),
    /// if this solver computes right ones and runs the compact backend (below [`LARGE`]
    /// states); returns whether it will.
    pub(crate) fn compute_left(&mut self) -> bool {
        match &mut self.backend {
            Backend::Small(schur) if self.with_vectors => {
                schur.compute_left();
                true
            }
            _ => false,
        }
    }

    /// After [`EigenSolver::compute_left`], the left eigenvectors of the last solve
    /// (`w_kᵀ J = λ_k w_kᵀ`, no conjugation), column-major like `vectors`, of unspecified
    /// scale and phase (the second member of a conjugate pair has the conjugate vector);
    /// else empty.
    pub(crate) fn left(&self) -> &[Complex<f64>] {
        match &self.backend {
            Backend::Small(schur) => &schur.left,
            Backend::Faer { .. } => &[],
        }
    }

    /// The participation columns of the last solve, if its batch computed them (see
    /// [`EigenSolver::participation`]'s field and [`participation_from_left`]).
    pub(crate) fn participation(&self) -> Option<&[f64]> {
        self.participation.as_deref()
    }

    /// Uses the eigenvalues of the last solve as shift predictions for the next one (for a
    /// sequence of nearby matrices, as in a sweep; it changes the iteration, not the result).
    pub(crate) fn predict_from_last(&mut self) {
        if let Backend::Small(schur) = &mut self.backend {
            schur.prediction.clear();
            schur
                .prediction
                .extend(self.values.iter().filter(|l| l.im >= 0.0).copied());
        }
    }

    /// The shift predictions for the next solve (see [`Schur::prediction`]), to fill in
    /// directly; `None` with the faer backend, which takes none.
    pub(crate) fn predictions(&mut self) -> Option<&mut Vec<Complex<f64>>> {
        match &mut self.backend {
            Backend::Small(schur) => Some(&mut schur.prediction),
            Backend::Faer { .. } => None,
        }
    }

    /// Decomposes the column-major `n × n` matrix `j` (which must be finite).
    pub(crate) fn solve(&mut self, j: &[f64]) -> Result<(), NoConvergence> {
        let n = self.n;
        let wv = self.with_vectors;
        self.participation = None;
        // Real parts, imaginary parts and the real eigenvector matrix (entry (r, c) via `u`).
        match &mut self.backend {
            Backend::Small(schur) => {
                schur.solve(j, wv).map_err(|_| NoConvergence)?;
                let (re, im, u) = (&schur.re, &schur.im, &schur.vectors);
                unpack(
                    n,
                    wv,
                    |k| re[k],
                    |k| im[k],
                    |r, c| u[c * n + r],
                    &mut self.values,
                    &mut self.vectors,
                )
                // (A single `f64` lane never parts.)
                .map_err(|_| NoConvergence)?;
            }
            Backend::Faer { mem, s_re, s_im, u } => {
                let a = MatRef::from_column_major_slice(j, n, n);
                let stack = MemStack::new(mem);
                let um = if wv { Some(u.as_mut()) } else { None };
                evd_real(
                    a,
                    s_re.as_mut(),
                    s_im.as_mut(),
                    None,
                    um,
                    Par::Seq,
                    stack,
                    Default::default(),
                )
                .map_err(|_| NoConvergence)?;
                let (sr, si) = (s_re.column_vector(), s_im.column_vector());
                let u = u.as_ref();
                unpack(
                    n,
                    wv,
                    |k| sr[k],
                    |k| si[k],
                    |r, c| u[(r, c)],
                    &mut self.values,
                    &mut self.vectors,
                )
                // (A single `f64` lane never parts.)
                .map_err(|_| NoConvergence)?;
            }
        }
        Ok(())
    }
}

/// [`LANES`] eigen-solves at once (right and left vectors included), for the nearby matrices
/// of consecutive sweep speeds: the compact solver run on [`L4`] lanes, lane `i` bit for bit
/// the single solve of matrix `i` with the same predictions (see [`super::lanes`]). Where the
/// lanes' iterations part (a different deflation order or iteration count, rare between nearby
/// speeds), [`EigenBatch::solve`] fails and the caller solves the matrices one by one.
pub(crate) struct EigenBatch {
    n: usize,
    schur: Schur<L4>,
    /// The values and normalised vectors of every lane (see [`EigenSolver::values`] and
    /// [`EigenSolver::vectors`]).
    values: Vec<Complex<L4>>,
    vectors: Vec<Complex<L4>>,
    /// Per lane, whether `out` holds the last solve's results, unpacked together for all
    /// lanes (else, after a first [`EigenBatch::unpack_into`] or with a degenerate vector in
    /// some lanes only, the lane is unpacked on its own).
    fresh: [bool; LANES],
    /// Each lane's values, vectors and left vectors, contiguous (the lanes of `values`,
    /// `vectors` and the Schur form's `left` taken apart), handed to a single solver by swap.
    out: [LaneOut; LANES],
    /// The participation columns of all lanes, and the threshold of their conditioning check.
    part: Vec<L4>,
    well_conditioned: f64,
}

/// One lane's results in the layout of [`EigenSolver`].
struct LaneOut {
    values: Vec<Complex<f64>>,
    vectors: Vec<Complex<f64>>,
    left: Vec<Complex<f64>>,
    /// The participation columns, if every mode of the lane passed the checks.
    part: Option<Vec<f64>>,
}

/// `out[lane][i]` = lane `lane` of `src[i]`.
#[inline(always)]
fn split_lanes(
    src: &[Complex<L4>],
    out: &mut [LaneOut; LANES],
    pick: fn(&mut LaneOut) -> &mut Vec<Complex<f64>>,
) {
    let [a, b, c, d] = out;
    let (a, b, c, d) = (pick(a), pick(b), pick(c), pick(d));
    for ((((s, a), b), c), d) in src
        .iter()
        .zip(a.iter_mut())
        .zip(b.iter_mut())
        .zip(c.iter_mut())
        .zip(d.iter_mut())
    {
        let (re, im) = (s.re.0, s.im.0);
        *a = Complex::new(re[0], im[0]);
        *b = Complex::new(re[1], im[1]);
        *c = Complex::new(re[2], im[2]);
        *d = Complex::new(re[3], im[3]);
    }
}

impl EigenBatch {
    /// A batch solver for `n × n` matrices with both sets of vectors and the participation
    /// columns ([`participation_from_left`] with the conditioning threshold `well_conditioned`),
    /// or `None` from [`LARGE`] states up (where the single solves use faer) and on CPUs
    /// without AVX (see [`super::lanes::L4`]).
    pub(crate) fn new(n: usize, well_conditioned: f64) -> Option<Self> {
        if n >= LARGE || !lanes_available() {
            return None;
        }
        let mut schur = Schur::new(n);
        schur.compute_left();
        let zero = Complex::new(L4::splat(0.0), L4::splat(0.0));
        Some(Self {
            n,
            schur,
            values: vec![zero; n],
            vectors: vec![zero; n * n],
            fresh: [false; LANES],
            out: std::array::from_fn(|_| LaneOut {
                values: vec![Complex::new(0.0, 0.0); n],
                vectors: vec![Complex::new(0.0, 0.0); n * n],
                left: vec![Complex::new(0.0, 0.0); n * n],
                part: Some(vec![0.0; n * n]),
            }),
            part: vec![L4::splat(0.0); n * n],
            well_conditioned,
        })
    }

    /// Sets the shift predictions of lane `lane` (see [`EigenSolver::predictions`]); every
    /// lane must be given the same number.
    pub(crate) fn set_predictions(&mut self, lane: usize, values: &[Complex<f64>]) {
        let p = &mut self.schur.prediction;
        if lane == 0 {
            p.clear();
            p.resize(values.len(), Complex::new(L4::splat(0.0), L4::splat(0.0)));
        }
        for (slot, v) in p.iter_mut().zip(values) {
            slot.re.set_lane(lane, v.re);
            slot.im.set_lane(lane, v.im);
        }
    }

    /// Decomposes the column-major `n × n` matrices `j` (finite), lane `i` from `j[i]`;
    /// `false` if the lanes parted or one did not converge (solve them one by one then).
    pub(crate) fn solve(&mut self, j: [&[f64]; LANES]) -> bool {
        self.fresh = [false; LANES];
        if self.schur.solve_batch(j, true).is_err() {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: a batch exists only where lanes are available (`EigenBatch::new`), that
            // is, on a CPU with AVX, the one requirement of `unpack_avx`.
            self.fresh = [unsafe { self.unpack_avx() }; LANES];
        }
        true
    }

    /// The values and normalised vectors of all lanes at once, compiled for AVX (like the
    /// solve); `false` where the lanes part (a degenerate vector in some lanes only).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn unpack_avx(&mut self) -> bool {
        let (n, b) = (self.n, &self.schur);
        let ok = unpack(
            n,
            true,
            |k| b.re[k],
            |k| b.im[k],
            |r, c| b.vectors[c * n + r],
            &mut self.values,
            &mut self.vectors,
        )
        .is_ok();
        if !ok {
            return false;
        }
        split_lanes(&self.values, &mut self.out, |o| &mut o.values);
        split_lanes(&self.vectors, &mut self.out, |o| &mut o.vectors);
        split_lanes(&b.left, &mut self.out, |o| &mut o.left);
        let passed = participation_from_left(
            n,
            &self.vectors,
            &b.left,
            &self.values,
            self.well_conditioned,
            &mut self.part,
        );
        for (lane, out) in self.out.iter_mut().enumerate() {
            if passed.is_ok_and(|m| L4::lane_holds(m, lane)) {
                let buf = out.part.get_or_insert_with(|| vec![0.0; n * n]);
                for (o, p) in buf.iter_mut().zip(&self.part) {
                    *o = p.lane(lane);
                }
            } else {
                // Not handed out: the solver computes this lane's factors from its vectors.
                out.part = None;
            }
        }
        true
    }

    /// Moves lane `lane` of the last [`EigenBatch::solve`] into `solver`, as if `solver` had
    /// solved it (the left vectors too, if `solver` computes them: [`EigenSolver::compute_left`]);
    /// `false` (nothing moved) unless `solver` is a compact solver of the same order with
    /// vectors.
    pub(crate) fn unpack_into(&mut self, lane: usize, solver: &mut EigenSolver) -> bool {
        let n = self.n;
        let Backend::Small(single) = &mut solver.backend else {
            return false;
        };
        if solver.n != n || !solver.with_vectors {
            return false;
        }
        let b = &self.schur;
        for k in 0..n {
            single.re[k] = b.re[k].lane(lane);
            single.im[k] = b.im[k].lane(lane);
        }
        if self.fresh[lane] {
            self.fresh[lane] = false;
            // The lane's buffers change places with the solver's (same sizes); the solver's
            // old ones are overwritten by the next solve.
            let out = &mut self.out[lane];
            std::mem::swap(&mut solver.values, &mut out.values);
            std::mem::swap(&mut solver.vectors, &mut out.vectors);
            if single.left.len() == n * n {
                std::mem::swap(&mut single.left, &mut out.left);
            }
            // The lane's columns to the solver, the solver's old buffer (if any) back.
            std::mem::swap(&mut solver.participation, &mut out.part);
            return true;
        }
        for (w, c) in single.left.iter_mut().zip(&b.left) {
            *w = Complex::new(c.re.lane(lane), c.im.lane(lane));
        }
        solver.participation = None;
        // A single lane never parts.
        unpack(
            n,
            true,
            |k| b.re[k].lane(lane),
            |k| b.im[k].lane(lane),
            |r, c| b.vectors[c * n + r].lane(lane),
            &mut solver.values,
            &mut solver.vectors,
        )
        .is_ok()
    }
}

/// The participation factors from right vectors `v_k` and left vectors `w_k` (columns `k` of
/// the column-major `vectors` and `left`, `wᵀJ = λwᵀ`), for every mode `k` with `Im λ_k ≥ 0`
/// (the other columns of `p` are left as they are):
///
/// `p_ik = |v_ik w_ik| / Σ_i |v_ik w_ik|`,
///
/// and the lanes in which every such mode is well conditioned, `|Σ_i v_ik w_ik| ≥ well · ‖w_k‖`
/// (for unit `v_k`: the reciprocal condition number of `λ_k` is at least `well`), with a sum
/// that is positive and finite (where either fails, the caller computes the factors from
/// `V⁻¹` instead; see `linear::participation`). A NaN fails both tests.
#[inline(always)]
pub(crate) fn participation_from_left<T: Real>(
    n: usize,
    vectors: &[Complex<T>],
    left: &[Complex<T>],
    values: &[Complex<T>],
    well: f64,
    p: &mut [T],
) -> Result<T::Mask, Diverged> {
    let zero = T::splat(0.0);
    let (well, max) = (T::splat(well), T::splat(f64::MAX));
    let mut passed = zero.eq(zero);
    for k in 0..n {
        if T::decide(values[k].im.lt(zero))? {
            continue;
        }
        let v = &vectors[k * n..(k + 1) * n];
        let w = &left[k * n..(k + 1) * n];
        let col = &mut p[k * n..(k + 1) * n];
        let (mut dot, mut sum, mut size) = (cx::new(zero, zero), zero, zero);
        for ((c, &a), &b) in col.iter_mut().zip(v).zip(w) {
            let q = cx::mul(a, b);
            dot = cx::add(dot, q);
            *c = cx::norm_sqr(q).sqrt();
            sum += *c;
            size += cx::norm_sqr(b);
        }
        let conditioned = cx::norm_sqr(dot).sqrt().ge(well * size.sqrt());
        let summable = sum.gt(zero) & sum.abs().le(max);
        passed = passed & conditioned & summable;
        for c in col.iter_mut() {
            *c /= sum;
        }
    }
    Ok(passed)
}

/// Converts a LAPACK-style real eigen-decomposition (a complex pair at `k, k+1` stored as the
/// real and imaginary parts of the first member's eigenvector in columns `k`, `k+1`) to complex
/// values and normalised complex vectors (of every lane of `T`; [`Diverged`] where the lanes'
/// pair structure or degenerate vectors differ, never for `f64`).
#[inline(always)]
fn unpack<T: Real>(
    n: usize,
    with_vectors: bool,
    re: impl Fn(usize) -> T,
    im: impl Fn(usize) -> T,
    u: impl Fn(usize, usize) -> T,
    values: &mut [Complex<T>],
    vectors: &mut [Complex<T>],
) -> Result<(), Diverged> {
    let zero = T::splat(0.0);
    let mut k = 0;
    while k < n {
        if T::decide(im(k).eq(zero))? || k + 1 == n {
            values[k] = cx::new(re(k), zero);
            if with_vectors {
                for r in 0..n {
                    vectors[r + k * n] = cx::new(u(r, k), zero);
                }
                normalise(&mut vectors[k * n..(k + 1) * n])?;
            }
            k += 1;
        } else {
            values[k] = cx::new(re(k), im(k));
            values[k + 1] = cx::new(re(k), -im(k));
            if with_vectors {
                for r in 0..n {
                    vectors[r + k * n] = cx::new(u(r, k), u(r, k + 1));
                }
                normalise(&mut vectors[k * n..(k + 1) * n])?;
                for r in 0..n {
                    let c = vectors[r + k * n];
                    vectors[r + (k + 1) * n] = cx::new(c.re, -c.im);
                }
            }
            k += 2;
        }
    }
    Ok(())
}

/// Scales `v` to unit 2-norm with its largest-magnitude entry (the last of equal ones) real
/// and positive: `v ← v · conj(v_m) / (|v_m| ‖v‖)`. A zero or non-finite vector is left
/// alone ([`Diverged`] if only some lanes are).
#[inline(always)]
fn normalise<T: Real>(v: &mut [Complex<T>]) -> Result<(), Diverged> {
    let zero = T::splat(0.0);
    let (mut sum, mut big, mut at) = (zero, T::splat(-1.0), cx::new(zero, zero));
    for &c in v.iter() {
        let m = cx::norm_sqr(c);
        sum += m;
        // `>=`: the last of equal entries, as `Iterator::max_by` picks.
        let larger = m.ge(big);
        big = T::select(larger, m, big);
        at = cx::select(larger, c, at);
    }
    let (norm, big) = (sum.sqrt(), big.sqrt());
    let max = T::splat(f64::MAX);
    // Non-zero and finite (NaN fails `≤ max`).
    let usable = norm.ne(zero) & big.ne(zero) & norm.abs().le(max) & big.abs().le(max);
    if v.is_empty() || !T::decide(usable)? {
        return Ok(());
    }
    // One complex factor: the phase that makes entry `at` real and positive, over the norm.
    let factor = cx::unscale(cx::new(at.re, -at.im), big * norm);
    for c in v.iter_mut() {
        *c = cx::mul(*c, factor);
    }
    Ok(())
}

#[cfg(test)]
#[path = "eigen_tests.rs"]
mod tests;
