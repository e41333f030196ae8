//! Mode tracking: matches the eigenpairs at one speed to those at the previous speed by a
//! minimum-cost assignment (Hungarian algorithm), so a mode keeps its identity across a sweep
//! even where eigenvalues cross in magnitude, frequency or real part.

use ctc_runtime::nalgebra::Complex;

use crate::core::eigen::{descending, modulus};

/// Keeps `n` eigenpair "slots" continuous from one speed to the next.
///
/// The cost of continuing slot `k` (eigenpair `λ_k, v_k` at the previous speed) with the new
/// eigenpair `μ_j, u_j` is
///
/// `c_kj = |λ_k − μ_j| / (|λ_k| + |μ_j|) + w · (1 − MAC(v_k, u_j))`,
/// `MAC(v, u) = |vᴴu|² / (‖v‖² ‖u‖²)`,
///
/// a scale-free eigenvalue distance in `[0, 1]` plus the modal assurance criterion's distance
/// in `[0, 1]` weighted by `w` (`mac_weight`). The assignment minimising `Σ_k c_k,π(k)` is
/// found exactly with the Hungarian algorithm (`O(n³)`). The MAC is evaluated only for pairs
/// whose eigenvalue distance is below [`MAC_RANGE`]; farther pairs get the largest penalty `w`. Without vectors (`w = 0` or none
/// given) only the eigenvalue distance is used. The first speed's slots are in the order of
/// [`super::Eigen::values`] (descending real part, then imaginary part).
///
/// The dominance test: when the row minima `π(k)` fall in distinct columns and each leads
/// its row by more than [`DOMINANCE_MARGIN`], every other assignment `σ` costs at least
/// `DOMINANCE_MARGIN · #{k : σ(k) ≠ π(k)}` more than `π`, so `π` is the unique optimum, the
/// one the Hungarian algorithm returns, and is taken without it. This is the common case of
/// a fine sweep, where each branch moves little, and most MACs are not needed to prove it:
/// [`Tracker::next`] bounds each cost `d + w·(1 − MAC)` by `[d, d + w]` and evaluates a MAC
/// only where the bounds cannot decide the test ([`Tracker::dominant_rows`]); the
/// assignment is the same, bit for bit, as that of the full cost matrix.
pub(crate) struct Tracker {
    order: Vec<usize>,
    n: usize,
    mac_weight: f64,
    /// The slot values at the previous speed.
    prev_values: Vec<Complex<f64>>,
    /// The previous speed's eigenvectors as given (column-major, empty if none): slot `k`'s
    /// vector is column `prev_order[k]`.
    prev_vectors: Vec<Complex<f64>>,
    prev_order: Vec<usize>,
    started: bool,
    /// Row-major costs; in [`Tracker::dominant_rows`] a pending entry holds its lower bound.
    cost: Vec<f64>,
    /// The new values split into real and imaginary parts, and their moduli.
    re: Vec<f64>,
    im: Vec<f64>,
    radius: Vec<f64>,
    /// Whether the previous speed's values are all [`moderate`] (`false` before the second
    /// speed).
    prev_moderate: bool,
    /// Per column of the current row of [`Tracker::dominant_rows`]: whether a pending entry
    /// has been evaluated.
    refined: Vec<bool>,
    taken: Vec<bool>,
    hungarian: Hungarian,
}

impl Tracker {
    /// A tracker for `n` eigenpairs with MAC weight `mac_weight`.
    pub(crate) fn new(n: usize, mac_weight: f64) -> Self {
        Self {
            order: (0..n).collect(),
            n,
            mac_weight,
            prev_values: vec![Complex::new(0.0, 0.0); n],
            prev_vectors: Vec::new(),
            prev_order: (0..n).collect(),
            started: false,
            cost: vec![0.0; n * n],
            re: vec![0.0; n],
            im: vec![0.0; n],
            radius: vec![0.0; n],
            prev_moderate: false,
            refined: vec![false; n],
            taken: vec![false; n],
            hungarian: Hungarian::new(n),
        }
    }

