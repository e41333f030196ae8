//! The symmetry reduction of `ctc::nonlinear` (src/nonlinear/reduce.rs), checked against an
//! independent derivation: `pacejka_lagrange` (Lagrange's equations, states
//! `Y_dot, psi, psi_dot, theta, theta_dot`, a neutral mode at every speed: shifting the heading
//! by `s` and the lateral velocity by `V s` changes nothing) reduced by its symmetry must be
//! `pacejka_stm` (the printed (1.113)–(1.116), states `v, r, n, n_dot`): with `psi` dropped
//! (held at 0) `Y_dot` is the body-frame lateral velocity `v`. So `cycles` of the one equals
//! `cycles` of the other: Hopf speed, frequency, `l₁`, and the first orbit's period and
//! amplitudes of the common states.

use ctc::nonlinear::{ContinuationSettings, Cycles, Reduced, cycles, with_speed};
use ctc::registry::Registry;

/// `cycles` of a shipped model at its default parameters, two orbits, amplitude of `state`.
fn run(name: &str, state: &str) -> (Cycles, Vec<f64>) {
    let registry = Registry::shipped();
    let entry = registry.get(name).unwrap();
    let p = entry.params(None, &[]).unwrap().values().to_vec();
    let settings = ContinuationSettings {
        max_points: 2,
        amplitude_state: Some(state.into()),
        ..ContinuationSettings::default()
    };
    (cycles(entry.model, &p, &settings).unwrap(), p)
}

/// `|a − b| ≤ rel · max(|a|, |b|)`.
#[track_caller]
fn close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn pacejka_lagrange_cycles_equal_pacejka_stm_cycles() {
    let (lag, _) = run("pacejka_lagrange", "theta");
    let (stm, _) = run("pacejka_stm", "n");
    assert_eq!(lag.reduced.len(), 1);
    assert!(stm.reduced.is_empty());
    let r = &lag.reduced[0];
    assert_eq!(r.state, "psi");
    // The direction is (V, 1, 0, 0, 0) at the Hopf speed: Y_dot = V psi keeps v = 0.
    close(
        r.direction.get("Y_dot").unwrap(),
        lag.hopf.speed,
        1e-9,
        "e(Y_dot)",
    );
    close(lag.hopf.speed, stm.hopf.speed, 1e-12, "Hopf speed");
    close(
        lag.hopf.frequency_hz,
        stm.hopf.frequency_hz,
        1e-10,
        "frequency",
    );
    // l1: both models are linear, so l1 = 0 within each one's own error bar.
    let (l_a, l_b) = (
        lag.hopf.first_lyapunov_coefficient,
        stm.hopf.first_lyapunov_coefficient,
    );
    assert!(
        (l_a - l_b).abs()
            <= 1e-8 * l_a.abs().max(l_b.abs()) + lag.hopf.l1_error + stm.hopf.l1_error,
        "l1: {l_a} vs {l_b}"
    );
    // The first orbit (the continuation of a linear model's centre family is at constant speed,
    // so later steps are set by Newton noise and are not comparable): period, speed and the
    // amplitude of every common state.
    let (a, b) = (&lag.orbits[0], &stm.orbits[0]);
    close(a.period, b.period, 1e-9, "period");
    close(lag.branch[0].speed, stm.branch[0].speed, 1e-12, "speed");
    let pairs = [(0, 0), (2, 1), (3, 2), (4, 3)]; // Y_dot=v, psi_dot=r, theta=n, theta_dot=n_dot
    for (i, j) in pairs {
        close(a.amplitude[i], b.amplitude[j], 1e-6, "amplitude");
    }
    // The reduced multipliers are pacejka_stm's.
    for (x, y) in lag.branch[0].floquet.iter().zip(&stm.branch[0].floquet) {
        assert!(
            (x[0] - y[0]).abs() + (x[1] - y[1]).abs() <= 1e-7,
            "{x:?} vs {y:?}"
        );
    }
}

#[test]
fn the_dropped_heading_is_recovered_over_one_period() {
    // The heading psi = ∫ r dt: on the (harmonic) orbit of the linear model its drift per period
    // is 0 (the orbit is left-right symmetric) and its amplitude is r's divided by ω = 2π/T,
    // to the trapezoidal rule's error (ωh)²/12 ≈ 5e-5 at 256 samples.
    let (lag, _) = run("pacejka_lagrange", "theta");
    let r = &lag.reduced[0];
    for (k, o) in lag.orbits.iter().enumerate() {
        let omega = 2.0 * std::f64::consts::PI / o.period;
        assert!(
            r.drift_per_period[k].abs() <= 1e-10 * o.amplitude[2] * o.period,
            "{r:?}"
        );
        close(
            r.amplitude[k],
            o.amplitude[2] / omega,
            2e-4,
            "psi amplitude",
        );
        assert_eq!(
            o.amplitude[1], r.amplitude[k],
            "the orbit carries psi's amplitude"
        );
        assert_eq!(o.x0.len(), 5, "orbits are in the full state");
    }
}

#[test]
fn a_curve_of_equilibria_is_not_a_symmetry() {
    // car_trailer_large_angle has the neutral mode too, but its straight runs at heading psi0
    // need Y_dot = V tan psi0: the vector field changes along the neutral direction.
    let registry = Registry::shipped();
    for (name, reduced) in [
        ("car_trailer_large_angle", false),
        ("pacejka_lagrange", true),
    ] {
        let entry = registry.get(name).unwrap();
        let p = entry.params(None, &[]).unwrap().values().to_vec();
        let pv = with_speed(entry.model, &p, 16.26).unwrap();
        let r = Reduced::detect(entry.model, &pv).unwrap();
        assert_eq!(r.is_some(), reduced, "{name}");
    }
}
