//! The models written from energies (Lagrange's equations derived by the engine) against the
//! shipped models written out by hand: `pacejka_lagrange` has `pacejka_stm`'s eigenvalues
//! plus one zero (the cyclic lateral position's neutral mode), and `trailer_ex14_lagrange`
//! has `trailer_ex14`'s Jacobian; `car_trailer_large_angle` (exact kinematics, saturating
//! axles) linearises to `pacejka_stm` plus one zero; `estm_lagrange` (the ESTM from its
//! energies) linearises to `estm` plus one zero, not to `estm_printed`, and its right-hand
//! side equals `estm`'s wherever the roll angles vanish.
// Parameter names follow the sources (C1, V, ...), as the model structs' fields do.
#![allow(non_snake_case)]

mod common;

use common::{config, stm_params, trailer_params};
use ctc::linear::{Complex, eigenvalues, jacobian};
use ctc_models::car_trailer_large_angle::CarTrailerLargeAngle;
use ctc_models::estm::Estm;
use ctc_models::estm_lagrange::EstmLagrange;
use ctc_models::estm_printed::EstmPrinted;
use ctc_models::pacejka_lagrange::PacejkaLagrange;
use ctc_models::pacejka_stm::PacejkaStm;
use ctc_models::trailer_ex14::TrailerEx14;
use ctc_models::trailer_ex14_lagrange::TrailerEx14Lagrange;
use ctc_runtime::Model;
use proptest::prelude::*;
use verify::models_dir;
use verify::pacejka::StmParams;
use verify::trailer_ex14::TrailerParams;

/// The eigenvalues of `model` at `params` (speed `v`).
fn eig(model: &dyn Model, params: &[f64], v: f64) -> Vec<Complex<f64>> {
    let j = jacobian(model, params, v).expect("finite Jacobian");
    eigenvalues(&j).expect("eigenvalues")
}

/// Checks that `lag` is `stm` plus one zero: the eigenvalue of `lag` nearest 0 is below
/// `tol · ρ` (ρ the spectral radius), and each other one is within `tol · ρ` of a distinct
/// eigenvalue of `stm`. Returns the largest distance found, relative to ρ.
fn check_plus_one_zero(
    lag: &[Complex<f64>],
    stm: &[Complex<f64>],
    tol: f64,
) -> Result<f64, String> {
    let rho = stm.iter().map(|l| l.norm()).fold(1.0f64, f64::max);
    let zero = (0..lag.len())
        .min_by(|&i, &j| lag[i].norm().total_cmp(&lag[j].norm()))
        .ok_or("no eigenvalues")?;
    if lag[zero].norm() > tol * rho {
        return Err(format!(
            "no zero eigenvalue: nearest {} (ρ = {rho})",
            lag[zero]
        ));
    }
    let mut worst = lag[zero].norm() / rho;
    let mut used = vec![false; stm.len()];
    for (i, l) in lag.iter().enumerate() {
        if i == zero {
            continue;
        }
        let k = (0..stm.len())
            .filter(|&k| !used[k])
            .min_by(|&a, &b| (stm[a] - l).norm().total_cmp(&(stm[b] - l).norm()))
            .ok_or("more eigenvalues than pacejka_stm plus one")?;
        used[k] = true;
        let d = (stm[k] - l).norm() / rho;
        if d > tol {
            return Err(format!("{l} vs {}: {d:e} relative", stm[k]));
        }
        worst = worst.max(d);
    }
    Ok(worst)
}

/// Guards issue 11's `pacejka_lagrange`: at 100 speeds from 1 to 60 m/s with the shipped
/// parameters, its five eigenvalues are `pacejka_stm`'s four plus one zero, to 1e-10 of the
/// spectral radius.
#[test]
fn pacejka_lagrange_has_pacejka_stm_eigenvalues_plus_one_zero() {
    let p = StmParams::load(&models_dir().join("pacejka_lagrange.toml")).expect("loads");
    assert_eq!(
        PacejkaLagrange.info().states,
        ["Y_dot", "psi", "psi_dot", "theta", "theta_dot"]
    );
    let mut worst = 0.0f64;
    for k in 0..100 {
        let v = 1.0 + 59.0 * f64::from(k) / 99.0;
        let lag = eig(&PacejkaLagrange, &p.to_vec(), v);
        let stm = eig(&PacejkaStm, &p.to_vec(), v);
        match check_plus_one_zero(&lag, &stm, 1e-10) {
            Ok(w) => worst = worst.max(w),
            Err(e) => panic!("V = {v}: {e}"),
        }
    }
    eprintln!("pacejka_lagrange vs pacejka_stm: largest relative distance {worst:e}");
}

