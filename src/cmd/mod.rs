//! The command-line layer: one file per subcommand, each parsing its arguments, calling the
//! library and printing. No analysis lives here.
//!
//! Exit codes: 0 success; 1 internal failure; 2 bad input (a file, flag or value the user gave);
//! 3 a check that ran and failed (for example `oa verify` on a file that is not an orthogonal array).

pub mod anova;
pub mod audit;
pub mod critical_angle;
pub mod critical_angle_data;
pub mod design;
pub mod grid;
pub mod model;
pub mod oa;
pub mod plan;
pub mod range;
pub mod regress;
pub mod report;
pub mod run;
pub mod selftest;
pub mod simulate;
pub mod stdin;
pub mod summary;
pub mod sweep;
pub mod velocity;

use clap::{Parser, Subcommand, ValueEnum};
use std::fmt;

/// Exit code for success.
pub const EXIT_OK: i32 = 0;
/// Exit code for an internal failure.
pub const EXIT_INTERNAL: i32 = 1;
/// Exit code for bad input.
pub const EXIT_INPUT: i32 = 2;
/// Exit code for a check that ran and did not pass.
pub const EXIT_CHECK_FAILED: i32 = 3;

/// An error on its way to the terminal: one line of text and the exit code it maps to.
#[derive(Debug)]
pub struct CliError {
    /// Process exit code (see the module header).
    pub code: i32,
    /// One line, naming the file, line and field where known.
    pub message: String,
}

impl CliError {
    /// Bad input: exit code 2.
    pub fn input(message: impl fmt::Display) -> Self {
        Self {
            code: EXIT_INPUT,
            message: message.to_string(),
        }
    }
    /// Internal failure: exit code 1.
    pub fn internal(message: impl fmt::Display) -> Self {
        Self {
            code: EXIT_INTERNAL,
            message: message.to_string(),
        }
    }
    /// An error of the library, with the exit code of its kind ([`crate::error::Classify`]):
    /// input 2, internal 1.
    pub fn from_classified<E: crate::error::Classify + fmt::Display>(e: E) -> Self {
        match e.kind() {
            crate::error::ErrorKind::Input => CliError::input(e),
            crate::error::ErrorKind::Internal => CliError::internal(e),
        }
    }
    /// A check that failed: exit code 3.
    pub fn check_failed(message: impl fmt::Display) -> Self {
        Self {
            code: EXIT_CHECK_FAILED,
            message: message.to_string(),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<crate::io::IoError> for CliError {
    fn from(e: crate::io::IoError) -> Self {
        CliError::from_classified(e)
    }
}

/// Result type of every subcommand.
pub type CmdResult = Result<(), CliError>;

/// Output format shared by the subcommands that print tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Default)]
pub enum Format {
    /// A human-readable table (the default).
    #[default]
    Table,
    /// JSON for programs.
    Json,
    /// CSV.
    Csv,
    /// A Markdown table.
    Markdown,
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(value: &T) -> CmdResult {
    let text = serde_json::to_string_pretty(value).map_err(CliError::internal)?;
    println!("{text}");
    Ok(())
}

/// `ricochet`: plan and analyse firing tests of projectiles against concrete.
#[derive(Debug, Parser)]
#[command(name = "ricochet", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Every subcommand, one file each under `src/cmd/`.
#[derive(Debug, Subcommand)]
pub enum Command {
    // Subcommands are added here, one variant per file in src/cmd/.
    /// Simulate one shot through the penetration model.
    Simulate(simulate::SimulateArgs),
    /// Critical ricochet obliquity (from the model, or from measured shots with --data).
    CriticalAngle(critical_angle::CriticalAngleArgs),
    /// Calibrate the penetration model or compute the full critical-angle map.
    Model(model::ModelCmdArgs),
    /// Orthogonal arrays: list, show, construct, verify, interaction tables.
    Oa(oa::OaArgs),
    /// Plan firing tests: next shot of a sequential test, method comparison, run sheets.
    Plan(plan::PlanArgs),
    /// Checked velocities (with uncertainties) of every shot in a foil-screen timer log.
    Velocity(velocity::VelocityArgs),
    /// Per-condition velocity summaries of a timer log and the charge-to-velocity regression.
    Summary(summary::SummaryArgs),
    /// Choose an array for factors and write a randomised run sheet.
    Design(design::DesignArgs),
    /// Analysis of variance with pooling, F, p, percent contribution (Lenth when saturated).
    Anova(anova::AnovaArgs),
    /// Range (K/R) analysis of level sums and means, with S/N ratios and published-figure checks.
    Range(range::RangeArgs),
    /// Polynomial or multiple regression with CI, PI and inverse prediction.
    Regress(regress::RegressArgs),
    /// Check published sums, means and ranges against the raw data.
    Audit(audit::AuditArgs),
    /// Self-tests of this build (NIST StRD accuracy).
    Selftest(selftest::SelftestArgs),
    /// Run a study (factors, array, responses, analysis) end to end into a report folder.
    Run(run::RunArgs),
    /// Redraw a report folder from its results.json without rerunning the study.
    Report(report::ReportArgs),
    /// Monte Carlo ricochet-probability sweeps: run (sharded), merge, report, Slurm scripts.
    Sweep(sweep::SweepArgs),
}

/// Parses the command line, runs the subcommand and returns the process exit code.
pub fn main() -> i32 {
    let (args, spool) =
        match stdin::spool_args(std::env::args_os().collect(), &mut std::io::stdin()) {
            Ok(parsed) => parsed,
            Err(e) => {
                eprintln!("error: {}", e.message);
                return e.code;
            }
        };
    let cli = Cli::parse_from(args);
    let result: CmdResult = match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::CriticalAngle(args) => critical_angle::run(args),
        Command::Model(args) => model::run(args),
        Command::Oa(args) => oa::run(args),
        Command::Plan(args) => plan::run(args),
        Command::Velocity(args) => velocity::run(args),
        Command::Summary(args) => summary::run(args),
        Command::Design(args) => design::run(args),
        Command::Anova(args) => anova::run(args),
        Command::Range(args) => range::run(args),
        Command::Regress(args) => regress::run(args),
        Command::Audit(args) => audit::run(args),
        Command::Selftest(args) => selftest::run(args),
        Command::Run(args) => run::run(args),
        Command::Report(args) => report::run(args),
        Command::Sweep(args) => sweep::run(args),
    };
    match result {
        Ok(()) => EXIT_OK,
        Err(e) => {
            let message = match &spool {
                Some(spool) => spool.rename_in(&e.message),
                None => e.message,
            };
            eprintln!("error: {message}");
            e.code
        }
    }
}
