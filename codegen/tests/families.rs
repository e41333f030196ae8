//! Indexed families (`name[a..=b]`, `name[e]`, `for`, `sum`, integer `const`s and their
//! overrides): the expansion gives the model written out by hand.

use codegen::Diagnostics;
use codegen::derive::System;
use proc_macro2::TokenStream;
use std::str::FromStr;

fn derive(src: &str) -> Result<System, Diagnostics> {
    derive_with(src, &[])
}

fn derive_with(src: &str, consts: &[(String, f64)]) -> Result<System, Diagnostics> {
    let ts = TokenStream::from_str(src).expect("tokens");
    let mut no_includes = |p: &str| Err(format!("no include {p}"));
    codegen::derive_source_with(ts, &mut no_includes, consts)
}

/// A, B, V of a system as text, with the state names.
fn abv(sys: &System) -> String {
    let g = &sys.lowered.graph;
    let mut out = String::new();
    for d in &sys.lowered.def.states {
        out += &format!("{} ", d.name);
    }
    out += "\n";
    for (name, m) in [("A", &sys.a), ("B", &sys.b)] {
        for row in m {
            let r: Vec<String> = row.iter().map(|&e| g.show(e).to_string()).collect();
            out += &format!("{name}: {}\n", r.join(" | "));
        }
    }
    for &v in &sys.v {
        out += &format!("V: {}\n", g.show(v));
    }
    out
}

fn errors(src: &str) -> String {
    match derive(src) {
        Ok(_) => panic!("expected errors"),
        Err(d) => d.to_string(),
    }
}

#[test]
fn chain_of_masses_with_for_and_sum_equals_the_written_out_model() {
    // Guards the basic expansion: families in lists, `for`, `sum`, `name[e]`, indexed `let`s,
    // const bounds, and the source order of what a `for` generates.
    let family = "model Chain {
        const N = 3;
        params { m[1..=N], k[1..=N+1] }
        states { x[1..=N], v[1..=N] }
        inputs { F }
        group pos { x[1..=N] }
        for i in 1..=N { der(x[i]) == v[i]; }
        let Fk[1] = -k[1] * x[1];
        for i in 2..=N { let Fk[i] = k[i] * (x[i-1] - x[i]); }
        for i in 1..=N-1 {
            m[i] * der(v[i]) == Fk[i] - k[i+1] * (x[i] - x[i+1]) + F * sum(j in 1..=i, x[j]);
        }
        m[N] * der(v[N]) == Fk[N] - k[N+1] * x[N] + sum(j in 2..=1, x[j]);
        for i in 1..=N { require m[i] > 0, \"mass\"; }
    }";
    let written = "model Chain {
        const N = 3;
        params { m1, m2, m3, k1, k2, k3, k4 }
        states { x1, x2, x3, v1, v2, v3 }
        inputs { F }
        group pos { x1, x2, x3 }
        der(x1) == v1;
        der(x2) == v2;
        der(x3) == v3;
        let Fk1 = -k1 * x1;
        let Fk2 = k2 * (x1 - x2);
        let Fk3 = k3 * (x2 - x3);
        m1 * der(v1) == Fk1 - k2 * (x1 - x2) + F * (x1);
        m2 * der(v2) == Fk2 - k3 * (x2 - x3) + F * (x1 + x2);
        m3 * der(v3) == Fk3 - k4 * x3 + 0;
        require m1 > 0, \"mass\";
        require m2 > 0, \"mass\";
        require m3 > 0, \"mass\";
    }";
    let a = derive(family).unwrap_or_else(|d| panic!("{d}"));
    let b = derive(written).unwrap_or_else(|d| panic!("{d}"));
    assert_eq!(abv(&a), abv(&b));
    assert!(abv(&a).contains("k1 + k2 | -k2"), "{}", abv(&a));
    assert_eq!(emitted(family), emitted(written));
}

/// The emitted Rust of a model, as text.
fn emitted(src: &str) -> String {
    let ts = TokenStream::from_str(src).expect("tokens");
    let mut no_includes = |p: &str| Err(format!("no include {p}"));
    match codegen::expand(ts, &mut no_includes, &codegen::EmitOptions::default()) {
        codegen::Expansion::Ok(t) => t.to_string(),
        codegen::Expansion::Err(d, _) => panic!("{d}"),
    }
}

#[test]
fn const_override_changes_the_size_of_one_template() {
    // Guards `--const N=4` (derive_source_with): one source, several sizes.
    let src = "model Chain {
        const N = 2;
        params { k[1..=N] }
        states { x[1..=N] }
        for i in 1..=N { der(x[i]) == -k[i] * x[i]; }
    }";
    let two = derive(src).unwrap();
    assert_eq!(two.lowered.states.len(), 2);
    let five = derive_with(src, &[("N".into(), 5.0)]).unwrap();
    assert_eq!(five.lowered.states.len(), 5);
    assert_eq!(five.lowered.params.len(), 5);
    let err = derive_with(src, &[("M".into(), 5.0)])
        .unwrap_err()
        .to_string();
    assert!(err.contains("`M` is not a `const`"), "{err}");
}

