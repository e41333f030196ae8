//! The audit proper: the generated models of `ctc-models` (written by the code generator from
//! `models/*.ctc`) against the hand-coded references of this crate, at random parameters,
//! states and inputs. Every comparison is against an independent implementation, never
//! against numbers taken from the generated code.
// Parameter names follow the sources (C1, V, Iz1, ...), as the model structs' fields do.
#![allow(non_snake_case)]

mod common;

use common::{config, estm_default, estm_params, stm_params, trailer_params};
use ctc_models::estm::{Estm, EstmParams as GenEstmParams};
use ctc_models::estm_printed::{EstmPrinted, EstmPrintedParams};
use ctc_models::pacejka_stm::{PacejkaStm, PacejkaStmParams};
use ctc_models::trailer_ex14::{TrailerEx14, TrailerEx14Params};
use nalgebra::{DMatrix, SMatrix, SVector};
use proptest::prelude::*;
use verify::estm::{self, EstmParams, Variant};
use verify::{damper, pacejka, trailer_ex14};

/// `‖a − b‖∞ ≤ tol ‖b‖∞` (the norm-wise relative error; entries far below the largest one are
/// only as accurate as the largest, since both sides solve with the same mass matrix).
fn close_mat<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    tol: f64,
) -> bool {
    (a - b).amax() <= tol * b.amax().max(1e-300)
}

/// Parameter pairs by name, so that both sides are matched by name, not by position.
fn pairs<'a>(names: &[&'a str], get: impl Fn(&str) -> Option<f64>) -> Vec<(&'a str, f64)> {
    names
        .iter()
        .map(|&n| (n, get(n).expect("reference has the parameter")))
        .collect()
}

fn gen_estm(p: &EstmParams) -> GenEstmParams {
    GenEstmParams::from_pairs(&pairs(EstmParams::NAMES, |n| p.get(n))).expect("same names")
}

fn gen_estm_printed(p: &EstmParams) -> EstmPrintedParams {
    EstmPrintedParams::from_pairs(&pairs(EstmParams::NAMES, |n| p.get(n))).expect("same names")
}

fn reference_rhs(
    x: &SVector<f64, 8>,
    u: f64,
    p: &EstmParams,
    v: Variant,
) -> (SVector<f64, 8>, f64) {
    let s = estm::solve(&<[f64; 8]>::from(*x), u, p, v).expect("nonsingular");
    (SVector::from(s.xdot), s.fyh)
}

/// The parameter names and order of the generated models are those of the references.
#[test]
fn parameter_names_match() {
    assert_eq!(GenEstmParams::NAMES.as_slice(), EstmParams::NAMES);
    assert_eq!(EstmPrintedParams::NAMES.as_slice(), EstmParams::NAMES);
    assert_eq!(
        PacejkaStmParams::NAMES.as_slice(),
        pacejka::StmParams::NAMES
    );
    assert_eq!(
        TrailerEx14Params::NAMES.as_slice(),
        trailer_ex14::TrailerParams::NAMES
    );
    assert_eq!(
        Estm::INFO.states,
        [
            "vy1", "r1", "theta_h", "dtheta_h", "phi1", "dphi1", "phi2", "dphi2"
        ]
    );
    assert_eq!(Estm::INFO.outputs, ["Fyh", "ay1", "ay2", "r2"]);
    assert_eq!(PacejkaStm::INFO.states, ["v", "r", "n", "n_dot"]);
    assert_eq!(TrailerEx14::INFO.states, ["y", "yd", "psi", "psid"]);
}

/// The shipped parameter files pass the generated models' `require` checks, and the ESTM's
/// linearisation through the registry (`&dyn Model`, slices) gives the reference's Jacobian.
#[test]
fn registry_models_agree_with_references_at_the_shipped_sets() {
    let p = estm_default();
    let m = ctc_models::by_name("estm").expect("estm is registered");
    m.validate(&p.to_vec()).expect("estm.toml is valid");
    let mut out = vec![0.0; 64];
    m.jacobian(&[0.0; 8], &[0.0], &p.to_vec(), &mut out);
    let gen_j = DMatrix::from_column_slice(8, 8, &out);
    let ref_j = estm::jacobian(&SVector::zeros(), 0.0, &p, Variant::Corrected).unwrap();
    let ref_j = DMatrix::from_column_slice(8, 8, ref_j.as_slice());
    assert!(
        (&gen_j - &ref_j).amax() <= 1e-10 * ref_j.amax(),
        "{gen_j} vs {ref_j}"
    );
    for name in ["pacejka_stm", "trailer_ex14"] {
        let path = verify::models_dir().join(format!("{name}.toml"));
        let table = verify::params::read_table(&path).unwrap();
        let m = ctc_models::by_name(name).expect("registered");
        let values: Vec<f64> = m.info().params.iter().map(|p| table[p.name]).collect();
        m.validate(&values).expect("shipped file is valid");
        // The trait's slices are column-major: compare with the references' matrices.
        let (rm, rk) = if name == "pacejka_stm" {
            let p = pacejka::StmParams::from_slice(&values).unwrap();
            (pacejka::mass_matrix(&p), pacejka::stiffness_matrix(&p))
        } else {
            let p = trailer_ex14::TrailerParams::from_slice(&values).unwrap();
            (
                trailer_ex14::mass_matrix(&p),
                trailer_ex14::stiffness_matrix(&p),
            )
        };
        let (mut a, mut b) = (vec![0.0; 16], vec![0.0; 16]);
        m.mass_matrix(&values, &mut a);
        m.linear_matrix(&values, &mut b);
        assert!(
            close_mat(&nalgebra::Matrix4::from_column_slice(&a), &rm, 1e-12),
            "{name}: A"
        );
        assert!(
            close_mat(&nalgebra::Matrix4::from_column_slice(&b), &rk, 1e-12),
            "{name}: B"
        );
    }
}

