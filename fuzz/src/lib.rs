//! `ctc-fuzz`: a seeded mutation fuzzer for the model DSL's code generator (`codegen`).
//!
//! Cases ([`mutate`]) are the shipped models and the edge-case corpus (`fuzz/corpus/*.ctc`)
//! verbatim, then mutants of them; case `(seed, index)` always has the same source. Properties:
//! `codegen::expand` does not panic ([`check`]), does not overflow an 8 MiB stack and stays
//! within a time and memory bound (checked by running cases in worker processes,
//! [`supervise`]); every `Ok` expansion parses as a Rust file, every `Err` fallback too; a
//! seeded sample of `Ok` expansions compiles and its `rhs` agrees with the engine's own
//! evaluation ([`compile`]). See docs/fuzzing.md.

pub mod check;
pub mod compile;
pub mod mutate;
pub mod supervise;
pub mod tokens;

use check::{Failure, Outcome};
use mutate::{Corpus, abbreviate};
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// What to run.
#[derive(Clone, Debug)]
pub struct Config {
    /// The seed.
    pub seed: u64,
    /// Number of cases (indices `0..cases`).
    pub cases: u64,
    /// Bounds and parallelism.
    pub limits: supervise::Limits,
    /// How many `Ok` mutants to compile and compare (every `Ok` verbatim base is, too).
    pub compile: usize,
    /// The corpus directories (default: `models/` and `fuzz/corpus/`).
    pub dirs: Vec<PathBuf>,
}

impl Config {
    /// `cases` cases of `seed` with the default bounds, 20 compiled.
    pub fn new(seed: u64, cases: u64) -> Config {
        Config {
            seed,
            cases,
            limits: supervise::Limits::default(),
            compile: 20,
            dirs: mutate::default_dirs(),
        }
    }

    /// The worker arguments that name the corpus directories.
    pub fn dir_args(&self) -> Vec<String> {
        self.dirs
            .iter()
            .flat_map(|d| ["--dir".to_string(), d.display().to_string()])
            .collect()
    }
}

/// One failure, with what it takes to reproduce it.
#[derive(Clone, Debug)]
pub struct Reported {
    /// The run's seed.
    pub seed: u64,
    /// The case index.
    pub index: u64,
    /// The base file.
    pub base: String,
    /// What failed.
    pub failure: Failure,
    /// The mutations applied to the base, with context.
    pub mutations: Vec<String>,
    /// The case source, abbreviated.
    pub snippet: String,
}

impl fmt::Display for Reported {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "FAIL seed {} case {} [{}] base {}: {}",
            self.seed,
            self.index,
            self.failure.property(),
            self.base,
            abbreviate(&self.failure.detail(), 600)
        )?;
        if self.mutations.is_empty() {
            writeln!(f, "    (the base, unmutated)")?;
        }
        for m in &self.mutations {
            writeln!(f, "    - {m}")?;
        }
        writeln!(
            f,
            "    reproduce: cargo run -p ctc-fuzz --release -- --seed {} --case {}",
            self.seed, self.index
        )
    }
}

/// Counts and failures of a run.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Cases run.
    pub cases: u64,
    /// `Ok` expansions.
    pub ok: u64,
    /// `Err` expansions (diagnostics).
    pub err: u64,
    /// Sources that do not tokenize (not failures).
    pub unlexable: u64,
    /// Panics.
    pub panics: u64,
    /// Stack overflows.
    pub overflows: u64,
    /// Cases over the time bound.
    pub timeouts: u64,
    /// Cases over the memory bound.
    pub memory: u64,
    /// Emitted code (or fallback) that does not parse.
    pub unparsable: u64,
    /// Workers that died otherwise.
    pub crashes: u64,
    /// Sample cases compiled.
    pub compiled: u64,
    /// Sample cases whose `rhs` was compared.
    pub compared: u64,
    /// Compiled cases without a comparable reference at the point.
    pub not_comparable: u64,
    /// Sample cases that did not compile.
    pub compile_failures: u64,
    /// Sample cases whose `rhs` differs or panics.
    pub mismatches: u64,
    /// Sample cases accepted with an infinite or singular mass matrix.
    pub singular: u64,
    /// Slowest finished case (ms).
    pub slowest_ms: u64,
    /// Summed time of the finished cases (ms).
    pub total_ms: u64,
    /// Time of the compile-and-compare sample (ms).
    pub compile_ms: u64,
    /// Largest peak resident memory of a finished case (KiB).
    pub max_hwm_kib: u64,
    /// Every failure.
    pub failures: Vec<Reported>,
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cases {}: Ok {}, Err {}, unlexable {}, panics {}, overflows {}, timeouts {}, \
             over memory {}, unparsable {}, crashes {}; compile-checked {} (compared {}, \
             no reference {}), compile failures {}, rhs mismatches {}, singular A {}; slowest case {} ms, \
             finished cases {:.1} s in all, sample {:.1} s, peak RSS {} MiB; failures {}",
            self.cases,
            self.ok,
            self.err,
            self.unlexable,
            self.panics,
            self.overflows,
            self.timeouts,
            self.memory,
            self.unparsable,
            self.crashes,
            self.compiled,
            self.compared,
            self.not_comparable,
            self.compile_failures,
            self.mismatches,
            self.singular,
            self.slowest_ms,
            self.total_ms as f64 / 1e3,
            self.compile_ms as f64 / 1e3,
            self.max_hwm_kib / 1024,
            self.failures.len()
        )
    }
}

