//! Modes: identities of the modal analysis (J v = λ v, participation sums, frequency and
//! damping from the eigenvalue), label invariance under state scaling, and mode tracking that
//! keeps identity through exact crossings of frequency and magnitude and through the merging of
//! two real roots into a pair.

mod linear_common;

use ctc::linear::{
    Complex, EigenSettings, eigen, eigen_sweep, eigen_sweep_with, eigenvalues, jacobian, linspace,
    modal_analysis, participation,
};
use ctc_runtime::nalgebra::DMatrix;
use linear_common::*;
use std::f64::consts::TAU;

#[test]
fn modal_analysis_identities() {
    let model = pacejka();
    let p = pacejka_params();
    for v in [5.0, 15.0, 25.0, 40.0] {
        let j = jacobian(&model, &p, v).unwrap();
        let m = modal_analysis(&model, &p, v).unwrap();
        assert_eq!(m.states, ["v", "r", "n", "n_dot"]);
        let mut count = 0;
        for mode in &m.modes {
            let s = &mode.summary;
            let l = Complex::new(s.re, s.im);
            assert!(s.im >= 0.0);
            count += if s.im > 0.0 { 2 } else { 1 };
            let vec: Vec<Complex<f64>> = mode
                .vector
                .iter()
                .map(|c| Complex::new(c[0], c[1]))
                .collect();
            assert!(eigen_residual(&j, l, &vec) < 1e-14, "v = {v}, λ = {l}");
            assert!((mode.participation.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            assert!(mode.participation.iter().all(|&x| x >= 0.0));
            assert!((s.frequency_hz - s.im / TAU).abs() < 1e-15);
            let zeta = s.damping_ratio.expect("no neutral mode");
            assert!((zeta + s.re / l.norm()).abs() < 1e-15);
            // Without declared groups, the label is the state of largest participation.
            let best = (0..4)
                .max_by(|&a, &b| mode.participation[a].total_cmp(&mode.participation[b]))
                .unwrap();
            assert_eq!(s.label, m.states[best]);
            assert_eq!(s.share, mode.participation[best]);
        }
        assert_eq!(
            count, 4,
            "every eigenvalue is a mode or the conjugate of one"
        );
        let max_real = m
            .modes
            .iter()
            .map(|x| x.summary.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(m.max_real, max_real);
        assert_eq!(m.stable, max_real < 0.0);
    }
}

/// Participation factors do not depend on the units of the states: for D⁻¹ J D (a diagonal
/// rescaling of the states) they are the same as for J.
#[test]
fn participation_is_unit_independent() {
    let mut rng = Rng(99);
    for n in [2, 4, 8] {
        let j = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
        let d: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.uniform(-3.0, 3.0))).collect();
        let js = DMatrix::from_fn(n, n, |r, c| j[(r, c)] * d[c] / d[r]);
        let (e, es) = (eigen(&j).unwrap(), eigen(&js).unwrap());
        let (p, ps) = (
            participation(e.vectors.as_slice(), n),
            participation(es.vectors.as_slice(), n),
        );
        for k in 0..n {
            let ks = (0..n)
                .min_by(|&a, &b| {
                    (es.values[a] - e.values[k])
                        .norm()
                        .total_cmp(&(es.values[b] - e.values[k]).norm())
                })
                .unwrap();
            for i in 0..n {
                assert!(
                    (p[i + k * n] - ps[i + ks * n]).abs() < 1e-8,
                    "n = {n}, mode {k}, state {i}"
                );
            }
        }
    }
}

/// Two decoupled oscillators whose frequencies cross exactly at V = 15 (so their magnitudes
/// swap order there too): the tracked mode ids keep their group labels at every speed, where
/// sorting by magnitude or frequency would swap them.
#[test]
fn tracking_keeps_identity_through_an_exact_crossing() {
    let (sigma, w0, s, wb) = (0.2, 0.5, 0.1, 2.0);
    let speeds = linspace(0.5, 30.0, 997, "speeds").unwrap();
    assert!(
        speeds.iter().all(|v| (v - 15.0).abs() > 1e-6),
        "the grid straddles the crossing"
    );
    let pts = eigen_sweep(&crossing(), &[sigma, w0, s, wb, 0.0], &speeds).unwrap();
    let first = &pts[0];
    assert_eq!(first.modes.len(), 2);
    for pt in &pts {
        assert_eq!(pt.modes.len(), 2);
        for (m, m0) in pt.modes.iter().zip(&first.modes) {
            assert_eq!(m.id, m0.id);
            assert_eq!(m.label, m0.label, "mode {} at V = {}", m.id, pt.speed);
            let expect = if m.label == "a" {
                w0 + s * pt.speed
            } else {
                wb
            };
            assert!(
                (m.im - expect).abs() < 1e-12,
                "mode {} ({}) at V = {}: {}",
                m.id,
                m.label,
                pt.speed,
                m.im
            );
            assert!(m.share > 0.999);
        }
    }
    // The magnitudes really do swap order across the sweep.
    let mag = |pt: &ctc::linear::SpeedPoint, label: &str| {
        let m = pt.modes.iter().find(|m| m.label == label).unwrap();
        (m.re * m.re + m.im * m.im).sqrt()
    };
    assert!(mag(&pts[0], "a") < mag(&pts[0], "b"));
    assert!(mag(&pts[996], "a") > mag(&pts[996], "b"));
}

/// Two real roots merge into a complex pair (at V = 10 here): before, two real modes, each slot
/// following one analytic root; after, one oscillatory mode whose id is one of the two, each
/// slot keeping the sign of its imaginary part (no flips between conjugates).
#[test]
fn merging_roots_keep_continuous_slots() {
    let (k, c0, d) = (4.0, 6.0, 0.2);
    let speeds = linspace(1.0, 25.0, 241, "speeds").unwrap();
    let pts = eigen_sweep(&collision(), &[k, c0, d, 0.0], &speeds).unwrap();
    let before = &pts[0];
    assert_eq!(before.modes.len(), 2);
    assert!(before.modes.iter().all(|m| m.im == 0.0));
    let after = pts.last().unwrap();
    assert_eq!(after.modes.len(), 1);
    assert!(after.modes[0].im > 0.0);
    assert!(before.modes.iter().any(|m| m.id == after.modes[0].id));
    // Roots of s² + c s + k, c = c0 − d V.
    let fast_slot = if before.eigenvalues[0][0] < before.eigenvalues[1][0] {
        0
    } else {
        1
    };
    let after_sign: Vec<f64> = (0..2).map(|s| after.eigenvalues[s][1].signum()).collect();
    for pt in &pts {
        let c = c0 - d * pt.speed;
        let disc = c * c - 4.0 * k;
        if disc > 1e-9 {
            let fast = (-c - disc.sqrt()) / 2.0;
            let slow = (-c + disc.sqrt()) / 2.0;
            assert!(
                (pt.eigenvalues[fast_slot][0] - fast).abs() < 1e-6,
                "V = {}",
                pt.speed
            );
            assert!(
                (pt.eigenvalues[1 - fast_slot][0] - slow).abs() < 1e-6,
                "V = {}",
                pt.speed
            );
        } else if disc < -1e-9 {
            for (l, sign) in pt.eigenvalues.iter().zip(&after_sign) {
                assert_eq!(l[1].signum(), *sign, "V = {}", pt.speed);
                assert!((l[1].abs() - (-disc).sqrt() / 2.0).abs() < 1e-6);
            }
        }
    }
}

/// Each sweep point holds exactly the eigenvalues of J at its speed, and the stability flag
/// is the sign of the largest real part.
#[test]
fn sweep_points_hold_the_spectrum() {
    let model = pacejka();
    let p = pacejka_params();
    let speeds = linspace(2.0, 45.0, 44, "speeds").unwrap();
    let pts = eigen_sweep_with(&model, &p, &speeds, &EigenSettings::default()).unwrap();
    for pt in &pts {
        let l = eigenvalues(&jacobian(&model, &p, pt.speed).unwrap()).unwrap();
        let got: Vec<Complex<f64>> = pt
            .eigenvalues
            .iter()
            .map(|c| Complex::new(c[0], c[1]))
            .collect();
        assert!(match_distance(&got, &l) < 1e-12 * l[0].norm().max(1.0));
        assert_eq!(pt.stable, pt.max_real < 0.0);
        assert!((pt.speed_kmh - 3.6 * pt.speed).abs() < 1e-12);
    }
    let json = serde_json::to_value(&pts[3]).unwrap();
    for key in [
        "speed",
        "speed_kmh",
        "eigenvalues",
        "modes",
        "max_real",
        "stable",
    ] {
        assert!(json.get(key).is_some(), "{key}");
    }
    for key in [
        "id",
        "re",
        "im",
        "frequency_hz",
        "damping_ratio",
        "label",
        "share",
    ] {
        assert!(json["modes"][0].get(key).is_some(), "{key}");
    }
}

#[test]
fn empty_speed_list_is_an_error() {
    assert!(matches!(
        eigen_sweep(&hopf(), &[1.0, 1.0, 0.0], &[]),
        Err(ctc::linear::LinearError::InvalidRange { .. })
    ));
}
