//! The factorial reader: factor columns and response column(s) of a table, with every response
//! read from its decimal text exactly and centred on the first value before it becomes f64.
//!
//! This module owns the one way a factorial data file (an array's runs with their responses)
//! becomes [`FactorColumn`]s and centred responses, for `ricochet anova`, `range`, `regress`,
//! `audit` and a study's `column` response alike, so that they all see the same bits. It reads
//! through [`crate::table`] (shape checks, physical lines) and gives meaning to the columns;
//! it does not analyse them.
//!
//! Rules:
//! - every factor cell needs a level; every response cell a number in decimal notation whose
//!   value is a finite double (`1e400` and a non-zero `1e-400` are refused, not rounded to
//!   infinity or zero);
//! - several response columns are replicates of each row (the factor codes repeat);
//! - level order as in [`FactorColumn::from_labels`]; labels that are the same number (`1`,
//!   `1.0`, `1e0`) are one level, named as first written, and a note says so;
//! - design levels (`--levels NAME=l1,l2`) fix the order; a label outside them is an error naming
//!   its line, a listed level without data an error naming the level.
//!
//! Errors ([`FactorialError`]) name the file and, where they apply, the line and column.
//!
//! [`stream::read_cells`] reads the same columns of a file of any length straight into the
//! ANOVA's cells, a chunk of rows at a time, with the same levels, errors and bits.

pub mod stream;

use super::decimal::{Decimal, Offset};
use super::factor::FactorColumn;
use super::StatsError;
use crate::error::Classify;
use crate::table::{read_table_columns, CsvOptions, Table, TableError};
use polars::prelude::DataType;
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Errors from reading a factorial file: each names the file and, where it applies, the line
/// and column.
#[derive(Debug, thiserror::Error)]
pub enum FactorialError {
    /// The table could not be read (missing file or column, ragged rows, ...).
    #[error(transparent)]
    Table(#[from] TableError),
    /// No factor column was named.
    #[error("--factors: name at least one factor column")]
    NoFactors,
    /// No response column was named (the cells need one).
    #[error("--response: name at least one response column")]
    NoResponse,
    /// A factor named twice.
    #[error("--factors: '{0}' is listed twice; name each factor column once")]
    FactorTwice(String),
    /// A column named both as a response and as a factor.
    #[error("--factors: '{0}' is also the response column; a column cannot be both the response and a factor")]
    ResponseIsFactor(String),
    /// A design-level specification that is not `NAME=l1,l2,...`.
    #[error("--levels '{0}': expected NAME=level1,level2,... (e.g. nose=conical,ogive)")]
    LevelSpec(String),
    /// A design-level specification with an empty level name.
    #[error("--levels '{0}': an empty level name")]
    EmptyLevelName(String),
    /// Design levels for a column that is not a factor.
    #[error("--levels {name}=...: '{name}' is not one of --factors ({factors})")]
    LevelsNotAFactor {
        /// The name given.
        name: String,
        /// The factors, comma-separated.
        factors: String,
    },
    /// An empty cell where a value is required.
    #[error("{path}: line {line}: column '{column}' is empty ({what})")]
    EmptyCell {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// What the cell needs.
        what: &'static str,
    },
    /// A number outside what a double holds (overflow, or a non-zero value that underflows).
    #[error("{path}: line {line}: column '{column}': '{value}' is outside the range of double-precision numbers (magnitudes from about 2.2e-308 to 1.8e308, or 0)")]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// The text found.
        value: String,
    },
    /// A number beyond [`MAX_MAGNITUDE`] (its squares and sums would overflow).
    #[error("{path}: line {line}: column '{column}': '{value}' has a magnitude above {max:e}, the largest a number in a factorial file may have (sums of squares must stay finite)")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// The text found.
        value: String,
        /// The limit, [`MAX_MAGNITUDE`].
        max: f64,
    },
    /// A label that is not one of the design's levels.
    #[error("{path}: line {line}: column '{column}': level '{level}' is not one of the design's levels ({expected})")]
    UnknownLevel {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// The label found.
        level: String,
        /// The design's levels, comma-separated.
        expected: String,
    },
    /// A design level with no observation.
    #[error("{path}: column '{column}': level '{level}' has no observations (empty group)")]
    EmptyLevel {
        /// The file.
        path: PathBuf,
        /// Column name.
        column: String,
        /// The level.
        level: String,
    },
    /// Responses so far apart that their differences overflow.
    #[error("{path}: line {line}: column '{column}': '{value}' differs from the first response by more than a double holds")]
    SpreadOverflow {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// The text found.
        value: String,
    },
}

