//! The compile-and-compare property: a seeded sample of `Ok` cases is emitted as modules of one
//! generated crate (depending on `ctc-runtime` by path), built once with cargo, and each model's
//! `rhs` at a random point is compared with an independent evaluation from the engine's own
//! expressions: `A` and `R` evaluated on the graph, `f = A⁻¹(−R)` solved with nalgebra.

use crate::check::{self, Failure};
use crate::mutate::{Corpus, abbreviate};
use codegen::EmitOptions;
use nalgebra::DMatrix;
use proc_macro2::TokenStream;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::str::FromStr;
use std::sync::Arc;

/// Relative tolerance of the `rhs` comparison (∞-norm of the difference over that of `f`).
pub const TOLERANCE: f64 = 1e-10;

/// Above this condition number of `A` the reference solve is not trusted to [`TOLERANCE`].
pub const MAX_CONDITION: f64 = 1e4;

/// Above this condition number an accepted model's `A` counts as singular (random points are
/// never on a singular set of a regular model).
pub const SINGULAR_CONDITION: f64 = 1e12;

/// What the sample did.
#[derive(Clone, Debug, Default)]
pub struct CompileReport {
    /// Cases whose emitted code was compiled.
    pub compiled: usize,
    /// Cases whose `rhs` was compared with the engine.
    pub compared: usize,
    /// Cases compiled but not compared (no finite, well-conditioned reference at the point).
    pub not_comparable: usize,
    /// Failures: case index and what failed.
    pub failures: Vec<(u64, Failure)>,
}

/// `k` indices out of `ok`, chosen by `seed`, in increasing order: those with the smallest
/// seeded key, so whether a case is sampled depends on that case alone (not on which other
/// cases happened to be `Ok`).
pub fn choose(seed: u64, ok: &[u64], k: usize) -> Vec<u64> {
    let key = |i: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xC0FF_EE00_C0FF_EE00);
        rng.set_stream(i);
        rng.random::<u64>()
    };
    let mut v: Vec<(u64, u64)> = ok.iter().map(|&i| (key(i), i)).collect();
    v.sort_unstable();
    let mut out: Vec<u64> = v.into_iter().take(k).map(|(_, i)| i).collect();
    out.sort_unstable();
    out
}

struct Prepared {
    index: u64,
    file: String,
    model: String,
    n: usize,
    nu: usize,
    x: Vec<f64>,
    u: Vec<f64>,
    p: Vec<f64>,
    reference: Option<Vec<f64>>,
    singular: Option<String>,
}

/// The evaluation point of case `index`: states and inputs in [−1, 1], parameters in [0.5, 2].
fn point(seed: u64, index: u64, n: usize, nu: usize, np: usize) -> [Vec<f64>; 3] {
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(0x9E37_79B9_7F4A_7C15));
    rng.set_stream(index);
    let mut v = |k: usize, lo: f64, hi: f64| -> Vec<f64> {
        (0..k).map(|_| rng.random_range(lo..hi)).collect()
    };
    [v(n, -1.0, 1.0), v(nu, -1.0, 1.0), v(np, 0.5, 2.0)]
}

/// Derives and emits case `index`, computing the engine's reference `f` at its point.
fn prepare(corpus: &Corpus, seed: u64, index: u64) -> Result<Prepared, String> {
    let case = corpus.case(seed, index);
    let ts = TokenStream::from_str(&case.source).map_err(|e| e.to_string())?;
    let mut resolve = check::resolver(corpus);
    let sys = codegen::derive_source(ts, &mut resolve).map_err(|d| d.to_string())?;
    let items = codegen::emit::emit(
        &sys,
        &EmitOptions {
            serde_feature: false,
        },
    );
    let file = syn::parse2::<syn::File>(items).map_err(|e| e.to_string())?;
    let l = &sys.lowered;
    let (n, nu, np) = (l.states.len(), l.inputs.len(), l.params.len());
    let [x, u, p] = point(seed, index, n, nu, np);
    let mut env = HashMap::new();
    for (syms, vals) in [(&l.states, &x), (&l.inputs, &u), (&l.params, &p)] {
        for (s, v) in syms.iter().zip(vals.iter()) {
            env.insert(*s, *v);
        }
    }
    let roots: Vec<_> = sys.a.iter().flatten().chain(&sys.rem).copied().collect();
    let vals = l
        .graph
        .eval_many(&roots, &|s| env.get(&s).copied().unwrap_or(f64::NAN));
    let a = DMatrix::from_row_slice(n, n, &vals[..n * n]);
    let r = nalgebra::DVector::from_column_slice(&vals[n * n..]);
    let reference = reference_rhs(&a, &r);
    let at = format!("x = {x:?}, u = {u:?}, p = {p:?}");
    let singular = if a.iter().any(|v| v.is_infinite()) {
        Some(format!("A = {a:?} has an infinite entry at {at}"))
    } else if n > 0 && a.iter().all(|v| v.is_finite()) {
        let sv = a.clone().singular_values();
        (!(sv.min() > 0.0 && sv.max() / sv.min() < SINGULAR_CONDITION))
            .then(|| format!("A = {a:?} is singular at {at} (singular values {sv:?})"))
    } else {
        None
    };
    Ok(Prepared {
        index,
        file: prettyplease::unparse(&file),
        model: l.def.name.to_string(),
        n,
        nu,
        x,
        u,
        p,
        reference,
        singular,
    })
}

