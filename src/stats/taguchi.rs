//! Minitab-style "Analyze Taguchi Design" statistics: response tables of means and of S/N
//! ratios (levels by factors, Delta, Rank), standardized effects for a Pareto chart, the
//! residuals of the fitted model, the predicted mean and S/N at the best settings with
//! Taguchi's confirmation interval, and which two-factor interactions the design can estimate.
//!
//! This module owns those computations only; the fits themselves come from [`super::anova`] and
//! the least-squares means from [`super::lsmeans`]. Conventions, stated once:
//! - **Response tables** hold least-squares (estimated marginal) means of the main-effects model
//!   plus the declared interactions; with balanced data they are the raw level means. Delta is
//!   the largest minus the smallest level mean; Rank 1 is the largest Delta; Deltas equal to
//!   1e-9 relative are tied, share the better rank and list each other in `tied_with`.
//! - **Standardized effect** of a term: its |t| when it has one degree of freedom
//!   (`sqrt(F)`); for a term of more degrees of freedom, the |t| on the error df that has the
//!   same two-sided p-value as the term's F test ("p-matched |t|"), so a bar crosses the
//!   significance line `t(1 - alpha/2, df_error)` exactly when the F test is significant. With
//!   no error df the pooled error is used if terms were pooled, else Lenth's PSE (one bar per
//!   single-df contrast, line at Lenth's margin of error over the PSE).
//! - **Confirmation interval** (Ross 1996, *Taguchi Techniques for Quality Engineering*, 2nd
//!   ed., ch. 8; Roy 2010, *A Primer on the Taguchi Method*, ch. 7): `n_eff = N / (1 + sum of
//!   the df of the terms in the prediction)`, `CI = +- sqrt(F(1, df_e; alpha) V_e (1/n_eff +
//!   1/r))` for the mean of r confirmation runs. For unbalanced data the least-squares variance
//!   of the prediction, `V_e / n_eff`, defines n_eff instead (both are reported).

use super::anova::{self, AnovaOptions, AnovaTable};
use super::factor::FactorColumn;
use super::lsmeans::CellFit;
use super::range::Goal;
use super::{t_quantile, StatsError};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, FisherSnedecor, StudentsT};

/// One factor's column of a response table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ResponseColumn {
    /// Factor name.
    pub factor: String,
    /// Level labels, in level order.
    pub levels: Vec<String>,
    /// Least-squares mean of each level.
    pub means: Vec<f64>,
    /// Raw (arithmetic) mean of each level's observations.
    pub raw_means: Vec<f64>,
    /// Largest minus smallest least-squares level mean.
    pub delta: f64,
    /// Rank by Delta, 1 = largest; tied factors share a rank.
    pub rank: usize,
    /// The factors whose Delta ties with this one.
    pub tied_with: Vec<String>,
}

/// A response table (Minitab's layout: levels by factors, then Delta and Rank).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ResponseTable {
    /// What the table is of ("means" or "S/N ratios").
    pub of: String,
    /// Whether every level of every factor has equally many observations in every cell
    /// pattern (least-squares and raw means then agree).
    pub balanced: bool,
    /// One column per factor, in study order.
    pub factors: Vec<ResponseColumn>,
}

/// One bar of the Pareto chart of standardized effects.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ParetoBar {
    /// Term (or, under Lenth's method, single-df contrast).
    pub term: String,
    /// Degrees of freedom of the term.
    pub df: usize,
    /// Standardized effect (see the module notes).
    pub value: f64,
    /// Whether the term was pooled into the error (its effect judged against that error).
    pub pooled: bool,
    /// Whether the bar crosses the significance line.
    pub significant: bool,
}

/// The Pareto chart of standardized effects.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Pareto {
    /// How the effects were standardized, in words.
    pub method: String,
    /// Degrees of freedom of the t reference line: the error df, or Lenth's m/3 for m contrasts,
    /// which need not be whole (`t_df` in JSON, so that every `df` key stays an integer).
    #[serde(rename = "t_df", alias = "df_error")]
    pub df_error: f64,
    /// The significance line.
    pub critical: f64,
    /// Bars, largest first.
    pub bars: Vec<ParetoBar>,
}

/// Fitted values and residuals of the model, in the data's order.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Residuals {
    /// Fitted value of each observation.
    pub fitted: Vec<f64>,
    /// Raw residual (observed minus fitted), in the response's unit.
    pub residuals: Vec<f64>,
    /// Normal score of each residual (Blom: `Phi^-1((i - 3/8) / (n + 1/4))` for the i-th
    /// smallest), for the normal probability plot.
    pub normal_scores: Vec<f64>,
    /// Residual standard deviation of the model.
    pub residual_sd: f64,
}

