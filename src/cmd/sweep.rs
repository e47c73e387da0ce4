//! `ricochet sweep`: Monte Carlo ricochet-probability sweeps.
//!
//! ```text
//! ricochet sweep run SPEC.toml [--shard I/N] --out DIR [--samples N] [--quiet]
//! ricochet sweep merge DIR [--out RESULT.parquet] [--format parquet|csv]
//! ricochet sweep report RESULT.parquet --out DIR
//! ricochet sweep slurm SPEC.toml --tasks N --out DIR [--samples N] [--cpus-per-task C]
//!     [--time HH:MM:SS] [--partition P] [--binary PATH]
//! ```
//! Parses, calls `crate::sweep` and prints; the spec format is in designs/sweeps/README.md.

use super::{CliError, CmdResult};
use crate::format::csv_row;
use crate::progress::Progress;
use crate::sweep::{self, merge, report, runner, slurm, Shard, SweepError};
use clap::{Args, Subcommand, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};

/// `sweep` arguments.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SweepCommand,
}

/// The sweep subcommands.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Run a sweep (or one shard of it) into a folder of Parquet parts.
    Run(RunArgs),
    /// Merge the parts into per-cell P(ricochet) with Wilson intervals.
    Merge(MergeArgs),
    /// Draw the probability map and an HTML page from a merged result.
    Report(ReportArgs),
    /// Write Slurm job-array scripts: one task per shard, then the merge.
    Slurm(SlurmArgs),
}

/// `sweep run` arguments.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The sweep spec (TOML).
    pub spec: PathBuf,
    /// Run shard I of N (1-based, e.g. 2/3); default the whole sweep on all cores.
    #[arg(long)]
    pub shard: Option<String>,
    /// Folder of the parts.
    #[arg(long)]
    pub out: PathBuf,
    /// Samples per cell instead of the spec's (changes the spec hash).
    #[arg(long)]
    pub samples: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Output format of `sweep merge`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum MergeFormat {
    /// A Parquet file at --out.
    #[default]
    Parquet,
    /// CSV on standard output (numbers in full, rows in cell and sample order).
    Csv,
}

/// `sweep merge` arguments.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Folder of the parts.
    pub dir: PathBuf,
    /// The merged result (Parquet).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// parquet (to --out) or csv (to standard output; --out also writes the Parquet file).
    #[arg(long, value_enum, default_value_t = MergeFormat::Parquet)]
    pub format: MergeFormat,
}

/// `sweep report` arguments.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A merged result from `sweep merge`.
    pub result: PathBuf,
    /// Folder for probability_map.svg, cells.csv and report.html.
    #[arg(long)]
    pub out: PathBuf,
}

/// `sweep slurm` arguments.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// The sweep spec (TOML).
    pub spec: PathBuf,
    /// Array tasks, one shard each.
    #[arg(long)]
    pub tasks: u64,
    /// Folder for the scripts, parts/, logs/ and result.parquet.
    #[arg(long)]
    pub out: PathBuf,
    /// Samples per cell instead of the spec's, passed to every task.
    #[arg(long)]
    pub samples: Option<u64>,
    /// CPUs per task (its rayon threads).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u32,
    /// Wall-time limit per task (sbatch --time).
    #[arg(long)]
    pub time: Option<String>,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// The ricochet binary the tasks run (default: this one).
    #[arg(long)]
    pub binary: Option<PathBuf>,
}

fn cli_err(e: SweepError) -> CliError {
    if e.is_input() {
        CliError::input(e)
    } else {
        CliError::internal(e)
    }
}

fn absolute(p: &Path) -> Result<PathBuf, CliError> {
    std::path::absolute(p).map_err(|e| CliError::input(format!("{}: {e}", p.display())))
}

/// Runs `sweep`.
pub fn run(args: SweepArgs) -> CmdResult {
    match args.command {
        SweepCommand::Run(a) => run_cmd(a),
        SweepCommand::Merge(a) => merge_cmd(a),
        SweepCommand::Report(a) => report_cmd(a),
        SweepCommand::Slurm(a) => slurm_cmd(a),
    }
}

