//! The analysis of a study whose design is not an orthogonal array: the model the design
//! supports ([`DesignModel::terms`]: main effects plus the clear two-factor interactions of a
//! fraction, the full quadratic of a response surface, main effects plus the requested
//! interactions of an optimal or screening design) fitted by least squares in coded units
//! (Householder QR in double-double, `stats::regress`), with:
//! - the ANOVA of the fit: each term's adjusted sum of squares (the rise in the residual sum of
//!   squares when its columns are dropped; for an orthogonal design the classical effect sum of
//!   squares), the residual split into lack of fit and pure error where runs have replicates;
//! - each factor's partial F test (all the terms that hold it dropped together), which ranks the
//!   factors by the rule of `ranking.rs` (significant first, ties where the F test of two mean
//!   squares cannot tell them apart);
//! - the level means of the fitted model (each level with the other factors at their coded
//!   centre), which are the raw level means in an orthogonal design;
//! - for a response surface, the stationary point in natural units and its nature
//!   (`design::rsm::fit_quadratic`, canonical analysis).
//!
//! The headline says only what these tables hold.

use super::analysis::{self, flatten, pretty};
use super::design_kinds::{DesignModel, FactorCoding, Term};
use super::resolve::Plan;
use super::responses::Observations;
use super::{ranking, Study, StudyError};
use crate::design::properties::helmert;
use crate::design::rsm;
use crate::plot::{ContributionBar, FactorEffect, LevelEffect};
use crate::report::{self, fmt_num, AnovaRow, AnovaSection, RankEntry, Report};
use crate::stats::{f_p_value, regress, sum};

/// The model columns: per term, its columns' names and values (one per observation).
struct Columns {
    terms: Vec<Term>,
    names: Vec<String>,
    cols: Vec<Vec<(String, Vec<f64>)>>,
}

/// The contrasts of level `l` of a categorical factor with `n` levels: -1/+1 for two levels
/// (as a numeric factor's low/high, so a coefficient is half the effect), else orthonormal
/// (Helmert) contrasts.
fn contrast(n: usize, l: usize) -> Vec<f64> {
    if n == 2 {
        vec![if l == 0 { -1.0 } else { 1.0 }]
    } else {
        helmert(n)[l].clone()
    }
}

/// The coded value(s) of factor `f` in run `r`: one number for a numeric factor, the
/// orthonormal contrasts of its level for a categorical one.
fn coded(plan: &Plan, model: &DesignModel, r: usize, f: usize) -> Vec<f64> {
    match model.coding[f] {
        FactorCoding::Numeric { centre, half_range } => {
            let v: f64 = plan.label(r, f).trim().parse().unwrap_or(centre);
            vec![(v - centre) / half_range]
        }
        FactorCoding::Categorical => contrast(plan.factors[f].levels.len(), plan.runs[r][f]),
    }
}

fn is_centre(plan: &Plan, model: &DesignModel, r: usize) -> bool {
    (0..model.factor_count(plan.factors.len()))
        .all(|f| coded(plan, model, r, f).iter().all(|v| v.abs() < 1e-12))
}

/// The term's column values in run `r`.
fn term_values(plan: &Plan, model: &DesignModel, t: Term, r: usize) -> Vec<f64> {
    match t {
        Term::Main(f) => coded(plan, model, r, f),
        Term::Square(f) => coded(plan, model, r, f).iter().map(|v| v * v).collect(),
        Term::Product(a, b) => {
            let (x, y) = (coded(plan, model, r, a), coded(plan, model, r, b));
            x.iter()
                .flat_map(|u| y.iter().map(move |v| u * v))
                .collect()
        }
        Term::Curvature => vec![f64::from(u8::from(is_centre(plan, model, r)))],
    }
}

fn columns(plan: &Plan, model: &DesignModel, terms: &[Term], run_of: &[usize]) -> Columns {
    let mut cols = Vec::new();
    let mut names = Vec::new();
    for &t in terms {
        let name = model.term_name(t, &plan.factors);
        let per_run: Vec<Vec<f64>> = (0..plan.runs.len())
            .map(|r| term_values(plan, model, t, r))
            .collect();
        let width = per_run.first().map_or(0, Vec::len);
        let c: Vec<(String, Vec<f64>)> = (0..width)
            .map(|j| {
                let n = if width == 1 {
                    name.clone()
                } else {
                    format!("{name}[{}]", j + 1)
                };
                (n, run_of.iter().map(|&r| per_run[r][j]).collect())
            })
            .collect();
        names.push(name);
        cols.push(c);
    }
    Columns {
        terms: terms.to_vec(),
        names,
        cols,
    }
}