/// The prediction at the best settings with its confirmation interval.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Confirmation {
    /// What is predicted ("mean" or "S/N ratio").
    pub of: String,
    /// The best level of each factor in the prediction, as (factor, level).
    pub levels: Vec<(String, String)>,
    /// Terms in the prediction (the unpooled ones).
    pub terms: Vec<String>,
    /// Predicted value.
    pub predicted: f64,
    /// Observations (or runs, for S/N) the model was fitted to, N.
    pub n: usize,
    /// Sum of the degrees of freedom of the terms in the prediction.
    pub df_prediction: usize,
    /// Taguchi's effective number of replications, N / (1 + df_prediction).
    pub n_eff_taguchi: f64,
    /// The effective number of replications used: V_e / Var(predicted) from the least-squares
    /// fit (equal to `n_eff_taguchi` for balanced data).
    pub n_eff: f64,
    /// Confirmation runs the interval is for.
    pub r: usize,
    /// Error degrees of freedom.
    pub df_error: usize,
    /// Error variance V_e.
    pub v_error: f64,
    /// Confidence level.
    pub level: f64,
    /// F(1, df_e) quantile at the confidence level.
    pub f_critical: f64,
    /// Confidence interval of the mean at the best settings, +- sqrt(F V_e / n_eff).
    pub ci_mean: [f64; 2],
    /// Confirmation interval for the mean of r runs, +- sqrt(F V_e (1/n_eff + 1/r)).
    pub ci_confirmation: [f64; 2],
}

/// Whether a two-factor interaction can be estimated, and its cell means.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PairInfo {
    /// Factor on the x axis.
    pub a: String,
    /// Factor drawn one line per level.
    pub b: String,
    /// Whether the study declared (and so fitted) this interaction.
    pub declared: bool,
    /// Whether the design estimates the interaction clear of every main effect and declared
    /// interaction (the model with it added has full column rank).
    pub estimable: bool,
    /// Other factors whose level is fixed by the A x B cell: the interaction is aliased with
    /// them.
    pub aliased_with: Vec<String>,
    /// Levels of A.
    pub levels_a: Vec<String>,
    /// Levels of B.
    pub levels_b: Vec<String>,
    /// Raw cell means, `cell_means[b][a]`; `None` where no run has that cell.
    pub cell_means: Vec<Vec<Option<f64>>>,
}

/// Everything the Taguchi analysis found.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Taguchi {
    /// Response table for means.
    pub means: ResponseTable,
    /// Response table for S/N ratios, when an S/N was asked for.
    pub sn: Option<ResponseTable>,
    /// Standardized effects (absent when nothing can be tested).
    pub pareto: Option<Pareto>,
    /// Residuals of the final (pooled) model (absent with no error df).
    pub residuals: Option<Residuals>,
    /// Predictions at the best settings: the mean, then the S/N.
    pub confirmation: Vec<Confirmation>,
    /// Every pair of factors.
    pub pairs: Vec<PairInfo>,
    /// What was done and what could not be, in words.
    pub notes: Vec<String>,
}

/// The S/N part of the input: one ratio per run with data, and the runs' factor columns.
pub struct SnInput<'a> {
    /// S/N ratio of each run, dB.
    pub values_db: &'a [f64],
    /// Factor columns over the runs (one entry per ratio).
    pub factors: &'a [FactorColumn],
}

/// What the analysis needs.
pub struct TaguchiInput<'a> {
    /// Factor columns over the observations.
    pub factors: &'a [FactorColumn],
    /// Observations (possibly centred; `restore` adds the offset back).
    pub y: &'a [f64],
    /// Maps a centred value to the response's units.
    pub restore: &'a dyn Fn(f64) -> f64,
    /// Declared interactions, each as factor names.
    pub interactions: Vec<Vec<String>>,
    /// Terms named for pooling.
    pub pool: Vec<String>,
    /// Whether to pool automatically.
    pub pool_auto: bool,
    /// Whether larger or smaller means are better.
    pub goal: Goal,
    /// Confidence level (0.95 gives F(1, df_e; 0.05)).
    pub level: f64,
    /// Confirmation runs, r.
    pub confirmation_runs: usize,
    /// The S/N ratios, when asked for.
    pub sn: Option<SnInput<'a>>,
}

/// Runs the Taguchi analysis.
pub fn analyse(input: &TaguchiInput<'_>) -> Result<Taguchi, StatsError> {
    let mut notes = Vec::new();
    let (base, last) = fit_pair(input.factors, input.y, input)?;
    let means = response_table(
        "means",
        input.factors,
        input.y,
        &base.model,
        input.restore,
        input.goal,
    );
    // The effects are judged on adjusted (Type III) sums of squares, each term adjusted for
    // all the others (Minitab's adjusted SS; equal to the sequential ones when balanced).
    let adjusted = anova::analyse(
        input.factors,
        input.y,
        &AnovaOptions {
            interactions: input.interactions.clone(),
            ss_type: anova::SsType::Partial,
            ..Default::default()
        },
    )?;
    let pareto = standardized_effects(&adjusted, last.as_ref(), input.level, &mut notes)?;
    let last = last.unwrap_or(base);
    let residuals = residuals(&last, input.factors, input.y, input.restore, &mut notes)?;
    let mut confirmation = Vec::new();
    let n = input.y.len();
    let (level, r) = (input.level, input.confirmation_runs);
    match confirm("mean", &last, n, level, input.restore, input.goal, r) {
        Ok(c) => confirmation.push(c),
        Err(e) => notes.push(format!("No confirmation interval for the mean: {e}.")),
    }
    let sn = match &input.sn {
        Some(s) => {
            let id = |v: f64| v;
            let (sbase, slast) = fit_pair(s.factors, s.values_db, input)?;
            let table = response_table(
                "S/N ratios",
                s.factors,
                s.values_db,
                &sbase.model,
                &id,
                Goal::Larger,
            );
            let slast = slast.unwrap_or(sbase);
            let sn_n = s.values_db.len();
            match confirm("S/N ratio", &slast, sn_n, input.level, &id, Goal::Larger, 1) {
                Ok(c) => confirmation.push(c),
                Err(e) => notes.push(format!("No confirmation interval for the S/N ratio: {e}.")),
            }
            Some(table)
        }
        None => None,
    };
    let pairs = pairs(input.factors, input.y, input.restore, &input.interactions)?;
    Ok(Taguchi {
        means,
        sn,
        pareto,
        residuals,
        confirmation,
        pairs,
        notes,
    })
}

