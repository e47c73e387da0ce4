//! Reading tabular input (CSV and Parquet) into polars frames, with the physical line of every
//! record kept so that an error can name the file, line and column.
//!
//! This module owns the checks that come before any meaning is given to a column: the file
//! exists and is not empty, it has a header and data rows, every row has as many fields as the
//! header, the separator is a comma. It strips a UTF-8 byte-order mark, accepts CRLF and CR-only
//! line endings, skips `#` comment lines (used by `datasets/` for their source notes) and blank lines.
//! What the columns mean belongs to the stages that read them (`data`, `stats`, `design`).

use polars::prelude::*;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Errors from reading a table; every one names the file and, where it applies, the line.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file could not be opened or read.
    #[error("{path}: cannot read file: {source}")]
    Open {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file holds no header (empty or only comments and blank lines).
    #[error("{path}: the file is empty (expected a header line of comma-separated column names)")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file has a header but no data rows.
    #[error("{path}: line {header_line}: only a header, no data rows")]
    NoRows {
        /// The file.
        path: PathBuf,
        /// The header's physical line.
        header_line: u64,
    },
    /// A row with a different number of fields from the header.
    #[error("{path}: line {line}: {found} fields where the header has {expected}")]
    Ragged {
        /// The file.
        path: PathBuf,
        /// Physical line (1-based).
        line: u64,
        /// Number of header fields.
        expected: usize,
        /// Number of fields found.
        found: usize,
    },
    /// The header looks separated by something other than commas.
    #[error("{path}: line {line}: the header looks {sep_name}-separated; ricochet reads comma-separated files")]
    WrongSeparator {
        /// The file.
        path: PathBuf,
        /// The header's physical line.
        line: u64,
        /// A name for the separator that was seen.
        sep_name: &'static str,
    },
    /// A quoted field that is never closed.
    #[error("{path}: line {line}: a quoted field is not closed")]
    UnclosedQuote {
        /// The file.
        path: PathBuf,
        /// Line where the quote opens.
        line: u64,
    },
    /// Two columns share a name.
    #[error("{path}: line {line}: column '{column}' appears twice in the header")]
    DuplicateColumn {
        /// The file.
        path: PathBuf,
        /// The header's physical line.
        line: u64,
        /// The repeated name.
        column: String,
    },
    /// A column the caller needs is not in the file.
    #[error("{path}: no column '{column}' (columns: {available})")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column asked for.
        column: String,
        /// The columns the file has, comma-separated.
        available: String,
    },
    /// A cell that should be a number is not.
    #[error("{path}: line {line}: column '{column}': '{value}' is not a number")]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// The text found.
        value: String,
    },
    /// A required cell is empty.
    #[error("{path}: line {line}: column '{column}' is empty (a value is required)")]
    MissingValue {
        /// The file.
        path: PathBuf,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
    },
    /// The file type is not one this module reads.
    #[error("{path}: unknown file type (expected .csv or .parquet)")]
    UnknownType {
        /// The file.
        path: PathBuf,
    },
    /// polars rejected the file.
    #[error("{path}: {message}")]
    Polars {
        /// The file.
        path: PathBuf,
        /// polars' message.
        message: String,
    },
}

/// How to read a CSV file.
#[derive(Debug, Clone, Copy, Default)]
pub struct CsvOptions {
    /// Read every column as text (no type inference), so that numbers keep their decimal digits.
    pub all_text: bool,
}

/// A table read from a file: the polars frame plus the physical line of each row.
#[derive(Debug, Clone)]
pub struct Table {
    path: PathBuf,
    frame: DataFrame,
    lines: Vec<u64>,
    /// Every column of the file, in file order (the frame may hold only some of them).
    file_columns: Vec<String>,
    /// The file's bytes and where each record starts, kept by a typed read so that a cell polars
    /// could not parse as a number can be shown as written.
    raw: Option<RawRecords>,
}

/// A file's bytes: mapped from the page cache for a file on disk, owned for text in memory.
#[derive(Debug)]
enum FileBytes {
    /// Text already in memory.
    Owned(Vec<u8>),
    /// A memory-mapped file (read-only; like polars, this assumes nobody rewrites the file while
    /// it is read).
    Mapped(memmap2::Mmap),
}

impl AsRef<[u8]> for FileBytes {
    fn as_ref(&self) -> &[u8] {
        match self {
            FileBytes::Owned(v) => v,
            FileBytes::Mapped(m) => m,
        }
    }
}

