//! The Hopf point of straight running continued in (parameter, speed): at each value of one
//! parameter the critical speed, frequency, first Lyapunov coefficient and criticality (the
//! Hopf search of [`super::find_hopf`], reused), Bautin points (`l₁ = 0`) refined by Brent's
//! method on `l₁` along the curve, folds of the curve in the parameter, and the safe speed (the
//! fold of cycles, [`super::cycle_fold`]) of each value.

use ctc_runtime::Model;
use rayon::prelude::*;
use serde::Serialize;

use super::continuation::ContinuationSettings;
use super::cycle_fold::{SafeBound, SafeSpeed, safe_speed};
use super::error::{NonlinearError, Result};
use super::hopf::{HopfKind, HopfPoint, HopfSettings, crossing_settings, find_hopf};
use crate::linear::{CrossingKind, brent, critical_speeds};

/// Settings of [`hopf_curve`].
#[derive(Clone, Debug, PartialEq)]
pub struct HopfCurveSettings {
    /// The Hopf search at each value (speed range, grid, finite-difference step).
    pub hopf: HopfSettings,
    /// The continuation of each value's branch of cycles for its safe speed; `None`: no safe
    /// speeds (and no `l₂` criterion at the Bautin points).
    pub cycles: Option<ContinuationSettings>,
}

impl Default for HopfCurveSettings {
    /// The default Hopf search and continuation.
    fn default() -> Self {
        HopfCurveSettings {
            hopf: HopfSettings::default(),
            cycles: Some(ContinuationSettings::default()),
        }
    }
}

/// What the equilibrium does at its first loss of stability at one parameter value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CurveKind {
    /// A Hopf point with `l₁ > 0`.
    Subcritical,
    /// A Hopf point with `l₁ < 0`.
    Supercritical,
    /// A Hopf point with `l₁ = 0` within its error.
    Degenerate,
    /// The first crossing is a real eigenvalue through zero: no Hopf point.
    Divergent,
    /// No loss of stability in the speed range (or unstable throughout).
    None,
}

/// One point of the Hopf curve: the first loss of stability at parameter value `value`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurvePoint {
    /// The parameter's value.
    pub value: f64,
    /// The critical speed (the first destabilising crossing), `None` without one.
    pub speed: Option<f64>,
    /// `ω / 2π` of the crossing pair [Hz] (`None` unless a Hopf point).
    pub frequency_hz: Option<f64>,
    /// `l₁` (Kuznetsov's normalisation, as `ctc cycles`), `None` unless a Hopf point.
    pub first_lyapunov_coefficient: Option<f64>,
    /// Sub-, supercritical, degenerate, divergent, or none.
    #[serde(rename = "type")]
    pub kind: CurveKind,
    /// The estimated error of `l₁`.
    pub l1_error: Option<f64>,
    /// How many times a complex pair crosses the imaginary axis in the speed range (either
    /// direction): a change by 2 between neighbours is a fold of the Hopf curve.
    pub hopf_crossings: usize,
    /// The full Hopf point (normal-form data) where there is one.
    #[serde(skip)]
    pub hopf: Option<HopfPoint>,
}

/// A Bautin (generalised Hopf) point: `l₁ = 0` along the Hopf curve.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BautinPoint {
    /// The parameter's value where `l₁` vanishes (Brent on `l₁`).
    pub value: f64,
    /// The critical speed there.
    pub speed: f64,
    /// The frequency there [Hz].
    pub frequency_hz: f64,
    /// The sign of the second Lyapunov coefficient by the equivalent criterion below, `None`
    /// when undecided.
    pub l2_sign: Option<i8>,
    /// How `l2_sign` was decided: which neighbour's branch of cycles folds.
    pub criterion: String,
}

/// A fold of the Hopf curve in the parameter: two Hopf points (a loss and a regain of
/// stability) merge and disappear as the parameter passes `value`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurveFold {
    /// The parameter's value of the fold (bisection on the number of crossings).
    pub value: f64,
    /// The speed where the two crossings merge (their midpoint on the side where both exist).
    pub speed: f64,
    /// The number of Hopf crossings just below and just above `value`.
    pub crossings: [usize; 2],
}

/// The Hopf curve over a parameter, with Bautin points, folds and safe speeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HopfCurve {
    /// The parameter's name.
    pub param: String,
    /// One point per value, in the order given.
    pub points: Vec<CurvePoint>,
    /// The Bautin points between neighbours whose `l₁` have opposite signs.
    pub bautin: Vec<BautinPoint>,
    /// The folds of the curve between neighbours whose crossing counts differ.
    pub folds: Vec<CurveFold>,
    /// The safe speed of every value with a Hopf point (empty without `cycles` settings).
    pub safe_speed: Vec<SafeSpeed>,
}

