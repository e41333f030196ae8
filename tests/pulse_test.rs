//! The virtual pulse-steer test against the linear analysis: on Pacejka's linear single-track
//! model the amplitude-ratio damping equals the snaking mode's ζ and its zero crossing the
//! linear critical speed; on the ESTM at small amplitude the damping equals ζ to 1e-2.

use ctc::nonlinear::pulse::{
    Excitation, PulseError, PulseSettings, amp_for_target_ay, pulse_sweep, pulse_test,
    pulse_test_with,
};
use ctc::nonlinear::{NonlinearError, with_speed};
use ctc_runtime::Model;

/// A shipped model with its registry default parameters.
fn shipped(name: &str) -> (&'static dyn Model, Vec<f64>) {
    let model = ctc_models::by_name(name).expect("a shipped model");
    let registry = ctc::registry::Registry::shipped();
    let entry = registry.get(name).expect("registered");
    let set = entry
        .params(None, &[])
        .expect("its default parameters load");
    (model, set.values().to_vec())
}

fn critical(model: &dyn Model, p: &[f64]) -> f64 {
    ctc::linear::critical_speed(model, p)
        .unwrap()
        .expect("a critical speed")
        .speed
}

/// Pacejka's STM has no inputs: the disturbance a short pulse leaves, an articulation rate.
fn stm_settings(t_end: f64) -> PulseSettings {
    PulseSettings {
        excitation: Excitation::Initial {
            state: "n_dot".into(),
            value: 0.01,
        },
        signal: None,
        t_end,
        dt: 0.005,
    }
}

#[test]
fn pulse_damping_equals_linear_zeta_on_pacejka_stm() {
    // Guards the amplitude-ratio damping against the eigenvalues on a linear model (1e-3).
    let (m, p) = shipped("pacejka_stm");
    let vc = critical(m, &p);
    for frac in [0.5, 0.7, 0.9] {
        let v = frac * vc;
        let r = pulse_test_with(m, &p, v, &stm_settings(200.0)).unwrap();
        eprintln!(
            "pacejka_stm v = {v:.3} m/s: D = {:.6} ({:?}, {} peaks), zeta = {:.6}, yaw-rate min D = {:?}",
            r.signal.damping.damping,
            r.signal.damping.method,
            r.signal.damping.peaks,
            r.linear_zeta,
            r.min_unit_damping
        );
        assert!(
            (r.signal.damping.damping - r.linear_zeta).abs() < 1e-3,
            "v = {v}: D = {} vs zeta = {}",
            r.signal.damping.damping,
            r.linear_zeta
        );
    }
}

#[test]
fn pulse_zero_damping_speed_equals_pacejka_stm_critical_speed() {
    // Guards the zero-damping speed of a sweep across the critical speed (0.1 %).
    let (m, p) = shipped("pacejka_stm");
    let vc = critical(m, &p);
    let speeds: Vec<f64> = (0..6).map(|k| (0.9 + 0.04 * k as f64) * vc).collect();
    let sweep = pulse_sweep(m, &p, &speeds, &stm_settings(120.0)).unwrap();
    for pt in &sweep.points {
        eprintln!(
            "v = {:.3}: D = {:.6}, zeta = {:.6}",
            pt.speed, pt.signal.damping.damping, pt.linear_zeta
        );
    }
    let z = sweep.zero_damping_speed.expect("a zero-damping speed");
    eprintln!("zero-damping speed {z:.4} m/s, critical {vc:.4} m/s");
    assert!((z - vc).abs() < 1e-3 * vc, "{z} vs {vc}");
}

#[test]
fn pulse_damping_equals_linear_zeta_on_estm_at_small_amplitude() {
    // Guards the steering-pulse path on the nonlinear ESTM: small pulse, D = ζ to 1e-2.
    let (m, p) = shipped("estm");
    let vc = critical(m, &p);
    for frac in [0.6, 0.75, 0.9] {
        let v = frac * vc;
        let r = pulse_test(m, &p, v, 0.005, 0.5, None, 120.0).unwrap();
        eprintln!(
            "estm v = {v:.3} m/s: D = {:.6} ({:?}, {} peaks), zeta = {:.6} at {:.3} Hz, yaw rates {:?}, peak ay {:?}",
            r.signal.damping.damping,
            r.signal.damping.method,
            r.signal.damping.peaks,
            r.linear_zeta,
            r.linear_frequency_hz,
            r.yaw_rates
                .iter()
                .map(|s| (s.signal.clone(), s.damping.damping))
                .collect::<Vec<_>>(),
            r.peak_ay
        );
        assert!(
            (r.signal.damping.damping - r.linear_zeta).abs() < 1e-2,
            "v = {v}: D = {} vs zeta = {}",
            r.signal.damping.damping,
            r.linear_zeta
        );
    }
}

#[test]
fn pulse_target_ay_scales_the_pulse_to_the_target() {
    // Guards --target-ay: the scaled pulse reaches the car's target peak lateral acceleration.
    let (m, p) = shipped("estm");
    let target = 0.2 * ctc::nonlinear::pulse::G;
    let s = PulseSettings::steer_pulse(0.01, 0.5, 30.0);
    let amp = amp_for_target_ay(m, &p, 25.0, target, &s).unwrap();
    let r = pulse_test(m, &p, 25.0, amp, 0.5, None, 30.0).unwrap();
    let ay = r.peak_ay.unwrap();
    eprintln!("amp {amp} rad gives peak ay {ay} m/s^2 (target {target})");
    assert!((ay - target).abs() < 1e-3 * target, "{ay} vs {target}");
}

#[test]
fn pulse_steer_on_a_model_without_inputs_is_an_error() {
    // Guards the input check: a steering pulse on an input-less model is a NoInputs error.
    let (m, p) = shipped("pacejka_stm");
    let v = 20.0;
    let _ = with_speed(m, &p, v).unwrap();
    let e = pulse_test(m, &p, v, 0.01, 0.5, None, 20.0).unwrap_err();
    assert!(
        matches!(e, PulseError::Nonlinear(NonlinearError::NoInputs { .. })),
        "{e}"
    );
}

#[test]
fn pulse_linear_zeta_is_the_snaking_mode_not_a_less_damped_roll_mode() {
    // Guards the choice of the linear mode: at 0.6 v_c on the ESTM a roll mode (ζ ≈ 0.272) is
    // less damped than the snaking mode (ζ ≈ 0.311); the pulse response, and ζ, are the latter.
    let (m, p) = shipped("estm");
    let v = 0.6 * critical(m, &p);
    let (zeta, f) = ctc::nonlinear::pulse::snaking_mode(m, &p, v).unwrap();
    let roll_min = ctc::linear::modal_analysis(m, &p, v)
        .unwrap()
        .modes
        .iter()
        .filter(|md| md.summary.im > 0.0 && md.summary.label == "roll")
        .filter_map(|md| md.summary.damping_ratio)
        .fold(f64::INFINITY, f64::min);
    eprintln!("snaking zeta {zeta} at {f} Hz, least-damped roll zeta {roll_min}");
    assert!(roll_min < zeta, "the case needs a less damped roll mode");
    assert!((zeta - 0.3114).abs() < 1e-3, "{zeta}");
}
