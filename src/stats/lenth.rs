//! Lenth's pseudo standard error for saturated designs (no error degrees of freedom), and the
//! half-normal plot coordinates of the single-degree-of-freedom contrasts.
//!
//! Lenth (1989), "Quick and easy analysis of unreplicated factorials", Technometrics 31:
//! s0 = 1.5 median|c|, PSE = 1.5 median{|c| : |c| < 2.5 s0}, margin of error
//! ME = t(0.975, m/3) PSE for m contrasts.

use super::{t_quantile, StatsError};
use crate::data::checks::median;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

/// One contrast on the half-normal plot.
#[derive(Debug, Clone, Serialize)]
pub struct HalfNormalPoint {
    /// Which term and degree of freedom the contrast belongs to.
    pub label: String,
    /// The contrast (its square is the sum of squares of that degree of freedom).
    pub contrast: f64,
    /// |contrast| / PSE.
    pub t_lenth: f64,
    /// Half-normal quantile `Phi^-1(0.5 + 0.5 (i - 0.5)/m)` for the i-th smallest |contrast|.
    pub half_normal_quantile: f64,
}

/// Lenth's analysis of a set of contrasts.
#[derive(Debug, Clone, Serialize)]
pub struct Lenth {
    /// Initial scale estimate 1.5 median|c|.
    pub s0: f64,
    /// Pseudo standard error.
    pub pse: f64,
    /// Margin of error at 95 %: t(0.975, m/3) * PSE.
    pub margin_of_error: f64,
    /// Points sorted by |contrast| ascending.
    pub points: Vec<HalfNormalPoint>,
}

/// Lenth's PSE and half-normal coordinates for labelled contrasts (at least two).
pub fn analyse(contrasts: &[(String, f64)]) -> Result<Lenth, StatsError> {
    let m = contrasts.len();
    if m < 2 {
        return Err(StatsError::TooFewObservations {
            what: "Lenth's pseudo standard error".into(),
            needed: 2,
            found: m,
        });
    }
    let abs: Vec<f64> = contrasts.iter().map(|(_, c)| c.abs()).collect();
    let s0 = 1.5 * median(&abs);
    let trimmed: Vec<f64> = abs.iter().copied().filter(|&a| a < 2.5 * s0).collect();
    let pse = if trimmed.is_empty() {
        s0
    } else {
        1.5 * median(&trimmed)
    };
    let me = t_quantile(0.95, m as f64 / 3.0)? * pse;
    let normal = Normal::new(0.0, 1.0).map_err(|e| StatsError::invalid(e.to_string()))?;
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| contrasts[a].1.abs().total_cmp(&contrasts[b].1.abs()));
    let points = order
        .iter()
        .enumerate()
        .map(|(i, &k)| HalfNormalPoint {
            label: contrasts[k].0.clone(),
            contrast: contrasts[k].1,
            t_lenth: contrasts[k].1.abs() / pse,
            half_normal_quantile: normal.inverse_cdf(0.5 + 0.5 * (i as f64 + 0.5) / m as f64),
        })
        .collect();
    Ok(Lenth {
        s0,
        pse,
        margin_of_error: me,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pse_by_hand() {
        // |c| = 1,2,3,4,20: median 3, s0 = 4.5; 20 > 2.5*4.5 = 11.25 is trimmed;
        // median of 1,2,3,4 is 2.5, PSE = 3.75.
        let c: Vec<(String, f64)> = [1.0, -2.0, 3.0, 4.0, 20.0]
            .iter()
            .enumerate()
            .map(|(i, &v)| (format!("c{i}"), v))
            .collect();
        let l = analyse(&c).unwrap();
        assert_eq!(l.s0, 4.5);
        assert_eq!(l.pse, 3.75);
        assert_eq!(l.points.last().unwrap().label, "c4");
        // The largest point's quantile is Phi^-1(0.5 + 0.5*4.5/5) = Phi^-1(0.95) = 1.6449.
        assert!((l.points[4].half_normal_quantile - 1.6448536269514722).abs() < 1e-9);
    }
}
