//! Seeded property tests of the inverse-iteration eigenvectors: the eigen identities
//! `‖J v − λ v‖ ≤ c·ε·‖J‖‖v‖` and `‖wᵀJ − λ wᵀ‖ ≤ c·ε·‖J‖‖w‖`, eigenvalues bit for bit those of
//! the full `hqr2` and equal to faer's, the same vectors as the full decomposition, on random
//! matrices and on the shipped models' Jacobians; near-defective and repeated eigenvalues
//! fall back to the full decomposition.

use super::*;
use crate::core::eigen::EigenSolver;
use crate::core::linearize::jacobian;
use crate::core::schur::LARGE;
use crate::registry::Registry;

/// A seeded xorshift generator of uniform numbers in `[−1, 1)`.
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// `|aᴴb|² / (‖a‖² ‖b‖²)`.
fn mac(a: &[C], b: &[C]) -> f64 {
    let dot: C = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|c| c.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|c| c.norm_sqr()).sum();
    dot.norm_sqr() / (na * nb)
}

/// The result of the inverse-iteration solve of `j`, if it vouches for it.
struct Fast {
    values: Vec<C>,
    vectors: Vec<C>,
    left: Vec<C>,
}

fn fast(j: &[f64], n: usize) -> Option<Fast> {
    let mut schur = Schur::new(n);
    schur.compute_left();
    let mut inverse = Inverse::new(n);
    let mut values = vec![C::new(0.0, 0.0); n];
    let mut vectors = vec![C::new(0.0, 0.0); n * n];
    let done = inverse
        .solve(&mut schur, j, &mut values, &mut vectors)
        .expect("the QR converges");
    done.then(|| Fast {
        values,
        vectors,
        left: schur.left.clone(),
    })
}

/// Checks `fast` against the identities, the full decomposition and faer; `c` is the
/// residual bound in units of `n·ε·(‖J‖_F + |λ|)`.
fn check(j: &[f64], n: usize, fast: &Fast, c: f64, what: &str) {
    let norm = j.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut full = EigenSolver::with_backend(n, true, false);
    assert!(full.compute_left());
    full.solve(j).unwrap();
    assert_eq!(
        fast.values, full.values,
        "{what}: eigenvalues differ from hqr2's"
    );
    let mut faer = EigenSolver::with_backend(n, false, true);
    faer.solve(j).unwrap();
    for k in 0..n {
        let l = fast.values[k];
        let bound = c * n as f64 * f64::EPSILON * (norm + l.norm());
        let v = &fast.vectors[k * n..(k + 1) * n];
        let w = &fast.left[k * n..(k + 1) * n];
        let size = |x: &[C]| x.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
        let (nv, nw) = (size(v), size(w));
        assert!((nv - 1.0).abs() < 1e-14, "{what}: ‖v‖ = {nv}");
        assert!(nw > 0.0 && nw.is_finite(), "{what}: ‖w‖ = {nw}");
        let right: f64 = (0..n)
            .map(|r| {
                let jv: C = (0..n).map(|c| v[c] * j[r + c * n]).sum();
                (jv - l * v[r]).norm_sqr()
            })
            .sum::<f64>()
            .sqrt();
        let left: f64 = (0..n)
            .map(|c| {
                let wj: C = (0..n).map(|r| w[r] * j[r + c * n]).sum();
                (wj - l * w[c]).norm_sqr()
            })
            .sum::<f64>()
            .sqrt()
            / nw;
        assert!(
            right <= bound,
            "{what}, λ = {l}: ‖Jv − λv‖ = {right:e} > {bound:e}"
        );
        assert!(
            left <= bound,
            "{what}, λ = {l}: ‖wᵀJ − λwᵀ‖ = {left:e} > {bound:e}"
        );
        let d = faer
            .values
            .iter()
            .map(|m| (m - l).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            d <= 1e-10 * norm.max(1.0),
            "{what}: {l} is not faer's ({d:e})"
        );
        let u = &full.vectors[k * n..(k + 1) * n];
        let m = mac(v, u);
        assert!(
            1.0 - m < 1e-10,
            "{what}, λ = {l}: right MAC {m} with hqr2's"
        );
        let m = mac(w, &full.left()[k * n..(k + 1) * n]);
        assert!(1.0 - m < 1e-10, "{what}, λ = {l}: left MAC {m} with hqr2's");
        if l.im > 0.0 {
            let (v2, w2) = (
                &fast.vectors[(k + 1) * n..(k + 2) * n],
                &fast.left[(k + 1) * n..(k + 2) * n],
            );
            assert!(v.iter().zip(v2).all(|(a, b)| *a == b.conj()), "{what}");
            assert!(w.iter().zip(w2).all(|(a, b)| *a == b.conj()), "{what}");
        }
    }
}