/// The ANOVA as designed and, when pooling was asked for, the pooled one.
fn fit_pair(
    factors: &[FactorColumn],
    y: &[f64],
    input: &TaguchiInput<'_>,
) -> Result<(AnovaTable, Option<AnovaTable>), StatsError> {
    // Interactions whose factors a run-level fit lacks cannot be declared; keep the rest.
    let base = anova::analyse(
        factors,
        y,
        &AnovaOptions {
            interactions: input.interactions.clone(),
            ..Default::default()
        },
    )?;
    let pooled = if input.pool_auto || !input.pool.is_empty() {
        Some(anova::analyse(
            factors,
            y,
            &AnovaOptions {
                interactions: input.interactions.clone(),
                pool: input.pool.clone(),
                pool_auto: input.pool_auto,
                ..Default::default()
            },
        )?)
    } else {
        None
    };
    Ok((base, pooled))
}

/// Competition ranks of `deltas` (1 = largest, ties share the better rank) and, per entry, the
/// indices it ties with (equal to 1e-9 relative).
pub fn rank_with_ties(deltas: &[f64]) -> (Vec<usize>, Vec<Vec<usize>>) {
    let scale = deltas.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
    let tol = 1e-9 * scale;
    let ranks = deltas
        .iter()
        .map(|&d| 1 + deltas.iter().filter(|&&o| o > d + tol).count())
        .collect();
    let ties = deltas
        .iter()
        .enumerate()
        .map(|(i, &d)| {
            (0..deltas.len())
                .filter(|&j| j != i && (deltas[j] - d).abs() <= tol)
                .collect()
        })
        .collect();
    (ranks, ties)
}

/// Least-squares and raw level means of every factor, Delta and Rank.
fn response_table(
    of: &str,
    factors: &[FactorColumn],
    y: &[f64],
    fit: &CellFit,
    restore: &dyn Fn(f64) -> f64,
    _goal: Goal,
) -> ResponseTable {
    let nf = factors.len();
    let mut cols: Vec<ResponseColumn> = factors
        .iter()
        .enumerate()
        .map(|(f, col)| {
            let means: Vec<f64> = (0..col.n_levels())
                .map(|i| {
                    let mut lv = vec![None; nf];
                    lv[f] = Some(i);
                    restore(fit.estimate(&lv).0)
                })
                .collect();
            let raw_means = raw_level_means(col, y, restore);
            let (lo, hi) = means
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &m| {
                    (a.min(m), b.max(m))
                });
            ResponseColumn {
                factor: col.name.clone(),
                levels: col.levels.clone(),
                means,
                raw_means,
                delta: hi - lo,
                rank: 0,
                tied_with: Vec::new(),
            }
        })
        .collect();
    let deltas: Vec<f64> = cols.iter().map(|c| c.delta).collect();
    let (ranks, ties) = rank_with_ties(&deltas);
    let names: Vec<String> = cols.iter().map(|c| c.factor.clone()).collect();
    for ((c, r), t) in cols.iter_mut().zip(ranks).zip(ties) {
        c.rank = r;
        c.tied_with = t.into_iter().map(|j| names[j].clone()).collect();
    }
    ResponseTable {
        of: of.to_string(),
        balanced: is_balanced(factors),
        factors: cols,
    }
}

/// The arithmetic mean of each level's observations (compensated sums).
fn raw_level_means(col: &FactorColumn, y: &[f64], restore: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let mut sums = vec![super::sum::NeumaierSum::new(); col.n_levels()];
    let mut n = vec![0usize; col.n_levels()];
    for (&c, &v) in col.codes.iter().zip(y) {
        sums[c].add(v);
        n[c] += 1;
    }
    sums.iter()
        .zip(&n)
        .map(|(s, &k)| restore(s.total() / k as f64))
        .collect()
}

/// Whether every pair of factors has equal counts in every cell of their cross (then the
/// least-squares main-effect means are the raw level means).
fn is_balanced(factors: &[FactorColumn]) -> bool {
    for (i, a) in factors.iter().enumerate() {
        for b in &factors[i + 1..] {
            let mut n = vec![0usize; a.n_levels() * b.n_levels()];
            for (&x, &z) in a.codes.iter().zip(&b.codes) {
                n[x * b.n_levels() + z] += 1;
            }
            if n.iter().any(|&k| k != n[0]) {
                return false;
            }
        }
    }
    true
}