/// Damper parameters outside the admissible region are refused by the generated ESTM's
/// `validate`, naming the same parameter and condition as the reference check.
#[test]
fn damper_region_matches_reference_check() {
    let base = estm_default();
    for (field, value) in [
        ("B", 0.0),
        ("D", -1.0),
        ("C", 0.0),
        ("C", 1.2),
        ("R", 1.5),
        ("R", -0.5),
        ("G", -0.1),
        ("H", 0.0),
    ] {
        for set in ["d1r", "d1c", "d2r", "d2c"] {
            let mut p = base;
            p.set(&format!("{set}_{field}"), value).unwrap();
            let d = if set.starts_with("d1") {
                p.damper1()
            } else {
                p.damper2()
            };
            let s = if set.ends_with('r') {
                d.rebound
            } else {
                d.compression
            };
            let reference = damper::check_admissible(&s).expect_err("outside the region");
            let generated = gen_estm(&p).validate().expect_err("outside the region");
            assert_eq!(
                generated.param,
                format!("{set}_{}", reference.param),
                "{set}_{field} = {value}"
            );
            let expected = reference
                .condition
                .split(' ')
                .map(|t| {
                    if t.len() == 1 && t.chars().all(|c| c.is_ascii_uppercase()) {
                        format!("{set}_{t}")
                    } else {
                        t.to_owned()
                    }
                })
                .collect::<Vec<_>>()
                .join(" ");
            assert_eq!(generated.condition, expected);
        }
    }
}

/// The trailer's `require` conditions (m > 0, I > 0, V > 0, C >= 0) name their parameter.
#[test]
fn trailer_requires() {
    let path = verify::models_dir().join("trailer_ex14.toml");
    let reference = trailer_ex14::TrailerParams::load(&path).unwrap();
    let ok = TrailerEx14Params::from_pairs(&pairs(trailer_ex14::TrailerParams::NAMES, |n| {
        reference.get(n)
    }))
    .unwrap();
    assert!(ok.validate().is_ok());
    for (name, value) in [("m", 0.0), ("I", -1.0), ("V", 0.0), ("C", -1.0)] {
        let mut p = ok;
        p.set(name, value).unwrap();
        assert_eq!(p.validate().expect_err(name).param, name);
    }
}

/// Regression guard for the Jacobian at the damper switching point with a blow-off exponent
/// H < 1 (inside the admissible region H > 0): the slope of `sign(z)|z|^H` at x = 0 is 0 for
/// H > 1/3 (z = O(x³)), so the linearisation at the equilibrium is finite and equals the
/// reference's (1e-10 relative). A chain rule `H |z|^(H−1) z'` evaluated at z = 0 gives
/// ∞ · 0 = NaN instead.
#[test]
fn estm_jacobian_at_equilibrium_with_blow_off_exponent_below_one() {
    let mut p = estm_default();
    for set in ["d1r", "d1c", "d2r", "d2c"] {
        p.set(&format!("{set}_H"), 0.5).unwrap();
    }
    let x = SVector::<f64, 8>::zeros();
    let gj = Estm::jacobian(&x, &SVector::zeros(), &gen_estm(&p));
    let rj = estm::jacobian(&x, 0.0, &p, Variant::Corrected).unwrap();
    assert!(close_mat(&gj, &rj, 1e-10), "{gj} vs {rj}");
}

