//! docs/json.md against the real output: every field path listed in a command's table occurs
//! in that command's JSON, and every field path of the JSON is listed. The JSON comes from the
//! recorded outputs in `tests/golden/` (which `golden_outputs` checks against the binary, for
//! every shipped model) and, for `models` and `critical`, from serializing the library's report
//! on the ESTM directly; `pulse-test` (not in the golden set) from its report on the ESTM and on
//! `pacejka_stm` (a model without inputs), serialized; `hopf-curve` from its reports on the ESTM
//! (across a Bautin point) and `pacejka_stm` (across a fold), serialized.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use ctc::registry::Registry;
use serde_json::Value;

/// The commands with a JSON object, as docs/json.md heads their sections.
/// A section of a command run with a flag that changes its object (`sensitivity --speed V`)
/// holds the cases with that flag; the command's plain section the cases without.
const COMMANDS: &[&str] = &[
    "models",
    "analyze",
    "critical",
    "sensitivity",
    "sensitivity --speed V",
    "robust",
    "sweep",
    "map",
    "simulate",
    "cycles",
    "pulse-test",
    "hopf-curve",
    "frequency",
    "check",
    "generate",
];

/// Commands whose section of docs/json.md another test checks against the real output:
/// `ctc fmu --json` names the file it wrote, so it has no golden recording; `tests/fmu_cli.rs`
/// compares its fields with the section.
const CHECKED_ELSEWHERE: &[&str] = &["fmu"];

/// Whether a recorded case's argv belongs to the section `cmd` (the command, then the flags
/// that select its section, with their placeholder values).
fn in_section(cmd: &str, args: &[&str]) -> bool {
    let mut words = cmd.split(' ');
    let head = words.next().unwrap_or_default();
    let flags: Vec<&str> = words.filter(|w| w.starts_with("--")).collect();
    if args.first() != Some(&head) || !flags.iter().all(|f| args.contains(f)) {
        return false;
    }
    // Not a case of a more specific section of the same command.
    !COMMANDS.iter().any(|other| {
        let mut ow = other.split(' ');
        ow.next() == Some(head)
            && ow
                .filter(|w| w.starts_with("--"))
                .any(|f| !flags.contains(&f) && args.contains(&f))
    })
}

/// The documented field paths of each command: the first cell of every table row under
/// "## `ctc COMMAND --json`".
fn documented() -> BTreeMap<String, BTreeSet<String>> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/json.md"))
        .expect("docs/json.md");
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        if let Some(head) = line.strip_prefix("## ") {
            current = head
                .strip_prefix("`ctc ")
                .and_then(|h| h.strip_suffix(" --json`"))
                .map(str::to_owned);
            continue;
        }
        let (Some(cmd), Some(row)) = (&current, line.strip_prefix("| `")) else {
            continue;
        };
        let path = row.split('`').next().unwrap_or_default().to_owned();
        out.entry(cmd.clone()).or_default().insert(path);
    }
    out
}

/// Every field path of `v`: `a.b` for field `b` of object `a`, `a[]` for the elements of an
/// array.
fn paths(v: &Value, prefix: &str, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                out.insert(p.clone());
                paths(x, &p, out);
            }
        }
        Value::Array(items) => {
            for x in items {
                paths(x, &format!("{prefix}[]"), out);
            }
        }
        _ => {}
    }
}

/// Whether the actual path matches the documented one (`<state>` stands for any one name).
fn matches(documented: &str, actual: &str) -> bool {
    let (d, a): (Vec<&str>, Vec<&str>) =
        (documented.split('.').collect(), actual.split('.').collect());
    d.len() == a.len()
        && d.iter()
            .zip(&a)
            .all(|(d, a)| d == a || (d.starts_with('<') && d.ends_with('>')))
}

/// The actual paths not documented, and the documented paths not in `actual`.
fn mismatch(doc: &BTreeSet<String>, actual: &BTreeSet<String>) -> (Vec<String>, Vec<String>) {
    let undocumented = actual
        .iter()
        .filter(|a| !doc.iter().any(|d| matches(d, a)))
        .cloned()
        .collect();
    let absent = doc
        .iter()
        .filter(|d| !actual.iter().any(|a| matches(d, a)))
        .cloned()
        .collect();
    (undocumented, absent)
}