/// Residual sum of squares of the model without the terms `drop` (indices into the columns).
fn sse_without(c: &Columns, drop: &[usize], y: &[f64]) -> Result<f64, StudyError> {
    let kept: Vec<(String, Vec<f64>)> = c
        .cols
        .iter()
        .enumerate()
        .filter(|(i, _)| !drop.contains(i))
        .flat_map(|(_, v)| v.iter().cloned())
        .collect();
    if kept.is_empty() {
        return Ok(sum::sum_sq_dev(y));
    }
    Ok(regress::multiple(&kept, y, true)
        .map_err(StudyError::Statistics)?
        .ss_residual)
}

/// The terms left after `[analysis] pool` (which, for these designs, drops terms from the
/// model into the error); a quadratic is fitted whole.
fn model_terms(
    study: &Study,
    plan: &Plan,
    model: &DesignModel,
) -> Result<(Vec<Term>, Vec<String>), StudyError> {
    let a = &study.spec.analysis;
    if a.pool_auto {
        return Err(study.invalid("analysis.pool_auto", "pool_auto", format!("pool_auto applies to orthogonal arrays; a {} design fits the model it supports (list terms in `pool` to drop them into the error)", study.spec.design.kind.name())));
    }
    if model.quadratic && !a.pool.is_empty() {
        return Err(study.invalid("analysis.pool", "pool", "a response surface's quadratic is fitted whole (its stationary point needs every term): remove `pool`"));
    }
    let names: Vec<String> = model
        .terms
        .iter()
        .map(|&t| model.term_name(t, &plan.factors))
        .collect();
    for p in &a.pool {
        if !names.contains(p) {
            return Err(study.invalid(
                "analysis.pool",
                &format!("\"{p}\""),
                format!(
                    "unknown term '{p}' (terms of the model: {})",
                    names.join(", ")
                ),
            ));
        }
    }
    let terms = model
        .terms
        .iter()
        .zip(&names)
        .filter(|(_, n)| !a.pool.contains(n))
        .map(|(t, _)| *t)
        .collect();
    Ok((terms, a.pool.clone()))
}

/// Everything the fit found.
struct Fitted {
    fit: regress::Fit,
    /// Per term: adjusted SS and df.
    term_ss: Vec<(f64, usize)>,
    /// Per factor: partial SS and df of all its terms.
    factor_ss: Vec<(f64, usize)>,
    /// Per term: sequential SS (terms added in order), which with the error add up to the total.
    seq_ss: Vec<f64>,
    sst: f64,
    lack_of_fit: Option<report::LackOfFitRow>,
}

