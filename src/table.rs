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
use std::ops::ControlFlow;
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
    /// A Parquet file that cannot be read (corrupt, truncated, not Parquet, or one that made
    /// polars fail).
    #[error("{path}: not a readable Parquet file: {message}")]
    Parquet {
        /// The file.
        path: PathBuf,
        /// What went wrong, in polars' words.
        message: String,
    },
    /// A Parquet column of a type ricochet does not read (list, struct, binary, ...).
    #[error("{path}: column '{column}' is of Parquet type {dtype}, which ricochet does not read (expected numbers, text, booleans, dates or times)")]
    UnsupportedColumn {
        /// The file.
        path: PathBuf,
        /// The column.
        column: String,
        /// Its type, in words.
        dtype: String,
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
    /// Notes on how columns were read (a Parquet DECIMAL column converted to doubles).
    notes: Vec<String>,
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

impl FileBytes {
    /// Gives the pages of `start..end` back to the kernel when the bytes are a mapping, so that
    /// a file read once from start to end does not stay in the process's resident memory
    /// (`madvise(MADV_DONTNEED)`; the pages stay in the page cache, and a later read of the
    /// range maps them again with the same bytes). Owned bytes are left as they are.
    fn release(&self, start: usize, end: usize) {
        if let FileBytes::Mapped(map) = self {
            let end = end.min(map.len());
            if start < end {
                // SAFETY: the map is a read-only shared mapping of a file: dropping its pages
                // changes no byte a reader sees (the next access faults the same file bytes
                // back in). A failure only leaves the pages resident, so it is ignored.
                let _ = unsafe {
                    map.unchecked_advise_range(
                        memmap2::UncheckedAdvice::DontNeed,
                        start,
                        end - start,
                    )
                };
            }
        }
    }

    /// Tells the kernel the bytes will be read from start to end (more read-ahead).
    fn sequential(&self) {
        if let FileBytes::Mapped(map) = self {
            let _ = map.advise(memmap2::Advice::Sequential);
        }
    }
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
    /// Byte offset of each record in the original bytes (only when a column is numeric).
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
        Some("parquet") | Some("pq") => read_parquet_columns(path, keep),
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
    read_csv_bytes_at(path, bytes, options, keep, numeric, 1)
}

/// [`read_csv_bytes_typed`] of text whose first line is line `first_line` of the file.
fn read_csv_bytes_at(
    path: &Path,
    bytes: FileBytes,
    options: CsvOptions,
    keep: &dyn Fn(&str) -> bool,
    numeric: &dyn Fn(&str) -> bool,
    first_line: u64,
) -> Result<Table, TableError> {
    let bytes = with_lf_line_ends(bytes);
    let layout = scan(path, bytes.as_ref(), first_line, numeric)?;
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
        notes: Vec::new(),
    })
}

/// Reads a Parquet file; the "line" of row i is i + 2, as if it were a CSV with a header.
pub fn read_parquet(path: &Path) -> Result<Table, TableError> {
    read_parquet_columns(path, &|_| true)
}

/// Reads the columns of a Parquet file that `keep` accepts (every column when it accepts none).
///
/// Every kept column's type is checked before any data is decoded: numbers, text, booleans,
/// dates and times are read; a DECIMAL column is converted to doubles (with a note in
/// [`Table::notes`]); any other type (list, struct, map, binary, dictionary, ...) is refused
/// naming the column. A file polars cannot read, or one that makes it panic, is
/// [`TableError::Parquet`]: no panic of the dependency reaches the caller.
pub fn read_parquet_columns(path: &Path, keep: &dyn Fn(&str) -> bool) -> Result<Table, TableError> {
    read_parquet_slice(path, keep, None)
}

