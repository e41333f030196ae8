//! Issue 14's sensitivities against independent numbers: the critical speed's `dV_c/dp` against
//! central differences of the critical-speed search, every eigenvalue's `dλ/dp` against
//! differences of the eigenvalues at a fixed speed, and the elasticities of the README's Fig. 4
//! discussion (lh2, m2) against the slope of a critical-speed sweep.

use ctc::linear::{
    self, CriticalSettings, Crossing, REASON_ABSENT, REASON_SPEED, critical_sensitivities,
    eigenvalue_sensitivities,
};
use ctc::registry::Registry;
use ctc_runtime::Model;

/// The shipped model `name` and its parameter file's values.
fn shipped(name: &str) -> (&'static dyn Model, Vec<f64>) {
    let registry = Registry::shipped();
    let entry = registry.get(name).expect("shipped model");
    let params = entry.params(None, &[]).expect("default parameters");
    let model = ctc_models::by_name(name).expect("generated model");
    (model, params.values().to_vec())
}

/// The scale of parameter `k` for a difference step: its magnitude, or for a parameter that is
/// 0 (a product of inertia, a roll-steer coefficient) the smallest non-zero magnitude among the
/// parameters of the same unit (the `[unit]` of the doc comments), else 1.
fn step_scale(model: &dyn Model, p: &[f64], k: usize) -> f64 {
    if p[k] != 0.0 {
        return p[k].abs();
    }
    let info = model.info();
    let unit = ctc::render::unit(model, info.params[k].name);
    info.params
        .iter()
        .zip(p)
        .filter(|(q, v)| **v != 0.0 && ctc::render::unit(model, q.name) == unit)
        .map(|(_, v)| v.abs())
        .fold(f64::INFINITY, f64::min)
        .min(f64::MAX)
        .max(if unit.is_some() { 0.0 } else { 1.0 })
        .clamp(f64::MIN_POSITIVE, f64::MAX)
}

/// The derivative of `f` at `x0` by differences with step `h`: central, or, where `x0 + h` or
/// `x0 − h` is outside the admissible region (`f` gives `None`, a parameter at the bound of a
/// `require`), the one-sided second-order formula `(−3 f(x0) + 4 f(x0 ± h) − f(x0 ± 2h)) / ±2h`
/// into the region.
fn difference<T>(f: impl Fn(f64) -> Option<T>, h: f64) -> T
where
    T: std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>
        + std::ops::Add<Output = T>
        + Copy,
{
    match (f(h), f(-h)) {
        (Some(a), Some(b)) => (a - b) * (0.5 / h),
        (a, b) => {
            let s = if a.is_some() { 1.0 } else { -1.0 };
            let (f1, f2) = (
                a.or(b).expect("one side admissible"),
                f(2.0 * s * h).expect("2h admissible"),
            );
            let f0 = f(0.0).expect("the base point");
            (f0 * -3.0 + f1 * 4.0 - f2) * (0.5 / (s * h))
        }
    }
}

/// The critical-speed search of the sensitivity tests: the default range, refined to 1e-14
/// relative so that differences with a relative step of 1e-5 resolve the derivative.
fn settings() -> CriticalSettings {
    CriticalSettings {
        rel_tol: 1e-14,
        ..CriticalSettings::default()
    }
}

fn critical(model: &dyn Model, p: &[f64]) -> Crossing {
    try_critical(model, p).expect("admissible parameters")
}

/// The critical crossing, `None` where the parameters violate a `require`.
fn try_critical(model: &dyn Model, p: &[f64]) -> Option<Crossing> {
    if model.validate(p).is_err() {
        return None;
    }
    Some(
        linear::critical_speeds(model, p, &settings())
            .expect("critical speeds")
            .first()
            .cloned()
            .expect("a critical speed"),
    )
}

/// Every parameter's `dV_c/dp` against `(V_c(p + h) − V_c(p − h)) / 2h`, `h = 1e-5 |p|` (see
/// [`step_scale`] and, at the bound of a `require`, [`difference`]), to
/// 1e-5 relative (for a derivative that is nearly zero, relative to 1e-3 of the elasticity
/// scale `V_c / |p|`); the parameters that do not enter the linearisation move `V_c` by no more
/// than that.
fn check_against_differences(name: &str) {
    let (model, p0) = shipped(name);
    let info = model.info();
    let c0 = critical(model, &p0);
    let sens = critical_sensitivities(model, &p0, &c0).expect("sensitivities");
    let mut checked = 0;
    for (k, s) in sens.iter().enumerate() {
        assert_eq!(s.name, info.params[k].name);
        if s.reason.as_deref() == Some(REASON_SPEED) {
            assert_eq!(Some(k), info.speed_index());
            continue;
        }
        let pscale = step_scale(model, &p0, k);
        let h = 1e-5 * pscale;
        let fd = difference(
            |dx| {
                let mut p = p0.clone();
                p[k] += dx;
                try_critical(model, &p).map(|c| c.speed)
            },
            h,
        );
        // The floor: 1e-3 of the elasticity scale V_c / |p|, above the differences' rounding
        // noise (the search is refined to 1e-14 relative, so noise ≈ 1e-14 V_c / h).
        let scale = fd.abs().max(1e-3 * c0.speed / pscale);
        match s.dvcrit_dp {
            None => {
                assert_eq!(
                    s.reason.as_deref(),
                    Some(REASON_ABSENT),
                    "{name}.{}",
                    s.name
                );
                assert!(
                    fd.abs() <= 1e-5 * scale,
                    "{name}.{}: not in the linearisation, yet moves V_c by {fd} per unit",
                    s.name
                );
            }
            Some(d) => {
                assert!(
                    (d - fd).abs() <= 1e-5 * scale,
                    "{name}.{}: dVc/dp = {d}, central differences {fd}",
                    s.name
                );
                let e = s.elasticity.expect("elasticity with the derivative");
                assert!((e - d * p0[k] / c0.speed).abs() <= 1e-15 * e.abs().max(1.0));
                checked += 1;
            }
        }
    }
    assert!(checked >= 5, "{name}: only {checked} parameters move V_c");
    eprintln!("{name}: {checked} sensitivities agree with central differences");
}