/// The field paths of the recorded JSON outputs of `cmd` (the cases of kind `json` in
/// `tests/golden/cases.toml` whose argv starts with `cmd`, every model), and whether one of
/// them is the ESTM's.
fn recorded(cmd: &str) -> (BTreeSet<String>, bool) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let manifest: toml::Value =
        toml::from_str(&std::fs::read_to_string(dir.join("cases.toml")).expect("cases.toml"))
            .expect("cases.toml parses");
    let mut out = BTreeSet::new();
    let mut estm = false;
    for case in manifest["case"].as_array().expect("[[case]]") {
        let args: Vec<&str> = case["args"]
            .as_array()
            .expect("args")
            .iter()
            .filter_map(toml::Value::as_str)
            .collect();
        if case["kind"].as_str() != Some("json") || !in_section(cmd, &args) {
            continue;
        }
        estm |= args.get(1) == Some(&"estm");
        let name = case["file"].as_str().expect("file");
        let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        paths(&v, "", &mut out);
    }
    (out, estm)
}

#[test]
fn json_docs_list_exactly_the_fields_of_every_command() {
    // Guards the JSON contract's page: a field added, renamed or removed in a report type (or
    // in the page) without the other fails here.
    let doc = documented();
    assert_eq!(
        doc.keys()
            .map(String::as_str)
            .filter(|c| !CHECKED_ELSEWHERE.contains(c))
            .collect::<BTreeSet<_>>(),
        COMMANDS.iter().copied().collect(),
        "docs/json.md has a section per command"
    );
    for cmd in COMMANDS {
        let (actual, estm) = match *cmd {
            "pulse-test" => (pulse_test_paths(), true),
            "hopf-curve" => (hopf_curve_paths(), true),
            "generate" => (generate_paths(), true),
            "check" => (check_paths(), true),
            _ => recorded(cmd),
        };
        assert!(
            estm || *cmd == "models",
            "tests/golden has no ESTM output of `ctc {cmd}`"
        );
        let (undocumented, absent) = mismatch(&doc[*cmd], &actual);
        assert!(
            undocumented.is_empty() && absent.is_empty(),
            "`ctc {cmd} --json`: fields not in docs/json.md: {undocumented:?}; documented but in no output: {absent:?}"
        );
    }
}

#[test]
fn json_docs_match_the_serialized_reports_of_the_estm() {
    // Guards the link from the library's report types to the page directly (not through the
    // recorded files): the ESTM's `critical` report (every field present: it has a critical
    // speed) and the `models` list serialize to exactly the documented fields.
    let doc = documented();
    let registry = Registry::shipped();
    let entry = registry.get("estm").expect("estm");
    let params = entry.params(None, &[]).expect("default parameters");
    let report = ctc::report::critical(
        entry.model,
        entry.name,
        params.values(),
        ctc::report::DEFAULT_RANGE,
    )
    .expect("critical speeds");
    let mut actual = BTreeSet::new();
    paths(&serde_json::to_value(&report).unwrap(), "", &mut actual);
    assert_eq!(mismatch(&doc["critical"], &actual), (vec![], vec![]));
    let mut actual = BTreeSet::new();
    paths(
        &serde_json::to_value(ctc::report::models(&registry)).unwrap(),
        "",
        &mut actual,
    );
    assert_eq!(mismatch(&doc["models"], &actual), (vec![], vec![]));
}