/// The bytes of the file at `path`: mapped when it is a non-empty regular file, else read (a
/// pipe such as `/dev/stdin` reports no length and cannot be mapped).
fn file_bytes(path: &Path) -> Result<FileBytes, TableError> {
    let open = |source| TableError::Open {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(open)?;
    let meta = file.metadata().map_err(open)?;
    if !meta.is_file() || meta.len() == 0 {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut &file, &mut bytes).map_err(open)?;
        return Ok(FileBytes::Owned(bytes));
    }
    // SAFETY: the map is read-only and lives in the Table; a file truncated by another process
    // while mapped would fault, the same contract polars' own CSV reader works under.
    let map = unsafe { memmap2::Mmap::map(&file) }.map_err(open)?;
    Ok(FileBytes::Mapped(map))
}

/// A file whose lines end in CR alone (classic Mac OS, some old instruments) gets LF instead, so
/// its lines are lines; LF and CRLF files pass through untouched (and unmapped files uncopied).
fn with_lf_line_ends(bytes: FileBytes) -> FileBytes {
    let b = bytes.as_ref();
    if memchr::memchr(b'\n', b).is_some() || memchr::memchr(b'\r', b).is_none() {
        return bytes;
    }
    FileBytes::Owned(
        b.iter()
            .map(|&c| if c == b'\r' { b'\n' } else { c })
            .collect(),
    )
}

/// The bytes of a CSV file and the offset of each record.
#[derive(Debug, Clone)]
struct RawRecords {
    bytes: std::sync::Arc<FileBytes>,
    starts: Vec<usize>,
}

impl RawRecords {
    /// Field `index` of record `row`, unquoted, as written.
    fn field(&self, row: usize, index: usize) -> String {
        let bytes: &[u8] = (*self.bytes).as_ref();
        record_fields(&bytes[self.starts[row]..])
            .nth(index)
            .unwrap_or_default()
    }
}

/// The fields of the CSV record that starts at `bytes[0]`, unquoted (`""` inside quotes is one
/// quote), up to the line break outside quotes that ends it; a CR before that break is dropped.
/// Lazy, so that taking one field stops there.
fn record_fields(bytes: &[u8]) -> impl Iterator<Item = String> + '_ {
    let mut pos = 0usize;
    let mut done = false;
    std::iter::from_fn(move || {
        if done {
            return None;
        }
        let mut field = Vec::new();
        let mut in_quotes = false;
        while pos < bytes.len() {
            let c = bytes[pos];
            pos += 1;
            match c {
                b'"' if in_quotes && bytes.get(pos) == Some(&b'"') => {
                    field.push(b'"');
                    pos += 1;
                }
                b'"' => in_quotes = !in_quotes,
                b',' if !in_quotes => return Some(String::from_utf8_lossy(&field).into_owned()),
                b'\n' if !in_quotes => break,
                _ => field.push(c),
            }
        }
        done = true;
        if field.last() == Some(&b'\r') {
            field.pop();
        }
        Some(String::from_utf8_lossy(&field).into_owned())
    })
}

/// Physical layout of a CSV file found by the pre-scan.
struct Layout {
    header_line: u64,
    columns: Vec<String>,
    record_lines: Vec<u64>,
    /// The bytes to hand to polars when the file needed cleaning (CRs, or comments and blank
    /// lines after the header).
    cleaned: Option<Vec<u8>>,
    /// Otherwise, where polars starts reading the original bytes (the header line).
    data_start: usize,
    /// Byte offset of each record in the original bytes.
    record_starts: Vec<usize>,
}

/// Reads a CSV or Parquet file, chosen by extension (`.parquet`/`.pq` is Parquet, anything else CSV).
pub fn read_table(path: &Path, options: CsvOptions) -> Result<Table, TableError> {
    read_table_columns(path, options, &|_| true)
}

/// Like [`read_table_columns`] with every column text, except the columns `numeric` accepts,
/// which polars parses as `Float64` straight from the file. A cell there that is not a number
/// comes out null, and [`Table::raw_cell`] gives it as written (CSV; Parquet keeps its types).
pub fn read_table_numeric(
    path: &Path,
    keep: &dyn Fn(&str) -> bool,
    numeric: &dyn Fn(&str) -> bool,
) -> Result<Table, TableError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") | Some("pq") => {
            read_table_columns(path, CsvOptions { all_text: true }, keep)
        }
        _ => {
            let bytes = file_bytes(path)?;
            read_csv_bytes_typed(path, bytes, CsvOptions { all_text: true }, keep, numeric)
        }
    }
}

