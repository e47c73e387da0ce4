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
//!
//! The log is read in chunks ([`crate::data::stream`]): once for the whole-file checks, once
//! for the census of rejects, then the good shots are printed as they come (the text table
//! takes one more pass for its column widths), so memory does not grow with the log.

use super::grid::{header_lines, number_cell, row_line, widen, Align};
use super::{CliError, CmdResult, Format};
use crate::data::join::design_levels_for_log;
use crate::data::outcome::{log_outcome_warnings, read_outcome};
use crate::data::process::{process, GoodShot, Processed, Reject, VelocityOptions};
use crate::data::rejects::write_rejects;
use crate::data::schema::{read_log, ShotLog};
use crate::data::settings::{LogSettings, SettingError};
use crate::data::stream::{for_each_good, screen, LogReader, Screened, DEFAULT_CHUNK_ROWS};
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
    /// Rows of the log read at a time (the output does not depend on it).
    #[arg(long, hide = true, default_value_t = DEFAULT_CHUNK_ROWS)]
    pub chunk_rows: usize,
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
    p.shots.iter().map(|s| shot_json(log, s)).collect()
}

/// The JSON object of one good shot, with the log's context columns (`s.row` indexes `log`).
pub fn shot_json(log: &ShotLog, s: &GoodShot) -> Value {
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
}

/// The JSON objects for the rejected rows.
pub fn rejects_json(p: &Processed) -> Vec<Value> {
    p.rejected.iter().map(reject_json).collect()
}

/// The JSON object of one rejected row.
pub fn reject_json(r: &Reject) -> Value {
    json!({
        "line": r.line,
        "shot_id": r.shot_id,
        "reason": r.reason(),
        "codes": r.reasons.iter().map(|x| x.code()).collect::<Vec<_>>(),
    })
}

/// A log opened and screened: its reader, the pipeline's options, the rejected rows and the
/// first chunk (the columns the log has).
pub struct Screening {
    /// The log, to be read again for the good shots.
    pub reader: LogReader,
    /// The checks' and velocities' options (with the design's levels).
    pub options: VelocityOptions,
    /// The rejected rows of the whole log.
    pub screened: Screened,
    /// The log's first chunk.
    pub first: ShotLog,
}

/// Opens the log, runs the checks over all of it (warnings on stderr) and writes the rejects
/// file if asked; the good shots are then read with [`for_each_good`].
pub fn open_and_screen(a: &LogArgs) -> Result<Screening, CliError> {
    let map = a.settings.column_map(Path::new("")).map_err(data_err)?;
    // The settings are checked before the log is read, so a bad flag costs no reading.
    let mut options = a.settings.options().map_err(setting_err)?;
    let reader = LogReader::open(&a.log, &map, a.chunk_rows).map_err(data_err)?;
    let first = reader.first_chunk().map_err(data_err)?;
    for note in &first.notes {
        eprintln!("note: {note}");
    }
    if let Some(path) = &a.design {
        options.levels = Some(design_levels_for_log(path, &a.factors, &first).map_err(data_err)?);
    }
    let screened =
        screen(&reader, &options, &mut |w| eprintln!("warning: {w}")).map_err(data_err)?;
    if let Some(out) = &a.rejects {
        let mut inputs: Vec<&Path> = vec![&a.log];
        inputs.extend(a.settings.map.as_deref());
        inputs.extend(a.design.as_deref());
        write_rejects(out, &a.log, &screened.rejected, &inputs).map_err(data_err)?;
    }
    Ok(Screening {
        reader,
        options,
        screened,
        first,
    })
}

