//! Dense linear algebra on small column-major matrices: eigen-decompositions (faer) and linear
//! solves (nalgebra's LU with partial pivoting), with failures as typed errors.
//!
//! Why the nonlinear code still calls faer's dense eigen solver and not the core's
//! ([`crate::core::eigen`]): the first Lyapunov coefficient is a finite-difference quantity
//! whose round-off (≈ 10⁻¹⁰ absolute, see `HopfPoint::l1_error`) is re-drawn by any change in
//! the last bit of the eigenvector `q`, and the Floquet stability of a degenerate (linear)
//! model's cycles is decided by multipliers `1 ± 10⁻¹³`. Switching solvers moves `l₁` by
//! ≈ 3·10⁻⁷ relative and flips such flags, beyond the 10⁻⁸ the golden outputs allow; that
//! switch is left to a decision on the golden outputs (issue 10).

use nalgebra::{Complex, DMatrix, DVector};

use super::error::{NonlinearError, Result};

/// A complex number.
pub type C64 = Complex<f64>;

/// The eigenvalues of the real `n × n` column-major matrix `m`.
pub(crate) fn eigenvalues(m: &[f64], n: usize, what: &'static str) -> Result<Vec<C64>> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(NonlinearError::Eigen { what });
    }
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i + j * n]);
    a.eigenvalues().map_err(|_| NonlinearError::Eigen { what })
}

/// Eigenvalues and right eigenvectors (`vectors[k]` belongs to `values[k]`) of the real
/// `n × n` column-major matrix `m`.
pub(crate) fn eigen(m: &[f64], n: usize, what: &'static str) -> Result<(Vec<C64>, Vec<Vec<C64>>)> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(NonlinearError::Eigen { what });
    }
    let a = faer::Mat::<f64>::from_fn(n, n, |i, j| m[i + j * n]);
    let e = a.eigen().map_err(|_| NonlinearError::Eigen { what })?;
    let u = e.U();
    let s = e.S().column_vector();
    let values = (0..n).map(|k| s[k]).collect();
    let vectors = (0..n)
        .map(|k| (0..n).map(|i| u[(i, k)]).collect())
        .collect();
    Ok((values, vectors))
}

/// Solves `A x = b` for the real `n × n` column-major `a`.
pub(crate) fn solve(a: &[f64], n: usize, b: &[f64], what: &'static str) -> Result<Vec<f64>> {
    let m = DMatrix::from_column_slice(n, n, a);
    let x = m
        .lu()
        .solve(&DVector::from_column_slice(b))
        .ok_or(NonlinearError::Singular { what })?;
    if x.iter().all(|v| v.is_finite()) {
        Ok(x.as_slice().to_vec())
    } else {
        Err(NonlinearError::Singular { what })
    }
}

/// Solves `A x = b` for the complex `n × n` column-major `a`.
pub(crate) fn solve_complex(
    a: &[C64],
    n: usize,
    b: &[C64],
    what: &'static str,
) -> Result<Vec<C64>> {
    let m = DMatrix::from_column_slice(n, n, a);
    let x = m
        .lu()
        .solve(&DVector::from_column_slice(b))
        .ok_or(NonlinearError::Singular { what })?;
    if x.iter().all(|v| v.re.is_finite() && v.im.is_finite()) {
        Ok(x.as_slice().to_vec())
    } else {
        Err(NonlinearError::Singular { what })
    }
}

/// The Euclidean norm.
pub(crate) fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// The max norm.
pub(crate) fn norm_inf(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The dot product.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `⟨p, q⟩ = Σ conj(pᵢ) qᵢ`.
pub(crate) fn cdot(p: &[C64], q: &[C64]) -> C64 {
    p.iter().zip(q).map(|(a, b)| a.conj() * b).sum()
}
