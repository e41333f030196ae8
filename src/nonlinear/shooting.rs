//! Periodic orbits of the unforced model by single shooting: Newton's method on the periodicity
//! condition `φ(T, x₀) = x₀` with a phase condition, the monodromy matrix from the variational
//! equations integrated with the model's own Jacobian, and the orbit's amplitudes.

use crate::core::CoreError;
use ctc_runtime::Model;
use serde::{Deserialize, Serialize};

use super::error::{NonlinearError, Result};
use super::floquet::Floquet;
use super::flow::{Tolerances, sample_orbit, variational_flow};
use super::linalg::{dot, norm_inf, solve};
use super::model::{check_params, rhs0, speed_of};

/// Settings of the shooting method.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShootingSettings {
    /// Error control of the flow and variational equations (DOP853).
    pub tol: Tolerances,
    /// Newton stops when `‖Δx₀‖∞ ≤ newton_tol · ‖x₀‖∞` and `|ΔT| ≤ newton_tol · T`.
    pub newton_tol: f64,
    /// Maximum Newton iterations.
    pub max_iter: usize,
    /// Samples per period for the amplitudes (peaks refined by a parabola through the three
    /// samples around each extreme).
    pub samples: usize,
}

impl Default for ShootingSettings {
    /// `rtol = 10⁻¹⁰`, `atol = 10⁻¹³`, `newton_tol = 10⁻⁹`, 25 iterations, 400 samples.
    fn default() -> Self {
        ShootingSettings {
            tol: Tolerances::new(1e-10, 1e-13),
            newton_tol: 1e-9,
            max_iter: 25,
            samples: 400,
        }
    }
}

/// An initial guess of a periodic orbit: a point on it and its period.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrbitGuess {
    /// A point near the orbit.
    pub x0: Vec<f64>,
    /// The period guess [s].
    pub period: f64,
}

/// A periodic orbit `x(t + T) = x(t)` of the unforced model `ẋ = f(x, 0; p)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PeriodicOrbit {
    /// The speed parameter's value, if the model has one.
    pub speed: Option<f64>,
    /// A point on the orbit.
    pub x0: Vec<f64>,
    /// The period `T` [s].
    pub period: f64,
    /// The monodromy matrix `M = ∂φ(T, x₀)/∂x₀`, column-major `n × n`.
    pub monodromy: Vec<f64>,
    /// Its Floquet multipliers and the orbit's stability.
    pub floquet: Floquet,
    /// Half the peak-to-peak excursion of each state over the orbit, `(max xᵢ − min xᵢ)/2`
    /// (equal to `max |xᵢ|` for the symmetric orbits of an odd vector field).
    pub amplitude: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// `‖φ(T, x₀) − x₀‖∞` at the solution.
    pub residual: f64,
}

impl PeriodicOrbit {
    /// Whether the orbit is stable (all non-trivial Floquet multipliers inside the unit
    /// circle); `None` when that is undecided (see [`Floquet`]).
    pub fn stable(&self) -> Option<bool> {
        self.floquet.stable
    }
}

/// Finds a periodic orbit near `guess` by Newton's method on
///
/// ```text
/// G(x₀, T) = [ φ(T, x₀) − x₀ ;  ⟨x₀ − x̂, f(x̂)⟩ ] = 0,
/// ∂G = [ M − I   f(φ(T, x₀)) ;  f(x̂)ᵀ   0 ],
/// ```
///
/// where `x̂` is the guess's point (the phase condition puts `x₀` on the hyperplane through
/// `x̂` normal to the flow), `M = Φ(T)` comes from the variational equations
/// `Φ̇ = J(x) Φ, Φ(0) = I` with the model's Jacobian, and `∂φ/∂T = f(φ)`.
///
/// # Errors
/// Bad parameters or guess, an integration failure, a singular Newton matrix, no convergence
/// within `max_iter`, or a collapse onto the equilibrium ([`NonlinearError::TrivialOrbit`]).
pub fn periodic_orbit(
    model: &dyn Model,
    p: &[f64],
    guess: &OrbitGuess,
    settings: &ShootingSettings,
) -> Result<PeriodicOrbit> {
    check_params(model, p)?;
    let n = model.info().n();
    check_guess(n, &guess.x0, guess.period)?;
    let xhat = guess.x0.clone();
    let fhat = rhs0(model, &xhat, p);
    let size0 = norm_inf(&xhat);
    let mut x0 = guess.x0.clone();
    let mut period = guess.period;
    let mut residual = f64::INFINITY;
    for it in 1..=settings.max_iter {
        let vf = variational_flow(model, p, None, &x0, period, &settings.tol)
            .map_err(|(t, message)| NonlinearError::Integration { t, message })?;
        let fend = rhs0(model, &vf.x, p);
        let m = n + 1;
        let mut a = vec![0.0; m * m];
        for j in 0..n {
            for i in 0..n {
                a[i + j * m] = vf.phi[i + j * n] - if i == j { 1.0 } else { 0.0 };
            }
            a[n + j * m] = fhat[j];
        }
        for i in 0..n {
            a[i + n * m] = fend[i];
        }
        let mut rhs: Vec<f64> = (0..n).map(|i| x0[i] - vf.x[i]).collect();
        residual = norm_inf(&rhs);
        let dx: Vec<f64> = x0.iter().zip(&xhat).map(|(a, b)| a - b).collect();
        rhs.push(-dot(&dx, &fhat));
        let delta = solve(&a, m, &rhs, "the shooting Newton step")?;
        let mut step = 1.0;
        while period + step * delta[n] <= 0.0 {
            step *= 0.5;
        }
        for i in 0..n {
            x0[i] += step * delta[i];
        }
        period += step * delta[n];
        let size = norm_inf(&x0);
        if size <= 1e-6 * size0 {
            return Err(NonlinearError::TrivialOrbit { size });
        }
        let dxn = step * norm_inf(&delta[..n]);
        if step == 1.0
            && dxn <= settings.newton_tol * size
            && (step * delta[n]).abs() <= settings.newton_tol * period
        {
            return finish_orbit(model, p, &x0, period, it, settings);
        }
    }
    Err(NonlinearError::NoConvergence {
        iterations: settings.max_iter,
        residual,
    })
}

