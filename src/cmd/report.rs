//! `ricochet report`: redraws a report folder from its `results.json`, without rerunning the
//! study (after an upgrade of the report's look, or to write a copy elsewhere).
//!
//! ```text
//! ricochet report DIR [--out OTHER_DIR] [--quiet] [--format table|json]
//! ```
//! DIR may be `.` (from inside the report folder). Only the files the report wrote (its
//! `results.json` manifest) are replaced; everything else in the folder stays.

use super::run::{report_error, summary, SummaryFormat};
use super::CmdResult;
use crate::report;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

/// `report` arguments.
#[derive(Debug, Clone, Args)]
pub struct ReportArgs {
    /// A report folder written by `ricochet run` (it holds results.json).
    pub dir: PathBuf,
    /// Write the regenerated report here instead of replacing DIR.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    pub quiet: bool,
    /// What to print: a short summary (table) or JSON.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Table)]
    pub format: SummaryFormat,
}

/// Runs `ricochet report`.
pub fn run(args: ReportArgs) -> CmdResult {
    let start = Instant::now();
    let (rep, dir, files) = report::redraw(&args.dir, args.out.as_deref()).map_err(report_error)?;
    if args.quiet {
        return Ok(());
    }
    summary(
        &dir,
        &rep,
        &files,
        &[("report", start.elapsed().as_secs_f64())],
        args.format,
    )
}
