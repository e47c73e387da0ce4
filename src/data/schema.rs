//! The gun-test log schema and the TOML column map that adapts a log's own headers to it.
//!
//! # Canonical columns (units in the names)
//!
//! | column | unit | meaning |
//! |---|---|---|
//! | `shot_id` | - | **required**; unique per shot |
//! | `date` | - | date and time of the shot (kept as text) |
//! | `charge_g` | g | propellant charge mass |
//! | `nose` | - | nose shape (flat, ogive, hemispherical, conical, ...) |
//! | `material` | - | projectile material |
//! | `mass_g` | g | projectile mass |
//! | `diameter_mm` | mm | projectile diameter |
//! | `spacing_m` | m | two-screen layout: distance between the two screens |
//! | `interval_us` | us | two-screen layout: timer interval between the screens |
//! | `screen1_m, screen2_m, ...` | m | multi-screen layout: screen positions along the range |
//! | `t1_us, t2_us, ...` | us | multi-screen layout: trigger time of each screen |
//! | `screen_to_target_m` | m | distance from the last screen to the target face |
//! | `obliquity_deg` | deg | set obliquity (angle from the target normal) |
//! | `yaw_deg` | deg | measured yaw at impact |
//! | `outcome` | - | ricochet, penetrate, embed, perforate or no-test |
//! | `notes` | - | free text |
//!
//! Only `shot_id` and one timing layout are required: either `spacing_m` + `interval_us`, or at
//! least two `screenN_m` + `tN_us` pairs numbered from 1 without gaps. A timing cell that is
//! empty, or holds one of the timer's no-trigger marks (`-`, `--`, `---`, `nt`, `no trigger`,
//! `timeout`, `overflow`, `err`), is a channel that did not trigger.
//!
//! # Column map (`--map map.toml`)
//!
//! ```toml
//! [columns]            # canonical name = header in the file
//! shot_id = "Shot"
//! interval_us = "dt (ms)"
//! [scale]              # canonical value = file value * scale
//! interval_us = 1000.0
//! [values]             # a constant for a column the file does not have
//! spacing_m = 1.5
//! ```

use super::DataError;
use crate::table::{read_table_numeric, Table, TextColumn};
use polars::prelude::DataType;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The fixed canonical columns (the numbered screen columns are matched by pattern).
pub const CANONICAL_COLUMNS: &[&str] = &[
    "shot_id",
    "date",
    "charge_g",
    "nose",
    "material",
    "mass_g",
    "diameter_mm",
    "spacing_m",
    "interval_us",
    "screen_to_target_m",
    "obliquity_deg",
    "yaw_deg",
    "outcome",
    "notes",
];

/// Canonical columns that hold numbers (besides the numbered screen columns).
pub const NUMERIC_COLUMNS: &[&str] = &[
    "charge_g",
    "mass_g",
    "diameter_mm",
    "spacing_m",
    "interval_us",
    "screen_to_target_m",
    "obliquity_deg",
    "yaw_deg",
];

/// Marks a chronograph writes when a channel did not trigger (compared case-insensitively).
pub const NO_TRIGGER_MARKS: &[&str] = &[
    "-",
    "--",
    "---",
    "nt",
    "no trigger",
    "no-trigger",
    "timeout",
    "overflow",
    "err",
];

/// True for `screenN_m` or `tN_us` with N >= 1.
fn is_numbered(name: &str) -> bool {
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) && s != "0";
    name.strip_prefix("screen")
        .and_then(|r| r.strip_suffix("_m"))
        .is_some_and(digits)
        || name
            .strip_prefix('t')
            .and_then(|r| r.strip_suffix("_us"))
            .is_some_and(digits)
}

/// True when `name` is a canonical column of the schema.
pub fn is_canonical(name: &str) -> bool {
    CANONICAL_COLUMNS.contains(&name) || is_numbered(name)
}