#[test]
fn errors_of_families_name_the_fix() {
    // Guards the family diagnostics (their spans are checked by the UI cases).
    let base = |body: &str| {
        format!("model M {{ const N = 2; params {{ k[1..=N], c }} states {{ x[1..=N] }} {body} }}")
    };
    let e = errors(&base("for i in 1..=N { der(x[i]) == -k[i / 2] * x[i]; }"));
    assert!(e.contains("not an integer"), "{e}");
    let e = errors(&base("for i in 1..=c { der(x[i]) == -k[i] * x[i]; }"));
    assert!(e.contains("`c` is a parameter, not a const"), "{e}");
    let e = errors(&base("for i in 1..=N { der(x[i]) == -k[i + 1] * x[i]; }"));
    assert!(e.contains("the family `k` has the indices 1..=2"), "{e}");
    let e = errors(&base("for i in 1..=N { der(x[i]) == -kk[i] * x[i]; }"));
    assert!(e.contains("did you mean"), "{e}");
    let e = errors("model M { params { k[1..=2], k2 } states { x } der(x) == -k1 * k2 * x; }");
    assert!(e.contains("already declared as a parameter"), "{e}");
}

/// One term of the generated chain models: its template (in the loop index `i`) and its
/// written-out form for a given `i` and `n`.
fn term(kind: u8, i: usize, n: usize) -> (String, String) {
    let sum = |lo: usize, hi: usize, f: &dyn Fn(usize) -> String| -> String {
        if lo > hi {
            "0".to_string()
        } else {
            let t: Vec<String> = (lo..=hi).map(f).collect();
            format!("({})", t.join(" + "))
        }
    };
    match kind {
        0 => ("-k[i] * x[i]".into(), format!("-k{i} * x{i}")),
        1 => ("-c[i] * v[i]".into(), format!("-c{i} * v{i}")),
        2 => (
            "k[i] * sum(j in 1..=i, x[j])".into(),
            format!("k{i} * {}", sum(1, i, &|j| format!("x{j}"))),
        ),
        3 => ("F * x[i]^2".into(), format!("F * x{i}^2")),
        4 => (
            "sum(j in i..=N, c[j] * v[j])".into(),
            sum(i, n, &|j| format!("c{j} * v{j}")),
        ),
        5 => (
            "x[i] * sum(j in 1..=i-1, v[j])".into(),
            format!("x{i} * {}", sum(1, i - 1, &|j| format!("v{j}"))),
        ),
        6 => ("sin(x[i]) * c[i]".into(), format!("sin(x{i}) * c{i}")),
        _ => (
            "-2 * i * k[i] * v[i]".into(),
            format!("-2 * {i} * k{i} * v{i}"),
        ),
    }
}

/// A chain model of `n` masses whose force is the sum of the `kinds` terms, with `for`/`sum`
/// and families, and the same model written out by hand.
fn chain_pair(n: usize, kinds: &[u8]) -> (String, String) {
    let templ: Vec<String> = kinds.iter().map(|&k| term(k, 1, n).0).collect();
    let family = format!(
        "model Chain {{
            const N = {n};
            params {{ m[1..=N], k[1..=N], c[1..=N] }}
            states {{ x[1..=N], v[1..=N] }}
            inputs {{ F }}
            for i in 1..=N {{
                der(x[i]) == v[i];
                let Fs[i] = {};
                m[i] * der(v[i]) == Fs[i];
            }}
        }}",
        templ.join(" + ")
    );
    let list = |p: &str| (1..=n).map(|i| format!("{p}{i}")).collect::<Vec<_>>();
    let mut params = list("m");
    params.extend(list("k"));
    params.extend(list("c"));
    let mut states = list("x");
    states.extend(list("v"));
    let mut body = String::new();
    for i in 1..=n {
        let t: Vec<String> = kinds.iter().map(|&k| term(k, i, n).1).collect();
        body += &format!(
            "der(x{i}) == v{i};\nlet Fs{i} = {};\nm{i} * der(v{i}) == Fs{i};\n",
            t.join(" + ")
        );
    }
    let written = format!(
        "model Chain {{
            const N = {n};
            params {{ {} }}
            states {{ {} }}
            inputs {{ F }}
            {body}
        }}",
        params.join(", "),
        states.join(", ")
    );
    (family, written)
}

/// Guards issue 11's property: a `for`/`sum` model expands to exactly the derived system
/// (A, B, V and the emitted code) of the same model written out by hand, for random small N
/// and random combinations of terms (seeded, no failure persistence).
#[test]
fn for_and_sum_expansions_equal_the_written_out_model() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
    let config = Config {
        cases: 48,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[0x11; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (1usize..=5, prop::collection::vec(0u8..8, 1..=4));
    runner
        .run(&strategy, |(n, kinds)| {
            let (family, written) = chain_pair(n, &kinds);
            let a = derive(&family).map_err(|d| TestCaseError::fail(format!("{d}\n{family}")))?;
            let b = derive(&written).map_err(|d| TestCaseError::fail(format!("{d}\n{written}")))?;
            prop_assert_eq!(abv(&a), abv(&b), "{}\n{}", family, written);
            prop_assert_eq!(emitted(&family), emitted(&written));
            Ok(())
        })
        .unwrap();
}