/// Like [`read_parquet_columns`], rows `offset .. offset + len` only (their lines as in the
/// whole file); a slice beyond the end gives a table of the rows that exist.
pub fn read_parquet_slice(
    path: &Path,
    keep: &dyn Fn(&str) -> bool,
    slice: Option<(usize, usize)>,
) -> Result<Table, TableError> {
    let file = std::fs::File::open(path).map_err(|source| TableError::Open {
        path: path.to_path_buf(),
        source,
    })?;
    let (frame, file_columns, notes) =
        without_panics(path, || parquet_frame(path, file, keep, slice))??;
    if frame.height() == 0 && slice.is_none_or(|(offset, _)| offset == 0) {
        return Err(TableError::NoRows {
            path: path.to_path_buf(),
            header_line: 1,
        });
    }
    let first = slice.map_or(0, |(offset, _)| offset as u64);
    let lines = (0..frame.height() as u64).map(|i| first + i + 2).collect();
    Ok(Table {
        path: path.to_path_buf(),
        frame,
        lines,
        file_columns,
        raw: None,
        notes,
    })
}

/// The number of rows of a Parquet file, from its metadata.
pub fn parquet_rows(path: &Path) -> Result<usize, TableError> {
    let file = std::fs::File::open(path).map_err(|source| TableError::Open {
        path: path.to_path_buf(),
        source,
    })?;
    without_panics(path, || {
        ParquetReader::new(file)
            .num_rows()
            .map_err(|e| parquet_error(path, e))
    })?
}

/// How a Parquet column of type `dtype` is read: `Ok(true)` converted from DECIMAL to doubles,
/// `Ok(false)` as it is, `Err(name)` refused (the type in words).
fn parquet_reading(dtype: &ArrowDataType) -> Result<bool, String> {
    use ArrowDataType as A;
    match dtype {
        A::Null
        | A::Boolean
        | A::Int8
        | A::Int16
        | A::Int32
        | A::Int64
        | A::UInt8
        | A::UInt16
        | A::UInt32
        | A::UInt64
        | A::Float32
        | A::Float64
        | A::Utf8
        | A::LargeUtf8
        | A::Utf8View
        | A::Date32
        | A::Date64
        | A::Time32(_)
        | A::Time64(_)
        | A::Timestamp(..)
        | A::Duration(_) => Ok(false),
        A::Decimal(..) | A::Decimal32(..) | A::Decimal64(..) | A::Decimal256(..) => Ok(true),
        A::List(_) | A::LargeList(_) | A::FixedSizeList(..) => Err("LIST".into()),
        A::Struct(_) => Err("STRUCT".into()),
        A::Map(..) => Err("MAP".into()),
        A::Binary | A::LargeBinary | A::BinaryView | A::FixedSizeBinary(_) => {
            Err("BINARY (raw bytes, not text)".into())
        }
        A::Dictionary(..) => Err("DICTIONARY (categorical; store it as plain text)".into()),
        A::Interval(_) => Err("INTERVAL".into()),
        other => Err(format!("{other:?}")),
    }
}

/// The frame of a Parquet file's kept columns (DECIMAL cast to Float64), the file's column
/// names and the notes on conversions.
fn parquet_frame(
    path: &Path,
    file: std::fs::File,
    keep: &dyn Fn(&str) -> bool,
    slice: Option<(usize, usize)>,
) -> Result<(DataFrame, Vec<String>, Vec<String>), TableError> {
    let mut reader = ParquetReader::new(file);
    let schema = reader.schema().map_err(|e| parquet_error(path, e))?;
    let file_columns: Vec<String> = schema.iter_names().map(|n| n.to_string()).collect();
    let mut wanted: Vec<String> = file_columns.iter().filter(|c| keep(c)).cloned().collect();
    if wanted.is_empty() {
        wanted = file_columns.clone();
    }
    let mut decimals = Vec::new();
    for (name, field) in schema.iter() {
        if !wanted.iter().any(|w| w == name.as_str()) {
            continue;
        }
        match parquet_reading(&field.dtype) {
            Ok(true) => decimals.push(name.to_string()),
            Ok(false) => {}
            Err(dtype) => {
                return Err(TableError::UnsupportedColumn {
                    path: path.to_path_buf(),
                    column: name.to_string(),
                    dtype,
                })
            }
        }
    }
    let mut frame = reader
        .with_columns(Some(wanted))
        .with_slice(slice)
        .finish()
        .map_err(|e| parquet_error(path, e))?;
    let mut notes = Vec::new();
    for name in &decimals {
        let column = frame.column(name).map_err(|e| parquet_error(path, e))?;
        // Whole numbers stay whole (800, not 800.0, when read as text); the rest become the
        // double nearest each decimal (the number a CSV holding the same digits gives).
        let (to, words) = match column.dtype() {
            DataType::Decimal(p, 0) if *p <= 18 => (DataType::Int64, "64-bit integers"),
            _ => (DataType::Float64, "the nearest double-precision numbers"),
        };
        let converted = column.cast(&to).map_err(|e| parquet_error(path, e))?;
        notes.push(format!(
            "{}: column '{name}' is {} in the file; read as {words}",
            path.display(),
            column.dtype()
        ));
        frame
            .replace(name, converted)
            .map_err(|e| parquet_error(path, e))?;
    }
    Ok((frame, file_columns, notes))
}