    /// The slot order of the new eigenpairs: `order[k]` is the index (into `values` and the
    /// columns of the column-major `vectors`, which may be empty, else of unit 2-norm) that
    /// continues slot `k`.
    pub(crate) fn next(&mut self, values: &[Complex<f64>], vectors: &[Complex<f64>]) -> &[usize] {
        let n = self.n;
        if !self.started {
            let order = &mut self.order;
            order.iter_mut().enumerate().for_each(|(k, o)| *o = k);
            order.sort_by(|&a, &b| descending(values[a], values[b]));
        } else if n > 0 {
            let use_vectors =
                self.mac_weight > 0.0 && !vectors.is_empty() && !self.prev_vectors.is_empty();
            let split = self.re.iter_mut().zip(&mut self.im).zip(&mut self.radius);
            let mut all_moderate = true;
            for (((re, im), r), &m) in split.zip(&values[..n]) {
                (*re, *im, *r) = (m.re, m.im, modulus(m));
                all_moderate &= moderate(m);
            }
            let checked = !(all_moderate && self.prev_moderate);
            self.prev_moderate = all_moderate;
            let (dominant, lazy) = self.dominant_rows(vectors, use_vectors, checked);
            if !dominant {
                if lazy {
                    self.fill_costs(vectors, use_vectors);
                }
                self.hungarian.solve(&self.cost, &mut self.order);
            }
        }
        self.started = true;
        for (p, &j) in self.prev_values.iter_mut().zip(&self.order) {
            *p = values[j];
        }
        if vectors.is_empty() {
            self.prev_vectors.clear();
        } else {
            // One copy (a `memcpy`) of the whole matrix and of the order, rather than `n`
            // column copies.
            self.prev_vectors.resize(n * n, Complex::new(0.0, 0.0));
            self.prev_vectors.copy_from_slice(&vectors[..n * n]);
            self.prev_order.copy_from_slice(&self.order);
        }
        &self.order
    }

    /// The full cost matrix (every MAC in range evaluated), for the Hungarian algorithm.
    fn fill_costs(&mut self, vectors: &[Complex<f64>], use_vectors: bool) {
        let mut cost = std::mem::take(&mut self.cost);
        for (k, row) in cost.chunks_exact_mut(self.n).enumerate() {
            self.exact_row(row, k, vectors, use_vectors);
        }
        self.cost = cost;
    }