/// The Hopf curve of `model` at parameters `p` over the values `values` of parameter
/// `param` (an index into `p`).
///
/// At each value the critical-speed solver brackets every crossing of the stability margin on
/// the Hopf search's grid and refines it by Brent's method ([`find_hopf`]'s own search, so each
/// point equals `ctc critical --set NAME=VALUE`'s first crossing and `ctc cycles`' `l₁`). The
/// curve is parametrised by the parameter: a fold of it (`d value / d speed = 0`) shows as a
/// change by two in the number of Hopf crossings between neighbours, located by bisection on
/// the value. Between neighbours with Hopf points of opposite criticality, `l₁(value)` is
/// refined to zero by Brent's method (`10⁻¹⁰` relative in the value): a Bautin point. Its
/// second Lyapunov coefficient's sign follows from the cycle branches on either side (the
/// generalised Hopf normal form `ṙ = r(β₁ + β₂ r² + l₂ r⁴)`): with `l₂ < 0` the branch on the
/// subcritical side folds back into larger stable cycles, with `l₂ > 0` the branch on the
/// supercritical side folds back into larger unstable ones.
///
/// The values are processed in parallel (rayon); the first error in value order is returned.
///
/// # Errors
/// Bad parameters at a value, an unknown index, no values; failures of the Hopf analysis other
/// than "no Hopf point" (which is a point of kind `divergent` or `none`).
pub fn hopf_curve(
    model: &dyn Model,
    p: &[f64],
    param: usize,
    values: &[f64],
    settings: &HopfCurveSettings,
) -> Result<HopfCurve> {
    let info = model.info();
    let name = info.params.get(param).ok_or(NonlinearError::Core(
        crate::core::CoreError::InvalidSetting {
            name: "parameter index",
            value: param as f64,
            reason: "is not a parameter of the model",
        },
    ))?;
    let points: Vec<CurvePoint> = values
        .par_iter()
        .map(|&v| curve_point(model, &at(p, param, v), v, &settings.hopf))
        .collect::<Result<_>>()?;
    let safe: Vec<Option<SafeSpeed>> = match &settings.cycles {
        Some(cs) => points
            .par_iter()
            .map(|pt| match &pt.hopf {
                Some(h) => safe_speed(model, &at(p, param, pt.value), pt.value, h, cs).map(Some),
                None => Ok(None),
            })
            .collect::<Result<_>>()?,
        None => vec![None; points.len()],
    };
    let mut bautin = Vec::new();
    let mut folds = Vec::new();
    for k in 1..points.len() {
        let (a, b) = (&points[k - 1], &points[k]);
        if let Some(bp) = bautin_between(model, p, param, a, b, settings)? {
            let (sa, sb) = (&safe[k - 1], &safe[k]);
            bautin.push(with_l2_criterion(bp, a, sa.as_ref(), sb.as_ref()));
        }
        if a.hopf_crossings.abs_diff(b.hopf_crossings) == 2
            && let Some(f) = fold_between(model, p, param, a, b, &settings.hopf)?
        {
            folds.push(f);
        }
    }
    Ok(HopfCurve {
        param: name.name.to_owned(),
        points,
        bautin,
        folds,
        safe_speed: safe.into_iter().flatten().collect(),
    })
}

/// `p` with entry `k` set to `v`.
fn at(p: &[f64], k: usize, v: f64) -> Vec<f64> {
    let mut q = p.to_vec();
    q[k] = v;
    q
}

/// Every crossing of the stability margins at parameters `pv`, by the Hopf search's
/// critical-speed settings.
fn crossings_at(
    model: &dyn Model,
    pv: &[f64],
    hopf: &HopfSettings,
) -> Result<crate::linear::CriticalSpeeds> {
    super::model::check_params(model, pv)?;
    critical_speeds(model, pv, &crossing_settings(hopf)).map_err(|e| match e {
        crate::linear::LinearError::Core(e) => NonlinearError::Core(e),
        e => NonlinearError::NoHopf {
            model: model.info().name,
            v_min: hopf.v_min,
            v_max: hopf.v_max,
            detail: e.to_string(),
        },
    })
}

/// The curve point at parameters `pv` (parameter value `value`).
fn curve_point(
    model: &dyn Model,
    pv: &[f64],
    value: f64,
    hopf: &HopfSettings,
) -> Result<CurvePoint> {
    let crit = crossings_at(model, pv, hopf)?;
    let hopf_crossings = crit.oscillatory.len();
    let mut point = CurvePoint {
        value,
        speed: None,
        frequency_hz: None,
        first_lyapunov_coefficient: None,
        kind: CurveKind::None,
        l1_error: None,
        hopf_crossings,
        hopf: None,
    };
    let Some(first) = crit.first() else {
        return Ok(point);
    };
    point.speed = Some(first.speed);
    if first.kind == CrossingKind::Divergent {
        point.kind = CurveKind::Divergent;
        return Ok(point);
    }
    let h = find_hopf(model, pv, hopf)?;
    point.speed = Some(h.speed);
    point.frequency_hz = Some(h.frequency_hz);
    point.first_lyapunov_coefficient = Some(h.first_lyapunov_coefficient);
    point.l1_error = Some(h.l1_error);
    point.kind = match h.kind {
        HopfKind::Subcritical => CurveKind::Subcritical,
        HopfKind::Supercritical => CurveKind::Supercritical,
        HopfKind::Degenerate => CurveKind::Degenerate,
    };
    point.hopf = Some(h);
    Ok(point)
}

