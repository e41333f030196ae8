//! The analysis core shared by [`crate::linear`] and [`crate::nonlinear`]: the validated model
//! context ([`ModelContext`]: parameters checked, the speed parameter), the equilibrium check
//! (one tolerance, [`DEFAULT_EQUILIBRIUM_TOL`]), the linearisation `J = ∂f/∂x` at `x = 0,
//! u = 0` ([`jacobian`]), the one eigen solver ([`eigen`], [`eigenvalues`]: a compact Francis
//! QR port below 24 states, faer above), the one error type ([`CoreError`]), unit conversion
//! ([`kmh`]) and model names ([`snake_name`]).

mod context;
pub(crate) mod eigen;
mod error;
mod hessenberg;
pub(crate) mod lanes;
pub(crate) mod linearize;
mod names;
mod schur;
pub(crate) mod speed_form;
mod units;

pub use context::{ModelContext, check_params};
pub use eigen::{Eigen, eigen, eigenvalues};
pub use error::CoreError;
pub use linearize::{
    DEFAULT_EQUILIBRIUM_TOL, check_equilibrium, jacobian, param_index, speed_index,
};
pub use names::snake_name;
pub use units::{KMH_PER_MS, kmh};
