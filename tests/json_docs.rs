//! docs/json.md against the real output: every field path listed in a command's table occurs
//! in that command's JSON, and every field path of the JSON is listed. The JSON comes from the
//! recorded outputs in `tests/golden/` (which `golden_outputs` checks against the binary, for
//! every shipped model) and, for `models` and `critical`, from serializing the library's report
//! on the ESTM directly.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use ctc::registry::Registry;
use serde_json::Value;

/// The commands with a JSON object, as docs/json.md heads their sections.
const COMMANDS: &[&str] = &[
    "models", "analyze", "critical", "sweep", "map", "simulate", "cycles",
];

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
        if case["kind"].as_str() != Some("json") || args.first() != Some(&cmd) {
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
        doc.keys().map(String::as_str).collect::<BTreeSet<_>>(),
        COMMANDS.iter().copied().collect(),
        "docs/json.md has a section per command"
    );
    for cmd in COMMANDS {
        let (actual, estm) = recorded(cmd);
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
