//! The per-case properties checked in process: `codegen::expand` returns (no panic, within the
//! time bound, on a thread with a fixed stack), an `Ok` expansion parses as a Rust file, and the
//! fallback items of an `Err` expansion parse too (so a user sees only the real diagnostics).
//!
//! A stack overflow aborts the process; [`crate::supervise`] runs cases in a child process to
//! report it as a failure instead.

use crate::mutate::Corpus;
use codegen::{EmitOptions, Expansion};
use proc_macro2::TokenStream;
use std::str::FromStr;
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// The stack each case runs on (the main thread's usual size).
pub const STACK_BYTES: usize = 8 << 20;

/// What one case did.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Expanded; the items parse as a Rust file.
    Ok,
    /// Diagnostics (the count), fallback parses.
    Err(usize),
    /// The source text does not tokenize, so no macro or generator could see it (not a failure).
    Unlexable,
    /// A failure of one of the properties.
    Fail(Failure),
}

/// A property that did not hold.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// `expand` (or rendering its diagnostics) panicked; the message and location.
    Panic(String),
    /// The `Ok` items do not parse as Rust.
    OkDoesNotParse(String),
    /// The fallback items of an `Err` do not parse as Rust.
    FallbackDoesNotParse(String),
    /// The thread's stack overflowed (the process aborted).
    StackOverflow,
    /// The case ran longer than the bound.
    Timeout(Duration),
    /// The case's peak resident memory exceeded the bound (KiB).
    Memory(u64),
    /// The worker process died otherwise (status, stderr tail).
    Crash(String),
    /// The emitted code does not compile (rustc's first error).
    Compile(String),
    /// The compiled `rhs` differs from the engine's own evaluation, or panics.
    Mismatch(String),
    /// An accepted model whose mass matrix is infinite or singular at a random point.
    SingularMass(String),
}

impl Failure {
    /// The property's short name.
    pub fn property(&self) -> &'static str {
        match self {
            Failure::Panic(_) => "no-panic",
            Failure::OkDoesNotParse(_) => "ok-parses",
            Failure::FallbackDoesNotParse(_) => "fallback-parses",
            Failure::StackOverflow => "no-stack-overflow",
            Failure::Timeout(_) => "time-bound",
            Failure::Memory(_) => "memory-bound",
            Failure::Crash(_) => "no-crash",
            Failure::Compile(_) => "compiles",
            Failure::Mismatch(_) => "rhs-matches-engine",
            Failure::SingularMass(_) => "mass-matrix-regular",
        }
    }

    /// The detail text.
    pub fn detail(&self) -> String {
        match self {
            Failure::Panic(s)
            | Failure::OkDoesNotParse(s)
            | Failure::FallbackDoesNotParse(s)
            | Failure::Crash(s)
            | Failure::Compile(s)
            | Failure::Mismatch(s)
            | Failure::SingularMass(s) => s.clone(),
            Failure::StackOverflow => "thread overflowed its 8 MiB stack".into(),
            Failure::Timeout(d) => format!("still running after {:.1} s", d.as_secs_f64()),
            Failure::Memory(kb) => format!("peak RSS {} MiB", kb / 1024),
        }
    }
}

/// The resolver of `include "file";`: corpus files by name.
pub fn resolver(corpus: &Corpus) -> impl FnMut(&str) -> Result<TokenStream, String> + '_ {
    move |p: &str| match corpus.files.get(p) {
        Some(t) => TokenStream::from_str(t).map_err(|e| format!("cannot tokenize: {e}")),
        None => Err("no such file".into()),
    }
}

static PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Installs a panic hook that records the message and location (for [`Failure::Panic`]) instead
/// of printing it; call once before running cases.
pub fn quiet_panics() {
    std::panic::set_hook(Box::new(|info| {
        let msg = if let Some(s) = info.payload().downcast_ref::<&str>() {
            (*s).to_string()
        } else if let Some(s) = info.payload().downcast_ref::<String>() {
            s.clone()
        } else {
            "non-string panic payload".into()
        };
        let loc = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        if let Ok(mut p) = PANIC.lock() {
            *p = Some(format!("{msg}{loc}"));
        }
    }));
}

