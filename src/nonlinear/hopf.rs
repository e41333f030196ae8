//! Hopf points of the straight-running equilibrium `x = 0` in speed, and their first Lyapunov
//! coefficient, which decides whether the limit cycles born there are stable (supercritical)
//! or unstable (subcritical).

use crate::core::CoreError;
use ctc_runtime::Model;
use serde::{Deserialize, Serialize};

use super::error::{NonlinearError, Result};
use super::linalg::{C64, cdot, eigen, eigenvalues, norm, solve, solve_complex};
use super::model::{check_params, jacobian0, speed_index, with_speed};

/// Settings of the Hopf search and the normal-form computation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HopfSettings {
    /// Lowest speed searched.
    pub v_min: f64,
    /// Highest speed searched.
    pub v_max: f64,
    /// Number of equal intervals on which the critical-speed solver samples the stability
    /// margin to bracket the crossing (its `samples` is `grid + 1`).
    pub grid: usize,
    /// Step `h` of the central differences of the Jacobian along unit directions (in the
    /// states' SI units), see [`first_lyapunov`].
    pub fd_step: f64,
}

impl Default for HopfSettings {
    /// Speeds 1–100 (m/s for the car–trailer models) in 400 intervals, `fd_step = 10⁻²` (the
    /// step at which the ESTM models' `l₁` has the smallest error, see [`first_lyapunov`]).
    fn default() -> Self {
        HopfSettings {
            v_min: 1.0,
            v_max: 100.0,
            grid: 400,
            fd_step: 1e-2,
        }
    }
}

/// The criticality of a Hopf bifurcation, from the sign of the first Lyapunov coefficient
/// `l₁`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HopfKind {
    /// `l₁ > 0`: an unstable limit cycle coexists with the stable equilibrium *before* the
    /// bifurcation (below the critical speed); it bounds the equilibrium's region of
    /// attraction, and the loss of stability is hard.
    Subcritical,
    /// `l₁ < 0`: a stable limit cycle of amplitude `∝ √(v − v_H)` grows out of the equilibrium
    /// after the bifurcation; the loss of stability is soft.
    Supercritical,
    /// `l₁ = 0` within its numerical error (or the vector field has no cubic terms at the
    /// equilibrium): higher-order terms decide.
    Degenerate,
}

/// The first Lyapunov coefficient at a Hopf point and the objects it is built from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lyapunov {
    /// `l₁` in Kuznetsov's normalisation (see [`first_lyapunov`]).
    pub l1: f64,
    /// Estimated absolute error of `l₁` from the finite differences.
    pub error: f64,
    /// The size of the terms that cancel in `l₁`; `|l₁| ≪ scale` means near-degenerate.
    pub scale: f64,
    /// `ω`: the imaginary part of the critical eigenvalue `iω` [rad/s].
    pub omega: f64,
    /// The critical eigenvalue (real part ≈ 0).
    pub eigenvalue: [f64; 2],
    /// `q`: `A q = iω q`, `⟨q, q⟩ = 1`, phase chosen so that its largest entry is real.
    pub q: Vec<[f64; 2]>,
    /// `p`: `Aᵀ p = −iω p`, `⟨p, q⟩ = 1`.
    pub p: Vec<[f64; 2]>,
}

impl Lyapunov {
    /// The criticality implied by `l₁` and its error.
    pub fn kind(&self) -> HopfKind {
        if self.scale == 0.0 || self.l1.abs() <= (10.0 * self.error).max(1e-9 * self.scale) {
            HopfKind::Degenerate
        } else if self.l1 > 0.0 {
            HopfKind::Subcritical
        } else {
            HopfKind::Supercritical
        }
    }
}

/// A Hopf point of the equilibrium `x = 0` in the speed parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HopfPoint {
    /// The critical speed `v_H`.
    pub speed: f64,
    /// The frequency `ω / 2π` of the critical mode [Hz].
    pub frequency_hz: f64,
    /// The first Lyapunov coefficient `l₁`.
    pub first_lyapunov_coefficient: f64,
    /// Sub-, supercritical or degenerate.
    #[serde(rename = "type")]
    pub kind: HopfKind,
    /// Transversality `α'(v_H) = d Re λ / dv` (> 0: the pair crosses from left to right).
    pub dalpha_dv: f64,
    /// Estimated error of `l₁`.
    pub l1_error: f64,
    /// The normal-form data at `v_H`.
    #[serde(skip)]
    pub lyapunov: Option<Lyapunov>,
}

