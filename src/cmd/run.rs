//! `ricochet run`: the whole pipeline on one study file, from design to report folder.
//!
//! ```text
//! ricochet run [STUDY.toml] [--out DIR] [--jobs N] [--quiet] [--format table|json]
//! ```
//! With no study it runs the embedded default (`xue2016-l9`, Tables 5 and 6 of the paper through
//! the model) and writes `reports/xue2016-l9/`. The report folder holds `report.html`,
//! `report.md`, `results.json`, the tables as CSV and the figures as SVG; it is written whole or
//! not at all. A progress bar is drawn on stderr when it is a terminal; `--quiet` prints nothing
//! on success. The run prints its own timing.

use super::{print_json, CliError, CmdResult};
use crate::report::{self, ReportError};
use crate::study::{self, Study, StudyError};
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `run` arguments.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// The study file (TOML); the embedded default `xue2016-l9` when omitted.
    pub study: Option<PathBuf>,
    /// Report folder (default: the study's `[outputs] dir`, else `reports/NAME`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads for the model runs (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Print nothing on success and draw no progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// What to print: a short summary (table) or JSON.
    #[arg(long, value_enum, default_value_t = SummaryFormat::Table)]
    pub format: SummaryFormat,
}

/// What `run` and `report` print when they are done (the report itself is in the folder, in
/// every format; CSV and Markdown summaries would only repeat it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Default)]
pub enum SummaryFormat {
    /// A short human-readable summary (the default).
    #[default]
    Table,
    /// JSON for programs: the folder, the files, the ranking and the warnings.
    Json,
}

/// Maps a study error to its exit code: the user's input (2) or an internal failure (1).
pub(crate) fn study_error(e: StudyError) -> CliError {
    CliError::from_classified(e)
}

/// Maps a report error by its type: a refused folder or an unreadable results.json is the
/// user's input, the rest internal.
pub(crate) fn report_error(e: ReportError) -> CliError {
    CliError::from_classified(e)
}

/// Prints what was written, and how long it took.
pub(crate) fn summary(
    dir: &Path,
    rep: &report::Report,
    files: &[String],
    timings: &[(&str, f64)],
    format: SummaryFormat,
) -> CmdResult {
    let total: f64 = timings.iter().map(|t| t.1).sum();
    if format == SummaryFormat::Json {
        return print_json(&serde_json::json!({
            "study": rep.run.study,
            "report_dir": dir.display().to_string(),
            "files": files,
            "headline": rep.headline,
            "ranking": rep.ranking,
            "warnings": rep.warnings,
            "elapsed_s": total,
            "timings_s": timings.iter().map(|(k, v)| (k.to_string(), *v)).collect::<std::collections::BTreeMap<_, _>>(),
        }));
    }
    println!(
        "study:    {} ({} runs of {}, response {})",
        rep.run.study,
        rep.design.rows.len(),
        rep.design.array,
        rep.response.name
    );
    println!("answer:   {}", rep.headline);
    if !rep.warnings.is_empty() {
        println!("warnings: {} (see the report)", rep.warnings.len());
    }
    println!(
        "report:   {}/report.html ({} files)",
        dir.display(),
        files.len()
    );
    println!(
        "time:     {:.3} s ({})",
        total,
        timings
            .iter()
            .map(|(k, v)| format!("{k} {v:.3} s"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// Runs `ricochet run`.
pub fn run(args: RunArgs) -> CmdResult {
    let start = Instant::now();
    if let Some(j) = args.jobs.filter(|j| !(1..=study::MAX_JOBS).contains(j)) {
        return Err(CliError::input(format!(
            "--jobs {j}: expected 1 to {}",
            study::MAX_JOBS
        )));
    }
    let study = match &args.study {
        Some(p) if super::stdin::is_stdin(p) => Study::from_stdin(p).map_err(study_error)?,
        Some(p) => Study::load(p).map_err(study_error)?,
        None => Study::embedded_default(),
    };
    let dir = study.report_dir(args.out.as_deref()).map_err(study_error)?;
    if let Some(p) = &args.study {
        crate::io::refuse_to_overwrite(&dir, &[p.as_path()])?;
    }
    let inputs = study.input_files();
    report::check_output_folder(&dir, &inputs).map_err(report_error)?;
    let rep = study::run(
        &study,
        &study::RunOptions {
            jobs: args.jobs,
            quiet: args.quiet,
        },
    )
    .map_err(study_error)?;
    let analysed = start.elapsed().as_secs_f64();
    let files = report::write_report_with(&dir, &rep, None, &inputs).map_err(report_error)?;
    let written = start.elapsed().as_secs_f64() - analysed;
    if args.quiet {
        return Ok(());
    }
    summary(
        &dir,
        &rep,
        &files,
        &[("study", analysed), ("report", written)],
        args.format,
    )
}