fn reported(corpus: &Corpus, seed: u64, index: u64, failure: Failure) -> Reported {
    let case = corpus.case(seed, index);
    Reported {
        seed,
        index,
        base: case.base,
        failure,
        mutations: case.mutations,
        snippet: abbreviate(&case.source, 400),
    }
}

/// Runs `cfg`: every case in worker processes of `exe` (see [`supervise::run`]), then the
/// compile-and-compare sample in `target_dir`.
pub fn run(cfg: &Config, exe: &Path, target_dir: &Path) -> Result<Report, String> {
    let corpus = Arc::new(Corpus::load(&cfg.dirs)?);
    let results = supervise::run(exe, &cfg.dir_args(), cfg.seed, cfg.cases, &cfg.limits);
    let mut rep = Report {
        cases: results.len() as u64,
        ..Report::default()
    };
    let mut ok = Vec::new();
    for r in results {
        if !matches!(r.outcome, Outcome::Fail(Failure::Timeout(_))) {
            rep.slowest_ms = rep.slowest_ms.max(r.ms);
            rep.total_ms += r.ms;
            rep.max_hwm_kib = rep.max_hwm_kib.max(r.hwm_kib);
        }
        match r.outcome {
            Outcome::Ok => {
                rep.ok += 1;
                ok.push(r.index);
            }
            Outcome::Err(_) => rep.err += 1,
            Outcome::Unlexable => rep.unlexable += 1,
            Outcome::Fail(f) => {
                match &f {
                    Failure::Panic(_) => rep.panics += 1,
                    Failure::StackOverflow => rep.overflows += 1,
                    Failure::Timeout(_) => rep.timeouts += 1,
                    Failure::Memory(_) => rep.memory += 1,
                    Failure::OkDoesNotParse(_) | Failure::FallbackDoesNotParse(_) => {
                        rep.unparsable += 1
                    }
                    _ => rep.crashes += 1,
                }
                rep.failures.push(reported(&corpus, cfg.seed, r.index, f));
            }
        }
    }
    if cfg.compile > 0 && !ok.is_empty() {
        let t0 = std::time::Instant::now();
        // Every verbatim base that expands is compiled (the corpus's wrong-number cases), plus
        // a seeded sample of the mutants.
        let nb = corpus.bases.len() as u64;
        let mutants: Vec<u64> = ok.iter().copied().filter(|&i| i >= nb).collect();
        let mut sample: Vec<u64> = ok.iter().copied().filter(|&i| i < nb).collect();
        sample.extend(compile::choose(cfg.seed, &mutants, cfg.compile));
        let c = compile::compile_and_compare(&corpus, cfg.seed, &sample, target_dir);
        rep.compile_ms = t0.elapsed().as_millis() as u64;
        rep.compiled = c.compiled as u64;
        rep.compared = c.compared as u64;
        rep.not_comparable = c.not_comparable as u64;
        for (i, f) in c.failures {
            match f {
                Failure::Compile(_) => rep.compile_failures += 1,
                Failure::SingularMass(_) => rep.singular += 1,
                _ => rep.mismatches += 1,
            }
            rep.failures.push(reported(&corpus, cfg.seed, i, f));
        }
    }
    Ok(rep)
}
