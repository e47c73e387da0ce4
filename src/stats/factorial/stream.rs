//! The factorial reader for a file of any length: factor and response columns reduced to the
//! ANOVA's cells ([`crate::stats::anova::Cells`]) while the file streams in chunks of rows, so
//! that memory holds one chunk and the cells, not the observations.
//!
//! This module owns [`read_cells`]. It reads the file three times through
//! [`crate::table::ChunkedTable`] (each chunk read exactly as the whole file would be, with the
//! file's lines):
//! 1. the labels of every factor (each distinct label once, in the order first seen), the
//!    first error of every column, and the exact reference of the responses (the first response
//!    cell that parses), as [`super::from_table`] finds them;
//! 2. each observation's cell and the compensated sum of its cell's responses
//!    ([`CellSums`]), response column after response column (replicates);
//! 3. each observation's deviation from its cell mean ([`CellDeviations`]).
//!
//! Levels come from the distinct labels by the same constructors as the whole-file reader
//! (numeric order, merged spellings, design levels), and the observations are added in the same
//! order, so the cells, and every number of the ANOVA made from them, are those of
//! [`super::read`] followed by [`crate::stats::anova::cells`], bit for bit. The per-observation
//! diagnostics need every observation and use the whole-file reader instead.

use super::FactorialRequest;
use super::{centred_cell, check_request, finite, for_each_cell, parse_number, FactorialError};
use crate::stats::anova::{CellDeviations, CellSums, Cells};
use crate::stats::decimal::{Decimal, Offset};
use crate::stats::factor::FactorColumn;
use crate::stats::StatsError;
use crate::table::{ChunkedTable, Table};
use std::collections::HashMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// Rows read at a time by [`read_cells`] unless the caller says otherwise (about 1 MB of a
/// typical factorial file).
pub const CELL_CHUNK_ROWS: usize = 1 << 16;

/// A factorial file reduced to cells.
#[derive(Debug, Clone)]
pub struct FactorialCells {
    /// The factors' names and levels (their `codes` are empty: the observations are not kept).
    pub factors: Vec<FactorColumn>,
    /// The cells of the centred responses, as [`crate::stats::anova::cells`] forms them.
    pub cells: Cells,
    /// The exact reference subtracted from the responses (the first response cell).
    pub offset: Offset,
    /// Per factor, its level codes in the order they first appear in the file.
    pub first_seen: Vec<Vec<usize>>,
    /// Notes for the reader (labels merged as one number).
    pub notes: Vec<String>,
    /// Seconds spent in the first reading (labels and checks).
    pub read_s: f64,
}

/// One factor's distinct labels in the order first seen, with the first row of each.
#[derive(Debug, Default)]
struct Labels {
    index: HashMap<String, u32>,
    labels: Vec<String>,
    first_row: Vec<usize>,
    first_line: Vec<u64>,
}

impl Labels {
    /// The label's index, adding it when new.
    fn code(&mut self, label: &str, row: usize, line: u64) -> u32 {
        if let Some(&i) = self.index.get(label) {
            return i;
        }
        let i = self.labels.len() as u32;
        self.index.insert(label.to_string(), i);
        self.labels.push(label.to_string());
        self.first_row.push(row);
        self.first_line.push(line);
        i
    }
}

/// Reads the request's columns of the file at `path` into cells, `chunk_rows` rows at a time.
/// The errors are those of [`super::read`] (each names the file, line and column).
pub fn read_cells(
    path: &Path,
    request: &FactorialRequest,
    chunk_rows: usize,
) -> Result<FactorialCells, FactorialError> {
    let started = std::time::Instant::now();
    check_request(request)?;
    if request.responses.is_empty() {
        return Err(FactorialError::NoResponse);
    }
    let table = ChunkedTable::open(path)?;
    let keep = |h: &str| request.reads(h);
    let walk = |f: &mut dyn FnMut(&Table) -> Result<(), FactorialError>| {
        table.for_each(chunk_rows, &keep, &|_| false, &mut |t: Table| {
            f(&t)?;
            Ok::<_, FactorialError>(ControlFlow::Continue(()))
        })
    };
    let scan = scan(&walk, request)?;
    let read_s = started.elapsed().as_secs_f64();
    // A factor's error comes before a response's, as in the whole-file reader.
    first_of(scan.errors.factors)?;
    let (factors, maps, notes) = levels(path, request, &scan.labels)?;
    first_of(scan.errors.responses)?;
    let n_levels: Vec<usize> = factors.iter().map(FactorColumn::n_levels).collect();
    let coder = Coder {
        request,
        labels: &scan.labels,
        maps: &maps,
    };
    let mut sums = CellSums::new(&n_levels);
    for response in &request.responses {
        walk(&mut |t| {
            coder.each(t, response, &scan.offset, &mut |codes, y| {
                sums.add(codes, y);
            })
        })?;
    }
    let mut deviations = sums
        .deviations()
        .expect("a file with a row and a response column has an observation");
    for response in &request.responses {
        walk(&mut |t| {
            coder.each(t, response, &scan.offset, &mut |codes, y| {
                let cell = deviations
                    .cell_of(codes)
                    .expect("the second reading sees the cells of the first");
                deviations.add(cell, y);
            })
        })?;
    }
    let first_seen = maps
        .iter()
        .zip(&n_levels)
        .map(|(map, &l)| {
            let mut seen = vec![false; l];
            map.iter()
                .filter(|&&c| !std::mem::replace(&mut seen[c], true))
                .copied()
                .collect()
        })
        .collect();
    Ok(FactorialCells {
        factors,
        cells: CellDeviations::finish(deviations),
        offset: scan.offset,
        first_seen,
        notes,
        read_s,
    })
}

