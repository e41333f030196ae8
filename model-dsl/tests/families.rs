//! Indexed families through the macro: one template (`models/road_train.ctc`) instantiated at
//! several sizes by `include "..." with N = ... as Name;` without copying the source, each
//! instance equal bitwise to the run-time model of the same source at the same `N`; and the
//! spec's spring chain written with `for`/`sum` in Newton form, and verbatim from its energies.

use codegen::tape::RuntimeModel;
use ctc_runtime::Model;
use std::path::Path;

model_dsl::model! { include "../models/road_train.ctc"; }
model_dsl::model! { include "../models/road_train.ctc" with N = 1 as RoadTrain1; }
model_dsl::model! { include "../models/road_train.ctc" with N = 4 as RoadTrain4; }

model_dsl::model! {
    /// N masses in a row between two walls, springs between neighbours, dampers to ground: the
    /// spec's SpringChain in Newton form (the verbatim Lagrange form is in `verbatim` below).
    pub model SpringChain {
        const N = 4;
        params { m[1..=N], k[1..=N+1], c[1..=N] }
        states { x[1..=N], v[1..=N] }
        inputs { F }
        // Spring force on mass i from the spring to its left (the wall for i = 1).
        let S[1] = k[1] * x[1];
        for i in 2..=N { let S[i] = k[i] * (x[i] - x[i-1]); }
        let S[N+1] = -k[N+1] * x[N];
        let Fin[1] = F;
        for i in 2..=N { let Fin[i] = 0; }
        for i in 1..=N {
            der(x[i]) == v[i];
            m[i] * der(v[i]) == S[i+1] - S[i] - c[i] * v[i] + Fin[i];
        }
        for i in 1..=N { require m[i] > 0, "masses must be positive"; }
        require sum(i in 1..=N, c[i]) >= 0, "the dampers take energy out in all";
    }
}

fn runtime(n: usize) -> RuntimeModel {
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/road_train.ctc"
    ));
    let src = std::fs::read_to_string(path).expect("road_train.ctc");
    RuntimeModel::from_source_with(&src, path, &[("N".into(), n as f64)])
        .unwrap_or_else(|d| panic!("{d}"))
}

/// `rhs` and Jacobian at a point, through the trait.
fn evaluate(m: &dyn Model, x: &[f64], p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let (mut r, mut j) = (vec![0.0; n], vec![0.0; n * n]);
    m.rhs(x, &[], p, &mut r);
    m.jacobian(x, &[], p, &mut j);
    (r, j)
}

/// Guards `include ... with N = ... as Name`: the instances have 2N + 2 states and N hitch
/// forces, and each equals (bitwise) the run-time model derived from the same file at the same
/// N, and the shipped instance the generated `road_train`.
#[test]
fn one_template_instantiated_at_several_sizes_equals_the_runtime_model() {
    let cases: [(&dyn Model, usize); 3] = [(&RoadTrain1, 1), (&RoadTrain, 2), (&RoadTrain4, 4)];
    for (m, n) in cases {
        let info = m.info();
        assert_eq!(info.n(), 2 * n + 2, "N = {n}");
        assert_eq!(info.ny(), n, "N = {n}");
        let rt = runtime(n);
        assert_eq!(rt.info().params, info.params, "N = {n}");
        let p: Vec<f64> = (0..info.np()).map(|k| 1.0 + 0.1 * k as f64).collect();
        let x: Vec<f64> = (0..info.n()).map(|k| 0.01 * (k as f64 - 2.0)).collect();
        assert_eq!(evaluate(m, &x, &p), evaluate(&rt, &x, &p), "N = {n}");
    }
    assert_eq!(RoadTrain4::N, 10);
    assert_eq!(RoadTrain.info(), ctc_models::road_train::RoadTrain.info());
}

