//! An equally spaced grid `FROM:TO:N` of parameter values (speeds, sweep values, map axes).

/// `n` equally spaced values from `lo` to `hi`, both included; `n = 1` is the single value
/// `hi` (then `lo = hi`).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The first value.
    pub lo: f64,
    /// The last value.
    pub hi: f64,
    /// How many values (at least 1).
    pub n: usize,
}

impl Grid {
    /// The values, `lo` and `hi` exactly (never past `hi` by rounding); a convex combination
    /// where the step overflows (a span beyond f64).
    pub fn values(&self) -> Vec<f64> {
        if self.n == 1 {
            return vec![self.hi];
        }
        let last = (self.n - 1) as f64;
        let step = (self.hi - self.lo) / last;
        (0..self.n)
            .map(|i| {
                if i + 1 == self.n {
                    self.hi
                } else if step.is_finite() {
                    self.lo + step * i as f64
                } else {
                    // The span is beyond f64; a convex combination of the ends never is.
                    let s = i as f64 / last;
                    self.lo * (1.0 - s) + self.hi * s
                }
            })
            .collect()
    }
}
