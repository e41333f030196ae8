//! The "must not change" guard: every `ctc` command on every shipped model, run through the
//! built binary and compared with the output recorded in `tests/golden/` (manifest:
//! `tests/golden/cases.toml`, which lists the exact argv of each case).
//!
//! JSON is compared structurally: the same keys, the same array lengths, equal strings, bools,
//! nulls and integers, and floats equal to a relative tolerance that depends on the command:
//! [`LINEAR_REL`] (1e-12) for `models`, `analyze`, `critical`, `sweep`, `map`, and
//! [`DYNAMIC_REL`] (1e-8) for `simulate` and `cycles` (their results come from error-controlled
//! integration and Newton iterations, which a reordering of floating-point operations moves by
//! more than rounding). Two floats `a` (recorded) and `b` (now) at path `P` agree when
//!
//! ```text
//! |a - b| <= rel * max(|a|, |b|, S(P))
//! ```
//!
//! where `S(P)` is the largest magnitude in the recorded document at the same path with array
//! indices ignored (the "column" of the number: every eigenvalue component of an analysis, every
//! `max_real` of a map, every Floquet multiplier of a branch). So a number at its column's scale
//! must agree to `rel` relative, and a smaller one to `rel * S(P)` absolute. The floor is needed for
//! numbers that are zero up to rounding — the real part of the eigenvalue at a crossing
//! (4e-16 next to an imaginary part of 3.5), a neutral eigenvalue of a map cell (1e-15 next to
//! values of order 1), a Floquet multiplier of 4e-13 next to the trivial multiplier 1: their
//! digits are noise of size eps × S(P), which a relative tolerance alone would demand be
//! reproduced. Arrays listed in [`TUPLE_ARRAYS`] hold different quantities by position (e.g.
//! `folds: [[speed, amplitude], …]`); their positions are kept in the path so a speed does not
//! set the scale of an amplitude.
//!
//! Per-field rules ([`FIELD_RULES`]) replace the relative tolerance for numbers that carry their
//! own accuracy, so that they are checked against it and not against a tolerance they cannot
//! meet:
//!
//! - `.hopf.first_lyapunov_coefficient` (`l₁`) is a finite-difference result with its own error
//!   estimate in the sibling field `l1_error` (its round-off, ≈ 10⁻¹⁰ absolute, is re-drawn by
//!   any change in the last bit of the critical eigenvector, e.g. by a solver that finds the
//!   Hopf speed to a different last digit). Recorded `a ± eₐ` and current `b ± e_b` agree when
//!   `|a − b| <= eₐ + e_b`: the two results are consistent within their own error bars.
//! - `.hopf.l1_error` is itself an estimate (an upper bound rounded up to one digit), compared by
//!   order of magnitude: `a` and `b` agree when `max(a, b) <= 10 · min(a, b)` (both zero is
//!   agreement; one zero and the other not is a difference).
//!
//! Re-recording (only from a commit whose outputs are the reference, e.g. before a refactor):
//! `CTC_GOLDEN_RECORD=1 cargo test --test golden_outputs`. Without that variable a missing file
//! is a failure; nothing is ever recorded implicitly. `CTC_GOLDEN_BIN=/path/to/ctc` runs the
//! cases against another build of `ctc` (for instance a copy of the binary of an older commit).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::Deserialize;
use serde_json::Value;

/// Relative tolerance of the linear commands (and `models`).
const LINEAR_REL: f64 = 1e-12;
/// Relative tolerance of `simulate` and `cycles`.
const DYNAMIC_REL: f64 = 1e-8;
/// Index-free paths of numeric arrays whose elements are different quantities by position.
const TUPLE_ARRAYS: &[&str] = &[".folds[]"];
/// A comparison that replaces the relative tolerance for one field (see the module docs).
#[derive(Clone, Copy, Debug)]
enum FieldRule {
    /// A result with its own error estimate in the sibling field `error`: agrees when
    /// `|a − b| <= error_a + error_b`.
    WithinOwnError {
        /// The key of the error estimate in the same object.
        error: &'static str,
    },
    /// An error estimate: agrees when the larger is at most [`MAGNITUDE_FACTOR`] times the
    /// smaller.
    OrderOfMagnitude,
}