fn run_cmd(a: RunArgs) -> CmdResult {
    let shard = match &a.shard {
        Some(s) => Shard::parse(s).map_err(cli_err)?,
        None => Shard::whole(),
    };
    let spec = sweep::spec::load(&a.spec, a.samples).map_err(cli_err)?;
    let (lo, hi) = shard.cells(spec.cells());
    let progress = Progress::with_eta((hi - lo) * spec.samples, "sweep", a.quiet);
    let result = runner::run(&spec, shard, &a.out, &|n| progress.inc_by(n));
    progress.finish();
    let r = result.map_err(cli_err)?;
    if r.skipped {
        println!(
            "shard {shard}: already written for spec {} ({}); skipped",
            &spec.hash()[..12],
            r.path.display()
        );
    } else {
        println!(
            "shard {shard}: cells {lo}-{hi} of {}, {} trajectories in {:.2} s ({:.0} per second), {}",
            spec.cells(),
            r.trajectories,
            r.seconds,
            r.trajectories as f64 / r.seconds.max(1e-9),
            r.path.display()
        );
    }
    Ok(())
}

fn merge_cmd(a: MergeArgs) -> CmdResult {
    if a.format == MergeFormat::Parquet && a.out.is_none() {
        return Err(CliError::input(
            "sweep merge: give --out RESULT.parquet, or --format csv for standard output",
        ));
    }
    let merged = merge::merge(&a.dir).map_err(cli_err)?;
    if let Some(out) = &a.out {
        merge::write_result(out, &merged).map_err(cli_err)?;
    }
    if a.format == MergeFormat::Csv {
        let mut out = std::io::stdout().lock();
        let mut text = csv_row(&merge::headers(&merged.frame));
        text.push('\n');
        let n = merged.frame.height();
        const CHUNK: usize = 20_000;
        let mut lo = 0;
        loop {
            for row in merge::text_rows(&merged.frame, lo, lo + CHUNK).map_err(cli_err)? {
                text.push_str(&csv_row(&row));
                text.push('\n');
            }
            out.write_all(text.as_bytes()).map_err(CliError::internal)?;
            text.clear();
            lo += CHUNK;
            if lo >= n {
                break;
            }
        }
    } else if let Some(out) = &a.out {
        println!(
            "merged {} parts of sweep {} ({} cells x {} samples) into {}",
            merged.parts.len(),
            merged.sweep.name,
            merged.sweep.cells(),
            merged.sweep.samples,
            out.display()
        );
    }
    Ok(())
}

fn report_cmd(a: ReportArgs) -> CmdResult {
    let files = report::write(&a.result, &a.out).map_err(cli_err)?;
    for f in files {
        println!("{}", a.out.join(f).display());
    }
    Ok(())
}

fn slurm_cmd(a: SlurmArgs) -> CmdResult {
    let spec = sweep::spec::load(&a.spec, a.samples).map_err(cli_err)?;
    let binary = match &a.binary {
        Some(b) => absolute(b)?,
        None => std::env::current_exe().map_err(CliError::internal)?,
    };
    let opt = slurm::SlurmOptions {
        binary,
        spec: absolute(&a.spec)?,
        out: absolute(&a.out)?,
        tasks: a.tasks,
        samples: a.samples,
        cpus_per_task: a.cpus_per_task,
        time: a.time.clone(),
        partition: a.partition.clone(),
    };
    let scripts = slurm::scripts(&spec, &opt).map_err(cli_err)?;
    slurm::write(&opt, &scripts).map_err(cli_err)?;
    for (name, _, _) in &scripts.files {
        println!("{}", opt.out.join(name).display());
    }
    if !scripts.skipped.is_empty() {
        println!(
            "shards already written for this spec, left out of the array: {}",
            scripts
                .skipped
                .iter()
                .map(|s| format!("{s}/{}", a.tasks))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if scripts.array.is_empty() {
        println!("every shard is written: submit.sh submits the merge only");
    } else {
        println!(
            "array {}: submit with {}",
            scripts.array,
            opt.out.join("submit.sh").display()
        );
    }
    Ok(())
}
