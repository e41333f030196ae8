//! The two examples of the DSL docs (the DSL's original specification, summarised in `docs/dsl.md`), compiled verbatim, and the
//! matrices of PacejkaStm checked against (1.113)-(1.116) read off by hand.

#![allow(non_snake_case)] // the paper's symbols: I, C1, V, ...

use nalgebra::SMatrix;
use proptest::prelude::*;

// --- dsl.md, first example, verbatim ---
model_dsl::model! {
    /// Pacejka's car-caravan single-track model (Tyre and Vehicle Dynamics, 1.3.6).
    pub model PacejkaStm {
        params {
            /// car mass [kg]
            m, I, a, b, C1, C2,
            mc, Ic, h, f, g, C3,
            /// forward speed [m/s]
            V,
        }
        speed V;
        states { v, r, n, n_dot }

        let F1 = -C1 * (v + a * r) / V;
        let F2 = -C2 * (v - b * r) / V;
        let F3 = -C3 * ((v - h * r - g * (r - n_dot)) / V + n);

        der(n) == n_dot;
        (m + mc) * (der(v) + V * r) - mc * ((h + f) * der(r) - f * der(n_dot)) == F1 + F2 + F3;
        (I + mc * h * (h + f)) * der(r) - mc * h * (der(v) + V * r + f * der(n_dot))
            == a * F1 - b * F2 - h * F3;
        (Ic + mc * f^2) * (der(n_dot) - der(r)) + mc * f * (der(v) + V * r - h * der(r)) == g * F3;
    }
}

// --- dsl.md, second example, verbatim ---
model_dsl::model! {
    /// Zhang et al. 2017, extended single-track model, corrected lateral equations.
    pub model Estm {
        params {
            m1, m2, ms1, ms2, Iz1, Iz2, Ixs1, Ixs2, Ixz1, Ixz2,
            lf1, lr1, lh1, lf2, lr2, lh2, h1, h2, w1, w2, c1, c2,
            Cf1, Cr1, Cf2, Cr2, ef1, er1, ef2, er2, is, vx,
            d1r_B, d1r_C, d1r_D, d1r_R, d1r_K, d1r_G, d1r_H,
            d1c_B, d1c_C, d1c_D, d1c_R, d1c_K, d1c_G, d1c_H,
            d2r_B, d2r_C, d2r_D, d2r_R, d2r_K, d2r_G, d2r_H,
            d2c_B, d2c_C, d2c_D, d2c_R, d2c_K, d2c_G, d2c_H,
        }
        speed vx;
        const g = 9.81;
        states { vy1, r1, theta_h, dtheta_h, phi1, dphi1, phi2, dphi2 }
        inputs { delta_H }
        unknowns { Fyh }

        fn mf(x, B, C, D, R, K, G, H) {
            let z = B * x - atan(B * x);
            D * sin(C * atan(B * x - R * z + K * atan(B * x))) + D * G * sign(z) * abs(z)^H
        }
        fn damper1(x) {
            if x >= 0 { mf(x, d1r_B, d1r_C, d1r_D, d1r_R, d1r_K, d1r_G, d1r_H) }
            else      { mf(x, d1c_B, d1c_C, d1c_D, d1c_R, d1c_K, d1c_G, d1c_H) }
        }
        fn damper2(x) {
            if x >= 0 { mf(x, d2r_B, d2r_C, d2r_D, d2r_R, d2r_K, d2r_G, d2r_H) }
            else      { mf(x, d2c_B, d2c_C, d2c_D, d2c_R, d2c_K, d2c_G, d2c_H) }
        }

        let delta_w = delta_H / is;                              // (11)
        let r2 = r1 - dtheta_h;                                  // (12)
        let vy2 = vy1 - r1 * lh1 - r2 * lh2;                     // (13)
        let ay1 = der(vy1) + vx * r1;                            // (15)
        let ay2 = der(vy2) + vx * r1;
        let Fyf1 = Cf1 * (delta_w - vy1 / vx - r1 * lf1 / vx + ef1 * phi1);          // (4)
        let Fyr1 = Cr1 * (-vy1 / vx + r1 * lr1 / vx + er1 * phi1);                   // (5)
        let Fyf2 = Cf2 * (-theta_h - vy2 / vx - r2 * lf2 / vx + ef2 * phi2);         // (9)
        let Fyr2 = Cr2 * (-theta_h - vy2 / vx + r2 * lr2 / vx + er2 * phi2);         // (10)
        let Md1 = w1 * (damper1(w1 * dphi1) - damper1(-w1 * dphi1));
        let Md2 = w2 * (damper2(w2 * dphi2) - damper2(-w2 * dphi2));

        der(theta_h) == dtheta_h;
        der(phi1) == dphi1;
        der(phi2) == dphi2;
        m1 * ay1 - ms1 * h1 * der(dphi1) == Fyf1 + Fyr1 - Fyh;                           // (1')
        Iz1 * der(r1) - Ixz1 * der(dphi1) == Fyf1 * lf1 - Fyr1 * lr1 + Fyh * lh1;        // (2)
        Ixs1 * der(dphi1) - Ixz1 * der(r1)
            == ms1 * ay1 * h1 + ms1 * g * h1 * phi1 - c1 * w1^2 * phi1 - Md1;           // (3)
        m2 * ay2 - ms2 * h2 * der(dphi2) == Fyf2 + Fyr2 + Fyh;                           // (6')
        Iz2 * der(r2) - Ixz2 * der(dphi2) == Fyf2 * lf2 - Fyr2 * lr2 + Fyh * lh2;        // (7)
        Ixs2 * der(dphi2) - Ixz2 * der(r2)
            == ms2 * ay2 * h2 + ms2 * g * h2 * phi2 - c2 * w2^2 * phi2 - Md2;           // (8)
    }
}

