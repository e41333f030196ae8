//! The typed errors of the linear stability analysis: the core's ([`CoreError`]) and those of
//! ranges, axes and polynomials.

use crate::core::CoreError;

/// Everything that can go wrong in a linear stability analysis.
///
/// Every variant names the input at fault, so a front end can print one clear line. No function
/// of [`crate::linear`] panics on bad user input or returns a silent NaN: a non-finite Jacobian
/// entry, a parameter set the model rejects or an empty range is one of these errors.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// A model, parameter, equilibrium, setting or eigen-solver failure of the core.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A parameter sweep or map asked to vary the speed parameter where it cannot (a
    /// critical-speed sweep searches over the speed itself; a map's two axes must differ).
    #[error("parameter `{param}` cannot be used here: {reason}")]
    BadAxis {
        /// The parameter.
        param: String,
        /// Why.
        reason: &'static str,
    },
    /// A range or grid that is empty, reversed or not finite.
    #[error("invalid {what}: {reason}")]
    InvalidRange {
        /// What the range is for, e.g. `speed range` or `axis C3`.
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The model does not provide the symbolic parameter derivatives that sensitivities need
    /// ([`ctc_runtime::Model::param_derivatives`]; every generated and run-time model does).
    #[error(
        "model `{model}` does not provide parameter derivatives (Model::param_derivatives), which sensitivities need; use a generated model or a .ctc file"
    )]
    NoDerivatives {
        /// The model's name.
        model: &'static str,
    },
    /// A polynomial passed in directly is unusable (empty, zero leading coefficient, non-finite).
    #[error("invalid polynomial: {reason}")]
    InvalidPolynomial {
        /// What is wrong with it.
        reason: &'static str,
    },
}
