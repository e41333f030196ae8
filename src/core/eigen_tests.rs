//! Tests of the eigen-solver: the compact solver against faer, predictions, left vectors, and
//! the batch of four lanes against the single solves.

use super::*;

/// Seeded uniform numbers in `[−1, 1)` (test-support's xorshift generator).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = ctc_test_support::Rng(seed);
    move || rng.uniform(-1.0, 1.0)
}

/// Shift predictions change the iteration, not the result: with the eigenvalues of a
/// nearby matrix, or with nonsense, the spectrum is the same to rounding.
#[test]
fn predictions_do_not_change_the_result() {
    let mut uniform = uniform(0x0bad_5eed);
    for n in 2..=12 {
        let j: Vec<f64> = (0..n * n).map(|_| uniform()).collect();
        let near: Vec<f64> = j.iter().map(|x| x * (1.0 + 1e-3 * uniform())).collect();
        let norm = j.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut plain = EigenSolver::new(n, true);
        plain.solve(&j).unwrap();
        for guess in [&near, &vec![1e6; n * n]] {
            let mut warm = EigenSolver::new(n, true);
            warm.solve(guess).unwrap();
            warm.predict_from_last();
            warm.solve(&j).unwrap();
            for l in &plain.values {
                let d = warm
                    .values
                    .iter()
                    .map(|m| (m - l).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(d <= 1e-12 * norm, "n = {n}: {l} missing ({d:e})");
            }
            for k in 0..n {
                let v = &warm.vectors[k * n..(k + 1) * n];
                let res: f64 = (0..n)
                    .map(|r| {
                        let jv: Complex<f64> = (0..n).map(|c| v[c] * j[r + c * n]).sum();
                        (jv - warm.values[k] * v[r]).norm_sqr()
                    })
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    res <= 1e-13 * n as f64 * (norm + warm.values[k].norm()),
                    "n = {n}: {res:e}"
                );
            }
        }
    }
}

/// The left eigenvectors of the compact solver satisfy `wᵀJ = λ wᵀ` on random matrices of
/// every order it handles, a conjugate pair has conjugate left vectors, and the right
/// vectors are the same with or without them (the left ones are read off the Schur form
/// before the back substitution overwrites it).
#[test]
fn left_eigenvectors_satisfy_the_transposed_problem() {
    let mut uniform = uniform(0x5eed_1ef7);
    for n in 1..LARGE {
        for trial in 0..5 {
            // Every other trial spans ten decades of scale, to exercise the balancing.
            let j = matrix(&mut uniform, n, trial);
            let norm = j.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mut plain = EigenSolver::with_backend(n, true, false);
            let mut left = EigenSolver::with_backend(n, true, false);
            assert!(left.compute_left());
            plain.solve(&j).unwrap();
            left.solve(&j).unwrap();
            assert_eq!(plain.values, left.values);
            assert_eq!(plain.vectors, left.vectors);
            let w_all = left.left();
            for k in 0..n {
                let w = &w_all[k * n..(k + 1) * n];
                let size = w.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
                assert!(size > 0.0 && size.is_finite(), "n = {n}: |w| = {size}");
                let l = left.values[k];
                let res = left_residual(&j, n, w, l) / size;
                assert!(
                    res <= 1e-12 * n as f64 * (norm + l.norm()),
                    "n = {n}, trial {trial}, λ = {l}: residual {res:e}"
                );
                if l.im > 0.0 {
                    let u = &w_all[(k + 1) * n..(k + 2) * n];
                    assert_eq!(left.values[k + 1], l.conj());
                    assert!(w.iter().zip(u).all(|(a, b)| *a == b.conj()));
                }
            }
        }
    }
}

/// `‖J v − λ v‖₂` for the column-major `n × n` matrix `j`.
fn right_residual(j: &[f64], n: usize, v: &[Complex<f64>], l: Complex<f64>) -> f64 {
    (0..n)
        .map(|r| {
            let jv: Complex<f64> = (0..n).map(|c| v[c] * j[r + c * n]).sum();
            (jv - l * v[r]).norm_sqr()
        })
        .sum::<f64>()
        .sqrt()
}

