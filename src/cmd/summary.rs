//! `ricochet summary`: per-condition velocity summaries of a timer log, and the charge-to-velocity
//! regression with inverse prediction ("what charge for 900 m/s?").
//!
//! ```text
//! ricochet summary LOG.csv [--by charge_g,nose,material] [--degree 1]
//!     [--target-velocity-m-s 900 ...] [log and check flags as for `velocity`]
//!     [--format table|json|csv|markdown]
//! ```
//! JSON: `{"by": [...], "groups": [{<by columns>, "n", "mean_velocity_m_s", "sd_velocity_m_s",
//! "cv_pct", "mean_impact_velocity_m_s"}], "charge_regression": {...} | null,
//! "rejected": [...]}`. The regression is the statistics engine's polynomial fit of each good
//! shot's velocity on `charge_g` (streamed: two passes, memory that does not grow with the log); it is left out (with a note) when the log has no charge column
//! or the fit is not possible.

use super::grid::{number_cell, print_rows};
use super::velocity::{open_and_screen, reject_json, JsonArray, LogArgs, Out};
use super::{CliError, CmdResult, Format};
use crate::data::stream::for_each_good;
use crate::data::summary::{KeyValue, SummaryColumns};
use crate::stats::charge::{charge_regression_from_fit, ChargeRegression, InverseCharge};
use crate::stats::regress::PolynomialStream;
use clap::Args;
use serde_json::{json, Map, Value};

