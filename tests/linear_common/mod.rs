//! Hand-written models for the linear-analysis tests: linear systems `ẋ = J(p) x + c` with a
//! known Jacobian, and an independent transcription of Pacejka's car–caravan model.
#![allow(dead_code)]

use ctc::linear::Complex;
use ctc_runtime::nalgebra::{DMatrix, Matrix4};
use ctc_runtime::{Model, ModelInfo, ParamError, ParamInfo, StateGroup};

/// `ẋ = J(p) x + offset`, with `A = I`, `B = −J`, `V = offset`.
pub struct MatrixModel {
    pub info: &'static ModelInfo,
    pub jac: fn(&[f64], &mut [f64]),
    pub require: fn(&[f64]) -> Result<(), ParamError>,
    pub offset: f64,
}

fn ok(_: &[f64]) -> Result<(), ParamError> {
    Ok(())
}

impl MatrixModel {
    fn n(&self) -> usize {
        self.info.n()
    }
    fn j(&self, p: &[f64]) -> Vec<f64> {
        let n = self.n();
        let mut j = vec![0.0; n * n];
        (self.jac)(p, &mut j);
        j
    }
}

impl Model for MatrixModel {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }
    fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
        (self.require)(p)
    }
    fn mass_matrix(&self, _p: &[f64], out: &mut [f64]) {
        let n = self.n();
        out.fill(0.0);
        for i in 0..n {
            out[i + i * n] = 1.0;
        }
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        for (o, j) in out.iter_mut().zip(self.j(p)) {
            *o = -j;
        }
    }
    fn nonlinear(&self, _x: &[f64], _u: &[f64], _p: &[f64], out: &mut [f64]) {
        out.fill(self.offset);
    }
    fn rhs(&self, x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.n();
        let j = self.j(p);
        for r in 0..n {
            out[r] = self.offset + (0..n).map(|c| j[r + c * n] * x[c]).sum::<f64>();
        }
    }
    fn jacobian(&self, _x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
        (self.jac)(p, out);
    }
    fn input_jacobian(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    fn outputs(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
}

const fn info(
    name: &'static str,
    states: &'static [&'static str],
    params: &'static [ParamInfo],
    speed: Option<&'static str>,
    groups: &'static [StateGroup],
) -> ModelInfo {
    ModelInfo {
        name,
        doc: "",
        states,
        inputs: &[],
        params,
        outputs: &[],
        speed,
        groups,
    }
}

const fn p(name: &'static str) -> ParamInfo {
    ParamInfo { name, doc: "" }
}

// ---------------------------------------------------------------------------------------------
// Hopf: J = [[V − Vc, −ω], [ω, V − Vc]], eigenvalues V − Vc ± jω, critical speed Vc.

static HOPF_INFO: ModelInfo = info(
    "Hopf",
    &["x", "y"],
    &[p("Vc"), p("omega"), p("V")],
    Some("V"),
    &[],
);

fn hopf_jac(p: &[f64], j: &mut [f64]) {
    let (vc, w, v) = (p[0], p[1], p[2]);
    j.copy_from_slice(&[v - vc, w, -w, v - vc]);
}

fn hopf_require(p: &[f64]) -> Result<(), ParamError> {
    if p[1] > 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            param: "omega",
            value: p[1],
            condition: "omega > 0",
            reason: "a Hopf pair needs a frequency",
        })
    }
}

/// The Hopf model; params `[Vc, omega, V]`.
pub fn hopf() -> MatrixModel {
    MatrixModel {
        info: &HOPF_INFO,
        jac: hopf_jac,
        require: hopf_require,
        offset: 0.0,
    }
}

/// The Hopf model with `f(0, 0) = (c, c)`: not an equilibrium.
pub fn hopf_offset(c: f64) -> MatrixModel {
    MatrixModel {
        info: &HOPF_INFO,
        jac: hopf_jac,
        require: hopf_require,
        offset: c,
    }
}

// ---------------------------------------------------------------------------------------------
// Divergence: J = [[0, 1], [(V² − Vd²)/L, −c]]; det J = −(V² − Vd²)/L, a real root through zero
// at V = Vd.

static DIV_INFO: ModelInfo = info(
    "Div",
    &["q", "q_dot"],
    &[p("Vd"), p("L"), p("c"), p("V")],
    Some("V"),
    &[],
);

