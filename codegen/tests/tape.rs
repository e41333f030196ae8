//! The run-time models (`codegen::tape::RuntimeModel`, derived from a `.ctc` file while the
//! program runs) against the generated code (`ctc_models`) for every shipped model, at seeded
//! random states and at the dampers' switching points, and against hand computations for
//! models written only for these tests.

use codegen::tape::RuntimeModel;
use ctc_runtime::Model;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    codegen::generate::workspace_root()
}

/// The run-time model of a file in `models/`.
fn load(file: &str) -> RuntimeModel {
    let path = root().join("models").join(file);
    let src = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
    RuntimeModel::from_source(&src, &path).unwrap_or_else(|d| panic!("{file}:\n{d}"))
}

/// A model written only for a test, from source text, as if it were the file `dir/name`.
fn from_text(src: &str, file: &Path) -> RuntimeModel {
    RuntimeModel::from_source(src, file).unwrap_or_else(|d| panic!("{}:\n{d}", file.display()))
}

/// The values of a parameter file, in the model's parameter order.
fn params(model: &dyn Model, toml_file: &str) -> Vec<f64> {
    let pairs = ctc_test_support::param_pairs(ctc_test_support::models_dir().join(toml_file));
    ctc_test_support::in_order(&pairs, model.info().params.iter().map(|p| p.name))
}

/// Every shipped model: its file, its parameter file and its name in `ctc_models`.
const SHIPPED: &[(&str, &str, &str)] = &[
    ("estm.ctc", "estm.toml", "estm"),
    ("estm_mft.ctc", "estm_mft.toml", "estm_mft"),
    ("estm_printed.ctc", "estm.toml", "estm_printed"),
    ("pacejka_stm.ctc", "pacejka_stm.toml", "pacejka_stm"),
    ("trailer_ex14.ctc", "trailer_ex14.toml", "trailer_ex14"),
];

use ctc_test_support::Rng;

/// Asserts `got` equals `want` entry by entry to 1e-12 relative (equal NaNs count as equal);
/// returns whether they were bitwise equal.
#[track_caller]
fn close(what: &str, got: &[f64], want: &[f64]) -> bool {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (i, (&a, &b)) in got.iter().zip(want).enumerate() {
        let ok = (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * b.abs();
        assert!(ok, "{what}[{i}]: run-time {a:e} vs generated {b:e}");
    }
    got.iter()
        .zip(want)
        .all(|(a, b)| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()))
}

/// Every `Model` method of `rt` against `cm` at one point; returns whether all were bitwise
/// equal.
#[track_caller]
fn same_at(rt: &RuntimeModel, cm: &dyn Model, x: &[f64], u: &[f64], p: &[f64]) -> bool {
    let info = cm.info();
    let (n, nu, ny) = (info.n(), info.nu(), info.ny());
    let name = info.name;
    let at = format!("{name} at x = {x:?}, u = {u:?}");
    let mut bitwise = true;
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    rt.rhs(x, u, p, &mut a);
    cm.rhs(x, u, p, &mut b);
    bitwise &= close(&format!("rhs {at}"), &a, &b);
    rt.nonlinear(x, u, p, &mut a);
    cm.nonlinear(x, u, p, &mut b);
    bitwise &= close(&format!("nonlinear {at}"), &a, &b);
    let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
    rt.jacobian(x, u, p, &mut a);
    cm.jacobian(x, u, p, &mut b);
    bitwise &= close(&format!("jacobian {at}"), &a, &b);
    rt.mass_matrix(p, &mut a);
    cm.mass_matrix(p, &mut b);
    bitwise &= close(&format!("mass_matrix {at}"), &a, &b);
    rt.linear_matrix(p, &mut a);
    cm.linear_matrix(p, &mut b);
    bitwise &= close(&format!("linear_matrix {at}"), &a, &b);
    let (mut a, mut b) = (vec![0.0; n * nu], vec![0.0; n * nu]);
    rt.input_jacobian(x, u, p, &mut a);
    cm.input_jacobian(x, u, p, &mut b);
    bitwise &= close(&format!("input_jacobian {at}"), &a, &b);
    let (mut a, mut b) = (vec![0.0; ny], vec![0.0; ny]);
    rt.outputs(x, u, p, &mut a);
    cm.outputs(x, u, p, &mut b);
    bitwise &= close(&format!("outputs {at}"), &a, &b);
    let (mut a, mut b) = (vec![0.0; ny * n], vec![0.0; ny * n]);
    assert!(rt.output_jacobian(x, u, p, &mut a));
    assert!(cm.output_jacobian(x, u, p, &mut b));
    bitwise &= close(&format!("output_jacobian {at}"), &a, &b);
    let (mut a, mut b) = (vec![0.0; ny * nu], vec![0.0; ny * nu]);
    assert!(rt.output_input_jacobian(x, u, p, &mut a));
    assert!(cm.output_input_jacobian(x, u, p, &mut b));
    bitwise &= close(&format!("output_input_jacobian {at}"), &a, &b);
    let len = info.np() * n * n;
    let (mut da, mut db) = (vec![0.0; len], vec![0.0; len]);
    let (mut ea, mut eb) = (vec![0.0; len], vec![0.0; len]);
    assert!(rt.param_derivatives(p, &mut da, &mut db));
    assert!(cm.param_derivatives(p, &mut ea, &mut eb));
    bitwise &= close(&format!("param_derivatives dA {at}"), &da, &ea);
    bitwise &= close(&format!("param_derivatives dB {at}"), &db, &eb);
    bitwise
}

