//! The harness of `c_emission.rs`: the C compiler and its flags, the test driver that prints
//! every function's values, the seeded states, and the comparison of one model's C with the
//! generated Rust.

use codegen::derive::System;
use codegen::emit_c::CSource;
use proptest::strategy::{Strategy, ValueTree};
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

/// The C compiler, or `None` (with the reason printed) when there is none outside CI.
pub fn cc() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let ok = Command::new(&cc)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some(cc);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "no C compiler (`{cc}`) under CI: install gcc or set CC"
    );
    eprintln!("skipping: no C compiler found (`{cc}`; set CC to one to run the C emission tests)");
    None
}

/// A fresh scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("c_emission")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Strict C99, no contraction into fused multiply-adds (the Rust code has none).
pub const FLAGS: &[&str] = &[
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-pedantic",
    "-Werror",
    "-O2",
    "-ffp-contract=off",
];

pub fn compile(cc: &str, dir: &Path, sources: &[&Path], out: &Path, extra: &[&str]) {
    let o = Command::new(cc)
        .args(FLAGS)
        .args(extra)
        .arg("-I")
        .arg(dir)
        .args(sources)
        .arg("-o")
        .arg(out)
        .arg("-lm")
        .output()
        .expect("run the C compiler");
    assert!(
        o.status.success(),
        "{cc} failed on {sources:?}:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

pub fn run(exe: &Path, args: &[&str], input: &str) -> String {
    use std::io::Write;
    let mut child = Command::new(exe)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("run the compiled driver");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(input.as_bytes())
        .expect("write input");
    let o = child.wait_with_output().expect("driver output");
    assert!(o.status.success(), "{} {args:?} failed", exe.display());
    String::from_utf8(o.stdout).expect("utf-8")
}

pub fn derive_file(path: &Path) -> System {
    let ts = codegen::generate::read_tokens(path).expect("read model");
    let dir = path.parent().expect("dir").to_path_buf();
    let mut resolve = codegen::generate::file_resolver(dir);
    codegen::derive_source(ts, &mut resolve).expect("the model derives")
}

/// The pairs of the parameter file `models/<name>`.
pub fn params_file(name: &str) -> Vec<(String, f64)> {
    ctc_test_support::param_pairs(ctc_test_support::models_dir().join(name))
}

/// The parameter files of a shipped model (as `src/registry.rs`, plus the variants).
pub fn param_files(model: &str) -> Vec<&'static str> {
    match model {
        "estm" | "estm_printed" | "estm_lagrange" => vec!["estm.toml"],
        "estm_mft" => vec!["estm_mft.toml"],
        "pacejka_stm" => vec![
            "pacejka_stm.toml",
            "pacejka_stm_f17_mc1200.toml",
            "pacejka_stm_f17_mc1600.toml",
            "pacejka_stm_f20_mc1200.toml",
        ],
        "trailer_ex14" => vec!["trailer_ex14.toml"],
        "pacejka_lagrange" => vec!["pacejka_lagrange.toml"],
        "trailer_ex14_lagrange" => vec!["trailer_ex14_lagrange.toml"],
        "car_trailer_large_angle" => vec!["car_trailer_large_angle.toml"],
        "road_train" => vec!["road_train.toml"],
        other => panic!("no parameter file known for the shipped model `{other}`: add it here"),
    }
}

/// The values of a parameter file in declaration order.
pub fn ordered(sys: &System, pairs: &[(String, f64)]) -> Vec<f64> {
    sys.lowered
        .def
        .params
        .iter()
        .map(|d| {
            pairs
                .iter()
                .find(|(k, _)| d.name == k.as_str())
                .unwrap_or_else(|| panic!("no value for `{}`", d.name))
                .1
        })
        .collect()
}

/// A driver that reads parameters (and points) from stdin and prints with `%.17g`. Modes:
/// `e` evaluate (K points of x, u: rhs, jacobian, input_jacobian, outputs, named_outputs,
/// output_jacobian, output_input_jacobian, mass_matrix per
/// point, then linear_matrix), `v` validate (K parameter sets), `m` the require messages, `d` the defaults.
pub fn driver(prefix: &str, defaults: bool) -> String {
    let up = prefix.to_uppercase();
    let d = if defaults {
        "if (mode == 'd') {\n        P_params q = P_default_params();\n        P_params_to_array(&q, pv);\n        pr(pv, UP_NP);\n        return 0;\n    }"
    } else {
        ""
    };
    r#"#include <stdio.h>
#include <stdlib.h>
#include "P.h"

static double rd(void)
{
    double v;
    if (scanf("%lf", &v) != 1) {
        exit(3);
    }
    return v;
}

static void pr(const double *v, int n)
{
    for (int i = 0; i < n; ++i) {
        printf("%.17g\n", v[i]);
    }
}

int main(int argc, char **argv)
{
    static double pv[UP_NP + 1], x[UP_N], u[UP_NU + 1], out[UP_N * UP_N + UP_N * UP_NU + (UP_NY + UP_NO) * (UP_N + UP_NU + 1) + 1];
    P_params p;
    char mode = argc > 1 ? argv[1][0] : 'e';
    DEFAULTS
    if (mode == 'm') {
        for (int k = 0; k <= UP_NREQ + 1; ++k) {
            const char *m = P_require_message(k);
            printf("%s\n", m ? m : "(null)");
        }
        return 0;
    }
    if (mode == 'v') {
        int k = (int)rd();
        for (int c = 0; c < k; ++c) {
            for (int i = 0; i < UP_NP; ++i) {
                pv[i] = rd();
            }
            P_params_from_array(pv, &p);
            printf("%d\n", P_validate(&p));
        }
        return 0;
    }
    for (int i = 0; i < UP_NP; ++i) {
        pv[i] = rd();
    }
    P_params_from_array(pv, &p);
    {
        int k = (int)rd();
        for (int c = 0; c < k; ++c) {
            for (int i = 0; i < UP_N; ++i) {
                x[i] = rd();
            }
            for (int i = 0; i < UP_NU; ++i) {
                u[i] = rd();
            }
            P_rhs(x, u, &p, out);
            pr(out, UP_N);
            P_jacobian(x, u, &p, out);
            pr(out, UP_N * UP_N);
            P_input_jacobian(x, u, &p, out);
            pr(out, UP_N * UP_NU);
            P_outputs(x, u, &p, out);
            pr(out, UP_NY);
            P_named_outputs(x, u, &p, out);
            pr(out, UP_NO);
            P_output_jacobian(x, u, &p, out);
            pr(out, (UP_NY + UP_NO) * UP_N);
            P_output_input_jacobian(x, u, &p, out);
            pr(out, (UP_NY + UP_NO) * UP_NU);
            P_mass_matrix(x, u, &p, out);
            pr(out, UP_N * UP_N);
        }
    }
    P_linear_matrix(&p, out);
    pr(out, UP_N * UP_N);
    return 0;
}
"#
    .replace("DEFAULTS", d)
    .replace("UP_", &format!("{up}_"))
    .replace("P_", &format!("{prefix}_"))
    .replace("\"P.h\"", &format!("\"{prefix}.h\""))
}

/// Writes the C and the driver, compiles them; returns the driver executable.
pub fn build(cc: &str, dir: &Path, c: &CSource, defaults: bool) -> PathBuf {
    let h = dir.join(format!("{}.h", c.prefix));
    let s = dir.join(format!("{}.c", c.prefix));
    std::fs::write(&h, &c.header).expect("write header");
    std::fs::write(&s, &c.source).expect("write source");
    let d = dir.join("driver.c");
    std::fs::write(&d, driver(&c.prefix, defaults)).expect("write driver");
    let exe = dir.join("driver");
    compile(cc, dir, &[&s, &d], &exe, &[]);
    exe
}

pub fn parse(out: &str) -> Vec<f64> {
    out.lines()
        .map(|l| {
            l.trim()
                .parse()
                .unwrap_or_else(|_| panic!("not a number: {l}"))
        })
        .collect()
}

pub fn nums(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:e} ")).collect()
}

