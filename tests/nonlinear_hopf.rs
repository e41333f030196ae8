//! Hopf points and first Lyapunov coefficients: the normal form (l₁ = 2a/ω in Kuznetsov's
//! normalisation), a planar system with quadratic terms against Guckenheimer–Holmes' formula,
//! invariance under a linear change of coordinates, the Rayleigh oscillator's averaged
//! amplitude, and the failures (no crossing, real-eigenvalue crossing, no speed).

mod nonlinear_support;

use ctc::core::CoreError;
use ctc::nonlinear::{
    C64, HopfKind, HopfSettings, NonlinearError, find_hopf, first_lyapunov, first_lyapunov_along,
    spectral_abscissa,
};
use nonlinear_support::{Linear, NormalForm, Quadratic, Rayleigh, Skewed, check_jacobian};

fn range(v_min: f64, v_max: f64) -> HopfSettings {
    HopfSettings {
        v_min,
        v_max,
        grid: 37,
        ..HopfSettings::default()
    }
}

#[test]
fn test_models_have_correct_jacobians() {
    check_jacobian(&Quadratic, &[0.3, -0.2], &[0.1, 0.7, -0.4, 0.9, 1.3]);
    check_jacobian(&Skewed, &[0.3, -0.2], &[0.1, 1.4, -0.8, 0.6]);
}

#[test]
fn normal_form_l1_is_two_a_over_omega() {
    for &(w, a, b) in &[(1.0, -1.0, 0.0), (2.5, 0.7, -1.3), (0.4, -0.05, 2.0)] {
        let p = [0.0, w, a, b];
        let ly = first_lyapunov(&NormalForm, &p, 1e-3).unwrap();
        let exact = 2.0 * a / w;
        assert!(
            (ly.l1 - exact).abs() < 1e-8 * exact.abs(),
            "l1 = {} vs 2a/ω = {exact}",
            ly.l1
        );
        assert!(ly.error < 1e-8 * exact.abs());
        assert!((ly.omega - w).abs() < 1e-12);
        let kind = if a < 0.0 {
            HopfKind::Supercritical
        } else {
            HopfKind::Subcritical
        };
        assert_eq!(ly.kind(), kind);
    }
}

#[test]
fn quadratic_terms_match_guckenheimer_holmes() {
    // ẋ = −y + αx² + δxy + βx³, ẏ = x + γx²: a = 3β/8 + (αδ − 2αγ)/8, l₁ = 2a.
    for &(al, de, be, ga) in &[
        (0.7, -0.4, 0.9, 1.3),
        (1.0, 2.0, -0.5, -0.7),
        (-0.3, 0.0, 0.0, 0.8),
    ] {
        let p = [0.0, al, de, be, ga];
        let ly = first_lyapunov(&Quadratic, &p, 1e-3).unwrap();
        let a = 3.0 * be / 8.0 + (al * de - 2.0 * al * ga) / 8.0;
        assert!(
            (ly.l1 - 2.0 * a).abs() < 1e-7 * (1.0 + a.abs()),
            "l1 = {} vs 2a = {}",
            ly.l1,
            2.0 * a
        );
    }
}

#[test]
fn criticality_and_amplitude_prediction_survive_a_change_of_coordinates() {
    // In z = S x the cycle of radius r* = √(−μ/a) becomes an ellipse; the predicted amplitude
    // of z₁ is r* · ‖(S₀₀, S₀₁)‖ whatever the normalisation of q.
    let (w, a, b): (f64, f64, f64) = (1.3, -0.6, 0.4);
    let hopf = find_hopf(&Skewed, &[0.0, w, a, b], &range(-0.5, 0.5)).unwrap();
    assert!(hopf.speed.abs() < 1e-12, "Hopf at mu = {}", hopf.speed);
    assert_eq!(hopf.kind, HopfKind::Supercritical);
    assert!((hopf.dalpha_dv - 1.0).abs() < 1e-6);
    let mu = 0.01;
    let r: f64 = (-mu / a).sqrt();
    let s = nonlinear_support::SKEW;
    let expect = r * s[0][0].hypot(s[0][1]);
    let pred = hopf.predicted_amplitude(0, mu).unwrap();
    assert!((pred - expect).abs() < 1e-9 * expect, "{pred} vs {expect}");
    assert!(hopf.predicted_amplitude(0, -mu).is_none());
}

