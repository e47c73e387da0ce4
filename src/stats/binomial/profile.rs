//! Profile-likelihood intervals of a binary regression (method in the parent module's docs):
//! the objective maximised under one linear constraint on the coefficients, and the search for
//! the values where the likelihood-ratio statistic crosses the chi-squared bound. Owns no
//! fitting of its own: the maximiser is the parent's.

use super::{maximise, Problem, Subspace};
use nalgebra::{DMatrix, DVector};
use statrs::distribution::{ContinuousCDF, Normal};

/// A fit's data and maximum, kept for its profile intervals.
#[derive(Debug, Clone)]
pub(super) struct Profile {
    /// The data on the centred and scaled columns, and the objective maximised.
    pub(super) problem: Problem,
    /// Coefficients on the original scale = `transform` x coefficients on the scaled columns.
    pub(super) transform: DMatrix<f64>,
    /// The estimate on the scaled columns.
    pub(super) estimate: DVector<f64>,
    /// The objective there.
    pub(super) maximum: f64,
}

/// `chi2_1(level)`, the squared normal quantile.
fn chi2_bound(level: f64) -> f64 {
    Normal::new(0.0, 1.0)
        .expect("the standard normal has valid parameters")
        .inverse_cdf(0.5 + level / 2.0)
        .powi(2)
}

impl Profile {
    /// The standard deviation of the stimulus column (its scale).
    pub(super) fn stimulus_scale(&self) -> f64 {
        1.0 / self.transform[(1, 1)]
    }

    /// The objective maximised over the coefficients (original scale) with `u' beta = t`.
    pub(super) fn constrained(&self, u: &DVector<f64>, t: f64) -> f64 {
        // u' T b = t on the scaled columns.
        let r = self.transform.tr_mul(u);
        let s = Subspace::constraint(&r, t);
        let start = s.coordinates(&self.estimate);
        let q = start.len();
        let m = maximise(&self.problem, &s, start);
        if m.converged {
            return m.value;
        }
        // Far from the estimate the curve may saturate: start again from flat slopes.
        m.value
            .max(maximise(&self.problem, &s, DVector::zeros(q)).value)
    }

    /// The profile interval of coefficient `j` (original scale) around its estimate.
    pub(super) fn term_interval(
        &self,
        j: usize,
        estimate: f64,
        std_error: f64,
        level: f64,
    ) -> (Option<f64>, Option<f64>) {
        if !(std_error.is_finite() && std_error > 0.0) {
            return (None, None);
        }
        let mut u = DVector::zeros(self.estimate.len());
        u[j] = 1.0;
        let crit = chi2_bound(level);
        let excess = |t: f64| 2.0 * (self.maximum - self.constrained(&u, t)) - crit;
        (
            bound(&excess, estimate, 0.5 * std_error, -1.0),
            bound(&excess, estimate, 0.5 * std_error, 1.0),
        )
    }

    /// The profile interval of the stimulus `x` with `b0 + b1 x + c'z = eta` (the curve forced
    /// through probability `F(eta)` at x), around its estimate `x_hat`.
    pub(super) fn critical_interval(
        &self,
        eta: f64,
        z: &[f64],
        x_hat: f64,
        step: f64,
        level: f64,
    ) -> (Option<f64>, Option<f64>) {
        let crit = chi2_bound(level);
        let excess = |x: f64| {
            let mut u = vec![1.0, x];
            u.extend_from_slice(z);
            2.0 * (self.maximum - self.constrained(&DVector::from_vec(u), eta)) - crit
        };
        (
            bound(&excess, x_hat, step, -1.0),
            bound(&excess, x_hat, step, 1.0),
        )
    }
}

/// The root of `excess` on the side `dir` of `centre` (where it is negative): steps of `step0`
/// doubling outwards until it turns positive, then the Illinois variant of regula falsi to a
/// relative 1e-12. None (open) when it stays negative 2e4 steps out.
fn bound(excess: &dyn Fn(f64) -> f64, centre: f64, step0: f64, dir: f64) -> Option<f64> {
    let (mut lo, mut f_lo) = (centre, excess(centre));
    let mut step = step0;
    let (mut hi, mut f_hi) = loop {
        let outer = centre + dir * step;
        let f = excess(outer);
        if f > 0.0 {
            break (outer, f);
        }
        if f.is_nan() || step > 2e4 * step0 {
            return None;
        }
        (lo, f_lo) = (outer, f);
        step *= 2.0;
    };
    // lo: excess <= 0, hi: excess > 0.
    let mut side = 0;
    for _ in 0..200 {
        let tol = 1e-12 * (1.0 + lo.abs().max(hi.abs()));
        if (hi - lo).abs() <= tol {
            break;
        }
        let mut x = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        if !(x - lo.min(hi) > 0.0 && hi.max(lo) - x > 0.0) {
            x = 0.5 * (lo + hi);
        }
        let f = excess(x);
        if f.is_nan() {
            return None;
        }
        if f > 0.0 {
            (hi, f_hi) = (x, f);
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        } else {
            (lo, f_lo) = (x, f);
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        }
        if f == 0.0 {
            return Some(x);
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_finds_the_root_of_a_parabola() {
        // excess(t) = t^2 - 2 crosses zero at +- sqrt 2.
        let f = |t: f64| t * t - 2.0;
        let r = bound(&f, 0.0, 0.1, 1.0).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-12, "{r}");
        let l = bound(&f, 0.0, 0.1, -1.0).unwrap();
        assert!((l + 2f64.sqrt()).abs() < 1e-12, "{l}");
        // Never positive: open.
        assert_eq!(bound(&|_| -1.0, 0.0, 0.1, 1.0), None);
    }
}
