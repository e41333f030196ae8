//! Lane arithmetic for the eigen-solver: one algorithm text run on a scalar `f64` or on
//! [`LANES`] independent problems at once ([`L4`], one problem per lane), so that a sweep
//! solves four nearby speeds in lock step with SIMD instructions.
//!
//! Every lane operation is the IEEE operation of `f64` on that lane (no fused multiply-add, no
//! reassociation), so lane `i` of a batched solve is bit for bit the scalar solve of problem
//! `i` — as long as the problems take the same branches. Where the algorithm branches on data,
//! it either selects per lane ([`Real::select`], for a choice between two formulas) or asks
//! [`Real::decide`], which returns [`Diverged`] when the lanes disagree (a different deflation
//! point or iteration count): the caller then solves the problems one by one.

use std::ops::{
    Add, AddAssign, BitAnd, BitOr, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign,
};

/// The lanes of a batch took different branches of the algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Diverged;

/// A real number, or a vector of independent real numbers (lanes), with IEEE `f64` semantics
/// per lane.
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
{
    /// A per-lane truth value.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask>;
    /// The number of lanes.
    const LANES: usize;
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// `|x|` per lane.
    fn abs(self) -> Self;
    /// `√x` per lane.
    fn sqrt(self) -> Self;
    /// `f64::max` per lane.
    fn max(self, other: Self) -> Self;
    /// `self < other` per lane.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self <= other` per lane.
    fn le(self, other: Self) -> Self::Mask;
    /// `self == other` per lane.
    fn eq(self, other: Self) -> Self::Mask;
    /// Per lane, `a` where `mask` holds, else `b`.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether `mask` holds, if it holds in every lane or in none; [`Diverged`] otherwise.
    fn decide(mask: Self::Mask) -> Result<bool, Diverged>;
    /// Whether `mask` holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// Whether `mask` holds in lane `lane`.
    fn lane_holds(mask: Self::Mask, lane: usize) -> bool;
    /// Whether `mask` holds in the first lane (for choices that are valid for every lane
    /// whichever lane makes them, such as a balancing factor).
    fn first(mask: Self::Mask) -> bool;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// `self > other` per lane.
    fn gt(self, other: Self) -> Self::Mask {
        other.lt(self)
    }
    /// `self >= other` per lane.
    fn ge(self, other: Self) -> Self::Mask {
        other.le(self)
    }
    /// `self != other` per lane.
    fn ne(self, other: Self) -> Self::Mask;
    /// Sets lane `i` to `x`.
    fn set_lane(&mut self, i: usize, x: f64);
}