fn fit_model(plan: &Plan, c: &Columns, y: &[f64], run_of: &[usize]) -> Result<Fitted, StudyError> {
    let all: Vec<(String, Vec<f64>)> = c.cols.iter().flatten().cloned().collect();
    let fit = regress::multiple(&all, y, true).map_err(StudyError::Statistics)?;
    let sse = fit.ss_residual;
    let mut term_ss = Vec::new();
    for i in 0..c.terms.len() {
        term_ss.push(((sse_without(c, &[i], y)? - sse).max(0.0), c.cols[i].len()));
    }
    let mut seq_ss = Vec::new();
    let mut before = sum::sum_sq_dev(y);
    for i in 0..c.terms.len() {
        let later: Vec<usize> = (i + 1..c.terms.len()).collect();
        let after = sse_without(c, &later, y)?;
        seq_ss.push((before - after).max(0.0));
        before = after;
    }
    let mut factor_ss = Vec::new();
    for f in 0..plan.factors.len() {
        let holds: Vec<usize> = (0..c.terms.len())
            .filter(|&i| match c.terms[i] {
                Term::Main(a) | Term::Square(a) => a == f,
                Term::Product(a, b) => a == f || b == f,
                Term::Curvature => false,
            })
            .collect();
        let df = holds.iter().map(|&i| c.cols[i].len()).sum();
        let ss = if holds.is_empty() {
            0.0
        } else {
            (sse_without(c, &holds, y)? - sse).max(0.0)
        };
        factor_ss.push((ss, df));
    }
    // Pure error: the scatter of replicate observations of one run about the run's mean.
    let mut groups: Vec<Vec<f64>> = vec![Vec::new(); plan.runs.len()];
    for (&r, &v) in run_of.iter().zip(y) {
        groups[r].push(v);
    }
    let observed = groups.iter().filter(|g| !g.is_empty()).count();
    let ss_pe = sum::sum(
        &groups
            .iter()
            .map(|g| sum::sum_sq_dev(g))
            .collect::<Vec<_>>(),
    );
    let df_pe = y.len() - observed;
    let df_lof = fit.df_residual.saturating_sub(df_pe);
    let lack_of_fit = (df_pe > 0 && df_lof > 0 && ss_pe > 0.0).then(|| {
        let ss_lof = (sse - ss_pe).max(0.0);
        let f = (ss_lof / df_lof as f64) / (ss_pe / df_pe as f64);
        report::LackOfFitRow {
            ss_lack_of_fit: ss_lof,
            df_lack_of_fit: df_lof,
            ss_pure_error: ss_pe,
            df_pure_error: df_pe,
            f,
            p: f_p_value(f, df_lof as f64, df_pe as f64),
        }
    });
    Ok(Fitted {
        sst: sum::sum_sq_dev(y),
        fit,
        term_ss,
        factor_ss,
        seq_ss,
        lack_of_fit,
    })
}

fn row(source: &str, ss: f64, df: usize, mse: Option<f64>, sst: f64) -> AnovaRow {
    let ms = (df > 0).then(|| ss / df as f64);
    let f = ms.zip(mse.filter(|m| *m > 0.0)).map(|(a, b)| a / b);
    AnovaRow {
        source: source.to_string(),
        df,
        ss,
        ms,
        f,
        p: None,
        contribution_pct: (sst > 0.0).then(|| 100.0 * ss / sst),
        pure_contribution_pct: None,
    }
}

fn anova_section(c: &Columns, fd: &Fitted, pooled: &[String]) -> AnovaSection {
    let df_e = fd.fit.df_residual;
    let sse = fd.fit.ss_residual;
    let mse = (df_e > 0).then(|| sse / df_e as f64);
    let mut rows = Vec::new();
    for ((name, &(ss, df)), &seq) in c.names.iter().zip(&fd.term_ss).zip(&fd.seq_ss) {
        let mut r = row(name, ss, df, mse, fd.sst);
        r.p = r.f.map(|f| f_p_value(f, df as f64, df_e as f64));
        r.contribution_pct = (fd.sst > 0.0).then(|| 100.0 * seq / fd.sst);
        rows.push(r);
    }
    rows.push(row("Error", sse, df_e, None, fd.sst));
    if let Some(l) = &fd.lack_of_fit {
        let mut r = row(
            "Lack of fit",
            l.ss_lack_of_fit,
            l.df_lack_of_fit,
            Some(l.ss_pure_error / l.df_pure_error as f64),
            fd.sst,
        );
        r.p = Some(l.p);
        rows.push(r);
        rows.push(row(
            "Pure error",
            l.ss_pure_error,
            l.df_pure_error,
            None,
            fd.sst,
        ));
    }
    rows.push(row("Total", fd.sst, fd.fit.n - 1, None, fd.sst));
    let title = if df_e == 0 {
        "ANOVA of the fitted model (saturated: no error degrees of freedom, no F test)".to_string()
    } else {
        format!(
            "ANOVA of the fitted model (adjusted sums of squares; error from the residual{}; contribution % from the sequential sums of squares, terms added in the order listed)",
            if fd.lack_of_fit.is_some() {
                ", split into lack of fit and pure error"
            } else {
                ""
            }
        )
    };
    AnovaSection {
        title,
        rows,
        pooled: pooled.to_vec(),
        pooling_note: if pooled.is_empty() {
            String::new()
        } else {
            format!(
                "{} dropped from the model into the error (analysis.pool)",
                pooled.join(", ")
            )
        },
        r_squared: Some(fd.fit.r_squared),
        residual_sd: (df_e > 0).then_some(fd.fit.residual_sd),
    }
}

