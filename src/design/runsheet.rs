//! Run sheets: the rows of an assigned array with level indices mapped to the factors' real
//! values, replicated, blocked and put in a random firing order drawn from a seed
//! (`ChaCha8Rng::seed_from_u64`, with our own Fisher-Yates on `u64` draws so the order is the
//! same on every platform). Written as CSV or JSON.
//!
//! Blocks: with `blocks = 1` the whole sheet is randomised at once; when `blocks` divides the
//! number of replicates each block holds whole replicates; otherwise each replicate is split by an
//! error column with `blocks` levels (orthogonal to every main effect and requested interaction),
//! giving `replicates x blocks` blocks. Runs are randomised within each block, blocks in order.
//! A design that is itself blocked (a blocked fraction, a fold-over, a blocked CCD) names its
//! blocks by a factor called [`DESIGN_BLOCK`] (`block`, the sheet's own column name): in
//! [`RunSheet::from_design`] its level is the run's block within the replicate, so such a
//! sheet is randomised within the design's blocks too.

use super::assign::Assignment;
use super::DesignError;
use rand::RngCore;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// How to build a run sheet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// Copies of the array (at least 1).
    pub replicates: usize,
    /// Number of blocks (1 for none), see the module header.
    pub blocks: usize,
    /// Seed of the random run order.
    pub seed: u64,
}

/// Most copies of the array a sheet holds (`--replicates`, `[design] replicates`).
pub const MAX_REPLICATES: usize = 1000;
/// Most rows of a sheet (runs x replicates): a million shots is far beyond any range.
pub const MAX_SHEET_RUNS: usize = 1_000_000;

impl Options {
    /// Checks the replicate and block counts against the limits, before any row is built.
    pub fn check_limits(&self, runs_per_replicate: usize) -> Result<(), DesignError> {
        if self.replicates > MAX_REPLICATES {
            return Err(DesignError::Spec(format!(
                "{} replicates: expected at most {MAX_REPLICATES}",
                self.replicates
            )));
        }
        if self.blocks > self.replicates.max(1) * runs_per_replicate.max(1) {
            return Err(DesignError::Spec(format!(
                "{} blocks: expected at most one block per run",
                self.blocks
            )));
        }
        let rows = self.replicates.saturating_mul(runs_per_replicate);
        if rows > MAX_SHEET_RUNS {
            return Err(DesignError::Spec(format!(
                "{} runs x {} replicates = {rows} rows: expected at most {MAX_SHEET_RUNS}",
                runs_per_replicate, self.replicates
            )));
        }
        Ok(())
    }
}

/// One run of the sheet.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
pub struct Run {
    /// Firing order, 1-based.
    pub run: usize,
    /// Block, 1-based.
    pub block: usize,
    /// Replicate, 1-based.
    pub replicate: usize,
    /// Row of the array (standard order), 1-based.
    pub std_order: usize,
    /// Factor level index of each factor, 1-based.
    pub levels: Vec<usize>,
    /// Factor value of each factor.
    pub values: Vec<String>,
}

/// A run sheet: factor names and the runs in firing order.
#[derive(Debug, Clone, Serialize)]
pub struct RunSheet {
    /// Name of the array used.
    pub array: String,
    /// Factor names, in the order of `Run::values`.
    pub factors: Vec<String>,
    /// 1-based array column of each factor.
    pub columns: Vec<usize>,
    /// The seed used.
    pub seed: u64,
    /// Runs in firing order.
    pub rows: Vec<Run>,
}

/// Uniform draw in 0..n from 64-bit outputs (rejection sampling, no modulo bias).
fn below(rng: &mut ChaCha8Rng, n: u64) -> u64 {
    let zone = u64::MAX - (u64::MAX % n);
    loop {
        let x = rng.next_u64();
        if x < zone {
            return x % n;
        }
    }
}

/// Sorts runs by block and shuffles each block (Fisher-Yates on the seeded ChaCha8 stream, blocks
/// in order), then numbers them in firing order.
fn randomise_within_blocks(runs: &mut [Run], seed: u64) {
    runs.sort_by_key(|r| r.block);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut start = 0;
    while start < runs.len() {
        let b = runs[start].block;
        let end = start + runs[start..].iter().take_while(|r| r.block == b).count();
        let slice = &mut runs[start..end];
        for i in (1..slice.len()).rev() {
            let j = below(&mut rng, i as u64 + 1) as usize;
            slice.swap(i, j);
        }
        start = end;
    }
    for (i, r) in runs.iter_mut().enumerate() {
        r.run = i + 1;
    }
}

/// The factor by which a blocked design names its blocks (levels `1`, `2`, ...).
pub const DESIGN_BLOCK: &str = "block";