/// `‖wᵀ J − λ wᵀ‖₂` for the column-major `n × n` matrix `j`.
fn left_residual(j: &[f64], n: usize, w: &[Complex<f64>], l: Complex<f64>) -> f64 {
    (0..n)
        .map(|c| {
            let wj: Complex<f64> = (0..n).map(|r| w[r] * j[r + c * n]).sum();
            (wj - l * w[c]).norm_sqr()
        })
        .sum::<f64>()
        .sqrt()
}

/// The conditioning threshold of the batches under test (the sweeps' `WELL_CONDITIONED`).
const WELL: f64 = 1e-3;

/// A solved single solver for `j` (vectors and left vectors), with `predictions`.
fn single(j: &[f64], n: usize, predictions: &[Complex<f64>]) -> EigenSolver {
    let mut s = EigenSolver::with_backend(n, true, false);
    assert!(s.compute_left());
    s.predictions().unwrap().extend_from_slice(predictions);
    s.solve(j).unwrap();
    s
}

/// `(values, vectors, left vectors)` of `s`, as bits.
fn bits(s: &EigenSolver) -> Vec<u64> {
    let parts = |c: &Complex<f64>| [c.re.to_bits(), c.im.to_bits()];
    (s.values.iter().chain(&s.vectors).chain(s.left()))
        .flat_map(parts)
        .collect()
}

/// Random `n × n` matrices, every other one spanning ten decades of scale.
fn matrix(uniform: &mut impl FnMut() -> f64, n: usize, trial: usize) -> Vec<f64> {
    (0..n * n)
        .map(|k| {
            let s = if trial % 2 == 1 {
                10f64.powi((k % n) as i32 - (k / n) as i32)
            } else {
                1.0
            };
            uniform() * s
        })
        .collect()
}

/// With the same matrix and predictions in every lane, no lane can part from the others,
/// and each lane of the batch is the single solve bit for bit: values, right and left
/// vectors, on random matrices of every order the compact solver takes.
#[test]
fn batch_of_equal_lanes_is_the_single_solve_bit_for_bit() {
    if !lanes_available() {
        eprintln!("skipped: this CPU has no AVX, so sweeps do not batch");
        return;
    }
    let mut uniform = uniform(0xba7c_4e55);
    for n in 1..LARGE {
        for trial in 0..4 {
            let j = matrix(&mut uniform, n, trial);
            // Half of the trials with predictions: the eigenvalues of a nearby matrix.
            let predictions: Vec<Complex<f64>> = if trial < 2 {
                Vec::new()
            } else {
                let near: Vec<f64> = j.iter().map(|x| x * (1.0 + 1e-6 * uniform())).collect();
                let mut s = single(&near, n, &[]);
                s.values.retain(|l| l.im >= 0.0);
                std::mem::take(&mut s.values)
            };
            let want = single(&j, n, &predictions);
            let mut batch = EigenBatch::new(n, WELL).unwrap();
            for lane in 0..LANES {
                batch.set_predictions(lane, &predictions);
            }
            assert!(batch.solve([&j, &j, &j, &j]), "n = {n}, trial {trial}");
            let mut got = EigenSolver::with_backend(n, true, false);
            assert!(got.compute_left());
            // The single solve's participation columns, where every mode passes its checks.
            let mut p = vec![0.0; n * n];
            let passed =
                participation_from_left(n, &want.vectors, want.left(), &want.values, WELL, &mut p)
                    .unwrap();
            let columns = |p: &[f64]| -> Vec<u64> {
                (0..n)
                    .filter(|&k| want.values[k].im >= 0.0)
                    .flat_map(|k| p[k * n..(k + 1) * n].iter().map(|x| x.to_bits()))
                    .collect()
            };
            for lane in 0..LANES {
                assert!(batch.unpack_into(lane, &mut got));
                let at = format!("n = {n}, trial {trial}, lane {lane}");
                assert_eq!(bits(&got), bits(&want), "{at}");
                assert_eq!(got.participation().is_some(), passed, "{at}");
                if let Some(q) = got.participation() {
                    assert_eq!(columns(q), columns(&p), "{at}");
                }
            }
        }
    }
}

