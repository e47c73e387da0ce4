//! D-optimal placement for the normal (probit) response curve, shared by Neyer's method and 3pod.
//!
//! For `P(event | x) = Phi((x - mu) / sigma)` one shot at `x`, with `eta = (x - mu) / sigma`,
//! carries the Fisher information `w(eta) / sigma^2 [[1, eta], [eta, eta^2]]` about `(mu, sigma)`,
//! `w(eta) = phi(eta)^2 / (Phi(eta) (1 - Phi(eta)))`. The next D-optimal shot maximises the
//! determinant of the information of the shots so far plus the new one, evaluated at the current
//! estimate (Neyer 1994, section 3). The maximisation is a grid over `eta` in [-4, 4] (step
//! 0.005) refined by golden-section search, then clamped to the stimulus limits.
//!
//! Also here: the maximum-likelihood `mu` with `sigma` held fixed (Neyer's second phase, where
//! the full estimate does not yet exist), by golden-section search of the concave log-likelihood.

use super::Shot;
use crate::data::binary::{self, Link, Separation};
use statrs::function::erf::erfc;

fn phi(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal CDF.
pub fn big_phi(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// The weight `w(eta) = phi^2 / (Phi (1 - Phi))` of one probit observation.
pub fn weight(eta: f64) -> f64 {
    let p = big_phi(eta);
    let q = big_phi(-eta);
    let d = p * q;
    if d <= 1e-300 {
        0.0
    } else {
        phi(eta).powi(2) / d
    }
}

/// Information matrix (in `(mu, sigma)`) of the shots at the stimuli of `history`.
pub fn information(history: &[Shot], mu: f64, sigma: f64) -> [[f64; 2]; 2] {
    let mut m = [[0.0; 2]; 2];
    for s in history {
        let eta = (s.stimulus - mu) / sigma;
        let w = weight(eta) / (sigma * sigma);
        m[0][0] += w;
        m[0][1] += w * eta;
        m[1][1] += w * eta * eta;
    }
    m[1][0] = m[0][1];
    m
}

/// Determinant of the information with one more shot at `eta`.
fn det_with(m: &[[f64; 2]; 2], eta: f64, sigma: f64) -> f64 {
    det_with_weight(m, eta, weight(eta), sigma)
}

/// [`det_with`] given `weight(eta)`.
fn det_with_weight(m: &[[f64; 2]; 2], eta: f64, weight_eta: f64, sigma: f64) -> f64 {
    let w = weight_eta / (sigma * sigma);
    let a = m[0][0] + w;
    let b = m[0][1] + w * eta;
    let c = m[1][1] + w * eta * eta;
    a * c - b * b
}

/// Cells of the scan of [`best_eta`] on [-4, 4].
const SCAN_STEPS: usize = 1600;

/// The `i`-th point of the scan of [`best_eta`].
fn scan_eta(i: usize) -> f64 {
    -4.0 + 8.0 * i as f64 / SCAN_STEPS as f64
}

/// `weight` at the scan's points, computed once (the scan is the same for every shot; the
/// values are those `weight` gives there, so the scan's result is unchanged).
fn scan_weights() -> &'static [f64] {
    static W: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    W.get_or_init(|| (0..=SCAN_STEPS).map(|i| weight(scan_eta(i))).collect())
}

/// The `eta` of the D-optimal next shot given the information `m` of the shots so far.
pub fn best_eta(m: &[[f64; 2]; 2], sigma: f64) -> f64 {
    let f = |eta: f64| det_with(m, eta, sigma);
    let mut best = (0.0, f64::NEG_INFINITY);
    for (i, &w) in scan_weights().iter().enumerate() {
        let eta = scan_eta(i);
        let v = det_with_weight(m, eta, w, sigma);
        // Ties (symmetric designs) go to the smaller |eta|, then to the lower side.
        if v > best.1 * (1.0 + 1e-12) + 1e-300 {
            best = (eta, v);
        }
    }
    // Golden-section refinement on the grid cell either side.
    let (mut a, mut b) = (best.0 - 0.005, best.0 + 0.005);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) >= f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// The D-optimal next stimulus at `(mu, sigma)` given the history.
pub fn next_d_optimal(history: &[Shot], mu: f64, sigma: f64) -> f64 {
    let m = information(history, mu, sigma);
    mu + sigma * best_eta(&m, sigma)
}

/// Log-likelihood of the probit curve `(mu, sigma)` (stable in the tails).
fn log_likelihood(history: &[Shot], mu: f64, sigma: f64) -> f64 {
    history
        .iter()
        .map(|s| {
            let z = (s.stimulus - mu) / sigma;
            let z = if s.event { z } else { -z };
            let p = big_phi(z);
            if p > 1e-300 {
                p.ln()
            } else {
                // ln Phi(z) ~ -z^2/2 - ln(-z sqrt(2 pi)) for z << 0.
                -0.5 * z * z - (-z * (2.0 * std::f64::consts::PI).sqrt()).ln()
            }
        })
        .sum()
}

/// Maximum-likelihood `mu` with `sigma` fixed (exists for any history with both outcomes; the
/// log-likelihood is concave in `mu`).
pub fn mu_given_sigma(history: &[Shot], sigma: f64) -> f64 {
    let lo = history
        .iter()
        .map(|s| s.stimulus)
        .fold(f64::INFINITY, f64::min)
        - 5.0 * sigma;
    let hi = history
        .iter()
        .map(|s| s.stimulus)
        .fold(f64::NEG_INFINITY, f64::max)
        + 5.0 * sigma;
    let (mut a, mut b) = (lo, hi);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if log_likelihood(history, c, sigma) >= log_likelihood(history, d, sigma) {
            b = d;
        } else {
            a = c;
        }
        if b - a < 1e-9 * (1.0 + a.abs()) {
            break;
        }
    }
    0.5 * (a + b)
}