/// Renames, unit scales and constants that adapt a log to the canonical schema.
#[derive(Debug, Clone, Default)]
pub struct ColumnMap {
    rename: BTreeMap<String, String>,
    scale: BTreeMap<String, f64>,
    values: BTreeMap<String, f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    #[serde(default)]
    columns: BTreeMap<String, String>,
    #[serde(default)]
    scale: BTreeMap<String, f64>,
    #[serde(default)]
    values: BTreeMap<String, f64>,
}

impl ColumnMap {
    /// Reads a column map from a TOML file.
    pub fn load(path: &Path) -> Result<Self, DataError> {
        let text = std::fs::read_to_string(path).map_err(|e| DataError::Map {
            path: path.to_path_buf(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_toml_str(&text, path)
    }

    /// Parses a column map from TOML text; `path` is used in messages.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, DataError> {
        let err = |message: String| DataError::Map {
            path: path.to_path_buf(),
            message,
        };
        let file: MapFile = toml::from_str(text).map_err(|e| {
            err(format!(
                "{} (expected tables [columns], [scale], [values])",
                e.message()
            ))
        })?;
        for (table, keys) in [
            ("columns", file.columns.keys().collect::<Vec<_>>()),
            ("scale", file.scale.keys().collect()),
            ("values", file.values.keys().collect()),
        ] {
            for key in keys {
                if !is_canonical(key) {
                    return Err(err(format!(
                        "[{table}] '{key}' is not a canonical column (expected one of {}, screenN_m, tN_us)",
                        CANONICAL_COLUMNS.join(", ")
                    )));
                }
            }
        }
        for (key, s) in &file.scale {
            if !s.is_finite() || *s <= 0.0 {
                return Err(err(format!(
                    "[scale] {key} = {s}: a scale must be a positive finite number"
                )));
            }
        }
        Ok(Self {
            rename: file.columns,
            scale: file.scale,
            values: file.values,
        })
    }

    /// The header in the file that holds canonical column `name`.
    pub fn header_for<'a>(&'a self, name: &'a str) -> &'a str {
        self.rename.get(name).map(String::as_str).unwrap_or(name)
    }

    /// The (canonical name, file header) pairs the map renames.
    pub fn renames(&self) -> impl Iterator<Item = (&str, &str)> {
        self.rename.iter().map(|(k, v)| (k.as_str(), v.as_str()))
    }

    /// The factor that converts the file's values of `name` to the canonical unit.
    pub fn scale_for(&self, name: &str) -> f64 {
        self.scale.get(name).copied().unwrap_or(1.0)
    }

    /// A constant value for `name` when the file has no such column.
    pub fn value_for(&self, name: &str) -> Option<f64> {
        self.values.get(name).copied()
    }
}

/// One numeric cell as read from the log.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number, already in the canonical unit.
    Value(f64),
    /// An empty cell.
    Empty,
    /// A timer mark meaning "did not trigger" (boxed to keep a cell at 16 bytes).
    NoTrigger(Box<String>),
    /// Text that is not a number (boxed likewise).
    Text(Box<String>),
}

impl Cell {
    /// The number, if the cell holds one.
    pub fn value(&self) -> Option<f64> {
        match self {
            Cell::Value(v) => Some(*v),
            _ => None,
        }
    }
}

/// The timing columns of a log, in one of the two layouts.
#[derive(Debug, Clone)]
pub enum Timing {
    /// Two screens: spacing and the timer interval.
    Interval {
        /// `spacing_m` per row.
        spacing_m: Vec<Cell>,
        /// `interval_us` per row.
        interval_us: Vec<Cell>,
    },
    /// Two or more screens: positions and trigger times, one vector per screen.
    Screens {
        /// `screenN_m`: `positions_m[screen][row]`.
        positions_m: Vec<Vec<Cell>>,
        /// `tN_us`: `times_us[screen][row]`.
        times_us: Vec<Vec<Cell>>,
    },
}

/// A log read into canonical columns (absent optional columns are `None`).
#[derive(Debug, Clone)]
pub struct ShotLog {
    /// The file read.
    pub path: PathBuf,
    /// Physical line of each row (header = line 1).
    pub lines: Vec<u64>,
    /// `shot_id` per row.
    pub shot_id: TextColumn,
    /// Text columns by canonical name (`nose`, `material`, `outcome`).
    pub text: BTreeMap<&'static str, TextColumn>,
    /// Numeric columns by canonical name (other than timing).
    pub numbers: BTreeMap<&'static str, Vec<Cell>>,
    /// The timing columns.
    pub timing: Timing,
    /// Notes of the reader on how columns were read (a Parquet DECIMAL column as doubles).
    pub notes: Vec<String>,
}

impl ShotLog {
    /// Number of rows.
    pub fn height(&self) -> usize {
        self.lines.len()
    }