/// Guards the spring chain in Newton form: its stiffness matrix is the tridiagonal one of a
/// chain between walls (row i: −(k_i + k_{i+1}) on the diagonal, k_{i+1} right, k_i left, over
/// m_i), and the force enters the first mass only.
#[test]
fn spring_chain_in_newton_form_has_the_tridiagonal_stiffness() {
    let n = SpringChain::N / 2;
    assert_eq!(n, 4);
    let mut p = SpringChainParams::from_array([0.0; SpringChain::NP]);
    for i in 1..=4 {
        p.set(&format!("m{i}"), f64::from(i)).unwrap();
        p.set(&format!("c{i}"), 0.5).unwrap();
    }
    for i in 1..=5 {
        p.set(&format!("k{i}"), 10.0 * f64::from(i)).unwrap();
    }
    assert!(p.validate().is_ok());
    let x = nalgebra::SVector::<f64, 8>::zeros();
    let u = nalgebra::SVector::<f64, 1>::zeros();
    let j = SpringChain::jacobian(&x, &u, &p);
    for i in 0..4 {
        let (m, kl, kr) = ((i + 1) as f64, 10.0 * (i + 1) as f64, 10.0 * (i + 2) as f64);
        assert_eq!(j[(i, 4 + i)], 1.0);
        assert!((j[(4 + i, i)] + (kl + kr) / m).abs() < 1e-12, "{j}");
        if i > 0 {
            assert!((j[(4 + i, i - 1)] - kl / m).abs() < 1e-12, "{j}");
        }
        if i < 3 {
            assert!((j[(4 + i, i + 1)] - kr / m).abs() < 1e-12, "{j}");
        }
        assert!((j[(4 + i, 4 + i)] + 0.5 / m).abs() < 1e-12, "{j}");
    }
    let b = SpringChain::input_jacobian(&x, &u, &p);
    assert_eq!(b[(4, 0)], 1.0);
    assert!((5..8).all(|r| b[(r, 0)] == 0.0), "{b}");
}

/// The spec's second example, verbatim (energies and families together).
mod verbatim {
    model_dsl::model! {
        /// N masses in a row between two walls, springs between neighbours, dampers to ground.
        pub model SpringChain {
            const N = 4;
            params { m[1..=N], k[1..=N+1], c[1..=N] }
            coordinates { x[1..=N] }
            inputs { F }
            kinetic sum(i in 1..=N, 1/2 * m[i] * der(x[i])^2);
            potential 1/2 * k[1] * x[1]^2 + 1/2 * k[N+1] * x[N]^2;
            for i in 1..=N-1 {
                potential 1/2 * k[i+1] * (x[i+1] - x[i])^2;
            }
            dissipation sum(i in 1..=N, 1/2 * c[i] * der(x[i])^2);
            virtual_work F * delta(x[1]);
            for i in 1..=N { require m[i] > 0, "masses must be positive"; }
        }
    }
}

/// Guards the spec's second example: it compiles verbatim (coordinates, energies and a `for`
/// of `potential`s from one family), its states are `x1, x1_dot, …, x4, x4_dot`, and its
/// Jacobian and input Jacobian equal the Newton-form chain's under that reordering of the
/// states, at random parameters (seeded) and a non-zero state.
#[test]
fn spec_example_spring_chain_compiles_verbatim_and_equals_the_newton_form() {
    use verbatim::{SpringChain as Lag, SpringChainParams as LagParams};
    assert_eq!(
        Lag::STATES,
        [
            "x1", "x1_dot", "x2", "x2_dot", "x3", "x3_dot", "x4", "x4_dot"
        ]
    );
    assert_eq!(LagParams::NAMES, SpringChainParams::NAMES);
    // Lagrange state 2i is Newton state i (x_i), 2i+1 is Newton state 4+i (v_i).
    let newton_of = |s: usize| {
        if s.is_multiple_of(2) {
            s / 2
        } else {
            4 + s / 2
        }
    };
    let mut seed = 0x5eed_u64;
    let mut next = || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        0.5 + (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..8 {
        let values: Vec<f64> = (0..SpringChain::NP).map(|_| next()).collect();
        let mut pn = SpringChainParams::from_array([0.0; SpringChain::NP]);
        let mut pl = LagParams::from_array([0.0; SpringChain::NP]);
        for (name, v) in SpringChainParams::NAMES.iter().zip(&values) {
            pn.set(name, *v).unwrap();
            pl.set(name, *v).unwrap();
        }
        let xl = nalgebra::SVector::<f64, 8>::from_fn(|i, _| 0.1 * (i as f64 + 1.0));
        let xn = nalgebra::SVector::<f64, 8>::from_fn(|i, _| {
            xl[(0..8).find(|&s| newton_of(s) == i).unwrap()]
        });
        let u = nalgebra::SVector::<f64, 1>::from_element(0.3);
        let (jl, jn) = (
            Lag::jacobian(&xl, &u, &pl),
            SpringChain::jacobian(&xn, &u, &pn),
        );
        let (bl, bn) = (
            Lag::input_jacobian(&xl, &u, &pl),
            SpringChain::input_jacobian(&xn, &u, &pn),
        );
        for r in 0..8 {
            for c in 0..8 {
                let (a, b) = (jl[(r, c)], jn[(newton_of(r), newton_of(c))]);
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                    "J[{r},{c}]: {a} vs {b}"
                );
            }
            let (a, b) = (bl[(r, 0)], bn[(newton_of(r), 0)]);
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "B[{r}]: {a} vs {b}"
            );
        }
    }
}