proptest! {
    #![proptest_config(config(256, 0x5eed_0501))]

    /// Generated A, B of `pacejka_stm` equal the reference's M, K (1e-12 relative, norm-wise),
    /// and the generated rhs equals −M⁻¹K x.
    #[test]
    fn pacejka_stm_matrices(p in stm_params(), x in proptest::collection::vec(-1.0..1.0f64, 4)) {
        let g = PacejkaStmParams::from_pairs(&pairs(pacejka::StmParams::NAMES, |n| p.get(n))).unwrap();
        prop_assert!(close_mat(&PacejkaStm::mass_matrix(&g), &pacejka::mass_matrix(&p), 1e-12));
        prop_assert!(close_mat(&PacejkaStm::linear_matrix(&g), &pacejka::stiffness_matrix(&p), 1e-12));
        let x = SVector::<f64, 4>::from_column_slice(&x);
        let a = verify::stability::state_matrix(&pacejka::mass_matrix(&p), &pacejka::stiffness_matrix(&p)).unwrap();
        let rhs = PacejkaStm::rhs(&x, &SVector::zeros(), &g);
        prop_assert!(close_mat(&rhs, &(a * x), 1e-12));
        prop_assert!(close_mat(&PacejkaStm::jacobian(&x, &SVector::zeros(), &g), &a, 1e-12));
    }

    /// Generated A, B of `trailer_ex14` equal the reference's matrices (1e-12 relative).
    #[test]
    fn trailer_ex14_matrices(p in trailer_params()) {
        let g = TrailerEx14Params::from_pairs(&pairs(trailer_ex14::TrailerParams::NAMES, |n| p.get(n))).unwrap();
        prop_assert!(close_mat(&TrailerEx14::mass_matrix(&g), &trailer_ex14::mass_matrix(&p), 1e-12));
        prop_assert!(close_mat(&TrailerEx14::linear_matrix(&g), &trailer_ex14::stiffness_matrix(&p), 1e-12));
    }

    /// Generated ESTM rhs and hitch force equal the reference at random x, u, parameters
    /// (1e-12 relative, norm-wise), corrected and printed.
    #[test]
    fn estm_rhs_and_hitch_force(
        p in estm_params(),
        x in proptest::collection::vec(-0.3..0.3f64, 8),
        u in -1.0..1.0f64,
    ) {
        let x = SVector::<f64, 8>::from_column_slice(&x);
        let uv = SVector::<f64, 1>::new(u);
        let (f, fyh) = reference_rhs(&x, u, &p, Variant::Corrected);
        prop_assert!(close_mat(&Estm::rhs(&x, &uv, &gen_estm(&p)), &f, 1e-12));
        let gy = Estm::outputs(&x, &uv, &gen_estm(&p))[0];
        prop_assert!((gy - fyh).abs() <= 1e-12 * fyh.abs().max(1e-300), "Fyh {} vs {}", gy, fyh);
        let (fp, _) = reference_rhs(&x, u, &p, Variant::Printed);
        prop_assert!(close_mat(&EstmPrinted::rhs(&x, &uv, &gen_estm_printed(&p)), &fp, 1e-12));
    }

    /// Generated Jacobian and input Jacobian equal the num-dual Jacobian of the reference
    /// (1e-10 relative, norm-wise) away from the damper kink (|dphi1|, |dphi2| ≥ 1e-3).
    #[test]
    fn estm_jacobian_away_from_kink(
        p in estm_params(),
        x in proptest::collection::vec(-0.3..0.3f64, 8),
        u in -1.0..1.0f64,
    ) {
        prop_assume!(x[5].abs() >= 1e-3 && x[7].abs() >= 1e-3);
        let x = SVector::<f64, 8>::from_column_slice(&x);
        let uv = SVector::<f64, 1>::new(u);
        for (v, gj, gju) in [
            (Variant::Corrected, Estm::jacobian(&x, &uv, &gen_estm(&p)), Estm::input_jacobian(&x, &uv, &gen_estm(&p))),
            (Variant::Printed, EstmPrinted::jacobian(&x, &uv, &gen_estm_printed(&p)), EstmPrinted::input_jacobian(&x, &uv, &gen_estm_printed(&p))),
        ] {
            let rj = estm::jacobian(&x, u, &p, v).unwrap();
            prop_assert!(close_mat(&gj, &rj, 1e-10), "{:?}: {} vs {}", v, gj, rj);
            let rju = estm::input_jacobian(&x, u, &p, v).unwrap();
            prop_assert!(close_mat(&gju, &rju, 1e-10));
        }
    }

    /// At the equilibrium x = 0 (the damper switching point, where the spec's mean of the
    /// one-sided derivatives applies), with asymmetric dampers: generated Jacobian == the
    /// num-dual Jacobian of the branch-free reference (1e-10 relative, norm-wise). Also at
    /// dphi = 0 with the other states nonzero. Blow-off exponents H ≥ 1 here; H < 1 has its
    /// own test above.
    #[test]
    fn estm_jacobian_at_the_switching_point(
        p in estm_params(),
        x in proptest::collection::vec(-0.3..0.3f64, 8),
        h in proptest::collection::vec(1.0..2.0f64, 4),
    ) {
        let mut p = p;
        for (set, h) in ["d1r", "d1c", "d2r", "d2c"].iter().zip(h) {
            p.set(&format!("{set}_H"), h).unwrap();
        }
        let mut xs = SVector::<f64, 8>::from_column_slice(&x);
        xs[5] = 0.0;
        xs[7] = 0.0;
        for x in [SVector::<f64, 8>::zeros(), xs] {
            let gj = Estm::jacobian(&x, &SVector::zeros(), &gen_estm(&p));
            let rj = estm::jacobian(&x, 0.0, &p, Variant::Corrected).unwrap();
            prop_assert!(close_mat(&gj, &rj, 1e-10), "at {}: {} vs {}", x, gj, rj);
        }
    }
}