/// Like [`read_table`], but builds only the columns whose header `keep` accepts (every record is
/// still checked for its shape); for wide logs of which a reader needs a few columns.
pub fn read_table_columns(
    path: &Path,
    options: CsvOptions,
    keep: &dyn Fn(&str) -> bool,
) -> Result<Table, TableError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") | Some("pq") => {
            let mut t = read_parquet(path)?;
            let names: Vec<String> = t.column_names().into_iter().filter(|c| keep(c)).collect();
            if !names.is_empty() {
                t.frame = t.frame.select(names).map_err(|e| TableError::Polars {
                    path: path.to_path_buf(),
                    message: e.to_string(),
                })?;
            }
            Ok(t)
        }
        _ => {
            let bytes = file_bytes(path)?;
            read_csv_bytes_typed(path, bytes, options, keep, &|_| false)
        }
    }
}

/// Reads a comma-separated file into a polars frame, checking its shape first.
pub fn read_csv(path: &Path, options: CsvOptions) -> Result<Table, TableError> {
    let bytes = file_bytes(path)?;
    read_csv_bytes_typed(path, bytes, options, &|_| true, &|_| false)
}

/// Reads CSV text already in memory; `path` is only used in messages.
pub fn read_csv_bytes(
    path: &Path,
    bytes: Vec<u8>,
    options: CsvOptions,
) -> Result<Table, TableError> {
    read_csv_bytes_typed(path, FileBytes::Owned(bytes), options, &|_| true, &|_| {
        false
    })
}