impl HopfPoint {
    /// `ω` [rad/s].
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency_hz
    }

    /// The normal form's prediction of the amplitude of state `i` on the limit cycle at speed
    /// `v` near `v_H`: with `ż = (α + iω) z + ω l₁ z|z|²` and `x = z q + z̄ q̄`,
    /// `|z|² = −α / (ω l₁)`, `α ≈ α'(v_H)(v − v_H)`, so the amplitude is `2|z||qᵢ|`. `None`
    /// where no cycle is predicted (wrong side of `v_H`, or `l₁ = 0`).
    pub fn predicted_amplitude(&self, i: usize, v: f64) -> Option<f64> {
        let ly = self.lyapunov.as_ref()?;
        let qi = ly.q.get(i)?;
        let z2 = -self.dalpha_dv * (v - self.speed) / (ly.omega * ly.l1);
        (z2 >= 0.0 && z2.is_finite()).then(|| 2.0 * z2.sqrt() * qi[0].hypot(qi[1]))
    }
}

/// `max Re λ` over the eigenvalues of `J = ∂f/∂x` at `x = 0, u = 0`, and that eigenvalue (the
/// one with non-negative imaginary part if it is one of a complex pair).
pub fn spectral_abscissa(model: &dyn Model, p: &[f64]) -> Result<C64> {
    let n = model.info().n();
    let j = jacobian0(model, &vec![0.0; n], p);
    let ev = eigenvalues(&j, n)?;
    ev.into_iter()
        .max_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)))
        .ok_or(NonlinearError::Core(CoreError::NoStates {
            model: model.info().name,
        }))
}

/// Finds the lowest speed in `[v_min, v_max]` where the equilibrium loses stability — found
/// once, by the critical-speed solver ([`crate::linear::critical_speeds`]: the margin sampled on
/// `grid` intervals, Brent refinement to `10⁻¹³` relative, jump rejection, neutral eigenvalues
/// ignored) — and, if the critical eigenvalue there is a complex pair `±iω`, computes its
/// first Lyapunov coefficient and transversality ([`hopf_at`]).
///
/// # Errors
/// [`NonlinearError::NoHopf`] if the equilibrium never loses stability in the range, or loses
/// it through a real eigenvalue (divergent instability); bad parameters; no speed parameter;
/// `x = 0` not an equilibrium.
pub fn find_hopf(model: &dyn Model, p: &[f64], settings: &HopfSettings) -> Result<HopfPoint> {
    check_params(model, p)?;
    check_equilibrium(model, p)?;
    speed_index(model)?;
    let (v_min, v_max) = (settings.v_min, settings.v_max);
    if !(v_min.is_finite() && v_max.is_finite() && v_min < v_max) {
        return Err(NonlinearError::Core(CoreError::InvalidSetting {
            name: "speed range",
            value: v_max,
            reason: "needs finite v_min < v_max",
        }));
    }
    let no_hopf = |detail: String| NonlinearError::NoHopf {
        model: model.info().name,
        v_min,
        v_max,
        detail,
    };
    // The crossing is found once, by the critical-speed solver (Brent, jump rejection, neutral
    // eigenvalues ignored); only the analysis of the Hopf point is this module's.
    let crit = crate::linear::critical_speeds(model, p, &crossing_settings(settings)).map_err(
        |e| match e {
            crate::linear::LinearError::Core(e) => NonlinearError::Core(e),
            e => no_hopf(e.to_string()),
        },
    )?;
    let c = crit.first().ok_or_else(|| {
        no_hopf(if crit.stable_at_max {
            "the equilibrium is stable throughout".into()
        } else {
            "the equilibrium is unstable throughout (or from some speed on without a crossing on the grid)".into()
        })
    })?;
    let v_h = c.speed;
    if c.kind == crate::linear::CrossingKind::Divergent {
        return Err(no_hopf(format!(
            "the equilibrium loses stability at {v_h} through a real eigenvalue (divergent instability), not a Hopf bifurcation"
        )));
    }
    // A neutral mode makes the Lyapunov solve and the shooting singular: a symmetry (cyclic
    // coordinate) is reduced away (`reduce.rs`), any other refused by name.
    if let Some(eigenvalue) = neutral_eigenvalue(model, p, v_h)? {
        if let Some(r) = super::reduce::symmetry_at(model, p, v_h)? {
            return r.hopf_at(p, v_h, settings);
        }
        return Err(NonlinearError::NeutralMode {
            model: model.info().name,
            speed: v_h,
            eigenvalue,
        });
    }
    hopf_at(model, p, v_h, settings)
}

