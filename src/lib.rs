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
//! - [`output`], [`plot`]: atomic output directories (CSV, JSON) and SVG plots.
//!
//! The `ctc` binary (`src/main.rs`, `src/cli/`) is the command line over these.

pub mod core;
pub mod linear;
pub mod model_file;
pub mod nonlinear;
pub mod output;
pub mod params;
pub mod plot;
pub mod registry;
