//! The typed errors of the nonlinear analysis: bad user input, failed integrations, Newton
//! iterations that do not converge, and models without a Hopf point.

use crate::core::CoreError;

/// Why a nonlinear analysis could not be carried out. Every message is one line that names the
/// offending input (a state, parameter or setting) and, where there is one, the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NonlinearError {
    /// A model, parameter, equilibrium or setting failure of the core.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// A state named by the user does not exist in the model.
    #[error("model `{model}` has no state `{name}`; its states are: {known}")]
    UnknownState {
        /// The model's name.
        model: &'static str,
        /// The name given.
        name: String,
        /// The model's state names, comma separated.
        known: String,
    },
    /// A state vector has the wrong length or a non-finite entry.
    #[error("initial state: {0}")]
    BadInitialState(String),
    /// A steering input was asked for, but the model has no inputs.
    #[error("model `{model}` has no inputs, so input `{input}` cannot be applied; use no input")]
    NoInputs {
        /// The model's name.
        model: &'static str,
        /// The requested input, as text.
        input: String,
    },
    /// The model produced a non-finite value where a finite one is needed.
    #[error(
        "model `{model}` returned a non-finite {what}; check the parameters (e.g. a zero speed or singular mass matrix)"
    )]
    NonFinite {
        /// The model's name.
        model: &'static str,
        /// What was being evaluated.
        what: &'static str,
    },
    /// The ODE integrator failed (step-size underflow, too many steps, stiffness).
    #[error("integration failed at t = {t}: {message}")]
    Integration {
        /// The time reached.
        t: f64,
        /// The integrator's message.
        message: String,
    },
    /// A linear system in a Newton or normal-form step is singular.
    #[error("singular linear system in {what}")]
    Singular {
        /// Where.
        what: &'static str,
    },
    /// Newton's method for a periodic orbit did not converge.
    #[error(
        "periodic-orbit Newton iteration did not converge in {iterations} iterations (residual {residual:e}); try a better initial guess or a smaller step"
    )]
    NoConvergence {
        /// Iterations done.
        iterations: usize,
        /// The last residual norm.
        residual: f64,
    },
    /// Newton converged to the equilibrium instead of a periodic orbit.
    #[error("the periodic-orbit solve collapsed onto the equilibrium (orbit size {size:e})")]
    TrivialOrbit {
        /// The size of the converged orbit.
        size: f64,
    },
    /// No Hopf point was found in the speed range.
    #[error("no Hopf point of model `{model}` in speed range [{v_min}, {v_max}]: {detail}")]
    NoHopf {
        /// The model's name.
        model: &'static str,
        /// Lower end of the range searched.
        v_min: f64,
        /// Upper end of the range searched.
        v_max: f64,
        /// What was found instead.
        detail: String,
    },
    /// The equilibrium has a neutral mode (an eigenvalue 0 besides the Hopf pair) that is not a
    /// symmetry (a cyclic coordinate is reduced away instead, see [`super::Reduced`]): a family
    /// of equilibria, so the periodic orbits form a family too and the shooting cannot isolate
    /// one.
    #[error(
        "model `{model}` has a neutral mode at the Hopf speed {speed} (eigenvalue {eigenvalue:e}) that is not a symmetry: a family of equilibria along which the vector field changes (e.g. straight runs at any heading with the forward speed prescribed in the ground frame), so its periodic orbits are not isolated and `cycles` cannot continue them; use a model whose neutral direction is a cyclic coordinate (for car_trailer_large_angle, pacejka_lagrange or pacejka_stm)"
    )]
    NeutralMode {
        /// The model's name.
        model: &'static str,
        /// The Hopf speed.
        speed: f64,
        /// The real eigenvalue found at 0.
        eigenvalue: f64,
    },
    /// The amplitude state asked for is the cyclic coordinate a symmetry reduction drops.
    #[error(
        "the amplitude state `{state}` is the cyclic coordinate that the symmetry reduction drops (its drift per period is reported under `reduced`); choose another state"
    )]
    DroppedState {
        /// The state.
        state: String,
    },
    /// Writing a CSV file or a plot failed.
    #[error("cannot write {what}: {message}")]
    Output {
        /// What was being written.
        what: String,
        /// The underlying error.
        message: String,
    },
}

/// Shorthand for results of this module.
pub type Result<T> = std::result::Result<T, NonlinearError>;
