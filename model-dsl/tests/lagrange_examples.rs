//! The spec's first example of a model written from energies (Pacejka's car-caravan from
//! Lagrange's equations), compiled verbatim through `model!`; its states, and its Jacobian
//! against `PacejkaStm`'s under the change of variables `v = Y_dot - V psi`, `r = psi_dot`,
//! `n = theta`, `n_dot = theta_dot`.

#![allow(non_snake_case)] // the paper's symbols: I, C1, V, ...

use ctc_models::pacejka_stm::{PacejkaStm, PacejkaStmParams};
use nalgebra::{SMatrix, SVector};

// --- the spec's first example, verbatim ---
model_dsl::model! {
    /// Pacejka's car-caravan from Lagrange's equations (1.25): kinetic energy and the virtual
    /// work of the three axle side forces, small angles, constant forward speed V.
    pub model PacejkaLagrange {
        params { m, I, a, b, C1, C2, mc, Ic, h, f, g, C3, V }
        speed V;
        coordinates { Y, psi, theta }
        let v = der(Y) - V * psi;
        let r = der(psi);
        let F1 = -C1 * (v + a * r) / V;
        let F2 = -C2 * (v - b * r) / V;
        let F3 = -C3 * ((v - h * r - g * (r - der(theta))) / V + theta);
        kinetic 1/2 * m * (V^2 + der(Y)^2) + 1/2 * I * der(psi)^2;
        kinetic 1/2 * mc * (V^2 + der(Y - h * psi - f * (psi - theta))^2) + 1/2 * Ic * der(psi - theta)^2;
        virtual_work F1 * delta(Y + a * psi) + F2 * delta(Y - b * psi)
            + F3 * delta(Y - h * psi - g * (psi - theta));
    }
}

/// The shipped car and caravan (`models/pacejka_stm.toml`), as `(name, value)` pairs.
fn shipped_pairs() -> Vec<(String, f64)> {
    ctc_test_support::model_params("pacejka_stm")
}

/// Guards the spec's example: it compiles verbatim, its states are `Y_dot, psi, psi_dot,
/// theta, theta_dot` (`Y` is cyclic), and with `P` the map onto PacejkaStm's states,
/// `J_stm P = P J_lag` at 5 speeds (1e-12 of the largest entry): the same dynamics, plus the
/// neutral direction of the dropped lateral position.
#[test]
fn spec_example_pacejka_lagrange_compiles_verbatim_and_projects_onto_pacejka_stm() {
    assert_eq!(
        PacejkaLagrange::STATES,
        ["Y_dot", "psi", "psi_dot", "theta", "theta_dot"]
    );
    let pairs = shipped_pairs();
    let pairs: Vec<(&str, f64)> = pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    for V in [2.0, 10.0, 20.0, 30.0, 50.0] {
        let mut ps = PacejkaStmParams::from_pairs(&pairs).expect("every parameter");
        ps.V = V;
        let pl = PacejkaLagrangeParams::from_array(ps.to_array());
        let jl = PacejkaLagrange::jacobian(&SVector::zeros(), &SVector::zeros(), &pl);
        let js = PacejkaStm::jacobian(&SVector::zeros(), &SVector::zeros(), &ps);
        #[rustfmt::skip]
        let p = SMatrix::<f64, 4, 5>::from_row_slice(&[
            1.0, -V, 0.0, 0.0, 0.0,
            0.0, 0.0, 1.0, 0.0, 0.0,
            0.0, 0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let lhs = js * p;
        let rhs = p * jl;
        let scale = lhs.amax().max(rhs.amax());
        assert!(
            (lhs - rhs).amax() <= 1e-12 * scale,
            "V = {V}:\n{lhs}\n{rhs}"
        );
    }
}
