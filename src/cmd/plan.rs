//! `ricochet plan`: sequential critical-angle tests, their comparison, and range-day run sheets.
//!
//! ```text
//! ricochet plan next --method bruceton|langlie|neyer|3pod --history shots.csv
//!     [--condition nose=ogive,material=35CrMnSi,velocity_m_s=900] [--params params.toml]
//!     [--low DEG --high DEG] [--sigma-guess DEG] [--prior-width-deg 8]
//!     [--target-half-width-deg 2] [--max-shots 60] [--link logit|probit] [--format json]
//! ricochet plan compare [--methods bruceton,langlie,neyer,3pod] [--series 200] [--seed 1]
//!     [--scatter-deg 2 | --velocity-sd-m-s 10 --yaw-sd-deg 1] [--response normal|logistic]
//!     [--conditions l9 | --conditions "c1;c2;..." | --condition ...] [--model-error-deg 3]
//!     [--target-half-width-deg 2] [--out DIR]
//! ricochet plan sheet [--factor obliquity_deg=55,60,65 ...] [--fixed nose=ogive,velocity_m_s=900]
//!     [--replicates 1] [--seed 1] [--log earlier.csv] [--spacing-m 1.0] --out DIR
//! ```
//! `plan next` prints `next_obliquity_deg`, `stop` and `estimate` (null until events and
//! non-events overlap). The bracket comes from `--low/--high`, else from the model for
//! `--condition` (seeding), else the generic 30-89 deg. `plan compare` pools the paper's nine L9
//! conditions by default (per condition and pooled); `--condition` runs one. The study file format (`src/study.rs`)
//! was not ready when `plan sheet` was written, so the sheet takes its design from flags.

use super::grid::{number_cell, print_rows};
use super::simulate::print_record;
use super::{print_json, CliError, CmdResult, Format};
use crate::data::binary::Link;
use crate::design::assign::Factor;
use crate::io::{refuse_to_overwrite, write_atomic};
use crate::model::ModelError;
use crate::plan::history::read_history;
use crate::plan::seed::{self, Condition};
use crate::plan::simulate::{
    compare, comparison_svg, CompareCondition, CompareOptions, CompareRow, Reduction, Response,
};
use crate::plan::{bruceton, design, sheet, Method, PlanError, Start, StopRule};
use clap::{Args, Subcommand};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// The generic bracket used without a model or explicit bracket, deg.
const GENERIC_BRACKET_DEG: [f64; 2] = [30.0, 89.0];

