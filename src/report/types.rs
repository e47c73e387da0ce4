//! The report's data (serialised as `results.json`) and the figures drawn from it.

use super::{Figure, ReportError};
use crate::plot;
use serde::{Deserialize, Serialize};

/// Version tag of the `results.json` layout.
pub const SCHEMA: &str = "ricochet-results/2";

/// Everything a study run found; `results.json` is this, serialised.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Report {
    /// Layout version, [`SCHEMA`].
    pub schema: String,
    /// How the run was made.
    pub run: RunInfo,
    /// The response that was analysed.
    pub response: ResponseInfo,
    /// The factors, in study order.
    pub factors: Vec<FactorInfo>,
    /// The design and the response of each run.
    pub design: DesignInfo,
    /// Range (K/R) analysis of the response, one entry per factor.
    pub range: Vec<RangeRow>,
    /// Range analysis of the signal-to-noise ratio, when one was asked for.
    pub sn: Option<SnSection>,
    /// ANOVA tables: the unpooled one first, then the pooled one if any.
    pub anova: Vec<AnovaSection>,
    /// Regression of the response on a numeric factor or column.
    pub regression: Option<RegressionSection>,
    /// The check of published figures against the data.
    pub paper_check: Option<PaperCheck>,
    /// The answer in one or two sentences, made from `ranking` (or, for a curve-fit study,
    /// from the regression): what a reader takes away.
    pub headline: String,
    /// The factors ranked by the stated effect measure, one entry per factor, best first.
    pub ranking: Vec<RankEntry>,
    /// How `ranking` was made: the effect measure and the rule for ties, in words.
    pub ranking_rule: String,
    /// Warnings: model validity, saturated design, audit findings.
    pub warnings: Vec<String>,
    /// Data behind the figures.
    pub figures: FigureData,
    /// The files the report writer wrote into the folder (plain names): a re-run replaces
    /// only these and keeps every other entry.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub manifest: Vec<String>,
    /// Minitab-style Taguchi analysis: response tables, effects, residuals, confirmation.
    #[serde(default)]
    pub taguchi: Option<super::TaguchiSection>,
    /// A design other than an orthogonal array: the design, its model and the fit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_model: Option<super::DesignModelSection>,
}

/// How the run was made.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RunInfo {
    /// Study name (the file stem, or the embedded default's name).
    pub study: String,
    /// Study title.
    pub title: String,
    /// Free-text description from the study file.
    pub description: String,
    /// The study file as given (or "embedded").
    pub study_file: String,
    /// SHA-256 of the study file's bytes, hex.
    pub study_sha256: String,
    /// `ricochet` version that made the results.
    pub ricochet_version: String,
    /// Seed used for any randomisation, when one was used.
    pub seed: Option<u64>,
    /// Worker threads.
    pub jobs: usize,
    /// Wall-clock time of the run, seconds.
    pub elapsed_s: f64,
}

/// The response variable.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ResponseInfo {
    /// Name, e.g. `critical_obliquity_deg`.
    pub name: String,
    /// Unit, e.g. `deg`.
    pub unit: String,
    /// Where it came from, in words.
    pub source: String,
}

/// One factor of the study.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FactorInfo {
    /// Factor name.
    pub name: String,
    /// The array column it is assigned to, 1-based.
    pub column: usize,
    /// Level labels, in level order.
    pub levels: Vec<String>,
}

/// The array and its runs.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DesignInfo {
    /// Array name, e.g. `L9(3^4)`.
    pub array: String,
    /// How the array was chosen ("named in the study" or "chosen automatically").
    pub chosen: String,
    /// Array columns left for error, 1-based.
    pub error_columns: Vec<usize>,
    /// One row per run.
    pub rows: Vec<DesignRow>,
}

/// One run of the design.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DesignRow {
    /// Run number, 1-based.
    pub run: usize,
    /// Level of each factor, 1-based, in factor order.
    pub levels: Vec<usize>,
    /// The response observations of this run (more than one with replicates).
    pub responses: Vec<f64>,
    /// Notes for this run (model warnings, data rejects).
    pub notes: Vec<String>,
}

/// Range analysis of one factor.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RangeRow {
    /// Factor name.
    pub factor: String,
    /// Level sums K.
    pub sums: Vec<f64>,
    /// Level means k.
    pub means: Vec<f64>,
    /// Range of the means, R.
    pub range_means: f64,
    /// Rank by range, 1 = largest.
    pub rank: usize,
    /// Label of the level with the largest mean (or the best for the S/N).
    pub best_level: String,
    /// What `means` are: `raw` (orthogonal data: K/n, equal to the least-squares means) or
    /// `least-squares` (estimated marginal means of the fitted model).
    #[serde(default)]
    pub basis: String,
    /// The raw level means K/n (equal to `means` when `basis` is `raw`).
    #[serde(default)]
    pub raw_means: Vec<f64>,
    /// Standard error of each mean (null without error degrees of freedom).
    #[serde(default)]
    pub std_errors: Vec<Option<f64>>,
    /// Lower confidence bound of each mean, at the study's level.
    #[serde(default)]
    pub low: Vec<Option<f64>>,
    /// Upper confidence bound of each mean.
    #[serde(default)]
    pub high: Vec<Option<f64>>,
}

