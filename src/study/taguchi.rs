//! The study's Taguchi analysis (issue 14 item 4): gathers the observations, the study's model
//! (main effects plus declared interactions, pooling as asked) and the S/N ratios of the runs,
//! hands them to `stats::taguchi`, and labels the result for the report. It owns the wiring
//! only; the statistics are in `stats::taguchi`, the tables and figures in `report::taguchi`.

use super::analysis::{factor_columns, fit_frame, goal, pretty};
use super::resolve::Plan;
use super::responses::Observations;
use super::{Study, StudyError};
use crate::plot::ContributionBar;
use crate::report::{self, Report, TaguchiSection};
use crate::stats::anova::AnovaTable;
use crate::stats::taguchi::{self, SnInput, TaguchiInput};

/// The Taguchi section of the report, from the same observations the ANOVA used (`rep` is the
/// report so far: its S/N ratios and the interactions it already drew).
pub(crate) fn section(
    study: &Study,
    plan: &Plan,
    obs: &Observations,
    rep: &Report,
) -> Result<Option<TaguchiSection>, StudyError> {
    let spec = &study.spec.analysis;
    let (fit_y, fit_labels, offset) = fit_frame(plan, obs);
    if fit_y.len() < 2 {
        return Ok(None);
    }
    let cols = factor_columns(plan, &fit_labels)?;
    let restore = |v: f64| offset.restore(v);
    // S/N: one ratio per run that has observations (the report's ratios, in run order).
    let sn_runs: Vec<usize> = (0..plan.runs.len())
        .filter(|&r| !obs.per_run[r].is_empty())
        .collect();
    let sn_values: Vec<f64> = match &rep.sn {
        Some(s) if s.values_db.len() == plan.runs.len() => {
            sn_runs.iter().map(|&r| s.values_db[r]).collect()
        }
        _ => Vec::new(),
    };
    let sn_labels: Vec<Vec<&str>> = (0..plan.factors.len())
        .map(|f| sn_runs.iter().map(|&r| plan.label(r, f)).collect())
        .collect();
    let sn_cols = factor_columns(plan, &sn_labels)?;
    let replicates = (fit_y.len() as f64 / sn_runs.len().max(1) as f64).round() as usize;
    let interactions: Vec<Vec<String>> = plan
        .interactions
        .iter()
        .map(|&(a, b)| vec![plan.factors[a].name.clone(), plan.factors[b].name.clone()])
        .collect();
    let input = TaguchiInput {
        factors: &cols,
        y: &fit_y,
        restore: &restore,
        interactions,
        pool: spec.pool.clone(),
        pool_auto: spec.pool_auto,
        goal: goal(study)?,
        level: spec.level,
        confirmation_runs: replicates.max(1),
        sn: (!sn_values.is_empty()).then_some(SnInput {
            values_db: &sn_values,
            factors: &sn_cols,
        }),
    };
    let analysis = taguchi::analyse(&input).map_err(StudyError::Statistics)?;
    let name = pretty(&obs.name);
    let stem = name.split(" (").next().unwrap_or(&name).to_string();
    Ok(Some(TaguchiSection {
        analysis,
        response_label: report::with_unit(&stem, &obs.unit),
        unit: obs.unit.clone(),
        factor_labels: plan
            .factors
            .iter()
            .map(|f| (f.name.clone(), pretty(&f.name)))
            .collect(),
        sn_kind: rep.sn.as_ref().map(|s| s.kind.clone()),
        drawn_elsewhere: rep
            .figures
            .interactions
            .iter()
            .map(|d| (d.factor_a.clone(), d.factor_b.clone()))
            .collect(),
    }))
}

/// Adds the terms pooled into the error of `t` to the contribution bars, marked, before the
/// error bar (100 SS / SST each; their share is also inside the error bar, which says so).
pub(crate) fn mark_pooled(bars: &mut Vec<ContributionBar>, t: &AnovaTable) {
    if t.pooling.is_empty() {
        return;
    }
    let Some(sst) = t.row("Total").map(|r| r.ss).filter(|&s| s > 0.0) else {
        return;
    };
    let at = bars
        .iter()
        .position(|b| b.source == "Error")
        .unwrap_or(bars.len());
    if let Some(e) = bars.get_mut(at) {
        e.source = "Error (with the pooled terms)".into();
    }
    for (k, p) in t.pooling.iter().enumerate() {
        bars.insert(
            at + k,
            ContributionBar {
                source: p.source.clone(),
                percent: 100.0 * p.ss / sst,
                pooled: true,
            },
        );
    }
}
