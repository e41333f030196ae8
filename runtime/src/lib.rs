//! The tiny runtime every model depends on: the [`Model`] trait, model metadata and the
//! parameter-validation error.
//!
//! A model is a system `A(p) ẋ + B(p) x = V(x, u; p)` with `n` states `x`, `nu` inputs `u`,
//! parameters `p` (a flat slice in [`ModelInfo::params`] order) and `ny` outputs `y(x, u; p)`
//! (the algebraic unknowns the generator eliminated, e.g. a hitch force, then the model's named
//! `output`s, e.g. a lateral acceleration).
//!
//! The trait is object safe and slice based, so analysis code can hold a `&dyn Model` chosen at
//! run time by name, and no evaluation allocates. Every generated model also has inherent,
//! statically sized functions over `nalgebra` types for embedders who know the model at compile
//! time.
//!
//! **Invariant:** this crate depends on `nalgebra` only; generated code depends on this crate and
//! `nalgebra`, never on the macro or the code generator.

pub use nalgebra;

mod mass;
pub use mass::{MassFactor, solve_mass};

use std::fmt;

/// One named parameter of a model, with the doc text the model source gave it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamInfo {
    /// The parameter's name as written in the model source.
    pub name: &'static str,
    /// The doc comment written above it in the model source (often `description [unit]`), or "".
    pub doc: &'static str,
}

/// A named group of states (e.g. `yaw` = vy1, r1, theta_h, dtheta_h), used to label modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateGroup {
    /// The group's name, e.g. `"yaw"` or `"roll"`.
    pub name: &'static str,
    /// The states of the group, by name.
    pub states: &'static [&'static str],
}

/// Static description of a model: names of everything, in the order of the slices the
/// [`Model`] methods take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModelInfo {
    /// The model's name as written after `model` in its source, e.g. `"Estm"`.
    pub name: &'static str,
    /// The doc comment of the model.
    pub doc: &'static str,
    /// State names, in state-vector order.
    pub states: &'static [&'static str],
    /// Input names, in input-vector order.
    pub inputs: &'static [&'static str],
    /// Parameters, in parameter-slice order.
    pub params: &'static [ParamInfo],
    /// Output names (the eliminated algebraic unknowns, then the named `output`s), in
    /// output-vector order.
    pub outputs: &'static [&'static str],
    /// The name of the speed parameter (`speed NAME;` in the source), if the model has one.
    pub speed: Option<&'static str>,
    /// State groups declared in the source (`group NAME { ... }`), possibly empty.
    pub groups: &'static [StateGroup],
}

impl ModelInfo {
    /// Number of states `n`.
    pub fn n(&self) -> usize {
        self.states.len()
    }
    /// Number of inputs `nu`.
    pub fn nu(&self) -> usize {
        self.inputs.len()
    }
    /// Number of parameters.
    pub fn np(&self) -> usize {
        self.params.len()
    }
    /// Number of outputs `ny`.
    pub fn ny(&self) -> usize {
        self.outputs.len()
    }
    /// Index of the parameter called `name`, if any.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
    /// Index of the state called `name`, if any.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| *s == name)
    }
    /// Index of the speed parameter, if the model has one.
    pub fn speed_index(&self) -> Option<usize> {
        self.speed.and_then(|s| self.param_index(s))
    }
}

/// A parameter set that violates one of the model's `require` conditions.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter the condition is about (the first parameter named in it).
    pub param: &'static str,
    /// The parameter's value.
    pub value: f64,
    /// The condition as written in the model source, e.g. `"m1 > 0"`.
    pub condition: &'static str,
    /// Why the condition is there, as written in the model source.
    pub reason: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter `{}` = {} violates `{}`",
            self.param, self.value, self.condition
        )?;
        if !self.reason.is_empty() {
            write!(f, " ({})", self.reason)?;
        }
        Ok(())
    }
}

impl std::error::Error for ParamError {}

