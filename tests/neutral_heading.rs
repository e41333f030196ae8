//! A neutral eigenvalue is neither a stability loss nor a crossing: `pacejka_stm` with the car's
//! heading as a fifth, cyclic state (tests/models/pacejka_heading.ctc, `der(psi) = r`) has an
//! eigenvalue 0 at every speed, and `analyze`, `critical` and `map` must give the same critical
//! speed, stability and regions as `pacejka_stm` itself, and `cycles` drops the heading; a neutral
//! mode that is no symmetry (tests/models/pacejka_drift.ctc) `cycles` refuses by name.

mod cli_support;

use cli_support::json;
use serde_json::Value;

/// The heading model file (its parameter file `pacejka_heading.toml` beside it is
/// `pacejka_stm`'s default set).
const HEADING: &str = "tests/models/pacejka_heading.ctc";

fn speed(v: &Value) -> f64 {
    v["speed"].as_f64().expect("a critical speed")
}

/// The crossings of a report as `(speed, kind, direction)`.
fn crossings(v: &Value) -> Vec<(f64, String, String)> {
    v["crossings"]
        .as_array()
        .expect("crossings")
        .iter()
        .map(|c| (speed(c), c["kind"].to_string(), c["direction"].to_string()))
        .collect()
}

/// Asserts the heading model's crossings are `pacejka_stm`'s: as many, of the same kind and
/// direction, at speeds equal to 1e-12 relative.
#[track_caller]
fn same_crossings(heading: &Value, plain: &Value) {
    let (h, p) = (crossings(heading), crossings(plain));
    assert_eq!(h.len(), p.len(), "{h:?} vs {p:?}");
    for (a, b) in h.iter().zip(&p) {
        assert_eq!((&a.1, &a.2), (&b.1, &b.2), "{h:?} vs {p:?}");
        assert!((a.0 - b.0).abs() <= 1e-12 * b.0, "{h:?} vs {p:?}");
    }
    assert_eq!(heading["stable_at_min"], plain["stable_at_min"]);
    assert_eq!(heading["stable_at_max"], plain["stable_at_max"]);
}

#[test]
fn a_cyclic_heading_is_no_crossing_for_critical() {
    // Guards the critical-speed solver: the zero eigenvalue of the heading at every speed is
    // neutral, so the critical speed is pacejka_stm's 16.26 m/s and there is no other crossing.
    let h = json(&["critical", HEADING, "--json"]);
    let p = json(&["critical", "pacejka_stm", "--json"]);
    same_crossings(&h, &p);
    assert!((speed(&h["critical"]) - 16.2598).abs() < 1e-3, "{h}");
}

#[test]
fn a_cyclic_heading_is_no_stability_loss_for_analyze() {
    // Guards analyze: every speed's `stable` flag and the crossings equal pacejka_stm's,
    // although each point has an eigenvalue within rounding of 0 (of either sign).
    let h = json(&["analyze", HEADING, "--json"]);
    let p = json(&["analyze", "pacejka_stm", "--json"]);
    same_crossings(&h, &p);
    let (hp, pp) = (
        h["points"].as_array().unwrap(),
        p["points"].as_array().unwrap(),
    );
    assert_eq!(hp.len(), pp.len());
    for (a, b) in hp.iter().zip(pp) {
        assert_eq!(a["speed"], b["speed"]);
        assert_eq!(a["stable"], b["stable"], "at {} m/s", a["speed"]);
        assert_eq!(
            a["eigenvalues"].as_array().unwrap().len(),
            b["eigenvalues"].as_array().unwrap().len() + 1,
            "the heading adds one eigenvalue"
        );
    }
}

#[test]
fn a_cyclic_heading_is_no_stability_loss_for_map() {
    // Guards map: every cell's region equals pacejka_stm's (a neutral eigenvalue neither makes
    // a cell divergent nor unstable).
    let args = ["--x", "C3:0:100000:5", "--y", "V:1:50:5", "--json"];
    let h = json(&[&["map", HEADING][..], &args].concat());
    let p = json(&[&["map", "pacejka_stm"][..], &args].concat());
    assert_eq!(h["regions"], p["regions"]);
    assert!(
        p["regions"].to_string().contains("\"stable\""),
        "the map has stable cells: {p}"
    );
}

/// A neutral mode that is not a symmetry: tests/models/pacejka_drift.ctc (`der(psi) = r + psi n`,
/// a family of equilibria along which the vector field changes).
const DRIFT: &str = "tests/models/pacejka_drift.ctc";

