//! Part files: one Parquet file per shard, `part-IIIII-of-NNNNN.parquet`, written row group by
//! row group as the shard fills (memory stays flat) into a temporary file that is renamed into
//! place when the shard is complete. The file's key-value metadata carries the spec hash, the
//! shard, its cells and the sweep's canonical JSON. Owns the column layout of parts and the
//! per-cell summary both the runner and the merge compute.

use super::model::ShotResult;
use super::types::{Input, Keep, Level, Sweep};
use super::{Shard, SweepError};
use crate::stats::sum::NeumaierSum;
use polars::io::parquet::write::{BatchedWriter, KeyValueMetadata};
use polars::prelude::*;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Metadata key of the spec hash.
pub const KEY_HASH: &str = "ricochet.sweep.spec_hash";
/// Metadata key of the shard (`I/N`).
pub const KEY_SHARD: &str = "ricochet.sweep.shard";
/// Metadata key of the shard's cells (`lo-hi`, half open).
pub const KEY_CELLS: &str = "ricochet.sweep.cells";
/// Metadata key of the sweep's canonical JSON.
pub const KEY_SPEC: &str = "ricochet.sweep.spec";

/// The file name of a shard's part.
pub fn part_name(shard: Shard) -> String {
    format!("part-{:05}-of-{:05}.parquet", shard.index, shard.count)
}

/// One simulated sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRow {
    /// Cell index.
    pub cell: u64,
    /// Sample index in the cell.
    pub sample: u64,
    /// Drawn value of each scattered input, in the sweep's scatter order.
    pub drawn: Vec<f64>,
    /// What the shot did.
    pub shot: ShotResult,
}

/// Per-cell summary: counts and compensated means, in sample order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellSummary {
    /// Samples.
    pub n_samples: u64,
    /// Ricochets among them.
    pub n_ricochet: u64,
    /// Mean greatest depth of every sample, m.
    pub mean_depth_m: f64,
    /// Ricochets that left the target with an exit angle.
    pub n_exit_angle: u64,
    /// Mean exit angle of those, deg (None when there is none).
    pub mean_exit_angle_deg: Option<f64>,
}

impl CellSummary {
    /// Summarises `(ricochet, depth_m, exit_angle_deg)` of a cell's samples, in sample order.
    pub fn of(samples: impl IntoIterator<Item = (bool, f64, Option<f64>)>) -> CellSummary {
        let (mut n, mut r, mut ne) = (0u64, 0u64, 0u64);
        let (mut depth, mut angle) = (NeumaierSum::new(), NeumaierSum::new());
        for (ric, d, a) in samples {
            n += 1;
            depth.add(d);
            if ric {
                r += 1;
                if let Some(a) = a {
                    ne += 1;
                    angle.add(a);
                }
            }
        }
        CellSummary {
            n_samples: n,
            n_ricochet: r,
            mean_depth_m: depth.total() / n as f64,
            n_exit_angle: ne,
            mean_exit_angle_deg: (ne > 0).then(|| angle.total() / ne as f64),
        }
    }
}

/// The grid-axis columns of `cells`: text axes as strings, numeric ones as f64.
pub fn axis_columns(sweep: &Sweep, cells: &[u64]) -> Vec<Column> {
    let mut cols = Vec::new();
    for (k, axis) in sweep.axes.iter().enumerate() {
        let name = axis.input.name();
        let level = |c: &u64| &axis.levels[sweep.level_indices(*c)[k]];
        if axis.input.is_text() {
            let v: Vec<String> = cells
                .iter()
                .map(|c| match level(c) {
                    Level::Text(s) => s.clone(),
                    Level::Num(x) => x.to_string(),
                })
                .collect();
            cols.push(Column::new(name.into(), v));
        } else {
            let v: Vec<f64> = cells
                .iter()
                .map(|c| level(c).num().expect("numeric axis"))
                .collect();
            cols.push(Column::new(name.into(), v));
        }
    }
    cols
}

/// Name of the column holding a scattered input's drawn value.
pub fn drawn_name(input: Input) -> String {
    format!("drawn_{}", input.name())
}

