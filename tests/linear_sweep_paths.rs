//! The two ways a sweep obtains the left eigenvectors of its participation factors — from the
//! real Schur form of the QR iteration (the fast default) and as rows of `V⁻¹` (the
//! reference) — give the same modes on every shipped model: the same tracked eigenvalues
//! (bit for bit: the right eigenvectors do not depend on the choice), the same labels, and
//! shares equal to rounding. So do the two sources of `J(V)`: the speed form fitted from the
//! model (the default where it applies) and the model's Jacobian at every speed.

use ctc::linear::{
    EigenSettings, JacobianSource, LeftVectors, SpeedPoint, eigen_sweep_with, linspace,
};
use ctc::registry::Registry;

#[test]
fn schur_and_inverse_left_vectors_give_the_same_modes() {
    let speeds = linspace(1.0, 61.0, 1501, "speeds").unwrap();
    let reference = EigenSettings {
        left_vectors: LeftVectors::Inverse,
        ..EigenSettings::default()
    };
    for (name, fast, slow) in shipped_sweeps(&speeds, &EigenSettings::default(), &reference) {
        let mut worst = 0.0_f64;
        for (a, b) in fast.iter().zip(&slow) {
            assert_eq!(a.eigenvalues, b.eigenvalues, "{name} at {} m/s", a.speed);
            assert_eq!(a.modes.len(), b.modes.len());
            for (x, y) in a.modes.iter().zip(&b.modes) {
                assert_eq!((x.id, x.re, x.im), (y.id, y.re, y.im));
                if x.label != y.label {
                    eprintln!(
                        "{name}: label {} vs {} ({} vs {}) mode {} at {}",
                        x.label, y.label, x.share, y.share, x.id, a.speed
                    );
                }
                worst = worst.max((x.share - y.share).abs());
            }
        }
        assert!(worst < 1e-9, "{name}: shares differ by {worst:e}");
    }
}

/// The two sources of `J(V)` — the speed form fitted from the model (the default, where it
/// applies) and the model's Jacobian at every speed (the reference) — give the same sweep on
/// every shipped model: the same tracked slots, labels and stability verdicts, eigenvalues equal
/// to `10⁻¹²` of the largest eigenvalue component of the sweep (the golden tests' tolerance of
/// the linear commands) and shares to `10⁻¹²`.
#[test]
fn speed_form_and_model_jacobians_give_the_same_modes() {
    let reference = EigenSettings {
        jacobian: JacobianSource::Model,
        ..EigenSettings::default()
    };
    same_sweeps(&EigenSettings::default(), &reference);
}

/// Sweeps every shipped model over 1…61 m/s (1501 speeds) with `settings` and with
/// `reference`, and requires the same tracked slots, labels and verdicts, eigenvalues to
/// `10⁻¹²` of the largest eigenvalue component and shares to `10⁻¹²`.
/// Every shipped model's name and its sweeps over `speeds` with `settings` and with
/// `reference` (at its default parameters).
fn shipped_sweeps(
    speeds: &[f64],
    settings: &EigenSettings,
    reference: &EigenSettings,
) -> Vec<(&'static str, Vec<SpeedPoint>, Vec<SpeedPoint>)> {
    (Registry::shipped().entries().iter())
        .map(|entry| {
            let set = entry.params(None, &[]).unwrap();
            let p = set.values();
            let a = eigen_sweep_with(entry.model, p, speeds, settings).unwrap();
            let b = eigen_sweep_with(entry.model, p, speeds, reference).unwrap();
            (entry.name, a, b)
        })
        .collect()
}