fn div_jac(p: &[f64], j: &mut [f64]) {
    let (vd, l, c, v) = (p[0], p[1], p[2], p[3]);
    j.copy_from_slice(&[0.0, (v * v - vd * vd) / l, 1.0, -c]);
}

/// The divergence model; params `[Vd, L, c, V]`.
pub fn divergent() -> MatrixModel {
    MatrixModel {
        info: &DIV_INFO,
        jac: div_jac,
        require: ok,
        offset: 0.0,
    }
}

// ---------------------------------------------------------------------------------------------
// Window: Re λ = k (V − V1)(V2 − V), Im λ = ±ω: unstable exactly on (V1, V2).

static WINDOW_INFO: ModelInfo = info(
    "Window",
    &["x", "y"],
    &[p("V1"), p("V2"), p("k"), p("omega"), p("V")],
    Some("V"),
    &[],
);

fn window_jac(p: &[f64], j: &mut [f64]) {
    let (v1, v2, k, w, v) = (p[0], p[1], p[2], p[3], p[4]);
    let re = k * (v - v1) * (v2 - v);
    j.copy_from_slice(&[re, w, -w, re]);
}

/// The window model; params `[V1, V2, k, omega, V]`.
pub fn window() -> MatrixModel {
    MatrixModel {
        info: &WINDOW_INFO,
        jac: window_jac,
        require: ok,
        offset: 0.0,
    }
}

// ---------------------------------------------------------------------------------------------
// Tyre-like: J = [[−C/V, −ω], [ω, −C/V]]: singular at V = 0.

static TYRE_INFO: ModelInfo = info(
    "Tyre",
    &["x", "y"],
    &[p("C"), p("omega"), p("V")],
    Some("V"),
    &[],
);

fn tyre_jac(p: &[f64], j: &mut [f64]) {
    let (c, w, v) = (p[0], p[1], p[2]);
    j.copy_from_slice(&[-c / v, w, -w, -c / v]);
}

/// The tyre-like model; params `[C, omega, V]`.
pub fn tyre() -> MatrixModel {
    MatrixModel {
        info: &TYRE_INFO,
        jac: tyre_jac,
        require: ok,
        offset: 0.0,
    }
}

/// The same without a speed parameter.
static NOSPEED_INFO: ModelInfo = info(
    "NoSpeed",
    &["x", "y"],
    &[p("C"), p("omega"), p("V")],
    None,
    &[],
);

pub fn no_speed() -> MatrixModel {
    MatrixModel {
        info: &NOSPEED_INFO,
        jac: tyre_jac,
        require: ok,
        offset: 0.0,
    }
}

// ---------------------------------------------------------------------------------------------
// Two decoupled oscillators in groups `a` = [a1, a2] and `b` = [b1, b2]:
// λ_a = −σ ± j(w0 + s V), λ_b = −σ ± j wb. Their frequencies (and magnitudes) cross exactly at
// V = (wb − w0)/s.

static CROSS_GROUPS: [StateGroup; 2] = [
    StateGroup {
        name: "a",
        states: &["a1", "a2"],
    },
    StateGroup {
        name: "b",
        states: &["b1", "b2"],
    },
];
static CROSS_INFO: ModelInfo = info(
    "Cross",
    &["a1", "b1", "a2", "b2"],
    &[p("sigma"), p("w0"), p("s"), p("wb"), p("V")],
    Some("V"),
    &CROSS_GROUPS,
);

fn cross_jac(p: &[f64], j: &mut [f64]) {
    let (sigma, w0, s, wb, v) = (p[0], p[1], p[2], p[3], p[4]);
    let wa = w0 + s * v;
    // State order a1, b1, a2, b2 interleaves the blocks, so the labels cannot come from order.
    let mut m = DMatrix::<f64>::zeros(4, 4);
    m[(0, 0)] = -sigma;
    m[(0, 2)] = -wa;
    m[(2, 0)] = wa;
    m[(2, 2)] = -sigma;
    m[(1, 1)] = -sigma;
    m[(1, 3)] = -wb;
    m[(3, 1)] = wb;
    m[(3, 3)] = -sigma;
    j.copy_from_slice(m.as_slice());
}

