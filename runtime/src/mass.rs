//! The block solve with a mass matrix `A` whose kinematic rows are unit rows: the LU
//! factorisation of the non-kinematic block, once ([`MassFactor::new`]), and the solve of
//! `A X = R` against it ([`MassFactor::solve`]), written for fixed sizes so the compiler unrolls
//! it and vectorises it across the columns of `R`.

use nalgebra::SMatrix;

/// The factorised non-kinematic block of a mass matrix `A` (`N × N`), for solving `A X = R`.
///
/// Each `(i, c)` of the unit list (the generated `UNIT_ROWS`) says that row `i` of `A` is the
/// unit row `e_cᵀ` (an equation `ẋ_c = …`, as the code generator proves from the symbolic `A`;
/// the `c` are distinct), so `X_c = R_i`. With `U` those rows, `C` their columns, and `D`, `E`
/// the other rows and columns (`other_rows`, `other_cols`, `ND = N − |U|` of each), what is
/// left is the `ND × ND` system
///
/// `A_DE X_E = R_D − Σ_{(i, c) ∈ U} A_Dc R_i`,
///
/// solved with the LU factorisation with partial pivoting `P A_DE = L U` (nalgebra's, computed
/// here once): for the shipped ESTM a 5 × 5 factorisation instead of an 8 × 8 one, and none at
/// all when every row is a unit row (`ND = 0`).
///
/// [`MassFactor::solve`] performs, for each column of `R`, exactly the floating-point
/// operations of nalgebra's `LU::solve` in the same order (the permutation, the unit lower
/// solve `b_j ← b_j − b_i L_ji` for `i` ascending, the upper solve `b_i ← b_i / U_ii`,
/// `b_j ← b_j − b_i U_ji` for `i` descending), so its result equals nalgebra's bitwise (the
/// test `solve_equals_nalgebras_lu_solve_bitwise`); only the loop over the columns is moved
/// innermost, where it vectorises.
#[derive(Clone, Copy, Debug)]
pub struct MassFactor<const N: usize, const ND: usize> {
    /// The mass matrix (its columns `C` in the rows `D` reduce `R_D`).
    a: SMatrix<f64, N, N>,
    /// Row `i` of `P A_DE` is row `perm[i]` of `A_DE`.
    perm: [usize; ND],
    /// `L` (strictly below the diagonal, unit diagonal implied) and `U` (on and above it),
    /// row-major.
    lu: [[f64; ND]; ND],
    /// Whether `U` has a zero on its diagonal (`A_DE`, hence `A`, is singular).
    singular: bool,
}

