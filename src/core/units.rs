//! Unit conversions used in reports and plots (the models themselves are in SI units).

/// Kilometres per hour in one metre per second.
pub const KMH_PER_MS: f64 = 3.6;

/// `3.6 · v`: a speed in m/s as km/h.
pub fn kmh(v: f64) -> f64 {
    KMH_PER_MS * v
}
