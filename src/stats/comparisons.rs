//! Multiple comparisons between the levels of one factor, from the least-squares means of the
//! fitted model: Tukey's HSD (Tukey-Kramer with unequal standard errors) and Bonferroni, with
//! adjusted p-values and simultaneous confidence intervals.
//!
//! For levels a before b (in the order they first appear in the file), the difference is
//! `lsmean(b) - lsmean(a)` with standard error `sqrt(MSe c'(Z'Z)^-1 c)` from the fit.
//! - Tukey: `p = P(Q_{k, df} > |d| sqrt(2) / se)`, interval `d +- q_{level; k, df} se / sqrt(2)`,
//!   k the number of levels ([`super::tukey`]).
//! - Bonferroni: `p = min(1, m 2 P(T_df > |d| / se))` for m = k(k-1)/2 pairs, interval
//!   `d +- t_{1 - (1 - level)/(2m); df} se`.

use super::lsmeans::CellFit;
use super::{t_p_value, t_quantile, tukey, StatsError};
use serde::{Deserialize, Serialize};

/// How the comparisons are adjusted for multiplicity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Tukey's honestly significant difference (Tukey-Kramer).
    #[default]
    Tukey,
    /// Bonferroni: each pair at level 1 - (1 - level)/m.
    Bonferroni,
}

/// One pairwise comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The factor.
    pub factor: String,
    /// The first level.
    pub level_a: String,
    /// The second level.
    pub level_b: String,
    /// `lsmean(level_b) - lsmean(level_a)`.
    pub difference: f64,
    /// Its standard error.
    pub std_error: f64,
    /// Lower simultaneous confidence bound.
    pub low: f64,
    /// Upper simultaneous confidence bound.
    pub high: f64,
    /// The adjusted p-value.
    pub p_adjusted: f64,
    /// The method.
    pub method: Method,
}

/// Every pairwise comparison of the levels of `factor`; `order` lists the factor's level codes
/// in the order to compare them (first appearance in the file).
pub fn compare(
    fit: &CellFit,
    factor: &str,
    order: &[usize],
    method: Method,
    level: f64,
) -> Result<Vec<Comparison>, StatsError> {
    let f = fit
        .factor_names
        .iter()
        .position(|n| n == factor)
        .ok_or_else(|| StatsError::UnknownName {
            kind: "factor to compare",
            name: factor.to_string(),
            known: fit.factor_names.join(", "),
        })?;
    if !fit.terms.iter().any(|t| t == &[f]) {
        return Err(StatsError::invalid(format!(
            "--compare {factor}: '{factor}' is pooled (not in the model), so its levels do not differ in the fit; compare an unpooled factor"
        )));
    }
    if fit.dfe == 0 {
        return Err(StatsError::invalid(format!(
            "--compare {factor}: no error degrees of freedom (saturated design); pool terms first"
        )));
    }
    let k = fit.factor_levels[f].len();
    let m = k * (k - 1) / 2;
    let df = fit.dfe as f64;
    let critical = match method {
        Method::Tukey => tukey::quantile(level, k, df)? / std::f64::consts::SQRT_2,
        Method::Bonferroni => t_quantile(1.0 - (1.0 - level) / m as f64, df)?,
    };
    let nf = fit.factor_names.len();
    let mut out = Vec::with_capacity(m);
    for (i, &a) in order.iter().enumerate() {
        for &b in &order[i + 1..] {
            let mut la = vec![None; nf];
            la[f] = Some(a);
            let mut lb = vec![None; nf];
            lb[f] = Some(b);
            let (d, var) = fit.contrast(&[(lb, 1.0), (la, -1.0)]);
            let se = (fit.mse * var).sqrt();
            let p = match method {
                Method::Tukey => tukey::sf(d.abs() * std::f64::consts::SQRT_2 / se, k, df),
                Method::Bonferroni => (m as f64 * t_p_value(d / se, df)).min(1.0),
            };
            out.push(Comparison {
                factor: factor.to_string(),
                level_a: fit.factor_levels[f][a].clone(),
                level_b: fit.factor_levels[f][b].clone(),
                difference: d,
                std_error: se,
                low: d - critical * se,
                high: d + critical * se,
                p_adjusted: p,
                method,
            });
        }
    }
    Ok(out)
}
