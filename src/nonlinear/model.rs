//! Small helpers on a `&dyn Model` shared by the nonlinear analyses: parameter checks and the
//! speed parameter (both the core's), initial states by name, the articulation state.

use ctc_runtime::Model;

use super::error::{NonlinearError, Result};

pub use crate::core::snake_name;

/// Checks a parameter slice: right length, all finite, and the model's `require` conditions
/// ([`crate::core::check_params`]).
pub fn check_params(model: &dyn Model, p: &[f64]) -> Result<()> {
    Ok(crate::core::check_params(model, p)?)
}

/// The index of the model's speed parameter, or [`crate::core::CoreError::NoSpeed`].
pub fn speed_index(model: &dyn Model) -> Result<usize> {
    Ok(crate::core::speed_index(model)?)
}

/// The speed parameter's value in `p`, if the model has one.
pub fn speed_of(model: &dyn Model, p: &[f64]) -> Option<f64> {
    model.info().speed_index().and_then(|i| p.get(i).copied())
}

/// A copy of `p` with the speed parameter set to `v`.
pub fn with_speed(model: &dyn Model, p: &[f64], v: f64) -> Result<Vec<f64>> {
    let k = speed_index(model)?;
    let mut q = p.to_vec();
    if k < q.len() {
        q[k] = v;
    }
    Ok(q)
}

/// The index of the state called `name`, or [`NonlinearError::UnknownState`].
pub fn state_index(model: &dyn Model, name: &str) -> Result<usize> {
    let info = model.info();
    info.state_index(name)
        .ok_or_else(|| NonlinearError::UnknownState {
            model: info.name,
            name: name.to_string(),
            known: info.states.join(", "),
        })
}

/// The initial state with the named entries set and all others zero.
///
/// A name that is not a state, or a non-finite value, is an error.
pub fn initial_state(model: &dyn Model, values: &[(&str, f64)]) -> Result<Vec<f64>> {
    let mut x = vec![0.0; model.info().n()];
    for &(name, v) in values {
        let i = state_index(model, name)?;
        if !v.is_finite() {
            return Err(NonlinearError::BadInitialState(format!(
                "`{name}` = {v} is not finite"
            )));
        }
        x[i] = v;
    }
    Ok(x)
}

/// The articulation (hitch) angle state of a car–trailer model: the first of `theta_h`
/// (ESTM) and `n` (Pacejka's single-track model) that the model has.
pub fn articulation_state(model: &dyn Model) -> Option<usize> {
    let info = model.info();
    ["theta_h", "n"].iter().find_map(|s| info.state_index(s))
}

/// The right-hand side at `x` with zero input.
pub(crate) fn rhs0(model: &dyn Model, x: &[f64], p: &[f64]) -> Vec<f64> {
    let info = model.info();
    let mut f = vec![0.0; info.n()];
    model.rhs(x, &vec![0.0; info.nu()], p, &mut f);
    f
}

/// The Jacobian `∂f/∂x` at `x` with zero input, column-major.
pub(crate) fn jacobian0(model: &dyn Model, x: &[f64], p: &[f64]) -> Vec<f64> {
    let info = model.info();
    let n = info.n();
    let mut j = vec![0.0; n * n];
    model.jacobian(x, &vec![0.0; info.nu()], p, &mut j);
    j
}
