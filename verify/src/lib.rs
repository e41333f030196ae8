//! The correctness audit: independent, hand-coded references for the shipped models.
//!
//! Everything here is written directly from `docs/models.md` (and, for the trailer of
//! Pacejka's Exercise 1.4, from the derivation in `docs/trailer_ex14.md`) in plain Rust: no DSL,
//! no code generation, no use of the analysis library. The audit tests in `tests/` compare the
//! generated models (`ctc-models`) against these references, and check the references against
//! each other (Routh–Hurwitz against eigenvalues, ESTM against the single-track model).
//!
//! Modules:
//! - [`params`]: flat `name = value` parameter files (`models/*.toml`) and the parameter structs.
//! - [`poly`]: polynomial determinants of matrix pencils, the Hurwitz test, sign-change search.
//! - [`pacejka`]: Pacejka's car–caravan single-track model (1.113)–(1.118).
//! - [`damper`]: the Magic Formula damper and its admissible region.
//! - [`estm`]: the 8-state extended single-track model (corrected and printed forms).
//! - [`mapping`]: the ESTM → single-track reduction.
//! - [`trailer_ex14`]: the trailer of Pacejka's Exercise 1.4.
//! - [`stability`]: eigenvalue-based stability helpers (the independent side of every check).

pub mod damper;
pub mod estm;
pub mod mapping;
pub mod pacejka;
pub mod params;
pub mod poly;
pub mod stability;
pub mod trailer_ex14;

/// The directory `models/` of the workspace (parameter files and model sources).
pub fn models_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models")
}