fn parquet_error(path: &Path, e: PolarsError) -> TableError {
    TableError::Parquet {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// How many [`without_panics`] calls are running (the panic hook keeps quiet while any is).
static QUIET_PANICS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs `f` (a call into polars on a user's file) and turns a panic inside it, on this thread
/// or a worker it waits for, into [`TableError::Parquet`] naming the file. The default panic
/// message is not printed meanwhile: the error says what happened.
fn without_panics<T>(path: &Path, f: impl FnOnce() -> T) -> Result<T, TableError> {
    use std::sync::atomic::Ordering;
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if QUIET_PANICS.load(Ordering::SeqCst) == 0 {
                previous(info);
            }
        }));
    });
    QUIET_PANICS.fetch_add(1, Ordering::SeqCst);
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    QUIET_PANICS.fetch_sub(1, Ordering::SeqCst);
    result.map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown failure".into());
        TableError::Parquet {
            path: path.to_path_buf(),
            message: format!("the Parquet reader failed ({what})"),
        }
    })
}

/// A CSV or Parquet file opened to be read in chunks of rows, as often as a caller needs (a
/// pipe is read into memory once, a file is mapped), so that a log of any length is processed
/// in the memory of one chunk.
///
/// Each chunk is a [`Table`] of whole records whose lines are those of the file; a CSV chunk is
/// read exactly as the whole file would be (the header, then its records), so the cells, the
/// checks and the messages are those of [`read_table_numeric`].
#[derive(Debug)]
pub struct ChunkedTable {
    path: PathBuf,
    source: ChunkSource,
}

/// Where a [`ChunkedTable`] reads from.
#[derive(Debug)]
enum ChunkSource {
    /// A CSV file: its bytes, the header record and where the records after it start.
    Csv {
        bytes: FileBytes,
        header: Vec<u8>,
        header_lines: u64,
        data_start: usize,
        data_line: u64,
    },
    /// A Parquet file of this many rows.
    Parquet { rows: usize },
}

/// The end of the CSV record starting at `pos` (the index of its line break outside quotes, or
/// the end of the text); a quoted field may span lines. The same reading as [`scan`]'s.
fn record_end(body: &[u8], pos: usize) -> usize {
    let n = body.len();
    let end = memchr::memchr(b'\n', &body[pos..]).map_or(n, |k| pos + k);
    if memchr::memchr(b'"', &body[pos..end]).is_none() {
        return end;
    }
    let mut in_quotes = false;
    for (i, &b) in body.iter().enumerate().skip(pos) {
        if b == b'"' {
            in_quotes = !in_quotes;
        } else if b == b'\n' && !in_quotes {
            return i;
        }
    }
    n
}

