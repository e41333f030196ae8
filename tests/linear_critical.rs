//! Critical speeds on hand-written models with analytic answers (Hopf at V = Vc, divergence at
//! V = Vd, an unstable window, a real pair merging before its Hopf point), the refinement
//! accuracy on the hand-written Pacejka model checked against the Hurwitz determinants, and the
//! typed errors on bad input.

mod linear_common;

use ctc::core::CoreError;
use ctc::linear::{
    CriticalSettings, CrossingKind, Direction, LinearError, characteristic_polynomial,
    critical_speed, critical_speeds, hurwitz_determinants, jacobian,
};
use linear_common::*;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::f64::consts::TAU;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn hopf_critical_speed_is_vc() {
    let (vc, w) = (31.446_123_7, 2.7);
    let c = critical_speed(&hopf(), &[vc, w, 0.0])
        .unwrap()
        .expect("a crossing");
    assert!(rel(c.speed, vc) < 1e-9, "{} vs {vc}", c.speed);
    assert_eq!(c.kind, CrossingKind::Oscillatory);
    assert_eq!(c.direction, Direction::Destabilising);
    assert!(rel(c.frequency_hz, w / TAU) < 1e-12);
    assert!((c.speed_kmh - 3.6 * c.speed).abs() < 1e-12);
    assert!(
        c.eigenvalue[0].abs() < 1e-9 && rel(c.eigenvalue[1], w) < 1e-12,
        "{:?}",
        c.eigenvalue
    );
    let json = serde_json::to_value(&c).unwrap();
    assert_eq!(json["kind"], "oscillatory");
    assert_eq!(json["direction"], "destabilising");
    assert!(json["speed_kmh"].is_number() && json["frequency_hz"].is_number());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 100, rng_seed: RngSeed::Fixed(113), failure_persistence: None, ..Default::default() })]

    /// Any Vc inside the default range and any frequency: the refined speed is Vc to 1e-9.
    #[test]
    fn hopf_refinement_is_1e9_relative(vc in 1.5f64..99.5, w in 0.05f64..60.0) {
        let c = critical_speed(&hopf(), &[vc, w, 1.0]).unwrap().unwrap();
        prop_assert!(rel(c.speed, vc) < 1e-9, "{} vs {vc}", c.speed);
        prop_assert_eq!(c.kind, CrossingKind::Oscillatory);
    }

    /// Any Vd: the divergent crossing is Vd to 1e-9.
    #[test]
    fn divergence_refinement_is_1e9_relative(vd in 1.5f64..99.5, l in 0.1f64..10.0, c in 0.1f64..5.0) {
        let x = critical_speed(&divergent(), &[vd, l, c, 1.0]).unwrap().unwrap();
        prop_assert!(rel(x.speed, vd) < 1e-9, "{} vs {vd}", x.speed);
        prop_assert_eq!(x.kind, CrossingKind::Divergent);
        prop_assert_eq!(x.frequency_hz, 0.0);
    }
}

#[test]
fn divergent_crossing_reports_a_real_root() {
    let c = critical_speed(&divergent(), &[27.3, 2.0, 1.5, 0.0])
        .unwrap()
        .unwrap();
    assert_eq!(c.kind, CrossingKind::Divergent);
    assert_eq!(c.direction, Direction::Destabilising);
    assert!(rel(c.speed, 27.3) < 1e-9);
    assert_eq!(c.eigenvalue[1], 0.0);
    assert!(c.eigenvalue[0].abs() < 1e-9, "{:?}", c.eigenvalue);
    assert_eq!(serde_json::to_value(&c).unwrap()["kind"], "divergent");
}

/// Unstable exactly on (V1, V2): a destabilising and a restabilising crossing.
#[test]
fn window_has_destabilising_and_restabilising_crossings() {
    let found = critical_speeds(
        &window(),
        &[20.0, 60.0, 0.01, 1.3, 0.0],
        &CriticalSettings::default(),
    )
    .unwrap();
    assert!(found.stable_at_min && found.stable_at_max);
    assert_eq!(found.crossings.len(), 2, "{:?}", found.crossings);
    let (a, b) = (&found.crossings[0], &found.crossings[1]);
    assert!(rel(a.speed, 20.0) < 1e-9 && a.direction == Direction::Destabilising);
    assert!(rel(b.speed, 60.0) < 1e-9 && b.direction == Direction::Restabilising);
    assert!(a.kind == CrossingKind::Oscillatory && b.kind == CrossingKind::Oscillatory);
    assert_eq!(found.first().unwrap(), a);
    assert!(found.first_of(CrossingKind::Divergent).is_none());
    assert_eq!(
        serde_json::to_value(b).unwrap()["direction"],
        "restabilising"
    );
}