/// The frame of sample rows (keep = samples).
pub fn samples_frame(sweep: &Sweep, rows: &[SampleRow]) -> Result<DataFrame, SweepError> {
    let cells: Vec<u64> = rows.iter().map(|r| r.cell).collect();
    let mut cols = vec![Column::new("cell".into(), cells.clone())];
    cols.push(Column::new(
        "sample".into(),
        rows.iter().map(|r| r.sample).collect::<Vec<u64>>(),
    ));
    cols.extend(axis_columns(sweep, &cells));
    for (k, sc) in sweep.scatter.iter().enumerate() {
        let v: Vec<f64> = rows.iter().map(|r| r.drawn[k]).collect();
        cols.push(Column::new(drawn_name(sc.input).into(), v));
    }
    let outcome: Vec<&str> = rows.iter().map(|r| r.shot.outcome).collect();
    cols.push(Column::new("outcome".into(), outcome));
    let ric: Vec<bool> = rows.iter().map(|r| r.shot.ricochet).collect();
    cols.push(Column::new("ricochet".into(), ric));
    let depth: Vec<f64> = rows.iter().map(|r| r.shot.depth_m).collect();
    cols.push(Column::new("depth_m".into(), depth));
    let ev: Vec<f64> = rows.iter().map(|r| r.shot.exit_velocity_m_s).collect();
    cols.push(Column::new("exit_velocity_m_s".into(), ev));
    let ea: Vec<Option<f64>> = rows.iter().map(|r| r.shot.exit_angle_deg).collect();
    cols.push(Column::new("exit_angle_deg".into(), ea));
    DataFrame::new_infer_height(cols).map_err(SweepError::internal)
}

/// The summary columns of `sums` (one per cell, in order).
pub fn summary_columns(sums: &[CellSummary]) -> Vec<Column> {
    vec![
        Column::new(
            "n_samples".into(),
            sums.iter().map(|s| s.n_samples).collect::<Vec<u64>>(),
        ),
        Column::new(
            "n_ricochet".into(),
            sums.iter().map(|s| s.n_ricochet).collect::<Vec<u64>>(),
        ),
        Column::new(
            "mean_depth_m".into(),
            sums.iter().map(|s| s.mean_depth_m).collect::<Vec<f64>>(),
        ),
        Column::new(
            "n_exit_angle".into(),
            sums.iter().map(|s| s.n_exit_angle).collect::<Vec<u64>>(),
        ),
        Column::new(
            "mean_exit_angle_deg".into(),
            sums.iter()
                .map(|s| s.mean_exit_angle_deg)
                .collect::<Vec<Option<f64>>>(),
        ),
    ]
}

/// The frame of per-cell summaries (keep = summary).
pub fn summary_frame(
    sweep: &Sweep,
    cells: &[u64],
    sums: &[CellSummary],
) -> Result<DataFrame, SweepError> {
    let mut cols = vec![Column::new("cell".into(), cells.to_vec())];
    cols.extend(axis_columns(sweep, cells));
    cols.extend(summary_columns(sums));
    DataFrame::new_infer_height(cols).map_err(SweepError::internal)
}

/// The (empty) frame of a part of `sweep`, which fixes its schema.
pub fn empty_part(sweep: &Sweep) -> Result<DataFrame, SweepError> {
    match sweep.keep {
        Keep::Samples => samples_frame(sweep, &[]),
        Keep::Summary => summary_frame(sweep, &[], &[]),
    }
}

/// What a part's metadata says.
#[derive(Debug, Clone, PartialEq)]
pub struct PartMeta {
    /// The file.
    pub path: PathBuf,
    /// Spec hash.
    pub hash: String,
    /// Shard.
    pub shard: Shard,
    /// Its cells `[lo, hi)`.
    pub cells: (u64, u64),
    /// The sweep's canonical JSON.
    pub spec_json: String,
}

