//! Benchmark of `ctc robust`'s engine: Monte Carlo samples of the ESTM's critical speed (m2,
//! lh2 and the trailer axle stiffness varied ±10 %), on the global rayon pool. Issue 14's
//! target is 100,000 samples in under 10 s on 2 cores (BENCHMARKS.md). `robust/estm monte
//! carlo, 1000 samples, eigenvalue path` is the same 1,000 samples solved by
//! `critical_speeds(..).first()` (the path before the Hurwitz scan), for the before/after
//! ratio in the same run.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ctc::linear::{
    CriticalSettings, Dist, Progress, Variation, critical_speeds, draw, monte_carlo,
};
use ctc::registry::Registry;
use rayon::prelude::*;

fn bench(c: &mut Criterion) {
    let registry = Registry::shipped();
    let entry = registry.get("estm").expect("estm");
    let params = entry.params(None, &[]).expect("default parameters");
    let p = params.values().to_vec();
    let info = entry.model.info();
    let vary = |name: &str| {
        let v = p[info.param_index(name).expect("parameter")];
        Variation {
            param: name.to_owned(),
            dist: Dist::Uniform {
                lo: 0.9 * v,
                hi: 1.1 * v,
            },
        }
    };
    let variations = [vary("m2"), vary("lh2"), vary("Cr2")];
    let settings = CriticalSettings::default();
    let run = |samples: usize| {
        monte_carlo(
            entry.model,
            black_box(&p),
            &variations,
            samples,
            7,
            &settings,
            Progress::Silent,
        )
        .unwrap()
    };
    let mut group = c.benchmark_group("robust");
    group.sample_size(10);
    group.bench_function("estm monte carlo, 1000 samples", |b| b.iter(|| run(1000)));
    let indices: Vec<usize> = variations
        .iter()
        .map(|v| info.param_index(&v.param).unwrap())
        .collect();
    group.bench_function("estm monte carlo, 1000 samples, eigenvalue path", |b| {
        b.iter(|| {
            (0..1000u64)
                .into_par_iter()
                .map(|i| {
                    let mut q = p.clone();
                    for (&k, x) in indices.iter().zip(draw(7, i, &variations)) {
                        q[k] = x;
                    }
                    critical_speeds(entry.model, &q, &settings)
                        .unwrap()
                        .first()
                        .map(|c| c.speed)
                })
                .collect::<Vec<_>>()
        })
    });
    group.bench_function("estm monte carlo, 100000 samples", |b| {
        b.iter(|| run(100_000))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
