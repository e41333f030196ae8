//! The linear analysis on the shipped, generated models: ESTM (models/estm.toml) and Pacejka's
//! car–caravan model (models/pacejka_stm*.toml). Checks by identities and independent
//! computations (J v = λ v, Hurwitz determinants bracketing the refined speeds, the hand-written
//! Pacejka transcription), and the qualitative claims of the sources (docs/models.md §3, §4).

mod linear_common;

use ctc::linear::{
    Axis, CriticalSettings, CrossingKind, Direction, characteristic_polynomial, critical_speed,
    critical_speed_sweep, critical_speeds, eigen_sweep, hurwitz, hurwitz_determinants, jacobian,
    linspace, modal_analysis, stability_map,
};
use ctc_models::estm::Estm;
use ctc_models::pacejka_stm::PacejkaStm;
use ctc_runtime::Model;
use linear_common::{eigen_residual, pacejka};

/// `models/<file>`, in the model's parameter order.
fn load(model: &dyn Model, file: &str) -> Vec<f64> {
    let pairs = ctc_test_support::param_pairs(ctc_test_support::models_dir().join(file));
    ctc_test_support::in_order(&pairs, model.info().params.iter().map(|p| p.name))
}

fn set(model: &dyn Model, p: &[f64], name: &str, value: f64) -> Vec<f64> {
    let mut q = p.to_vec();
    q[model.info().param_index(name).unwrap()] = value;
    q
}

/// The paper's linear critical speed is 113.2 km/h (Fig. 3), and the parameter file calibrates
/// the trailer tyres to it; the search finds it as a yaw (snaking) Hopf point, and the Hurwitz
/// determinant H_7 of the characteristic polynomial changes sign within 1e-9 of it.
#[test]
fn estm_critical_speed_is_the_papers() {
    let p = load(&Estm, "estm.toml");
    let c = critical_speed(&Estm, &p).unwrap().expect("the ESTM snakes");
    assert!(
        (c.speed_kmh - 113.2).abs() < 0.05,
        "vcrit = {} km/h",
        c.speed_kmh
    );
    assert_eq!(c.kind, CrossingKind::Oscillatory);
    assert_eq!(c.direction, Direction::Destabilising);
    assert_eq!(c.label, "yaw");
    assert!(c.frequency_hz > 0.0);
    let h7 = |v: f64| {
        let a = characteristic_polynomial(&jacobian(&Estm, &p, v).unwrap()).unwrap();
        hurwitz_determinants(&a).unwrap()[6]
    };
    let (lo, hi) = (h7(c.speed * (1.0 - 1e-9)), h7(c.speed * (1.0 + 1e-9)));
    assert!(lo > 0.0 && hi < 0.0, "H7 {lo:e} .. {hi:e}");
    // Only one crossing in 1–100 m/s, no divergence.
    let all = critical_speeds(&Estm, &p, &CriticalSettings::default()).unwrap();
    assert_eq!(all.crossings.len(), 1);
    assert!(all.divergent.is_empty());
}

/// docs/models.md §3: four pairs in the ESTM, two yaw (snaking) modes and two roll modes; the
/// returned eigenpairs satisfy J v = λ v; Routh–Hurwitz agrees with the eigenvalues.
#[test]
fn estm_modes_are_two_yaw_and_two_roll_pairs() {
    let p = load(&Estm, "estm.toml");
    for v in [20.0, 30.0, 40.0, 50.0, 60.0] {
        let j = jacobian(&Estm, &p, v).unwrap();
        let m = modal_analysis(&Estm, &p, v).unwrap();
        let pairs: Vec<&str> = m
            .modes
            .iter()
            .filter(|x| x.summary.im > 0.0)
            .map(|x| x.summary.label.as_ref())
            .collect();
        assert_eq!(pairs.len(), 4, "v = {v}: {pairs:?}");
        assert_eq!(
            pairs.iter().filter(|l| **l == "yaw").count(),
            2,
            "v = {v}: {pairs:?}"
        );
        assert_eq!(
            pairs.iter().filter(|l| **l == "roll").count(),
            2,
            "v = {v}: {pairs:?}"
        );
        for mode in &m.modes {
            let l = ctc::linear::Complex::new(mode.summary.re, mode.summary.im);
            let vec: Vec<_> = mode
                .vector
                .iter()
                .map(|c| ctc::linear::Complex::new(c[0], c[1]))
                .collect();
            assert!(eigen_residual(&j, l, &vec) < 1e-14, "v = {v}, λ = {l}");
        }
        let r = hurwitz(&j).unwrap();
        assert!(r.agree, "v = {v}: {r:?}");
        assert_eq!(r.eigen_stable, v < 31.0);
    }
}

