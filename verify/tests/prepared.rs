//! Staged evaluation (issue 16): every shipped model prepared at a parameter set
//! (`Model::prepare`, the generated `<Name>::prepare`) evaluates `rhs`, `jacobian`,
//! `input_jacobian` and `outputs` bitwise as the unprepared functions do, at seeded random
//! states, inputs and parameter sets. The tolerance is zero: the prepared bodies perform the
//! unprepared operations in the same order (codegen/src/emit/prepared.rs), so any difference,
//! even of one ulp, is a defect.

use ctc_models::estm::{Estm, EstmParams};
use ctc_runtime::Model;
use ctc_test_support::Rng;
use nalgebra::SVector;

/// The default parameters of the shipped model `name` (its `DEFAULT_PARAMS` file), in the
/// model's order.
fn default_params(name: &str, model: &dyn Model) -> Vec<f64> {
    let text = ctc_models::default_params(name).unwrap_or_else(|| panic!("{name}: no parameters"));
    let pairs = ctc_test_support::text_pairs(text, &format!("the default parameters of `{name}`"));
    ctc_test_support::in_order(&pairs, model.info().params.iter().map(|p| p.name))
}

/// Bitwise equality, NaN equal to NaN (a singular mass matrix writes NaN on both paths).
fn same_bits(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()),
            "{what}[{i}]: prepared {x:e} ({:#018x}) vs unprepared {y:e} ({:#018x})",
            x.to_bits(),
            y.to_bits()
        );
    }
}

/// Compares the prepared and the unprepared paths of `model` at `p` over `states` random
/// states and inputs.
fn compare(name: &str, model: &dyn Model, p: &[f64], rng: &mut Rng, states: usize) {
    let info = model.info();
    let (n, nu, ny) = (info.n(), info.nu(), info.ny());
    let prepared = model.prepare(p);
    for k in 0..states {
        // Every other state near the equilibrium (small angles, slow damper strokes), the rest
        // large, so both sides of every piecewise term are taken.
        let scale = if k % 2 == 0 { 0.05 } else { 1.5 };
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-scale, scale)).collect();
        let u: Vec<f64> = (0..nu).map(|_| rng.uniform(-0.1, 0.1)).collect();
        let at = format!("{name} state {k}");
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        prepared.rhs(&x, &u, &mut a);
        model.rhs(&x, &u, p, &mut b);
        same_bits(&format!("{at}: rhs"), &a, &b);
        let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
        prepared.jacobian(&x, &u, &mut a);
        model.jacobian(&x, &u, p, &mut b);
        same_bits(&format!("{at}: jacobian"), &a, &b);
        let (mut a, mut b) = (vec![0.0; n * nu], vec![0.0; n * nu]);
        prepared.input_jacobian(&x, &u, &mut a);
        model.input_jacobian(&x, &u, p, &mut b);
        same_bits(&format!("{at}: input_jacobian"), &a, &b);
        let (mut a, mut b) = (vec![0.0; ny], vec![0.0; ny]);
        prepared.outputs(&x, &u, &mut a);
        model.outputs(&x, &u, p, &mut b);
        same_bits(&format!("{at}: outputs"), &a, &b);
    }
}

/// Guards the staged evaluation of issue 16: every shipped model, at its default parameters
/// and at 4 random perturbations of them (each parameter scaled by a factor in [0.8, 1.2]),
/// 250 states each: the prepared model is the unprepared one bitwise.
#[test]
fn prepared_models_equal_the_unprepared_ones_bitwise() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    assert!(ctc_models::MODELS.len() >= 10, "every shipped model");
    for &(name, model) in ctc_models::MODELS {
        let p0 = default_params(name, model);
        compare(name, model, &p0, &mut rng, 250);
        for j in 0..4 {
            let p: Vec<f64> = p0.iter().map(|v| v * rng.uniform(0.8, 1.2)).collect();
            compare(
                &format!("{name} (parameters {j})"),
                model,
                &p,
                &mut rng,
                250,
            );
        }
    }
}

/// The statically typed API: `Estm::prepare(&p)` and its methods equal `Estm::rhs(x, u, p)`
/// and the others bitwise, and it keeps the parameters it was prepared at.
#[test]
fn estm_prepare_equals_the_unprepared_functions() {
    let p0 = default_params("estm", &Estm);
    let p = EstmParams::from_slice(&p0);
    let prepared = Estm::prepare(&p);
    assert_eq!(prepared.params(), &p);
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    for _ in 0..500 {
        let x = SVector::<f64, 8>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let u = SVector::<f64, 1>::from_fn(|_, _| rng.uniform(-0.1, 0.1));
        same_bits(
            "rhs",
            prepared.rhs(&x, &u).as_slice(),
            Estm::rhs(&x, &u, &p).as_slice(),
        );
        same_bits(
            "residual",
            prepared.residual(&x, &u).as_slice(),
            Estm::residual(&x, &u, &p).as_slice(),
        );
        same_bits(
            "jacobian",
            prepared.jacobian(&x, &u).as_slice(),
            Estm::jacobian(&x, &u, &p).as_slice(),
        );
        same_bits(
            "input_jacobian",
            prepared.input_jacobian(&x, &u).as_slice(),
            Estm::input_jacobian(&x, &u, &p).as_slice(),
        );
        same_bits(
            "outputs",
            prepared.outputs(&x, &u).as_slice(),
            Estm::outputs(&x, &u, &p).as_slice(),
        );
    }
}

/// The default `Model::prepare` (run-time models, hand-written models): it forwards to the
/// model's own functions, so a run-time ESTM prepared equals itself unprepared.
#[test]
fn runtime_model_default_prepare_forwards() {
    let path = verify::models_dir().join("estm.ctc");
    let src = std::fs::read_to_string(&path).expect("estm.ctc");
    let rt = codegen::tape::RuntimeModel::from_source(&src, &path).expect("derive");
    let p = default_params("estm", &Estm);
    let mut rng = Rng(7);
    compare("run-time estm", &rt, &p, &mut rng, 50);
}
