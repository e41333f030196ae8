//! The Magic Formula damper of `docs/models.md` §2 (Zhang et al. eq. 20, after
//! van Kasteel), its asymmetric (rebound/compression) form, the axle roll moment, and the
//! admissible-region check.
//!
//! With `x` the damper velocity [m/s] (positive = rebound) and `F` the force [N]:
//!
//! ```text
//! z(x) = B x − atan(B x)
//! u(x) = B x − R z(x) + K atan(B x)
//! F(x) = D sin(C atan(u(x))) + D G sign(z) |z|^H
//! ```
//!
//! All functions are generic over [`num_dual::DualNum`], so derivatives come from automatic
//! differentiation.
//!
//! **Monotonicity.** `u'(x) = B [(1 + K) + (1 − R) B²x²] / (1 + B²x²)` and
//! `z'(x) = B³x² / (1 + B²x²) ≥ 0`, so with `B > 0`, `D > 0`, `0 < C ≤ 1` (then `C atan u` stays
//! in `(−π/2, π/2)` where `sin` increases), `R ≤ 1`, `K > −1`, `G ≥ 0`, `H > 0`, `F` is odd and
//! strictly increasing, hence `F(0) = 0` and `x F(x) > 0` for `x ≠ 0`. The spec's region uses
//! `R + K ≥ 0` instead of `K > −1`; together with `R ≤ 1` that implies `K ≥ −1`, and only the
//! corner `R = 1, K = −1` (where `u ≡ 0`) slips through, which [`check_admissible`] also rejects.
//!
//! **Slope at 0.** `z = (Bx)³/3 + O(x⁵)`, so the blow-off term is `O(|x|^{3H})` and
//! `F'(0) = D C B (1 + K)` whenever `H > 1/3`. For `0 < H ≤ 1/3` (inside the spec's region) the
//! slope at 0 is infinite and the linearisation at the equilibrium does not exist.

use num_dual::DualNum;

/// One Magic Formula parameter set (B [s/m], C, D [N], R, K, G, H).
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperSet {
    /// Stiffness factor [s/m].
    pub B: f64,
    /// Shape factor.
    pub C: f64,
    /// Force scale [N].
    pub D: f64,
    /// Curvature factor.
    pub R: f64,
    /// Low-speed slope adjustment.
    pub K: f64,
    /// High-speed (blow-off) gain.
    pub G: f64,
    /// High-speed (blow-off) exponent.
    pub H: f64,
}

impl DamperSet {
    /// `F'(0) = D C B (1 + K)` [N s/m] (valid for `H > 1/3`, see the module docs).
    pub fn slope_at_zero(&self) -> f64 {
        self.D * self.C * self.B * (1.0 + self.K)
    }
}

/// An asymmetric damper: one set for rebound (`x ≥ 0`), one for compression (`x < 0`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsymmetricDamper {
    /// The set used for `x > 0`.
    pub rebound: DamperSet,
    /// The set used for `x < 0`.
    pub compression: DamperSet,
}

/// The Magic Formula force `F(x)` of one parameter set, for either sign of `x`.
pub fn force<T: DualNum<Primitive = f64> + Copy>(x: T, s: &DamperSet) -> T {
    let bx = x * s.B;
    let at = bx.atan();
    let z = bx - at;
    let u = bx - z * s.R + at * s.K;
    (u.atan() * s.C).sin() * s.D + signed_pow(z, s.H) * (s.D * s.G)
}

/// `sign(z) |z|^h`, with value and derivative 0 at `z = 0` (the derivative of the blow-off term
/// at `x = 0` is 0 for `h > 1/3`, since `z'(0) = 0` and `z = O(x³)`).
fn signed_pow<T: DualNum<Primitive = f64> + Copy>(z: T, h: f64) -> T {
    if z.re() > 0.0 {
        z.powf(h)
    } else if z.re() < 0.0 {
        -(-z).powf(h)
    } else {
        z * 0.0
    }
}

