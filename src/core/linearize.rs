//! Linearisation: the Jacobian `J = ∂f/∂x` at the equilibrium `x = 0, u = 0`, evaluated for one speed at a time
//! with every check the analysis relies on (parameter count, `require` conditions, equilibrium,
//! finiteness).

use ctc_runtime::{Model, ModelInfo, nalgebra::DMatrix};

use super::CoreError;

/// The default of every `equilibrium_tol` setting: `‖f(0, 0)‖∞ ≤ 1e-9 · max(1, ‖J‖∞)`.
pub const DEFAULT_EQUILIBRIUM_TOL: f64 = 1e-9;

/// The Jacobian `J = ∂f/∂x (x = 0, u = 0; p)` with the speed parameter set to `speed`.
///
/// `params` is the full parameter slice in [`ModelInfo::params`] order; its speed entry is
/// ignored and replaced by `speed`. Fails if the model has no speed parameter, rejects the
/// parameters ([`Model::validate`]), if `f(0, 0) ≠ 0` (beyond [`DEFAULT_EQUILIBRIUM_TOL`]) or if
/// any entry of `f` or `J` is not finite.
pub fn jacobian(model: &dyn Model, params: &[f64], speed: f64) -> Result<DMatrix<f64>, CoreError> {
    let mut lin = Linearizer::new(model, params, DEFAULT_EQUILIBRIUM_TOL)?;
    let n = lin.n();
    let j = lin.eval(speed)?;
    Ok(DMatrix::from_column_slice(n, n, j))
}

/// The index of the speed parameter of `model`, or [`CoreError::NoSpeed`].
pub fn speed_index(model: &dyn Model) -> Result<usize, CoreError> {
    let info = model.info();
    info.speed_index()
        .ok_or(CoreError::NoSpeed { model: info.name })
}

/// The index of the parameter `name` of `model`, or [`CoreError::UnknownParam`].
pub fn param_index(model: &dyn Model, name: &str) -> Result<usize, CoreError> {
    let info = model.info();
    info.param_index(name)
        .ok_or_else(|| CoreError::UnknownParam {
            model: info.name,
            name: name.to_owned(),
        })
}

/// Evaluates `J(speed)` repeatedly into reused buffers (no allocation per evaluation).
pub(crate) struct Linearizer<'m> {
    model: &'m dyn Model,
    info: &'static ModelInfo,
    p: Vec<f64>,
    speed_index: usize,
    x: Vec<f64>,
    u: Vec<f64>,
    f: Vec<f64>,
    jac: Vec<f64>,
    equilibrium_tol: f64,
    /// `V(0, 0) = 0` exactly was found at the current parameters but the speed, and `V` does
    /// not read the speed ([`Model::nonlinear_reads`]): it holds at every speed, bit for bit.
    rest_zero: bool,
}

impl<'m> Linearizer<'m> {
    /// Checks the model and the parameter slice (length, finiteness of every entry but the
    /// speed) and allocates the buffers.
    pub(crate) fn new(
        model: &'m dyn Model,
        params: &[f64],
        equilibrium_tol: f64,
    ) -> Result<Self, CoreError> {
        let info = model.info();
        let speed_index = speed_index(model)?;
        let n = info.n();
        if n == 0 {
            return Err(CoreError::NoStates { model: info.name });
        }
        if params.len() != info.np() {
            return Err(CoreError::ParamCount {
                model: info.name,
                expected: info.np(),
                got: params.len(),
            });
        }
        if let Some((i, &value)) = params
            .iter()
            .enumerate()
            .find(|&(i, v)| i != speed_index && !v.is_finite())
        {
            return Err(CoreError::NonFiniteParam {
                param: info.params[i].name,
                value,
            });
        }
        if equilibrium_tol.is_nan() || equilibrium_tol < 0.0 {
            return Err(CoreError::InvalidSetting {
                name: "equilibrium_tol",
                value: equilibrium_tol,
                reason: "must be >= 0",
            });
        }
        Ok(Self {
            model,
            info,
            p: params.to_vec(),
            speed_index,
            x: vec![0.0; n],
            u: vec![0.0; info.nu()],
            f: vec![0.0; n],
            jac: vec![0.0; n * n],
            equilibrium_tol,
            rest_zero: false,
        })
    }

    /// Number of states.
    pub(crate) fn n(&self) -> usize {
        self.x.len()
    }

