//! 3pod: the three-phase optimal design of sensitivity experiments.
//!
//! Source: C. F. J. Wu and Y. Tian, "Three-phase optimal design of sensitivity experiments",
//! J. Statist. Plann. Inference 149 (2014) 1-15; phase III is the Robbins-Monro-Joseph (RMJ)
//! procedure of V. R. Joseph, "Efficient Robbins-Monro procedure for binary data", Biometrika
//! 91 (2004) 461-470. Inputs: a guessed range `[mu_lo, mu_hi]` and a guess `sigma_g`.
//!
//! - Phase I, search. I-1: two shots at the quarter points `0.75 mu_lo + 0.25 mu_hi` and
//!   `0.25 mu_lo + 0.75 mu_hi`; while only non-events, step up by 1.5 sigma_g beyond the range
//!   (`max(x_max + 1.5 sigma_g, mu_hi)`), while only events step down likewise. I-2: while
//!   separated, the midpoint of the gap between the highest non-event and the lowest event while
//!   that gap is at least 1.5 sigma_g; below that, `sigma_g` shrinks by 2/3 and the shot goes to
//!   the D-optimal point for `(mu~, sigma_g)`, `mu~` the fixed-sigma maximum-likelihood `mu`
//!   (outside the gap: a shot inside it could never create overlap). I-3: once the outcomes
//!   overlap, two shots at `mu~ -+ sigma_g`. (The shrink factor, the D-optimal point in I-2 and
//!   the I-3 offsets are our simplification of the paper's rules.)
//! - Phase II: `n2` (default 6) D-optimal shots at the probit maximum-likelihood estimate,
//!   bounded as in Neyer's method (see [`super::dopt`]).
//! - Phase III: RMJ towards the quantile `x_p` (default p = 0.5, the critical angle):
//!   with the slope `beta = 1 / sigma^` of the phase II fit and prior `x_p ~ N(x_1, tau_1^2)`,
//!   `nu = sqrt(1 + beta^2 tau^2)`, `b = Phi(Phi^-1(p) / nu)`,
//!   `a = tau^2 beta phi(Phi^-1(p) / nu) / (nu b (1 - b))`, `x_{i+1} = x_i - a (y_i - b)`,
//!   `tau^2 <- tau^2 - a^2 b (1 - b)` (the linear-Bayes update of Joseph 2004). `x_1` is the
//!   fitted `x_p` after phase II, `tau_1` its asymptotic standard error from the information of
//!   the shots so far (our choice of prior).

use super::dopt::{big_phi, information, mu_given_sigma, next_d_optimal, probit_mle};
use super::{gap, Method, SequentialDesign, Shot, Start, Step};
use statrs::distribution::{ContinuousCDF, Normal};

/// The 3pod design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThreePod {
    /// Guessed range and sigma.
    pub start: Start,
    /// Number of phase II (D-optimal) shots.
    pub n2: usize,
    /// Target probability of phase III.
    pub p: f64,
}

/// What the replay carries from one decision to the next.
#[derive(Debug, Clone, Copy)]
struct State {
    sigma_g: f64,
    overlap_at: Option<usize>,
    /// RMJ state: (tau^2, beta).
    rmj: Option<(f64, f64)>,
}