/// The key-value metadata of a Parquet file.
pub fn key_values(path: &Path) -> Result<Vec<(String, String)>, SweepError> {
    let err = |m: String| SweepError::File {
        path: path.to_path_buf(),
        message: m,
    };
    let file = File::open(path).map_err(|e| err(format!("cannot open: {e}")))?;
    let mut reader = ParquetReader::new(file);
    let md = reader
        .get_metadata()
        .map_err(|e| err(format!("not a readable Parquet file: {e}")))?;
    Ok(md
        .key_value_metadata()
        .iter()
        .flatten()
        .filter_map(|kv| kv.value.as_ref().map(|v| (kv.key.clone(), v.clone())))
        .collect())
}

/// Reads a part's metadata; a Parquet file without it is not a sweep part.
pub fn read_meta(path: &Path) -> Result<PartMeta, SweepError> {
    let kv = key_values(path)?;
    let get = |k: &str| kv.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
    let not_part = |what: &str| {
        SweepError::Parts(format!(
            "{}: not a sweep part (its Parquet metadata has no {what})",
            path.display()
        ))
    };
    let hash = get(KEY_HASH).ok_or_else(|| not_part(KEY_HASH))?;
    let shard_text = get(KEY_SHARD).ok_or_else(|| not_part(KEY_SHARD))?;
    let shard = Shard::parse(&shard_text).map_err(|_| not_part("valid shard"))?;
    let cells_text = get(KEY_CELLS).ok_or_else(|| not_part(KEY_CELLS))?;
    let cells = cells_text
        .split_once('-')
        .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        .ok_or_else(|| not_part("valid cell range"))?;
    let spec_json = get(KEY_SPEC).ok_or_else(|| not_part(KEY_SPEC))?;
    Ok(PartMeta {
        path: path.to_path_buf(),
        hash,
        shard,
        cells,
        spec_json,
    })
}

/// A part being written: row groups go straight to a temporary file beside the part.
pub struct PartWriter {
    writer: BatchedWriter<File>,
    tmp: PathBuf,
    path: PathBuf,
}

impl PartWriter {
    /// Starts the part of `shard` of `sweep` in `dir`.
    pub fn create(dir: &Path, sweep: &Sweep, shard: Shard) -> Result<PartWriter, SweepError> {
        let path = dir.join(part_name(shard));
        let tmp = dir.join(format!(".{}.tmp-{}", part_name(shard), std::process::id()));
        let werr = |source| {
            SweepError::Io(crate::io::IoError::Write {
                path: path.clone(),
                source,
            })
        };
        std::fs::create_dir_all(dir).map_err(werr)?;
        let file = File::create(&tmp).map_err(werr)?;
        let (lo, hi) = shard.cells(sweep.cells());
        let kv = KeyValueMetadata::from_static(vec![
            (KEY_HASH.to_string(), sweep.hash()),
            (KEY_SHARD.to_string(), shard.to_string()),
            (KEY_CELLS.to_string(), format!("{lo}-{hi}")),
            (KEY_SPEC.to_string(), sweep.canonical_json()),
        ]);
        let schema = empty_part(sweep)?.schema().as_ref().clone();
        let writer = ParquetWriter::new(file)
            .with_key_value_metadata(Some(kv))
            .batched(&schema)
            .map_err(SweepError::internal)?;
        Ok(PartWriter { writer, tmp, path })
    }

    /// Appends one batch of rows as a row group.
    pub fn write(&mut self, frame: &DataFrame) -> Result<(), SweepError> {
        if frame.height() == 0 {
            return Ok(());
        }
        self.writer.write_batch(frame).map_err(SweepError::internal)
    }

    /// Closes the file, flushes it to disk and renames it into place; returns the part's path.
    pub fn finish(self) -> Result<PathBuf, SweepError> {
        self.writer.finish().map_err(SweepError::internal)?;
        let werr = |source| {
            SweepError::Io(crate::io::IoError::Write {
                path: self.path.clone(),
                source,
            })
        };
        File::open(&self.tmp)
            .and_then(|f| f.sync_all())
            .map_err(werr)?;
        std::fs::rename(&self.tmp, &self.path).map_err(werr)?;
        Ok(self.path)
    }

    /// Removes the temporary file of an abandoned part.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.tmp);
    }
}
