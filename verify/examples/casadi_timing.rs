//! The project's side of the CasADi comparison (`benches/casadi/compare.sh`, issue 16): times the
//! generated `ctc_models::estm::Estm::rhs` and `jacobian` at one point, and prints the point and
//! the values there so the harness can check that CasADi's model is the same one.
//!
//! Subcommands (one line per record, numbers in Rust's shortest round-trip form):
//! - `point`: the timing point, the state and input of `codegen/benches/expand.rs` with the
//!   parameters of `models/estm.toml`: lines `names …` (parameter names in declaration order),
//!   `x …` (8), `u …` (1), `p …` (60, in the order of `names`);
//! - `eval FILE`: reads a point file of that format and prints `rhs …` (8) and `jacobian …`
//!   (64, column-major: `∂f_i/∂x_j` at index `i + 8 j`);
//! - `time FILE CALLS REPEATS [rhs|jacobian]`: `REPEATS` timed batches of `CALLS` calls each
//!   (after as many untimed warm-up batches as timed ones, at most 5), `rhs_ns M` and
//!   `jacobian_ns M` = the median over batches of the batch time / `CALLS`, in ns per call, then
//!   `rhs_prepared_ns M` and `jacobian_prepared_ns M` for the same calls through the model
//!   prepared at the point's parameters (`Estm::prepare`, issue 16; prepared once, outside the
//!   timing); with a last argument (`rhs`, `jacobian`, `rhs_prepared`, `jacobian_prepared`)
//!   only that one (for instruction counts: `benches/casadi/callgrind.sh`).
//!
//! Build: `cargo build --release -p verify --example casadi_timing`.
//! Its test (the point is the bench's point): `cargo test -p verify --example casadi_timing`.

use ctc_models::estm::{Estm, EstmParams};
use nalgebra::SVector;
use std::hint::black_box;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// The state of `codegen/benches/expand.rs` (`vy1, r1, θh, θ̇h, φ1, φ̇1, φ2, φ̇2`): a moderate
/// swaying state with the car's roll rate in rebound and the trailer's in compression.
const BENCH_X: [f64; 8] = [0.3, 0.05, 0.02, -0.04, 0.01, 0.08, -0.015, -0.06];
/// The input of `codegen/benches/expand.rs` (steering-wheel angle).
const BENCH_U: [f64; 1] = [0.02];

/// One evaluation point: state, input and parameters.
#[derive(Clone, Debug, PartialEq)]
struct Point {
    x: SVector<f64, 8>,
    u: SVector<f64, 1>,
    p: EstmParams,
}

/// The parameters of `models/estm.toml`, validated.
fn file_params() -> Result<EstmParams, String> {
    let path = verify::models_dir().join("estm.toml");
    let table = verify::params::read_table(&path).map_err(|e| e.to_string())?;
    let pairs: Vec<(&str, f64)> = table.iter().map(|(k, v)| (k.as_str(), *v)).collect();
    let p = EstmParams::from_pairs(&pairs).map_err(|e| format!("{}: {e}", path.display()))?;
    p.validate()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(p)
}

/// The timing point: the bench's state and input, the shipped parameters.
fn bench_point() -> Result<Point, String> {
    Ok(Point {
        x: SVector::from(BENCH_X),
        u: SVector::from(BENCH_U),
        p: file_params()?,
    })
}

/// Numbers separated by spaces, each in the shortest form that reads back exactly.
fn join(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The point in the file format `eval` and `time` read (and the C driver reads).
fn write_point(pt: &Point) -> String {
    format!(
        "names {}\nx {}\nu {}\np {}\n",
        EstmParams::NAMES.join(" "),
        join(pt.x.iter().copied()),
        join(pt.u.iter().copied()),
        join(pt.p.to_array())
    )
}

/// Reads a point file: `x`, `u` and `p` lines (a `names` line, if present, must be ours).
fn read_point(path: &Path) -> Result<Point, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut x = None;
    let mut u = None;
    let mut p = None;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or_default();
        let rest: Vec<&str> = words.collect();
        if key == "names" {
            if rest != EstmParams::NAMES {
                return Err(format!("{}: parameter names differ", path.display()));
            }
            continue;
        }
        let nums = rest
            .iter()
            .map(|w| w.parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|e| format!("{}: line `{key}`: {e}", path.display()))?;
        match key {
            "x" => x = Some(nums),
            "u" => u = Some(nums),
            "p" => p = Some(nums),
            _ => return Err(format!("{}: unknown line `{key}`", path.display())),
        }
    }
    let get = |v: Option<Vec<f64>>, name: &str, n: usize| match v {
        Some(v) if v.len() == n => Ok(v),
        Some(v) => Err(format!(
            "{}: `{name}` has {} values, expected {n}",
            path.display(),
            v.len()
        )),
        None => Err(format!("{}: no `{name}` line", path.display())),
    };
    Ok(Point {
        x: SVector::from_column_slice(&get(x, "x", 8)?),
        u: SVector::from_column_slice(&get(u, "u", 1)?),
        p: EstmParams::from_slice(&get(p, "p", 60)?),
    })
}

