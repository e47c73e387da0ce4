//! Running one shard: its cells in order, a batch of cells at a time, every sample of a batch in
//! parallel on rayon's pool (all cores unless `RAYON_NUM_THREADS` says otherwise), each batch
//! appended to the part as one row group before the next starts, so memory stays flat however
//! large the sweep. A part already complete for the same spec hash is skipped, so a failed
//! Slurm task can be resubmitted alone.

use super::model::{self as adapter, CellModel};
use super::parts::{self, CellSummary, PartWriter, SampleRow};
use super::streams;
use super::types::{Keep, Sweep};
use super::{Shard, SweepError};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Samples per batch (row group) at least; a batch holds whole cells.
pub const BATCH_SAMPLES: u64 = 4096;

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// The part.
    pub path: PathBuf,
    /// True when a complete part of the same spec was already there.
    pub skipped: bool,
    /// Cells `[lo, hi)` of the shard.
    pub cells: (u64, u64),
    /// Trajectories simulated (0 when skipped).
    pub trajectories: u64,
    /// Wall time, s.
    pub seconds: f64,
}

/// Checks for an existing part of `shard` in `dir`: Some(path) when it is complete and of the
/// same spec; an error when it belongs to another spec.
pub fn existing_part(
    sweep: &Sweep,
    shard: Shard,
    dir: &Path,
) -> Result<Option<PathBuf>, SweepError> {
    let path = dir.join(parts::part_name(shard));
    if !path.exists() {
        return Ok(None);
    }
    let meta = parts::read_meta(&path)?;
    if meta.hash != sweep.hash() {
        return Err(SweepError::Parts(format!(
            "{} is a part of another spec (hash {}, this spec's is {}): use another --out \
             folder or remove it",
            path.display(),
            meta.hash,
            sweep.hash()
        )));
    }
    Ok(Some(path))
}

fn simulate_batch(
    sweep: &Sweep,
    cells: std::ops::Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<SampleRow>, SweepError> {
    let models: Vec<CellModel> = cells
        .clone()
        .into_par_iter()
        .map(|c| {
            CellModel::new(&sweep.cell_inputs(c), &sweep.params).map_err(|e| SweepError::Sample {
                cell: c,
                sample: 0,
                message: e.to_string(),
            })
        })
        .collect::<Result<_, _>>()?;
    let first = cells.start;
    let jobs: Vec<(u64, u64)> = cells
        .flat_map(|c| (0..sweep.samples).map(move |k| (c, k)))
        .collect();
    jobs.par_iter()
        .map(|&(cell, sample)| {
            let model = &models[(cell - first) as usize];
            let nominal = sweep.cell_inputs(cell);
            let inp = streams::draw(sweep.seed, cell, sample, &nominal, &sweep.scatter);
            let shot = model.shoot(&inp).map_err(|e| {
                if adapter::is_input_error(&e) {
                    SweepError::Sample {
                        cell,
                        sample,
                        message: e.to_string(),
                    }
                } else {
                    SweepError::Internal(format!("cell {cell}, sample {sample}: {e}"))
                }
            })?;
            progress(1);
            let drawn = sweep
                .scatter
                .iter()
                .map(|s| inp.get(s.input).expect("a scattered input has a value"))
                .collect();
            Ok(SampleRow {
                cell,
                sample,
                drawn,
                shot,
            })
        })
        .collect()
}

fn batch_frame(
    sweep: &Sweep,
    rows: &[SampleRow],
) -> Result<polars::prelude::DataFrame, SweepError> {
    match sweep.keep {
        Keep::Samples => parts::samples_frame(sweep, rows),
        Keep::Summary => {
            let mut cells = Vec::new();
            let mut sums = Vec::new();
            for chunk in rows.chunk_by(|a, b| a.cell == b.cell) {
                cells.push(chunk[0].cell);
                sums.push(CellSummary::of(chunk.iter().map(|r| {
                    (r.shot.ricochet, r.shot.depth_m, r.shot.exit_angle_deg)
                })));
            }
            parts::summary_frame(sweep, &cells, &sums)
        }
    }
}

/// Runs `shard` of `sweep` into `dir`; `progress` is told of every finished trajectory.
pub fn run(
    sweep: &Sweep,
    shard: Shard,
    dir: &Path,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunReport, SweepError> {
    let start = Instant::now();
    let (lo, hi) = shard.cells(sweep.cells());
    if let Some(path) = existing_part(sweep, shard, dir)? {
        return Ok(RunReport {
            path,
            skipped: true,
            cells: (lo, hi),
            trajectories: 0,
            seconds: start.elapsed().as_secs_f64(),
        });
    }
    let per_batch = BATCH_SAMPLES.div_ceil(sweep.samples).max(1);
    let mut writer = PartWriter::create(dir, sweep, shard)?;
    let mut cell = lo;
    while cell < hi {
        let end = (cell + per_batch).min(hi);
        let rows = match simulate_batch(sweep, cell..end, progress) {
            Ok(r) => r,
            Err(e) => {
                writer.abandon();
                return Err(e);
            }
        };
        let frame = batch_frame(sweep, &rows)?;
        if let Err(e) = writer.write(&frame) {
            writer.abandon();
            return Err(e);
        }
        cell = end;
    }
    let path = writer.finish()?;
    Ok(RunReport {
        path,
        skipped: false,
        cells: (lo, hi),
        trajectories: (hi - lo) * sweep.samples,
        seconds: start.elapsed().as_secs_f64(),
    })
}
