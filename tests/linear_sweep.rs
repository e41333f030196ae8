//! Parameter sweeps and stability maps on hand-written models with known boundaries, the
//! Pacejka Fig. 1.30 trends on the hand-written car–caravan model, progress reporting, and the
//! typed errors.

mod linear_common;

use ctc::core::CoreError;
use std::sync::atomic::{AtomicUsize, Ordering};

use ctc::linear::{
    Axis, CriticalSettings, CrossingKind, LinearError, MapSettings, Progress, Region,
    critical_speed_sweep, critical_speed_sweep_with, stability_map, stability_map_with,
};
use linear_common::*;

/// Sweeping Vc of the Hopf model: the critical speed is the swept value.
#[test]
fn sweep_over_vc_returns_vc() {
    let values = [5.0, 12.5, 33.3, 71.0, 98.0];
    let sweep = critical_speed_sweep(&hopf(), &[0.0, 1.0, 0.0], "Vc", &values).unwrap();
    assert_eq!(sweep.param, "Vc");
    assert_eq!(sweep.points.len(), values.len());
    for (pt, v) in sweep.points.iter().zip(values) {
        assert_eq!(pt.value, v);
        let c = pt.critical.as_ref().unwrap();
        assert!((c.speed - v).abs() < 1e-9 * v);
        assert_eq!(pt.oscillatory.as_ref(), Some(c));
        assert!(pt.divergent.is_none());
        assert!(pt.stable_at_min);
    }
    assert!(
        serde_json::to_string(&sweep)
            .unwrap()
            .contains("\"oscillatory\"")
    );
}

#[test]
fn sweep_reports_progress_once_per_value() {
    let calls = AtomicUsize::new(0);
    let last = AtomicUsize::new(0);
    let cb = |done: usize, total: usize| {
        assert_eq!(total, 7);
        calls.fetch_add(1, Ordering::Relaxed);
        last.fetch_max(done, Ordering::Relaxed);
    };
    let values: Vec<f64> = (1..=7).map(|k| 10.0 * k as f64).collect();
    critical_speed_sweep_with(
        &hopf(),
        &[0.0, 1.0, 0.0],
        "Vc",
        &values,
        &CriticalSettings::default(),
        Progress::Callback(&cb),
    )
    .unwrap();
    assert_eq!(calls.load(Ordering::Relaxed), 7);
    assert_eq!(last.load(Ordering::Relaxed), 7);
    // A bar on a non-terminal stderr (as under the test harness) is hidden and harmless.
    critical_speed_sweep_with(
        &hopf(),
        &[0.0, 1.0, 0.0],
        "Vc",
        &values,
        &CriticalSettings::default(),
        Progress::Bar,
    )
    .unwrap();
}

#[test]
fn sweep_errors() {
    let p = [30.0, 1.0, 0.0];
    assert!(matches!(
        critical_speed_sweep(&hopf(), &p, "V", &[1.0]),
        Err(LinearError::BadAxis { .. })
    ));
    assert!(matches!(
        critical_speed_sweep(&hopf(), &p, "nope", &[1.0]),
        Err(LinearError::Core(CoreError::UnknownParam { .. }))
    ));
    assert!(matches!(
        critical_speed_sweep(&hopf(), &p, "Vc", &[]),
        Err(LinearError::InvalidRange { .. })
    ));
    assert!(matches!(
        critical_speed_sweep(&hopf(), &p, "omega", &[1.0, -1.0]),
        Err(LinearError::Core(CoreError::Invalid { .. }))
    ));
    assert!(matches!(
        critical_speed_sweep(&hopf(), &p, "Vc", &[1.0, f64::NAN]),
        Err(LinearError::Core(CoreError::NonFiniteParam {
            param: "Vc",
            ..
        }))
    ));
}