impl Classify for FactorialError {
    /// A bad file or request is input; only polars failing inside the table reader is internal.
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            FactorialError::Table(e) => e.kind(),
            _ => crate::error::ErrorKind::Input,
        }
    }
}

/// What to read: response column(s), factor columns and the design's levels of some factors.
#[derive(Debug, Clone, Default)]
pub struct FactorialRequest {
    /// Response column(s); several are replicates of each row.
    pub responses: Vec<String>,
    /// Factor columns, in model order.
    pub factors: Vec<String>,
    /// The design's levels of some factors (name, levels in order).
    pub levels: Vec<(String, Vec<String>)>,
}

impl FactorialRequest {
    /// Whether column `name` is one the request reads (a response or a factor).
    fn reads(&self, name: &str) -> bool {
        self.responses
            .iter()
            .chain(&self.factors)
            .any(|c| c == name)
    }
}

/// Factors and centred responses read from a file.
#[derive(Debug, Clone)]
pub struct Factorial {
    /// Factor columns (replicated when there are several response columns).
    pub factors: Vec<FactorColumn>,
    /// Responses centred on `offset` (exact differences, then rounded once).
    pub y: Vec<f64>,
    /// The exact reference subtracted from the responses (the first response cell).
    pub offset: Offset,
    /// Physical line of each observation (repeated for replicate columns).
    pub lines: Vec<u64>,
    /// Notes for the reader (labels merged as one number).
    pub notes: Vec<String>,
    /// Seconds spent reading the file into a frame (before parsing the cells).
    pub read_s: f64,
}

impl Factorial {
    /// The responses as values again (offset added back in double-double, then rounded).
    pub fn y_raw(&self) -> Vec<f64> {
        self.y.iter().map(|&v| self.offset.restore(v)).collect()
    }
}

/// Parses `NAME=l1,l2,...` design-level specifications (the CLI's `--levels`).
pub fn parse_level_specs(specs: &[String]) -> Result<Vec<(String, Vec<String>)>, FactorialError> {
    specs
        .iter()
        .map(|s| {
            let (name, list) = s
                .split_once('=')
                .ok_or_else(|| FactorialError::LevelSpec(s.clone()))?;
            let levels: Vec<String> = list.split(',').map(|l| l.trim().to_string()).collect();
            if levels.iter().any(String::is_empty) {
                return Err(FactorialError::EmptyLevelName(s.clone()));
            }
            Ok((name.trim().to_string(), levels))
        })
        .collect()
}

/// Reads the request's columns from a CSV or Parquet file (all cells as text, so that every
/// number keeps its decimal digits). Returns the table too, for callers that read more columns.
pub fn read(path: &Path, request: &FactorialRequest) -> Result<(Table, Factorial), FactorialError> {
    let started = std::time::Instant::now();
    // Only the request's columns are built (every record is still checked for its shape).
    let keep = |h: &str| request.reads(h);
    let table = read_table_columns(path, CsvOptions { all_text: true }, &keep)?;
    let read_s = started.elapsed().as_secs_f64();
    let mut data = from_table(&table, request)?;
    data.read_s = read_s;
    Ok((table, data))
}

/// Checks the request's names against each other.
fn check_request(request: &FactorialRequest) -> Result<(), FactorialError> {
    if request.factors.is_empty() {
        return Err(FactorialError::NoFactors);
    }
    for (i, name) in request.factors.iter().enumerate() {
        if request.factors[..i].contains(name) {
            return Err(FactorialError::FactorTwice(name.clone()));
        }
        if request.responses.contains(name) {
            return Err(FactorialError::ResponseIsFactor(name.clone()));
        }
    }
    for (name, _) in &request.levels {
        if !request.factors.contains(name) {
            return Err(FactorialError::LevelsNotAFactor {
                name: name.clone(),
                factors: request.factors.join(", "),
            });
        }
    }
    Ok(())
}