/// The field paths of the serialized `pulse-test` reports of the ESTM (steering pulse, yaw
/// rates, lateral acceleration) and of `pacejka_stm` (no inputs: an initial articulation rate),
/// each at one speed below its critical speed, with the CLI's default settings.
fn pulse_test_paths() -> BTreeSet<String> {
    use ctc::nonlinear::pulse::{Excitation, PulseSettings};
    let registry = Registry::shipped();
    let mut out = BTreeSet::new();
    for (name, speed, excitation) in [
        (
            "estm",
            25.0,
            Excitation::SteerPulse {
                amp: 0.01,
                duration: 0.5,
            },
        ),
        (
            "pacejka_stm",
            15.0,
            Excitation::Initial {
                state: "n_dot".into(),
                value: 0.01,
            },
        ),
    ] {
        let entry = registry.get(name).expect("shipped");
        let params = entry.params(None, &[]).expect("default parameters");
        let request = ctc::report::PulseRequest {
            speeds: vec![speed],
            base: PulseSettings {
                excitation,
                signal: None,
                t_end: 60.0,
                dt: 0.005,
            },
            target_ay: None,
            duration: 0.5,
        };
        let report = ctc::report::pulse_test(entry.model, entry.name, params.values(), &request)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        paths(&serde_json::to_value(&report).unwrap(), "", &mut out);
    }
    out
}

/// The field paths of serialized `hopf-curve` reports: the ESTM along `d2r_G` across its
/// Bautin point (with short branches of cycles, so a safe speed with its band), and
/// `pacejka_stm` along `mc` across a fold of its Hopf curve (no branches: a linear model).
fn hopf_curve_paths() -> BTreeSet<String> {
    use ctc::nonlinear::{ContinuationSettings, HopfCurveSettings};
    let registry = Registry::shipped();
    let mut out = BTreeSet::new();
    let short = ContinuationSettings {
        max_amplitude: 0.05,
        max_points: 40,
        ..ContinuationSettings::default()
    };
    for (name, param, values, cycles) in [
        ("estm", "d2r_G", [0.3, 0.5], Some(short)),
        ("pacejka_stm", "mc", [2490.0, 2745.0], None),
    ] {
        let entry = registry.get(name).expect("shipped");
        let params = entry.params(None, &[]).expect("default parameters");
        let k = entry.model.info().param_index(param).expect("parameter");
        let settings = HopfCurveSettings {
            cycles,
            ..HopfCurveSettings::default()
        };
        let report =
            ctc::report::hopf_curve(entry.model, name, params.values(), k, &values, &settings)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
        paths(&serde_json::to_value(&report).unwrap(), "", &mut out);
    }
    out
}

/// The field paths of `ctc check FILE --json` on a model that derives (models/estm.ctc) and
/// on one with an error, run through the binary.
fn check_paths() -> BTreeSet<String> {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let bad = dir.path().join("bad.ctc");
    std::fs::write(
        &bad,
        "model Bad {\n    params { k }\n    states { x }\n    der(x) == -kk * x;\n}\n",
    )
    .expect("write the bad model");
    let estm = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/estm.ctc");
    let mut found = BTreeSet::new();
    for (file, ok) in [(estm.as_path(), true), (bad.as_path(), false)] {
        let run = std::process::Command::new(env!("CARGO_BIN_EXE_ctc"))
            .arg("check")
            .arg(file)
            .arg("--json")
            .output()
            .expect("the ctc binary runs");
        assert_eq!(
            run.status.success(),
            ok,
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let v: Value = serde_json::from_slice(&run.stdout).expect("JSON on stdout");
        assert_eq!(v["ok"], Value::Bool(ok));
        paths(&v, "", &mut found);
    }
    found
}

/// The field paths of `ctc generate estm --lang c --out DIR --json`, run through the binary.
fn generate_paths() -> BTreeSet<String> {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let out = dir.path().join("c");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_ctc"))
        .args(["generate", "estm", "--lang", "c", "--out"])
        .arg(&out)
        .arg("--json")
        .output()
        .expect("the ctc binary runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: Value = serde_json::from_slice(&run.stdout).expect("JSON on stdout");
    assert_eq!(v["files"], serde_json::json!(["estm.h", "estm.c"]));
    assert_eq!(
        (v["model"].as_str(), v["lang"].as_str()),
        (Some("estm"), Some("c"))
    );
    let mut found = BTreeSet::new();
    paths(&v, "", &mut found);
    found
}