/// The crossing model; params `[sigma, w0, s, wb, V]`.
pub fn crossing() -> MatrixModel {
    MatrixModel {
        info: &CROSS_INFO,
        jac: cross_jac,
        require: ok,
        offset: 0.0,
    }
}

// ---------------------------------------------------------------------------------------------
// Collision: J = [[0, 1], [−k, −c0 + d V]]: two real roots that merge into a complex pair as the
// damping falls with speed (at c = 2√k) and then cross the axis at V = c0/d.

static COLL_INFO: ModelInfo = info(
    "Coll",
    &["q", "q_dot"],
    &[p("k"), p("c0"), p("d"), p("V")],
    Some("V"),
    &[],
);

fn coll_jac(p: &[f64], j: &mut [f64]) {
    let (k, c0, d, v) = (p[0], p[1], p[2], p[3]);
    j.copy_from_slice(&[0.0, -k, 1.0, -c0 + d * v]);
}

pub fn collision() -> MatrixModel {
    MatrixModel {
        info: &COLL_INFO,
        jac: coll_jac,
        require: ok,
        offset: 0.0,
    }
}

// ---------------------------------------------------------------------------------------------
// Pacejka's car–caravan model, transcribed independently from docs/models.md §4 (1.113)–(1.116):
// M ẋ = K x, x = [v, r, n, n_dot].

static PACEJKA_INFO: ModelInfo = info(
    "HandPacejka",
    &["v", "r", "n", "n_dot"],
    &[
        p("m"),
        p("I"),
        p("a"),
        p("b"),
        p("C1"),
        p("C2"),
        p("mc"),
        p("Ic"),
        p("h"),
        p("f"),
        p("g"),
        p("C3"),
        p("V"),
    ],
    Some("V"),
    &[],
);

/// `(M, K)` of the hand-written Pacejka model.
pub fn pacejka_matrices(p: &[f64]) -> (Matrix4<f64>, Matrix4<f64>) {
    let [m, i, a, b, c1, c2, mc, ic, h, f, g, c3, v]: [f64; 13] = p.try_into().unwrap();
    let mm = Matrix4::new(
        m + mc,
        -mc * (h + f),
        0.0,
        mc * f,
        -mc * h,
        i + mc * h * (h + f),
        0.0,
        -mc * h * f,
        mc * f,
        -(ic + mc * f * f) - mc * f * h,
        0.0,
        ic + mc * f * f,
        0.0,
        0.0,
        1.0,
        0.0,
    );
    let f1 = [-c1 / v, -c1 * a / v, 0.0, 0.0];
    let f2 = [-c2 / v, c2 * b / v, 0.0, 0.0];
    let f3 = [-c3 / v, c3 * (h + g) / v, -c3, -c3 * g / v];
    let mut k = Matrix4::zeros();
    for c in 0..4 {
        k[(0, c)] = f1[c] + f2[c] + f3[c];
        k[(1, c)] = a * f1[c] - b * f2[c] - h * f3[c];
        k[(2, c)] = g * f3[c];
    }
    k[(0, 1)] -= (m + mc) * v;
    k[(1, 1)] += mc * h * v;
    k[(2, 1)] -= mc * f * v;
    k[(3, 3)] = 1.0;
    (mm, k)
}

fn pacejka_jac(p: &[f64], j: &mut [f64]) {
    let (mm, k) = pacejka_matrices(p);
    let jm = mm
        .try_inverse()
        .map(|inv| inv * k)
        .unwrap_or_else(|| Matrix4::from_element(f64::NAN));
    j.copy_from_slice(jm.as_slice());
}

fn pacejka_require(p: &[f64]) -> Result<(), ParamError> {
    for (k, name) in [(0, "m"), (1, "I"), (6, "mc"), (7, "Ic")] {
        if p[k].is_nan() || p[k] <= 0.0 {
            return Err(ParamError {
                param: name,
                value: p[k],
                condition: "> 0",
                reason: "mass",
            });
        }
    }
    Ok(())
}

/// The hand-written Pacejka model.
pub fn pacejka() -> MatrixModel {
    MatrixModel {
        info: &PACEJKA_INFO,
        jac: pacejka_jac,
        require: pacejka_require,
        offset: 0.0,
    }
}

