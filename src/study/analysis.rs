//! The statistics of a study's responses, through the stats engine: range analysis (and of the
//! S/N ratio), ANOVA (and the pooled one), regression on a numeric factor; then the report's
//! tables, figure data and the one-sentence ranking.

use super::resolve::Plan;
use super::responses::Observations;
use super::{ranking, Study, StudyError};
use crate::plot::{
    BandPoint, ContributionBar, FactorEffect, HalfNormalPoint, InteractionData, LevelEffect,
    RegressionPlot,
};
use crate::report::{self, poly_text, AnovaSection, Report};
use crate::stats::{anova, factor::FactorColumn, range, regress, sn};

fn stats_err(e: crate::stats::StatsError) -> StudyError {
    StudyError::Statistics(e)
}

/// A name with its unit suffix written out: `velocity_m_s` -> `velocity (m/s)` (the plots' one
/// rule, [`crate::plot::style::axis_name`]).
pub fn pretty(name: &str) -> String {
    crate::plot::style::axis_name(name)
}

/// The observations flattened: y and, per factor, the label of each observation.
pub(crate) fn flatten<'a>(plan: &'a Plan, obs: &Observations) -> (Vec<f64>, Vec<Vec<&'a str>>) {
    let mut y = Vec::new();
    let mut labels = vec![Vec::new(); plan.factors.len()];
    for (r, vals) in obs.per_run.iter().enumerate() {
        for &v in vals {
            y.push(v);
            for (f, l) in labels.iter_mut().enumerate() {
                l.push(plan.label(r, f));
            }
        }
    }
    (y, labels)
}

/// The observations as the statistics engine fits them: a measured column as the statistics
/// commands read its file (the exact values centred on the first, in file order, with the
/// offset to add back), any other response as flattened, with no offset.
pub(crate) fn fit_frame<'a>(
    plan: &'a Plan,
    obs: &Observations,
) -> (Vec<f64>, Vec<Vec<&'a str>>, crate::stats::decimal::Offset) {
    match &obs.exact {
        Some(e) => {
            let labels: Vec<Vec<&str>> = (0..plan.factors.len())
                .map(|f| e.rows.iter().map(|&(run, _)| plan.label(run, f)).collect())
                .collect();
            (e.rows.iter().map(|r| r.1).collect(), labels, e.offset)
        }
        None => {
            let (y, labels) = flatten(plan, obs);
            (y, labels, Default::default())
        }
    }
}

pub(crate) fn factor_columns(
    plan: &Plan,
    labels: &[Vec<&str>],
) -> Result<Vec<FactorColumn>, StudyError> {
    plan.factors
        .iter()
        .zip(labels)
        .map(|(f, l)| {
            FactorColumn::with_levels(&f.name, l.iter().copied(), &f.levels).map_err(stats_err)
        })
        .collect()
}

pub(crate) fn goal(study: &Study) -> Result<range::Goal, StudyError> {
    match study.spec.analysis.goal.as_str() {
        "larger" => Ok(range::Goal::Larger),
        "smaller" => Ok(range::Goal::Smaller),
        g => Err(study.invalid(
            "analysis.goal",
            &format!("\"{g}\""),
            format!("goal '{g}' is not `larger` or `smaller`"),
        )),
    }
}

fn range_rows(a: &range::RangeAnalysis) -> Vec<report::RangeRow> {
    a.factors
        .iter()
        .map(|f| report::RangeRow {
            factor: f.factor.clone(),
            sums: f.sums.clone(),
            means: f.means.clone(),
            range_means: f.range_means,
            rank: f.rank,
            best_level: f.best_level.clone(),
            basis: match f.basis {
                range::MeansBasis::Raw => "raw".into(),
                range::MeansBasis::LeastSquares => "least-squares".into(),
            },
            raw_means: f.raw_means.clone(),
            std_errors: f.std_errors.clone(),
            low: f.low.clone(),
            high: f.high.clone(),
        })
        .collect()
}

fn effects(a: &range::RangeAnalysis, sd: Option<f64>) -> Vec<FactorEffect> {
    a.factors
        .iter()
        .map(|f| FactorEffect {
            factor: f.factor.clone(),
            levels: f
                .levels
                .iter()
                .zip(&f.means)
                .zip(&f.counts)
                .zip(&f.std_errors)
                .map(|(((l, m), &n), se)| LevelEffect {
                    level: l.clone(),
                    mean: *m,
                    // The fitted model's standard error of the mean when there is one (it is
                    // sd / sqrt(n) for orthogonal data), else the plain one.
                    std_error: se.or_else(|| sd.filter(|_| n > 0).map(|s| s / (n as f64).sqrt())),
                })
                .collect(),
        })
        .collect()
}

