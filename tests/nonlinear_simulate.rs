//! Time responses: accuracy against closed-form solutions (matrix exponential of a linear
//! system, the finite-time blow-up of the Hopf normal form), divergence handling, the serde
//! summary, the CSV writer and the input errors.

mod nonlinear_support;

use ctc::core::CoreError;
use ctc::nonlinear::{
    Divergence, DivergenceBounds, Input, NonlinearError, SimSettings, Status, Tolerances,
    initial_state, simulate,
};
use nalgebra::{Matrix4, Vector4};
use nonlinear_support::{LINEAR_A, Linear, NormalForm, Rayleigh, check_jacobian};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn a_matrix() -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| LINEAR_A[i][j])
}

/// The exact response of `ẋ = A x + b u` to a pulse `u = amp` on `[0, d)`:
/// `x(t) = e^{At} x₀ + A⁻¹ (e^{At} − e^{A(t − min(t, d))}) b amp`.
fn exact_linear(x0: &Vector4<f64>, amp: f64, d: f64, t: f64) -> Vector4<f64> {
    let a = a_matrix();
    let b = Vector4::new(0.0, 1.0, 0.0, 0.0);
    let free = (a * t).exp() * x0;
    if amp == 0.0 {
        return free;
    }
    let ainv = a.try_inverse().unwrap();
    let forced = ainv * ((a * t).exp() - (a * (t - t.min(d))).exp()) * b * amp;
    free + forced
}

#[test]
fn test_models_have_correct_jacobians() {
    check_jacobian(&NormalForm, &[0.3, -0.7], &[0.1, 1.3, -0.8, 0.4]);
    check_jacobian(&Linear, &[0.3, -0.7, 0.2, 0.1], &[]);
    check_jacobian(&Rayleigh, &[0.3, -0.7], &[0.2]);
}

#[test]
fn linear_free_response_matches_matrix_exponential() {
    let x0 = [1.0, 0.0, -0.5, 0.2];
    let settings = SimSettings {
        t_end: 20.0,
        ..SimSettings::default()
    };
    let sim = simulate(&Linear, &[], &x0, Input::None, &settings).unwrap();
    assert_eq!(sim.status, Status::Completed);
    assert_eq!(sim.len(), 2001);
    let x0v = Vector4::from_column_slice(&x0);
    let mut err = 0.0_f64;
    for k in 0..sim.len() {
        let exact = exact_linear(&x0v, 0.0, 0.0, sim.t[k]);
        for i in 0..4 {
            err = err.max((sim.state_row(k)[i] - exact[i]).abs());
        }
    }
    // rtol = 1e-8 on states of size ≈ 1 over 20 s: the global error stays within ~1e-7.
    eprintln!("linear free response: max error {err:e} (rtol 1e-8, atol 1e-10)");
    assert!(err < 1e-7, "max error {err}");

    // Tighter tolerance, smaller error: the error is controlled, not accidental.
    let tight = SimSettings {
        tol: Tolerances::new(1e-12, 1e-14),
        ..settings
    };
    let sim = simulate(&Linear, &[], &x0, Input::None, &tight).unwrap();
    let mut err_tight = 0.0_f64;
    for k in 0..sim.len() {
        let exact = exact_linear(&x0v, 0.0, 0.0, sim.t[k]);
        for i in 0..4 {
            err_tight = err_tight.max((sim.state_row(k)[i] - exact[i]).abs());
        }
    }
    eprintln!("linear free response: max error {err_tight:e} (rtol 1e-12)");
    assert!(err_tight < 1e-10 && err_tight < err, "{err_tight} vs {err}");
}

#[test]
fn linear_pulse_response_matches_closed_form_and_outputs_are_evaluated() {
    let x0 = [0.0; 4];
    let (amp, d) = (0.7, 1.234);
    let settings = SimSettings {
        t_end: 8.0,
        dt: 0.005,
        ..SimSettings::default()
    };
    let input = Input::SteerPulse { amp, duration: d };
    let sim = simulate(&Linear, &[], &x0, input, &settings).unwrap();
    let x0v = Vector4::zeros();
    let mut err = 0.0_f64;
    for k in 0..sim.len() {
        let exact = exact_linear(&x0v, amp, d, sim.t[k]);
        for i in 0..4 {
            err = err.max((sim.state_row(k)[i] - exact[i]).abs());
        }
        let row = sim.state_row(k);
        assert_eq!(sim.y[k], row[0] + row[2], "output sum at t = {}", sim.t[k]);
        assert_eq!(sim.u[k], input.value(sim.t[k]));
    }
    eprintln!("linear pulse response: max error {err:e}");
    assert!(err < 1e-7, "max error {err}");
}

