//! Frequency response of a model linearised at `x = 0, u = 0`: `δẋ = J δx + G δu`,
//! `δy = C δx + D δu` with `J = ∂f/∂x`, `G = ∂f/∂u` and `C`, `D` the output Jacobians (the total
//! derivatives of the outputs through `ẋ = f`, [`ctc_runtime::Model::output_jacobian`]), and the
//! transfer function of input `k` to output `i`
//!
//! `H(jω) = C_i (jωI − J)⁻¹ G_k + D_ik`,
//!
//! as Bode magnitude (absolute and in dB, `20 log₁₀ |H|`) and phase (degrees, unwrapped along
//! the frequency axis so that no step exceeds 180°), the static gain `H(0) = −C_i J⁻¹ G_k + D_ik`
//! (none when `J` has a neutral eigenvalue, `|λ| ≤ DEFAULT_NEUTRAL_TOL · ‖J‖∞`: then `J` is
//! singular and the gain infinite or undefined), and the rearward amplification
//! `RA(f) = |H_ay2(j2πf) / H_ay1(j2πf)|` of a car–trailer combination, the frequency-domain
//! measure of ISO 14791, with its peak over the frequencies.

use ctc_runtime::Model;
use ctc_runtime::nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::{DEFAULT_NEUTRAL_TOL, LinearError};
use crate::core::{CoreError, eigenvalues, jacobian};

/// The output names that carry the rearward-amplification role: the towing vehicle's lateral
/// acceleration and the (last) trailer's, both at their centres of gravity.
pub const RA_OUTPUTS: (&str, &str) = ("ay1", "ay2");

/// Why a frequency response cannot be computed (besides the linearisation's own errors).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FrequencyError {
    /// The linearisation failed (parameters, equilibrium, non-finite Jacobian).
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// The model does not provide the output Jacobians (a hand-written model).
    #[error(
        "model `{model}` does not provide output Jacobians (Model::output_jacobian), which the frequency response needs; use a generated model or a .ctc file"
    )]
    NoOutputJacobian {
        /// The model's name.
        model: &'static str,
    },
    /// An output or input Jacobian entry at the equilibrium is NaN or infinite.
    #[error("non-finite {what} entry at speed {speed} (a singular mass matrix?)")]
    NonFinite {
        /// `"output Jacobian"`, `"input Jacobian"` or `"output input Jacobian"`.
        what: &'static str,
        /// The speed.
        speed: f64,
    },
}

impl From<CoreError> for FrequencyError {
    fn from(e: CoreError) -> Self {
        FrequencyError::Linear(e.into())
    }
}

/// The linearisation `δẋ = J δx + G δu`, `δy = C δx + D δu` at `x = 0, u = 0`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// `J = ∂f/∂x`, `n × n`.
    pub j: DMatrix<f64>,
    /// `G = ∂f/∂u`, `n × nu`.
    pub g: DMatrix<f64>,
    /// `C = dy/dx`, `ny × n`.
    pub c: DMatrix<f64>,
    /// `D = dy/du`, `ny × nu`.
    pub d: DMatrix<f64>,
}

/// The linearisation of `model` at `params` with the speed set to `speed` (the Jacobian
/// checked as [`crate::core::jacobian`] checks it: equilibrium, finite entries).
pub fn state_space(
    model: &dyn Model,
    params: &[f64],
    speed: f64,
) -> Result<StateSpace, FrequencyError> {
    let j = jacobian(model, params, speed).map_err(LinearError::from)?;
    let info = model.info();
    let (n, nu, ny) = (info.n(), info.nu(), info.ny());
    let mut p = params.to_vec();
    if let Some(k) = info.speed_index() {
        p[k] = speed;
    }
    let (x, u) = (vec![0.0; n], vec![0.0; nu]);
    let mut g = vec![0.0; n * nu];
    model.input_jacobian(&x, &u, &p, &mut g);
    let (mut c, mut d) = (vec![0.0; ny * n], vec![0.0; ny * nu]);
    if !model.output_jacobian(&x, &u, &p, &mut c)
        || !model.output_input_jacobian(&x, &u, &p, &mut d)
    {
        return Err(FrequencyError::NoOutputJacobian { model: info.name });
    }
    for (what, m) in [
        ("input Jacobian", &g),
        ("output Jacobian", &c),
        ("output input Jacobian", &d),
    ] {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(FrequencyError::NonFinite { what, speed });
        }
    }
    Ok(StateSpace {
        j,
        g: DMatrix::from_column_slice(n, nu, &g),
        c: DMatrix::from_column_slice(ny, n, &c),
        d: DMatrix::from_column_slice(ny, nu, &d),
    })
}

