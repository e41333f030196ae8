//! Branches of limit cycles continued from a Hopf point: the normal form (super- and
//! subcritical, closed-form radius, period and stability along the branch), the period's limit
//! 2π/ω at the Hopf point, the Rayleigh oscillator against averaging, and the serde shape.

mod nonlinear_support;

use ctc::nonlinear::{
    ContinuationSettings, Cycles, HopfKind, HopfSettings, cycles, plot_bifurcation,
};
use nonlinear_support::{NormalForm, Rayleigh};

fn settings(v_min: f64, v_max: f64) -> ContinuationSettings {
    ContinuationSettings {
        hopf: HopfSettings {
            v_min,
            v_max,
            grid: 37,
            ..HopfSettings::default()
        },
        max_amplitude: 0.6,
        max_step: 0.05,
        max_points: 60,
        ..ContinuationSettings::default()
    }
}

fn normal_form(a: f64, b: f64) -> Cycles {
    cycles(&NormalForm, &[0.0, 1.5, a, b], &settings(-0.5, 0.5)).unwrap()
}

#[test]
fn supercritical_branch_is_stable_and_matches_the_closed_form() {
    let (w, a, b) = (1.5, -1.0, 0.4);
    let c = normal_form(a, b);
    assert_eq!(c.hopf.kind, HopfKind::Supercritical);
    assert!(
        c.branch.len() >= 10,
        "{} points, stop: {}",
        c.branch.len(),
        c.stop
    );
    for pt in &c.branch {
        assert!(
            pt.speed > 0.0,
            "supercritical cycles exist above the Hopf point"
        );
        assert_eq!(pt.stable, Some(true));
        let r = (-pt.speed / a).sqrt();
        assert!(
            (pt.amplitude - r).abs() < 1e-6 * r,
            "r {} vs {r}",
            pt.amplitude
        );
        let period = 2.0 * std::f64::consts::PI / (w + b * r * r);
        assert!((pt.period - period).abs() < 1e-7 * period);
        // One multiplier is 1; the other is exp(−2μT).
        let one = pt.floquet.iter().any(|z| (z[0] - 1.0).hypot(z[1]) < 1e-6);
        assert!(one, "{:?}", pt.floquet);
    }
    assert!(c.stop.contains("max_amplitude"), "{}", c.stop);
    assert!(c.folds().is_empty());
}

#[test]
fn subcritical_branch_is_unstable_and_lies_below_the_hopf_point() {
    let c = normal_form(0.8, -0.2);
    assert_eq!(c.hopf.kind, HopfKind::Subcritical);
    assert!(c.branch.len() >= 10);
    for pt in &c.branch {
        assert!(pt.speed < 0.0);
        assert_eq!(pt.stable, Some(false));
        let r = (-pt.speed / 0.8).sqrt();
        assert!((pt.amplitude - r).abs() < 1e-6 * r);
    }
}

#[test]
fn period_tends_to_two_pi_over_omega_as_amplitude_vanishes() {
    // With b ≠ 0 the period depends on the amplitude: T(r) = 2π/(ω + b r²) → 2π/ω.
    let c = normal_form(-1.0, 2.0);
    let t_h = 2.0 * std::f64::consts::PI / 1.5;
    let first = &c.branch[0];
    assert!(first.amplitude < 2e-3);
    assert!(
        (first.period - t_h).abs() < 1e-5 * t_h,
        "{} vs {t_h}",
        first.period
    );
    // And the deviation shrinks like the amplitude squared: |T − T_H| / r² → 2π b / ω².
    for pt in c.branch.iter().take(5) {
        let slope = (t_h - pt.period) / (pt.amplitude * pt.amplitude);
        let expect = 2.0 * std::f64::consts::PI * 2.0 / (1.5 * 1.5);
        assert!(
            (slope - expect).abs() < 0.05 * expect,
            "{slope} vs {expect}"
        );
    }
}

