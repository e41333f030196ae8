//! Benchmarks of the run-time models (`codegen::tape::RuntimeModel`) on the ESTM
//! (`models/estm.ctc`), against the generated code (`ctc_models::estm::Estm`):
//!
//! - `tape/derive+build/estm`: the file's text to a ready `RuntimeModel` (tokenize, parse,
//!   lower, derive, CSE, compile the programs) — the start-up work of `ctc` on a model file;
//! - `tape/rhs`, `tape/jacobian`: one call through `ctc_runtime::Model` of the run-time model,
//!   and of the generated model through the same trait (`generated/…`, the way the analysis
//!   calls both) and through its inherent statically sized functions (`generated-inherent/…`),
//!   at the state and parameters of `codegen/benches/expand.rs`.
//!
//! Run: `cargo bench -p codegen --bench tape -- --warm-up-time 1 --measurement-time 3`.

use codegen::generate::workspace_root;
use codegen::tape::RuntimeModel;
use criterion::{Criterion, criterion_group, criterion_main};
use ctc_models::estm::{Estm, EstmParams};
use ctc_runtime::Model;
use nalgebra::SVector;
use std::hint::black_box;

/// The ESTM parameters of `models/estm.toml`, in declaration order.
fn estm_params() -> Vec<f64> {
    let pairs = ctc_test_support::model_params("estm");
    ctc_test_support::in_order(&pairs, EstmParams::NAMES.iter().copied())
}

fn bench(c: &mut Criterion) {
    let path = workspace_root().join("models/estm.ctc");
    let src = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let build = || {
        RuntimeModel::from_source(&src, &path)
            .unwrap_or_else(|d| panic!("{}:\n{d}", path.display()))
    };
    let rt = build();
    for (f, len) in rt.program_sizes() {
        eprintln!("estm {f}: {len} instructions");
    }
    let p = estm_params();
    let x = [0.3, 0.05, 0.02, -0.04, 0.01, 0.08, -0.015, -0.06];
    let u = [0.02];
    let (xs, us, ps) = (
        SVector::<f64, 8>::from(x),
        SVector::<f64, 1>::from(u),
        EstmParams::from_slice(&p),
    );
    let mut out = [0.0; 8];
    rt.rhs(&x, &u, &p, &mut out);
    assert_eq!(out, *Estm::rhs(&xs, &us, &ps).as_slice(), "same rhs");
    let mut jac = [0.0; 64];

    let mut group = c.benchmark_group("tape");
    group.sample_size(20);
    group.bench_function("derive+build/estm", |b| b.iter(|| black_box(build())));
    group.finish();

    let mut group = c.benchmark_group("tape");
    let generated: &dyn Model = &Estm;
    group.bench_function("rhs/runtime", |b| {
        b.iter(|| rt.rhs(black_box(&x), black_box(&u), black_box(&p), &mut out))
    });
    group.bench_function("rhs/generated", |b| {
        b.iter(|| generated.rhs(black_box(&x), black_box(&u), black_box(&p), &mut out))
    });
    group.bench_function("rhs/generated-inherent", |b| {
        b.iter(|| Estm::rhs(black_box(&xs), black_box(&us), black_box(&ps)))
    });
    group.bench_function("jacobian/runtime", |b| {
        b.iter(|| rt.jacobian(black_box(&x), black_box(&u), black_box(&p), &mut jac))
    });
    group.bench_function("jacobian/generated", |b| {
        b.iter(|| generated.jacobian(black_box(&x), black_box(&u), black_box(&p), &mut jac))
    });
    group.bench_function("jacobian/generated-inherent", |b| {
        b.iter(|| Estm::jacobian(black_box(&xs), black_box(&us), black_box(&ps)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