impl StateSpace {
    /// `H(jω)` of input `k` to output `i`: `C_i (jωI − J)⁻¹ G_k + D_ik` (LU with partial
    /// pivoting); `None` when `jωI − J` is singular (an eigenvalue at `jω`).
    pub fn transfer(&self, i: usize, k: usize, omega: f64) -> Option<Complex<f64>> {
        let n = self.j.nrows();
        let m = DMatrix::from_fn(n, n, |r, c| {
            let diag = if r == c {
                Complex::new(0.0, omega)
            } else {
                Complex::new(0.0, 0.0)
            };
            diag - Complex::new(self.j[(r, c)], 0.0)
        });
        let rhs = DVector::from_fn(n, |r, _| Complex::new(self.g[(r, k)], 0.0));
        let z = m.lu().solve(&rhs)?;
        let h = (0..n).fold(Complex::new(self.d[(i, k)], 0.0), |acc, r| {
            acc + z[r] * self.c[(i, r)]
        });
        h.re.is_finite().then_some(h).filter(|h| h.im.is_finite())
    }

    /// Whether `J` has a neutral eigenvalue (`|λ| ≤ DEFAULT_NEUTRAL_TOL · ‖J‖∞`), so that
    /// `H(0)` is not defined.
    pub fn has_neutral_mode(&self) -> Result<bool, CoreError> {
        let norm = (0..self.j.nrows())
            .map(|r| self.j.row(r).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        Ok(eigenvalues(&self.j)?
            .iter()
            .any(|l| l.norm() <= DEFAULT_NEUTRAL_TOL * norm))
    }

    /// Whether every eigenvalue of `J` has a negative real part (then `H(0)` is the gain of a
    /// steady state that a constant input reaches).
    pub fn is_stable(&self) -> Result<bool, CoreError> {
        Ok(eigenvalues(&self.j)?.iter().all(|l| l.re < 0.0))
    }
}

/// What the static gain of one speed is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StaticGainStatus {
    /// `H(0)` exists and the linearisation is stable: the gain of the steady state.
    Steady,
    /// `H(0)` exists but the linearisation is unstable: no steady state is reached.
    Unstable,
    /// `J` has a neutral eigenvalue (e.g. a heading or lateral position state): `J` is
    /// singular and `H(0)` infinite or undefined.
    NeutralMode,
}

/// The Bode data of one input/output pair at one speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodePoint {
    /// The speed [model units, m/s for the shipped models].
    pub speed: f64,
    /// `speed` in km/h.
    pub speed_kmh: f64,
    /// The frequencies [Hz].
    pub freqs_hz: Vec<f64>,
    /// `|H(j2πf)|` at each frequency (output unit per input unit).
    pub magnitude: Vec<f64>,
    /// `20 log₁₀ |H|` [dB].
    pub magnitude_db: Vec<f64>,
    /// `arg H` [deg], unwrapped along frequency (no step over 180°), starting in (−180, 180].
    pub phase_deg: Vec<f64>,
    /// `H(0) = −C J⁻¹ G + D`, or `None` with a neutral mode.
    pub static_gain: Option<f64>,
    /// Whether the static gain is a steady state, unstable, or undefined (neutral mode).
    pub static_gain_status: StaticGainStatus,
}

/// The rearward amplification at one speed: the peak of `|H_ay2 / H_ay1|` over the
/// frequencies and where it is.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RearwardAmplification {
    /// The speed.
    pub speed: f64,
    /// `speed` in km/h.
    pub speed_kmh: f64,
    /// `max_f RA(f)`.
    pub peak: f64,
    /// The frequency of the peak [Hz] (the first, if several are equal).
    pub peak_hz: f64,
    /// `RA(f)` at each frequency of the response.
    pub ratio: Vec<f64>,
}