/// The per-field rules, by index-free path.
const FIELD_RULES: &[(&str, FieldRule)] = &[
    (
        ".hopf.first_lyapunov_coefficient",
        FieldRule::WithinOwnError { error: "l1_error" },
    ),
    (".hopf.l1_error", FieldRule::OrderOfMagnitude),
];
/// How far two error estimates may differ under [`FieldRule::OrderOfMagnitude`].
const MAGNITUDE_FACTOR: f64 = 10.0;
/// At most this many differences are reported per case.
const MAX_DIFFS: usize = 12;

/// One entry of `tests/golden/cases.toml`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    /// The recorded output, in `tests/golden/`.
    file: String,
    /// `json`, `text` or `error`.
    kind: Kind,
    /// The argv after `ctc`.
    args: Vec<String>,
}

/// What a case records.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
enum Kind {
    /// Exit 0 and JSON on stdout.
    Json,
    /// Exit 0 and text on stdout, compared verbatim.
    Text,
    /// A failure: exit code and the stderr line.
    Error,
}

/// The manifest.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    case: Vec<Case>,
}

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn manifest() -> Manifest {
    let path = golden_dir().join("cases.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn recording() -> bool {
    std::env::var_os("CTC_GOLDEN_RECORD").is_some_and(|v| v == "1")
}

fn ctc_binary() -> PathBuf {
    std::env::var_os("CTC_GOLDEN_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_ctc")))
}

/// The relative tolerance of a command.
fn tolerance(command: &str) -> f64 {
    match command {
        "simulate" | "cycles" => DYNAMIC_REL,
        _ => LINEAR_REL,
    }
}

/// The output of one run.
struct Outcome {
    code: i32,
    stdout: String,
    stderr: String,
}

fn run(args: &[String]) -> Outcome {
    let out = Command::new(ctc_binary())
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the ctc binary runs");
    Outcome {
        code: out
            .status
            .code()
            .expect("ctc exits normally, not by a signal"),
        stdout: String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        stderr: String::from_utf8(out.stderr).expect("stderr is UTF-8"),
    }
}

/// The recorded form of a failure.
fn error_record(o: &Outcome) -> Value {
    serde_json::json!({ "exit_code": o.code, "stderr": o.stderr.trim_end() })
}