    /// A text column, if the log has it.
    pub fn text_column(&self, name: &str) -> Option<&TextColumn> {
        self.text.get(name)
    }

    /// A numeric column, if the log has it.
    pub fn number_column(&self, name: &str) -> Option<&[Cell]> {
        self.numbers.get(name).map(Vec::as_slice)
    }

    /// The number in a numeric column at `row` (None when absent, empty or not a number).
    pub fn number(&self, name: &str, row: usize) -> Option<f64> {
        self.numbers.get(name).and_then(|c| c[row].value())
    }

    /// The text in a text column at `row`.
    pub fn text_at(&self, name: &str, row: usize) -> Option<&str> {
        self.text.get(name).and_then(|c| c.get(row))
    }
}

/// Classifies one non-empty text cell of a numeric column.
fn classify(text: &str, scale: f64) -> Cell {
    let s = text.trim();
    if s.is_empty() {
        return Cell::Empty;
    }
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() => Cell::Value(x * scale),
        _ if NO_TRIGGER_MARKS.contains(&s.to_ascii_lowercase().as_str()) => {
            Cell::NoTrigger(Box::new(s.to_string()))
        }
        _ => Cell::Text(Box::new(s.to_string())),
    }
}

/// Reads a numeric column cell by cell, applying the map's scale. A text column is converted by
/// polars' vectorised cast; only the cells the cast cannot read are looked at one by one.
pub fn read_cells(table: &Table, header: &str, scale: f64) -> Result<Vec<Cell>, DataError> {
    let polars_err = |e: polars::prelude::PolarsError| DataError::Polars(e.to_string());
    let col = table.column(header)?;
    if col.dtype() == &DataType::Float64 && table.has_raw_text() {
        // Parsed by polars as it read the file: a null is an empty cell or text, as written.
        let numbers = col.f64().map_err(polars_err)?;
        return Ok(cells_from(numbers, scale, |row| {
            table.raw_cell(row, header)
        }));
    }
    if col.dtype().is_primitive_numeric() {
        let values = table.numbers(header)?;
        return Ok(values
            .into_iter()
            .map(|v| v.map_or(Cell::Empty, |x| Cell::Value(x * scale)))
            .collect());
    }
    let text_col = col.cast(&DataType::String).map_err(polars_err)?;
    let text = text_col.str().map_err(polars_err)?;
    let cast = text_col.cast(&DataType::Float64).map_err(polars_err)?;
    let numbers = cast.f64().map_err(polars_err)?;
    Ok(cells_from(numbers, scale, |row| text.get(row)))
}

/// Cells from numbers polars parsed: a finite number is a value (times `scale`); anywhere else
/// the text `raw` gives for that row is classified (none: an empty cell). The text is looked at
/// only where no finite number came out, which in a good log is rare.
fn cells_from<S: AsRef<str>>(
    numbers: &polars::prelude::Float64Chunked,
    scale: f64,
    raw: impl Fn(usize) -> Option<S>,
) -> Vec<Cell> {
    numbers
        .iter()
        .enumerate()
        .map(|(row, number)| match number {
            Some(x) if x.is_finite() => Cell::Value(x * scale),
            _ => raw(row).map_or(Cell::Empty, |text| classify(text.as_ref(), scale)),
        })
        .collect()
}