/// Reads the request's columns from a table already in memory (columns parsed in parallel).
pub fn from_table(table: &Table, request: &FactorialRequest) -> Result<Factorial, FactorialError> {
    use rayon::prelude::*;
    check_request(request)?;
    // The exact reference: the first response cell that parses (each cell is checked, with its
    // line, below).
    let mut first: Option<Decimal> = None;
    if let Some(name) = request.responses.first() {
        for_each_cell(table, name, |_, v| {
            if first.is_none() {
                first = v.and_then(Decimal::parse).filter(|d| finite(*d));
            }
            Ok(())
        })?;
    }
    let offset = first.map(Offset::at).unwrap_or_default();
    let (base, ys) = rayon::join(
        || {
            request
                .factors
                .par_iter()
                .map(|name| {
                    let lv = request.levels.iter().find(|(n, _)| n == name);
                    read_factor(table, name, lv.map(|(_, l)| l.as_slice()))
                })
                .collect::<Result<Vec<_>, _>>()
        },
        || {
            request
                .responses
                .par_iter()
                .map(|name| read_response(table, name, &offset))
                .collect::<Result<Vec<_>, _>>()
        },
    );
    let (base, notes): (Vec<FactorColumn>, Vec<Vec<String>>) = base?.into_iter().unzip();
    let ys = ys?;
    let k = ys.len().max(1);
    let factors: Vec<FactorColumn> = if k == 1 {
        base
    } else {
        base.into_iter()
            .map(|b| FactorColumn {
                codes: b.codes.repeat(k),
                ..b
            })
            .collect()
    };
    let lines = table.lines().repeat(k);
    Ok(Factorial {
        factors,
        y: if ys.len() == 1 {
            ys.into_iter().next().unwrap_or_default()
        } else {
            ys.concat()
        },
        offset,
        lines,
        notes: notes.concat(),
        read_s: 0.0,
    })
}

/// Largest magnitude of a number in a factorial file (responses, predictors, weights): the
/// squares of 1e100 and their sums over a million rows stay finite; responses near 1e300 gave
/// blank ANOVA cells and a wrong grand mean.
pub const MAX_MAGNITUDE: f64 = 1e100;

/// True when the decimal's value is a finite double that does not underflow (0 is fine).
fn finite(d: Decimal) -> bool {
    let v = d.to_f64();
    v.is_finite() && (d.mantissa == 0 || v.abs() >= f64::MIN_POSITIVE)
}

/// Parses one response cell: a decimal whose value a double holds.
pub fn parse_number(
    table: &Table,
    row: usize,
    column: &str,
    cell: Option<&str>,
) -> Result<Decimal, FactorialError> {
    let s = cell.map(str::trim).unwrap_or("");
    let path = table.path().to_path_buf();
    let line = table.line(row);
    if s.is_empty() {
        return Err(FactorialError::EmptyCell {
            path,
            line,
            column: column.to_string(),
            what: "a number is required",
        });
    }
    // A response cell that is not a decimal number: the table reader's own error.
    let d = Decimal::parse(s).ok_or_else(|| TableError::NotANumber {
        path: path.clone(),
        line,
        column: column.to_string(),
        value: s.to_string(),
    })?;
    if !finite(d) {
        return Err(FactorialError::OutOfRange {
            path,
            line,
            column: column.to_string(),
            value: s.to_string(),
        });
    }
    if d.to_f64().abs() > MAX_MAGNITUDE {
        return Err(FactorialError::TooLarge {
            path,
            line,
            column: column.to_string(),
            value: s.to_string(),
            max: MAX_MAGNITUDE,
        });
    }
    Ok(d)
}

/// A numeric column parsed exactly; empty, non-numeric or out-of-range cells are errors naming
/// line and column.
pub fn decimal_column(table: &Table, name: &str) -> Result<Vec<Decimal>, FactorialError> {
    let mut out = Vec::with_capacity(table.height());
    for_each_cell(table, name, |row, v| {
        out.push(parse_number(table, row, name, v)?);
        Ok(())
    })?;
    Ok(out)
}

/// Reads one response column, centred on `offset`'s reference.
fn read_response(table: &Table, name: &str, offset: &Offset) -> Result<Vec<f64>, FactorialError> {
    let mut y = Vec::with_capacity(table.height());
    for_each_cell(table, name, |row, v| {
        y.push(centred_cell(table, row, name, v, offset)?);
        Ok(())
    })?;
    Ok(y)
}

