//! Lagrange's equations in the engine: models written from energies (`coordinates`,
//! `kinetic`, `potential`, `dissipation`, `virtual_work`) derived through
//! `codegen::derive_source`, checked on their states and matrices.

use codegen::derive::System;
use proc_macro2::TokenStream;
use std::str::FromStr;

/// The spec's first example, verbatim (the body of its `model!`).
pub const PACEJKA_LAGRANGE: &str = r#"
    /// Pacejka's car-caravan from Lagrange's equations (1.25): kinetic energy and the virtual
    /// work of the three axle side forces, small angles, constant forward speed V.
    pub model PacejkaLagrange {
        params { m, I, a, b, C1, C2, mc, Ic, h, f, g, C3, V }
        speed V;
        coordinates { Y, psi, theta }
        let v = der(Y) - V * psi;
        let r = der(psi);
        let F1 = -C1 * (v + a * r) / V;
        let F2 = -C2 * (v - b * r) / V;
        let F3 = -C3 * ((v - h * r - g * (r - der(theta))) / V + theta);
        kinetic 1/2 * m * (V^2 + der(Y)^2) + 1/2 * I * der(psi)^2;
        kinetic 1/2 * mc * (V^2 + der(Y - h * psi - f * (psi - theta))^2) + 1/2 * Ic * der(psi - theta)^2;
        virtual_work F1 * delta(Y + a * psi) + F2 * delta(Y - b * psi)
            + F3 * delta(Y - h * psi - g * (psi - theta));
    }
"#;

/// Derives `src`, panicking with the diagnostics if it does not derive.
fn derive(src: &str) -> System {
    let ts = TokenStream::from_str(src).expect("test model tokenizes");
    let mut no_includes = |p: &str| Err(format!("no includes in tests (asked for {p})"));
    match codegen::derive_source(ts, &mut no_includes) {
        Ok(s) => s,
        Err(d) => panic!("model does not derive:\n{d}"),
    }
}

/// The state names of a derived system.
fn state_names(sys: &System) -> Vec<String> {
    sys.lowered
        .def
        .states
        .iter()
        .map(|d| d.name.to_string())
        .collect()
}

/// Guards the spec's state order and the cyclic `Y`: the example's states are
/// `Y_dot, psi, psi_dot, theta, theta_dot`, and its docs name the dropped position.
#[test]
fn pacejka_lagrange_states_drop_the_cyclic_position() {
    let sys = derive(PACEJKA_LAGRANGE);
    assert_eq!(
        state_names(&sys),
        ["Y_dot", "psi", "psi_dot", "theta", "theta_dot"]
    );
    let doc = sys.lowered.def.doc.join("\n");
    assert!(doc.contains("Cyclic coordinate `Y`"), "{doc}");
    // Y is cyclic: no residual contains it, and no kinematic row `der(Y) == Y_dot` remains.
    assert_eq!(sys.a.len(), 5);
    assert_eq!(sys.mass.unit.len(), 2, "{:?}", sys.mass);
}

/// The source of a model with `n` coordinates and T = ½ q̇ᵀMq̇, U = ½ qᵀKq, D = ½ q̇ᵀCq̇ written
/// as double sums over parameters `M_i_j`, `K_i_j`, `C_i_j` (i, j from 1).
fn quadratic_source(n: usize) -> String {
    let quad = |name: &str, v: &dyn Fn(usize) -> String| {
        let mut terms = Vec::new();
        for i in 1..=n {
            for j in 1..=n {
                terms.push(format!("{name}_{i}_{j} * {} * {}", v(i), v(j)));
            }
        }
        format!("1/2 * ({})", terms.join(" + "))
    };
    let mut params = Vec::new();
    for name in ["M", "K", "C"] {
        for i in 1..=n {
            for j in 1..=n {
                params.push(format!("{name}_{i}_{j}"));
            }
        }
    }
    let coords: Vec<String> = (1..=n).map(|i| format!("q{i}")).collect();
    format!(
        "model Quadratic {{ params {{ {} }} coordinates {{ {} }} kinetic {}; potential {}; \
         dissipation {}; }}",
        params.join(", "),
        coords.join(", "),
        quad("M", &|i| format!("der(q{i})")),
        quad("K", &|i| format!("q{i}")),
        quad("C", &|i| format!("q{i}_dot")),
    )
}

