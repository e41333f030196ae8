//! ctc: linear and nonlinear stability analysis of car-trailer combinations, generic over every
//! model that implements [`ctc_runtime::Model`] (the shipped ones in `ctc_models`, or any
//! written with the `model!` DSL).
//!
//! - [`core`]: what the analyses share (units, model names).
//! - [`linear`]: eigenvalues, modes and damping ratios vs speed, critical speeds (Hopf and
//!   divergence), Routh–Hurwitz, parameter sweeps and stability maps.
//! - [`nonlinear`]: time responses, periodic orbits and Floquet multipliers, Hopf points with
//!   their first Lyapunov coefficient, continuation of limit-cycle branches.
//! - [`params`]: parameter sets from TOML files and `--set` overrides, with typed errors.
//! - [`registry`]: the shipped models by name, with their default parameter files.
//! - [`model_file`]: `.ctc` model files derived at run time, with rendered diagnostics.
//! - [`report`]: the serialisable result of every command (the JSON contract) and the builders
//!   and policies (default speed range, Routh–Hurwitz cross-check, mode curves) that make them.
//! - [`render`]: text, JSON, CSV and SVG renderings of the reports, written atomically into
//!   output directories; one plotting layer.
//!
//! The `ctc` binary (`src/main.rs`, `src/cli/`) is the command line over these.

#![warn(clippy::too_many_lines)]

// The lint's exceptions, one per module whose owner has a function over the limit to split or
// to mark as a documented port: `core::schur::hqr2` (the Francis-QR port) and
// `nonlinear::continue_from_hopf` (159 lines). Remove each `allow` once its function is done.
#[allow(clippy::too_many_lines)]
pub mod core;
pub mod linear;
pub mod model_file;
#[allow(clippy::too_many_lines)]
pub mod nonlinear;
pub mod params;
pub mod registry;
pub mod render;
pub mod report;

/// The output directories under their old path (`nonlinear::simulate` writes its CSV with them).
pub use render::output;
