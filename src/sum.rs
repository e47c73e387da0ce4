//! Neumaier's compensated running sum, the one every stage adds many numbers with. It sits
//! outside the stages because the data stage (per-group velocity sums) comes before the
//! statistics stage and may not import it; [`crate::stats::sum`] re-exports it beside the
//! slice helpers (mean, two-pass variance) built on it.

/// Neumaier's compensated running sum: error independent of the number of terms to first order.
#[derive(Debug, Clone, Copy, Default)]
pub struct NeumaierSum {
    sum: f64,
    comp: f64,
}

impl NeumaierSum {
    /// An empty sum.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one term.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// The compensated total.
    #[inline]
    pub fn total(&self) -> f64 {
        self.sum + self.comp
    }
}
