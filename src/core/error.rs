//! The one error type of the analysis core: what can be wrong with a model, its parameter
//! set, the equilibrium, a setting or a matrix, before any analysis-specific step.

use ctc_runtime::ParamError;

/// Why the core (parameter checks, equilibrium, linearisation, eigen solver) cannot go on.
///
/// Every variant names the input at fault, so a front end can print one clear line; both
/// [`crate::linear::LinearError`] and [`crate::nonlinear::NonlinearError`] wrap it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CoreError {
    /// The model declares no speed parameter (`speed NAME;` in its source).
    #[error("model `{model}` has no speed parameter; declare one with `speed NAME;` in its source")]
    NoSpeed {
        /// The model's name.
        model: &'static str,
    },
    /// The model has no states, so there is nothing to analyse.
    #[error("model `{model}` has no states")]
    NoStates {
        /// The model's name.
        model: &'static str,
    },
    /// The parameter slice has the wrong length.
    #[error("model `{model}` takes {expected} parameters, got {got}")]
    ParamCount {
        /// The model's name.
        model: &'static str,
        /// [`ctc_runtime::ModelInfo::np`].
        expected: usize,
        /// The length of the slice passed in.
        got: usize,
    },
    /// A parameter name that the model does not have.
    #[error("model `{model}` has no parameter `{name}`")]
    UnknownParam {
        /// The model's name.
        model: &'static str,
        /// The name asked for.
        name: String,
    },
    /// A parameter value that is not a finite number.
    #[error("parameter `{param}` = {value} is not finite")]
    NonFiniteParam {
        /// The parameter's name.
        param: &'static str,
        /// Its value.
        value: f64,
    },
    /// The model's own `require` conditions reject the parameter set
    /// ([`ctc_runtime::Model::validate`]).
    #[error("invalid parameters{}: {source}", at_speed(.speed))]
    Invalid {
        /// The speed the parameters were evaluated at, if the model has one.
        speed: Option<f64>,
        /// The violated condition.
        #[source]
        source: ParamError,
    },
    /// The right-hand side or the Jacobian at the equilibrium has a NaN or infinite entry (for
    /// example at zero speed, where tyre slip divides by the speed, or with a numerically
    /// singular mass matrix).
    #[error(
        "non-finite {what} entry {entry} = {value} at speed {speed} (zero speed or a singular mass matrix?)"
    )]
    NonFinite {
        /// `"Jacobian"` or `"right-hand side"`.
        what: &'static str,
        /// The entry, e.g. `∂f(r1)/∂vy1` or `f(r1)`.
        entry: String,
        /// The offending value.
        value: f64,
        /// The speed it was evaluated at.
        speed: f64,
    },
    /// `x = 0, u = 0` is not an equilibrium: the right-hand side there is not zero.
    #[error(
        "x = 0, u = 0 is not an equilibrium{}: f({state}) = {residual:e} exceeds the tolerance {tolerance:e}",
        at_speed(.speed)
    )]
    NotEquilibrium {
        /// The speed it was evaluated at, if the model has one.
        speed: Option<f64>,
        /// The state whose derivative is largest in magnitude.
        state: &'static str,
        /// That derivative.
        residual: f64,
        /// The tolerance it exceeds, `equilibrium_tol · max(1, ‖J‖∞)`.
        tolerance: f64,
    },
    /// A settings value outside its admissible range.
    #[error("invalid setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// The field of the settings struct (or the command-line flag).
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
    /// The QR iteration of the eigenvalue solver did not converge.
    #[error("the eigenvalue iteration did not converge{}", at_speed(.speed))]
    NoConvergence {
        /// The speed it was evaluated at, if the matrix came from a model.
        speed: Option<f64>,
    },
    /// A matrix passed in directly has a NaN or infinite entry.
    #[error("matrix entry ({row}, {col}) = {value} is not finite")]
    NonFiniteMatrix {
        /// Row index.
        row: usize,
        /// Column index.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A matrix passed in directly is not square.
    #[error("matrix is {rows} × {cols}, not square")]
    NotSquare {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
    },
}

impl CoreError {
    /// Whether the error is in what was asked for (a model, parameter or setting: exit status 2
    /// on the command line) rather than a numerical failure (status 1).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            CoreError::NoSpeed { .. }
                | CoreError::NoStates { .. }
                | CoreError::UnknownParam { .. }
                | CoreError::NonFiniteParam { .. }
                | CoreError::Invalid { .. }
                | CoreError::InvalidSetting { .. }
        )
    }
}

fn at_speed(speed: &Option<f64>) -> String {
    speed.map(|v| format!(" at speed {v}")).unwrap_or_default()
}
