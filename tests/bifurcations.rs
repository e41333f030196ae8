//! `ctc hopf-curve` and the two-parameter analysis behind it: the curve's points against
//! `ctc critical` and `ctc cycles` at the same parameter values, the Bautin point of the ESTM
//! along the trailer's rebound blow-off gain, a fold of the Hopf curve of `pacejka_stm`
//! against an independent eigenvalue scan, the refined fold of cycles (the safe speed's and
//! `ctc cycles`' one, against a dense branch), the safe speed of `estm` checked by simulation,
//! and bad flags.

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

/// The mean half-wave peak amplitude `|θ|` of state `state` of `sim` in each of `windows`
/// equal windows of `[t0, t_end]` (peaks refined by the parabola through their samples,
/// [`ctc::nonlinear::pulse::half_wave_peaks`]): the simulated amplitude of the oscillation
/// as it evolves.
fn amplitude_windows(
    sim: &ctc::nonlinear::Simulation,
    state: &str,
    t0: f64,
    windows: usize,
) -> Vec<f64> {
    let y = sim.series(state).expect("state");
    let peaks = ctc::nonlinear::pulse::half_wave_peaks(&sim.t, &y);
    let t_end = *sim.t.last().expect("samples");
    let w = (t_end - t0) / windows as f64;
    (0..windows)
        .map(|i| {
            let (a, b) = (t0 + i as f64 * w, t0 + (i + 1) as f64 * w);
            let inside: Vec<f64> = peaks
                .iter()
                .filter(|pk| a <= pk[0] && pk[0] < b)
                .map(|pk| pk[1].abs())
                .collect();
            assert!(
                inside.len() >= 4,
                "window [{a}, {b}] has {} peaks",
                inside.len()
            );
            inside.iter().sum::<f64>() / inside.len() as f64
        })
        .collect()
}

