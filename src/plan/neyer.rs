//! Neyer's D-optimality-based sensitivity test.
//!
//! Source: B. T. Neyer, "A D-optimality-based sensitivity test", Technometrics 36 (1994) 61-70.
//! Inputs: a guessed range `[mu_min, mu_max]` of the 50 % stimulus (the start's bracket) and a
//! guess `sigma_g` of the spread. Three phases, each decided afresh from the history:
//!
//! 1. Bracketing, until both outcomes have occurred: the first shot at `(mu_min + mu_max) / 2`;
//!    while only non-events, `max(mu_max, x_max + 2 sigma_g)`; while only events,
//!    `min(mu_min, x_min - 2 sigma_g)` (the steps of 2 sigma_g beyond the guessed range are our
//!    reading of the paper's expansion rule).
//! 2. Binary search to overlap, while every non-event lies below every event: if the gap between
//!    the highest non-event and the lowest event is at least `sigma_g`, its midpoint; otherwise
//!    `sigma_g` is multiplied by 0.8 and the shot goes to the D-optimal point for
//!    `(mu~, sigma_g)`, `mu~` the maximum-likelihood `mu` with `sigma` fixed at `sigma_g`.
//! 3. D-optimal placement once the outcomes overlap: the shot that maximises the determinant of
//!    the Fisher information of all shots at the current probit maximum-likelihood estimate,
//!    with `mu^` bounded to `[x_min, x_max]` and `sigma^` to at most `x_max - x_min` (as in the
//!    paper, to keep early estimates from throwing the next shot far away).
//!
//! The shrinking `sigma_g` is replayed over the history, so the design needs no stored state.

use super::dopt::{mu_given_sigma, next_d_optimal, probit_mle};
use super::{gap, Method, SequentialDesign, Shot, Start, Step};

/// Neyer's design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neyer {
    /// Guessed range and sigma.
    pub start: Start,
}

impl Neyer {
    /// A Neyer design from a start.
    pub fn new(start: Start) -> Self {
        Self { start }
    }

    /// One decision at a prefix: updates `sigma_g` and, when `compute`, returns the stimulus.
    fn decide(&self, h: &[Shot], sigma_g: &mut f64, compute: bool) -> Option<Step> {
        let s = &self.start;
        if h.is_empty() {
            return Some(Step {
                stimulus: s.clamp(s.mid()),
                phase: "bracketing",
            });
        }
        let x_min = h.iter().map(|v| v.stimulus).fold(f64::INFINITY, f64::min);
        let x_max = h
            .iter()
            .map(|v| v.stimulus)
            .fold(f64::NEG_INFINITY, f64::max);
        let step = |stimulus: f64, phase| {
            Some(Step {
                stimulus: s.clamp(stimulus),
                phase,
            })
        };
        match gap(h) {
            (Some(_), None) => step(s.high.max(x_max + 2.0 * *sigma_g), "bracketing"),
            (None, Some(_)) => step(s.low.min(x_min - 2.0 * *sigma_g), "bracketing"),
            (Some(m0), Some(m1)) if m0 <= m1 => {
                if m1 - m0 >= *sigma_g {
                    step(0.5 * (m0 + m1), "binary search")
                } else {
                    *sigma_g *= 0.8;
                    if !compute {
                        return None;
                    }
                    let mu = mu_given_sigma(h, *sigma_g);
                    step(next_d_optimal(h, mu, *sigma_g), "overlap search")
                }
            }
            _ => {
                if !compute {
                    return None;
                }
                let (mu, sigma) = match probit_mle(h) {
                    Some((mu, sigma)) => (
                        mu.clamp(x_min, x_max),
                        sigma.min(x_max - x_min).max(1e-6 * (1.0 + x_max.abs())),
                    ),
                    // Overlap without an increasing fit (events below non-events): keep sigma_g.
                    None => (mu_given_sigma(h, *sigma_g), *sigma_g),
                };
                step(next_d_optimal(h, mu, sigma), "d-optimal")
            }
        }
    }
}

impl SequentialDesign for Neyer {
    fn method(&self) -> Method {
        Method::Neyer
    }

    fn prior(&self) -> super::posterior::Prior {
        super::weak_prior(&self.start)
    }

    fn next_stimulus(&self, history: &[Shot]) -> Step {
        let mut sigma_g = self.start.sigma_guess;
        for k in 0..history.len() {
            self.decide(&history[..k], &mut sigma_g, false);
        }
        self.decide(history, &mut sigma_g, true)
            .expect("a decision with compute = true always gives a step")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(n: &Neyer, outcomes: &[bool]) -> (Vec<Shot>, Vec<Step>) {
        let mut h = Vec::new();
        let mut steps = Vec::new();
        for &y in outcomes {
            let st = n.next_stimulus(&h);
            steps.push(st);
            h.push(Shot {
                stimulus: st.stimulus,
                event: y,
            });
        }
        steps.push(n.next_stimulus(&h));
        (h, steps)
    }

    #[test]
    fn hand_traced_bracketing_and_binary_search() {
        // Hand-traced from the rules in the header, mu_min = 40, mu_max = 80, sigma_g = 4:
        // x1 = 60 E -> only events: min(40, 60 - 8) = 40
        // x2 = 40 N -> gap [40, 60] = 20 >= 4: 50
        // x3 = 50 N -> gap [50, 60]: 55
        // x4 = 55 E -> gap [50, 55] = 5 >= 4: 52.5
        // x5 = 52.5 E -> gap 2.5 < 4: sigma_g = 3.2, D-optimal for the fixed-sigma MLE.
        let n = Neyer::new(Start::new(40.0, 80.0, 4.0).unwrap());
        let (h, steps) = run(&n, &[true, false, false, true, true]);
        let xs: Vec<f64> = steps.iter().map(|s| s.stimulus).collect();
        assert_eq!(&xs[..5], &[60.0, 40.0, 50.0, 55.0, 52.5]);
        assert_eq!(steps[0].phase, "bracketing");
        assert_eq!(steps[2].phase, "binary search");
        assert_eq!(steps[5].phase, "overlap search");
        let mu = mu_given_sigma(&h, 3.2);
        assert!((50.0..52.5).contains(&mu), "{mu}");
        assert_eq!(xs[5], next_d_optimal(&h, mu, 3.2));
        // Only non-events at first: x2 = max(80, 60 + 8) = 80, then 80 + 8 = 88.
        let (_, steps) = run(&n, &[false, false]);
        assert_eq!(steps[1].stimulus, 80.0);
        assert_eq!(steps[2].stimulus, 88.0);
    }

    #[test]
    fn overlap_switches_to_d_optimal() {
        let n = Neyer::new(Start::new(40.0, 80.0, 4.0).unwrap());
        // Non-events at 40, 50, 56 and events at 52, 55, 60 overlap: phase 3.
        let mut h: Vec<Shot> = [(60.0, true), (40.0, false), (50.0, false), (55.0, true)]
            .iter()
            .map(|&(stimulus, event)| Shot { stimulus, event })
            .collect();
        h.push(Shot {
            stimulus: 52.0,
            event: true,
        });
        h.push(Shot {
            stimulus: 56.0,
            event: false,
        });
        let st = n.next_stimulus(&h);
        assert_eq!(st.phase, "d-optimal");
        let (mu, sigma) = probit_mle(&h).unwrap();
        let expected = next_d_optimal(&h, mu.clamp(40.0, 60.0), sigma.min(20.0));
        assert_eq!(st.stimulus, expected.clamp(0.0, 89.9));
    }
}