/// The critical-speed solver's settings of the Hopf search: the range of `settings`, the margin
/// sampled on `grid` intervals, refined to `10⁻¹³` relative.
pub(crate) fn crossing_settings(settings: &HopfSettings) -> crate::linear::CriticalSettings {
    crate::linear::CriticalSettings {
        speed_min: settings.v_min,
        speed_max: settings.v_max,
        samples: settings.grid.max(1) + 1,
        rel_tol: 1e-13,
        ..crate::linear::CriticalSettings::default()
    }
}

/// The Hopf data at a given critical speed `v_h`: frequency, first Lyapunov coefficient,
/// criticality and transversality `α'(v_h)` (central difference of the real part of the
/// tracked critical eigenvalue, step `10⁻⁶ max(|v_h|, 1)`).
pub fn hopf_at(
    model: &dyn Model,
    p: &[f64],
    v_h: f64,
    settings: &HopfSettings,
) -> Result<HopfPoint> {
    let ph = with_speed(model, p, v_h)?;
    let ly = first_lyapunov(model, &ph, settings.fd_step)?;
    let lam = C64::new(ly.eigenvalue[0], ly.eigenvalue[1]);
    let h = 1e-6 * v_h.abs().max(1.0);
    let n = model.info().n();
    let tracked = |v: f64| -> Result<f64> {
        let pv = with_speed(model, p, v)?;
        let j = jacobian0(model, &vec![0.0; n], &pv);
        let ev = eigenvalues(&j, n)?;
        Ok(ev
            .into_iter()
            .min_by(|x, y| (x - lam).norm().total_cmp(&(y - lam).norm()))
            .map_or(f64::NAN, |z| z.re))
    };
    let dalpha_dv = (tracked(v_h + h)? - tracked(v_h - h)?) / (2.0 * h);
    Ok(HopfPoint {
        speed: v_h,
        frequency_hz: ly.omega / (2.0 * std::f64::consts::PI),
        first_lyapunov_coefficient: ly.l1,
        kind: ly.kind(),
        dalpha_dv,
        l1_error: ly.error,
        lyapunov: Some(ly),
    })
}

/// A real eigenvalue of `J(0)` at speed `v` within `10⁻⁹ max(1, max|λ|)` of 0 (a neutral mode:
/// a cyclic coordinate or a family of equilibria), if there is one.
pub(crate) fn neutral_eigenvalue(model: &dyn Model, p: &[f64], v: f64) -> Result<Option<f64>> {
    let pv = with_speed(model, p, v)?;
    let n = model.info().n();
    let ev = eigenvalues(&jacobian0(model, &vec![0.0; n], &pv), n)?;
    let scale = ev.iter().map(|z| z.norm()).fold(1.0, f64::max);
    Ok(ev
        .iter()
        .filter(|z| z.im == 0.0 || z.im.abs() <= 1e-9 * scale)
        .map(|z| z.re)
        .find(|re| re.abs() <= 1e-9 * scale))
}

/// Errors unless `x = 0` is an equilibrium at `p` ([`crate::core::check_equilibrium`]: the
/// linearisation's test, `‖f(0, 0)‖∞ ≤ 10⁻⁹ · max(1, ‖J‖∞)`).
pub(crate) fn check_equilibrium(model: &dyn Model, p: &[f64]) -> Result<()> {
    Ok(crate::core::check_equilibrium(model, p)?)
}

