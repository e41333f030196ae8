//! The C emitter ([`codegen::emit_c`]) compiled with the system C compiler (`$CC`, else `cc`)
//! as strict C99 (`-std=c99 -Wall -Wextra -pedantic -Werror`) and run: for every shipped model
//! it must equal the generated Rust (`ctc_models`) to 1e-12 relative at seeded random states,
//! at states with one component exactly zero (the damper switching points `dphi = 0`) and at
//! the parameter files' values; `validate` must name the same `require` as the Rust. Also: a
//! model whose names are C keywords and `<math.h>` names, and the docs' C and Python examples.
//!
//! Without a C compiler the tests print why and pass, except under CI (`CI` set), where a
//! missing compiler is a failure.

mod c_support;

use c_support::*;
use codegen::emit_c::{c_field_names, generate_c, generate_c_with_defaults};
use std::process::Command;

/// Guards the C contract on every shipped model: the compiled C equals the generated Rust
/// (rhs, Jacobians, outputs, mass and linear matrices) to 1e-12 relative at the parameter
/// files' values and seeded random states, including states with one component exactly zero
/// (the damper switching points, where the mean of the one-sided derivatives applies).
#[test]
fn every_shipped_model_in_c_equals_the_generated_rust() {
    let Some(cc) = cc() else { return };
    let models = shipped();
    assert!(models.len() >= 5, "shipped models: {models:?}");
    for (stem, path) in &models {
        let sys = derive_file(path);
        let m = ctc_models::by_name(stem).unwrap_or_else(|| panic!("no generated model {stem}"));
        let files = param_files(stem);
        let defaults = params_file(files[0]);
        let c = generate_c_with_defaults(&sys, &format!("models/{stem}.ctc"), "test", &defaults)
            .expect("defaults fit");
        assert_eq!(&c.prefix, stem);
        let exe = build(&cc, &scratch(stem), &c, true);
        let mut checked = 0;
        for (k, f) in files.iter().enumerate() {
            let pv = ordered(&sys, &params_file(f));
            let sdm = sys.state_dependent_mass;
            checked += compare_model(&exe, m, &pv, k as u8 + 1, sdm);
            // And at other speeds, where the speed parameter enters.
            if let Some(s) = sys.lowered.speed {
                for scale in [0.4, 1.7] {
                    let mut q = pv.clone();
                    q[s] *= scale;
                    checked += compare_model(&exe, m, &q, k as u8 + 11, sdm);
                }
            }
        }
        assert!(checked > 1000, "{stem}: only {checked} values compared");
        // The defaults are the first parameter file's values, bitwise.
        let d = parse(&run(&exe, &["d"], ""));
        assert_eq!(d, ordered(&sys, &defaults), "{stem}: default parameters");
    }
}