    /// The dominance test (see [`Tracker`]) of the full cost matrix, its `π` into `order`,
    /// evaluating a MAC only where needed; `false` exactly when the test fails on the full
    /// matrix, as the plain `dominant_assignment` of the tests would find it (`order` is
    /// then scratch). Second: whether MACs were skipped (lazy), so that `cost` is not the
    /// full matrix; else it is.
    ///
    /// Proof of equality. An entry with `d < MAC_RANGE` (`d` the distance, `w` finite) has
    /// the cost `x = d + w·t` with `t = 1 − min(|vᴴu|², 1) ∈ [0, 1]` (`min` ignores a NaN), so
    /// `d ≤ x ≤ d + w` in floating point too (rounding is monotone), `x` is finite and the
    /// final `is_finite` replacement does not apply: such an entry starts `pending` with the
    /// lower bound `lo = d` and the upper bound `hi = d + w`. Every other entry is evaluated
    /// exactly (`lo = hi = x`). Let `b` be the (first) column of the smallest `lo` of the row
    /// and `s` the smallest `lo` of the other columns. If `s − hi_b > DOMINANCE_MARGIN`, then
    /// every other entry has `x_j ≥ lo_j ≥ s > hi_b ≥ x_b`: `b` is the unique row minimum,
    /// and the exact second smallest `x` is `≥ s`, so its lead over `x_b` is
    /// `≥ s − hi_b > DOMINANCE_MARGIN` (rounded subtraction is monotone in both operands):
    /// the test accepts the row with column `b`. Otherwise, if `b` or the
    /// column holding `s` is pending, it is evaluated and the test repeated (at most `n`
    /// times). If both are exact, `x_b = lo_b` is the row minimum (`x_j ≥ lo_j ≥ lo_b`) and
    /// the second smallest `x` is at most `s` (two exact entries `x_b ≤ s`), so the lead is
    /// `≤ s − x_b ≤ DOMINANCE_MARGIN`: the test rejects the row. The test of
    /// distinct columns is the same, row by row, so the result and `order` are its own.
    ///
    /// `checked`: whether [`bounds`] must check its entries for finiteness (not where the
    /// values of both speeds are [`moderate`]).
    fn dominant_rows(
        &mut self,
        vectors: &[Complex<f64>],
        use_vectors: bool,
        checked: bool,
    ) -> (bool, bool) {
        let (n, w) = (self.n, self.mac_weight);
        let mut cost = std::mem::take(&mut self.cost);
        let (prev, re, im, radius) = (&self.prev_values, &self.re, &self.im, &self.radius);
        let lazy = use_vectors
            && w.is_finite()
            && if checked || w > MODERATE_HUGE {
                bounds::<true>(&mut cost, prev, w, re, im, radius)
            } else {
                bounds::<false>(&mut cost, prev, w, re, im, radius)
            };
        self.cost = cost;
        if !lazy {
            self.fill_costs(vectors, use_vectors);
        }
        // The fields as separate borrows, so that the loop keeps them in registers.
        let Self {
            cost,
            prev_vectors,
            prev_order,
            refined,
            taken,
            order,
            ..
        } = self;
        let (order, taken, refined) = (&mut order[..n], &mut taken[..n], &mut refined[..n]);
        taken.fill(false);
        let mut dominant = true;
        for (k, row) in cost.chunks_exact_mut(n).enumerate() {
            // Pending: holds `d < MAC_RANGE`, not yet evaluated (every exact entry of `bounds`
            // is `d + w ≥ d ≥ MAC_RANGE`).
            let pending =
                |row: &[f64], refined: &[bool], j: usize| lazy && row[j] < MAC_RANGE && !refined[j];
            let mut top = Top2::of(row);
            let mut any_refined = false;
            loop {
                let best_pending = pending(row, refined, top.best);
                let hi = if best_pending {
                    top.first + w
                } else {
                    top.first
                };
                if top.second - hi > DOMINANCE_MARGIN {
                    break;
                }
                let j = if best_pending {
                    top.best
                } else if top.runner_up < n && pending(row, refined, top.runner_up) {
                    top.runner_up
                } else {
                    dominant = false;
                    break;
                };
                let v = &prev_vectors[prev_order[k] * n..][..n];
                let x = full_cost(row[j], w, Some((v, &vectors[j * n..][..n])));
                row[j] = x;
                refined[j] = true;
                any_refined = true;
                if j == top.best && x < top.second {
                    // Every other entry is still `≥ second > x`: `b` stays the unique
                    // minimum, and `second` (at `runner_up`) the least of the others.
                    top.first = x;
                } else {
                    top = Top2::of(row);
                }
            }
            if any_refined {
                refined.fill(false);
            }
            if !dominant || taken[top.best] {
                dominant = false;
                break;
            }
            taken[top.best] = true;
            order[k] = top.best;
        }
        (dominant, lazy)
    }

    /// Row `k` of the full cost matrix.
    fn exact_row(&self, row: &mut [f64], k: usize, vectors: &[Complex<f64>], use_vectors: bool) {
        let (n, w) = (self.n, self.mac_weight);
        distances(row, self.prev_values[k], &self.re, &self.im, &self.radius);
        if use_vectors {
            let v = &self.prev_vectors[self.prev_order[k] * n..][..n];
            for (c, u) in row.iter_mut().zip(vectors[..n * n].chunks_exact(n)) {
                *c = full_cost(*c, w, Some((v, u)));
            }
        } else {
            for c in row {
                *c = full_cost(*c, w, None);
            }
        }
    }
}

/// The two smallest entries of a row scanned in column order, as the dominance test finds
/// them: `first` at the first column `best` that holds it, `second` the next order
/// statistic (equal to `first` on a tie), at `runner_up` (`usize::MAX` while there is none).
struct Top2 {
    best: usize,
    first: f64,
    runner_up: usize,
    second: f64,
}

impl Top2 {
    fn new() -> Self {
        Self {
            best: 0,
            first: f64::INFINITY,
            runner_up: usize::MAX,
            second: f64::INFINITY,
        }
    }