impl ChunkedTable {
    /// Opens `path` (`.parquet`/`.pq` is Parquet, anything else CSV) and finds its header.
    pub fn open(path: &Path) -> Result<Self, TableError> {
        if matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("parquet") | Some("pq")
        ) {
            let rows = parquet_rows(path)?;
            return Ok(Self {
                path: path.to_path_buf(),
                source: ChunkSource::Parquet { rows },
            });
        }
        let bytes = with_lf_line_ends(file_bytes(path)?);
        let b = bytes.as_ref();
        let bom = if b.starts_with(&[0xEF, 0xBB, 0xBF]) {
            3
        } else {
            0
        };
        let (mut pos, mut line) = (bom, 1u64);
        let header = loop {
            if pos >= b.len() {
                return Err(TableError::Empty {
                    path: path.to_path_buf(),
                });
            }
            let end = record_end(b, pos);
            let record = &b[pos..end];
            let lines = 1 + memchr::memchr_iter(b'\n', record).count() as u64;
            let trimmed = record.strip_suffix(b"\r").unwrap_or(record);
            let (start, start_line) = (pos, line);
            pos = (end + 1).min(b.len());
            line += lines;
            if trimmed.iter().all(|c| c.is_ascii_whitespace()) || trimmed.first() == Some(&b'#') {
                continue;
            }
            break (b[start..start + trimmed.len()].to_vec(), start_line, lines);
        };
        let (header, header_line, header_lines) = header;
        debug_assert_eq!(header_line + header_lines, line);
        Ok(Self {
            path: path.to_path_buf(),
            source: ChunkSource::Csv {
                header,
                header_lines,
                data_start: pos,
                data_line: line,
                bytes,
            },
        })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Reads the file in chunks of about `chunk_rows` records (at least one), building the
    /// columns `keep` accepts (those `numeric` accepts as `Float64`, as [`read_table_numeric`]
    /// does), and calls `f` with each chunk in file order. A file with no data rows is
    /// [`TableError::NoRows`]; `f`'s error stops the reading.
    pub fn for_each<E: From<TableError>>(
        &self,
        chunk_rows: usize,
        keep: &dyn Fn(&str) -> bool,
        numeric: &dyn Fn(&str) -> bool,
        f: &mut dyn FnMut(Table) -> Result<ControlFlow<()>, E>,
    ) -> Result<(), E> {
        let chunk_rows = chunk_rows.max(1);
        match &self.source {
            ChunkSource::Parquet { rows } => {
                if *rows == 0 {
                    return Err(E::from(TableError::NoRows {
                        path: self.path.clone(),
                        header_line: 1,
                    }));
                }
                for offset in (0..*rows).step_by(chunk_rows) {
                    let chunk = read_parquet_slice(&self.path, keep, Some((offset, chunk_rows)))?;
                    if f(chunk)?.is_break() {
                        break;
                    }
                }
                Ok(())
            }
            ChunkSource::Csv {
                bytes,
                header,
                header_lines,
                data_start,
                data_line,
            } => {
                let b = bytes.as_ref();
                bytes.sequential();
                let (mut pos, mut line, mut rows) = (*data_start, *data_line, 0usize);
                while pos < b.len() {
                    let (start, start_line) = (pos, line);
                    for _ in 0..chunk_rows {
                        if pos >= b.len() {
                            break;
                        }
                        pos = (record_end(b, pos) + 1).min(b.len());
                    }
                    let piece = &b[start..pos];
                    line += memchr::memchr_iter(b'\n', piece).count() as u64;
                    let mut text = Vec::with_capacity(header.len() + 1 + piece.len());
                    text.extend_from_slice(header);
                    text.push(b'\n');
                    text.extend_from_slice(piece);
                    // The chunk is copied: its mapped pages need not stay resident (else the
                    // whole file would count in the process's memory by the end of a walk).
                    bytes.release(start, pos);
                    let first_line = start_line - header_lines;
                    match read_csv_bytes_at(
                        &self.path,
                        FileBytes::Owned(text),
                        CsvOptions { all_text: true },
                        keep,
                        numeric,
                        first_line,
                    ) {
                        // Only comments or blank lines in this stretch.
                        Err(TableError::NoRows { .. }) => continue,
                        Err(e) => return Err(E::from(e)),
                        Ok(t) => {
                            rows += t.height();
                            if f(t)?.is_break() {
                                return Ok(());
                            }
                        }
                    }
                }
                if rows == 0 {
                    // The header alone, read as the whole file would be, gives the error
                    // (no data rows, or what is wrong with the header itself).
                    let mut text = header.clone();
                    text.push(b'\n');
                    read_csv_bytes_at(
                        &self.path,
                        FileBytes::Owned(text),
                        CsvOptions { all_text: true },
                        keep,
                        numeric,
                        *data_line - header_lines,
                    )?;
                }
                Ok(())
            }
        }
    }
}

