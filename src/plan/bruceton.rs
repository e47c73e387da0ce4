//! Bruceton up-and-down test and the Dixon-Mood estimate.
//!
//! Source: W. J. Dixon and A. M. Mood, "A method for obtaining and analyzing sensitivity data",
//! J. Amer. Statist. Assoc. 43 (1948) 109-126. The first shot is at the start (the bracket's
//! midpoint, which the model seeding puts at the predicted critical angle); after an event
//! (ricochet) the next shot is one step `d` lower, after a non-event one step higher. The step is
//! the start's sigma guess (Dixon and Mood recommend a step near sigma).
//!
//! Dixon-Mood estimate: analyse the less frequent outcome (on a tie, the events). Number its
//! levels `i = 0, 1, ...` from the lowest level where it occurs, with `n_i` occurrences; with
//! `N = sum n_i`, `A = sum i n_i`, `B = sum i^2 n_i`:
//! `mu = x_0 + d (A / N -+ 1/2)` (minus for events, plus for non-events),
//! `sigma = 1.620 d ((N B - A^2) / N^2 + 0.029)`, trusted when `(N B - A^2) / N^2 >= 0.3`.
//! The standard error of `mu` is Dixon and Mood's `G sigma / sqrt N` with their factor `G` taken
//! as 1 (its value when the step is near sigma): an approximation, stated as such.

use super::{Method, SequentialDesign, Shot, Start, Step};
use serde::Serialize;

/// The Bruceton up-and-down design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bruceton {
    /// Where it starts; the step is `start.sigma_guess`.
    pub start: Start,
}

/// The Dixon-Mood estimate of a Bruceton series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DixonMood {
    /// Estimated 50 % stimulus.
    pub mu: f64,
    /// Approximate standard error of `mu` (`sigma / sqrt N`, G = 1).
    pub se_mu: f64,
    /// Estimated sigma of the normal response curve.
    pub sigma: f64,
    /// `(N B - A^2) / N^2`; the sigma formula holds when it is at least 0.3.
    pub m_statistic: f64,
    /// True when `m_statistic >= 0.3`.
    pub sigma_valid: bool,
    /// "events" or "non-events": the outcome analysed.
    pub analysed: &'static str,
    /// N, the count of the analysed outcome.
    pub n: usize,
}

impl Bruceton {
    /// A Bruceton design from a start.
    pub fn new(start: Start) -> Self {
        Self { start }
    }

    /// The step `d`.
    pub fn step(&self) -> f64 {
        self.start.sigma_guess
    }

    /// Dixon-Mood estimate (None until both outcomes have occurred).
    pub fn dixon_mood(&self, history: &[Shot]) -> Option<DixonMood> {
        dixon_mood(history, self.step())
    }
}

/// Dixon-Mood estimate of a series run with step `d` (levels taken from the stimuli themselves).
pub fn dixon_mood(history: &[Shot], d: f64) -> Option<DixonMood> {
    let events = history.iter().filter(|s| s.event).count();
    let non_events = history.len() - events;
    if events == 0 || non_events == 0 || d <= 0.0 {
        return None;
    }
    let use_events = events <= non_events;
    let chosen: Vec<f64> = history
        .iter()
        .filter(|s| s.event == use_events)
        .map(|s| s.stimulus)
        .collect();
    let x0 = chosen.iter().copied().fold(f64::INFINITY, f64::min);
    let (mut n, mut a, mut b) = (0.0_f64, 0.0_f64, 0.0_f64);
    for x in &chosen {
        let i = ((x - x0) / d).round();
        n += 1.0;
        a += i;
        b += i * i;
    }
    let sign = if use_events { -0.5 } else { 0.5 };
    let mu = x0 + d * (a / n + sign);
    let m = (n * b - a * a) / (n * n);
    let sigma = 1.620 * d * (m + 0.029);
    Some(DixonMood {
        mu,
        se_mu: sigma / n.sqrt(),
        sigma,
        m_statistic: m,
        sigma_valid: m >= 0.3,
        analysed: if use_events { "events" } else { "non-events" },
        n: chosen.len(),
    })
}