/// Reads a canonical numeric column: from the file, from the map's constant, or `None`.
pub(crate) fn numeric(
    table: &Table,
    map: &ColumnMap,
    name: &str,
) -> Result<Option<Vec<Cell>>, DataError> {
    let header = map.header_for(name);
    if table.has_column(header) {
        return read_cells(table, header, map.scale_for(name)).map(Some);
    }
    Ok(map
        .value_for(name)
        .map(|v| vec![Cell::Value(v); table.height()]))
}

/// Reads a gun-test log (CSV or Parquet) into canonical columns.
///
/// Every column is read as text (polars' type inference looks only at the first rows, so a text
/// cell further down would otherwise fail the whole file) and numeric columns are converted here.
pub fn read_log(path: &Path, map: &ColumnMap) -> Result<ShotLog, DataError> {
    let table = read_log_table(path, map)?;
    log_from_table(&table, map)
}

/// Reads the table under a log: only the columns the schema reads are built (`date`, `notes`
/// and unknown columns are shape-checked by the reader but never materialised).
pub fn read_log_table(path: &Path, map: &ColumnMap) -> Result<Table, DataError> {
    let columns = LogColumns::new(map);
    Ok(read_table_numeric(path, &|h| columns.keep(h), &|h| {
        columns.numeric(h)
    })?)
}

/// The file headers a log reader builds, and which of them polars parses as numbers.
#[derive(Debug, Clone)]
pub struct LogColumns {
    wanted: std::collections::HashSet<String>,
    text: std::collections::HashSet<String>,
}

impl LogColumns {
    /// The headers of every canonical column under `map` (text: `shot_id`, `nose`, `material`,
    /// `outcome`; the rest numbers).
    pub fn new(map: &ColumnMap) -> Self {
        let numbered: Vec<String> = (1..=MAX_SCREENS)
            .flat_map(|k| [format!("screen{k}_m"), format!("t{k}_us")])
            .collect();
        let wanted = TEXT_COLUMNS
            .iter()
            .chain(&NUMBER_COLUMNS)
            .map(|name| map.header_for(name).to_string())
            .chain(numbered.iter().map(|name| map.header_for(name).to_string()))
            .collect();
        let text = TEXT_COLUMNS
            .iter()
            .map(|name| map.header_for(name).to_string())
            .collect();
        Self { wanted, text }
    }

    /// Only these canonical columns (by name; their headers under `map`).
    pub fn only(map: &ColumnMap, names: &[&str]) -> Self {
        let wanted = names
            .iter()
            .map(|name| map.header_for(name).to_string())
            .collect();
        let text = TEXT_COLUMNS
            .iter()
            .map(|name| map.header_for(name).to_string())
            .collect();
        Self { wanted, text }
    }

    /// True when the reader builds the column under `header`.
    pub fn keep(&self, header: &str) -> bool {
        self.wanted.contains(header)
    }

    /// True when polars parses the column under `header` as numbers.
    pub fn numeric(&self, header: &str) -> bool {
        self.wanted.contains(header) && !self.text.contains(header)
    }
}

/// Canonical text columns the schema reads (`shot_id` first).
const TEXT_COLUMNS: [&str; 4] = ["shot_id", "nose", "material", "outcome"];

/// Canonical numeric columns the schema reads, other than the numbered screen columns
/// (the two-screen timing columns last).
const NUMBER_COLUMNS: [&str; 8] = [
    "charge_g",
    "mass_g",
    "diameter_mm",
    "screen_to_target_m",
    "obliquity_deg",
    "yaw_deg",
    "spacing_m",
    "interval_us",
];

/// Most screens a log may have (`screen1_m` ... `screen99_m`).
const MAX_SCREENS: usize = 99;

