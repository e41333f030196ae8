//! End-to-end tests of `ctc sensitivity` and `ctc robust`: their files, their JSON, and bad
//! input as one line with exit status 2 (and no `--out` directory left behind).

mod cli_support;

use std::fs;

use cli_support::{bad_input, ctc, entries, json};

#[test]
fn sensitivity_out_writes_the_tornado_chart_and_every_parameter() {
    // Guards `ctc sensitivity --out`: JSON, CSV (a row per parameter) and the tornado chart,
    // which names the largest-elasticity parameter.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("sens");
    let r = ctc(&["sensitivity", "estm", "--out", out.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        entries(&out),
        [
            "params.toml",
            "sensitivity.csv",
            "sensitivity.json",
            "tornado.svg"
        ]
    );
    let csv = fs::read_to_string(out.join("sensitivity.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 60,
        "a header and one row per parameter"
    );
    assert!(csv.lines().nth(1).unwrap().starts_with("lh2,"), "{csv}");
    let svg = fs::read_to_string(out.join("tornado.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("lh2"));
}

#[test]
fn sensitivity_json_ranks_by_elasticity_and_names_the_unmoved() {
    // Guards the JSON contract of issue 14: every parameter once, ranked by |elasticity|, the
    // speed parameter null with its reason.
    let v = json(&["sensitivity", "pacejka_stm", "--json"]);
    let ps = v["parameters"].as_array().expect("parameters");
    assert_eq!(ps.len(), 13);
    let e: Vec<f64> = ps
        .iter()
        .filter_map(|p| p["elasticity"].as_f64())
        .map(f64::abs)
        .collect();
    assert!(e.windows(2).all(|w| w[0] >= w[1]), "{e:?}");
    let speed = ps.iter().find(|p| p["name"] == "V").expect("the speed");
    assert!(speed["dvcrit_dp"].is_null() && speed["reason"].is_string());
    assert_eq!(v["critical"]["kind"], "oscillatory");
}

#[test]
fn robust_out_writes_the_histogram_and_every_sample() {
    // Guards `ctc robust --out`: JSON, every sample in samples.csv, the histogram.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("rob");
    let r = ctc(&[
        "robust",
        "pacejka_stm",
        "--vary",
        "mc=pct:10",
        "--samples",
        "30",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        entries(&out),
        ["histogram.svg", "params.toml", "robust.json", "samples.csv"]
    );
    let csv = fs::read_to_string(out.join("samples.csv")).unwrap();
    assert_eq!(csv.lines().count(), 31);
    assert!(
        csv.starts_with("sample,mc,outcome,critical_speed_kmh\n"),
        "{csv}"
    );
}

#[test]
fn sensitivity_and_robust_bad_input_is_one_line_with_exit_2() {
    // Guards the flag checks of both commands: one line on stderr naming the flag, exit 2, no
    // panic, and no `--out` directory created.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("never");
    let o = out.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["sensitivity", "estm", "--speed", "-1", "--out", o],
            "--speed",
        ),
        (&["sensitivity", "estm", "--speed", "nan"], "--speed"),
        (
            &["sensitivity", "estm", "--range", "5:1", "--out", o],
            "--range",
        ),
        (
            &["robust", "estm", "--vary", "vx=pct:10", "--out", o],
            "speed parameter",
        ),
        (
            &["robust", "estm", "--vary", "nope=pct:10"],
            "unknown parameter",
        ),
        (&["robust", "estm", "--vary", "m2"], "NAME=DIST"),
        (&["robust", "estm", "--vary", "m2=pct:0"], "pct:P"),
        (&["robust", "estm", "--vary", "m2=pct:inf"], "finite"),
        (&["robust", "estm", "--vary", "m2=uniform:5:1"], "LO < HI"),
        (&["robust", "estm", "--vary", "m2=normal:1:0"], "SD > 0"),
        (
            &["robust", "estm", "--vary", "m2=beta:1:2"],
            "uniform:LO:HI",
        ),
        (
            &["robust", "estm", "--vary", "m2=pct:5", "--vary", "m2=pct:6"],
            "already varied",
        ),
        (&["robust", "estm", "--vary", "Ixz1=pct:5"], "is 0"),
        (
            &[
                "robust",
                "estm",
                "--vary",
                "m2=pct:5",
                "--samples",
                "0",
                "--out",
                o,
            ],
            "--samples",
        ),
        (
            &[
                "robust",
                "estm",
                "--vary",
                "m2=pct:5",
                "--samples",
                "1000001",
            ],
            "--samples",
        ),
        (
            &["robust", "estm", "--vary", "m2=pct:5", "--limit-kmh", "-3"],
            "--limit-kmh",
        ),
        (&["robust", "estm"], "--vary"),
    ];
    for (args, needle) in cases {
        let line = bad_input(args);
        assert!(line.contains(needle), "ctc {args:?}: {line}");
    }
    assert!(!out.exists(), "a failed run left {}", out.display());
}