/// `summary` arguments.
#[derive(Debug, Clone, Args)]
pub struct SummaryArgs {
    /// The log and the checks.
    #[command(flatten)]
    pub log: LogArgs,
    /// Group by these columns (default: those of charge_g, nose, material the log has).
    #[arg(long, value_delimiter = ',')]
    pub by: Vec<String>,
    /// Degree of the charge-to-velocity polynomial.
    #[arg(long, default_value_t = 1)]
    pub degree: usize,
    /// Velocities for the inverse prediction (the charge that gives each), m/s.
    #[arg(long)]
    pub target_velocity_m_s: Vec<f64>,
    /// Confidence level of the regression intervals.
    #[arg(long, default_value_t = 0.95)]
    pub level: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

fn key_json(v: &KeyValue) -> Value {
    match v {
        KeyValue::Number(x) => json!(x),
        KeyValue::Text(s) => json!(s),
    }
}

fn key_text(v: &KeyValue) -> String {
    match v {
        KeyValue::Number(Some(x)) => x.to_string(),
        KeyValue::Text(Some(s)) => s.clone(),
        _ => "-".into(),
    }
}

/// Runs `summary`.
pub fn run(args: SummaryArgs) -> CmdResult {
    if !(args.level > 0.0 && args.level < 1.0) {
        return Err(CliError::input(format!(
            "--level {}: expected a number between 0 and 1",
            args.level
        )));
    }
    let sc = open_and_screen(&args.log)?;
    let first = &sc.first;
    let by: Vec<String> = if args.by.is_empty() {
        ["charge_g", "nose", "material"]
            .iter()
            .filter(|c| first.text_column(c).is_some() || first.number_column(c).is_some())
            .map(|c| c.to_string())
            .collect()
    } else {
        args.by.clone()
    };
    // The good shots stream by twice: the groups' sums and (charge, velocity) for the
    // regression, then the deviations from the group means.
    let mut columns = SummaryColumns::new(first, &by).map_err(super::velocity::data_err)?;
    let has_charge = first.number_column("charge_g").is_some();
    let mut charge_fit = PolynomialStream::new(args.degree);
    for_each_good(&sc.reader, &sc.options, &sc.screened, &mut |log, s| {
        columns.push(log, s);
        if let Some(c) = log.number("charge_g", s.row) {
            charge_fit.push(c, s.velocity_m_s);
        }
        Ok::<(), CliError>(())
    })?;
    let mut deviations = columns.deviations();
    let mut charge_fit = charge_fit.second_pass();
    for_each_good(&sc.reader, &sc.options, &sc.screened, &mut |log, s| {
        deviations.push(log, s);
        if let Some(c) = log.number("charge_g", s.row) {
            charge_fit.push(c, s.velocity_m_s);
        }
        Ok::<(), CliError>(())
    })?;
    let groups = deviations.finish();
    let regression = has_charge.then(|| {
        charge_regression_from_fit(
            charge_fit.fit(),
            args.degree,
            args.level,
            &args.target_velocity_m_s,
        )
    });
    let rejected = &sc.screened.rejected;
    if args.format == Format::Json {
        let groups_json: Vec<Value> = groups
            .iter()
            .map(|g| {
                let mut m = Map::new();
                for (k, v) in &g.keys {
                    m.insert(k.clone(), key_json(v));
                }
                if let Value::Object(stats) = json!(g) {
                    m.extend(stats);
                }
                Value::Object(m)
            })
            .collect();
        // serde_json orders the keys: by, charge_regression, groups, then the rejected rows,
        // written one by one.
        let head = serde_json::to_string_pretty(&json!({
            "by": by,
            "groups": groups_json,
            "charge_regression": regression,
        }))
        .map_err(CliError::internal)?;
        let mut out = Out::new();
        out.put(head.strip_suffix("\n}").unwrap_or(&head))?;
        out.put(",\n  \"rejected\": ")?;
        let mut array = JsonArray::open(&mut out)?;
        for r in rejected {
            array.push(&mut out, &reject_json(r))?;
        }
        array.close(&mut out)?;
        out.put("\n}\n")?;
        return out.finish();
    }
    let mut header: Vec<&str> = by.iter().map(String::as_str).collect();
    header.extend([
        "n",
        "mean_velocity_m_s",
        "sd_velocity_m_s",
        "cv_pct",
        "mean_impact_velocity_m_s",
    ]);
    let num = |x: Option<f64>, decimals: usize| number_cell(args.format, x, decimals);
    let rows: Vec<Vec<String>> = groups
        .iter()
        .map(|g| {
            let mut r: Vec<String> = g.keys.iter().map(|(_, v)| key_text(v)).collect();
            r.push(g.n.to_string());
            r.push(num(Some(g.mean_velocity_m_s), 2));
            r.push(num(g.sd_velocity_m_s, 3));
            r.push(num(g.cv_percent, 3));
            r.push(num(g.mean_impact_velocity_m_s, 2));
            r
        })
        .collect();
    print_rows(args.format, &header, &rows);
    if args.format == Format::Table {
        println!();
        print_charge_regression(regression.as_ref());
        if !rejected.is_empty() {
            println!(
                "{} rejected row(s) left out (see `ricochet velocity` or --rejects)",
                rejected.len()
            );
        }
    }
    Ok(())
}

/// The charge regression in words: the fitted polynomial, its fit, and each inverse prediction.
fn print_charge_regression(regression: Option<&ChargeRegression>) {
    use crate::format::{number, Precision::Significant};
    match regression {
        None => println!("charge regression: the log has no charge_g column"),
        Some(ChargeRegression::Note { note }) => println!("charge regression: {note}"),
        Some(ChargeRegression::Fit(f)) => {
            let coefficients: Vec<f64> = f.coefficients.iter().map(|c| c.estimate).collect();
            println!(
                "charge regression: velocity_m_s = {} (x = charge_g; n = {}, R^2 = {}, residual sd {} m/s)",
                crate::report::poly_text(&coefficients),
                f.n,
                number(f.r_squared, Significant(4)),
                number(f.residual_sd_m_s, Significant(4))
            );
            for inv in &f.inverse {
                match inv {
                    InverseCharge::Found {
                        velocity_m_s,
                        charge_g,
                        pi_charge_g,
                        level,
                        ..
                    } => println!(
                        "  {} m/s at {} g ({:.0} % prediction interval {})",
                        number(*velocity_m_s, Significant(6)),
                        number(*charge_g, Significant(4)),
                        100.0 * level,
                        pi_charge_g.map_or("open".to_string(), |[lo, hi]| format!(
                            "{} - {} g",
                            number(lo, Significant(4)),
                            number(hi, Significant(4))
                        ))
                    ),
                    InverseCharge::Missing {
                        velocity_m_s, note, ..
                    } => println!("  {} m/s: {note}", number(*velocity_m_s, Significant(6))),
                }
            }
        }
    }
}
