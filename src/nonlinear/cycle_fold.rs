//! The safe speed of a Hopf point: the lowest speed at which a periodic orbit of its branch
//! exists — the fold of cycles of a subcritical branch, located where the speed component of
//! the branch's tangent changes sign and refined there by Brent's method on that component —
//! with the amplitude of the unstable cycles at speeds inside the band between it and the Hopf
//! speed.

use ctc_runtime::Model;
use serde::Serialize;

use super::continuation::{ContinuationSettings, Cycles, continue_from_hopf, corrector, describe};
use super::error::{NonlinearError, Result};
use super::hopf::HopfPoint;
use super::linalg::{dot, norm};
use super::model::{speed_index, state_index};
use super::shooting::PeriodicOrbit;
use crate::linear::brent;

/// What bounds the safe speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SafeBound {
    /// A fold of cycles below the Hopf speed (subcritical branch turning back): `speed` is it.
    Fold,
    /// No orbit below the Hopf speed on the branch: `speed` is the Hopf speed.
    Hopf,
    /// The branch was still descending in speed where the continuation stopped: `speed` is
    /// the lowest speed reached, an upper bound of the safe speed.
    NotReached,
}

/// The safe speed of one parameter value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SafeSpeed {
    /// The parameter's value.
    pub value: f64,
    /// The lowest speed at which an orbit of the branch exists (see `bound`).
    pub speed: f64,
    /// The Hopf speed.
    pub hopf_speed: f64,
    /// `"fold"`, `"hopf"` or `"not_reached"`.
    pub bound: SafeBound,
    /// The amplitude of the branch's amplitude state (the articulation angle) at `speed`.
    pub amplitude: f64,
    /// `[speed, amplitude]` of the unstable cycles at a quarter, half and three quarters of the
    /// band between `speed` and the Hopf speed (linear interpolation along the branch between
    /// the Hopf point and `speed`); empty unless `bound` is `"fold"` or `"not_reached"`.
    pub band: Vec<[f64; 2]>,
    /// Whether a branch that starts upwards (supercritical) later turns back below its highest
    /// speed within the continuation's limits (a fold into larger unstable cycles).
    pub turns_back_above: bool,
    /// Why the continuation stopped.
    pub stop: String,
    /// The branch's orbit of lowest speed (next to the fold, or the last one reached), for
    /// checks by simulation; `None` for `"hopf"`.
    #[serde(skip)]
    pub orbit: Option<PeriodicOrbit>,
}

/// The safe speed of the Hopf point `hopf` of `model` at parameters `p` (parameter value
/// `value`, for the report): the branch continued by [`continue_from_hopf`] with `settings`;
/// its lowest speed, where it is interior to the branch, refined by [`refine_fold`].
///
/// # Errors
/// Those of the continuation's first orbit. A failed refinement falls back to the parabola
/// through the three orbits around the fold ([`Cycles::folds`]), else to the lowest orbit.
pub fn safe_speed(
    model: &dyn Model,
    p: &[f64],
    value: f64,
    hopf: &HopfPoint,
    settings: &ContinuationSettings,
) -> Result<SafeSpeed> {
    let cyc = continue_from_hopf(model, p, hopf, settings)?;
    let b = &cyc.branch;
    let k = (0..b.len())
        .min_by(|&i, &j| b[i].speed.total_cmp(&b[j].speed))
        .unwrap_or(0);
    let v_h = hopf.speed;
    let high = b.iter().map(|x| x.speed).fold(v_h, f64::max);
    let turns_back_above = b.last().is_some_and(|x| x.speed < high - 1e-9 * high.abs())
        && b.first().is_some_and(|x| x.speed >= v_h);
    let (speed, amplitude, bound) = if b.is_empty() || b[k].speed >= v_h {
        (v_h, 0.0, SafeBound::Hopf)
    } else if k + 1 < b.len() {
        let (v, a) = refine_fold(model, p, &cyc, k, settings).unwrap_or_else(|_| {
            if cyc.fold_indices().contains(&k) {
                cyc.parabola_fold(k)
            } else {
                (b[k].speed, b[k].amplitude)
            }
        });
        (v, a, SafeBound::Fold)
    } else {
        (b[k].speed, b[k].amplitude, SafeBound::NotReached)
    };
    let band = if bound == SafeBound::Hopf {
        Vec::new()
    } else {
        [0.25, 0.5, 0.75]
            .iter()
            .filter_map(|f| {
                let v = speed + f * (v_h - speed);
                interpolate_amplitude(&cyc, k, v).map(|a| [v, a])
            })
            .collect()
    };
    Ok(SafeSpeed {
        value,
        speed,
        hopf_speed: v_h,
        bound,
        amplitude,
        band,
        turns_back_above,
        stop: cyc.stop.clone(),
        orbit: (bound != SafeBound::Hopf)
            .then(|| cyc.orbits.get(k).cloned())
            .flatten(),
    })
}

/// The amplitude at speed `v` on the branch's part from the Hopf point (amplitude 0) to orbit
/// `k`, by linear interpolation between the neighbouring orbits whose speeds bracket `v`.
fn interpolate_amplitude(cyc: &Cycles, k: usize, v: f64) -> Option<f64> {
    let mut pts = vec![(cyc.hopf.speed, 0.0)];
    pts.extend(cyc.branch[..=k].iter().map(|b| (b.speed, b.amplitude)));
    pts.windows(2).find_map(|w| {
        let ((v0, a0), (v1, a1)) = (w[0], w[1]);
        let (lo, hi) = (v0.min(v1), v0.max(v1));
        (lo <= v && v <= hi && hi > lo).then(|| a0 + (a1 - a0) * (v - v0) / (v1 - v0))
    })
}

