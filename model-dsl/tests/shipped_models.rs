//! The shipped models through the macro path (`model! { include "..."; }`): identical to the
//! checked-in generated crate (file path), and the ESTM Jacobian checked against forward-mode
//! automatic differentiation (num-dual) and central finite differences.

use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualStruct};
use proptest::prelude::*;
use std::path::Path;

mod macro_path {
    model_dsl::model! { include "../models/estm.ctc"; }
    model_dsl::model! { include "../models/estm_printed.ctc"; }
    model_dsl::model! { include "../models/pacejka_stm.ctc"; }
    model_dsl::model! { include "../models/trailer_ex14.ctc"; }
    model_dsl::model! { include "../models/pacejka_lagrange.ctc"; }
    model_dsl::model! { include "../models/trailer_ex14_lagrange.ctc"; }
}

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// The pairs of the parameter file `models/<name>`.
fn params_file(name: &str) -> Vec<(String, f64)> {
    ctc_test_support::param_pairs(ctc_test_support::models_dir().join(name))
}

fn estm() -> macro_path::EstmParams {
    let pairs = params_file("estm.toml");
    let pairs: Vec<(&str, f64)> = pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    macro_path::EstmParams::from_pairs(&pairs).expect("every parameter")
}

/// Evaluates `m` through the `ctc_runtime::Model` trait, both models, and requires bitwise
/// equality: the macro and the generator run the same emitter.
fn same_through_trait(
    a: &dyn ctc_runtime::Model,
    b: &dyn ctc_runtime::Model,
    x: &[f64],
    u: &[f64],
    p: &[f64],
) {
    let n = x.len();
    let (mut ra, mut rb) = (vec![0.0; n], vec![0.0; n]);
    a.rhs(x, u, p, &mut ra);
    b.rhs(x, u, p, &mut rb);
    assert_eq!(ra, rb, "rhs");
    let (mut ja, mut jb) = (vec![0.0; n * n], vec![0.0; n * n]);
    a.jacobian(x, u, p, &mut ja);
    b.jacobian(x, u, p, &mut jb);
    assert_eq!(ja, jb, "jacobian");
    let (mut aa, mut ab) = (vec![0.0; n * n], vec![0.0; n * n]);
    a.mass_matrix(p, &mut aa);
    b.mass_matrix(p, &mut ab);
    assert_eq!(aa, ab, "mass matrix");
    a.linear_matrix(p, &mut aa);
    b.linear_matrix(p, &mut ab);
    assert_eq!(aa, ab, "linear matrix");
    a.nonlinear(x, u, p, &mut ra);
    b.nonlinear(x, u, p, &mut rb);
    assert_eq!(ra, rb, "nonlinear");
    let ny = a.info().ny();
    let (mut ya, mut yb) = (vec![0.0; ny], vec![0.0; ny]);
    a.outputs(x, u, p, &mut ya);
    b.outputs(x, u, p, &mut yb);
    assert_eq!(ya, yb, "outputs");
    assert_eq!(a.info(), b.info(), "metadata");
    assert_eq!(a.validate(p), b.validate(p), "validation");
}

/// The ESTM Jacobian by forward-mode AD over the same residual expressions the generated `rhs`
/// evaluates: `∂f/∂x = −A⁻¹ ∂R/∂x`, with `∂R/∂x` from num-dual (not from `codegen::diff`).
fn jacobian_by_ad(x: &SVector<f64, 8>, u: f64, p: &macro_path::EstmParams) -> SMatrix<f64, 8, 8> {
    let ts = codegen::generate::read_tokens(&root().join("models/estm.ctc")).expect("read");
    let mut resolve = codegen::generate::file_resolver(root().join("models"));
    let sys = codegen::derive_source(ts, &mut resolve).expect("derive");
    let l = &sys.lowered;
    let g = &l.graph;
    let pv = p.to_array();
    let mut dr = SMatrix::<f64, 8, 8>::zeros();
    for j in 0..8 {
        let env = |s: codegen::expr::SymId| -> Dual64 {
            if let Some(i) = l.states.iter().position(|&t| t == s) {
                if i == j {
                    Dual64::new(x[i], 1.0)
                } else {
                    Dual64::from(x[i])
                }
            } else if let Some(i) = l.params.iter().position(|&t| t == s) {
                Dual64::from(pv[i])
            } else if l.inputs.contains(&s) {
                Dual64::from(u)
            } else {
                panic!("unexpected symbol {}", g.sym_name(s))
            }
        };
        let vals = g.eval_many_dual(&sys.rem, &env);
        for i in 0..8 {
            dr[(i, j)] = vals[i].eps;
        }
    }
    let a = macro_path::Estm::mass_matrix(p);
    -a.lu().solve(&dr).expect("regular A")
}

