//! `ricochet regress`: polynomial or multiple linear regression with intervals and inverse
//! prediction.
//!
//! ```text
//! ricochet regress DATA.csv --y COL --x COL [--x COL ...] [--degree D] [--no-intercept] [--weights COL]
//!     [--predict X[,X2,...]]... [--inverse Y]... [--level 0.95] [--format table|json|csv|markdown]
//! ```
//! With one x, `--degree D` fits a polynomial and `--predict 800,900` gives two points; with
//! several x, each `--predict` holds one value per x, comma-separated. `--inverse Y` finds the x
//! where the fitted curve (one x only) reaches Y, with the x-intervals where the confidence and
//! the prediction bands contain Y. Values are read from their decimal text exactly; the fit is
//! Householder QR in double-double on centred and scaled columns.

use super::anova::{fmt_cell, fmt_num, fmt_opt};
use super::grid::print_grid;
use super::{print_json, CliError, CmdResult, Format};
use crate::stats::regress;
use crate::stats::regression::{self, RegressReport, RegressRequest, RegressionError};
use crate::table::{read_table, CsvOptions};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

/// `regress` arguments.
#[derive(Debug, Clone, Args)]
pub struct RegressArgs {
    /// The data file (CSV or Parquet).
    pub data: PathBuf,
    /// Response column.
    #[arg(long)]
    pub y: String,
    /// Predictor column(s) (repeatable or comma-separated).
    #[arg(long, required = true, value_delimiter = ',')]
    pub x: Vec<String>,
    /// Polynomial degree (one predictor only).
    #[arg(long, default_value_t = 1)]
    pub degree: usize,
    /// Fit without an intercept.
    #[arg(long)]
    pub no_intercept: bool,
    /// Weight column: weighted least squares (every weight positive).
    #[arg(long)]
    pub weights: Option<String>,
    /// Predict at these x values (one per predictor, comma-separated; repeatable).
    #[arg(long, allow_hyphen_values = true)]
    pub predict: Vec<String>,
    /// Inverse prediction: the x at which the fit reaches this y (repeatable).
    #[arg(long, allow_hyphen_values = true)]
    pub inverse: Vec<f64>,
    /// Confidence level of the intervals.
    #[arg(long, default_value_t = 0.95)]
    pub level: f64,
    /// Output format. CSV and Markdown print sections separated by a blank line, each with its
    /// own header: coefficients (term,estimate,std_error,t,p); the fit (statistic,value: n,
    /// residual_sd, r_squared, adj_r_squared, f, p (of f), df_residual); with --predict, predictions
    /// (one column per x, then fit,se_fit,level,ci_low,ci_high,pi_low,pi_high); with --inverse,
    /// inverse (y,x,level,ci_low,ci_high,pi_low,pi_high,method; empty bounds when unbounded).
    /// CSV numbers are at full precision.
    #[arg(long, value_enum, default_value_t = Format::Table, verbatim_doc_comment)]
    pub format: Format,
}

/// Prints the fit statistics, predictions and inverse predictions as CSV or Markdown sections
/// after the coefficient table, each after a blank line and under its own header.
fn print_sections(
    args: &RegressArgs,
    fit: &regress::Fit,
    predictions: &[regress::Prediction],
    inverses: &[regress::Inverse],
) {
    let f = args.format;
    let num = |x: f64| fmt_cell(f, x);
    let stats: Vec<Vec<String>> = [
        ("n", fit.n.to_string()),
        ("residual_sd", num(fit.residual_sd)),
        ("r_squared", num(fit.r_squared)),
        ("adj_r_squared", num(fit.adj_r_squared)),
        ("f", num(fit.f)),
        ("p", num(fit.f_p)),
        ("df_residual", fit.df_residual.to_string()),
    ]
    .into_iter()
    .map(|(k, v)| vec![k.to_string(), v])
    .collect();
    println!();
    print_grid(f, &["statistic", "value"], &stats);
    if !predictions.is_empty() {
        let mut headers: Vec<&str> = args.x.iter().map(String::as_str).collect();
        headers.extend([
            "fit", "se_fit", "level", "ci_low", "ci_high", "pi_low", "pi_high",
        ]);
        let rows: Vec<Vec<String>> = predictions
            .iter()
            .map(|p| {
                let mut r: Vec<String> = p.x.iter().map(|&x| num(x)).collect();
                r.extend([p.fit, p.se_fit, p.level, p.ci[0], p.ci[1], p.pi[0], p.pi[1]].map(num));
                r
            })
            .collect();
        println!();
        print_grid(f, &headers, &rows);
    }
    if !inverses.is_empty() {
        let bound = |i: Option<[f64; 2]>, k: usize| i.map_or_else(String::new, |b| num(b[k]));
        let rows: Vec<Vec<String>> = inverses
            .iter()
            .map(|v| {
                vec![
                    num(v.y),
                    num(v.x),
                    num(v.level),
                    bound(v.ci, 0),
                    bound(v.ci, 1),
                    bound(v.pi, 0),
                    bound(v.pi, 1),
                    v.method.to_string(),
                ]
            })
            .collect();
        println!();
        print_grid(
            f,
            &[
                "y", "x", "level", "ci_low", "ci_high", "pi_low", "pi_high", "method",
            ],
            &rows,
        );
    }
}

