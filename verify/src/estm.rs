//! The extended single-track model (ESTM) of Zhang et al. 2017, 8 states, written directly from
//! `docs/models.md` §1: the shipped corrected form ((1'), (6'), asymmetric damper moment)
//! and the printed form ((1), (6) with `mus = m − ms`).
//!
//! State `x = [vy1, r1, theta_h, dtheta_h, phi1, dphi1, phi2, dphi2]`, input `u = delta_H`.
//! The unknowns `z = [ẋ (8), Fyh]` solve the 9 × 9 linear system `E z = c(x, u)` made of the
//! three kinematic rows and the six equations of motion, each written as `lhs − rhs = 0` with
//!
//! ```text
//! r2 = r1 − dtheta_h                     vy2 = vy1 − lh1 r1 − lh2 r2
//! d(vy2)/dt = v̇y1 − (lh1 + lh2) ṙ1 + lh2 d(dtheta_h)/dt
//! ay1 = v̇y1 + vx r1                      ay2 = d(vy2)/dt + vx r1
//! Fyf1 = Cf1 (δH/is − vy1/vx − lf1 r1/vx + ef1 φ1)     Fyr1 = Cr1 (−vy1/vx + lr1 r1/vx + er1 φ1)
//! Fyf2 = Cf2 (−θh − vy2/vx − lf2 r2/vx + ef2 φ2)       Fyr2 = Cr2 (−θh − vy2/vx + lr2 r2/vx + er2 φ2)
//! Md1 = w1 (F1(w1 φ̇1) − F1(−w1 φ̇1))                   Md2 = w2 (F2(w2 φ̇2) − F2(−w2 φ̇2))
//!
//! (1')  m1 ay1 − ms1 h1 φ̈1 = Fyf1 + Fyr1 − Fyh          (printed (1): + (m1 − ms1) h1 φ̈1)
//! (2)   Iz1 ṙ1 − Ixz1 φ̈1 = lf1 Fyf1 − lr1 Fyr1 + lh1 Fyh
//! (3)   Ixs1 φ̈1 − Ixz1 ṙ1 = ms1 h1 ay1 + ms1 g h1 φ1 − c1 w1² φ1 − Md1
//! (6')  m2 ay2 − ms2 h2 φ̈2 = Fyf2 + Fyr2 + Fyh          (printed (6): + (m2 − ms2) h2 φ̈2)
//! (7)   Iz2 ṙ2 − Ixz2 φ̈2 = lf2 Fyf2 − lr2 Fyr2 + lh2 Fyh
//! (8)   Ixs2 φ̈2 − Ixz2 ṙ2 = ms2 h2 ay2 + ms2 g h2 φ2 − c2 w2² φ2 − Md2
//! ```
//!
//! The system is solved by Gaussian elimination with partial pivoting on the real parts, generic
//! over [`num_dual::DualNum`], so [`jacobian`] is exact automatic differentiation (one
//! [`num_dual::Dual64`] pass per state). The damper moments use the branch-free identity of
//! [`crate::damper::roll_moment`], so the Jacobian at `φ̇ = 0` is the true derivative
//! `w² (F'reb(0) + F'comp(0))` of the smooth moment.

use crate::damper::{self, AsymmetricDamper, DamperSet};
use crate::params::param_struct;
use crate::stability;
use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualNum};

/// Gravitational acceleration [m/s²] (a model constant, not a parameter).
pub const G: f64 = 9.81;
/// Number of states.
pub const N: usize = 8;