/// Records one case; `Err` if the run does not have the case's kind.
fn record(case: &Case, o: &Outcome) -> Result<(), String> {
    let text = match case.kind {
        Kind::Json | Kind::Text if o.code != 0 => {
            return Err(format!(
                "expected success, got exit {}: {}",
                o.code,
                o.stderr.trim_end()
            ));
        }
        Kind::Json => {
            serde_json::from_str::<Value>(&o.stdout).map_err(|e| format!("bad JSON: {e}"))?;
            o.stdout.clone()
        }
        Kind::Text => o.stdout.clone(),
        Kind::Error if o.code == 0 => return Err("expected a failure, got exit 0".into()),
        Kind::Error => {
            let mut s = serde_json::to_string_pretty(&error_record(o)).expect("serializes");
            s.push('\n');
            s
        }
    };
    let path = golden_dir().join(&case.file);
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// Compares one run with its recorded file; the differences, empty if none.
fn check(case: &Case, o: &Outcome) -> Vec<String> {
    let path = golden_dir().join(&case.file);
    let golden = match std::fs::read_to_string(&path) {
        Ok(s) => s,
        Err(e) => {
            return vec![format!(
                "missing golden file {} ({e}); record it with CTC_GOLDEN_RECORD=1 cargo test \
                 --test golden_outputs, from a commit whose outputs are the reference",
                path.display()
            )];
        }
    };
    match case.kind {
        Kind::Json | Kind::Text if o.code != 0 => vec![format!(
            "exit {} (recorded: success): {}",
            o.code,
            o.stderr.trim_end()
        )],
        Kind::Text if o.stdout != golden => {
            let line = o
                .stdout
                .lines()
                .zip(golden.lines())
                .position(|(a, b)| a != b)
                .unwrap_or_else(|| o.stdout.lines().count().min(golden.lines().count()));
            vec![format!("stdout differs from line {}", line + 1)]
        }
        Kind::Text => vec![],
        Kind::Json => match serde_json::from_str::<Value>(&o.stdout) {
            Err(e) => vec![format!("stdout is not JSON: {e}")],
            Ok(now) => {
                let was: Value = serde_json::from_str(&golden).expect("golden file is JSON");
                diff(&was, &now, tolerance(&case.args[0]))
            }
        },
        Kind::Error => {
            let was: Value = serde_json::from_str(&golden).expect("golden file is JSON");
            let mut d = Vec::new();
            if !o.stdout.is_empty() {
                d.push(format!("stdout not empty: {}", o.stdout));
            }
            let now = error_record(o);
            if now != was {
                d.push(format!("recorded failure {was}, now {now}"));
            }
            d
        }
    }
}

/// The differences between the recorded `was` and the current `now` at relative tolerance
/// `rel` (see the module docs for the rule).
fn diff(was: &Value, now: &Value, rel: f64) -> Vec<String> {
    let mut scales = BTreeMap::new();
    column_scales(was, &mut String::new(), &mut scales);
    let mut out = Vec::new();
    compare(
        was,
        now,
        &mut String::new(),
        &mut String::new(),
        &scales,
        rel,
        &mut out,
    );
    out
}

/// The key of an array element in index-free paths: `[]`, or `[i]` inside a tuple array.
fn element_key(column: &str, i: usize) -> String {
    if TUPLE_ARRAYS.contains(&column) {
        format!("[{i}]")
    } else {
        "[]".to_owned()
    }
}

/// The largest magnitude of the numbers at each index-free path of `v`.
fn column_scales(v: &Value, column: &mut String, scales: &mut BTreeMap<String, f64>) {
    match v {
        Value::Number(n) => {
            let s = scales.entry(column.clone()).or_insert(0.0);
            *s = s.max(n.as_f64().map_or(0.0, f64::abs));
        }
        Value::Array(items) => {
            let (base, col) = (column.len(), column.clone());
            for (i, item) in items.iter().enumerate() {
                column.push_str(&element_key(&col, i));
                column_scales(item, column, scales);
                column.truncate(base);
            }
        }
        Value::Object(map) => {
            let base = column.len();
            for (k, item) in map {
                column.push('.');
                column.push_str(k);
                column_scales(item, column, scales);
                column.truncate(base);
            }
        }
        Value::Null | Value::Bool(_) | Value::String(_) => {}
    }
}

/// Compares `was` and `now` at `path` (with indices, for messages) and `column` (index-free).
fn compare(
    was: &Value,
    now: &Value,
    path: &mut String,
    column: &mut String,
    scales: &BTreeMap<String, f64>,
    rel: f64,
    out: &mut Vec<String>,
) {
    if out.len() >= MAX_DIFFS {
        return;
    }
    let at = |p: &str| {
        if p.is_empty() {
            ".".to_owned()
        } else {
            p.to_owned()
        }
    };
    match (was, now) {
        (Value::Number(a), Value::Number(b)) => {
            let ints = |n: &serde_json::Number| n.is_i64() || n.is_u64();
            if ints(a) && ints(b) {
                if a != b {
                    out.push(format!("{}: integer {a} is now {b}", at(path)));
                }
                return;
            }
            let (x, y) = (a.as_f64().expect("finite"), b.as_f64().expect("finite"));
            let scale = scales.get(column.as_str()).copied().unwrap_or(0.0);
            let allowed = rel * x.abs().max(y.abs()).max(scale);
            if (x - y).abs() > allowed {
                out.push(format!(
                    "{}: {x:e} is now {y:e} (|diff| {:.3e} > allowed {allowed:.3e})",
                    at(path),
                    (x - y).abs()
                ));
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!(
                    "{}: array of {} is now of {}",
                    at(path),
                    a.len(),
                    b.len()
                ));
                return;
            }
            let (pb, cb) = (path.len(), column.len());
            let col = column.clone();
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                path.push_str(&format!("[{i}]"));
                column.push_str(&element_key(&col, i));
                compare(x, y, path, column, scales, rel, out);
                path.truncate(pb);
                column.truncate(cb);
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            let ka: BTreeSet<&String> = a.keys().collect();
            let kb: BTreeSet<&String> = b.keys().collect();
            if ka != kb {
                out.push(format!(
                    "{}: keys {:?} are now {:?}",
                    at(path),
                    ka.difference(&kb).collect::<Vec<_>>(),
                    kb.difference(&ka).collect::<Vec<_>>()
                ));
                return;
            }
            let (pb, cb) = (path.len(), column.len());
            for (k, x) in a {
                path.push('.');
                path.push_str(k);
                column.push('.');
                column.push_str(k);
                match field_rule(column) {
                    Some(rule) => {
                        if let Some(problem) = compare_by_rule(rule, (x, &b[k]), (a, b)) {
                            out.push(format!("{path}: {problem}"));
                        }
                    }
                    None => compare(x, &b[k], path, column, scales, rel, out),
                }
                path.truncate(pb);
                column.truncate(cb);
            }
        }
        _ if was == now => {}
        _ => out.push(format!("{}: {was} is now {now}", at(path))),
    }
}

