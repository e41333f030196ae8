//! Runs cases in child worker processes (the fuzzer's binary re-executed with `--worker`), so a
//! stack overflow, a runaway case or an out-of-memory case is reported as a failure of that
//! case instead of aborting the run; the parent enforces the time and memory bounds and
//! restarts a worker after the case that killed it.
//!
//! Protocol (worker stdout, one line each): `start I`, then `done I MS HWM_KIB KIND DETAIL`.

use crate::check::{self, Failure, Outcome};
use crate::mutate::Corpus;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

/// Bounds and sizes of a run.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Wall time per case.
    pub time: Duration,
    /// Peak resident memory per case (KiB), worker included.
    pub memory_kib: u64,
    /// Cases per worker process before it is replaced.
    pub batch: u64,
    /// Worker processes at a time.
    pub jobs: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            time: Duration::from_secs(2),
            memory_kib: 1 << 20,
            batch: 500,
            jobs: 2,
        }
    }
}

/// The result of one case, as the parent saw it.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The case index.
    pub index: u64,
    /// What happened.
    pub outcome: Outcome,
    /// Wall time (ms).
    pub ms: u64,
    /// Peak resident memory (KiB; 0 if unknown).
    pub hwm_kib: u64,
}

// ---------------------------------------------------------------------------------------------
// Worker side.

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('\n', "\\n")
}