/// The error row of a table, when it has degrees of freedom and a mean square.
fn err(t: &AnovaTable) -> Option<&anova::AnovaRow> {
    t.row("Error").filter(|r| r.df > 0 && r.ms.is_some())
}

/// The standardized effects of the terms, with the significance line.
fn standardized_effects(
    base: &AnovaTable,
    pooled: Option<&AnovaTable>,
    level: f64,
    notes: &mut Vec<String>,
) -> Result<Option<Pareto>, StatsError> {
    if let Some(e) = err(base) {
        let dfe = e.df as f64;
        let critical = t_quantile(level, dfe)?;
        let bars = base
            .rows
            .iter()
            .filter(|r| r.source != "Error" && r.source != "Total")
            .filter_map(|r| Some((r.source.clone(), r.df, r.f?, r.p?, false)))
            .collect::<Vec<_>>();
        let method = format!(
            "standardized effect = |t| of the term on adjusted (Type III) sums of squares (sqrt(F) for 1 df; for more df, the |t| on {} error df with the same p-value as the term's F), error of the ANOVA as designed; line at t({:.3}, {})",
            e.df,
            1.0 - (1.0 - level) / 2.0,
            e.df
        );
        return pareto_from(bars, dfe, critical, level, method).map(Some);
    }
    if let Some(p) = pooled {
        if let Some(e) = err(p) {
            let dfe = e.df as f64;
            let mse = e.ms.expect("filtered on ms");
            let critical = t_quantile(level, dfe)?;
            let mut bars: Vec<(String, usize, f64, f64, bool)> = p
                .rows
                .iter()
                .filter(|r| r.source != "Error" && r.source != "Total")
                .filter_map(|r| Some((r.source.clone(), r.df, r.f?, r.p?, false)))
                .collect();
            for t in &p.pooling {
                let f = t.ms / mse;
                let pv = super::f_p_value(f, t.df as f64, dfe);
                bars.push((t.source.clone(), t.df, f, pv, true));
            }
            let method = format!(
                "the design is saturated: standardized effects against the pooled error ({} pooled, {} df); |t| (sqrt(F) for 1 df, p-matched |t| for more); line at t({:.3}, {})",
                p.pooled.join(", "),
                e.df,
                1.0 - (1.0 - level) / 2.0,
                e.df
            );
            return pareto_from(bars, dfe, critical, level, method).map(Some);
        }
    }
    match &base.lenth {
        Some(l) if l.pse > 0.0 => {
            let critical = l.margin_of_error / l.pse;
            let mut bars: Vec<ParetoBar> = l
                .points
                .iter()
                .map(|pt| ParetoBar {
                    term: pt.label.clone(),
                    df: 1,
                    value: pt.t_lenth,
                    pooled: false,
                    significant: pt.t_lenth > critical,
                })
                .collect();
            bars.sort_by(|a, b| b.value.total_cmp(&a.value));
            let m = bars.len();
            Ok(Some(Pareto {
                method: format!(
                    "the design is saturated and nothing was pooled: |contrast| / Lenth's PSE (PSE = {:.4}) of each of the {m} single-df contrasts; line at Lenth's margin of error, t(0.975, {m}/3) = {:.4}",
                    l.pse, critical
                ),
                df_error: m as f64 / 3.0,
                critical,
                bars,
            }))
        }
        _ => {
            notes.push("No Pareto chart: no error degrees of freedom, nothing pooled, and too few contrasts for Lenth's PSE.".into());
            Ok(None)
        }
    }
}

/// Pareto bars from (term, df, F, p, pooled), largest first.
fn pareto_from(
    terms: Vec<(String, usize, f64, f64, bool)>,
    dfe: f64,
    critical: f64,
    level: f64,
    method: String,
) -> Result<Pareto, StatsError> {
    let mut bars = Vec::with_capacity(terms.len());
    for (term, df, f, p, pooled) in terms {
        let value = standardized(df, f, p, dfe)?;
        bars.push(ParetoBar {
            term,
            df,
            value,
            pooled,
            significant: p < 1.0 - level,
        });
    }
    bars.sort_by(|a, b| b.value.total_cmp(&a.value));
    Ok(Pareto {
        method,
        df_error: dfe,
        critical,
        bars,
    })
}

/// sqrt(F) for one df; else the |t| on `dfe` df with two-sided p-value `p`.
pub fn standardized(df: usize, f: f64, p: f64, dfe: f64) -> Result<f64, StatsError> {
    if df == 1 || !(p > 0.0 && p < 1.0) {
        // p = 1 (F = 0) gives 0; a p-value that underflowed keeps sqrt(F), the 1-df form.
        return Ok(if p >= 1.0 { 0.0 } else { f.max(0.0).sqrt() });
    }
    // The lower tail keeps its digits when p is tiny (1 - p would round to 1).
    let t = StudentsT::new(0.0, 1.0, dfe)
        .map_err(|e| StatsError::invalid(e.to_string()))?
        .inverse_cdf(p / 2.0)
        .abs();
    Ok(if t.is_finite() { t } else { f.max(0.0).sqrt() })
}