/// `f = A⁻¹(−R)` when `A` and `R` are finite and `A` is well conditioned.
fn reference_rhs(a: &DMatrix<f64>, r: &nalgebra::DVector<f64>) -> Option<Vec<f64>> {
    if a.iter().chain(r.iter()).any(|v| !v.is_finite()) {
        return None;
    }
    if a.nrows() > 0 {
        let sv = a.clone().singular_values();
        let (mx, mn) = (sv.max(), sv.min());
        if !(mn > 0.0 && mx / mn < MAX_CONDITION) {
            return None;
        }
    }
    let f = a.clone().lu().solve(&(-r))?;
    f.iter()
        .all(|v| v.is_finite())
        .then(|| f.iter().copied().collect())
}

fn lit(v: f64) -> String {
    format!("{v:?}f64")
}

fn list(vs: &[f64]) -> String {
    vs.iter().map(|v| lit(*v)).collect::<Vec<_>>().join(", ")
}

/// The `main.rs` line that evaluates one module (one line each, so errors map back).
fn main_line(p: &Prepared) -> String {
    let m = format!("m_{}", p.index);
    let (name, params) = (&p.model, format!("{}Params", p.model));
    format!(
        "    {{ let r = ::std::panic::catch_unwind(|| {{ let p = {m}::{params}::from_array([{}]); \
         let x = ::ctc_runtime::nalgebra::SVector::<f64, {}>::from_column_slice(&[{}]); \
         let u = ::ctc_runtime::nalgebra::SVector::<f64, {}>::from_column_slice(&[{}]); \
         {m}::{name}::rhs(&x, &u, &p).as_slice().to_vec() }}); report({}, r); }}\n",
        list(&p.p),
        p.n,
        list(&p.x),
        p.nu,
        list(&p.u),
        p.index
    )
}

const MAIN_HEAD: &str = "#![allow(warnings)]\n";
const MAIN_FNS: &str = "fn report(i: u64, r: ::std::thread::Result<Vec<f64>>) {\n    match r {\n        Ok(v) => println!(\"{i} ok {}\", v.iter().map(|x| format!(\"{x:?}\")).collect::<Vec<_>>().join(\" \")),\n        Err(e) => {\n            let m = e.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| e.downcast_ref::<String>().cloned()).unwrap_or_default();\n            println!(\"{i} panic {}\", m.replace('\\n', \" \"));\n        }\n    }\n}\nfn main() {\n    ::std::panic::set_hook(Box::new(|_| {}));\n";

fn write_crate(dir: &Path, preps: &[&Prepared]) -> Result<BTreeMap<usize, u64>, String> {
    let io = |e: std::io::Error| format!("cannot write the sample crate: {e}");
    let src = dir.join("src");
    if src.exists() {
        std::fs::remove_dir_all(&src).map_err(io)?;
    }
    std::fs::create_dir_all(&src).map_err(io)?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let runtime = root.join("runtime").canonicalize().map_err(io)?;
    let manifest = format!(
        "[package]\nname = \"ctc-fuzz-compiled\"\nversion = \"0.0.0\"\nedition = \"2024\"\npublish = false\n\n\
         [dependencies]\nctc-runtime = {{ path = {:?} }}\n\n[profile.dev]\ndebug = false\nincremental = false\n\n[workspace]\n",
        runtime.display().to_string()
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).map_err(io)?;
    if let Ok(lock) = std::fs::read(root.join("Cargo.lock")) {
        std::fs::write(dir.join("Cargo.lock"), lock).map_err(io)?;
    }
    let mut main = String::from(MAIN_HEAD);
    let mut lines = BTreeMap::new();
    for p in preps {
        let _ = writeln!(main, "mod m_{};", p.index);
        lines.insert(main.lines().count(), p.index);
        std::fs::write(src.join(format!("m_{}.rs", p.index)), &p.file).map_err(io)?;
    }
    main.push_str(MAIN_FNS);
    for p in preps {
        main.push_str(&main_line(p));
        lines.insert(main.lines().count(), p.index);
    }
    main.push_str("}\n");
    std::fs::write(src.join("main.rs"), main).map_err(io)?;
    Ok(lines)
}