/// Two real roots merge into a pair at V = 10 (c = 2√k) and the pair crosses at V = c0/d = 30
/// with frequency √k / 2π: the merge is not a crossing, the Hopf point is.
#[test]
fn merging_real_pair_then_hopf() {
    let (k, c0, d) = (4.0, 6.0, 0.2);
    let found =
        critical_speeds(&collision(), &[k, c0, d, 0.0], &CriticalSettings::default()).unwrap();
    assert_eq!(found.crossings.len(), 1, "{:?}", found.crossings);
    let c = &found.crossings[0];
    assert!(rel(c.speed, c0 / d) < 1e-9);
    assert_eq!(c.kind, CrossingKind::Oscillatory);
    assert!(rel(c.frequency_hz, k.sqrt() / TAU) < 1e-9);
}

/// Two unstable real roots merge into an unstable pair at V = 20 (a jump of the part margins,
/// not a crossing: dropped), and the pair restabilises at V = 40 (a crossing).
#[test]
fn merge_of_unstable_roots_is_not_a_crossing() {
    // s² + c s + k, c = c0 − dV = −8 + 0.2 V.
    let found = critical_speeds(
        &collision(),
        &[4.0, -8.0, -0.2, 0.0],
        &CriticalSettings::default(),
    )
    .unwrap();
    assert!(!found.stable_at_min && found.stable_at_max);
    assert_eq!(found.crossings.len(), 1, "{found:?}");
    let c = &found.crossings[0];
    assert!(rel(c.speed, 40.0) < 1e-9);
    assert_eq!(
        (c.kind, c.direction),
        (CrossingKind::Oscillatory, Direction::Restabilising)
    );
    assert_eq!(found.oscillatory, found.crossings);
    assert!(found.divergent.is_empty(), "{:?}", found.divergent);
}

/// Rigid-body states (a yaw angle and a lateral position: a defective double zero eigenvalue
/// at every speed) neither hide nor fake a crossing.
#[test]
fn rigid_body_zeros_are_neutral() {
    let found = critical_speeds(&rigid(), &[31.7, 2.0, 0.0], &CriticalSettings::default()).unwrap();
    assert!(found.stable_at_min);
    assert_eq!(found.crossings.len(), 1, "{found:?}");
    assert!(rel(found.crossings[0].speed, 31.7) < 1e-9);
    assert!(found.divergent.is_empty());
}

/// The hand-written Pacejka model loses stability by snaking; at the reported speed V* the
/// Hurwitz determinant H_3 (computed from the characteristic polynomial, not from the
/// eigenvalues the search uses) changes sign within V*·(1 ± 1e-9).
#[test]
fn pacejka_refinement_brackets_the_h3_root() {
    let model = pacejka();
    let p = pacejka_params();
    let c = critical_speed(&model, &p)
        .unwrap()
        .expect("the default caravan snakes");
    assert_eq!(c.kind, CrossingKind::Oscillatory);
    let h3 = |v: f64| {
        let a = characteristic_polynomial(&jacobian(&model, &p, v).unwrap()).unwrap();
        hurwitz_determinants(&a).unwrap()[2]
    };
    let (lo, hi) = (h3(c.speed * (1.0 - 1e-9)), h3(c.speed * (1.0 + 1e-9)));
    assert!(
        lo > 0.0 && hi < 0.0,
        "H3 {lo:e} .. {hi:e} around {}",
        c.speed
    );
}

/// With more caravan mass forward of the axle reversed (f > g: tail load), Pacejka's model
/// has no divergence; with nose load (f < g) and a weak caravan tyre it diverges, and det J
/// changes sign within 1e-9 of the reported speed.
#[test]
fn pacejka_divergence_brackets_det_j() {
    let model = pacejka();
    let mut p = pacejka_params();
    p[11] = 5000.0; // C3 small.
    p[9] = 0.5; // f < g = 2: nose load.
    let settings = CriticalSettings {
        speed_max: 200.0,
        samples: 400,
        ..Default::default()
    };
    let found = critical_speeds(&model, &p, &settings).unwrap();
    let d = found
        .first_of(CrossingKind::Divergent)
        .expect("a divergence with nose load");
    let det = |v: f64| jacobian(&model, &p, v).unwrap().determinant();
    let (lo, hi) = (det(d.speed * (1.0 - 1e-9)), det(d.speed * (1.0 + 1e-9)));
    assert!(lo * hi < 0.0, "det J {lo:e} .. {hi:e} around {}", d.speed);
}