/// The default condition set of `plan compare`: the nine runs of the paper's L9(3^4) study
/// (Xue, Shen & Wang 2016, Tables 5 and 6; designs/xue2016-l9.toml), nose, material and velocity
/// in columns 1-3 in the paper's row order. Taken whole, not chosen by how seeding fares there.
const L9_CONDITIONS: [&str; 9] = [
    "nose=conical,material=aluminium,velocity_m_s=800",
    "nose=conical,material=35CrMnSi,velocity_m_s=900",
    "nose=conical,material=tungsten,velocity_m_s=1000",
    "nose=hemispherical,material=aluminium,velocity_m_s=900",
    "nose=hemispherical,material=35CrMnSi,velocity_m_s=1000",
    "nose=hemispherical,material=tungsten,velocity_m_s=800",
    "nose=ogive,material=aluminium,velocity_m_s=1000",
    "nose=ogive,material=35CrMnSi,velocity_m_s=800",
    "nose=ogive,material=tungsten,velocity_m_s=900",
];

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
    /// Model parameter set (TOML) for seeding (default: the calibrated set).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Low end of the guessed bracket of the critical angle, deg.
    #[arg(long, allow_hyphen_values = true)]
    pub low: Option<f64>,
    /// High end of the guessed bracket, deg.
    #[arg(long, allow_hyphen_values = true)]
    pub high: Option<f64>,
    /// Guess of the response curve's spread (sigma), deg; also the Bruceton step.
    #[arg(long, default_value_t = 3.0)]
    pub sigma_guess: f64,
    /// Half-width of the model-seeded bracket, deg.
    #[arg(long, default_value_t = seed::DEFAULT_PRIOR_WIDTH_DEG)]
    pub prior_width_deg: f64,
    /// Stop when the 95 % interval is within this of the estimate, deg.
    #[arg(long, default_value_t = 2.0)]
    pub target_half_width_deg: f64,
    /// Stop after this many shots in any case.
    #[arg(long, default_value_t = 60)]
    pub max_shots: usize,
    /// Link of the maximum-likelihood fit.
    #[arg(long, value_enum, default_value_t = Link::Logit)]
    pub link: Link,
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
    /// Series per method, start and condition.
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
    /// Model parameter set (TOML).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Standard deviation of the model's error against the truth, deg.
    #[arg(long, default_value_t = 3.0)]
    pub model_error_deg: f64,
    /// Half-width of the model-seeded bracket, deg.
    #[arg(long, default_value_t = seed::DEFAULT_PRIOR_WIDTH_DEG)]
    pub prior_width_deg: f64,
    /// Sigma guess given to every method, deg.
    #[arg(long, default_value_t = 3.0)]
    pub sigma_guess: f64,
    /// Low end of the generic bracket, deg.
    #[arg(long, default_value_t = GENERIC_BRACKET_DEG[0])]
    pub generic_low: f64,
    /// High end of the generic bracket, deg.
    #[arg(long, default_value_t = GENERIC_BRACKET_DEG[1])]
    pub generic_high: f64,
    /// Target half-width of the 95 % interval, deg.
    #[arg(long, default_value_t = 2.0)]
    pub target_half_width_deg: f64,
    /// Shot budget per series.
    #[arg(long, default_value_t = 80)]
    pub max_shots: usize,
    /// Link of the maximum-likelihood fit.
    #[arg(long, value_enum, default_value_t = Link::Logit)]
    pub link: Link,
    /// Write compare.json, compare.csv and compare.svg into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `plan sheet` arguments.