/// A random symmetric positive definite `n × n` matrix (`L Lᵀ + n I` from entries in
/// [-1, 1)) and two random symmetric ones, from the flat samples `s`.
fn matrices(n: usize, s: &[f64]) -> [Vec<Vec<f64>>; 3] {
    let at = |k: usize| s[k % s.len()];
    let l: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| if j <= i { at(i * n + j) } else { 0.0 })
                .collect()
        })
        .collect();
    let m = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let d = if i == j { n as f64 } else { 0.0 };
                    d + (0..n).map(|k| l[i][k] * l[j][k]).sum::<f64>()
                })
                .collect()
        })
        .collect();
    let sym = |off: usize| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let (a, b) = (i.min(j), i.max(j));
                        10.0 * at(off + a * n + b)
                    })
                    .collect()
            })
            .collect()
    };
    [m, sym(9), sym(18)]
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x1a9a_6e06),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    })]

    /// Guards Lagrange's equations on quadratic energies: for a random symmetric positive
    /// definite M and random symmetric K, C (2 or 3 coordinates; the energies only see the
    /// symmetric parts), the derived system in the states q1, q1_dot, q2, q2_dot, ... has
    /// A = [1 on the kinematic rows; M on the velocity columns of the Lagrange rows] and
    /// B = [−1 (kinematic); K on the position, C on the velocity columns], the hand-formed
    /// M q̈ + C q̇ + K q = 0, to 1e-12.
    #[test]
    fn quadratic_energies_give_the_hand_formed_second_order_system(
        n in 2usize..=3,
        s in proptest::collection::vec(-1.0..1.0f64, 27),
    ) {
        let [m, k, c] = matrices(n, &s);
        let sys = derive(&quadratic_source(n));
        let g = &sys.lowered.graph;
        let value = |sym: codegen::expr::SymId| {
            let name = g.sym_name(sym);
            let parts: Vec<&str> = name.split('_').collect();
            let (i, j): (usize, usize) = (parts[1].parse().unwrap(), parts[2].parse().unwrap());
            let mat = match parts[0] { "M" => &m, "K" => &k, _ => &c };
            mat[i - 1][j - 1]
        };
        proptest::prop_assert_eq!(sys.a.len(), 2 * n);
        for row in 0..2 * n {
            for col in 0..2 * n {
                let (want_a, want_b) = if row % 2 == 0 {
                    (f64::from(u8::from(col == row)), if col == row + 1 { -1.0 } else { 0.0 })
                } else {
                    let (jr, jc) = (row / 2, col / 2);
                    let a = if col % 2 == 1 { m[jr][jc] } else { 0.0 };
                    let b = if col % 2 == 0 { k[jr][jc] } else { c[jr][jc] };
                    (a, b)
                };
                let got_a = g.eval(sys.a[row][col], &value);
                let got_b = g.eval(sys.b[row][col], &value);
                proptest::prop_assert!((got_a - want_a).abs() <= 1e-12 * want_a.abs().max(1.0),
                    "A[{}][{}] = {} vs {}", row, col, got_a, want_a);
                proptest::prop_assert!((got_b - want_b).abs() <= 1e-12 * want_b.abs().max(1.0),
                    "B[{}][{}] = {} vs {}", row, col, got_b, want_b);
            }
            proptest::prop_assert!(g.is_num(sys.v[row], 0.0), "V[{}] = {}", row, g.show(sys.v[row]));
        }
    }
}

/// The model in `models/NAME.ctc`, derived (includes resolved beside it).
fn derive_shipped(name: &str) -> System {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let text = std::fs::read_to_string(dir.join(format!("{name}.ctc"))).expect("model file");
    let ts = TokenStream::from_str(&text).expect("tokenizes");
    let mut resolve = codegen::generate::file_resolver(dir);
    codegen::derive_source(ts, &mut resolve).unwrap_or_else(|d| panic!("{name}:\n{d}"))
}