/// Reads CSV text already in memory, building only the columns `keep` accepts, those that
/// `numeric` accepts as `Float64`.
fn read_csv_bytes_typed(
    path: &Path,
    bytes: FileBytes,
    options: CsvOptions,
    keep: &dyn Fn(&str) -> bool,
    numeric: &dyn Fn(&str) -> bool,
) -> Result<Table, TableError> {
    let bytes = with_lf_line_ends(bytes);
    let layout = scan(path, bytes.as_ref())?;
    if layout.record_lines.is_empty() {
        return Err(TableError::NoRows {
            path: path.to_path_buf(),
            header_line: layout.header_line,
        });
    }
    let mut read_options = CsvReadOptions::default()
        .with_has_header(true)
        .map_parse_options(|p| p.with_separator(b',').with_quote_char(Some(b'"')));
    if options.all_text {
        read_options = read_options.with_infer_schema_length(Some(0));
    } else {
        read_options = read_options.with_infer_schema_length(Some(10_000));
    }
    let wanted: Vec<usize> = (0..layout.columns.len())
        .filter(|&i| keep(&layout.columns[i]))
        .collect();
    // An empty projection would lose the row count: build every column instead.
    if !wanted.is_empty() && wanted.len() < layout.columns.len() {
        read_options = read_options.with_projection(Some(Arc::new(wanted)));
    }
    let numeric_columns: Vec<&String> = layout.columns.iter().filter(|c| numeric(c)).collect();
    let numeric_wanted = !numeric_columns.is_empty();
    if numeric_wanted {
        let schema: Schema = numeric_columns
            .iter()
            .map(|c| Field::new(c.as_str().into(), DataType::Float64))
            .collect();
        read_options = read_options
            .with_schema_overwrite(Some(Arc::new(schema)))
            .with_ignore_errors(true);
    }
    let frame = match layout.cleaned {
        Some(cleaned) => read_options
            .into_reader_with_file_handle(Cursor::new(cleaned))
            .finish(),
        None => read_options
            .into_reader_with_file_handle(Cursor::new(&bytes.as_ref()[layout.data_start..]))
            .finish(),
    }
    .map_err(|e| TableError::Polars {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if frame.height() != layout.record_lines.len() {
        return Err(TableError::Polars {
            path: path.to_path_buf(),
            message: format!(
                "read {} rows where the file has {} records",
                frame.height(),
                layout.record_lines.len()
            ),
        });
    }
    debug_assert!(frame.width() <= layout.columns.len());
    let raw = numeric_wanted.then(|| RawRecords {
        bytes: std::sync::Arc::new(bytes),
        starts: layout.record_starts,
    });
    Ok(Table {
        path: path.to_path_buf(),
        frame,
        lines: layout.record_lines,
        file_columns: layout.columns,
        raw,
    })
}

/// Reads a Parquet file; the "line" of row i is i + 2, as if it were a CSV with a header.
pub fn read_parquet(path: &Path) -> Result<Table, TableError> {
    let file = std::fs::File::open(path).map_err(|source| TableError::Open {
        path: path.to_path_buf(),
        source,
    })?;
    // A corrupt file can trip an assertion inside polars (found by tests/fuzz_readers.rs): the
    // panic stops here, at the reader's boundary, as an error naming the file.
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        ParquetReader::new(file).finish()
    }))
    .unwrap_or_else(|_| {
        Err(PolarsError::ComputeError(
            "corrupt Parquet file (the reader panicked)".into(),
        ))
    });
    let frame = read.map_err(|e| TableError::Polars {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    if frame.height() == 0 {
        return Err(TableError::NoRows {
            path: path.to_path_buf(),
            header_line: 1,
        });
    }
    let lines = (0..frame.height() as u64).map(|i| i + 2).collect();
    let file_columns = frame
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    Ok(Table {
        path: path.to_path_buf(),
        frame,
        lines,
        file_columns,
        raw: None,
    })
}

/// One pass over the bytes: find the header, count fields per record, note each record's line.
fn scan(path: &Path, bytes: &[u8]) -> Result<Layout, TableError> {
    let has_bom = bytes.starts_with(&[0xEF, 0xBB, 0xBF]);
    let bom_len = if has_bom { 3 } else { 0 };
    let body = &bytes[bom_len..];
    // Lines dropped before the header (comments, blanks, a BOM) are skipped by an offset; only
    // CRs or lines dropped after the header need a cleaned copy of the bytes.
    let mut needs_cleaning = memchr::memchr(b'\r', body).is_some();
    let mut data_start = bom_len;

    let mut header: Option<(u64, Vec<String>)> = None;
    let mut record_lines: Vec<u64> = Vec::new();
    let mut kept_spans: Vec<(usize, usize)> = Vec::new();

    let mut line_no: u64 = 1;
    let mut pos = 0usize;
    let n = body.len();
    while pos < n {
        let start = pos;
        let start_line = line_no;
        let mut in_quotes = false;
        let mut fields = 1usize;
        let mut end = memchr::memchr(b'\n', &body[pos..]).map_or(n, |k| pos + k);
        if memchr::memchr(b'"', &body[pos..end]).is_none() {
            // No quote on this line: the record is the line, its fields one more than its commas.
            fields += body[pos..end].iter().filter(|&&b| b == b',').count();
        } else {
            // Find the end of this record, honouring quotes (a quoted field may span lines).
            end = n;
            let mut i = pos;
            while i < n {
                let b = body[i];
                if b == b'"' {
                    in_quotes = !in_quotes;
                } else if !in_quotes {
                    if b == b',' {
                        fields += 1;
                    } else if b == b'\n' {
                        end = i;
                        break;
                    }
                } else if b == b'\n' {
                    line_no += 1;
                }
                i += 1;
            }
        }
        if in_quotes {
            return Err(TableError::UnclosedQuote {
                path: path.to_path_buf(),
                line: start_line,
            });
        }
        pos = if end < n { end + 1 } else { n };
        line_no += 1;
        let raw = &body[start..end];
        let trimmed_end = raw.strip_suffix(b"\r").unwrap_or(raw);
        let is_blank = trimmed_end.iter().all(|b| b.is_ascii_whitespace());
        let is_comment = trimmed_end.first() == Some(&b'#');
        if is_blank || is_comment {
            if header.is_some() {
                needs_cleaning = true;
            } else {
                data_start = bom_len + pos;
            }
            continue;
        }
        match &header {
            None => {
                let text = String::from_utf8_lossy(trimmed_end);
                let names: Vec<String> = record_fields(trimmed_end)
                    .map(|f| f.trim().to_string())
                    .collect();
                if names.len() == 1 {
                    for (sep, sep_name) in [(';', "semicolon"), ('\t', "tab"), ('|', "pipe")] {
                        if text.contains(sep) {
                            return Err(TableError::WrongSeparator {
                                path: path.to_path_buf(),
                                line: start_line,
                                sep_name,
                            });
                        }
                    }
                }
                let mut seen = std::collections::HashSet::new();
                for name in &names {
                    if !seen.insert(name.as_str()) {
                        return Err(TableError::DuplicateColumn {
                            path: path.to_path_buf(),
                            line: start_line,
                            column: name.clone(),
                        });
                    }
                }
                header = Some((start_line, names));
            }
            Some((_, names)) => {
                if fields != names.len() {
                    return Err(TableError::Ragged {
                        path: path.to_path_buf(),
                        line: start_line,
                        expected: names.len(),
                        found: fields,
                    });
                }
                record_lines.push(start_line);
            }
        }
        kept_spans.push((start, start + trimmed_end.len()));
    }
    let Some((header_line, columns)) = header else {
        return Err(TableError::Empty {
            path: path.to_path_buf(),
        });
    };
    // kept_spans: the header, then every record; offsets are into `body`, after any BOM.
    let record_starts: Vec<usize> = kept_spans[1..].iter().map(|&(s, _)| s + bom_len).collect();
    let cleaned = if needs_cleaning {
        let mut out = Vec::with_capacity(body.len());
        for (s, e) in kept_spans {
            // Inside quoted multi-line fields CRs are kept as they were; record ends lose theirs.
            out.extend_from_slice(&body[s..e]);
            out.push(b'\n');
        }
        Some(out)
    } else {
        None
    };
    Ok(Layout {
        header_line,
        columns,
        record_lines,
        cleaned,
        data_start,
        record_starts,
    })
}

/// A text column in one buffer: every cell's text back to back and where each ends, so that a
/// column of ten million short cells is two allocations instead of ten million.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TextColumn {
    /// The cells' text, back to back.
    buf: String,
    /// End of cell i in `buf` (its start is the end of cell i - 1).
    ends: Vec<usize>,
    /// Whether cell i has a value (an empty or missing cell has none).
    present: Vec<bool>,
}