/// Probit maximum-likelihood `(mu, sigma)` from [`crate::data::binary`], when it exists.
pub fn probit_mle(history: &[Shot]) -> Option<(f64, f64)> {
    let x: Vec<f64> = history.iter().map(|s| s.stimulus).collect();
    let y: Vec<bool> = history.iter().map(|s| s.event).collect();
    let fit = binary::fit(&x, &y, Link::Probit).ok()?;
    if fit.separation != Separation::Overlap {
        return None;
    }
    let e = fit.estimate?;
    (e.slope > 0.0 && e.slope.is_finite()).then(|| (-e.intercept / e.slope, 1.0 / e.slope))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equivalence_theorem_support_points() {
        // The locally D-optimal two-point design for the probit curve in (mu, sigma) puts equal
        // weight at eta = +-1.1381 (P = 0.128 and 0.872; Abdelbasit & Plackett 1983, also quoted
        // by Neyer 1994). By the Kiefer-Wolfowitz equivalence theorem the variance function
        // w(eta) v' M^-1 v of that design is maximal exactly at its support points, so one more
        // D-optimal shot added to many shots at +-1.1381 goes to |eta| = 1.1381.
        let (mu, sigma) = (60.0, 2.0);
        let mut h = Vec::new();
        for _ in 0..50 {
            h.push(Shot {
                stimulus: mu - 1.1381 * sigma,
                event: false,
            });
            h.push(Shot {
                stimulus: mu + 1.1381 * sigma,
                event: true,
            });
        }
        let m = information(&h, mu, sigma);
        let eta = best_eta(&m, sigma);
        assert!((eta.abs() - 1.1381).abs() < 0.01, "{eta}");
    }

    #[test]
    fn fixed_sigma_mle_is_the_midpoint_of_a_symmetric_gap() {
        // Non-events at 50 and 52, events at 58 and 60: symmetric about 55, so by symmetry the
        // likelihood in mu is symmetric about 55 and its maximum is there.
        let h: Vec<Shot> = [(50.0, false), (52.0, false), (58.0, true), (60.0, true)]
            .iter()
            .map(|&(stimulus, event)| Shot { stimulus, event })
            .collect();
        assert!((mu_given_sigma(&h, 3.0) - 55.0).abs() < 1e-6);
    }
}
