//! `ricochet audit`: checks published level sums, means and ranges against the raw data and
//! lists every printed figure that does not follow from it (exit 3 when any does not).
//!
//! ```text
//! ricochet audit DATA.csv --response COL --factors A,B,C --published PUBLISHED.csv
//!     [--levels A=a1,a2] [--format table|json|csv|markdown]
//! ```
//! PUBLISHED.csv has columns `factor,level,statistic,value`: statistic is `sum` (K), `mean`
//! (k, average) or `range` (R of the means; `range_sums` for the sums); level is a label, a
//! 1-based index or a Roman numeral (I, II, III as printed in papers), empty for ranges. The value
//! is kept as text so that its printed precision is known.

use super::anova::{fmt_num, stats_err, FactorialInput};
use super::grid::print_grid;
use super::{print_json, CliError, CmdResult, Format};
use crate::stats::audit::{self, Finding, Published, Statistic};
use crate::stats::range::{self, RangeAnalysis, RangeOptions};
use crate::table::{read_table, CsvOptions};
use clap::Args;
use std::path::{Path, PathBuf};

/// `audit` arguments.
#[derive(Debug, Clone, Args)]
pub struct AuditArgs {
    /// The data file, its response and factor columns, and the design's levels.
    #[command(flatten)]
    pub input: FactorialInput,
    /// The published figures (factor,level,statistic,value).
    #[arg(long)]
    pub published: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Reads a published-figures file.
pub(super) fn read_published(path: &Path) -> Result<Vec<Published>, CliError> {
    let t = read_table(path, CsvOptions { all_text: true }).map_err(CliError::input)?;
    let factor = t.text("factor").map_err(CliError::input)?;
    let level = t.text("level").map_err(CliError::input)?;
    let stat = t.text("statistic").map_err(CliError::input)?;
    // `value`, or `printed_value` as the shipped transcriptions of printed tables name it.
    let value_col = if !t.has_column("value") && t.has_column("printed_value") {
        "printed_value"
    } else {
        "value"
    };
    let value = t.text(value_col).map_err(CliError::input)?;
    let mut out = Vec::with_capacity(t.height());
    for row in 0..t.height() {
        let line = t.line(row);
        let need = |v: &Option<String>, col: &str| {
            v.clone().ok_or_else(|| {
                CliError::input(format!(
                    "{}: line {line}: column '{col}' is empty (a value is required)",
                    path.display()
                ))
            })
        };
        let s = need(&stat[row], "statistic")?;
        let statistic = Statistic::parse(&s).ok_or_else(|| {
            CliError::input(format!(
                "{}: line {line}: column 'statistic': '{s}' is not one of sum, mean, range, range_sums",
                path.display()
            ))
        })?;
        let text = need(&value[row], value_col)?;
        if text.trim().parse::<f64>().is_err() {
            return Err(CliError::input(format!(
                "{}: line {line}: column '{value_col}': '{text}' is not a number",
                path.display()
            )));
        }
        out.push(Published {
            factor: need(&factor[row], "factor")?,
            level: level[row].clone(),
            statistic,
            text,
            source: format!("{}:{line}", path.display()),
        });
    }
    Ok(out)
}

/// Audits and prints; returns the findings.
pub(super) fn audit_and_print(
    analysis: &RangeAnalysis,
    published_path: &Path,
    format: Format,
    print: bool,
) -> Result<Vec<Finding>, CliError> {
    let published = read_published(published_path)?;
    let findings = audit::audit(analysis, &published)
        .map_err(|e| CliError::input(format!("{}: {e}", published_path.display())))?;
    if print && format != Format::Json {
        let rows: Vec<Vec<String>> = findings
            .iter()
            .filter(|f| !f.follows)
            .map(|f| {
                vec![
                    f.source.clone(),
                    f.factor.clone(),
                    f.level.clone().unwrap_or_default(),
                    format!("{:?}", f.statistic).to_lowercase(),
                    f.published.clone(),
                    fmt_num(f.computed),
                    f.note.clone().unwrap_or_default(),
                ]
            })
            .collect();
        let bad = rows.len();
        if format == Format::Table {
            println!(
                "{} of {} published figures do not follow from the data",
                bad,
                findings.len()
            );
        }
        if bad > 0 {
            print_grid(
                format,
                &[
                    "where",
                    "factor",
                    "level",
                    "statistic",
                    "published",
                    "computed",
                    "note",
                ],
                &rows,
            );
        }
    }
    Ok(findings)
}

/// Runs `audit`.
pub fn run(args: AuditArgs) -> CmdResult {
    let (_, data) = args.input.read()?;
    let analysis = range::analyse_in_frame(
        &data.factors,
        &data.y,
        &data.offset,
        RangeOptions::default(),
    )
    .map_err(|e| stats_err(&args.input.data, e))?;
    let findings = audit_and_print(&analysis, &args.published, args.format, true)?;
    if args.format == Format::Json {
        print_json(&serde_json::json!({
            "findings": findings,
            "not_following": findings.iter().filter(|f| !f.follows).count(),
        }))?;
    }
    let bad = findings.iter().filter(|f| !f.follows).count();
    if bad > 0 {
        return Err(CliError::check_failed(format!(
            "{bad} published figure(s) in {} do not follow from {}",
            args.published.display(),
            args.input.data.display()
        )));
    }
    Ok(())
}