/// Random matrices of every order the compact solver handles, plain and spanning ten decades
/// of scale (which the balancing undoes): where inverse iteration vouches for its vectors,
/// they satisfy the eigen identities and agree with `hqr2` and faer; and it does so for most
/// matrices of the orders of the shipped models.
#[test]
fn inverse_iteration_satisfies_the_identities_on_random_matrices() {
    let mut uniform = uniform(0x1a7e_5eed);
    let (mut accepted, mut small) = (0, 0);
    for n in 1..LARGE {
        for trial in 0..12 {
            let scaled = trial % 3 == 2;
            let j: Vec<f64> = (0..n * n)
                .map(|k| {
                    let s = if scaled {
                        10f64.powi((k % n) as i32 - (k / n) as i32)
                    } else {
                        1.0
                    };
                    uniform() * s
                })
                .collect();
            let Some(result) = fast(&j, n) else {
                continue;
            };
            let c = if scaled { 4500.0 } else { 400.0 };
            check(&j, n, &result, c, &format!("n = {n}, trial {trial}"));
            if n <= 8 {
                accepted += 1;
            }
        }
        if n <= 8 {
            small += 12;
        }
    }
    assert!(
        accepted * 10 >= small * 7,
        "only {accepted} of {small} matrices up to n = 8 accepted"
    );
}

/// The shipped models' Jacobians at speeds across the sweep range: the same identities, and
/// the ESTM (the benchmark model) never falls back.
#[test]
fn inverse_iteration_satisfies_the_identities_on_the_shipped_models() {
    for entry in Registry::shipped().entries() {
        let set = entry.params(None, &[]).unwrap();
        let p = set.values();
        for speed in [2.0, 10.0, 25.0, 40.0, 61.0] {
            let j = jacobian(entry.model, p, speed).unwrap();
            let n = j.nrows();
            let what = format!("{} at {speed} m/s", entry.name);
            match fast(j.as_slice(), n) {
                Some(result) => check(j.as_slice(), n, &result, 400.0, &what),
                None => assert_ne!(entry.name, "estm", "{what} fell back"),
            }
        }
    }
}

/// Repeated and near-defective eigenvalues (a Jordan block perturbed by `10⁻¹⁴`, a 2 × 2
/// block with eigenvalues `1 ± 10⁻⁵`, a repeated complex pair, the identity) are not
/// vouched for; the solver then gives exactly the full decomposition's result.
#[test]
fn near_multiple_eigenvalues_fall_back_to_hqr2() {
    let rot = |a: f64, b: f64| [a, -b, b, a];
    let mut cases: Vec<(usize, Vec<f64>)> = vec![
        (3, vec![2.0, 0.0, 1e-14, 1.0, 2.0, 0.0, 0.0, 1.0, 2.0]),
        (2, vec![1.0, 1e-10, 1.0, 1.0]),
        (
            4,
            (0..16).map(|k| f64::from(u8::from(k % 5 == 0))).collect(),
        ),
    ];
    // R ⊕ R, then mixed by a fixed well-conditioned similarity (x_i → x_i + x_{i+1}).
    let r = rot(-0.5, 3.0);
    let mut pair = vec![0.0; 16];
    for b in 0..2 {
        for (e, &x) in r.iter().enumerate() {
            pair[(2 * b + e % 2) + (2 * b + e / 2) * 4] = x;
        }
    }
    for i in 0..3 {
        // A ← S A S⁻¹ with S = I + e_i e_{i+1}ᵀ: row i += row i+1, column i+1 −= column i.
        for c in 0..4 {
            pair[i + c * 4] += pair[i + 1 + c * 4];
        }
        for row in 0..4 {
            pair[row + (i + 1) * 4] -= pair[row + i * 4];
        }
    }
    cases.push((4, pair));
    for (n, j) in cases {
        assert!(fast(&j, n).is_none(), "{j:?} was accepted");
        let mut plain = EigenSolver::with_backend(n, true, false);
        assert!(plain.compute_left());
        plain.solve(&j).unwrap();
        let mut guarded = EigenSolver::with_backend(n, true, false);
        assert!(guarded.compute_left());
        assert!(guarded.use_inverse_iteration());
        guarded.solve(&j).unwrap();
        assert_eq!(guarded.fallbacks, 1);
        assert_eq!(guarded.values, plain.values);
        assert_eq!(guarded.vectors, plain.vectors);
        assert_eq!(guarded.left(), plain.left());
    }
}
