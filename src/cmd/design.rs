//! `ricochet design`: choose an orthogonal array for factors and write the run sheet.
//!
//! ```text
//! ricochet design plan --factor nose=flat,hemispherical,ogive,conical \
//!     --factor velocity_m_s=800,900,1000 [--interaction nose:velocity_m_s] \
//!     [--array NAME|full|auto] [--replicates R] [--blocks B] [--seed S] \
//!     --out runs.csv|runs.json [--format table|json]
//! ```
//! The other design kinds (fractional, ccd, bbd, optimal, dsd, power) live in `design/kinds.rs`.
//!
//! Prints the array, why it was chosen, the columns used (factors, interactions, error) and the
//! runners-up, and writes the sheet. JSON adds `chosen: {name, runs}`,
//! `candidates: [{name, runs, balanced, d_efficiency, kind, effects_clear}]`, the cheaper
//! designs the rule passed over (`excluded_cheaper`, same shape) and `d_efficiency_basis`.

mod kinds;

use super::{print_json, CliError, CmdResult, Format};
use crate::design::assign::{plan_with, ArrayChoice, Factor, D_EFFICIENCY_BASIS};
use crate::design::runsheet::{Options, RunSheet};
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Arguments of `ricochet design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: DesignCommand,
}

/// The `design` subcommands.
#[derive(Debug, Subcommand)]
pub enum DesignCommand {
    /// Pick the smallest array that fits, assign columns and write a randomised run sheet.
    Plan(PlanArgs),
    /// A minimum-aberration two-level fraction 2^(k-p): generators, aliases, blocks, fold-over.
    Fractional(kinds::FractionalArgs),
    /// A central composite design (coded levels).
    Ccd(kinds::CcdArgs),
    /// A Box-Behnken design (coded levels).
    Bbd(kinds::BbdArgs),
    /// A D- or I-optimal exact design from a candidate set, with exclusions.
    Optimal(kinds::OptimalArgs),
    /// A definitive screening design (Jones & Nachtsheim 2011).
    Dsd(kinds::DsdArgs),
    /// Power to detect a difference between level means at a given scatter.
    Power(kinds::PowerArgs),
    /// Properties of any design CSV: GWLP, resolution, D-efficiency, correlation map, power.
    Properties(kinds::PropertiesArgs),
}

/// Arguments of `design plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// A factor and its levels: NAME=a,b,c (repeat for each factor).
    #[arg(long = "factor", required = true)]
    pub factors: Vec<String>,
    /// A two-factor interaction to estimate: A:B (repeatable).
    #[arg(long = "interaction")]
    pub interactions: Vec<String>,
    /// The array: a name (L18, "OA(8, 2^4 4^1, 2)", ...), `full` for the full factorial, or
    /// `auto` for the fewest runs balanced for every factor.
    #[arg(long, default_value = "auto")]
    pub array: String,
    /// Copies of the array.
    #[arg(long, default_value_t = 1)]
    pub replicates: usize,
    /// Number of blocks (1 for none; see the run-sheet rules in the library docs).
    #[arg(long, default_value_t = 1)]
    pub blocks: usize,
    /// Seed of the random run order.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output run sheet: .json for JSON, anything else CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// Format of the summary printed on stdout.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `ricochet design`.
pub fn run(args: DesignArgs) -> CmdResult {
    match args.command {
        DesignCommand::Plan(p) => plan_cmd(p),
        DesignCommand::Fractional(a) => kinds::fractional_cmd(a),
        DesignCommand::Ccd(a) => kinds::ccd_cmd(a),
        DesignCommand::Bbd(a) => kinds::bbd_cmd(a),
        DesignCommand::Optimal(a) => kinds::optimal_cmd(a),
        DesignCommand::Dsd(a) => kinds::dsd_cmd(a),
        DesignCommand::Power(a) => kinds::power_cmd(a),
        DesignCommand::Properties(a) => kinds::properties_cmd(a),
    }
}

