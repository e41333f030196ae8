//! Dense linear algebra on small column-major matrices for the nonlinear analyses: the crate's
//! one eigen solver ([`crate::core::eigen`]) on column-major slices, and linear solves
//! (nalgebra's LU with partial pivoting), with failures as typed errors.

use nalgebra::{Complex, DMatrix, DVector};

use super::error::{NonlinearError, Result};

/// A complex number.
pub type C64 = Complex<f64>;

/// The eigenvalues of the real `n × n` column-major matrix `m`, by [`crate::core::eigenvalues`].
pub(crate) fn eigenvalues(m: &[f64], n: usize) -> Result<Vec<C64>> {
    Ok(crate::core::eigenvalues(&DMatrix::from_column_slice(
        n, n, m,
    ))?)
}

/// Eigenvalues and right eigenvectors (`vectors[k]` belongs to `values[k]`) of the real
/// `n × n` column-major matrix `m`, by [`crate::core::eigen`].
pub(crate) fn eigen(m: &[f64], n: usize) -> Result<(Vec<C64>, Vec<Vec<C64>>)> {
    let e = crate::core::eigen(&DMatrix::from_column_slice(n, n, m))?;
    let vectors = (0..n)
        .map(|k| (0..n).map(|i| e.vectors[(i, k)]).collect())
        .collect();
    Ok((e.values, vectors))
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
