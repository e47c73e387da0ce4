//! The velocity pipeline over a log of any length, in chunks of rows: the memory of one chunk
//! (the duplicate-id check sorts its id hashes in runs on disk, [`super::spill`]) instead of the
//! whole log.
//!
//! This module owns reading a log chunk by chunk ([`LogReader`]) and running the checks of
//! [`super::process`] over it in three passes, each a walk over the chunks:
//! 1. the whole-file accumulators: a hash of every shot id (ids seen twice become candidates;
//!    the hashes are sorted in bounded runs, spilled to a temporary file past 2^20 of them)
//!    and, per lot (nose, material), a count of each distinct mass, which gives the lot's median
//!    exactly as sorting every mass would;
//! 2. the census ([`screen`]): every row's checks and the whole-file reasons, the candidate ids
//!    compared as text, so that the rejected rows and their reasons are known before a shot is
//!    printed;
//! 3. the good shots in file order ([`for_each_good`]), for a printer that writes as it goes.
//!
//! Each row's reasons come in the order of [`super::process::process`] (row checks, duplicate
//! id, mass off its lot, level not in the design), so the rejects and the good shots are those of
//! the one-chunk pipeline bit for bit, whatever the chunk size. It does not print: warnings go to
//! a callback, the shots to the caller's closure.

use super::checks::{self, RejectReason};
use super::join::level_key;
use super::outcome::log_outcome_warnings;
use super::process::{check_row, GoodShot, Reject, RowOutcome, VelocityOptions};
use super::schema::{self, Cell, ColumnMap, LogColumns, ShotLog};
use super::spill::{RepeatedHashes, MAX_RUN};
use super::DataError;
use crate::table::{ChunkedTable, Table, TextColumn};
use polars::prelude::{PlHashMap, PlHashSet, PlRandomState};
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;

/// Rows per chunk unless the caller says otherwise (about 25 MB of a typical CSV log).
pub const DEFAULT_CHUNK_ROWS: usize = 1 << 18;

/// What [`LogReader::for_each_chunk`] calls with each chunk and the index of its first row.
pub type ChunkVisitor<'a> = dyn FnMut(&ShotLog, usize) -> Result<ControlFlow<()>, DataError> + 'a;

/// A timer log opened to be read in chunks of rows as canonical [`ShotLog`]s.
#[derive(Debug)]
pub struct LogReader {
    table: ChunkedTable,
    map: ColumnMap,
    chunk_rows: usize,
    columns: LogColumns,
}

impl LogReader {
    /// Opens the log at `path` (CSV or Parquet) to be read `chunk_rows` rows at a time.
    pub fn open(path: &Path, map: &ColumnMap, chunk_rows: usize) -> Result<Self, DataError> {
        Ok(Self {
            table: ChunkedTable::open(path)?,
            map: map.clone(),
            chunk_rows: chunk_rows.max(1),
            columns: LogColumns::new(map),
        })
    }

    /// The log file.
    pub fn path(&self) -> &Path {
        self.table.path()
    }

    /// The first chunk as a log: the schema's checks (shot id, timing layout) and the columns
    /// the log has.
    pub fn first_chunk(&self) -> Result<ShotLog, DataError> {
        let mut first = None;
        self.for_each_chunk(&mut |log, _| {
            first = Some(log.clone());
            Ok(ControlFlow::Break(()))
        })?;
        first.ok_or_else(|| DataError::Schema {
            path: self.path().to_path_buf(),
            message: "no data rows".into(),
        })
    }

    /// Calls `f` with each chunk as a log (its rows numbered from 0, its lines those of the
    /// file) and the index in the file of the chunk's first row, in file order.
    pub fn for_each_chunk(&self, f: &mut ChunkVisitor<'_>) -> Result<(), DataError> {
        let mut offset = 0usize;
        self.table.for_each(
            self.chunk_rows,
            &|h| self.columns.keep(h),
            &|h| self.columns.numeric(h),
            &mut |table: Table| {
                let log = schema::log_from_table(&table, &self.map)?;
                let flow = f(&log, offset)?;
                offset += log.height();
                Ok(flow)
            },
        )
    }