fn section(title: String, t: &anova::AnovaTable) -> AnovaSection {
    let note = if t.pooling.is_empty() {
        t.notes.join(" ")
    } else {
        t.pooling
            .iter()
            .map(|p| format!("{} pooled ({})", p.source, p.reason))
            .collect::<Vec<_>>()
            .join("; ")
    };
    AnovaSection {
        title,
        rows: t
            .rows
            .iter()
            .map(|r| report::AnovaRow {
                source: r.source.clone(),
                df: r.df,
                ss: r.ss,
                ms: r.ms,
                f: r.f,
                p: r.p,
                contribution_pct: Some(r.percent),
                pure_contribution_pct: r.percent_pure,
            })
            .collect(),
        pooled: t.pooled.clone(),
        pooling_note: note,
        r_squared: Some(t.r_squared),
        residual_sd: t.residual_sd,
    }
}

fn sn_kind(study: &Study, s: &str) -> Result<sn::SnKind, StudyError> {
    match s.to_ascii_lowercase().as_str() {
        "larger-the-better" => Ok(sn::SnKind::LargerTheBetter),
        "smaller-the-better" => Ok(sn::SnKind::SmallerTheBetter),
        "nominal-i" => Ok(sn::SnKind::NominalTypeI),
        "nominal-ii" => Ok(sn::SnKind::NominalTypeII),
        _ => Err(study.invalid(
            "analysis.sn",
            &format!("\"{s}\""),
            format!("'{s}' is not larger-the-better, smaller-the-better, nominal-i or nominal-ii"),
        )),
    }
}

/// Analyses the observations and fills the report (run info and paper check come later).
pub fn analyse(study: &Study, plan: &Plan, obs: &Observations) -> Result<Report, StudyError> {
    let spec = &study.spec.analysis;
    if !(spec.level > 0.0 && spec.level < 1.0) {
        return Err(study.invalid(
            "analysis.level",
            "level",
            format!("confidence level {} is not between 0 and 1", spec.level),
        ));
    }
    if let Some(model) = &plan.model {
        return super::surface::analyse(study, plan, obs, model);
    }
    let (y, labels) = flatten(plan, obs);
    let (fit_y, fit_labels, offset) = fit_frame(plan, obs);
    let fit_cols = factor_columns(plan, &fit_labels)?;
    let mut ra = range::analyse_in_frame(
        &fit_cols,
        &fit_y,
        &offset,
        range::RangeOptions { goal: goal(study)? },
    )
    .map_err(stats_err)?;
    let mut tables = anova_tables(study, plan, &fit_cols, &fit_y)?;
    // Level means from the fitted model (main effects and the declared interactions) where the
    // data are not orthogonal; the raw means, exactly, where they are.
    range::use_marginal_means(&mut ra, &fit_cols, &tables.base.model, spec.level, &|v| {
        offset.restore(v)
    })
    .map_err(stats_err)?;
    tables.base.grand_mean = offset.restore(tables.base.grand_mean);
    if let Some(t) = &mut tables.pooled {
        t.grand_mean = offset.restore(t.grand_mean);
    }
    let mut rep = report_skeleton(plan, obs);
    rep.range = range_rows(&ra);
    rep.anova = tables.sections.clone();
    effect_figures(plan, obs, &ra, &tables, &mut rep);
    if let Some(kind) = &spec.sn {
        rep_sn(study, plan, obs, kind, &mut rep)?;
    }
    if let Some(g) = &spec.regression {
        regression(study, plan, &y, &labels, g, obs, &mut rep)
            .map_err(|e| e.at_key(study, "analysis.regression", "[analysis.regression]"))?;
    }
    let pooled_significant = tables
        .pooled
        .as_ref()
        .map(|t| pooled_but_significant(&tables.base, t))
        .unwrap_or_default();
    answer(study, plan, &ra, &tables, &pooled_significant, &mut rep)?;
    let mut warnings: Vec<String> = tables.base.notes.clone();
    if let Some(t) = &tables.pooled {
        warnings.extend(significant_pooled(&tables.base, t));
    }
    rep.warnings = warnings;
    rep.taguchi = super::taguchi::section(study, plan, obs, &rep)?;
    Ok(rep)
}