/// The per-field rule of the index-free path `column`, if it has one.
fn field_rule(column: &str) -> Option<FieldRule> {
    FIELD_RULES
        .iter()
        .find(|(c, _)| *c == column)
        .map(|&(_, rule)| rule)
}

/// Compares the recorded and current values `x` of one field under `rule`; `objects` are the
/// recorded and current objects holding the field (for a sibling error estimate). The
/// difference, if any.
fn compare_by_rule(
    rule: FieldRule,
    x: (&Value, &Value),
    objects: (
        &serde_json::Map<String, Value>,
        &serde_json::Map<String, Value>,
    ),
) -> Option<String> {
    let (Some(a), Some(b)) = (x.0.as_f64(), x.1.as_f64()) else {
        return (x.0 != x.1).then(|| format!("{} is now {}", x.0, x.1));
    };
    match rule {
        FieldRule::WithinOwnError { error } => {
            let err = |o: &serde_json::Map<String, Value>| o.get(error).and_then(Value::as_f64);
            let (Some(ea), Some(eb)) = (err(objects.0), err(objects.1)) else {
                return Some(format!("its error estimate `{error}` is missing"));
            };
            let allowed = ea + eb;
            ((a - b).abs() > allowed).then(|| {
                format!(
                    "{a:e} ± {ea:e} is now {b:e} ± {eb:e} (|diff| {:.3e} > {error} sum {allowed:.3e})",
                    (a - b).abs()
                )
            })
        }
        FieldRule::OrderOfMagnitude => {
            let (lo, hi) = (a.abs().min(b.abs()), a.abs().max(b.abs()));
            let agree = a == b || (lo > 0.0 && hi <= MAGNITUDE_FACTOR * lo);
            (!agree).then(|| {
                format!(
                    "error estimate {a:e} is now {b:e} (not within a factor {MAGNITUDE_FACTOR})"
                )
            })
        }
    }
}

/// Guards issue 10's "must not change": every command's JSON output on every shipped model.
#[test]
fn golden_outputs_unchanged() {
    let cases = manifest().case;
    let record_mode = recording();
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    // Two runs at a time: each run is one process, and sweeps and maps use rayon inside.
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get().min(2));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(i) else { break };
                    let outcome = run(&case.args);
                    let problems = if record_mode {
                        record(case, &outcome).err().into_iter().collect()
                    } else {
                        check(case, &outcome)
                    };
                    if !problems.is_empty() {
                        failures.lock().unwrap().push(format!(
                            "{} (ctc {}):\n    {}",
                            case.file,
                            case.args.join(" "),
                            problems.join("\n    ")
                        ));
                    }
                }
            });
        }
    });
    let mut failures = failures.into_inner().unwrap();
    failures.sort();
    assert!(
        failures.is_empty(),
        "{} of {} golden cases {}:\n{}",
        failures.len(),
        cases.len(),
        if record_mode {
            "could not be recorded"
        } else {
            "differ from the recorded outputs"
        },
        failures.join("\n")
    );
    if record_mode {
        eprintln!(
            "recorded {} golden files in {}",
            cases.len(),
            golden_dir().display()
        );
    }
}