param_struct! {
    /// Parameters of the ESTM, in model order (the names of the DSL source).
    EstmParams {
        /// car mass [kg]
        m1,
        /// trailer mass [kg]
        m2,
        /// car sprung mass [kg]
        ms1,
        /// trailer sprung mass [kg]
        ms2,
        /// car yaw inertia [kg m²]
        Iz1,
        /// trailer yaw inertia [kg m²]
        Iz2,
        /// car sprung roll inertia about the roll axis [kg m²]
        Ixs1,
        /// trailer sprung roll inertia about the roll axis [kg m²]
        Ixs2,
        /// car roll–yaw product of inertia [kg m²]
        Ixz1,
        /// trailer roll–yaw product of inertia [kg m²]
        Ixz2,
        /// car COG → front axle [m]
        lf1,
        /// car COG → rear axle [m]
        lr1,
        /// car COG → hitch [m]
        lh1,
        /// trailer COG → front axle [m]
        lf2,
        /// trailer COG → rear axle [m]
        lr2,
        /// hitch → trailer COG [m]
        lh2,
        /// car sprung-mass COG height above the roll axis [m]
        h1,
        /// trailer sprung-mass COG height above the roll axis [m]
        h2,
        /// car half track of the suspension [m]
        w1,
        /// trailer half track of the suspension [m]
        w2,
        /// car suspension spring stiffness per side [N/m]
        c1,
        /// trailer suspension spring stiffness per side [N/m]
        c2,
        /// car front axle cornering stiffness [N/rad]
        Cf1,
        /// car rear axle cornering stiffness [N/rad]
        Cr1,
        /// trailer front axle cornering stiffness [N/rad]
        Cf2,
        /// trailer rear axle cornering stiffness [N/rad]
        Cr2,
        /// car front roll-steer coefficient [rad/rad]
        ef1,
        /// car rear roll-steer coefficient [rad/rad]
        er1,
        /// trailer front roll-steer coefficient [rad/rad]
        ef2,
        /// trailer rear roll-steer coefficient [rad/rad]
        er2,
        /// steering ratio [-]
        is,
        /// forward speed [m/s]
        vx,
        /// car rebound damper: stiffness factor B [s/m]
        d1r_B,
        /// car rebound damper: shape factor C [-]
        d1r_C,
        /// car rebound damper: force scale D [N]
        d1r_D,
        /// car rebound damper: curvature factor R [-]
        d1r_R,
        /// car rebound damper: low-speed slope adjustment K [-]
        d1r_K,
        /// car rebound damper: blow-off gain G [-]
        d1r_G,
        /// car rebound damper: blow-off exponent H [-]
        d1r_H,
        /// car compression damper: stiffness factor B [s/m]
        d1c_B,
        /// car compression damper: shape factor C [-]
        d1c_C,
        /// car compression damper: force scale D [N]
        d1c_D,
        /// car compression damper: curvature factor R [-]
        d1c_R,
        /// car compression damper: low-speed slope adjustment K [-]
        d1c_K,
        /// car compression damper: blow-off gain G [-]
        d1c_G,
        /// car compression damper: blow-off exponent H [-]
        d1c_H,
        /// trailer rebound damper: stiffness factor B [s/m]
        d2r_B,
        /// trailer rebound damper: shape factor C [-]
        d2r_C,
        /// trailer rebound damper: force scale D [N]
        d2r_D,
        /// trailer rebound damper: curvature factor R [-]
        d2r_R,
        /// trailer rebound damper: low-speed slope adjustment K [-]
        d2r_K,
        /// trailer rebound damper: blow-off gain G [-]
        d2r_G,
        /// trailer rebound damper: blow-off exponent H [-]
        d2r_H,
        /// trailer compression damper: stiffness factor B [s/m]
        d2c_B,
        /// trailer compression damper: shape factor C [-]
        d2c_C,
        /// trailer compression damper: force scale D [N]
        d2c_D,
        /// trailer compression damper: curvature factor R [-]
        d2c_R,
        /// trailer compression damper: low-speed slope adjustment K [-]
        d2c_K,
        /// trailer compression damper: blow-off gain G [-]
        d2c_G,
        /// trailer compression damper: blow-off exponent H [-]
        d2c_H,
    }
}

impl EstmParams {
    /// Loads `models/estm.toml`.
    pub fn load_default() -> Result<Self, crate::params::ParamFileError> {
        Self::load(&crate::models_dir().join("estm.toml"))
    }