#[test]
fn normal_form_blow_up_is_reported_at_the_closed_form_time() {
    // μ = 0, a = 1, b = 0: ṙ = r³, so r(t)² = 1/(1/r₀² − 2t) blows up at t* = 1/(2 r₀²) = 2.
    // |x| passes 10³ within 10⁻⁶ s of t*.
    let p = [0.0, 1.0, 1.0, 0.0];
    let x0 = initial_state(&NormalForm, &[("x", 0.5)]).unwrap();
    let settings = SimSettings {
        t_end: 5.0,
        ..SimSettings::default()
    };
    let sim = simulate(&NormalForm, &p, &x0, Input::None, &settings).unwrap();
    assert_eq!(sim.status, Status::Diverged);
    let t = sim.diverged_at.unwrap();
    assert!((t - 2.0).abs() < 1e-5, "diverged at {t}");
    assert!(matches!(sim.divergence, Some(Divergence::Bound { .. })));
    assert!(sim.x.iter().all(|v| v.is_finite() && v.abs() <= 1e3));
    assert!(sim.y.iter().all(|v| v.is_finite()));
    assert!(*sim.t.last().unwrap() < t);

    // With no practical bound the integrator itself fails near t*; still no NaN rows.
    let loose = SimSettings {
        bounds: DivergenceBounds {
            any_state: 1e300,
            ..DivergenceBounds::default()
        },
        ..settings
    };
    let sim = simulate(&NormalForm, &p, &x0, Input::None, &loose).unwrap();
    assert_eq!(sim.status, Status::Diverged);
    let t = sim.diverged_at.unwrap();
    assert!((t - 2.0).abs() < 1e-3, "diverged at {t}");
    assert!(sim.x.iter().all(|v| v.is_finite()));
    let json = serde_json::to_string(&sim.summary()).unwrap();
    assert!(
        !json.contains("NaN") && !json.contains("null,\"final\":{}"),
        "{json}"
    );
}

#[test]
fn summary_has_the_documented_shape() {
    let p = [-0.5, 1.0, -1.0, 0.0];
    let x0 = initial_state(&NormalForm, &[("y", 0.3)]).unwrap();
    let sim = simulate(
        &NormalForm,
        &p,
        &x0,
        Input::SteerSine {
            amp: 0.1,
            freq_hz: 0.5,
            cycles: 2.0,
        },
        &SimSettings::default(),
    )
    .unwrap();
    let v: serde_json::Value = serde_json::to_value(sim.summary()).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(
        sorted,
        [
            "diverged_at",
            "final",
            "max_abs",
            "model",
            "speed",
            "status",
            "t_end"
        ]
    );
    assert_eq!(v["model"], "hopf_normal_form");
    assert_eq!(v["speed"], -0.5);
    assert_eq!(v["status"], "completed");
    assert_eq!(v["diverged_at"], serde_json::Value::Null);
    assert_eq!(v["t_end"], 10.0);
    let fin: Vec<&str> = v["final"]
        .as_object()
        .unwrap()
        .keys()
        .map(|s| s.as_str())
        .collect();
    assert_eq!(fin, ["x", "y"]);
    // max |y| is at least its initial value, and max_abs bounds every sample.
    let maxy = v["max_abs"]["y"].as_f64().unwrap();
    assert!(maxy >= 0.3);
    for k in 0..sim.len() {
        assert!(sim.state_row(k)[1].abs() <= maxy);
    }
    // Round trip.
    let back: ctc::nonlinear::SimSummary = serde_json::from_value(v).unwrap();
    assert_eq!(back, sim.summary());
}

#[test]
fn csv_has_header_and_one_row_per_sample() {
    let p = [-0.2, 2.0, -1.0, 0.3];
    let x0 = [0.4, 0.0];
    let settings = SimSettings {
        t_end: 1.005,
        dt: 0.01,
        ..SimSettings::default()
    };
    let sim = simulate(&NormalForm, &p, &x0, Input::None, &settings).unwrap();
    // Grid 0..1.00 plus the end time 1.005.
    assert_eq!(sim.len(), 102);
    assert_eq!(*sim.t.last().unwrap(), 1.005);
    let mut buf = Vec::new();
    sim.write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,x,y,r2,u");
    assert_eq!(lines.len(), 103);
    let last: Vec<f64> = lines[102].split(',').map(|s| s.parse().unwrap()).collect();
    assert_eq!(last[0], 1.005);
    assert!((last[3] - (last[1] * last[1] + last[2] * last[2])).abs() < 1e-15);
    assert_eq!(sim.series("r2").unwrap().len(), 102);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let p = [-0.2, 2.0, -1.0, 0.3];
    let s = SimSettings::default();
    assert!(matches!(
        initial_state(&NormalForm, &[("theta_h", 0.1)]),
        Err(NonlinearError::UnknownState { .. })
    ));
    assert!(matches!(
        simulate(&NormalForm, &p, &[0.0], Input::None, &s),
        Err(NonlinearError::BadInitialState(_))
    ));
    assert!(matches!(
        simulate(&NormalForm, &p, &[f64::NAN, 0.0], Input::None, &s),
        Err(NonlinearError::BadInitialState(_))
    ));
    assert!(matches!(
        simulate(&NormalForm, &p[..3], &[0.0, 0.0], Input::None, &s),
        Err(NonlinearError::Core(CoreError::ParamCount { .. }))
    ));
    assert!(matches!(
        simulate(
            &NormalForm,
            &[0.0, f64::INFINITY, 0.0, 0.0],
            &[0.0, 0.0],
            Input::None,
            &s
        ),
        Err(NonlinearError::Core(CoreError::NonFiniteParam {
            param: "omega",
            ..
        }))
    ));
    assert!(matches!(
        simulate(
            &NormalForm,
            &[0.0, -1.0, 0.0, 0.0],
            &[0.0, 0.0],
            Input::None,
            &s
        ),
        Err(NonlinearError::Core(CoreError::Invalid { .. }))
    ));
    let pulse = Input::SteerPulse {
        amp: 0.1,
        duration: 0.5,
    };
    assert!(matches!(
        simulate(&Rayleigh, &[0.1], &[0.0, 0.0], pulse, &s),
        Err(NonlinearError::NoInputs { .. })
    ));
    let bad_pulse = Input::SteerPulse {
        amp: 0.1,
        duration: -1.0,
    };
    assert!(matches!(
        simulate(&NormalForm, &p, &[0.0, 0.0], bad_pulse, &s),
        Err(NonlinearError::Core(CoreError::InvalidSetting { .. }))
    ));
    let bad_dt = SimSettings {
        dt: 0.0,
        ..SimSettings::default()
    };
    assert!(matches!(
        simulate(&NormalForm, &p, &[0.0, 0.0], Input::None, &bad_dt),
        Err(NonlinearError::Core(CoreError::InvalidSetting {
            name: "dt",
            ..
        }))
    ));
    // Every message is one line.
    let e = simulate(&Rayleigh, &[0.1], &[0.0, 0.0], pulse, &s).unwrap_err();
    assert!(!e.to_string().contains('\n'));
}