#[test]
fn critical_speed_sensitivities_equal_central_differences_pacejka_stm() {
    // Guards dV_c/dp of every parameter of Pacejka's caravan model (issue 14).
    check_against_differences("pacejka_stm");
}

#[test]
fn critical_speed_sensitivities_equal_central_differences_estm() {
    // Guards dV_c/dp of every parameter of the ESTM (issue 14).
    check_against_differences("estm");
}

/// The eigenvalues of `J(speed)` at `p`.
fn eigenvalues(model: &dyn Model, p: &[f64], speed: f64) -> Vec<linear::Complex<f64>> {
    linear::eigenvalues(&linear::jacobian(model, p, speed).expect("J")).expect("eigenvalues")
}

/// Every eigenvalue's `dλ/dp_k` (the speed included) against central differences of the
/// eigenvalues (relative step 1e-6, [`step_scale`]; one-sided at a bound, [`difference`];
/// matched by nearest value), to 1e-6 relative to the largest `|dλ/dp_k|` over the modes, plus
/// the rounding noise of the differences.
fn check_eigen_derivatives(name: &str, speed: f64) {
    let (model, p0) = shipped(name);
    let info = model.info();
    let speed_index = info.speed_index().expect("speed");
    let sens = eigenvalue_sensitivities(model, &p0, speed).expect("eigenvalue sensitivities");
    assert_eq!(sens.len(), info.n());
    for k in 0..info.np() {
        let h = 1e-6
            * if k == speed_index {
                speed
            } else {
                step_scale(model, &p0, k)
            };
        let at = |dv: f64| {
            let mut p = p0.clone();
            let mut v = speed;
            if k == speed_index {
                v += dv;
            } else {
                p[k] += dv;
            }
            p[speed_index] = v;
            model.validate(&p).ok().map(|()| eigenvalues(model, &p, v))
        };
        let rho = sens
            .iter()
            .map(|s| s.eigenvalue[0].hypot(s.eigenvalue[1]))
            .fold(0.0, f64::max);
        let scale = sens
            .iter()
            .map(|s| s.derivatives[k][0].hypot(s.derivatives[k][1]))
            .fold(0.0, f64::max);
        for s in &sens {
            let l = linear::Complex::new(s.eigenvalue[0], s.eigenvalue[1]);
            let near = |set: &[linear::Complex<f64>]| {
                *set.iter()
                    .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
                    .expect("eigenvalues")
            };
            let fd = difference(|dx| at(dx).map(|set| near(&set)), h);
            let d = linear::Complex::new(s.derivatives[k][0], s.derivatives[k][1]);
            // Plus the differences' rounding noise: eigenvalues carry about 1e-14 ρ of error
            // (ρ the spectral radius), so their difference quotient 1e-14 ρ / h.
            assert!(
                (d - fd).norm() <= 1e-6 * scale.max(fd.norm()) + 1e-14 * rho / h,
                "{name} at {speed} m/s, λ = {l}: dλ/d{} = {d}, differences {fd}",
                info.params[k].name
            );
        }
    }
}

#[test]
fn eigenvalue_sensitivities_equal_differences_of_the_eigenvalues() {
    // Guards dλ/dp of every mode for every parameter, the speed included (issue 14), at a
    // speed below and one above each model's critical speed.
    check_eigen_derivatives("estm", 20.0);
    check_eigen_derivatives("estm", 40.0);
    check_eigen_derivatives("pacejka_stm", 10.0);
    check_eigen_derivatives("pacejka_stm", 25.0);
}

#[test]
fn elasticities_of_lh2_and_m2_agree_with_the_sweep_slope() {
    // Guards the README's Fig. 4 reading: the elasticities of lh2 and m2 are the slopes of the
    // critical speed against each (the sweep ctc sweep runs, here over ±0.1 % of the value, 3
    // points), made dimensionless; to 1e-4 relative (the sweep's central slope is second-order
    // accurate in the 0.1 % step).
    let (model, p0) = shipped("estm");
    let info = model.info();
    let c0 = critical(model, &p0);
    let sens = critical_sensitivities(model, &p0, &c0).expect("sensitivities");
    for name in ["lh2", "m2"] {
        let k = info.param_index(name).expect("parameter");
        let v = p0[k];
        let values = [v * 0.999, v, v * 1.001];
        let sweep = linear::critical_speed_sweep_with(
            model,
            &p0,
            name,
            &values,
            &settings(),
            linear::Progress::Silent,
        )
        .expect("sweep");
        let vc: Vec<f64> = sweep
            .points
            .iter()
            .map(|pt| pt.critical.as_ref().expect("critical").speed)
            .collect();
        let slope = (vc[2] - vc[0]) / (values[2] - values[0]);
        let e_sweep = slope * v / vc[1];
        let e = sens[k].elasticity.expect("elasticity");
        assert!(
            (e - e_sweep).abs() <= 1e-4 * e.abs(),
            "{name}: elasticity {e}, sweep slope gives {e_sweep}"
        );
        eprintln!("estm {name}: elasticity {e:.5} (sweep {e_sweep:.5})");
    }
    // The README's sign: the critical speed rises with lh2 and falls with m2.
    let e = |n: &str| sens[info.param_index(n).unwrap()].elasticity.unwrap();
    assert!(e("lh2") > 0.0 && e("m2") < 0.0);
}