/// Maps a table already read onto the canonical schema.
pub fn log_from_table(table: &Table, map: &ColumnMap) -> Result<ShotLog, DataError> {
    let path = table.path().to_path_buf();
    // A map that reads a required column (the id or the timing) from a header the file lacks is
    // a typo in one or the other: say so, rather than reporting the column as missing under its
    // canonical name. (An optional column may be absent from some of the logs a map serves.)
    let required = |name: &str| {
        matches!(name, "shot_id" | "spacing_m" | "interval_us")
            || (name.starts_with("screen") && name.ends_with("_m"))
            || (name.starts_with('t') && name.ends_with("_us"))
    };
    if let Some((name, header)) = map
        .renames()
        .find(|&(n, h)| required(n) && !table.has_column(h))
    {
        return Err(DataError::Schema {
            path,
            message: format!(
                "the column map reads {name} from the header '{header}', which the file does not have (columns: {})",
                table.file_column_names().join(", ")
            ),
        });
    }
    let id_header = map.header_for("shot_id");
    if !table.has_column(id_header) {
        return Err(DataError::Schema {
            path,
            message: format!(
                "no column '{id_header}' (shot_id is required; columns: {})",
                table.file_column_names().join(", ")
            ),
        });
    }
    // Columns convert independently: text and numbers in parallel.
    use rayon::prelude::*;
    let (texts, nums) = rayon::join(
        || {
            TEXT_COLUMNS
                .par_iter()
                .map(|&name| {
                    let header = map.header_for(name);
                    if table.has_column(header) {
                        table.text_column(header).map(Some)
                    } else {
                        Ok(None)
                    }
                })
                .collect::<Result<Vec<_>, _>>()
        },
        || {
            NUMBER_COLUMNS
                .par_iter()
                .map(|&name| numeric(table, map, name))
                .collect::<Result<Vec<_>, _>>()
        },
    );
    let mut texts = texts?;
    let mut nums = nums?;
    // `date` and `notes` stay in the file: no check or output uses them.
    let shot_id = texts[0].take().unwrap_or_default();
    let text: BTreeMap<&'static str, TextColumn> = TEXT_COLUMNS[1..]
        .iter()
        .zip(texts.drain(1..))
        .filter_map(|(&name, col)| col.map(|c| (name, c)))
        .collect();
    let interval = nums.pop().flatten();
    let spacing = nums.pop().flatten();
    let numbers: BTreeMap<&'static str, Vec<Cell>> = NUMBER_COLUMNS[..6]
        .iter()
        .zip(nums)
        .filter_map(|(&name, col)| col.map(|c| (name, c)))
        .collect();
    let timing = match (spacing, interval) {
        (Some(spacing_m), Some(interval_us)) => Timing::Interval {
            spacing_m,
            interval_us,
        },
        _ => {
            let mut positions_m = Vec::new();
            let mut times_us = Vec::new();
            for k in 1.. {
                let pos = numeric(table, map, &format!("screen{k}_m"))?;
                let time = numeric(table, map, &format!("t{k}_us"))?;
                match (pos, time) {
                    (Some(p), Some(t)) => {
                        positions_m.push(p);
                        times_us.push(t);
                    }
                    _ => break,
                }
            }
            if positions_m.len() < 2 {
                return Err(DataError::Schema {
                    path,
                    message: format!(
                        "no timing columns: expected spacing_m and interval_us, or screen1_m, t1_us, screen2_m, t2_us, ... (columns: {})",
                        table.file_column_names().join(", ")
                    ),
                });
            }
            Timing::Screens {
                positions_m,
                times_us,
            }
        }
    };
    Ok(ShotLog {
        path,
        lines: table.lines().to_vec(),
        shot_id,
        text,
        numbers,
        timing,
        notes: table.notes().to_vec(),
    })
}