/// The map of the `Both` model (Hopf at V = Vc, divergence at V = Vd) over V × Vc: every cell
/// is classified by the two inequalities, and max_real is the largest eigenvalue real part.
#[test]
fn map_regions_follow_the_analytic_boundaries() {
    let vd = 40.0;
    let x = Axis::linspace("V", 1.0, 80.0, 41).unwrap();
    let y = Axis::linspace("Vc", 2.5, 77.5, 31).unwrap();
    let map = stability_map(&both(), &[0.0, vd, 1.5, 0.0], &x, &y).unwrap();
    assert_eq!(map.regions.len(), 31);
    let mut seen = std::collections::HashSet::new();
    for (iy, &vc) in y.values.iter().enumerate() {
        assert_eq!(map.regions[iy].len(), 41);
        for (ix, &v) in x.values.iter().enumerate() {
            let want = match (v >= vc, v >= vd) {
                (false, false) => Region::Stable,
                (true, false) => Region::Oscillatory,
                (false, true) => Region::Divergent,
                (true, true) => Region::OscillatoryDivergent,
            };
            assert_eq!(map.regions[iy][ix], want, "V = {v}, Vc = {vc}");
            seen.insert(want);
            assert!((map.max_real[iy][ix] - (v - vc).max(v - vd)).abs() < 1e-12);
        }
    }
    assert_eq!(seen.len(), 4);
    let json = serde_json::to_value(&map).unwrap();
    assert_eq!(json["regions"][0][0], "stable");
    assert_eq!(json["regions"][30][40], "oscillatory_divergent");
}

/// Either axis may be the speed; with neither, the speed comes from the parameters.
#[test]
fn map_axes_in_any_role() {
    let p = [30.0, 40.0, 1.5, 35.0];
    let vs = Axis::linspace("V", 1.0, 80.0, 9).unwrap();
    let vc = Axis::linspace("Vc", 2.0, 70.0, 7).unwrap();
    let a = stability_map(&both(), &p, &vs, &vc).unwrap();
    let b = stability_map(&both(), &p, &vc, &vs).unwrap();
    for i in 0..7 {
        for k in 0..9 {
            assert_eq!(a.regions[i][k], b.regions[k][i]);
        }
    }
    // Neither axis is V: V = 35 from the parameters.
    let vd = Axis::linspace("Vd", 10.0, 60.0, 6).unwrap();
    let m = stability_map(&both(), &p, &vc, &vd).unwrap();
    for (iy, &d) in vd.values.iter().enumerate() {
        for (ix, &c) in vc.values.iter().enumerate() {
            assert_eq!(m.regions[iy][ix].is_oscillatory(), 35.0 >= c);
            assert_eq!(m.regions[iy][ix].is_divergent(), 35.0 >= d);
        }
    }
}

#[test]
fn map_errors_and_progress() {
    let p = [30.0, 40.0, 1.5, 35.0];
    let v = Axis::linspace("V", 1.0, 80.0, 5).unwrap();
    assert!(matches!(
        stability_map(&both(), &p, &v, &v),
        Err(LinearError::BadAxis { .. })
    ));
    assert!(matches!(
        stability_map(&both(), &p, &v, &Axis::new("zz", vec![1.0])),
        Err(LinearError::Core(CoreError::UnknownParam { .. }))
    ));
    assert!(matches!(
        stability_map(&both(), &p, &v, &Axis::new("Vc", vec![])),
        Err(LinearError::InvalidRange { .. })
    ));
    assert!(matches!(
        Axis::linspace("V", 3.0, 3.0, 5),
        Err(LinearError::InvalidRange { .. })
    ));
    assert!(matches!(
        Axis::linspace("V", 0.0, 3.0, 1),
        Err(LinearError::InvalidRange { .. })
    ));
    // Zero speed on an axis of a tyre model: the non-finite Jacobian is reported.
    let v0 = Axis::linspace("V", 0.0, 10.0, 3).unwrap();
    assert!(matches!(
        stability_map(
            &tyre(),
            &[1.0, 1.0, 1.0],
            &v0,
            &Axis::new("C", vec![1.0, 2.0])
        ),
        Err(LinearError::Core(CoreError::NonFinite { .. }))
    ));
    let rows = AtomicUsize::new(0);
    let cb = |_: usize, total: usize| {
        assert_eq!(total, 4);
        rows.fetch_add(1, Ordering::Relaxed);
    };
    stability_map_with(
        &both(),
        &p,
        &v,
        &Axis::linspace("Vc", 1.0, 9.0, 4).unwrap(),
        &MapSettings::default(),
        Progress::Callback(&cb),
    )
    .unwrap();
    assert_eq!(rows.load(Ordering::Relaxed), 4);
}