impl RunSheet {
    /// Builds the sheet for an assignment.
    pub fn build(plan: &Assignment, opt: &Options) -> Result<Self, DesignError> {
        if opt.replicates == 0 || opt.blocks == 0 {
            return Err(DesignError::Spec(
                "replicates and blocks must be at least 1".into(),
            ));
        }
        opt.check_limits(plan.array.runs())?;
        let block_col = if opt.blocks > 1 && opt.replicates % opt.blocks != 0 {
            let c = plan
                .error_columns
                .iter()
                .copied()
                .find(|&c| plan.array.levels()[c] as usize == opt.blocks);
            Some(c.ok_or_else(|| {
                DesignError::Spec(format!(
                    "{} blocks: neither divides {} replicates nor matches an error column of {} (error columns have {:?} levels)",
                    opt.blocks,
                    opt.replicates,
                    plan.array.name(),
                    plan.error_columns.iter().map(|&c| plan.array.levels()[c]).collect::<Vec<_>>()
                ))
            })?)
        } else {
            None
        };
        let mut runs: Vec<Run> = Vec::new();
        for rep in 0..opt.replicates {
            for row in 0..plan.array.runs() {
                let block = match block_col {
                    Some(c) => rep * opt.blocks + plan.array.level(row, c) as usize + 1,
                    None => rep / (opt.replicates / opt.blocks) + 1,
                };
                let levels: Vec<usize> = (0..plan.factors.len())
                    .map(|f| plan.factor_level(row, f))
                    .collect();
                runs.push(Run {
                    run: 0,
                    block,
                    replicate: rep + 1,
                    std_order: row + 1,
                    values: levels
                        .iter()
                        .enumerate()
                        .map(|(f, &l)| plan.factors[f].levels[l].clone())
                        .collect(),
                    levels: levels.iter().map(|l| l + 1).collect(),
                });
            }
        }
        randomise_within_blocks(&mut runs, opt.seed);
        Ok(Self {
            array: plan.array.name().to_string(),
            factors: plan.factors.iter().map(|f| f.name.clone()).collect(),
            columns: plan.columns.iter().map(|c| c + 1).collect(),
            seed: opt.seed,
            rows: runs,
        })
    }

    /// Builds the sheet for runs given directly (a study's design, which may be a full
    /// factorial): `design_runs[r][f]` is the 0-based level of factor `f` in standard-order run
    /// `r`, `columns` the array column of each factor (1-based, for the record). Replicates and
    /// the random order as in [`RunSheet::build`]; blocks must divide the replicates.
    pub fn from_design(
        array: &str,
        factors: &[super::assign::Factor],
        columns: Vec<usize>,
        design_runs: &[Vec<usize>],
        opt: &Options,
    ) -> Result<Self, DesignError> {
        if opt.replicates == 0 || opt.blocks == 0 || opt.replicates % opt.blocks != 0 {
            return Err(DesignError::Spec(format!(
                "{} replicates in {} blocks: both must be at least 1 and the blocks must divide the replicates",
                opt.replicates, opt.blocks
            )));
        }
        opt.check_limits(design_runs.len())?;
        let design_block = factors.iter().position(|f| f.name == DESIGN_BLOCK);
        let per_block = design_block.map_or(1, |b| factors[b].levels.len());
        let mut runs = Vec::new();
        for rep in 0..opt.replicates {
            for (row, levels) in design_runs.iter().enumerate() {
                if levels.len() != factors.len()
                    || levels
                        .iter()
                        .zip(factors)
                        .any(|(&l, f)| l >= f.levels.len())
                {
                    return Err(DesignError::Spec(format!(
                        "run {} of {array} does not match the factors' levels",
                        row + 1
                    )));
                }
                runs.push(Run {
                    run: 0,
                    block: rep / (opt.replicates / opt.blocks) * per_block
                        + design_block.map_or(0, |b| levels[b])
                        + 1,
                    replicate: rep + 1,
                    std_order: row + 1,
                    values: levels
                        .iter()
                        .zip(factors)
                        .map(|(&l, f)| f.levels[l].clone())
                        .collect(),
                    levels: levels.iter().map(|l| l + 1).collect(),
                });
            }
        }
        randomise_within_blocks(&mut runs, opt.seed);
        Ok(Self {
            array: array.to_string(),
            factors: factors.iter().map(|f| f.name.clone()).collect(),
            columns,
            seed: opt.seed,
            rows: runs,
        })
    }

    /// CSV: `run,block,replicate,std_order,<factor>...` with the real values.
    pub fn to_csv(&self) -> String {
        let quote = crate::format::csv_field;
        let mut out = String::from("run,block,replicate,std_order");
        for f in &self.factors {
            out.push(',');
            out.push_str(&quote(f));
        }
        out.push('\n');
        for r in &self.rows {
            out.push_str(&format!(
                "{},{},{},{}",
                r.run, r.block, r.replicate, r.std_order
            ));
            for v in &r.values {
                out.push(',');
                out.push_str(&quote(v));
            }
            out.push('\n');
        }
        out
    }

