//! Eigen-decomposition identities: `J v = λ v`, conjugate symmetry, trace and determinant,
//! agreement of the values-only and the full solver, and typed errors on bad matrices.

mod linear_common;

use ctc::core::CoreError;
use ctc::linear::{Complex, eigen, eigenvalues};
use ctc_runtime::nalgebra::DMatrix;
use linear_common::{Rng, eigen_residual, match_distance};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// A random `n × n` matrix with entries `u · 10^(e_i − e_j)` (u uniform in [−1, 1], `e` up to
/// `spread` decades), i.e. a well-mixed matrix seen in badly scaled state units.
fn random_matrix(seed: u64, n: usize, spread: f64) -> DMatrix<f64> {
    let mut rng = Rng(seed);
    let e: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, spread)).collect();
    DMatrix::from_fn(n, n, |i, j| {
        rng.uniform(-1.0, 1.0) * 10f64.powf(e[i] - e[j])
    })
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 300,
        rng_seed: RngSeed::Fixed(20240611),
        failure_persistence: None,
        ..Default::default()
    }
}

proptest! {
    #![proptest_config(config())]

    /// Every returned eigenpair satisfies J v = λ v to a backward error of a few ulps of ‖J‖.
    #[test]
    fn eigenpairs_satisfy_the_definition(seed in any::<u64>(), n in 1usize..14, spread in 0.0f64..3.0) {
        let j = random_matrix(seed, n, spread);
        let e = eigen(&j).unwrap();
        prop_assert_eq!(e.values.len(), n);
        for k in 0..n {
            let v: Vec<Complex<f64>> = e.vectors.column(k).iter().copied().collect();
            let vn: f64 = v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            prop_assert!((vn - 1.0).abs() < 1e-12, "vector {k} has norm {vn}");
            let res = eigen_residual(&j, e.values[k], &v);
            prop_assert!(res < 1e-13 * n as f64, "residual {res:e} of λ = {}", e.values[k]);
        }
    }

    /// The spectrum is closed under conjugation, sorted by descending real part, and its sum
    /// and product are the trace and the determinant.
    #[test]
    fn spectrum_structure(seed in any::<u64>(), n in 1usize..10) {
        let j = random_matrix(seed, n, 0.0);
        let e = eigen(&j).unwrap();
        let l = &e.values;
        for w in l.windows(2) {
            prop_assert!(w[0].re >= w[1].re || (w[0].re == w[1].re && w[0].im >= w[1].im));
        }
        let conj: Vec<Complex<f64>> = l.iter().map(|c| c.conj()).collect();
        prop_assert!(match_distance(l, &conj) <= 1e-12 * j.norm());
        let tr: Complex<f64> = l.iter().sum();
        prop_assert!((tr.re - j.trace()).abs() <= 1e-12 * n as f64 * j.norm());
        prop_assert!(tr.im.abs() <= 1e-12 * n as f64 * j.norm());
        let det: Complex<f64> = l.iter().product();
        let scale: f64 = l.iter().map(|c| c.norm()).product::<f64>().max(f64::MIN_POSITIVE);
        prop_assert!((det.re - j.determinant()).abs() <= 1e-11 * n as f64 * scale.max(j.determinant().abs()));
    }

    /// The values-only path (transformations on the active block only) gives the same
    /// eigenvalues as the full decomposition.
    #[test]
    fn values_only_agrees_with_full(seed in any::<u64>(), n in 1usize..14) {
        let j = random_matrix(seed, n, 1.0);
        let a = eigen(&j).unwrap().values;
        let b = eigenvalues(&j).unwrap();
        prop_assert!(match_distance(&a, &b) <= 1e-10 * j.norm(), "{a:?} vs {b:?}");
    }
}

/// Known spectra: a rotation-dilation block, a diagonal matrix with a repeated entry, a zero
/// matrix, a Jordan block, a 1 × 1 matrix.
#[test]
fn known_spectra() {
    let j = DMatrix::from_row_slice(2, 2, &[-0.5, -3.0, 3.0, -0.5]);
    let l = eigenvalues(&j).unwrap();
    assert!((l[0] - Complex::new(-0.5, 3.0)).norm() < 1e-14, "{l:?}");
    assert!((l[1] - Complex::new(-0.5, -3.0)).norm() < 1e-14, "{l:?}");

    let d = DMatrix::from_diagonal(&ctc_runtime::nalgebra::DVector::from_vec(vec![
        2.0, -1.0, 2.0, 0.5,
    ]));
    let e = eigen(&d).unwrap();
    let want = [2.0, 2.0, 0.5, -1.0];
    for (l, w) in e.values.iter().zip(want) {
        assert!((l - Complex::new(w, 0.0)).norm() < 1e-15, "{:?}", e.values);
    }
    for k in 0..4 {
        let v: Vec<Complex<f64>> = e.vectors.column(k).iter().copied().collect();
        assert!(eigen_residual(&d, e.values[k], &v) < 1e-15);
    }

    let z = DMatrix::<f64>::zeros(3, 3);
    let e = eigen(&z).unwrap();
    assert!(e.values.iter().all(|l| l.norm() == 0.0));
    for k in 0..3 {
        let n: f64 = e.vectors.column(k).iter().map(|c| c.norm_sqr()).sum();
        assert!((n - 1.0).abs() < 1e-15);
    }

    // A defective eigenvalue: both vectors (nearly) parallel, still eigenvectors.
    let jb = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let e = eigen(&jb).unwrap();
    for k in 0..2 {
        let v: Vec<Complex<f64>> = e.vectors.column(k).iter().copied().collect();
        assert!(eigen_residual(&jb, e.values[k], &v) < 1e-15);
    }

    let one = DMatrix::from_element(1, 1, -4.0);
    assert_eq!(eigenvalues(&one).unwrap(), vec![Complex::new(-4.0, 0.0)]);
}

/// Cyclic permutation matrices (a classic stall case of unshifted QR, which the exceptional
/// shifts must break): the eigenvalues are the n-th roots of unity.
#[test]
fn cyclic_permutations_give_roots_of_unity() {
    for n in 2..=12 {
        let p = DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        let e = eigen(&p).unwrap();
        let roots: Vec<Complex<f64>> = (0..n)
            .map(|k| Complex::from_polar(1.0, std::f64::consts::TAU * k as f64 / n as f64))
            .collect();
        assert!(
            match_distance(&e.values, &roots) < 1e-13,
            "n = {n}: {:?}",
            e.values
        );
        for k in 0..n {
            let v: Vec<Complex<f64>> = e.vectors.column(k).iter().copied().collect();
            assert!(eigen_residual(&p, e.values[k], &v) < 1e-14);
        }
    }
}

/// Bad matrices are typed errors, never a panic or NaN.
#[test]
fn bad_matrices_are_errors() {
    let ns = DMatrix::<f64>::zeros(2, 3);
    assert_eq!(
        eigen(&ns).unwrap_err(),
        CoreError::NotSquare { rows: 2, cols: 3 }
    );
    let mut nan = DMatrix::<f64>::identity(3, 3);
    nan[(1, 2)] = f64::NAN;
    assert!(matches!(
        eigenvalues(&nan),
        Err(CoreError::NonFiniteMatrix { row: 1, col: 2, .. })
    ));
    let mut inf = DMatrix::<f64>::identity(2, 2);
    inf[(0, 0)] = f64::INFINITY;
    assert!(matches!(
        eigen(&inf),
        Err(CoreError::NonFiniteMatrix { row: 0, col: 0, .. })
    ));
}
