//! Hand-written `Model`s with known nonlinear dynamics, shared by the `nonlinear_*` tests:
//! the Hopf normal form (closed-form cycles, periods and multipliers), a linear system
//! (matrix-exponential solutions), a Rayleigh-type oscillator (averaging), a planar system
//! with quadratic terms (Guckenheimer–Holmes' formula) and a linearly transformed normal form.
#![allow(dead_code)]

use ctc_runtime::{Model, ModelInfo, ParamError, ParamInfo};

const fn param(name: &'static str) -> ParamInfo {
    ParamInfo { name, doc: "" }
}

/// Writes the identity (column-major) into `out`.
fn identity(n: usize, out: &mut [f64]) {
    out.fill(0.0);
    for i in 0..n {
        out[i + i * n] = 1.0;
    }
}

/// Fills the generic `A ẋ + B x = V` pieces for a model given as `ẋ = L x + N(x, u)` with
/// `A = I`: `B = −L`, `V = f − L x`.
fn linear_part_from_jacobian_at_zero(m: &dyn Model, p: &[f64], out: &mut [f64]) {
    let n = m.info().n();
    m.jacobian(&vec![0.0; n], &vec![0.0; m.info().nu()], p, out);
    for v in out.iter_mut() {
        *v = -*v;
    }
}

fn remainder(m: &dyn Model, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
    let n = m.info().n();
    m.rhs(x, u, p, out);
    let mut b = vec![0.0; n * n];
    linear_part_from_jacobian_at_zero(m, p, &mut b);
    for i in 0..n {
        for j in 0..n {
            out[i] += b[i + j * n] * x[j];
        }
    }
}

/// The Hopf normal form `ẋ = μx − ωy + (ax − by) r² + u`, `ẏ = ωx + μy + (bx + ay) r²`,
/// `r² = x² + y²`; output `r2 = r²`. Params `[mu, omega, a, b]`, speed `mu`.
///
/// In polar form `ṙ = μr + a r³`, `θ̇ = ω + b r²`: for `μ/a < 0` a cycle of radius
/// `r* = √(−μ/a)`, period `2π / (ω + b r*²)`, non-trivial multiplier `exp(−2μT)`.
pub struct NormalForm;

pub static NORMAL_FORM: ModelInfo = ModelInfo {
    name: "HopfNormalForm",
    doc: "Hopf normal form",
    states: &["x", "y"],
    inputs: &["u"],
    params: &[param("mu"), param("omega"), param("a"), param("b")],
    outputs: &["r2"],
    speed: Some("mu"),
    groups: &[],
};

impl Model for NormalForm {
    fn info(&self) -> &'static ModelInfo {
        &NORMAL_FORM
    }
    fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
        if p[1] > 0.0 {
            Ok(())
        } else {
            Err(ParamError {
                param: "omega",
                value: p[1],
                condition: "omega > 0",
                reason: "the normal form rotates counter-clockwise",
            })
        }
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        identity(2, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        linear_part_from_jacobian_at_zero(self, p, out);
    }
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        remainder(self, x, u, p, out);
    }
    fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let (mu, w, a, b) = (p[0], p[1], p[2], p[3]);
        let r2 = x[0] * x[0] + x[1] * x[1];
        out[0] = mu * x[0] - w * x[1] + (a * x[0] - b * x[1]) * r2 + u[0];
        out[1] = w * x[0] + mu * x[1] + (b * x[0] + a * x[1]) * r2;
    }
    fn jacobian(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        let (mu, w, a, b) = (p[0], p[1], p[2], p[3]);
        let (x0, y0) = (x[0], x[1]);
        let r2 = x0 * x0 + y0 * y0;
        let g = a * x0 - b * y0;
        let h = b * x0 + a * y0;
        out[0] = mu + a * r2 + 2.0 * x0 * g; // ∂f₀/∂x
        out[1] = w + b * r2 + 2.0 * x0 * h; // ∂f₁/∂x
        out[2] = -w - b * r2 + 2.0 * y0 * g; // ∂f₀/∂y
        out[3] = mu + a * r2 + 2.0 * y0 * h; // ∂f₁/∂y
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
        out[1] = 0.0;
    }
    fn outputs(&self, x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = x[0] * x[0] + x[1] * x[1];
    }
}

/// A 4-state linear system `ẋ = A x + b u` (two coupled damped oscillators, the input on the
/// first velocity), no parameters and no speed; output `y = x₀ + x₂`.
pub struct Linear;

