//! Benchmarks of the symbolic engine and of the code it emits, on the ESTM (`models/estm.ctc`):
//!
//! - `expand/estm`: DSL tokens to emitted Rust tokens (`codegen::expand`: parse, lower, derive,
//!   CSE, emit), the work the `model!` macro does per build; target under 50 ms;
//! - `expand/estm+format`: the same plus `prettyplease` formatting, the work of the generator;
//! - `estm/rhs` and `estm/jacobian`: one call of the generated `ctc_models::estm::Estm::rhs` /
//!   `jacobian` at a non-trivial state (every state non-zero, the dampers off their switching
//!   point), with the parameters of `models/estm.toml`; and, to split those figures, the
//!   generated `residual` / `residual_jacobian` alone (without building `A` and solving);
//! - `estm/rhs_prepared` and `estm/jacobian_prepared`: the same calls through the model
//!   prepared at those parameters (`Estm::prepare(&p)`, issue 16: parameter-only
//!   subexpressions and the factorised mass-matrix block computed once, outside the loop), and
//!   `estm/prepare`, the preparation itself;
//!
//! - `scale/polynomial_8000` and `scale/fn_chain_30`: `codegen::expand` of a model whose one
//!   equation is a polynomial of 8,000 terms, and of one calling a chain of 30 functions that
//!   each call the previous one twice (`f_k(x) = f_{k-1}(x) + f_{k-1}(x)`): work that must grow
//!   as n log n and linearly in the DAG size (once quadratic and exponential).
//!
//! Run: `cargo bench -p codegen --bench expand -- --warm-up-time 1 --measurement-time 3`.

use codegen::generate::{file_resolver, format_items, read_tokens, workspace_root};
use codegen::{EmitOptions, Expansion};
use criterion::{Criterion, criterion_group, criterion_main};
use ctc_models::estm::{Estm, EstmParams};
use nalgebra::SVector;
use std::hint::black_box;

/// The ESTM parameters of `models/estm.toml` (every top-level number, by name).
fn estm_params() -> EstmParams {
    let pairs = ctc_test_support::model_params("estm");
    let p = EstmParams::from_pairs(&ctc_test_support::as_str_pairs(&pairs))
        .unwrap_or_else(|e| panic!("models/estm.toml: {e}"));
    p.validate()
        .unwrap_or_else(|e| panic!("models/estm.toml: {e}"));
    p
}

fn bench_expand(c: &mut Criterion) {
    let path = workspace_root().join("models/estm.ctc");
    let tokens = read_tokens(&path).unwrap_or_else(|e| panic!("{e}"));
    let dir = path.parent().expect("models/").to_path_buf();
    let opts = EmitOptions {
        serde_feature: true,
    };
    let expand = || {
        let mut resolve = file_resolver(dir.clone());
        match codegen::expand(tokens.clone(), &mut resolve, &opts) {
            Expansion::Ok(t) => t,
            Expansion::Err(d, _) => panic!("{}:\n{d}", path.display()),
        }
    };
    let mut group = c.benchmark_group("expand");
    group.sample_size(20);
    group.bench_function("estm", |b| b.iter(|| black_box(expand())));
    group.bench_function("estm+format", |b| {
        b.iter(|| black_box(format_items(expand()).unwrap_or_else(|e| panic!("{e}"))))
    });
    group.finish();
}

fn bench_eval(c: &mut Criterion) {
    let p = estm_params();
    // vy1, r1, theta_h, dtheta_h, phi1, dphi1, phi2, dphi2: a moderate swaying state with the
    // car's roll rate in rebound and the trailer's in compression.
    let x = SVector::<f64, 8>::from([0.3, 0.05, 0.02, -0.04, 0.01, 0.08, -0.015, -0.06]);
    let u = SVector::<f64, 1>::from([0.02]);
    let f = Estm::rhs(&x, &u, &p);
    assert!(
        f.iter().all(|v| v.is_finite()),
        "rhs at the bench state: {f}"
    );
    let mut group = c.benchmark_group("estm");
    group.bench_function("rhs", |b| {
        b.iter(|| Estm::rhs(black_box(&x), black_box(&u), black_box(&p)))
    });
    group.bench_function("jacobian", |b| {
        b.iter(|| Estm::jacobian(black_box(&x), black_box(&u), black_box(&p)))
    });
    // The parts: the straight-line residual code, and the mass-matrix solve both add on top.
    group.bench_function("residual", |b| {
        b.iter(|| Estm::residual(black_box(&x), black_box(&u), black_box(&p)))
    });
    group.bench_function("residual_jacobian", |b| {
        b.iter(|| Estm::residual_jacobian(black_box(&x), black_box(&u), black_box(&p)))
    });
    let prepared = Estm::prepare(&p);
    assert_eq!(prepared.rhs(&x, &u), f, "prepared rhs at the bench state");
    group.bench_function("rhs_prepared", |b| {
        b.iter(|| black_box(&prepared).rhs(black_box(&x), black_box(&u)))
    });
    group.bench_function("jacobian_prepared", |b| {
        b.iter(|| black_box(&prepared).jacobian(black_box(&x), black_box(&u)))
    });
    group.bench_function("prepare", |b| b.iter(|| Estm::prepare(black_box(&p))));
    group.finish();
}

fn bench_scale(c: &mut Criterion) {
    use std::str::FromStr;
    let poly: Vec<String> = (0..8000)
        .map(|i| format!("{}.25 * x^{}", i + 1, i + 2))
        .collect();
    let polynomial = format!(
        "model Poly {{ params {{ a }} states {{ x, v }} der(x) == v; der(v) == -a * x + {}; }}",
        poly.join(" + ")
    );
    let mut fns = String::from("fn f0(x) { sin(x) + x }");
    for k in 1..=30 {
        fns.push_str(&format!(" fn f{k}(x) {{ f{}(x) + f{}(x) }}", k - 1, k - 1));
    }
    let chain = format!("model Chain {{ {fns} states {{ x }} der(x) == -f30(x); }}");
    let opts = EmitOptions::default();
    let mut group = c.benchmark_group("scale");
    group.sample_size(10);
    for (name, src) in [("polynomial_8000", polynomial), ("fn_chain_30", chain)] {
        let tokens = proc_macro2::TokenStream::from_str(&src).expect("tokenizes");
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut no_includes = |p: &str| Err(format!("no includes (asked for {p})"));
                match codegen::expand(tokens.clone(), &mut no_includes, &opts) {
                    Expansion::Ok(t) => black_box(t),
                    Expansion::Err(d, _) => panic!("{name}:\n{d}"),
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_expand, bench_eval, bench_scale);
criterion_main!(benches);