/// The spec's default Pacejka parameters (docs/models.md §5): f = 1.7, mc = 1200, C3 = 60000.
pub fn pacejka_params() -> Vec<f64> {
    vec![
        1500.0, 2250.0, 1.2, 1.4, 80000.0, 80000.0, 1200.0, 2700.0, 2.0, 1.7, 2.0, 60000.0, 20.0,
    ]
}

// ---------------------------------------------------------------------------------------------
// Helpers.

/// `‖J v − λ v‖₂ / ((‖J‖_F + |λ|) ‖v‖₂)`.
pub fn eigen_residual(j: &DMatrix<f64>, l: Complex<f64>, v: &[Complex<f64>]) -> f64 {
    let n = j.nrows();
    let mut num = 0.0;
    for r in 0..n {
        let jv: Complex<f64> = (0..n).map(|c| v[c] * j[(r, c)]).sum();
        num += (jv - l * v[r]).norm_sqr();
    }
    let vn: f64 = v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    num.sqrt() / ((j.norm() + l.norm()) * vn)
}

/// A small deterministic generator (SplitMix64), for random matrices in non-proptest tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

// ---------------------------------------------------------------------------------------------
// Both: a Hopf block (Re = V − Vc, ±jω) beside a real root V − Vd: stable below min(Vc, Vd),
// oscillatory, divergent or both above.

static BOTH_INFO: ModelInfo = info(
    "Both",
    &["x", "y", "q"],
    &[p("Vc"), p("Vd"), p("omega"), p("V")],
    Some("V"),
    &[],
);

fn both_jac(p: &[f64], j: &mut [f64]) {
    let (vc, vd, w, v) = (p[0], p[1], p[2], p[3]);
    j.copy_from_slice(&[v - vc, w, 0.0, -w, v - vc, 0.0, 0.0, 0.0, v - vd]);
}

pub fn both() -> MatrixModel {
    MatrixModel {
        info: &BOTH_INFO,
        jac: both_jac,
        require: ok,
        offset: 0.0,
    }
}

/// Matches `a` to `b` (equal lengths) by a greedy nearest search and returns the largest
/// distance of a matched pair.
pub fn match_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    assert_eq!(a.len(), b.len());
    let mut used = vec![false; b.len()];
    let mut worst: f64 = 0.0;
    for x in a {
        let (k, d) = b
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, y)| (k, (x - y).norm()))
            .min_by(|p, q| p.1.total_cmp(&q.1))
            .unwrap();
        used[k] = true;
        worst = worst.max(d);
    }
    worst
}

/// The coefficients `[1, a_1, …, a_n]` of `Π (s − λ_i)` (Vieta), for a spectrum closed under
/// conjugation (the imaginary parts cancel).
pub fn poly_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (k, &ck) in c.iter().enumerate() {
            next[k] += ck;
            next[k + 1] -= ck * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// The companion matrix of the monic `[1, a_1, …, a_n]`: its characteristic polynomial is it.
pub fn companion(a: &[f64]) -> DMatrix<f64> {
    let n = a.len() - 1;
    let mut m = DMatrix::zeros(n, n);
    for k in 0..n {
        m[(0, k)] = -a[k + 1] / a[0];
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    m
}

// ---------------------------------------------------------------------------------------------
// Rigid: the Hopf block plus a yaw angle ψ' = x and a lateral position Y' = V ψ + y, which add
// a defective double zero eigenvalue (rigid-body motion) at every speed.

static RIGID_INFO: ModelInfo = info(
    "Rigid",
    &["x", "y", "psi", "Y"],
    &[p("Vc"), p("omega"), p("V")],
    Some("V"),
    &[],
);

fn rigid_jac(p: &[f64], j: &mut [f64]) {
    let (vc, w, v) = (p[0], p[1], p[2]);
    let mut m = DMatrix::<f64>::zeros(4, 4);
    m[(0, 0)] = v - vc;
    m[(0, 1)] = -w;
    m[(1, 0)] = w;
    m[(1, 1)] = v - vc;
    m[(2, 0)] = 1.0;
    m[(3, 2)] = v;
    m[(3, 1)] = 1.0;
    j.copy_from_slice(m.as_slice());
}

pub fn rigid() -> MatrixModel {
    MatrixModel {
        info: &RIGID_INFO,
        jac: rigid_jac,
        require: ok,
        offset: 0.0,
    }
}
