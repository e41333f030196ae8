//! Benchmarks of the linear analysis on the shipped models: the eigen-analysis (values,
//! vectors, labels, tracking) of `estm` at 10,000 speeds on one thread (target ≤ 50 ms; issue
//! 16: ≤ 25 ms), the same with the model's Jacobian at every speed (the path before the speed
//! form, for the before/after ratio in one binary), one
//! critical-speed solve of `estm` with default settings (target ≤ 1 ms), and a 200 × 200
//! stability map of `pacejka_stm` over speed and caravan axle stiffness (target ≤ 1 s on
//! 2 cores).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ctc::linear::{
    Axis, EigenSettings, JacobianSource, critical_speed, eigen_sweep, eigen_sweep_with, linspace,
    stability_map,
};
use ctc_runtime::Model;

/// The parameter file `models/<name>.toml` in the model's parameter order.
fn params(model: &dyn Model, name: &str) -> Vec<f64> {
    let pairs = ctc_test_support::model_params(name);
    ctc_test_support::in_order(&pairs, model.info().params.iter().map(|p| p.name))
}

fn bench(c: &mut Criterion) {
    let estm: &dyn Model = &ctc_models::estm::Estm;
    let p = params(estm, "estm");
    // The paper's Fig. 3 range, 36-220 km/h.
    let speeds = linspace(10.0, 61.0, 10_000, "speeds").unwrap();
    c.bench_function("estm eigen sweep, 10k speeds, 1 thread", |b| {
        b.iter(|| eigen_sweep(estm, black_box(&p), black_box(&speeds)).unwrap())
    });
    let model_path = EigenSettings {
        jacobian: JacobianSource::Model,
        ..EigenSettings::default()
    };
    c.bench_function(
        "estm eigen sweep, 10k speeds, 1 thread, model Jacobians",
        |b| {
            b.iter(|| {
                eigen_sweep_with(estm, black_box(&p), black_box(&speeds), &model_path).unwrap()
            })
        },
    );
    c.bench_function("estm critical speed (default settings)", |b| {
        b.iter(|| critical_speed(estm, black_box(&p)).unwrap())
    });

    let stm: &dyn Model = &ctc_models::pacejka_stm::PacejkaStm;
    let q = params(stm, "pacejka_stm");
    let x = Axis::linspace("V", 0.5, 50.0, 200).unwrap();
    let y = Axis::linspace("C3", 500.0, 100_000.0, 200).unwrap();
    let mut group = c.benchmark_group("maps");
    group.sample_size(10);
    group.bench_function("pacejka_stm map 200x200 (V x C3), rayon", |b| {
        b.iter(|| stability_map(stm, black_box(&q), &x, &y).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