/// The Jacobians of `trailer_ex14_lagrange` and `trailer_ex14` (the same states `y, y_dot,
/// psi, psi_dot` = `y, yd, psi, psid`) at `p`, and the largest entry difference relative to
/// the largest entry.
fn trailer_difference(p: &TrailerParams) -> f64 {
    let a = jacobian(&TrailerEx14Lagrange, &p.to_vec(), p.V).expect("finite");
    let b = jacobian(&TrailerEx14, &p.to_vec(), p.V).expect("finite");
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (a - b).iter().fold(0.0f64, |m, x| m.max(x.abs())) / scale
}

/// Guards issue 11's `trailer_ex14_lagrange`: with the shipped parameters (and with the yaw
/// spring and damper switched on and g ≠ f, so every term of U and D counts) at several speeds,
/// its Jacobian equals `trailer_ex14`'s to 1e-12 of the largest entry.
#[test]
fn trailer_ex14_lagrange_jacobian_equals_trailer_ex14() {
    let base =
        TrailerParams::load(&models_dir().join("trailer_ex14_lagrange.toml")).expect("loads");
    let general = TrailerParams {
        g: 2.6,
        cpsi: 8000.0,
        kpsi: 900.0,
        ..base
    };
    for p in [base, general] {
        for V in [1.0, 5.0, 20.0, 45.0] {
            let d = trailer_difference(&TrailerParams { V, ..p });
            assert!(d <= 1e-12, "V = {V}: {d:e}");
        }
    }
}

/// `car_trailer_large_angle`'s parameters: `p` (pacejka_stm's) with the axles' largest side
/// forces of the shipped file, in the model's order.
fn large_angle_params(p: &StmParams) -> Vec<f64> {
    let file = ctc_test_support::param_pairs(models_dir().join("car_trailer_large_angle.toml"));
    let info = CarTrailerLargeAngle.info();
    info.params
        .iter()
        .map(|q| {
            p.get(q.name)
                .unwrap_or_else(|| ctc_test_support::in_order(&file, [q.name])[0])
        })
        .collect()
}

/// Guards issue 11's `car_trailer_large_angle`: linearised at straight running (100 speeds
/// from 1 to 60 m/s) its eigenvalues are `pacejka_stm`'s plus the zero of the cyclic lateral
/// position, to 1e-10 of the spectral radius, although its kinematics are exact and its mass
/// matrix depends on the angles.
#[test]
fn car_trailer_large_angle_linearises_to_pacejka_stm() {
    let p = StmParams::load(&models_dir().join("pacejka_stm.toml")).expect("loads");
    let q = large_angle_params(&p);
    for k in 0..100 {
        let v = 1.0 + 59.0 * f64::from(k) / 99.0;
        let big = eig(&CarTrailerLargeAngle, &q, v);
        let stm = eig(&PacejkaStm, &p.to_vec(), v);
        if let Err(e) = check_plus_one_zero(&big, &stm, 1e-10) {
            panic!("V = {v}: {e}");
        }
    }
}

proptest! {
    #![proptest_config(config(256, 0x1a9a_0011))]

    /// For random cars and caravans, `pacejka_lagrange` is `pacejka_stm` plus one zero
    /// eigenvalue (1e-10 of the spectral radius).
    #[test]
    fn pacejka_lagrange_matches_for_random_parameters(p in stm_params()) {
        let lag = eig(&PacejkaLagrange, &p.to_vec(), p.V);
        let stm = eig(&PacejkaStm, &p.to_vec(), p.V);
        let r = check_plus_one_zero(&lag, &stm, 1e-10);
        prop_assert!(r.is_ok(), "{:?}", r);
    }

    /// For random cars and caravans, `car_trailer_large_angle` linearises to `pacejka_stm`
    /// plus one zero (1e-10 of the spectral radius).
    #[test]
    fn car_trailer_large_angle_matches_for_random_parameters(p in stm_params()) {
        let big = eig(&CarTrailerLargeAngle, &large_angle_params(&p), p.V);
        let stm = eig(&PacejkaStm, &p.to_vec(), p.V);
        let r = check_plus_one_zero(&big, &stm, 1e-10);
        prop_assert!(r.is_ok(), "{:?}", r);
    }

    /// For random trailers, the Jacobians agree to 1e-12 of the largest entry.
    #[test]
    fn trailer_ex14_lagrange_matches_for_random_parameters(p in trailer_params()) {
        let d = trailer_difference(&p);
        prop_assert!(d <= 1e-12, "{:e}", d);
    }
}

/// The shipped ESTM parameters (`models/estm.toml`, which `estm_lagrange` shares), in the
/// order of `estm`'s parameters, which is also `estm_lagrange`'s and `estm_printed`'s.
fn estm_params() -> Vec<f64> {
    let names: Vec<&str> = Estm.info().params.iter().map(|q| q.name).collect();
    for m in [&EstmLagrange as &dyn Model, &EstmPrinted] {
        let other: Vec<&str> = m.info().params.iter().map(|q| q.name).collect();
        assert_eq!(other, names, "{}", m.info().name);
    }
    ctc_test_support::in_order(&ctc_test_support::model_params("estm"), names)
}

