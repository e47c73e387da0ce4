//! Mixed 2- and 4-level arrays by replacement. [`FourLevelGrouping`] takes the regular 2^n array
//! and merges disjoint triples of columns {u, v, u+v} (lines of PG(n-1, 2)) into one 4-level
//! column `2u + v`, keeping the rest as 2-level columns (L32(2^1 4^9) keeps one of them).
//! [`ExpansiveReplacement`] goes the other way: it replaces one s-level column of an array by the
//! columns of an OA(s, ..., 2) (for example a 4-level column by the three columns of L4(2^3)).

use super::{oa_name, Construction};
use crate::design::{array::OrthogonalArray, DesignError};

/// Finds `target` disjoint lines among the non-zero vectors of GF(2)^n (depth-first search).
fn partial_spread(n: usize, target: usize) -> Option<Vec<[usize; 3]>> {
    fn go(
        p: usize,
        max: usize,
        used: &mut [bool],
        lines: &mut Vec<[usize; 3]>,
        target: usize,
        budget: &mut u64,
    ) -> bool {
        if lines.len() == target {
            return true;
        }
        if *budget == 0 {
            return false;
        }
        *budget -= 1;
        let free = (p..max).filter(|&x| !used[x]).count();
        if free < 3 * (target - lines.len()) {
            return false;
        }
        let Some(a) = (p..max).find(|&x| !used[x]) else {
            return false;
        };
        used[a] = true;
        for b in (a + 1)..max {
            let c = a ^ b;
            if used[b] || used[c] || c < b {
                continue;
            }
            used[b] = true;
            used[c] = true;
            lines.push([a, b, c]);
            if go(a + 1, max, used, lines, target, budget) {
                return true;
            }
            lines.pop();
            used[b] = false;
            used[c] = false;
        }
        // Leave a as a 2-level column.
        let ok = go(a + 1, max, used, lines, target, budget);
        if !ok {
            used[a] = false;
        }
        ok
    }
    let max = 1usize << n;
    let mut used = vec![false; max];
    used[0] = true;
    let mut lines = Vec::new();
    let mut budget = 2_000_000u64;
    go(1, max, &mut used, &mut lines, target, &mut budget).then_some(lines)
}

/// OA(2^n, 2^(2^n - 1 - 3m) 4^m, 2): `m = four_level` 4-level columns merged from 2-level triples.
/// The 2-level columns come first, then the 4-level ones.
#[derive(Debug, Clone, Copy)]
pub struct FourLevelGrouping {
    /// Dimension n: 2^n runs.
    pub n: usize,
    /// Number of 4-level columns m.
    pub four_level: usize,
}

/// The most disjoint column triples (lines of PG(n-1, 2)) in 2^n runs: (2^n - 1)/3 for even n
/// (a spread), (2^n - 5)/3 for odd n >= 3 (the largest partial spread, Beutelspacher 1975: for
/// n = 3 any two lines of the Fano plane meet), 0 for n < 2.
pub fn max_four_level(n: usize) -> usize {
    match n {
        0 | 1 => 0,
        _ if n % 2 == 0 => ((1usize << n) - 1) / 3,
        _ => ((1usize << n) - 5) / 3,
    }
}

impl FourLevelGrouping {
    /// The array with the most 4-level columns the search reaches in 2^n runs: it tries
    /// [`max_four_level`] first and steps down. For n <= 6 that is the maximum; for n = 7 the
    /// depth-first search finds 25 of the 41 disjoint triples known to exist.
    pub fn largest(n: usize) -> Result<OrthogonalArray, DesignError> {
        let mut last = None;
        for m in (0..=max_four_level(n)).rev() {
            match (Self { n, four_level: m }).build() {
                Ok(a) => return Ok(a),
                Err(e) => last = Some(e),
            }
        }
        Err(last.unwrap_or(DesignError::Parameters {
            construction: "replacement".into(),
            detail: format!("2^{n} runs: expected 2 <= n <= 7"),
        }))
    }

    fn levels(&self) -> Vec<u8> {
        let two = (1usize << self.n) - 1 - 3 * self.four_level;
        let mut lv = vec![2u8; two];
        lv.extend(vec![4u8; self.four_level]);
        lv
    }
}

impl Construction for FourLevelGrouping {
    fn name(&self) -> String {
        oa_name(1 << self.n, &self.levels(), 2)
    }
    fn strength(&self) -> usize {
        2
    }
    fn generate(&self) -> Result<OrthogonalArray, DesignError> {
        let n = self.n;
        let max_lines = max_four_level(n);
        if !(2..=7).contains(&n) || self.four_level > max_lines {
            return Err(DesignError::Parameters {
                construction: "replacement".into(),
                detail: format!(
                    "{} 4-level columns in 2^{n} runs: expected 2 <= n <= 7 and at most {max_lines}",
                    self.four_level
                ),
            });
        }
        let lines = partial_spread(n, self.four_level).ok_or_else(|| DesignError::Parameters {
            construction: "replacement".into(),
            detail: format!(
                "no {} disjoint column triples found in 2^{n}",
                self.four_level
            ),
        })?;
        let mut used = vec![false; 1 << n];
        for l in &lines {
            for &x in l {
                used[x] = true;
            }
        }
        let singles: Vec<usize> = (1..(1 << n)).filter(|&x| !used[x]).collect();
        let bit = |r: usize, v: usize| ((r & v).count_ones() % 2) as u8;
        let mut data = Vec::new();
        for r in 0..(1usize << n) {
            data.extend(singles.iter().map(|&v| bit(r, v)));
            data.extend(lines.iter().map(|l| 2 * bit(r, l[0]) + bit(r, l[1])));
        }
        OrthogonalArray::new("", self.levels(), data)
    }
}

/// Replaces column `column` (with s levels) of `base` by the columns of `with`, an OA(s, ..., 2):
/// level l of the old column becomes row l of `with`.
#[derive(Debug, Clone)]
pub struct ExpansiveReplacement {
    /// The array to expand.
    pub base: OrthogonalArray,
    /// 0-based column to replace.
    pub column: usize,
    /// The array whose rows replace the levels (as many runs as the column has levels).
    pub with: OrthogonalArray,
}

impl ExpansiveReplacement {
    fn new_levels(&self) -> Vec<u8> {
        let mut lv = Vec::new();
        for (c, &s) in self.base.levels().iter().enumerate() {
            if c == self.column {
                lv.extend_from_slice(self.with.levels());
            } else {
                lv.push(s);
            }
        }
        lv
    }
}

impl Construction for ExpansiveReplacement {
    fn name(&self) -> String {
        oa_name(self.base.runs(), &self.new_levels(), 2)
    }
    fn strength(&self) -> usize {
        2
    }
    fn generate(&self) -> Result<OrthogonalArray, DesignError> {
        let s = self.base.levels().get(self.column).copied();
        if s.map(usize::from) != Some(self.with.runs()) {
            return Err(DesignError::Parameters {
                construction: "expansive replacement".into(),
                detail: format!(
                    "column {} has {:?} levels but the replacing array has {} runs",
                    self.column + 1,
                    s,
                    self.with.runs()
                ),
            });
        }
        let mut data = Vec::new();
        for r in 0..self.base.runs() {
            for c in 0..self.base.columns() {
                if c == self.column {
                    data.extend_from_slice(self.with.row(self.base.level(r, c) as usize));
                } else {
                    data.push(self.base.level(r, c));
                }
            }
        }
        OrthogonalArray::new("", self.new_levels(), data)
    }
}