/// Guards `validate` and `require_message`: for every shipped model, 0 at the parameter files'
/// values, and for each parameter pushed out of range (negative, zero, huge, NaN) the same
/// failed `require` as the generated Rust's `validate`, whose message the C text matches.
#[test]
fn validate_names_the_same_require_as_the_rust() {
    let Some(cc) = cc() else { return };
    for (stem, path) in &shipped() {
        let sys = derive_file(path);
        let m = ctc_models::by_name(stem).expect("generated model");
        let c = generate_c(&sys, &format!("models/{stem}.ctc"), "test");
        let exe = build(&cc, &scratch(&format!("validate_{stem}")), &c, false);
        let reqs = &sys.lowered.requires;
        let names: Vec<String> = sys
            .lowered
            .def
            .params
            .iter()
            .map(|d| d.name.to_string())
            .collect();
        let msgs: Vec<String> = run(&exe, &["m"], "").lines().map(str::to_string).collect();
        assert_eq!(msgs.len(), reqs.len() + 2, "{stem}: messages");
        assert_eq!(msgs[0], "(null)");
        assert_eq!(msgs[reqs.len() + 1], "(null)");
        let mut sets: Vec<Vec<f64>> = Vec::new();
        for f in param_files(stem) {
            let pv = ordered(&sys, &params_file(f));
            sets.push(pv.clone());
            for i in 0..pv.len() {
                for v in [-(pv[i].abs() + 1.0), 0.0, 1e9, f64::NAN] {
                    let mut q = pv.clone();
                    q[i] = v;
                    sets.push(q);
                }
            }
        }
        let mut input = format!("{} ", sets.len());
        for q in &sets {
            input.push_str(&nums(q));
        }
        let got: Vec<usize> = run(&exe, &["v"], &input)
            .lines()
            .map(|l| l.trim().parse().expect("an index"))
            .collect();
        assert_eq!(got.len(), sets.len());
        let mut failed = 0;
        for (q, &k) in sets.iter().zip(&got) {
            match m.validate(q) {
                Ok(()) => assert_eq!(
                    k, 0,
                    "{stem}: C fails require {k} where Rust passes, at {q:?}"
                ),
                Err(e) => {
                    failed += 1;
                    assert!(
                        k >= 1 && k <= reqs.len(),
                        "{stem}: C passes where Rust fails `{}`",
                        e.condition
                    );
                    let r = &reqs[k - 1];
                    assert_eq!(
                        (names[r.param].as_str(), r.text.as_str()),
                        (e.param, e.condition),
                        "{stem}: C names require {k}"
                    );
                    let text = format!(
                        "parameter `{}` violates `{}` ({})",
                        e.param, e.condition, e.reason
                    );
                    assert_eq!(msgs[k], text, "{stem}: message of require {k}");
                }
            }
        }
        if !reqs.is_empty() {
            assert!(failed > 0, "{stem}: no parameter set violated a require");
        }
        assert_eq!(got[0], 0, "{stem}: the parameter file passes");
    }
}

/// The model of the hygiene test: parameters named like C and C++ keywords, `<math.h>`
/// functions and macros, the header's own macros and the emitter's locals; states, input and
/// unknown named like the C function arguments and temporaries.
const HYGIENE: &str = r#"
/// Names that C, C++ and the C emitter's own code use.
model Hygiene {
    params {
        /// an `int` */ with a comment terminator in its doc
        int, double, sin, auto, register, signed, sizeof, typedef, union, volatile,
        restrict, inline, char, NAN, M_PI, HYGIENE_N, int_, class, new, this, p, xd, pow, fabs,
    }
    states { x, t0, a, dr }
    inputs { u }
    unknowns { y }
    require int > 0, "int must be positive";
    require double > sizeof, "double must exceed sizeof ?? really";
    der(x) == t0;
    der(t0) == -int * x - restrict * t0 + pow * sign(a) * abs(a)^1.5 + y + sin(x) * fabs;
    double * der(a) + sizeof * der(dr) == -auto * a + register * u + cos(x) * sin;
    signed * der(dr) - typedef * der(a) == -union * dr - volatile * (if a > 0 { inline * a } else { char * a })
        + NAN * x^2 + M_PI * t0^3;
    y == HYGIENE_N * x + int_ * t0 + class * new * this * a + p * xd * u;
}
"#;