/// A log from CSV text in memory (named `log.csv` in messages), for tests across the module.
#[cfg(test)]
pub(crate) fn log_from_text(text: &str, map: &ColumnMap) -> Result<ShotLog, DataError> {
    let t = crate::table::read_csv_bytes(
        Path::new("log.csv"),
        text.as_bytes().to_vec(),
        crate::table::CsvOptions::default(),
    )?;
    log_from_table(&t, map)
}

/// A log from columns, written to `log.parquet` in a new temporary folder (kept alive by the
/// returned guard), for tests across the module.
#[cfg(test)]
pub(crate) fn parquet_log_file(
    columns: Vec<polars::prelude::Column>,
) -> (tempfile::TempDir, PathBuf) {
    let rows = columns.first().map_or(0, |c| c.len());
    let mut df = polars::prelude::DataFrame::new(rows, columns).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.parquet");
    polars::prelude::ParquetWriter::new(std::fs::File::create(&path).unwrap())
        .finish(&mut df)
        .unwrap();
    (dir, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(text: &str, map: &ColumnMap) -> Result<ShotLog, DataError> {
        log_from_text(text, map)
    }

    #[test]
    fn text_far_down_a_number_column_is_a_cell_not_a_file_error() {
        // 20 000 clean rows, then a no-trigger mark and a typo: beyond polars' inference window.
        let mut text = String::from("shot_id,spacing_m,interval_us\n");
        for i in 0..20_000 {
            text.push_str(&format!("{i},1,1250\n"));
        }
        text.push_str("a,1,---\nb,1, 1250 \nc,1,12x\n");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("long.csv");
        std::fs::write(&path, text).unwrap();
        let l = read_log(&path, &ColumnMap::default()).unwrap();
        let Timing::Interval { interval_us, .. } = &l.timing else {
            panic!("expected the interval layout");
        };
        assert_eq!(interval_us[0], Cell::Value(1250.0));
        assert_eq!(interval_us[20_000], Cell::NoTrigger(Box::new("---".into())));
        assert_eq!(interval_us[20_001], Cell::Value(1250.0));
        assert_eq!(interval_us[20_002], Cell::Text(Box::new("12x".into())));
        assert_eq!(l.lines[20_002], 20_004);
    }

    /// Writes `text` to a file, reads it with [`read_log`] and returns the log and its intervals.
    fn read_file_log(text: &str) -> (ShotLog, Vec<Cell>) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.csv");
        std::fs::write(&path, text).unwrap();
        let l = read_log(&path, &ColumnMap::default()).unwrap();
        let Timing::Interval { interval_us, .. } = &l.timing else {
            panic!("expected the interval layout");
        };
        let cells = interval_us.clone();
        (l, cells)
    }

    #[test]
    fn typed_read_keeps_bad_cells_as_written() {
        // read_log parses numeric columns in polars; cells it cannot parse come back as written,
        // quotes and all, and the columns the schema does not read are not built.
        let (l, interval_us) = read_file_log(
            "# range day\nshot_id,notes,spacing_m,interval_us,yaw_deg\nA,\"a, b\",1,1250,\nB,x,1,---,0.5\nC,\"q \"\"z\"\"\",1, 12x ,\nD,,1.0, 1000 ,\n",
        );
        assert_eq!(interval_us[0], Cell::Value(1250.0));
        assert_eq!(interval_us[1], Cell::NoTrigger(Box::new("---".into())));
        assert_eq!(interval_us[2], Cell::Text(Box::new("12x".into())));
        assert_eq!(interval_us[3], Cell::Value(1000.0));
        let yaw = l.number_column("yaw_deg").unwrap();
        assert_eq!(yaw[0], Cell::Empty);
        assert_eq!(yaw[1], Cell::Value(0.5));
        assert_eq!(l.lines, vec![3, 4, 5, 6]);
        assert_eq!(l.shot_id.get(2), Some("C"));
    }

    #[test]
    fn typed_read_of_a_crlf_log_with_a_bom() {
        let (l, interval_us) =
            read_file_log("\u{feff}shot_id,spacing_m,interval_us\r\nA,1,1250\r\n\r\nB,1,n/t\r\n");
        assert_eq!(interval_us[0], Cell::Value(1250.0));
        assert_eq!(interval_us[1], Cell::Text(Box::new("n/t".into())));
        assert_eq!(l.lines, vec![2, 4]);
    }

    #[test]
    fn parquet_logs_read_like_csv() {
        use polars::prelude::Column;
        let (_dir, path) = parquet_log_file(vec![
            Column::new("shot_id".into(), ["A", "B"]),
            Column::new("spacing_m".into(), [1.0f64, 1.0]),
            Column::new("interval_us".into(), [Some(1250.0f64), None]),
            Column::new("nose".into(), ["ogive", "flat"]),
        ]);
        let l = read_log(&path, &ColumnMap::default()).unwrap();
        let Timing::Interval { interval_us, .. } = &l.timing else {
            panic!("expected the interval layout");
        };
        assert_eq!(interval_us, &vec![Cell::Value(1250.0), Cell::Empty]);
        assert_eq!(l.text_at("nose", 1), Some("flat"));
        // Parquet rows are numbered as if the file were a CSV with a header.
        assert_eq!(l.lines, vec![2, 3]);
    }

    #[test]
    fn numbered_columns_are_canonical() {
        assert!(is_canonical("screen3_m"));
        assert!(is_canonical("t12_us"));
        assert!(!is_canonical("t0_us"));
        assert!(!is_canonical("screen_m"));
        assert!(!is_canonical("velocity"));
    }

    #[test]
    fn map_renames_scales_and_fills_constants() {
        let map = ColumnMap::from_toml_str(
            "[columns]\nshot_id = \"Shot\"\ninterval_us = \"dt_ms\"\n[scale]\ninterval_us = 1000.0\n[values]\nspacing_m = 1.5\n",
            Path::new("m.toml"),
        )
        .unwrap();
        let l = log("Shot,dt_ms\nA,1.25\nB,-\n", &map).unwrap();
        let Timing::Interval {
            spacing_m,
            interval_us,
        } = &l.timing
        else {
            panic!("expected the interval layout");
        };
        assert_eq!(spacing_m[0], Cell::Value(1.5));
        assert_eq!(interval_us[0], Cell::Value(1250.0));
        assert_eq!(interval_us[1], Cell::NoTrigger(Box::new("-".into())));
        assert_eq!(l.shot_id.get(1), Some("B"));
    }

    #[test]
    fn map_naming_a_missing_timing_header_says_so() {
        let map = ColumnMap::from_toml_str(
            "[columns]\ninterval_us = \"Time (ms)\"\n",
            Path::new("m.toml"),
        )
        .unwrap();
        let e = log("shot_id,spacing_m,Time\n1,1,1.25\n", &map)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "reads interval_us from the header 'Time (ms)', which the file does not have"
            ),
            "{e}"
        );
    }

    #[test]
    fn map_with_unknown_key_is_refused() {
        let e = ColumnMap::from_toml_str("[columns]\nspeed = \"v\"\n", Path::new("m.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("m.toml: column map: [columns] 'speed' is not a canonical column"),
            "{e}"
        );
    }

    #[test]
    fn screens_layout_and_missing_timing() {
        let l = log(
            "shot_id,screen1_m,t1_us,screen2_m,t2_us,screen3_m,t3_us\n1,0,0,1,1250,2,2502\n",
            &ColumnMap::default(),
        )
        .unwrap();
        let Timing::Screens { positions_m, .. } = &l.timing else {
            panic!("expected the screens layout");
        };
        assert_eq!(positions_m.len(), 3);
        let e = log("shot_id,v\n1,800\n", &ColumnMap::default()).unwrap_err();
        assert!(e.to_string().contains("no timing columns"), "{e}");
        let e = log(
            "id,spacing_m,interval_us\n1,1,1250\n",
            &ColumnMap::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("shot_id is required"), "{e}");
    }
}
