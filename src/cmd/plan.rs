//! `ricochet plan`: sequential critical-angle tests, their comparison, and range-day run sheets.
//!
//! ```text
//! ricochet plan next --method bruceton|langlie|neyer|3pod|bayes --history shots.csv
//!     [--condition nose=ogive,material=35CrMnSi,velocity_m_s=900] [--params params.toml]
//!     [--low DEG --high DEG] [--sigma-guess DEG] [--prior-width-deg 8] [--prior-sd-deg DEG]
//!     [--target-half-width-deg 2] [--max-shots 60] [--link logit|probit]
//!     [--interval bayes|lr] [--format table|json|csv|markdown]
//! ricochet plan compare [--methods bruceton,langlie,neyer,3pod,bayes] [--series 200] [--seed 1]
//!     [--intervals bayes,lr] [--scatter-deg 2 | --velocity-sd-m-s 10 --yaw-sd-deg 1]
//!     [--response normal|logistic] [--conditions l9 | --conditions "c1;c2;..." | --condition ...]
//!     [--prior-sd-deg DEG] [--model-error-deg DEG] [--target-half-width-deg 2] [--out DIR] [--quiet]
//!     [--no-screen]
//! ricochet plan sheet [--factor obliquity_deg=55,60,65 ...] [--fixed nose=ogive,velocity_m_s=900]
//!     [--replicates 1] [--seed 1] [--log earlier.csv] [--spacing-m 1.0] --out DIR
//! ricochet plan sheet --method bayes --condition ... [--history shots.csv] --out DIR
//! ```
//! `plan next` prints `next_obliquity_deg`, `stop`, `stop_reason` and `estimate` (null until both
//! outcomes have occurred). The bracket comes from `--low/--high`, else from the model for
//! `--condition` (seeding, centred on the model's predictive mean), else the generic 30-89 deg;
//! the Bayesian design's prior from the model's predictive distribution for `--condition` (the
//! parameter set's calibrated `prediction` when it has a discrepancy fit, else the physics angle
//! with sd 3.6 deg; `predictive.basis` says which), else the bracket. `plan compare` pools the
//! nine runs of the paper's L9 study (read from the embedded designs/xue2016-l9.toml) by default.
//! This file parses, calls [`crate::plan`] and prints.

use super::grid::{number_cell, print_rows};
use super::simulate::print_record;
use super::{print_json, CliError, CmdResult, Format};
use crate::data::binary::Link;
use crate::design::assign::Factor;
use crate::io::{refuse_to_overwrite, write_atomic};
use crate::model::ModelError;
use crate::plan::history::read_history;
use crate::plan::next::{self as plan_next, NextAnswer, NextRequest, GENERIC_BRACKET_DEG};
use crate::plan::prior::{ModelPrior, Predictive, PriorBasis, PriorSource};
use crate::plan::scatter::derived_scatter_deg;
use crate::plan::seed::{self, Condition};
use crate::plan::simulate::{
    compare_with_progress, comparison_svg, series_count, CompareCondition, CompareOptions,
    CompareRow, Comparison, Reduction, Response,
};
use crate::plan::{sheet, IntervalMethod, Method, PlanError, StopRule};
use crate::progress::Progress;
use clap::{Args, Subcommand};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The text of `plan compare --help` about the interval (measured figures, see the README).
const INTERVAL_HELP: &str = "Interval methods to compare, each also the stop rule's interval of its rows: \
bayes (default: the 95 % equal-tailed posterior interval, mu flat on 0-89.9 deg for the classical designs \
or the design's prior for bayes, log sigma ~ N(ln sigma-guess, 1)) or lr (profile likelihood ratio). \
Measured at the stop by `plan compare --series 200 --seed 1`: bayes covers at least 94 % in every \
method and start (1800 series a row; figures in the README). lr does not hold its level: its \
profile intervals cover 89-98 % at the stop, but a series whose outcomes never overlap stops on \
the bracket (the sharp-transition rule), which misses a smooth curve's median in most such stops \
(columns sharp_stop_pct and sharp_coverage_pct)";

/// `plan` arguments.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// The planning task.
    #[command(subcommand)]
    pub command: PlanCommand,
}

/// `plan` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum PlanCommand {
    /// The next obliquity to fire in a sequential critical-angle test, stop or not, and the estimate.
    Next(NextArgs),
    /// Simulate many test series per method, with and without model seeding.
    Compare(CompareArgs),
    /// A printable range-day run sheet (HTML and CSV in the log schema).
    Sheet(SheetArgs),
}