impl<const N: usize, const ND: usize> MassFactor<N, ND>
where
    nalgebra::Const<ND>: nalgebra::DimMin<nalgebra::Const<ND>, Output = nalgebra::Const<ND>>,
{
    /// Factorises the block `A_DE` of `a` (rows `other_rows`, columns `other_cols`).
    pub fn new(a: &SMatrix<f64, N, N>, other_rows: &[usize; ND], other_cols: &[usize; ND]) -> Self {
        let mut perm = [0; ND];
        let mut lu = [[0.0; ND]; ND];
        // Every row a unit row (`ND = 0`): nothing to factorise (and nalgebra's LU of a 0 × 0
        // matrix would panic).
        if ND == 0 {
            return Self {
                a: *a,
                perm,
                lu,
                singular: false,
            };
        }
        let ade = SMatrix::<f64, ND, ND>::from_fn(|i, j| a[(other_rows[i], other_cols[j])]);
        let f = ade.lu();
        // The permutation as an index map: nalgebra's row swaps applied to 0, 1, …, ND − 1.
        let mut index = SMatrix::<f64, ND, 1>::from_fn(|i, _| i as f64);
        f.p().permute_rows(&mut index);
        let (l, u) = (f.l(), f.u());
        let mut singular = false;
        for i in 0..ND {
            perm[i] = index[i] as usize;
            for j in 0..ND {
                lu[i][j] = if j < i { l[(i, j)] } else { u[(i, j)] };
            }
            singular |= u[(i, i)] == 0.0;
        }
        Self {
            a: *a,
            perm,
            lu,
            singular,
        }
    }

    /// Solves `A X = R` for the `N × M` matrix `X` (see [`MassFactor`]): `X_c = R_i` for each
    /// unit row `(i, c)`, `X_E = A_DE⁻¹ (R_D − Σ A_Dc R_i)`. All NaN if `A` is singular. `unit`,
    /// `other_rows` and `other_cols` must be the lists the factor was made with.
    #[inline]
    pub fn solve<const M: usize>(
        &self,
        r: &SMatrix<f64, N, M>,
        unit: &[(usize, usize)],
        other_rows: &[usize; ND],
        other_cols: &[usize; ND],
    ) -> SMatrix<f64, N, M> {
        self.solve_signed::<M, false>(r, unit, other_rows, other_cols)
    }

    /// [`MassFactor::solve`] of `−R`, bitwise (the negation is applied as `R` is read, which is
    /// exact): `X = −A⁻¹ R`, the form of `ẋ = −A⁻¹ R(x)` and `∂f/∂x = −A⁻¹ ∂R/∂x`, without a
    /// pass negating `R` first.
    #[inline]
    pub fn solve_negated<const M: usize>(
        &self,
        r: &SMatrix<f64, N, M>,
        unit: &[(usize, usize)],
        other_rows: &[usize; ND],
        other_cols: &[usize; ND],
    ) -> SMatrix<f64, N, M> {
        self.solve_signed::<M, true>(r, unit, other_rows, other_cols)
    }

    /// The solve of `R` (`NEG = false`) or of `−R` (`NEG = true`).
    // Index loops: rows `i` and `j` of `b` are read and written in one step, as in the maths.
    #[allow(clippy::needless_range_loop)]
    #[inline]
    fn solve_signed<const M: usize, const NEG: bool>(
        &self,
        r: &SMatrix<f64, N, M>,
        unit: &[(usize, usize)],
        other_rows: &[usize; ND],
        other_cols: &[usize; ND],
    ) -> SMatrix<f64, N, M> {
        debug_assert_eq!(unit.len() + ND, N);
        let rv = |i: usize, k: usize| if NEG { -r[(i, k)] } else { r[(i, k)] };
        if self.singular {
            return SMatrix::repeat(f64::NAN);
        }
        // The reduced right-hand side, permuted: row i of P (R_D − Σ A_Dc R_i).
        let mut b = [[0.0; M]; ND];
        for (bi, &pi) in b.iter_mut().zip(&self.perm) {
            let row = other_rows[pi];
            for (k, bik) in bi.iter_mut().enumerate() {
                *bik = unit
                    .iter()
                    .fold(rv(row, k), |acc, &(t, c)| acc - self.a[(row, c)] * rv(t, k));
            }
        }
        // L y = b (unit diagonal): b_j ← b_j − b_i L_ji.
        for i in 0..ND {
            let bi = b[i];
            for j in i + 1..ND {
                let l = self.lu[j][i];
                for k in 0..M {
                    b[j][k] -= bi[k] * l;
                }
            }
        }
        // U x = y: b_i ← b_i / U_ii, then b_j ← b_j − b_i U_ji for j < i.
        for i in (0..ND).rev() {
            let d = self.lu[i][i];
            for k in 0..M {
                b[i][k] /= d;
            }
            let bi = b[i];
            for j in 0..i {
                let u = self.lu[j][i];
                for k in 0..M {
                    b[j][k] -= bi[k] * u;
                }
            }
        }
        let mut x = SMatrix::<f64, N, M>::zeros();
        for &(t, c) in unit {
            for k in 0..M {
                x[(c, k)] = rv(t, k);
            }
        }
        for (bj, &col) in b.iter().zip(other_cols) {
            for k in 0..M {
                x[(col, k)] = bj[k];
            }
        }
        x
    }
}

