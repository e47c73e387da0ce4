//! Merging the parts of a sweep: every `*.parquet` part in a folder is checked (one spec hash,
//! one shard count, every shard once; the offenders are named), scanned with polars' lazy engine,
//! sorted into cell and sample order, and summarised per cell: P(ricochet) with its 95 % Wilson
//! interval, the mean depth and the mean exit angle of the ricochets. The means are compensated
//! sums over the sorted samples (the same code the runner's `keep = "summary"` uses), so the
//! result does not depend on how the sweep was split: polars' own float aggregation adds in an
//! order that follows its chunks.
//!
//! The result has one row per sample carrying its cell's summary (`keep = "samples"`), or one
//! row per cell (`keep = "summary"`), and the sweep's hash and canonical JSON in its metadata.

use super::parts::{self, CellSummary, PartMeta};
use super::streams::normal_quantile;
use super::types::{Keep, Sweep};
use super::{Shard, SweepError};
use polars::io::parquet::write::KeyValueMetadata;
use polars::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Metadata key marking a merged result (so a result saved among the parts is not a part).
pub const KEY_RESULT: &str = "ricochet.sweep.result";

/// Confidence level of the Wilson interval.
pub const WILSON_LEVEL: f64 = 0.95;

/// A merged sweep.
#[derive(Debug, Clone)]
pub struct Merged {
    /// The sweep the parts were run from.
    pub sweep: Sweep,
    /// The frame, in cell and sample order.
    pub frame: DataFrame,
    /// The part files, in shard order.
    pub parts: Vec<PathBuf>,
}

/// The Wilson score interval of `k` successes in `n` trials at normal quantile `z`.
pub fn wilson(k: u64, n: u64, z: f64) -> (f64, f64) {
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let z2 = z * z;
    let denom = 1.0 + z2 / n_f;
    let centre = (p + z2 / (2.0 * n_f)) / denom;
    let half = z / denom * (p * (1.0 - p) / n_f + z2 / (4.0 * n_f * n_f)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

fn is_result(path: &Path) -> Result<bool, SweepError> {
    Ok(parts::key_values(path)?
        .iter()
        .any(|(k, _)| k == KEY_RESULT))
}

/// The Parquet files of `dir` (hidden and temporary files and merged results left out), by name.
fn parquet_files(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let rd = std::fs::read_dir(dir).map_err(|e| SweepError::File {
        path: dir.to_path_buf(),
        message: format!("cannot read the parts folder: {e}"),
    })?;
    let mut files = Vec::new();
    for entry in rd.flatten() {
        let p = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || !name.ends_with(".parquet") || !p.is_file() {
            continue;
        }
        if !is_result(&p)? {
            files.push(p);
        }
    }
    files.sort();
    Ok(files)
}

/// Checks the parts in `dir`: one spec, one shard count, every shard exactly once. Returns their
/// metadata in shard order and the sweep.
pub fn check_parts(dir: &Path) -> Result<(Vec<PartMeta>, Sweep), SweepError> {
    let files = parquet_files(dir)?;
    if files.is_empty() {
        return Err(SweepError::Parts(format!(
            "{} holds no sweep parts (*.parquet)",
            dir.display()
        )));
    }
    let metas: Vec<PartMeta> = files
        .iter()
        .map(|f| parts::read_meta(f))
        .collect::<Result<_, _>>()?;
    // The spec most parts agree on (the first file's on a tie) is the merge's; name the others.
    let mut votes: BTreeMap<&str, usize> = BTreeMap::new();
    for m in &metas {
        *votes.entry(m.hash.as_str()).or_default() += 1;
    }
    let best = votes.values().copied().max().unwrap_or(0);
    let reference = metas
        .iter()
        .find(|m| votes[m.hash.as_str()] == best)
        .expect("at least one part");
    let strangers: Vec<String> = metas
        .iter()
        .filter(|m| m.hash != reference.hash)
        .map(|m| {
            format!(
                "{} (spec hash {})",
                m.path.display(),
                &m.hash[..m.hash.len().min(12)]
            )
        })
        .collect();
    if !strangers.is_empty() {
        return Err(SweepError::Parts(format!(
            "parts of another spec: {}; the other parts are of spec hash {}",
            strangers.join(", "),
            &reference.hash[..reference.hash.len().min(12)]
        )));
    }
    // The shard count most parts agree on (the smallest on a tie); name the others.
    let mut counts: BTreeMap<u64, usize> = BTreeMap::new();
    for m in &metas {
        *counts.entry(m.shard.count).or_default() += 1;
    }
    let most = counts.values().copied().max().unwrap_or(0);
    let n = *counts
        .iter()
        .find(|(_, &v)| v == most)
        .expect("at least one part")
        .0;
    let odd: Vec<String> = metas
        .iter()
        .filter(|m| m.shard.count != n)
        .map(|m| format!("{} (shard {})", m.path.display(), m.shard))
        .collect();
    if !odd.is_empty() {
        return Err(SweepError::Parts(format!(
            "parts of another split: {}; the other parts are shards of {n}",
            odd.join(", ")
        )));
    }
    let mut by_index: BTreeMap<u64, Vec<&PartMeta>> = BTreeMap::new();
    for m in &metas {
        by_index.entry(m.shard.index).or_default().push(m);
    }
    if let Some((i, ms)) = by_index.iter().find(|(_, ms)| ms.len() > 1) {
        let names: Vec<String> = ms.iter().map(|m| m.path.display().to_string()).collect();
        return Err(SweepError::Parts(format!(
            "shard {i}/{n} is there twice: {}",
            names.join(", ")
        )));
    }
    let missing: Vec<String> = (1..=n)
        .filter(|i| !by_index.contains_key(i))
        .map(|i| {
            let s = Shard { index: i, count: n };
            format!("shard {s} ({})", parts::part_name(s))
        })
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Parts(format!(
            "missing in {}: {}",
            dir.display(),
            missing.join(", ")
        )));
    }
    let sweep = Sweep::from_json(&reference.spec_json).map_err(|e| SweepError::File {
        path: reference.path.clone(),
        message: format!("the spec in its metadata does not read back: {e}"),
    })?;
    if sweep.hash() != reference.hash {
        return Err(SweepError::File {
            path: reference.path.clone(),
            message: "the spec in its metadata does not match its hash".into(),
        });
    }
    let mut ordered: Vec<PartMeta> = by_index.into_values().map(|v| v[0].clone()).collect();
    ordered.sort_by_key(|m| m.shard.index);
    for m in &ordered {
        if m.cells != m.shard.cells(sweep.cells()) {
            return Err(SweepError::File {
                path: m.path.clone(),
                message: format!(
                    "holds cells {}-{}, shard {} of this spec is cells {:?}",
                    m.cells.0,
                    m.cells.1,
                    m.shard,
                    m.shard.cells(sweep.cells())
                ),
            });
        }
    }
    Ok((ordered, sweep))
}

