//! `ricochet anova`: analysis of variance of a response over factor columns.
//!
//! ```text
//! ricochet anova DATA.csv --response COL --factors A,B,C [--interaction A:B] [--pool C]
//!     [--pool-auto] [--ss-type I|II|III] [--levels A=a1,a2,a3]
//!     [--optimum [--smaller-is-better]] [--compare FACTOR [--method tukey|bonferroni]]
//!     [--diagnostics] [--level 0.95] [--format table|json|csv|markdown]
//! ```
//! JSON: the table's fields (`rows` with `partial_eta_sq` and `omega_sq` on every effect row,
//! `notes`, ...), `lsmeans: [{factor, level, mean, std_error, low, high}]` (every level and
//! interaction cell, from the least-squares fit), with `--optimum` `optimum: {levels,
//! predicted, ci, pi, n_effective, level}` from the same fit, with `--compare`
//! `comparisons: [{factor, level_a, level_b, difference, std_error, low, high, p_adjusted,
//! method}]` (difference = level_b - level_a, levels in the order they first appear in the
//! file), with `--diagnostics` `diagnostics: {observations, normality, levene,
//! brown_forsythe}`.
//! Factor levels are text labels or numbers: level order is ascending when every label is a
//! number, otherwise first seen; `--levels NAME=l1,l2,...` fixes the design's levels, and then a
//! label outside the list, or a listed level without data, is an error. Several `--response`
//! columns are replicates of each row. Responses are read from their decimal text exactly and
//! centred on the first value before any floating-point arithmetic.
//!
//! CSV output holds numbers at full precision (shortest round-trip form) and leaves empty the
//! cells with no value (the Error and Total rows' F and p).
//!
//! The file is read by the library's factorial reader ([`crate::stats::factorial`]), straight
//! into cells a chunk of rows at a time (every observation only with `--diagnostics`); this file
//! also holds the printing helpers shared by `range`, `regress` and `audit`.

use super::grid::print_grid;
use super::{print_json, CliError, CmdResult, Format};
use crate::stats::anova::{AnovaOptions, AnovaTable, SsType};
use crate::stats::anova_run::{self, AnovaReport, AnovaRequest};
use crate::stats::comparisons::Method;
use crate::stats::factorial::stream::{read_cells, CELL_CHUNK_ROWS};
use crate::stats::factorial::{self, Factorial, FactorialError, FactorialRequest};
use crate::stats::lsmeans::Optimum;
use crate::stats::range::Goal;
use crate::stats::StatsError;
use crate::table::Table;
use clap::Args;
use std::path::{Path, PathBuf};

/// The input of every factorial command (`anova`, `range`, `audit`): a data file, its response
/// and factor columns, and the design's levels.
#[derive(Debug, Clone, Args)]
pub struct FactorialInput {
    /// The data file (CSV or Parquet).
    pub data: PathBuf,
    /// Response column(s); several columns are replicates of each row.
    #[arg(long, required = true, value_delimiter = ',')]
    pub response: Vec<String>,
    /// Factor columns, comma-separated.
    #[arg(long, required = true, value_delimiter = ',')]
    pub factors: Vec<String>,
    /// The design's levels of a factor, e.g. nose=conical,hemispherical,ogive (repeatable).
    #[arg(long)]
    pub levels: Vec<String>,
}

impl FactorialInput {
    /// The library's request for this input (the `--levels` specs parsed).
    pub(super) fn request(&self) -> Result<FactorialRequest, CliError> {
        Ok(FactorialRequest {
            responses: self.response.clone(),
            factors: self.factors.clone(),
            levels: factorial::parse_level_specs(&self.levels)?,
        })
    }

    /// Reads the whole file into a factorial data set (every observation kept).
    pub(super) fn read(&self) -> Result<(Table, Factorial), CliError> {
        Ok(factorial::read(&self.data, &self.request()?)?)
    }
}