    /// The two smallest entries of `row`.
    #[inline(always)]
    fn of(row: &[f64]) -> Self {
        let mut top = Self::new();
        for (j, &c) in row.iter().enumerate() {
            top.push(j, c);
        }
        top
    }

    #[inline(always)]
    fn push(&mut self, j: usize, c: f64) {
        if c < self.first {
            self.second = self.first;
            self.runner_up = self.best;
            self.first = c;
            self.best = j;
        } else if c < self.second {
            self.second = c;
            self.runner_up = j;
        }
    }
}

/// The distances `|l − μ_j| / (|l| + |μ_j|)` (0 where the sum vanishes) into `row`, for
/// `μ_j = re_j + i·im_j` with `radius_j = |μ_j|`: the operations of `modulus(l − μ) / scale`,
/// in its order, on split parts so that the loop vectorises.
#[inline(always)]
fn distances(row: &mut [f64], l: Complex<f64>, re: &[f64], im: &[f64], radius: &[f64]) {
    let rl = modulus(l);
    for (((c, &mr), &mi), &r) in row.iter_mut().zip(re).zip(im).zip(radius) {
        let (dr, di) = (l.re - mr, l.im - mi);
        let scale = rl + r;
        let d = (dr * dr + di * di).sqrt() / scale;
        *c = if scale > 0.0 { d } else { 0.0 };
    }
}

/// The cost matrix of [`Tracker::dominant_rows`] with vectors, row `k` from `prev[k]`, if
/// every entry comes out finite (else `false`, and `cost` is scratch; checked only if
/// `CHECKED`, see below where it is not needed): the distance
/// `d = |λ_k − μ_j| / (|λ_k| + |μ_j|)` of [`distances`] itself where `d < MAC_RANGE` (a lower
/// bound of the cost, pending) and the exact cost `d + w` of [`full_cost`] elsewhere.
///
/// `d` is computed without [`distances`]' guard of a zero denominator and the costs without
/// [`full_cost`]'s replacement of a non-finite value, as neither is needed where all are
/// finite: the moduli are `≥ 0` (or NaN), so a denominator that is not positive is 0 or NaN
/// and makes `d` NaN or `∞`, and so the entry (`d + w` with `w` finite); a finite entry has a
/// positive denominator, where the guard keeps `d`, and is not replaced.
///
/// All entries are finite (`CHECKED = false` may skip the test) where every value of both
/// speeds is [`moderate`] and `w ≤ 2^1000`: then `|μ|² ∈ [2^-1000, 2^1001]` (a square of at
/// least `2^-500` does not underflow, rounding is monotone), so the denominator lies in
/// `[2^-500, 2^502]`; the numerator `|λ − μ|` is at most `√(2 · 2^1002)`, so
/// `d ≤ 2^502 / 2^-500 = 2^1002` and `d + w < 2^1003`, far below overflow.
///
/// Not inlined: as a function of its own its slices are known not to overlap, and the loop
/// vectorises without overlap checks.
#[inline(never)]
#[must_use]
fn bounds<const CHECKED: bool>(
    cost: &mut [f64],
    prev: &[Complex<f64>],
    w: f64,
    re: &[f64],
    im: &[f64],
    radius: &[f64],
) -> bool {
    let n = re.len();
    let mut finite = true;
    for (row, &l) in cost.chunks_exact_mut(n).zip(prev) {
        let rl = modulus(l);
        for (((c, &mr), &mi), &r) in row.iter_mut().zip(re).zip(im).zip(radius) {
            let (dr, di) = (l.re - mr, l.im - mi);
            let d = (dr * dr + di * di).sqrt() / (rl + r);
            // `d + 0 = d` exactly, as `d` is never `-0` (`√(+0) / scale = +0`): one masked
            // addition rather than a select between `d` and `d + w`.
            *c = d + if d < MAC_RANGE { 0.0 } else { w };
            if CHECKED {
                // `c ≥ 0` or NaN: finite exactly where below `∞`.
                finite &= *c < f64::INFINITY;
            }
        }
    }
    finite
}