fn take_panic() -> String {
    PANIC
        .lock()
        .ok()
        .and_then(|mut p| p.take())
        .unwrap_or_else(|| "panicked".into())
}

/// Checks `source` on the calling thread (no stack or time guard).
pub fn check_here(source: &str, corpus: &Corpus) -> Outcome {
    let Ok(ts) = TokenStream::from_str(source) else {
        return Outcome::Unlexable;
    };
    let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut resolve = resolver(corpus);
        let opts = EmitOptions {
            serde_feature: false,
        };
        match codegen::expand(ts, &mut resolve, &opts) {
            Expansion::Ok(items) => match syn::parse2::<syn::File>(items) {
                Ok(_) => Outcome::Ok,
                Err(e) => Outcome::Fail(Failure::OkDoesNotParse(e.to_string())),
            },
            Expansion::Err(d, fallback) => {
                let _ = d.to_string();
                match syn::parse2::<syn::File>(fallback.clone()) {
                    Ok(_) => Outcome::Err(d.count()),
                    Err(e) => Outcome::Fail(Failure::FallbackDoesNotParse(format!(
                        "{e}: {}",
                        crate::mutate::abbreviate(&fallback.to_string(), 200)
                    ))),
                }
            }
        }
    }));
    run.unwrap_or_else(|_| Outcome::Fail(Failure::Panic(take_panic())))
}

/// Checks `source` on a fresh thread with [`STACK_BYTES`] of stack, giving up after `limit`
/// (the thread is then left running; the supervisor kills the whole worker instead).
pub fn check(source: &str, corpus: &Arc<Corpus>, limit: Duration) -> (Outcome, Duration) {
    let (tx, rx) = mpsc::channel();
    let (src, corpus) = (source.to_string(), Arc::clone(corpus));
    let start = Instant::now();
    let spawned = std::thread::Builder::new()
        .name("fuzz-case".into())
        .stack_size(STACK_BYTES)
        .spawn(move || {
            let _ = tx.send(check_here(&src, &corpus));
        });
    if let Err(e) = spawned {
        return (
            Outcome::Fail(Failure::Crash(format!("cannot spawn: {e}"))),
            start.elapsed(),
        );
    }
    match rx.recv_timeout(limit) {
        Ok(o) => (o, start.elapsed()),
        Err(_) => (Outcome::Fail(Failure::Timeout(limit)), start.elapsed()),
    }
}

/// Shrinks `source` by deleting balanced runs of tokens while [`check`] still fails with the
/// same property (at most `budget` trials); for deterministic failures (panics, unparsable
/// output). A trial that overflows the stack aborts the process.
pub fn minimize(source: &str, corpus: &Arc<Corpus>, limit: Duration, budget: usize) -> String {
    use crate::tokens::{Kind, lex, render};
    let property = |s: &str| match check(s, corpus, limit).0 {
        Outcome::Fail(f) => Some(f.property()),
        _ => None,
    };
    let Some(want) = property(source) else {
        return source.to_string();
    };
    let Some(mut toks) = lex(source) else {
        return source.to_string();
    };
    let balanced = |t: &[crate::tokens::Tok]| {
        let mut depth = 0i64;
        for x in t {
            depth += match x.kind {
                Kind::Open => 1,
                Kind::Close => -1,
                _ => 0,
            };
            if depth < 0 {
                return false;
            }
        }
        depth == 0
    };
    let mut trials = 0;
    let mut chunk = (toks.len() / 2).max(1);
    while chunk >= 1 && trials < budget {
        let mut i = 0;
        while i + chunk <= toks.len() && trials < budget {
            if balanced(&toks[i..i + chunk]) {
                let mut t = toks.clone();
                t.drain(i..i + chunk);
                trials += 1;
                if property(&render(&t)) == Some(want) {
                    toks = t;
                    continue;
                }
            }
            i += 1.max(chunk / 2);
        }
        chunk /= 2;
    }
    render(&toks)
}