    /// Pretty JSON of the whole sheet.
    pub fn to_json(&self) -> Result<String, DesignError> {
        serde_json::to_string_pretty(self)
            .map_err(|e| DesignError::Spec(format!("cannot encode run sheet: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::assign::{plan, Factor};

    fn l9_plan() -> Assignment {
        let fs = vec![
            Factor::new("nose", &["flat", "ogive", "conical"]),
            Factor::new("velocity_m_s", &["800", "900", "1000"]),
        ];
        plan(&fs, &[]).unwrap()
    }

    #[test]
    fn same_seed_same_order_and_every_run_once_per_replicate() {
        let p = l9_plan();
        let o = Options {
            replicates: 2,
            blocks: 2,
            seed: 42,
        };
        let a = RunSheet::build(&p, &o).unwrap();
        let b = RunSheet::build(&p, &o).unwrap();
        assert_eq!(a.rows, b.rows);
        assert_eq!(a.rows.len(), 18);
        for rep in 1..=2 {
            let mut rows: Vec<usize> = a
                .rows
                .iter()
                .filter(|r| r.replicate == rep)
                .map(|r| r.std_order)
                .collect();
            rows.sort_unstable();
            assert_eq!(rows, (1..=9).collect::<Vec<_>>());
            // Two blocks of one replicate each: block equals replicate.
            assert!(a
                .rows
                .iter()
                .filter(|r| r.replicate == rep)
                .all(|r| r.block == rep));
        }
        let c = RunSheet::build(&p, &Options { seed: 43, ..o }).unwrap();
        assert_ne!(a.rows, c.rows);
    }

    #[test]
    fn a_design_block_factor_randomises_within_the_design_blocks() {
        // Four runs in two design blocks (std order 1, 3 in block 1; 2, 4 in block 2), two
        // replicates. In one sheet block both replicates of a design block fire together
        // (blocks 1, 2); in two sheet blocks (one replicate each) the blocks are (sheet block,
        // design block) in order: 1..4.
        let fs = vec![
            Factor::new("x", &["-1", "1"]),
            Factor::new(DESIGN_BLOCK, &["1", "2"]),
        ];
        let runs = vec![vec![0, 0], vec![1, 1], vec![1, 0], vec![0, 1]];
        for (sheet_blocks, want) in [
            (1, vec![1, 1, 1, 1, 2, 2, 2, 2]),
            (2, vec![1, 1, 2, 2, 3, 3, 4, 4]),
        ] {
            let o = Options {
                replicates: 2,
                blocks: sheet_blocks,
                seed: 5,
            };
            let s = RunSheet::from_design("d", &fs, vec![1, 2], &runs, &o).unwrap();
            let blocks: Vec<usize> = s.rows.iter().map(|r| r.block).collect();
            assert_eq!(blocks, want);
            for r in &s.rows {
                let design_block = runs[r.std_order - 1][1] + 1;
                let outer = if sheet_blocks == 1 {
                    0
                } else {
                    r.replicate - 1
                };
                assert_eq!(r.block, outer * 2 + design_block);
                assert_eq!(r.values[1], design_block.to_string());
            }
        }
    }

    #[test]
    fn values_follow_the_array_levels() {
        let p = l9_plan();
        let s = RunSheet::build(
            &p,
            &Options {
                replicates: 1,
                blocks: 1,
                seed: 1,
            },
        )
        .unwrap();
        for r in &s.rows {
            let row = r.std_order - 1;
            assert_eq!(r.levels[0], p.array.level(row, p.columns[0]) as usize + 1);
            assert_eq!(r.values[1], p.factors[1].levels[r.levels[1] - 1]);
        }
        assert!(s
            .to_csv()
            .starts_with("run,block,replicate,std_order,nose,velocity_m_s\n"));
    }

    #[test]
    fn blocks_by_an_error_column_or_refused() {
        let p = l9_plan();
        // L9 with two factors leaves two 3-level error columns: 3 blocks of 3 runs.
        let s = RunSheet::build(
            &p,
            &Options {
                replicates: 1,
                blocks: 3,
                seed: 5,
            },
        )
        .unwrap();
        for b in 1..=3 {
            assert_eq!(s.rows.iter().filter(|r| r.block == b).count(), 3);
        }
        assert!(RunSheet::build(
            &p,
            &Options {
                replicates: 1,
                blocks: 2,
                seed: 5
            }
        )
        .is_err());
    }
}
