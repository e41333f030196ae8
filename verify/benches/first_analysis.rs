//! The start-up cost of analysing a model file at run time: `models/estm.ctc` read, derived and
//! compiled to a `codegen::tape::RuntimeModel`, then its first analysis (`ctc::linear::
//! critical_speed` with the default settings at the shipped parameters) — against the same
//! analysis of the generated `ctc_models::estm::Estm`. Target: derive + first analysis < 50 ms.
//!
//! Run: `cargo bench -p verify --bench first_analysis -- --warm-up-time 1 --measurement-time 5`.

use codegen::tape::RuntimeModel;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let registry = ctc::registry::Registry::shipped();
    let entry = registry.get("estm").expect("estm is shipped");
    let p = entry.params(None, &[]).expect("default parameters");
    let p = p.values().to_vec();
    let path = verify::models_dir().join("estm.ctc");
    let mut group = c.benchmark_group("first_analysis");
    group.sample_size(20);
    group.bench_function(
        "estm/runtime (read + derive + build + critical_speed)",
        |b| {
            b.iter(|| {
                let src = std::fs::read_to_string(&path).expect("estm.ctc");
                let m = RuntimeModel::from_source(&src, &path).expect("derives");
                black_box(ctc::linear::critical_speed(&m, &p).expect("analysis"))
            })
        },
    );
    group.bench_function("estm/generated (critical_speed)", |b| {
        b.iter(|| black_box(ctc::linear::critical_speed(entry.model, &p).expect("analysis")))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