/// The asymmetric damper force: the rebound set for `x > 0`, the compression set for `x < 0`,
/// and at the switching point `x = 0` the mean of the two branches (value 0, derivative the
/// mean of the one-sided derivatives, the DSL's rule for `if` at a switching point).
pub fn asymmetric_force<T: DualNum<Primitive = f64> + Copy>(x: T, d: &AsymmetricDamper) -> T {
    if x.re() > 0.0 {
        force(x, &d.rebound)
    } else if x.re() < 0.0 {
        force(x, &d.compression)
    } else {
        (force(x, &d.rebound) + force(x, &d.compression)) * 0.5
    }
}

/// The axle roll moment `Md = w (F(w φ̇) − F(−w φ̇))` of two dampers at half-track `w`, computed
/// from the identity `Md = w (F_reb(w φ̇) + F_comp(w φ̇))` (each Magic Formula branch is odd, so
/// for `φ̇ > 0`: `F(−w φ̇) = F_comp(−w φ̇) = −F_comp(w φ̇)`, and symmetrically for `φ̇ < 0`).
/// The identity has no branch, so it is smooth at `φ̇ = 0` with slope
/// `w² (F'reb(0) + F'comp(0))`.
pub fn roll_moment<T: DualNum<Primitive = f64> + Copy>(dphi: T, w: f64, d: &AsymmetricDamper) -> T {
    let x = dphi * w;
    (force(x, &d.rebound) + force(x, &d.compression)) * w
}

/// The roll moment straight from its definition `w (F(w φ̇) − F(−w φ̇))` with the piecewise
/// [`asymmetric_force`]; equal to [`roll_moment`] everywhere (the tests check it).
pub fn roll_moment_by_definition<T: DualNum<Primitive = f64> + Copy>(
    dphi: T,
    w: f64,
    d: &AsymmetricDamper,
) -> T {
    let x = dphi * w;
    (asymmetric_force(x, d) - asymmetric_force(-x, d)) * w
}

/// A damper parameter outside the admissible region.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("damper parameter `{param}` = {value} violates `{condition}` ({reason})")]
pub struct DamperError {
    /// The parameter (`B`, `C`, `D`, `R`, `K`, `G` or `H`).
    pub param: &'static str,
    /// Its value.
    pub value: f64,
    /// The violated condition.
    pub condition: &'static str,
    /// What goes wrong outside the region.
    pub reason: &'static str,
}

/// Checks the admissible region of §2 (`B > 0, D > 0, 0 < C ≤ 1, R ≤ 1, R + K ≥ 0, G ≥ 0,
/// H > 0`, plus `K > −1` for the corner `R = 1, K = −1`); the first violated condition, in that
/// order, is the error. Non-finite values fail their condition.
pub fn check_admissible(s: &DamperSet) -> Result<(), DamperError> {
    let checks: [(&'static str, f64, bool, &'static str, &'static str); 9] = [
        (
            "B",
            s.B,
            s.B > 0.0,
            "B > 0",
            "a non-positive stiffness factor makes F decrease or vanish",
        ),
        (
            "D",
            s.D,
            s.D > 0.0,
            "D > 0",
            "a non-positive force scale makes F decrease or vanish",
        ),
        (
            "C",
            s.C,
            s.C > 0.0,
            "C > 0",
            "a non-positive shape factor makes F decrease or vanish",
        ),
        (
            "C",
            s.C,
            s.C <= 1.0,
            "C <= 1",
            "C > 1 makes sin(C atan u) fall again at high velocity",
        ),
        (
            "R",
            s.R,
            s.R <= 1.0,
            "R <= 1",
            "R > 1 makes u(x), hence F, fall again at high velocity",
        ),
        (
            "R",
            s.R,
            s.R + s.K >= 0.0,
            "R + K >= 0",
            "the spec's bound on the low-speed slope adjustment",
        ),
        (
            "K",
            s.K,
            s.K > -1.0,
            "K > -1",
            "F'(0) = D C B (1 + K) must be positive",
        ),
        (
            "G",
            s.G,
            s.G >= 0.0,
            "G >= 0",
            "a negative blow-off gain makes F fall at high velocity",
        ),
        (
            "H",
            s.H,
            s.H > 0.0,
            "H > 0",
            "H = 0 makes F jump at 0, H < 0 makes it fall near 0",
        ),
    ];
    match checks.into_iter().find(|c| !c.2) {
        Some((param, value, _, condition, reason)) => Err(DamperError {
            param,
            value,
            condition,
            reason,
        }),
        None => Ok(()),
    }
}
