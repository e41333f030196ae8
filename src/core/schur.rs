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

use ctc_runtime::nalgebra::Complex;

/// From this order up, faer is used instead of this solver.
pub(crate) const LARGE: usize = 24;

/// Workspace for `n × n` problems. After [`Schur::solve`], `re[k] + j im[k]` are the
/// eigenvalues (a complex pair at `k, k+1` with `im[k] > 0`), and, if vectors were requested,
/// column `k` of `vectors` (column-major `n × n`) is the eigenvector of a real eigenvalue, or
/// columns `k, k+1` are the real and imaginary parts of the eigenvector of `re[k] + j im[k]`.
pub(crate) struct Schur {
    n: usize,
    h: Vec<f64>,
    pub(crate) vectors: Vec<f64>,
    ort: Vec<f64>,
    work: Vec<f64>,
    scale: Vec<f64>,
    /// Eigenvalue predictions (one per real eigenvalue or complex pair, `Im ≥ 0`), e.g. the
    /// eigenvalues at the previous speed of a sweep; used as the first shift of each new active
    /// block. Empty: plain Francis shifts.
    pub(crate) prediction: Vec<Complex<f64>>,
    unused: Vec<Complex<f64>>,
    pub(crate) re: Vec<f64>,
    pub(crate) im: Vec<f64>,
    /// Empty, or (after [`Schur::compute_left`], which sizes it) column `k` (column-major `n × n`) is a left eigenvector `w`
    /// (`wᵀA = λ_k wᵀ`, no conjugation) of `λ_k = re[k] + j im[k]`, of unspecified scale; the
    /// column of the second member of a pair is the conjugate of the first.
    pub(crate) left: Vec<Complex<f64>>,
    /// A left eigenvector of the Schur form, for one eigenvalue at a time.
    z: Vec<Complex<f64>>,
}

/// The QR iteration needed more than [`MAX_ITER`] sweeps for one eigenvalue.
#[derive(Debug)]
pub(crate) struct NotConverged;

/// Iteration limit per eigenvalue (EISPACK uses 30; the exceptional shifts at 10 and 30 make
/// more rarely useful, so this is generous).
const MAX_ITER: usize = 100;