fn unescape(s: &str) -> String {
    let mut out = String::new();
    let mut it = s.chars();
    while let Some(c) = it.next() {
        if c == '\\' {
            match it.next() {
                Some('n') => out.push('\n'),
                Some(o) => out.push(o),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// Resets this process's peak-RSS counter (Linux; a no-op elsewhere).
fn reset_hwm() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// A `VmHWM`/`VmRSS` figure (KiB) from `/proc/PID/status`; 0 if unavailable.
fn proc_status_kib(pid: &str, key: &str) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// The worker loop: checks cases `from..to` of `seed`, reporting each on stdout.
pub fn worker(corpus: Corpus, seed: u64, from: u64, to: u64) {
    check::quiet_panics();
    let corpus = Arc::new(corpus);
    let mut out = std::io::stdout().lock();
    for i in from..to {
        let case = corpus.case(seed, i);
        reset_hwm();
        let _ = writeln!(out, "start {i}");
        let _ = out.flush();
        // The parent enforces the bound; this only keeps a stuck thread from blocking forever.
        let (o, dt) = check::check(&case.source, &corpus, Duration::from_secs(3600));
        let hwm = proc_status_kib("self", "VmHWM:");
        let (kind, detail) = match &o {
            Outcome::Ok => ("ok", String::new()),
            Outcome::Err(n) => ("err", n.to_string()),
            Outcome::Unlexable => ("unlex", String::new()),
            Outcome::Fail(Failure::Panic(s)) => ("panic", s.clone()),
            Outcome::Fail(Failure::OkDoesNotParse(s)) => ("okparse", s.clone()),
            Outcome::Fail(Failure::FallbackDoesNotParse(s)) => ("fbparse", s.clone()),
            Outcome::Fail(f) => ("crash", f.detail()),
        };
        let _ = writeln!(
            out,
            "done {i} {} {hwm} {kind} {}",
            dt.as_millis(),
            escape(&detail)
        );
        let _ = out.flush();
    }
}

fn decode(kind: &str, detail: String) -> Outcome {
    match kind {
        "ok" => Outcome::Ok,
        "err" => Outcome::Err(detail.parse().unwrap_or(0)),
        "unlex" => Outcome::Unlexable,
        "panic" => Outcome::Fail(Failure::Panic(detail)),
        "okparse" => Outcome::Fail(Failure::OkDoesNotParse(detail)),
        "fbparse" => Outcome::Fail(Failure::FallbackDoesNotParse(detail)),
        _ => Outcome::Fail(Failure::Crash(detail)),
    }
}

// ---------------------------------------------------------------------------------------------
// Parent side.

enum Line {
    Start(u64),
    Done(CaseResult),
    Eof,
}

fn parse_line(l: &str) -> Option<Line> {
    let mut it = l.splitn(6, ' ');
    match it.next()? {
        "start" => Some(Line::Start(it.next()?.parse().ok()?)),
        "done" => {
            let index = it.next()?.parse().ok()?;
            let ms = it.next()?.parse().ok()?;
            let hwm_kib = it.next()?.parse().ok()?;
            let kind = it.next()?;
            let detail = unescape(it.next().unwrap_or(""));
            Some(Line::Done(CaseResult {
                index,
                outcome: decode(kind, detail),
                ms,
                hwm_kib,
            }))
        }
        _ => None,
    }
}

fn kill(child: &mut Child) {
    let _ = child.kill();
    let _ = child.wait();
}

/// Runs cases `from..to` in workers of `exe` until all have a result; returns them in any
/// order. `corpus_dirs` are passed on to the workers.
fn run_batch(
    exe: &Path,
    corpus_args: &[String],
    seed: u64,
    from: u64,
    to: u64,
    limits: &Limits,
    results: &Mutex<Vec<CaseResult>>,
) {
    let mut next = from;
    while next < to {
        let spawned = Command::new(exe)
            .args(["--worker", "--seed", &seed.to_string()])
            .args(["--from", &next.to_string(), "--to", &to.to_string()])
            .args(corpus_args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn();
        let mut child = match spawned {
            Ok(c) => c,
            Err(e) => {
                let r = CaseResult {
                    index: next,
                    outcome: Outcome::Fail(Failure::Crash(format!("cannot start worker: {e}"))),
                    ms: 0,
                    hwm_kib: 0,
                };
                results.lock().unwrap().push(r);
                next += 1;
                continue;
            }
        };
        let pid = child.id().to_string();
        let (tx, rx) = mpsc::channel();
        let stdout = child.stdout.take().expect("piped stdout");
        std::thread::spawn(move || {
            for l in BufReader::new(stdout).lines() {
                let Ok(l) = l else { break };
                if let Some(p) = parse_line(&l)
                    && tx.send(p).is_err()
                {
                    break;
                }
            }
            let _ = tx.send(Line::Eof);
        });
        let stderr_buf = Arc::new(Mutex::new(Vec::<u8>::new()));
        let mut stderr = child.stderr.take().expect("piped stderr");
        let sb = Arc::clone(&stderr_buf);
        let err_reader = std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = stderr.read(&mut buf) {
                if n == 0 {
                    break;
                }
                let mut b = sb.lock().unwrap();
                b.extend_from_slice(&buf[..n]);
                // Keep the tail only.
                if b.len() > 16384 {
                    let cut = b.len() - 8192;
                    b.drain(..cut);
                }
            }
        });
        let mut current: Option<(u64, Instant)> = None;
        loop {
            match rx.recv_timeout(Duration::from_millis(50)) {
                Ok(Line::Start(i)) => current = Some((i, Instant::now())),
                Ok(Line::Done(mut r)) => {
                    if r.hwm_kib > limits.memory_kib && !matches!(r.outcome, Outcome::Fail(_)) {
                        r.outcome = Outcome::Fail(Failure::Memory(r.hwm_kib));
                    }
                    if Duration::from_millis(r.ms) > limits.time
                        && !matches!(r.outcome, Outcome::Fail(_))
                    {
                        r.outcome = Outcome::Fail(Failure::Timeout(Duration::from_millis(r.ms)));
                    }
                    next = r.index + 1;
                    current = None;
                    results.lock().unwrap().push(r);
                }
                Ok(Line::Eof) | Err(mpsc::RecvTimeoutError::Disconnected) => {
                    let status = child.wait().map(|s| s.to_string()).unwrap_or_default();
                    let _ = err_reader.join();
                    let tail = String::from_utf8_lossy(&stderr_buf.lock().unwrap()).into_owned();
                    if let Some((i, t0)) = current {
                        let f = if tail.contains("has overflowed its stack") {
                            Failure::StackOverflow
                        } else {
                            let t = tail.trim();
                            let t = &t[t.len().saturating_sub(600)..];
                            Failure::Crash(format!("worker {status}: {t}"))
                        };
                        results.lock().unwrap().push(CaseResult {
                            index: i,
                            outcome: Outcome::Fail(f),
                            ms: t0.elapsed().as_millis() as u64,
                            hwm_kib: 0,
                        });
                        next = i + 1;
                    } else if next < to {
                        // Died between cases: blame the next one, so the run moves on.
                        results.lock().unwrap().push(CaseResult {
                            index: next,
                            outcome: Outcome::Fail(Failure::Crash(format!(
                                "worker {status} between cases: {}",
                                tail.trim()
                            ))),
                            ms: 0,
                            hwm_kib: 0,
                        });
                        next += 1;
                    }
                    break;
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    let Some((i, t0)) = current else { continue };
                    let over_time = t0.elapsed() > limits.time;
                    let rss = proc_status_kib(&pid, "VmRSS:");
                    if over_time || rss > limits.memory_kib {
                        kill(&mut child);
                        let f = if over_time {
                            Failure::Timeout(t0.elapsed())
                        } else {
                            Failure::Memory(rss)
                        };
                        results.lock().unwrap().push(CaseResult {
                            index: i,
                            outcome: Outcome::Fail(f),
                            ms: t0.elapsed().as_millis() as u64,
                            hwm_kib: rss,
                        });
                        next = i + 1;
                        break;
                    }
                }
            }
        }
    }
}

/// Runs cases `0..cases` of `seed` in worker processes of `exe` (a binary whose `main` calls
/// [`worker`] on `--worker`), `limits.jobs` at a time; results sorted by index.
/// `corpus_args` are extra arguments naming the corpus directories for the workers.
pub fn run(
    exe: &Path,
    corpus_args: &[String],
    seed: u64,
    cases: u64,
    limits: &Limits,
) -> Vec<CaseResult> {
    let results = Mutex::new(Vec::new());
    let cursor = AtomicU64::new(0);
    std::thread::scope(|s| {
        for _ in 0..limits.jobs.max(1) {
            s.spawn(|| {
                loop {
                    let from = cursor.fetch_add(limits.batch, Ordering::SeqCst);
                    if from >= cases {
                        break;
                    }
                    let to = (from + limits.batch).min(cases);
                    run_batch(exe, corpus_args, seed, from, to, limits, &results);
                }
            });
        }
    });
    let mut r = results.into_inner().unwrap();
    r.sort_by_key(|c| c.index);
    r
}
