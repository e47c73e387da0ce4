//! The design kinds beyond orthogonal arrays: `design fractional`, `ccd`, `bbd`, `optimal`,
//! `dsd` and `power`. Each parses its flags, calls `crate::design` and prints (table, CSV or JSON).
//!
//! ```text
//! ricochet design fractional --factors K --runs N [--resolution R] [--blocks B] [--fold-over]
//!                            [--center C] [--format table|csv|json]
//! ricochet design ccd --factors K [--alpha rotatable|face|orthogonal] [--center N] [--format ...]
//! ricochet design bbd --factors K [--center N] [--format ...]
//! ricochet design optimal --factor NAME=LEVELS ... --runs N --criterion d|i [--exclude EXPR]
//!                         [--model main|interactions|quadratic] --seed S [--format ...]
//! ricochet design dsd --factors K [--format csv|json|table]
//! ricochet design power --runs N --levels S --effect E --sd SD [--error-df D] [--alpha A]
//! ricochet design properties DESIGN.csv [--svg MAP.svg] [--effect E --sd SD [--alpha A]]
//! ```

use super::super::{print_json, CliError, CmdResult, Format};
use crate::design::{dsd, fractional, matrix, optimal, power, rsm};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `design properties`.
#[derive(Debug, Args)]
pub struct PropertiesArgs {
    /// Design CSV: a header of factor names, one run per line, numeric settings.
    pub file: PathBuf,
    /// Write the correlation colour map of main effects and two-factor interactions here.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Difference between two level means to detect (with --sd: adds each factor's power).
    #[arg(long, requires = "sd")]
    pub effect: Option<f64>,
    /// Standard deviation of one run.
    #[arg(long, requires = "effect")]
    pub sd: Option<f64>,
    /// Significance level of the power calculation.
    #[arg(long, default_value_t = 0.05)]
    pub alpha: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Runs `design properties`.
pub fn properties_cmd(a: PropertiesArgs) -> CmdResult {
    let file = a.file.display().to_string();
    let text = std::fs::read_to_string(&a.file)
        .map_err(|e| CliError::input(format!("{file}: cannot read: {e}")))?;
    let m = matrix::read_csv(&text, &file).map_err(CliError::input)?;
    let ask = a.effect.zip(a.sd).map(|(effect, sd)| matrix::PowerAsk {
        effect,
        sd,
        alpha: a.alpha,
    });
    let p = matrix::analyse(&m, ask).map_err(CliError::input)?;
    if let Some(svg) = &a.svg {
        if svg == &a.file {
            return Err(CliError::input(format!(
                "--svg {}: refusing to overwrite the input",
                svg.display()
            )));
        }
        let map = crate::plot::CorrelationMap {
            terms: p.terms.clone(),
            abs_r: p.abs_correlation.clone(),
        };
        let doc = crate::plot::correlation_svg(
            &format!("{file}: |r| of main effects and two-factor interactions"),
            &map,
        )
        .map_err(CliError::internal)?;
        crate::io::write_atomic(svg, doc.as_bytes())?;
    }
    match a.format {
        Format::Json => print_json(&p),
        _ => {
            println!("{file}: {} runs, {} factors", p.runs, p.factors.len());
            println!("  GWLP A0..Ak       {}", p.gwlp_exact.join(" "));
            println!(
                "  resolution        {}",
                p.resolution.map_or("none".into(), |r| r.to_string())
            );
            println!("  strength          {}", p.strength);
            println!("  D-efficiency      {:.4} (main effects)", p.d_efficiency);
            println!("  max |r| of terms  {:.4}", p.max_abs_correlation);
            println!("  error df          {}", p.error_df);
            for f in p.power.iter().flatten() {
                println!(
                    "  power {:<12} {}",
                    f.factor,
                    f.power
                        .map_or("n/a (no error df)".into(), |v| format!("{v:.3}"))
                );
            }
            Ok(())
        }
    }
}

/// Arguments of `design fractional`.
#[derive(Debug, Args)]
pub struct FractionalArgs {
    /// Number of two-level factors k (up to 16).
    #[arg(long)]
    pub factors: usize,
    /// Runs of the fraction (a power of 2 from 4 to 128).
    #[arg(long)]
    pub runs: usize,
    /// Least resolution accepted (exit 2 when the fewest-aberration fraction falls short).
    #[arg(long)]
    pub resolution: Option<usize>,
    /// Blocks (a power of 2), chosen to confound no main effect and as few two-factor
    /// interactions as possible.
    #[arg(long, default_value_t = 1)]
    pub blocks: usize,
    /// Append the mirror image (full fold-over).
    #[arg(long)]
    pub fold_over: bool,
    /// Centre runs to append (rows of 0).
    #[arg(long, default_value_t = 0)]
    pub center: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `design ccd`.
#[derive(Debug, Args)]
pub struct CcdArgs {
    /// Number of factors k (2 to 7).
    #[arg(long)]
    pub factors: usize,
    /// Axial distance.
    #[arg(long, value_enum, default_value_t = rsm::Alpha::Rotatable)]
    pub alpha: rsm::Alpha,
    /// Centre runs (default: 5, 6, 7, 6, 9, 14 for k = 2..7).
    #[arg(long)]
    pub center: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `design bbd`.
#[derive(Debug, Args)]
pub struct BbdArgs {
    /// Number of factors k (3 to 7).
    #[arg(long)]
    pub factors: usize,
    /// Centre runs (default 3 for k <= 4, else 6).
    #[arg(long)]
    pub center: Option<usize>,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `design optimal`.
#[derive(Debug, Args)]
pub struct OptimalArgs {
    /// A factor and its levels: NAME=a,b,c (numbers: continuous; otherwise categorical).
    #[arg(long = "factor", required = true)]
    pub factors: Vec<String>,
    /// Runs N.
    #[arg(long)]
    pub runs: usize,
    /// Criterion: d (D-optimal) or i (I-optimal).
    #[arg(long, value_enum)]
    pub criterion: optimal::Criterion,
    /// Points to leave out, e.g. "nose=aluminium & velocity_m_s>900" (repeatable; see README).
    #[arg(long = "exclude")]
    pub exclude: Vec<String>,
    /// The model the design is for.
    #[arg(long, value_enum, default_value_t = optimal::Model::Interactions)]
    pub model: optimal::Model,
    /// Seed of the random starts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Random starts of the exchange.
    #[arg(long, default_value_t = 20)]
    pub starts: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `design dsd`.
#[derive(Debug, Args)]
pub struct DsdArgs {
    /// Number of factors k.
    #[arg(long)]
    pub factors: usize,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Arguments of `design power`.
#[derive(Debug, Args)]
pub struct PowerArgs {
    /// Runs N (all replicates).
    #[arg(long)]
    pub runs: usize,
    /// Levels of the factor.
    #[arg(long, default_value_t = 2)]
    pub levels: usize,
    /// Difference between two level means to detect (response units).
    #[arg(long)]
    pub effect: f64,
    /// Scatter (standard deviation) of one run.
    #[arg(long)]
    pub sd: f64,
    /// Error degrees of freedom (default N - levels: the factor alone in the model).
    #[arg(long)]
    pub error_df: Option<usize>,
    /// Significance level.
    #[arg(long, default_value_t = 0.05)]
    pub alpha: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

/// Prints a numeric matrix with a header, as CSV or an aligned table.
fn print_matrix<T: std::fmt::Display>(header: &[String], rows: &[Vec<T>], csv: bool) {
    if csv {
        println!("{}", header.join(","));
        for r in rows {
            let cells: Vec<String> = r.iter().map(|v| v.to_string()).collect();
            println!("{}", cells.join(","));
        }
    } else {
        let head: Vec<String> = header.iter().map(|h| format!("{h:>8}")).collect();
        println!("{:>4} {}", "run", head.join(" "));
        for (i, r) in rows.iter().enumerate() {
            let cells: Vec<String> = r.iter().map(|v| format!("{v:>8}")).collect();
            println!("{:>4} {}", i + 1, cells.join(" "));
        }
    }
}

/// Runs `design fractional`.
pub fn fractional_cmd(a: FractionalArgs) -> CmdResult {
    let d = fractional::design(&fractional::FractionalRequest {
        factors: a.factors,
        runs: a.runs,
        resolution: a.resolution,
        blocks: a.blocks,
        fold_over: a.fold_over,
        center: a.center,
    })
    .map_err(CliError::input)?;
    match a.format {
        Format::Json => print_json(&d),
        f => {
            let blocked = d.blocking.is_some();
            let mut header = d.names.clone();
            if blocked {
                header.push("block".into());
            }
            let rows: Vec<Vec<i64>> = d
                .matrix
                .iter()
                .zip(&d.block)
                .map(|(r, &b)| {
                    let mut v: Vec<i64> = r.iter().map(|&x| x as i64).collect();
                    if blocked {
                        v.push(b as i64);
                    }
                    v
                })
                .collect();
            if f != Format::Csv {
                let (generators, relation) = d
                    .before_fold_over
                    .as_ref()
                    .map_or((&d.generators, &d.defining_relation), |b| {
                        (&b.generators, &b.defining_relation)
                    });
                println!(
                    "2^({}-{}) fraction, {} runs; generators {}; {}",
                    d.factors,
                    d.factors - d.fraction_runs.trailing_zeros() as usize,
                    d.fraction_runs,
                    generators.join(", "),
                    relation
                );
                if let Some(b) = &d.before_fold_over {
                    println!(
                        "with its full fold-over (mirror image), {} runs; generators {}; {}{}",
                        2 * d.fraction_runs,
                        d.generators.join(", "),
                        d.defining_relation,
                        if b.defining_relation == d.defining_relation {
                            " (every defining word has even length: the fold frees nothing and repeats the runs)"
                        } else {
                            ""
                        }
                    );
                }
                println!(
                    "resolution {}, wordlength pattern A1..Ak {:?}",
                    d.resolution
                        .map_or("none (full factorial)".into(), |r| r.to_string()),
                    d.wordlength_pattern
                );
                for s in d.aliases.iter().filter(|s| !s.aliases.is_empty()) {
                    println!("  {} = {}", s.effect, s.aliases.join(" = "));
                }
                if let Some(b) = &d.blocking {
                    println!(
                        "{} blocks by {}; two-factor interactions confounded with blocks: {:?}",
                        b.blocks,
                        b.generators.join(", "),
                        b.confounded_two_factor
                    );
                }
            }
            print_matrix(&header, &rows, f == Format::Csv);
            Ok(())
        }
    }
}

fn print_surface(d: &rsm::SurfaceDesign, format: Format) -> CmdResult {
    match format {
        Format::Json => print_json(d),
        f => {
            // The block column only when the design is blocked (orthogonal alpha).
            let blocked = d.block.iter().any(|&b| b != 1);
            let mut header: Vec<String> = (1..=d.factors).map(|i| format!("x{i}")).collect();
            if blocked {
                header.push("block".into());
            }
            let rows: Vec<Vec<String>> = d
                .matrix
                .iter()
                .zip(&d.block)
                .map(|(r, b)| {
                    let mut v: Vec<String> = r.iter().map(|x| format!("{x}")).collect();
                    if blocked {
                        v.push(b.to_string());
                    }
                    v
                })
                .collect();
            if f != Format::Csv {
                println!(
                    "{}: {} factors, {} runs, alpha {:.4}, {} centre runs",
                    d.kind, d.factors, d.runs, d.alpha, d.center
                );
            }
            print_matrix(&header, &rows, f == Format::Csv);
            Ok(())
        }
    }
}

/// Runs `design ccd`.
pub fn ccd_cmd(a: CcdArgs) -> CmdResult {
    let c = a.center.unwrap_or(rsm::default_ccd_center(a.factors));
    let d = rsm::ccd(a.factors, a.alpha, c).map_err(CliError::input)?;
    print_surface(&d, a.format)
}

/// Runs `design bbd`.
pub fn bbd_cmd(a: BbdArgs) -> CmdResult {
    let c = a.center.unwrap_or(rsm::default_bbd_center(a.factors));
    let d = rsm::bbd(a.factors, c).map_err(CliError::input)?;
    print_surface(&d, a.format)
}

/// Runs `design optimal`.
pub fn optimal_cmd(a: OptimalArgs) -> CmdResult {
    let factors: Vec<optimal::OptFactor> = a
        .factors
        .iter()
        .map(|s| optimal::OptFactor::parse(s))
        .collect::<Result<_, _>>()
        .map_err(CliError::input)?;
    let exclusions = a
        .exclude
        .iter()
        .map(|e| optimal::Exclusion::parse(e, &factors))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CliError::input)?;
    let d = optimal::optimal(&optimal::Request {
        factors,
        exclusions,
        runs: a.runs,
        model: a.model,
        criterion: a.criterion,
        seed: a.seed,
        starts: a.starts,
    })
    .map_err(CliError::input)?;
    match a.format {
        Format::Json => print_json(&d),
        f => {
            if f != Format::Csv {
                println!(
                    "{:?}-optimal, {} runs, {} terms, {} candidates: D-efficiency {:.4}, average prediction variance {:.4}",
                    d.criterion, d.runs, d.terms, d.candidates, d.d_efficiency, d.i_criterion
                );
            }
            let rows: Vec<Vec<String>> = d
                .matrix
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|v| match v {
                            optimal::LevelValue::Number(x) => x.to_string(),
                            optimal::LevelValue::Text(t) => t.clone(),
                        })
                        .collect()
                })
                .collect();
            print_matrix(&d.factors, &rows, f == Format::Csv);
            Ok(())
        }
    }
}

/// Runs `design dsd`.
pub fn dsd_cmd(a: DsdArgs) -> CmdResult {
    let m = dsd::dsd(a.factors).map_err(CliError::input)?;
    let header: Vec<String> = (1..=a.factors).map(|i| format!("x{i}")).collect();
    match a.format {
        Format::Json => print_json(&serde_json::json!({
            "factors": a.factors,
            "runs": m.len(),
            "matrix": m,
        })),
        f => {
            print_matrix(&header, &m, f == Format::Csv);
            Ok(())
        }
    }
}

/// Runs `design power`.
pub fn power_cmd(a: PowerArgs) -> CmdResult {
    let error_df = a.error_df.unwrap_or(a.runs.saturating_sub(a.levels));
    let input = power::PowerInput {
        runs: a.runs,
        levels: a.levels,
        effect: a.effect,
        sd: a.sd,
        alpha: a.alpha,
        error_df,
    };
    let p = power::power(&input).map_err(CliError::input)?;
    match a.format {
        Format::Json => print_json(&serde_json::json!({
            "runs": a.runs, "levels": a.levels, "effect": a.effect, "sd": a.sd,
            "alpha": a.alpha, "error_df": error_df, "power": p,
        })),
        _ => {
            println!(
                "power {p:.3} to detect a difference of {} between two of {} levels at sd {} in {} runs ({} error df, alpha {})",
                a.effect, a.levels, a.sd, a.runs, error_df, a.alpha
            );
            Ok(())
        }
    }
}
