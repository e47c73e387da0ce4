//! Statistics: range (K/R) analysis, ANOVA with pooling, signal-to-noise ratios, optimum
//! prediction and regression, with the numerical care the NIST StRD sets demand.
//!
//! This module owns the numbers; it reads files only through [`factorial`] (on top of
//! `crate::table`) and does not format reports.
//!
//! # API, in memory (no file needed)
//! - [`regress::polynomial`]`(&x, &y, degree, intercept) -> Fit`, [`regress::multiple`] for
//!   several predictors, [`regress::fit`] for double-double input; then
//!   [`regress::Fit::predict`]`(x0, level)` (CI and PI), [`regress::Fit::inverse`]`(y0, level)`
//!   (the x giving a target y, interval by inverting the CI and PI bands).
//! - [`factor::FactorColumn::from_labels`] turns text labels into coded levels (order: first seen,
//!   or ascending when every label is a number).
//! - [`range::analyse`]`(&factors, &y, RangeOptions)`: level sums K, means k, ranges, rank, best
//!   level; [`sn::ratios`] gives per-run S/N ratios to analyse the same way.
//! - [`anova::analyse`]`(&factors, &y, &AnovaOptions)`: linear-model ANOVA (main effects and
//!   interactions, balanced or not, missing runs) with sequential (type I) or partial (type III)
//!   sums of squares, pooling by name or by rule, F and p, percent contribution, Lenth's PSE for
//!   saturated designs.
//! - [`factorial::read`] reads factor and response columns from a file exactly (the one reader
//!   of the CLI and studies); [`anova_run::run`] then gives the table, [`lsmeans`], the optimum
//!   from the least-squares fit, [`comparisons`] (Tukey, Bonferroni) and [`diagnostics`].
//! - [`strd`] parses NIST StRD files and scores results by log relative error.
//!
//! # Numerics
//! - Input decimals are parsed exactly ([`decimal::Decimal`]) and centred before becoming f64.
//! - Sums are compensated ([`sum::NeumaierSum`]), variances two-pass.
//! - Least squares is Householder QR in double-double ([`qr`]) on centred and scaled columns.
//! - ANOVA works on cell means with weights (the exact sufficient statistics of a factorial
//!   model), so 10^7 rows cost one pass plus a QR with one row per populated cell.

pub mod anova;
pub mod anova_run;
pub mod audit;
pub mod balance;
pub mod binomial;
pub mod charge;
pub mod comparisons;
pub mod dd;
pub mod decimal;
pub mod diagnostics;
pub mod factor;
pub mod factorial;
#[cfg(test)]
pub(crate) mod fixtures;
pub mod lenth;
pub mod lsmeans;
pub mod qr;
pub mod range;
pub mod regress;
pub mod regression;
pub mod sn;
pub mod strd;
pub mod sum;
pub mod taguchi;
pub mod tukey;

