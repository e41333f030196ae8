//! A seeded property test over the command line's argument space: every analysis command on
//! every shipped model, with flags drawn from ordinary, extreme and malformed values (NaN, ±inf,
//! ±1e308, subnormals, 0, huge and negative counts, empty strings, unknown names among the
//! model's own parameter and state names), with and without `--json` and `--out`.
//!
//! Properties of every run: it exits 0, 2 (bad input) or 1 (a documented numerical failure),
//! never 101 (a panic) or by a signal; a failure prints nothing on stdout and exactly one
//! `error: ` line on stderr, with no number spelled out in dozens of digits; a success prints
//! no NaN, and valid JSON with `--json`; no staging directory is left beside `--out`, and a
//! failed run creates no output directory.
//!
//! CI runs 256 cases (each a few hundred ms at most: counts in ranges and grids are drawn
//! small, so a valid case stays cheap); a longer run:
//! `CTC_FUZZ_CASES=5000 cargo test -p ctc --release --test cli_fuzz -- --nocapture` (another
//! sequence with `CTC_FUZZ_SEED=N`; with `CTC_FUZZ_VERBOSE=1` every command line and its
//! outcome is printed). A case that does not
//! end within 120 s is killed and fails (a hang, not a slow case: none takes seconds).

mod cli_support;

use std::fs::File;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};

/// Floats a user might type: ordinary ones, extreme finite ones, and ones that are not finite
/// numbers at all.
const ORDINARY: &[&str] = &["0.5", "1", "2", "5", "10", "30", "50", "100", "1000", "1e5"];
const EXTREME: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e300",
    "1e20",
    "5e-324",
    "1e-308",
    "-1e-300",
    "0",
    "-0",
    "-1",
];
const NOT_FINITE: &[&str] = &[
    "nan", "NaN", "inf", "-inf", "infinity", "1e309", "", " ", "abc", "1_000", "0x10",
];

/// Counts: small valid ones (so valid cases stay cheap) and invalid ones of every kind.
const SMALL_COUNTS: &[&str] = &["2", "3", "4"];
const BAD_COUNTS: &[&str] = &[
    "0",
    "1",
    "-1",
    "1.5",
    "1e3",
    "",
    "100001",
    "18446744073709551616",
    "99999999999999999999999",
];

/// Names that no shipped model has (and the empty one).
const UNKNOWN: &[&str] = &["zz", "", "m2 ", "theta", "Self"];

/// The names of a shipped model: its name, parameters (the speed among them) and states.
#[derive(Clone, Debug)]
struct Names {
    model: &'static str,
    params: Vec<&'static str>,
    states: Vec<&'static str>,
    /// Whether `ctc cycles` is cheap enough on it (a continuation of an 8-state ESTM takes
    /// seconds in a debug build).
    small: bool,
}

fn shipped() -> Vec<Names> {
    ctc::registry::Registry::shipped()
        .entries()
        .iter()
        .map(|e| {
            let info = e.model.info();
            Names {
                model: e.name,
                params: info.params.iter().map(|p| p.name).collect(),
                states: info.states.to_vec(),
                small: info.n() <= 4,
            }
        })
        .collect()
}

/// Mostly one of `known`, sometimes an unknown name.
fn name(known: Vec<&'static str>) -> impl Strategy<Value = String> {
    prop_oneof![
        9 => select(known).prop_map(str::to_owned),
        1 => select(UNKNOWN).prop_map(str::to_owned),
    ]
}

fn float() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => select(ORDINARY).prop_map(str::to_owned),
        3 => select(EXTREME).prop_map(str::to_owned),
        1 => select(NOT_FINITE).prop_map(str::to_owned),
        1 => any::<f64>().prop_map(|v| format!("{v:e}")),
        1 => (-200.0..200.0f64).prop_map(|v| v.to_string()),
    ]
}

fn count() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => select(SMALL_COUNTS).prop_map(str::to_owned),
        1 => select(BAD_COUNTS).prop_map(str::to_owned),
    ]
}