impl Schur {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            h: vec![0.0; n * n],
            vectors: vec![0.0; n * n],
            ort: vec![0.0; n],
            work: vec![0.0; n],
            scale: vec![1.0; n],
            prediction: Vec::with_capacity(n),
            unused: Vec::with_capacity(n),
            re: vec![0.0; n],
            im: vec![0.0; n],
            left: Vec::new(),
            z: Vec::new(),
        }
    }

    /// Makes every later [`Schur::solve`] with vectors compute the left eigenvectors as well
    /// (into [`Schur::left`]).
    pub(crate) fn compute_left(&mut self) {
        let n = self.n;
        self.left = vec![Complex::new(0.0, 0.0); n * n];
        self.z = vec![Complex::new(0.0, 0.0); n];
    }

    /// Decomposes the column-major, finite `n × n` matrix `a`.
    pub(crate) fn solve(&mut self, a: &[f64], with_vectors: bool) -> Result<(), NotConverged> {
        let n = self.n;
        for i in 0..n {
            for j in 0..n {
                self.h[i * n + j] = a[i + j * n];
            }
        }
        // Monomorphised for the common small orders, so that loop bounds are constants
        // (unrolled, without bounds checks); `0` is the general code.
        match n {
            2 => self.decompose::<2>(with_vectors)?,
            3 => self.decompose::<3>(with_vectors)?,
            4 => self.decompose::<4>(with_vectors)?,
            5 => self.decompose::<5>(with_vectors)?,
            6 => self.decompose::<6>(with_vectors)?,
            7 => self.decompose::<7>(with_vectors)?,
            8 => self.decompose::<8>(with_vectors)?,
            _ => self.decompose::<0>(with_vectors)?,
        }
        if with_vectors {
            // Eigenvectors of A = D B D⁻¹ from those of the balanced B: v = D v_B, and the
            // left ones w = D⁻¹ w_B (from u_Bᵀ D⁻¹ A D = λ u_Bᵀ).
            for i in 0..n {
                let d = self.scale[i];
                if d != 1.0 {
                    for j in 0..n {
                        self.vectors[j * n + i] *= d;
                    }
                    if !self.left.is_empty() {
                        // 1/d is exact (a power of 2): the same as dividing by d.
                        let inv = 1.0 / d;
                        for j in 0..n {
                            self.left[j * n + i] *= inv;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Balancing, Hessenberg reduction and QR iteration for order `N` (`0`: any order).
    fn decompose<const N: usize>(&mut self, with_vectors: bool) -> Result<(), NotConverged> {
        debug_assert!(N == 0 || N == self.n);
        self.balance::<N>();
        self.orthes::<N>(with_vectors);
        self.hqr2::<N>(with_vectors)
    }

    /// Balances `h` in place, `h ← D⁻¹ h D`, so that each row and column (off the diagonal)
    /// have similar 1-norms; `D = diag(scale)`, powers of 2 (so the scaling is exact).
    fn balance<const N: usize>(&mut self) {
        const RADIX: f64 = 2.0;
        let n = if N == 0 { self.n } else { N };
        let h = &mut self.h[..n * n];
        let scale = &mut self.scale[..n];
        scale.fill(1.0);
        for _ in 0..64 {
            let mut done = true;
            for i in 0..n {
                let mut c = 0.0;
                let mut r = 0.0;
                for j in 0..n {
                    if j != i {
                        c += h[j * n + i].abs();
                        r += h[i * n + j].abs();
                    }
                }
                if c == 0.0 || r == 0.0 {
                    continue;
                }
                let s = c + r;
                let mut f = 1.0;
                let mut g = r / RADIX;
                while c < g {
                    f *= RADIX;
                    c *= RADIX * RADIX;
                }
                g = r * RADIX;
                while c > g {
                    f /= RADIX;
                    c /= RADIX * RADIX;
                }
                // With f = 1, c + r is s, never below 0.95 s: the division is skipped.
                if f != 1.0 && (c + r) / f < 0.95 * s {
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
    fn orthes<const N: usize>(&mut self, with_vectors: bool) {
        super::hessenberg::orthes::<N>(
            &mut self.h,
            &mut self.ort,
            &mut self.work,
            &mut self.vectors,
            self.n,
            with_vectors,
        );
    }

    /// Francis double-shift QR from Hessenberg to real Schur form, then (with vectors) back
    /// substitution and back transformation. Without vectors, the transformations are applied
    /// to the active block only (EISPACK `hqr`).
    ///
    /// Over 150 lines by design: a line-by-line port of EISPACK/JAMA `hqr2`, kept in the shape
    /// of its reference so that it can be checked against it; the one exception to the
    /// function-length rule (issue 10).
    #[allow(clippy::many_single_char_names, clippy::too_many_lines)]
    fn hqr2<const N: usize>(&mut self, with_vectors: bool) -> Result<(), NotConverged> {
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
        let eps = f64::EPSILON;
        let mut exshift = 0.0;
        let (mut p, mut q): (f64, f64);
        let (mut r, mut s, mut z) = (0.0, 0.0, 0.0);
        let (mut w, mut x, mut y);
        let mut norm = 0.0;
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
                if s == 0.0 {
                    s = norm;
                }
                // `<=` (EISPACK has `<`) so that an all-zero block (s = norm = 0) deflates.
                if h[at(l, l - 1)].abs() <= eps * s {
                    break;
                }
                l -= 1;
            }
            if l == n {
                // One root found.
                h[at(n, n)] += exshift;
                d[n] = h[at(n, n)];
                e[n] = 0.0;
                top -= 1;
                iter = 0;
            } else if l == n - 1 {
                // Two roots found.
                w = h[at(n, n - 1)] * h[at(n - 1, n)];
                p = (h[at(n - 1, n - 1)] - h[at(n, n)]) / 2.0;
                q = p * p + w;
                z = q.abs().sqrt();
                h[at(n, n)] += exshift;
                h[at(n - 1, n - 1)] += exshift;
                x = h[at(n, n)];
                if q >= 0.0 {
                    // A real pair.
                    z = if p >= 0.0 { p + z } else { p - z };
                    d[n - 1] = x + z;
                    d[n] = d[n - 1];
                    if z != 0.0 {
                        d[n] = x - w / z;
                    }
                    e[n - 1] = 0.0;
                    e[n] = 0.0;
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
                y = 0.0;
                w = 0.0;
                if l < n {
                    y = h[at(n - 1, n - 1)];
                    w = h[at(n, n - 1)] * h[at(n - 1, n)];
                }
                if iter == 0 && !unused.is_empty() {
                    // A predicted eigenvalue (pair) as the first shift of a new block: a shift
                    // close to an eigenvalue deflates it at the bottom in one or two sweeps.
                    // The double shift σ₁, σ₂ enters only as x + y = σ₁ + σ₂ and
                    // xy − w = σ₁σ₂; the matrix is currently shifted by `exshift`.
                    let target = x + exshift;
                    let k = (0..unused.len())
                        .min_by(|&a, &b| {
                            let da = (unused[a].re - target).abs() + unused[a].im;
                            let db = (unused[b].re - target).abs() + unused[b].im;
                            da.total_cmp(&db)
                        })
                        .unwrap_or(0);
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
                    x = 0.75 * s;
                    y = x;
                    w = -0.4375 * s * s;
                }
                if iter == 30 {
                    // MATLAB's exceptional shift.
                    s = (y - x) / 2.0;
                    s = s * s + w;
                    if s > 0.0 {
                        s = s.sqrt();
                        if y < x {
                            s = -s;
                        }
                        s = x - w / ((y - x) / 2.0 + s);
                        for i in 0..=n {
                            h[at(i, i)] -= s;
                        }
                        exshift += s;
                        x = 0.964;
                        y = x;
                        w = x;
                    }
                }
                iter += 1;
                if iter > MAX_ITER {
                    return Err(NotConverged);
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
                    let inv = 1.0 / s;
                    p *= inv;
                    q *= inv;
                    r *= inv;
                    if m == l {
                        break;
                    }
                    if h[at(m, m - 1)].abs() * (q.abs() + r.abs())
                        < eps
                            * (p.abs()
                                * (h[at(m - 1, m - 1)].abs() + z.abs() + h[at(m + 1, m + 1)].abs()))
                    {
                        break;
                    }
                    m -= 1;
                }
                for i in m + 2..=n {
                    h[at(i, i - 2)] = 0.0;
                    if i > m + 2 {
                        h[at(i, i - 3)] = 0.0;
                    }
                }
                // Double QR step on rows l..=n and columns m..=n.
                let (row_end, col_start) = if with_vectors { (nn, 0) } else { (n + 1, l) };
                for k in m..n {
                    let notlast = k != n - 1;
                    if k != m {
                        p = h[at(k, k - 1)];
                        q = h[at(k + 1, k - 1)];
                        r = if notlast { h[at(k + 2, k - 1)] } else { 0.0 };
                        x = p.abs() + q.abs() + r.abs();
                        if x == 0.0 {
                            continue;
                        }
                        if (1e-140..=1e140).contains(&x) {
                            // The squares below can neither overflow nor underflow, so the
                            // set-up skips EISPACK's scaling by x, a division on the
                            // latency-bound chain from one reflector to the next (the
                            // reflector depends on p : q : r only).
                            x = 1.0;
                        } else {
                            let inv = 1.0 / x;
                            p *= inv;
                            q *= inv;
                            r *= inv;
                        }
                    }
                    s = (p * p + q * q + r * r).sqrt();
                    if p < 0.0 {
                        s = -s;
                    }
                    if s == 0.0 {
                        continue;
                    }
                    if k != m {
                        h[at(k, k - 1)] = -s * x;
                    } else if l != m {
                        h[at(k, k - 1)] = -h[at(k, k - 1)];
                    }
                    p += s;
                    let inv_s = 1.0 / s;
                    x = p * inv_s;
                    y = q * inv_s;
                    z = r * inv_s;
                    let inv_p = 1.0 / p;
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
                        x,
                        y,
                        z,
                        q,
                        r,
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
            self.left_vectors::<N>(norm);
        }
        if norm == 0.0 {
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
            if q == 0.0 {
                // A real vector.
                let mut l = n;
                h[at(n, n)] = 1.0;
                for i in (0..n).rev() {
                    w = h[at(i, i)] - p;
                    r = 0.0;
                    for j in l..=n {
                        r += h[at(i, j)] * h[at(j, n)];
                    }
                    if e[i] < 0.0 {
                        z = w;
                        s = r;
                    } else {
                        l = i;
                        if e[i] == 0.0 {
                            h[at(i, n)] = if w != 0.0 { -r / w } else { -r / (eps * norm) };
                        } else {
                            // Solve the real 2 × 2 system.
                            x = h[at(i, i + 1)];
                            y = h[at(i + 1, i)];
                            q = (d[i] - p) * (d[i] - p) + e[i] * e[i];
                            let t = (x * s - z * r) / q;
                            h[at(i, n)] = t;
                            h[at(i + 1, n)] = if x.abs() > z.abs() {
                                (-r - w * t) / x
                            } else {
                                (-s - y * t) / z
                            };
                        }
                        // Overflow control.
                        let t = h[at(i, n)].abs();
                        if (eps * t) * t > 1.0 {
                            for j in i..=n {
                                h[at(j, n)] /= t;
                            }
                        }
                    }
                }
            } else if q < 0.0 {
                // A complex vector, for the eigenvalue d[n−1] + j e[n−1] (e[n−1] > 0): its
                // real part goes to column n−1, its imaginary part to column n.
                let mut l = n - 1;
                if h[at(n, n - 1)].abs() > h[at(n - 1, n)].abs() {
                    h[at(n - 1, n - 1)] = q / h[at(n, n - 1)];
                    h[at(n - 1, n)] = -(h[at(n, n)] - p) / h[at(n, n - 1)];
                } else {
                    let (cr, ci) = cdiv(0.0, -h[at(n - 1, n)], h[at(n - 1, n - 1)] - p, q);
                    h[at(n - 1, n - 1)] = cr;
                    h[at(n - 1, n)] = ci;
                }
                h[at(n, n - 1)] = 0.0;
                h[at(n, n)] = 1.0;
                for i in (0..n.saturating_sub(1)).rev() {
                    let (mut ra, mut sa) = (0.0, 0.0);
                    for j in l..=n {
                        ra += h[at(i, j)] * h[at(j, n - 1)];
                        sa += h[at(i, j)] * h[at(j, n)];
                    }
                    w = h[at(i, i)] - p;
                    if e[i] < 0.0 {
                        z = w;
                        r = ra;
                        s = sa;
                    } else {
                        l = i;
                        if e[i] == 0.0 {
                            let (cr, ci) = cdiv(-ra, -sa, w, q);
                            h[at(i, n - 1)] = cr;
                            h[at(i, n)] = ci;
                        } else {
                            // Solve the complex 2 × 2 system.
                            x = h[at(i, i + 1)];
                            y = h[at(i + 1, i)];
                            let mut vr = (d[i] - p) * (d[i] - p) + e[i] * e[i] - q * q;
                            let vi = (d[i] - p) * 2.0 * q;
                            if vr == 0.0 && vi == 0.0 {
                                vr = eps * norm * (w.abs() + q.abs() + x.abs() + y.abs() + z.abs());
                            }
                            let (cr, ci) =
                                cdiv(x * r - z * ra + q * sa, x * s - z * sa - q * ra, vr, vi);
                            h[at(i, n - 1)] = cr;
                            h[at(i, n)] = ci;
                            if x.abs() > z.abs() + q.abs() {
                                h[at(i + 1, n - 1)] =
                                    (-ra - w * h[at(i, n - 1)] + q * h[at(i, n)]) / x;
                                h[at(i + 1, n)] = (-sa - w * h[at(i, n)] - q * h[at(i, n - 1)]) / x;
                            } else {
                                let (cr, ci) =
                                    cdiv(-r - y * h[at(i, n - 1)], -s - y * h[at(i, n)], z, q);
                                h[at(i + 1, n - 1)] = cr;
                                h[at(i + 1, n)] = ci;
                            }
                        }
                        // Overflow control.
                        let t = h[at(i, n - 1)].abs().max(h[at(i, n)].abs());
                        if (eps * t) * t > 1.0 {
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
        // from the last column down only reads columns that are not yet overwritten.
        for j in (0..nn).rev() {
            let (left, right) = v.split_at_mut(j * nn);
            let col = &mut right[..nn];
            let d = h[at(j, j)];
            col.iter_mut().for_each(|c| *c *= d);
            for k in 0..j {
                let f = h[at(k, j)];
                if f != 0.0 {
                    for (c, o) in col.iter_mut().zip(&left[k * nn..(k + 1) * nn]) {
                        *c += f * o;
                    }
                }
            }
        }
        Ok(())
    }
}

impl Schur {
    /// The left eigenvectors of the real Schur form `T = QᵀBQ` (in `h`, with `Q` in `vectors`)
    /// by forward substitution, `zᵀ(T − λI) = 0` column by column (LAPACK `dtrevc`'s left
    /// case), back-transformed to `w_B = Q z`; into `left`, before the right eigenvectors
    /// overwrite `T` and `Q`. `norm` is the 1-norm-like size of `T` used for the
    /// perturbation of exactly singular pivots, as in the right back substitution.
    fn left_vectors<const N: usize>(&mut self, norm: f64) {
        let nn = if N == 0 { self.n } else { N };
        let (t, q, d, e, z) = (
            &self.h[..nn * nn],
            &self.vectors[..nn * nn],
            &self.re[..nn],
            &self.im[..nn],
            &mut self.z[..nn],
        );
        let at = |i: usize, j: usize| i * nn + j;
        let tiny = if norm > 0.0 {
            f64::EPSILON * norm
        } else {
            f64::MIN_POSITIVE
        };
        let nonzero = |c: Complex<f64>| {
            if c.re == 0.0 && c.im == 0.0 {
                Complex::new(tiny, 0.0)
            } else {
                c
            }
        };
        let mut k = 0;
        while k < nn {
            let lambda = Complex::new(d[k], e[k]);
            z.fill(Complex::new(0.0, 0.0));
            let mut j = if e[k] == 0.0 {
                z[k] = Complex::new(1.0, 0.0);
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
                let one = (Complex::new(c, 0.0), lambda - a);
                let two = (lambda - dd, Complex::new(b, 0.0));
                let size = |p: &(Complex<f64>, Complex<f64>)| p.0.norm_sqr() + p.1.norm_sqr();
                let pick = if size(&one) >= size(&two) { one } else { two };
                z[k] = pick.0;
                z[k + 1] = pick.1;
                k + 2
            };
            let mut big_sq = z[k..j].iter().map(|c| c.norm_sqr()).fold(0.0, f64::max);
            while j < nn {
                let j_prev = j;
                if e[j] == 0.0 {
                    let mut r = Complex::new(0.0, 0.0);
                    for i in k..j {
                        r += z[i] * t[at(i, j)];
                    }
                    z[j] = -r / nonzero(Complex::new(t[at(j, j)], 0.0) - lambda);
                    j += 1;
                } else {
                    // The block at j, j + 1: z_j (a − λ) + z_{j+1} c = −r1 and
                    // z_j b + z_{j+1} (dd − λ) = −r2, by Cramer's rule.
                    let (mut r1, mut r2) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
                    for i in k..j {
                        r1 += z[i] * t[at(i, j)];
                        r2 += z[i] * t[at(i, j + 1)];
                    }
                    let am = Complex::new(t[at(j, j)], 0.0) - lambda;
                    let dm = Complex::new(t[at(j + 1, j + 1)], 0.0) - lambda;
                    let (b, c) = (t[at(j, j + 1)], t[at(j + 1, j)]);
                    let det = nonzero(am * dm - b * c);
                    z[j] = (c * r2 - r1 * dm) / det;
                    z[j + 1] = (b * r1 - r2 * am) / det;
                    j += 2;
                }
                // Overflow control, on the running maximum of |z_i|² over z[k..j] (the same
                // maximum as recomputed, without the O(n²) rescan): (ε·big)·big > 1 needs
                // big² > 4.5·10¹⁵, so below 10¹⁵ the square root is skipped.
                big_sq = z[j_prev..j]
                    .iter()
                    .map(|c| c.norm_sqr())
                    .fold(big_sq, f64::max);
                if big_sq > 1e15 {
                    let big = big_sq.sqrt();
                    if (f64::EPSILON * big) * big > 1.0 {
                        z[k..j].iter_mut().for_each(|c| *c /= big);
                        big_sq = z[k..j].iter().map(|c| c.norm_sqr()).fold(0.0, f64::max);
                    }
                }
            }
            // w_B = Q z, z vanishing above k.
            let col = &mut self.left[k * nn..(k + 1) * nn];
            col.fill(Complex::new(0.0, 0.0));
            for (m, &zm) in z.iter().enumerate().skip(k) {
                if zm.re != 0.0 || zm.im != 0.0 {
                    for (w, &qm) in col.iter_mut().zip(&q[m * nn..(m + 1) * nn]) {
                        *w += zm * qm;
                    }
                }
            }
            if e[k] != 0.0 {
                let (first, second) = self.left[k * nn..(k + 2) * nn].split_at_mut(nn);
                for (s, f) in second.iter_mut().zip(first.iter()) {
                    *s = f.conj();
                }
                k += 2;
            } else {
                k += 1;
            }
        }
    }
}

/// Applies the double-shift reflector from the right to columns `k, k+1 (, k+2)` of every
/// row of the row-major block `m` (rows of length `nn`).
#[allow(clippy::too_many_arguments)]
#[inline]
fn reflect_columns(
    m: &mut [f64],
    nn: usize,
    k: usize,
    notlast: bool,
    x: f64,
    y: f64,
    z: f64,
    q: f64,
    r: f64,
) {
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

/// Complex division `(xr + j xi) / (yr + j yi)` without needless overflow (Smith's method).
fn cdiv(xr: f64, xi: f64, yr: f64, yi: f64) -> (f64, f64) {
    if yr.abs() > yi.abs() {
        let r = yi / yr;
        let d = yr + r * yi;
        ((xr + r * xi) / d, (xi - r * xr) / d)
    } else {
        let r = yr / yi;
        let d = yi + r * yr;
        ((r * xr + xi) / d, (r * xi - xr) / d)
    }
}