    /// The car's dampers (sets `d1r_*`, `d1c_*`).
    pub fn damper1(&self) -> AsymmetricDamper {
        AsymmetricDamper {
            rebound: DamperSet {
                B: self.d1r_B,
                C: self.d1r_C,
                D: self.d1r_D,
                R: self.d1r_R,
                K: self.d1r_K,
                G: self.d1r_G,
                H: self.d1r_H,
            },
            compression: DamperSet {
                B: self.d1c_B,
                C: self.d1c_C,
                D: self.d1c_D,
                R: self.d1c_R,
                K: self.d1c_K,
                G: self.d1c_G,
                H: self.d1c_H,
            },
        }
    }

    /// The trailer's dampers (sets `d2r_*`, `d2c_*`).
    pub fn damper2(&self) -> AsymmetricDamper {
        AsymmetricDamper {
            rebound: DamperSet {
                B: self.d2r_B,
                C: self.d2r_C,
                D: self.d2r_D,
                R: self.d2r_R,
                K: self.d2r_K,
                G: self.d2r_G,
                H: self.d2r_H,
            },
            compression: DamperSet {
                B: self.d2c_B,
                C: self.d2c_C,
                D: self.d2c_D,
                R: self.d2c_R,
                K: self.d2c_K,
                G: self.d2c_G,
                H: self.d2c_H,
            },
        }
    }
}

/// Which lateral equations (1)/(6) to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// The shipped model `estm`: (1'), (6') with `− ms h φ̈`.
    Corrected,
    /// The printed model `estm_printed`: (1), (6) with `+ (m − ms) h φ̈`.
    Printed,
}

/// The 9 × 9 system `E z = c` was singular (a zero pivot): the parameters admit no solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the ESTM's mass matrix is singular for these parameters")]
pub struct SingularSystem;

/// The solution of the 9 × 9 system: `ẋ` and the hitch force `Fyh`.
#[derive(Clone, Copy, Debug)]
pub struct Solution<T> {
    /// `ẋ = f(x, u)`.
    pub xdot: [T; N],
    /// The lateral hitch force [N] (`−Fyh` on the car, `+Fyh` on the trailer).
    pub fyh: T,
}

