//! `ricochet range`: range (K/R) analysis of a response over factor columns, optionally of the
//! runs' signal-to-noise ratios, optionally checking published figures.
//!
//! ```text
//! ricochet range DATA.csv --response COL[,COL...] --factors A,B,C [--smaller-is-better]
//!     [--sn larger-the-better|smaller-the-better|nominal-i|nominal-ii] [--levels A=a1,a2] [--published FILE]
//!     [--format table|json|csv|markdown]
//! ```
//! JSON: `{"response", "goal", "n", "grand_mean", "factors": [{"factor", "levels", "counts",
//! "sums", "means", "range_means", "range_sums", "rank", "best_level"}], "sn": {...}?,
//! "audit": [...]?}`. A run is one distinct level combination; its replicates (rows with the same
//! levels, or several response columns) feed the S/N ratio. CSV holds numbers at full precision
//! (shortest round-trip form); with `--sn` the S/N table follows the response's after a blank
//! line, with its own header. `--published` lists printed figures
//! that do not follow (see `ricochet audit`) and exits 3 when there are any.

use super::anova::{fmt_cell, fmt_num, stats_err, FactorialInput};
use super::audit::audit_and_print;
use super::grid::print_grid;
use super::{print_json, CliError, CmdResult, Format};
use crate::stats::range::{self, Goal, RangeAnalysis, RangeOptions};
use crate::stats::sn::{self, SnKind};
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

