//! One ANOVA request over a factorial file's data, as `ricochet anova` and a study's analysis
//! ask for it: the table, the least-squares means, and on request the optimum, pairwise
//! comparisons and diagnostics, every number in the response's units.
//!
//! This is the entry point a front-end calls after [`super::factorial::read`]: it owns the
//! order of the steps (fit, restore the offset, notes of the reader first) so that the CLI and
//! the study runner print the same bits for the same file.

use super::anova::{self, AnovaOptions, AnovaTable};
use super::comparisons::{self, Comparison, Method};
use super::decimal::Offset;
use super::diagnostics::{self, Diagnostics};
use super::factorial::stream::FactorialCells;
use super::factorial::Factorial;
use super::lsmeans::{LsMean, Optimum};
use super::range::Goal;
use super::StatsError;
use serde::Serialize;

/// What to compute.
#[derive(Debug, Clone)]
pub struct AnovaRequest {
    /// The model and pooling.
    pub options: AnovaOptions,
    /// Confidence level of every interval.
    pub level: f64,
    /// Predict at the best levels under this goal.
    pub optimum: Option<Goal>,
    /// Compare the levels of this factor by this method.
    pub compare: Option<(String, Method)>,
    /// Per-observation diagnostics and the normality and equal-variance tests.
    pub diagnostics: bool,
}

impl Default for AnovaRequest {
    fn default() -> Self {
        AnovaRequest {
            options: AnovaOptions::default(),
            level: 0.95,
            optimum: None,
            compare: None,
            diagnostics: false,
        }
    }
}

/// The result: the ANOVA table's fields, then the estimates made from the same fit.
#[derive(Debug, Clone, Serialize)]
pub struct AnovaReport {
    /// The table (its fields are written at the top level of the JSON).
    #[serde(flatten)]
    pub table: AnovaTable,
    /// Least-squares means of every factor level and interaction cell.
    pub lsmeans: Vec<LsMean>,
    /// The optimum, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub optimum: Option<Optimum>,
    /// Pairwise comparisons, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comparisons: Option<Vec<Comparison>>,
    /// Diagnostics, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnostics: Option<Diagnostics>,
}

/// Runs the request on data read by the factorial reader.
pub fn run(data: &Factorial, request: &AnovaRequest) -> Result<AnovaReport, StatsError> {
    check_level(request)?;
    let table = anova::analyse(&data.factors, &data.y, &request.options)?;
    let first_seen = |name: &str| {
        data.factors
            .iter()
            .find(|f| f.name == name)
            .map(first_seen_order)
            .unwrap_or_default()
    };
    let mut report = estimates(table, &data.offset, &data.notes, request, &first_seen)?;
    if request.diagnostics {
        let restore = |v: f64| data.offset.restore(v);
        report.diagnostics = Some(diagnostics::factorial(
            &report.table.model,
            &data.factors,
            &data.y,
            &restore,
            Some(&data.lines),
        )?);
    }
    Ok(report)
}

/// Runs the request on a file reduced to cells by [`super::factorial::stream::read_cells`]:
/// the report [`run`] gives on the same file, bit for bit. The per-observation diagnostics
/// need the observations, so a request for them is refused (use [`run`]).
pub fn run_cells(data: &FactorialCells, request: &AnovaRequest) -> Result<AnovaReport, StatsError> {
    check_level(request)?;
    if request.diagnostics {
        return Err(StatsError::invalid(
            "the diagnostics need every observation, which the cells do not keep",
        ));
    }
    let table = anova::analyse_cells(&data.factors, &data.cells, &request.options)?;
    let first_seen = |name: &str| {
        data.factors
            .iter()
            .position(|f| f.name == name)
            .map(|i| data.first_seen[i].clone())
            .unwrap_or_default()
    };
    estimates(table, &data.offset, &data.notes, request, &first_seen)
}

fn check_level(request: &AnovaRequest) -> Result<(), StatsError> {
    if !(request.level > 0.0 && request.level < 1.0) {
        return Err(StatsError::invalid(format!(
            "confidence level {} is not between 0 and 1",
            request.level
        )));
    }
    Ok(())
}

/// The table in the response's units, with the reader's notes first, and the estimates of the
/// same fit (least-squares means, optimum, comparisons); `first_seen` gives a factor's level
/// codes in the order they first appear in the data.
fn estimates(
    mut table: AnovaTable,
    offset: &Offset,
    reader_notes: &[String],
    request: &AnovaRequest,
    first_seen: &dyn Fn(&str) -> Vec<usize>,
) -> Result<AnovaReport, StatsError> {
    table.grand_mean = offset.restore(table.grand_mean);
    table.notes.splice(0..0, reader_notes.iter().cloned());
    let restore = |v: f64| offset.restore(v);
    let lsmeans = table.model.lsmeans(request.level, &restore)?;
    let optimum = match request.optimum {
        Some(goal) => Some(table.model.optimum(goal, request.level, &restore)?),
        None => None,
    };
    let comparisons = match &request.compare {
        Some((name, method)) => Some(comparisons::compare(
            &table.model,
            name,
            &first_seen(name),
            *method,
            request.level,
        )?),
        None => None,
    };
    Ok(AnovaReport {
        table,
        lsmeans,
        optimum,
        comparisons,
        diagnostics: None,
    })
}

/// The level codes of a factor in the order they first appear in the data.
fn first_seen_order(f: &super::factor::FactorColumn) -> Vec<usize> {
    let mut seen = vec![false; f.n_levels()];
    let mut order = Vec::with_capacity(f.n_levels());
    for &c in &f.codes {
        if !seen[c] {
            seen[c] = true;
            order.push(c);
        }
    }
    order
}
