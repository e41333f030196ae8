//! A driver for profiling the ESTM eigen sweep outside criterion (perf, callgrind): the sweep
//! of `benches/linear.rs` (10,000 speeds 10–61 m/s, `models/estm.toml`), run `N` times
//! (first argument, default 1).
//!
//! `valgrind --tool=callgrind target/release/examples/estm_sweep 1` counts the instructions of
//! one sweep plus the start-up; the difference of the counts for 2 and 1 sweeps is one sweep.

use std::hint::black_box;

use ctc::linear::{eigen_sweep, linspace};
use ctc_runtime::Model;

fn main() {
    let runs: usize = std::env::args().nth(1).map_or(1, |a| {
        a.parse().expect("the first argument is a number of runs")
    });
    let estm: &dyn Model = &ctc_models::estm::Estm;
    let path = format!("{}/models/estm.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).expect("the parameter file is shipped");
    let table: toml::Table = text.parse().expect("the parameter file is TOML");
    let p: Vec<f64> = estm
        .info()
        .params
        .iter()
        .map(|q| match &table[q.name] {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => panic!("{} = {other:?} is not a number", q.name),
        })
        .collect();
    let speeds = linspace(10.0, 61.0, 10_000, "speeds").unwrap();
    let mut modes = 0;
    for _ in 0..runs {
        let out = eigen_sweep(estm, black_box(&p), black_box(&speeds)).unwrap();
        modes += out.iter().map(|pt| pt.modes.len()).sum::<usize>();
    }
    println!("{runs} sweeps, {modes} modes");
}