/// `A` and `B_eff = −A J` at the equilibrium (column-major), of a model at `p`.
fn a_and_b_eff(m: &dyn Model, p: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let info = m.info();
    let n = info.n();
    let (x, u) = (vec![0.0; n], vec![0.0; info.nu()]);
    let (mut a, mut j) = (vec![0.0; n * n], vec![0.0; n * n]);
    m.mass_matrix(p, &mut a);
    m.jacobian(&x, &u, p, &mut j);
    let am = nalgebra::DMatrix::from_column_slice(n, n, &a);
    let jm = nalgebra::DMatrix::from_column_slice(n, n, &j);
    let b = -(am * jm);
    (a, b.as_slice().to_vec())
}

/// The symbolic `∂A/∂p_k`, `∂B_eff/∂p_k` of `m` against central differences of `A` and
/// `B_eff = −A J` (relative step 1e-6): agreement to `tol` relative to each matrix's largest
/// entry; whether the derivative of parameter `k` is structurally zero is not checked here.
fn derivatives_match_differences(m: &dyn Model, p0: &[f64], tol: f64) {
    let info = m.info();
    let n = info.n();
    let nn = n * n;
    let (mut da, mut db) = (vec![0.0; info.np() * nn], vec![0.0; info.np() * nn]);
    assert!(m.param_derivatives(p0, &mut da, &mut db));
    for k in 0..info.np() {
        let h = 1e-6 * p0[k].abs().max(1e-3);
        let (mut pp, mut pm) = (p0.to_vec(), p0.to_vec());
        pp[k] += h;
        pm[k] -= h;
        let ((ap, bp), (am, bm)) = (a_and_b_eff(m, &pp), a_and_b_eff(m, &pm));
        let (a0, b0) = a_and_b_eff(m, p0);
        for (what, sym, plus, minus, base) in [
            ("dA", &da[k * nn..(k + 1) * nn], &ap, &am, &a0),
            ("dB_eff", &db[k * nn..(k + 1) * nn], &bp, &bm, &b0),
        ] {
            let fd: Vec<f64> = plus
                .iter()
                .zip(minus)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            // The scale of a derivative: the matrix's size per unit of the parameter.
            let scale = base.iter().fold(0.0f64, |s, v| s.max(v.abs())) / p0[k].abs().max(1e-3);
            for (e, (s, f)) in sym.iter().zip(&fd).enumerate() {
                assert!(
                    (s - f).abs() <= tol * scale.max(f.abs()),
                    "{}: {what}/d{} entry ({}, {}): symbolic {s} vs differences {f}",
                    info.name,
                    info.params[k].name,
                    e % n,
                    e / n
                );
            }
        }
    }
}

/// Guards the parameter derivatives of issue 14 (the sensitivities' input): for every shipped
/// model at its parameter file (speed 20 m/s), `∂A/∂p_k` and `∂B_eff/∂p_k` of every parameter
/// equal central differences of `A` and of `B_eff = −A J` at the equilibrium.
#[test]
fn param_derivatives_equal_finite_differences() {
    for &(file, toml_file, name) in SHIPPED {
        let rt = load(file);
        let cm = ctc_models::by_name(name).unwrap_or_else(|| panic!("no generated `{name}`"));
        let mut p0 = params(cm, toml_file);
        if let Some(s) = cm.info().speed_index() {
            p0[s] = 20.0;
        }
        derivatives_match_differences(&rt, &p0, 1e-6);
        derivatives_match_differences(cm, &p0, 1e-6);
    }
}