/// Errors from the statistics engine. Messages name the factor, level, term or run concerned;
/// the CLI adds the file and line.
#[derive(Debug, thiserror::Error)]
pub enum StatsError {
    /// A model column is a linear combination of the earlier ones.
    #[error("rank deficient: term '{term}' is a linear combination of the terms before it ({earlier}); drop it or collect more varied data")]
    RankDeficient {
        /// The column found dependent.
        term: String,
        /// The columns before it.
        earlier: String,
    },
    /// A model term the data cannot estimate (its columns depend on the terms before it).
    #[error("term '{term}' cannot be estimated: {why}")]
    NotEstimable {
        /// The term.
        term: String,
        /// Why, in the data's words (the empty level combinations, or what it is confounded with).
        why: String,
    },
    /// More model parameters than populated level combinations.
    #[error("the model has {parameters} parameters but the {observations} observations fill only {cells} distinct level combinations (cells){empty}; drop an interaction or pool terms")]
    TooFewCells {
        /// Parameters of the model (intercept included).
        parameters: usize,
        /// Populated cells.
        cells: usize,
        /// Observations.
        observations: usize,
        /// The empty combinations, in words (may be empty).
        empty: String,
    },
    /// A response that does not vary, where a fit needs variation.
    #[error("{0}")]
    Constant(String),
    /// Fewer observations than a computation needs.
    #[error("{what} needs at least {needed} observations, found {found}")]
    TooFewObservations {
        /// What was being computed.
        what: String,
        /// The minimum.
        needed: usize,
        /// How many there were.
        found: usize,
    },
    /// A level of a factor with no observations.
    #[error("factor '{factor}': level '{level}' has no observations (empty group)")]
    EmptyGroup {
        /// The factor.
        factor: String,
        /// The level.
        level: String,
    },
    /// A level the design does not list.
    #[error("factor '{factor}': level '{level}' is not one of the design's levels ({expected})")]
    UnknownLevel {
        /// The factor.
        factor: String,
        /// The level found.
        level: String,
        /// The levels allowed.
        expected: String,
        /// Index of the observation.
        row: usize,
    },
    /// A run needs replicates (for example nominal-the-best S/N needs a variance).
    #[error("{what}: run {run} has {found} observation(s); it needs at least {needed} replicates")]
    NeedsReplicates {
        /// What was being computed.
        what: String,
        /// A description of the run (its factor levels).
        run: String,
        /// Replicates needed.
        needed: usize,
        /// Replicates found.
        found: usize,
    },
    /// A value out of the domain of a computation (for example y <= 0 in a log).
    #[error("{0}")]
    Domain(String),
    /// A name (term, factor) that is not in the model.
    #[error("unknown {kind} '{name}' (known: {known})")]
    UnknownName {
        /// What kind of name.
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        known: String,
    },
    /// An argument that makes no sense (lengths differ, degree 0, level outside (0, 1)).
    #[error("{0}")]
    Invalid(String),
}

impl StatsError {
    /// An invalid-argument error.
    pub fn invalid(msg: impl Into<String>) -> Self {
        StatsError::Invalid(msg.into())
    }
}

/// Upper `1 - (1 - level)/2` quantile of Student's t with `df` degrees of freedom.
pub fn t_quantile(level: f64, df: f64) -> Result<f64, StatsError> {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if !(level > 0.0 && level < 1.0) {
        return Err(StatsError::invalid(format!(
            "confidence level {level} is not between 0 and 1"
        )));
    }
    if df < 1.0 {
        return Err(StatsError::invalid(
            "no residual degrees of freedom: intervals need an error estimate",
        ));
    }
    use statrs::distribution::Continuous;
    let dist = StudentsT::new(0.0, 1.0, df).map_err(|e| StatsError::invalid(e.to_string()))?;
    let upper = (1.0 - level) / 2.0;
    let mut t = dist.inverse_cdf(1.0 - upper);
    // statrs' inverse is good to about 1e-12; two Newton steps on the upper tail (sf avoids the
    // cancellation of 1 - cdf) bring it to full precision.
    for _ in 0..2 {
        let step = (dist.sf(t) - upper) / dist.pdf(t);
        if step.is_finite() {
            t += step;
        }
    }
    Ok(t)
}

/// Two-sided p-value of a t statistic.
pub fn t_p_value(t: f64, df: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    if !t.is_finite() || df < 1.0 {
        return f64::NAN;
    }
    match StudentsT::new(0.0, 1.0, df) {
        Ok(d) => 2.0 * d.sf(t.abs()),
        Err(_) => f64::NAN,
    }
}

/// Upper-tail p-value of an F statistic, from statrs' Fisher-Snedecor distribution.
pub fn f_p_value(f: f64, df1: f64, df2: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, FisherSnedecor};
    if !f.is_finite() || df1 <= 0.0 || df2 <= 0.0 {
        return f64::NAN;
    }
    match FisherSnedecor::new(df1, df2) {
        Ok(d) => d.sf(f),
        Err(_) => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantile_df2_closed_form() {
        // For 2 df, t_p = (2p - 1) / sqrt(2 p (1 - p)); p = 0.975 evaluated in 30-digit
        // arithmetic (mpmath) gives 4.30265272974946385232.
        let exact = 4.302_652_729_749_464;
        let t = t_quantile(0.95, 2.0).unwrap();
        assert!((t - exact).abs() <= 1e-14 * exact, "{t} vs {exact}");
    }
}