/// The fitted model's mean at each level of each factor, the other factors at coded 0
/// (numeric: their centre; categorical: the average of their levels).
fn level_means(plan: &Plan, model: &DesignModel, c: &Columns, fit: &regress::Fit) -> Vec<Vec<f64>> {
    let coef: Vec<f64> = fit.coefficients.iter().map(|x| x.estimate).collect();
    (0..model.factor_count(plan.factors.len()))
        .map(|f| {
            (0..plan.factors[f].levels.len())
                .map(|l| {
                    let x: Vec<f64> = match model.coding[f] {
                        FactorCoding::Numeric { centre, half_range } => {
                            let v: f64 = plan.factors[f].levels[l].trim().parse().unwrap_or(centre);
                            vec![(v - centre) / half_range]
                        }
                        FactorCoding::Categorical => contrast(plan.factors[f].levels.len(), l),
                    };
                    let mut at = 1;
                    let mut y = coef[0];
                    for (t, cols) in c.terms.iter().zip(&c.cols) {
                        let vals: Vec<f64> = match *t {
                            Term::Main(a) if a == f => x.clone(),
                            Term::Square(a) if a == f => x.iter().map(|v| v * v).collect(),
                            _ => vec![0.0; cols.len()],
                        };
                        for v in vals {
                            y += coef[at] * v;
                            at += 1;
                        }
                    }
                    y
                })
                .collect()
        })
        .collect()
}

/// The range rows from the model's level means (raw means beside them).
fn range_rows(
    plan: &Plan,
    obs: &Observations,
    means: &[Vec<f64>],
    goal: crate::stats::range::Goal,
) -> Vec<report::RangeRow> {
    let mut rows: Vec<report::RangeRow> = Vec::new();
    for (f, m) in means.iter().enumerate() {
        let n = plan.factors[f].levels.len();
        let mut sums = vec![0.0; n];
        let mut counts = vec![0usize; n];
        for (r, vals) in obs.per_run.iter().enumerate() {
            sums[plan.runs[r][f]] += sum::sum(vals);
            counts[plan.runs[r][f]] += vals.len();
        }
        let raw: Vec<f64> = sums
            .iter()
            .zip(&counts)
            .map(|(s, &c)| s / c.max(1) as f64)
            .collect();
        let orthogonal = raw
            .iter()
            .zip(m)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * a.abs().max(1.0));
        let best = (0..n)
            .max_by(|&a, &b| match goal {
                crate::stats::range::Goal::Larger => m[a].total_cmp(&m[b]),
                crate::stats::range::Goal::Smaller => m[b].total_cmp(&m[a]),
            })
            .expect("at least two levels");
        let (lo, hi) = m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        rows.push(report::RangeRow {
            factor: plan.factors[f].name.clone(),
            sums,
            means: m.clone(),
            range_means: hi - lo,
            rank: 0,
            best_level: plan.factors[f].levels[best].clone(),
            basis: if orthogonal {
                "raw".into()
            } else {
                "least-squares".into()
            },
            raw_means: if orthogonal { Vec::new() } else { raw },
            std_errors: vec![None; n],
            low: vec![None; n],
            high: vec![None; n],
        });
    }
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| rows[b].range_means.total_cmp(&rows[a].range_means));
    for (k, &i) in order.iter().enumerate() {
        rows[i].rank = k + 1;
    }
    rows
}

