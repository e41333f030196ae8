//! `ctc hopf-curve` and the two-parameter analysis behind it: the curve's points against
//! `ctc critical` and `ctc cycles` at the same parameter values, the Bautin point of the ESTM
//! along the trailer's rebound blow-off gain, a fold of the Hopf curve of `pacejka_stm`
//! against an independent eigenvalue scan, the refined fold of cycles, and bad flags.

mod cli_support;

use cli_support::{bad_input, defaults, eigenvalues, jacobian, json};
use ctc::nonlinear::{
    ContinuationSettings, HopfCurveSettings, HopfSettings, find_hopf, hopf_curve,
};

/// `p` with parameter `name` of `model` set to `v`.
fn set(model: &dyn ctc_runtime::Model, p: &[f64], name: &str, v: f64) -> Vec<f64> {
    let mut q = p.to_vec();
    q[model.info().param_index(name).expect("parameter")] = v;
    q
}

#[test]
fn hopf_curve_points_equal_ctc_critical_and_ctc_cycles_at_the_sampled_values() {
    // Guards that the curve is the Hopf search of `critical`/`cycles` (not a copy that drifts):
    // speed to 1e-8 relative, l1 to 1e-6 relative, at every sampled value.
    let v = json(&[
        "hopf-curve",
        "estm",
        "--param",
        "d2r_G",
        "--values",
        "0.3:1.2:3",
        "--no-safe-speed",
        "--json",
    ]);
    assert_eq!(v["param"], "d2r_G");
    let points = v["points"].as_array().expect("points");
    assert_eq!(points.len(), 3);
    for pt in points {
        let value = pt["value"].as_f64().unwrap();
        let set = format!("d2r_G={value}");
        let crit = json(&["critical", "estm", "--set", &set, "--json"]);
        let (a, b) = (
            pt["speed"].as_f64().unwrap(),
            crit["critical"]["speed"].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-8 * b, "{value}: {a} vs critical {b}");
        let cyc = json(&[
            "cycles",
            "estm",
            "--set",
            &set,
            "--max-points",
            "2",
            "--json",
        ]);
        let (l, m) = (
            pt["first_lyapunov_coefficient"].as_f64().unwrap(),
            cyc["hopf"]["first_lyapunov_coefficient"].as_f64().unwrap(),
        );
        assert!(
            (l - m).abs() <= 1e-6 * m.abs(),
            "{value}: l1 {l} vs cycles {m}"
        );
        assert_eq!(pt["type"], cyc["hopf"]["type"]);
    }
    assert_eq!(
        points[0]["type"], "subcritical",
        "estm itself (d2r_G = 0.3)"
    );
    assert_eq!(points[2]["type"], "supercritical");
}

#[test]
fn l1_changes_sign_at_the_bautin_point_of_the_trailer_rebound_blow_off_gain() {
    // Guards the Bautin refinement: l1 vanishes at the reported value to its own error, and is
    // positive (subcritical) just below it and negative just above, by independent Hopf
    // searches at those values.
    let (model, p) = defaults("estm");
    let k = model.info().param_index("d2r_G").unwrap();
    let settings = HopfCurveSettings {
        cycles: None,
        ..HopfCurveSettings::default()
    };
    let curve = hopf_curve(model, &p, k, &[0.3, 0.5], &settings).expect("curve");
    assert_eq!(curve.bautin.len(), 1, "{:?}", curve.bautin);
    let b = &curve.bautin[0];
    assert!(0.3 < b.value && b.value < 0.5, "{}", b.value);
    let hs = HopfSettings::default();
    let l1 = |v: f64| find_hopf(model, &set(model, &p, "d2r_G", v), &hs).unwrap();
    let at = l1(b.value);
    assert!(
        at.first_lyapunov_coefficient.abs() <= 1e-8,
        "l1 at the Bautin point: {} ± {}",
        at.first_lyapunov_coefficient,
        at.l1_error
    );
    assert!((at.speed - b.speed).abs() <= 1e-9 * b.speed);
    let (below, above) = (l1(b.value - 1e-3), l1(b.value + 1e-3));
    assert!(below.first_lyapunov_coefficient > 10.0 * below.l1_error);
    assert!(above.first_lyapunov_coefficient < -10.0 * above.l1_error);
}

#[test]
fn the_bautin_point_of_the_estm_has_a_negative_second_lyapunov_coefficient_by_its_branches() {
    // Guards the l2 criterion: on the subcritical side (estm itself) the unstable cycles fold
    // back below the Hopf speed, on the supercritical side (d2r_G = 0.5) the branch rises.
    let (model, p) = defaults("estm");
    let k = model.info().param_index("d2r_G").unwrap();
    let settings = HopfCurveSettings {
        hopf: HopfSettings::default(),
        cycles: Some(ContinuationSettings {
            max_amplitude: 0.05,
            max_points: 40,
            ..ContinuationSettings::default()
        }),
    };
    let curve = hopf_curve(model, &p, k, &[0.3, 0.5], &settings).expect("curve");
    assert_eq!(curve.bautin.len(), 1);
    assert_eq!(curve.bautin[0].l2_sign, Some(-1), "{:?}", curve.bautin[0]);
    let s = &curve.safe_speed;
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].bound, ctc::nonlinear::SafeBound::Fold);
    assert!(s[0].speed < s[0].hopf_speed);
    assert_eq!(s[1].bound, ctc::nonlinear::SafeBound::Hopf);
}