/// A walk over the file's chunks, calling its argument with each.
type Walk<'a> =
    dyn Fn(&mut dyn FnMut(&Table) -> Result<(), FactorialError>) -> Result<(), FactorialError> + 'a;

/// The factors (names and levels), per factor the level code of each distinct label, the notes.
type Levels = (Vec<FactorColumn>, Vec<Vec<usize>>, Vec<String>);

/// What the first reading found.
struct Scan {
    labels: Vec<Labels>,
    offset: Offset,
    errors: FirstErrors,
}

/// The first error seen in each column (rows in file order).
struct FirstErrors {
    factors: Vec<Option<FactorialError>>,
    responses: Vec<Option<FactorialError>>,
}

/// The first column's error, columns in request order.
fn first_of(errors: Vec<Option<FactorialError>>) -> Result<(), FactorialError> {
    match errors.into_iter().flatten().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Pass 1: every factor's labels, every column's first error, the responses' reference.
fn scan(walk: &Walk<'_>, request: &FactorialRequest) -> Result<Scan, FactorialError> {
    let mut labels: Vec<Labels> = request.factors.iter().map(|_| Labels::default()).collect();
    let mut errors = FirstErrors {
        factors: request.factors.iter().map(|_| None).collect(),
        responses: request.responses.iter().map(|_| None).collect(),
    };
    let mut first: Option<Decimal> = None;
    let mut rows = 0usize;
    walk(&mut |t: &Table| {
        if let Some(name) = request.responses.first() {
            if first.is_none() {
                for_each_cell(t, name, |_, v| {
                    if first.is_none() {
                        first = v.and_then(Decimal::parse).filter(|d| finite(*d));
                    }
                    Ok(())
                })?;
            }
        }
        for ((name, labels), error) in request
            .factors
            .iter()
            .zip(&mut labels)
            .zip(&mut errors.factors)
        {
            for_each_cell(t, name, |row, v| {
                match v.map(str::trim) {
                    Some(s) if !s.is_empty() => {
                        labels.code(s, rows + row, t.line(row));
                    }
                    _ if error.is_none() => {
                        *error = Some(FactorialError::EmptyCell {
                            path: t.path().to_path_buf(),
                            line: t.line(row),
                            column: name.to_string(),
                            what: "every row needs a level",
                        })
                    }
                    _ => {}
                }
                Ok(())
            })?;
        }
        for (name, error) in request.responses.iter().zip(&mut errors.responses) {
            if error.is_some() {
                continue;
            }
            for_each_cell(t, name, |row, v| {
                if error.is_none() {
                    *error = parse_number(t, row, name, v).err();
                }
                Ok(())
            })?;
        }
        rows += t.height();
        Ok(())
    })?;
    Ok(Scan {
        labels,
        offset: first.map(Offset::at).unwrap_or_default(),
        errors,
    })
}

/// The factors' levels from their distinct labels, by the whole-file reader's constructors; per
/// factor the level code of each distinct label; the notes.
fn levels(
    path: &Path,
    request: &FactorialRequest,
    labels: &[Labels],
) -> Result<Levels, FactorialError> {
    let mut factors = Vec::new();
    let mut maps = Vec::new();
    let mut notes = Vec::new();
    for (name, l) in request.factors.iter().zip(labels) {
        let design = request.levels.iter().find(|(n, _)| n == name);
        let distinct = l.labels.iter().map(String::as_str);
        let (mut col, col_notes) = match design {
            Some((_, lv)) => FactorColumn::with_levels_noted(name, distinct, lv)
                .map_err(|e| level_error(path, name, l, e))?,
            None => FactorColumn::from_labels_noted(name, distinct),
        };
        maps.push(std::mem::take(&mut col.codes));
        factors.push(col);
        notes.extend(col_notes);
    }
    Ok((factors, maps, notes))
}

/// A design-level error of the distinct labels, named by the first line of its label.
fn level_error(path: &Path, name: &str, l: &Labels, e: StatsError) -> FactorialError {
    let path: PathBuf = path.to_path_buf();
    match e {
        StatsError::UnknownLevel {
            level,
            expected,
            row,
            ..
        } => FactorialError::UnknownLevel {
            path,
            line: l.first_line[row],
            column: name.to_string(),
            level,
            expected,
        },
        StatsError::EmptyGroup { level, .. } => FactorialError::EmptyLevel {
            path,
            column: name.to_string(),
            level,
        },
        other => FactorialError::EmptyLevel {
            path,
            column: name.to_string(),
            level: other.to_string(),
        },
    }
}

/// Passes 2 and 3: each row's level codes and centred response.
struct Coder<'a> {
    request: &'a FactorialRequest,
    labels: &'a [Labels],
    maps: &'a [Vec<usize>],
}