/// The ranking by each factor's partial F (the rule of `ranking.rs`).
fn rank(
    plan: &Plan,
    fd: &Fitted,
    range: &[report::RangeRow],
    level: f64,
) -> (Vec<RankEntry>, bool) {
    let alpha = 1.0 - level;
    let df_e = fd.fit.df_residual;
    let mse = (df_e > 0)
        .then(|| fd.fit.ss_residual / df_e as f64)
        .filter(|m| *m > 0.0);
    let tested = mse.is_some();
    let mut rows: Vec<(RankEntry, f64, usize)> = (0..range.len())
        .map(|f| {
            let (ss, df) = fd.factor_ss[f];
            let ms = if df > 0 { ss / df as f64 } else { 0.0 };
            let fv = mse.map(|m| ms / m);
            let p = fv.map(|v| f_p_value(v, df as f64, df_e as f64));
            (
                RankEntry {
                    factor: plan.factors[f].name.clone(),
                    rank: 0,
                    range: range[f].range_means,
                    contribution_pct: (fd.sst > 0.0).then(|| 100.0 * ss / fd.sst),
                    f: fv,
                    p,
                    significant: p.is_some_and(|p| p < alpha),
                    pooled: false,
                    tied_with: Vec::new(),
                    best_level: range[f].best_level.clone(),
                },
                ms,
                df,
            )
        })
        .collect();
    rows.sort_by(|a, b| {
        b.0.significant
            .cmp(&a.0.significant)
            .then(b.1.total_cmp(&a.1))
    });
    let n = rows.len();
    let mut ties = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            let tied = match (tested, rows[i].0.significant, rows[j].0.significant) {
                (false, _, _) | (true, false, false) => true,
                (true, true, true) => {
                    rows[j].1 > 0.0
                        && f_p_value(rows[i].1 / rows[j].1, rows[i].2 as f64, rows[j].2 as f64)
                            >= alpha
                }
                _ => false,
            };
            if tied {
                let (a, b) = (rows[i].0.factor.clone(), rows[j].0.factor.clone());
                ties[i].push(b);
                ties[j].push(a);
            }
        }
    }
    let out = rows
        .into_iter()
        .zip(ties)
        .enumerate()
        .map(|(k, ((mut e, _, _), t))| {
            e.rank = k + 1;
            e.tied_with = t;
            e
        })
        .collect();
    (out, tested)
}

const RULE: &str = "Factors are ranked by their partial F test: all the model's terms that hold the factor (its main effect, square and interactions) dropped together, against the residual error; its contribution % is the sum of squares of those terms against the total, so an interaction counts for both its factors and the shares can add to more than 100 %. A factor significant at the study's level ranks above every one that is not; two significant factors are tied when the F test of their mean squares (larger over smaller) is not significant at that level; factors that are not significant are tied with each other.";

/// The responses less the fitted block effect (`y` itself for a design without blocks): the
/// least-squares fit of the model's other terms to them is exactly the full model's (its
/// residuals are orthogonal to every column), so the quadratic's stationary point is that of
/// the model with blocks, at the average block.
fn without_block(model: &DesignModel, c: &Columns, fit: &regress::Fit, y: &[f64]) -> Vec<f64> {
    let mut at = 1;
    let mut out = y.to_vec();
    for (t, cols) in c.terms.iter().zip(&c.cols) {
        if matches!(*t, Term::Main(f) if model.is_block(f)) {
            for (j, (_, v)) in cols.iter().enumerate() {
                let b = fit.coefficients[at + j].estimate;
                for (o, x) in out.iter_mut().zip(v) {
                    *o -= b * x;
                }
            }
        }
        at += cols.len();
    }
    out
}