#[derive(Debug, Clone, Args)]
#[command(allow_negative_numbers = true)]
pub struct SheetArgs {
    /// A factor and its levels, NAME=l1,l2,... (repeat the flag for each factor).
    #[arg(long = "factor", conflicts_with = "study")]
    pub factors: Vec<String>,
    /// A study file (TOML, as `ricochet run` reads): its factors, levels and seed make the sheet.
    #[arg(long)]
    pub study: Option<PathBuf>,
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
    /// Model parameter set (TOML) for the predicted outcomes.
    #[arg(long)]
    pub params: Option<PathBuf>,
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

fn next(a: NextArgs) -> CmdResult {
    let condition = a
        .condition
        .as_deref()
        .map(Condition::parse)
        .transpose()
        .map_err(plan_err)?;
    let (start, source, model_deg) = match (a.low, a.high, &condition) {
        (Some(lo), Some(hi), _) => (
            Start::new(lo, hi, a.sigma_guess).map_err(plan_err)?,
            "flags",
            None,
        ),
        (Some(_), None, _) | (None, Some(_), _) => {
            return Err(CliError::input(
                "--low and --high go together (the guessed bracket of the critical angle)",
            ))
        }
        (None, None, Some(c)) => {
            let s = seed::seed(c, a.params.as_deref(), a.prior_width_deg, a.sigma_guess)
                .map_err(plan_err)?;
            (s.start, "model", Some(s.model_critical_deg))
        }
        (None, None, None) => (
            Start::new(
                GENERIC_BRACKET_DEG[0],
                GENERIC_BRACKET_DEG[1],
                a.sigma_guess,
            )
            .map_err(plan_err)?,
            "generic",
            None,
        ),
    };
    let filter = condition
        .as_ref()
        .map(|c| (c.nose.as_str(), c.material.as_str()));
    let hist = read_history(&a.history, "obliquity_deg", filter).map_err(plan_err)?;
    for warning in &hist.warnings {
        eprintln!("warning: {warning}");
    }
    let rule = StopRule {
        target_half_width: a.target_half_width_deg,
        level: 0.95,
        max_shots: a.max_shots,
        link: a.link,
    };
    let d = design(a.method, &start);
    let step = d.next_stimulus(&hist.shots);
    let decision = d.stop(&hist.shots, &rule);
    let estimate = decision.estimate.map(|e| {
        json!({
            "critical_obliquity_deg": e.x50,
            "ci_low": e.ci_low,
            "ci_high": e.ci_high,
            "scale_deg": e.scale,
            "level": e.level,
            "link": e.link,
            "n": e.n,
        })
    });
    let dixon_mood = if a.method == Method::Bruceton {
        json!(bruceton::Bruceton::new(start).dixon_mood(&hist.shots))
    } else {
        Value::Null
    };
    let rows: Vec<(&str, Value)> = vec![
        ("method", json!(a.method.name())),
        ("next_obliquity_deg", json!(step.stimulus)),
        ("phase", json!(step.phase)),
        ("stop", json!(decision.stop)),
        ("stop_reason", json!(decision.reason)),
        ("n_shots", json!(hist.shots.len())),
        ("estimate", estimate.unwrap_or(Value::Null)),
        (
            "start",
            json!({
                "source": source,
                "low_deg": start.low,
                "high_deg": start.high,
                "sigma_guess_deg": start.sigma_guess,
                "model_critical_deg": model_deg,
            }),
        ),
        ("dixon_mood", dixon_mood),
        (
            "skipped",
            json!({
                "no_test": hist.no_test,
                "not_fired": hist.not_fired,
                "other_condition": hist.other_condition,
            }),
        ),
    ];
    if a.format == Format::Json {
        let map: serde_json::Map<String, Value> =
            rows.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        return print_json(&Value::Object(map));
    }
    let flat: Vec<(&str, Value)> = rows
        .into_iter()
        .map(|(k, v)| match v {
            Value::Object(_) => (k, Value::String(v.to_string())),
            other => (k, other),
        })
        .collect();
    print_record(&flat, a.format)
}

/// The scatter implied by velocity and yaw spread: finite differences of the model's angle.
fn derived_scatter(
    c: &Condition,
    params: Option<&Path>,
    v_sd: f64,
    yaw_sd: f64,
) -> Result<f64, CliError> {
    let crit = |c: &Condition| seed::model_critical_deg(c, params).map_err(plan_err);
    let mut total = 0.0;
    if v_sd > 0.0 {
        let dv = 25.0;
        let hi = crit(&Condition {
            velocity_m_s: c.velocity_m_s + dv,
            ..c.clone()
        })?;
        let lo = crit(&Condition {
            velocity_m_s: c.velocity_m_s - dv,
            ..c.clone()
        })?;
        total += ((hi - lo) / (2.0 * dv) * v_sd).powi(2);
    }
    if yaw_sd > 0.0 {
        let base = c.yaw_deg.unwrap_or(0.0);
        let hi = crit(&Condition {
            yaw_deg: Some(base + yaw_sd),
            ..c.clone()
        })?;
        let lo = crit(&Condition {
            yaw_deg: Some(base - yaw_sd),
            ..c.clone()
        })?;
        total += ((hi - lo) / 2.0).powi(2);
    }
    let s = total.sqrt();
    if s.is_nan() || s <= 0.0 {
        return Err(CliError::input(
            "the velocity and yaw spreads give no scatter (the model's angle does not change); give --scatter-deg",
        ));
    }
    Ok(s)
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

fn run_compare(a: CompareArgs) -> CmdResult {
    let (texts, condition_set): (Vec<String>, String) = match (&a.condition, &a.conditions) {
        (Some(c), _) => (vec![c.clone()], "--condition".to_string()),
        (None, Some(list)) if list.trim().eq_ignore_ascii_case("l9") => (
            L9_CONDITIONS.iter().map(|s| s.to_string()).collect(),
            "L9 of the paper's study (Xue, Shen & Wang 2016, Tables 5-6)".to_string(),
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
            L9_CONDITIONS.iter().map(|s| s.to_string()).collect(),
            "L9 of the paper's study (Xue, Shen & Wang 2016, Tables 5-6), the default".to_string(),
        ),
    };
    if texts.is_empty() {
        return Err(CliError::input(
            "--conditions: expected conditions separated by ';' or l9",
        ));
    }
    if !(a.model_error_deg.is_finite() && a.model_error_deg >= 0.0) {
        return Err(CliError::input("--model-error-deg: expected a number >= 0"));
    }
    let mut parsed = Vec::new();
    let mut cases = Vec::new();
    let mut scatter_source = String::new();
    for t in &texts {
        let c = Condition::parse(t).map_err(plan_err)?;
        let theta = seed::model_critical_deg(&c, a.params.as_deref()).map_err(plan_err)?;
        let (scatter, source) = match (a.scatter_deg, a.velocity_sd_m_s, a.yaw_sd_deg) {
            (Some(s), None, None) => (s, "--scatter-deg".to_string()),
            (Some(_), _, _) => {
                return Err(CliError::input(
                    "give either --scatter-deg or --velocity-sd-m-s/--yaw-sd-deg, not both",
                ))
            }
            (None, None, None) => (2.0, "default 2 deg".to_string()),
            (None, v, y) => {
                let s =
                    derived_scatter(&c, a.params.as_deref(), v.unwrap_or(0.0), y.unwrap_or(0.0))?;
                (
                    s,
                    format!(
                        "model: velocity sd {} m/s, yaw sd {} deg",
                        v.unwrap_or(0.0),
                        y.unwrap_or(0.0)
                    ),
                )
            }
        };
        scatter_source = source;
        cases.push(CompareCondition {
            label: condition_label(&c),
            model_critical_deg: theta,
            scatter_deg: scatter,
        });
        parsed.push(c);
    }
    let opt = CompareOptions {
        methods: a.methods.clone(),
        series: a.series,
        seed: a.seed,
        response: a.response,
        conditions: cases,
        model_error_deg: a.model_error_deg,
        prior_width_deg: a.prior_width_deg,
        sigma_guess_deg: a.sigma_guess,
        generic_bracket_deg: [a.generic_low, a.generic_high],
        rule: StopRule {
            target_half_width: a.target_half_width_deg,
            level: 0.95,
            max_shots: a.max_shots,
            link: a.link,
        },
    };
    let result = compare(&opt).map_err(plan_err)?;
    let header = [
        "condition",
        "method",
        "start",
        "series",
        "reached_pct",
        "mean_shots",
        "median_shots",
        "p90_shots",
        "coverage_pct",
        "reduction_pct",
        "mean_shots_to_estimate",
    ];
    // CSV is for programs: numbers in full. The table and Markdown round them.
    let num = |x: f64, decimals: usize| number_cell(a.format, Some(x), decimals);
    let table = |label: &str, rows: &[CompareRow], reductions: &[Reduction]| {
        rows.iter()
            .map(|r| {
                let red = reductions
                    .iter()
                    .find(|x| x.method == r.method && r.start == "seeded")
                    .map_or(String::new(), |x| num(x.reduction_pct, 1));
                vec![
                    label.to_string(),
                    r.method.clone(),
                    r.start.clone(),
                    r.series.to_string(),
                    num(r.reached_pct, 1),
                    num(r.mean_shots, 2),
                    num(r.median_shots, 1),
                    num(r.p90_shots, 1),
                    num(r.coverage_pct, 1),
                    red,
                    num(r.mean_shots_to_estimate, 2),
                ]
            })
            .collect::<Vec<Vec<String>>>()
    };
    let single = result.per_condition.len() == 1;
    let mut rows: Vec<Vec<String>> = Vec::new();
    if single {
        let pc = &result.per_condition[0];
        rows.extend(table(&pc.condition.label, &result.rows, &result.reductions));
    } else {
        for pc in &result.per_condition {
            rows.extend(table(&pc.condition.label, &pc.rows, &pc.reductions));
        }
        rows.extend(table("pooled", &result.rows, &result.reductions));
    }
    let conditions: Vec<Value> = parsed
        .iter()
        .zip(&opt.conditions)
        .map(|(c, k)| {
            json!({
                "condition": c,
                "label": k.label,
                "model_critical_deg": k.model_critical_deg,
                "scatter_deg": k.scatter_deg,
            })
        })
        .collect();
    let mut doc = json!({
        "condition_set": condition_set,
        "conditions": conditions,
        "target": "C40 half-space (the model default)",
        "scatter_source": scatter_source,
        "comparison": result,
    });
    if single {
        doc["condition"] = json!(parsed[0]);
        doc["model_critical_deg"] = json!(opt.conditions[0].model_critical_deg);
    }
    if let Some(dir) = &a.out {
        let mut csv = header.join(",");
        csv.push('\n');
        for r in &rows {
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
        println!("conditions: {condition_set}");
        for k in &opt.conditions {
            println!(
                "  {}: model critical angle {:.2} deg, scatter {:.2} deg",
                k.label, k.model_critical_deg, k.scatter_deg
            );
        }
        println!(
            "truth = model + N(0, {}^2) deg; scatter from {scatter_source}; seeded bracket model +-{} deg, generic {}-{} deg, sigma guess {} deg (both); target +-{} deg at 95 %; {} series per method, start and condition, seed {}{}",
            a.model_error_deg,
            a.prior_width_deg,
            a.generic_low,
            a.generic_high,
            a.sigma_guess,
            a.target_half_width_deg,
            a.series,
            a.seed,
            if single { "" } else { "; 'pooled' rows: every series of every condition" }
        );
    }
    print_rows(a.format, &header, &rows);
    Ok(())
}

/// The factors of a study file as sheet factors, named as the log schema names them: by the
/// level's meaning to the model (`nose`, `material`, `velocity_m_s`, `diameter_mm`), else by the
/// data column it matches, else by its name.
fn study_factors(path: &Path) -> Result<(Vec<Factor>, Option<u64>, sheet::SheetDesign), CliError> {
    use crate::study::spec::ModelRole;
    let study = crate::study::Study::load(path).map_err(CliError::input)?;
    let plan = crate::study::plan(&study).map_err(CliError::input)?;
    let design = sheet::SheetDesign {
        array: plan.array.clone(),
        columns: plan.columns.clone(),
        runs: plan.runs.clone(),
    };
    let factors = study
        .spec
        .factors
        .iter()
        .map(|f| {
            let name = match f.model {
                Some(ModelRole::Nose) => "nose".to_string(),
                Some(ModelRole::Material) => "material".to_string(),
                Some(ModelRole::VelocityMS) => "velocity_m_s".to_string(),
                Some(ModelRole::DiameterMm) => "diameter_mm".to_string(),
                None => f.column.clone().unwrap_or_else(|| f.name.clone()),
            };
            Factor {
                name,
                levels: f.levels.iter().map(|l| l.label()).collect(),
            }
        })
        .collect();
    Ok((factors, study.spec.study.seed, design))
}

fn run_sheet(a: SheetArgs) -> CmdResult {
    let (factors, study_seed, design) = match &a.study {
        Some(path) => {
            let (f, seed, d) = study_factors(path)?;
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
    if let Some(p) = &a.params {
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
    let built = sheet::build(&spec, fit.as_ref(), a.params.as_deref()).map_err(plan_err)?;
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