/// `range` arguments.
#[derive(Debug, Clone, Args)]
pub struct RangeArgs {
    /// The data file, its response and factor columns, and the design's levels.
    #[command(flatten)]
    pub input: FactorialInput,
    /// Smaller response is better (best level = smallest mean).
    #[arg(long)]
    pub smaller_is_better: bool,
    /// Also analyse the runs' signal-to-noise ratios.
    #[arg(long, value_enum)]
    pub sn: Option<SnKind>,
    /// Published figures to check (factor,level,statistic,value).
    #[arg(long)]
    pub published: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

fn print_analysis(title: &str, r: &RangeAnalysis, format: Format) {
    if format == Format::Table {
        println!(
            "{title} ({} observations, grand mean {})",
            r.n,
            fmt_num(r.grand_mean)
        );
    }
    let least_squares = r
        .factors
        .iter()
        .any(|f| f.basis == range::MeansBasis::LeastSquares);
    if format == Format::Table && least_squares {
        println!("means: {}", range::MeansBasis::LeastSquares.describe());
    }
    let mut rows = Vec::new();
    for f in &r.factors {
        for (i, l) in f.levels.iter().enumerate() {
            let mut row = vec![
                f.factor.clone(),
                l.clone(),
                f.counts[i].to_string(),
                fmt_cell(format, f.sums[i]),
                fmt_cell(format, f.means[i]),
            ];
            if least_squares {
                row.push(fmt_cell(format, f.raw_means[i]));
            }
            row.extend([
                if i == 0 {
                    fmt_cell(format, f.range_means)
                } else {
                    String::new()
                },
                if i == 0 {
                    fmt_cell(format, f.range_sums)
                } else {
                    String::new()
                },
                if i == 0 {
                    f.rank.to_string()
                } else {
                    String::new()
                },
                if *l == f.best_level {
                    "best".into()
                } else {
                    String::new()
                },
            ]);
            rows.push(row);
        }
    }
    let mut header = vec!["factor", "level", "n", "sum", "mean"];
    if least_squares {
        header.push("raw_mean");
    }
    header.extend(["range_means", "range_sums", "rank", "best"]);
    print_grid(format, &header, &rows);
}

/// The range analysis with the least-squares means of the main-effects model beside the raw
/// ones (and in their place when the factors are not orthogonal in the data), as a study's range
/// table has them, so `range` and `anova` agree on unbalanced data.
fn with_marginal_means(
    args: &RangeArgs,
    data: &crate::stats::factorial::Factorial,
    mut analysis: RangeAnalysis,
) -> Result<RangeAnalysis, CliError> {
    let orthogonal = range::factors_orthogonal(&data.factors);
    let fit = match crate::stats::anova::analyse(&data.factors, &data.y, &Default::default()) {
        Ok(t) => t,
        // Orthogonal data need no model: the raw means are the least-squares means.
        Err(_) if orthogonal => return Ok(analysis),
        Err(e) => return Err(stats_err(&args.input.data, e)),
    };
    range::use_marginal_means(&mut analysis, &data.factors, &fit.model, 0.95, &|v| {
        data.offset.restore(v)
    })
    .map_err(|e| stats_err(&args.input.data, e))?;
    Ok(analysis)
}

/// Runs `range`.
pub fn run(args: RangeArgs) -> CmdResult {
    let (_, data) = args.input.read()?;
    let goal = if args.smaller_is_better {
        Goal::Smaller
    } else {
        Goal::Larger
    };
    let raw = range::analyse_in_frame(&data.factors, &data.y, &data.offset, RangeOptions { goal })
        .map_err(|e| stats_err(&args.input.data, e))?;
    let analysis = with_marginal_means(&args, &data, raw.clone())?;
    let sn_part = match args.sn {
        None => None,
        Some(kind) => {
            let mut runs = sn::group_runs(&data.factors, &data.y);
            let ratios = sn::ratios_in_frame(kind, &runs, &data.offset)
                .map_err(|e| stats_err(&args.input.data, e))?;
            for r in &mut runs.replicates {
                r.iter_mut().for_each(|v| *v = data.offset.restore(*v));
            }
            let r = range::analyse(&runs.factors, &ratios, RangeOptions { goal: Goal::Larger })
                .map_err(|e| stats_err(&args.input.data, e))?;
            Some((kind, runs, ratios, r))
        }
    };
    let findings = match &args.published {
        // Published figures are raw level sums and means (the classical K/R table).
        Some(p) => Some(audit_and_print(&raw, p, args.format, false)?),
        None => None,
    };
    if args.format == Format::Json {
        let mut v = json!({
            "response": args.input.response.join(","),
            "goal": analysis.goal,
            "n": analysis.n,
            "grand_mean": analysis.grand_mean,
            "factors": analysis.factors,
        });
        if let Some((kind, runs, ratios, r)) = &sn_part {
            let run_rows: Vec<_> = runs
                .levels
                .iter()
                .zip(&runs.replicates)
                .zip(ratios)
                .map(|((l, rep), s)| json!({"levels": l, "replicates": rep, "sn_db": s}))
                .collect();
            v["sn"] = json!({"kind": kind, "runs": run_rows, "factors": r.factors});
        }
        if let Some(f) = &findings {
            v["audit"] = json!(f);
        }
        if !data.notes.is_empty() {
            v["notes"] = json!(data.notes);
        }
        print_json(&v)?;
    } else {
        print_analysis(
            &format!("Range analysis of {}", args.input.response.join(",")),
            &analysis,
            args.format,
        );
        if args.format == Format::Table {
            for n in &data.notes {
                println!("note: {n}");
            }
        }
        if let Some((kind, runs, ratios, r)) = &sn_part {
            if args.format == Format::Table {
                println!();
                for (i, (l, s)) in runs.levels.iter().zip(ratios).enumerate() {
                    println!(
                        "run {:3} [{}] n={} S/N = {} dB",
                        i + 1,
                        l.join(", "),
                        runs.replicates[i].len(),
                        fmt_num(*s)
                    );
                }
            }
            if args.format != Format::Table {
                // A blank line ends the first table, so that the S/N table is a section of its own.
                println!();
            }
            print_analysis(
                &format!("Range analysis of the {} (dB)", kind.name()),
                r,
                args.format,
            );
        }
        if let (Some(f), Some(p)) = (&findings, &args.published) {
            println!();
            audit_and_print(&analysis, p, args.format, true)?;
            let _ = f;
        }
    }
    if let Some(f) = &findings {
        let bad = f.iter().filter(|x| !x.follows).count();
        if bad > 0 {
            return Err(CliError::check_failed(format!(
                "{bad} published figure(s) do not follow from the data"
            )));
        }
    }
    Ok(())
}