/// `FROM:TO:N`, sometimes with a part missing or extra.
fn grid() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (float(), float(), count()).prop_map(|(a, b, n)| format!("{a}:{b}:{n}")),
        1 => (float(), float()).prop_map(|(a, b)| format!("{a}:{b}")),
        1 => (float(), float(), count(), count()).prop_map(|(a, b, n, m)| format!("{a}:{b}:{n}:{m}")),
    ]
}

/// `FROM:TO`, sometimes with a part missing or extra.
fn range() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (float(), float()).prop_map(|(a, b)| format!("{a}:{b}")),
        1 => float(),
        1 => (float(), float(), count()).prop_map(|(a, b, n)| format!("{a}:{b}:{n}")),
    ]
}

/// `NAME=VALUE` over `names`, sometimes without `=VALUE`.
fn assignment(names: impl Strategy<Value = String>) -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (names, float()).prop_map(|(n, v)| format!("{n}={v}")),
        1 => float(),
    ]
}

fn flag(
    name: &'static str,
    value: impl Strategy<Value = String>,
) -> impl Strategy<Value = Vec<String>> {
    prop::option::weighted(0.4, value).prop_map(move |v| match v {
        Some(v) => vec![name.to_owned(), v],
        None => Vec::new(),
    })
}

fn repeated(
    name: &'static str,
    value: impl Strategy<Value = String>,
) -> impl Strategy<Value = Vec<String>> {
    prop::collection::vec(value, 0..=2)
        .prop_map(move |vs| vs.into_iter().flat_map(|v| [name.to_owned(), v]).collect())
}

/// The model argument (mostly given, sometimes left to the default or unknown), overrides and
/// rarely a parameter file.
fn model_flags(n: &Names) -> impl Strategy<Value = Vec<String>> + use<> {
    let files = &["/dev/null", "/dev/zero", "/", "/no/such/file.toml"][..];
    let model = prop_oneof![
        18 => Just(Some(n.model)),
        1 => Just(None),
        1 => Just(Some("nope")),
    ];
    (
        model,
        repeated("--set", assignment(name(n.params.clone()))),
        prop::option::weighted(0.03, select(files)),
    )
        .prop_map(|(model, set, file)| {
            let mut v: Vec<String> = model.into_iter().map(str::to_owned).collect();
            v.extend(set);
            if let Some(f) = file {
                v.extend(["--params".to_owned(), f.to_owned()]);
            }
            v
        })
}

/// `NAME:FROM:TO:N` of a map axis.
fn axis(n: &Names) -> impl Strategy<Value = String> + use<> {
    prop_oneof![
        8 => (name(n.params.clone()), float(), float(), count())
            .prop_map(|(p, a, b, n)| format!("{p}:{a}:{b}:{n}")),
        1 => grid(),
    ]
}

/// End times and frequencies that keep a simulation cheap (a few seconds of motion at a few
/// hertz), extreme ones that fail or end at once, and invalid ones. A long run at a moderate
/// frequency (`--t-end 1e5`, `steer-sine:1:1e5:…`) is bounded only by the integrator's step
/// budget, which takes minutes in a debug build; the fuzzer leaves those out.
const SHORT: &[&str] = &["0.1", "0.5", "1", "2", "5"];
const EXTREME_RATE: &[&str] = &[
    "1e20", "1e300", "1e308", "5e-324", "0", "-0", "-1", "-1e308",
];

fn short() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => select(SHORT).prop_map(str::to_owned),
        1 => select(EXTREME_RATE).prop_map(str::to_owned),
        1 => select(NOT_FINITE).prop_map(str::to_owned),
    ]
}

/// The input of `ctc simulate`.
fn input() -> impl Strategy<Value = String> {
    prop_oneof![
        1 => Just("none".to_owned()),
        3 => (float(), float()).prop_map(|(a, d)| format!("steer-pulse:{a}:{d}")),
        3 => (float(), short(), float()).prop_map(|(a, f, c)| format!("steer-sine:{a}:{f}:{c}")),
        1 => Just("steer-pulse:1".to_owned()),
        1 => Just("wiggle".to_owned()),
    ]
}

