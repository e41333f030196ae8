//! Typed symbol kinds and the parse-error node: a derivative is known by its kind, not by
//! its name, and an expression that did not parse is an `ExprKind::Error`, not a NaN number.

use codegen::ast::ExprKind;
use codegen::expr::{Graph, SymKind};
use proc_macro2::TokenStream;
use std::str::FromStr;

fn parse(src: &str) -> (Option<codegen::ast::ModelSource>, codegen::Diagnostics) {
    let mut diags = codegen::Diagnostics::new();
    let mut no_includes = |p: &str| Err(format!("no includes in tests (asked for {p})"));
    let ts = TokenStream::from_str(src).expect("tokenizes");
    let src = codegen::parse::parse_source(ts, &mut no_includes, &mut diags);
    (src, diags)
}

#[test]
fn derivative_symbols_have_the_der_kind() {
    // Guards the typed symbol kinds: `der_sym_id` makes a `Der` of the state, shown as
    // `der(x)`, and a declared name is a `Name`.
    let mut g = Graph::new();
    let x = g.sym_id("x");
    let dx = g.der_sym_id(x);
    assert_eq!(g.sym_kind(x), SymKind::Name);
    assert_eq!(g.sym_kind(dx), SymKind::Der(x));
    assert!(g.is_der(dx) && !g.is_der(x));
    assert_eq!(g.sym_name(dx), "der(x)");
    assert_eq!(g.der_sym_id(x), dx, "interned once");
}

#[test]
fn lowered_derivatives_are_der_symbols_of_their_states() {
    // Guards that the lowering makes every `der(state)` through the typed constructor.
    let (src, mut diags) =
        parse("model T { params { k } states { x, y } der(x) == k; der(y) == x; }");
    let l = codegen::lower::lower(&src.expect("parses"), &mut diags).expect("lowers");
    for (&s, &d) in l.states.iter().zip(&l.ders) {
        assert_eq!(l.graph.sym_kind(d), SymKind::Der(s));
    }
}

#[test]
fn parse_error_is_an_error_node_not_a_nan() {
    // Guards the explicit error node: an equation that does not parse is kept (so the
    // equation count stays right) as `ExprKind::Error`, which `is_placeholder` recognises, and
    // no number literal is taken for one.
    let (src, diags) = parse("model T { params { k } states { x } der(x) == * k; }");
    assert!(diags.has_errors());
    let m = src.expect("a model with a bad equation still parses").model;
    assert_eq!(m.equations.len(), 1);
    let eq = &m.equations[0];
    assert!(matches!(eq.lhs.kind, ExprKind::Error), "{:?}", eq.lhs.kind);
    assert!(codegen::parse::is_placeholder(&eq.lhs));
    let (ok, _) = parse("model T { params { k } states { x } der(x) == 1e308 * k; }");
    let ok = ok.expect("parses").model;
    assert!(!codegen::parse::is_placeholder(&ok.equations[0].rhs));
}

#[test]
fn unit_rows_of_a_are_computed_in_derive() {
    // Guards that `derive` stores the mass matrix's block structure: for the shipped ESTM
    // the kinematic rows are unit rows, and every row is either a unit row or an other row.
    let root = codegen::generate::workspace_root();
    let path = root.join("models/estm.ctc");
    let ts = codegen::generate::read_tokens(&path).expect("read");
    let mut resolve = codegen::generate::file_resolver(root.join("models"));
    let sys = codegen::derive_source(ts, &mut resolve).expect("derives");
    assert_eq!(
        sys.mass,
        codegen::derive::mass_blocks(&sys.lowered.graph, &sys.a)
    );
    assert!(!sys.mass.unit.is_empty());
    assert_eq!(sys.mass.unit.len() + sys.mass.other_rows.len(), sys.a.len());
}