impl Real for f64 {
    type Mask = bool;
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn ne(self, other: Self) -> bool {
        self != other
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn decide(mask: bool) -> Result<bool, Diverged> {
        Ok(mask)
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn first(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn lane_holds(mask: bool, _: usize) -> bool {
        mask
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _: usize, x: f64) {
        *self = x;
    }
}

/// `Real::select(mask, a, b)` for the type `T`, evaluating only the side taken when `T` has one
/// lane (a branch, as the scalar algorithm is written: no needless division or complex
/// division on the single-matrix path), both sides and a blend when it has several.
macro_rules! sel {
    ($t:ty, $mask:expr, $a:expr, $b:expr) => {
        if <$t as $crate::core::lanes::Real>::LANES == 1 {
            if <$t as $crate::core::lanes::Real>::first($mask) {
                $a
            } else {
                $b
            }
        } else {
            <$t as $crate::core::lanes::Real>::select($mask, $a, $b)
        }
    };
}
pub(crate) use sel;

/// [`sel!`] for pairs `(re, im)`.
macro_rules! sel2 {
    ($t:ty, $mask:expr, $a:expr, $b:expr) => {
        if <$t as $crate::core::lanes::Real>::LANES == 1 {
            if <$t as $crate::core::lanes::Real>::first($mask) {
                $a
            } else {
                $b
            }
        } else {
            let (m, (a0, a1), (b0, b1)) = ($mask, $a, $b);
            (
                <$t as $crate::core::lanes::Real>::select(m, a0, b0),
                <$t as $crate::core::lanes::Real>::select(m, a1, b1),
            )
        }
    };
}
pub(crate) use sel2;

/// The number of lanes of [`L4`].
pub(crate) const LANES: usize = 4;

/// Whether this CPU runs [`L4`] arithmetic: x86-64 with AVX (detected once, then cached by
/// the standard library).
pub(crate) fn lanes_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Four independent `f64`, one per problem of a batch, in one AVX register.
///
/// Its arithmetic is AVX instructions (`vaddpd`, `vcmppd`, `vblendvpd`, …), each the IEEE
/// `f64` operation per lane; LLVM's vectoriser left element-wise `[f64; 4]` code mostly in
/// 128-bit halves and scalar pieces, at a third of the speed. **Invariant:** `L4` arithmetic
/// runs only where [`lanes_available`] holds (the batch solver checks it before every solve;
/// the tests check it first). Construction, copies and lane access are plain memory
/// operations and run anywhere.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct L4(pub(crate) [f64; LANES]);

/// Four per-lane truth values (all-ones or all-zeros lanes, AVX's compare result).
#[derive(Clone, Copy, Debug)]
pub(crate) struct M4(L4);

#[cfg(target_arch = "x86_64")]
mod avx {
    //! The AVX instructions behind [`super::L4`]; see its invariant.
    use super::{L4, M4};
    use std::arch::x86_64::{
        __m256d, _CMP_EQ_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _CMP_NEQ_UQ, _CMP_UNORD_Q, _mm256_add_pd,
        _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_div_pd,
        _mm256_max_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_set1_pd,
        _mm256_sqrt_pd, _mm256_sub_pd, _mm256_xor_pd,
    };

    #[inline(always)]
    fn v(x: L4) -> __m256d {
        // SAFETY: `[f64; 4]` and `__m256d` are 32 plain bytes; every bit pattern is valid.
        unsafe { std::mem::transmute::<[f64; 4], __m256d>(x.0) }
    }
    #[inline(always)]
    fn l(x: __m256d) -> L4 {
        // SAFETY: as in `v`.
        L4(unsafe { std::mem::transmute::<__m256d, [f64; 4]>(x) })
    }

    macro_rules! avx {
        ($(#[$doc:meta] pub(crate) fn $name:ident($($a:ident: $t:ty),*) -> $r:ty $body:block)*) => {$(
            #[$doc]
            #[inline(always)]
            pub(crate) fn $name($($a: $t),*) -> $r {
                // SAFETY: `L4`'s invariant: its arithmetic runs only on CPUs with AVX.
                unsafe { $body }
            }
        )*};
    }

    avx! {
        /// `a + b`.
        pub(crate) fn add(a: L4, b: L4) -> L4 { l(_mm256_add_pd(v(a), v(b))) }
        /// `a − b`.
        pub(crate) fn sub(a: L4, b: L4) -> L4 { l(_mm256_sub_pd(v(a), v(b))) }
        /// `a · b`.
        pub(crate) fn mul(a: L4, b: L4) -> L4 { l(_mm256_mul_pd(v(a), v(b))) }
        /// `a / b`.
        pub(crate) fn div(a: L4, b: L4) -> L4 { l(_mm256_div_pd(v(a), v(b))) }
        /// `−a`: the sign bit flipped, as `f64`'s negation.
        pub(crate) fn neg(a: L4) -> L4 { l(_mm256_xor_pd(v(a), _mm256_set1_pd(-0.0))) }
        /// `|a|`: the sign bit cleared, as `f64::abs`.
        pub(crate) fn abs(a: L4) -> L4 { l(_mm256_andnot_pd(_mm256_set1_pd(-0.0), v(a))) }
        /// `√a`.
        pub(crate) fn sqrt(a: L4) -> L4 { l(_mm256_sqrt_pd(v(a))) }
        /// `f64::max` per lane: the larger, the other operand where one is NaN.
        pub(crate) fn max(a: L4, b: L4) -> L4 {
            // vmaxpd(b, a) is a where either is NaN (or both are zero); then b where a is NaN.
            let m = _mm256_max_pd(v(b), v(a));
            l(_mm256_blendv_pd(m, v(b), _mm256_cmp_pd::<_CMP_UNORD_Q>(v(a), v(a))))
        }
        /// `a < b` (false with a NaN).
        pub(crate) fn lt(a: L4, b: L4) -> M4 { M4(l(_mm256_cmp_pd::<_CMP_LT_OQ>(v(a), v(b)))) }
        /// `a <= b` (false with a NaN).
        pub(crate) fn le(a: L4, b: L4) -> M4 { M4(l(_mm256_cmp_pd::<_CMP_LE_OQ>(v(a), v(b)))) }
        /// `a == b` (false with a NaN).
        pub(crate) fn eq(a: L4, b: L4) -> M4 { M4(l(_mm256_cmp_pd::<_CMP_EQ_OQ>(v(a), v(b)))) }
        /// `a != b` (true with a NaN).
        pub(crate) fn ne(a: L4, b: L4) -> M4 { M4(l(_mm256_cmp_pd::<_CMP_NEQ_UQ>(v(a), v(b)))) }
        /// Both masks.
        pub(crate) fn and(a: M4, b: M4) -> M4 { M4(l(_mm256_and_pd(v(a.0), v(b.0)))) }
        /// Either mask.
        pub(crate) fn or(a: M4, b: M4) -> M4 { M4(l(_mm256_or_pd(v(a.0), v(b.0)))) }
        /// `a` where `m`, else `b`.
        pub(crate) fn select(m: M4, a: L4, b: L4) -> L4 { l(_mm256_blendv_pd(v(b), v(a), v(m.0))) }
        /// One bit per lane: bit `i` set where lane `i` of `m` holds.
        pub(crate) fn bits(m: M4) -> i32 { _mm256_movemask_pd(v(m.0)) }
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod avx {
    //! Never run (no lanes off x86-64, see [`super::lanes_available`]); element-wise code so
    //! that the crate builds everywhere.
    use super::{L4, M4};
    fn map2(a: L4, b: L4, f: impl Fn(f64, f64) -> f64) -> L4 {
        L4(std::array::from_fn(|i| f(a.0[i], b.0[i])))
    }
    fn mask(a: L4, b: L4, f: impl Fn(f64, f64) -> bool) -> M4 {
        M4(map2(a, b, |x, y| {
            if f(x, y) {
                f64::from_bits(u64::MAX)
            } else {
                0.0
            }
        }))
    }
    pub(crate) fn add(a: L4, b: L4) -> L4 {
        map2(a, b, |x, y| x + y)
    }
    pub(crate) fn sub(a: L4, b: L4) -> L4 {
        map2(a, b, |x, y| x - y)
    }
    pub(crate) fn mul(a: L4, b: L4) -> L4 {
        map2(a, b, |x, y| x * y)
    }
    pub(crate) fn div(a: L4, b: L4) -> L4 {
        map2(a, b, |x, y| x / y)
    }
    pub(crate) fn neg(a: L4) -> L4 {
        map2(a, a, |x, _| -x)
    }
    pub(crate) fn abs(a: L4) -> L4 {
        map2(a, a, |x, _| x.abs())
    }
    pub(crate) fn sqrt(a: L4) -> L4 {
        map2(a, a, |x, _| x.sqrt())
    }
    pub(crate) fn max(a: L4, b: L4) -> L4 {
        map2(a, b, f64::max)
    }
    pub(crate) fn lt(a: L4, b: L4) -> M4 {
        mask(a, b, |x, y| x < y)
    }
    pub(crate) fn le(a: L4, b: L4) -> M4 {
        mask(a, b, |x, y| x <= y)
    }
    pub(crate) fn eq(a: L4, b: L4) -> M4 {
        mask(a, b, |x, y| x == y)
    }
    pub(crate) fn ne(a: L4, b: L4) -> M4 {
        mask(a, b, |x, y| x != y)
    }
    pub(crate) fn and(a: M4, b: M4) -> M4 {
        M4(map2(a.0, b.0, |x, y| {
            f64::from_bits(x.to_bits() & y.to_bits())
        }))
    }
    pub(crate) fn or(a: M4, b: M4) -> M4 {
        M4(map2(a.0, b.0, |x, y| {
            f64::from_bits(x.to_bits() | y.to_bits())
        }))
    }
    pub(crate) fn select(m: M4, a: L4, b: L4) -> L4 {
        L4(std::array::from_fn(|i| {
            if m.0.0[i].to_bits() != 0 {
                a.0[i]
            } else {
                b.0[i]
            }
        }))
    }
    pub(crate) fn bits(m: M4) -> i32 {
        (0..4)
            .map(|i| i32::from(m.0.0[i].to_bits() != 0) << i)
            .sum()
    }
}

impl M4 {
    /// Lane `i`.
    #[cfg(test)]
    fn get(self, i: usize) -> bool {
        avx::bits(self) & (1 << i) != 0
    }
}

impl BitAnd for M4 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        avx::and(self, o)
    }
}

impl BitOr for M4 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        avx::or(self, o)
    }
}

macro_rules! lane_op {
    ($trait:ident, $fn:ident, $assign:ident, $afn:ident) => {
        impl $trait for L4 {
            type Output = Self;
            #[inline(always)]
            fn $fn(self, o: Self) -> Self {
                avx::$fn(self, o)
            }
        }
        impl $assign for L4 {
            #[inline(always)]
            fn $afn(&mut self, o: Self) {
                *self = avx::$fn(*self, o);
            }
        }
    };
}

lane_op!(Add, add, AddAssign, add_assign);
lane_op!(Sub, sub, SubAssign, sub_assign);
lane_op!(Mul, mul, MulAssign, mul_assign);
lane_op!(Div, div, DivAssign, div_assign);

impl Neg for L4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        avx::neg(self)
    }
}