/// The options of a sequential test's prior, bracket and stop rule that `plan next`, a
/// sequential `plan sheet` and `plan compare` share.
#[derive(Debug, Clone, Args)]
pub struct SequentialArgs {
    /// Model parameter set (TOML) for seeding and the predictive prior (default: the calibrated set).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Guess of the response curve's spread (sigma), deg; also the Bruceton step and the centre
    /// of the weak prior on sigma.
    #[arg(long, default_value_t = 3.0)]
    pub sigma_guess: f64,
    /// Half-width of the model-seeded bracket, deg.
    #[arg(long, default_value_t = seed::DEFAULT_PRIOR_WIDTH_DEG)]
    pub prior_width_deg: f64,
    /// Sd of the model's predictive distribution, deg: the Bayesian design's prior (and, in
    /// `plan compare`, the spread of the truths), replacing the predictive sd (default: the
    /// calibrated prediction's sd when the parameter set has a discrepancy fit, else 3.6, the
    /// default set's RMS error on the paper's Table 1).
    #[arg(long)]
    pub prior_sd_deg: Option<f64>,
    /// Stop when the 95 % interval is within this of the estimate, deg.
    #[arg(long, default_value_t = 2.0)]
    pub target_half_width_deg: f64,
    /// Link of the fit.
    #[arg(long, value_enum, default_value_t = Link::Logit)]
    pub link: Link,
}

impl SequentialArgs {
    /// The predictive prior these flags name.
    fn prior(&self) -> Result<ModelPrior, CliError> {
        let p = ModelPrior::new(self.params.as_deref());
        match self.prior_sd_deg {
            Some(sd) => p.with_sd(sd).map_err(plan_err),
            None => Ok(p),
        }
    }

    /// The stop rule at 95 % with this budget and interval.
    fn stop_rule(&self, max_shots: usize, interval: IntervalMethod) -> Result<StopRule, CliError> {
        Ok(StopRule {
            target_half_width: self.target_half_width_deg,
            level: 0.95,
            max_shots,
            link: crate::plan::symmetric_link(self.link).map_err(plan_err)?,
            interval,
        })
    }
}

/// The options of one sequential decision, shared by `plan next` and a sequential `plan sheet`.
#[derive(Debug, Clone, Args)]
pub struct DecisionArgs {
    /// The prior, bracket and stop-rule options.
    #[command(flatten)]
    pub sequential: SequentialArgs,
    /// Low end of the guessed bracket of the critical angle, deg.
    #[arg(long, allow_hyphen_values = true)]
    pub low: Option<f64>,
    /// High end of the guessed bracket, deg.
    #[arg(long, allow_hyphen_values = true)]
    pub high: Option<f64>,
    /// Stop after this many shots in any case.
    #[arg(long, default_value_t = 60)]
    pub max_shots: usize,
    /// Interval of the estimate and the stop rule: bayes (95 % posterior interval, covers at
    /// least 94 % at the stop in `plan compare`) or lr (profile likelihood ratio; undercovers:
    /// a stop on a bracket without overlapping outcomes misses a smooth curve's median).
    #[arg(long, value_enum, default_value_t = IntervalMethod::Bayes)]
    pub interval: IntervalMethod,
}

