//! The ESTM → single-track reduction of `docs/models.md` §1 ("Check that must hold").
//!
//! With `h1 = h2 = 0`, `Ixz1 = Ixz2 = 0` and every roll-steer coefficient `e = 0`, the roll
//! rows of the ESTM decouple from the yaw/lateral rows, and with `Cf2 = 0`, `lf2 = 0` the yaw
//! block in `[vy1, r1, theta_h, dtheta_h]` is Pacejka's single-track model in `[v, r, n, ṅ]`
//! (the same coordinates: `theta_h = ψ1 − ψ2` is the articulation angle `n`) under
//!
//! ```text
//! m = m1, I = Iz1, a = lf1, b = lr1, h = lh1, C1 = Cf1, C2 = Cr1,
//! mc = m2, Ic = Iz2, f = lh2, C3 = Cr2, g = lh2 + lr2, V = vx.
//! ```

use crate::estm::EstmParams;
use crate::pacejka::StmParams;

/// A parameter that must be zero for the reduction but is not.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the ESTM reduces to the single-track model only with `{param}` = 0 (it is {value})")]
pub struct NotReducible {
    /// The parameter.
    pub param: &'static str,
    /// Its value.
    pub value: f64,
}

/// The ESTM parameters that must vanish for the reduction.
pub const MUST_VANISH: [&str; 10] = [
    "h1", "h2", "Ixz1", "Ixz2", "ef1", "er1", "ef2", "er2", "Cf2", "lf2",
];

/// Checks that every parameter of [`MUST_VANISH`] is zero.
pub fn check_reducible(p: &EstmParams) -> Result<(), NotReducible> {
    for param in MUST_VANISH {
        let value = p.get(param).unwrap_or(f64::NAN);
        if value != 0.0 {
            return Err(NotReducible { param, value });
        }
    }
    Ok(())
}

/// A copy of `p` with every parameter of [`MUST_VANISH`] set to zero.
pub fn reducible(p: &EstmParams) -> EstmParams {
    EstmParams {
        h1: 0.0,
        h2: 0.0,
        Ixz1: 0.0,
        Ixz2: 0.0,
        ef1: 0.0,
        er1: 0.0,
        ef2: 0.0,
        er2: 0.0,
        Cf2: 0.0,
        lf2: 0.0,
        ..*p
    }
}

/// The single-track parameters equivalent to a reducible ESTM set (the mapping of the module
/// docs); errors if `p` is not reducible.
pub fn to_stm(p: &EstmParams) -> Result<StmParams, NotReducible> {
    check_reducible(p)?;
    Ok(StmParams {
        m: p.m1,
        I: p.Iz1,
        a: p.lf1,
        b: p.lr1,
        C1: p.Cf1,
        C2: p.Cr1,
        mc: p.m2,
        Ic: p.Iz2,
        h: p.lh1,
        f: p.lh2,
        g: p.lh2 + p.lr2,
        C3: p.Cr2,
        V: p.vx,
    })
}