/// The response surface's canonical analysis (when every factor is numeric).
fn stationary(
    plan: &Plan,
    model: &DesignModel,
    y: &[f64],
    run_of: &[usize],
) -> Result<(Vec<report::NamedValue>, Option<report::StationaryPoint>), StudyError> {
    let coding: Vec<rsm::Coding> = model
        .coding
        .iter()
        .map(|c| match *c {
            FactorCoding::Numeric { centre, half_range } => rsm::Coding { centre, half_range },
            FactorCoding::Categorical => rsm::Coding {
                centre: 0.0,
                half_range: 1.0,
            },
        })
        .collect();
    let k = model.factor_count(plan.factors.len());
    let x: Vec<Vec<f64>> = run_of
        .iter()
        .map(|&r| (0..k).map(|f| coded(plan, model, r, f)[0]).collect())
        .collect();
    let q =
        rsm::fit_quadratic(&x, y, &coding[..k]).map_err(|e| StudyError::Stats(e.to_string()))?;
    let factors = &plan.factors[..k];
    let mut names = vec!["(Intercept)".to_string()];
    names.extend(factors.iter().map(|f| f.name.clone()));
    names.extend(factors.iter().map(|f| format!("{}^2", f.name)));
    for i in 0..k {
        for j in (i + 1)..k {
            names.push(format!("{}:{}", factors[i].name, factors[j].name));
        }
    }
    let natural = names
        .into_iter()
        .zip(&q.natural_coefficients)
        .map(|(name, &value)| report::NamedValue { name, value })
        .collect();
    let point = match (
        &q.stationary_coded,
        &q.stationary_natural,
        q.stationary_response,
    ) {
        (Some(c), Some(n), Some(resp)) => {
            let mut eig = q.eigenvalues.clone();
            eig.sort_by(f64::total_cmp);
            Some(report::StationaryPoint {
                inside: c.iter().all(|v| v.abs() <= model.region + 1e-9),
                coded: c.clone(),
                natural: factors
                    .iter()
                    .zip(n)
                    .map(|(f, &value)| report::NamedValue {
                        name: f.name.clone(),
                        value,
                    })
                    .collect(),
                response: resp,
                nature: q.nature.clone(),
                eigenvalues: eig,
                region: model.region,
            })
        }
        _ => None,
    };
    Ok((natural, point))
}

/// The headline of a response surface, from its tables.
fn surface_headline(
    rep: &Report,
    sec: &report::DesignModelSection,
    ranking: &[RankEntry],
    level: f64,
    tested: bool,
) -> String {
    let mut h = format!(
        "Fitted quadratic: R^2 = {}, adjusted R^2 = {}",
        fmt_num(sec.r_squared),
        sec.adj_r_squared
            .map(fmt_num)
            .unwrap_or_else(|| "undefined".into())
    );
    match &sec.lack_of_fit {
        Some(l) => h.push_str(&format!(", lack of fit p {}.", ranking::p_text(l.p))),
        None => h.push_str(" (no lack-of-fit test: no replicated runs to give pure error)."),
    }
    match &sec.stationary {
        Some(p) => {
            let at: Vec<String> = p
                .natural
                .iter()
                .map(|n| format!("{} = {}", n.name, fmt_num(n.value)))
                .collect();
            h.push_str(&format!(
                " Its stationary point is a {} of {} = {}{} at {}, {} the region explored (coded coordinates within +-{}).",
                p.nature,
                rep.response.name,
                fmt_num(p.response),
                if rep.response.unit.is_empty() { String::new() } else { format!(" {}", rep.response.unit) },
                at.join(", "),
                if p.inside { "inside" } else { "outside" },
                fmt_num(p.region)
            ));
        }
        None => h.push_str(" The quadratic has no unique stationary point (B is singular)."),
    }
    let pct = fmt_num(100.0 * (1.0 - level));
    if tested {
        let sig: Vec<String> = ranking
            .iter()
            .filter(|e| e.significant)
            .map(|e| {
                format!(
                    "{} (F = {}, p {})",
                    e.factor,
                    fmt_num(e.f.unwrap_or(f64::NAN)),
                    ranking::p_text(e.p.unwrap_or(f64::NAN))
                )
            })
            .collect();
        if sig.is_empty() {
            h.push_str(&format!(
                " No factor is significant at the {pct} % level (partial F of all its terms)."
            ));
        } else {
            h.push_str(&format!(
                " Significant at the {pct} % level (partial F of all its terms): {}.",
                sig.join(", ")
            ));
        }
    } else {
        h.push_str(" No F test: the fit leaves no error degrees of freedom.");
    }
    h
}

/// The half-normal plot of a two-level fraction's single-df terms (Lenth's margin when saturated).
fn half_normal(
    c: &Columns,
    fd: &Fitted,
    model: &DesignModel,
    unit: &str,
) -> Option<report::HalfNormalData> {
    let coef: Vec<f64> = fd.fit.coefficients.iter().map(|x| x.estimate).collect();
    let mut at = 1;
    let mut contrasts = Vec::new();
    for (i, cols) in c.cols.iter().enumerate() {
        let block = matches!(c.terms[i], Term::Main(f) if model.is_block(f));
        if cols.len() == 1 && c.terms[i] != Term::Curvature && !block {
            contrasts.push((
                c.names[i].clone(),
                coef[at].signum() * fd.term_ss[i].0.sqrt(),
            ));
        }
        at += cols.len();
    }
    let l = crate::stats::lenth::analyse(&contrasts).ok()?;
    Some(super::analysis::half_normal_data(
        &l.points,
        unit,
        (fd.fit.df_residual == 0).then_some(l.margin_of_error),
    ))
}