impl TextColumn {
    /// Builds a column from its cells.
    pub fn from_cells<'a>(cells: impl IntoIterator<Item = Option<&'a str>>) -> Self {
        let mut out = TextColumn::default();
        for cell in cells {
            out.push(cell);
        }
        out
    }

    /// Appends a cell.
    pub fn push(&mut self, cell: Option<&str>) {
        if let Some(text) = cell {
            self.buf.push_str(text);
        }
        self.ends.push(self.buf.len());
        self.present.push(cell.is_some());
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// True when the column has no cells.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Cell `row` (`None` when empty or missing).
    #[inline]
    pub fn get(&self, row: usize) -> Option<&str> {
        if !self.present[row] {
            return None;
        }
        let start = if row == 0 { 0 } else { self.ends[row - 1] };
        Some(&self.buf[start..self.ends[row]])
    }

    /// The cells in order.
    pub fn iter(&self) -> impl Iterator<Item = Option<&str>> + '_ {
        (0..self.len()).map(|row| self.get(row))
    }
}

impl Table {
    /// The file the table was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The polars frame.
    pub fn frame(&self) -> &DataFrame {
        &self.frame
    }

    /// Number of data rows.
    pub fn height(&self) -> usize {
        self.frame.height()
    }

    /// Physical line (1-based, header counted) of data row `row`.
    pub fn line(&self, row: usize) -> u64 {
        self.lines[row]
    }

    /// Physical lines of all rows.
    pub fn lines(&self) -> &[u64] {
        &self.lines
    }

    /// True when the table keeps the file's text for [`Table::raw_cell`] (a typed CSV read).
    pub fn has_raw_text(&self) -> bool {
        self.raw.is_some()
    }

    /// Cell `row` of `column` as written in the file, when the table was read by
    /// [`read_table_numeric`] (`None` otherwise, or for a column the file lacks).
    pub fn raw_cell(&self, row: usize, column: &str) -> Option<String> {
        let raw = self.raw.as_ref()?;
        let index = self.file_columns.iter().position(|c| c == column)?;
        Some(raw.field(row, index))
    }

    /// Every column of the file in file order, including those a projection did not build
    /// (for messages that list what the file has).
    pub fn file_column_names(&self) -> &[String] {
        &self.file_columns
    }