/// Guards the run-time evaluation of every shipped model: at 200 seeded random states, inputs
/// and speeds (a quarter of them with the roll rates `dphi*` exactly 0, the dampers' switching
/// point), rhs, Jacobians, outputs, `A`, `B` and `V` equal the generated code's to 1e-12
/// relative.
#[test]
fn every_shipped_model_equals_the_generated_code() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for &(file, toml_file, name) in SHIPPED {
        let rt = load(file);
        let cm = ctc_models::by_name(name).unwrap_or_else(|| panic!("no generated `{name}`"));
        let info = cm.info();
        let p0 = params(cm, toml_file);
        let speed = info.speed_index();
        let switching: Vec<usize> = (0..info.n())
            .filter(|&i| info.states[i].starts_with("dphi"))
            .collect();
        let mut bitwise = 0;
        let cases = 200;
        for case in 0..cases {
            let mut p = p0.clone();
            if let Some(s) = speed {
                p[s] = rng.uniform(5.0, 60.0);
            }
            let mut x: Vec<f64> = (0..info.n()).map(|_| rng.uniform(-0.3, 0.3)).collect();
            let u: Vec<f64> = (0..info.nu()).map(|_| rng.uniform(-0.5, 0.5)).collect();
            // Cases 0 mod 4: every damper at its switching point; 1 mod 8: only the first.
            if case % 4 == 0 {
                for &i in &switching {
                    x[i] = 0.0;
                }
            } else if case % 8 == 1
                && let Some(&i) = switching.first()
            {
                x[i] = 0.0;
            }
            if same_at(&rt, cm, &x, &u, &p) {
                bitwise += 1;
            }
        }
        // The equilibrium: every state and input zero.
        let (x, u) = (vec![0.0; info.n()], vec![0.0; info.nu()]);
        same_at(&rt, cm, &x, &u, &p0);
        eprintln!("{name}: {bitwise} of {cases} points bitwise equal in every function");
    }
}

/// Guards the run-time model's metadata and `validate`: the same `ModelInfo` as the generated
/// code, and the same verdict (the same violated `require`, with its message) for the
/// parameter file's values, for each parameter set to 0, to −1 and to NaN in turn.
#[test]
fn every_shipped_model_validates_like_the_generated_code() {
    for &(file, toml_file, name) in SHIPPED {
        let rt = load(file);
        let cm = ctc_models::by_name(name).unwrap_or_else(|| panic!("no generated `{name}`"));
        assert_eq!(rt.info(), cm.info(), "{name}: metadata");
        let p0 = params(cm, toml_file);
        assert_eq!(rt.validate(&p0), Ok(()), "{name}: parameter file");
        let mut failures = 0;
        for i in 0..p0.len() {
            for bad in [0.0, -1.0, f64::NAN] {
                let mut p = p0.clone();
                p[i] = bad;
                let (a, b) = (rt.validate(&p), cm.validate(&p));
                // ParamError compares `value` as f64, so NaN values are compared by name.
                match (&a, &b) {
                    (Err(ea), Err(eb)) if bad.is_nan() => {
                        assert_eq!(
                            (ea.param, ea.condition, ea.reason),
                            (eb.param, eb.condition, eb.reason),
                            "{name}: {} = NaN",
                            info_name(cm, i)
                        );
                    }
                    _ => assert_eq!(a, b, "{name}: {} = {bad}", info_name(cm, i)),
                }
                failures += usize::from(b.is_err());
            }
        }
        assert!(failures > 0, "{name}: no require was exercised");
    }
}

fn info_name(m: &dyn Model, i: usize) -> &'static str {
    m.info().params[i].name
}

/// A model written only for this test: a mass on a hardening spring with velocity-squared
/// damping and a friction force that switches with the sign of the velocity (an eliminated
/// unknown), pushed by an input force.
const OSCILLATOR: &str = r#"
/// A test oscillator (not shipped).
model TestOscillator {
    params {
        /// mass [kg]
        m,
        /// linear stiffness [N/m]
        k,
        /// cubic stiffness [N/m^3]
        k3,
        /// damping [N s/m]
        c,
        /// friction force [N]
        mu,
    }
    states { x, v }
    inputs { F }
    unknowns { N }
    require m > 0, "the mass must be positive";
    require mu >= 0, "friction cannot push";
    der(x) == v;
    m * der(v) == F - k * x - k3 * x^3 - c * sqrt(1 + v^2) * v / 2 - N;
    N == mu * (if v >= 0 { 1 } else { -1 });
}
"#;