/// Fitted values and residuals of the final model (none when it has no error df).
fn residuals(
    t: &AnovaTable,
    factors: &[FactorColumn],
    y: &[f64],
    restore: &dyn Fn(f64) -> f64,
    notes: &mut Vec<String>,
) -> Result<Option<Residuals>, StatsError> {
    if t.model.dfe == 0 {
        notes.push("No residual plots: the model leaves no error degrees of freedom (every residual is zero); pool terms to get them.".into());
        return Ok(None);
    }
    let d = super::diagnostics::factorial(&t.model, factors, y, restore, None)?;
    let residuals: Vec<f64> = d.observations.iter().map(|o| o.residual).collect();
    Ok(Some(Residuals {
        fitted: d.observations.iter().map(|o| o.fitted).collect(),
        normal_scores: blom_scores(&residuals),
        residuals,
        residual_sd: t.model.mse.sqrt(),
    }))
}

/// Blom's normal scores of `x`, in `x`'s order (ties take consecutive ranks, stably).
pub fn blom_scores(x: &[f64]) -> Vec<f64> {
    use statrs::distribution::Normal;
    let n = x.len() as f64;
    let normal = Normal::new(0.0, 1.0).expect("the standard normal is valid");
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut z = vec![0.0; x.len()];
    for (rank, &i) in order.iter().enumerate() {
        z[i] = normal.inverse_cdf((rank as f64 + 1.0 - 0.375) / (n + 0.25));
    }
    z
}

/// The prediction at the best settings of the final model with Taguchi's intervals.
fn confirm(
    of: &str,
    t: &AnovaTable,
    n: usize,
    level: f64,
    restore: &dyn Fn(f64) -> f64,
    goal: Goal,
    r: usize,
) -> Result<Confirmation, StatsError> {
    let fit = &t.model;
    if fit.dfe == 0 {
        return Err(StatsError::invalid(
            "the model leaves no error degrees of freedom (pool terms to get one)",
        ));
    }
    let r = r.max(1);
    let opt = fit.optimum(goal, level, restore)?;
    let df_prediction: usize = t
        .rows
        .iter()
        .filter(|row| fit.term_names.contains(&row.source))
        .map(|row| row.df)
        .sum();
    let n_eff_taguchi = n as f64 / (1.0 + df_prediction as f64);
    let n_eff = opt.n_effective;
    let f_critical = FisherSnedecor::new(1.0, fit.dfe as f64)
        .map_err(|e| StatsError::invalid(e.to_string()))?
        .inverse_cdf(level);
    let v = fit.mse;
    let h_mean = (f_critical * v / n_eff).sqrt();
    let h_conf = (f_critical * v * (1.0 / n_eff + 1.0 / r as f64)).sqrt();
    let p = opt.predicted;
    Ok(Confirmation {
        of: of.to_string(),
        levels: opt.levels,
        terms: fit.term_names.clone(),
        predicted: p,
        n,
        df_prediction,
        n_eff_taguchi,
        n_eff,
        r,
        df_error: fit.dfe,
        v_error: v,
        level,
        f_critical,
        ci_mean: [p - h_mean, p + h_mean],
        ci_confirmation: [p - h_conf, p + h_conf],
    })
}

/// Every pair of factors: whether its interaction is estimable, what it is aliased with, and
/// its raw cell means.
fn pairs(
    factors: &[FactorColumn],
    y: &[f64],
    restore: &dyn Fn(f64) -> f64,
    declared: &[Vec<String>],
) -> Result<Vec<PairInfo>, StatsError> {
    let cells = distinct_cells(factors);
    let mut out = Vec::new();
    for a in 0..factors.len() {
        for b in a + 1..factors.len() {
            let (fa, fb) = (&factors[a], &factors[b]);
            let is_declared = declared.iter().any(|d| {
                d.len() == 2
                    && ((d[0] == fa.name && d[1] == fb.name)
                        || (d[0] == fb.name && d[1] == fa.name))
            });
            let estimable = is_declared || estimable_with(factors, declared, &cells, (a, b));
            let aliased_with = if estimable {
                Vec::new()
            } else {
                fixed_by_cell(factors, a, b)
            };
            out.push(PairInfo {
                a: fa.name.clone(),
                b: fb.name.clone(),
                declared: is_declared,
                estimable,
                aliased_with,
                levels_a: fa.levels.clone(),
                levels_b: fb.levels.clone(),
                cell_means: cell_means(fa, fb, y, restore),
            });
        }
    }
    Ok(out)
}

/// The distinct level combinations present (the rank of a design matrix is that of its
/// distinct rows).
fn distinct_cells(factors: &[FactorColumn]) -> Vec<Vec<usize>> {
    let n = factors.first().map_or(0, |f| f.codes.len());
    let mut cells: Vec<Vec<usize>> = (0..n)
        .map(|i| factors.iter().map(|f| f.codes[i]).collect())
        .collect();
    cells.sort_unstable();
    cells.dedup();
    cells
}