fn polars_err(e: PolarsError) -> SweepError {
    SweepError::Internal(format!("polars: {e}"))
}

fn u64s(df: &DataFrame, name: &str) -> Result<Vec<u64>, SweepError> {
    let c = df.column(name).map_err(polars_err)?;
    Ok(c.u64()
        .map_err(polars_err)?
        .iter()
        .map(|v| v.unwrap_or(u64::MAX))
        .collect())
}

/// A Float64 column's values, absent ones `None`.
fn opt_f64s(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>, SweepError> {
    let c = df.column(name).map_err(polars_err)?;
    Ok(c.f64().map_err(polars_err)?.iter().collect())
}

fn scan_sorted(metas: &[PartMeta], keep: Keep) -> Result<DataFrame, SweepError> {
    let paths: Vec<PlRefPath> = metas
        .iter()
        .map(|m| PlRefPath::try_from_path(&m.path))
        .collect::<PolarsResult<_>>()
        .map_err(polars_err)?;
    let lf = LazyFrame::scan_parquet_files(paths.into_iter().collect(), ScanArgsParquet::default())
        .map_err(polars_err)?;
    let by: Vec<&str> = match keep {
        Keep::Samples => vec!["cell", "sample"],
        Keep::Summary => vec!["cell"],
    };
    lf.sort(by, SortMultipleOptions::default().with_maintain_order(true))
        .collect()
        .map_err(polars_err)
}

/// Checks that `df` holds every cell (and every sample) exactly once, in order.
fn check_complete(df: &DataFrame, sweep: &Sweep, dir: &Path) -> Result<(), SweepError> {
    let cells = u64s(df, "cell")?;
    let (c, s) = (sweep.cells(), sweep.samples);
    let bad = |what: String| SweepError::Parts(format!("the parts in {} {what}", dir.display()));
    match sweep.keep {
        Keep::Samples => {
            let samples = u64s(df, "sample")?;
            if cells.len() as u64 != c * s {
                return Err(bad(format!(
                    "hold {} samples, the spec has {}",
                    cells.len(),
                    c * s
                )));
            }
            for (i, (&cell, &k)) in cells.iter().zip(&samples).enumerate() {
                let i = i as u64;
                if cell != i / s || k != i % s {
                    return Err(bad(format!("lack cell {} sample {}", i / s, i % s)));
                }
            }
        }
        Keep::Summary => {
            if cells.len() as u64 != c || cells.iter().enumerate().any(|(i, &x)| x != i as u64) {
                return Err(bad(format!(
                    "hold {} cell rows, the spec has {c} cells",
                    cells.len()
                )));
            }
        }
    }
    Ok(())
}

/// Per-cell summaries of a sorted, complete frame.
fn summaries(df: &DataFrame, sweep: &Sweep) -> Result<Vec<CellSummary>, SweepError> {
    match sweep.keep {
        Keep::Samples => {
            let ric = df.column("ricochet").map_err(polars_err)?;
            let ric: Vec<bool> = ric
                .bool()
                .map_err(polars_err)?
                .iter()
                .map(|v| v == Some(true))
                .collect();
            let depth: Vec<f64> = opt_f64s(df, "depth_m")?
                .into_iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect();
            let angle = opt_f64s(df, "exit_angle_deg")?;
            let s = sweep.samples as usize;
            Ok((0..ric.len() / s.max(1))
                .map(|c| {
                    let r = c * s..(c + 1) * s;
                    CellSummary::of(r.map(|i| (ric[i], depth[i], angle[i])))
                })
                .collect())
        }
        Keep::Summary => {
            let n = u64s(df, "n_samples")?;
            let r = u64s(df, "n_ricochet")?;
            let ne = u64s(df, "n_exit_angle")?;
            let md: Vec<f64> = opt_f64s(df, "mean_depth_m")?
                .into_iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect();
            let ma = opt_f64s(df, "mean_exit_angle_deg")?;
            Ok((0..n.len())
                .map(|i| CellSummary {
                    n_samples: n[i],
                    n_ricochet: r[i],
                    mean_depth_m: md[i],
                    n_exit_angle: ne[i],
                    mean_exit_angle_deg: ma[i],
                })
                .collect())
        }
    }
}

/// The columns of the result for the per-cell summaries, each value repeated `times` times.
fn result_summary_columns(sums: &[CellSummary], times: usize) -> Vec<Column> {
    let z = normal_quantile(0.5 + WILSON_LEVEL / 2.0);
    let rep = |f: &dyn Fn(&CellSummary) -> f64| -> Vec<f64> {
        sums.iter()
            .flat_map(|s| std::iter::repeat_n(f(s), times))
            .collect()
    };
    let rep_u = |f: &dyn Fn(&CellSummary) -> u64| -> Vec<u64> {
        sums.iter()
            .flat_map(|s| std::iter::repeat_n(f(s), times))
            .collect()
    };
    let angle: Vec<Option<f64>> = sums
        .iter()
        .flat_map(|s| std::iter::repeat_n(s.mean_exit_angle_deg, times))
        .collect();
    vec![
        Column::new("n_samples".into(), rep_u(&|s| s.n_samples)),
        Column::new("n_ricochet".into(), rep_u(&|s| s.n_ricochet)),
        Column::new(
            "p_ricochet".into(),
            rep(&|s| s.n_ricochet as f64 / s.n_samples as f64),
        ),
        Column::new(
            "wilson_low".into(),
            rep(&|s| wilson(s.n_ricochet, s.n_samples, z).0),
        ),
        Column::new(
            "wilson_high".into(),
            rep(&|s| wilson(s.n_ricochet, s.n_samples, z).1),
        ),
        Column::new("mean_depth_m".into(), rep(&|s| s.mean_depth_m)),
        Column::new("n_exit_angle".into(), rep_u(&|s| s.n_exit_angle)),
        Column::new("mean_exit_angle_deg".into(), angle),
    ]
}

/// Merges the parts in `dir` (checked first: see [`check_parts`]).
pub fn merge(dir: &Path) -> Result<Merged, SweepError> {
    let (metas, sweep) = check_parts(dir)?;
    let df = scan_sorted(&metas, sweep.keep)?;
    check_complete(&df, &sweep, dir)?;
    let sums = summaries(&df, &sweep)?;
    let cells: Vec<u64> = (0..sweep.cells()).collect();
    let frame = match sweep.keep {
        Keep::Samples => {
            let mut cols: Vec<Column> = df.columns().to_vec();
            cols.extend(result_summary_columns(&sums, sweep.samples as usize));
            DataFrame::new_infer_height(cols).map_err(polars_err)?
        }
        Keep::Summary => {
            let mut cols = vec![Column::new("cell".into(), cells.clone())];
            cols.extend(parts::axis_columns(&sweep, &cells));
            cols.extend(result_summary_columns(&sums, 1));
            DataFrame::new_infer_height(cols).map_err(polars_err)?
        }
    };
    let mut frame = frame;
    frame.rechunk_mut();
    Ok(Merged {
        sweep,
        frame,
        parts: metas.into_iter().map(|m| m.path).collect(),
    })
}

/// Writes the merged result to `path` atomically, with the sweep's hash and JSON in its metadata.
pub fn write_result(path: &Path, merged: &Merged) -> Result<(), SweepError> {
    let inputs: Vec<&Path> = merged.parts.iter().map(PathBuf::as_path).collect();
    crate::io::refuse_to_overwrite(path, &inputs)?;
    let kv = KeyValueMetadata::from_static(vec![
        (KEY_RESULT.to_string(), "merged".to_string()),
        (parts::KEY_HASH.to_string(), merged.sweep.hash()),
        (parts::KEY_SPEC.to_string(), merged.sweep.canonical_json()),
    ]);
    let mut buf = Vec::new();
    let mut frame = merged.frame.clone();
    ParquetWriter::new(&mut buf)
        .with_key_value_metadata(Some(kv))
        .finish(&mut frame)
        .map_err(polars_err)?;
    crate::io::write_atomic(path, &buf)?;
    Ok(())
}

/// Reads a merged result back: its sweep (from the metadata) and its frame.
pub fn read_result(path: &Path) -> Result<(Sweep, DataFrame), SweepError> {
    let kv = parts::key_values(path)?;
    let get = |k: &str| kv.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
    let not_result = |m: &str| SweepError::File {
        path: path.to_path_buf(),
        message: format!("not a merged sweep result ({m}); make one with `ricochet sweep merge`"),
    };
    if get(KEY_RESULT).is_none() {
        return Err(not_result("no result marker in its metadata"));
    }
    let json = get(parts::KEY_SPEC).ok_or_else(|| not_result("no spec in its metadata"))?;
    let sweep = Sweep::from_json(&json).map_err(|e| not_result(&e.to_string()))?;
    let file = std::fs::File::open(path).map_err(|e| SweepError::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let df = ParquetReader::new(file)
        .finish()
        .map_err(|e| SweepError::File {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok((sweep, df))
}

/// The column names of a frame.
pub fn headers(frame: &DataFrame) -> Vec<String> {
    frame
        .get_column_names()
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// Rows `lo..hi` of a frame as text cells: numbers in full (shortest round-trip form), absent
/// values empty.
pub fn text_rows(frame: &DataFrame, lo: usize, hi: usize) -> Result<Vec<Vec<String>>, SweepError> {
    let hi = hi.min(frame.height());
    let mut rows = vec![Vec::with_capacity(frame.width()); hi.saturating_sub(lo)];
    for col in frame.columns() {
        let s = col.as_materialized_series().slice(lo as i64, hi - lo);
        let cells: Vec<String> = match s.dtype() {
            DataType::Float64 => s
                .f64()
                .map_err(polars_err)?
                .iter()
                .map(|v| v.map(|x| x.to_string()).unwrap_or_default())
                .collect(),
            DataType::UInt64 => s
                .u64()
                .map_err(polars_err)?
                .iter()
                .map(|v| v.map(|x| x.to_string()).unwrap_or_default())
                .collect(),
            DataType::Boolean => s
                .bool()
                .map_err(polars_err)?
                .iter()
                .map(|v| v.map(|x| x.to_string()).unwrap_or_default())
                .collect(),
            DataType::String => s
                .str()
                .map_err(polars_err)?
                .iter()
                .map(|v| v.unwrap_or("").to_string())
                .collect(),
            other => {
                return Err(SweepError::Internal(format!(
                    "column {} of type {other}",
                    col.name()
                )))
            }
        };
        for (r, c) in rows.iter_mut().zip(cells) {
            r.push(c);
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_statsmodels() {
        // statsmodels 0.15.0 proportion_confint(k, n, alpha=0.05, method="wilson"), run here.
        let z = normal_quantile(0.975);
        let cases = [
            (7, 20, 0.18119182410108203, 0.5671457233147638),
            (0, 10, 0.0, 0.27753279986288926),
            (50, 50, 0.9286524008666412, 1.0),
            (123, 400, 0.2642873977313039, 0.3543748355874003),
        ];
        for (k, n, lo, hi) in cases {
            let (a, b) = wilson(k, n, z);
            assert!(
                (a - lo).abs() < 1e-12 && (b - hi).abs() < 1e-12,
                "{k}/{n}: {a} {b}"
            );
        }
    }
}