/// Pacejka Fig. 1.30 trends on the hand-written car–caravan model (docs/models.md §4): a lower C3
/// lowers the oscillatory critical speed, a smaller f raises it, a heavier caravan lowers it, a
/// longer drawbar g raises it; the divergent boundary does not depend on C3 and exists only
/// with nose load (f < g).
#[test]
fn pacejka_fig_1_30_trends_on_the_hand_model() {
    let model = pacejka();
    let base = pacejka_params();
    let settings = CriticalSettings {
        speed_min: 0.5,
        speed_max: 150.0,
        samples: 300,
        ..Default::default()
    };
    let osc = |p: &[f64]| {
        ctc::linear::critical_speeds(&model, p, &settings)
            .unwrap()
            .first_of(CrossingKind::Oscillatory)
            .map_or(f64::INFINITY, |c| c.speed)
    };
    let with = |k: usize, v: f64| {
        let mut p = base.clone();
        p[k] = v;
        p
    };
    let (ic, mc, f, g, c3) = (7, 6, 9, 10, 11);
    // (No oscillatory boundary in the range counts as an infinite critical speed.)
    let v0 = osc(&base);
    assert!(v0.is_finite());
    assert!(osc(&with(c3, 40000.0)) < v0, "lower C3 lowers it");
    assert!(osc(&with(f, 1.5)) > v0, "smaller f raises it");
    let mut heavy = with(mc, 1600.0);
    heavy[ic] = 2.25 * 1600.0;
    assert!(osc(&heavy) < v0, "heavier caravan lowers it");
    assert!(osc(&with(g, 2.5)) > v0, "longer g raises it");

    // Divergence: with nose load (f < g) beyond some speed, the same speed for every C3
    // (vertical lines in the C3–V plane); none with f ≥ g.
    let div = |p: &[f64]| {
        ctc::linear::critical_speeds(&model, p, &settings)
            .unwrap()
            .first_of(CrossingKind::Divergent)
            .map(|c| c.speed)
    };
    let nose = with(f, 1.0);
    let d1 = div(&{
        let mut p = nose.clone();
        p[c3] = 20000.0;
        p
    });
    let d2 = div(&{
        let mut p = nose.clone();
        p[c3] = 60000.0;
        p
    });
    let d3 = div(&{
        let mut p = nose.clone();
        p[c3] = 100000.0;
        p
    });
    let d1 = d1.expect("nose load diverges");
    for d in [d2, d3].into_iter().flatten() {
        assert!((d - d1).abs() < 1e-9 * d1, "divergence speed {d} vs {d1}");
    }
    let tail = with(f, 2.5);
    assert!(div(&tail).is_none(), "no divergence without nose load");
    // The stability map over (V, C3): beyond the C3-independent line (a_4 = det(−J) < 0, an
    // odd number of positive real roots) every cell is divergent. (Short of it a weak caravan
    // tyre may also give divergent cells, where the snaking pair has split into two unstable
    // real roots; with this nose load it does not happen below the line.)
    let x = Axis::linspace("V", 1.0, 60.0, 60).unwrap();
    let y = Axis::linspace("C3", 5000.0, 100000.0, 20).unwrap();
    let m = stability_map(&model, &nose, &x, &y).unwrap();
    for row in &m.regions {
        for (ix, r) in row.iter().enumerate() {
            if x.values[ix] > d1 {
                assert!(r.is_divergent(), "V = {}", x.values[ix]);
            }
        }
    }
}
