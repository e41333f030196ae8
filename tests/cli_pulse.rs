//! `ctc pulse-test` end to end: the JSON contract of issue 15 on `pacejka_stm`, and bad flags
//! as one line on stderr with exit 2.

mod cli_support;

use cli_support::{bad_input, json};

#[test]
fn pulse_test_json_has_the_issue_15_contract() {
    // Guards the JSON keys and the zero-damping speed against the linear critical speed.
    let v = json(&[
        "pulse-test",
        "pacejka_stm",
        "--speeds",
        "15:17:3",
        "--t-end",
        "60",
        "--json",
    ]);
    assert_eq!(v["model"], "pacejka_stm");
    assert_eq!(v["signal"], "n");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    for p in points {
        for key in ["speed", "damping", "method", "peaks", "linear_zeta"] {
            assert!(p.get(key).is_some(), "no `{key}` in {p}");
        }
        assert!(p["method"] == "full" || p["method"] == "half");
        let (d, z) = (
            p["damping"].as_f64().unwrap(),
            p["linear_zeta"].as_f64().unwrap(),
        );
        assert!((d - z).abs() < 1e-3, "{p}");
    }
    let z = v["zero_damping_speed"].as_f64().unwrap();
    assert!((z - 16.2598).abs() < 0.02 * 16.2598, "{z}");
}

#[test]
fn pulse_test_bad_flags_are_one_line_exit_2() {
    // Guards the CLI's input checks: malformed speeds, a negative pulse, an unknown signal,
    // a pulse on a model without inputs.
    for args in [
        &["pulse-test", "estm", "--speeds", "20:30:x"][..],
        &["pulse-test", "estm", "--speeds", "20:30:3", "--amp", "-1"],
        &[
            "pulse-test",
            "estm",
            "--speeds",
            "20:30:3",
            "--signal",
            "foo",
        ],
        &[
            "pulse-test",
            "estm",
            "--speeds",
            "20:30:3",
            "--duration",
            "0",
        ],
        &[
            "pulse-test",
            "pacejka_stm",
            "--speeds",
            "14:16:3",
            "--target-ay",
            "0.2",
        ],
        &[
            "pulse-test",
            "estm",
            "--speeds",
            "20:30:3",
            "--amp",
            "0.01",
            "--target-ay",
            "0.2",
        ],
    ] {
        let line = bad_input(args);
        assert!(!line.contains("NaN"), "{line}");
    }
}