/// The fold of cycles next to orbit `k` of `cyc` (an interior extremum of speed along the
/// branch, with orbits on both sides: the orbit of lowest speed for the safe speed, any of
/// [`Cycles::fold_indices`] for `ctc cycles`): with `y = (x₀, T, v)`, the tangent `τ_a` at
/// orbit `k − 1` (oriented along the branch) and `g(s)` the speed component of the tangent at
/// the pseudo-arclength solution `⟨y − y_{k−1}, τ_a⟩ = s`, the fold is the zero of `g`
/// between `s = 0` and the projection of orbit `k + 1`, where `g` has opposite signs (`g < 0`
/// then `g > 0` at a minimum of speed, the reverse at a maximum), found by Brent's method to
/// `10⁻⁶` of that interval (the speed is stationary there, so its error is second order in
/// that). Returns the speed and the amplitude of the amplitude state at the fold.
///
/// # Errors
/// No sign change of `g` on the interval, or a corrector failure.
pub fn refine_fold(
    model: &dyn Model,
    p: &[f64],
    cyc: &Cycles,
    k: usize,
    settings: &ContinuationSettings,
) -> Result<(f64, f64)> {
    let kv = speed_index(model)?;
    let amp_idx = state_index(model, &cyc.amplitude_state)?;
    let y_of = |i: usize| -> Option<Vec<f64>> {
        let o = cyc.orbits.get(i)?;
        let mut y = o.x0.clone();
        y.push(o.period);
        y.push(o.speed?);
        Some(y)
    };
    let no_fold = NonlinearError::Singular {
        what: "the fold of cycles (no sign change of the tangent's speed component)",
    };
    let (Some(ya), Some(yk), Some(yb)) = (k.checked_sub(1).and_then(y_of), y_of(k), y_of(k + 1))
    else {
        return Err(no_fold);
    };
    let m = ya.len();
    let chord: Vec<f64> = (0..m).map(|i| yk[i] - ya[i]).collect();
    let cn = norm(&chord);
    let guess: Vec<f64> = chord.iter().map(|c| c / cn).collect();
    let (_, _, tau_a) = describe(model, p, kv, &ya, &guess, amp_idx, 0, settings)?;
    let s_end = dot(&(0..m).map(|i| yb[i] - ya[i]).collect::<Vec<_>>(), &tau_a);
    let solve_at = |s: f64| -> Result<(f64, f64, f64)> {
        let pred: Vec<f64> = (0..m).map(|i| ya[i] + s * tau_a[i]).collect();
        let (y, it) = corrector(model, p, kv, &ya, &tau_a, s, &pred, settings)?;
        let (pt, _, tau) = describe(model, p, kv, &y, &tau_a, amp_idx, it, settings)?;
        Ok((tau[m - 1], pt.speed, pt.amplitude))
    };
    let g0 = tau_a[m - 1];
    let g1 = solve_at(s_end)?.0;
    if !(g0 * g1 < 0.0 && s_end > 0.0) {
        return Err(no_fold);
    }
    let br = brent(
        |s| solve_at(s).map(|r| r.0),
        0.0,
        s_end,
        g0,
        g1,
        1e-6 * s_end,
        60,
    )?;
    let (_, v, a) = solve_at(br.root)?;
    Ok((v, a))
}

/// The folds of cycles of the branch `cyc` of `model` at parameters `p` (continued with
/// `settings`): each interior extremum of speed ([`Cycles::fold_indices`]) refined by
/// [`refine_fold`] — the same refinement as the safe speed's — falling back to the parabola of
/// [`Cycles::folds`] where the refinement fails. `(speed, amplitude)` per fold, in branch
/// order. A branch continued on a symmetry reduction ([`Cycles::reduced`] not empty) is refined
/// on the same reduction ([`super::Reduced`], the dropped coordinate removed from the orbits'
/// initial points); should the reduction not be found again, every fold is the parabola's.
pub fn refined_folds(
    model: &dyn Model,
    p: &[f64],
    cyc: &Cycles,
    settings: &ContinuationSettings,
) -> Vec<(f64, f64)> {
    let ks = cyc.fold_indices();
    if ks.is_empty() {
        return Vec::new();
    }
    let refine = |m: &dyn Model, c: &Cycles, k: usize| {
        refine_fold(m, p, c, k, settings).unwrap_or_else(|_| cyc.parabola_fold(k))
    };
    if cyc.reduced.is_empty() {
        return ks.into_iter().map(|k| refine(model, cyc, k)).collect();
    }
    match super::reduce::symmetry_at(model, p, cyc.hopf.speed) {
        Ok(Some(r)) => {
            let mut rc = cyc.clone();
            for o in &mut rc.orbits {
                o.x0.remove(r.dropped());
            }
            ks.into_iter().map(|k| refine(&r, &rc, k)).collect()
        }
        _ => ks.into_iter().map(|k| cyc.parabola_fold(k)).collect(),
    }
}
