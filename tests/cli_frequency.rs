//! End-to-end tests of `ctc frequency`: its files, its JSON, and bad input as one line with
//! exit status 2.

mod cli_support;

use cli_support::{bad_input, ctc, entries, json};

#[test]
fn frequency_out_writes_bode_plots_and_the_rearward_amplification() {
    // Guards `ctc frequency --out`: JSON, CSV (a row per speed and frequency), both Bode plots
    // and the rearward-amplification table and chart of a model with ay1 and ay2.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("freq");
    let r = ctc(&[
        "frequency",
        "estm",
        "--speeds",
        "20:30:2",
        "--freqs",
        "0.1:2:10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        entries(&out),
        [
            "bode_magnitude.svg",
            "bode_phase.svg",
            "frequency.csv",
            "frequency.json",
            "params.toml",
            "rearward_amplification.csv",
            "rearward_amplification.svg"
        ]
    );
    let csv = std::fs::read_to_string(out.join("frequency.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 10);
    assert!(r.stdout.contains("Rearward amplification"), "{}", r.stdout);
}

#[test]
fn frequency_json_follows_the_contract() {
    // Guards the JSON contract of issue 14 on the ESTM: the default output ay2, one point per
    // speed with as many magnitudes and phases as frequencies, a finite static gain below the
    // critical speed, and the rearward amplification's peak inside the frequency range.
    let v = json(&[
        "frequency",
        "estm",
        "--speeds",
        "20:30:3",
        "--freqs",
        "0.05:5:50",
        "--json",
    ]);
    assert_eq!(
        (v["model"].as_str(), v["input"].as_str()),
        (Some("estm"), Some("delta_H"))
    );
    assert_eq!(v["output"], "ay2");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    for p in points {
        assert_eq!(p["freqs_hz"].as_array().unwrap().len(), 50);
        assert_eq!(p["magnitude"].as_array().unwrap().len(), 50);
        assert_eq!(p["phase_deg"].as_array().unwrap().len(), 50);
        assert!(p["static_gain"].as_f64().unwrap().is_finite());
        assert_eq!(p["static_gain_status"], "steady");
    }
    let ra = v["rearward_amplification"].as_array().unwrap();
    assert_eq!(ra.len(), 3);
    for a in ra {
        let f = a["peak_hz"].as_f64().unwrap();
        assert!((0.05..=5.0).contains(&f) && a["peak"].as_f64().unwrap() > 0.0);
    }
}

#[test]
fn frequency_bad_flags_are_one_line_with_exit_2() {
    // Guards every new diagnostic of `ctc frequency`: an unknown output or input (with "did
    // you mean"), a frequency range that is not positive or reversed, a model without inputs.
    let e = bad_input(&["frequency", "estm", "--output", "ay3"]);
    assert!(
        e.contains("--output") && e.contains("`ay3`") && e.contains("did you mean"),
        "{e}"
    );
    let e = bad_input(&["frequency", "estm", "--input", "delta"]);
    assert!(e.contains("--input") && e.contains("delta_H"), "{e}");
    let e = bad_input(&["frequency", "estm", "--freqs", "0:5:10"]);
    assert!(e.contains("--freqs") && e.contains("positive"), "{e}");
    let e = bad_input(&["frequency", "estm", "--freqs", "-1:5:10"]);
    assert!(e.contains("--freqs"), "{e}");
    let e = bad_input(&["frequency", "estm", "--freqs", "5:1:10"]);
    assert!(e.contains("--freqs"), "{e}");
    let e = bad_input(&["frequency", "pacejka_stm"]);
    assert!(e.contains("no inputs"), "{e}");
    let e = bad_input(&["frequency", "estm", "--speeds", "10:20"]);
    assert!(e.contains("--speeds"), "{e}");
}
