//! The run-time models (`codegen::tape::RuntimeModel`, every shipped `.ctc` file derived while
//! the test runs) through the analysis library: the same critical speeds as the generated
//! models (`ctc_models`), to 1e-10 relative, with the shipped default parameters.

use codegen::tape::RuntimeModel;
use ctc::linear::{CriticalSettings, critical_speeds};
use ctc_runtime::Model;

/// The run-time model of `models/NAME.ctc`.
fn runtime(name: &str) -> RuntimeModel {
    let path = verify::models_dir().join(format!("{name}.ctc"));
    let src = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    RuntimeModel::from_source(&src, &path).unwrap_or_else(|d| panic!("{}:\n{d}", path.display()))
}

/// Guards "results must equal the generated code's" for the analysis: every crossing of the
/// critical-speed search (overall, oscillatory, divergent) of every shipped model at its
/// default parameters, run once on the generated model and once on the run-time model through
/// `&dyn Model`, agrees in speed and frequency to 1e-10 relative.
#[test]
fn runtime_models_have_the_generated_critical_speeds() {
    let registry = ctc::registry::Registry::shipped();
    let mut compared = 0;
    for entry in registry.entries() {
        let p = entry
            .params(None, &[])
            .unwrap_or_else(|e| panic!("{}: {e}", entry.name));
        let p = p.values();
        let rt = runtime(entry.name);
        let rt_dyn: &dyn Model = &rt;
        let settings = CriticalSettings::default();
        let want = critical_speeds(entry.model, p, &settings)
            .unwrap_or_else(|e| panic!("{}: {e}", entry.name));
        let got = critical_speeds(rt_dyn, p, &settings)
            .unwrap_or_else(|e| panic!("{} (run time): {e}", entry.name));
        assert_eq!(got.stable_at_min, want.stable_at_min, "{}", entry.name);
        for (kind, a, b) in [
            ("overall", &got.crossings, &want.crossings),
            ("oscillatory", &got.oscillatory, &want.oscillatory),
            ("divergent", &got.divergent, &want.divergent),
        ] {
            assert_eq!(
                a.len(),
                b.len(),
                "{} {kind}: number of crossings",
                entry.name
            );
            for (x, y) in a.iter().zip(b) {
                let rel = |u: f64, v: f64| (u - v).abs() <= 1e-10 * v.abs().max(f64::MIN_POSITIVE);
                assert!(
                    rel(x.speed, y.speed) && rel(x.frequency_hz, y.frequency_hz),
                    "{} {kind}: run time {} m/s {} Hz vs generated {} m/s {} Hz",
                    entry.name,
                    x.speed,
                    x.frequency_hz,
                    y.speed,
                    y.frequency_hz
                );
                assert_eq!(x.kind, y.kind, "{} {kind}", entry.name);
                compared += 1;
            }
        }
    }
    assert!(compared > 0, "no crossing was compared");
}
