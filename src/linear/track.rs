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
pub(crate) struct Tracker {
    order: Vec<usize>,
    n: usize,
    mac_weight: f64,
    prev_values: Vec<Complex<f64>>,
    prev_vectors: Vec<Complex<f64>>,
    started: bool,
    cost: Vec<f64>,
    radius: Vec<f64>,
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
            started: false,
            cost: vec![0.0; n * n],
            radius: vec![0.0; n],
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
        } else {
            let use_vectors =
                self.mac_weight > 0.0 && !vectors.is_empty() && !self.prev_vectors.is_empty();
            for (r, &m) in self.radius.iter_mut().zip(values) {
                *r = modulus(m);
            }
            for k in 0..n {
                let l = self.prev_values[k];
                let rl = modulus(l);
                for j in 0..n {
                    let m = values[j];
                    let scale = rl + self.radius[j];
                    let mut c = if scale > 0.0 {
                        modulus(l - m) / scale
                    } else {
                        0.0
                    };
                    if use_vectors && c >= MAC_RANGE {
                        // Far apart in eigenvalue: the largest MAC penalty, without computing
                        // it (this can only make an already unlikely continuation costlier).
                        c += self.mac_weight;
                    } else if use_vectors {
                        // The vectors are of unit norm, so MAC = |vᴴu|².
                        let v = &self.prev_vectors[k * n..(k + 1) * n];
                        let u = &vectors[j * n..(j + 1) * n];
                        let dot: Complex<f64> = v.iter().zip(u).map(|(a, b)| a.conj() * b).sum();
                        c += self.mac_weight * (1.0 - dot.norm_sqr().min(1.0));
                    }
                    self.cost[k * n + j] = if c.is_finite() {
                        c
                    } else {
                        2.0 + self.mac_weight
                    };
                }
            }
            if !dominant_assignment(&self.cost, n, &mut self.order, &mut self.taken) {
                self.hungarian.solve(&self.cost, &mut self.order);
            }
        }
        self.started = true;
        let order = &self.order;
        for (k, &j) in order.iter().enumerate() {
            self.prev_values[k] = values[j];
        }
        if vectors.is_empty() {
            self.prev_vectors.clear();
        } else {
            self.prev_vectors.resize(n * n, Complex::new(0.0, 0.0));
            for (k, &j) in order.iter().enumerate() {
                self.prev_vectors[k * n..(k + 1) * n].copy_from_slice(&vectors[j * n..(j + 1) * n]);
            }
        }
        &self.order
    }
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
    /// are finite and moderate (`Σ |w_i| ≤ 64`), so a repeated speed or a far extrapolation
    /// falls back to fewer points (at least the last value).
    pub(crate) fn predict(&self, speed: f64, out: &mut Vec<Complex<f64>>) {
        out.clear();
        if self.count == 0 {
            return;
        }
        let n = self.n;
        let (mut used, mut weights) = (1, [1.0; PREDICTOR_POINTS]);
        for m in (2..=self.count).rev() {
            let mut trial = [0.0; PREDICTOR_POINTS];
            for (i, w) in trial.iter_mut().enumerate().take(m) {
                let si = self.speeds[self.slot(i)];
                *w = 1.0;
                for j in (0..m).filter(|&j| j != i) {
                    let sj = self.speeds[self.slot(j)];
                    *w *= (speed - sj) / (si - sj);
                }
            }
            let total: f64 = trial.iter().map(|w| w.abs()).sum();
            if total.is_finite() && total <= 64.0 {
                used = m;
                weights = trial;
                break;
            }
        }
        let last = self.newest * n;
        for k in 0..n {
            if self.values[last + k].im < 0.0 {
                continue;
            }
            let mut p = Complex::new(0.0, 0.0);
            for (age, &w) in weights.iter().enumerate().take(used) {
                p += self.values[self.slot(age) * n + k] * w;
            }
            if p.re.is_finite() && p.im.is_finite() {
                out.push(Complex::new(p.re, p.im.abs()));
            }
        }
    }
}

/// The smallest lead of a row's cheapest entry over the row's other entries for which
/// [`dominant_assignment`] accepts the row minima without the Hungarian algorithm; far above
/// the rounding of the costs (`O(ε)`, each cost lies in `[0, 2 + w]`).
pub(crate) const DOMINANCE_MARGIN: f64 = 1e-9;

/// The assignment of every row to its cheapest column, if that is one: when the row minima
/// fall in distinct columns and each leads its row by more than [`DOMINANCE_MARGIN`], then
/// every other assignment `σ` costs at least `DOMINANCE_MARGIN · #{k : σ(k) ≠ π(k)}` more
/// than `π`, so `π` is the unique optimum, the one the Hungarian algorithm returns. Writes `π`
/// into `col_of_row` and returns `true`; otherwise returns `false` (`col_of_row` is then
/// scratch). This is the common case of a fine sweep, where each branch moves little.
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
mod tests {
    use super::*;

    /// Brute force over all permutations of a small cost matrix.
    fn brute(cost: &[f64], n: usize) -> f64 {
        fn rec(cost: &[f64], n: usize, row: usize, used: &mut Vec<bool>, acc: f64, best: &mut f64) {
            if row == n {
                *best = best.min(acc);
                return;
            }
            for c in 0..n {
                if !used[c] {
                    used[c] = true;
                    rec(cost, n, row + 1, used, acc + cost[row * n + c], best);
                    used[c] = false;
                }
            }
        }
        let mut best = f64::INFINITY;
        rec(cost, n, 0, &mut vec![false; n], 0.0, &mut best);
        best
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(7), failure_persistence: None, ..Default::default()
        })]
        /// The Hungarian assignment is a permutation with the brute-force minimum cost.
        #[test]
        fn hungarian_is_optimal(n in 1usize..7, seed in proptest::collection::vec(0.0f64..10.0, 49)) {
            let cost: Vec<f64> = seed[..n * n].to_vec();
            let mut perm = vec![0; n];
            Hungarian::new(n).solve(&cost, &mut perm);
            let mut seen = perm.clone();
            seen.sort_unstable();
            proptest::prop_assert_eq!(seen, (0..n).collect::<Vec<_>>());
            let total: f64 = perm.iter().enumerate().map(|(r, &c)| cost[r * n + c]).sum();
            proptest::prop_assert!((total - brute(&cost, n)).abs() < 1e-9);
        }
    }

    #[test]
    fn mac_is_scale_and_phase_invariant() {
        let v = [Complex::new(1.0, 2.0), Complex::new(-0.5, 0.1)];
        let s = Complex::new(-3.0, 0.7);
        let u: Vec<_> = v.iter().map(|c| c * s).collect();
        assert!((mac(&v, &u) - 1.0).abs() < 1e-14);
        let w = [Complex::new(-0.1, 0.5) * 2.0, Complex::new(2.0, 1.0) * 2.0];
        // w is orthogonal to v: conj(v)·w = (1−2i)(−0.2+i) + (−0.5−0.1i)(4+2i) = 1.8+1.4i − 1.8−1.4i.
        assert!(mac(&v, &w) < 1e-14);
    }
}