    /// The model's metadata.
    pub(crate) fn info(&self) -> &'static ModelInfo {
        self.info
    }

    /// The current value of the speed parameter in the parameter set.
    pub(crate) fn speed(&self) -> f64 {
        self.p[self.speed_index]
    }

    /// Sets parameter `index` (not the speed, which [`Linearizer::eval`] sets) to `value`.
    pub(crate) fn set_param(&mut self, index: usize, value: f64) -> Result<(), CoreError> {
        if !value.is_finite() {
            return Err(CoreError::NonFiniteParam {
                param: self.info.params[index].name,
                value,
            });
        }
        self.p[index] = value;
        self.rest_zero = false;
        Ok(())
    }

    /// Checks the model's `require` conditions with the speed parameter set to `speed` (what
    /// [`Linearizer::eval`] checks first), without evaluating the Jacobian.
    pub(crate) fn validate_at(&mut self, speed: f64) -> Result<(), CoreError> {
        self.p[self.speed_index] = speed;
        self.model
            .validate(&self.p)
            .map_err(|source| CoreError::Invalid {
                speed: Some(speed),
                source,
            })
    }

    /// Whether the remainder `V(0, 0)` is exactly zero at the current parameters (the speed of
    /// the last [`Linearizer::validate_at`] or [`Linearizer::eval`]): then `f(0, 0) = 0`
    /// exactly, the equilibrium [`Linearizer::eval`] checks (see there), without `J`.
    ///
    /// For a model whose `V` does not read the speed, the first `true` is remembered until
    /// another parameter changes ([`Linearizer::set_param`]): a speed sweep evaluates `V` once.
    pub(crate) fn remainder_vanishes(&mut self) -> bool {
        if self.rest_zero {
            return true;
        }
        self.model.nonlinear(&self.x, &self.u, &self.p, &mut self.f);
        let zero = self.f.iter().all(|&v| v == 0.0);
        self.rest_zero = zero && !self.model.nonlinear_reads(self.speed_index);
        zero
    }

    /// `J(speed)`, column-major, after all checks.
    pub(crate) fn eval(&mut self, speed: f64) -> Result<&[f64], CoreError> {
        if !speed.is_finite() {
            return Err(CoreError::NonFiniteParam {
                param: self.info.params[self.speed_index].name,
                value: speed,
            });
        }
        self.validate_at(speed)?;
        let n = self.n();
        // The Jacobian first: its non-finite entries name a state pair, the more useful report.
        self.model
            .jacobian(&self.x, &self.u, &self.p, &mut self.jac);
        if let Some((k, &value)) = self.jac.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            let (row, col) = (k % n, k / n);
            return Err(CoreError::NonFinite {
                what: "Jacobian",
                entry: format!("∂f({})/∂{}", self.info.states[row], self.info.states[col]),
                value,
                speed,
            });
        }
        // The equilibrium check. `f(0, 0) = A⁻¹ (V(0, 0) − B·0) = A⁻¹ V(0, 0)` (the
        // [`Model`] contract), so a remainder `V(0, 0)` that is exactly zero proves
        // `f(0, 0) = 0` exactly — `A` is regular here, or the Jacobian, which also solves with
        // `A`, would not have been finite. `V` costs a fraction of `rhs` (no mass matrix, no
        // solve); only a non-zero remainder needs `rhs` and the tolerance test below.
        self.model.nonlinear(&self.x, &self.u, &self.p, &mut self.f);
        if self.f.iter().all(|&v| v == 0.0) {
            return Ok(&self.jac);
        }
        self.model.rhs(&self.x, &self.u, &self.p, &mut self.f);
        if let Some((i, &value)) = self.f.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(CoreError::NonFinite {
                what: "right-hand side",
                entry: format!("f({})", self.info.states[i]),
                value,
                speed,
            });
        }
        check_residual(
            self.info,
            &self.f,
            &self.jac,
            self.equilibrium_tol,
            Some(speed),
        )?;
        Ok(&self.jac)
    }
}

/// The equilibrium test on a right-hand side `f` already evaluated at `x = 0, u = 0`, with
/// the Jacobian `jac` there (column-major): `‖f‖∞ ≤ tol · max(1, ‖J‖∞)`, the one tolerance
/// of the crate (default [`DEFAULT_EQUILIBRIUM_TOL`]; relative to `‖J‖∞` so that it does not
/// depend on the units of the states).
fn check_residual(
    info: &ModelInfo,
    f: &[f64],
    jac: &[f64],
    equilibrium_tol: f64,
    speed: Option<f64>,
) -> Result<(), CoreError> {
    let norm = inf_norm(jac, f.len());
    let tolerance = equilibrium_tol * norm.max(1.0);
    let (imax, residual) = f
        .iter()
        .copied()
        .enumerate()
        .fold((0, 0.0_f64), |acc, (i, v)| {
            if v.abs() > acc.1.abs() { (i, v) } else { acc }
        });
    if residual.is_nan() || residual.abs() > tolerance {
        return Err(CoreError::NotEquilibrium {
            speed,
            state: info.states[imax],
            residual,
            tolerance,
        });
    }
    Ok(())
}

/// Checks that `x = 0, u = 0` is an equilibrium of `model` at the full parameter set `p`
/// (whatever its speed): `‖f(0, 0; p)‖∞ ≤ DEFAULT_EQUILIBRIUM_TOL · max(1, ‖J‖∞)`, the same
/// test the linearisation applies at every speed.
pub fn check_equilibrium(model: &dyn Model, p: &[f64]) -> Result<(), CoreError> {
    let info = model.info();
    let n = info.n();
    let (x, u) = (vec![0.0; n], vec![0.0; info.nu()]);
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    model.rhs(&x, &u, p, &mut f);
    model.jacobian(&x, &u, p, &mut jac);
    let speed = info.speed_index().and_then(|k| p.get(k).copied());
    check_residual(info, &f, &jac, DEFAULT_EQUILIBRIUM_TOL, speed)
}

/// `‖J‖∞`, the largest absolute row sum of the column-major `n × n` matrix `j`.
pub(crate) fn inf_norm(j: &[f64], n: usize) -> f64 {
    (0..n)
        .map(|r| (0..n).map(|c| j[r + c * n].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
