//! A compact, allocation-free real eigen-solver for the small matrices of vehicle models: the
//! Martin–Wilkinson algorithms `orthes` (Householder reduction to Hessenberg form, in
//! [`super::hessenberg`]) and `hqr2`
//! (Francis double-shift QR to real Schur form, then back substitution for the eigenvectors),
//! as in EISPACK and the public-domain JAMA library, rewritten here over flat buffers, preceded
//! by Parlett–Reinsch balancing (EISPACK `balanc`, scaling only: `D⁻¹AD` with `D` a diagonal of
//! powers of 2, so exact) so that badly scaled state units do not cost accuracy.
//!
//! In a sweep, the eigenvalues at the previous speed serve as the first shifts
//! ([`Schur::prediction`]), which roughly halves the QR sweeps.
//!
//! Why not faer alone: faer 0.24's general eigendecomposition costs ~20–30 µs for an 8 × 8
//! matrix (its SIMD-dispatched, blocked kernels are tuned for large matrices), which misses the
//! 10,000-speeds-in-50-ms budget of the sweeps by a factor of six; this solver needs a few µs.
//! Both are kept: faer decomposes large matrices ([`LARGE`] states and up), and the tests check
//! that the two agree.
//!
//! A documented port, exempt from issue 10's limits (800 lines a file, 150 a function): `hqr2`
//! (some 450 lines) and `orthes` follow the published EISPACK/JAMA routines statement by
//! statement, with their loop structure and variable names, so that they can be checked
//! against the reference line by line; cutting them into smaller functions would lose that
//! correspondence and invite the subtle errors (deflation tests, exceptional shifts, the
//! complex back substitution) the port exists to avoid.
//!
//! The solver is written once over [`Real`]: for `f64` it solves one matrix, for [`L4`] four
//! at once in lock step (one per lane, bit for bit the solves of the four matrices one by
//! one, see [`super::lanes`]); where the four would branch apart, [`Failure::Diverged`] sends
//! the caller back to the single solves.

use ctc_runtime::nalgebra::Complex;

use super::lanes::{Diverged, L4, LANES, Real, cx, lanes_available, sel, sel2};

/// `$s.$f::<N>($arg)` with the order `$n` as the constant `N` for 2…8, else `N = 0` (the
/// general code): the small orders monomorphised, so that loop bounds are constants.
macro_rules! by_order {
    ($n:expr, $s:ident . $f:ident ($arg:expr)) => {
        match $n {
            2 => $s.$f::<2>($arg),
            3 => $s.$f::<3>($arg),
            4 => $s.$f::<4>($arg),
            5 => $s.$f::<5>($arg),
            6 => $s.$f::<6>($arg),
            7 => $s.$f::<7>($arg),
            8 => $s.$f::<8>($arg),
            _ => $s.$f::<0>($arg),
        }
    };
}

/// From this order up, faer is used instead of this solver.
pub(crate) const LARGE: usize = 24;

/// Workspace for `n × n` problems (one per lane of `T`). After [`Schur::solve`],
/// `re[k] + j im[k]` are the eigenvalues (a complex pair at `k, k+1` with `im[k] > 0`), and, if
/// vectors were requested, column `k` of `vectors` (column-major `n × n`) is the eigenvector
/// of a real eigenvalue, or columns `k, k+1` are the real and imaginary parts of the
/// eigenvector of `re[k] + j im[k]`.
pub(crate) struct Schur<T: Real = f64> {
    n: usize,
    h: Vec<T>,
    pub(crate) vectors: Vec<T>,
    ort: Vec<T>,
    work: Vec<T>,
    scale: Vec<T>,
    /// Eigenvalue predictions (one per real eigenvalue or complex pair, `Im ≥ 0`), e.g. the
    /// eigenvalues at the previous speed of a sweep; used as the first shift of each new active
    /// block. Empty: plain Francis shifts.
    pub(crate) prediction: Vec<Complex<T>>,
    unused: Vec<Complex<T>>,
    pub(crate) re: Vec<T>,
    pub(crate) im: Vec<T>,
    /// Empty, or (after [`Schur::compute_left`], which sizes it) column `k` (column-major
    /// `n × n`) is a left eigenvector `w` (`wᵀA = λ_k wᵀ`, no conjugation) of `λ_k = re[k] +
    /// j im[k]`, of unspecified scale; the column of the second member of a pair is the
    /// conjugate of the first.
    pub(crate) left: Vec<Complex<T>>,
    /// A left eigenvector of the Schur form, for one eigenvalue at a time.
    z: Vec<Complex<T>>,
}

/// Why a solve gave no decomposition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Failure {
    /// The QR iteration needed more than [`MAX_ITER`] sweeps for one eigenvalue.
    NotConverged,
    /// The lanes of a batch took different branches (never for `f64`).
    Diverged,
}

impl From<Diverged> for Failure {
    fn from(_: Diverged) -> Self {
        Failure::Diverged
    }
}

/// Iteration limit per eigenvalue (EISPACK uses 30; the exceptional shifts at 10 and 30 make
/// more rarely useful, so this is generous).
const MAX_ITER: usize = 100;

