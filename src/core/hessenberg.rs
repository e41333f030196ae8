//! Householder reduction to upper Hessenberg form for the compact eigen-solver of
//! [`super::schur`]: the Martin–Wilkinson `orthes` of EISPACK/JAMA, statement by statement as
//! before it moved here, with the loop over the reduced columns unrolled for the orders up to
//! [`UNROLLED`]: each column step is inlined with its column index a constant, so that every
//! inner loop has a constant trip count (fully unrolled, no bounds checks). The arithmetic and
//! its order are unchanged, so the result is bit for bit that of the rolled loop.

use super::lanes::{Diverged, Real};

/// The largest order whose column steps are unrolled (the shipped models have 4 to 9 states).
pub(crate) const UNROLLED: usize = 8;

/// `H = QᵀAQ` in place in the row-major `n × n` block `h` (`N`: the order as a constant, or
/// `0` for any order `n`), with the reflectors' leading entries in `ort` and `f` as scratch
/// (both of length `n`); with vectors, `Q` (column-major) into `v`. The reflector of column
/// `m − 1` is `P_m = I − u uᵀ / (u_m h_{m,m−1})`-scaled as in EISPACK, `u = (ort_m,
/// h_{m+1,m−1}, …, h_{n−1,m−1})`, and `Q = P₁ ⋯ P_{n−2}`.
#[inline(always)]
pub(crate) fn orthes<T: Real, const N: usize>(
    h: &mut [T],
    ort: &mut [T],
    f: &mut [T],
    v: &mut [T],
    n: usize,
    with_vectors: bool,
) -> Result<(), Diverged> {
    let n = if N == 0 { n } else { N };
    let high = n.saturating_sub(1);
    let (h, ort, f) = (&mut h[..n * n], &mut ort[..n], &mut f[..n]);
    let unrolled = N != 0 && N <= UNROLLED;
    if unrolled {
        macro_rules! steps {
            ($($m:literal)*) => { $( if $m < high { reduce::<T, N>(h, ort, f, $m)?; } )* };
        }
        steps!(1 2 3 4 5 6);
    } else {
        for m in 1..high {
            reduce::<T, N>(h, ort, f, m)?;
        }
    }
    if !with_vectors {
        return Ok(());
    }
    let v = &mut v[..n * n];
    v.fill(T::splat(0.0));
    for i in 0..n {
        v[i * n + i] = T::splat(1.0); // (diagonal: the same in either layout)
    }
    if unrolled {
        macro_rules! steps {
            ($($m:literal)*) => { $( if $m < high { accumulate::<T, N>(h, ort, v, $m)?; } )* };
        }
        steps!(6 5 4 3 2 1);
    } else {
        for m in (1..high).rev() {
            accumulate::<T, N>(h, ort, v, m)?;
        }
    }
    Ok(())
}

/// One column step of the reduction: the reflector annihilating `h[m + 1.., m − 1]`, applied
/// from both sides. The loops run along rows of `h`, contiguous slices.
#[inline(always)]
fn reduce<T: Real, const N: usize>(
    h: &mut [T],
    ort: &mut [T],
    f: &mut [T],
    m: usize,
) -> Result<(), Diverged> {
    let n = ort.len();
    let high = n - 1;
    let zero = T::splat(0.0);
    let mut scale = zero;
    for i in m..=high {
        scale += h[i * n + m - 1].abs();
    }
    if T::decide(scale.eq(zero))? {
        return Ok(());
    }
    let mut hh = zero;
    for i in (m..=high).rev() {
        ort[i] = h[i * n + m - 1] / scale;
        hh += ort[i] * ort[i];
    }
    let g = T::select(ort[m].gt(zero), -hh.sqrt(), hh.sqrt());
    hh -= ort[m] * g;
    ort[m] -= g;
    let u = &ort[m..=high];
    // H ← (I − u uᵀ/hh) H on columns m..n: f = uᵀH / hh, accumulated row by row.
    let f = &mut f[m..n];
    f.fill(zero);
    for (i, &o) in (m..=high).zip(u) {
        for (a, &b) in f.iter_mut().zip(&h[i * n + m..(i + 1) * n]) {
            *a += o * b;
        }
    }
    for a in f.iter_mut() {
        *a /= hh;
    }
    for (i, &o) in (m..=high).zip(u) {
        for (x, &a) in h[i * n + m..(i + 1) * n].iter_mut().zip(f.iter()) {
            *x -= a * o;
        }
    }
    // H ← H (I − u uᵀ/hh) on rows 0..=high.
    for i in 0..=high {
        let row = &mut h[i * n + m..=i * n + high];
        let mut dot = zero;
        for (&x, &o) in row.iter().zip(u) {
            dot += o * x;
        }
        let g = dot / hh;
        for (x, &o) in row.iter_mut().zip(u) {
            *x -= g * o;
        }
    }
    ort[m] *= scale;
    h[m * n + m - 1] = scale * g;
    Ok(())
}