fn plan_cmd(p: PlanArgs) -> CmdResult {
    let factors: Vec<Factor> = p
        .factors
        .iter()
        .map(|s| Factor::parse(s))
        .collect::<Result<_, _>>()
        .map_err(CliError::input)?;
    let mut pairs = Vec::new();
    for i in &p.interactions {
        let (a, b) = i
            .split_once(':')
            .ok_or_else(|| CliError::input(format!("--interaction '{i}': expected A:B")))?;
        pairs.push((a.trim().to_string(), b.trim().to_string()));
    }
    let choice =
        plan_with(&factors, &pairs, &ArrayChoice::parse(&p.array)).map_err(CliError::input)?;
    let assignment = &choice.assignment;
    let opt = Options {
        replicates: p.replicates,
        blocks: p.blocks,
        seed: p.seed,
    };
    let sheet = RunSheet::build(assignment, &opt).map_err(CliError::input)?;
    let json_out = p
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let bytes = if json_out {
        sheet.to_json().map_err(CliError::internal)?
    } else {
        sheet.to_csv()
    };
    crate::io::write_atomic(&p.out, bytes.as_bytes())?;

    let a = &assignment.array;
    let name_of = |f: usize| assignment.factors[f].name.clone();
    let cols1 = |v: &[usize]| v.iter().map(|c| c + 1).collect::<Vec<_>>();
    match p.format {
        Format::Json => {
            let factors: Vec<serde_json::Value> = (0..factors.len())
                .map(|f| {
                    serde_json::json!({
                        "name": name_of(f),
                        "levels": assignment.factors[f].level_count(),
                        "column": assignment.columns[f] + 1,
                        "dummy_levels": assignment.uses_dummy_levels(f),
                    })
                })
                .collect();
            let inter: Vec<serde_json::Value> = assignment
                .interactions
                .iter()
                .map(|(x, y, c)| serde_json::json!({"factors": [name_of(*x), name_of(*y)], "columns": cols1(c)}))
                .collect();
            print_json(&serde_json::json!({
                "array": a.name(),
                "runs": a.runs(),
                "chosen": {"name": a.name(), "runs": a.runs()},
                "reason": choice.reason,
                "candidates": choice.candidates,
                "excluded_cheaper": choice.excluded_cheaper,
                "d_efficiency_basis": D_EFFICIENCY_BASIS,
                "factors": factors,
                "interactions": inter,
                "error_columns": cols1(&assignment.error_columns),
                "replicates": p.replicates,
                "blocks": p.blocks,
                "seed": p.seed,
                "sheet_runs": sheet.rows.len(),
                "out": p.out.display().to_string(),
            }))
        }
        _ => {
            println!(
                "array: {} ({} runs, {})",
                a.name(),
                a.runs(),
                a.level_spec()
            );
            println!("  why: {}", choice.reason);
            for f in 0..factors.len() {
                let dummy = if assignment.uses_dummy_levels(f) {
                    format!(
                        " (dummy levels: {}-level column)",
                        a.levels()[assignment.columns[f]]
                    )
                } else {
                    String::new()
                };
                println!(
                    "  {:<20} column {}{dummy}",
                    name_of(f),
                    assignment.columns[f] + 1
                );
            }
            for (x, y, c) in &assignment.interactions {
                let name = format!("{}:{}", name_of(*x), name_of(*y));
                if c.is_empty() {
                    // A full factorial or a fraction: the effect is a contrast of the runs, not
                    // a column of an array.
                    println!("  {name:<20} estimated from the runs (no column of its own)");
                } else {
                    println!("  {name:<20} columns {:?}", cols1(c));
                }
            }
            if assignment.error_columns.is_empty() {
                println!("  error columns        none (error from replicates only)");
            } else {
                println!(
                    "  error columns        {:?}",
                    cols1(&assignment.error_columns)
                );
            }
            println!("designs that fit (runs, balanced, effects clear, D-efficiency):");
            for c in &choice.candidates {
                println!(
                    "  {:<28} {:>5}  {:<5}  {:<5}  {:.4}",
                    c.name, c.runs, c.balanced, c.effects_clear, c.d_efficiency
                );
            }
            println!("  (D-efficiency: {D_EFFICIENCY_BASIS})");
            println!(
                "wrote {} runs ({} replicates, {} blocks, seed {}) to {}",
                sheet.rows.len(),
                p.replicates,
                p.blocks,
                p.seed,
                p.out.display()
            );
            Ok(())
        }
    }
}