/// Standard output, buffered, with write failures as internal errors.
pub struct Out(std::io::BufWriter<std::io::StdoutLock<'static>>);

impl Out {
    /// Buffered standard output.
    pub fn new() -> Self {
        Self(std::io::BufWriter::with_capacity(
            1 << 16,
            std::io::stdout().lock(),
        ))
    }

    /// Writes `text`.
    pub fn put(&mut self, text: &str) -> CmdResult {
        std::io::Write::write_all(&mut self.0, text.as_bytes())
            .map_err(|e| CliError::internal(format!("cannot write the output: {e}")))
    }

    /// Flushes what is buffered.
    pub fn finish(mut self) -> CmdResult {
        std::io::Write::flush(&mut self.0)
            .map_err(|e| CliError::internal(format!("cannot write the output: {e}")))
    }
}

impl Default for Out {
    fn default() -> Self {
        Self::new()
    }
}

/// A JSON array written element by element, as `serde_json::to_string_pretty` lays out an
/// array that is the value of a key of a top-level object.
pub struct JsonArray {
    empty: bool,
}

impl JsonArray {
    /// Opens the array.
    pub fn open(out: &mut Out) -> Result<Self, CliError> {
        out.put("[")?;
        Ok(Self { empty: true })
    }

    /// Writes one element.
    pub fn push(&mut self, out: &mut Out, value: &Value) -> CmdResult {
        let text = serde_json::to_string_pretty(value).map_err(CliError::internal)?;
        out.put(if self.empty { "\n    " } else { ",\n    " })?;
        // A newline inside a JSON value is always layout (strings escape theirs).
        out.put(&text.replace('\n', "\n    "))?;
        self.empty = false;
        Ok(())
    }

    /// Closes the array.
    pub fn close(self, out: &mut Out) -> CmdResult {
        out.put(if self.empty { "]" } else { "\n  ]" })
    }
}

/// The columns of the velocity table.
const HEADERS: [&str; 7] = [
    "shot_id",
    "line",
    "velocity_m_s",
    "velocity_sd_m_s",
    "impact_velocity_m_s",
    "impact_velocity_sd_m_s",
    "drag_model",
];

/// One good shot as a row of the velocity table in `f`.
fn shot_row(f: Format, log: &ShotLog, s: &GoodShot) -> Vec<String> {
    vec![
        log.shot_id.get(s.row).unwrap_or_default().to_string(),
        s.line.to_string(),
        number_cell(f, Some(s.velocity_m_s), 2),
        number_cell(f, Some(s.velocity_sd_m_s), 3),
        number_cell(f, s.impact_velocity_m_s, 2),
        number_cell(f, s.impact_velocity_sd_m_s, 3),
        format!("{:?}", s.drag_model).to_lowercase(),
    ]
}

/// Runs `velocity`.
pub fn run(args: VelocityArgs) -> CmdResult {
    let sc = open_and_screen(&args.log)?;
    let f = args.format;
    let mut out = Out::new();
    if f == Format::Json {
        // serde_json orders an object's keys: "rejected" comes before "shots".
        out.put("{\n  \"rejected\": ")?;
        let mut rejected = JsonArray::open(&mut out)?;
        for r in &sc.screened.rejected {
            rejected.push(&mut out, &reject_json(r))?;
        }
        rejected.close(&mut out)?;
        out.put(",\n  \"shots\": ")?;
        let mut shots = JsonArray::open(&mut out)?;
        for_each_good(&sc.reader, &sc.options, &sc.screened, &mut |log, s| {
            shots.push(&mut out, &shot_json(log, s))
        })?;
        shots.close(&mut out)?;
        out.put("\n}\n")?;
        return out.finish();
    }
    let mut width: Vec<usize> = HEADERS.iter().map(|h| h.chars().count()).collect();
    if f == Format::Table {
        for_each_good(&sc.reader, &sc.options, &sc.screened, &mut |log, s| {
            widen(&mut width, &shot_row(f, log, s));
            Ok::<(), CliError>(())
        })?;
    }
    out.put(&header_lines(f, &HEADERS, &width, Align::Left))?;
    for_each_good(&sc.reader, &sc.options, &sc.screened, &mut |log, s| {
        out.put(&row_line(f, &shot_row(f, log, s), &width, Align::Left))
    })?;
    out.finish()?;
    let rejected = &sc.screened.rejected;
    if !rejected.is_empty() {
        eprintln!("{} rejected row(s):", rejected.len());
        for r in rejected {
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

impl From<DataError> for CliError {
    fn from(e: DataError) -> Self {
        data_err(e)
    }
}