/// Guards the manifest: every case has a distinct file named after its command and model,
/// every shipped model has cases for every command, and no file in tests/golden is orphaned.
#[test]
fn golden_manifest_covers_every_command_and_model_and_no_file_is_orphaned() {
    let cases = manifest().case;
    let mut files = BTreeSet::new();
    for c in &cases {
        assert!(files.insert(c.file.as_str()), "{} listed twice", c.file);
        let command = c.args[0].as_str();
        let stem = c.file.rsplit_once('.').map_or(c.file.as_str(), |(s, _)| s);
        let mut parts = stem.split("__");
        assert_eq!(
            parts.next(),
            Some(command),
            "{}: name must start with its command",
            c.file
        );
        if let Some(model) = parts.next() {
            assert_eq!(c.args.get(1).map(String::as_str), Some(model), "{}", c.file);
        }
        let ext = if c.kind == Kind::Text { "toml" } else { "json" };
        assert!(
            c.file.ends_with(ext),
            "{}: a {:?} case is a .{ext} file",
            c.file,
            c.kind
        );
    }
    for (model, _) in ctc_models::MODELS {
        for command in [
            "params", "analyze", "critical", "sweep", "map", "simulate", "cycles",
        ] {
            assert!(
                cases
                    .iter()
                    .any(|c| c.args[0] == command
                        && c.args.get(1).map(String::as_str) == Some(model)),
                "no golden case for `ctc {command} {model}`"
            );
        }
    }
    assert!(cases.iter().any(|c| c.args[0] == "models"));
    for entry in std::fs::read_dir(golden_dir()).expect("tests/golden exists") {
        let name = entry
            .expect("readable")
            .file_name()
            .into_string()
            .expect("UTF-8");
        assert!(
            name == "cases.toml" || files.contains(name.as_str()),
            "tests/golden/{name} is in no case of cases.toml"
        );
    }
}

/// Guards the comparison itself: a float beyond the tolerance is reported, one within it is not.
#[test]
fn golden_diff_rejects_a_number_beyond_the_relative_tolerance() {
    let was = serde_json::json!({ "speed": 31.444723829727504 });
    let close = serde_json::json!({ "speed": 31.444723829727504 * (1.0 + 5e-13) });
    let far = serde_json::json!({ "speed": 31.444723829727504 * (1.0 + 5e-12) });
    assert!(diff(&was, &close, LINEAR_REL).is_empty());
    let d = diff(&was, &far, LINEAR_REL);
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(d[0].starts_with(".speed: "), "{d:?}");
    assert!(diff(&was, &far, DYNAMIC_REL).is_empty());
}

/// Guards the absolute floor: rounding noise of a zero next to its column's scale passes,
/// a real change of that zero does not, and an all-zero column demands exact zeros.
#[test]
fn golden_diff_floors_near_zero_values_by_their_column_scale() {
    let was = serde_json::json!({ "eigenvalue": [4.440892098500626e-16, 3.537] });
    let noise = serde_json::json!({ "eigenvalue": [-1.3e-15, 3.537] });
    let moved = serde_json::json!({ "eigenvalue": [1e-10, 3.537] });
    assert!(diff(&was, &noise, LINEAR_REL).is_empty());
    assert_eq!(diff(&was, &moved, LINEAR_REL).len(), 1);
    let zeros = serde_json::json!({ "x0": { "vy1": 0.0 } });
    let tiny = serde_json::json!({ "x0": { "vy1": 1e-300 } });
    assert_eq!(diff(&zeros, &tiny, DYNAMIC_REL).len(), 1);
}

/// Guards the tuple rule: in `folds: [[speed, amplitude]]` the speed does not set the scale of
/// the amplitude.
#[test]
fn golden_diff_keeps_positions_in_tuple_arrays() {
    let was = serde_json::json!({ "folds": [[31.4444, 0.0106]] });
    let now = serde_json::json!({ "folds": [[31.4444, 0.0106 + 1e-8]] });
    let d = diff(&was, &now, DYNAMIC_REL);
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(d[0].starts_with(".folds[0][1]: "), "{d:?}");
}