/// The first Lyapunov coefficient of the equilibrium `x = 0` at parameters `p` where the
/// Jacobian `A = J(0)` has a pair `±iω` (the pair with the largest real part is used).
///
/// Kuznetsov's formula (*Elements of Applied Bifurcation Theory*, 3rd ed., eq. 3.20), with
/// `f(x) = A x + ½ B(x, x) + ⅙ C(x, x, x) + O(|x|⁴)`, `A q = iω q`, `Aᵀ p = −iω p`,
/// `⟨q, q⟩ = ⟨p, q⟩ = 1` (`⟨p, q⟩ = p̄ᵀ q`):
///
/// ```text
/// l₁ = 1/(2ω) Re[ ⟨p, C(q, q, q̄)⟩ − 2 ⟨p, B(q, A⁻¹ B(q, q̄))⟩
///                 + ⟨p, B(q̄, (2iω I − A)⁻¹ B(q, q))⟩ ].
/// ```
///
/// In this normalisation the normal form `ż = (α + iω) z + c₁ z|z|²` (in the coordinate
/// `x = z q + z̄ q̄`) has `l₁ = Re c₁ / ω`; for the planar Hopf normal form
/// `ẋ = μx − ωy + (ax − by)(x² + y²)`, `ẏ = ωx + μy + (bx + ay)(x² + y²)` this gives
/// `l₁ = 2a/ω` (Guckenheimer–Holmes' coefficient is `a`).
///
/// The multilinear forms come from the model's exact Jacobian by central differences along
/// unit directions `û`, `v̂` with step `h = fd_step`:
/// `B(u, v) ≈ ‖v‖ (J(h v̂) − J(−h v̂)) u / 2h`,
/// `C(u, v, w) ≈ ‖v‖‖w‖ (J(h(v̂+ŵ)) − J(h(v̂−ŵ)) − J(h(ŵ−v̂)) + J(−h(v̂+ŵ))) u / 4h²`,
/// each Romberg-extrapolated over the steps `h, h/2, h/4` (truncation `O(h⁶)`, round-off
/// `O(ε‖J‖/h²)` for `C`). The returned value uses base step `fd_step/2`; its error estimate
/// is the larger difference from the values with base steps `fd_step` and `0.35 fd_step`
/// (one coarser, one finer: it covers both the truncation and the round-off, which one step
/// pair alone can hide by chance), rounded up to one significant digit. On the ESTM models at the default `fd_step = 10⁻²` the
/// estimate is ≈ 10⁻¹⁰–10⁻⁸ relative, and a rounding-level change of `q` moves `l₁` by at most
/// ≈ 2·10⁻⁹ relative. (Only `f64` evaluations of the model exist, so dual numbers cannot be
/// pushed through it.) The model must be `C³` near `x = 0`: for the
/// car–trailer models with asymmetric dampers this holds when rebound and compression share
/// their shape factors (then the roll moment `w(F(w φ̇) − F(−w φ̇))` is odd and analytic); the
/// shipped damper sets differ only in `D`, so it does.
pub fn first_lyapunov(model: &dyn Model, p: &[f64], fd_step: f64) -> Result<Lyapunov> {
    check_lyapunov_inputs(model, p, fd_step)?;
    let n = model.info().n();
    let a = jacobian0(model, &vec![0.0; n], p);
    let (vals, vecs) = eigen(&a, n)?;
    let k = (0..n)
        .filter(|&k| vals[k].im > 0.0)
        .max_by(|&i, &j| vals[i].re.total_cmp(&vals[j].re))
        .ok_or(NonlinearError::NoHopf {
            model: model.info().name,
            v_min: f64::NAN,
            v_max: f64::NAN,
            detail: "the Jacobian at the equilibrium has no complex eigenvalue pair".into(),
        })?;
    first_lyapunov_along(model, p, &vecs[k], fd_step)
}