/// Across 20–61 m/s (all eight eigenvalues complex) every tracked mode keeps its label and
/// moves continuously, and the mode that goes unstable is a yaw mode.
#[test]
fn estm_tracking_is_continuous() {
    let p = load(&Estm, "estm.toml");
    let speeds = linspace(20.0, 61.0, 821, "speeds").unwrap();
    let pts = eigen_sweep(&Estm, &p, &speeds).unwrap();
    let first = &pts[0];
    assert_eq!(first.modes.len(), 4);
    for w in pts.windows(2) {
        for (a, b) in w[0].modes.iter().zip(&w[1].modes) {
            assert_eq!(a.id, b.id);
            assert_eq!(a.label, b.label, "mode {} at {} m/s", a.id, w[1].speed);
            let step = ((a.re - b.re).powi(2) + (a.im - b.im).powi(2)).sqrt();
            assert!(
                step < 0.05,
                "mode {} jumps by {step} at {} m/s",
                a.id,
                w[1].speed
            );
        }
    }
    let last = pts.last().unwrap();
    let unstable: Vec<_> = last.modes.iter().filter(|m| m.re > 0.0).collect();
    assert_eq!(unstable.len(), 1);
    assert_eq!(unstable[0].label, "yaw");
}

/// Paper Fig. 4: the critical speed rises steeply with the drawbar length lh2.
#[test]
fn estm_critical_speed_rises_with_lh2() {
    let p = load(&Estm, "estm.toml");
    let values = [3.0, 4.0, 5.073, 6.0, 7.0];
    let sweep = critical_speed_sweep(&Estm, &p, "lh2", &values).unwrap();
    let v: Vec<f64> = sweep
        .points
        .iter()
        .map(|q| q.critical.as_ref().unwrap().speed)
        .collect();
    assert!(v.windows(2).all(|w| w[1] > w[0] * 1.1), "{v:?}");
    assert!((sweep.points[2].critical.as_ref().unwrap().speed_kmh - 113.2).abs() < 0.05);
}

/// The generated Pacejka model and the hand-written transcription of (1.113)–(1.116) give the
/// same crossings for every shipped parameter set.
#[test]
fn generated_pacejka_matches_the_hand_transcription() {
    let hand = pacejka();
    let settings = CriticalSettings {
        speed_min: 0.5,
        speed_max: 60.0,
        samples: 200,
        ..Default::default()
    };
    for file in [
        "pacejka_stm.toml",
        "pacejka_stm_f17_mc1200.toml",
        "pacejka_stm_f20_mc1200.toml",
        "pacejka_stm_f17_mc1600.toml",
    ] {
        let p = load(&PacejkaStm, file);
        let a = critical_speeds(&PacejkaStm, &p, &settings).unwrap();
        let b = critical_speeds(&hand, &p, &settings).unwrap();
        for (x, y) in [
            (&a.crossings, &b.crossings),
            (&a.oscillatory, &b.oscillatory),
            (&a.divergent, &b.divergent),
        ] {
            assert_eq!(x.len(), y.len(), "{file}");
            for (c, d) in x.iter().zip(y) {
                assert!(
                    (c.speed - d.speed).abs() < 1e-9 * d.speed,
                    "{file}: {} vs {}",
                    c.speed,
                    d.speed
                );
                assert_eq!((c.kind, c.direction), (d.kind, d.direction));
            }
        }
    }
}