/// Guards the run-time evaluation against a hand computation (not the generated code) on a
/// model no build has seen: rhs, both Jacobians, outputs, `A`, `B`, `V` and `validate`,
/// including the friction's switching point `v = 0` (where the rule `if v >= 0` takes the
/// positive branch).
#[test]
fn test_only_model_matches_hand_computation() {
    let rt = from_text(OSCILLATOR, Path::new("test_oscillator.ctc"));
    let info = rt.info();
    assert_eq!(info.name, "TestOscillator");
    assert_eq!(info.states, ["x", "v"]);
    assert_eq!(info.inputs, ["F"]);
    assert_eq!(info.outputs, ["N"]);
    assert_eq!(info.params[4].name, "mu");
    assert_eq!(info.params[4].doc, "friction force [N]");
    let p = [2.0, 3.0, 0.5, 0.8, 0.25];
    let (m, k, k3, c, mu) = (p[0], p[1], p[2], p[3], p[4]);
    let tol = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
    for (x, v, f) in [(0.3f64, -0.7f64, 0.4), (-1.2, 0.9, -0.1), (0.5, 0.0, 0.0)] {
        let n = if v >= 0.0 { mu } else { -mu };
        let s = (1.0 + v * v).sqrt();
        let vdot = (f - k * x - k3 * x.powi(3) - c * s * v / 2.0 - n) / m;
        let mut out = [0.0; 2];
        rt.rhs(&[x, v], &[f], &p, &mut out);
        assert!(tol(out[0], v) && tol(out[1], vdot), "rhs {out:?}");
        let mut y = [0.0];
        rt.outputs(&[x, v], &[f], &p, &mut y);
        assert!(tol(y[0], n), "outputs {y:?}");
        // ∂f/∂x, column-major: column x = (0, (−k − 3 k3 x²)/m), column v = (1, −c (1 + 2v²) /
        // (2 s m)); the friction's derivative is 0 on both sides, so at v = 0 as well.
        let mut j = [0.0; 4];
        rt.jacobian(&[x, v], &[f], &p, &mut j);
        let want = [
            0.0,
            (-k - 3.0 * k3 * x * x) / m,
            1.0,
            -c * (1.0 + 2.0 * v * v) / (2.0 * s * m),
        ];
        for (a, b) in j.iter().zip(want) {
            assert!(tol(*a, b), "jacobian {j:?} vs {want:?}");
        }
        let mut ju = [0.0; 2];
        rt.input_jacobian(&[x, v], &[f], &p, &mut ju);
        assert!(
            tol(ju[0], 0.0) && tol(ju[1], 1.0 / m),
            "input jacobian {ju:?}"
        );
        // A ẋ + B x = V with B x the parameter-linear part. Row 0 is der(x) = v; the
        // elimination solves the force balance for N and keeps the friction law as row 1, which
        // with N substituted is the force balance times −1: −m v̇ − k x = −(F − k3 x³ − …).
        let mut v_out = [0.0; 2];
        rt.nonlinear(&[x, v], &[f], &p, &mut v_out);
        let v_want = f - k3 * x.powi(3) - c * s * v / 2.0 - n;
        assert!(tol(v_out[0], 0.0) && tol(v_out[1], -v_want), "V {v_out:?}");
    }
    let mut a = [0.0; 4];
    rt.mass_matrix(&p, &mut a);
    assert_eq!(a, [1.0, 0.0, 0.0, -m]);
    let mut b = [0.0; 4];
    rt.linear_matrix(&p, &mut b);
    assert_eq!(b, [0.0, -k, -1.0, 0.0]);
    assert_eq!(rt.validate(&p), Ok(()));
    let e = rt.validate(&[0.0, 3.0, 0.5, 0.8, 0.25]).unwrap_err();
    assert_eq!((e.param, e.value, e.condition), ("m", 0.0, "m > 0"));
    assert_eq!(e.reason, "the mass must be positive");
    let e = rt.validate(&[2.0, 3.0, 0.5, 0.8, -0.1]).unwrap_err();
    assert_eq!((e.param, e.condition), ("mu", "mu >= 0"));
}

/// A model written only for this test whose mass matrix depends on the state (a cart with a
/// pendulum at large angles), so the run-time Jacobian needs `ẋ = f(x, u)` inside.
const CART_PENDULUM: &str = r#"
model TestCartPendulum {
    params { M, m, l, c }
    const g = 9.81;
    states { x, v, theta, omega }
    inputs { F }
    der(x) == v;
    der(theta) == omega;
    (M + m) * der(v) + m * l * cos(theta) * der(omega) - m * l * sin(theta) * omega^2
        == F - c * v;
    m * l * cos(theta) * der(v) + m * l^2 * der(omega) + m * g * l * sin(theta) == 0;
}
"#;