/// A model of the form `A(p) ẋ + B(p) x = V(x, u; p)`, as every generated model implements it.
///
/// Slices: `p` has [`ModelInfo::np`] entries in [`ModelInfo::params`] order, `x` has `n`, `u`
/// has `nu`. Matrices are written column-major into `out` (entry `(i, j)` at `i + j * rows`),
/// the layout of `nalgebra`'s `DMatrix::as_mut_slice`.
///
/// # Panics
/// Every method panics if a slice has the wrong length.
///
/// # Edges
/// The functions that solve with `A` (`rhs`, `jacobian`, `input_jacobian`, `outputs`) write NaN
/// when `A(p)` is numerically singular; [`Model::validate`] rejects the parameter sets for which
/// the model's own `require` conditions say that can happen, and analysis code checks results
/// for finiteness.
pub trait Model: Send + Sync {
    /// Names and metadata.
    fn info(&self) -> &'static ModelInfo;
    /// Checks the model's `require` conditions on `p`; the first violated one is the error.
    fn validate(&self, p: &[f64]) -> Result<(), ParamError>;
    /// The mass matrix `A(p)`, `n × n`, column-major.
    fn mass_matrix(&self, p: &[f64], out: &mut [f64]);
    /// The linear matrix `B(p)`, `n × n`, column-major: the coefficients of `x` in the part of
    /// the equations that is linear in `x`.
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]);
    /// The remainder `V(x, u; p)`: inputs and nonlinear terms, `n` entries.
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]);
    /// The right-hand side `ẋ = f(x, u; p) = A⁻¹ (V − B x)`, `n` entries.
    fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]);
    /// The Jacobian `∂f/∂x`, `n × n`, column-major.
    fn jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]);
    /// The input Jacobian `∂f/∂u`, `n × nu`, column-major.
    fn input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]);
    /// The outputs `y(x, u; p)` (eliminated unknowns, then named outputs), `ny` entries.
    fn outputs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]);
    /// The parameter derivatives of the linearisation at the equilibrium `x = 0, u = 0`, derived
    /// symbolically: for every parameter `k` (the speed included), `∂A/∂p_k` into
    /// `da[k·n² .. (k+1)·n²]` and `∂B_eff/∂p_k` into `db[k·n² .. (k+1)·n²]`, each `n × n`
    /// column-major (`np · n²` entries per slice), where `B_eff = ∂(A ẋ + B x − V)/∂x` at the
    /// equilibrium is the linearised stiffness and damping, so that the Jacobian there is
    /// `J = −A⁻¹ B_eff` and its eigenvalues solve `(λ A + B_eff) v = 0`.
    ///
    /// Returns `false`, leaving the slices unspecified, when the model does not provide them:
    /// the default, for hand-written models. Every generated and run-time model provides them.
    fn param_derivatives(&self, p: &[f64], da: &mut [f64], db: &mut [f64]) -> bool {
        let _ = (p, da, db);
        false
    }
    /// Whether the remainder `V(x, u; p)` ([`Model::nonlinear`]) reads parameter `param`.
    /// `false` is a promise that `V` does not depend on `p[param]`: then, for instance,
    /// `V(0, 0; p)` is the same, bit for bit, whatever the value of `p[param]`, so a sweep over
    /// that parameter (the speed) checks the equilibrium once. The default, for hand-written and
    /// run-time models, is `true` (no promise); every generated model answers from its equations
    /// (the parameters its `nonlinear` function destructures).
    fn nonlinear_reads(&self, param: usize) -> bool {
        let _ = param;
        true
    }
    /// The model prepared at the parameter set `p` ([`Prepared`]): what depends on `p` only
    /// (for a generated model, the parameter-only subexpressions and the factorised block of a
    /// constant mass matrix) is computed here, once, and every evaluation through the result
    /// reuses it. Its results equal this model's `rhs`, `jacobian`, `input_jacobian` and
    /// `outputs` at `p` bitwise.
    ///
    /// The default, for hand-written and run-time models, keeps a copy of `p` and forwards to
    /// the unprepared methods ([`Unprepared`]); every generated model overrides it.
    fn prepare(&self, p: &[f64]) -> Box<dyn Prepared + '_> {
        Box::new(Unprepared {
            model: self,
            p: p.to_vec(),
        })
    }
    /// The output Jacobian `dy/dx = ∂g/∂x + ∂g/∂ẋ · ∂f/∂x`, `ny × n`, column-major: the total
    /// derivative of the outputs `y = g(x, ẋ, u)` through `ẋ = f(x, u)` (the `C` of the
    /// linearisation `δy = C δx + D δu`).
    ///
    /// Returns `false`, leaving `out` unspecified, when the model does not provide it: the
    /// default, for hand-written models. Every generated and run-time model provides it.
    fn output_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) -> bool {
        let _ = (x, u, p, out);
        false
    }
    /// The output input Jacobian `dy/du = ∂g/∂u + ∂g/∂ẋ · ∂f/∂u`, `ny × nu`, column-major (the
    /// `D` of the linearisation). `false` when not provided, as [`Model::output_jacobian`].
    fn output_input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) -> bool {
        let _ = (x, u, p, out);
        false
    }
}