/// The Bautin point between neighbours `a` and `b`, if both are Hopf points of the same
/// crossing (equal crossing counts) and `l₁` changes sign: Brent on `l₁(value)`.
fn bautin_between(
    model: &dyn Model,
    p: &[f64],
    param: usize,
    a: &CurvePoint,
    b: &CurvePoint,
    settings: &HopfCurveSettings,
) -> Result<Option<BautinPoint>> {
    let (Some(la), Some(lb)) = (a.first_lyapunov_coefficient, b.first_lyapunov_coefficient) else {
        return Ok(None);
    };
    if a.hopf_crossings != b.hopf_crossings || la.signum() == lb.signum() {
        return Ok(None);
    }
    let l1 = |v: f64| -> Result<f64> {
        Ok(find_hopf(model, &at(p, param, v), &settings.hopf)?.first_lyapunov_coefficient)
    };
    let xtol = 1e-10 * a.value.abs().max(b.value.abs()).max(1e-300);
    let br = brent(l1, a.value, b.value, la, lb, xtol, 100)?;
    let h = find_hopf(model, &at(p, param, br.root), &settings.hopf)?;
    Ok(Some(BautinPoint {
        value: br.root,
        speed: h.speed,
        frequency_hz: h.frequency_hz,
        l2_sign: None,
        criterion: String::new(),
    }))
}

/// The sign of `l₂` at Bautin point `bp` from the safe speeds `sa`, `sb` of its neighbours
/// (`a` the lower one): the side whose branch folds back.
fn with_l2_criterion(
    mut bp: BautinPoint,
    a: &CurvePoint,
    sa: Option<&SafeSpeed>,
    sb: Option<&SafeSpeed>,
) -> BautinPoint {
    let a_sub = a.kind == CurveKind::Subcritical;
    let (sub, sup) = if a_sub { (sa, sb) } else { (sb, sa) };
    let folds = |s: Option<&SafeSpeed>| s.is_some_and(|s| s.bound == SafeBound::Fold);
    let turns_up = |s: Option<&SafeSpeed>| s.is_some_and(|s| s.turns_back_above);
    let (sign, why) = if sub.is_none() || sup.is_none() {
        (None, "undecided: no cycle branch on both sides".to_owned())
    } else if folds(sub) && !turns_up(sup) {
        (
            Some(-1),
            "the subcritical side's unstable cycles fold back into larger cycles (a fold of cycles below the Hopf speed); the supercritical side's do not turn back".to_owned(),
        )
    } else if turns_up(sup) && !folds(sub) {
        (
            Some(1),
            "the supercritical side's stable cycles fold back into larger unstable cycles; the subcritical side's do not fold".to_owned(),
        )
    } else {
        (
            None,
            "undecided: the branches of both neighbours fold (or neither does) within the continuation's limits".to_owned(),
        )
    };
    bp.l2_sign = sign;
    bp.criterion = why;
    bp
}

/// The fold of the curve between `a` and `b` (crossing counts differing by 2): bisection on
/// the value for the change of the count, 40 halvings at most or `10⁻¹⁰` relative. The
/// critical-speed solver sees two crossings only while they are at least about one sampling
/// step `Δv = (v_max − v_min)/grid` apart, so the bisection ends where the merging pair's gap
/// falls below that: the fold is reported only if the closest pair there is at most `2Δv`
/// apart (else the count changed for another reason, e.g. a pair turning real), and its value
/// is accurate to the parameter change that closes a gap of `Δv` (second order in `Δv` at a
/// quadratic fold).
fn fold_between(
    model: &dyn Model,
    p: &[f64],
    param: usize,
    a: &CurvePoint,
    b: &CurvePoint,
    hopf: &HopfSettings,
) -> Result<Option<CurveFold>> {
    let crossings = |v: f64| -> Result<Vec<f64>> {
        let crit = crossings_at(model, &at(p, param, v), hopf)?;
        Ok(crit.oscillatory.iter().map(|c| c.speed).collect())
    };
    let (mut lo, mut hi) = (a.value, b.value);
    let (n_lo, n_hi) = (a.hopf_crossings, b.hopf_crossings);
    let mut more = if n_lo > n_hi { lo } else { hi };
    for _ in 0..40 {
        if (hi - lo).abs() <= 1e-10 * lo.abs().max(hi.abs()).max(1e-300) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        let n = crossings(mid)?.len();
        if n == n_lo {
            lo = mid;
        } else {
            hi = mid;
        }
        if n == n_lo.max(n_hi) {
            more = mid;
        }
    }
    // The merging pair: the two adjacent crossings closest together where both exist.
    let speeds = crossings(more)?;
    let dv = (hopf.v_max - hopf.v_min) / hopf.grid.max(1) as f64;
    Ok(speeds
        .windows(2)
        .min_by(|x, y| (x[1] - x[0]).total_cmp(&(y[1] - y[0])))
        .filter(|w| w[1] - w[0] <= 2.0 * dv)
        .map(|w| CurveFold {
            value: 0.5 * (lo + hi),
            speed: 0.5 * (w[0] + w[1]),
            crossings: [n_lo, n_hi],
        }))
}