    /// Column names in file order (the columns built).
    pub fn column_names(&self) -> Vec<String> {
        self.frame
            .get_column_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// True when the table has a column of this name.
    pub fn has_column(&self, name: &str) -> bool {
        self.frame.column(name).is_ok()
    }

    /// The named column, or an error listing the columns that exist.
    pub fn column(&self, name: &str) -> Result<&Column, TableError> {
        self.frame
            .column(name)
            .map_err(|_| TableError::MissingColumn {
                path: self.path.clone(),
                column: name.to_string(),
                available: self.column_names().join(", "),
            })
    }

    /// The named column as text, one entry per row (`None` for an empty cell).
    pub fn text(&self, name: &str) -> Result<Vec<Option<String>>, TableError> {
        let col = self.column(name)?;
        let as_text = col
            .cast(&DataType::String)
            .map_err(|e| self.polars_error(e))?;
        let ca = as_text.str().map_err(|e| self.polars_error(e))?;
        Ok(ca
            .iter()
            .map(|v| v.map(str::trim).filter(|s| !s.is_empty()).map(String::from))
            .collect())
    }

    /// The named column as a compact [`TextColumn`] (cells trimmed, empty cells missing).
    pub fn text_column(&self, name: &str) -> Result<TextColumn, TableError> {
        let col = self.column(name)?;
        let as_text = col
            .cast(&DataType::String)
            .map_err(|e| self.polars_error(e))?;
        let ca = as_text.str().map_err(|e| self.polars_error(e))?;
        Ok(TextColumn::from_cells(
            ca.iter()
                .map(|v| v.map(str::trim).filter(|s| !s.is_empty())),
        ))
    }

    /// The named column as numbers (`None` for an empty cell); text that is not a number is an
    /// error naming its line.
    pub fn numbers(&self, name: &str) -> Result<Vec<Option<f64>>, TableError> {
        let col = self.column(name)?;
        match col.dtype() {
            DataType::String => {
                let ca = col.str().map_err(|e| self.polars_error(e))?;
                ca.iter()
                    .enumerate()
                    .map(|(row, v)| match v.map(str::trim) {
                        None | Some("") => Ok(None),
                        Some(s) => s
                            .parse::<f64>()
                            .map(Some)
                            .map_err(|_| TableError::NotANumber {
                                path: self.path.clone(),
                                line: self.line(row),
                                column: name.to_string(),
                                value: s.to_string(),
                            }),
                    })
                    .collect()
            }
            dt if dt.is_primitive_numeric() => {
                let cast = col
                    .cast(&DataType::Float64)
                    .map_err(|e| self.polars_error(e))?;
                let ca = cast.f64().map_err(|e| self.polars_error(e))?;
                Ok(ca.iter().collect())
            }
            _ => {
                let text = self.text(name)?;
                text.into_iter()
                    .enumerate()
                    .map(|(row, v)| match v {
                        None => Ok(None),
                        Some(s) => s
                            .parse::<f64>()
                            .map(Some)
                            .map_err(|_| TableError::NotANumber {
                                path: self.path.clone(),
                                line: self.line(row),
                                column: name.to_string(),
                                value: s,
                            }),
                    })
                    .collect()
            }
        }
    }

    /// The named column as numbers with every cell required.
    pub fn required_numbers(&self, name: &str) -> Result<Vec<f64>, TableError> {
        self.numbers(name)?
            .into_iter()
            .enumerate()
            .map(|(row, v)| {
                v.ok_or_else(|| TableError::MissingValue {
                    path: self.path.clone(),
                    line: self.line(row),
                    column: name.to_string(),
                })
            })
            .collect()
    }

    fn polars_error(&self, e: PolarsError) -> TableError {
        TableError::Polars {
            path: self.path.clone(),
            message: e.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Table, TableError> {
        read_csv_bytes(
            Path::new("t.csv"),
            text.as_bytes().to_vec(),
            CsvOptions::default(),
        )
    }

    #[test]
    fn record_fields_unquote_and_stop_at_the_record_end() {
        let record = b"a,\"b,\"\"c\"\"\", d \r\nnext,line";
        let fields: Vec<String> = record_fields(record).collect();
        assert_eq!(fields, ["a", "b,\"c\"", " d "]);
        // A quoted line break belongs to the field; taking one field stops there.
        assert_eq!(
            record_fields(b"x,\"1\n2\",y\n").nth(1).as_deref(),
            Some("1\n2")
        );
        assert_eq!(record_fields(b"\n").collect::<Vec<_>>(), [""]);
    }

    #[test]
    fn text_column_keeps_cells_and_gaps() {
        let c = TextColumn::from_cells([Some("ogive"), None, Some(""), Some("flat")]);
        assert_eq!(c.len(), 4);
        assert_eq!(c.get(0), Some("ogive"));
        assert_eq!(c.get(1), None);
        assert_eq!(c.get(2), Some(""));
        assert_eq!(c.get(3), Some("flat"));
        let t = read("# note\nid,nose\n1, ogive \n2,\n").unwrap();
        let nose = t.text_column("nose").unwrap();
        assert_eq!(nose.iter().collect::<Vec<_>>(), vec![Some("ogive"), None]);
    }

    #[test]
    fn projection_builds_only_kept_columns_but_checks_every_record() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("wide.csv");
        std::fs::write(&path, "# a log\n\nid,notes,v\n1,long text,3\n2,more,4\n").unwrap();
        let keep = |h: &str| h != "notes";
        let t = read_table_columns(&path, CsvOptions { all_text: true }, &keep).unwrap();
        assert_eq!(t.column_names(), vec!["id", "v"]);
        assert_eq!(t.lines(), &[4, 5]);
        assert_eq!(t.numbers("v").unwrap(), vec![Some(3.0), Some(4.0)]);
        // A ragged record is still found, whichever columns are built.
        std::fs::write(&path, "id,notes,v\n1,a,3\n2,b\n").unwrap();
        let e = read_table_columns(&path, CsvOptions { all_text: true }, &keep).unwrap_err();
        assert!(e.to_string().contains("line 3"), "{e}");
    }

    #[test]
    fn lines_count_comments_blanks_and_header() {
        let t = read("# source: Table 6\n\na,b\n1,2\n\n3,4\n").unwrap();
        assert_eq!(t.height(), 2);
        assert_eq!(t.lines(), &[4, 6]);
        assert_eq!(t.required_numbers("b").unwrap(), vec![2.0, 4.0]);
    }

    #[test]
    fn bom_and_crlf_are_accepted() {
        let t = read("\u{feff}x,y\r\n1,2\r\n3,4\r\n").unwrap();
        assert_eq!(t.column_names(), vec!["x", "y"]);
        assert_eq!(t.required_numbers("y").unwrap(), vec![2.0, 4.0]);
    }

    #[test]
    fn cr_only_line_ends_are_lines() {
        let t = read("x,y\r1,2\r\r3,4\r").unwrap();
        assert_eq!(t.column_names(), vec!["x", "y"]);
        assert_eq!(t.required_numbers("y").unwrap(), vec![2.0, 4.0]);
        assert_eq!(t.lines(), &[2, 4]);
    }

    #[test]
    fn ragged_row_names_its_line() {
        let e = read("a,b\n1,2\n3\n").unwrap_err().to_string();
        assert_eq!(e, "t.csv: line 3: 1 fields where the header has 2");
    }

    #[test]
    fn empty_and_header_only_files_are_errors() {
        assert!(matches!(read(""), Err(TableError::Empty { .. })));
        assert!(matches!(
            read("# only a note\n"),
            Err(TableError::Empty { .. })
        ));
        assert!(matches!(read("a,b\n"), Err(TableError::NoRows { .. })));
    }

    #[test]
    fn semicolon_file_is_named_as_such() {
        let e = read("a;b\n1;2\n").unwrap_err();
        assert!(e.to_string().contains("semicolon-separated"), "{e}");
    }

    #[test]
    fn text_in_number_column_names_line_and_column() {
        let t = read("a,b\n1,2\n3,x\n").unwrap();
        let e = t.numbers("b").unwrap_err().to_string();
        assert_eq!(e, "t.csv: line 3: column 'b': 'x' is not a number");
    }

    #[test]
    fn quoted_field_with_newline_keeps_line_numbers() {
        let t = read("id,note\n1,\"two\nlines\"\n2,ok\n").unwrap();
        assert_eq!(t.lines(), &[2, 4]);
        assert_eq!(t.text("note").unwrap()[0].as_deref(), Some("two\nlines"));
    }

    #[test]
    fn missing_column_lists_what_exists() {
        let t = read("a,b\n1,2\n").unwrap();
        let e = t.column("c").unwrap_err().to_string();
        assert_eq!(e, "t.csv: no column 'c' (columns: a, b)");
    }

    #[test]
    fn all_text_keeps_decimal_digits() {
        let t = read_csv_bytes(
            Path::new("t.csv"),
            b"v\n1000000000000.4\n".to_vec(),
            CsvOptions { all_text: true },
        )
        .unwrap();
        assert_eq!(t.text("v").unwrap()[0].as_deref(), Some("1000000000000.4"));
    }
}