fn words(words: &[&str]) -> Vec<String> {
    words.iter().map(|w| w.to_string()).collect()
}

/// One command line on model `n`, without `--json` / `--out`.
fn command_on(n: Names) -> BoxedStrategy<Vec<String>> {
    let analyze = (model_flags(&n), flag("--speeds", grid()))
        .prop_map(|(m, s)| [words(&["analyze"]), m, s].concat());
    let critical = (model_flags(&n), flag("--range", range()))
        .prop_map(|(m, r)| [words(&["critical"]), m, r].concat());
    let sweep = (
        model_flags(&n),
        name(n.params.clone()),
        grid(),
        flag("--range", range()),
    )
        .prop_map(|(m, p, v, r)| [words(&["sweep", "--param", &p, "--values", &v]), m, r].concat());
    let map = (
        model_flags(&n),
        axis(&n),
        axis(&n),
        repeated("--variant", assignment(name(n.params.clone()))),
    )
        .prop_map(|(m, x, y, var)| [words(&["map", "--x", &x, "--y", &y]), m, var].concat());
    let simulate = (
        model_flags(&n),
        flag("--speed", float()),
        repeated("--x0", assignment(name(n.states.clone()))),
        flag("--input", input()),
        flag("--t-end", short()),
        flag("--dt", float()),
    )
        .prop_map(|(m, v, x0, u, t, dt)| [words(&["simulate"]), m, v, x0, u, t, dt].concat());
    // `--max-points` always given: the continuation's cost grows with the number of orbits.
    let cycles = (
        model_flags(&n),
        flag("--range", range()),
        flag("--state", name(n.states.clone())),
        count(),
        flag("--max-amplitude", float()),
    )
        .prop_map(|(m, r, s, k, a)| [words(&["cycles", "--max-points", &k]), m, r, s, a].concat());
    let mut arms = vec![
        (3, analyze.boxed()),
        (2, critical.boxed()),
        (2, sweep.boxed()),
        (3, map.boxed()),
        (4, simulate.boxed()),
    ];
    if n.small {
        arms.push((2, cycles.boxed()));
    }
    proptest::strategy::Union::new_weighted(arms).boxed()
}

/// One command line on one of the shipped models, without `--json` / `--out`.
fn command() -> impl Strategy<Value = Vec<String>> {
    select(shipped()).prop_flat_map(command_on)
}

/// The number of cases: 256 in CI, `CTC_FUZZ_CASES` for a longer run.
fn cases() -> u32 {
    std::env::var("CTC_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256)
}

/// The seed: fixed in CI, `CTC_FUZZ_SEED` for another sequence.
fn seed() -> u64 {
    std::env::var("CTC_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x0009_c11f)
}

/// Whether `s` spells a number out in more than 40 digits (an error line should say `1e308`).
fn has_long_digit_run(s: &str) -> bool {
    let mut run = 0;
    for c in s.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        if run > 40 {
            return true;
        }
    }
    false
}

/// Every file under `dir` with "NaN" in it.
fn files_with_nan(dir: &Path) -> Vec<String> {
    let mut bad = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let path = e.unwrap().path();
        if std::fs::read_to_string(&path).is_ok_and(|t| t.contains("NaN")) {
            bad.push(path.display().to_string());
        }
    }
    bad
}