/// A, B of Pacejka's model read off (1.113)-(1.116) by hand: rows in the DSL's equation order
/// (kinematic row, then (1.113), (1.114), (1.115)), each row `lhs − rhs` with x = [v, r, n, ṅ].
fn hand_matrices(p: &PacejkaStmParams) -> (SMatrix<f64, 4, 4>, SMatrix<f64, 4, 4>) {
    let PacejkaStmParams {
        m,
        I,
        a,
        b,
        C1,
        C2,
        mc,
        Ic,
        h,
        f,
        g,
        C3,
        V,
    } = *p;
    #[rustfmt::skip]
    let am = SMatrix::<f64, 4, 4>::from_row_slice(&[
        0.0, 0.0, 1.0, 0.0,
        m + mc, -mc * (h + f), 0.0, mc * f,
        -mc * h, I + mc * h * (h + f), 0.0, -mc * h * f,
        mc * f, -(Ic + mc * f * f) - mc * f * h, 0.0, Ic + mc * f * f,
    ]);
    // −F1 = C1 (v + a r)/V, −F2 = C2 (v − b r)/V, −F3 = C3 ((v − h r − g r + g ṅ)/V + n).
    #[rustfmt::skip]
    let bm = SMatrix::<f64, 4, 4>::from_row_slice(&[
        0.0, 0.0, 0.0, -1.0,
        (C1 + C2 + C3) / V, (m + mc) * V + (C1 * a - C2 * b - C3 * (h + g)) / V, C3, C3 * g / V,
        (a * C1 - b * C2 - h * C3) / V,
            -mc * h * V + (a * a * C1 + b * b * C2 + h * C3 * (h + g)) / V, -h * C3, -h * C3 * g / V,
        g * C3 / V, mc * f * V - g * C3 * (h + g) / V, g * C3, g * g * C3 / V,
    ]);
    (am, bm)
}

fn assert_rel(a: &SMatrix<f64, 4, 4>, b: &SMatrix<f64, 4, 4>, tol: f64, what: &str) {
    let scale = b.amax().max(1.0);
    for i in 0..4 {
        for j in 0..4 {
            let d = (a[(i, j)] - b[(i, j)]).abs();
            assert!(
                d <= tol * scale,
                "{what}[({i}, {j})]: generated {} vs hand {} (|diff| {d:e}, scale {scale:e})",
                a[(i, j)],
                b[(i, j)]
            );
        }
    }
}

fn pacejka_params() -> impl Strategy<Value = PacejkaStmParams> {
    (
        (500.0..3000.0f64, 500.0..5000.0f64, 0.5..2.0f64, 0.5..2.0f64),
        (2e4..2e5f64, 2e4..2e5f64, 200.0..2500.0f64, 200.0..8000.0f64),
        (
            0.5..3.0f64,
            0.5..3.0f64,
            0.5..4.0f64,
            0.0..1.5e5f64,
            1.0..60.0f64,
        ),
    )
        .prop_map(
            |((m, I, a, b), (C1, C2, mc, Ic), (h, f, g, C3, V))| PacejkaStmParams {
                m,
                I,
                a,
                b,
                C1,
                C2,
                mc,
                Ic,
                h,
                f,
                g,
                C3,
                V,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed), ..ProptestConfig::default() })]

    /// Guards the linear extraction: A and B of the macro equal the hand-read matrices.
    #[test]
    fn pacejka_matrices_match_hand_reading(p in pacejka_params()) {
        let (am, bm) = hand_matrices(&p);
        assert_rel(&PacejkaStm::mass_matrix(&p), &am, 1e-12, "A");
        assert_rel(&PacejkaStm::linear_matrix(&p), &bm, 1e-12, "B");
        let v = PacejkaStm::nonlinear(&nalgebra::SVector::<f64, 4>::new(0.1, -0.2, 0.3, 0.05), &nalgebra::SVector::<f64, 0>::zeros(), &p);
        prop_assert!(v.amax() == 0.0, "V of a linear model is zero, got {v}");
    }
}

fn estm_params() -> EstmParams {
    let pairs = ctc_test_support::model_params("estm");
    EstmParams::from_pairs(&ctc_test_support::as_str_pairs(&pairs))
        .expect("estm.toml has every parameter")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(0xe57), ..ProptestConfig::default() })]

    /// Guards the shipped ESTM file against the verbatim example: same right-hand side and
    /// outputs (the shipped file adds `require`s, state groups and an `include`d `mf`).
    #[test]
    fn verbatim_estm_equals_shipped_estm(x in proptest::array::uniform8(-0.3..0.3f64), u in -0.5..0.5f64) {
        let p = estm_params();
        let q = ctc_models::estm::EstmParams::from_array(p.to_array());
        let x = nalgebra::SVector::<f64, 8>::from(x);
        let u = nalgebra::SVector::<f64, 1>::new(u);
        let a = Estm::rhs(&x, &u, &p);
        let b = ctc_models::estm::Estm::rhs(&x, &u, &q);
        prop_assert!((a - b).amax() <= 1e-12 * b.amax().max(1.0), "rhs differs at {}: {} vs {}", x, a, b);
        let ya = Estm::outputs(&x, &u, &p);
        let yb = ctc_models::estm::Estm::outputs(&x, &u, &q);
        // The shipped file adds the named outputs ay1, ay2, r2 after the eliminated Fyh.
        prop_assert!((ya[0] - yb[0]).abs() <= 1e-9 * yb[0].abs().max(1.0), "Fyh differs: {} vs {}", ya, yb);
    }
}
