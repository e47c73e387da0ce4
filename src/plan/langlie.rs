//! Langlie's one-shot method.
//!
//! Source: H. J. Langlie, "A reliability test method for 'one-shot' items", Aeronutronic
//! publication U-1792 (1962), as restated by Young & Easterling (1994) and in MIL-STD-331:
//! the test runs between lower and upper stimulus limits `L < U` (here the start's bracket).
//! The first shot is at `(L + U) / 2`. After shot `n`, count back from shot `n` to the latest
//! shot `p < n` such that shots `p..=n` hold equally many events and non-events; if there is one,
//! the next stimulus is `(x_n + x_p) / 2`; if there is none, it is `(x_n + U) / 2` after a
//! non-event and `(x_n + L) / 2` after an event.
//!
//! Extension (ours, so that a wrong bracket is left, as it must be when the model is wrong by more
//! than the prior width): Langlie's stimuli are means of earlier stimuli and the limits, so they
//! never leave `[L, U]`. While every shot so far has had the same outcome, from the third such
//! shot on the limit the run points to moves out by `(U - L) / 2` per shot: after `k >= 3`
//! non-events only, `U_k = U + (k - 2) (U - L) / 2` (events: `L_k = L - (k - 2) (U - L) / 2`).
//! The limits reached when the run ends stay. A series with both outcomes in its first two shots
//! is exactly Langlie's.

use super::{Method, SequentialDesign, Shot, Start, Step};

/// Langlie's design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Langlie {
    /// The limits `L = start.low`, `U = start.high`.
    pub start: Start,
}

impl Langlie {
    /// A Langlie design from a start.
    pub fn new(start: Start) -> Self {
        Self { start }
    }

    /// The limits `(L, U)` after the extension for an opening run of equal outcomes.
    pub fn limits(&self, history: &[Shot]) -> (f64, f64) {
        let (l, u) = (self.start.low, self.start.high);
        let Some(first) = history.first() else {
            return (l, u);
        };
        let run = history
            .iter()
            .take_while(|s| s.event == first.event)
            .count();
        let shift = run.saturating_sub(2) as f64 * 0.5 * (u - l);
        if first.event {
            (l - shift, u)
        } else {
            (l, u + shift)
        }
    }
}

impl SequentialDesign for Langlie {
    fn method(&self) -> Method {
        Method::Langlie
    }

    fn prior(&self) -> super::posterior::Prior {
        super::weak_prior(&self.start)
    }

    fn next_stimulus(&self, history: &[Shot]) -> Step {
        let Some(last) = history.last() else {
            return Step {
                stimulus: self.start.clamp(self.start.mid()),
                phase: "langlie",
            };
        };
        let n = history.len();
        let mut balance = 0i64;
        let mut partner = None;
        for p in (0..n).rev() {
            balance += if history[p].event { 1 } else { -1 };
            if p < n - 1 && balance == 0 {
                partner = Some(history[p].stimulus);
                break;
            }
        }
        let (low, high) = self.limits(history);
        let other = match partner {
            Some(x) => x,
            None if last.event => low,
            None => high,
        };
        Step {
            stimulus: self.start.clamp(0.5 * (last.stimulus + other)),
            phase: "langlie",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_traced_sequence() {
        // Hand-traced from the rule in the header, L = 40, U = 80 (N = non-event, E = event):
        // x1 = 60 N -> no balanced run: (60 + 80)/2 = 70
        // x2 = 70 E -> shots 1..2 balanced: (70 + 60)/2 = 65
        // x3 = 65 E -> none balanced: (65 + 40)/2 = 52.5
        // x4 = 52.5 N -> shots 3..4: (52.5 + 65)/2 = 58.75
        // x5 = 58.75 E -> shots 4..5: (58.75 + 52.5)/2 = 55.625
        // x6 = 55.625 N -> shots 5..6: (55.625 + 58.75)/2 = 57.1875
        // x7 = 57.1875 N -> 6..7 NN, 5..7 ENN, 4..7 NENN, 3..7 ENENN, 2..7 EENENN balanced:
        //      (57.1875 + 70)/2 = 63.59375
        let l = Langlie::new(Start::new(40.0, 80.0, 3.0).unwrap());
        let outcomes = [false, true, true, false, true, false, false];
        let expected = [60.0, 70.0, 65.0, 52.5, 58.75, 55.625, 57.1875, 63.59375];
        let mut h = Vec::new();
        for (k, &y) in outcomes.iter().enumerate() {
            let x = l.next_stimulus(&h).stimulus;
            assert_eq!(x, expected[k], "shot {}", k + 1);
            h.push(Shot {
                stimulus: x,
                event: y,
            });
        }
        assert_eq!(l.next_stimulus(&h).stimulus, expected[7]);
    }

    #[test]
    fn an_opening_run_of_equal_outcomes_leaves_the_bracket() {
        // Hand-traced, L = 54, U = 70 (width 16), only non-events: 62, then (62 + 70)/2 = 66,
        // (66 + 70)/2 = 68; after the third non-event U = 70 + 8 = 78: (68 + 78)/2 = 73, then
        // U = 86: (73 + 86)/2 = 79.5, beyond the bracket. Only events mirror it.
        let l = Langlie::new(Start::new(54.0, 70.0, 3.0).unwrap());
        // Fires the expected stimuli in turn, each with the same outcome.
        let fire = |expected: [f64; 5], event: bool| {
            let mut h = Vec::new();
            for x_expected in expected {
                let x = l.next_stimulus(&h).stimulus;
                assert_eq!(x, x_expected);
                h.push(Shot { stimulus: x, event });
            }
            h
        };
        let h = fire([62.0, 66.0, 68.0, 73.0, 79.5], false);
        assert_eq!(l.limits(&h), (54.0, 70.0 + 3.0 * 8.0));
        fire([62.0, 58.0, 56.0, 51.0, 44.5], true);
        // The run ended: the limits reached stay (here U after two non-events: unchanged).
        let h = [
            Shot {
                stimulus: 62.0,
                event: false,
            },
            Shot {
                stimulus: 66.0,
                event: false,
            },
            Shot {
                stimulus: 68.0,
                event: false,
            },
            Shot {
                stimulus: 73.0,
                event: true,
            },
        ];
        assert_eq!(l.limits(&h), (54.0, 78.0));
    }
}
