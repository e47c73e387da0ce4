//! Profile-likelihood intervals of a binary regression (method in the parent module's docs):
//! the objective maximised under one linear constraint on the coefficients, and the search for
//! the values where the likelihood-ratio statistic crosses the chi-squared bound (or why an
//! end is open). Owns the multi-start of the constrained maximisation; the Newton maximiser
//! itself is the parent's.

use super::{maximise, Maximum, Objective, Problem, Subspace};
use nalgebra::{DMatrix, DVector};
use statrs::distribution::{ContinuousCDF, Normal};
use std::cell::RefCell;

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

/// One end of a profile interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum End {
    /// The likelihood-ratio statistic crosses the bound here.
    At(f64),
    /// It stays below the bound out to `limit` (the interval is open on that side within it).
    Open { limit: f64 },
    /// The constrained maximum could not be evaluated at this value.
    Failed { at: f64 },
}

impl End {
    /// The end's value (None when open or failed).
    pub(super) fn value(self) -> Option<f64> {
        match self {
            End::At(v) => Some(v),
            End::Open { .. } | End::Failed { .. } => None,
        }
    }

    /// Why there is no value, in the user's words (None when there is one).
    pub(super) fn note(self, side: &str) -> Option<String> {
        match self {
            End::At(_) => None,
            End::Open { limit } => Some(format!(
                "{side} end open: the likelihood-ratio statistic stays below the bound out to \
                 {limit}, the search's limit"
            )),
            End::Failed { at } => Some(format!(
                "{side} end not found: the constrained maximum could not be evaluated at {at}"
            )),
        }
    }
}

impl Profile {
    /// The standard deviation of the stimulus column (its scale).
    pub(super) fn stimulus_scale(&self) -> f64 {
        1.0 / self.transform[(1, 1)]
    }

    /// The objective maximised over the coefficients (original scale) with `u' beta = t`.
    #[cfg(test)]
    pub(super) fn constrained(&self, u: &DVector<f64>, t: f64) -> f64 {
        self.constrained_from(u, t, &RefCell::new(None))
    }

    /// [`Profile::constrained`], also started from `warm` (the maximiser at the previous point
    /// of the same profile, scaled coefficients), which it then holds the new maximiser.
    ///
    /// The constrained objective can have several local maxima under Firth (the cloglog
    /// penalised likelihood of a separated set has two along the separating direction), and
    /// far out it runs along a flat ridge: the best of safeguarded Newton runs from several
    /// starts is kept: the warm start, the estimate, the estimate scaled onto the constraint
    /// (along the ray through it), that ray's points at half and twice the scale, and zero.
    /// The likelihood (concave for these links) is maximised from the estimate, and from zero
    /// when that does not converge.
    fn constrained_from(
        &self,
        u: &DVector<f64>,
        t: f64,
        warm: &RefCell<Option<DVector<f64>>>,
    ) -> f64 {
        // u' T b = t on the scaled columns.
        let r = self.transform.tr_mul(u);
        let s = Subspace::constraint(&r, t);
        let mut starts = vec![s.coordinates(&self.estimate)];
        if self.problem.objective == Objective::Firth {
            starts.extend(warm.borrow().as_ref().map(|b| s.coordinates(b)));
            let along = r.dot(&self.estimate);
            let scale = t / along;
            if scale.is_finite() && scale > 0.0 {
                for f in [1.0, 0.5, 2.0] {
                    starts.push(s.coordinates(&(&self.estimate * (f * scale))));
                }
            }
            starts.push(DVector::zeros(self.estimate.len() - 1));
        }
        let mut found: Vec<Maximum> = starts
            .into_iter()
            .map(|start| maximise(&self.problem, &s, start))
            .collect();
        if !found.iter().any(|m| m.converged) {
            // Far from the estimate the curve may saturate: start again from flat slopes.
            found.push(maximise(
                &self.problem,
                &s,
                DVector::zeros(self.estimate.len() - 1),
            ));
        }
        let best = found
            .into_iter()
            .filter(|m| m.value.is_finite())
            .max_by(|a, b| a.value.total_cmp(&b.value));
        match best {
            Some(m) => {
                *warm.borrow_mut() = Some(m.beta);
                m.value
            }
            None => f64::NAN,
        }
    }

    /// The profile interval of coefficient `j` (original scale) around its estimate.
    pub(super) fn term_interval(
        &self,
        j: usize,
        estimate: f64,
        std_error: f64,
        level: f64,
    ) -> (End, End) {
        if !(std_error.is_finite() && std_error > 0.0) {
            return (End::Failed { at: estimate }, End::Failed { at: estimate });
        }
        let mut u = DVector::zeros(self.estimate.len());
        u[j] = 1.0;
        let crit = chi2_bound(level);
        let side = |dir: f64| {
            let warm = RefCell::new(None);
            let excess = |t: f64| 2.0 * (self.maximum - self.constrained_from(&u, t, &warm)) - crit;
            bound(&excess, estimate, 0.5 * std_error, dir)
        };
        (side(-1.0), side(1.0))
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
    ) -> (End, End) {
        let crit = chi2_bound(level);
        let side = |dir: f64| {
            let warm = RefCell::new(None);
            let excess = |x: f64| {
                let mut u = vec![1.0, x];
                u.extend_from_slice(z);
                let value = self.constrained_from(&DVector::from_vec(u), eta, &warm);
                2.0 * (self.maximum - value) - crit
            };
            bound(&excess, x_hat, step, dir)
        };
        (side(-1.0), side(1.0))
    }
}

/// The root of `excess` on the side `dir` of `centre` (where it is negative): steps of `step0`
/// doubling outwards until it turns positive (a bracket), then the Illinois variant of regula
/// falsi, safeguarded by bisection, to a relative 1e-12. Open when it stays negative 10^4
/// steps out (2^14 doublings); failed where it cannot be evaluated (NaN).
fn bound(excess: &dyn Fn(f64) -> f64, centre: f64, step0: f64, dir: f64) -> End {
    let (mut lo, mut f_lo) = (centre, excess(centre));
    let mut step = step0;
    let (mut hi, mut f_hi) = loop {
        let outer = centre + dir * step;
        let f = excess(outer);
        if f > 0.0 {
            break (outer, f);
        }
        if f.is_nan() {
            return End::Failed { at: outer };
        }
        if step > 1e4 * step0 {
            return End::Open { limit: outer };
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
            return End::Failed { at: x };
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
            return End::At(x);
        }
    }
    End::At(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bound_finds_the_root_of_a_parabola() {
        // excess(t) = t^2 - 2 crosses zero at +- sqrt 2.
        let f = |t: f64| t * t - 2.0;
        let r = bound(&f, 0.0, 0.1, 1.0).value().unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-12, "{r}");
        let l = bound(&f, 0.0, 0.1, -1.0).value().unwrap();
        assert!((l + 2f64.sqrt()).abs() < 1e-12, "{l}");
        // Never positive: open, with the limit searched (0.1 doubled 2^14 times: 1638.4);
        // not defined: failed where it was evaluated.
        assert_eq!(bound(&|_| -1.0, 0.0, 0.1, 1.0), End::Open { limit: 1638.4 });
        assert_eq!(
            bound(&|t| if t > 0.35 { f64::NAN } else { -1.0 }, 0.0, 0.1, 1.0),
            End::Failed { at: 0.4 }
        );
    }
}