fn state() -> impl Strategy<Value = SVector<f64, 8>> {
    // Damper velocities kept away from the kink at dphi = 0 (|dphi| >= 0.02 rad/s).
    (
        proptest::array::uniform6(-0.3..0.3f64),
        prop_oneof![-1.0..-0.02f64, 0.02..1.0f64],
        prop_oneof![-1.0..-0.02f64, 0.02..1.0f64],
    )
        .prop_map(|(a, d1, d2)| {
            SVector::<f64, 8>::from([a[0], a[1], a[2], a[3], a[4], d1, a[5], d2])
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(0xad), ..ProptestConfig::default() })]

    /// Guards symbolic differentiation: the generated Jacobian equals num-dual's to 1e-12
    /// (relative to the largest entry) and central differences of `rhs` to 1e-6.
    #[test]
    fn estm_jacobian_matches_ad_and_finite_differences(x in state(), u in -0.5..0.5f64, vx in 10.0..60.0f64) {
        let mut p = estm();
        p.vx = vx;
        let uu = SVector::<f64, 1>::new(u);
        let j = macro_path::Estm::jacobian(&x, &uu, &p);
        let jad = jacobian_by_ad(&x, u, &p);
        let scale = jad.amax().max(1.0);
        prop_assert!((j - jad).amax() <= 1e-12 * scale, "AD: max diff {:e}, scale {:e}", (j - jad).amax(), scale);
        let mut jfd = SMatrix::<f64, 8, 8>::zeros();
        for k in 0..8 {
            let h = 1e-6 * x[k].abs().max(1e-2);
            let mut xp = x;
            let mut xm = x;
            xp[k] += h;
            xm[k] -= h;
            let col = (macro_path::Estm::rhs(&xp, &uu, &p) - macro_path::Estm::rhs(&xm, &uu, &p)) / (2.0 * h);
            jfd.set_column(k, &col);
        }
        prop_assert!((j - jfd).amax() <= 1e-6 * scale, "FD: max diff {:e}, scale {:e}", (j - jfd).amax(), scale);
    }

    /// Guards "one code path": the macro and the checked-in generated files agree bitwise.
    #[test]
    fn macro_path_equals_file_path(x in proptest::array::uniform8(-0.3..0.3f64), u in -0.5..0.5f64, vx in 5.0..60.0f64) {
        let mut p = estm();
        p.vx = vx;
        let pv = p.to_array();
        same_through_trait(&macro_path::Estm, &ctc_models::estm::Estm, &x, &[u], &pv);
        same_through_trait(&macro_path::EstmPrinted, &ctc_models::estm_printed::EstmPrinted, &x, &[u], &pv);
        let pairs = params_file("pacejka_stm.toml");
        let pairs: Vec<(&str, f64)> = pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let mut q = macro_path::PacejkaStmParams::from_pairs(&pairs).expect("pacejka params");
        q.V = vx;
        same_through_trait(&macro_path::PacejkaStm, &ctc_models::pacejka_stm::PacejkaStm, &x[..4], &[], &q.to_array());
        let pairs = params_file("trailer_ex14.toml");
        let pairs: Vec<(&str, f64)> = pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let t = macro_path::TrailerEx14Params::from_pairs(&pairs).expect("trailer params");
        same_through_trait(&macro_path::TrailerEx14, &ctc_models::trailer_ex14::TrailerEx14, &x[..4], &[], &t.to_array());
        // The models written from energies (issue 11): Lagrange's equations derived alike.
        same_through_trait(&macro_path::PacejkaLagrange, &ctc_models::pacejka_lagrange::PacejkaLagrange, &x[..5], &[], &q.to_array());
        same_through_trait(&macro_path::TrailerEx14Lagrange, &ctc_models::trailer_ex14_lagrange::TrailerEx14Lagrange, &x[..4], &[], &t.to_array());
    }
}

/// Guards the switching-point rule (docs/models.md §2): at dphi = 0 the roll-damper slope is
/// w² (F'reb(0) + F'comp(0)), the mean of the one-sided derivatives, not the rebound slope.
#[test]
fn damper_moment_slope_at_zero_uses_both_branches() {
    let p = estm();
    let x = SVector::<f64, 8>::zeros();
    let u = SVector::<f64, 1>::zeros();
    let dr = macro_path::Estm::residual_jacobian(&x, &u, &p);
    // Row of eq. (3) after elimination is row index 5 (der(theta_h), der(phi1), der(phi2),
    // then (1'),(2),(3)...) minus the pivot row removed; find the dphi1 entry through R itself:
    // one-sided secant slopes of R in dphi1 at 0 must average to the symbolic derivative.
    let h = 1e-7;
    let mut xp = x;
    xp[5] = h;
    let mut xm = x;
    xm[5] = -h;
    let rp = macro_path::Estm::residual(&xp, &u, &p);
    let rm = macro_path::Estm::residual(&xm, &u, &p);
    let r0 = macro_path::Estm::residual(&x, &u, &p);
    for i in 0..8 {
        let right = (rp[i] - r0[i]) / h;
        let left = (r0[i] - rm[i]) / h;
        let mean = 0.5 * (right + left);
        assert!(
            (dr[(i, 5)] - mean).abs() <= 1e-5 * dr[(i, 5)].abs().max(1.0),
            "row {i}: symbolic {} vs one-sided mean {mean}",
            dr[(i, 5)]
        );
    }
    // And the roll moment itself is smooth there: F'(0) = D C B (1 + K) per branch, so the
    // slope of w (F(w ω) − F(−w ω)) is w² (D_r C_r B_r + D_c C_c B_c).
    let slope = p.w1
        * p.w1
        * (p.d1r_D * p.d1r_C * p.d1r_B * (1.0 + p.d1r_K)
            + p.d1c_D * p.d1c_C * p.d1c_B * (1.0 + p.d1c_K));
    let found = (0..8).any(|i| (dr[(i, 5)].abs() - slope).abs() <= 1e-9 * slope);
    assert!(found, "no residual row has the damper slope {slope}: {dr}");
    let _ = Dual64::from(0.0).re();
}
