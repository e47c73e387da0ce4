//! `ricochet oa`: list, show, construct and verify orthogonal arrays.
//!
//! ```text
//! ricochet oa list [--format table|json|csv|markdown]
//! ricochet oa show NAME [--format ...]                 (L18, l18, "L18(2^1 3^7)", ...)
//! ricochet oa construct --family FAMILY [--levels Q] [--runs N] [--strength T] [--four-level M]
//!                       [--spec "2^3 3^13"] [--format ...]
//! ricochet oa verify FILE.csv [--levels 3,3,2] [--strength 2] [--format ...]
//! ricochet oa interactions NAME [--format ...]
//! ```
//! `verify` exits 3 when the file is not an orthogonal array of the claimed strength, 2 when the
//! file is malformed.

use super::{print_json, CliError, CmdResult, Format};
use crate::design::construct::*;
use crate::design::{catalogue, csv, interaction, properties, OrthogonalArray};
use clap::{Args, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Arguments of `ricochet oa`.
#[derive(Debug, Args)]
pub struct OaArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: OaCommand,
}

/// The `oa` subcommands.
#[derive(Debug, Subcommand)]
pub enum OaCommand {
    /// List the catalogue: name, runs, levels, strength.
    List {
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Print one catalogue array (levels 1-based).
    Show {
        /// Array name, for example L18 or "L36(2^3 3^13)".
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
    /// Build an array from a construction family.
    Construct(ConstructArgs),
    /// Check an array in a CSV file: strength, balance, GWLP, D-efficiency.
    Verify(VerifyArgs),
    /// Print the interaction table of a regular 2- or 3-level array.
    Interactions {
        /// Array name (catalogue).
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t)]
        format: Format,
    },
}

/// Construction families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Family {
    /// OA(q^n, (q^n-1)/(q-1), q, 2): --levels q --runs q^n.
    RaoHamming,
    /// OA(q^2, q+1, q, 2): --levels q.
    Bose,
    /// OA(q^t, q+1, q, t): --levels q --strength t.
    Bush,
    /// OA(N, N-1, 2, 2) from Sylvester / Paley / doubling: --runs N.
    Hadamard,
    /// Plackett-Burman cyclic generators (N = 8..24), else Hadamard: --runs N.
    PlackettBurman,
    /// OA(2q^2, 2q+1, q, 2) for odd q: --levels q.
    AddelmanKempthorne,
    /// 2- and 4-level by grouping 2-level columns: --runs 2^n [--four-level M].
    Replacement,
    /// L18, L36, L50, L54 from difference schemes: --runs N [--spec "2^3 3^13"].
    DifferenceScheme,
}