/// One response cell (`v`, row `row` of column `name`) parsed exactly and centred on
/// `offset`'s reference; a value whose centred form is not finite is an error naming line and
/// column (the whole-file and the streamed readers both read responses through it).
fn centred_cell(
    table: &Table,
    row: usize,
    name: &str,
    v: Option<&str>,
    offset: &Offset,
) -> Result<f64, FactorialError> {
    let d = parse_number(table, row, name, v)?;
    let c = offset.centre_fixed(d);
    if !c.is_finite() {
        return Err(FactorialError::SpreadOverflow {
            path: table.path().to_path_buf(),
            line: table.line(row),
            column: name.to_string(),
            value: v.unwrap_or("").trim().to_string(),
        });
    }
    Ok(c)
}

/// Reads one factor column (labels must be non-empty) and its notes.
fn read_factor(
    table: &Table,
    name: &str,
    levels: Option<&[String]>,
) -> Result<(FactorColumn, Vec<String>), FactorialError> {
    let cells = text_cells(table, name)?;
    let mut labels: Vec<&str> = Vec::with_capacity(cells.len());
    for (row, c) in cells.iter().enumerate() {
        match c.as_deref().map(str::trim) {
            Some(s) if !s.is_empty() => labels.push(s),
            _ => {
                return Err(FactorialError::EmptyCell {
                    path: table.path().to_path_buf(),
                    line: table.line(row),
                    column: name.to_string(),
                    what: "every row needs a level",
                })
            }
        }
    }
    match levels {
        Some(lv) => {
            FactorColumn::with_levels_noted(name, labels.iter().copied(), lv).map_err(|e| match e {
                StatsError::UnknownLevel {
                    level,
                    expected,
                    row,
                    ..
                } => FactorialError::UnknownLevel {
                    path: table.path().to_path_buf(),
                    line: table.line(row),
                    column: name.to_string(),
                    level,
                    expected,
                },
                StatsError::EmptyGroup { level, .. } => FactorialError::EmptyLevel {
                    path: table.path().to_path_buf(),
                    column: name.to_string(),
                    level,
                },
                other => FactorialError::EmptyLevel {
                    path: table.path().to_path_buf(),
                    column: name.to_string(),
                    level: other.to_string(),
                },
            })
        }
        None => Ok(FactorColumn::from_labels_noted(
            name,
            labels.iter().copied(),
        )),
    }
}

/// The cells of a column as text (no copy for text columns).
fn text_cells<'a>(
    table: &'a Table,
    name: &str,
) -> Result<Vec<Option<Cow<'a, str>>>, FactorialError> {
    let col = table.column(name)?;
    if col.dtype() == &DataType::String {
        let ca = col.str().map_err(|e| polars_error(table, e))?;
        Ok(ca.iter().map(|v| v.map(Cow::Borrowed)).collect())
    } else {
        Ok(table
            .text(name)?
            .into_iter()
            .map(|v| v.map(Cow::Owned))
            .collect())
    }
}

fn polars_error(table: &Table, e: impl std::fmt::Display) -> FactorialError {
    FactorialError::Table(TableError::Polars {
        path: table.path().to_path_buf(),
        message: e.to_string(),
    })
}