/// The smallest `max(|Re λ|, |Im λ|)` of a [`moderate`] value, `2^-500`.
const MODERATE_TINY: f64 = f64::from_bits((1023 - 500) << 52);
/// The largest `max(|Re λ|, |Im λ|)` of a [`moderate`] value, `2^500`.
const MODERATE_LARGE: f64 = f64::from_bits((1023 + 500) << 52);
/// The largest weight `w` for which [`bounds`] needs no finiteness check, `2^1000`.
const MODERATE_HUGE: f64 = f64::from_bits((1023 + 1000) << 52);

/// Whether both parts of `v` are finite and the larger magnitude lies in
/// `[2^-500, 2^500]`, a range in which [`bounds`] cannot overflow or divide by zero.
#[inline(always)]
fn moderate(v: Complex<f64>) -> bool {
    let (a, b) = (v.re.abs(), v.im.abs());
    // A NaN part fails the first two tests. Without short-circuits: no branches.
    (a <= MODERATE_LARGE) & (b <= MODERATE_LARGE) & ((a >= MODERATE_TINY) | (b >= MODERATE_TINY))
}

/// The eigenvectors `v_k` (previous speed) and `u_j` (new speed) of one cost entry.
type VectorPair<'a> = (&'a [Complex<f64>], &'a [Complex<f64>]);

/// The cost from the distance `d`: `d + w·(1 − |vᴴu|²)` (`|vᴴu|²` capped at 1) for vectors
/// `v`, `u` with `d < MAC_RANGE`, `d + w` beyond, `d` without vectors; `2 + w` if that is not
/// finite.
#[inline(always)]
fn full_cost(d: f64, w: f64, vectors: Option<VectorPair<'_>>) -> f64 {
    let c = match vectors {
        // Far apart in eigenvalue: the largest MAC penalty, without computing it (this can
        // only make an already unlikely continuation costlier).
        Some(_) if d >= MAC_RANGE => d + w,
        // The vectors are of unit norm, so MAC = |vᴴu|².
        Some((v, u)) => {
            let dot: Complex<f64> = v.iter().zip(u).map(|(a, b)| a.conj() * b).sum();
            d + w * (1.0 - dot.norm_sqr().min(1.0))
        }
        None => d,
    };
    if c.is_finite() { c } else { 2.0 + w }
}

/// Predicts each tracked slot's eigenvalue at the next speed of a sweep from its values at the
/// last (up to) [`PREDICTOR_POINTS`] speeds, by the interpolating polynomial in the speed
/// (Lagrange form), for use as QR shifts ([`crate::core::eigen::EigenSolver::predictions`]): a shift
/// close to an eigenvalue deflates it in fewer QR sweeps (on the ESTM at 10,000 speeds, the
/// cubic needs about 5 sweeps per solve where the last value needs 9). Predictions only steer
/// the iteration; any value gives the same eigenvalues.
pub(crate) struct Predictor {
    n: usize,
    /// Speeds of the stored points, a ring of [`PREDICTOR_POINTS`] entries.
    speeds: [f64; PREDICTOR_POINTS],
    /// Slot values at those speeds, `n` per point, in the same ring order.
    values: Vec<Complex<f64>>,
    /// Number of stored points and the ring position of the newest.
    count: usize,
    newest: usize,
}

/// The number of past points [`Predictor`] interpolates (4: a cubic).
pub(crate) const PREDICTOR_POINTS: usize = 4;

/// The largest sum `Σ |w_i|` of Lagrange weights [`Predictor::predict`] accepts: the factor by
/// which the rounding noise of the stored values can grow in the prediction. 256 admits the
/// cubic up to four equal steps past the newest point (`Σ |w_i|` = 15, 49, 111, 209 for one to
/// four steps), which the batched sweep needs: its fourth lane is predicted four steps ahead.
/// (With 64, lanes three and four fell back to a parabola, and the batch needed 2.4 % more
/// instructions, for more QR sweeps.)
pub(crate) const MAX_WEIGHT_SUM: f64 = 256.0;

