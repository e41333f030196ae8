//! `cargo run -p ctc-fuzz --release -- --cases 100000 --seed S`: a longer fuzzing run, or
//! `--seed S --case I` to print and re-check one case (docs/fuzzing.md).

use ctc_fuzz::check::{self, Outcome};
use ctc_fuzz::mutate::Corpus;
use ctc_fuzz::{Config, compile, supervise};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Duration;

const USAGE: &str = "usage: ctc-fuzz [--cases N] [--seed S] [--jobs J] [--timeout-ms MS] \
[--memory-mib MIB] [--compile K] [--dir DIR]... | --seed S --case I [--source | --minimize]";

fn main() -> ExitCode {
    match real_main() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}\n{USAGE}");
            ExitCode::from(2)
        }
    }
}

fn num<T: std::str::FromStr>(flag: &str, v: Option<String>) -> Result<T, String> {
    v.ok_or_else(|| format!("{flag} needs a value"))?
        .parse()
        .map_err(|_| format!("{flag} needs a number"))
}

fn real_main() -> Result<ExitCode, String> {
    let mut cfg = Config::new(1, 10_000);
    let (mut worker, mut from, mut to) = (false, 0u64, 0u64);
    let (mut case, mut source_only, mut shrink) = (None, false, false);
    let mut dirs = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--cases" => cfg.cases = num(&a, args.next())?,
            "--seed" => cfg.seed = num(&a, args.next())?,
            "--jobs" => cfg.limits.jobs = num(&a, args.next())?,
            "--batch" => cfg.limits.batch = num::<u64>(&a, args.next())?.max(1),
            "--timeout-ms" => cfg.limits.time = Duration::from_millis(num(&a, args.next())?),
            "--memory-mib" => cfg.limits.memory_kib = num::<u64>(&a, args.next())? * 1024,
            "--compile" => cfg.compile = num(&a, args.next())?,
            "--dir" => dirs.push(PathBuf::from(args.next().ok_or("--dir needs a value")?)),
            "--case" => case = Some(num::<u64>(&a, args.next())?),
            "--source" => source_only = true,
            "--minimize" => shrink = true,
            "--worker" => worker = true,
            "--from" => from = num(&a, args.next())?,
            "--to" => to = num(&a, args.next())?,
            "-h" | "--help" => {
                println!("{USAGE}");
                return Ok(ExitCode::SUCCESS);
            }
            _ => return Err(format!("unknown argument `{a}`")),
        }
    }
    if !dirs.is_empty() {
        cfg.dirs = dirs;
    }
    let corpus = Corpus::load(&cfg.dirs)?;
    if worker {
        supervise::worker(corpus, cfg.seed, from, to);
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(i) = case {
        let c = corpus.case(cfg.seed, i);
        println!("// seed {} case {} from {}", c.seed, c.index, c.base);
        for m in &c.mutations {
            println!("// - {}", m.replace('\n', " "));
        }
        println!("{}", c.source);
        if source_only {
            return Ok(ExitCode::SUCCESS);
        }
        // In process: a stack overflow aborts here, which is the reproduction.
        check::quiet_panics();
        let corpus = Arc::new(corpus);
        let (o, dt) = check::check(&c.source, &corpus, cfg.limits.time);
        eprintln!("outcome after {} ms: {o:?}", dt.as_millis());
        if shrink && matches!(o, Outcome::Fail(_)) {
            let m = check::minimize(&c.source, &corpus, cfg.limits.time, 3000);
            println!("// minimized, failing the same way:\n{m}");
        }
        return Ok(if matches!(o, Outcome::Fail(_)) {
            ExitCode::FAILURE
        } else {
            ExitCode::SUCCESS
        });
    }
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this binary: {e}"))?;
    let t0 = std::time::Instant::now();
    let rep = ctc_fuzz::run(&cfg, &exe, &compile::default_target_dir())?;
    for f in &rep.failures {
        print!("{f}");
    }
    println!(
        "seed {}: {rep} ({:.1} s)",
        cfg.seed,
        t0.elapsed().as_secs_f64()
    );
    Ok(if rep.failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