/// The report's section on the design and the model fitted to it.
fn model_section(
    study: &Study,
    model: &DesignModel,
    fd: &Fitted,
    pooled: &[String],
    natural_coefficients: Vec<report::NamedValue>,
    stationary: Option<report::StationaryPoint>,
) -> report::DesignModelSection {
    let df_e = fd.fit.df_residual;
    report::DesignModelSection {
        kind: study.spec.design.kind.name().into(),
        model: model.model_text.clone()
            + &if pooled.is_empty() {
                String::new()
            } else {
                format!("; dropped into the error: {}", pooled.join(", "))
            },
        properties: model
            .properties
            .iter()
            .map(|(a, b)| [a.clone(), b.clone()])
            .collect(),
        aliases: model
            .aliases
            .iter()
            .map(|(e, a)| report::AliasRow {
                effect: e.clone(),
                aliases: a.clone(),
            })
            .collect(),
        coefficients: fd
            .fit
            .coefficients
            .iter()
            .map(|x| report::CoefficientRow {
                term: x.term.clone(),
                estimate: x.estimate,
                std_error: x.std_error,
                t: x.t,
                p: x.p,
            })
            .collect(),
        r_squared: fd.fit.r_squared,
        adj_r_squared: Some(fd.fit.adj_r_squared).filter(|v| v.is_finite() && df_e > 0),
        residual_sd: (df_e > 0).then_some(fd.fit.residual_sd),
        df_residual: df_e,
        lack_of_fit: fd.lack_of_fit.clone(),
        natural_coefficients,
        stationary,
        contour: None,
    }
}