/// One step of the accumulation `Q ← P_m Q` (columns of `Q` contiguous).
#[inline(always)]
fn accumulate<T: Real, const N: usize>(
    h: &[T],
    ort: &mut [T],
    v: &mut [T],
    m: usize,
) -> Result<(), Diverged> {
    let n = ort.len();
    let high = n - 1;
    let zero = T::splat(0.0);
    let sub = h[m * n + m - 1];
    if T::decide(sub.eq(zero))? {
        return Ok(());
    }
    for i in m + 1..=high {
        ort[i] = h[i * n + m - 1];
    }
    let u = &ort[m..=high];
    for j in m..=high {
        let col = &mut v[j * n + m..=j * n + high];
        let mut g = zero;
        for (&o, &x) in u.iter().zip(col.iter()) {
            g += o * x;
        }
        // Two divisions avoid a possible underflow.
        let g = (g / u[0]) / sub;
        for (x, &o) in col.iter_mut().zip(u) {
            *x += g * o;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded uniform numbers in `[−1, 1)` (test-support's xorshift generator).
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut rng = ctc_test_support::Rng(seed);
        move || rng.uniform(-1.0, 1.0)
    }

    /// `(h, ort, v)` after the reduction of `a` with the order as the constant `N`.
    fn reduce_with<const N: usize>(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (mut h, mut ort, mut f, mut v) =
            (a.to_vec(), vec![0.0; n], vec![0.0; n], vec![0.0; n * n]);
        orthes::<f64, N>(&mut h, &mut ort, &mut f, &mut v, n, true).unwrap();
        (h, ort, v)
    }

    /// The unrolled reduction (orders 2…8 as constants) is bit for bit the rolled one, on
    /// random matrices and on matrices with zero columns below the subdiagonal (the skipped
    /// steps), and it is a reduction: `Q` orthogonal, `QᵀAQ = H` upper Hessenberg.
    #[test]
    fn unrolled_reduction_is_the_rolled_one_bit_for_bit() {
        let mut uniform = uniform(0x4e55_e1b0);
        for trial in 0..20 {
            for n in 2..=UNROLLED {
                let mut a: Vec<f64> = (0..n * n).map(|_| uniform()).collect();
                if trial % 4 == 3 {
                    // Column 0 zero below the subdiagonal: the first step is skipped.
                    for i in 2..n {
                        a[i * n] = 0.0;
                    }
                }
                let rolled = reduce_with::<0>(&a, n);
                let unrolled = match n {
                    2 => reduce_with::<2>(&a, n),
                    3 => reduce_with::<3>(&a, n),
                    4 => reduce_with::<4>(&a, n),
                    5 => reduce_with::<5>(&a, n),
                    6 => reduce_with::<6>(&a, n),
                    7 => reduce_with::<7>(&a, n),
                    _ => reduce_with::<8>(&a, n),
                };
                assert_eq!(rolled, unrolled, "n = {n}, trial {trial}");
                let (h, _, q) = unrolled;
                // a and h row-major, q column-major: (QᵀAQ)_ij = Σ q_ki a_kl q_lj.
                for i in 0..n {
                    for j in 0..n {
                        let qtq: f64 = (0..n).map(|k| q[i * n + k] * q[j * n + k]).sum();
                        let want = f64::from(u8::from(i == j));
                        assert!((qtq - want).abs() < 1e-14, "QᵀQ at ({i}, {j}): {qtq}");
                        let qaq: f64 = (0..n)
                            .flat_map(|k| (0..n).map(move |l| (k, l)))
                            .map(|(k, l)| q[i * n + k] * a[k * n + l] * q[j * n + l])
                            .sum();
                        let hij = if i > j + 1 { 0.0 } else { h[i * n + j] };
                        assert!((qaq - hij).abs() < 1e-13 * n as f64, "H at ({i}, {j})");
                    }
                }
            }
        }
    }
}
