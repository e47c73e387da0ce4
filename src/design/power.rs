//! Power of the F test for one factor of a balanced design: the chance that a difference
//! `effect` between two level means is declared significant at level `alpha`, given the
//! scatter `sd` of one shot, N runs, s levels and the error degrees of freedom left by the model.
//!
//! The least favourable pattern for a given largest difference puts two levels `effect` apart
//! and the rest midway, giving the noncentrality `lambda = N effect^2 / (2 s sd^2)` (each level
//! holds N / s runs). Power is `P(F'(s - 1, df, lambda) > F_crit)`, with the noncentral F
//! distribution function written as the Poisson mixture of regularized incomplete beta functions
//! (Johnson, Kotz & Balakrishnan, Continuous Univariate Distributions 2, eq. 30.9), summed until
//! the Poisson tail is below 1e-14. For s = 2 this is the two-sided t test.

use statrs::distribution::{ContinuousCDF, FisherSnedecor};
use statrs::function::beta::beta_reg;

/// Errors of the power calculation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PowerError {
    /// A value out of its domain.
    #[error("{0}")]
    Domain(String),
}

/// The inputs of one power calculation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerInput {
    /// Runs N (all replicates).
    pub runs: usize,
    /// Levels s of the factor.
    pub levels: usize,
    /// The difference between two level means to detect (response units).
    pub effect: f64,
    /// Standard deviation of one run (response units).
    pub sd: f64,
    /// Significance level.
    pub alpha: f64,
    /// Error degrees of freedom.
    pub error_df: usize,
}

/// P(F' <= f) for the noncentral F(d1, d2, lambda).
fn noncentral_f_cdf(f: f64, d1: f64, d2: f64, lambda: f64) -> f64 {
    if f <= 0.0 {
        return 0.0;
    }
    let x = d1 * f / (d1 * f + d2);
    let half = lambda / 2.0;
    // Start the Poisson sum at its mode and walk both ways (stable for large lambda).
    let mode = half.floor();
    let log_w = |j: f64| {
        -half + j * half.max(f64::MIN_POSITIVE).ln() - statrs::function::gamma::ln_gamma(j + 1.0)
    };
    let term = |j: f64| log_w(j).exp() * beta_reg(d1 / 2.0 + j, d2 / 2.0, x);
    let mut total = term(mode);
    let mut j = mode + 1.0;
    loop {
        let w = log_w(j).exp();
        total += w * beta_reg(d1 / 2.0 + j, d2 / 2.0, x);
        if w < 1e-14 && j > half {
            break;
        }
        j += 1.0;
    }
    let mut j = mode - 1.0;
    while j >= 0.0 {
        let w = log_w(j).exp();
        total += w * beta_reg(d1 / 2.0 + j, d2 / 2.0, x);
        if w < 1e-14 {
            break;
        }
        j -= 1.0;
    }
    total.min(1.0)
}

/// Most runs the power is computed for (the noncentral F sum grows with the degrees of freedom;
/// 2^64 - 1 runs never finished).
pub const MAX_POWER_RUNS: usize = 1_000_000;

/// The power of the test (see the module header).
pub fn power(input: &PowerInput) -> Result<f64, PowerError> {
    let PowerInput {
        runs,
        levels,
        effect,
        sd,
        alpha,
        error_df,
    } = *input;
    if runs > MAX_POWER_RUNS {
        return Err(PowerError::Domain(format!(
            "{runs} runs: expected at most {MAX_POWER_RUNS}"
        )));
    }
    if levels < 2 || runs < levels {
        return Err(PowerError::Domain(format!(
            "{levels} levels in {runs} runs: expected at least 2 levels and a run per level"
        )));
    }
    if !(sd > 0.0 && sd.is_finite() && effect.is_finite()) {
        return Err(PowerError::Domain(format!(
            "sd {sd}, effect {effect}: expected a positive sd and a finite effect"
        )));
    }
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(PowerError::Domain(format!(
            "alpha {alpha}: expected 0 < alpha < 1"
        )));
    }
    if error_df == 0 {
        return Err(PowerError::Domain(
            "no error degrees of freedom: the design is saturated; replicate or pool terms".into(),
        ));
    }
    let (d1, d2) = ((levels - 1) as f64, error_df as f64);
    let lambda = runs as f64 * effect * effect / (2.0 * levels as f64 * sd * sd);
    let central = FisherSnedecor::new(d1, d2).map_err(|e| PowerError::Domain(e.to_string()))?;
    let crit = central.inverse_cdf(1.0 - alpha);
    Ok(1.0 - noncentral_f_cdf(crit, d1, d2, lambda))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_scipy_noncentral_f() {
        // Reference: scipy 1.17.1, `stats.ncf.sf(stats.f.isf(alpha, s-1, df), s-1, df,
        // N*effect**2/(2*s*sd**2))`, run on this machine.
        let cases = [
            (18, 3, 3.0, 2.0, 0.05, 10, 0.5016573247160275),
            (18, 2, 3.0, 2.0, 0.05, 16, 0.8476101041560898),
            (8, 2, 2.0, 1.0, 0.05, 3, 0.4900272955079818),
            (27, 3, 1.0, 1.0, 0.01, 20, 0.17600509110529472),
            (36, 6, 2.0, 1.5, 0.05, 20, 0.29993252873359105),
        ];
        for (runs, levels, effect, sd, alpha, error_df, want) in cases {
            let p = power(&PowerInput {
                runs,
                levels,
                effect,
                sd,
                alpha,
                error_df,
            })
            .unwrap();
            assert!((p - want).abs() < 1e-6, "{runs} {levels}: {p} vs {want}");
        }
    }

    #[test]
    fn no_effect_gives_alpha_and_bad_input_is_refused() {
        let p = power(&PowerInput {
            runs: 18,
            levels: 3,
            effect: 0.0,
            sd: 2.0,
            alpha: 0.05,
            error_df: 10,
        })
        .unwrap();
        assert!((p - 0.05).abs() < 1e-9);
        assert!(power(&PowerInput {
            runs: 18,
            levels: 3,
            effect: 1.0,
            sd: 0.0,
            alpha: 0.05,
            error_df: 10
        })
        .is_err());
        assert!(power(&PowerInput {
            runs: 18,
            levels: 3,
            effect: 1.0,
            sd: 1.0,
            alpha: 0.05,
            error_df: 0
        })
        .is_err());
    }
}