proptest! {
    #![proptest_config(Config { cases: 24, rng_seed: RngSeed::Fixed(0x5eed), ..Config::default() })]

    /// On the stable normal form (μ < 0, a < 0) `ṙ = μr + ar³ ≤ μr`, so the radius at every
    /// sample is at most `r₀ e^{μt}` (up to the integration tolerance).
    #[test]
    fn stable_normal_form_radius_obeys_the_comparison_bound(
        mu in -1.0..-0.05f64, a in -2.0..-0.1f64, b in -1.0..1.0f64,
        r0 in 0.05..2.0f64, th in 0.0..std::f64::consts::TAU,
    ) {
        let p = [mu, 1.5, a, b];
        let x0 = [r0 * th.cos(), r0 * th.sin()];
        let s = SimSettings { t_end: 5.0, dt: 0.05, ..SimSettings::default() };
        let sim = simulate(&NormalForm, &p, &x0, Input::None, &s).unwrap();
        prop_assert_eq!(sim.status, Status::Completed);
        for k in 0..sim.len() {
            let r = sim.y[k].sqrt();
            prop_assert!(r <= r0 * (mu * sim.t[k]).exp() * (1.0 + 1e-7) + 1e-9);
        }
    }

    /// A steer input is zero before it starts and after it ends and never exceeds its
    /// amplitude.
    #[test]
    fn inputs_are_bounded_and_end(amp in -1.0..1.0f64, f in 0.1..5.0f64, c in 0.5..4.0f64, t in -1.0..10.0f64) {
        let sine = Input::SteerSine { amp, freq_hz: f, cycles: c };
        prop_assert!(sine.value(t).abs() <= amp.abs());
        if t < 0.0 || t >= c / f { prop_assert_eq!(sine.value(t), 0.0); }
        let pulse = Input::SteerPulse { amp, duration: c };
        prop_assert_eq!(pulse.value(t), if (0.0..c).contains(&t) { amp } else { 0.0 });
    }
}

#[test]
fn articulation_state_is_a_role_of_the_model_not_a_state_name() {
    // Guards roles instead of names: the articulation angle and its rate are the first two
    // states of the model's `group articulation { … }`; a model with a state named `theta_h`
    // but no such group has none (the library knows no state names).
    use ctc::nonlinear::{articulation_rate_state, articulation_state};
    use ctc_runtime::Model;
    let registry = ctc::registry::Registry::shipped();
    let named = |name: &str| {
        let m = registry.get(name).expect("registered").model;
        let s = |k: Option<usize>| k.map(|k| m.info().states[k]);
        (s(articulation_state(m)), s(articulation_rate_state(m)))
    };
    for estm in ["estm", "estm_mft", "estm_printed"] {
        assert_eq!(named(estm), (Some("theta_h"), Some("dtheta_h")), "{estm}");
    }
    assert_eq!(named("pacejka_stm"), (Some("n"), Some("n_dot")));
    assert_eq!(named("trailer_ex14"), (None, None));
    let estm = registry.get("estm").expect("registered").model;
    let n = estm.info().n();
    // The same ESTM with its groups dropped: `theta_h` is still a state, but no role.
    let bare = nonlinear_support::Permuted::new(estm, (0..n).collect());
    assert!(bare.info().state_index("theta_h").is_some());
    assert_eq!(articulation_state(&bare), None);
    assert_eq!(articulation_rate_state(&bare), None);
}