fn norm_pdf(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// One RMJ step: the next stimulus and the new `tau^2` after a shot at `x` with outcome `y`.
pub fn rmj_step(x: f64, y: bool, tau2: f64, beta: f64, p: f64) -> (f64, f64) {
    let q = Normal::new(0.0, 1.0)
        .expect("standard normal")
        .inverse_cdf(p);
    let nu = (1.0 + beta * beta * tau2).sqrt();
    let b = big_phi(q / nu);
    let a = tau2 * beta * norm_pdf(q / nu) / (nu * b * (1.0 - b));
    let y = if y { 1.0 } else { 0.0 };
    (x - a * (y - b), (tau2 - a * a * b * (1.0 - b)).max(0.0))
}

impl ThreePod {
    /// A 3pod design for the 50 % stimulus with six phase II shots.
    pub fn new(start: Start) -> Self {
        Self {
            start,
            n2: 6,
            p: 0.5,
        }
    }

    fn bounded_mle(h: &[Shot]) -> Option<(f64, f64)> {
        let x_min = h.iter().map(|v| v.stimulus).fold(f64::INFINITY, f64::min);
        let x_max = h
            .iter()
            .map(|v| v.stimulus)
            .fold(f64::NEG_INFINITY, f64::max);
        probit_mle(h).map(|(mu, sigma)| {
            (
                mu.clamp(x_min, x_max),
                sigma.min(x_max - x_min).max(1e-6 * (1.0 + x_max.abs())),
            )
        })
    }

    fn decide(&self, h: &[Shot], st: &mut State, compute: bool) -> Option<Step> {
        let s = &self.start;
        let n = h.len();
        let step = |stimulus: f64, phase| {
            Some(Step {
                stimulus: s.clamp(stimulus),
                phase,
            })
        };
        let (m0, m1) = gap(h);
        if st.overlap_at.is_none() {
            if let (Some(m0), Some(m1)) = (m0, m1) {
                if m0 > m1 {
                    st.overlap_at = Some(n);
                }
            }
        }
        let width = s.high - s.low;
        let Some(o) = st.overlap_at else {
            if n == 0 {
                return step(s.low + 0.25 * width, "I-1 search");
            }
            if n == 1 && m0.is_some() != m1.is_some() {
                return step(s.low + 0.75 * width, "I-1 search");
            }
            let x_min = h.iter().map(|v| v.stimulus).fold(f64::INFINITY, f64::min);
            let x_max = h
                .iter()
                .map(|v| v.stimulus)
                .fold(f64::NEG_INFINITY, f64::max);
            return match (m0, m1) {
                (Some(_), None) => step((x_max + 1.5 * st.sigma_g).max(s.high), "I-1 search"),
                (None, Some(_)) => step((x_min - 1.5 * st.sigma_g).min(s.low), "I-1 search"),
                (Some(m0), Some(m1)) => {
                    if m1 - m0 >= 1.5 * st.sigma_g {
                        return step(0.5 * (m0 + m1), "I-2 bracket");
                    }
                    // A shot inside a narrow gap can never create overlap: shrink sigma_g and
                    // shoot at the D-optimal point for the fixed-sigma fit, outside the gap.
                    st.sigma_g *= 2.0 / 3.0;
                    if !compute {
                        return None;
                    }
                    let mu = mu_given_sigma(h, st.sigma_g);
                    step(next_d_optimal(h, mu, st.sigma_g), "I-2 overlap search")
                }
                (None, None) => unreachable!("a non-empty history has an outcome"),
            };
        };
        let k = n - o;
        if k < 2 {
            if !compute {
                return None;
            }
            let mu = mu_given_sigma(h, st.sigma_g);
            let sign = if k == 0 { -1.0 } else { 1.0 };
            return step(mu + sign * st.sigma_g, "I-3 overlap");
        }
        if k < 2 + self.n2 {
            if !compute {
                return None;
            }
            let (mu, sigma) =
                Self::bounded_mle(h).unwrap_or_else(|| (mu_given_sigma(h, st.sigma_g), st.sigma_g));
            return step(next_d_optimal(h, mu, sigma), "II d-optimal");
        }
        // Phase III.
        match st.rmj {
            None => {
                let (mu, sigma) = Self::bounded_mle(h)
                    .unwrap_or_else(|| (mu_given_sigma(h, st.sigma_g), st.sigma_g));
                let q = Normal::new(0.0, 1.0)
                    .expect("standard normal")
                    .inverse_cdf(self.p);
                let m = information(h, mu, sigma);
                let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
                // Var(x_p) = Var(mu) + q^2 Var(sigma) + 2 q Cov, from the inverse information.
                let tau2 = if det > 0.0 {
                    (m[1][1] + q * q * m[0][0] - 2.0 * q * m[0][1]) / det
                } else {
                    sigma * sigma
                };
                st.rmj = Some((tau2.max(1e-12), 1.0 / sigma));
                step(mu + q * sigma, "III rmj")
            }
            Some((tau2, beta)) => {
                let last = h.last().expect("phase III follows shots");
                let (x, tau2) = rmj_step(last.stimulus, last.event, tau2, beta, self.p);
                st.rmj = Some((tau2, beta));
                step(x, "III rmj")
            }
        }
    }
}

impl SequentialDesign for ThreePod {
    fn method(&self) -> Method {
        Method::ThreePod
    }

    fn prior(&self) -> super::posterior::Prior {
        super::weak_prior(&self.start)
    }

    fn next_stimulus(&self, history: &[Shot]) -> Step {
        let mut st = State {
            sigma_g: self.start.sigma_guess,
            overlap_at: None,
            rmj: None,
        };
        for k in 0..history.len() {
            self.decide(&history[..k], &mut st, false);
        }
        self.decide(history, &mut st, true)
            .expect("a decision with compute = true always gives a step")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_traced_phase_one() {
        // Hand-traced from the rules in the header, mu_lo = 40, mu_hi = 80, sigma_g = 4:
        // x1 = 50 N, x2 = 70 N -> only non-events: max(70 + 6, 80) = 80; x3 = 80 N -> 86;
        // x4 = 86 E -> gap [80, 86] = 6 >= 1.5 * 4: midpoint 83.
        let t = ThreePod::new(Start::new(40.0, 80.0, 4.0).unwrap());
        let outcomes = [false, false, false, true];
        let expected = [50.0, 70.0, 80.0, 86.0, 83.0];
        let mut h = Vec::new();
        for (k, &y) in outcomes.iter().enumerate() {
            let st = t.next_stimulus(&h);
            assert_eq!(st.stimulus, expected[k], "shot {}", k + 1);
            h.push(Shot {
                stimulus: st.stimulus,
                event: y,
            });
        }
        let st = t.next_stimulus(&h);
        assert_eq!((st.stimulus, st.phase), (83.0, "I-2 bracket"));
    }

    #[test]
    fn rmj_step_by_hand() {
        // p = 0.5: q = 0, b = 1/2; tau^2 = 4, beta = 0.5: nu = sqrt(1 + 0.25 * 4) = sqrt 2,
        // a = 4 * 0.5 * phi(0) / (sqrt 2 * 0.25) = 2 * 0.3989423 / 0.3535534 = 2.2567583;
        // after an event x = 60 - 2.2567583 * 0.5 = 58.8716208;
        // tau^2 = 4 - 2.2567583^2 * 0.25 = 2.7267605.
        let (x, tau2) = rmj_step(60.0, true, 4.0, 0.5, 0.5);
        assert!((x - 58.8716208).abs() < 1e-6, "{x}");
        assert!((tau2 - 2.7267605).abs() < 1e-6, "{tau2}");
        let (x, _) = rmj_step(60.0, false, 4.0, 0.5, 0.5);
        assert!((x - 61.1283792).abs() < 1e-6, "{x}");
    }
}