#[test]
fn estm_safe_speed_is_the_fold_of_cycles_by_simulation() {
    // Guards the safe speed against the simulated nonlinear model (issue 15, "checked by
    // simulation"), on the shipped `estm` whose subcritical branch folds: inside the band
    // between the refined fold and the Hopf speed, a start 5 % outside an unstable cycle of the
    // branch grows and one 5 % inside decays, each measured on the simulated amplitude over
    // successive windows (monotone, and by more than the window-to-window scatter a
    // cycle itself shows); below the fold (as far below it as the band is wide) a start as
    // large as the cycle at the fold decays.
    use ctc::nonlinear::{
        Input, SafeBound, SimSettings, Status, continue_from_hopf, safe_speed, simulate, with_speed,
    };
    let (model, p) = defaults("estm");
    let settings = ContinuationSettings {
        max_amplitude: 0.03,
        ..ContinuationSettings::default()
    };
    let hopf = find_hopf(model, &p, &settings.hopf).unwrap();
    let s = safe_speed(model, &p, 0.3, &hopf, &settings).unwrap();
    assert_eq!(s.bound, SafeBound::Fold, "{}", s.stop);
    let (v_f, v_h) = (s.speed, hopf.speed);
    assert!(v_f < v_h && v_h - v_f < 1e-3, "fold {v_f}, Hopf {v_h}");
    // The unstable cycles of the band: orbits before the fold, speeds inside (v_f, v_h).
    let cyc = continue_from_hopf(model, &p, &hopf, &settings).unwrap();
    let unstable = cyc
        .orbits
        .iter()
        .zip(&cyc.branch)
        .filter(|(o, b)| {
            b.stable == Some(false)
                && b.amplitude < s.amplitude
                && o.speed.is_some_and(|v| v_f < v && v < v_h)
        })
        .max_by(|x, y| x.1.amplitude.total_cmp(&y.1.amplitude))
        .expect("an unstable cycle inside the band");
    let (orbit, point) = unstable;
    let k = model.info().state_index("theta_h").unwrap();
    let sim = SimSettings {
        t_end: T_SIM,
        dt: 0.02,
        ..SimSettings::default()
    };
    let run = |v: f64, x0: &[f64], scale: f64| {
        let x: Vec<f64> = x0.iter().map(|x| scale * x).collect();
        let r = simulate(
            model,
            &with_speed(model, &p, v).unwrap(),
            &x,
            Input::None,
            &sim,
        )
        .unwrap();
        assert_eq!(r.status, Status::Completed);
        amplitude_windows(&r, "theta_h", 20.0, 4)
    };
    let v_u = orbit.speed.unwrap();
    let on = run(v_u, &orbit.x0, 1.0);
    let scatter = on
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    let (outside, inside) = (run(v_u, &orbit.x0, 1.05), run(v_u, &orbit.x0, 0.95));
    eprintln!(
        "fold {v_f} ({} rad), Hopf {v_h}; cycle at {v_u} ({} rad, multipliers {:?}): on {on:?}, outside {outside:?}, inside {inside:?}",
        s.amplitude,
        point.amplitude,
        &point.floquet[..2]
    );
    let margin = 10.0 * scatter;
    assert!(
        outside.windows(2).all(|w| w[1] > w[0] + margin),
        "outside grows: {outside:?} (scatter {scatter:e})"
    );
    assert!(
        inside.windows(2).all(|w| w[1] < w[0] - margin),
        "inside decays: {inside:?} (scatter {scatter:e})"
    );
    // The distance from the cycle grows at the rate of its unstable Floquet multiplier μ,
    // ln μ / T, on both sides: to 10 %, as the starts lie 5 % of the cycle's amplitude off it
    // and the radial rate changes at first order in that.
    let mu = point
        .floquet
        .iter()
        .map(|m| m[0].hypot(m[1]))
        .fold(0.0, f64::max);
    let expected = mu.ln() / point.period;
    let span = (T_SIM - 20.0) / 4.0;
    for (side, w) in [("outside", &outside), ("inside", &inside)] {
        let d: Vec<f64> = w.iter().zip(&on).map(|(a, c)| (a - c).abs()).collect();
        let rate = (d[3] / d[0]).ln() / (3.0 * span);
        assert!(
            (rate - expected).abs() <= 0.1 * expected,
            "{side}: rate {rate} vs ln μ / T = {expected}"
        );
    }
    // Below the fold: the orbit next to the fold scaled to the fold's amplitude.
    let near = s.orbit.as_ref().expect("the orbit next to the fold");
    let scale = s.amplitude / near.amplitude[k];
    let v_b = v_f - (v_h - v_f);
    let below = run(v_b, &near.x0, scale);
    eprintln!("below the fold at {v_b}: {below:?}");
    assert!(
        (below[0] - s.amplitude).abs() < 0.1 * s.amplitude,
        "{below:?}"
    );
    assert!(
        below.windows(2).all(|w| w[1] < w[0] - margin),
        "below the fold decays: {below:?}"
    );
}

/// The simulated time of each run of [`estm_safe_speed_is_the_fold_of_cycles_by_simulation`]:
/// long enough for the slow radial motion next to the Hopf point (Floquet multipliers
/// `1 + O(10⁻⁵)` per 1.8 s period) to show over the windows' scatter.
const T_SIM: f64 = 2000.0;