/// [`first_lyapunov`] with a given critical eigenvector: `q` is any non-zero right eigenvector
/// of `A = J(0)` for an eigenvalue `λ = iω`, `ω > 0`, of any complex scale and phase (it is
/// normalised to `⟨q, q⟩ = 1` with its largest entry real and positive; `λ` is its Rayleigh
/// quotient). Two eigenvectors that agree up to a complex factor and rounding — as those of
/// two eigen solvers do — give the same `l₁` up to the round-off of the differences, which is
/// how the reproducibility of `l₁` is tested.
///
/// # Errors
/// Those of [`first_lyapunov`]; [`CoreError::InvalidSetting`] if `q` has the wrong length, is
/// zero or not finite, or is not an eigenvector of `A` for an eigenvalue with `Im λ > 0`
/// (`‖A q − λ q‖ > 10⁻⁸ ‖A‖∞ ‖q‖`).
pub fn first_lyapunov_along(
    model: &dyn Model,
    p: &[f64],
    q: &[C64],
    fd_step: f64,
) -> Result<Lyapunov> {
    check_lyapunov_inputs(model, p, fd_step)?;
    let n = model.info().n();
    let a = jacobian0(model, &vec![0.0; n], p);
    let qn = q.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
    let bad_q = |value: f64, reason: &'static str| {
        NonlinearError::Core(CoreError::InvalidSetting {
            name: "critical eigenvector q",
            value,
            reason,
        })
    };
    if q.len() != n || !(qn.is_finite() && qn > 0.0) {
        return Err(bad_q(qn, "needs one finite entry per state, not all zero"));
    }
    // Unit length, phase rotated so the largest entry is real and positive: the directions
    // Re q, Im q of the differences (hence their truncation error) do not depend on the
    // caller's phase, only on q up to rounding.
    let big = (0..n)
        .max_by(|&i, &j| q[i].norm().total_cmp(&q[j].norm()))
        .unwrap_or(0);
    let rot = q[big].conj() / (q[big].norm() * qn);
    let q: Vec<C64> = q.iter().map(|z| z * rot).collect();
    let aq: Vec<C64> = (0..n)
        .map(|i| (0..n).map(|k| q[k] * a[i + k * n]).sum())
        .collect();
    let lam = cdot(&q, &aq);
    let omega = lam.im;
    let a_inf = (0..n)
        .map(|i| (0..n).map(|k| a[i + k * n].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let resid = aq
        .iter()
        .zip(&q)
        .map(|(x, z)| (x - lam * z).norm_sqr())
        .sum::<f64>()
        .sqrt();
    if !(omega > 0.0 && resid <= 1e-8 * a_inf) {
        return Err(bad_q(
            resid,
            "is not an eigenvector of the Jacobian for an eigenvalue with Im λ > 0",
        ));
    }
    // p: left eigenvector, Aᵀ p = conj(λ) p, scaled so that ⟨p, q⟩ = 1.
    let at: Vec<f64> = (0..n * n).map(|idx| a[(idx / n) + (idx % n) * n]).collect();
    let (lvals, lvecs) = eigen(&at, n)?;
    let kl = (0..n)
        .min_by(|&i, &j| {
            (lvals[i] - lam.conj())
                .norm()
                .total_cmp(&(lvals[j] - lam.conj()).norm())
        })
        .unwrap_or(0);
    let mut pv = lvecs[kl].clone();
    let pq = cdot(&pv, &q);
    if pq.norm() == 0.0 {
        return Err(NonlinearError::Singular {
            what: "the normalisation ⟨p, q⟩ = 1",
        });
    }
    let scale_p = C64::new(1.0, 0.0) / pq.conj();
    for z in &mut pv {
        *z *= scale_p;
    }
    let ln = |h: f64| -> Result<(f64, f64)> { lyapunov_terms(model, p, &a, omega, &q, &pv, h) };
    let (l1, scale) = ln(0.5 * fd_step)?;
    let (l_coarse, _) = ln(fd_step)?;
    let (l_fine, _) = ln(0.35 * fd_step)?;
    let error = ceil_one_digit((l1 - l_coarse).abs().max((l1 - l_fine).abs()));
    let pack = |v: &[C64]| v.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>();
    Ok(Lyapunov {
        l1,
        error,
        scale,
        omega,
        eigenvalue: [lam.re, lam.im],
        q: pack(&q),
        p: pack(&pv),
    })
}

/// `x ≥ 0` rounded up to one significant digit (`4.7·10⁻¹¹ → 5·10⁻¹¹`): an error estimate is
/// itself a difference of round-off, whose further digits are noise.
fn ceil_one_digit(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let e = 10f64.powf(x.log10().floor());
    (x / e).ceil() * e
}

/// The checks before a first Lyapunov coefficient: valid parameters, `x = 0` an equilibrium, a
/// positive finite difference step.
fn check_lyapunov_inputs(model: &dyn Model, p: &[f64], fd_step: f64) -> Result<()> {
    check_params(model, p)?;
    check_equilibrium(model, p)?;
    if !(fd_step.is_finite() && fd_step > 0.0) {
        return Err(NonlinearError::Core(CoreError::InvalidSetting {
            name: "fd_step",
            value: fd_step,
            reason: "must be positive",
        }));
    }
    Ok(())
}

/// `(l₁, scale)` with Romberg-extrapolated differences from steps `h`, `h/2`, `h/4`.
fn lyapunov_terms(
    model: &dyn Model,
    p: &[f64],
    a: &[f64],
    omega: f64,
    q: &[C64],
    pv: &[C64],
    h: f64,
) -> Result<(f64, f64)> {
    let n = q.len();
    let forms = Forms { model, p, h };
    let qa: Vec<f64> = q.iter().map(|z| z.re).collect();
    let qb: Vec<f64> = q.iter().map(|z| z.im).collect();
    let cplx = |re: &[f64], im: &[f64]| -> Vec<C64> {
        re.iter().zip(im).map(|(r, i)| C64::new(*r, *i)).collect()
    };
    let add = |x: &[f64], y: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(y).map(|(a, b)| a + s * b).collect()
    };
    // B(q, q̄) = B(a, a) + B(b, b)  (real);  B(q, q) = B(a, a) − B(b, b) + 2i B(a, b).
    let baa = forms.b(&qa, &qa);
    let bbb = forms.b(&qb, &qb);
    let bab = forms.b(&qa, &qb);
    let b_qqbar = add(&baa, &bbb, 1.0);
    let b_qq = cplx(
        &add(&baa, &bbb, -1.0),
        &bab.iter().map(|v| 2.0 * v).collect::<Vec<_>>(),
    );
    // h1 = A⁻¹ B(q, q̄);  h2 = (2iω I − A)⁻¹ B(q, q).
    let h1 = solve(a, n, &b_qqbar, "A⁻¹ B(q, q̄) (is 0 an eigenvalue of J?)")?;
    let mut m2 = vec![C64::new(0.0, 0.0); n * n];
    for j in 0..n {
        for i in 0..n {
            m2[i + j * n] = C64::new(-a[i + j * n], if i == j { 2.0 * omega } else { 0.0 });
        }
    }
    let h2 = solve_complex(&m2, n, &b_qq, "(2iω I − A)⁻¹ B(q, q)")?;
    // B(q, h1) = B(a, h1) + i B(b, h1).
    let b_q_h1 = cplx(&forms.b(&qa, &h1), &forms.b(&qb, &h1));
    // B(q̄, h2), h2 = c + i d:  B(a, c) + B(b, d) + i (B(a, d) − B(b, c)).
    let hc: Vec<f64> = h2.iter().map(|z| z.re).collect();
    let hd: Vec<f64> = h2.iter().map(|z| z.im).collect();
    let b_qbar_h2 = cplx(
        &add(&forms.b(&qa, &hc), &forms.b(&qb, &hd), 1.0),
        &add(&forms.b(&qa, &hd), &forms.b(&qb, &hc), -1.0),
    );
    // C(q, q, q̄) = C(a, a, a) + C(a, b, b) + i (C(a, a, b) + C(b, b, b)).
    let c_qqqbar = cplx(
        &add(&forms.c(&qa, &qa, &qa), &forms.c(&qa, &qb, &qb), 1.0),
        &add(&forms.c(&qa, &qa, &qb), &forms.c(&qb, &qb, &qb), 1.0),
    );
    let t1 = cdot(pv, &c_qqqbar);
    let t2 = cdot(pv, &b_q_h1);
    let t3 = cdot(pv, &b_qbar_h2);
    let l1 = (t1 - 2.0 * t2 + t3).re / (2.0 * omega);
    let scale = (t1.norm() + 2.0 * t2.norm() + t3.norm()) / (2.0 * omega);
    if !(l1.is_finite() && scale.is_finite()) {
        return Err(NonlinearError::NonFinite {
            model: model.info().name,
            what: "multilinear form (Jacobian near the equilibrium)",
        });
    }
    Ok((l1, scale))
}