/// The 50 speeds of the ESTM checks, 1 to 50 m/s.
fn estm_speeds() -> impl Iterator<Item = f64> {
    (0..50).map(|k| 1.0 + f64::from(k))
}

/// Guards issue 11's `estm_lagrange`: at 50 speeds from 1 to 50 m/s its nine eigenvalues are
/// `estm`'s eight (the corrected (1'), (6')) plus the zero of the cyclic lateral position, to
/// 1e-9 of the spectral radius.
#[test]
fn estm_lagrange_has_estm_eigenvalues_plus_one_zero() {
    assert_eq!(
        EstmLagrange.info().states,
        [
            "Y_dot",
            "psi",
            "psi_dot",
            "theta_h",
            "theta_h_dot",
            "phi1",
            "phi1_dot",
            "phi2",
            "phi2_dot"
        ]
    );
    let p = estm_params();
    let mut worst = 0.0f64;
    for v in estm_speeds() {
        let lag = eig(&EstmLagrange, &p, v);
        let estm = eig(&Estm, &p, v);
        match check_plus_one_zero(&lag, &estm, 1e-9) {
            Ok(w) => worst = worst.max(w),
            Err(e) => panic!("vx = {v}: {e}"),
        }
    }
    eprintln!("estm_lagrange vs estm: largest relative distance {worst:e}");
}