pub const LINEAR_A: [[f64; 4]; 4] = [
    [0.0, 1.0, 0.0, 0.0],
    [-4.0, -0.4, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
    [0.5, 0.0, -9.0, -0.3],
];

pub static LINEAR: ModelInfo = ModelInfo {
    name: "LinearPair",
    doc: "two coupled damped oscillators",
    states: &["x1", "v1", "x2", "v2"],
    inputs: &["u"],
    params: &[],
    outputs: &["sum"],
    speed: None,
    groups: &[],
};

impl Model for Linear {
    fn info(&self) -> &'static ModelInfo {
        &LINEAR
    }
    fn validate(&self, _p: &[f64]) -> Result<(), ParamError> {
        Ok(())
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        identity(4, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        linear_part_from_jacobian_at_zero(self, p, out);
    }
    fn nonlinear(&self, _x: &[f64], u: &[f64], _p: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        out[1] = u[0];
    }
    fn rhs(&self, x: &[f64], u: &[f64], _p: &[f64], out: &mut [f64]) {
        for i in 0..4 {
            out[i] = (0..4).map(|j| LINEAR_A[i][j] * x[j]).sum();
        }
        out[1] += u[0];
    }
    fn jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        for i in 0..4 {
            for j in 0..4 {
                out[i + 4 * j] = LINEAR_A[i][j];
            }
        }
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        out[1] = 1.0;
    }
    fn outputs(&self, x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        out[0] = x[0] + x[2];
    }
}

/// A Rayleigh-type oscillator `ẋ = v`, `v̇ = (μ − x²) v − x`, no inputs; params `[mu]`,
/// speed `mu`. Averaging: the cycle born at `μ = 0` (supercritical) has amplitude
/// `x̂ = 2√μ + O(μ^{3/2})`; at `μ = 0` the Jacobian has `±i`, `α'(0) = ½`.
pub struct Rayleigh;

pub static RAYLEIGH: ModelInfo = ModelInfo {
    name: "Rayleigh",
    doc: "Rayleigh-type oscillator",
    states: &["x", "v"],
    inputs: &[],
    params: &[param("mu")],
    outputs: &[],
    speed: Some("mu"),
    groups: &[],
};