impl SequentialDesign for Bruceton {
    fn method(&self) -> Method {
        Method::Bruceton
    }

    fn prior(&self) -> super::posterior::Prior {
        super::weak_prior(&self.start)
    }

    fn next_stimulus(&self, history: &[Shot]) -> Step {
        let stimulus = match history.last() {
            None => self.start.clamp(self.start.mid()),
            Some(last) if last.event => self.start.clamp(last.stimulus - self.step()),
            Some(last) => self.start.clamp(last.stimulus + self.step()),
        };
        Step {
            stimulus,
            phase: "up-and-down",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(data: &[(f64, bool)]) -> Vec<Shot> {
        data.iter()
            .map(|&(stimulus, event)| Shot { stimulus, event })
            .collect()
    }

    #[test]
    fn hand_traced_series_and_dixon_mood() {
        // Hand-derived (rules of Dixon & Mood 1948): start 60, step d = 2; E = ricochet (step
        // down), N = no ricochet (step up). Outcomes E N E E N N E N N E N give the stimuli
        // 60 58 60 58 56 58 60 58 60 62 60, and the next shot goes to 62.
        let b = Bruceton::new(Start::new(50.0, 70.0, 2.0).unwrap());
        let outcomes = [
            true, false, true, true, false, false, true, false, false, true, false,
        ];
        let expected = [
            60.0, 58.0, 60.0, 58.0, 56.0, 58.0, 60.0, 58.0, 60.0, 62.0, 60.0, 62.0,
        ];
        let mut h = Vec::new();
        for (k, &y) in outcomes.iter().enumerate() {
            let x = b.next_stimulus(&h).stimulus;
            assert_eq!(x, expected[k], "shot {}", k + 1);
            h.push(Shot {
                stimulus: x,
                event: y,
            });
        }
        assert_eq!(b.next_stimulus(&h).stimulus, expected[11]);
        // Events (5) are rarer than non-events (6): events at 58 (1), 60 (3), 62 (1).
        // i = 0, 1, 2 from 58: N = 5, A = 0 + 3 + 2 = 5, B = 0 + 3 + 4 = 7.
        // mu = 58 + 2 (5/5 - 1/2) = 59; M = (5*7 - 25)/25 = 0.4;
        // sigma = 1.620 * 2 * (0.4 + 0.029) = 1.38996; se = 1.38996 / sqrt 5 = 0.621609.
        let dm = b.dixon_mood(&h).unwrap();
        assert_eq!(dm.analysed, "events");
        assert_eq!(dm.n, 5);
        assert!((dm.mu - 59.0).abs() < 1e-12, "{}", dm.mu);
        assert!((dm.m_statistic - 0.4).abs() < 1e-12);
        assert!((dm.sigma - 1.38996).abs() < 1e-9, "{}", dm.sigma);
        assert!((dm.se_mu - 0.621609).abs() < 1e-6, "{}", dm.se_mu);
        assert!(dm.sigma_valid);
    }

    #[test]
    fn non_events_use_the_plus_sign() {
        // Hand-derived: E at 60, N at 58, E at 60, E at 58: 3 events, 1 non-event, so the
        // non-events are analysed: x0 = 58, N = 1, A = B = 0, mu = 58 + 2 (0 + 1/2) = 59,
        // M = 0 < 0.3 (sigma not trusted).
        let h = series(&[(60.0, true), (58.0, false), (60.0, true), (58.0, true)]);
        let dm = dixon_mood(&h, 2.0).unwrap();
        assert_eq!(dm.analysed, "non-events");
        assert!((dm.mu - 59.0).abs() < 1e-12);
        assert!(!dm.sigma_valid);
        assert!(dixon_mood(&series(&[(60.0, true)]), 2.0).is_none());
    }

    #[test]
    fn steps_are_clamped_to_the_limits() {
        let b = Bruceton::new(Start::new(80.0, 89.0, 4.0).unwrap());
        let h = series(&[(88.0, false)]);
        assert_eq!(b.next_stimulus(&h).stimulus, 89.9);
    }
}