impl From<RegressionError> for CliError {
    fn from(e: RegressionError) -> Self {
        CliError::from_classified(e)
    }
}

/// Runs `regress`.
pub fn run(args: RegressArgs) -> CmdResult {
    let predict = regression::parse_points(&args.predict, &args.x).map_err(CliError::input)?;
    let request = RegressRequest {
        y: args.y.clone(),
        x: args.x.clone(),
        degree: args.degree,
        intercept: !args.no_intercept,
        weights: args.weights.clone(),
        predict,
        inverse: args.inverse.clone(),
        level: args.level,
    };
    // Flags are checked before the file is read.
    regression::check(&request)?;
    let table = read_table(&args.data, CsvOptions { all_text: true }).map_err(CliError::input)?;
    let report = regression::run(&table, &request)?;
    if args.format == Format::Json {
        return print_report_json(&report);
    }
    print_coefficients(&args, &report.fit);
    if args.format != Format::Table {
        print_sections(&args, &report.fit, &report.predictions, &report.inverses);
        return Ok(());
    }
    print_text(&report);
    Ok(())
}

/// The JSON output.
fn print_report_json(report: &RegressReport) -> CmdResult {
    let fit = &report.fit;
    print_json(&json!({
        "coefficients": fit.coefficients,
        "residual_sd": fit.residual_sd,
        "r_squared": fit.r_squared,
        "adj_r_squared": fit.adj_r_squared,
        "f": fit.f,
        "p": fit.f_p,
        "df_residual": fit.df_residual,
        "n": fit.n,
        "intercept": fit.intercept,
        "ss_regression": fit.ss_regression,
        "ss_residual": fit.ss_residual,
        "predictions": report.predictions,
        "inverse": report.inverses,
        "residuals": fit.residuals,
        "leverages": fit.leverages,
        "standardized_residuals": report.standardized_residuals,
        "cooks_d": report.cooks_d,
        "diagnostics": { "observations": report.observations },
        "vif": report.vif,
        "lack_of_fit": report.lack_of_fit,
    }))
}

/// The coefficient table (with its title in table format).
fn print_coefficients(args: &RegressArgs, fit: &regress::Fit) {
    let rows: Vec<Vec<String>> = fit
        .coefficients
        .iter()
        .map(|c| {
            vec![
                c.term.clone(),
                if args.format == Format::Csv {
                    format!("{}", c.estimate)
                } else {
                    format!("{:.15e}", c.estimate)
                },
                if args.format == Format::Csv {
                    format!("{}", c.std_error)
                } else {
                    format!("{:.6e}", c.std_error)
                },
                fmt_cell(args.format, c.t),
                fmt_cell(args.format, c.p),
            ]
        })
        .collect();
    if args.format == Format::Table {
        println!(
            "Regression of {} on {} (n = {}{})",
            args.y,
            args.x.join(", "),
            fit.n,
            if args.no_intercept {
                ", no intercept"
            } else {
                ""
            }
        );
    }
    print_grid(
        args.format,
        &["term", "estimate", "std_error", "t", "p"],
        &rows,
    );
}

/// The fit statistics, predictions, inverse predictions and diagnostics in table format.
fn print_text(report: &RegressReport) {
    let fit = &report.fit;
    println!(
        "residual SD = {}  R^2 = {}  adj R^2 = {}  F = {} (p = {})  df residual = {}",
        fmt_num(fit.residual_sd),
        fmt_num(fit.r_squared),
        fmt_num(fit.adj_r_squared),
        fmt_num(fit.f),
        fmt_num(fit.f_p),
        fit.df_residual
    );
    for p in &report.predictions {
        println!(
            "at x = {:?}: fit {}  {}% CI [{}, {}]  PI [{}, {}]",
            p.x,
            fmt_num(p.fit),
            fmt_num(100.0 * p.level),
            fmt_num(p.ci[0]),
            fmt_num(p.ci[1]),
            fmt_num(p.pi[0]),
            fmt_num(p.pi[1])
        );
    }
    for inv in &report.inverses {
        let show = |i: Option<[f64; 2]>| match i {
            Some([a, b]) => format!("[{}, {}]", fmt_num(a), fmt_num(b)),
            None => "unbounded".into(),
        };
        println!(
            "y = {} at x = {}: CI {}  PI {} ({})",
            fmt_num(inv.y),
            fmt_num(inv.x),
            show(inv.ci),
            show(inv.pi),
            inv.method
        );
    }
    let max_h = fit.leverages.iter().copied().fold(f64::NAN, f64::max);
    println!("largest leverage {}", fmt_opt(Some(max_h)));
    if let Some(v) = &report.vif {
        let parts: Vec<String> = v
            .iter()
            .map(|v| format!("{} {}", v.term, fmt_num(v.vif)))
            .collect();
        println!("VIF: {}", parts.join(", "));
    }
    if let Some(l) = &report.lack_of_fit {
        println!(
            "lack of fit: F = {} on {} and {} df (p = {}), {} distinct x",
            fmt_num(l.f),
            l.df_lack_of_fit,
            l.df_pure_error,
            fmt_num(l.p),
            l.groups
        );
    }
}