/// `count ≥ 2` logarithmically spaced frequencies from `lo` to `hi` [Hz] inclusive
/// (`0 < lo < hi`, finite).
pub fn log_frequencies(lo: f64, hi: f64, count: usize) -> Result<Vec<f64>, LinearError> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0) {
        return Err(LinearError::InvalidRange {
            what: "frequency range".into(),
            reason: format!("frequencies {lo} .. {hi} must be finite and positive"),
        });
    }
    let exps = super::linspace(lo.log10(), hi.log10(), count, "frequency range")?;
    let mut f: Vec<f64> = exps.into_iter().map(|e| 10f64.powf(e)).collect();
    // The ends exactly as given.
    f[0] = lo;
    f[count - 1] = hi;
    Ok(f)
}

/// Degrees unwrapped along the sequence: each value moved by a multiple of 360° to within
/// 180° of the one before.
pub fn unwrap_deg(raw: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(raw.len());
    for &v in raw {
        let w = match out.last() {
            Some(&prev) => v + 360.0 * ((prev - v) / 360.0).round(),
            None => v,
        };
        out.push(w);
    }
    out
}

/// The transfer function of input `k` to output `i` at each frequency of `freqs_hz`; an error
/// names the frequency where `jωI − J` is singular.
pub fn response(
    ss: &StateSpace,
    i: usize,
    k: usize,
    freqs_hz: &[f64],
) -> Result<Vec<Complex<f64>>, LinearError> {
    freqs_hz
        .iter()
        .map(|&f| {
            ss.transfer(i, k, 2.0 * std::f64::consts::PI * f)
                .ok_or_else(|| LinearError::InvalidRange {
                    what: "frequency range".into(),
                    reason: format!("the linearisation has an undamped eigenvalue at {f} Hz"),
                })
        })
        .collect()
}

/// The Bode data of input `k` to output `i` of `ss` (the linearisation at `speed`).
pub fn bode(
    ss: &StateSpace,
    speed: f64,
    i: usize,
    k: usize,
    freqs_hz: &[f64],
) -> Result<BodePoint, FrequencyError> {
    let h = response(ss, i, k, freqs_hz)?;
    let magnitude: Vec<f64> = h.iter().map(|h| h.norm()).collect();
    let raw: Vec<f64> = h.iter().map(|h| h.arg().to_degrees()).collect();
    let (static_gain, static_gain_status) = if ss.has_neutral_mode()? {
        (None, StaticGainStatus::NeutralMode)
    } else {
        let gain = ss.transfer(i, k, 0.0).map(|h| h.re);
        let status = if ss.is_stable()? {
            StaticGainStatus::Steady
        } else {
            StaticGainStatus::Unstable
        };
        match gain {
            Some(g) => (Some(g), status),
            None => (None, StaticGainStatus::NeutralMode),
        }
    };
    Ok(BodePoint {
        speed,
        speed_kmh: crate::core::kmh(speed),
        freqs_hz: freqs_hz.to_vec(),
        magnitude_db: magnitude.iter().map(|m| 20.0 * m.log10()).collect(),
        magnitude,
        phase_deg: unwrap_deg(&raw),
        static_gain,
        static_gain_status,
    })
}

/// The rearward amplification of input `k` at `speed`: outputs `ay1` (index `i1`) and `ay2`
/// (`i2`) of `ss`.
pub fn rearward_amplification(
    ss: &StateSpace,
    speed: f64,
    (i1, i2): (usize, usize),
    k: usize,
    freqs_hz: &[f64],
) -> Result<RearwardAmplification, LinearError> {
    let h1 = response(ss, i1, k, freqs_hz)?;
    let h2 = response(ss, i2, k, freqs_hz)?;
    let ratio: Vec<f64> = h1
        .iter()
        .zip(&h2)
        .map(|(a, b)| b.norm() / a.norm())
        .collect();
    let (at, peak) = ratio
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, r)| r.is_finite())
        .fold((0, f64::NAN), |(bi, bv), (i, v)| {
            if bv.is_nan() || v > bv {
                (i, v)
            } else {
                (bi, bv)
            }
        });
    Ok(RearwardAmplification {
        speed,
        speed_kmh: crate::core::kmh(speed),
        peak,
        peak_hz: freqs_hz[at],
        ratio,
    })
}

/// The indices of the outputs `ay1` and `ay2` of `model`, if it has both.
pub fn ra_outputs(model: &dyn Model) -> Option<(usize, usize)> {
    let outs = model.info().outputs;
    let i1 = outs.iter().position(|o| *o == RA_OUTPUTS.0)?;
    let i2 = outs.iter().position(|o| *o == RA_OUTPUTS.1)?;
    Some((i1, i2))
}