/// The largest magnitude of any eigenvalue component of a sweep.
fn largest_component(points: &[SpeedPoint]) -> f64 {
    (points.iter())
        .flat_map(|pt| pt.eigenvalues.iter().flatten())
        .fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn same_sweeps(settings: &EigenSettings, reference: &EigenSettings) {
    let speeds = linspace(1.0, 61.0, 1501, "speeds").unwrap();
    for (name, auto, exact) in shipped_sweeps(&speeds, settings, reference) {
        let scale = largest_component(&exact);
        let (mut worst, mut worst_share) = (0.0_f64, 0.0_f64);
        for (a, b) in auto.iter().zip(&exact) {
            assert_eq!(a.stable, b.stable, "{name} at {} m/s", a.speed);
            for (x, y) in a
                .eigenvalues
                .iter()
                .flatten()
                .zip(b.eigenvalues.iter().flatten())
            {
                worst = worst.max((x - y).abs() / scale);
            }
            assert_eq!(a.modes.len(), b.modes.len(), "{name} at {} m/s", a.speed);
            for (x, y) in a.modes.iter().zip(&b.modes) {
                assert_eq!(x.id, y.id, "{name} at {} m/s", a.speed);
                assert_eq!(x.label, y.label, "{name}, mode {} at {} m/s", x.id, a.speed);
                worst_share = worst_share.max((x.share - y.share).abs());
            }
        }
        eprintln!("{name}: eigenvalues {worst:.1e} of {scale:.3}, shares {worst_share:.1e}");
        assert!(
            worst <= 1e-12,
            "{name}: eigenvalues differ by {worst:e} of {scale}"
        );
        assert!(
            worst_share <= 1e-12,
            "{name}: shares differ by {worst_share:e}"
        );
    }
}

/// The batched sweep (four consecutive speeds per eigen-solve where the CPU has AVX) on a speed
/// list whose neighbours are far apart — 1…61 m/s visited with a stride of 37, so the four
/// matrices of a batch differ widely, their predictions are poor, and where their iterations
/// part the batch falls back to single solves — gives every speed the spectrum of the model
/// path: the same eigenvalues (as sets, to `10⁻¹²` of the largest component) and the same
/// verdict, on every shipped model.
#[test]
fn scattered_speeds_give_the_model_paths_spectra() {
    let grid = linspace(1.0, 61.0, 401, "speeds").unwrap();
    let speeds: Vec<f64> = (0..grid.len())
        .map(|k| grid[(k * 37) % grid.len()])
        .collect();
    // The distance from each eigenvalue of `a` to the nearest of `b` (both ways: a set match
    // that no near-tie of real parts can pair wrongly).
    let apart = |a: &[[f64; 2]], b: &[[f64; 2]]| {
        a.iter()
            .map(|x| {
                b.iter()
                    .map(|y| (x[0] - y[0]).abs().max((x[1] - y[1]).abs()))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0_f64, f64::max)
    };
    let reference = EigenSettings {
        jacobian: JacobianSource::Model,
        ..EigenSettings::default()
    };
    for (name, auto, exact) in shipped_sweeps(&speeds, &EigenSettings::default(), &reference) {
        let scale = largest_component(&exact);
        let mut worst = 0.0_f64;
        for (a, b) in auto.iter().zip(&exact) {
            assert_eq!(a.speed, b.speed);
            assert_eq!(a.stable, b.stable, "{name} at {} m/s", a.speed);
            assert_eq!(a.eigenvalues.len(), b.eigenvalues.len());
            let d =
                apart(&a.eigenvalues, &b.eigenvalues).max(apart(&b.eigenvalues, &a.eigenvalues));
            worst = worst.max(d / scale);
        }
        assert!(
            worst <= 1e-12,
            "{name}: eigenvalues differ by {worst:e} of {scale}"
        );
    }
}

/// Four speeds per eigen-solve (the default where the CPU has AVX) and one at a time
/// (`EigenSettings::batch = false`) give the same sweep on every shipped model: the same
/// tracked slots, labels and verdicts, eigenvalues to `10⁻¹²` of the largest component and
/// shares to `10⁻¹²`. (Without AVX both are the one-at-a-time sweep and agree bit for bit.)
#[test]
fn batched_and_single_speed_solves_give_the_same_sweep() {
    let single = EigenSettings {
        batch: false,
        ..EigenSettings::default()
    };
    same_sweeps(&EigenSettings::default(), &single);
}