#[test]
fn rayleigh_branch_follows_averaging() {
    let s = ContinuationSettings {
        max_amplitude: 0.4,
        amplitude_state: Some("x".into()),
        ..settings(-0.37, 0.5)
    };
    let c = cycles(&Rayleigh, &[0.0], &s).unwrap();
    assert_eq!(c.amplitude_state, "x", "the requested state");
    assert!(c.branch.len() >= 10);
    for pt in &c.branch {
        // Averaging: μ = x̂²/4 (1 + O(μ)). Compared on the speed, whose Newton tolerance is
        // 10⁻⁹ absolute for |μ| < 1 (the amplitude is far better conditioned than √μ).
        assert_eq!(pt.stable, Some(true));
        let avg = pt.amplitude * pt.amplitude / 4.0;
        assert!(
            (pt.speed - avg).abs() <= pt.speed * avg + 1e-9,
            "mu {} vs averaging {avg}",
            pt.speed
        );
    }
}

#[test]
fn cycles_serialise_to_the_documented_shape_and_plot() {
    let c = normal_form(0.8, -0.2);
    let v = serde_json::to_value(&c).unwrap();
    let h = &v["hopf"];
    for key in [
        "speed",
        "frequency_hz",
        "first_lyapunov_coefficient",
        "type",
    ] {
        assert!(!h[key].is_null(), "hopf.{key}");
    }
    assert_eq!(h["type"], "subcritical");
    let b0 = &v["branch"][0];
    for key in ["speed", "amplitude", "period", "stable", "floquet"] {
        assert!(!b0[key].is_null(), "branch.{key}");
    }
    assert_eq!(b0["floquet"][0].as_array().unwrap().len(), 2);
    let dir = std::env::temp_dir().join(format!("ctc-nonlinear-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bif.svg");
    let sup = normal_form(-1.0, 0.4);
    plot_bifurcation(&[("subcritical", &c), ("supercritical", &sup)], &path).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    eprintln!("{}", &svg[..svg.len().min(300)]);
    assert!(svg.contains("<svg") && svg.contains("</svg>"));
    assert!(svg.contains("unstable cycles") && svg.contains("stable cycles"));
    std::fs::remove_dir_all(&dir).ok();
}

/// The first four orbits of a shipped model's branch with its default parameters (the golden
/// case `ctc cycles NAME --max-points 4`).
fn shipped_branch(name: &str) -> Cycles {
    let registry = ctc::registry::Registry::shipped();
    let entry = registry.get(name).expect("registered");
    let p = entry.params(None, &[]).expect("defaults");
    let s = ContinuationSettings {
        max_points: 4,
        ..ContinuationSettings::default()
    };
    cycles(entry.model, p.values(), &s).unwrap()
}

#[test]
fn linear_model_branch_stability_is_undecided() {
    // Guards against confident stability flags decided by noise: every cycle of the linear
    // pacejka_stm is on a centre family (non-trivial multiplier 1 ± 10⁻¹³), so each orbit's
    // `stable` is undecided (null in JSON) and the branch carries a warning.
    let c = shipped_branch("pacejka_stm");
    assert_eq!(c.branch.len(), 4);
    for (b, o) in c.branch.iter().zip(&c.orbits) {
        assert_eq!(b.stable, None, "at {} m/s: {:?}", b.speed, b.floquet);
        assert!(o.floquet.neutral >= 1);
    }
    // Guards against folds made of noise: the centre family's speeds wiggle by 10⁻¹³.
    assert!(c.folds().is_empty(), "{:?}", c.folds());
    let w = c.warning.expect("a warning");
    assert!(w.contains("4 of 4"), "{w}");
    let v = serde_json::to_value(&c.branch[0]).unwrap();
    assert!(v["stable"].is_null());
}

#[test]
fn estm_branch_stability_is_decided() {
    // Guards that the undecided band is the multipliers' accuracy, not wider: on the ESTM
    // branch near its subcritical Hopf point the non-trivial multiplier 1 + 6·10⁻⁷ is
    // confidently outside, and the stable part after the fold confidently inside.
    let c = shipped_branch("estm");
    let flags: Vec<_> = c.branch.iter().map(|b| b.stable).collect();
    assert_eq!(flags, [Some(false), Some(false), Some(false), Some(true)]);
    assert_eq!(c.warning, None);
    for o in &c.orbits {
        assert_eq!(o.floquet.neutral, 0, "{:?}", o.floquet.multipliers);
    }
}