/// Whether the model (intercept, main effects, declared interactions, and the pair's
/// interaction) has full column rank on the cells present.
fn estimable_with(
    factors: &[FactorColumn],
    declared: &[Vec<String>],
    cells: &[Vec<usize>],
    pair: (usize, usize),
) -> bool {
    let index = |name: &str| factors.iter().position(|f| f.name == name);
    let mut terms: Vec<Vec<usize>> = (0..factors.len()).map(|f| vec![f]).collect();
    for d in declared {
        if let Some(t) = d.iter().map(|n| index(n)).collect::<Option<Vec<_>>>() {
            terms.push(t);
        }
    }
    terms.push(vec![pair.0, pair.1]);
    let levels: Vec<usize> = factors.iter().map(|f| f.n_levels()).collect();
    let rows: Vec<Vec<f64>> = cells
        .iter()
        .map(|c| coded_row(c, &terms, &levels))
        .collect();
    let p = rows.first().map_or(0, |r| r.len());
    if rows.len() < p {
        return false;
    }
    let m = nalgebra::DMatrix::from_fn(rows.len(), p, |i, j| rows[i][j]);
    let svd = m.svd(false, false);
    let smax = svd.singular_values.iter().fold(0.0_f64, |a, &s| a.max(s));
    let rank = svd
        .singular_values
        .iter()
        .filter(|&&s| s > 1e-9 * smax.max(1.0))
        .count();
    rank == p
}

/// The sum-to-zero coded model row of one cell: intercept, then each term's columns.
fn coded_row(cell: &[usize], terms: &[Vec<usize>], levels: &[usize]) -> Vec<f64> {
    let mut row = vec![1.0];
    for t in terms {
        let dims: Vec<usize> = t.iter().map(|&f| levels[f] - 1).collect();
        let total: usize = dims.iter().product();
        for idx in 0..total {
            let mut rest = idx;
            let mut v = 1.0;
            for (&d, &f) in dims.iter().zip(t) {
                v *= super::lsmeans::effect_code(cell[f], rest % d, d + 1);
                rest /= d;
            }
            row.push(v);
        }
    }
    row
}

/// Other factors whose level is the same in every observation of each A x B cell.
fn fixed_by_cell(factors: &[FactorColumn], a: usize, b: usize) -> Vec<String> {
    let (fa, fb) = (&factors[a], &factors[b]);
    let nb = fb.n_levels();
    factors
        .iter()
        .enumerate()
        .filter(|&(k, _)| k != a && k != b)
        .filter(|(_, f)| {
            let mut seen: Vec<Option<usize>> = vec![None; fa.n_levels() * nb];
            f.codes.iter().enumerate().all(|(i, &c)| {
                let cell = &mut seen[fa.codes[i] * nb + fb.codes[i]];
                match cell {
                    Some(prev) => *prev == c,
                    None => {
                        *cell = Some(c);
                        true
                    }
                }
            })
        })
        .map(|(_, f)| f.name.clone())
        .collect()
}