/// The multilinear forms `B`, `C` of `f` at `x = 0` by Romberg-extrapolated central
/// differences of the Jacobian (steps `h`, `h/2`, `h/4`, error `O(h⁶)`).
struct Forms<'a> {
    model: &'a dyn Model,
    p: &'a [f64],
    h: f64,
}

impl Forms<'_> {
    /// `J(x) u`.
    fn ju(&self, x: &[f64], u: &[f64]) -> Vec<f64> {
        let n = u.len();
        let j = jacobian0(self.model, x, self.p);
        (0..n)
            .map(|i| (0..n).map(|k| j[i + k * n] * u[k]).sum())
            .collect()
    }

    /// `B(u, v)`.
    fn b(&self, u: &[f64], v: &[f64]) -> Vec<f64> {
        let nv = norm(v);
        if nv == 0.0 || norm(u) == 0.0 {
            return vec![0.0; u.len()];
        }
        let vh: Vec<f64> = v.iter().map(|x| x / nv).collect();
        let diff = |h: f64| -> Vec<f64> {
            let xp: Vec<f64> = vh.iter().map(|x| h * x).collect();
            let xm: Vec<f64> = vh.iter().map(|x| -h * x).collect();
            let (jp, jm) = (self.ju(&xp, u), self.ju(&xm, u));
            jp.iter()
                .zip(&jm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        romberg(&diff(self.h), &diff(0.5 * self.h), &diff(0.25 * self.h), nv)
    }

    /// `C(u, v, w)`.
    fn c(&self, u: &[f64], v: &[f64], w: &[f64]) -> Vec<f64> {
        let (nv, nw) = (norm(v), norm(w));
        if nv == 0.0 || nw == 0.0 || norm(u) == 0.0 {
            return vec![0.0; u.len()];
        }
        let vh: Vec<f64> = v.iter().map(|x| x / nv).collect();
        let wh: Vec<f64> = w.iter().map(|x| x / nw).collect();
        let diff = |h: f64| -> Vec<f64> {
            let at = |sv: f64, sw: f64| -> Vec<f64> {
                let x: Vec<f64> = vh
                    .iter()
                    .zip(&wh)
                    .map(|(a, b)| h * (sv * a + sw * b))
                    .collect();
                self.ju(&x, u)
            };
            let (pp, pm, mp, mm) = (at(1.0, 1.0), at(1.0, -1.0), at(-1.0, 1.0), at(-1.0, -1.0));
            (0..u.len())
                .map(|i| (pp[i] - pm[i] - mp[i] + mm[i]) / (4.0 * h * h))
                .collect()
        };
        romberg(
            &diff(self.h),
            &diff(0.5 * self.h),
            &diff(0.25 * self.h),
            nv * nw,
        )
    }
}

/// Two Romberg levels on central differences with steps `h, h/2, h/4` (error expansion in
/// `h², h⁴, …`): `s · (64 D(h/4) − 20 D(h/2) + D(h)) / 45`, error `O(h⁶)`.
fn romberg(d1: &[f64], d2: &[f64], d4: &[f64], s: f64) -> Vec<f64> {
    d1.iter()
        .zip(d2)
        .zip(d4)
        .map(|((a, b), c)| s * (64.0 * c - 20.0 * b + a) / 45.0)
        .collect()
}