/// Guards the state-dependent mass path: rhs against the 2 × 2 system solved by hand, the
/// Jacobian against central differences of that hand rhs, and `mass_matrix` at `x = 0`.
#[test]
fn test_only_state_dependent_mass_matches_hand_computation() {
    let rt = from_text(CART_PENDULUM, Path::new("cart.ctc"));
    assert!(rt.state_dependent_mass());
    let p = [1.5, 0.4, 0.8, 0.3];
    let (mc, m, l, c) = (p[0], p[1], p[2], p[3]);
    let hand = |s: &[f64; 4], f: f64| -> [f64; 4] {
        let (v, th, om) = (s[1], s[2], s[3]);
        let (co, si) = (th.cos(), th.sin());
        // [[M + m, m l cos], [m l cos, m l²]] (dv, dω) = (F − c v + m l sin ω², −m g l sin)
        let (a11, a12, a22) = (mc + m, m * l * co, m * l * l);
        let (r1, r2) = (f - c * v + m * l * si * om * om, -m * 9.81 * l * si);
        let det = a11 * a22 - a12 * a12;
        [
            v,
            (a22 * r1 - a12 * r2) / det,
            om,
            (a11 * r2 - a12 * r1) / det,
        ]
    };
    let s = [0.2, -0.4, 1.1, 0.7];
    let f = 0.6;
    let mut out = [0.0; 4];
    rt.rhs(&s, &[f], &p, &mut out);
    let want = hand(&s, f);
    for (a, b) in out.iter().zip(want) {
        assert!(
            (a - b).abs() <= 1e-12 * b.abs().max(1.0),
            "{out:?} vs {want:?}"
        );
    }
    let mut j = [0.0; 16];
    rt.jacobian(&s, &[f], &p, &mut j);
    for col in 0..4 {
        let h = 1e-6;
        let (mut sp, mut sm) = (s, s);
        sp[col] += h;
        sm[col] -= h;
        let (fp, fm) = (hand(&sp, f), hand(&sm, f));
        for row in 0..4 {
            let fd = (fp[row] - fm[row]) / (2.0 * h);
            let got = j[row + 4 * col];
            assert!(
                (got - fd).abs() <= 1e-6 * fd.abs().max(1.0),
                "J[{row},{col}] {got} vs {fd}"
            );
        }
    }
    let mut a = [0.0; 16];
    rt.mass_matrix(&p, &mut a);
    // At theta = 0 the coupling m l cos(theta) is m l; rows: der(x), der(theta), the two
    // balances.
    let mut at = [0.0; 16];
    rt.mass_matrix_at(&[0.0; 4], &[0.0], &p, &mut at);
    assert_eq!(a, at);
    assert!(a.contains(&(m * l)) && a.contains(&(mc + m)) && a.contains(&(m * l * l)));
}

/// Guards the parameter derivatives of a state-dependent mass: `A(x)` and `∂F/∂x` (with its
/// `∂A/∂x ẋ` terms) are taken at the equilibrium before differentiating by the parameters, and
/// the result equals central differences of `A` and `B_eff = −A J` there.
#[test]
fn test_only_state_dependent_mass_param_derivatives_equal_differences() {
    let rt = from_text(CART_PENDULUM, Path::new("cart.ctc"));
    derivatives_match_differences(&rt, &[1.5, 0.4, 0.8, 0.3], 1e-6);
}

/// Guards include resolution: a model file's `include "…";` is read relative to the file's
/// own directory, not the working directory.
#[test]
fn includes_resolve_relative_to_the_model_file() {
    let dir = std::env::temp_dir().join(format!("ctc-tape-include-{}", std::process::id()));
    let sub = dir.join("lib");
    std::fs::create_dir_all(&sub).expect("temp dir");
    std::fs::write(sub.join("spring.ctc"), "fn spring(x, k) { k * x }\n").expect("write");
    let src = r#"
include "lib/spring.ctc";
model TestInclude {
    params { k }
    states { x }
    der(x) == -spring(x, k);
}
"#;
    let file = dir.join("model.ctc");
    let rt = from_text(src, &file);
    let mut out = [0.0];
    rt.rhs(&[2.0], &[], &[0.5], &mut out);
    assert_eq!(out, [-1.0]);
    let err = RuntimeModel::from_source(src, &root().join("no-such-dir/model.ctc"))
        .expect_err("include from a directory without lib/");
    assert!(
        err.to_string().contains("cannot include `lib/spring.ctc`"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).expect("clean up");
}