/// Calls `f(row, cell)` for every cell of a column, without copying text columns.
fn for_each_cell(
    table: &Table,
    name: &str,
    mut f: impl FnMut(usize, Option<&str>) -> Result<(), FactorialError>,
) -> Result<(), FactorialError> {
    let col = table.column(name)?;
    if col.dtype() == &DataType::String {
        let ca = col.str().map_err(|e| polars_error(table, e))?;
        for (row, v) in ca.iter().enumerate() {
            f(row, v)?;
        }
    } else {
        for (row, v) in table.text(name)?.iter().enumerate() {
            f(row, v.as_deref())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::read_csv_bytes;

    fn table(text: &str) -> Table {
        read_csv_bytes(
            Path::new("t.csv"),
            text.as_bytes().to_vec(),
            CsvOptions { all_text: true },
        )
        .unwrap()
    }

    fn request(resp: &[&str], factors: &[&str]) -> FactorialRequest {
        FactorialRequest {
            responses: resp.iter().map(|s| s.to_string()).collect(),
            factors: factors.iter().map(|s| s.to_string()).collect(),
            levels: Vec::new(),
        }
    }

    #[test]
    fn responses_are_centred_exactly_and_restored_as_written() {
        // 12.0041 - 12.0040 is 1e-4 exactly in decimal; restoring gives back the written values.
        let t = table("a,y\n1,12.0040\n2,12.0041\n");
        let f = from_table(&t, &request(&["y"], &["a"])).unwrap();
        assert_eq!(f.y, vec![0.0, 1e-4]);
        assert_eq!(f.y_raw(), vec![12.004, 12.0041]);
        assert_eq!(f.lines, vec![2, 3]);
    }

    #[test]
    fn numbers_near_1e300_are_refused_with_line_and_column() {
        // Issue 16: responses near 1e300 gave blank ANOVA cells and a grand mean of -5e283.
        for bad in ["1e300", "-1.5e101"] {
            let t = table(&format!("a,y\n1,1\n2,{bad}\n"));
            let e = from_table(&t, &request(&["y"], &["a"])).unwrap_err();
            let m = e.to_string();
            assert!(matches!(e, FactorialError::TooLarge { line: 3, .. }), "{m}");
            assert!(m.contains("'y'") && m.contains(bad), "{m}");
        }
        let t = table("a,y\n1,1\n2,1e100\n");
        assert!(from_table(&t, &request(&["y"], &["a"])).is_ok());
    }

    #[test]
    fn out_of_range_numbers_are_refused_with_line_and_column() {
        for bad in ["1e400", "-1e400", "1e-400"] {
            let t = table(&format!("a,y\n1,1\n2,{bad}\n"));
            let e = from_table(&t, &request(&["y"], &["a"])).unwrap_err();
            let m = e.to_string();
            assert!(
                matches!(e, FactorialError::OutOfRange { line: 3, .. }),
                "{m}"
            );
            assert!(
                m.contains("line 3") && m.contains("'y'") && m.contains(bad),
                "{m}"
            );
        }
        // 0 and the smallest normal double are fine.
        let t = table("a,y\n1,0\n2,2.3e-308\n");
        let r = from_table(&t, &request(&["y"], &["a"]));
        assert!(r.is_ok(), "{:?}", r.err());
    }

    #[test]
    fn same_number_labels_are_one_level_with_a_note() {
        let t = table("a,y\n1,1\n1.0,2\n2,3\n2.00,4\n");
        let f = from_table(&t, &request(&["y"], &["a"])).unwrap();
        assert_eq!(f.factors[0].levels, vec!["1", "2"]);
        assert_eq!(f.factors[0].codes, vec![0, 0, 1, 1]);
        assert_eq!(f.notes.len(), 2, "{:?}", f.notes);
        assert!(f.notes[0].contains("'1' and '1.0'"), "{:?}", f.notes);
    }

    #[test]
    fn replicate_columns_repeat_the_codes_and_lines() {
        let t = table("a,y1,y2\nx,1,2\nz,3,4\n");
        let f = from_table(&t, &request(&["y1", "y2"], &["a"])).unwrap();
        assert_eq!(f.factors[0].codes, vec![0, 1, 0, 1]);
        assert_eq!(f.y_raw(), vec![1.0, 3.0, 2.0, 4.0]);
        assert_eq!(f.lines, vec![2, 3, 2, 3]);
    }

    #[test]
    fn design_levels_name_the_line_of_a_stranger() {
        let t = table("a,y\nx,1\nq,2\n");
        let mut r = request(&["y"], &["a"]);
        r.levels = vec![("a".into(), vec!["x".into(), "z".into()])];
        let e = from_table(&t, &r).unwrap_err();
        assert!(
            matches!(e, FactorialError::UnknownLevel { line: 3, ref level, .. } if level == "q"),
            "{e}"
        );
    }

    #[test]
    fn names_are_checked() {
        let t = table("a,y\nx,1\n");
        assert!(matches!(
            from_table(&t, &request(&["y"], &["a", "a"])),
            Err(FactorialError::FactorTwice(_))
        ));
        assert!(matches!(
            from_table(&t, &request(&["y"], &["y"])),
            Err(FactorialError::ResponseIsFactor(_))
        ));
        assert!(parse_level_specs(&["a".into()]).is_err());
        assert!(parse_level_specs(&["a=x,".into()]).is_err());
    }
}