/// A [`Model`] prepared at one parameter set `p` ([`Model::prepare`]): the evaluations that
/// many states at one parameter set need (a simulation, a shooting iteration, a continuation
/// step), with the slices of [`Model`] minus `p`. Object safe; no evaluation allocates.
///
/// # Panics
/// Every method panics if a slice has the wrong length.
pub trait Prepared: Send + Sync {
    /// The right-hand side `ẋ = f(x, u; p)`, `n` entries.
    fn rhs(&self, x: &[f64], u: &[f64], out: &mut [f64]);
    /// The Jacobian `∂f/∂x`, `n × n`, column-major.
    fn jacobian(&self, x: &[f64], u: &[f64], out: &mut [f64]);
    /// The input Jacobian `∂f/∂u`, `n × nu`, column-major.
    fn input_jacobian(&self, x: &[f64], u: &[f64], out: &mut [f64]);
    /// The outputs `y(x, u; p)`, `ny` entries.
    fn outputs(&self, x: &[f64], u: &[f64], out: &mut [f64]);
}

/// The default [`Model::prepare`]: a model and a copy of its parameters, forwarding every
/// evaluation to the unprepared methods (so results are the model's own).
#[derive(Debug)]
pub struct Unprepared<'a, M: Model + ?Sized> {
    /// The model.
    pub model: &'a M,
    /// The parameter set, in [`ModelInfo::params`] order.
    pub p: Vec<f64>,
}

impl<M: Model + ?Sized> Prepared for Unprepared<'_, M> {
    fn rhs(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.model.rhs(x, u, &self.p, out);
    }
    fn jacobian(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.model.jacobian(x, u, &self.p, out);
    }
    fn input_jacobian(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.model.input_jacobian(x, u, &self.p, out);
    }
    fn outputs(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        self.model.outputs(x, u, &self.p, out);
    }
}

/// `sign(x)`: −1, 0 or 1 (unlike `f64::signum`, which is ±1 at ±0). NaN stays NaN.
#[inline]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        x * 0.0
    }
}

/// A parameter name that a model does not have, or one it needs that was not given
/// (from the generated `Params::from_pairs` and `Params::set`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ParamNameError {
    /// `name` is not a parameter of the model.
    Unknown(String),
    /// The model's parameter `name` was not given.
    Missing(&'static str),
    /// `name` was given more than once.
    Duplicate(String),
}

impl fmt::Display for ParamNameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unknown(n) => write!(f, "`{n}` is not a parameter of this model"),
            Self::Missing(n) => write!(f, "parameter `{n}` is missing"),
            Self::Duplicate(n) => write!(f, "parameter `{n}` is given more than once"),
        }
    }
}

impl std::error::Error for ParamNameError {}
