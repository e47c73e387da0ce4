//! `ricochet velocity`: checked velocities of every shot in a foil-screen timer log.
//!
//! ```text
//! ricochet velocity LOG.csv [--map map.toml] [--rejects rejects.csv] [--design DESIGN.csv]
//!     [--spacing-tol-mm 1] [--timer-resolution-us 0.1] [--drag auto|none|cd|fitted] [--cd C_D]
//!     [--air-density-kg-m3 1.225] [--cd-rel-u 0.1] [--v-min-m-s 100] [--v-max-m-s 3000]
//!     [--mass-tol-pct 2] [--min-lot-size 3] [--format table|json|csv|markdown]
//! ```
//! JSON: `{"shots": [...], "rejected": [...]}`. Exit 0 when the log was read (even with rejects),
//! 2 when it cannot be read. The log (and the map and design) are never written to.

use super::grid::{number_cell, print_rows};
use super::{print_json, CliError, CmdResult, Format};
use crate::data::join::design_levels_for_log;
use crate::data::outcome::{log_outcome_warnings, read_outcome};
use crate::data::process::{process, Processed};
use crate::data::rejects::write_rejects;
use crate::data::schema::{read_log, ShotLog};
use crate::data::settings::{LogSettings, SettingError};
use crate::data::DataError;
use clap::Args;
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};

/// Options shared by `velocity` and `summary`: the log, the design check and the log settings.
#[derive(Debug, Clone, Args)]
pub struct LogArgs {
    /// The timer log (CSV or Parquet).
    pub log: PathBuf,
    /// Write rejected rows (line, shot_id, code, reason) to this CSV file.
    #[arg(long)]
    pub rejects: Option<PathBuf>,
    /// A design (CSV): shots whose factor levels it lacks are rejected.
    #[arg(long)]
    pub design: Option<PathBuf>,
    /// The design's factor columns to check (default: those of charge_g, nose, material,
    /// mass_g, diameter_mm, obliquity_deg that both files have).
    #[arg(long, value_delimiter = ',')]
    pub factors: Vec<String>,
    /// Column map, instrument, drag model and check limits (a study's `[response.log]`).
    #[command(flatten)]
    pub settings: LogSettings,
}

/// `velocity` arguments.
#[derive(Debug, Clone, Args)]
pub struct VelocityArgs {
    /// The log and the checks.
    #[command(flatten)]
    pub log: LogArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Maps a data-stage error to the CLI: unreadable input is exit 2, the rest internal.
pub fn data_err(e: DataError) -> CliError {
    match e {
        DataError::Io(io) => io.into(),
        DataError::Polars(_) | DataError::Fit(_) => CliError::internal(e),
        other => CliError::input(other),
    }
}

/// A setting error in the words of the command line (`--v-min-m-s 500: ...`).
fn setting_err(e: SettingError) -> CliError {
    CliError::input(format!(
        "--{} {}: {}",
        e.name.replace('_', "-"),
        e.value,
        e.expected
    ))
}

/// Reads the log, runs the checks and velocities, and writes the rejects file if asked.
pub fn load_and_process(a: &LogArgs) -> Result<(ShotLog, Processed), CliError> {
    let map = a.settings.column_map(Path::new("")).map_err(data_err)?;
    // The settings are checked before the log is read, so a bad flag costs no reading.
    let mut options = a.settings.options().map_err(setting_err)?;
    let log = read_log(&a.log, &map).map_err(data_err)?;
    if let Some(path) = &a.design {
        options.levels = Some(design_levels_for_log(path, &a.factors, &log).map_err(data_err)?);
    }
    let processed = process(&log, &options);
    for warning in log_outcome_warnings(&log) {
        eprintln!("warning: {warning}");
    }
    if let Some(out) = &a.rejects {
        let mut inputs: Vec<&Path> = vec![&a.log];
        inputs.extend(a.settings.map.as_deref());
        inputs.extend(a.design.as_deref());
        write_rejects(out, &a.log, &processed.rejected, &inputs).map_err(data_err)?;
    }
    Ok((log, processed))
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, |x| json!(x))
}

/// The JSON objects for the good shots, with the log's context columns.
pub fn shots_json(log: &ShotLog, p: &Processed) -> Vec<Value> {
    p.shots
        .iter()
        .map(|s| {
            let mut m = Map::new();
            m.insert("shot_id".into(), json!(log.shot_id.get(s.row)));
            m.insert("line".into(), json!(s.line));
            m.insert("velocity_m_s".into(), json!(s.velocity_m_s));
            m.insert("velocity_sd_m_s".into(), json!(s.velocity_sd_m_s));
            m.insert("impact_velocity_m_s".into(), opt(s.impact_velocity_m_s));
            m.insert(
                "impact_velocity_sd_m_s".into(),
                opt(s.impact_velocity_sd_m_s),
            );
            m.insert("distance_to_target_m".into(), opt(s.distance_to_target_m));
            m.insert("drag_model".into(), json!(s.drag_model));
            m.insert("decay_length_m".into(), opt(s.decay_length_m));
            for name in ["charge_g", "mass_g", "obliquity_deg"] {
                if log.number_column(name).is_some() {
                    m.insert(name.into(), opt(log.number(name, s.row)));
                }
            }
            for name in ["nose", "material"] {
                if log.text_column(name).is_some() {
                    m.insert(name.into(), json!(log.text_at(name, s.row)));
                }
            }
            if log.text_column("outcome").is_some() {
                // The one reading of an outcome cell: the canonical word ("No test" is
                // "no-test"), an unknown word as written.
                let cell = read_outcome(log.text_at("outcome", s.row));
                m.insert("outcome".into(), json!(cell.label()));
            }
            Value::Object(m)
        })
        .collect()
}

/// The JSON objects for the rejected rows.
pub fn rejects_json(p: &Processed) -> Vec<Value> {
    p.rejected
        .iter()
        .map(|r| {
            json!({
                "line": r.line,
                "shot_id": r.shot_id,
                "reason": r.reason(),
                "codes": r.reasons.iter().map(|x| x.code()).collect::<Vec<_>>(),
            })
        })
        .collect()
}

/// Runs `velocity`.
pub fn run(args: VelocityArgs) -> CmdResult {
    let (log, p) = load_and_process(&args.log)?;
    if args.format == Format::Json {
        return print_json(&json!({"shots": shots_json(&log, &p), "rejected": rejects_json(&p)}));
    }
    let f = args.format;
    let rows: Vec<Vec<String>> = p
        .shots
        .iter()
        .map(|s| {
            vec![
                log.shot_id.get(s.row).unwrap_or_default().to_string(),
                s.line.to_string(),
                number_cell(f, Some(s.velocity_m_s), 2),
                number_cell(f, Some(s.velocity_sd_m_s), 3),
                number_cell(f, s.impact_velocity_m_s, 2),
                number_cell(f, s.impact_velocity_sd_m_s, 3),
                format!("{:?}", s.drag_model).to_lowercase(),
            ]
        })
        .collect();
    print_rows(
        args.format,
        &[
            "shot_id",
            "line",
            "velocity_m_s",
            "velocity_sd_m_s",
            "impact_velocity_m_s",
            "impact_velocity_sd_m_s",
            "drag_model",
        ],
        &rows,
    );
    if !p.rejected.is_empty() {
        eprintln!("{} rejected row(s):", p.rejected.len());
        for r in &p.rejected {
            eprintln!(
                "  line {}: {}: {}",
                r.line,
                r.shot_id.as_deref().unwrap_or("(no id)"),
                r.reason()
            );
        }
    }
    Ok(())
}