impl Coder<'_> {
    /// Calls `f(codes, y)` for every row of the chunk, `y` the row's `response` centred on
    /// `offset` exactly as the whole-file reader centres it.
    fn each(
        &self,
        t: &Table,
        response: &str,
        offset: &Offset,
        f: &mut dyn FnMut(&[usize], f64),
    ) -> Result<(), FactorialError> {
        let n = t.height();
        let k = self.request.factors.len();
        let mut codes = vec![0usize; n * k];
        for (j, name) in self.request.factors.iter().enumerate() {
            let (labels, map) = (&self.labels[j], &self.maps[j]);
            for_each_cell(t, name, |row, v| {
                let label = v.map(str::trim).unwrap_or("");
                let i = *labels
                    .index
                    .get(label)
                    .expect("the first reading saw every label");
                codes[row * k + j] = map[i as usize];
                Ok(())
            })?;
        }
        for_each_cell(t, response, |row, v| {
            let y = centred_cell(t, row, response, v, offset)?;
            f(&codes[row * k..(row + 1) * k], y);
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::anova::cells;
    use crate::stats::factorial::read;

    fn request(resp: &[&str], factors: &[&str], levels: &[(&str, &[&str])]) -> FactorialRequest {
        FactorialRequest {
            responses: resp.iter().map(|s| s.to_string()).collect(),
            factors: factors.iter().map(|s| s.to_string()).collect(),
            levels: levels
                .iter()
                .map(|(n, l)| (n.to_string(), l.iter().map(|s| s.to_string()).collect()))
                .collect(),
        }
    }

    /// The streamed cells at every chunk size equal those of the whole-file reader, bit for bit.
    fn same_cells(text: &str, request: &FactorialRequest) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.csv");
        std::fs::write(&path, text).unwrap();
        let (_, whole) = read(&path, request).unwrap();
        let expected = cells(&whole.factors, &whole.y).unwrap();
        let rows = text.lines().count();
        for chunk in 1..=rows + 1 {
            let s = read_cells(&path, request, chunk).unwrap();
            let c = &s.cells;
            assert_eq!(c.levels, expected.levels, "chunk {chunk}");
            assert_eq!(c.count, expected.count, "chunk {chunk}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&c.mean), bits(&expected.mean), "chunk {chunk}");
            assert_eq!(bits(&c.within), bits(&expected.within), "chunk {chunk}");
            assert_eq!(c.sst.to_bits(), expected.sst.to_bits(), "chunk {chunk}");
            assert_eq!(c.grand_mean.to_bits(), expected.grand_mean.to_bits());
            assert_eq!(c.n, expected.n);
            assert_eq!(s.notes, whole.notes);
            for (f, g) in s.factors.iter().zip(&whole.factors) {
                assert_eq!((&f.name, &f.levels), (&g.name, &g.levels));
            }
            assert_eq!(s.offset.value().to_bits(), whole.offset.value().to_bits());
        }
    }

    #[test]
    fn cells_equal_the_whole_file_readers_at_every_chunk_size() {
        // Numeric levels written two ways (1 and 1.0 merge; 10 sorts after 2), text levels in
        // first-seen order, a comment and a blank line mid-file, responses with many digits.
        let text = "a,b,y\n2,x,12.0040\n1,z,12.0041\n# note\n\n1.0,x,11.99999999\n10,z,12.5\n\
                    2,z,12.0040\n1,x,13.25\n10,x,12.125\n";
        same_cells(text, &request(&["y"], &["a", "b"], &[]));
        same_cells(text, &request(&["y"], &["b"], &[]));
    }

    #[test]
    fn replicate_columns_and_design_levels_stream_like_the_whole_file() {
        let text = "a,y1,y2\nlow,1.5,2.25\nhigh,3,4.125\nlow,0.5,2\nhigh,3.75,1\n";
        same_cells(text, &request(&["y1", "y2"], &["a"], &[]));
        same_cells(text, &request(&["y1"], &["a"], &[("a", &["high", "low"])]));
    }

    #[test]
    fn errors_name_the_line_as_the_whole_file_reader_does() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.csv");
        let cases: [(&str, FactorialRequest); 4] = [
            ("a,y\nx,1\nz,\n", request(&["y"], &["a"], &[])),
            ("a,y\nx,1\nz,abc\n", request(&["y"], &["a"], &[])),
            ("a,y\nx,1\n,2\nz,1e400\n", request(&["y"], &["a"], &[])),
            (
                "a,y\nx,1\nq,2\n",
                request(&["y"], &["a"], &[("a", &["x", "z"])]),
            ),
        ];
        for (text, r) in cases {
            std::fs::write(&path, text).unwrap();
            let whole = read(&path, &r).unwrap_err().to_string();
            for chunk in 1..=3 {
                let streamed = read_cells(&path, &r, chunk).unwrap_err().to_string();
                assert_eq!(streamed, whole, "{text:?} chunk {chunk}");
            }
        }
    }
}
