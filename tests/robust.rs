//! `ctc robust`'s engine (issue 14's tolerances): reproducible for a seed whatever the number of
//! threads, `require` violations counted, and the sample mean of a case whose critical speed is
//! linear in the varied parameter against the analytic mean.

use std::path::Path;

use codegen::tape::RuntimeModel;
use ctc::linear::{Dist, Outcome, Progress, Variation};
use ctc::registry::Registry;
use ctc::report;

/// `ẍ + (c − V) ẋ + x = 0`: a Hopf point at exactly `V = c`, so the critical speed is the
/// parameter `c` itself; `c ≤ 11` violates the `require`.
const LINEAR_HOPF: &str = r#"
model TestLinearHopf {
    params { c, V }
    speed V;
    states { x, y }
    require c > 11, "the test's admissible range";
    der(x) == y;
    der(y) == -x - (c - V) * y;
}
"#;

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a rayon pool")
        .install(f)
}

#[test]
fn robust_results_are_identical_with_one_and_two_threads() {
    // Guards the reproducibility contract: per-sample random streams seeded by (seed, index),
    // so the same seed gives bit-identical samples, outcomes and statistics on 1 and 2 threads.
    let registry = Registry::shipped();
    let entry = registry.get("estm").expect("estm");
    let params = entry.params(None, &[]).expect("default parameters");
    let p = params.values().to_vec();
    let info = entry.model.info();
    let m2 = p[info.param_index("m2").unwrap()];
    let variations = [
        Variation {
            param: "m2".into(),
            dist: Dist::Uniform {
                lo: 0.9 * m2,
                hi: 1.1 * m2,
            },
        },
        Variation {
            param: "lh2".into(),
            dist: Dist::Normal {
                mean: 5.073,
                sd: 0.1,
            },
        },
    ];
    let run = |threads| {
        in_pool(threads, || {
            report::robust(
                entry.model,
                "estm",
                &p,
                &variations,
                (40, 42),
                report::DEFAULT_RANGE,
                Some(110.0),
                Progress::Silent,
            )
            .expect("robust")
        })
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(one, two);
    assert_eq!(one.valid, 40);
    let stats = one.critical_kmh.expect("critical speeds");
    assert!(stats.q01 <= stats.q50 && stats.q50 <= stats.q99);
    // Another seed gives other samples.
    let other = in_pool(2, || {
        report::robust(
            entry.model,
            "estm",
            &p,
            &variations,
            (40, 43),
            report::DEFAULT_RANGE,
            None,
            Progress::Silent,
        )
        .expect("robust")
    });
    assert_ne!(one.run.draws, other.run.draws);
}

#[test]
fn robust_mean_of_a_linear_case_matches_the_analytic_value() {
    // Guards the statistics and the invalid count: with V_c = c exactly and c uniform on
    // [10, 20), the samples with c ≤ 11 are invalid (10 % expected) and the valid critical
    // speeds are uniform on (11, 20): mean 15.5 m/s = 55.8 km/h, sd 9/√12 m/s. The sample mean
    // must be within 4 standard errors of it, the sd within 5 %, the invalid fraction within 4
    // binomial standard deviations; and every valid sample's critical speed is its c.
    let model = RuntimeModel::from_source(LINEAR_HOPF, Path::new("linear_hopf.ctc"))
        .expect("the test model derives");
    let n = 4000;
    let variations = [Variation {
        param: "c".into(),
        dist: Dist::Uniform { lo: 10.0, hi: 20.0 },
    }];
    let r = report::robust(
        &model,
        "linear_hopf",
        &[15.0, 5.0],
        &variations,
        (n, 1),
        report::DEFAULT_RANGE,
        Some(3.6 * 12.0),
        Progress::Silent,
    )
    .expect("robust");
    assert_eq!(r.samples, n);
    assert_eq!(r.valid + r.invalid, n);
    assert_eq!(r.no_crossing, 0);
    let frac = r.invalid as f64 / n as f64;
    assert!(
        (frac - 0.1).abs() <= 4.0 * (0.1f64 * 0.9 / n as f64).sqrt(),
        "invalid fraction {frac}"
    );
    for (o, d) in r.run.outcomes.iter().zip(&r.run.draws) {
        match o {
            Outcome::Critical(v) => assert!((v - d[0]).abs() <= 1e-9 * d[0], "{v} vs c = {}", d[0]),
            Outcome::Invalid => assert!(d[0] <= 11.0),
            Outcome::NoCrossing => panic!("c = {} has no crossing", d[0]),
        }
    }
    let s = r.critical_kmh.expect("statistics");
    let sd = 3.6 * 9.0 / 12f64.sqrt();
    let se = sd / (r.valid as f64).sqrt();
    assert!(
        (s.mean - 55.8).abs() <= 4.0 * se,
        "mean {} km/h vs 55.8",
        s.mean
    );
    assert!((s.sd - sd).abs() <= 0.05 * sd, "sd {} vs {sd}", s.sd);
    // P(V_c < 12 m/s) among the valid: (12 − 11) / 9 of them.
    let p = r.p_below_limit.expect("a limit was given");
    let pe = 1.0 / 9.0;
    assert!(
        (p - pe).abs() <= 4.0 * (pe * (1.0 - pe) / r.valid as f64).sqrt(),
        "P = {p}"
    );
}
