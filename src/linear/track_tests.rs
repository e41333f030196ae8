//! Tests of mode tracking and shift prediction: the Hungarian algorithm against brute force,
//! the lazy tracker and the predictor against their verbatim references.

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

/// The bit-built bounds of [`moderate`] are the powers of two their docs name.
#[test]
fn moderate_bounds_are_the_named_powers_of_two() {
    assert_eq!(MODERATE_TINY, 2f64.powi(-500));
    assert_eq!(MODERATE_LARGE, 2f64.powi(500));
    assert_eq!(MODERATE_HUGE, 2f64.powi(1000));
    assert!(moderate(Complex::new(0.0, 2f64.powi(-500))));
    assert!(!moderate(Complex::new(2f64.powi(-501), -2f64.powi(-501))));
    assert!(!moderate(Complex::new(1.0, f64::NAN)));
    assert!(!moderate(Complex::new(f64::INFINITY, 1.0)));
    assert!(!moderate(Complex::new(0.0, 0.0)));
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

/// The tracker as it was before the lazy MAC (every cost evaluated, then
/// [`dominant_assignment`] or the Hungarian algorithm), kept verbatim as the reference of
/// `lazy_tracker_equals_the_full_cost_matrix`; it also counts which paths it took.
struct Reference {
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
    /// Calls decided by dominance, by the Hungarian algorithm, and rows with a second
    /// entry in MAC range.
    dominant: usize,
    hungarian_calls: usize,
    crowded_rows: usize,
}

impl Reference {
    fn new(n: usize, mac_weight: f64) -> Self {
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
            dominant: 0,
            hungarian_calls: 0,
            crowded_rows: 0,
        }
    }

    fn next(&mut self, values: &[Complex<f64>], vectors: &[Complex<f64>]) -> &[usize] {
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
                let mut in_range = 0;
                for j in 0..n {
                    let m = values[j];
                    let scale = rl + self.radius[j];
                    let mut c = if scale > 0.0 {
                        modulus(l - m) / scale
                    } else {
                        0.0
                    };
                    if use_vectors && c >= MAC_RANGE {
                        c += self.mac_weight;
                    } else if use_vectors {
                        in_range += 1;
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
                self.crowded_rows += usize::from(in_range > 1);
            }
            if dominant_assignment(&self.cost, n, &mut self.order, &mut self.taken) {
                self.dominant += 1;
            } else {
                self.hungarian_calls += 1;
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

/// A unit vector drifting from `base` by `step`, as a new speed's eigenvector would.
fn drift(base: &mut [Complex<f64>], step: f64, rng: &mut ctc_test_support::Rng) {
    for c in base.iter_mut() {
        *c += Complex::new(rng.uniform(-step, step), rng.uniform(-step, step));
    }
    let norm = base.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    base.iter_mut().for_each(|c| *c /= norm);
}

/// [`Tracker::next`], which evaluates a MAC only where the dominance test needs it, returns
/// the order of the full cost matrix's assignment at every step of seeded random sweeps:
/// drifting eigenvalues (real ones and conjugate pairs, crossing and crowding so that
/// rows hold several entries in MAC range and dominance often fails), drifting unit
/// vectors, the solver's order shuffled, steps without vectors, weights 0 to 3, and now
/// and then a repeated, zero or non-finite eigenvalue, or all of them scaled to the
/// edges of the [`moderate`] range.
#[test]
fn lazy_tracker_equals_the_full_cost_matrix() {
    let mut rng = ctc_test_support::Rng(0x7ac4_e12d_5eed_0001);
    let (mut dominant, mut hungarian, mut crowded, mut steps) = (0, 0, 0, 0);
    for case in 0..400 {
        let n = 1 + case % 9;
        let w = [1.0, 0.0, 0.3, 3.0][case % 4];
        let spread = [0.05, 0.5, 5.0][case % 3];
        let mut tracker = Tracker::new(n, w);
        let mut reference = Reference::new(n, w);
        let mut values: Vec<Complex<f64>> = Vec::with_capacity(n);
        while values.len() < n {
            let re = rng.uniform(-spread, spread);
            if values.len() + 1 < n && rng.uniform(0.0, 1.0) < 0.6 {
                let im = rng.uniform(0.0, spread);
                values.extend([Complex::new(re, im), Complex::new(re, -im)]);
            } else {
                values.push(Complex::new(re, 0.0));
            }
        }
        let mut vectors: Vec<Complex<f64>> = (0..n * n)
            .map(|_| Complex::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)))
            .collect();
        for col in vectors.chunks_exact_mut(n) {
            drift(col, 0.0, &mut rng);
        }
        for step in 0..60 {
            let rate = spread * [0.002, 0.02, 0.2][step % 3];
            for v in values.iter_mut() {
                *v += Complex::new(rng.uniform(-rate, rate), rng.uniform(-rate, rate));
            }
            let vec_step = [0.01, 0.1, 1.0][(case + step) % 3];
            for col in vectors.chunks_exact_mut(n) {
                drift(col, vec_step, &mut rng);
            }
            let mut shown = values.clone();
            let special = rng.uniform(0.0, 1.0);
            if n > 1 && special < 0.05 {
                shown[1] = shown[0];
            } else if special < 0.08 {
                shown[0] = Complex::new(0.0, 0.0);
            } else if special < 0.09 {
                shown[n - 1] = Complex::new(f64::NAN, 0.0);
            } else if special < 0.1 {
                shown[0] = Complex::new(f64::INFINITY, 1.0);
            }
            if case % 5 == 0 {
                // A rigid-body mode: exactly zero at every speed.
                shown[n - 1] = Complex::new(0.0, 0.0);
            }
            if case % 7 == 3 && step >= 30 {
                // Beyond the range of `moderate` values (squares that underflow or
                // overflow), just outside it, and just inside.
                let scale = [1e-170, 1e170, 1e-155, 1e155, 1e-145, 1e145][case / 7 % 6];
                shown.iter_mut().for_each(|v| *v *= scale);
            }
            // The solver's order: a random rotation of the columns.
            let shift = (rng.uniform(0.0, n as f64) as usize).min(n - 1);
            shown.rotate_left(shift);
            let mut cols = vectors.clone();
            cols.rotate_left(shift * n);
            if rng.uniform(0.0, 1.0) < 0.1 {
                cols.clear();
            }
            let expected = reference.next(&shown, &cols).to_vec();
            assert_eq!(
                tracker.next(&shown, &cols),
                &expected[..],
                "case {case}, step {step}"
            );
            steps += 1;
        }
        dominant += reference.dominant;
        hungarian += reference.hungarian_calls;
        crowded += reference.crowded_rows;
    }
    // Every path is exercised often: dominance, its failure, and crowded rows.
    assert!(dominant > steps / 4, "{dominant} of {steps} steps dominant");
    assert!(
        hungarian > steps / 20,
        "{hungarian} of {steps} steps by Hungarian"
    );
    assert!(
        crowded > steps / 4,
        "{crowded} crowded rows in {steps} steps"
    );
}

/// [`Predictor::predict`] as it was before the ring lookups were hoisted out of its loops,
/// kept verbatim as the reference of `predictor_equals_its_reference`.
fn predict_reference(pr: &Predictor, speed: f64, out: &mut Vec<Complex<f64>>) {
    out.clear();
    if pr.count == 0 {
        return;
    }
    let n = pr.n;
    let (mut used, mut weights) = (1, [1.0; PREDICTOR_POINTS]);
    for m in (2..=pr.count).rev() {
        let mut trial = [0.0; PREDICTOR_POINTS];
        for (i, w) in trial.iter_mut().enumerate().take(m) {
            let si = pr.speeds[pr.slot(i)];
            *w = 1.0;
            for j in (0..m).filter(|&j| j != i) {
                let sj = pr.speeds[pr.slot(j)];
                *w *= (speed - sj) / (si - sj);
            }
        }
        let total: f64 = trial.iter().map(|w| w.abs()).sum();
        if total.is_finite() && total <= MAX_WEIGHT_SUM {
            used = m;
            weights = trial;
            break;
        }
    }
    let last = pr.newest * n;
    for k in 0..n {
        if pr.values[last + k].im < 0.0 {
            continue;
        }
        let mut p = Complex::new(0.0, 0.0);
        for (age, &w) in weights.iter().enumerate().take(used) {
            p += pr.values[pr.slot(age) * n + k] * w;
        }
        if p.re.is_finite() && p.im.is_finite() {
            out.push(Complex::new(p.re, p.im.abs()));
        }
    }
}

/// The predictions are bit for bit those of the reference over seeded random sweeps:
/// before and after the ring fills, with repeated speeds and far extrapolations (where
/// fewer points are used) and non-finite values.
#[test]
fn predictor_equals_its_reference() {
    let mut rng = ctc_test_support::Rng(0x9e37_79b9_7f4a_7c15);
    let (mut got, mut want) = (Vec::new(), Vec::new());
    let mut far_jumps = 0;
    for case in 0..200 {
        let n = 1 + case % 8;
        let mut pr = Predictor::new(n);
        let mut speed = rng.uniform(0.0, 10.0);
        for step in 0..30 {
            let next = match step % 7 {
                0 => speed,
                1 => speed + rng.uniform(0.0, 50.0),
                _ => speed + rng.uniform(1e-3, 0.1),
            };
            predict_reference(&pr, next, &mut want);
            pr.predict(next, &mut got);
            let bits = |v: &[Complex<f64>]| -> Vec<(u64, u64)> {
                v.iter().map(|c| (c.re.to_bits(), c.im.to_bits())).collect()
            };
            assert_eq!(bits(&got), bits(&want), "case {case}, step {step}");
            let mut values: Vec<Complex<f64>> = (0..n)
                .map(|_| Complex::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)))
                .collect();
            if rng.uniform(0.0, 1.0) < 0.02 {
                values[0] = Complex::new(f64::NAN, 1.0);
            }
            let mut order: Vec<usize> = (0..n).collect();
            order.rotate_left(step % n);
            pr.push(next, &values, &order);
            far_jumps += usize::from(step % 7 == 1 && pr.count == PREDICTOR_POINTS);
            speed = next;
        }
    }
    assert!(far_jumps > 100);
}