/// Raw cell means of A x B, one row per level of B.
fn cell_means(
    fa: &FactorColumn,
    fb: &FactorColumn,
    y: &[f64],
    restore: &dyn Fn(f64) -> f64,
) -> Vec<Vec<Option<f64>>> {
    let (na, nb) = (fa.n_levels(), fb.n_levels());
    let mut sum = vec![vec![super::sum::NeumaierSum::new(); na]; nb];
    let mut n = vec![vec![0usize; na]; nb];
    for ((&i, &j), &v) in fa.codes.iter().zip(&fb.codes).zip(y) {
        sum[j][i].add(v);
        n[j][i] += 1;
    }
    (0..nb)
        .map(|j| {
            (0..na)
                .map(|i| (n[j][i] > 0).then(|| restore(sum[j][i].total() / n[j][i] as f64)))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 6 of Xue, Shen & Wang (2016): L9(3^4), nose, material, velocity in columns 1-3.
    fn table6() -> (Vec<FactorColumn>, Vec<f64>) {
        let (f, y) = crate::stats::fixtures::table6_l9();
        (f, y.to_vec())
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    fn input<'a>(
        f: &'a [FactorColumn],
        y: &'a [f64],
        id: &'a dyn Fn(f64) -> f64,
        pool: &[&str],
    ) -> TaguchiInput<'a> {
        TaguchiInput {
            factors: f,
            y,
            restore: id,
            interactions: Vec::new(),
            pool: pool.iter().map(|s| s.to_string()).collect(),
            pool_auto: false,
            goal: Goal::Larger,
            level: 0.95,
            confirmation_runs: 1,
            sn: None,
        }
    }

    #[test]
    fn response_table_of_table6_by_hand() {
        // Level means by hand: nose (51+57+63)/3 = 57, (53+59+67)/3 = 179/3, (65+68+69)/3 =
        // 202/3, Delta 31/3; material 169/3, 184/3, 199/3, Delta 10; velocity (runs 1, 6, 8)
        // 62, (runs 2, 4, 9) 179/3, (runs 3, 5, 7) 187/3, Delta 8/3. Ranks 1, 2, 3.
        let (f, y) = table6();
        let id = |v: f64| v;
        let t = analyse(&input(&f, &y, &id, &[])).unwrap();
        assert!(t.means.balanced);
        let want = [
            ([57.0, 179.0 / 3.0, 202.0 / 3.0], 31.0 / 3.0, 1),
            ([169.0 / 3.0, 184.0 / 3.0, 199.0 / 3.0], 10.0, 2),
            ([62.0, 179.0 / 3.0, 187.0 / 3.0], 8.0 / 3.0, 3),
        ];
        for (col, (m, d, r)) in t.means.factors.iter().zip(want) {
            for (k, want) in m.iter().enumerate() {
                assert!(close(col.means[k], *want, 1e-12), "{col:?}");
                assert!(close(col.raw_means[k], *want, 1e-12), "{col:?}");
            }
            assert!(close(col.delta, d, 1e-12));
            assert_eq!(col.rank, r);
            assert!(col.tied_with.is_empty());
        }
    }

    #[test]
    fn pareto_of_table6_p_matched_t() {
        // ANOVA (certified in anova.rs): SS nose 518/3 on 2 df, error 50/3 on 2 df, so F = 10.36.
        // For F(2, 2) the p-value is 1/(1 + F); for t on 2 df the two-sided p-value is
        // 1 - t/sqrt(2 + t^2); equating gives t^2 = 2 F^2 / (1 + 2 F): t = 3.143727128398215.
        // The line is t(0.975, 2) = 4.302652729749464 (closed form, see stats::t_quantile).
        let (f, y) = table6();
        let id = |v: f64| v;
        let t = analyse(&input(&f, &y, &id, &[])).unwrap();
        let p = t.pareto.unwrap();
        assert_eq!(p.bars[0].term, "nose");
        assert!(close(p.bars[0].value, 3.143727128398215, 1e-9), "{p:?}");
        assert!(close(p.critical, 4.302652729749464, 1e-12));
        assert!(p.bars.iter().all(|b| !b.significant));
        assert_eq!(p.df_error, 2.0);
    }

    #[test]
    fn confirmation_of_table6_by_hand() {
        // Best levels (larger): nose 3, material 3, velocity 3; grand mean 552/9 = 184/3;
        // prediction 184/3 + (202/3 - 184/3) + (199/3 - 184/3) + (187/3 - 184/3) = 220/3.
        // n_eff = 9 / (1 + 6) = 9/7; V_e = 25/3 on 2 df; F(1, 2; 0.05) = t(0.975, 2)^2 =
        // 18.51282051282051; CI of the mean +- sqrt(F V_e 7/9) = 10.954017679547384; for r = 1
        // +- sqrt(F V_e (7/9 + 1)) = 16.56091807833554 (python, math.sqrt).
        let (f, y) = table6();
        let id = |v: f64| v;
        let t = analyse(&input(&f, &y, &id, &[])).unwrap();
        let c = &t.confirmation[0];
        assert!(close(c.predicted, 220.0 / 3.0, 1e-12));
        assert_eq!(c.df_prediction, 6);
        assert!(close(c.n_eff_taguchi, 9.0 / 7.0, 1e-12));
        assert!(close(c.n_eff, 9.0 / 7.0, 1e-9));
        assert!(close(c.f_critical, 18.51282051282051, 1e-9));
        assert!(close(c.ci_mean[1] - c.predicted, 10.954017679547384, 1e-9));
        assert!(close(
            c.ci_confirmation[1] - c.predicted,
            16.56091807833554,
            1e-9
        ));
        assert_eq!(
            c.levels,
            vec![
                ("nose".to_string(), "3".to_string()),
                ("material".to_string(), "3".to_string()),
                ("velocity".to_string(), "3".to_string())
            ]
        );
    }

    #[test]
    fn pooled_confirmation_and_pareto_against_scipy() {
        // velocity pooled: V_e = (38/3 + 50/3)/4 = 22/3 on 4 df; prediction 184/3 + 6 + 5 =
        // 217/3 with n_eff = 9/(1 + 4) = 1.8. scipy 1.17.1: f.ppf(0.95, 1, 4) =
        // 7.708647422176786; sqrt(F V_e / 1.8) = 5.604070003922898; sqrt(F V_e (1/1.8 + 1)) =
        // 9.377402716361896. The Pareto stays on the designed ANOVA (2 error df).
        let (f, y) = table6();
        let id = |v: f64| v;
        let t = analyse(&input(&f, &y, &id, &["velocity"])).unwrap();
        let c = &t.confirmation[0];
        assert!(close(c.predicted, 217.0 / 3.0, 1e-12));
        assert_eq!((c.df_prediction, c.df_error), (4, 4));
        assert!(close(c.v_error, 22.0 / 3.0, 1e-12));
        assert!(close(c.f_critical, 7.708647422176786, 1e-9));
        assert!(close(c.ci_mean[1] - c.predicted, 5.604070003922898, 1e-9));
        assert!(close(
            c.ci_confirmation[1] - c.predicted,
            9.377402716361896,
            1e-9
        ));
        assert_eq!(t.pareto.unwrap().df_error, 2.0);
    }

    #[test]
    fn saturated_design_uses_pooled_error_then_lenth() {
        // Four factors fill the L9: no error df. With velocity pooled the Pareto uses the pooled
        // error (F of nose = (518/6)/(22/3) = 11.7727...; scipy: f.sf = 0.021087257240575537 on
        // (2, 4) df, t.ppf(1 - p/2, 4) = 3.6862882687781395).
        let (mut f, y) = table6();
        f.push(FactorColumn::from_labels(
            "spare",
            ["1", "2", "3", "3", "1", "2", "2", "3", "1"],
        ));
        let id = |v: f64| v;
        let t = analyse(&input(&f, &y, &id, &["velocity", "spare"])).unwrap();
        let p = t.pareto.unwrap();
        let nose = p.bars.iter().find(|b| b.term == "nose").unwrap();
        assert!(close(nose.value, 3.6862882687781395, 1e-9), "{p:?}");
        assert!(nose.significant);
        assert!(p.bars.iter().any(|b| b.term == "velocity" && b.pooled));
        assert!(p.method.contains("pooled"));
        let t = analyse(&input(&f, &y, &id, &[])).unwrap();
        let p = t.pareto.unwrap();
        assert!(p.method.contains("Lenth"), "{}", p.method);
        assert_eq!(p.bars.len(), 8);
        assert!(t.residuals.is_none());
        assert!(t.confirmation.is_empty());
    }

    #[test]
    fn unbalanced_means_are_least_squares() {
        // 2 x 2, additive y = 10 + 20 [A = 2] + 10 [B = 2], cells (1,1) twice, (2,2) twice, the
        // others once. Least-squares means: A1 = (10 + 20)/2 = 15, A2 = (30 + 40)/2 = 35;
        // B1 = 20, B2 = 30. Raw means: A1 = (10 + 10 + 20)/3 = 40/3, A2 = 110/3.
        let a = FactorColumn::from_labels("A", ["1", "1", "1", "2", "2", "2"]);
        let b = FactorColumn::from_labels("B", ["1", "1", "2", "1", "2", "2"]);
        let y = [10.0, 10.0, 20.0, 30.0, 40.0, 40.0];
        let f = [a, b];
        let fit = anova::analyse(&f, &y, &AnovaOptions::default()).unwrap();
        let t = response_table("means", &f, &y, &fit.model, &|v| v, Goal::Larger);
        assert!(!t.balanced);
        let (ca, cb) = (&t.factors[0], &t.factors[1]);
        assert!(close(ca.means[0], 15.0, 1e-12) && close(ca.means[1], 35.0, 1e-12));
        assert!(close(ca.raw_means[0], 40.0 / 3.0, 1e-12));
        assert!(close(ca.raw_means[1], 110.0 / 3.0, 1e-12));
        assert!(close(cb.means[0], 20.0, 1e-12) && close(cb.means[1], 30.0, 1e-12));
        assert!(close(ca.delta, 20.0, 1e-12));
    }

    #[test]
    fn blom_scores_against_scipy() {
        // scipy 1.17.1: norm.ppf((i - 0.375) / (3 + 0.25)) for i = 1, 2, 3 gives
        // -0.8694237732888861, 0, 0.8694237732888861; returned in the data's order.
        let z = blom_scores(&[5.0, -1.0, 2.0]);
        assert!(close(z[0], 0.8694237732888861, 1e-9));
        assert!(close(z[1], -0.8694237732888861, 1e-9));
        assert!(z[2].abs() < 1e-12);
    }

    #[test]
    fn ties_share_a_rank_and_name_each_other() {
        let (r, t) = rank_with_ties(&[5.0, 3.0, 5.0, 1.0]);
        assert_eq!(r, vec![1, 3, 1, 4]);
        assert_eq!(t, vec![vec![2], vec![], vec![0], vec![]]);
    }

    #[test]
    fn l9_pairs_are_aliased_with_the_third_factor() {
        // In L9(3^4) the interaction of columns 1 and 2 lies in columns 3 and 4: with factors in
        // columns 1-3 each pair is aliased with the remaining factor.
        let (f, y) = table6();
        let id = |v: f64| v;
        let t = analyse(&input(&f, &y, &id, &[])).unwrap();
        assert_eq!(t.pairs.len(), 3);
        for p in &t.pairs {
            assert!(!p.estimable, "{p:?}");
            assert_eq!(p.aliased_with.len(), 1, "{p:?}");
        }
        assert_eq!(t.pairs[0].aliased_with, vec!["velocity".to_string()]);
        // A replicated 3 x 2 full factorial estimates its interaction.
        let a = FactorColumn::from_labels("A", ["1", "2", "3", "1", "2", "3"].repeat(2));
        let b = FactorColumn::from_labels("B", ["1", "1", "1", "2", "2", "2"].repeat(2));
        let y: Vec<f64> = (0..12).map(|i| (i * i % 7) as f64).collect();
        let p = pairs(&[a, b], &y, &|v| v, &[]).unwrap();
        assert!(p[0].estimable && p[0].aliased_with.is_empty());
    }
}
