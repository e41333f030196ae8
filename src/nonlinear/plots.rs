//! The figures of the nonlinear analysis live in the one plotting layer,
//! [`crate::render::plot`]; re-exported here under their old paths.

pub use crate::render::plot::{
    phase_pairs as default_phase_pairs, plot_bifurcation, plot_phase_portraits, plot_time_responses,
};
