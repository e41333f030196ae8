//! Parameter sensitivities: the derivative of every eigenvalue of the linearisation with respect
//! to every parameter, and of the critical speed, from the symbolic parameter derivatives the
//! model provides ([`ctc_runtime::Model::param_derivatives`]); docs/sensitivity.md derives them.
//!
//! With `J = −A⁻¹ B_eff` at the equilibrium, `∂J/∂p = −A⁻¹ (∂B_eff/∂p + ∂A/∂p · J)`, and for a
//! simple eigenvalue `λ` with right and left eigenvectors `J v = λ v`, `wᴴ J = λ wᴴ`,
//!
//! `dλ/dp = wᴴ (∂J/∂p) v / (wᴴ v) = −w̃ᴴ (∂B_eff/∂p + λ ∂A/∂p) v / (w̃ᴴ A v)`, `w̃ᴴ = wᴴ A⁻¹`.
//!
//! The speed is a parameter too, so the same formula gives `∂λ/∂V`. At a crossing of the
//! imaginary axis (`Re λ(V_c, p) = 0`) the implicit-function theorem gives
//! `dV_c/dp = −(∂ Re λ/∂p) / (∂ Re λ/∂V)`, for a Hopf point (the crossing pair) and a divergence
//! (the real eigenvalue through zero, a simple root of `det J`) alike.

use ctc_runtime::Model;
use ctc_runtime::nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::{Crossing, LinearError, modal_analysis};
use crate::core::{CoreError, eigen};

/// The reason a parameter's critical-speed sensitivity is `null`: it is the speed itself.
pub const REASON_SPEED: &str = "the speed parameter: the critical speed is solved for it";
/// The reason a parameter's critical-speed sensitivity is `null`: it does not enter `A` or
/// `B_eff` at the equilibrium, so it cannot move any eigenvalue.
pub const REASON_ABSENT: &str =
    "does not enter the linearised equations (dA/dp = dB_eff/dp = 0 at the equilibrium)";
/// The reason every sensitivity is `null`: the crossing eigenvalue touches the axis without
/// crossing it (`∂ Re λ/∂V = 0`), so the critical speed is not a differentiable function.
pub const REASON_TANGENT: &str =
    "the crossing is tangential (d Re(lambda)/dV = 0), so the critical speed is not differentiable";

/// The derivative of one eigenvalue with respect to every parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EigenvalueSensitivity {
    /// The eigenvalue `[re, im]`.
    pub eigenvalue: [f64; 2],
    /// The label of its mode (see [`super::ModeSummary::label`]).
    pub label: String,
    /// `dλ/dp_k` as `[re, im]`, one per parameter in [`ctc_runtime::ModelInfo::params`] order
    /// (the speed's entry is `∂λ/∂V`).
    pub derivatives: Vec<[f64; 2]>,
}

/// The sensitivity of the critical speed to one parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamSensitivity {
    /// The parameter's name.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// `dV_c/dp` [m/s per unit of the parameter], or `None` where the parameter cannot move the
    /// critical speed (see `reason`).
    pub dvcrit_dp: Option<f64>,
    /// The elasticity `(p / V_c) · dV_c/dp` (dimensionless: the percentage change of the
    /// critical speed per percent of the parameter), or `None` with `dvcrit_dp`.
    pub elasticity: Option<f64>,
    /// Why the values are `None` ([`REASON_SPEED`], [`REASON_ABSENT`], [`REASON_TANGENT`]).
    pub reason: Option<String>,
}

/// `∂A/∂p_k` and `∂B_eff/∂p_k` (column-major, `np · n²` each) at the parameters `p`.
fn param_derivatives(model: &dyn Model, p: &[f64]) -> Result<(Vec<f64>, Vec<f64>), LinearError> {
    let info = model.info();
    let len = info.np() * info.n() * info.n();
    let (mut da, mut db) = (vec![0.0; len], vec![0.0; len]);
    if !model.param_derivatives(p, &mut da, &mut db) {
        return Err(LinearError::NoDerivatives { model: info.name });
    }
    if let Some(k) = da.iter().chain(&db).position(|v| !v.is_finite()) {
        let n2 = info.n() * info.n();
        let k = (k % len) / n2;
        return Err(LinearError::Core(CoreError::NonFinite {
            what: "parameter derivative",
            entry: format!("d/d{}", info.params[k].name),
            value: f64::NAN,
            speed: info.speed_index().map_or(f64::NAN, |s| p[s]),
        }));
    }
    Ok((da, db))
}

/// The linearisation at `speed` and its parameter derivatives: `J` and `∂J/∂p_k` for every `k`,
/// and whether parameter `k` enters `A` or `B_eff` at all (some entry non-zero).
struct Linearisation {
    j: DMatrix<f64>,
    dj: Vec<DMatrix<f64>>,
    enters: Vec<bool>,
}

fn linearise(model: &dyn Model, params: &[f64], speed: f64) -> Result<Linearisation, LinearError> {
    let info = model.info();
    let n = info.n();
    let j = crate::core::jacobian(model, params, speed)?;
    let mut p = params.to_vec();
    p[crate::core::speed_index(model)?] = speed;
    let mut a = vec![0.0; n * n];
    model.mass_matrix(&p, &mut a);
    let lu = DMatrix::from_column_slice(n, n, &a).lu();
    let (da, db) = param_derivatives(model, &p)?;
    let n2 = n * n;
    let mut dj = Vec::with_capacity(info.np());
    let mut enters = Vec::with_capacity(info.np());
    for k in 0..info.np() {
        let (dak, dbk) = (&da[k * n2..(k + 1) * n2], &db[k * n2..(k + 1) * n2]);
        enters.push(dak.iter().chain(dbk).any(|&v| v != 0.0));
        let rhs =
            DMatrix::from_column_slice(n, n, dbk) + DMatrix::from_column_slice(n, n, dak) * &j;
        let x = lu
            .solve(&rhs)
            .ok_or(LinearError::Core(CoreError::NonFinite {
                what: "mass matrix solve",
                entry: format!("d J/d{}", info.params[k].name),
                value: f64::NAN,
                speed,
            }))?;
        dj.push(-x);
    }
    Ok(Linearisation { j, dj, enters })
}