/// Guards the structural rules: keys, lengths, strings, bools, nulls and integers must match.
#[test]
fn golden_diff_rejects_changed_structure_strings_and_integers() {
    let was = serde_json::json!({
        "label": "yaw", "stable": true, "critical": null, "samples": 301, "points": [1.0, 2.0]
    });
    let cases = [
        serde_json::json!({ "label": "roll", "stable": true, "critical": null, "samples": 301, "points": [1.0, 2.0] }),
        serde_json::json!({ "label": "yaw", "stable": false, "critical": null, "samples": 301, "points": [1.0, 2.0] }),
        serde_json::json!({ "label": "yaw", "stable": true, "critical": 1.0, "samples": 301, "points": [1.0, 2.0] }),
        serde_json::json!({ "label": "yaw", "stable": true, "critical": null, "samples": 302, "points": [1.0, 2.0] }),
        serde_json::json!({ "label": "yaw", "stable": true, "critical": null, "samples": 301, "points": [1.0] }),
        serde_json::json!({ "label": "yaw", "stable": true, "critical": null, "points": [1.0, 2.0] }),
        serde_json::json!({ "label": "yaw", "stable": true, "critical": null, "samples": 301, "points": [1.0, 2.0], "extra": 0 }),
    ];
    for now in &cases {
        assert_eq!(diff(&was, now, DYNAMIC_REL).len(), 1, "{now}");
    }
    assert!(diff(&was, &was, LINEAR_REL).is_empty());
}

/// Guards the per-field rule of `l₁`: a change within the sum of the two runs' own error
/// estimates passes (the 1.5e-10 move of the Hopf point found by the critical-speed solver),
/// one beyond it fails, and a relative 1e-8 is not what decides.
#[test]
fn golden_l1_is_checked_against_its_own_error_estimate() {
    let hopf = |l1: f64, err: f64| serde_json::json!({ "hopf": { "first_lyapunov_coefficient": l1, "l1_error": err } });
    let was = hopf(9.189808434300961e-4, 5e-11);
    // 1.2e-8 relative, 1.1e-11 absolute: beyond DYNAMIC_REL, within the error bars.
    assert!(diff(&was, &hopf(9.189808545e-4, 6e-11), DYNAMIC_REL).is_empty());
    // 2e-10 absolute: beyond 5e-11 + 6e-11.
    let d = diff(
        &was,
        &hopf(9.189808434300961e-4 + 2e-10, 6e-11),
        DYNAMIC_REL,
    );
    assert_eq!(d.len(), 1, "{d:?}");
    assert!(
        d[0].starts_with(".hopf.first_lyapunov_coefficient: "),
        "{d:?}"
    );
    // An exact zero with a zero error (a degenerate Hopf point) must stay exactly zero.
    assert!(diff(&hopf(0.0, 0.0), &hopf(0.0, 0.0), DYNAMIC_REL).is_empty());
    assert_eq!(
        diff(&hopf(0.0, 0.0), &hopf(1e-15, 0.0), DYNAMIC_REL).len(),
        1
    );
}

/// Guards the per-field rule of `l1_error`: an error estimate is compared by order of
/// magnitude (estm_mft's 1e-10 -> 3e-11 passes), a change by more than a factor 10 either way
/// fails, and a zero estimate must stay zero.
#[test]
fn golden_l1_error_is_compared_by_order_of_magnitude() {
    let err = |e: f64| serde_json::json!({ "hopf": { "first_lyapunov_coefficient": 0.05, "l1_error": e } });
    assert!(diff(&err(1e-10), &err(3e-11), DYNAMIC_REL).is_empty());
    assert!(diff(&err(6e-11), &err(7e-11), DYNAMIC_REL).is_empty());
    assert!(diff(&err(6e-11), &err(5e-10), DYNAMIC_REL).is_empty());
    for now in [7e-10, 5e-12] {
        let d = diff(&err(6e-11), &err(now), DYNAMIC_REL);
        assert_eq!(d.len(), 1, "{now}: {d:?}");
        assert!(d[0].starts_with(".hopf.l1_error: "), "{d:?}");
    }
    assert!(diff(&err(0.0), &err(0.0), DYNAMIC_REL).is_empty());
    assert_eq!(diff(&err(0.0), &err(1e-20), DYNAMIC_REL).len(), 1);
}