/// Checks a guess: right length, finite, positive finite period.
pub(crate) fn check_guess(n: usize, x0: &[f64], period: f64) -> Result<()> {
    if x0.len() != n || !x0.iter().all(|v| v.is_finite()) {
        return Err(NonlinearError::BadInitialState(format!(
            "an orbit guess needs {n} finite values, got {:?}",
            x0
        )));
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(NonlinearError::Core(CoreError::InvalidSetting {
            name: "period",
            value: period,
            reason: "an orbit's period must be positive",
        }));
    }
    Ok(())
}

/// The full description of a converged orbit: monodromy (re-integrated at the solution),
/// Floquet multipliers, residual and amplitudes.
pub(crate) fn finish_orbit(
    model: &dyn Model,
    p: &[f64],
    x0: &[f64],
    period: f64,
    iterations: usize,
    settings: &ShootingSettings,
) -> Result<PeriodicOrbit> {
    let n = model.info().n();
    let vf = variational_flow(model, p, None, x0, period, &settings.tol)
        .map_err(|(t, message)| NonlinearError::Integration { t, message })?;
    let residual = norm_inf(&vf.x.iter().zip(x0).map(|(a, b)| a - b).collect::<Vec<_>>());
    let floquet = Floquet::from_monodromy(&vf.phi, n)?;
    let samples = settings.samples.max(8);
    let pts = sample_orbit(model, p, x0, period, samples, &settings.tol)
        .map_err(|(t, message)| NonlinearError::Integration { t, message })?;
    Ok(PeriodicOrbit {
        speed: speed_of(model, p),
        x0: x0.to_vec(),
        period,
        monodromy: vf.phi,
        floquet,
        amplitude: amplitudes(&pts, n),
        iterations,
        residual,
    })
}

/// Half peak-to-peak amplitude of each state from `samples + 1` equally spaced samples over
/// one period (row-major, the last sample equal to the first): `(max − min)/2`, each extreme
/// refined by the vertex of the parabola through it and its two (periodically wrapped)
/// neighbours.
pub fn amplitudes(pts: &[f64], n: usize) -> Vec<f64> {
    let rows = pts.len() / n;
    if rows < 2 {
        return vec![0.0; n];
    }
    // Drop the closing sample (it repeats the first), so indices wrap periodically.
    let m = rows - 1;
    let at = |k: usize, i: usize| pts[(k % m) * n + i];
    (0..n)
        .map(|i| {
            let (mut kmax, mut kmin) = (0, 0);
            for k in 0..m {
                if at(k, i) > at(kmax, i) {
                    kmax = k;
                }
                if at(k, i) < at(kmin, i) {
                    kmin = k;
                }
            }
            let refine = |k: usize| {
                let (a, b, c) = (at(k + m - 1, i), at(k, i), at(k + 1, i));
                let curv = a - 2.0 * b + c;
                if curv != 0.0 {
                    b - (c - a) * (c - a) / (8.0 * curv)
                } else {
                    b
                }
            };
            0.5 * (refine(kmax) - refine(kmin))
        })
        .collect()
}