/// `dλ/dp_k` of the simple eigenvalue `lambda` of `lin.j`, for every `k`: the right and left
/// eigenvectors are the right and left singular vectors of the smallest singular value of
/// `J − λI`, and `dλ/dp = wᴴ (∂J/∂p) v / (wᴴ v)`.
fn eigen_derivatives(lin: &Linearisation, lambda: Complex<f64>) -> Vec<Complex<f64>> {
    let n = lin.j.nrows();
    let m = DMatrix::from_fn(n, n, |r, c| {
        Complex::new(lin.j[(r, c)], 0.0)
            - if r == c {
                lambda
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let svd = m.svd(true, true);
    let (u, v_t) = (
        svd.u.expect("left singular vectors asked for"),
        svd.v_t.expect("right singular vectors asked for"),
    );
    let imin = svd.singular_values.imin();
    let w = u.column(imin).into_owned();
    let v = v_t.row(imin).adjoint();
    let wv = w.dotc(&v);
    lin.dj
        .iter()
        .map(|djk| {
            let djv = djk.map(|x| Complex::new(x, 0.0)) * &v;
            w.dotc(&djv) / wv
        })
        .collect()
}

/// The derivative of every eigenvalue of the linearisation at `speed` with respect to every
/// parameter (the speed included), in the order of [`crate::core::eigen`] (descending real
/// part; a complex pair as `m + jn`, `m − jn`). Requires the model's
/// [`Model::param_derivatives`]; for a simple eigenvalue (a repeated one has no derivative).
pub fn eigenvalue_sensitivities(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
) -> Result<Vec<EigenvalueSensitivity>, LinearError> {
    let lin = linearise(model, params, speed)?;
    let modes = modal_analysis(model, params, speed)?;
    let eig = eigen(&lin.j)?;
    Ok(eig
        .values
        .iter()
        .map(|&l| {
            let upper = Complex::new(l.re, l.im.abs());
            let label = modes
                .modes
                .iter()
                .min_by(|a, b| {
                    let da = (Complex::new(a.summary.re, a.summary.im) - upper).norm();
                    let db = (Complex::new(b.summary.re, b.summary.im) - upper).norm();
                    da.total_cmp(&db)
                })
                .map(|m| m.summary.label.to_string())
                .unwrap_or_default();
            EigenvalueSensitivity {
                eigenvalue: [l.re, l.im],
                label,
                derivatives: eigen_derivatives(&lin, l)
                    .into_iter()
                    .map(|d| [d.re, d.im])
                    .collect(),
            }
        })
        .collect())
}

/// The sensitivity of the critical speed of `crossing` (found for `model` at `params`, e.g. by
/// [`super::critical_speeds`]) to every parameter, in [`ctc_runtime::ModelInfo::params`] order:
/// `dV_c/dp = −(∂ Re λ/∂p) / (∂ Re λ/∂V)` of the crossing eigenvalue (the one of `J(V_c)` nearest
/// `crossing.eigenvalue`), and the elasticity `(p / V_c) · dV_c/dp`. The speed parameter, the
/// parameters that do not enter the linearisation, and every parameter at a tangential
/// crossing get `None` with the reason.
pub fn critical_sensitivities(
    model: &dyn Model,
    params: &[f64],
    crossing: &Crossing,
) -> Result<Vec<ParamSensitivity>, LinearError> {
    let info = model.info();
    let speed_index = crate::core::speed_index(model)?;
    let vc = crossing.speed;
    let lin = linearise(model, params, vc)?;
    let eig = eigen(&lin.j)?;
    let target = Complex::new(crossing.eigenvalue[0], crossing.eigenvalue[1]);
    let lambda = eig
        .values
        .iter()
        .copied()
        .min_by(|a, b| (a - target).norm().total_cmp(&(b - target).norm()))
        .ok_or(LinearError::Core(CoreError::NoStates { model: info.name }))?;
    let d = eigen_derivatives(&lin, lambda);
    let dv = d[speed_index].re;
    // ∂ Re λ/∂V relative to its scale |λ'|: below this the crossing is tangential.
    let scale = d.iter().fold(0.0f64, |s, x| s.max(x.re.abs()));
    let tangent = !dv.is_finite() || dv.abs() <= 1e-12 * scale;
    Ok(info
        .params
        .iter()
        .enumerate()
        .map(|(k, pi)| {
            let value = if k == speed_index { vc } else { params[k] };
            let reason = if k == speed_index {
                Some(REASON_SPEED)
            } else if !lin.enters[k] {
                Some(REASON_ABSENT)
            } else if tangent {
                Some(REASON_TANGENT)
            } else {
                None
            };
            let dvcrit_dp = reason.is_none().then(|| -d[k].re / dv);
            ParamSensitivity {
                name: pi.name.to_owned(),
                value,
                dvcrit_dp,
                // `+ 0.0`: a parameter that is 0 has elasticity 0, not −0.
                elasticity: dvcrit_dp.map(|s| s * value / vc + 0.0),
                reason: reason.map(str::to_owned),
            }
        })
        .collect())
}
