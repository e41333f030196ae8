//! The speed dependence of the linearisation, `J(V) = J₀ + J₁/V + J₂·V`, fitted from the model
//! at three speeds and verified at two more, so that a search over speeds evaluates `J` with
//! three scaled matrix additions instead of a model Jacobian (with its mass-matrix solve).
//!
//! Why this form: the generated models are `A ẋ + B x = V(x, u)` with a mass matrix `A` that
//! does not contain the speed, and the speed enters the linearised stiffness and damping
//! `B_eff` through the tyre slip angles (`(v_y + a r)/V`: terms in `1/V`) and the kinematic
//! terms (`m V r`, `V ψ`: terms in `V`). Then `J = −A⁻¹ B_eff(V)` has the same three terms.
//! This is checked, not assumed: [`SpeedForm::fit`] returns `None` for a model whose
//! Jacobian is not of this form (e.g. aerodynamic `V²` terms, a speed-dependent `A`), and the
//! callers then evaluate the model at every speed as before.

use super::CoreError;
use super::linearize::{Linearizer, inf_norm};

/// The largest difference `max_ij |J_fit − J_model|` accepted at a check speed, relative to
/// `‖J_model‖∞` there: a few hundred units of rounding of the fit (whose 3 × 3 system has a
/// condition number of order `speed_max / speed_min`).
pub(crate) const FIT_TOL: f64 = 1e-11;

/// `J(V) = J₀ + J₁/V + J₂·V` (column-major `n × n` coefficient matrices).
#[derive(Clone, Debug)]
pub(crate) struct SpeedForm {
    n: usize,
    /// `[J₀, J₁, J₂]`.
    terms: [Vec<f64>; 3],
    /// The largest `max_ij |J_fit − J_model| / ‖J_model‖∞` over the check speeds.
    pub(crate) worst: f64,
}

/// The basis `[1, 1/V, V]` at `v`.
fn basis(v: f64) -> [f64; 3] {
    [1.0, 1.0 / v, v]
}

impl SpeedForm {
    /// The three coefficient matrices interpolating the model's Jacobian at `fit` (three
    /// distinct positive speeds), accepted only if the form reproduces the model's Jacobian at
    /// every speed of `check` to [`FIT_TOL`]; `Ok(None)` if it does not. The linearizer's
    /// errors (a parameter set the model rejects at one of these speeds, a non-finite entry,
    /// no equilibrium) are passed through.
    pub(crate) fn fit(
        lin: &mut Linearizer<'_>,
        fit: [f64; 3],
        check: &[f64],
    ) -> Result<Option<Self>, CoreError> {
        Self::fit_with(lin, fit, check, FIT_TOL, false)
    }

    /// [`SpeedForm::fit`] with the check tolerance `tol` (relative to `‖J_model‖∞` at each
    /// check speed); with `exact_constants`, an entry that is bitwise the same at the three fit
    /// speeds is taken as the constant `J₀` exactly (`J₁ = J₂ = 0`), so that the structural
    /// zeros and the unit entries of the kinematic rows are reproduced exactly, not to the
    /// rounding of the fit.
    pub(crate) fn fit_with(
        lin: &mut Linearizer<'_>,
        fit: [f64; 3],
        check: &[f64],
        tol: f64,
        exact_constants: bool,
    ) -> Result<Option<Self>, CoreError> {
        let n = lin.n();
        let rows = fit.map(basis);
        let Some(inv) = invert3(rows) else {
            return Ok(None);
        };
        let mut samples: [Vec<f64>; 3] = Default::default();
        for (s, &v) in samples.iter_mut().zip(&fit) {
            *s = lin.eval(v)?.to_vec();
        }
        // J_k = Σ_i inv[k][i] J(v_i).
        let constant = |e: usize| {
            exact_constants && samples[1][e] == samples[0][e] && samples[2][e] == samples[0][e]
        };
        let terms = [0, 1, 2].map(|k| {
            (0..n * n)
                .map(|e| match (constant(e), k) {
                    (true, 0) => samples[0][e],
                    (true, _) => 0.0,
                    _ => (0..3).map(|i| inv[k][i] * samples[i][e]).sum(),
                })
                .collect::<Vec<f64>>()
        });
        let mut form = Self {
            n,
            terms,
            worst: 0.0,
        };
        let mut buf = vec![0.0; n * n];
        for &v in check {
            let model = lin.eval(v)?;
            form.eval(v, &mut buf);
            let norm = inf_norm(model, n);
            let diff = buf
                .iter()
                .zip(model)
                .map(|(a, b)| (a - b).abs())
                // NaN-propagating maximum, so that a NaN entry fails the test.
                .fold(0.0, |m: f64, d| if d > m || d.is_nan() { d } else { m });
            if !within(diff, tol * norm) {
                return Ok(None);
            }
            if norm > 0.0 {
                form.worst = form.worst.max(diff / norm);
            }
        }
        Ok(Some(form))
    }

    /// `J(v)` into `out` (column-major, `n²` entries).
    pub(crate) fn eval(&self, v: f64, out: &mut [f64]) {
        let [_, c1, c2] = basis(v);
        let [j0, j1, j2] = &self.terms;
        for (e, o) in out.iter_mut().enumerate().take(self.n * self.n) {
            *o = j0[e] + c1 * j1[e] + c2 * j2[e];
        }
    }
}

/// `x ≤ tol` (false for NaN).
fn within(x: f64, tol: f64) -> bool {
    x <= tol
}

/// The inverse of the 3 × 3 matrix `m` (rows), by the adjugate; `None` if singular.
fn invert3(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let cof =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adj = [
        [cof(1, 2, 1, 2), -cof(0, 2, 1, 2), cof(0, 1, 1, 2)],
        [-cof(1, 2, 0, 2), cof(0, 2, 0, 2), -cof(0, 1, 0, 2)],
        [cof(1, 2, 0, 1), -cof(0, 2, 0, 1), cof(0, 1, 0, 1)],
    ];
    let det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some(adj.map(|row| row.map(|x| x / det)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn inverse_of_the_basis_matrix() {
        let m = [basis(1.0), basis(7.0), basis(100.0)];
        let inv = invert3(m).unwrap();
        for (i, row) in m.iter().enumerate() {
            for j in 0..3 {
                let x: f64 = row.iter().zip(&inv).map(|(r, col)| r * col[j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((x - want).abs() < 1e-12, "{i} {j}: {x}");
            }
        }
    }
}