/// Solves the 9 × 9 system for `z = [ẋ, Fyh]` at state `x`, input `u` (`delta_H`).
pub fn solve<T: DualNum<Primitive = f64> + Copy>(
    x: &[T; N],
    u: T,
    p: &EstmParams,
    variant: Variant,
) -> Result<Solution<T>, SingularSystem> {
    let [vy1, r1, theta_h, dtheta_h, phi1, dphi1, phi2, dphi2] = *x;
    let zero = u * 0.0;
    let vx = p.vx;
    let r2 = r1 - dtheta_h;
    let vy2 = vy1 - r1 * p.lh1 - r2 * p.lh2;
    let fyf1 = (u / p.is - vy1 / vx - r1 * (p.lf1 / vx) + phi1 * p.ef1) * p.Cf1;
    let fyr1 = (-vy1 / vx + r1 * (p.lr1 / vx) + phi1 * p.er1) * p.Cr1;
    let fyf2 = (-theta_h - vy2 / vx - r2 * (p.lf2 / vx) + phi2 * p.ef2) * p.Cf2;
    let fyr2 = (-theta_h - vy2 / vx + r2 * (p.lr2 / vx) + phi2 * p.er2) * p.Cr2;
    let md1 = damper::roll_moment(dphi1, p.w1, &p.damper1());
    let md2 = damper::roll_moment(dphi2, p.w2, &p.damper2());
    // Coefficient of φ̈ in the lateral equations (1)/(1') and (6)/(6').
    let (k1, k2) = match variant {
        Variant::Corrected => (-p.ms1 * p.h1, -p.ms2 * p.h2),
        Variant::Printed => ((p.m1 - p.ms1) * p.h1, (p.m2 - p.ms2) * p.h2),
    };
    // Unknown indices: 0 v̇y1, 1 ṙ1, 2 θ̇h, 3 d(dθh)/dt, 4 φ̇1, 5 φ̈1, 6 φ̇2, 7 φ̈2, 8 Fyh.
    // Each row: E[i] · z = c[i], i.e. the equation `lhs − rhs = 0` with the z-free part moved
    // to the right.
    let lh12 = p.lh1 + p.lh2;
    let mut e = [[0.0; 9]; 9];
    let mut c = [zero; 9];
    // Kinematic rows.
    e[0][2] = 1.0;
    c[0] = dtheta_h;
    e[1][4] = 1.0;
    c[1] = dphi1;
    e[2][6] = 1.0;
    c[2] = dphi2;
    // (1'): m1 (v̇y1 + vx r1) + k1 φ̈1 − Fyf1 − Fyr1 + Fyh = 0.
    e[3][0] = p.m1;
    e[3][5] = k1;
    e[3][8] = 1.0;
    c[3] = fyf1 + fyr1 - r1 * (p.m1 * vx);
    // (2): Iz1 ṙ1 − Ixz1 φ̈1 − lf1 Fyf1 + lr1 Fyr1 − lh1 Fyh = 0.
    e[4][1] = p.Iz1;
    e[4][5] = -p.Ixz1;
    e[4][8] = -p.lh1;
    c[4] = fyf1 * p.lf1 - fyr1 * p.lr1;
    // (3): Ixs1 φ̈1 − Ixz1 ṙ1 − ms1 h1 (v̇y1 + vx r1) − ms1 g h1 φ1 + c1 w1² φ1 + Md1 = 0.
    e[5][5] = p.Ixs1;
    e[5][1] = -p.Ixz1;
    e[5][0] = -p.ms1 * p.h1;
    c[5] = r1 * (p.ms1 * p.h1 * vx) + phi1 * (p.ms1 * G * p.h1 - p.c1 * p.w1 * p.w1) - md1;
    // (6'): m2 (v̇y2 + vx r1) + k2 φ̈2 − Fyf2 − Fyr2 − Fyh = 0.
    e[6][0] = p.m2;
    e[6][1] = -p.m2 * lh12;
    e[6][3] = p.m2 * p.lh2;
    e[6][7] = k2;
    e[6][8] = -1.0;
    c[6] = fyf2 + fyr2 - r1 * (p.m2 * vx);
    // (7): Iz2 (ṙ1 − d(dθh)/dt) − Ixz2 φ̈2 − lf2 Fyf2 + lr2 Fyr2 − lh2 Fyh = 0.
    e[7][1] = p.Iz2;
    e[7][3] = -p.Iz2;
    e[7][7] = -p.Ixz2;
    e[7][8] = -p.lh2;
    c[7] = fyf2 * p.lf2 - fyr2 * p.lr2;
    // (8): Ixs2 φ̈2 − Ixz2 ṙ2 − ms2 h2 (v̇y2 + vx r1) − ms2 g h2 φ2 + c2 w2² φ2 + Md2 = 0.
    e[8][7] = p.Ixs2;
    e[8][1] = -p.Ixz2 + p.ms2 * p.h2 * lh12;
    e[8][3] = p.Ixz2 - p.ms2 * p.h2 * p.lh2;
    e[8][0] = -p.ms2 * p.h2;
    c[8] = r1 * (p.ms2 * p.h2 * vx) + phi2 * (p.ms2 * G * p.h2 - p.c2 * p.w2 * p.w2) - md2;

    let z = gauss_solve(e, c).ok_or(SingularSystem)?;
    let mut xdot = [zero; N];
    xdot.copy_from_slice(&z[..N]);
    Ok(Solution { xdot, fyh: z[8] })
}

