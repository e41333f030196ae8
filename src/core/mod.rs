//! The analysis core shared by [`crate::linear`] and [`crate::nonlinear`]: unit conversion and
//! model names.

mod names;
mod units;

pub use names::snake_name;
pub use units::{KMH_PER_MS, kmh};