impl<T: Real> Schur<T> {
    pub(crate) fn new(n: usize) -> Self {
        let zero = T::splat(0.0);
        Self {
            n,
            h: vec![zero; n * n],
            vectors: vec![zero; n * n],
            ort: vec![zero; n],
            work: vec![zero; n],
            scale: vec![T::splat(1.0); n],
            prediction: Vec::with_capacity(n),
            unused: Vec::with_capacity(n),
            re: vec![zero; n],
            im: vec![zero; n],
            left: Vec::new(),
            z: Vec::new(),
        }
    }

    /// Makes every later [`Schur::solve`] with vectors compute the left eigenvectors as well
    /// (into [`Schur::left`]).
    pub(crate) fn compute_left(&mut self) {
        let n = self.n;
        let zero = cx::new(T::splat(0.0), T::splat(0.0));
        self.left = vec![zero; n * n];
        self.z = vec![zero; n];
    }

    /// Decomposes the matrix loaded into `h` (row-major), then unbalances the vectors.
    fn solve_loaded(&mut self, with_vectors: bool) -> Result<(), Failure> {
        // Monomorphised for the common small orders, so that loop bounds are constants
        // (unrolled, without bounds checks); `0` is the general code.
        by_order!(self.n, self.run(with_vectors))
    }

    /// [`Schur::finish`] for order `N`, one function per order (so that an unoptimised build
    /// keeps one order's locals per stack frame).
    #[inline(never)]
    fn run<const N: usize>(&mut self, with_vectors: bool) -> Result<(), Failure> {
        self.finish::<N>(with_vectors)
    }

    /// Decomposition and unbalancing for order `N`; everything below is inlined into it, so
    /// that [`Schur::run_avx`] compiles all of it for AVX.
    #[inline(always)]
    fn finish<const N: usize>(&mut self, with_vectors: bool) -> Result<(), Failure> {
        self.decompose::<N>(with_vectors)?;
        if with_vectors {
            self.unbalance();
        }
        Ok(())
    }

    /// Eigenvectors of A = D B D⁻¹ from those of the balanced B: v = D v_B, and the left ones
    /// w = D⁻¹ w_B (from u_Bᵀ D⁻¹ A D = λ u_Bᵀ). A factor 1 (and its exact reciprocal) leaves
    /// a lane unchanged, so lanes with and without scaling mix.
    #[inline(always)]
    fn unbalance(&mut self) {
        let n = self.n;
        let one = T::splat(1.0);
        for i in 0..n {
            let d = self.scale[i];
            if !matches!(T::decide(d.eq(one)), Ok(true)) {
                for j in 0..n {
                    self.vectors[j * n + i] *= d;
                }
                if !self.left.is_empty() {
                    // 1/d is exact (a power of 2): the same as dividing by d.
                    let inv = one / d;
                    for j in 0..n {
                        self.left[j * n + i] = cx::scale(self.left[j * n + i], inv);
                    }
                }
            }
        }
    }

    /// Balancing, Hessenberg reduction and QR iteration for order `N` (`0`: any order).
    #[inline(always)]
    fn decompose<const N: usize>(&mut self, with_vectors: bool) -> Result<(), Failure> {
        debug_assert!(N == 0 || N == self.n);
        self.balance::<N>();
        self.orthes::<N>(with_vectors)?;
        self.hqr2::<N>(with_vectors)
    }

    /// Balances `h` in place, `h ← D⁻¹ h D`, so that each row and column (off the diagonal)
    /// have similar 1-norms; `D = diag(scale)`, powers of 2 (so the scaling is exact). In a
    /// batch, the first lane chooses `D` for all: any such `D` is an exact similarity, and
    /// nearby matrices balance alike.
    #[inline(always)]
    fn balance<const N: usize>(&mut self) {
        let radix = T::splat(2.0);
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        let n = if N == 0 { self.n } else { N };
        let h = &mut self.h[..n * n];
        let scale = &mut self.scale[..n];
        scale.fill(one);
        for _ in 0..64 {
            let mut done = true;
            for i in 0..n {
                let mut c = zero;
                let mut r = zero;
                for j in 0..n {
                    if j != i {
                        c += h[j * n + i].abs();
                        r += h[i * n + j].abs();
                    }
                }
                if T::first(c.eq(zero) | r.eq(zero)) {
                    continue;
                }
                let s = c + r;
                let mut f = one;
                let mut g = r / radix;
                while T::first(c.lt(g)) {
                    f *= radix;
                    c *= radix * radix;
                }
                g = r * radix;
                while T::first(c.gt(g)) {
                    f /= radix;
                    c /= radix * radix;
                }
                // With f = 1, c + r is s, never below 0.95 s: the division is skipped.
                if !T::first(f.eq(one)) && T::first(((c + r) / f).lt(T::splat(0.95) * s)) {
                    done = false;
                    scale[i] *= f;
                    for j in 0..n {
                        h[i * n + j] /= f;
                        h[j * n + i] *= f;
                    }
                }
            }
            if done {
                break;
            }
        }
    }