/// Gaussian elimination with partial pivoting for `E z = c` (`E` real, `c` generic); `None` on
/// an exactly zero pivot.
fn gauss_solve<T: DualNum<Primitive = f64> + Copy, const M: usize>(
    mut e: [[f64; M]; M],
    mut c: [T; M],
) -> Option<[T; M]> {
    for col in 0..M {
        let piv = (col..M).max_by(|&i, &j| e[i][col].abs().total_cmp(&e[j][col].abs()))?;
        if e[piv][col] == 0.0 || !e[piv][col].is_finite() {
            return None;
        }
        e.swap(col, piv);
        c.swap(col, piv);
        for row in col + 1..M {
            let factor = e[row][col] / e[col][col];
            if factor != 0.0 {
                let pivot_row = e[col];
                for (x, p) in e[row][col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= factor * p;
                }
                let pivot_c = c[col];
                c[row] -= pivot_c * factor;
            }
        }
    }
    for col in (0..M).rev() {
        let mut acc = c[col];
        for k in col + 1..M {
            acc -= c[k] * e[col][k];
        }
        c[col] = acc / e[col][col];
    }
    Some(c)
}

/// `ẋ = f(x, u)` of the corrected model `estm`.
pub fn rhs<T: DualNum<Primitive = f64> + Copy>(
    x: &[T; N],
    u: T,
    p: &EstmParams,
) -> Result<[T; N], SingularSystem> {
    solve(x, u, p, Variant::Corrected).map(|s| s.xdot)
}

/// `ẋ = f(x, u)` of the printed model `estm_printed`.
pub fn rhs_printed<T: DualNum<Primitive = f64> + Copy>(
    x: &[T; N],
    u: T,
    p: &EstmParams,
) -> Result<[T; N], SingularSystem> {
    solve(x, u, p, Variant::Printed).map(|s| s.xdot)
}

/// `∂f/∂x` at `(x, u)` by forward-mode automatic differentiation (column `j` from one
/// [`Dual64`] evaluation seeded on `x[j]`).
pub fn jacobian(
    x: &SVector<f64, N>,
    u: f64,
    p: &EstmParams,
    variant: Variant,
) -> Result<SMatrix<f64, N, N>, SingularSystem> {
    let mut jac = SMatrix::<f64, N, N>::zeros();
    for j in 0..N {
        let xd: [Dual64; N] = std::array::from_fn(|i| {
            let d = Dual64::from_re(x[i]);
            if i == j { d.derivative() } else { d }
        });
        let s = solve(&xd, Dual64::from_re(u), p, variant)?;
        for i in 0..N {
            jac[(i, j)] = s.xdot[i].eps;
        }
    }
    Ok(jac)
}

/// `∂f/∂u` at `(x, u)` by automatic differentiation.
pub fn input_jacobian(
    x: &SVector<f64, N>,
    u: f64,
    p: &EstmParams,
    variant: Variant,
) -> Result<SVector<f64, N>, SingularSystem> {
    let xd: [Dual64; N] = std::array::from_fn(|i| Dual64::from_re(x[i]));
    let s = solve(&xd, Dual64::from_re(u).derivative(), p, variant)?;
    Ok(SVector::from_fn(|i, _| s.xdot[i].eps))
}

/// The Jacobian at the equilibrium `x = 0, u = 0` at forward speed `vx`.
pub fn linearised(
    p: &EstmParams,
    vx: f64,
    variant: Variant,
) -> Result<SMatrix<f64, N, N>, SingularSystem> {
    jacobian(&SVector::zeros(), 0.0, &EstmParams { vx, ..*p }, variant)
}

/// The linear critical speed [m/s]: the lowest `vx` in `[v_min, v_max]` where the spectral
/// abscissa of the linearisation at `x = 0` crosses zero from below (grid of `steps` intervals,
/// bisection to relative width `rtol`). `None` if it does not cross, or is not negative at
/// `v_min`, or the system is singular.
pub fn linear_critical_speed(
    p: &EstmParams,
    variant: Variant,
    v_min: f64,
    v_max: f64,
    steps: usize,
    rtol: f64,
) -> Option<f64> {
    let abscissa =
        |v: f64| linearised(p, v, variant).map_or(f64::NAN, |j| stability::spectral_abscissa(&j));
    let start = abscissa(v_min);
    if start.is_nan() || start >= 0.0 {
        return None;
    }
    crate::poly::first_sign_change(abscissa, v_min, v_max, steps, rtol)
}