impl Predictor {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            speeds: [0.0; PREDICTOR_POINTS],
            values: vec![Complex::new(0.0, 0.0); PREDICTOR_POINTS * n],
            count: 0,
            newest: 0,
        }
    }

    /// The ring position of the `age`-th newest point (0: the newest).
    fn slot(&self, age: usize) -> usize {
        (self.newest + PREDICTOR_POINTS - age) % PREDICTOR_POINTS
    }

    /// Records the slot values (`values[order[k]]` continues slot `k`) at `speed`.
    pub(crate) fn push(&mut self, speed: f64, values: &[Complex<f64>], order: &[usize]) {
        let n = self.n;
        self.newest = if self.count == 0 {
            0
        } else {
            (self.newest + 1) % PREDICTOR_POINTS
        };
        self.count = (self.count + 1).min(PREDICTOR_POINTS);
        self.speeds[self.newest] = speed;
        let at = self.newest * n;
        for (v, &j) in self.values[at..at + n].iter_mut().zip(order) {
            *v = values[j];
        }
    }

    /// The predicted slot values at `speed` (one per slot whose last value has `Im ≥ 0`, with
    /// `Im` replaced by its magnitude), into `out`; empty before the first point. Uses the
    /// most recent `m` points whose Lagrange weights `w_i = Π_{j≠i} (v − v_j) / (v_i − v_j)`
    /// are finite and moderate (`Σ |w_i| ≤` [`MAX_WEIGHT_SUM`]), so a repeated speed or a far
    /// extrapolation falls back to fewer points (at least the last value).
    pub(crate) fn predict(&self, speed: f64, out: &mut Vec<Complex<f64>>) {
        out.clear();
        if self.count == 0 {
            return;
        }
        let n = self.n;
        // The speeds and the slot values of the points by age (0: the newest), looked up
        // once; the arithmetic below is that of the Lagrange form, in the same order.
        let speeds: [f64; PREDICTOR_POINTS] =
            std::array::from_fn(|age| self.speeds[self.slot(age)]);
        let rows: [&[Complex<f64>]; PREDICTOR_POINTS] = std::array::from_fn(|age| {
            let at = self.slot(age) * n;
            &self.values[at..at + n]
        });
        let (mut used, mut weights) = (1, [1.0; PREDICTOR_POINTS]);
        for m in (2..=self.count).rev() {
            let mut trial = [0.0; PREDICTOR_POINTS];
            for (i, (w, &si)) in trial.iter_mut().zip(&speeds).enumerate().take(m) {
                *w = 1.0;
                for (j, &sj) in speeds.iter().enumerate().take(m) {
                    if j != i {
                        *w *= (speed - sj) / (si - sj);
                    }
                }
            }
            let total: f64 = trial.iter().map(|w| w.abs()).sum();
            if total.is_finite() && total <= MAX_WEIGHT_SUM {
                used = m;
                weights = trial;
                break;
            }
        }
        for k in 0..n {
            if rows[0][k].im < 0.0 {
                continue;
            }
            let mut p = Complex::new(0.0, 0.0);
            for (row, &w) in rows.iter().zip(&weights).take(used) {
                p += row[k] * w;
            }
            if p.re.is_finite() && p.im.is_finite() {
                out.push(Complex::new(p.re, p.im.abs()));
            }
        }
    }
}

/// The smallest lead of a row's cheapest entry over the row's other entries for which the
/// dominance test (see [`Tracker`]) accepts the row minima without the Hungarian algorithm; far above
/// the rounding of the costs (`O(ε)`, each cost lies in `[0, 2 + w]`).
pub(crate) const DOMINANCE_MARGIN: f64 = 1e-9;

/// The dominance test (see [`Tracker`]) on a full cost matrix, as the tracker applied it
/// before [`Tracker::dominant_rows`], kept as the tests' reference: the assignment of every
/// row to its cheapest column, if the row minima fall in distinct columns and each leads its
/// row by more than [`DOMINANCE_MARGIN`]. Writes `π` into `col_of_row` and returns `true`;
/// otherwise returns `false` (`col_of_row` is then scratch).
#[cfg(test)]
pub(crate) fn dominant_assignment(
    cost: &[f64],
    n: usize,
    col_of_row: &mut [usize],
    taken: &mut [bool],
) -> bool {
    taken.fill(false);
    for (k, row) in cost.chunks_exact(n).enumerate() {
        let (mut best, mut first, mut second) = (0, f64::INFINITY, f64::INFINITY);
        for (j, &c) in row.iter().enumerate() {
            if c < first {
                second = first;
                first = c;
                best = j;
            } else if c < second {
                second = c;
            }
        }
        // Written so that a NaN cost fails the test.
        let leads = second - first > DOMINANCE_MARGIN;
        if !leads || taken[best] {
            return false;
        }
        taken[best] = true;
        col_of_row[k] = best;
    }
    true
}