/// The study's ANOVA: the table as designed and, when asked for, the one with terms pooled,
/// with the report sections of both.
struct AnovaTables {
    base: anova::AnovaTable,
    pooled: Option<anova::AnovaTable>,
    sections: Vec<AnovaSection>,
}

/// The interaction terms of the plan, each as its factor names.
fn interaction_names(plan: &Plan) -> Vec<Vec<String>> {
    plan.interactions
        .iter()
        .map(|&(a, b)| vec![plan.factors[a].name.clone(), plan.factors[b].name.clone()])
        .collect()
}

/// Checks that every term to pool is a term of the model.
fn check_pool_terms(study: &Study, plan: &Plan) -> Result<(), StudyError> {
    let terms: Vec<String> = plan
        .factors
        .iter()
        .map(|f| f.name.clone())
        .chain(interaction_names(plan).iter().map(|v| v.join(":")))
        .collect();
    for p in &study.spec.analysis.pool {
        if !terms.contains(p) {
            return Err(study.invalid(
                "analysis.pool",
                &format!("\"{p}\""),
                format!("unknown term '{p}' (terms: {})", terms.join(", ")),
            ));
        }
    }
    Ok(())
}

/// Where the error of the designed ANOVA comes from, in words.
fn base_title(plan: &Plan, base: &anova::AnovaTable, n_obs: usize) -> String {
    if base.saturated {
        return "ANOVA (saturated: no error degrees of freedom, no F test)".to_string();
    }
    let error_from = if plan.error_columns.is_empty() {
        "replicates".to_string()
    } else {
        format!(
            "column{} {}",
            if plan.error_columns.len() > 1 {
                "s"
            } else {
                ""
            },
            plan.error_columns
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let and_replicates = n_obs > plan.runs.len() && !plan.error_columns.is_empty();
    format!(
        "ANOVA (error from {error_from}{})",
        if and_replicates {
            " and replicates"
        } else {
            ""
        }
    )
}

fn anova_tables(
    study: &Study,
    plan: &Plan,
    cols: &[FactorColumn],
    y: &[f64],
) -> Result<AnovaTables, StudyError> {
    let spec = &study.spec.analysis;
    check_pool_terms(study, plan)?;
    let interactions = interaction_names(plan);
    let base = anova::analyse(
        cols,
        y,
        &anova::AnovaOptions {
            interactions: interactions.clone(),
            ..Default::default()
        },
    )
    .map_err(stats_err)?;
    let mut sections = vec![section(base_title(plan, &base, y.len()), &base)];
    let pooled = if !spec.pool.is_empty() || spec.pool_auto {
        let t = anova::analyse(
            cols,
            y,
            &anova::AnovaOptions {
                interactions,
                pool: spec.pool.clone(),
                pool_auto: spec.pool_auto,
                ..Default::default()
            },
        )
        .map_err(stats_err)?;
        let pooled_names = if t.pooled.is_empty() {
            "nothing".to_string()
        } else {
            t.pooled.join(", ")
        };
        sections.push(section(
            format!("ANOVA with {pooled_names} pooled into the error"),
            &t,
        ));
        Some(t)
    } else {
        None
    };
    Ok(AnovaTables {
        base,
        pooled,
        sections,
    })
}

/// The report's response, factors and design rows.
pub(super) fn report_skeleton(plan: &Plan, obs: &Observations) -> Report {
    Report {
        response: report::ResponseInfo {
            name: obs.name.clone(),
            unit: obs.unit.clone(),
            source: obs.source.clone(),
        },
        factors: plan
            .factors
            .iter()
            .zip(&plan.columns)
            .map(|(f, &c)| report::FactorInfo {
                name: f.name.clone(),
                column: c,
                levels: f.levels.clone(),
            })
            .collect(),
        design: report::DesignInfo {
            array: plan.array.clone(),
            chosen: plan.chosen.clone(),
            error_columns: plan.error_columns.clone(),
            rows: (0..plan.runs.len())
                .map(|r| report::DesignRow {
                    run: r + 1,
                    levels: plan.runs[r].iter().map(|l| l + 1).collect(),
                    responses: obs.per_run[r].clone(),
                    notes: obs.notes[r].clone(),
                })
                .collect(),
        },
        ..Default::default()
    }
}

/// Main effects, contributions, the half-normal plot and the interaction plots.
fn effect_figures(
    plan: &Plan,
    obs: &Observations,
    ra: &range::RangeAnalysis,
    tables: &AnovaTables,
    rep: &mut Report,
) {
    let last = tables.pooled.as_ref().unwrap_or(&tables.base);
    let y_label = report::with_unit(
        pretty(&obs.name).split(" (").next().unwrap_or(&obs.name),
        &obs.unit,
    );
    rep.figures.main_effects = Some(report::MainEffectsData {
        y_label,
        grand_mean: ra.grand_mean,
        factors: effects(ra, last.residual_sd),
    });
    rep.figures.contribution = last
        .rows
        .iter()
        .filter(|r| r.source != "Total")
        .map(|r| ContributionBar {
            source: r.source.clone(),
            percent: r.percent,
            pooled: false,
        })
        .collect();
    super::taguchi::mark_pooled(&mut rep.figures.contribution, last);
    rep.figures.half_normal = half_normal(&tables.base, &obs.unit);
    for &(a, b) in &plan.interactions {
        rep.figures
            .interactions
            .push(interaction_data(plan, obs, a, b));
    }
}

/// The S/N ratio of every run, its range analysis and main-effects plot.
pub(super) fn rep_sn(
    study: &Study,
    plan: &Plan,
    obs: &Observations,
    kind: &str,
    rep: &mut Report,
) -> Result<(), StudyError> {
    let kind = sn_kind(study, kind)?;
    let mut values = Vec::new();
    for (r, v) in obs.per_run.iter().enumerate() {
        let desc = plan
            .factors
            .iter()
            .enumerate()
            .map(|(f, fac)| format!("{}={}", fac.name, plan.label(r, f)))
            .collect::<Vec<_>>()
            .join(", ");
        values.push(sn::ratio(kind, v, &desc).map_err(stats_err)?);
    }
    let run_labels: Vec<Vec<&str>> = (0..plan.factors.len())
        .map(|f| (0..plan.runs.len()).map(|r| plan.label(r, f)).collect())
        .collect();
    let rcols = factor_columns(plan, &run_labels)?;
    let rs = range::analyse(
        &rcols,
        &values,
        range::RangeOptions {
            goal: range::Goal::Larger,
        },
    )
    .map_err(stats_err)?;
    rep.figures.main_effects_sn = Some(report::MainEffectsData {
        y_label: "S/N ratio (dB)".into(),
        grand_mean: rs.grand_mean,
        factors: effects(&rs, None),
    });
    rep.sn = Some(report::SnSection {
        kind: kind.name().to_string(),
        values_db: values,
        range: range_rows(&rs),
    });
    Ok(())
}

/// The half-normal plot of the single-df contrasts, for any design with at least two of them:
/// with Lenth's margin of error when the design is saturated (no F test), without it otherwise.
fn half_normal(base: &anova::AnovaTable, unit: &str) -> Option<report::HalfNormalData> {
    let (points, margin_of_error) = match &base.lenth {
        Some(l) => (l.points.clone(), Some(l.margin_of_error)),
        None => (
            crate::stats::lenth::analyse(&base.contrasts).ok()?.points,
            None,
        ),
    };
    Some(half_normal_data(&points, unit, margin_of_error))
}

/// The half-normal figure's data from Lenth's points, with the margin of error drawn when given.
pub(super) fn half_normal_data(
    points: &[crate::stats::lenth::HalfNormalPoint],
    unit: &str,
    margin_of_error: Option<f64>,
) -> report::HalfNormalData {
    report::HalfNormalData {
        y_label: report::with_unit("absolute contrast", unit),
        points: points
            .iter()
            .map(|p| HalfNormalPoint {
                label: p.label.clone(),
                abs_effect: p.contrast.abs(),
                quantile: p.half_normal_quantile,
            })
            .collect(),
        margin_of_error,
    }
}

/// Warnings for terms pooled into the error that are themselves significant against the
/// unpooled error: pooling them inflates the error mean square, so the pooled F tests are
/// conservative and can hide real effects.
/// Pooled terms that are significant on their own against the unpooled error: (source, F, p).
fn pooled_but_significant(
    base: &anova::AnovaTable,
    pooled: &anova::AnovaTable,
) -> Vec<(String, f64, f64)> {
    let Some(err) = base.row("Error").filter(|r| r.df > 0) else {
        return Vec::new();
    };
    let Some(mse) = err.ms.filter(|&m| m > 0.0) else {
        return Vec::new();
    };
    pooled
        .pooling
        .iter()
        .filter_map(|p| {
            let f = p.ms / mse;
            let pv = crate::stats::f_p_value(f, p.df as f64, err.df as f64);
            (pv < 0.05).then(|| (p.source.clone(), f, pv))
        })
        .collect()
}

fn significant_pooled(base: &anova::AnovaTable, pooled: &anova::AnovaTable) -> Vec<String> {
    let mse = base.row("Error").and_then(|r| r.ms).unwrap_or(f64::NAN);
    let pooled_mse = pooled.row("Error").and_then(|r| r.ms);
    pooled_but_significant(base, pooled)
        .into_iter()
        .map(|(source, f, pv)| {
            format!(
                "pooled term {} is itself significant against the unpooled error (F = {}, p = {}; its mean square is {}x the error mean square{}): pooling it inflates the error, so the pooled F tests are conservative and may be misleading; consider not pooling it",
                source,
                report::fmt_num(f),
                report::fmt_num(pv),
                report::fmt_num(f),
                pooled_mse
                    .map(|m| format!(", the pooled error mean square {} against {}", report::fmt_num(m), report::fmt_num(mse)))
                    .unwrap_or_default()
            )
        })
        .collect()
}

pub(super) fn interaction_data(
    plan: &Plan,
    obs: &Observations,
    a: usize,
    b: usize,
) -> InteractionData {
    let (na, nb) = (plan.factors[a].levels.len(), plan.factors[b].levels.len());
    let mut sum = vec![vec![0.0; na]; nb];
    let mut n = vec![vec![0usize; na]; nb];
    for (r, vals) in obs.per_run.iter().enumerate() {
        let (i, j) = (plan.runs[r][a], plan.runs[r][b]);
        for v in vals {
            sum[j][i] += v;
            n[j][i] += 1;
        }
    }
    InteractionData {
        factor_a: plan.factors[a].name.clone(),
        factor_b: plan.factors[b].name.clone(),
        levels_a: plan.factors[a].levels.clone(),
        levels_b: plan.factors[b].levels.clone(),
        cell_means: (0..nb)
            .map(|j| {
                (0..na)
                    .map(|i| (n[j][i] > 0).then(|| sum[j][i] / n[j][i] as f64))
                    .collect()
            })
            .collect(),
    }
}

pub(super) fn regression(
    study: &Study,
    plan: &Plan,
    y: &[f64],
    labels: &[Vec<&str>],
    g: &super::spec::RegressionSpec,
    obs: &Observations,
    rep: &mut Report,
) -> Result<(), StudyError> {
    let needle = format!("\"{}\"", g.x);
    let f = plan.factor_index(&g.x).ok_or_else(|| {
        study.invalid(
            "analysis.regression.x",
            &needle,
            format!(
                "unknown factor '{}' (factors: {})",
                g.x,
                plan.factors
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )
    })?;
    let mut x = Vec::with_capacity(y.len());
    for l in &labels[f] {
        x.push(l.trim().parse::<f64>().map_err(|_| study.invalid("analysis.regression.x", &needle, format!("factor '{}' has the level '{l}', which is not a number; regression needs a numeric factor", g.x)))?);
    }
    if g.degree == 0 {
        return Err(study.invalid(
            "analysis.regression.degree",
            "degree",
            "degree must be at least 1",
        ));
    }
    let fit = regress::polynomial(&x, y, g.degree, g.intercept).map_err(stats_err)?;
    let level = study.spec.analysis.level;
    let coefs: Vec<f64> = fit.coefficients.iter().map(|c| c.estimate).collect();
    let full: Vec<f64> = if g.intercept {
        coefs.clone()
    } else {
        std::iter::once(0.0).chain(coefs.iter().copied()).collect()
    };
    let var =
        g.x.split('_')
            .next()
            .unwrap_or("x")
            .chars()
            .next()
            .unwrap_or('x')
            .to_string();
    let equation = format!(
        "{} = {}   ({var} = {})",
        obs.name,
        poly_text(&full)
            .replace(" x", &format!(" {var}"))
            .replace("x^", &format!("{var}^")),
        pretty(&g.x)
    );
    let mut predictions = Vec::new();
    for &x0 in &g.predict {
        let p = fit.predict(x0, level).map_err(stats_err)?;
        predictions.push(report::PredictionRow {
            x: x0,
            fit: p.fit,
            ci: p.ci,
            pi: p.pi,
        });
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = g
        .predict
        .iter()
        .fold((lo, hi), |(a, b), &v| (a.min(v), b.max(v)));
    let band: Vec<BandPoint> = if fit.df_residual > 0 {
        (0..=60)
            .map(|k| lo + (hi - lo) * k as f64 / 60.0)
            .filter_map(|xk| {
                fit.predict(xk, level).ok().map(|p| BandPoint {
                    x: xk,
                    fit: p.fit,
                    ci_low: p.ci[0],
                    ci_high: p.ci[1],
                    pi_low: p.pi[0],
                    pi_high: p.pi[1],
                })
            })
            .collect()
    } else {
        Vec::new()
    };
    if !band.is_empty() {
        rep.figures.regression = Some(RegressionPlot {
            title: format!("{}, degree {} fit", obs.name, g.degree),
            x_label: pretty(&g.x),
            y_label: report::with_unit(&obs.name, &obs.unit),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
            band,
            level,
        });
    }
    rep.regression = Some(report::RegressionSection {
        x: g.x.clone(),
        y: obs.name.clone(),
        degree: g.degree,
        equation,
        coefficients: fit
            .coefficients
            .iter()
            .map(|c| report::CoefficientRow {
                term: c.term.clone(),
                estimate: c.estimate,
                std_error: c.std_error,
                t: c.t,
                p: c.p,
            })
            .collect(),
        r_squared: fit.r_squared,
        adj_r_squared: fit.adj_r_squared,
        residual_sd: fit.residual_sd,
        df_residual: fit.df_residual,
        f: fit.f,
        level,
        predictions,
    });
    Ok(())
}

/// The ranking, its rule and the headline: a curve-fit study (one factor, regressed on) leads
/// with its curve; any other with its ranking, and the regression's fit beside it.
fn answer(
    study: &Study,
    plan: &Plan,
    ra: &range::RangeAnalysis,
    tables: &AnovaTables,
    pooled_significant: &[(String, f64, f64)],
    rep: &mut Report,
) -> Result<(), StudyError> {
    let level = study.spec.analysis.level;
    let last = tables.pooled.as_ref().unwrap_or(&tables.base);
    let input = ranking::RankingInput {
        range: ra,
        base: &tables.base,
        last,
        level,
    };
    rep.ranking = ranking::rank(&input);
    rep.ranking_rule = ranking::rule_text(&input);
    let alpha = 1.0 - level;
    let interactions: Vec<String> = last
        .rows
        .iter()
        .filter(|r| r.source.contains(':') && r.p.is_some_and(|p| p < alpha))
        .map(|r| r.source.clone())
        .collect();
    let tested = last.rows.iter().any(|r| r.p.is_some());
    let curve = plan.factors.len() == 1 && rep.regression.is_some();
    rep.headline = match (&rep.regression, curve) {
        (Some(reg), true) => ranking::curve_headline(reg, &rep.response.unit),
        (reg, _) => {
            let mut h = ranking::headline(
                &rep.ranking,
                &interactions,
                level,
                goal(study)?,
                tested,
                "of the variation",
            ) + &pooled_note(pooled_significant);
            if let Some(reg) = reg {
                h.push_str(&format!(
                    " Regression on {}: R^2 = {}, adjusted R^2 = {}.{}",
                    reg.x,
                    report::fmt_num(reg.r_squared),
                    Some(reg.adj_r_squared)
                        .filter(|v| v.is_finite())
                        .map(report::fmt_num)
                        .unwrap_or_else(|| "undefined".into()),
                    ranking::weak_fit_note(reg)
                ));
            }
            h
        }
    };
    Ok(())
}

/// The ranking's note on pooled terms that are significant on their own (empty when none).
fn pooled_note(pooled_significant: &[(String, f64, f64)]) -> String {
    if pooled_significant.is_empty() {
        return String::new();
    }
    let list: Vec<String> = pooled_significant
        .iter()
        .map(|(s, _, p)| format!("{s} (p = {})", report::fmt_num(*p)))
        .collect();
    format!(
        " Pooled into the error but significant on its own against the unpooled error: {}; the \
         tests above are conservative.",
        list.join(", ")
    )
}