#[test]
fn rayleigh_oscillator_amplitude_is_two_root_mu() {
    let hopf = find_hopf(&Rayleigh, &[0.0], &range(-0.37, 0.5)).unwrap();
    assert!(hopf.speed.abs() < 1e-12);
    assert!((hopf.frequency_hz - 1.0 / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    assert!((hopf.dalpha_dv - 0.5).abs() < 1e-6);
    assert_eq!(hopf.kind, HopfKind::Supercritical);
    // Averaging: x̂ = 2√μ to leading order.
    let mu = 1e-4;
    let pred = hopf.predicted_amplitude(0, mu).unwrap();
    assert!((pred - 2.0 * mu.sqrt()).abs() < 1e-6 * pred, "{pred}");
}

#[test]
fn hopf_search_failures_are_typed() {
    // μ < 0 throughout: stable, no crossing.
    let r = find_hopf(&NormalForm, &[0.0, 1.0, -1.0, 0.0], &range(-1.0, -0.1));
    assert!(matches!(r, Err(NonlinearError::NoHopf { .. })), "{r:?}");
    // No speed parameter.
    assert!(matches!(
        find_hopf(&Linear, &[], &HopfSettings::default()),
        Err(NonlinearError::Core(CoreError::NoSpeed { .. }))
    ));
    // The spectral abscissa of the linear system is its slowest decay rate, below zero.
    assert!(spectral_abscissa(&Linear, &[]).unwrap().re < 0.0);
}

/// Two independent searches agree: this module's bisection on `max Re λ` and `ctc::linear`'s
/// Brent search find the same critical speed and frequency on every shipped model.
#[test]
fn hopf_search_agrees_with_the_linear_critical_speed() {
    let registry = ctc::registry::Registry::shipped();
    for entry in registry.entries() {
        let Ok(set) = entry.params(None, &[]) else {
            continue;
        };
        let (m, p) = (entry.model, set.values());
        if m.info().speed.is_none() {
            continue;
        }
        let linear = ctc::linear::critical_speed(m, p).unwrap();
        let ours = find_hopf(m, p, &HopfSettings::default());
        match linear {
            // A neutral mode at the crossing: the crossing is still the critical-speed
            // solver's. A symmetry (pacejka_lagrange's heading with its lateral velocity) is
            // reduced away and the Hopf point found at that speed and frequency; a curve of
            // equilibria that is no symmetry (car_trailer_large_angle) is refused by name.
            Some(c)
                if c.kind == ctc::linear::CrossingKind::Oscillatory
                    && has_neutral_mode(m, p, c.speed) =>
            {
                match (entry.name, ours) {
                    ("car_trailer_large_angle", Err(NonlinearError::NeutralMode { speed, .. })) => {
                        assert!(
                            (speed - c.speed).abs() < 1e-8 * c.speed,
                            "{speed} vs {}",
                            c.speed
                        )
                    }
                    ("car_trailer_large_angle", other) => {
                        panic!("car_trailer_large_angle: expected NeutralMode, got {other:?}")
                    }
                    (name, Ok(h)) => {
                        assert!(
                            (h.speed - c.speed).abs() < 1e-8 * c.speed,
                            "{name}: {} vs {}",
                            h.speed,
                            c.speed
                        );
                        assert!(
                            (h.frequency_hz - c.frequency_hz).abs() < 1e-6 * c.frequency_hz,
                            "{name}"
                        );
                    }
                    (name, Err(e)) => panic!("{name}: the symmetry was not reduced: {e}"),
                }
            }
            Some(c) if c.kind == ctc::linear::CrossingKind::Oscillatory => {
                let h = ours.unwrap();
                assert!(
                    (h.speed - c.speed).abs() < 1e-8 * c.speed,
                    "{}: {} vs {}",
                    entry.name,
                    h.speed,
                    c.speed
                );
                assert!((h.frequency_hz - c.frequency_hz).abs() < 1e-6 * c.frequency_hz);
            }
            _ => assert!(
                matches!(ours, Err(NonlinearError::NoHopf { .. })),
                "{}: {ours:?}",
                entry.name
            ),
        }
    }
}

/// Whether `J(v)` has an eigenvalue within `1e-9 max(1, max|λ|)` of 0, by the linear module's
/// modal analysis (independent of the nonlinear module's own check).
fn has_neutral_mode(m: &dyn ctc_runtime::Model, p: &[f64], v: f64) -> bool {
    let modes = ctc::linear::modal_analysis(m, p, v).unwrap().modes;
    let norm = |s: &ctc::linear::ModeSummary| s.re.hypot(s.im);
    let scale = modes.iter().map(|m| norm(&m.summary)).fold(1.0, f64::max);
    modes.iter().any(|m| norm(&m.summary) <= 1e-9 * scale)
}

/// A shipped model with its default parameters at its Hopf point (found by `find_hopf`).
/// The model `name`, its parameters at its Hopf speed, and its `l₁` with `l1_error`.
fn at_hopf(name: &str) -> (&'static dyn ctc_runtime::Model, Vec<f64>, (f64, f64)) {
    let registry = ctc::registry::Registry::shipped();
    let entry = registry.get(name).expect("registered");
    let p = entry.params(None, &[]).expect("defaults").values().to_vec();
    let h = find_hopf(entry.model, &p, &HopfSettings::default()).unwrap();
    let ph = ctc::nonlinear::with_speed(entry.model, &p, h.speed).unwrap();
    (entry.model, ph, (h.first_lyapunov_coefficient, h.l1_error))
}

#[test]
fn l1_of_the_normal_form_is_two_a_over_omega_to_1e_10() {
    // Guards the accuracy of the Romberg-extrapolated multilinear forms at the default step:
    // l₁ = 2a/ω to 10⁻¹⁰ relative, with an error estimate below that.
    let h = HopfSettings::default().fd_step;
    for &(w, a, b) in &[(1.0, -1.0, 0.0), (2.5, 0.7, -1.3), (0.4, -0.05, 2.0)] {
        let ly = first_lyapunov(&NormalForm, &[0.0, w, a, b], h).unwrap();
        let exact = 2.0 * a / w;
        assert!(
            (ly.l1 - exact).abs() <= 1e-10 * exact.abs(),
            "l1 = {} vs 2a/ω = {exact}",
            ly.l1
        );
        assert!(ly.error <= 1e-10 * exact.abs(), "error {}", ly.error);
    }
}

#[test]
fn l1_is_invariant_under_a_complex_rescaling_of_the_eigenvector() {
    // Guards the reproducibility of l₁: a complex scale of q with a rounding-level
    // perturbation (what a different eigen solver returns) moves l₁ by at most 10⁻¹⁰ relative
    // on the normal form and by less than its error and 10⁻⁸ on the ESTM models.
    let h = HopfSettings::default().fd_step;
    let (nf, p_nf) = (
        &NormalForm as &dyn ctc_runtime::Model,
        vec![0.0, 1.3, -0.6, 0.4],
    );
    let mut cases = vec![(nf, p_nf)];
    for name in ["estm", "estm_mft"] {
        let (m, p, _) = at_hopf(name);
        cases.push((m, p));
    }
    for (m, p) in cases {
        let ly = first_lyapunov(m, &p, h).unwrap();
        for &(r, phi, d) in &[(1.0, 0.3, 0.0), (2.7, 1.9, 1e-15), (1e-3, -2.4, -2e-15)] {
            let q: Vec<C64> = ly
                .q
                .iter()
                .enumerate()
                .map(|(i, z)| {
                    C64::new(z[0], z[1]) * C64::from_polar(r, phi) * C64::new(1.0 + d * i as f64, d)
                })
                .collect();
            let l = first_lyapunov_along(m, &p, &q, h).unwrap().l1;
            // The exact (cubic) normal form to 10⁻¹⁰; the ESTM models to their error and the
            // golden outputs' 10⁻⁸ (measured: ≤ 2·10⁻⁹).
            let tol = if m.info().name == "HopfNormalForm" {
                1e-10 * ly.l1.abs()
            } else {
                ly.error.min(1e-8 * ly.l1.abs())
            };
            assert!(
                (l - ly.l1).abs() <= tol,
                "{}: l1 {} vs {} (q × {r} e^{phi}i)",
                m.info().name,
                l,
                ly.l1
            );
        }
    }
}

#[test]
fn l1_is_invariant_under_a_permutation_of_the_states() {
    // Guards that l₁ is a property of the model, not of its state order: the ESTM with its
    // states relabelled (a permutation similarity) has the same l₁ within the two runs' own
    // error estimates, |l₁ − l₁'| ≤ l1_error + l1_error' (absolute). l₁ is a finite-difference
    // result whose round-off (≈ 10⁻¹¹ here) is re-drawn by the last bits of the eigenvector, so
    // its reported error, not a fixed relative 10⁻⁸, is the bound (with the core's eigen
    // solver the order (3i + 1) mod n moves it by 1.6e-11 absolute = 1.8e-8 relative, within
    // 5e-11 + 4e-11; the reversed order by 2.9e-12).
    let (m, p, (l1, l1_error)) = at_hopf("estm");
    let n = m.info().n();
    for perm in [
        (0..n).rev().collect::<Vec<_>>(),
        (0..n).map(|i| (3 * i + 1) % n).collect(),
    ] {
        let pm = nonlinear_support::Permuted::new(m, perm.clone());
        let ly = first_lyapunov(&pm, &p, HopfSettings::default().fd_step).unwrap();
        // The bound is no blank cheque: each error estimate is below 10⁻⁷ of l₁.
        assert!(ly.error.max(l1_error) <= 1e-7 * l1.abs(), "{ly:?}");
        assert!(
            (ly.l1 - l1).abs() <= ly.error + l1_error,
            "perm {perm:?}: l1 {} ± {} vs {l1} ± {l1_error}",
            ly.l1,
            ly.error
        );
    }
}

#[test]
fn estm_l1_agrees_between_two_step_sizes_within_its_error() {
    // Guards that l1_error is an honest estimate: l₁ at the default step and at 0.8 times it
    // differ by no more than the reported error, which is below 10⁻⁷ relative.
    let h = HopfSettings::default().fd_step;
    for name in ["estm", "estm_mft", "estm_printed"] {
        let (m, p, _) = at_hopf(name);
        let a = first_lyapunov(m, &p, h).unwrap();
        let b = first_lyapunov(m, &p, 0.8 * h).unwrap();
        assert!(
            (a.l1 - b.l1).abs() <= a.error.max(b.error),
            "{name}: l1 {} ± {} vs {} ± {}",
            a.l1,
            a.error,
            b.l1,
            b.error
        );
        assert!(a.error <= 1e-7 * a.l1.abs(), "{name}: error {}", a.error);
    }
}
