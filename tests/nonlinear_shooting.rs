//! Periodic orbits by shooting: the Hopf normal form's closed-form cycle (radius, period,
//! multipliers), Van der Pol's cycle (trivial multiplier, Liouville's formula for the product
//! of the multipliers), and the typed failures.

mod nonlinear_support;

use ctc::core::CoreError;
use ctc::nonlinear::{
    Input, NonlinearError, OrbitGuess, ShootingSettings, SimSettings, Tolerances, periodic_orbit,
    simulate,
};
use nonlinear_support::{NormalForm, VanDerPol};

#[test]
fn normal_form_cycle_matches_closed_form() {
    // ṙ = μr + ar³, θ̇ = ω + br²: r* = √(−μ/a), T = 2π/(ω + b r*²), non-trivial multiplier
    // exp(−2μT).
    for &(mu, a, b) in &[(0.3f64, -1.0f64, 0.5f64), (-0.2, 0.8, -0.3)] {
        let w = 1.7;
        let p = [mu, w, a, b];
        let r: f64 = (-mu / a).sqrt();
        let period = 2.0 * std::f64::consts::PI / (w + b * r * r);
        // A guess 5 % off in radius and period.
        let guess = OrbitGuess {
            x0: vec![1.05 * r, 0.0],
            period: 0.95 * period,
        };
        let orbit = periodic_orbit(&NormalForm, &p, &guess, &ShootingSettings::default()).unwrap();
        let radius = orbit.x0[0].hypot(orbit.x0[1]);
        assert!((radius - r).abs() < 1e-8 * r, "radius {radius} vs {r}");
        assert!((orbit.period - period).abs() < 1e-8 * period, "period");
        for i in 0..2 {
            assert!((orbit.amplitude[i] - r).abs() < 1e-6 * r, "amplitude {i}");
        }
        let f = &orbit.floquet;
        assert!(
            f.trivial_error < 1e-6,
            "trivial multiplier off by {}",
            f.trivial_error
        );
        let mu2 = (-2.0 * mu * period).exp();
        let other = f.multipliers[1 - f.trivial];
        assert!((other[0] - mu2).abs() < 1e-7 * mu2.max(1.0) && other[1].abs() < 1e-9);
        // Supercritical side (μ > 0, a < 0) stable, subcritical side unstable.
        assert_eq!(orbit.stable(), Some(mu > 0.0), "stability for mu = {mu}");
        assert!(orbit.residual < 1e-9);
    }
}

#[test]
fn van_der_pol_cycle_has_unit_multiplier_and_obeys_liouville() {
    let p = [1.0];
    let guess = OrbitGuess {
        x0: vec![2.0, 0.0],
        period: 6.5,
    };
    let orbit = periodic_orbit(&VanDerPol, &p, &guess, &ShootingSettings::default()).unwrap();
    // The textbook values for μ = 1: T = 6.6632868593…, amplitude 2.00861986…
    assert!(
        (orbit.period - 6.663_286_859_323_13).abs() < 1e-8,
        "T = {}",
        orbit.period
    );
    assert!((orbit.amplitude[0] - 2.008_619_860_874_8).abs() < 1e-6);
    let f = &orbit.floquet;
    assert!(
        f.trivial_error < 1e-6,
        "trivial multiplier off by {}",
        f.trivial_error
    );
    assert_eq!(orbit.stable(), Some(true));
    // Liouville: μ₁ μ₂ = det M = exp(∮ tr J dt), tr J = μ (1 − x²); the integral by the
    // trapezoid rule on a fine, independent time response over one period.
    let s = SimSettings {
        t_end: orbit.period,
        dt: orbit.period / 20000.0,
        tol: Tolerances::new(1e-12, 1e-14),
        ..SimSettings::default()
    };
    let sim = simulate(&VanDerPol, &p, &orbit.x0, Input::None, &s).unwrap();
    let x = sim.series("x").unwrap();
    let mut integral = 0.0;
    for k in 1..sim.len() {
        let g = |x: f64| p[0] * (1.0 - x * x);
        integral += 0.5 * (g(x[k]) + g(x[k - 1])) * (sim.t[k] - sim.t[k - 1]);
    }
    let m = &orbit.monodromy;
    let det = m[0] * m[3] - m[1] * m[2];
    assert!(
        (det - integral.exp()).abs() < 1e-6 * integral.exp(),
        "{det} vs {}",
        integral.exp()
    );
    let prod: f64 = f.multipliers.iter().map(|z| z[0]).product();
    assert!((prod - det).abs() < 1e-9 * det.abs().max(1e-3));
}

#[test]
fn shooting_failures_are_typed() {
    // No cycle exists for μ < 0, a < 0: Newton collapses onto the equilibrium or fails.
    let p = [-0.3, 1.0, -1.0, 0.0];
    let guess = OrbitGuess {
        x0: vec![0.5, 0.0],
        period: 6.0,
    };
    let r = periodic_orbit(&NormalForm, &p, &guess, &ShootingSettings::default());
    assert!(
        matches!(
            r,
            Err(NonlinearError::TrivialOrbit { .. }
                | NonlinearError::NoConvergence { .. }
                | NonlinearError::Singular { .. })
        ),
        "{r:?}"
    );
    let bad = OrbitGuess {
        x0: vec![0.5, 0.0],
        period: -1.0,
    };
    assert!(matches!(
        periodic_orbit(&NormalForm, &p, &bad, &ShootingSettings::default()),
        Err(NonlinearError::Core(CoreError::InvalidSetting { .. }))
    ));
    let short = OrbitGuess {
        x0: vec![0.5],
        period: 1.0,
    };
    assert!(matches!(
        periodic_orbit(&NormalForm, &p, &short, &ShootingSettings::default()),
        Err(NonlinearError::BadInitialState(_))
    ));
}