    /// Calls `f` with the columns the whole-file checks need (shot id, nose, material, mass) of
    /// each chunk and the index of its first row.
    fn for_each_check_chunk(
        &self,
        f: &mut dyn FnMut(&CheckColumns, usize),
    ) -> Result<(), DataError> {
        let only = LogColumns::only(&self.map, &["shot_id", "nose", "material", "mass_g"]);
        let mut offset = 0usize;
        self.table.for_each(
            self.chunk_rows,
            &|h| only.keep(h),
            &|h| only.numeric(h),
            &mut |table: Table| -> Result<ControlFlow<()>, DataError> {
                let columns = CheckColumns::read(&table, &self.map)?;
                f(&columns, offset);
                offset += table.height();
                Ok(ControlFlow::Continue(()))
            },
        )
    }
}

/// The columns of one chunk that the whole-file checks read.
struct CheckColumns {
    shot_id: TextColumn,
    nose: Option<TextColumn>,
    material: Option<TextColumn>,
    mass_g: Option<Vec<Cell>>,
}

impl CheckColumns {
    /// Reads them from a chunk, as [`schema::log_from_table`] reads them.
    fn read(table: &Table, map: &ColumnMap) -> Result<Self, DataError> {
        let text = |name: &str| -> Result<Option<TextColumn>, DataError> {
            let header = map.header_for(name);
            if table.has_column(header) {
                Ok(Some(table.text_column(header)?))
            } else {
                Ok(None)
            }
        };
        Ok(Self {
            shot_id: text("shot_id")?.unwrap_or_default(),
            nose: text("nose")?,
            material: text("material")?,
            mass_g: schema::numeric(table, map, "mass_g")?,
        })
    }
}

/// The order of `f64::total_cmp` as an integer key (so counts of equal masses sort as the
/// masses would).
fn total_order_key(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ ((((bits >> 63) as u64) >> 1) as i64)
}

/// One lot's masses: how often each distinct value occurs, and the lot as written on its first
/// row with a mass.
#[derive(Debug, Default)]
struct Lot {
    name: String,
    count: usize,
    masses: BTreeMap<i64, (f64, usize)>,
}

impl Lot {
    /// The median of the lot's masses, as [`checks::median`] of them all gives it.
    fn median(&self) -> f64 {
        let n = self.count;
        let at = |k: usize| -> f64 {
            let mut seen = 0;
            for &(value, count) in self.masses.values() {
                seen += count;
                if k < seen {
                    return value;
                }
            }
            f64::NAN
        };
        if n % 2 == 1 {
            at(n / 2)
        } else {
            0.5 * (at(n / 2 - 1) + at(n / 2))
        }
    }
}

/// Codes of the normalised levels of nose and material ([`level_key`]), the same across chunks.
#[derive(Debug, Default)]
struct LotCodes {
    nose: PlHashMap<String, u32>,
    material: PlHashMap<String, u32>,
}

impl LotCodes {
    /// The code of each row's level in `column` (every row 0 when the log lacks the column).
    fn codes(
        table: &mut PlHashMap<String, u32>,
        column: Option<&TextColumn>,
        rows: usize,
    ) -> Vec<u32> {
        let Some(column) = column else {
            return vec![0; rows];
        };
        let mut raw: PlHashMap<Option<&str>, u32> = PlHashMap::default();
        column
            .iter()
            .map(|v| {
                *raw.entry(v).or_insert_with(|| {
                    let key = v.map(level_key).unwrap_or_default();
                    let next = table.len() as u32;
                    *table.entry(key).or_insert(next)
                })
            })
            .collect()
    }
}

/// What the first pass learnt about the whole file.
struct FileFacts {
    /// Hashes of ids that occur on more than one row (a candidate may still be a collision).
    repeated: PlHashSet<u64>,
    /// The lots big enough to check: (nose code, material code) -> (median, name).
    lots: PlHashMap<(u32, u32), (f64, String)>,
    codes: LotCodes,
    hasher: PlRandomState,
}

