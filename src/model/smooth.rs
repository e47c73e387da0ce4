//! Smooth switches shared by the force law and the tunnel contact (kept apart from both so that
//! neither imports the other for them).

/// C1 smooth step: 0 for x <= 0, 1 for x >= 1, 3x^2 - 2x^3 between.
#[inline]
pub fn smoothstep(x: f64) -> f64 {
    // Branch-free: at the clamped ends the polynomial gives exactly 0 and 1.
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}
