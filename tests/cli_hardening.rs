//! End-to-end regression tests for the command-line defects of issue 9 (items 9–13): extreme
//! but finite values, interrupted runs, unbounded grids and parameter files, and the usage
//! text. Each test names the defect it guards.

mod cli_support;

use std::path::Path;
use std::process::{Command, Stdio};

use cli_support::{bad_input, ctc, entries};
use serde_json::Value;

/// The shipped models as `(name, first state, speed parameter or None)`.
fn models() -> Vec<(String, String, Option<String>)> {
    let r = ctc(&["models", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).unwrap();
    v.as_array()
        .expect("a list of models")
        .iter()
        .map(|m| {
            (
                m["name"].as_str().unwrap().to_owned(),
                m["states"][0].as_str().unwrap().to_owned(),
                m["speed_param"].as_str().map(str::to_owned),
            )
        })
        .collect()
}

/// Runs `ctc` expecting success: no panic, no NaN on stdout; the stdout.
#[track_caller]
fn ok(args: &[&str]) -> String {
    let r = ctc(args);
    assert_eq!(r.code, 0, "ctc {args:?}: {}", r.stderr);
    assert!(
        !r.stdout.contains("NaN"),
        "ctc {args:?}: NaN in {}",
        r.stdout
    );
    r.stdout
}

#[test]
fn simulate_from_beyond_the_bounds_diverges_at_t0_in_every_model() {
    // Guards issue 9 item 9: `ctc simulate estm --x0 vy1=1e5` panicked (exit 101), with
    // `--json` it printed `"samples": 0`, with `--out` it committed a half result.
    for (model, state, _) in models() {
        let x0 = format!("{state}=1e5");
        let v: Value =
            serde_json::from_str(&ok(&["simulate", &model, "--x0", &x0, "--json"])).unwrap();
        assert_eq!(v["status"], "diverged", "{model}");
        assert_eq!(v["diverged_at"], 0.0, "{model}");
        assert_eq!(v["samples"], 1, "{model}");
        assert_eq!(v["final"][&state], 1e5, "{model}");
        let text = ok(&["simulate", &model, "--x0", &x0]);
        assert!(text.contains("DIVERGED at t = 0.000 s"), "{model}: {text}");
    }
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    ok(&[
        "simulate",
        "--x0",
        "vy1=1e5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        entries(&out),
        [
            "params.toml",
            "phase_portrait.svg",
            "simulation.json",
            "time_response.svg",
            "trajectory.csv"
        ]
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        2,
        "a header and the initial state: {csv}"
    );
    assert_eq!(entries(tmp.path()), ["run"], "no staging directory is left");
}

#[test]
fn simulate_at_a_huge_speed_or_input_is_a_complete_run() {
    // Guards issue 9 item 9: `--speed 1e308` and `--input steer-pulse:1e308:1` made the
    // integrator fail in its first step, leaving no sample (and the CLI panicking).
    for (model, _, speed) in models() {
        if speed.is_none() {
            continue;
        }
        let v: Value =
            serde_json::from_str(&ok(&["simulate", &model, "--speed", "1e308", "--json"])).unwrap();
        assert!(v["samples"].as_u64().unwrap() >= 1, "{model}");
        assert!(
            v["status"] == "completed" || v["diverged_at"].is_f64(),
            "{model}"
        );
        ok(&["simulate", &model, "--speed", "1e308"]);
    }
    let v: Value = serde_json::from_str(&ok(&[
        "simulate",
        "--input",
        "steer-pulse:1e308:1",
        "--json",
    ]))
    .unwrap();
    assert_eq!(
        (&v["status"], &v["samples"]),
        (&"diverged".into(), &1.into())
    );
}

#[test]
fn plots_of_values_near_f64_max_are_drawn() {
    // Guards a find of tests/cli_fuzz.rs: `simulate --x0 r=1.7976931348623157e308 --out`
    // padded the plot axis to infinity and plotters never finished drawing it.
    for x0 in ["r=1.7976931348623157e308", "n=-1.7976931348623157e308"] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run");
        ok(&[
            "simulate",
            "pacejka_stm",
            "--x0",
            x0,
            "--out",
            out.to_str().unwrap(),
        ]);
        let svg = std::fs::read_to_string(out.join("time_response.svg")).unwrap();
        assert!(svg.contains("<svg") && !svg.contains("NaN"), "{x0}");
    }
}

/// Waits until `dir` holds a staging directory (the run is under way), failing if `child`
/// exits first.
#[cfg(unix)]
fn wait_for_staging(dir: &Path, child: &mut std::process::Child) {
    loop {
        if entries(dir).iter().any(|e| e.contains(".ctc-tmp-")) {
            return;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("ctc exited ({status}) before it could be interrupted");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[cfg(unix)]
#[test]
fn interrupted_runs_leave_no_staging_directory() {
    // Guards issue 9 item 10: SIGINT, SIGTERM or SIGHUP during a run with `--out` left the
    // `.DIR.ctc-tmp-PID-0` staging directory behind; the handler removes it and exits with
    // 128 + the signal's number.
    let long_map = ["map", "--x", "m2:1000:3000:1000", "--y", "vx:1:50:1000"];
    let long_sweep = ["sweep", "--param", "lh2", "--values", "3:7:10000"];
    for (signal, args) in [
        (libc::SIGINT, &long_map[..]),
        (libc::SIGTERM, &long_sweep[..]),
        (libc::SIGHUP, &long_map[..]),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("run");
        let mut child = Command::new(env!("CARGO_BIN_EXE_ctc"))
            .args(args)
            .arg("--out")
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        wait_for_staging(tmp.path(), &mut child);
        let pid = libc::pid_t::try_from(child.id()).unwrap();
        // SAFETY: kill(2) with the id of our own live (unwaited) child.
        assert_eq!(unsafe { libc::kill(pid, signal) }, 0);
        let status = child.wait().unwrap();
        assert_eq!(
            status.code(),
            Some(128 + signal),
            "signal {signal}: {status}"
        );
        assert!(
            entries(tmp.path()).is_empty(),
            "signal {signal}: {:?}",
            entries(tmp.path())
        );
    }
}

#[cfg(target_os = "linux")]
#[test]
fn stale_staging_directory_of_a_dead_process_is_swept() {
    // Guards issue 9 item 10: a staging directory left by a process that no longer exists
    // (killed by SIGKILL) stayed for ever; the next run in the same directory removes it, and
    // leaves those of live processes alone.
    let pid_max: u64 = std::fs::read_to_string("/proc/sys/kernel/pid_max")
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    // No process can have an id above pid_max: this one is certainly dead.
    let dead = pid_max + 1;
    let tmp = tempfile::tempdir().unwrap();
    let stale = tmp.path().join(format!(".old.ctc-tmp-{dead}-0"));
    std::fs::create_dir(&stale).unwrap();
    std::fs::write(stale.join("map.csv"), "partial").unwrap();
    let live = tmp
        .path()
        .join(format!(".other.ctc-tmp-{}-3", std::process::id()));
    std::fs::create_dir(&live).unwrap();
    let unrelated = tmp.path().join(".notes.ctc-tmp-x-0");
    std::fs::create_dir(&unrelated).unwrap();
    let out = tmp.path().join("run");
    ok(&["simulate", "--t-end", "0.1", "--out", out.to_str().unwrap()]);
    assert_eq!(
        entries(tmp.path()),
        [
            ".notes.ctc-tmp-x-0".to_owned(),
            format!(".other.ctc-tmp-{}-3", std::process::id()),
            "run".to_owned()
        ]
    );
}

#[test]
fn map_grid_beyond_the_cell_limit_is_refused() {
    // Guards issue 9 item 11: each axis was limited, the grid not: 100,000 × 100,000 cells
    // were accepted and ran away.
    let line = bad_input(&["map", "--x", "m2:1000:2000:100000", "--y", "vx:1:50:100000"]);
    for want in ["--x", "--y", "10000000000 cells", "1000000"] {
        assert!(line.contains(want), "{line} lacks {want}");
    }
    // The variants are maps of their own and count too.
    let line = bad_input(&[
        "map",
        "--x",
        "m2:1000:2000:1000",
        "--y",
        "vx:1:50:1000",
        "--variant",
        "m1=2000",
    ]);
    assert!(
        line.contains("2 maps") && line.contains("2000000 cells"),
        "{line}"
    );
    let help = ok(&["map", "--help"]);
    assert!(help.contains("at most 1,000,000 cells"), "{help}");
}

#[test]
fn sweep_simulate_and_cycles_counts_are_bounded() {
    // Guards issue 9 item 11 (the other commands): a sweep of 100,000 critical-speed searches,
    // 10^7 simulation samples and an unbounded number of orbits were accepted.
    let line = bad_input(&["sweep", "--param", "lh2", "--values", "3:7:100000"]);
    assert!(
        line.contains("--values") && line.contains("10000"),
        "{line}"
    );
    let line = bad_input(&["simulate", "--t-end", "1e6", "--dt", "0.01"]);
    for want in ["--t-end 1000000", "--dt 0.01", "1000000 allowed"] {
        assert!(line.contains(want), "{line} lacks {want}");
    }
    let line = bad_input(&["simulate", "--t-end", "1e308", "--dt", "1e-308"]);
    assert!(
        line.contains("--t-end 1e308") && !line.contains("NaN"),
        "{line}"
    );
    let line = bad_input(&["cycles", "--max-points", "18446744073709551615"]);
    assert!(line.contains("from 2 to 1000"), "{line}");
    assert!(ok(&["simulate", "--help"]).contains("at most 1,000,000 samples"));
}

#[cfg(unix)]
#[test]
fn params_from_a_device_fifo_or_directory_is_refused() {
    // Guards issue 9 item 12: `--params /dev/zero` read without end, a FIFO blocked for ever.
    let line = bad_input(&["analyze", "--params", "/dev/zero"]);
    assert!(
        line.contains("/dev/zero") && line.contains("not a regular file"),
        "{line}"
    );
    let tmp = tempfile::tempdir().unwrap();
    let line = bad_input(&["analyze", "--params", tmp.path().to_str().unwrap()]);
    assert!(line.contains("a directory"), "{line}");
    let fifo = tmp.path().join("fifo");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a NUL-terminated path and a mode.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    // Should ctc open the FIFO after all, this writer lets it see the end instead of hanging.
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || drop(std::fs::OpenOptions::new().write(true).open(fifo)))
    };
    let line = bad_input(&["analyze", "--params", fifo.to_str().unwrap()]);
    assert!(
        line.contains("a FIFO") && line.contains("not a regular file"),
        "{line}"
    );
    // Release the writer (opening the read end without blocking), so the thread ends.
    use std::os::unix::fs::OpenOptionsExt;
    let _reader = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(&fifo)
        .unwrap();
    writer.join().unwrap();
}

#[test]
fn params_file_over_one_mib_is_refused() {
    // Guards issue 9 item 12: a parameter file was read whole, whatever its size.
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("big.toml");
    let defaults = ctc(&["params", "estm"]).stdout;
    let padding = "# padding\n".repeat(110_000);
    std::fs::write(&path, format!("{defaults}{padding}")).unwrap();
    let line = bad_input(&["analyze", "--params", path.to_str().unwrap()]);
    assert!(
        line.contains("big.toml") && line.contains("larger than 1 MiB"),
        "{line}"
    );
    // Just under the cap is still a parameter file.
    let padding = "# padding\n".repeat(100_000);
    std::fs::write(&path, format!("{defaults}{padding}")).unwrap();
    ok(&["critical", "--params", path.to_str().unwrap(), "--json"]);
}

#[test]
fn huge_finite_values_are_named_as_given_not_as_nan() {
    // Guards issue 9 item 13: `--speeds -1e308:1e308:3` overflowed the step and reported
    // "`V` = NaN"; error lines also spelled 1e308 out in 309 digits.
    let line = bad_input(&["analyze", "pacejka_stm", "--speeds", "-1e308:1e308:3"]);
    assert!(
        line.contains("`V` = -1e308") && !line.contains("NaN"),
        "{line}"
    );
    assert!(line.len() < 300, "{line}");
    let line = bad_input(&["map", "--x", "m2:-1e308:1e308:3", "--y", "vx:1:50:3"]);
    assert!(
        line.contains("`m2` = -1e308") && !line.contains("NaN"),
        "{line}"
    );
    let line = bad_input(&["simulate", "--speed", "-1e308"]);
    assert!(line.contains("-1e308") && line.len() < 300, "{line}");
    let line = bad_input(&["simulate", "--t-end", "1", "--dt", "1e300"]);
    assert!(line.contains("--dt 1e300"), "{line}");
}

#[test]
fn no_arguments_prints_a_short_usage() {
    // Guards issue 9 item 13: `ctc` alone printed the whole 18-line help.
    let r = ctc(&[]);
    assert_eq!(r.code, 2);
    assert!(r.stdout.is_empty());
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert!(lines.len() <= 5, "{}", r.stderr);
    assert!(lines[0].starts_with("Usage: ctc"), "{}", r.stderr);
    for command in ["analyze", "map", "simulate", "cycles"] {
        assert!(r.stderr.contains(command), "{}", r.stderr);
    }
}

#[test]
fn help_subcommand_takes_help_and_matches_the_flag() {
    // Guards issue 9 item 13: `ctc help --help` was an error ("unrecognized subcommand").
    let help = ok(&["help", "--help"]);
    assert!(help.contains("Usage: ctc help [COMMAND]"), "{help}");
    assert_eq!(ok(&["help", "map"]), ok(&["map", "--help"]));
    assert_eq!(ok(&["help"]), ok(&["--help"]));
    let line = bad_input(&["help", "mapp"]);
    assert!(line.contains("mapp") && line.contains("map"), "{line}");
}