#[test]
fn cycles_of_a_model_with_a_non_cyclic_neutral_mode_is_a_named_error() {
    // Guards `ctc cycles` on models whose zero eigenvalue at every speed is a family of
    // equilibria but no symmetry (the test model; the large-angle car-caravan, whose straight
    // runs at heading psi0 need a lateral velocity V tan psi0): the periodic orbits are not
    // isolated and cannot be reduced, so the command refuses with a message naming the neutral
    // mode (exit 1), not a singular Lyapunov solve or a Newton failure.
    for model in [DRIFT, "car_trailer_large_angle"] {
        let r = cli_support::ctc(&["cycles", model, "--max-points", "4", "--json"]);
        assert_eq!(r.code, 1, "{model}: {}", r.stderr);
        assert!(r.stdout.is_empty(), "{model}: {}", r.stdout);
        assert_eq!(r.stderr.lines().count(), 1, "{model}: {}", r.stderr);
        assert!(
            r.stderr.contains("has a neutral mode at the Hopf speed")
                && r.stderr.contains("that is not a symmetry"),
            "{model}: {}",
            r.stderr
        );
    }
}

#[test]
fn cycles_of_a_cyclic_heading_drop_it_and_equal_pacejka_stm() {
    // The heading model's psi column is exactly 0: `cycles` drops psi and the rest is
    // pacejka_stm, so the Hopf point and the first orbit agree.
    let args = ["--max-points", "2", "--state", "n", "--json"];
    let h = json(&[&["cycles", HEADING][..], &args].concat());
    let p = json(&[&["cycles", "pacejka_stm"][..], &args].concat());
    assert_eq!(h["reduced"][0]["state"], "psi", "{h}");
    assert_eq!(h["reduced"][0]["direction"]["psi"], 1.0, "{h}");
    let (vh, vp) = (speed(&h["hopf"]), speed(&p["hopf"]));
    assert!((vh - vp).abs() <= 1e-12 * vp, "{vh} vs {vp}");
    let (a, b) = (&h["branch"][0], &p["branch"][0]);
    for key in ["amplitude", "period"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-6 * y, "{key}: {x} vs {y}");
    }
    assert!(
        p.get("reduced").is_none(),
        "no reduction without a neutral mode: {p}"
    );
}

#[test]
fn cycles_of_the_dropped_heading_is_a_named_error() {
    // Guards the diagnostic for `--state` naming the coordinate the reduction drops: one line,
    // exit 2 (a bad flag), naming the state (not a panic or an "unknown state").
    let r = cli_support::ctc(&["cycles", HEADING, "--state", "psi", "--max-points", "2"]);
    assert_eq!(r.code, 2, "{}", r.stdout);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "the amplitude state `psi` is the cyclic coordinate that the symmetry reduction drops"
        ),
        "{}",
        r.stderr
    );
}

#[test]
fn neutral_eigenvalue_is_reported_neutral_not_plus_minus_one() {
    // The defect: the heading's eigenvalue, zero up to rounding, was reported with the damping
    // ratio ±1 of the sign of its noise (either sign from one speed to the next). Now it has no
    // damping ratio (JSON null, "neutral" in the text) and every other mode is pacejka_stm's.
    let h = json(&["analyze", HEADING, "--json"]);
    let p = json(&["analyze", "pacejka_stm", "--json"]);
    let zetas = |pt: &Value| -> Vec<f64> {
        let mut z: Vec<f64> = pt["modes"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|m| m["damping_ratio"].as_f64())
            .collect();
        z.sort_by(f64::total_cmp);
        z
    };
    for (a, b) in h["points"]
        .as_array()
        .unwrap()
        .iter()
        .zip(p["points"].as_array().unwrap())
    {
        let neutral: Vec<&Value> = a["modes"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|m| m["damping_ratio"].is_null())
            .collect();
        assert_eq!(
            neutral.len(),
            1,
            "one neutral mode at {} m/s: {a}",
            a["speed"]
        );
        let (re, im) = (
            neutral[0]["re"].as_f64().unwrap(),
            neutral[0]["im"].as_f64().unwrap(),
        );
        assert!(re.abs() < 1e-12 && im == 0.0, "{}", neutral[0]);
        assert_eq!(neutral[0]["label"], "psi", "{}", neutral[0]);
        let (za, zb) = (zetas(a), zetas(b));
        assert_eq!(za.len(), zb.len(), "at {} m/s", a["speed"]);
        for (x, y) in za.iter().zip(&zb) {
            assert!(
                (x - y).abs() <= 1e-9,
                "at {} m/s: {za:?} vs {zb:?}",
                a["speed"]
            );
        }
    }
    // The text summary says so in the ζ column of the heading's rows, and only there.
    let text = cli_support::ctc(&["analyze", HEADING]);
    assert_eq!(text.code, 0, "{}", text.stderr);
    let rows: Vec<&str> = text
        .stdout
        .lines()
        .filter(|l| l.split_whitespace().nth(2) == Some("psi"))
        .collect();
    assert!(!rows.is_empty(), "{}", text.stdout);
    for row in &rows {
        assert_eq!(row.split_whitespace().last(), Some("neutral"), "{row}");
    }
    assert_eq!(
        text.stdout.matches("neutral").count(),
        rows.len(),
        "{}",
        text.stdout
    );
}