/// Relative eigenvalue distance beyond which the tracker does not evaluate the MAC.
pub(crate) const MAC_RANGE: f64 = 0.25;

/// The modal assurance criterion `|vᴴu|² / (‖v‖² ‖u‖²)` ∈ [0, 1] (0 for a zero vector); the
/// tracker uses the unit-norm shortcut `|vᴴu|²`.
#[cfg(test)]
pub(crate) fn mac(v: &[Complex<f64>], u: &[Complex<f64>]) -> f64 {
    let dot: Complex<f64> = v.iter().zip(u).map(|(a, b)| a.conj() * b).sum();
    let nv: f64 = v.iter().map(|c| c.norm_sqr()).sum();
    let nu: f64 = u.iter().map(|c| c.norm_sqr()).sum();
    if nv == 0.0 || nu == 0.0 {
        0.0
    } else {
        (dot.norm_sqr() / (nv * nu)).min(1.0)
    }
}

/// The Hungarian (Kuhn–Munkres) algorithm with potentials for a square cost matrix, with
/// buffers reused across calls.
pub(crate) struct Hungarian {
    n: usize,
    u: Vec<f64>,
    v: Vec<f64>,
    p: Vec<usize>,
    way: Vec<usize>,
    minv: Vec<f64>,
    used: Vec<bool>,
}

impl Hungarian {
    /// Buffers for `n × n` problems.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            u: vec![0.0; n + 1],
            v: vec![0.0; n + 1],
            p: vec![0; n + 1],
            way: vec![0; n + 1],
            minv: vec![0.0; n + 1],
            used: vec![false; n + 1],
        }
    }

    /// The assignment `row → column` minimising the total cost, into `col_of_row`;
    /// `cost[r * n + c]` must be finite.
    pub(crate) fn solve(&mut self, cost: &[f64], col_of_row: &mut [usize]) {
        let n = self.n;
        debug_assert_eq!(cost.len(), n * n);
        self.u.fill(0.0);
        self.v.fill(0.0);
        self.p.fill(0);
        self.way.fill(0);
        // Rows and columns are 1-based here; index 0 is the virtual start column.
        for i in 1..=n {
            self.p[0] = i;
            let mut j0 = 0;
            self.minv.fill(f64::INFINITY);
            self.used.fill(false);
            loop {
                self.used[j0] = true;
                let i0 = self.p[j0];
                let mut delta = f64::INFINITY;
                let mut j1 = 0;
                for j in 1..=n {
                    if !self.used[j] {
                        let cur = cost[(i0 - 1) * n + (j - 1)] - self.u[i0] - self.v[j];
                        if cur < self.minv[j] {
                            self.minv[j] = cur;
                            self.way[j] = j0;
                        }
                        if self.minv[j] < delta || j1 == 0 {
                            delta = self.minv[j];
                            j1 = j;
                        }
                    }
                }
                for j in 0..=n {
                    if self.used[j] {
                        self.u[self.p[j]] += delta;
                        self.v[j] -= delta;
                    } else {
                        self.minv[j] -= delta;
                    }
                }
                j0 = j1;
                if self.p[j0] == 0 {
                    break;
                }
            }
            loop {
                let j1 = self.way[j0];
                self.p[j0] = self.p[j1];
                j0 = j1;
                if j0 == 0 {
                    break;
                }
            }
        }
        for j in 1..=n {
            if self.p[j] != 0 {
                col_of_row[self.p[j] - 1] = j - 1;
            }
        }
    }
}

#[cfg(test)]
#[path = "track_tests.rs"]
mod tests;
