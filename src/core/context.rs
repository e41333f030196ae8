//! The validated model context: a model with a parameter set that has the right length, is
//! finite and satisfies the model's `require` conditions, and its speed parameter.

use ctc_runtime::{Model, ModelInfo, nalgebra::DMatrix};

use super::CoreError;
use super::linearize::{check_equilibrium, jacobian, speed_index};
use super::names::snake_name;

/// Checks a parameter slice: right length, all finite, and the model's `require` conditions.
pub fn check_params(model: &dyn Model, p: &[f64]) -> Result<(), CoreError> {
    let info = model.info();
    if p.len() != info.np() {
        return Err(CoreError::ParamCount {
            model: info.name,
            expected: info.np(),
            got: p.len(),
        });
    }
    if let Some((i, &value)) = p.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(CoreError::NonFiniteParam {
            param: info.params[i].name,
            value,
        });
    }
    model.validate(p).map_err(|source| CoreError::Invalid {
        speed: info.speed_index().map(|k| p[k]),
        source,
    })
}

/// A model with a checked parameter set ([`check_params`]); what every analysis starts from.
#[derive(Clone)]
pub struct ModelContext<'m> {
    model: &'m dyn Model,
    params: Vec<f64>,
}

impl std::fmt::Debug for ModelContext<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ModelContext")
            .field("model", &self.info().name)
            .field("params", &self.params)
            .finish()
    }
}

impl<'m> ModelContext<'m> {
    /// Checks `p` (in [`ModelInfo::params`] order) against `model`.
    pub fn new(model: &'m dyn Model, p: &[f64]) -> Result<Self, CoreError> {
        check_params(model, p)?;
        Ok(Self {
            model,
            params: p.to_vec(),
        })
    }

    /// The model.
    pub fn model(&self) -> &'m dyn Model {
        self.model
    }

    /// The model's metadata.
    pub fn info(&self) -> &'static ModelInfo {
        self.model.info()
    }

    /// The model's snake-case name (`estm_printed`).
    pub fn name(&self) -> String {
        snake_name(self.model)
    }

    /// The checked parameter values.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The index of the speed parameter, or [`CoreError::NoSpeed`].
    pub fn speed_index(&self) -> Result<usize, CoreError> {
        speed_index(self.model)
    }

    /// The speed in the parameter set, if the model has a speed parameter.
    pub fn speed(&self) -> Option<f64> {
        self.info().speed_index().map(|k| self.params[k])
    }

    /// A copy of the parameters with the speed set to `v` (not re-validated).
    pub fn at_speed(&self, v: f64) -> Result<Vec<f64>, CoreError> {
        let mut q = self.params.clone();
        q[self.speed_index()?] = v;
        Ok(q)
    }

    /// [`check_equilibrium`] at the parameter set.
    pub fn check_equilibrium(&self) -> Result<(), CoreError> {
        check_equilibrium(self.model, &self.params)
    }

    /// [`jacobian`] at speed `v`.
    pub fn jacobian(&self, v: f64) -> Result<DMatrix<f64>, CoreError> {
        jacobian(self.model, &self.params, v)
    }
}