/// `max Re λ` over the complex eigenvalues of `pacejka_stm` at parameters `p`, on a fine speed
/// grid around `v` (±1 m/s, 2001 speeds), by nalgebra's Schur form.
fn oscillatory_peak(model: &dyn ctc_runtime::Model, p: &[f64], v: f64) -> f64 {
    (0..=2000)
        .map(|i| v - 1.0 + 2.0 * f64::from(i) / 2000.0)
        .flat_map(|s| eigenvalues(&jacobian(model, p, s)))
        .filter(|l| l.im.abs() > 1e-9)
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn a_fold_of_the_hopf_curve_is_where_the_oscillatory_instability_closes() {
    // Guards the fold detection against an independent scan: just below the fold value the
    // complex pair is unstable on some speeds near the fold speed, just above it is not.
    let (model, p) = defaults("pacejka_stm");
    let k = model.info().param_index("mc").unwrap();
    let settings = HopfCurveSettings {
        cycles: None,
        ..HopfCurveSettings::default()
    };
    let curve = hopf_curve(model, &p, k, &[2490.0, 2745.0], &settings).expect("curve");
    assert_eq!(curve.folds.len(), 1, "{:?}", curve.folds);
    let f = &curve.folds[0];
    assert_eq!(f.crossings, [2, 0]);
    let below = oscillatory_peak(model, &set(model, &p, "mc", f.value - 2.0), f.speed);
    let above = oscillatory_peak(model, &set(model, &p, "mc", f.value + 2.0), f.speed);
    assert!(below > 0.0 && above < 0.0, "{below} {above} at {f:?}");
}

#[test]
fn hopf_curve_flags_are_checked_before_any_work() {
    let e = bad_input(&["hopf-curve", "estm", "--param", "vx", "--values", "1:2:3"]);
    assert!(e.contains("speed parameter"), "{e}");
    let e = bad_input(&[
        "hopf-curve",
        "estm",
        "--param",
        "d2r_Q",
        "--values",
        "1:2:3",
    ]);
    assert!(e.contains("unknown parameter `d2r_Q`"), "{e}");
    let e = bad_input(&[
        "hopf-curve",
        "estm",
        "--param",
        "d2r_G",
        "--values",
        "0:1:500",
    ]);
    assert!(e.contains("at most") || e.contains("more than"), "{e}");
    let e = bad_input(&["hopf-curve", "estm", "--param", "d2r_G", "--values", "1:2"]);
    assert!(e.contains("--values"), "{e}");
    let e = bad_input(&["hopf-curve", "estm", "--param", "m2", "--values", "-5:10:3"]);
    assert!(e.contains("--values"), "{e}");
}

#[test]
fn estm_mft_unstable_cycle_is_the_threshold_inside_the_band() {
    // Guards the safe speed of estm_mft with its parameter file: its branch of unstable cycles
    // descends without folding (bound "not_reached", an upper bound below the Hopf speed), the
    // band's cycle grows as the speed falls, and at the lowest orbit reached a start at 0.8 x
    // the orbit decays to straight running while 1.2 x grows away from it.
    use ctc::nonlinear::{Input, SafeBound, SimSettings, Status, safe_speed, simulate, with_speed};
    let (model, p) = defaults("estm_mft");
    let settings = ContinuationSettings {
        max_amplitude: 0.1,
        ..ContinuationSettings::default()
    };
    let hopf = find_hopf(model, &p, &settings.hopf).unwrap();
    let s = safe_speed(model, &p, 0.0, &hopf, &settings).unwrap();
    assert_eq!(s.bound, SafeBound::NotReached, "{}", s.stop);
    assert!(s.speed < hopf.speed - 1.0, "{} vs {}", s.speed, hopf.speed);
    assert_eq!(s.band.len(), 3);
    assert!(
        s.band
            .windows(2)
            .all(|w| w[0][0] < w[1][0] && w[0][1] > w[1][1])
    );
    assert!(s.band.iter().all(|b| b[1] < s.amplitude));
    let orbit = s.orbit.as_ref().expect("the lowest orbit");
    let pv = with_speed(model, &p, orbit.speed.unwrap()).unwrap();
    let k = model.info().state_index("theta_h").unwrap();
    let sim = SimSettings {
        t_end: 40.0,
        ..SimSettings::default()
    };
    let run = |scale: f64| {
        let x0: Vec<f64> = orbit.x0.iter().map(|v| scale * v).collect();
        simulate(model, &pv, &x0, Input::None, &sim).unwrap()
    };
    let (inside, outside) = (run(0.8), run(1.2));
    let last = inside.series("theta_h").unwrap().last().copied().unwrap();
    assert_eq!(inside.status, Status::Completed);
    assert!(last.abs() < 0.2 * s.amplitude, "inside: {last}");
    assert!(
        outside.status == Status::Diverged || outside.max_abs[k] > 2.0 * s.amplitude,
        "outside: {:?}, max {}",
        outside.status,
        outside.max_abs[k]
    );
}