    /// Householder reduction to upper Hessenberg form `H = QᵀAQ`; with vectors, `Q` is
    /// accumulated in `self.vectors` (see [`super::hessenberg::orthes`]).
    #[inline(always)]
    fn orthes<const N: usize>(&mut self, with_vectors: bool) -> Result<(), Diverged> {
        if T::LANES == 1 {
            return outlined_orthes::<T, N>(
                &mut self.h,
                &mut self.ort,
                &mut self.work,
                &mut self.vectors,
                self.n,
                with_vectors,
            );
        }
        super::hessenberg::orthes::<T, N>(
            &mut self.h,
            &mut self.ort,
            &mut self.work,
            &mut self.vectors,
            self.n,
            with_vectors,
        )
    }

    /// Francis double-shift QR from Hessenberg to real Schur form, then (with vectors) back
    /// substitution and back transformation. Without vectors, the transformations are applied
    /// to the active block only (EISPACK `hqr`).
    ///
    /// Over 150 lines by design: a line-by-line port of EISPACK/JAMA `hqr2`, kept in the shape
    /// of its reference so that it can be checked against it; the one exception to the
    /// function-length rule (issue 10). A data-dependent choice between two formulas is a
    /// per-lane [`Real::select`]; a branch of the iteration is a [`Real::decide`].
    #[allow(clippy::many_single_char_names, clippy::too_many_lines)]
    #[inline(always)]
    fn hqr2<const N: usize>(&mut self, with_vectors: bool) -> Result<(), Failure> {
        let nn = if N == 0 { self.n } else { N };
        if nn == 0 {
            return Ok(());
        }
        let (h, v, d, e) = (
            &mut self.h[..nn * nn],
            &mut self.vectors[..if with_vectors { nn * nn } else { 0 }],
            &mut self.re[..nn],
            &mut self.im[..nn],
        );
        let unused = &mut self.unused;
        unused.clear();
        unused.extend_from_slice(&self.prediction);
        let at = |i: usize, j: usize| i * nn + j;
        let (zero, one, two) = (T::splat(0.0), T::splat(1.0), T::splat(2.0));
        let eps = T::splat(f64::EPSILON);
        let mut exshift = zero;
        let (mut p, mut q): (T, T);
        let (mut r, mut s, mut z) = (zero, zero, zero);
        let (mut w, mut x, mut y);
        let mut norm = zero;
        for i in 0..nn {
            for j in i.saturating_sub(1)..nn {
                norm += h[at(i, j)].abs();
            }
        }
        // `top` is the last row of the active block (EISPACK's `en`); signed to allow −1.
        let mut top = nn as isize - 1;
        let mut iter = 0;
        while top >= 0 {
            let n = top as usize;
            // Look for a single small subdiagonal element.
            let mut l = n;
            while l > 0 {
                s = h[at(l - 1, l - 1)].abs() + h[at(l, l)].abs();
                s = T::select(s.eq(zero), norm, s);
                // `<=` (EISPACK has `<`) so that an all-zero block (s = norm = 0) deflates.
                // In a batch, only where every lane's element is small: a lane that could
                // deflate higher up iterates on with its neighbours (see `Schur::solve_batch`).
                if T::all(h[at(l, l - 1)].abs().le(eps * s)) {
                    break;
                }
                l -= 1;
            }
            if l == n {
                // One root found.
                h[at(n, n)] += exshift;
                d[n] = h[at(n, n)];
                e[n] = zero;
                top -= 1;
                iter = 0;
            } else if l == n - 1 {
                // Two roots found.
                w = h[at(n, n - 1)] * h[at(n - 1, n)];
                p = (h[at(n - 1, n - 1)] - h[at(n, n)]) / two;
                q = p * p + w;
                z = q.abs().sqrt();
                h[at(n, n)] += exshift;
                h[at(n - 1, n - 1)] += exshift;
                x = h[at(n, n)];
                if T::decide(q.ge(zero))? {
                    // A real pair.
                    z = T::select(p.ge(zero), p + z, p - z);
                    d[n - 1] = x + z;
                    d[n] = sel!(T, z.ne(zero), x - w / z, d[n - 1]);
                    e[n - 1] = zero;
                    e[n] = zero;
                    if with_vectors {
                        // Rotate the 2 × 2 block to upper triangular form.
                        x = h[at(n, n - 1)];
                        s = x.abs() + z.abs();
                        p = x / s;
                        q = z / s;
                        r = (p * p + q * q).sqrt();
                        p /= r;
                        q /= r;
                        for j in n - 1..nn {
                            z = h[at(n - 1, j)];
                            h[at(n - 1, j)] = q * z + p * h[at(n, j)];
                            h[at(n, j)] = q * h[at(n, j)] - p * z;
                        }
                        for i in 0..=n {
                            z = h[at(i, n - 1)];
                            h[at(i, n - 1)] = q * z + p * h[at(i, n)];
                            h[at(i, n)] = q * h[at(i, n)] - p * z;
                        }
                        let (c0, c1) = v[(n - 1) * nn..(n + 1) * nn].split_at_mut(nn);
                        for (a, b) in c0.iter_mut().zip(c1.iter_mut()) {
                            z = *a;
                            *a = q * z + p * *b;
                            *b = q * *b - p * z;
                        }
                    }
                } else {
                    // A complex pair.
                    d[n - 1] = x + p;
                    d[n] = x + p;
                    e[n - 1] = z;
                    e[n] = -z;
                }
                top -= 2;
                iter = 0;
            } else {
                // No convergence yet: form the shift.
                x = h[at(n, n)];
                y = zero;
                w = zero;
                if l < n {
                    y = h[at(n - 1, n - 1)];
                    w = h[at(n, n - 1)] * h[at(n - 1, n)];
                }
                if iter == 0 && !unused.is_empty() {
                    // A predicted eigenvalue (pair) as the first shift of a new block: a shift
                    // close to an eigenvalue deflates it at the bottom in one or two sweeps.
                    // The double shift σ₁, σ₂ enters only as x + y = σ₁ + σ₂ and
                    // xy − w = σ₁σ₂; the matrix is currently shifted by `exshift`.
                    let k = nearest(unused, x + exshift)?;
                    let sigma = unused.swap_remove(k);
                    x = sigma.re - exshift;
                    y = x;
                    w = -sigma.im * sigma.im;
                }
                if iter == 10 {
                    // Wilkinson's exceptional shift.
                    exshift += x;
                    for i in 0..=n {
                        h[at(i, i)] -= x;
                    }
                    s = h[at(n, n - 1)].abs() + h[at(n - 1, n - 2)].abs();
                    x = T::splat(0.75) * s;
                    y = x;
                    w = T::splat(-0.4375) * s * s;
                }
                if iter == 30 {
                    // MATLAB's exceptional shift.
                    s = (y - x) / two;
                    s = s * s + w;
                    if T::decide(s.gt(zero))? {
                        s = s.sqrt();
                        s = T::select(y.lt(x), -s, s);
                        s = x - w / ((y - x) / two + s);
                        for i in 0..=n {
                            h[at(i, i)] -= s;
                        }
                        exshift += s;
                        x = T::splat(0.964);
                        y = x;
                        w = x;
                    }
                }
                iter += 1;
                if iter > MAX_ITER {
                    return Err(Failure::NotConverged);
                }
                // Look for two consecutive small subdiagonal elements.
                let mut m = n - 2;
                loop {
                    z = h[at(m, m)];
                    r = x - z;
                    s = y - z;
                    p = (r * s - w) / h[at(m + 1, m)] + h[at(m, m + 1)];
                    q = h[at(m + 1, m + 1)] - z - r - s;
                    r = h[at(m + 2, m + 1)];
                    s = p.abs() + q.abs() + r.abs();
                    let inv = one / s;
                    p *= inv;
                    q *= inv;
                    r *= inv;
                    if m == l {
                        break;
                    }
                    let small = (h[at(m, m - 1)].abs() * (q.abs() + r.abs())).lt(eps
                        * (p.abs()
                            * (h[at(m - 1, m - 1)].abs() + z.abs() + h[at(m + 1, m + 1)].abs())));
                    // In a batch, where every lane may start the step here (starting higher up
                    // is always valid).
                    if T::all(small) {
                        break;
                    }
                    m -= 1;
                }
                for i in m + 2..=n {
                    h[at(i, i - 2)] = zero;
                    if i > m + 2 {
                        h[at(i, i - 3)] = zero;
                    }
                }
                // Double QR step on rows l..=n and columns m..=n.
                let (row_end, col_start) = if with_vectors { (nn, 0) } else { (n + 1, l) };
                for k in m..n {
                    let notlast = k != n - 1;
                    if k != m {
                        p = h[at(k, k - 1)];
                        q = h[at(k + 1, k - 1)];
                        r = if notlast { h[at(k + 2, k - 1)] } else { zero };
                        x = p.abs() + q.abs() + r.abs();
                        if T::decide(x.eq(zero))? {
                            continue;
                        }
                        // Inside [1e-140, 1e140] the squares below can neither overflow nor
                        // underflow, so the set-up skips EISPACK's scaling by x, a division
                        // on the latency-bound chain from one reflector to the next (the
                        // reflector depends on p : q : r only).
                        let moderate = T::splat(1e-140).le(x) & x.le(T::splat(1e140));
                        if !T::decide(moderate).unwrap_or(false) {
                            let inv = one / x;
                            p = T::select(moderate, p, p * inv);
                            q = T::select(moderate, q, q * inv);
                            r = T::select(moderate, r, r * inv);
                        }
                        x = T::select(moderate, one, x);
                    }
                    s = (p * p + q * q + r * r).sqrt();
                    s = T::select(p.lt(zero), -s, s);
                    if T::decide(s.eq(zero))? {
                        continue;
                    }
                    if k != m {
                        h[at(k, k - 1)] = -s * x;
                    } else if l != m {
                        h[at(k, k - 1)] = -h[at(k, k - 1)];
                    }
                    p += s;
                    let inv_s = one / s;
                    x = p * inv_s;
                    y = q * inv_s;
                    z = r * inv_s;
                    let inv_p = one / p;
                    q *= inv_p;
                    r *= inv_p;
                    // The reflector I − w wᵀ/… acts on rows k..k+2 from the left and on
                    // columns k..k+2 from the right; slices keep the loops free of bounds
                    // checks.
                    let (above, below) = h.split_at_mut((k + 1) * nn);
                    let rk = &mut above[k * nn + k..k * nn + row_end];
                    let (rk1, rest) = below.split_at_mut(nn);
                    let rk1 = &mut rk1[k..row_end];
                    if notlast {
                        let rk2 = &mut rest[k..row_end];
                        for ((a, b), c) in rk.iter_mut().zip(rk1.iter_mut()).zip(rk2.iter_mut()) {
                            let t = *a + q * *b + r * *c;
                            *c -= t * z;
                            *a -= t * x;
                            *b -= t * y;
                        }
                    } else {
                        for (a, b) in rk.iter_mut().zip(rk1.iter_mut()) {
                            let t = *a + q * *b;
                            *a -= t * x;
                            *b -= t * y;
                        }
                    }
                    let rows = col_start..=n.min(k + 3);
                    reflect_columns(
                        &mut h[rows.start() * nn..(rows.end() + 1) * nn],
                        nn,
                        k,
                        notlast,
                        [x, y, z, q, r],
                    );
                    if with_vectors {
                        // V is column-major, so its columns k..k+2 are contiguous slices.
                        let (ck, rest) = v[k * nn..].split_at_mut(nn);
                        let (ck1, rest) = rest.split_at_mut(nn);
                        if notlast {
                            for ((a, b), c) in
                                ck.iter_mut().zip(ck1.iter_mut()).zip(rest[..nn].iter_mut())
                            {
                                let t = x * *a + y * *b + z * *c;
                                *c -= t * r;
                                *a -= t;
                                *b -= t * q;
                            }
                        } else {
                            for (a, b) in ck.iter_mut().zip(ck1.iter_mut()) {
                                let t = x * *a + y * *b;
                                *a -= t;
                                *b -= t * q;
                            }
                        }
                    }
                }
            }
        }
        if !with_vectors {
            return Ok(());
        }
        if !self.left.is_empty() {
            self.left_vectors::<N>(norm)?;
        }
        if T::decide(norm.eq(zero))? {
            return Ok(());
        }
        let (h, v, d, e) = (
            &mut self.h[..nn * nn],
            &mut self.vectors[..nn * nn],
            &self.re[..nn],
            &self.im[..nn],
        );
        // Back substitution: eigenvectors of the quasi-triangular Schur form, into h.
        for n in (0..nn).rev() {
            p = d[n];
            q = e[n];
            if T::decide(q.eq(zero))? {
                // A real vector.
                let mut l = n;
                h[at(n, n)] = one;
                for i in (0..n).rev() {
                    w = h[at(i, i)] - p;
                    r = zero;
                    for j in l..=n {
                        r += h[at(i, j)] * h[at(j, n)];
                    }
                    if T::decide(e[i].lt(zero))? {
                        z = w;
                        s = r;
                    } else {
                        l = i;
                        if T::decide(e[i].eq(zero))? {
                            h[at(i, n)] = sel!(T, w.ne(zero), -r / w, -r / (eps * norm));
                        } else {
                            // Solve the real 2 × 2 system.
                            x = h[at(i, i + 1)];
                            y = h[at(i + 1, i)];
                            q = (d[i] - p) * (d[i] - p) + e[i] * e[i];
                            let t = (x * s - z * r) / q;
                            h[at(i, n)] = t;
                            h[at(i + 1, n)] =
                                sel!(T, x.abs().gt(z.abs()), (-r - w * t) / x, (-s - y * t) / z);
                        }
                        // Overflow control.
                        let t = h[at(i, n)].abs();
                        if T::decide(((eps * t) * t).gt(one))? {
                            for j in i..=n {
                                h[at(j, n)] /= t;
                            }
                        }
                    }
                }
            } else if T::decide(q.lt(zero))? {
                // A complex vector, for the eigenvalue d[n−1] + j e[n−1] (e[n−1] > 0): its
                // real part goes to column n−1, its imaginary part to column n.
                let mut l = n - 1;
                let wide = h[at(n, n - 1)].abs().gt(h[at(n - 1, n)].abs());
                let (cr, ci) = sel2!(
                    T,
                    wide,
                    (q / h[at(n, n - 1)], -(h[at(n, n)] - p) / h[at(n, n - 1)]),
                    cdiv(zero, -h[at(n - 1, n)], h[at(n - 1, n - 1)] - p, q)
                );
                h[at(n - 1, n - 1)] = cr;
                h[at(n - 1, n)] = ci;
                h[at(n, n - 1)] = zero;
                h[at(n, n)] = one;
                for i in (0..n.saturating_sub(1)).rev() {
                    let (mut ra, mut sa) = (zero, zero);
                    for j in l..=n {
                        ra += h[at(i, j)] * h[at(j, n - 1)];
                        sa += h[at(i, j)] * h[at(j, n)];
                    }
                    w = h[at(i, i)] - p;
                    if T::decide(e[i].lt(zero))? {
                        z = w;
                        r = ra;
                        s = sa;
                    } else {
                        l = i;
                        if T::decide(e[i].eq(zero))? {
                            let (cr, ci) = cdiv(-ra, -sa, w, q);
                            h[at(i, n - 1)] = cr;
                            h[at(i, n)] = ci;
                        } else {
                            // Solve the complex 2 × 2 system.
                            x = h[at(i, i + 1)];
                            y = h[at(i + 1, i)];
                            let mut vr = (d[i] - p) * (d[i] - p) + e[i] * e[i] - q * q;
                            let vi = (d[i] - p) * two * q;
                            vr = T::select(
                                vr.eq(zero) & vi.eq(zero),
                                eps * norm * (w.abs() + q.abs() + x.abs() + y.abs() + z.abs()),
                                vr,
                            );
                            let (cr, ci) =
                                cdiv(x * r - z * ra + q * sa, x * s - z * sa - q * ra, vr, vi);
                            h[at(i, n - 1)] = cr;
                            h[at(i, n)] = ci;
                            let wide = x.abs().gt(z.abs() + q.abs());
                            let (cr, ci) = sel2!(
                                T,
                                wide,
                                (
                                    (-ra - w * h[at(i, n - 1)] + q * h[at(i, n)]) / x,
                                    (-sa - w * h[at(i, n)] - q * h[at(i, n - 1)]) / x
                                ),
                                cdiv(-r - y * h[at(i, n - 1)], -s - y * h[at(i, n)], z, q)
                            );
                            h[at(i + 1, n - 1)] = cr;
                            h[at(i + 1, n)] = ci;
                        }
                        // Overflow control.
                        let t = h[at(i, n - 1)].abs().max(h[at(i, n)].abs());
                        if T::decide(((eps * t) * t).gt(one))? {
                            for j in i..=n {
                                h[at(j, n - 1)] /= t;
                                h[at(j, n)] /= t;
                            }
                        }
                    }
                }
            }
        }
        // Back transformation: eigenvectors of the original matrix, V ← V · X with X (in h)
        // upper triangular; column j of the result is Σ_{k ≤ j} X_kj (column k of V), so going
        // from the last column down only reads columns that are not yet overwritten. A zero
        // X_kj is skipped (adding f·o = ±0 could turn a −0 into +0), per lane in a batch.
        for j in (0..nn).rev() {
            let (left, right) = v.split_at_mut(j * nn);
            let col = &mut right[..nn];
            let d = h[at(j, j)];
            for c in col.iter_mut() {
                *c *= d;
            }
            for k in 0..j {
                let f = h[at(k, j)];
                let nonzero = f.ne(zero);
                match T::decide(nonzero) {
                    Ok(false) => {}
                    Ok(true) => {
                        for (c, o) in col.iter_mut().zip(&left[k * nn..(k + 1) * nn]) {
                            *c += f * *o;
                        }
                    }
                    Err(Diverged) => {
                        for (c, o) in col.iter_mut().zip(&left[k * nn..(k + 1) * nn]) {
                            *c = T::select(nonzero, *c + f * *o, *c);
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

impl Schur<f64> {
    /// Decomposes the column-major, finite `n × n` matrix `a`.
    pub(crate) fn solve(&mut self, a: &[f64], with_vectors: bool) -> Result<(), Failure> {
        let n = self.n;
        for i in 0..n {
            for j in 0..n {
                self.h[i * n + j] = a[i + j * n];
            }
        }
        self.solve_loaded(with_vectors)
    }
}

impl Schur<L4> {
    /// Decomposes the [`LANES`] column-major, finite `n × n` matrices `a`, lane `i` from
    /// `a[i]`, bit for bit as [`Schur::solve`] would one by one (with the same predictions),
    /// or [`Failure::Diverged`] where their iterations part.
    pub(crate) fn solve_batch(
        &mut self,
        a: [&[f64]; LANES],
        with_vectors: bool,
    ) -> Result<(), Failure> {
        let n = self.n;
        for (lane, a) in a.iter().enumerate() {
            for i in 0..n {
                for j in 0..n {
                    self.h[i * n + j].set_lane(lane, a[i + j * n]);
                }
            }
        }
        #[cfg(target_arch = "x86_64")]
        if lanes_available() {
            // SAFETY: the CPU has AVX (checked just above), the one requirement of `run_avx`.
            return unsafe { by_order!(n, self.run_avx(with_vectors)) };
        }
        // `L4` arithmetic needs AVX (its invariant): no batch on this CPU.
        Err(Failure::Diverged)
    }

    /// [`Schur::finish`] for order `N` compiled for AVX, where each [`L4`] operation is one
    /// 256-bit instruction. Without FMA (not enabled here, and Rust never contracts `a * b +
    /// c`), every lane operation is the IEEE `f64` operation.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline(never)]
    fn run_avx<const N: usize>(&mut self, with_vectors: bool) -> Result<(), Failure> {
        self.finish::<N>(with_vectors)
    }
}

impl<T: Real> Schur<T> {
    /// The left eigenvectors of the real Schur form `T = QᵀBQ` (in `h`, with `Q` in `vectors`)
    /// by forward substitution, `zᵀ(T − λI) = 0` column by column (LAPACK `dtrevc`'s left
    /// case), back-transformed to `w_B = Q z`; into `left`, before the right eigenvectors
    /// overwrite `T` and `Q`. `norm` is the 1-norm-like size of `T` used for the
    /// perturbation of exactly singular pivots, as in the right back substitution.
    #[inline(always)]
    fn left_vectors<const N: usize>(&mut self, norm: T) -> Result<(), Diverged> {
        let nn = if N == 0 { self.n } else { N };
        let (t, q, d, e, z) = (
            &self.h[..nn * nn],
            &self.vectors[..nn * nn],
            &self.re[..nn],
            &self.im[..nn],
            &mut self.z[..nn],
        );
        let at = |i: usize, j: usize| i * nn + j;
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        let czero = cx::new(zero, zero);
        let eps = T::splat(f64::EPSILON);
        let tiny = T::select(norm.gt(zero), eps * norm, T::splat(f64::MIN_POSITIVE));
        let mut k = 0;
        while k < nn {
            let lambda = cx::new(d[k], e[k]);
            z.fill(czero);
            let mut j = if T::decide(e[k].eq(zero))? {
                z[k] = cx::new(one, zero);
                k + 1
            } else {
                // The 2 × 2 block [[a, b], [c, dd]] of the pair: zᵀ(B − λI) = 0 is solved by
                // (c, λ − a) and by (λ − dd, b); the larger is the better conditioned.
                let (a, b, c, dd) = (
                    t[at(k, k)],
                    t[at(k, k + 1)],
                    t[at(k + 1, k)],
                    t[at(k + 1, k + 1)],
                );
                let by_c = (cx::new_real(c), cx::sub_real(lambda, a));
                let by_b = (cx::sub_real(lambda, dd), cx::new_real(b));
                let first = (cx::norm_sqr(by_c.0) + cx::norm_sqr(by_c.1))
                    .ge(cx::norm_sqr(by_b.0) + cx::norm_sqr(by_b.1));
                z[k] = cx::select(first, by_c.0, by_b.0);
                z[k + 1] = cx::select(first, by_c.1, by_b.1);
                k + 2
            };
            let mut big_sq = max_norm_sqr(&z[k..j], zero);
            while j < nn {
                let j_prev = j;
                if T::decide(e[j].eq(zero))? {
                    let mut r = czero;
                    for i in k..j {
                        r = cx::add(r, cx::scale(z[i], t[at(i, j)]));
                    }
                    z[j] = cx::div(
                        cx::neg(r),
                        nonzero(tiny, cx::sub(cx::new_real(t[at(j, j)]), lambda)),
                    );
                    j += 1;
                } else {
                    // The block at j, j + 1: z_j (a − λ) + z_{j+1} c = −r1 and
                    // z_j b + z_{j+1} (dd − λ) = −r2, by Cramer's rule.
                    let (mut r1, mut r2) = (czero, czero);
                    for i in k..j {
                        r1 = cx::add(r1, cx::scale(z[i], t[at(i, j)]));
                        r2 = cx::add(r2, cx::scale(z[i], t[at(i, j + 1)]));
                    }
                    let am = cx::sub(cx::new_real(t[at(j, j)]), lambda);
                    let dm = cx::sub(cx::new_real(t[at(j + 1, j + 1)]), lambda);
                    let (b, c) = (t[at(j, j + 1)], t[at(j + 1, j)]);
                    let det = nonzero(tiny, cx::sub_real(cx::mul(am, dm), b * c));
                    z[j] = cx::div(cx::sub(cx::scale(r2, c), cx::mul(r1, dm)), det);
                    z[j + 1] = cx::div(cx::sub(cx::scale(r1, b), cx::mul(r2, am)), det);
                    j += 2;
                }
                // Overflow control, on the running maximum of |z_i|² over z[k..j] (the same
                // maximum as recomputed, without the O(n²) rescan): (ε·big)·big > 1 needs
                // big² > 4.5·10¹⁵, so below 10¹⁵ the square root is skipped.
                big_sq = max_norm_sqr(&z[j_prev..j], big_sq);
                let large = big_sq.gt(T::splat(1e15));
                if !matches!(T::decide(large), Ok(false)) {
                    let big = big_sq.sqrt();
                    if T::decide(large & ((eps * big) * big).gt(one))? {
                        for c in &mut z[k..j] {
                            *c = cx::unscale(*c, big);
                        }
                        big_sq = max_norm_sqr(&z[k..j], zero);
                    }
                }
            }
            // w_B = Q z, z vanishing above k; a zero z_m is skipped (per lane in a batch).
            let col = &mut self.left[k * nn..(k + 1) * nn];
            col.fill(czero);
            for (m, &zm) in z.iter().enumerate().skip(k) {
                let nonzero = zm.re.ne(zero) | zm.im.ne(zero);
                match T::decide(nonzero) {
                    Ok(false) => {}
                    Ok(true) => {
                        for (w, &qm) in col.iter_mut().zip(&q[m * nn..(m + 1) * nn]) {
                            *w = cx::add(*w, cx::scale(zm, qm));
                        }
                    }
                    Err(Diverged) => {
                        for (w, &qm) in col.iter_mut().zip(&q[m * nn..(m + 1) * nn]) {
                            *w = cx::select(nonzero, cx::add(*w, cx::scale(zm, qm)), *w);
                        }
                    }
                }
            }
            if T::decide(e[k].ne(zero))? {
                let (first, second) = self.left[k * nn..(k + 2) * nn].split_at_mut(nn);
                for (s, f) in second.iter_mut().zip(first.iter()) {
                    *s = cx::new(f.re, -f.im);
                }
                k += 2;
            } else {
                k += 1;
            }
        }
        Ok(())
    }
}

/// The index of the prediction nearest to `target` by `|re − target| + im` (the first of equal
/// ones, as `Iterator::min_by` picks), the same in every lane, else [`Diverged`].
#[inline(always)]
fn nearest<T: Real>(unused: &[Complex<T>], target: T) -> Result<usize, Diverged> {
    let mut pick = None;
    for lane in 0..T::LANES {
        let mut best = 0;
        let mut db = ((unused[0].re - target).abs() + unused[0].im).lane(lane);
        for (a, c) in unused.iter().enumerate().skip(1) {
            let da = ((c.re - target).abs() + c.im).lane(lane);
            if db.total_cmp(&da).is_gt() {
                (best, db) = (a, da);
            }
        }
        match pick {
            None => pick = Some(best),
            Some(p) if p != best => return Err(Diverged),
            Some(_) => {}
        }
    }
    Ok(pick.unwrap_or(0))
}

/// `max(start, max_i |z_i|²)` by `Real::max`, in order.
#[inline(always)]
fn max_norm_sqr<T: Real>(z: &[Complex<T>], start: T) -> T {
    let mut big = start;
    for &c in z {
        big = big.max(cx::norm_sqr(c));
    }
    big
}

/// `c`, or `tiny` where `c` is exactly zero (the perturbation of a singular pivot).
#[inline(always)]
fn nonzero<T: Real>(tiny: T, c: Complex<T>) -> Complex<T> {
    let zero = T::splat(0.0);
    cx::select(c.re.eq(zero) & c.im.eq(zero), cx::new(tiny, zero), c)
}

/// [`super::hessenberg::orthes`] in a function of its own (the single-matrix path).
#[inline(never)]
fn outlined_orthes<T: Real, const N: usize>(
    h: &mut [T],
    ort: &mut [T],
    f: &mut [T],
    v: &mut [T],
    n: usize,
    with_vectors: bool,
) -> Result<(), Diverged> {
    super::hessenberg::orthes::<T, N>(h, ort, f, v, n, with_vectors)
}

/// Applies the double-shift reflector from the right to columns `k, k+1 (, k+2)` of every
/// row of the row-major block `m` (rows of length `nn`); `c = [x, y, z, q, r]`.
#[inline(always)]
fn reflect_columns<T: Real>(m: &mut [T], nn: usize, k: usize, notlast: bool, c: [T; 5]) {
    let [x, y, z, q, r] = c;
    if notlast {
        for row in m.chunks_exact_mut(nn) {
            let c = &mut row[k..k + 3];
            let t = x * c[0] + y * c[1] + z * c[2];
            c[2] -= t * r;
            c[0] -= t;
            c[1] -= t * q;
        }
    } else {
        for row in m.chunks_exact_mut(nn) {
            let c = &mut row[k..k + 2];
            let t = x * c[0] + y * c[1];
            c[0] -= t;
            c[1] -= t * q;
        }
    }
}

/// Complex division `(xr + j xi) / (yr + j yi)` without needless overflow (Smith's method),
/// the branch on `|yr| > |yi|` taken per lane.
#[inline(always)]
fn cdiv<T: Real>(xr: T, xi: T, yr: T, yi: T) -> (T, T) {
    let by_re = yr.abs().gt(yi.abs());
    if T::LANES == 1 {
        // One matrix: the branch of the scalar algorithm, one formula evaluated.
        return if T::first(by_re) {
            let r = yi / yr;
            let d = yr + r * yi;
            ((xr + r * xi) / d, (xi - r * xr) / d)
        } else {
            let r = yr / yi;
            let d = yi + r * yr;
            ((r * xr + xi) / d, (r * xi - xr) / d)
        };
    }
    // One ratio and denominator per lane, from whichever part is larger.
    let (big, small) = (T::select(by_re, yr, yi), T::select(by_re, yi, yr));
    let r = small / big;
    let d = big + r * small;
    // yr larger: ((xr + r xi) / d, (xi − r xr) / d); yi larger: ((r xr + xi) / d, (r xi − xr) / d).
    let re = T::select(by_re, (xr + r * xi) / d, (r * xr + xi) / d);
    let im = T::select(by_re, (xi - r * xr) / d, (r * xi - xr) / d);
    (re, im)
}