#[test]
fn cycles_reports_the_refined_fold_of_cycle_fold_not_the_parabola_in_the_orbit_index() {
    // Regression (issue 15): `ctc cycles` placed the fold of `estm` at the vertex of the
    // parabola through three orbits in their index (amplitude 0.0106 rad) while the safe speed
    // of `ctc hopf-curve` refined it on the branch (0.0153 rad). Guards that `cycles` reports
    // the safe speed's refinement (the same numbers, same settings), and that the refinement is
    // right by an independent dense branch: continued with steps 50 x shorter, its orbit of
    // lowest speed lies next to the fold in amplitude, and no orbit is below the fold's speed.
    use ctc::nonlinear::{SafeBound, continue_from_hopf, safe_speed};
    let v = json(&["cycles", "estm", "--max-points", "4", "--json"]);
    let folds = v["folds"].as_array().expect("folds");
    assert_eq!(folds.len(), 1, "{folds:?}");
    let (fv, fa) = (folds[0][0].as_f64().unwrap(), folds[0][1].as_f64().unwrap());
    let (model, p) = defaults("estm");
    let settings = ContinuationSettings {
        max_points: 4,
        ..ContinuationSettings::default()
    };
    let hopf = find_hopf(model, &p, &settings.hopf).unwrap();
    let s = safe_speed(model, &p, 0.3, &hopf, &settings).unwrap();
    assert_eq!(s.bound, SafeBound::Fold);
    assert!(
        (fv - s.speed).abs() <= 1e-12 * s.speed,
        "{fv} vs {}",
        s.speed
    );
    assert!(
        (fa - s.amplitude).abs() <= 1e-9 * s.amplitude,
        "{fa} vs {}",
        s.amplitude
    );
    let coarse = continue_from_hopf(model, &p, &hopf, &settings).unwrap();
    let parabola = coarse.folds()[0];
    let dense = continue_from_hopf(
        model,
        &p,
        &hopf,
        &ContinuationSettings {
            max_step: 0.005,
            max_amplitude: 0.025,
            ..ContinuationSettings::default()
        },
    )
    .unwrap();
    let b = &dense.branch;
    let low = b.iter().min_by(|x, y| x.speed.total_cmp(&y.speed)).unwrap();
    let spacing = b
        .windows(2)
        .map(|w| (w[1].amplitude - w[0].amplitude).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "refined ({fv}, {fa}); parabola {parabola:?}; dense: {} orbits, lowest ({}, {}), amplitude spacing {spacing}",
        b.len(),
        low.speed,
        low.amplitude
    );
    assert!(
        b.iter().all(|o| o.speed >= fv - 1e-9),
        "an orbit below the fold"
    );
    assert!(
        (low.amplitude - fa).abs() <= spacing,
        "{} vs {fa}",
        low.amplitude
    );
    assert!(
        (parabola.1 - fa).abs() > 3.0 * spacing,
        "the parabola would pass: {parabola:?}"
    );
}

#[test]
fn estm_lagrange_fold_is_refined_on_its_symmetry_reduction() {
    // Guards the refinement of a branch continued on a symmetry reduction (the heading of
    // `estm_lagrange` is cyclic, `Cycles::reduced`): `ctc cycles` reports the refined fold,
    // not the parabola fallback: below every orbit of the branch in speed, with the amplitude
    // between those of the orbits around it, and more than 10 % from the parabola's (0.0106
    // rad on `estm`, 0.0153 rad refined).
    let v = json(&["cycles", "estm_lagrange", "--max-points", "4", "--json"]);
    assert!(v["reduced"].as_array().is_some_and(|r| !r.is_empty()));
    let f = |i: usize| v["folds"][0][i].as_f64().expect("a fold");
    let (fv, fa) = (f(0), f(1));
    let (model, p) = defaults("estm_lagrange");
    let settings = ContinuationSettings {
        max_points: 4,
        ..ContinuationSettings::default()
    };
    let c = ctc::nonlinear::cycles(model, &p, &settings).unwrap();
    let ks = c.fold_indices();
    assert_eq!(ks.len(), 1);
    let k = ks[0];
    assert!(
        c.branch.iter().all(|b| b.speed > fv),
        "{fv}: {:?}",
        c.branch
    );
    let (lo, hi) = (c.branch[k - 1].amplitude, c.branch[k + 1].amplitude);
    assert!(lo < fa && fa < hi, "{fa} not in ({lo}, {hi})");
    let parabola = c.folds()[0];
    assert!(
        (parabola.1 - fa).abs() > 0.1 * fa,
        "{parabola:?} vs ({fv}, {fa})"
    );
}