/// Pass 1: id hashes and lot mass counts over every chunk.
fn file_facts(reader: &LogReader, options: &VelocityOptions) -> Result<FileFacts, DataError> {
    use std::hash::BuildHasher;
    let hasher = PlRandomState::default();
    let mut hashes = RepeatedHashes::new(reader.chunk_rows.saturating_mul(4).min(MAX_RUN));
    let mut spill_error: Option<crate::io::IoError> = None;
    let mut codes = LotCodes::default();
    let mut lots: PlHashMap<(u32, u32), Lot> = PlHashMap::default();
    reader.for_each_check_chunk(&mut |c, _| {
        let rows = c.shot_id.len();
        for id in c.shot_id.iter().flatten() {
            if spill_error.is_none() {
                spill_error = hashes.push(hasher.hash_one(id)).err();
            }
        }
        let Some(masses) = &c.mass_g else { return };
        let noses = LotCodes::codes(&mut codes.nose, c.nose.as_ref(), rows);
        let materials = LotCodes::codes(&mut codes.material, c.material.as_ref(), rows);
        for (row, cell) in masses.iter().enumerate() {
            let Some(m) = cell.value().filter(|m| m.is_finite()) else {
                continue;
            };
            let lot = lots.entry((noses[row], materials[row])).or_default();
            if lot.count == 0 {
                let part = |col: &Option<TextColumn>| {
                    col.as_ref()
                        .and_then(|c| c.get(row))
                        .unwrap_or("?")
                        .to_string()
                };
                lot.name = format!("{}/{}", part(&c.nose), part(&c.material));
            }
            lot.count += 1;
            lot.masses.entry(total_order_key(m)).or_insert((m, 0)).1 += 1;
        }
    })?;
    if let Some(e) = spill_error {
        return Err(e.into());
    }
    let repeated = hashes.finish()?;
    let lots = lots
        .into_iter()
        .filter(|(_, lot)| lot.count >= options.checks.min_lot_size)
        .map(|(key, lot)| (key, (lot.median(), lot.name)))
        .collect();
    Ok(FileFacts {
        repeated,
        lots,
        codes,
        hasher,
    })
}

/// The rejected rows of a whole log and how many rows it has, from [`screen`].
#[derive(Debug, Clone, Default)]
pub struct Screened {
    /// Rejected rows in file order, `row` counted over the whole file.
    pub rejected: Vec<Reject>,
    /// Rows in the log.
    pub rows: usize,
}

impl Screened {
    /// Number of good shots.
    pub fn good(&self) -> usize {
        self.rows - self.rejected.len()
    }
}

/// A row whose id hash was seen twice: decided once every such row is known.
struct Candidate {
    row: usize,
    line: u64,
    id: String,
    outcome: RowOutcome,
    later: Vec<RejectReason>,
}

/// The whole-file reasons of one chunk other than duplicates (mass off its lot, then a level
/// the design lacks), per row of the chunk.
fn chunk_file_reasons(
    log: &ShotLog,
    facts: &mut FileFacts,
    options: &VelocityOptions,
) -> Vec<Vec<RejectReason>> {
    let n = log.height();
    let mut reasons: Vec<Vec<RejectReason>> = vec![Vec::new(); n];
    if let Some(masses) = log.number_column("mass_g") {
        let noses = LotCodes::codes(&mut facts.codes.nose, log.text_column("nose"), n);
        let materials = LotCodes::codes(&mut facts.codes.material, log.text_column("material"), n);
        for (row, cell) in masses.iter().enumerate() {
            let Some(m) = cell.value().filter(|m| m.is_finite()) else {
                continue;
            };
            let Some((med, name)) = facts.lots.get(&(noses[row], materials[row])) else {
                continue;
            };
            if (m - med).abs() > options.checks.mass_tol_pct / 100.0 * med.abs() {
                reasons[row].push(RejectReason::MassOffLot {
                    mass_g: m,
                    lot_median_g: *med,
                    tol_pct: options.checks.mass_tol_pct,
                    lot: name.clone(),
                });
            }
        }
    }
    if let Some(levels) = &options.levels {
        for (row, reason) in checks::levels_not_in_design(log, levels) {
            reasons[row].push(reason);
        }
    }
    reasons
}

/// The row checks of a chunk, in parallel, in row order.
fn chunk_outcomes(log: &ShotLog, options: &VelocityOptions) -> Vec<RowOutcome> {
    use rayon::prelude::*;
    let numeric: Vec<(&str, &[Cell])> = log
        .numbers
        .iter()
        .map(|(k, v)| (*k, v.as_slice()))
        .collect();
    (0..log.height())
        .into_par_iter()
        .with_min_len(4096)
        .map(|row| check_row(log, options, &numeric, row))
        .collect()
}

