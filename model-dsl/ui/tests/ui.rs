//! Compile-time diagnostics of `model!`, run by trybuild: each compile-fail case is
//! `tests/ui/<topic>/<case>.rs` beside the `.stderr` it must produce (one case per diagnostic);
//! the `.rs` files directly in `tests/ui/` must compile and run. Regenerate the expected output
//! with `TRYBUILD=overwrite cargo test -p model-dsl-ui --test ui`, then review every changed
//! `.stderr` by hand.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.pass("tests/ui/*.rs");
    t.compile_fail("tests/ui/*/*.rs");
}