/// The median of `v` (the mean of the two middle values for an even count).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median ns per call of `f` over `repeats` batches of `calls` calls (after warm-up batches).
fn time_ns<T>(calls: u64, repeats: usize, mut f: impl FnMut() -> T) -> f64 {
    for _ in 0..repeats.min(5) {
        for _ in 0..calls {
            black_box(f());
        }
    }
    let per_call: Vec<f64> = (0..repeats)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..calls {
                black_box(f());
            }
            t.elapsed().as_nanos() as f64 / calls as f64
        })
        .collect();
    median(per_call)
}

fn run(args: &[String]) -> Result<String, String> {
    let usage = "usage: casadi_timing point | eval FILE | time FILE CALLS REPEATS \
                 [rhs|jacobian|rhs_prepared|jacobian_prepared]";
    match args {
        [cmd] if cmd == "point" => Ok(write_point(&bench_point()?)),
        [cmd, file] if cmd == "eval" => {
            let pt = read_point(Path::new(file))?;
            let f = Estm::rhs(&pt.x, &pt.u, &pt.p);
            let j = Estm::jacobian(&pt.x, &pt.u, &pt.p);
            Ok(format!(
                "rhs {}\njacobian {}\n",
                join(f.iter().copied()),
                join(j.iter().copied())
            ))
        }
        [cmd, file, calls, repeats, which @ ..] if cmd == "time" && which.len() <= 1 => {
            let which = which.first().map_or("both", String::as_str);
            let fns = [
                "both",
                "rhs",
                "jacobian",
                "rhs_prepared",
                "jacobian_prepared",
            ];
            if !fns.contains(&which) {
                return Err(format!(
                    "unknown function `{which}` (rhs, jacobian, rhs_prepared or jacobian_prepared)"
                ));
            }
            let pt = read_point(Path::new(file))?;
            let calls: u64 = calls.parse().map_err(|e| format!("CALLS: {e}"))?;
            let repeats: usize = repeats.parse().map_err(|e| format!("REPEATS: {e}"))?;
            if calls == 0 || repeats == 0 {
                return Err("CALLS and REPEATS must be positive".into());
            }
            let (x, u, p) = (pt.x, pt.u, pt.p);
            let prepared = Estm::prepare(&p);
            let mut out = String::new();
            let on = |f: &str| which == "both" || which == f;
            if on("rhs") {
                let rhs = time_ns(calls, repeats, || {
                    Estm::rhs(black_box(&x), black_box(&u), black_box(&p))
                });
                out.push_str(&format!("rhs_ns {rhs:.2}\n"));
            }
            if on("jacobian") {
                let jac = time_ns(calls, repeats, || {
                    Estm::jacobian(black_box(&x), black_box(&u), black_box(&p))
                });
                out.push_str(&format!("jacobian_ns {jac:.2}\n"));
            }
            if on("rhs_prepared") {
                let rhs = time_ns(calls, repeats, || {
                    black_box(&prepared).rhs(black_box(&x), black_box(&u))
                });
                out.push_str(&format!("rhs_prepared_ns {rhs:.2}\n"));
            }
            if on("jacobian_prepared") {
                let jac = time_ns(calls, repeats, || {
                    black_box(&prepared).jacobian(black_box(&x), black_box(&u))
                });
                out.push_str(&format!("jacobian_prepared_ns {jac:.2}\n"));
            }
            Ok(out)
        }
        _ => Err(usage.into()),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("casadi_timing: {e}");
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Guards that the timing point is the point of `codegen/benches/expand.rs` (its state and
    // input literals), so the CasADi comparison and the criterion bench time the same thing.
    #[test]
    fn timing_point_is_the_expand_bench_point() {
        let path = verify::models_dir().join("../codegen/benches/expand.rs");
        let bench = std::fs::read_to_string(&path).expect("codegen/benches/expand.rs");
        let x = format!(
            "SVector::<f64, 8>::from([{}])",
            BENCH_X.map(|v| format!("{v:?}")).join(", ")
        );
        let u = format!(
            "SVector::<f64, 1>::from([{}])",
            BENCH_U.map(|v| format!("{v:?}")).join(", ")
        );
        assert!(bench.contains(&x), "{x} not in {}", path.display());
        assert!(bench.contains(&u), "{u} not in {}", path.display());
    }

    // Guards that the point file round-trips exactly and that the point is off every damper's
    // switching point (both roll rates non-zero) with a finite rhs and Jacobian.
    #[test]
    fn timing_point_round_trips_and_is_off_the_switching_points() {
        let pt = bench_point().expect("models/estm.toml loads");
        let dir = std::env::temp_dir().join(format!("casadi_timing_{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let file = dir.join("point.txt");
        std::fs::write(&file, write_point(&pt)).expect("write point");
        let back = read_point(&file).expect("read point");
        std::fs::remove_dir_all(&dir).expect("remove temp dir");
        assert_eq!(back, pt);
        assert!(pt.x[5] != 0.0 && pt.x[7] != 0.0, "roll rates {}", pt.x);
        let f = Estm::rhs(&pt.x, &pt.u, &pt.p);
        let j = Estm::jacobian(&pt.x, &pt.u, &pt.p);
        assert!(f.iter().chain(j.iter()).all(|v| v.is_finite()));
    }
}