/// Where the sample crate is built: `$CARGO_TARGET_DIR/ctc-fuzz-compiled` (or the workspace's
/// `target/`), so its dependencies are compiled once across runs.
pub fn default_target_dir() -> PathBuf {
    let t = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"));
    t.join("ctc-fuzz-compiled")
}

/// Compiles the cases `indices` of `seed` (all `Ok` expansions) and compares their `rhs`.
pub fn compile_and_compare(
    corpus: &Arc<Corpus>,
    seed: u64,
    indices: &[u64],
    target_dir: &Path,
) -> CompileReport {
    let mut rep = CompileReport::default();
    let mut preps = Vec::new();
    for &i in indices {
        let c = Arc::clone(corpus);
        let h = std::thread::Builder::new()
            .stack_size(check::STACK_BYTES)
            .spawn(move || prepare(&c, seed, i));
        match h.map(|h| h.join()) {
            Ok(Ok(Ok(p))) => preps.push(p),
            Ok(Ok(Err(e))) => rep.failures.push((
                i,
                Failure::Compile(format!("cannot re-derive the case: {e}")),
            )),
            _ => rep.failures.push((
                i,
                Failure::Panic("re-deriving the case for the sample panicked".into()),
            )),
        }
    }
    for p in &preps {
        if let Some(s) = &p.singular {
            rep.failures
                .push((p.index, Failure::SingularMass(s.clone())));
        }
    }
    if preps.is_empty() {
        return rep;
    }
    let dir = std::env::temp_dir().join(format!("ctc-fuzz-compiled-{}", std::process::id()));
    let _cleanup = RemoveOnDrop(dir.clone());
    let mut live: Vec<&Prepared> = preps.iter().collect();
    let (mut checked, mut built) = (false, false);
    for _attempt in 0..6 {
        // `check` finds the modules that do not compile (cheaper than a build); once it
        // passes, one `build`.
        let verb = if checked { "build" } else { "check" };
        let CargoRun { ok, bad, why } = match cargo(verb, &dir, target_dir, &live) {
            Ok(r) => r,
            Err(e) => {
                rep.failures
                    .extend(live.iter().map(|p| (p.index, Failure::Compile(e.clone()))));
                return rep;
            }
        };
        if ok {
            if checked {
                built = true;
                break;
            }
            checked = true;
            continue;
        }
        let bad = if bad.is_empty() {
            // No error names a module (rustc crashed, e.g. on its own stack): find the
            // modules that fail on their own by bisection.
            let why = why.unwrap_or_default();
            match isolate(verb, &dir, target_dir, &live, why.clone()) {
                Ok(b) if !b.is_empty() => b,
                _ => {
                    rep.failures.extend(
                        live.iter()
                            .map(|p| (p.index, Failure::Compile(format!("sample crate: {why}")))),
                    );
                    return rep;
                }
            }
        } else {
            bad
        };
        for (i, e) in &bad {
            rep.failures.push((*i, Failure::Compile(e.clone())));
        }
        live.retain(|p| !bad.contains_key(&p.index));
        if live.is_empty() {
            return rep;
        }
    }
    if !built {
        return rep;
    }
    rep.compiled = live.len();
    let exe = target_dir.join("debug").join("ctc-fuzz-compiled");
    let out = match Command::new(&exe).output() {
        Ok(o) => o,
        Err(e) => {
            let f = Failure::Mismatch(format!("cannot run {}: {e}", exe.display()));
            rep.failures
                .extend(live.iter().map(|p| (p.index, f.clone())));
            return rep;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut got: HashMap<u64, Result<Vec<f64>, String>> = HashMap::new();
    for l in stdout.lines() {
        let mut it = l.split(' ');
        let Some(i) = it.next().and_then(|s| s.parse().ok()) else {
            continue;
        };
        let v = match it.next() {
            Some("ok") => Ok(it.filter_map(|s| s.parse().ok()).collect()),
            _ => Err(it.collect::<Vec<_>>().join(" ")),
        };
        got.insert(i, v);
    }
    for p in live {
        let r = compare(p, got.get(&p.index));
        match r {
            Ok(true) => rep.compared += 1,
            Ok(false) => rep.not_comparable += 1,
            Err(f) => rep.failures.push((p.index, f)),
        }
    }
    rep
}

/// What one cargo run over the sample crate found.
struct CargoRun {
    /// Whether it succeeded.
    ok: bool,
    /// The first error of each module an error names.
    bad: BTreeMap<u64, String>,
    /// On failure, the first error naming no module, or the end of stderr.
    why: Option<String>,
}

/// Runs `cargo VERB` on the sample crate of `live`.
fn cargo(
    verb: &str,
    dir: &Path,
    target_dir: &Path,
    live: &[&Prepared],
) -> Result<CargoRun, String> {
    let lines = write_crate(dir, live)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let t0 = std::time::Instant::now();
    let out = Command::new(&cargo)
        .args([
            verb,
            "--offline",
            "--message-format",
            "short",
            "--target-dir",
        ])
        .arg(target_dir)
        .current_dir(dir)
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .output()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if std::env::var_os("CTC_FUZZ_VERBOSE").is_some() {
        eprintln!(
            "cargo {verb} of {} modules: {:.1} s",
            live.len(),
            t0.elapsed().as_secs_f64()
        );
    }
    if out.status.success() {
        return Ok(CargoRun {
            ok: true,
            bad: BTreeMap::new(),
            why: None,
        });
    }
    // `src/m_12.rs:3:5: error[E0425]: …` or `src/main.rs:9:…` → the case.
    let stderr = String::from_utf8_lossy(&out.stderr);
    let mut bad: BTreeMap<u64, String> = BTreeMap::new();
    let mut unattributed = None;
    for l in stderr.lines().filter(|l| l.contains(": error")) {
        let file = l.split(':').next().unwrap_or("");
        let idx = if let Some(m) = file
            .strip_prefix("src/m_")
            .and_then(|s| s.strip_suffix(".rs"))
        {
            m.parse().ok()
        } else if file == "src/main.rs" {
            l.split(':')
                .nth(1)
                .and_then(|n| n.parse::<usize>().ok())
                .and_then(|n| lines.get(&n).copied())
        } else {
            None
        };
        match idx {
            Some(i) => {
                bad.entry(i).or_insert_with(|| abbreviate(l, 400));
            }
            None => unattributed = unattributed.or(Some(abbreviate(l, 400))),
        }
    }
    let why = unattributed.unwrap_or_else(|| abbreviate(stderr.trim(), 800));
    Ok(CargoRun {
        ok: false,
        bad,
        why: Some(why),
    })
}

/// The modules of `live` (whose crate fails without an error naming a module) that fail on
/// their own, found by bisection, each with its error; empty when only the combination fails.
fn isolate(
    verb: &str,
    dir: &Path,
    target_dir: &Path,
    live: &[&Prepared],
    why: String,
) -> Result<BTreeMap<u64, String>, String> {
    let mut found = BTreeMap::new();
    // Every set on `todo` fails without an error naming a module.
    let mut todo = vec![(live.to_vec(), why)];
    while let Some((set, why)) = todo.pop() {
        if set.len() == 1 {
            found.insert(set[0].index, format!("alone: {why}"));
            continue;
        }
        let (a, b) = set.split_at(set.len() / 2);
        for half in [a, b] {
            let CargoRun { ok, bad, why } = cargo(verb, dir, target_dir, half)?;
            if !ok {
                if bad.is_empty() {
                    todo.push((half.to_vec(), why.unwrap_or_default()));
                } else {
                    found.extend(bad);
                }
            }
        }
    }
    Ok(found)
}

/// Removes the sample crate's sources however the run ends.
struct RemoveOnDrop(PathBuf);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        if std::env::var_os("CTC_FUZZ_KEEP").is_some() {
            eprintln!("sample crate kept in {}", self.0.display());
            return;
        }
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `Ok(true)` compared and equal, `Ok(false)` no reference, `Err` a mismatch.
fn compare(p: &Prepared, got: Option<&Result<Vec<f64>, String>>) -> Result<bool, Failure> {
    let at = format!("x = {:?}, u = {:?}, p = {:?}", p.x, p.u, p.p);
    let g = match got {
        None => return Err(Failure::Mismatch(format!("no output for the model ({at})"))),
        Some(Err(m)) => return Err(Failure::Mismatch(format!("`rhs` panicked ({m}) at {at}"))),
        Some(Ok(g)) => g,
    };
    let Some(r) = &p.reference else {
        return Ok(false);
    };
    if g.len() != r.len() {
        return Err(Failure::Mismatch(format!(
            "`rhs` has {} components, the engine {}",
            g.len(),
            r.len()
        )));
    }
    let norm = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = g
        .iter()
        .zip(r)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    if g.iter().any(|v| !v.is_finite()) || diff > TOLERANCE * norm {
        return Err(Failure::Mismatch(format!(
            "`rhs` = {g:?}, engine A⁻¹(−R) = {r:?} at {at}"
        )));
    }
    Ok(true)
}