/// Guards C name hygiene by construction: parameters called `int`, `double`, `sin`, `NAN`,
/// `HYGIENE_N`, `class`, … (fields renamed only where C or C++ cannot take them, and then
/// without clashing with another parameter's `int_`), compile as strict C99 and as C++, and
/// the C evaluates the model (rhs and Jacobian against the graph and nalgebra).
#[test]
fn c_keywords_and_math_names_as_parameters_compile_and_evaluate() {
    let Some(cc) = cc() else { return };
    let dir = scratch("hygiene");
    let path = dir.join("hygiene.ctc");
    std::fs::write(&path, HYGIENE).expect("write model");
    let sys = derive_file(&path);
    let fields = c_field_names(&sys);
    let dsl: Vec<String> = sys
        .lowered
        .def
        .params
        .iter()
        .map(|d| d.name.to_string())
        .collect();
    let expect = |dsl_name: &str, field: &str| {
        let i = dsl.iter().position(|d| d == dsl_name).expect("param");
        assert_eq!(fields[i], field, "field of `{dsl_name}`");
    };
    expect("int", "int_2");
    expect("int_", "int_");
    expect("double", "double_");
    expect("NAN", "NAN_");
    expect("M_PI", "M_PI_");
    expect("HYGIENE_N", "HYGIENE_N_");
    expect("class", "class_");
    expect("sin", "sin");
    expect("pow", "pow");
    expect("p", "p");
    let c = generate_c(&sys, "hygiene.ctc", "test");
    assert!(
        c.header.contains(
            "double int_2; /* an `int` * / with a comment terminator in its doc (DSL name `int`) */"
        ),
        "{}",
        c.header
    );
    let exe = build(&cc, &dir, &c, false);
    // The header in C++ (keywords such as `class`, `new`, `this`), if there is a C++ compiler.
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".into());
    if Command::new(&cxx)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
    {
        let t = dir.join("cxx.cpp");
        std::fs::write(&t, "#include \"hygiene.h\"\nint main() { hygiene_params q; q.class_ = 1.0; return q.class_ > 0.0 ? 0 : 1; }\n").expect("write");
        let o = Command::new(&cxx)
            .args([
                "-Wall",
                "-Wextra",
                "-pedantic",
                "-Werror",
                "-fsyntax-only",
                "-I",
            ])
            .arg(&dir)
            .arg(&t)
            .output()
            .expect("c++");
        assert!(
            o.status.success(),
            "C++: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    } else {
        eprintln!("skipping the C++ part: no C++ compiler (`{cxx}`)");
    }
    // Values: parameters 1.5 + i/10 (positive, double > sizeof holds).
    let np = dsl.len();
    let mut pv: Vec<f64> = (0..np).map(|i| 1.5 + i as f64 / 10.0).collect();
    let (id, is) = (
        dsl.iter().position(|d| d == "double").unwrap(),
        dsl.iter().position(|d| d == "sizeof").unwrap(),
    );
    pv[id] = 3.0;
    pv[is] = 0.5;
    let l = &sys.lowered;
    let g = &l.graph;
    let n = l.states.len();
    let mut vin = format!("1 {}", nums(&pv));
    assert_eq!(parse(&run(&exe, &["v"], &vin)), vec![0.0]);
    pv[id] = 0.25;
    vin = format!("1 {}", nums(&pv));
    assert_eq!(
        parse(&run(&exe, &["v"], &vin)),
        vec![2.0],
        "require 2 fails"
    );
    pv[id] = 3.0;
    for (x, u) in points(n, 1, 9) {
        let out = parse(&run(
            &exe,
            &["e"],
            &format!("{}1 {}{}", nums(&pv), nums(&x), nums(&u)),
        ));
        let env = |s: codegen::expr::SymId| -> f64 {
            if let Some(i) = l.states.iter().position(|&t| t == s) {
                x[i]
            } else if let Some(i) = l.params.iter().position(|&t| t == s) {
                pv[i]
            } else if l.inputs.contains(&s) {
                u[0]
            } else {
                panic!("unexpected symbol {}", g.sym_name(s))
            }
        };
        let a = nalgebra::DMatrix::from_fn(n, n, |i, j| g.eval(sys.a[i][j], &env));
        let r = nalgebra::DVector::from_fn(n, |i, _| g.eval(sys.rem[i], &env));
        let dr = nalgebra::DMatrix::from_fn(n, n, |i, j| g.eval(sys.drem_dx[i][j], &env));
        let lu = a.clone().lu();
        let f = -lu.solve(&r).expect("regular A");
        let jac = -lu.solve(&dr).expect("regular A");
        let scale = |v: &[f64]| v.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let fs = scale(f.as_slice());
        for i in 0..n {
            assert!(
                (out[i] - f[i]).abs() <= 1e-12 * fs,
                "rhs[{i}] at {x:?}: C {} vs {}",
                out[i],
                f[i]
            );
        }
        let js = scale(jac.as_slice());
        for i in 0..n {
            for j in 0..n {
                let cj = out[n + i * n + j];
                assert!(
                    (cj - jac[(i, j)]).abs() <= 1e-12 * js,
                    "jacobian({i}, {j}) at {x:?}: C {cj} vs {}",
                    jac[(i, j)]
                );
            }
        }
        // rhs, jacobian, input_jacobian (one input), then the outputs, the named outputs and
        // the output Jacobians (ny rows each).
        let ny = l.unknowns.len() + l.outputs.len();
        let o = n + n * n + n + ny + ny * n + ny;
        let am = &out[o..o + n * n];
        for i in 0..n {
            for j in 0..n {
                assert_eq!(am[i * n + j], a[(i, j)], "mass_matrix({i}, {j})");
            }
        }
    }
}

/// Guards the field renaming: names that are the header's own macros or `<math.h>` constants
/// get one `_` (not an endless search, as a prefix rule would make it), and a parameter already
/// called like the renamed one keeps its name while the other moves on to `_2` (for `M_PI` to
/// `_3`: `M_PI_2` is a `<math.h>` constant too).
#[test]
fn header_macro_and_math_constant_names_are_renamed_once() {
    let dir = scratch("renaming");
    let path = dir.join("m.ctc");
    std::fs::write(
        &path,
        "model Ren { params { REN_N, REN_NU, REN_X, M_PI, M_PI_, M_PIl, FP_NAN, int, int_ } states { x } der(x) == -REN_N * x + REN_NU + REN_X + M_PI + M_PI_ + M_PIl + FP_NAN + int + int_; }",
    )
    .expect("write");
    let sys = derive_file(&path);
    assert_eq!(
        c_field_names(&sys),
        [
            "REN_N_", "REN_NU_", "REN_X", "M_PI_3", "M_PI_", "M_PIl_", "FP_NAN_", "int_2", "int_"
        ]
    );
}

/// Runs the generator binary.
fn codegen_bin(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_codegen"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run codegen")
}

