//! Monte Carlo sweeps of ricochet probability: a sweep spec (TOML) names a grid over the model's
//! inputs and the scatter of the uncertain ones; every sample of every grid cell draws from its
//! own counter-based random stream, so the sweep splits into shards that give the same samples
//! in any split; each shard is written to one Parquet part as it fills; the parts are merged
//! with polars' lazy engine into per-cell probabilities with Wilson intervals; a report draws the
//! probability map beside the deterministic critical-angle curve; Slurm job-array scripts run
//! the shards on a cluster.
//!
//! Owns: the spec format ([`spec`]) and the resolved sweep ([`types`]), the random streams
//! ([`streams`]), the one adapter through which every sweep calls the penetration model
//! ([`model`]), the shard runner ([`runner`]), the part files ([`parts`]), the merge
//! ([`merge`]), the report ([`report`], [`map`]) and the Slurm scripts ([`slurm`]). It knows
//! nothing of the CLI.
//!
//! # Example
//! ```no_run
//! use ricochet::sweep::{self, Shard};
//! use std::path::Path;
//! let sweep = sweep::spec::load(Path::new("designs/sweeps/example.toml"), Some(4))?;
//! sweep::runner::run(&sweep, Shard::whole(), Path::new("parts"), &|_| {})?;
//! let merged = sweep::merge::merge(Path::new("parts"))?;
//! println!("{} rows", merged.frame.height());
//! # Ok::<(), sweep::SweepError>(())
//! ```

pub mod map;
pub mod merge;
pub mod model;
pub mod parts;
pub mod report;
pub mod runner;
pub mod slurm;
pub mod spec;
pub mod streams;
pub mod types;

pub use types::{Distribution, Input, Inputs, Keep, Level, Sweep};

use std::fmt;
use std::path::PathBuf;

/// Errors of the sweep stage.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A spec file that does not parse or holds a value that cannot be used.
    #[error("{}: {}{}{message}", path.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default(), key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
    Spec {
        /// The spec file.
        path: PathBuf,
        /// The line, when known.
        line: Option<usize>,
        /// The key, when known (`grid.velocity_m_s`).
        key: Option<String>,
        /// What was wrong.
        message: String,
    },
    /// A bad command-line value (`--shard 4/3`, `--samples 0`, `--tasks 0`).
    #[error("{0}")]
    Usage(String),
    /// Parts that cannot be merged (another spec, a missing or doubled shard, not a part).
    #[error("{0}")]
    Parts(String),
    /// A file that cannot be read or is not what it should be (a result file without its spec).
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        message: String,
    },
    /// A drawn sample outside the model's domain, or a shot the model rejects as input.
    #[error("cell {cell}, sample {sample}: {message}")]
    Sample {
        /// Cell index.
        cell: u64,
        /// Sample index within the cell.
        sample: u64,
        /// What was wrong.
        message: String,
    },
    /// Writing an output failed.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A failure of the model, polars or the machine that is not the user's input.
    #[error("internal error: {0}")]
    Internal(String),
}

impl SweepError {
    /// An internal error from anything displayable.
    pub(crate) fn internal(e: impl fmt::Display) -> Self {
        SweepError::Internal(e.to_string())
    }

    /// Whether the error is the user's input (exit code 2) rather than an internal failure.
    pub fn is_input(&self) -> bool {
        match self {
            SweepError::Spec { .. }
            | SweepError::Usage(_)
            | SweepError::Parts(_)
            | SweepError::File { .. }
            | SweepError::Sample { .. } => true,
            SweepError::Io(e) => matches!(e, crate::io::IoError::WouldOverwriteInput(_)),
            SweepError::Plot(_) | SweepError::Internal(_) => false,
        }
    }
}

/// One shard of a sweep: `index` of `count`, 1-based as typed (`--shard 2/3`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based shard number.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep as one shard (1/1).
    pub fn whole() -> Shard {
        Shard { index: 1, count: 1 }
    }

    /// Parses `I/N` with 1 <= I <= N.
    pub fn parse(text: &str) -> Result<Shard, SweepError> {
        let bad = || {
            SweepError::Usage(format!(
                "--shard '{text}': expected I/N with 1 <= I <= N (for example 2/3)"
            ))
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The cells `[lo, hi)` of this shard out of `cells`: contiguous, sizes differing by at most one.
    pub fn cells(&self, cells: u64) -> (u64, u64) {
        let at = |k: u64| ((k as u128 * cells as u128) / self.count as u128) as u64;
        (at(self.index - 1), at(self.index))
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_cell_once_in_order() {
        for cells in [0u64, 1, 2, 7, 110] {
            for count in 1..=9u64 {
                let mut next = 0;
                for index in 1..=count {
                    let (lo, hi) = Shard { index, count }.cells(cells);
                    assert_eq!(lo, next, "{cells} cells, shard {index}/{count}");
                    assert!(hi >= lo && hi - lo <= cells / count + 1);
                    next = hi;
                }
                assert_eq!(next, cells);
            }
        }
    }

    #[test]
    fn shard_text_is_checked() {
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