/// Guards `codegen -- equations` (docs/lagrange.md): the printed DSL equations of a model
/// from energies, written back into an ordinary model with the same states and parameters,
/// derive the same `A` and `R` (at seeded points, 1e-12 relative): the printout is the
/// derived system, not an approximation of it. Checked on the four shipped Lagrangian models
/// (trigonometry, `atan`, quotients and the piecewise Magic Formula dampers included).
#[test]
fn printed_equations_derive_the_same_system() {
    use codegen::equations::{Syntax, equations};
    for name in [
        "pacejka_lagrange",
        "trailer_ex14_lagrange",
        "car_trailer_large_angle",
        "estm_lagrange",
    ] {
        let sys = derive_shipped(name);
        let def = &sys.lowered.def;
        let list = |ds: &[codegen::ast::Decl]| {
            ds.iter()
                .map(|d| d.name.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let inputs = if def.inputs.is_empty() {
            String::new()
        } else {
            format!("inputs {{ {} }}", list(&def.inputs))
        };
        let src = format!(
            "model Printed {{ params {{ {} }} states {{ {} }} {inputs} {} }}",
            list(&def.params),
            list(&def.states),
            equations(&sys, Syntax::Dsl)
        );
        let back = derive(&src);
        let (g, h) = (&sys.lowered.graph, &back.lowered.graph);
        let n = sys.a.len();
        assert_eq!(back.a.len(), n, "{name}");
        for point in 0..3u32 {
            let value = |graph: &codegen::Graph, s: codegen::expr::SymId| {
                let name = graph.sym_name(s);
                let k = name.bytes().fold(u64::from(point), |a, b| {
                    a.wrapping_mul(31).wrapping_add(u64::from(b))
                });
                0.3 + (k % 1000) as f64 / 1000.0
            };
            for i in 0..n {
                let pairs = (0..n)
                    .map(|j| (sys.a[i][j], back.a[i][j]))
                    .chain([(sys.rem[i], back.rem[i])]);
                for (x, y) in pairs {
                    let a = g.eval(x, &|s| value(g, s));
                    let b = h.eval(y, &|s| value(h, s));
                    assert!(
                        (a - b).abs() <= 1e-12 * a.abs().max(1.0),
                        "{name} row {i}: {a} vs {b}"
                    );
                }
            }
        }
    }
    let latex = equations(&derive_shipped("pacejka_lagrange"), Syntax::Latex);
    assert!(latex.starts_with("\\begin{align*}"), "{latex}");
    assert!(
        latex.contains("\\ddot{Y}") && latex.contains("\\frac{"),
        "{latex}"
    );
}

/// The spec's first example with the groups `yaw` and `articulation` added (before its
/// potential-free energies), `extra` listed in `yaw`.
fn grouped_pacejka(extra: &str) -> String {
    PACEJKA_LAGRANGE.replacen(
        "speed V;",
        &format!(
            "speed V;\n group yaw {{ {extra}psi, psi_dot }}\n group articulation {{ theta, theta_dot }}"
        ),
        1,
    )
}

/// Regression test (groups of a model with a cyclic coordinate, found by `estm_lagrange`): the
/// group indices were taken from the state list before the cyclic position was dropped, so
/// every group after it named the next state (and the last one ran past the end: the
/// generator panicked). The groups now name the states they list.
#[test]
fn groups_after_a_cyclic_coordinate_name_their_own_states() {
    let sys = derive(&grouped_pacejka(""));
    let names = state_names(&sys);
    let named: Vec<(String, Vec<&str>)> = sys
        .lowered
        .groups
        .iter()
        .map(|(g, idx)| (g.clone(), idx.iter().map(|&i| names[i].as_str()).collect()))
        .collect();
    assert_eq!(
        named,
        [
            ("yaw".to_string(), vec!["psi", "psi_dot"]),
            ("articulation".to_string(), vec!["theta", "theta_dot"]),
        ]
    );
}

/// A group that lists the dropped position of a cyclic coordinate is refused with one line
/// naming the state and the fix.
#[test]
fn a_group_listing_a_cyclic_position_is_refused() {
    let ts = TokenStream::from_str(&grouped_pacejka("Y, ")).expect("tokenizes");
    let mut no_includes = |p: &str| Err(format!("no includes in tests (asked for {p})"));
    let Err(d) = codegen::derive_source(ts, &mut no_includes) else {
        panic!("a group listing the cyclic `Y` derived");
    };
    let text = d.to_string();
    assert!(
        text.contains("group `yaw` lists `Y`, the position of a cyclic coordinate")
            && text.contains("`Y_dot`"),
        "{text}"
    );
}

/// Regression test (LaTeX of `estm_lagrange`'s roll angles): a Greek letter followed by a
/// number, `phi1`, was printed as `p_{hi1}`; it is the letter with the number as subscript.
#[test]
fn latex_greek_name_with_a_number_is_the_letter_with_a_subscript() {
    use codegen::equations::latex_name;
    assert_eq!(latex_name("phi1"), "\\phi_{1}");
    assert_eq!(latex_name("phi1_dot"), "\\dot{\\phi_{1}}");
    assert_eq!(latex_name("der(phi2_dot)"), "\\ddot{\\phi_{2}}");
    assert_eq!(latex_name("psi"), "\\psi");
    assert_eq!(latex_name("Iz1"), "I_{z1}");
}