/// Arguments of `oa construct`.
#[derive(Debug, Args)]
pub struct ConstructArgs {
    /// Construction family.
    #[arg(long, value_enum)]
    pub family: Family,
    /// Number of levels q (a prime power).
    #[arg(long)]
    pub levels: Option<usize>,
    /// Number of runs N.
    #[arg(long)]
    pub runs: Option<usize>,
    /// Strength t (bush).
    #[arg(long)]
    pub strength: Option<usize>,
    /// Number of 4-level columns (replacement; default the most possible).
    #[arg(long)]
    pub four_level: Option<usize>,
    /// Level specification for the difference-scheme family (L36: "2^11 3^12" or "2^3 3^13").
    #[arg(long)]
    pub spec: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `oa verify`.
#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// CSV file: optional header, one run per line.
    pub file: PathBuf,
    /// Declared level count of each column (comma-separated; one value applies to all).
    #[arg(long, value_delimiter = ',')]
    pub levels: Option<Vec<u8>>,
    /// Claimed strength (default 2).
    #[arg(long, default_value_t = 2)]
    pub strength: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `ricochet oa`.
pub fn run(args: OaArgs) -> CmdResult {
    match args.command {
        OaCommand::List { format } => list(format),
        OaCommand::Show { name, format } => {
            let a = catalogue::lookup(&name).map_err(CliError::input)?;
            note_other_matches(&name, &a);
            print_array(&a, format)
        }
        OaCommand::Construct(c) => {
            let a = construct(&c)?;
            print_array(&a, c.format)
        }
        OaCommand::Verify(v) => verify(v),
        OaCommand::Interactions { name, format } => interactions(&name, format),
    }
}

fn list(format: Format) -> CmdResult {
    let entries = catalogue::list();
    match format {
        Format::Json => print_json(&entries),
        Format::Csv => {
            println!("name,runs,columns,levels,strength");
            for e in &entries {
                let lv: Vec<String> = e.levels.iter().map(|s| s.to_string()).collect();
                println!(
                    "\"{}\",{},{},\"{}\",{}",
                    e.name,
                    e.runs,
                    e.levels.len(),
                    lv.join(" "),
                    e.strength
                );
            }
            Ok(())
        }
        Format::Table | Format::Markdown => {
            let md = format == Format::Markdown;
            if md {
                println!("| name | runs | columns | strength |\n|---|---|---|---|");
            } else {
                println!(
                    "{:<16} {:>5} {:>8} {:>9}",
                    "name", "runs", "columns", "strength"
                );
            }
            for e in &entries {
                if md {
                    println!(
                        "| {} | {} | {} | {} |",
                        e.name,
                        e.runs,
                        e.levels.len(),
                        e.strength
                    );
                } else {
                    println!(
                        "{:<16} {:>5} {:>8} {:>9}",
                        e.name,
                        e.runs,
                        e.levels.len(),
                        e.strength
                    );
                }
            }
            Ok(())
        }
    }
}

fn need(v: Option<usize>, flag: &str, family: &str) -> Result<usize, CliError> {
    v.ok_or_else(|| CliError::input(format!("--family {family} needs {flag}")))
}

/// Builds the array the `construct` flags ask for.
fn construct(c: &ConstructArgs) -> Result<OrthogonalArray, CliError> {
    let built = match c.family {
        Family::RaoHamming => {
            let q = need(c.levels, "--levels Q", "rao-hamming")?;
            let n = need(c.runs, "--runs N (a power of Q)", "rao-hamming")?;
            RaoHamming::for_runs(q, n).and_then(|r| r.build())
        }
        Family::Bose => Bose {
            q: need(c.levels, "--levels Q", "bose")?,
        }
        .build(),
        Family::Bush => Bush {
            q: need(c.levels, "--levels Q", "bush")?,
            t: need(c.strength, "--strength T", "bush")?,
        }
        .build(),
        Family::Hadamard => Hadamard {
            runs: need(c.runs, "--runs N", "hadamard")?,
        }
        .build(),
        Family::PlackettBurman => PlackettBurman {
            runs: need(c.runs, "--runs N", "plackett-burman")?,
        }
        .build(),
        Family::AddelmanKempthorne => AddelmanKempthorne {
            q: need(c.levels, "--levels Q", "addelman-kempthorne")?,
        }
        .build(),
        Family::Replacement => {
            let runs = need(c.runs, "--runs N (a power of 2)", "replacement")?;
            if !runs.is_power_of_two() || runs < 4 {
                return Err(CliError::input(format!(
                    "--runs {runs}: expected a power of 2 from 4 to 128"
                )));
            }
            let n = runs.trailing_zeros() as usize;
            match c.four_level {
                Some(four) => FourLevelGrouping {
                    n,
                    four_level: four,
                }
                .build(),
                None => FourLevelGrouping::largest(n),
            }
        }
        Family::DifferenceScheme => {
            let runs = need(c.runs, "--runs N (18, 36, 50 or 54)", "difference-scheme")?;
            let spec = c.spec.as_deref().map(|s| s.replace(' ', ""));
            let spec = match (runs, spec.as_deref()) {
                (18, _) => MixedSpec::L18,
                (36, None) | (36, Some("2^113^12")) => MixedSpec::L36a,
                (36, Some("2^33^13")) => MixedSpec::L36b,
                (50, _) => MixedSpec::L50,
                (54, _) => MixedSpec::L54,
                _ => {
                    return Err(CliError::input(format!(
                        "--family difference-scheme: no array for --runs {runs} --spec {:?}; expected 18, 36 (\"2^11 3^12\" or \"2^3 3^13\"), 50 or 54",
                        c.spec.as_deref().unwrap_or("")
                    )))
                }
            };
            DifferenceScheme { spec }.build()
        }
    };
    built.map_err(|e| match e {
        crate::design::DesignError::Verification { .. } => CliError::internal(e),
        _ => CliError::input(e),
    })
}

/// Prints an array as a table, CSV, JSON or Markdown (levels 1-based).
pub fn print_array(a: &OrthogonalArray, format: Format) -> CmdResult {
    match format {
        Format::Csv => {
            print!("{}", a.to_csv());
            Ok(())
        }
        Format::Json => {
            let mut v = serde_json::to_value(a.to_json()).map_err(CliError::internal)?;
            v["strength"] = crate::design::gwlp::strength(a).into();
            print_json(&v)
        }
        Format::Markdown => {
            let k = a.columns();
            let head: Vec<String> = (1..=k).map(|c| format!("c{c}")).collect();
            println!("| run | {} |", head.join(" | "));
            println!("|---|{}", "---|".repeat(k));
            for r in 0..a.runs() {
                let row: Vec<String> = a.row(r).iter().map(|v| (v + 1).to_string()).collect();
                println!("| {} | {} |", r + 1, row.join(" | "));
            }
            Ok(())
        }
        Format::Table => {
            println!(
                "{}: {} runs, {} columns ({})",
                a.name(),
                a.runs(),
                a.columns(),
                a.level_spec()
            );
            let w = a.columns().to_string().len() + 1;
            let head: Vec<String> = (1..=a.columns())
                .map(|c| format!("{:>w$}", format!("c{c}")))
                .collect();
            println!("{:>4} {}", "run", head.join(" "));
            for r in 0..a.runs() {
                let row: Vec<String> = a.row(r).iter().map(|v| format!("{:>w$}", v + 1)).collect();
                println!("{:>4} {}", r + 1, row.join(" "));
            }
            Ok(())
        }
    }
}

fn verify(v: VerifyArgs) -> CmdResult {
    let file = v.file.display().to_string();
    let text = std::fs::read_to_string(&v.file)
        .map_err(|e| CliError::input(format!("{file}: cannot read: {e}")))?;
    let width = text
        .lines()
        .find(|l| !l.trim().is_empty())
        .map_or(0, |l| l.split(',').count());
    let declared = v.levels.as_ref().map(|l| {
        if l.len() == 1 {
            vec![l[0]; width]
        } else {
            l.clone()
        }
    });
    if let Some(d) = &declared {
        if let Some(&s) = d.iter().find(|&&s| s < 2) {
            return Err(CliError::input(format!(
                "--levels: {s} levels, expected at least 2 per column"
            )));
        }
    }
    let parsed = csv::parse(&text, &file, declared.as_deref()).map_err(CliError::input)?;
    let a = &parsed.array;
    let p = properties::properties(a);
    let seen: Vec<usize> = (0..a.columns())
        .map(|c| {
            let mut col = a.column(c);
            col.sort_unstable();
            col.dedup();
            col.len()
        })
        .collect();
    let short: Vec<usize> = (0..a.columns())
        .filter(|&c| seen[c] < a.levels()[c] as usize)
        .map(|c| c + 1)
        .collect();
    let ok = p.strength >= v.strength;
    let mut out = serde_json::to_value(&p).map_err(CliError::internal)?;
    out["file"] = file.clone().into();
    out["claimed_strength"] = v.strength.into();
    out["is_orthogonal_array"] = ok.into();
    out["one_based"] = parsed.one_based.into();
    out["levels_seen"] = serde_json::to_value(&seen).map_err(CliError::internal)?;
    match v.format {
        Format::Json => print_json(&out)?,
        Format::Csv => {
            println!("property,value");
            for (k, val) in out.as_object().into_iter().flatten() {
                println!("{k},\"{}\"", val.to_string().replace('"', "'"));
            }
        }
        Format::Table | Format::Markdown => {
            for (k, val) in out.as_object().into_iter().flatten() {
                println!("{k:<22} {val}");
            }
        }
    }
    if ok {
        return Ok(());
    }
    let mut why = format!(
        "{file} is not an orthogonal array of strength {}: measured strength {}",
        v.strength, p.strength
    );
    if !p.unbalanced_columns.is_empty() {
        why.push_str(&format!("; unbalanced columns {:?}", p.unbalanced_columns));
    }
    if !p.non_orthogonal_pairs.is_empty() {
        let pairs: Vec<String> = p
            .non_orthogonal_pairs
            .iter()
            .take(5)
            .map(|(i, j)| format!("c{i}-c{j}"))
            .collect();
        why.push_str(&format!(
            "; {} non-orthogonal column pairs (first: {})",
            p.non_orthogonal_pairs.len(),
            pairs.join(", ")
        ));
    }
    if !short.is_empty() {
        why.push_str(&format!(
            "; columns {short:?} show fewer levels than declared"
        ));
    }
    Err(CliError::check_failed(why))
}

/// Says on stderr which other catalogue arrays a short name (`L16`) also fits.
fn note_other_matches(name: &str, chosen: &OrthogonalArray) {
    let others = catalogue::other_matches(name);
    if !others.is_empty() {
        eprintln!(
            "note: '{name}' also fits {}; this is {} (name it in full to choose)",
            others.join(", "),
            chosen.name()
        );
    }
}

fn interactions(name: &str, format: Format) -> CmdResult {
    let a = catalogue::lookup(name).map_err(CliError::input)?;
    note_other_matches(name, &a);
    let t = interaction::table(&a).map_err(CliError::input)?;
    match format {
        Format::Json => print_json(&t.to_json_map()),
        _ => {
            println!("{}: interaction of columns i and j lies in", a.name());
            for (i, j, cols) in t.entries() {
                let c: Vec<String> = cols.iter().map(|c| c.to_string()).collect();
                println!("{i:>3} x {j:<3} -> {}", c.join(", "));
            }
            Ok(())
        }
    }
}