/// One factor's place in the ranking.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RankEntry {
    /// Factor name.
    pub factor: String,
    /// Place by the effect measure, 1 = largest; ties keep their order but are listed in
    /// `tied_with`.
    pub rank: usize,
    /// Range of the level means (of the basis the range table states).
    pub range: f64,
    /// Share of the total sum of squares, percent (null when the table has none).
    pub contribution_pct: Option<f64>,
    /// F ratio against the error of the final ANOVA (null when pooled or untestable).
    pub f: Option<f64>,
    /// p-value of `f`.
    pub p: Option<f64>,
    /// Significant at the study's level.
    pub significant: bool,
    /// Pooled into the error.
    pub pooled: bool,
    /// The factors whose effect this one's cannot be told apart from at the study's level.
    pub tied_with: Vec<String>,
    /// The best level under the goal, by the range table's means.
    pub best_level: String,
}

/// Signal-to-noise analysis.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SnSection {
    /// Which ratio, e.g. "larger-the-better".
    pub kind: String,
    /// S/N ratio of each run, dB.
    pub values_db: Vec<f64>,
    /// Range analysis of the ratios.
    pub range: Vec<RangeRow>,
}

/// One ANOVA table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AnovaSection {
    /// Title, e.g. "ANOVA (error from column 4)".
    pub title: String,
    /// Rows: each term, then `Error` and `Total`.
    pub rows: Vec<AnovaRow>,
    /// Terms pooled into the error.
    pub pooled: Vec<String>,
    /// Why they were pooled (or why none were).
    pub pooling_note: String,
    /// R squared of the model.
    pub r_squared: Option<f64>,
    /// Residual standard deviation.
    pub residual_sd: Option<f64>,
}

/// One ANOVA row.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AnovaRow {
    /// Term, `Error` or `Total`.
    pub source: String,
    /// Degrees of freedom.
    pub df: usize,
    /// Sum of squares.
    pub ss: f64,
    /// Mean square.
    pub ms: Option<f64>,
    /// F ratio.
    pub f: Option<f64>,
    /// p-value of F.
    pub p: Option<f64>,
    /// Percent contribution, 100 SS / SST.
    pub contribution_pct: Option<f64>,
    /// Taguchi's pure percent contribution, (SS - df MSe) / SST.
    pub pure_contribution_pct: Option<f64>,
}

/// A regression and its intervals.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RegressionSection {
    /// Predictor name with unit.
    pub x: String,
    /// Response name with unit.
    pub y: String,
    /// Polynomial degree.
    pub degree: usize,
    /// The fitted equation, written out.
    pub equation: String,
    /// Coefficients, constant first.
    pub coefficients: Vec<CoefficientRow>,
    /// R squared.
    pub r_squared: f64,
    /// Adjusted R squared.
    pub adj_r_squared: f64,
    /// Residual standard deviation.
    pub residual_sd: f64,
    /// Residual degrees of freedom.
    pub df_residual: usize,
    /// Overall F.
    pub f: f64,
    /// Confidence level of the intervals.
    pub level: f64,
    /// Fit, confidence and prediction interval at requested points.
    pub predictions: Vec<PredictionRow>,
}

/// One regression coefficient.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct CoefficientRow {
    /// Term, e.g. `x^2`.
    pub term: String,
    /// Estimate.
    pub estimate: f64,
    /// Standard error.
    pub std_error: f64,
    /// t statistic.
    pub t: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// A prediction at one x.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PredictionRow {
    /// Predictor value.
    pub x: f64,
    /// Fitted value.
    pub fit: f64,
    /// Confidence interval of the mean.
    pub ci: [f64; 2],
    /// Prediction interval of a new observation.
    pub pi: [f64; 2],
}

/// Published figures held against the data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PaperCheck {
    /// Where the published figures come from.
    pub source: String,
    /// Every published level sum beside the computed one.
    pub level_sums: Vec<LevelSumCheck>,
    /// A published polynomial beside the refit.
    pub polynomial: Option<PolynomialCheck>,
    /// Two published series compared at (nearly) equal x.
    pub comparisons: Vec<SeriesComparison>,
}

/// A published level sum and the one the data give.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct LevelSumCheck {
    /// Factor name.
    pub factor: String,
    /// Level label.
    pub level: String,
    /// The printed value.
    pub published: f64,
    /// The value computed from the data.
    pub computed: f64,
    /// Whether they agree within the printed precision.
    pub matches: bool,
}

/// A published polynomial and the refit to the same data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PolynomialCheck {
    /// Data the polynomial was fitted to, in words.
    pub data: String,
    /// Published coefficients, constant first.
    pub published: Vec<f64>,
    /// Refitted coefficients, constant first.
    pub refit: Vec<f64>,
    /// At each data point: x, observed, published polynomial, refit.
    pub rows: Vec<[f64; 4]>,
}