/// Solves `A X = R` with the kinematic rows of `A` (see [`MassFactor`]): factorises the block
/// and solves, as a prepared model does in two steps. All NaN if `A` is singular.
pub fn solve_mass<const N: usize, const ND: usize, const M: usize>(
    a: &SMatrix<f64, N, N>,
    r: &SMatrix<f64, N, M>,
    unit: &[(usize, usize)],
    other_rows: &[usize; ND],
    other_cols: &[usize; ND],
) -> SMatrix<f64, N, M>
where
    nalgebra::Const<ND>: nalgebra::DimMin<nalgebra::Const<ND>, Output = nalgebra::Const<ND>>,
{
    MassFactor::new(a, other_rows, other_cols).solve(r, unit, other_rows, other_cols)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    /// A seeded xorshift64 step: uniform in `[−1, 1)`.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// The claim of [`MassFactor`]: with no unit rows, its solve is nalgebra's `LU::solve`
    /// bit for bit, on random matrices (pivoting in every pattern) and right-hand sides with
    /// several columns.
    #[test]
    fn solve_equals_nalgebras_lu_solve_bitwise() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..500 {
            let a = SMatrix::<f64, 5, 5>::from_fn(|_, _| uniform(&mut state));
            let r = SMatrix::<f64, 5, 8>::from_fn(|_, _| uniform(&mut state) * 1e3);
            let all = [0, 1, 2, 3, 4];
            let ours = MassFactor::<5, 5>::new(&a, &all, &all).solve(&r, &[], &all, &all);
            let theirs = a.lu().solve(&r).expect("a random matrix is regular");
            for (x, y) in ours.iter().zip(theirs.iter()) {
                assert_eq!(x.to_bits(), y.to_bits(), "{ours} vs {theirs}");
            }
        }
    }

    /// `solve_negated(R)` is `solve(−R)` bit for bit, with kinematic rows (signed zeros
    /// included: the ESTM's Jacobian has −0 entries).
    #[test]
    fn solve_negated_is_the_solve_of_the_negation_bitwise() {
        let mut state = 0x5851_f42d_4c95_7f2d_u64;
        let (unit, rows, cols) = ([(0, 2), (3, 0)], [1, 2, 4], [1, 3, 4]);
        for _ in 0..200 {
            let mut a = SMatrix::<f64, 5, 5>::from_fn(|_, _| uniform(&mut state));
            a.set_row(
                0,
                &SMatrix::<f64, 1, 5>::from_row_slice(&[0.0, 0.0, 1.0, 0.0, 0.0]),
            );
            a.set_row(
                3,
                &SMatrix::<f64, 1, 5>::from_row_slice(&[1.0, 0.0, 0.0, 0.0, 0.0]),
            );
            let mut r = SMatrix::<f64, 5, 4>::from_fn(|_, _| uniform(&mut state));
            r[(0, 1)] = 0.0;
            r[(3, 2)] = -0.0;
            let f = MassFactor::<5, 3>::new(&a, &rows, &cols);
            let (neg, of_neg) = (
                f.solve_negated(&r, &unit, &rows, &cols),
                f.solve(&-r, &unit, &rows, &cols),
            );
            for (x, y) in neg.iter().zip(of_neg.iter()) {
                assert_eq!(x.to_bits(), y.to_bits(), "{neg} vs {of_neg}");
            }
        }
    }

    /// A zero pivot (a singular block) gives NaN everywhere, as nalgebra's `None` does in the
    /// block solve, and a factor made once solves many right-hand sides as fresh ones do.
    #[test]
    fn singular_block_gives_nan_and_a_factor_is_reusable() {
        let mut a = SMatrix::<f64, 3, 3>::identity();
        a[(2, 2)] = 0.0;
        let f = MassFactor::<3, 2>::new(&a, &[1, 2], &[1, 2]);
        let x = f.solve(
            &SMatrix::<f64, 3, 1>::repeat(1.0),
            &[(0, 0)],
            &[1, 2],
            &[1, 2],
        );
        assert!(x.iter().all(|v| v.is_nan()));
        let mut state = 7_u64;
        let a = SMatrix::<f64, 4, 4>::from_fn(|_, _| uniform(&mut state));
        let f = MassFactor::<4, 4>::new(&a, &[0, 1, 2, 3], &[0, 1, 2, 3]);
        for _ in 0..10 {
            let r = SMatrix::<f64, 4, 3>::from_fn(|_, _| uniform(&mut state));
            let once = f.solve(&r, &[], &[0, 1, 2, 3], &[0, 1, 2, 3]);
            let fresh = solve_mass::<4, 4, 3>(&a, &r, &[], &[0, 1, 2, 3], &[0, 1, 2, 3]);
            assert_eq!(once, fresh);
            assert!((a * once - r).abs().max() < 1e-10);
        }
    }

    /// A mass matrix with unit rows `e_2ᵀ` (row 0) and `e_0ᵀ` (row 3), as a model with two
    /// kinematic equations written first and last: the block solve equals the full LU solve,
    /// and a singular block gives NaN, not a wrong number.
    #[test]
    fn block_solve_equals_the_full_solve() {
        let mut state = 0x2545_f491_u64;
        let mut uniform = move || uniform(&mut state);
        for _ in 0..200 {
            let mut a = SMatrix::<f64, 5, 5>::from_fn(|_, _| uniform());
            a.set_row(
                0,
                &SMatrix::<f64, 1, 5>::from_row_slice(&[0.0, 0.0, 1.0, 0.0, 0.0]),
            );
            a.set_row(
                3,
                &SMatrix::<f64, 1, 5>::from_row_slice(&[1.0, 0.0, 0.0, 0.0, 0.0]),
            );
            let r = SMatrix::<f64, 5, 2>::from_fn(|_, _| uniform());
            let full = a.lu().solve(&r).unwrap();
            let block = solve_mass::<5, 3, 2>(&a, &r, &[(0, 2), (3, 0)], &[1, 2, 4], &[1, 3, 4]);
            let scale = full.abs().max().max(1.0);
            assert!(
                (full - block).abs().max() <= 1e-12 * scale,
                "{full} vs {block}"
            );
        }
        let mut a = SMatrix::<f64, 3, 3>::identity();
        a[(2, 2)] = 0.0;
        let x = solve_mass::<3, 2, 1>(&a, &SVector::repeat(1.0), &[(0, 0)], &[1, 2], &[1, 2]);
        assert!(x.iter().all(|v| v.is_nan()));
    }

    /// Guards issue 9 item 3: with every row of `A` a unit row there is no block left, and the
    /// solve must read `X` off `R` (permuted by the unit columns) instead of panicking in a
    /// 0 × 0 LU.
    #[test]
    fn solve_mass_with_only_unit_rows_does_not_panic() {
        let a = SMatrix::<f64, 1, 1>::identity();
        let x = solve_mass::<1, 0, 1>(&a, &SVector::from([-2.5]), &[(0, 0)], &[], &[]);
        assert_eq!(x[0], -2.5);
        // Rows e_1ᵀ, e_2ᵀ, e_0ᵀ: X_c = R_i for each (i, c).
        let mut a = SMatrix::<f64, 3, 3>::zeros();
        a[(0, 1)] = 1.0;
        a[(1, 2)] = 1.0;
        a[(2, 0)] = 1.0;
        let r = SMatrix::<f64, 3, 2>::from_row_slice(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let x = solve_mass::<3, 0, 2>(&a, &r, &[(0, 1), (1, 2), (2, 0)], &[], &[]);
        assert_eq!(x, a.lu().solve(&r).unwrap());
        assert_eq!(x.row(1), r.row(0));
    }
}
