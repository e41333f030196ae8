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

/// The name of the state group that declares the articulation angle (a role, not a name:
/// `group articulation { theta_h, dtheta_h }` in the ESTM models, `{ n, n_dot }` in Pacejka's).
pub const ARTICULATION_GROUP: &str = "articulation";

/// The articulation (hitch) angle state of a car–trailer model: the first state of the model's
/// [`ARTICULATION_GROUP`], or `None` if it declares none (callers then fall back to a choice
/// of their own, never to a state name).
pub fn articulation_state(model: &dyn Model) -> Option<usize> {
    articulation_member(model, 0)
}

/// The articulation angle's rate state: the second state of the model's
/// [`ARTICULATION_GROUP`] when the group is exactly `{ angle, rate }`; `None` if it declares no
/// group, or a group of another size (e.g. a road train's `{ n2, n3, r2, r3 }`, whose second
/// state is the next hitch angle, not a rate).
pub fn articulation_rate_state(model: &dyn Model) -> Option<usize> {
    let info = model.info();
    let g = info.groups.iter().find(|g| g.name == ARTICULATION_GROUP)?;
    if g.states.len() != 2 {
        return None;
    }
    articulation_member(model, 1)
}

/// State `k` of the model's [`ARTICULATION_GROUP`], as a state index.
fn articulation_member(model: &dyn Model, k: usize) -> Option<usize> {
    let info = model.info();
    info.groups
        .iter()
        .find(|g| g.name == ARTICULATION_GROUP)?
        .states
        .get(k)
        .and_then(|s| info.state_index(s))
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