/// `plan next` arguments.
#[derive(Debug, Clone, Args)]
#[command(allow_negative_numbers = true)]
pub struct NextArgs {
    /// The sequential method.
    #[arg(long, value_enum)]
    pub method: Method,
    /// Shots so far (CSV or Parquet in the log schema: obliquity_deg and outcome).
    #[arg(long)]
    pub history: PathBuf,
    /// The condition, for model seeding and to select rows: nose=..,material=..,velocity_m_s=..
    #[arg(long)]
    pub condition: Option<String>,
    /// The decision's options.
    #[command(flatten)]
    pub decision: DecisionArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `plan compare` arguments.
#[derive(Debug, Clone, Args)]
#[command(allow_negative_numbers = true)]
pub struct CompareArgs {
    /// Methods to compare (comma-separated).
    #[arg(long, value_delimiter = ',', value_enum, default_values_t = Method::ALL.to_vec())]
    pub methods: Vec<Method>,
    #[arg(long, value_delimiter = ',', value_enum, default_values_t = vec![IntervalMethod::Bayes], help = INTERVAL_HELP)]
    /// Interval methods to compare.
    pub intervals: Vec<IntervalMethod>,
    /// Series per method, start, interval and condition.
    #[arg(long, default_value_t = 200)]
    pub series: usize,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Standard deviation of the true response curve, deg (default 2 unless derived from
    /// --velocity-sd-m-s / --yaw-sd-deg through the model).
    #[arg(long)]
    pub scatter_deg: Option<f64>,
    /// Shot-to-shot velocity spread, m/s: adds |d theta_c / d v| * sd to the scatter.
    #[arg(long)]
    pub velocity_sd_m_s: Option<f64>,
    /// Yaw spread at impact, deg: adds |d theta_c / d yaw| * sd to the scatter.
    #[arg(long)]
    pub yaw_sd_deg: Option<f64>,
    /// Shape of the true response curve.
    #[arg(long, value_enum, default_value_t = Response::Normal)]
    pub response: Response,
    /// One condition whose model critical angle is the centre of the truth (instead of the set).
    #[arg(long, conflicts_with = "conditions")]
    pub condition: Option<String>,
    /// The conditions to pool, separated by ';' (each as --condition), or `l9` (the default):
    /// the nine runs of the paper's L9 study (designs/xue2016-l9.toml), every condition of
    /// the paper's orthogonal array, none chosen by how seeding fares there.
    #[arg(long)]
    pub conditions: Option<String>,
    /// The prior, bracket and stop-rule options.
    #[command(flatten)]
    pub sequential: SequentialArgs,
    /// Standard deviation of the model's error against the truth, deg (default: the predictive
    /// sd, so that truths are drawn from the predictive distribution).
    #[arg(long)]
    pub model_error_deg: Option<f64>,
    /// Low end of the generic bracket, deg.
    #[arg(long, default_value_t = GENERIC_BRACKET_DEG[0])]
    pub generic_low: f64,
    /// High end of the generic bracket, deg.
    #[arg(long, default_value_t = GENERIC_BRACKET_DEG[1])]
    pub generic_high: f64,
    /// Shot budget per series.
    #[arg(long, default_value_t = 80)]
    pub max_shots: usize,
    /// Write compare.json, compare.csv and compare.svg into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Compute the interval at every shot instead of behind the cheap screens (the Wald
    /// half-width or half the bracket within twice the target): slower, for checking that the
    /// screens change no result.
    #[arg(long)]
    pub no_screen: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `plan sheet` arguments.
#[derive(Debug, Clone, Args)]
#[command(allow_negative_numbers = true)]
pub struct SheetArgs {
    /// A factor and its levels, NAME=l1,l2,... (repeat the flag for each factor).
    #[arg(long = "factor", conflicts_with_all = ["study", "method"])]
    pub factors: Vec<String>,
    /// A study file (TOML, as `ricochet run` reads): its factors, levels and seed make the sheet.
    #[arg(long, conflicts_with = "method")]
    pub study: Option<PathBuf>,
    /// A sequential method: the sheet is the next shot of that test (with the shots to fire
    /// after either outcome in its notes) for --condition, from --history.
    #[arg(long, value_enum, requires = "condition")]
    pub method: Option<Method>,
    /// The condition of a sequential sheet: nose=..,material=..,velocity_m_s=..
    #[arg(long)]
    pub condition: Option<String>,
    /// Shots so far of a sequential sheet (default: none).
    #[arg(long)]
    pub history: Option<PathBuf>,
    /// The sequential decision's options.
    #[command(flatten)]
    pub decision: DecisionArgs,
    /// Values held for every run: nose=ogive,material=35CrMnSi,velocity_m_s=900.
    #[arg(long)]
    pub fixed: Option<String>,
    /// Copies of the array.
    #[arg(long, default_value_t = 1)]
    pub replicates: usize,
    /// Seed of the firing order (default: the study's seed, else 1).
    #[arg(long)]
    pub seed: Option<u64>,
    /// An earlier log (CSV/Parquet): charges from its charge-velocity fit.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// Screen spacing to pre-fill, m.
    #[arg(long)]
    pub spacing_m: Option<f64>,
    /// Last screen to target face, m.
    #[arg(long)]
    pub screen_to_target_m: Option<f64>,
    /// Prefix of the shot ids.
    #[arg(long, default_value = "S")]
    pub id_prefix: String,
    /// Title of the printed sheet.
    #[arg(long, default_value = "Range-day run sheet")]
    pub title: String,
    /// Folder for run_sheet.csv and run_sheet.html.
    #[arg(long)]
    pub out: PathBuf,
}

/// Maps a planning error to a CLI error: bad input is exit 2, the rest exit 1.
fn plan_err(e: PlanError) -> CliError {
    match e {
        PlanError::Spec(_) | PlanError::History(_) | PlanError::Data(_) | PlanError::Design(_) => {
            CliError::input(e)
        }
        PlanError::Model(ModelError::Domain(_))
        | PlanError::Model(ModelError::Params { .. })
        | PlanError::Model(ModelError::Data { .. }) => CliError::input(e),
        _ => CliError::internal(e),
    }
}

/// Runs `plan`.
pub fn run(args: PlanArgs) -> CmdResult {
    match args.command {
        PlanCommand::Next(a) => next(a),
        PlanCommand::Compare(a) => run_compare(a),
        PlanCommand::Sheet(a) => run_sheet(a),
    }
}

/// The request of one decision from the flags.
fn request<'a>(
    method: Method,
    condition: Option<&'a Condition>,
    a: &'a DecisionArgs,
) -> Result<NextRequest<'a>, CliError> {
    let bracket = match (a.low, a.high) {
        (Some(lo), Some(hi)) => Some([lo, hi]),
        (None, None) => None,
        _ => {
            return Err(CliError::input(
                "--low and --high go together (the guessed bracket of the critical angle)",
            ))
        }
    };
    Ok(NextRequest {
        method,
        condition,
        params: a.sequential.params.as_deref(),
        bracket,
        sigma_guess: a.sequential.sigma_guess,
        prior_width_deg: a.sequential.prior_width_deg,
        rule: a.sequential.stop_rule(a.max_shots, a.interval)?,
    })
}

/// The answer of `plan next` as JSON fields.
fn next_fields(ans: &NextAnswer, skipped: Value) -> Vec<(&'static str, Value)> {
    let estimate = ans.decision.estimate.map(|e| {
        json!({
            "critical_obliquity_deg": e.x50,
            "ci_low": e.ci_low,
            "ci_high": e.ci_high,
            "scale_deg": e.scale.is_finite().then_some(e.scale),
            "level": e.level,
            "link": e.link,
            "interval": e.interval,
            "separated": e.separated,
            "bracket_deg": e.bracket,
            "n": e.n,
        })
    });
    vec![
        ("method", json!(ans.method.name())),
        ("next_obliquity_deg", json!(ans.step.stimulus)),
        ("phase", json!(ans.step.phase)),
        ("stop", json!(ans.decision.stop)),
        ("stop_reason", json!(ans.decision.reason.text())),
        ("stop_kind", json!(ans.decision.reason)),
        ("n_shots", json!(ans.n_shots)),
        ("estimate", estimate.unwrap_or(Value::Null)),
        (
            "start",
            json!({
                "source": ans.start.source,
                "low_deg": ans.start.start.low,
                "high_deg": ans.start.start.high,
                "sigma_guess_deg": ans.start.start.sigma_guess,
                "model_critical_deg": ans.start.model_critical_deg,
            }),
        ),
        ("prior", json!(ans.prior)),
        ("predictive", json!(ans.predictive)),
        ("dixon_mood", json!(ans.dixon_mood)),
        ("skipped", skipped),
    ]
}

/// Nested JSON objects as `parent.child` rows, for the table, CSV and Markdown.
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        Value::Array(items) if items.iter().all(|x| !x.is_object()) => {
            let text: Vec<String> = items
                .iter()
                .map(|x| match x {
                    Value::Null => "-".to_string(),
                    other => other.to_string(),
                })
                .collect();
            out.push((prefix.to_string(), Value::String(text.join(" - "))));
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

fn next(a: NextArgs) -> CmdResult {
    let condition = a
        .condition
        .as_deref()
        .map(Condition::parse)
        .transpose()
        .map_err(plan_err)?;
    let req = request(a.method, condition.as_ref(), &a.decision)?;
    let filter = condition
        .as_ref()
        .map(|c| (c.nose.as_str(), c.material.as_str()));
    let hist = read_history(&a.history, "obliquity_deg", filter).map_err(plan_err)?;
    for warning in &hist.warnings {
        eprintln!("warning: {warning}");
    }
    let source = a.decision.sequential.prior()?;
    let ans = plan_next::next(&req, &source, &hist.shots).map_err(plan_err)?;
    let skipped = json!({
        "no_test": hist.no_test,
        "not_fired": hist.not_fired,
        "other_condition": hist.other_condition,
    });
    let rows = next_fields(&ans, skipped);
    if a.format == Format::Json {
        let map: serde_json::Map<String, Value> =
            rows.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        return print_json(&Value::Object(map));
    }
    let mut flat = Vec::new();
    for (k, v) in &rows {
        if !v.is_null() {
            flatten(k, v, &mut flat);
        }
    }
    let flat: Vec<(&str, Value)> = flat.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
    print_record(&flat, a.format)
}

/// The condition texts of `plan compare` and the name of the set.
fn condition_texts(a: &CompareArgs) -> Result<(Vec<String>, String), CliError> {
    const L9: &str =
        "L9 of the paper's study (Xue, Shen & Wang 2016, Tables 5-6; designs/xue2016-l9.toml)";
    let (texts, name) = match (&a.condition, &a.conditions) {
        (Some(c), _) => (vec![c.clone()], "--condition".to_string()),
        (None, Some(list)) if list.trim().eq_ignore_ascii_case("l9") => (
            study_conditions(&crate::study::Study::embedded_default())?,
            L9.to_string(),
        ),
        (None, Some(list)) => (
            list.split(';')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect(),
            "--conditions".to_string(),
        ),
        (None, None) => (
            study_conditions(&crate::study::Study::embedded_default())?,
            format!("{L9}, the default"),
        ),
    };
    if texts.is_empty() {
        return Err(CliError::input(
            "--conditions: expected conditions separated by ';' or l9",
        ));
    }
    Ok((texts, name))
}

/// Every run of a study as a condition text (`nose=..,material=..,velocity_m_s=..`): the
/// factors that mean something to the model, at the run's levels.
fn study_conditions(study: &crate::study::Study) -> Result<Vec<String>, CliError> {
    let (factors, _, design) = study_factors(study)?;
    let keys = ["nose", "material", "velocity_m_s", "diameter_mm"];
    Ok(design
        .runs
        .iter()
        .map(|run| {
            factors
                .iter()
                .zip(run)
                .filter(|(f, _)| keys.contains(&f.name.as_str()))
                .map(|(f, &level)| format!("{}={}", f.name, f.levels[level]))
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect())
}

/// The scatter of a condition from the flags, and where it came from.
fn scatter_of(a: &CompareArgs, c: &Condition) -> Result<(f64, String), CliError> {
    match (a.scatter_deg, a.velocity_sd_m_s, a.yaw_sd_deg) {
        (Some(s), None, None) => Ok((s, "--scatter-deg".to_string())),
        (Some(_), _, _) => Err(CliError::input(
            "give either --scatter-deg or --velocity-sd-m-s/--yaw-sd-deg, not both",
        )),
        (None, None, None) => Ok((2.0, "default 2 deg".to_string())),
        (None, v, y) => {
            let (v, y) = (v.unwrap_or(0.0), y.unwrap_or(0.0));
            let s =
                derived_scatter_deg(c, a.sequential.params.as_deref(), v, y).map_err(plan_err)?;
            Ok((s, format!("model: velocity sd {v} m/s, yaw sd {y} deg")))
        }
    }
}

/// The comparison's options from the flags: the conditions with their predictive prior and
/// scatter, and the source of each.
fn compare_options(
    a: &CompareArgs,
    parsed: &[Condition],
    source: &dyn PriorSource,
) -> Result<(CompareOptions, String, Vec<Predictive>), CliError> {
    if a.model_error_deg
        .is_some_and(|e| !(e.is_finite() && e >= 0.0))
    {
        return Err(CliError::input("--model-error-deg: expected a number >= 0"));
    }
    let mut cases = Vec::new();
    let (mut scatter_source, mut predictives) = (String::new(), Vec::new());
    for c in parsed {
        let p = source.predictive(c).map_err(plan_err)?;
        let (scatter, s_source) = scatter_of(a, c)?;
        scatter_source = s_source;
        cases.push(CompareCondition {
            label: condition_label(c),
            model_critical_deg: p.mean_deg,
            predictive_sd_deg: p.sd_deg,
            scatter_deg: scatter,
        });
        predictives.push(p);
    }
    let opt = CompareOptions {
        methods: a.methods.clone(),
        intervals: a.intervals.clone(),
        series: a.series,
        seed: a.seed,
        response: a.response,
        conditions: cases,
        model_error_deg: a.model_error_deg,
        prior_width_deg: a.sequential.prior_width_deg,
        sigma_guess_deg: a.sequential.sigma_guess,
        generic_bracket_deg: [a.generic_low, a.generic_high],
        rule: a.sequential.stop_rule(a.max_shots, IntervalMethod::Bayes)?,
        unscreened: a.no_screen,
    };
    Ok((opt, scatter_source, predictives))
}

/// Which predictive distributions the conditions' priors came from, in one line.
fn prior_summary(predictives: &[Predictive]) -> String {
    let calibrated = predictives
        .iter()
        .filter(|p| p.basis == PriorBasis::CalibratedPrediction)
        .count();
    let n = predictives.len();
    let replaced = predictives
        .iter()
        .any(|p| p.source.contains("--prior-sd-deg"));
    let what = match calibrated {
        c if c == n => "the parameter set's calibrated prediction (mean and sd of its discrepancy fit)".to_string(),
        0 => format!(
            "the physics critical angle with the stated sd {} deg (the parameter set has no discrepancy fit)",
            predictives.first().map_or(f64::NAN, |p| p.sd_deg)
        ),
        c => format!("the calibrated prediction at {c} of {n} conditions, the physics angle elsewhere"),
    };
    if replaced {
        format!("{what}; sd replaced by --prior-sd-deg")
    } else {
        what
    }
}

/// A condition's short label: `nose/material/velocity` (plus any optional keys).
fn condition_label(c: &Condition) -> String {
    let mut s = format!("{}/{}/{}", c.nose, c.material, c.velocity_m_s);
    for (k, v) in [
        ("mass_g", c.mass_g),
        ("diameter_mm", c.diameter_mm),
        ("crh", c.crh),
        ("yaw_deg", c.yaw_deg),
    ] {
        if let Some(v) = v {
            s.push_str(&format!("/{k}={v}"));
        }
    }
    s
}

/// The header of the comparison table and CSV.
const COMPARE_HEADER: [&str; 15] = [
    "condition",
    "method",
    "start",
    "interval",
    "series",
    "reached_pct",
    "mean_shots",
    "median_shots",
    "p90_shots",
    "coverage_pct",
    "mean_half_width_deg",
    "reduction_pct",
    "mean_shots_to_estimate",
    "sharp_stop_pct",
    "sharp_coverage_pct",
];

/// The table rows of one set of comparison rows (`label` in the first column).
fn compare_cells(
    format: Format,
    label: &str,
    rows: &[CompareRow],
    reductions: &[Reduction],
) -> Vec<Vec<String>> {
    // CSV is for programs: numbers in full. The table and Markdown round them.
    let num = |x: f64, decimals: usize| number_cell(format, x.is_finite().then_some(x), decimals);
    rows.iter()
        .map(|r| {
            let red = reductions
                .iter()
                .find(|x| x.method == r.method && x.interval == r.interval && r.start == "seeded")
                .map_or(String::new(), |x| num(x.reduction_pct, 1));
            vec![
                label.to_string(),
                r.method.clone(),
                r.start.clone(),
                r.interval.clone(),
                r.series.to_string(),
                num(r.reached_pct, 1),
                num(r.mean_shots, 2),
                num(r.median_shots, 1),
                num(r.p90_shots, 1),
                num(r.coverage_pct, 1),
                num(r.mean_half_width, 2),
                red,
                num(r.mean_shots_to_estimate, 2),
                num(r.sharp_stop_pct, 1),
                number_cell(format, r.sharp_coverage_pct, 1),
            ]
        })
        .collect()
}

/// Every table row: per condition, then pooled (one condition: its rows only).
fn compare_table(format: Format, result: &Comparison) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    if result.per_condition.len() == 1 {
        let pc = &result.per_condition[0];
        rows.extend(compare_cells(
            format,
            &pc.condition.label,
            &result.rows,
            &result.reductions,
        ));
    } else {
        for pc in &result.per_condition {
            rows.extend(compare_cells(
                format,
                &pc.condition.label,
                &pc.rows,
                &pc.reductions,
            ));
        }
        rows.extend(compare_cells(
            format,
            "pooled",
            &result.rows,
            &result.reductions,
        ));
    }
    rows
}

/// The text above the comparison table.
fn print_compare_preamble(a: &CompareArgs, opt: &CompareOptions, doc: &Value, result: &Comparison) {
    println!(
        "conditions: {}",
        doc["condition_set"].as_str().unwrap_or("")
    );
    println!(
        "prior and seeded centre: {}",
        doc["prior_source"].as_str().unwrap_or("")
    );
    for k in &opt.conditions {
        println!(
            "  {}: predictive mean {:.2} deg (sd {:.2}), scatter {:.2} deg",
            k.label, k.model_critical_deg, k.predictive_sd_deg, k.scatter_deg
        );
    }
    let error = a
        .model_error_deg
        .map_or("the predictive sd".to_string(), |e| format!("{e} deg"));
    println!(
        "truth = model + N(0, sd^2), sd = {error}; scatter from {}; seeded bracket model +-{} deg (bayes: the predictive prior), generic {}-{} deg, sigma guess {} deg; target +-{} deg at 95 %; {} series per method, start, interval and condition, seed {}{}",
        doc["scatter_source"].as_str().unwrap_or(""),
        a.sequential.prior_width_deg,
        a.generic_low,
        a.generic_high,
        a.sequential.sigma_guess,
        a.sequential.target_half_width_deg,
        a.series,
        a.seed,
        if result.per_condition.len() == 1 { "" } else { "; 'pooled' rows: every series of every condition" }
    );
    for b in &result.bayes {
        println!(
            "bayes ({} interval): predictive prior saves {:.2} shots ({:.1} %) against the generic prior (bound 1.6 (sigma/tau)^2 = {:.2} shots); model wrong by {} sd: coverage {:.1} %, {:.2} mean shots, {} series",
            b.interval,
            b.saving_shots,
            b.saving_pct,
            b.bound_shots,
            b.misspecified_offset_sd,
            b.misspecified_coverage_pct,
            b.misspecified_mean_shots,
            b.misspecified_series
        );
    }
}

/// Most simulated series per method and start (`plan compare --series`): 2^64 - 1 asked for
/// gigabytes before the first series.
pub const MAX_COMPARE_SERIES: usize = 100_000;

fn run_compare(a: CompareArgs) -> CmdResult {
    if !(1..=MAX_COMPARE_SERIES).contains(&a.series) {
        return Err(CliError::input(format!(
            "--series {}: expected 1 to {MAX_COMPARE_SERIES}",
            a.series
        )));
    }
    let (texts, condition_set) = condition_texts(&a)?;
    let parsed: Vec<Condition> = texts
        .iter()
        .map(|t| Condition::parse(t))
        .collect::<Result<_, _>>()
        .map_err(plan_err)?;
    let source = a.sequential.prior()?;
    let (opt, scatter_source, predictives) = compare_options(&a, &parsed, &source)?;
    let bar = Progress::new(series_count(&opt) as u64, "plan compare: series", a.quiet);
    let result = compare_with_progress(&opt, &|| bar.inc()).map_err(plan_err)?;
    bar.finish();
    let rows = compare_table(a.format, &result);
    let conditions: Vec<Value> = parsed
        .iter()
        .zip(&opt.conditions)
        .zip(&predictives)
        .map(|((c, k), p)| {
            json!({
                "condition": c,
                "label": k.label,
                "model_critical_deg": k.model_critical_deg,
                "predictive_sd_deg": k.predictive_sd_deg,
                "physics_critical_deg": p.physics_deg,
                "prior_basis": p.basis,
                "prior_source": p.source,
                "scatter_deg": k.scatter_deg,
            })
        })
        .collect();
    let mut doc = json!({
        "condition_set": condition_set,
        "conditions": conditions,
        "target": "C40 half-space (the model default)",
        "scatter_source": scatter_source,
        "prior_source": prior_summary(&predictives),
        "comparison": result,
    });
    if parsed.len() == 1 {
        doc["condition"] = json!(parsed[0]);
        doc["model_critical_deg"] = json!(opt.conditions[0].model_critical_deg);
    }
    if let Some(dir) = &a.out {
        let csv_rows = compare_table(Format::Csv, &result);
        let mut csv = COMPARE_HEADER.join(",");
        csv.push('\n');
        for r in &csv_rows {
            csv.push_str(&r.join(","));
            csv.push('\n');
        }
        let svg = comparison_svg(&result).map_err(plan_err)?;
        let text = serde_json::to_string_pretty(&doc).map_err(CliError::internal)?;
        write_atomic(&dir.join("compare.json"), text.as_bytes())?;
        write_atomic(&dir.join("compare.csv"), csv.as_bytes())?;
        write_atomic(&dir.join("compare.svg"), svg.as_bytes())?;
    }
    if a.format == Format::Json {
        return print_json(&doc);
    }
    if a.format == Format::Table {
        print_compare_preamble(&a, &opt, &doc, &result);
    }
    print_rows(a.format, &COMPARE_HEADER, &rows);
    Ok(())
}

/// The factors of a study file as sheet factors, named as the log schema names them: by the
/// level's meaning to the model (`nose`, `material`, `velocity_m_s`, `diameter_mm`), else by the
/// data column it matches, else by its name.
fn study_factors(
    study: &crate::study::Study,
) -> Result<(Vec<Factor>, Option<u64>, sheet::SheetDesign), CliError> {
    use crate::study::spec::ModelRole;
    let plan = crate::study::plan(study).map_err(CliError::input)?;
    let design = sheet::SheetDesign {
        array: plan.array.clone(),
        columns: plan.columns.clone(),
        runs: plan.sheet_runs(),
    };
    let factors = study
        .spec
        .factors
        .iter()
        .zip(&plan.factors)
        .map(|(f, resolved)| {
            let name = match f.model {
                Some(ModelRole::Nose) => "nose".to_string(),
                Some(ModelRole::Material) => "material".to_string(),
                Some(ModelRole::VelocityMS) => "velocity_m_s".to_string(),
                Some(ModelRole::DiameterMm) => "diameter_mm".to_string(),
                None => f.column.clone().unwrap_or_else(|| f.name.clone()),
            };
            Factor {
                name,
                levels: resolved.levels.clone(),
            }
        })
        // A blocked design's plan appends its `block` factor after the study's factors.
        .chain(
            plan.factors[study.spec.factors.len()..]
                .iter()
                .map(|f| Factor {
                    name: f.name.clone(),
                    levels: f.levels.clone(),
                }),
        )
        .collect();
    Ok((factors, study.spec.study.seed, design))
}

fn run_sheet(a: SheetArgs) -> CmdResult {
    if a.method.is_some() {
        return run_sequential_sheet(a);
    }
    let (factors, study_seed, design) = match &a.study {
        Some(path) => {
            let study = crate::study::Study::load(path).map_err(CliError::input)?;
            let (f, seed, d) = study_factors(&study)?;
            (f, seed, Some(d))
        }
        None => (
            a.factors
                .iter()
                .map(|f| {
                    Factor::parse(f).map_err(|e| CliError::input(format!("--factor {f}: {e}")))
                })
                .collect::<Result<_, _>>()?,
            None,
            None,
        ),
    };
    let fixed = match &a.fixed {
        Some(f) => sheet::parse_fixed(f).map_err(plan_err)?,
        None => Default::default(),
    };
    let spec = sheet::SheetSpec {
        factors,
        fixed,
        replicates: a.replicates,
        seed: a.seed.or(study_seed).unwrap_or(1),
        spacing_m: a.spacing_m,
        screen_to_target_m: a.screen_to_target_m,
        id_prefix: a.id_prefix.clone(),
        design,
    };
    let csv_path = a.out.join("run_sheet.csv");
    let html_path = a.out.join("run_sheet.html");
    let mut inputs: Vec<&Path> = Vec::new();
    if let Some(l) = &a.log {
        inputs.push(l);
    }
    if let Some(p) = &a.decision.sequential.params {
        inputs.push(p);
    }
    if let Some(p) = &a.study {
        inputs.push(p);
    }
    refuse_to_overwrite(&csv_path, &inputs)?;
    refuse_to_overwrite(&html_path, &inputs)?;
    let fit = a
        .log
        .as_deref()
        .map(sheet::ChargeFit::from_log)
        .transpose()
        .map_err(plan_err)?;
    let built = sheet::build(&spec, fit.as_ref(), a.decision.sequential.params.as_deref())
        .map_err(plan_err)?;
    write_atomic(&csv_path, sheet::to_csv(&built).as_bytes())?;
    write_atomic(&html_path, sheet::to_html(&built, &a.title).as_bytes())?;
    println!(
        "{} shots ({}, seed {}): {} and {}",
        built.rows.len(),
        built.array,
        built.seed,
        csv_path.display(),
        html_path.display()
    );
    Ok(())
}

/// `plan sheet --method M --condition C`: the next shot of a sequential test as a sheet.
fn run_sequential_sheet(a: SheetArgs) -> CmdResult {
    let method = a.method.expect("called with a method");
    let text = a
        .condition
        .as_deref()
        .ok_or_else(|| CliError::input("--method needs --condition (the condition of the test)"))?;
    let condition = Condition::parse(text).map_err(plan_err)?;
    let req = request(method, Some(&condition), &a.decision)?;
    let filter = Some((condition.nose.as_str(), condition.material.as_str()));
    let shots = match &a.history {
        Some(h) => {
            read_history(h, "obliquity_deg", filter)
                .map_err(plan_err)?
                .shots
        }
        None => Vec::new(),
    };
    let spec = sheet::SheetSpec {
        seed: a.seed.unwrap_or(1),
        spacing_m: a.spacing_m,
        screen_to_target_m: a.screen_to_target_m,
        id_prefix: a.id_prefix.clone(),
        ..Default::default()
    };
    let csv_path = a.out.join("run_sheet.csv");
    let html_path = a.out.join("run_sheet.html");
    let inputs: Vec<&Path> = [&a.log, &a.decision.sequential.params, &a.history]
        .into_iter()
        .filter_map(|p| p.as_deref())
        .collect();
    refuse_to_overwrite(&csv_path, &inputs)?;
    refuse_to_overwrite(&html_path, &inputs)?;
    let fit = a
        .log
        .as_deref()
        .map(sheet::ChargeFit::from_log)
        .transpose()
        .map_err(plan_err)?;
    let source = a.decision.sequential.prior()?;
    let (built, answer) =
        sheet::sequential(&req, &source, &shots, &spec, fit.as_ref()).map_err(plan_err)?;
    write_atomic(&csv_path, sheet::to_csv(&built).as_bytes())?;
    write_atomic(&html_path, sheet::to_html(&built, &a.title).as_bytes())?;
    if answer.decision.stop {
        println!(
            "the test has stopped after {} shots ({}); {} and {} hold no shot",
            shots.len(),
            answer.decision.reason.text(),
            csv_path.display(),
            html_path.display()
        );
    } else {
        println!(
            "next shot {} of the {} test at {:.2} deg: {} and {}",
            shots.len() + 1,
            method.name(),
            answer.step.stimulus,
            csv_path.display(),
            html_path.display()
        );
    }
    Ok(())
}