/// Guards the `c` command: it writes `estm.h` and `estm.c` (with the defaults of `--params`,
/// naming the source and the command in the header), and on bad input prints one error line,
/// exits 2 and writes nothing.
#[test]
fn c_command_writes_both_files_or_none() {
    let dir = scratch("command");
    let out = dir.join("out");
    let o = codegen_bin(&[
        "c",
        "models/estm.ctc",
        "--out",
        out.to_str().expect("utf-8"),
        "--params",
        "models/estm.toml",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let h = std::fs::read_to_string(out.join("estm.h")).expect("estm.h");
    assert!(
        h.contains(
            "Generated from models/estm.ctc by `cargo run -p codegen -- c models/estm.ctc --out"
        ),
        "{h}"
    );
    assert!(h.contains("estm_params estm_default_params(void);"));
    assert!(out.join("estm.c").is_file());
    let bad = dir.join("bad");
    let missing = dir.join("missing.ctc");
    let bad_toml = dir.join("bad.toml");
    std::fs::write(&bad_toml, "m1 = 1.0\nnot_a_param = 2.0\n").expect("write");
    let no_model = dir.join("fns.ctc");
    std::fs::write(&no_model, "fn f(x) { x }").expect("write");
    let broken = dir.join("broken.ctc");
    std::fs::write(
        &broken,
        "model B { params { k } states { x } der(x) == -k * y; }",
    )
    .expect("write");
    let b = bad.to_str().expect("utf-8");
    for args in [
        vec!["c"],
        vec!["c", "models/estm.ctc"],
        vec!["c", "models/estm.ctc", "--out"],
        vec!["c", "models/estm.ctc", "--out", b, "--frobnicate"],
        vec!["c", missing.to_str().unwrap(), "--out", b],
        vec!["c", "models", "--out", b],
        vec!["c", no_model.to_str().unwrap(), "--out", b],
        vec!["c", broken.to_str().unwrap(), "--out", b],
        vec![
            "c",
            "models/estm.ctc",
            "--out",
            b,
            "--params",
            bad_toml.to_str().unwrap(),
        ],
        vec!["c", "models/estm.ctc", "--out", "models/estm.toml"],
    ] {
        let o = codegen_bin(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        assert!(!bad.exists(), "{args:?} wrote {}", bad.display());
    }
}

/// Guards `c --params`: a bad parameter file is read by the workspace's one reader
/// (`ctc-param-file`, as `ctc --params` reads it), so the error is its one line naming the file,
/// the line and the fix; a non-finite default (which the generator's own loader let through
/// into the C) is one of them.
#[test]
fn c_params_errors_name_the_file_and_the_fix() {
    let dir = scratch("params");
    let out = dir.join("out");
    let defaults = std::fs::read_to_string(root().join("models/estm.toml")).expect("estm.toml");
    let write = |name: &str, text: String| {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("write");
        path
    };
    let table = write("table.toml", format!("{defaults}[car]\nm = 1\n"));
    let nan = write("nan.toml", defaults.replace("m2 = 1880.0", "m2 = nan"));
    let text = write(
        "text.toml",
        defaults.replace("m2 = 1880.0", "m2 = \"1880\""),
    );
    let line = defaults.lines().count() + 1;
    for (path, want) in [
        (
            dir.join("missing.toml"),
            "cannot read parameter file `".to_owned(),
        ),
        (
            dir.clone(),
            "is not a regular file (a directory); give the path".to_owned(),
        ),
        (
            table,
            format!("line {line} has a table `car`, but parameter files are flat"),
        ),
        (
            nan,
            ", line 10 is NaN, which is not finite; give a finite number".to_owned(),
        ),
        (
            text,
            "is not a number (found the string \"1880\"); give a number".to_owned(),
        ),
    ] {
        let p = path.to_str().expect("utf-8");
        let o = codegen_bin(&[
            "c",
            "models/estm.ctc",
            "--out",
            out.to_str().unwrap(),
            "--params",
            p,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{p}: {err}");
        assert_eq!(err.lines().count(), 1, "{p}: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(p) && err.contains(&want),
            "{p}: {err}"
        );
        assert!(!out.exists(), "{p} wrote {}", out.display());
    }
}

/// The state, input and parameters of the docs' examples, in Rust.
fn demo_rhs() -> Vec<f64> {
    let mut p = ordered(
        &derive_file(&root().join("models/estm.ctc")),
        &params_file("estm.toml"),
    );
    let i = ctc_models::estm::EstmParams::index_of("vx").expect("vx");
    p[i] = 25.0;
    let mut r = vec![0.0; 8];
    ctc_models::by_name("estm").expect("estm").rhs(
        &[0.1, 0.0, 0.02, 0.0, 0.0, 0.05, 0.0, 0.0],
        &[0.0],
        &p,
        &mut r,
    );
    r
}

/// `dNAME/dt = value` lines of the examples.
fn demo_values(out: &str) -> Vec<f64> {
    out.lines()
        .map(|l| {
            l.split(" = ")
                .nth(1)
                .expect("name = value")
                .parse()
                .expect("a number")
        })
        .collect()
}

/// Guards docs/examples/c: the C demo compiles as strict C99 against the generated ESTM and
/// prints the generated Rust's rhs (1e-12), and the Python ctypes demo (if python3 exists)
/// prints the same from the shared library.
#[test]
fn docs_c_and_python_examples_print_the_rust_rhs() {
    let Some(cc) = cc() else { return };
    let dir = scratch("docs");
    let sys = derive_file(&root().join("models/estm.ctc"));
    let c = generate_c_with_defaults(&sys, "models/estm.ctc", "test", &params_file("estm.toml"))
        .expect("defaults");
    std::fs::write(dir.join("estm.h"), &c.header).expect("write");
    std::fs::write(dir.join("estm.c"), &c.source).expect("write");
    let exe = dir.join("estm_demo");
    compile(
        &cc,
        &dir,
        &[
            &root().join("docs/examples/c/estm_demo.c"),
            &dir.join("estm.c"),
        ],
        &exe,
        &[],
    );
    let expect = demo_rhs();
    let got = demo_values(&run(&exe, &[], ""));
    assert_eq!(got.len(), 8);
    for (g, e) in got.iter().zip(&expect) {
        assert!(close(*g, *e), "C demo {g} vs Rust {e}");
    }
    let lib = dir.join("libestm.so");
    compile(
        &cc,
        &dir,
        &[&dir.join("estm.c")],
        &lib,
        &["-shared", "-fPIC"],
    );
    let py = Command::new("python3")
        .arg(root().join("docs/examples/c/estm_ctypes.py"))
        .arg(&lib)
        .output();
    match py {
        Ok(o) if o.status.success() => {
            let got = demo_values(&String::from_utf8_lossy(&o.stdout));
            assert_eq!(got.len(), 8);
            for (g, e) in got.iter().zip(&expect) {
                assert!(close(*g, *e), "Python demo {g} vs Rust {e}");
            }
        }
        Ok(o) => panic!("python3 failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => eprintln!("skipping the Python example: cannot run python3 ({e})"),
    }
}