/// Runs one case and checks the properties: its exit status, or the message of the first
/// property violated.
fn check(args: &[String], json: bool, out: bool) -> Result<usize, String> {
    let tmp = tempfile::tempdir().unwrap();
    let target = tmp.path().join("run");
    let mut argv = args.to_vec();
    if json {
        argv.push("--json".into());
    }
    // `critical` has no --out (clap's one-line error is covered, but once is enough).
    if out && args[0] != "critical" {
        argv.extend(["--out".into(), target.display().to_string()]);
    }
    let (so, se) = (tmp.path().join("stdout"), tmp.path().join("stderr"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_ctc"))
        .args(&argv)
        .current_dir(tmp.path())
        .stdin(Stdio::null())
        .stdout(File::create(&so).unwrap())
        .stderr(File::create(&se).unwrap())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("ctc {argv:?} hangs (killed after 120 s)"));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stdout = String::from_utf8_lossy(&std::fs::read(&so).unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&std::fs::read(&se).unwrap()).into_owned();
    if std::env::var_os("CTC_FUZZ_VERBOSE").is_some() {
        eprintln!("{status} {argv:?} {}", stderr.trim_end());
    }
    let ctx = || format!("ctc {argv:?}: {status}\nstderr: {stderr}\nstdout: {stdout:.2000}");
    let code = status
        .code()
        .ok_or_else(|| format!("killed by a signal: {}", ctx()))?;
    let leftovers: Vec<String> = cli_support::entries(tmp.path())
        .into_iter()
        .filter(|e| e.contains(".ctc-tmp-") || e.contains(".ctc-probe-"))
        .collect();
    if !leftovers.is_empty() {
        return Err(format!("staging left: {leftovers:?}: {}", ctx()));
    }
    match code {
        0 => {
            if stdout.contains("NaN") {
                return Err(format!("NaN on stdout: {}", ctx()));
            }
            if !stderr.is_empty() {
                return Err(format!("success with stderr: {}", ctx()));
            }
            if json {
                serde_json::from_str::<serde_json::Value>(&stdout)
                    .map_err(|e| format!("bad JSON ({e}): {}", ctx()))?;
            }
            if out && args[0] != "critical" {
                if !target.is_dir() {
                    return Err(format!("no --out directory: {}", ctx()));
                }
                let nan = files_with_nan(&target);
                if !nan.is_empty() {
                    return Err(format!("NaN in {nan:?}: {}", ctx()));
                }
            }
        }
        1 | 2 => {
            let lines: Vec<&str> = stderr.lines().collect();
            if !stdout.is_empty() {
                return Err(format!("failure with stdout: {}", ctx()));
            }
            if lines.len() != 1 || !lines[0].starts_with("error: ") {
                return Err(format!("not one error line: {}", ctx()));
            }
            if has_long_digit_run(lines[0]) || stderr.contains("panicked") {
                return Err(format!("unreadable error line: {}", ctx()));
            }
            if target.exists() {
                return Err(format!("a failed run wrote --out: {}", ctx()));
            }
        }
        _ => return Err(format!("exit status {code}: {}", ctx())),
    }
    Ok(code as usize)
}

#[test]
fn cli_never_panics_prints_nan_or_leaves_staging() {
    // The strategy's value trees nest deeply; a debug build needs more than the default
    // 2 MiB test-thread stack to walk them.
    let run = std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(|| {
            let config = Config {
                cases: cases(),
                rng_seed: RngSeed::Fixed(seed()),
                failure_persistence: None,
                max_shrink_iters: 64,
                ..Config::default()
            };
            let mut runner = TestRunner::new(config);
            let codes = std::cell::RefCell::new([0usize; 3]);
            let strategy = (command(), any::<bool>(), prop::bool::weighted(0.4));
            let result = runner.run(&strategy, |(args, json, out)| {
                let code = check(&args, json, out).map_err(TestCaseError::fail)?;
                codes.borrow_mut()[code] += 1;
                Ok(())
            });
            let [ok, failed, bad] = *codes.borrow();
            // Shown with `--nocapture`: how the cases ended (shrinking runs count too).
            eprintln!(
                "cli_fuzz: {ok} succeeded, {bad} bad input (2), {failed} numerical failure (1)"
            );
            result
        })
        .unwrap();
    if let Err(e) = run.join().unwrap() {
        panic!("{e}");
    }
}
