//! The fuzzer's CI run: a fixed seed, every shipped model, corpus case and synthetic case
//! verbatim plus mutants, each in a worker process (so an overflow or a runaway case is a
//! reported failure, not an abort), and a compiled, evaluated sample of the `Ok` expansions.

use ctc_fuzz::{Config, compile, mutate::Corpus};
use std::path::Path;
use std::time::Duration;

/// The CI seed (any fixed value; a longer run uses others, see docs/fuzzing.md).
const SEED: u64 = 20_240_909;

/// Cases per CI run: sized so the run stays well under a minute on the 2-core CI machine.
const CASES: u64 = 2000;

// Guards issue 9's properties on every case: no panic, no stack overflow, bounded time and
// memory, `Ok` output that parses, compiles and agrees with the engine; failures are listed
// with their seed, index and mutations, each reproducible with `--seed S --case I`.
#[test]
fn fuzz_cases_keep_every_property() {
    let mut cfg = Config::new(SEED, CASES);
    // Bounds for the unoptimised test build on a shared machine; the release command of
    // docs/fuzzing.md uses 2 s.
    cfg.limits.time = Duration::from_secs(10);
    cfg.limits.memory_kib = 1 << 20;
    let exe = Path::new(env!("CARGO_BIN_EXE_ctc-fuzz"));
    let rep = ctc_fuzz::run(&cfg, exe, &compile::default_target_dir()).expect("corpus loads");
    let listing: String = rep.failures.iter().map(|f| f.to_string()).collect();
    println!("{listing}{rep}");
    assert!(
        rep.failures.is_empty(),
        "{} fuzz failures:\n{listing}{rep}",
        rep.failures.len()
    );
    assert_eq!(rep.cases, CASES);
    assert!(rep.compiled > 0, "no Ok case was compiled: {rep}");
}

// Guards that the corpus covers what it claims: every file lexes, and the run starts with each
// base verbatim (so a corpus case is checked in every run, not only when a mutant hits it).
#[test]
fn every_corpus_file_is_a_verbatim_case() {
    let c = Corpus::shipped().expect("corpus loads");
    assert!(c.bases.len() >= 40, "only {} bases", c.bases.len());
    for (i, b) in c.bases.iter().enumerate() {
        let case = c.case(SEED, i as u64);
        assert!(case.mutations.is_empty());
        assert_eq!(case.source, b.text, "{}", b.name);
    }
}