/// Passes 1 and 2: every row checked, the whole-file checks included; returns the rejected
/// rows. `warn` receives each unknown outcome word's warning (file and line) in file order.
pub fn screen(
    reader: &LogReader,
    options: &VelocityOptions,
    warn: &mut dyn FnMut(String),
) -> Result<Screened, DataError> {
    use std::hash::BuildHasher;
    let mut facts = file_facts(reader, options)?;
    let mut rejected: Vec<Reject> = Vec::new();
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut rows = 0usize;
    reader.for_each_chunk(&mut |log, offset| {
        let outcomes = chunk_outcomes(log, options);
        let mut file_reasons = chunk_file_reasons(log, &mut facts, options);
        for warning in log_outcome_warnings(log) {
            warn(warning);
        }
        for (row, outcome) in outcomes.into_iter().enumerate() {
            let later = std::mem::take(&mut file_reasons[row]);
            let id = log.shot_id.get(row);
            if let Some(id) = id.filter(|id| facts.repeated.contains(&facts.hasher.hash_one(id))) {
                candidates.push(Candidate {
                    row: offset + row,
                    line: log.lines[row],
                    id: id.to_string(),
                    outcome,
                    later,
                });
                continue;
            }
            let reasons = match outcome {
                RowOutcome::Good(_) if later.is_empty() => continue,
                RowOutcome::Good(_) => later,
                RowOutcome::Rejected(mut reasons) => {
                    reasons.extend(later);
                    reasons
                }
            };
            rejected.push(Reject {
                row: offset + row,
                line: log.lines[row],
                shot_id: id.map(str::to_string),
                reasons,
            });
        }
        rows += log.height();
        Ok(ControlFlow::Continue(()))
    })?;
    let decided = decide_candidates(candidates);
    Ok(Screened {
        rejected: merge_by_row(rejected, decided),
        rows,
    })
}

/// The candidates' rejects: ids compared as text (equal hashes of different ids are not
/// duplicates), every line of a repeated id in each of its rows' reasons.
fn decide_candidates(candidates: Vec<Candidate>) -> Vec<Reject> {
    let mut lines_of: BTreeMap<&str, Vec<u64>> = BTreeMap::new();
    for c in &candidates {
        lines_of.entry(c.id.as_str()).or_default().push(c.line);
    }
    let lines_of: BTreeMap<String, Vec<u64>> = lines_of
        .into_iter()
        .filter(|(_, lines)| lines.len() > 1)
        .map(|(id, lines)| (id.to_string(), lines))
        .collect();
    candidates
        .into_iter()
        .filter_map(|c| {
            let mut reasons = match c.outcome {
                RowOutcome::Good(_) => Vec::new(),
                RowOutcome::Rejected(reasons) => reasons,
            };
            if let Some(lines) = lines_of.get(&c.id) {
                reasons.push(RejectReason::DuplicateShotId {
                    shot_id: c.id.clone(),
                    lines: lines.clone(),
                });
            }
            reasons.extend(c.later);
            (!reasons.is_empty()).then_some(Reject {
                row: c.row,
                line: c.line,
                shot_id: Some(c.id),
                reasons,
            })
        })
        .collect()
}

/// Two lists of rejects in row order merged into one.
fn merge_by_row(a: Vec<Reject>, b: Vec<Reject>) -> Vec<Reject> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let mut b = b.into_iter().peekable();
    for r in a {
        while let Some(x) = b.next_if(|x| x.row < r.row) {
            out.push(x);
        }
        out.push(r);
    }
    out.extend(b);
    out
}