/// One pass over the bytes: find the header, count fields per record, note each record's line.
fn scan(
    path: &Path,
    bytes: &[u8],
    first_line: u64,
    numeric: &dyn Fn(&str) -> bool,
) -> Result<Layout, TableError> {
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
    let mut record_starts: Vec<usize> = Vec::new();
    let mut keep_starts = false;

    let mut line_no: u64 = first_line;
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
                keep_starts = names.iter().any(|c| numeric(c));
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
                if keep_starts {
                    record_starts.push(start + bom_len);
                }
            }
        }
        // Records one bare LF apart are one span (the same bytes): a few spans, not one a row.
        let end = start + trimmed_end.len();
        match kept_spans.last_mut() {
            Some(last) if last.1 + 1 == start && body[last.1] == b'\n' => last.1 = end,
            _ => kept_spans.push((start, end)),
        }
    }
    let Some((header_line, columns)) = header else {
        return Err(TableError::Empty {
            path: path.to_path_buf(),
        });
    };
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

    /// Notes on how columns were read (a Parquet DECIMAL column converted to doubles).
    pub fn notes(&self) -> &[String] {
        &self.notes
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
                available: self.file_columns.join(", "),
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

    /// Every chunk size from 1 to past the end gives the rows, lines and cells of the whole read.
    #[test]
    fn chunks_give_the_rows_lines_and_cells_of_the_whole_file() {
        let text = "\u{feff}# note\n\nid,note,v\r\n1,\"a\r\nb\",x\r\n# mid\r\n\r\n2,,2.5\r\n3,\"q \"\"z\"\"\",3\r\n";
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        std::fs::write(&path, text).unwrap();
        let numeric = |h: &str| h == "v";
        let whole = read_table_numeric(&path, &|_| true, &numeric).unwrap();
        let table = ChunkedTable::open(&path).unwrap();
        for chunk in 1..=8 {
            let (mut lines, mut notes, mut raw) = (Vec::new(), Vec::new(), Vec::new());
            table
                .for_each(chunk, &|_| true, &numeric, &mut |t: Table| {
                    lines.extend_from_slice(t.lines());
                    notes.extend(t.text("note")?);
                    raw.extend((0..t.height()).map(|r| t.raw_cell(r, "v")));
                    Ok::<_, TableError>(ControlFlow::Continue(()))
                })
                .unwrap();
            assert_eq!(lines, whole.lines(), "chunk {chunk}");
            assert_eq!(notes, whole.text("note").unwrap(), "chunk {chunk}");
            let whole_raw: Vec<_> = (0..whole.height())
                .map(|r| whole.raw_cell(r, "v"))
                .collect();
            assert_eq!(raw, whole_raw, "chunk {chunk}");
        }
        assert_eq!(whole.lines(), &[4, 8, 9]);
    }

    #[test]
    fn chunk_errors_name_the_files_lines() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let first = |text: &str| {
            std::fs::write(&path, text).unwrap();
            let t = ChunkedTable::open(&path)?;
            t.for_each(1, &|_| true, &|_| false, &mut |_| {
                Ok::<_, TableError>(ControlFlow::Continue(()))
            })
        };
        let e = first("a,b\n1,2\n\n3\n").unwrap_err().to_string();
        assert!(
            e.ends_with("line 4: 1 fields where the header has 2"),
            "{e}"
        );
        let e = first("# c\na,b\n").unwrap_err().to_string();
        assert!(e.ends_with("line 2: only a header, no data rows"), "{e}");
        let e = first("a,b\n1,\"2\n").unwrap_err().to_string();
        assert!(e.ends_with("line 2: a quoted field is not closed"), "{e}");
        assert!(matches!(first("# only\n"), Err(TableError::Empty { .. })));
        let e = first("a;b\n1;2\n").unwrap_err().to_string();
        assert!(e.contains("semicolon-separated"), "{e}");
        // Comments only after the header, in a chunk of their own.
        let e = first("a,b\n# x\n# y\n").unwrap_err().to_string();
        assert!(e.ends_with("line 1: only a header, no data rows"), "{e}");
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
