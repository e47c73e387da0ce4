//! The Bayesian sequential design: the prior on the critical angle is the model's predictive
//! distribution, every next shot is where the expected posterior variance of the critical angle
//! after it is smallest, and the series stops on the posterior interval (the common rule of
//! [`super`]).
//!
//! Prior: `mu ~ N(m, tau^2)` truncated to the stimulus limits, `m` and `tau` the model's
//! predictive mean and sd for the condition (see [`super::prior`]), and the weak
//! `log sigma ~ N(ln sigma_guess, 1)`; without a model, `N(bracket midpoint, half-width^2)`.
//! Next shot: the `x` that minimises `E_y[Var(mu | shots, (x, y))]`, the posterior variance of
//! `mu` expected after one more shot (one-step preposterior analysis on the grid of
//! [`super::posterior`]), searched over the central 99.9 % of the posterior of `mu` widened by
//! the posterior median of sigma. (The expected Fisher information about `mu` alone was tried
//! first: it puts every shot at the median, never learns sigma, and 87 % of its series ran into
//! an 80-shot budget; the variance criterion spreads shots when sigma is what keeps the interval
//! wide.)
//!
//! What a prior can save: the probit information at the median is `0.637 / sigma^2` per shot,
//! so a prior of sd `tau` is worth about `sigma^2 / (0.637 tau^2) = 1.6 (sigma / tau)^2` shots
//! (the bound `ricochet plan compare` prints beside its measured saving).

use super::posterior::{Cache, Posterior, Prior};
use super::{
    decide, gap, posterior_estimate, Method, SequentialDesign, Shot, Start, Step, StopDecision,
    StopRule,
};
use crate::data::binary::Link;

/// The prior's worth in shots at the median: `sigma^2 / (0.637 tau^2)` (probit information
/// `2 / pi` per shot at the median, times `1 / sigma^2`).
pub fn prior_worth_shots(sigma: f64, tau: f64) -> f64 {
    (sigma / tau).powi(2) / (2.0 / std::f64::consts::PI)
}

/// The Bayesian design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bayes {
    /// Limits of the stimulus (and the sigma guess of the prior).
    pub start: Start,
    /// The prior.
    pub prior: Prior,
    /// Link of the curve.
    pub link: Link,
}

/// The prior from a bracket alone: `mu ~ N(midpoint, half-width^2)`.
pub fn bracket_prior(start: &Start) -> Prior {
    Prior::normal(
        start.mid(),
        0.5 * (start.high - start.low),
        start.sigma_guess,
        start.limits,
    )
}

impl Bayes {
    /// A Bayesian design with this prior.
    pub fn new(start: Start, prior: Prior, link: Link) -> Self {
        Self { start, prior, link }
    }

    /// The next step from a posterior.
    fn step_from(&self, post: &Posterior) -> Step {
        let (a, b) = post.interval(0.999);
        let s = post.sigma_median();
        let [lo, hi] = self.start.limits;
        let x = post.least_expected_variance((a - s).max(lo), (b + s).min(hi));
        Step {
            stimulus: self.start.clamp(x),
            phase: "least expected variance",
        }
    }
}

impl SequentialDesign for Bayes {
    fn method(&self) -> Method {
        Method::Bayes
    }

    fn prior(&self) -> Prior {
        self.prior
    }

    fn next_stimulus(&self, history: &[Shot]) -> Step {
        self.step_from(&Posterior::new(history, self.link, &self.prior))
    }

    /// One posterior for both the decision and the next step, from the series' running one.
    fn advance_cached(
        &self,
        history: &[Shot],
        rule: &StopRule,
        _screen: Option<f64>,
        cache: &mut Cache,
    ) -> (StopDecision, Option<Step>) {
        let post = cache.posterior(history, rule.link, &self.prior);
        let both = matches!(gap(history), (Some(_), Some(_)));
        let estimate = (both && rule.interval == super::IntervalMethod::Bayes)
            .then(|| posterior_estimate(history, rule, &post));
        let d = if rule.interval == super::IntervalMethod::Bayes {
            decide(history, rule, estimate)
        } else {
            super::stop_rule(history, rule, &self.prior, None)
        };
        let step = (!d.stop).then(|| {
            if rule.link == self.link {
                self.step_from(&post)
            } else {
                self.next_stimulus(history)
            }
        });
        (d, step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_shot_is_the_prior_mean_and_outcomes_move_it() {
        let start = Start::new(30.0, 89.0, 2.0).unwrap();
        let d = Bayes::new(
            start,
            Prior::normal(62.0, 3.6, 2.0, start.limits),
            Link::Logit,
        );
        let x1 = d.next_stimulus(&[]).stimulus;
        assert!((x1 - 62.0).abs() < 0.05, "{x1}");
        let up = d.next_stimulus(&[Shot {
            stimulus: x1,
            event: false,
        }]);
        let down = d.next_stimulus(&[Shot {
            stimulus: x1,
            event: true,
        }]);
        assert!(up.stimulus > x1 && down.stimulus < x1, "{up:?} {down:?}");
    }

    #[test]
    fn the_prior_worth_is_half_a_shot_at_the_issues_figures() {
        // sigma = 2, tau = 3.6: (2 / 3.6)^2 * pi / 2 = 0.30864 * 1.570796 = 0.48481 shots.
        assert!((prior_worth_shots(2.0, 3.6) - 0.48481).abs() < 1e-4);
    }
}