/// Four nearby matrices (relative perturbations 10⁻⁸…10⁻³, as between the speeds of a
/// sweep): where the batch does not part, each lane is an eigendecomposition of its own
/// matrix — `‖Jv − λv‖` and `‖wᵀJ − λwᵀ‖` at rounding level, the eigenvalues those of the
/// single solve to `10⁻¹²·‖J‖`; and at least most batches do not part.
#[test]
fn batch_lanes_are_eigendecompositions_of_their_own_matrices() {
    if !lanes_available() {
        eprintln!("skipped: this CPU has no AVX, so sweeps do not batch");
        return;
    }
    let mut uniform = uniform(0x1a4e_5eed);
    let (mut solved, mut tried) = (0, 0);
    for n in 2..=12 {
        for trial in 0..12 {
            let base = matrix(&mut uniform, n, trial);
            let size = 10f64.powi(-8 + (trial % 6) as i32);
            let js: Vec<Vec<f64>> = (0..LANES)
                .map(|_| base.iter().map(|x| x * (1.0 + size * uniform())).collect())
                .collect();
            let mut batch = EigenBatch::new(n, WELL).unwrap();
            tried += 1;
            if !batch.solve(std::array::from_fn(|i| js[i].as_slice())) {
                continue;
            }
            solved += 1;
            let mut got = EigenSolver::with_backend(n, true, false);
            assert!(got.compute_left());
            for (lane, j) in js.iter().enumerate() {
                assert!(batch.unpack_into(lane, &mut got));
                let norm = j.iter().map(|x| x * x).sum::<f64>().sqrt();
                let tol = 1e-12 * n as f64 * norm;
                for k in 0..n {
                    let (l, v) = (got.values[k], &got.vectors[k * n..(k + 1) * n]);
                    let w = &got.left()[k * n..(k + 1) * n];
                    let wsize = w.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
                    let right = right_residual(j, n, v, l);
                    let left = left_residual(j, n, w, l) / wsize;
                    let at = format!("n = {n}, trial {trial}, lane {lane}, λ = {l}");
                    assert!(
                        right <= tol * (1.0 + l.norm() / norm),
                        "{at}: Jv − λv {right:e}"
                    );
                    assert!(
                        left <= tol * (1.0 + l.norm() / norm),
                        "{at}: wᵀJ − λwᵀ {left:e}"
                    );
                }
                let mut a = got.values.clone();
                let mut b = single(j, n, &[]).values;
                a.sort_by(|&x, &y| descending(x, y));
                b.sort_by(|&x, &y| descending(x, y));
                for (x, y) in a.iter().zip(&b) {
                    assert!(
                        (x - y).norm() <= 1e-12 * norm,
                        "n = {n}, lane {lane}: {x} vs {y}"
                    );
                }
            }
        }
    }
    assert!(
        solved * 2 > tried,
        "only {solved} of {tried} batches solved"
    );
}

/// The compact Francis-QR solver and faer agree on random matrices (values and vectors).
#[test]
fn small_solver_agrees_with_faer() {
    let mut uniform = uniform(0x1234_5678_9abc_def0);
    for n in 1..=30 {
        for _ in 0..5 {
            let j: Vec<f64> = (0..n * n).map(|_| uniform()).collect();
            let norm = j.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mut small = EigenSolver::with_backend(n, true, false);
            let mut faer = EigenSolver::with_backend(n, true, true);
            small.solve(&j).unwrap();
            faer.solve(&j).unwrap();
            for k in 0..n {
                let l = small.values[k];
                let (m, d) = (0..n)
                    .map(|m| (m, (faer.values[m] - l).norm()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                assert!(d <= 1e-10 * norm, "n = {n}: {l} vs {}", faer.values[m]);
                let v = &small.vectors[k * n..(k + 1) * n];
                let u = &faer.vectors[m * n..(m + 1) * n];
                let mac = crate::linear::track::mac(v, u);
                assert!(1.0 - mac < 1e-8, "n = {n}: MAC {mac} for {l}");
            }
        }
    }
}