#[test]
fn stable_model_has_no_critical_speed() {
    // Vc above the range: stable throughout.
    assert_eq!(critical_speed(&hopf(), &[150.0, 1.0, 0.0]).unwrap(), None);
    // Unstable throughout: no destabilising crossing either.
    let found = critical_speeds(&hopf(), &[0.5, 1.0, 0.0], &CriticalSettings::default()).unwrap();
    assert!(!found.stable_at_min && found.crossings.is_empty());
}

#[test]
fn bad_input_is_a_typed_error() {
    let s = CriticalSettings::default();
    assert!(matches!(
        critical_speed(&no_speed(), &[1.0, 1.0, 1.0]),
        Err(LinearError::Core(CoreError::NoSpeed { model: "NoSpeed" }))
    ));
    assert!(matches!(
        critical_speed(&hopf(), &[1.0, 1.0]),
        Err(LinearError::Core(CoreError::ParamCount {
            expected: 3,
            got: 2,
            ..
        }))
    ));
    assert!(matches!(
        critical_speed(&hopf(), &[f64::NAN, 1.0, 0.0]),
        Err(LinearError::Core(CoreError::NonFiniteParam {
            param: "Vc",
            ..
        }))
    ));
    // omega <= 0 violates the model's `require`.
    match critical_speed(&hopf(), &[30.0, -1.0, 0.0]) {
        Err(LinearError::Core(CoreError::Invalid { source, .. })) => {
            assert_eq!(source.param, "omega")
        }
        other => panic!("{other:?}"),
    }
    // f(0, 0) = (0.1, 0.1): not an equilibrium.
    match critical_speed(&hopf_offset(0.1), &[30.0, 1.0, 0.0]) {
        Err(LinearError::Core(CoreError::NotEquilibrium { residual, .. })) => {
            assert_eq!(residual, 0.1)
        }
        other => panic!("{other:?}"),
    }
    // A tiny offset within the tolerance is accepted.
    assert!(
        critical_speed(&hopf_offset(1e-12), &[30.0, 1.0, 0.0])
            .unwrap()
            .is_some()
    );
    // Zero speed makes the tyre-like Jacobian infinite: an error naming the entry, not NaN.
    let at0 = CriticalSettings {
        speed_min: 0.0,
        ..s.clone()
    };
    match critical_speeds(&tyre(), &[1.0, 1.0, 0.0], &at0) {
        Err(LinearError::Core(CoreError::NonFinite {
            what: "Jacobian",
            speed,
            entry,
            ..
        })) => {
            assert_eq!(speed, 0.0);
            assert_eq!(entry, "∂f(x)/∂x");
        }
        other => panic!("{other:?}"),
    }
    for bad in [
        CriticalSettings {
            speed_min: 50.0,
            speed_max: 10.0,
            ..s.clone()
        },
        CriticalSettings {
            speed_max: f64::INFINITY,
            ..s.clone()
        },
        CriticalSettings {
            samples: 1,
            ..s.clone()
        },
    ] {
        assert!(matches!(
            critical_speeds(&hopf(), &[30.0, 1.0, 0.0], &bad),
            Err(LinearError::InvalidRange { .. })
        ));
    }
    for bad in [
        CriticalSettings {
            rel_tol: 0.0,
            ..s.clone()
        },
        CriticalSettings {
            max_iter: 0,
            ..s.clone()
        },
        CriticalSettings {
            neutral_tol: -1.0,
            ..s.clone()
        },
    ] {
        assert!(matches!(
            critical_speeds(&hopf(), &[30.0, 1.0, 0.0], &bad),
            Err(LinearError::Core(CoreError::InvalidSetting { .. }))
        ));
    }
    // Every error prints as one line naming the input.
    let e = critical_speed(&no_speed(), &[1.0, 1.0, 1.0])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("NoSpeed") && e.contains("speed") && !e.contains('\n'),
        "{e}"
    );
}