impl Model for Rayleigh {
    fn info(&self) -> &'static ModelInfo {
        &RAYLEIGH
    }
    fn validate(&self, _p: &[f64]) -> Result<(), ParamError> {
        Ok(())
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        identity(2, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        linear_part_from_jacobian_at_zero(self, p, out);
    }
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        remainder(self, x, u, p, out);
    }
    fn rhs(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = (p[0] - x[0] * x[0]) * x[1] - x[0];
    }
    fn jacobian(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = 0.0;
        out[1] = -2.0 * x[0] * x[1] - 1.0;
        out[2] = 1.0;
        out[3] = p[0] - x[0] * x[0];
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn outputs(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

/// Van der Pol's oscillator `ẋ = v`, `v̇ = μ(1 − x²) v − x`; params `[mu]`, speed `mu`,
/// no inputs.
pub struct VanDerPol;

pub static VAN_DER_POL: ModelInfo = ModelInfo {
    name: "VanDerPol",
    doc: "Van der Pol oscillator",
    states: &["x", "v"],
    inputs: &[],
    params: &[param("mu")],
    outputs: &[],
    speed: Some("mu"),
    groups: &[],
};

impl Model for VanDerPol {
    fn info(&self) -> &'static ModelInfo {
        &VAN_DER_POL
    }
    fn validate(&self, _p: &[f64]) -> Result<(), ParamError> {
        Ok(())
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        identity(2, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        linear_part_from_jacobian_at_zero(self, p, out);
    }
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        remainder(self, x, u, p, out);
    }
    fn rhs(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = x[1];
        out[1] = p[0] * (1.0 - x[0] * x[0]) * x[1] - x[0];
    }
    fn jacobian(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        out[0] = 0.0;
        out[1] = -2.0 * p[0] * x[0] * x[1] - 1.0;
        out[2] = 1.0;
        out[3] = p[0] * (1.0 - x[0] * x[0]);
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn outputs(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

/// A planar system with quadratic and cubic terms in Guckenheimer–Holmes' form:
/// `ẋ = μx − y + αx² + δxy + βx³`, `ẏ = x + μy + γx²`; params `[mu, alpha, delta, beta,
/// gamma]`, speed `mu`. Their formula (G–H eq. 3.4.11, ω = 1) gives
/// `a = 3β/8 + (αδ − 2αγ)/8`, so Kuznetsov's `l₁ = 2a`.
pub struct Quadratic;

pub static QUADRATIC: ModelInfo = ModelInfo {
    name: "QuadraticHopf",
    doc: "planar Hopf system with quadratic terms",
    states: &["x", "y"],
    inputs: &[],
    params: &[
        param("mu"),
        param("alpha"),
        param("delta"),
        param("beta"),
        param("gamma"),
    ],
    outputs: &[],
    speed: Some("mu"),
    groups: &[],
};

impl Model for Quadratic {
    fn info(&self) -> &'static ModelInfo {
        &QUADRATIC
    }
    fn validate(&self, _p: &[f64]) -> Result<(), ParamError> {
        Ok(())
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        identity(2, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        linear_part_from_jacobian_at_zero(self, p, out);
    }
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        remainder(self, x, u, p, out);
    }
    fn rhs(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        let (mu, al, de, be, ga) = (p[0], p[1], p[2], p[3], p[4]);
        let (x0, y0) = (x[0], x[1]);
        out[0] = mu * x0 - y0 + al * x0 * x0 + de * x0 * y0 + be * x0 * x0 * x0;
        out[1] = x0 + mu * y0 + ga * x0 * x0;
    }
    fn jacobian(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        let (mu, al, de, be, ga) = (p[0], p[1], p[2], p[3], p[4]);
        let (x0, y0) = (x[0], x[1]);
        out[0] = mu + 2.0 * al * x0 + de * y0 + 3.0 * be * x0 * x0;
        out[1] = 1.0 + 2.0 * ga * x0;
        out[2] = -1.0 + de * x0;
        out[3] = mu;
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn outputs(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

/// The normal form in skewed coordinates `z = S x` with `S = [[2, 1], [0.5, 1.5]]`:
/// `ż = S f(S⁻¹ z)`, Jacobian `S J S⁻¹`. Same params and speed as [`NormalForm`]; its cycles
/// are the images of the normal form's circles.
pub struct Skewed;

pub const SKEW: [[f64; 2]; 2] = [[2.0, 1.0], [0.5, 1.5]];

pub static SKEWED: ModelInfo = ModelInfo {
    name: "SkewedNormalForm",
    doc: "Hopf normal form in non-orthogonal coordinates",
    states: &["z1", "z2"],
    inputs: &[],
    params: &[param("mu"), param("omega"), param("a"), param("b")],
    outputs: &[],
    speed: Some("mu"),
    groups: &[],
};

fn skew_inv() -> [[f64; 2]; 2] {
    let s = SKEW;
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    [
        [s[1][1] / det, -s[0][1] / det],
        [-s[1][0] / det, s[0][0] / det],
    ]
}

impl Model for Skewed {
    fn info(&self) -> &'static ModelInfo {
        &SKEWED
    }
    fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
        NormalForm.validate(p)
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        identity(2, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        linear_part_from_jacobian_at_zero(self, p, out);
    }
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        remainder(self, x, u, p, out);
    }
    fn rhs(&self, z: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        let si = skew_inv();
        let x = [
            si[0][0] * z[0] + si[0][1] * z[1],
            si[1][0] * z[0] + si[1][1] * z[1],
        ];
        let mut f = [0.0; 2];
        NormalForm.rhs(&x, &[0.0], p, &mut f);
        out[0] = SKEW[0][0] * f[0] + SKEW[0][1] * f[1];
        out[1] = SKEW[1][0] * f[0] + SKEW[1][1] * f[1];
    }
    fn jacobian(&self, z: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        let si = skew_inv();
        let x = [
            si[0][0] * z[0] + si[0][1] * z[1],
            si[1][0] * z[0] + si[1][1] * z[1],
        ];
        let mut j = [0.0; 4];
        NormalForm.jacobian(&x, &[0.0], p, &mut j);
        let jm = [[j[0], j[2]], [j[1], j[3]]];
        for r in 0..2 {
            for c in 0..2 {
                let mut v = 0.0;
                for k in 0..2 {
                    for l in 0..2 {
                        v += SKEW[r][k] * jm[k][l] * si[l][c];
                    }
                }
                out[r + 2 * c] = v;
            }
        }
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn outputs(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

/// Checks a hand-written Jacobian against central differences of `rhs` (so the test models
/// themselves are verified).
pub fn check_jacobian(m: &dyn Model, x: &[f64], p: &[f64]) {
    let n = m.info().n();
    let u = vec![0.0; m.info().nu()];
    let mut j = vec![0.0; n * n];
    m.jacobian(x, &u, p, &mut j);
    for c in 0..n {
        let h = 1e-6;
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[c] += h;
        xm[c] -= h;
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        m.rhs(&xp, &u, p, &mut fp);
        m.rhs(&xm, &u, p, &mut fm);
        for r in 0..n {
            let fd = (fp[r] - fm[r]) / (2.0 * h);
            assert!(
                (fd - j[r + c * n]).abs() <= 1e-6 * (1.0 + fd.abs()),
                "{}: J[{r},{c}] = {} but the difference quotient is {fd}",
                m.info().name,
                j[r + c * n]
            );
        }
    }
}

/// Another model with its states relabelled: `y = P x` with `y_i = x_{perm[i]}`, so
/// `P A Pᵀ ẏ + P B Pᵀ y = P V(Pᵀ y)`, `J_y = P J Pᵀ`. Every intrinsic quantity (eigenvalues,
/// `l₁`, Floquet multipliers) is the inner model's.
pub struct Permuted {
    pub inner: &'static dyn Model,
    pub perm: Vec<usize>,
    info: &'static ModelInfo,
}

impl Permuted {
    /// The inner model with states `perm` (a permutation of `0..n`) in that order.
    pub fn new(inner: &'static dyn Model, perm: Vec<usize>) -> Permuted {
        let i = inner.info();
        let mut sorted = perm.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..i.n()).collect::<Vec<_>>(), "a permutation");
        let states: Vec<&'static str> = perm.iter().map(|&k| i.states[k]).collect();
        let info = Box::leak(Box::new(ModelInfo {
            states: Box::leak(states.into_boxed_slice()),
            groups: &[],
            ..*i
        }));
        Permuted { inner, perm, info }
    }

    /// `x = Pᵀ y`.
    fn unpermute(&self, y: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; y.len()];
        for (i, &k) in self.perm.iter().enumerate() {
            x[k] = y[i];
        }
        x
    }

    /// `P v` of a vector.
    fn permute(&self, v: &[f64], out: &mut [f64]) {
        for (i, &k) in self.perm.iter().enumerate() {
            out[i] = v[k];
        }
    }

    /// `P M Pᵀ` of an `n × n` column-major matrix, written by `fill`.
    fn similar(&self, out: &mut [f64], fill: impl FnOnce(&mut [f64])) {
        let n = self.perm.len();
        let mut m = vec![0.0; n * n];
        fill(&mut m);
        for (j, &kj) in self.perm.iter().enumerate() {
            for (i, &ki) in self.perm.iter().enumerate() {
                out[i + j * n] = m[ki + kj * n];
            }
        }
    }
}

impl Model for Permuted {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }
    fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
        self.inner.validate(p)
    }
    fn mass_matrix(&self, p: &[f64], out: &mut [f64]) {
        self.similar(out, |m| self.inner.mass_matrix(p, m));
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        self.similar(out, |m| self.inner.linear_matrix(p, m));
    }
    fn nonlinear(&self, y: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let mut v = vec![0.0; y.len()];
        self.inner.nonlinear(&self.unpermute(y), u, p, &mut v);
        self.permute(&v, out);
    }
    fn rhs(&self, y: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let mut v = vec![0.0; y.len()];
        self.inner.rhs(&self.unpermute(y), u, p, &mut v);
        self.permute(&v, out);
    }
    fn jacobian(&self, y: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let x = self.unpermute(y);
        self.similar(out, |m| self.inner.jacobian(&x, u, p, m));
    }
    fn input_jacobian(&self, y: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        let (n, nu) = (y.len(), self.info.nu());
        let mut m = vec![0.0; n * nu];
        self.inner.input_jacobian(&self.unpermute(y), u, p, &mut m);
        for c in 0..nu {
            self.permute(&m[c * n..(c + 1) * n], &mut out[c * n..(c + 1) * n]);
        }
    }
    fn outputs(&self, y: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        self.inner.outputs(&self.unpermute(y), u, p, out);
    }
}