/// `anova` arguments.
#[derive(Debug, Clone, Args)]
pub struct AnovaArgs {
    /// The data file, its response and factor columns, and the design's levels.
    #[command(flatten)]
    pub input: FactorialInput,
    /// Interaction terms such as A:B (repeatable or comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub interaction: Vec<String>,
    /// Terms to pool into the error (repeatable or comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub pool: Vec<String>,
    /// Pool automatically: terms with mean square below the error's, smallest first, keeping at
    /// least half of the terms' degrees of freedom unpooled.
    #[arg(long)]
    pub pool_auto: bool,
    /// Sums of squares for the terms.
    #[arg(long, value_enum, default_value_t = SsType::Sequential)]
    pub ss_type: SsType,
    /// Also predict the response at the best levels of the unpooled factors.
    #[arg(long)]
    pub optimum: bool,
    /// Smaller response is better (for --optimum).
    #[arg(long)]
    pub smaller_is_better: bool,
    /// Confidence level of every interval (least-squares means, optimum, comparisons).
    #[arg(long, default_value_t = 0.95)]
    pub level: f64,
    /// Compare every pair of levels of this factor (from the least-squares means).
    #[arg(long)]
    pub compare: Option<String>,
    /// Multiplicity adjustment of --compare.
    #[arg(long, value_enum, default_value_t = Method::Tukey)]
    pub method: Method,
    /// Add per-observation residuals, leverage and Cook's distance, and the normality
    /// (Anderson-Darling) and equal-variance (Levene, Brown-Forsythe) tests (JSON).
    #[arg(long)]
    pub diagnostics: bool,
    /// Print the time of each phase (read, parse, fit) on stderr.
    #[arg(long)]
    pub timings: bool,
    /// Rows of the file read at a time (the output does not depend on it).
    #[arg(long, hide = true, default_value_t = CELL_CHUNK_ROWS)]
    pub chunk_rows: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Converts a statistics error into a CLI input error naming the file (and the factor of an
/// empty group).
pub(super) fn stats_err(path: &Path, e: StatsError) -> CliError {
    match &e {
        StatsError::EmptyGroup { factor, .. } => {
            CliError::input(format!("{}: column '{factor}': {e}", path.display()))
        }
        _ => CliError::input(format!("{}: {e}", path.display())),
    }
}

impl From<FactorialError> for CliError {
    fn from(e: FactorialError) -> Self {
        CliError::from_classified(e)
    }
}

/// Formats a number for tables: up to 10 significant digits, exponent form when very large or
/// small ([`crate::format::number`]); "-" for a missing (NaN) value.
pub(super) fn fmt_num(x: f64) -> String {
    if x.is_nan() {
        return "-".into();
    }
    if x.is_infinite() {
        return x.to_string();
    }
    crate::format::number(x, crate::format::Precision::Significant(10))
}

/// Formats an optional number ("-" for none).
pub(super) fn fmt_opt(x: Option<f64>) -> String {
    x.map(fmt_num).unwrap_or_else(|| "-".into())
}

/// Formats a number for `format`: in CSV at full precision (Rust's shortest round-trip form) with
/// an empty cell for a missing value; otherwise as `fmt_num`.
pub(super) fn fmt_cell(format: Format, x: f64) -> String {
    if format == Format::Csv {
        if x.is_nan() {
            String::new()
        } else {
            format!("{x}")
        }
    } else {
        fmt_num(x)
    }
}

/// Formats an optional number for `format` (an empty CSV cell, otherwise "-", for none).
pub(super) fn fmt_opt_cell(format: Format, x: Option<f64>) -> String {
    x.map_or_else(|| fmt_cell(format, f64::NAN), |v| fmt_cell(format, v))
}

/// The request, from the arguments.
fn request(args: &AnovaArgs) -> AnovaRequest {
    AnovaRequest {
        options: AnovaOptions {
            interactions: args
                .interaction
                .iter()
                .map(|s| s.split(':').map(|p| p.trim().to_string()).collect())
                .collect(),
            pool: args.pool.clone(),
            pool_auto: args.pool_auto,
            ss_type: args.ss_type,
        },
        level: args.level,
        optimum: args.optimum.then_some(if args.smaller_is_better {
            Goal::Smaller
        } else {
            Goal::Larger
        }),
        compare: args.compare.clone().map(|f| (f, args.method)),
        diagnostics: args.diagnostics,
    }
}

/// Runs `anova`.
pub fn run(args: AnovaArgs) -> CmdResult {
    let started = std::time::Instant::now();
    let (report, read_s, parsed_s) = if args.diagnostics {
        // The diagnostics need every observation: the whole-file reader.
        let (_, data) = args.input.read()?;
        let parsed_s = started.elapsed().as_secs_f64();
        let report = anova_run::run(&data, &request(&args));
        (report, data.read_s, parsed_s)
    } else {
        // Otherwise the file streams into cells (memory of one chunk and the cells).
        let data = read_cells(&args.input.data, &args.input.request()?, args.chunk_rows)?;
        let parsed_s = started.elapsed().as_secs_f64();
        (
            anova_run::run_cells(&data, &request(&args)),
            data.read_s,
            parsed_s,
        )
    };
    let report = report.map_err(|e| stats_err(&args.input.data, e))?;
    if args.timings {
        eprintln!(
            "read {:.3} s, parse {:.3} s, fit {:.3} s",
            read_s,
            parsed_s - read_s,
            started.elapsed().as_secs_f64() - parsed_s
        );
    }
    if args.format == Format::Json {
        return print_json(&report);
    }
    print_table(&args, &report.table);
    if args.format == Format::Table {
        print_notes(&report.table, report.optimum.as_ref());
        print_estimates(&report);
    }
    Ok(())
}

/// Prints the ANOVA table (with its title in table format).
fn print_table(args: &AnovaArgs, result: &AnovaTable) {
    let rows: Vec<Vec<String>> = result
        .rows
        .iter()
        .map(|r| {
            vec![
                r.source.clone(),
                r.df.to_string(),
                fmt_cell(args.format, r.ss),
                fmt_opt_cell(args.format, r.ms),
                fmt_opt_cell(args.format, r.f),
                fmt_opt_cell(args.format, r.p),
                fmt_cell(args.format, r.percent),
                fmt_opt_cell(args.format, r.percent_pure),
            ]
        })
        .collect();
    if args.format == Format::Table {
        println!(
            "ANOVA of {} ({} observations, {} cells), sums of squares type {}",
            args.input.response.join(","),
            result.n,
            result.cells,
            result.ss_type
        );
    }
    print_grid(
        args.format,
        &[
            "source",
            "df",
            "ss",
            "ms",
            "f",
            "p",
            "contribution_pct",
            "pure_contribution_pct",
        ],
        &rows,
    );
}

/// Prints R^2, pooling, notes, Lenth's analysis and the optimum below the table.
fn print_notes(result: &AnovaTable, optimum: Option<&Optimum>) {
    println!(
        "R^2 = {}   residual SD = {}",
        fmt_num(result.r_squared),
        fmt_opt(result.residual_sd)
    );
    for p in &result.pooling {
        println!(
            "pooled {} (df {}, SS {}, MS {}): {}",
            p.source,
            p.df,
            fmt_num(p.ss),
            fmt_num(p.ms),
            p.reason
        );
    }
    for n in &result.notes {
        println!("note: {n}");
    }
    if let Some(l) = &result.lenth {
        println!(
            "Lenth: PSE = {}, margin of error (95%) = {}",
            fmt_num(l.pse),
            fmt_num(l.margin_of_error)
        );
        for p in &l.points {
            println!(
                "  {:24} contrast {:>12}  |c|/PSE {:>8}  half-normal q {:>7}",
                p.label,
                fmt_num(p.contrast),
                fmt_num(p.t_lenth),
                fmt_num(p.half_normal_quantile)
            );
        }
    }
    if let Some(o) = optimum {
        let lv: Vec<String> = o.levels.iter().map(|(f, l)| format!("{f}={l}")).collect();
        println!(
            "optimum at {}: predicted {} ({}% CI {} to {}, PI {} to {}, n_eff {})",
            lv.join(", "),
            fmt_num(o.predicted),
            fmt_num(100.0 * o.level),
            fmt_num(o.ci[0]),
            fmt_num(o.ci[1]),
            fmt_num(o.pi[0]),
            fmt_num(o.pi[1]),
            fmt_num(o.n_effective)
        );
    }
}

/// Prints the least-squares means and the comparisons (table format).
fn print_estimates(report: &AnovaReport) {
    println!();
    println!("least-squares means");
    let rows: Vec<Vec<String>> = report
        .lsmeans
        .iter()
        .map(|m| {
            vec![
                m.factor.clone(),
                m.level.clone(),
                fmt_num(m.mean),
                fmt_opt(m.std_error),
                fmt_opt(m.low),
                fmt_opt(m.high),
            ]
        })
        .collect();
    print_grid(
        Format::Table,
        &["factor", "level", "mean", "std_error", "low", "high"],
        &rows,
    );
    if let Some(c) = &report.comparisons {
        println!();
        println!("pairwise comparisons (difference = level_b - level_a)");
        let rows: Vec<Vec<String>> = c
            .iter()
            .map(|c| {
                vec![
                    c.factor.clone(),
                    c.level_a.clone(),
                    c.level_b.clone(),
                    fmt_num(c.difference),
                    fmt_num(c.low),
                    fmt_num(c.high),
                    fmt_num(c.p_adjusted),
                ]
            })
            .collect();
        print_grid(
            Format::Table,
            &[
                "factor",
                "level_a",
                "level_b",
                "difference",
                "low",
                "high",
                "p_adjusted",
            ],
            &rows,
        );
    }
}