impl Real for L4 {
    type Mask = M4;
    const LANES: usize = LANES;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        L4([x; LANES])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        avx::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        avx::sqrt(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        avx::max(self, o)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M4 {
        avx::lt(self, o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> M4 {
        avx::le(self, o)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> M4 {
        avx::eq(self, o)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> M4 {
        avx::ne(self, o)
    }
    #[inline(always)]
    fn select(mask: M4, a: Self, b: Self) -> Self {
        avx::select(mask, a, b)
    }
    #[inline(always)]
    fn decide(mask: M4) -> Result<bool, Diverged> {
        match avx::bits(mask) {
            0b1111 => Ok(true),
            0 => Ok(false),
            _ => Err(Diverged),
        }
    }
    #[inline(always)]
    fn all(mask: M4) -> bool {
        avx::bits(mask) == 0b1111
    }
    #[inline(always)]
    fn first(mask: M4) -> bool {
        avx::bits(mask) & 1 != 0
    }
    #[inline(always)]
    fn lane_holds(mask: M4, lane: usize) -> bool {
        avx::bits(mask) & (1 << lane) != 0
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        self.0[i] = x;
    }
}

/// Complex arithmetic over [`Real`] parts, with num-complex's formulas (so that for `f64` it is
/// bit for bit `Complex<f64>`'s operators): the product `(ac − bd) + j(ad + bc)`, the quotient
/// `((ac + bd) + j(bc − ad)) / (c² + d²)`.
pub(crate) mod cx {
    use super::Real;
    use ctc_runtime::nalgebra::Complex;

    /// `re + j im`.
    #[inline(always)]
    pub(crate) fn new<T: Real>(re: T, im: T) -> Complex<T> {
        Complex { re, im }
    }
    /// `x + j0`.
    #[inline(always)]
    pub(crate) fn new_real<T: Real>(x: T) -> Complex<T> {
        new(x, T::splat(0.0))
    }
    /// `a + b`.
    #[inline(always)]
    pub(crate) fn add<T: Real>(a: Complex<T>, b: Complex<T>) -> Complex<T> {
        new(a.re + b.re, a.im + b.im)
    }
    /// `a − b`.
    #[inline(always)]
    pub(crate) fn sub<T: Real>(a: Complex<T>, b: Complex<T>) -> Complex<T> {
        new(a.re - b.re, a.im - b.im)
    }
    /// `a − t` for real `t` (the imaginary part unchanged).
    #[inline(always)]
    pub(crate) fn sub_real<T: Real>(a: Complex<T>, t: T) -> Complex<T> {
        new(a.re - t, a.im)
    }
    /// `−a`.
    #[inline(always)]
    pub(crate) fn neg<T: Real>(a: Complex<T>) -> Complex<T> {
        new(-a.re, -a.im)
    }
    /// `a · b`.
    #[inline(always)]
    pub(crate) fn mul<T: Real>(a: Complex<T>, b: Complex<T>) -> Complex<T> {
        new(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re)
    }
    /// `a · t` for real `t`.
    #[inline(always)]
    pub(crate) fn scale<T: Real>(a: Complex<T>, t: T) -> Complex<T> {
        new(a.re * t, a.im * t)
    }
    /// `a / t` for real `t`.
    #[inline(always)]
    pub(crate) fn unscale<T: Real>(a: Complex<T>, t: T) -> Complex<T> {
        new(a.re / t, a.im / t)
    }
    /// `|a|²`.
    #[inline(always)]
    pub(crate) fn norm_sqr<T: Real>(a: Complex<T>) -> T {
        a.re * a.re + a.im * a.im
    }
    /// `a / b`.
    #[inline(always)]
    pub(crate) fn div<T: Real>(a: Complex<T>, b: Complex<T>) -> Complex<T> {
        let norm = norm_sqr(b);
        new(
            (a.re * b.re + a.im * b.im) / norm,
            (a.im * b.re - a.re * b.im) / norm,
        )
    }
    /// Per lane, `a` where `mask` holds, else `b`.
    #[inline(always)]
    pub(crate) fn select<T: Real>(mask: T::Mask, a: Complex<T>, b: Complex<T>) -> Complex<T> {
        new(T::select(mask, a.re, b.re), T::select(mask, a.im, b.im))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane operation is the scalar operation on that lane, bit for bit, on values that
    /// include signed zeros, subnormals and large magnitudes.
    #[test]
    fn lane_operations_are_the_scalar_ones_bit_for_bit() {
        if !lanes_available() {
            eprintln!("skipped: this CPU has no AVX, so no lanes are used");
            return;
        }
        let mut rng = ctc_test_support::Rng(0x1a9e_5eed);
        let special = [0.0, -0.0, 1e-310, -3e-320, 1e300, -7.5, 2.0, 0.1];
        for trial in 0..500 {
            let pick = |rng: &mut ctc_test_support::Rng, k: usize| {
                if (trial + k).is_multiple_of(5) {
                    special[(trial * 3 + k) % special.len()]
                } else {
                    rng.uniform(-10.0, 10.0) * 10f64.powi((trial % 9) as i32 - 4)
                }
            };
            let a: [f64; LANES] = std::array::from_fn(|k| pick(&mut rng, k));
            let b: [f64; LANES] = std::array::from_fn(|k| pick(&mut rng, k + 7));
            let (x, y) = (L4(a), L4(b));
            for i in 0..LANES {
                let same = |l: L4, s: f64| assert_eq!(l.lane(i).to_bits(), s.to_bits());
                same(x + y, a[i] + b[i]);
                same(x - y, a[i] - b[i]);
                same(x * y, a[i] * b[i]);
                same(x / y, a[i] / b[i]);
                same(-x, -a[i]);
                same(x.abs(), a[i].abs());
                same(x.abs().sqrt(), a[i].abs().sqrt());
                same(Real::max(x, y), a[i].max(b[i]));
                let m = x.lt(y);
                same(L4::select(m, x, y), if a[i] < b[i] { a[i] } else { b[i] });
                assert_eq!(x.le(y).get(i), a[i] <= b[i]);
                assert_eq!(x.eq(y).get(i), a[i] == b[i]);
                assert_eq!(Real::ne(x, y).get(i), a[i] != b[i]);
                assert_eq!(x.lt(y).get(i), a[i] < b[i]);
            }
        }
    }

    /// The complex helpers are num-complex's operators, bit for bit.
    #[test]
    fn complex_helpers_are_num_complexs_operators() {
        use ctc_runtime::nalgebra::Complex;
        let mut rng = ctc_test_support::Rng(0xc0de_c0de);
        for _ in 0..500 {
            let mut draw = || Complex::new(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
            let (a, b) = (draw(), draw());
            let t = a.im;
            let bits = |c: Complex<f64>| (c.re.to_bits(), c.im.to_bits());
            assert_eq!(bits(cx::add(a, b)), bits(a + b));
            assert_eq!(bits(cx::sub(a, b)), bits(a - b));
            assert_eq!(bits(cx::sub_real(a, t)), bits(a - t));
            assert_eq!(bits(cx::neg(a)), bits(-a));
            assert_eq!(bits(cx::mul(a, b)), bits(a * b));
            assert_eq!(bits(cx::scale(a, t)), bits(a * t));
            assert_eq!(bits(cx::scale(a, t)), bits(t * a));
            assert_eq!(bits(cx::unscale(a, t)), bits(a / t));
            assert_eq!(bits(cx::div(a, b)), bits(a / b));
            assert_eq!(cx::norm_sqr(a).to_bits(), a.norm_sqr().to_bits());
        }
    }

    /// `decide` answers only for lanes that agree.
    #[test]
    fn decide_rejects_lanes_that_disagree() {
        assert_eq!(f64::decide(true), Ok(true));
        assert_eq!(f64::decide(false), Ok(false));
        if !lanes_available() {
            eprintln!("skipped: this CPU has no AVX, so no lanes are used");
            return;
        }
        let (x, y) = (L4([1.0, 2.0, 3.0, 4.0]), L4::splat(2.5));
        assert_eq!(L4::decide(x.lt(L4::splat(9.0))), Ok(true));
        assert_eq!(L4::decide(x.gt(L4::splat(9.0))), Ok(false));
        assert_eq!(L4::decide(x.lt(y)), Err(Diverged));
        assert!(L4::all(x.le(L4::splat(4.0))));
        assert!(L4::first(x.lt(y)) && !L4::first(y.lt(x)));
        assert!(!L4::all(x.lt(L4::splat(4.0))));
    }
}