/// Pacejka Fig. 1.30 (docs/models.md §4) on the generated model with the shipped parameter files:
/// a lower C3 lowers the oscillatory critical speed, a smaller f raises it, a heavier caravan
/// lowers it, a longer drawbar g raises it; the divergent boundary does not depend on C3
/// (vertical in the C3–V map) and appears only with nose load (f < g).
#[test]
fn pacejka_fig_1_30_trends() {
    let m = &PacejkaStm;
    let settings = CriticalSettings {
        speed_min: 0.5,
        speed_max: 50.0,
        samples: 200,
        ..Default::default()
    };
    let osc = |p: &[f64]| {
        critical_speeds(m, p, &settings)
            .unwrap()
            .first_of(CrossingKind::Oscillatory)
            .map_or(f64::INFINITY, |c| c.speed)
    };
    let div = |p: &[f64]| {
        critical_speeds(m, p, &settings)
            .unwrap()
            .first_of(CrossingKind::Divergent)
            .map(|c| c.speed)
    };
    let f17 = load(m, "pacejka_stm_f17_mc1200.toml");
    let f20 = load(m, "pacejka_stm_f20_mc1200.toml");
    let heavy = load(m, "pacejka_stm_f17_mc1600.toml");
    let v0 = osc(&f17);
    assert!(v0.is_finite());
    for c3 in [20_000.0, 40_000.0] {
        assert!(
            osc(&set(m, &f17, "C3", c3)) < v0,
            "lower C3 = {c3} lowers it"
        );
    }
    assert!(
        osc(&f20) < v0,
        "a larger f (2.0 vs 1.7) lowers it, i.e. a smaller f raises it"
    );
    assert!(osc(&heavy) < v0, "a heavier caravan lowers it");
    assert!(osc(&set(m, &f17, "g", 2.5)) > v0, "a longer g raises it");

    // Nose load (f = 1.7 < g = 2): a divergence, at the same speed for every C3.
    let d = div(&f17).expect("nose load diverges");
    for c3 in [10_000.0, 30_000.0, 100_000.0] {
        let dc = div(&set(m, &f17, "C3", c3)).unwrap();
        assert!((dc - d).abs() < 1e-9 * d, "C3 = {c3}: {dc} vs {d}");
    }
    // No nose load (f = g, and f > g): no divergence.
    assert!(div(&f20).is_none());
    assert!(div(&set(m, &f17, "f", 2.3)).is_none());

    // The C3–V map: a_4 = det(−J) < 0 exactly beyond the C3-independent line, and there the
    // map is divergent (a_4 < 0 means an odd number of positive real roots). Short of the line
    // a weak caravan tyre can still show divergent cells, where the snaking pair has split into
    // two unstable real roots. The oscillatory boundary moves to higher speed with C3.
    let x = Axis::linspace("V", 1.0, 50.0, 50).unwrap();
    let y = Axis::linspace("C3", 5_000.0, 100_000.0, 20).unwrap();
    let map = stability_map(m, &f17, &x, &y).unwrap();
    let mut first_osc = Vec::new();
    for (iy, row) in map.regions.iter().enumerate() {
        let p = set(m, &f17, "C3", y.values[iy]);
        for (ix, r) in row.iter().enumerate() {
            let v = x.values[ix];
            let a = hurwitz(&jacobian(m, &p, v).unwrap()).unwrap().coefficients;
            assert_eq!(a[4] < 0.0, v > d, "C3 = {}, V = {v}", y.values[iy]);
            if v > d {
                assert!(r.is_divergent(), "C3 = {}, V = {v}", y.values[iy]);
            }
        }
        first_osc.push(
            row.iter()
                .position(|r| r.is_oscillatory())
                .unwrap_or(usize::MAX),
        );
    }
    assert!(first_osc.windows(2).all(|w| w[1] >= w[0]), "{first_osc:?}");
    assert!(first_osc[19] > first_osc[0], "{first_osc:?}");
}