/// Two series compared at paired x values.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SeriesComparison {
    /// Title, e.g. "Table 7 (model) against Table 1 (measured), ogive".
    pub title: String,
    /// Name of series A.
    pub a: String,
    /// Name of series B.
    pub b: String,
    /// Rows: x of A, value of A, x of B, value of B, B minus A.
    pub rows: Vec<[f64; 5]>,
}

/// `name (unit)`, or just `name` when the unit is empty (a response with no unit).
pub fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// Data behind each figure (absent figures are not drawn).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct FigureData {
    /// Main effects of the response.
    pub main_effects: Option<MainEffectsData>,
    /// Main effects of the S/N ratio.
    pub main_effects_sn: Option<MainEffectsData>,
    /// Interaction plots.
    pub interactions: Vec<plot::InteractionData>,
    /// Percent contributions.
    pub contribution: Vec<plot::ContributionBar>,
    /// Half-normal plot of effects.
    pub half_normal: Option<HalfNormalData>,
    /// Regression with bands.
    pub regression: Option<plot::RegressionPlot>,
    /// Nose-tip trajectories.
    pub trajectories: Option<plot::TrajectoryPlot>,
    /// Critical angle against velocity.
    pub critical_angle: Option<CriticalAngleData>,
}

/// Main-effects figure data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MainEffectsData {
    /// y-axis label with unit.
    pub y_label: String,
    /// Grand mean.
    pub grand_mean: f64,
    /// One entry per factor.
    pub factors: Vec<plot::FactorEffect>,
}

/// Half-normal figure data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct HalfNormalData {
    /// y-axis label with unit.
    pub y_label: String,
    /// The effects.
    pub points: Vec<plot::HalfNormalPoint>,
    /// Lenth's margin of error.
    pub margin_of_error: Option<f64>,
}

/// Critical-angle figure data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct CriticalAngleData {
    /// Title.
    pub title: String,
    /// Computed curves.
    pub curves: Vec<plot::CriticalCurve>,
    /// Published ranges.
    pub ranges: Vec<plot::PaperRange>,
    /// Name of the ranges' source.
    pub ranges_label: String,
    /// Published points.
    pub points: Vec<plot::PaperPoint>,
    /// Name of the points' source.
    pub points_label: String,
}

/// Draws every figure the report has data for.
pub(crate) fn draw_figures(r: &Report) -> Result<Vec<Figure>, ReportError> {
    let f = &r.figures;
    let mut out = Vec::new();
    let mut push = |file: &str, caption: String, svg: String| {
        out.push(Figure {
            file: file.to_string(),
            caption,
            svg,
        })
    };
    if let Some(m) = &f.main_effects {
        let t = format!("Main effects on {}", r.response.name);
        push(
            "main_effects.svg",
            t.clone(),
            plot::main_effects_svg(&t, &m.y_label, &m.factors, m.grand_mean)?,
        );
    }
    if let Some(m) = &f.main_effects_sn {
        let t = "Main effects on the signal-to-noise ratio".to_string();
        push(
            "main_effects_sn.svg",
            t.clone(),
            plot::main_effects_svg(&t, &m.y_label, &m.factors, m.grand_mean)?,
        );
    }
    for (i, d) in f.interactions.iter().enumerate() {
        let t = format!("Interaction {} x {}", d.factor_a, d.factor_b);
        let y = with_unit(&r.response.name, &r.response.unit);
        push(
            &format!("interaction_{}.svg", i + 1),
            t.clone(),
            plot::interaction_svg(&t, &y, d)?,
        );
    }
    if !f.contribution.is_empty() {
        let t = "Percent contribution to the total sum of squares".to_string();
        push(
            "contribution.svg",
            t.clone(),
            plot::contribution_svg(&t, &f.contribution)?,
        );
    }
    if let Some(h) = &f.half_normal {
        let t = "Half-normal plot of effects".to_string();
        push(
            "half_normal.svg",
            t.clone(),
            plot::half_normal_svg(&t, &h.y_label, &h.points, h.margin_of_error)?,
        );
    }
    if let Some(p) = &f.regression {
        push("regression.svg", p.title.clone(), plot::regression_svg(p)?);
    }
    if let Some(p) = &f.trajectories {
        push(
            "trajectories.svg",
            p.title.clone(),
            plot::trajectory_svg(p)?,
        );
    }
    if let Some(c) = &f.critical_angle {
        let svg = plot::critical_angle_svg(
            &c.title,
            &c.curves,
            &c.ranges,
            &c.ranges_label,
            &c.points,
            &c.points_label,
        )?;
        push("critical_angle.svg", c.title.clone(), svg);
    }
    out.extend(
        r.taguchi
            .as_ref()
            .map(super::taguchi::figures)
            .transpose()?
            .unwrap_or_default(),
    );
    out.extend(
        r.design_model
            .as_ref()
            .map(super::design_model::figures)
            .transpose()?
            .unwrap_or_default(),
    );
    Ok(out)
}
