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
//! - [`cli`]: the `ctc` command line over these (the binary `src/main.rs` calls
//!   [`cli::main`]; the Python package runs commands in-process with [`cli::run_captured`]).

// No function over 150 lines (clippy.toml), except a documented port that allows it by name
// (`core::schur::hqr2`). Measured by
// `cargo clippy -p ctc --all-targets -- -D warnings` (the lint is at warn below, so
// `-D warnings` fails on any function over the limit).
#![warn(clippy::too_many_lines)]

pub mod core;

// The command line names this crate `ctc::…`, as it did as a module of the binary.
extern crate self as ctc;

pub mod cli;
pub mod linear;
pub mod model_file;
pub mod nonlinear;
pub mod params;
pub mod registry;
pub mod render;
pub mod report;

/// The output directories under their old path (`nonlinear::simulate` writes its CSV with them).
pub use render::output;
