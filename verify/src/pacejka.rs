//! Pacejka's car–caravan single-track model (Tyre and Vehicle Dynamics, section 1.3.6),
//! written directly from (1.113)–(1.116) as `M ẋ + K x = 0` with `x = [v, r, n, ṅ]`.
//!
//! Rows, in the order of the model source `models/pacejka_stm.ctc` (each row is
//! `lhs − rhs = 0` of one equation, so `M` = the generated `A` and `K` = the generated `B`):
//!
//! 0. `ṅ − n_dot = 0`
//! 1. (1.113) `(m + mc)(v̇ + V r) − mc{(h + f) ṙ − f n̈} − (Fy1 + Fy2 + Fy3) = 0`
//! 2. (1.114) `{I + mc h (h + f)} ṙ − mc h (v̇ + V r + f n̈) − (a Fy1 − b Fy2 − h Fy3) = 0`
//! 3. (1.115) `(Ic + mc f²)(n̈ − ṙ) + mc f (v̇ + V r − h ṙ) − g Fy3 = 0`
//!
//! with (1.116) `Fy1 = −C1 (v + a r)/V`, `Fy2 = −C2 (v − b r)/V`,
//! `Fy3 = −C3 {(v − h r − g (r − ṅ))/V + n}`.
//!
//! The characteristic polynomial (1.117) `a0 s⁴ + a1 s³ + a2 s² + a3 s + a4 = det(M s + K)` is
//! expanded exactly by [`crate::poly::det_pencil`] (no eigenvalues involved); stability by
//! Routh–Hurwitz (1.118): all `ai > 0` and `H3 = a1 a2 a3 − a1² a4 − a0 a3² > 0`. Snaking
//! (oscillatory) instability sets in where `H3` turns negative, divergent instability where `a4`
//! does.

use crate::params::param_struct;
use crate::poly;
use nalgebra::Matrix4;

param_struct! {
    /// Parameters of Pacejka's single-track car–caravan model, in model order.
    StmParams {
        /// car mass [kg]
        m,
        /// car yaw inertia about its COG [kg m²]
        I,
        /// car COG → front axle [m]
        a,
        /// car COG → rear axle [m]
        b,
        /// car front axle cornering stiffness [N/rad]
        C1,
        /// car rear axle cornering stiffness [N/rad]
        C2,
        /// caravan mass [kg]
        mc,
        /// caravan yaw inertia about its COG [kg m²]
        Ic,
        /// car COG → hitch [m]
        h,
        /// hitch → caravan COG [m]
        f,
        /// hitch → caravan axle [m]
        g,
        /// caravan axle cornering stiffness [N/rad]
        C3,
        /// forward speed [m/s]
        V,
    }
}

impl StmParams {
    /// The default set of `docs/models.md` §5 (also `models/pacejka_stm.toml`).
    pub fn spec_default() -> Self {
        Self {
            m: 1500.0,
            I: 2250.0,
            a: 1.2,
            b: 1.4,
            C1: 80000.0,
            C2: 80000.0,
            mc: 1200.0,
            Ic: 2700.0,
            h: 2.0,
            f: 1.7,
            g: 2.0,
            C3: 60000.0,
            V: 20.0,
        }
    }
}

/// The mass matrix `M` (coefficients of `ẋ = [v̇, ṙ, ṅ, n̈]`), rows as in the module docs.
#[rustfmt::skip]
pub fn mass_matrix(p: &StmParams) -> Matrix4<f64> {
    let StmParams { I, mc, Ic, h, f, m, .. } = *p;
    let jc = Ic + mc * f * f;
    Matrix4::new(
        0.0, 0.0, 1.0, 0.0,
        m + mc, -mc * (h + f), 0.0, mc * f,
        -mc * h, I + mc * h * (h + f), 0.0, -mc * h * f,
        mc * f, -jc - mc * f * h, 0.0, jc,
    )
}

/// The stiffness matrix `K` (coefficients of `x = [v, r, n, ṅ]`), rows as in the module docs:
/// the tyre forces (1.116) moved to the left and the `V r` terms of the accelerations.
#[rustfmt::skip]
pub fn stiffness_matrix(p: &StmParams) -> Matrix4<f64> {
    let StmParams { a, b, C1, C2, mc, h, f, g, C3, V, m, .. } = *p;
    let hg = h + g;
    Matrix4::new(
        0.0, 0.0, 0.0, -1.0,
        (C1 + C2 + C3) / V, (m + mc) * V + (a * C1 - b * C2 - hg * C3) / V, C3, g * C3 / V,
        (a * C1 - b * C2 - h * C3) / V,
        -mc * h * V + (a * a * C1 + b * b * C2 + h * hg * C3) / V,
        -h * C3,
        -h * g * C3 / V,
        g * C3 / V, mc * f * V - g * hg * C3 / V, g * C3, g * g * C3 / V,
    )
}

/// The characteristic polynomial `[a0, a1, a2, a3, a4]` of (1.117), `det(M s + K)` normalised to
/// `a0 > 0`.
pub fn char_poly(p: &StmParams) -> [f64; 5] {
    let a = poly::descending(&poly::det_pencil(&mass_matrix(p), &stiffness_matrix(p)));
    [a[0], a[1], a[2], a[3], a[4]]
}

/// Routh–Hurwitz verdict (1.118) at the speed `p.V`.
pub fn is_stable(p: &StmParams) -> bool {
    poly::quartic_stable(&char_poly(p))
}

/// Critical speeds of the single-track model found from the characteristic polynomial alone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalSpeeds {
    /// Lowest speed where `H3` changes sign from positive to negative (snaking, a Hopf point).
    pub oscillatory: Option<f64>,
    /// Lowest speed where `a4` changes sign from positive to negative (divergence).
    pub divergent: Option<f64>,
}

impl CriticalSpeeds {
    /// The lowest of the two: where the straight-ahead motion first loses stability.
    pub fn first(&self) -> Option<f64> {
        match (self.oscillatory, self.divergent) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

/// Search settings: speed range, grid intervals and relative tolerance of the refinement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedSearch {
    /// Lowest speed searched [m/s] (must be > 0: the model has `1/V` terms).
    pub v_min: f64,
    /// Highest speed searched [m/s].
    pub v_max: f64,
    /// Number of grid intervals.
    pub steps: usize,
    /// Relative width of the final bisection bracket.
    pub rtol: f64,
}

impl Default for SpeedSearch {
    fn default() -> Self {
        Self {
            v_min: 0.5,
            v_max: 100.0,
            steps: 400,
            rtol: 1e-12,
        }
    }
}

/// Critical speeds from the sign changes of `H3(V)` and `a4(V)` (the rest of `p` fixed),
/// each located on the grid of `s` and refined by bisection to `s.rtol`. A sign change only
/// counts if the quantity is positive at `s.v_min`.
pub fn critical_speeds(p: &StmParams, s: &SpeedSearch) -> CriticalSpeeds {
    let at = |v: f64| char_poly(&StmParams { V: v, ..*p });
    let from_positive = |q: &dyn Fn(f64) -> f64| {
        if q(s.v_min) > 0.0 {
            poly::first_sign_change(q, s.v_min, s.v_max, s.steps, s.rtol)
        } else {
            None
        }
    };
    CriticalSpeeds {
        oscillatory: from_positive(&|v| poly::hurwitz_h3(&at(v))),
        divergent: from_positive(&|v| at(v)[4]),
    }
}