/// Pass 3: calls `f` with every good shot in file order and the chunk it is in (the shot's
/// `row` indexes the chunk, for the log's other columns).
pub fn for_each_good<E: From<DataError>>(
    reader: &LogReader,
    options: &VelocityOptions,
    screened: &Screened,
    f: &mut dyn FnMut(&ShotLog, &GoodShot) -> Result<(), E>,
) -> Result<(), E> {
    let mut rejected = screened.rejected.iter().map(|r| r.row).peekable();
    let mut failed: Option<E> = None;
    reader.for_each_chunk(&mut |log, offset| {
        let outcomes = chunk_outcomes(log, options);
        for (row, outcome) in outcomes.into_iter().enumerate() {
            if rejected.next_if_eq(&(offset + row)).is_some() {
                continue;
            }
            let RowOutcome::Good(shot) = outcome else {
                unreachable!("a row the census passed fails its own checks on a second reading");
            };
            if let Err(e) = f(log, &shot) {
                failed = Some(e);
                return Ok(ControlFlow::Break(()));
            }
        }
        Ok(ControlFlow::Continue(()))
    })?;
    failed.map_or(Ok(()), Err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::process::process;
    use crate::data::schema::read_log;

    /// The one-chunk pipeline and the streamed one at every chunk size from 1 to `rows + 1`
    /// give the same rejects (reasons and lines) and the same good shots.
    fn same_at_every_chunk_size(text: &str, options: &VelocityOptions) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.csv");
        std::fs::write(&path, text).unwrap();
        let map = ColumnMap::default();
        let log = read_log(&path, &map).unwrap();
        let whole = process(&log, options);
        for chunk in 1..=log.height() + 1 {
            let reader = LogReader::open(&path, &map, chunk).unwrap();
            let screened = screen(&reader, options, &mut |_| {}).unwrap();
            assert_eq!(screened.rejected, whole.rejected, "chunk {chunk}");
            let mut shots = Vec::new();
            for_each_good::<DataError>(&reader, options, &screened, &mut |_, s| {
                shots.push((s.line, s.velocity_m_s, s.impact_velocity_m_s));
                Ok(())
            })
            .unwrap();
            let expected: Vec<_> = whole
                .shots
                .iter()
                .map(|s| (s.line, s.velocity_m_s, s.impact_velocity_m_s))
                .collect();
            assert_eq!(shots, expected, "chunk {chunk}");
        }
    }

    #[test]
    fn duplicates_lots_and_row_reasons_across_chunk_boundaries() {
        // A repeated far apart and three times (once on a row that fails its own checks), B
        // twice, a mass off its lot of five (median 80), a comment and a blank line mid-file, a
        // quoted field over two lines, a row without an id.
        let text = "# log\nshot_id,nose,material,mass_g,spacing_m,interval_us,notes\n\
            A,ogive,steel,80,1,1250,\nB,ogive,steel,80.1,1,1250,\nC,ogive,steel,86,1,1250,\n\
            # a note\n\nD,OGIVE,Steel,79.9,1,1250,\"two\nlines\"\nA,ogive,steel,80,1,0,\n\
            E,flat,steel,50,1,1250,\n,ogive,steel,80,1,1250,\nB,flat,steel,50,1,1250,\n\
            A,ogive,steel,80,1,1300,\n";
        same_at_every_chunk_size(text, &VelocityOptions::default());
    }

    #[test]
    fn lot_median_from_counts_is_the_sorted_median() {
        let mut lot = Lot::default();
        for m in [3.0, -0.0, 0.0, 2.0, 2.0, 7.5] {
            lot.count += 1;
            lot.masses.entry(total_order_key(m)).or_insert((m, 0)).1 += 1;
        }
        assert_eq!(
            lot.median(),
            checks::median(&[3.0, -0.0, 0.0, 2.0, 2.0, 7.5])
        );
        lot.count += 1;
        lot.masses
            .entry(total_order_key(-1.0))
            .or_insert((-1.0, 0))
            .1 += 1;
        // Sorted: -1, -0, 0, 2, 2, 3, 7.5; the fourth of seven is 2.
        assert_eq!(lot.median(), 2.0);
        assert_eq!(
            lot.median(),
            checks::median(&[3.0, -0.0, 0.0, 2.0, 2.0, 7.5, -1.0])
        );
    }

    #[test]
    fn a_parquet_log_streams_like_its_csv() {
        use polars::prelude::Column;
        let (_dir, path) = crate::data::schema::parquet_log_file(vec![
            Column::new("shot_id".into(), ["A", "B", "A"]),
            Column::new("spacing_m".into(), [1.0f64, 1.0, 1.0]),
            Column::new("interval_us".into(), [Some(1250.0f64), None, Some(1000.0)]),
        ]);
        let map = ColumnMap::default();
        let whole = process(&read_log(&path, &map).unwrap(), &VelocityOptions::default());
        for chunk in 1..=3 {
            let reader = LogReader::open(&path, &map, chunk).unwrap();
            let s = screen(&reader, &VelocityOptions::default(), &mut |_| {}).unwrap();
            assert_eq!(s.rejected, whole.rejected, "chunk {chunk}");
            assert_eq!(s.rows, 3);
        }
    }
}