/// `|c − r| ≤ 1e-12 |r|` (both NaN also agree).
pub fn close(c: f64, r: f64) -> bool {
    (c.is_nan() && r.is_nan()) || (c - r).abs() <= 1e-12 * r.abs()
}

/// Seeded random states/inputs, states each with one component exactly zero (switching
/// points), and the origin.
pub fn points(n: usize, nu: usize, seed: u8) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    );
    let mut draw = |len: usize| -> Vec<f64> {
        proptest::collection::vec(-0.5..0.5f64, len)
            .new_tree(&mut runner)
            .expect("draw")
            .current()
    };
    let mut pts = vec![(vec![0.0; n], vec![0.0; nu]), (vec![0.0; n], draw(nu))];
    for _ in 0..24 {
        pts.push((draw(n), draw(nu)));
    }
    for i in 0..n {
        let mut x = draw(n);
        x[i] = 0.0;
        pts.push((x, draw(nu)));
    }
    pts
}

/// Compares the compiled C of one shipped model with the generated Rust at one parameter set.
///
/// The C `mass_matrix` is `A(x, u; p)`; the trait's `mass_matrix(p)` is `A` at `x = 0, u = 0`,
/// so for a model whose mass matrix depends on the state (`state_dependent_mass`, e.g.
/// `car_trailer_large_angle`) the two are compared where `x` and `u` are zero only.
pub fn compare_model(
    exe: &Path,
    m: &dyn ctc_runtime::Model,
    pv: &[f64],
    seed: u8,
    state_dependent_mass: bool,
) -> usize {
    let info = m.info();
    let (n, nu, ny) = (info.states.len(), info.inputs.len(), info.outputs.len());
    let pts = points(n, nu, seed);
    let mut input = nums(pv);
    input.push_str(&format!("{} ", pts.len()));
    for (x, u) in &pts {
        input.push_str(&nums(x));
        input.push_str(&nums(u));
    }
    let out = parse(&run(exe, &["e"], &input));
    // ny: the C `outputs` (the unknowns) and `named_outputs` together, as the Rust `outputs`.
    let per = n + n * n + n * nu + ny + ny * n + ny * nu + n * n;
    assert_eq!(out.len(), pts.len() * per + n * n, "driver output length");
    let mut checked = 0;
    let mut check = |what: &str, x: &[f64], c: &[f64], r: &[f64]| {
        for (k, (a, b)) in c.iter().zip(r).enumerate() {
            assert!(
                close(*a, *b),
                "{} {what}[{k}] at x = {x:?}: C {a:e} vs Rust {b:e}",
                info.name
            );
            checked += 1;
        }
    };
    // Rust matrices are column-major, the C row-major.
    let row_major = |cm: &[f64], rows: usize, cols: usize| -> Vec<f64> {
        (0..rows * cols)
            .map(|k| cm[(k % cols) * rows + k / cols])
            .collect()
    };
    for (i, (x, u)) in pts.iter().enumerate() {
        let c = &out[i * per..(i + 1) * per];
        let mut r = vec![0.0; n];
        m.rhs(x, u, pv, &mut r);
        check("rhs", x, &c[..n], &r);
        let mut j = vec![0.0; n * n];
        m.jacobian(x, u, pv, &mut j);
        check("jacobian", x, &c[n..n + n * n], &row_major(&j, n, n));
        let mut ju = vec![0.0; n * nu];
        m.input_jacobian(x, u, pv, &mut ju);
        let o = n + n * n;
        check(
            "input_jacobian",
            x,
            &c[o..o + n * nu],
            &row_major(&ju, n, nu),
        );
        let mut y = vec![0.0; ny];
        m.outputs(x, u, pv, &mut y);
        let o = o + n * nu;
        check("outputs", x, &c[o..o + ny], &y);
        let o = o + ny;
        let mut cy = vec![0.0; ny * n];
        assert!(m.output_jacobian(x, u, pv, &mut cy));
        check(
            "output_jacobian",
            x,
            &c[o..o + ny * n],
            &row_major(&cy, ny, n),
        );
        let o = o + ny * n;
        let mut dy = vec![0.0; ny * nu];
        assert!(m.output_input_jacobian(x, u, pv, &mut dy));
        check(
            "output_input_jacobian",
            x,
            &c[o..o + ny * nu],
            &row_major(&dy, ny, nu),
        );
        let o = o + ny * nu;
        let mut a = vec![0.0; n * n];
        m.mass_matrix(pv, &mut a);
        let at_zero = x.iter().chain(u).all(|&v| v == 0.0);
        if !state_dependent_mass || at_zero {
            check("mass_matrix", x, &c[o..o + n * n], &row_major(&a, n, n));
        }
    }
    let mut b = vec![0.0; n * n];
    m.linear_matrix(pv, &mut b);
    check(
        "linear_matrix",
        &[],
        &out[pts.len() * per..],
        &row_major(&b, n, n),
    );
    checked
}

pub fn shipped() -> Vec<(String, PathBuf)> {
    let mut v: Vec<(String, PathBuf)> = std::fs::read_dir(root().join("models"))
        .expect("models/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ctc"))
        .filter(|p| {
            codegen::generate::defines_model(&codegen::generate::read_tokens(p).expect("read"))
        })
        .map(|p| {
            (
                p.file_stem().expect("stem").to_string_lossy().into_owned(),
                p,
            )
        })
        .collect();
    v.sort();
    v
}