/// Shows that the energies do not give the printed (1), (6): at the same 50 speeds,
/// `estm_lagrange`'s eigenvalues (without its zero) are farther than 1e-3 of the spectral
/// radius from `estm_printed`'s somewhere. Prints the largest distance, its speed and the
/// eigenvalue pair (docs/estm-lagrange.md quotes the line).
#[test]
fn estm_lagrange_differs_from_estm_printed() {
    let p = estm_params();
    let mut worst = (0.0f64, 0.0, Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    for v in estm_speeds() {
        let lag = eig(&EstmLagrange, &p, v);
        let printed = eig(&EstmPrinted, &p, v);
        let rho = printed.iter().map(|l| l.norm()).fold(1.0f64, f64::max);
        let zero = (0..lag.len())
            .min_by(|&i, &j| lag[i].norm().total_cmp(&lag[j].norm()))
            .expect("eigenvalues");
        for (_, l) in lag.iter().enumerate().filter(|&(i, _)| i != zero) {
            // Distance to the nearest printed eigenvalue: a lower bound of any matching's.
            let (d, near) = printed
                .iter()
                .map(|q| ((q - l).norm() / rho, *q))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .expect("eigenvalues");
            if d > worst.0 {
                worst = (d, v, *l, near);
            }
        }
    }
    let (d, v, l, q) = worst;
    eprintln!(
        "estm_lagrange vs estm_printed: largest relative distance {d:e} at vx = {v} m/s: \
         {l} (estm_lagrange) vs {q} (estm_printed), |difference| = {:e}",
        (l - q).norm()
    );
    assert!(
        d > 1e-3,
        "estm_lagrange is within {d:e} of estm_printed everywhere"
    );
}

/// `estm`'s state `[vy1, r1, theta_h, dtheta_h, phi1, dphi1, phi2, dphi2]` as
/// `estm_lagrange`'s `[Y_dot, psi, psi_dot, theta_h, theta_h_dot, phi1, phi1_dot, phi2,
/// phi2_dot]` at heading `psi` (`vy1 = Y_dot - vx psi`, `r1 = psi_dot`).
fn lagrange_state(x: &[f64; 8], psi: f64, vx: f64) -> [f64; 9] {
    [
        x[0] + vx * psi,
        psi,
        x[1],
        x[2],
        x[3],
        x[4],
        x[5],
        x[6],
        x[7],
    ]
}

/// The right-hand sides of `estm` and of `estm_lagrange` at the same physical state (`x`,
/// heading `psi`, steering-wheel angle `delta_H`, speed `vx`), the latter in `estm`'s
/// coordinates (`d vy1/dt = d Y_dot/dt - vx psi_dot`).
fn both_rhs(x: &[f64; 8], psi: f64, delta_H: f64, vx: f64) -> ([f64; 8], [f64; 8]) {
    let mut p = estm_params();
    p[Estm.info().speed_index().expect("estm has a speed")] = vx;
    let mut a = [0.0; 8];
    Estm.rhs(x, &[delta_H], &p, &mut a);
    let mut d = [0.0; 9];
    EstmLagrange.rhs(&lagrange_state(x, psi, vx), &[delta_H], &p, &mut d);
    let b = [d[0] - vx * d[1], d[2], d[3], d[4], d[5], d[6], d[7], d[8]];
    (a, b)
}

/// The largest entry of `a - b` and the largest entry of `a`.
fn max_difference(a: &[f64; 8], b: &[f64; 8]) -> (f64, f64) {
    let d = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    (d, a.iter().fold(0.0f64, |m, x| m.max(x.abs())))
}

/// A seeded state of the ESTM's size: lateral velocity to 5 m/s, yaw rate to 1 rad/s,
/// articulation to 0.5 rad (rate 2 rad/s), roll angles to 0.5 rad, roll rates to 3 rad/s
/// (car damper velocities to 4.7 m/s: the Magic Formula's blow-off branch), times `roll`
/// on the roll angles.
fn estm_state() -> impl Strategy<Value = [f64; 8]> {
    (
        -5.0..5.0f64,
        -1.0..1.0f64,
        -0.5..0.5f64,
        -2.0..2.0f64,
        (-0.5..0.5f64, -3.0..3.0f64, -0.5..0.5f64, -3.0..3.0f64),
    )
        .prop_map(|(vy, r, th, dth, (p1, dp1, p2, dp2))| [vy, r, th, dth, p1, dp1, p2, dp2])
}

/// The ESTM's roll angles set to zero in `x`.
fn upright(mut x: [f64; 8]) -> [f64; 8] {
    x[4] = 0.0;
    x[6] = 0.0;
    x
}

/// `x` times `eps`.
fn scaled(x: &[f64; 8], eps: f64) -> [f64; 8] {
    x.map(|v| v * eps)
}

/// Prints the difference of the two right-hand sides at large roll angles (the exact roll
/// geometry of `estm_lagrange` against `estm`'s small-angle one), for docs/estm-lagrange.md,
/// and checks that it is there: at 0.5 rad of roll on both bodies (all else at rest) the
/// gravity moment is `ms g h sin(phi)` instead of `ms g h phi`, 4 % less, and the roll
/// accelerations differ by more than 1e-3 of their size.
#[test]
fn estm_lagrange_is_not_small_angle_in_roll() {
    let x = [0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.5, 0.0];
    let (a, b) = both_rhs(&x, 0.0, 0.0, 30.0);
    let (d, scale) = max_difference(&a, &b);
    eprintln!(
        "phi1 = phi2 = 0.5 rad at rest, vx = 30 m/s: estm rhs {a:?}, estm_lagrange rhs {b:?}, \
         largest difference {d:e} ({:e} relative)",
        d / scale
    );
    assert!(d > 1e-3 * scale, "{d:e} of {scale:e}");
}

proptest! {
    #![proptest_config(config(64, 0x1a9a_e57a))]

    /// With both roll angles zero (every other state large, roll rates into the dampers'
    /// blow-off branch, any heading and steering), `estm_lagrange`'s right-hand side equals
    /// `estm`'s to 1e-12 of its largest entry: the Magic Formula damper moments are the same
    /// function, and the inertial terms of the exact roll geometry (cos(phi) couplings,
    /// sin(phi) phi_dot^2 terms) reduce to `estm`'s at phi = 0 whatever the velocities.
    #[test]
    fn estm_lagrange_rhs_equals_estm_when_upright(
        x in estm_state(),
        psi in -0.5..0.5f64,
        delta_H in -1.0..1.0f64,
        vx in 5.0..50.0f64,
    ) {
        let (a, b) = both_rhs(&upright(x), psi, delta_H, vx);
        let (d, scale) = max_difference(&a, &b);
        prop_assert!(d <= 1e-12 * scale, "{:e} of {:e}: {:?} vs {:?}", d, scale, a, b);
    }

    /// At small states the two right-hand sides differ only in third order (sin(phi) - phi,
    /// (1 - cos(phi)) times an acceleration, sin(phi) phi_dot^2): shrinking a random state
    /// from 1e-2 to 1e-3 of its size shrinks the difference 1000-fold (900 to 1100), while the
    /// right-hand side itself shrinks 10-fold.
    #[test]
    fn estm_lagrange_rhs_differs_from_estm_in_third_order(
        x in estm_state(),
        psi in -0.5..0.5f64,
        vx in 5.0..50.0f64,
    ) {
        let (a1, b1) = both_rhs(&scaled(&x, 1e-2), 1e-2 * psi, 0.0, vx);
        let (a2, b2) = both_rhs(&scaled(&x, 1e-3), 1e-3 * psi, 0.0, vx);
        let (d1, _) = max_difference(&a1, &b1);
        let (d2, _) = max_difference(&a2, &b2);
        let ratio = d1 / d2;
        prop_assert!((900.0..=1100.0).contains(&ratio), "{:e} / {:e} = {}", d1, d2, ratio);
    }
}