/// Analyses a study whose plan carries a [`DesignModel`] and fills the report.
pub(super) fn analyse(
    study: &Study,
    plan: &Plan,
    obs: &Observations,
    model: &DesignModel,
) -> Result<Report, StudyError> {
    let level = study.spec.analysis.level;
    let goal = analysis::goal(study)?;
    let (y, _labels) = flatten(plan, obs);
    let run_of: Vec<usize> = obs
        .per_run
        .iter()
        .enumerate()
        .flat_map(|(r, v)| std::iter::repeat_n(r, v.len()))
        .collect();
    let (terms, pooled) = model_terms(study, plan, model)?;
    let c = columns(plan, model, &terms, &run_of);
    let fd = fit_model(plan, &c, &y, &run_of)?;
    let means = level_means(plan, model, &c, &fd.fit);
    let range = range_rows(plan, obs, &means, goal);
    let (ranking, tested) = rank(plan, &fd, &range, level);
    let mut rep = analysis::report_skeleton(plan, obs);
    rep.range = range.clone();
    rep.anova = vec![anova_section(&c, &fd, &pooled)];
    rep.ranking = ranking.clone();
    rep.ranking_rule = RULE.into();
    let (natural_coefficients, stationary_point) = if model.quadratic {
        stationary(plan, model, &without_block(model, &c, &fd.fit, &y), &run_of)?
    } else {
        (Vec::new(), None)
    };
    let df_e = fd.fit.df_residual;
    let sec = model_section(
        study,
        model,
        &fd,
        &pooled,
        natural_coefficients,
        stationary_point,
    );
    let y_label = report::with_unit(
        pretty(&obs.name).split(" (").next().unwrap_or(&obs.name),
        &obs.unit,
    );
    rep.figures.main_effects = Some(report::MainEffectsData {
        y_label,
        grand_mean: sum::mean(&y),
        factors: range
            .iter()
            .zip(&plan.factors)
            .map(|(r, f)| FactorEffect {
                factor: r.factor.clone(),
                levels: f
                    .levels
                    .iter()
                    .zip(&r.means)
                    .map(|(l, &m)| LevelEffect {
                        level: l.clone(),
                        mean: m,
                        std_error: None,
                    })
                    .collect(),
            })
            .collect(),
    });
    rep.figures.contribution = rep.anova[0]
        .rows
        .iter()
        .filter(|r| !matches!(r.source.as_str(), "Total" | "Lack of fit" | "Pure error"))
        .map(|r| ContributionBar {
            source: r.source.clone(),
            percent: r.contribution_pct.unwrap_or(0.0),
            pooled: false,
        })
        .collect();
    if study.spec.design.kind == super::spec::DesignKind::Fractional {
        rep.figures.half_normal = half_normal(&c, &fd, model, &obs.unit);
    }
    if !model.quadratic {
        for t in &terms {
            if let Term::Product(a, b) = *t {
                rep.figures
                    .interactions
                    .push(analysis::interaction_data(plan, obs, a, b));
            }
        }
    }
    if let Some(kind) = &study.spec.analysis.sn {
        analysis::rep_sn(study, plan, obs, kind, &mut rep)?;
    }
    if let Some(g) = &study.spec.analysis.regression {
        let (yy, labels) = flatten(plan, obs);
        analysis::regression(study, plan, &yy, &labels, g, obs, &mut rep)
            .map_err(|e| e.at_key(study, "analysis.regression", "[analysis.regression]"))?;
    }
    let alpha = 1.0 - level;
    rep.headline = if model.quadratic {
        surface_headline(&rep, &sec, &ranking, level, tested)
    } else {
        let inter: Vec<String> = rep.anova[0]
            .rows
            .iter()
            .filter(|r| r.source.contains(':') && r.p.is_some_and(|p| p < alpha))
            .map(|r| r.source.clone())
            .collect();
        // A factor's share is of all the terms that hold it (its partial F), so with
        // interactions in the model the shares overlap: say so where they are given.
        let share = if terms.iter().any(|t| matches!(t, Term::Product(..))) {
            "of the variation with its interactions"
        } else {
            "of the variation"
        };
        format!(
            "{} Model: {}.",
            ranking::headline(&ranking, &inter, level, goal, tested, share),
            model.model_text
        )
    };
    let mut warnings = Vec::new();
    if study.spec.response.source == super::spec::ResponseSource::ModelCriticalAngle
        && model.replicates.iter().any(|&n| n > 1)
    {
        warnings.push(format!("the design repeats {} of its points (centre or repeated runs), but the model gives one value per point: the repeats are computed once, so there is no pure error and no lack-of-fit test", model.replicates.iter().filter(|&&n| n > 1).count()));
    }
    if df_e == 0 {
        warnings.push("the fitted model is saturated: no residual degrees of freedom, so no F test; drop terms into the error with `[analysis] pool` or judge the effects on the half-normal plot".into());
    }
    rep.warnings = warnings;
    rep.design_model = Some(sec);
    if model.quadratic {
        report::add_contour(&mut rep, &surface_geometry(plan, model));
    }
    Ok(rep)
}

/// What the report's contour figure needs of a response surface: each factor's centre in
/// natural units and the design's distinct points in natural units with their replicates.
fn surface_geometry(plan: &Plan, model: &DesignModel) -> report::SurfaceGeometry {
    let natural = |f: usize, c: f64| match model.coding[f] {
        FactorCoding::Numeric { centre, half_range } => centre + half_range * c,
        FactorCoding::Categorical => c,
    };
    // The design's own factors: a blocked design's `block` factor is no axis of the surface.
    let k = model.factor_count(plan.factors.len());
    report::SurfaceGeometry {
        factors: plan.factors[..k]
            .iter()
            .zip(&model.coding)
            .map(|(f, c)| report::SurfaceFactor {
                name: f.name.clone(),
                centre: match *c {
                    FactorCoding::Numeric { centre, .. } => Some(centre),
                    FactorCoding::Categorical => None,
                },
            })
            .collect(),
        points: (0..plan.runs.len())
            .map(|r| report::SurfacePoint {
                natural: (0..k)
                    .map(|f| natural(f, coded(plan, model, r, f)[0]))
                    .collect(),
                runs: model.replicates.get(r).copied().unwrap_or(1),
            })
            .collect(),
    }
}
