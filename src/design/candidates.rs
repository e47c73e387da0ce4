//! The arrays that the automatic choice ([`super::assign::plan`]) considers besides the named
//! catalogue: full factorials of the requested levels, L18(6^1 3^6) (the 2- and first 3-level
//! column of L18 merged), the 2-/4-level replacement arrays OA(2^n, 2^a 4^m) for 8 to 64 runs,
//! OA(12, 3^1 2^4), the Bose arrays for q = 7, 8, 9, 11, 13 and the 128-run 2-level array.
//! Every array here is verified (strength 2, or the full factorial's own strength) when built.
//! For a request it also builds the minimum-aberration two-level fractions ([`fractions`]) and
//! the D-optimal exact designs at the smallest feasible run counts ([`d_optimal`]); those are
//! designs, not necessarily orthogonal arrays (a D-optimal design is held in the same type, one
//! column per factor). This module knows nothing of column assignment.

use super::array::OrthogonalArray;
use super::construct::{max_four_level, verify, Bose, Construction, FourLevelGrouping, RaoHamming};
use super::optimal::{optimal_with_pairs, Criterion, Model, OptFactor, Request};
use super::{catalogue, fractional, DesignError};

/// The largest full factorial offered as a candidate (runs).
pub const MAX_FULL_FACTORIAL_RUNS: usize = 10_000;

/// The full factorial of the given level counts in standard order (first factor slowest),
/// named `full factorial 4x3`; `None` when it has more than [`MAX_FULL_FACTORIAL_RUNS`] runs.
pub fn full_factorial(levels: &[u8]) -> Option<OrthogonalArray> {
    let mut runs: usize = 1;
    for &s in levels {
        runs = runs.checked_mul(s as usize)?;
        if runs > MAX_FULL_FACTORIAL_RUNS {
            return None;
        }
    }
    let k = levels.len();
    let mut data = Vec::with_capacity(runs * k);
    for r in 0..runs {
        let mut rem = r;
        let mut row = vec![0u8; k];
        for c in (0..k).rev() {
            row[c] = (rem % levels[c] as usize) as u8;
            rem /= levels[c] as usize;
        }
        data.extend(row);
    }
    let name = format!(
        "full factorial {}",
        levels
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join("x")
    );
    OrthogonalArray::new(name, levels.to_vec(), data).ok()
}

/// L18(6^1 3^6): columns 1 (2 levels) and 2 (3 levels) of L18(2^1 3^7) form a full 2 x 3
/// factorial and are jointly orthogonal to every other column, so `3 c1 + c2` is a 6-level
/// column of strength 2 with the remaining six 3-level columns.
pub fn l18_six_level() -> Result<OrthogonalArray, DesignError> {
    let l18 = catalogue::lookup("L18(2^1 3^7)")?;
    let k = l18.columns();
    let mut levels = vec![6u8];
    levels.extend_from_slice(&l18.levels()[2..]);
    let mut data = Vec::with_capacity(l18.runs() * (k - 1));
    for r in 0..l18.runs() {
        let row = l18.row(r);
        data.push(3 * row[0] + row[1]);
        data.extend_from_slice(&row[2..]);
    }
    verify(OrthogonalArray::new("L18(6^1 3^6)", levels, data)?, 2)
}

/// OA(12, 3^1 2^4): the 3-level column splits the runs into three blocks of four; each 2-level
/// column is balanced within every block and orthogonal to the others. Found by a search over
/// the 6^3 such columns (the three blocks cannot all be copies of L4 columns: that gives at most
/// three), verified before it is returned.
pub fn oa12_three_two() -> Result<OrthogonalArray, DesignError> {
    // Balanced +-1 vectors of length 4 (two of each sign), up to order.
    let halves: Vec<[i8; 4]> = (0u8..16)
        .filter(|m| m.count_ones() == 2)
        .map(|m| std::array::from_fn(|i| if m >> i & 1 == 1 { 1 } else { -1 }))
        .collect();
    let mut cols: Vec<[i8; 12]> = Vec::new();
    for a in &halves {
        for b in &halves {
            for c in &halves {
                let mut v = [0i8; 12];
                v[..4].copy_from_slice(a);
                v[4..8].copy_from_slice(b);
                v[8..].copy_from_slice(c);
                cols.push(v);
            }
        }
    }
    let dot =
        |x: &[i8; 12], y: &[i8; 12]| x.iter().zip(y).map(|(a, b)| (a * b) as i32).sum::<i32>();
    fn grow(
        cols: &[[i8; 12]],
        chosen: &mut Vec<usize>,
        want: usize,
        dot: &dyn Fn(&[i8; 12], &[i8; 12]) -> i32,
    ) -> bool {
        if chosen.len() == want {
            return true;
        }
        let start = chosen.last().map_or(0, |&c| c + 1);
        for i in start..cols.len() {
            if chosen.iter().all(|&j| dot(&cols[i], &cols[j]) == 0) {
                chosen.push(i);
                if grow(cols, chosen, want, dot) {
                    return true;
                }
                chosen.pop();
            }
        }
        false
    }
    let mut chosen = Vec::new();
    if !grow(&cols, &mut chosen, 4, &dot) {
        return Err(DesignError::Parameters {
            construction: "OA(12, 3^1 2^4)".into(),
            detail: "the search found no four orthogonal columns".into(),
        });
    }
    let mut data = Vec::with_capacity(12 * 5);
    for r in 0..12usize {
        data.push((r / 4) as u8);
        data.extend(
            chosen
                .iter()
                .map(|&c| u8::from(cols[c].get(r).is_some_and(|&v| v < 0))),
        );
    }
    verify(
        OrthogonalArray::new("OA(12, 3^1 2^4, 2)", vec![3, 2, 2, 2, 2], data)?,
        2,
    )
}

/// The 2-/4-level replacement arrays OA(2^n, 2^a 4^m) for n = 3..=6 and every m from 1 to the
/// most disjoint triples, named `OA(N, 2^a 4^m, 2)`.
pub fn replacement_arrays() -> Vec<OrthogonalArray> {
    let mut out = Vec::new();
    for n in 3..=6 {
        for m in 1..=max_four_level(n) {
            if let Ok(a) = (FourLevelGrouping { n, four_level: m }).build() {
                out.push(a);
            }
        }
    }
    out
}

/// Every fixed candidate (not the full factorial, which depends on the request), sorted by runs;
/// at equal runs the catalogue comes first, then the constructions in the order listed above.
pub fn fixed() -> Vec<OrthogonalArray> {
    let mut v = catalogue::all();
    v.extend(l18_six_level());
    v.extend(oa12_three_two());
    v.extend(replacement_arrays());
    for q in [7, 8, 9, 11, 13] {
        if let Ok(a) = (Bose { q }).build() {
            v.push(a.with_name(format!("L{}({q}^{})", q * q, q + 1)));
        }
    }
    if let Ok(a) = (RaoHamming { q: 2, n: 7 }).build() {
        v.push(a.with_name("L128(2^127)"));
    }
    // Drop an array whose runs and level multiset repeat an earlier one (L16(4^5) is also the
    // replacement OA(16, 4^5)); the first, the catalogue name, stays.
    let mut seen: Vec<(usize, Vec<u8>)> = Vec::new();
    v.retain(|a| {
        let mut lv = a.levels().to_vec();
        lv.sort_unstable();
        let key = (a.runs(), lv);
        let fresh = !seen.contains(&key);
        if fresh {
            seen.push(key);
        }
        fresh
    });
    v.sort_by_key(|a| a.runs());
    v
}

/// The minimum-aberration 2^(k-p) fractions of `k` two-level factors at the two smallest run
/// counts N (powers of two from 4 to 128) with N > k, N >= `min_runs` and N < 2^k (the full
/// factorial is a candidate of its own), named `2^(k-p)`.
pub fn fractions(k: usize, min_runs: usize) -> Vec<OrthogonalArray> {
    let full = 1usize.checked_shl(k as u32).unwrap_or(usize::MAX);
    (2..=7)
        .map(|m| 1usize << m)
        .filter(|&n| n > k && n >= min_runs && n < full)
        .take(2)
        .filter_map(|n| fractional::minimum_aberration(k, n).ok())
        .map(|f| f.to_array())
        .collect()
}

/// Least common multiple of the level counts: the runs of a balanced design are its multiples.
pub fn balanced_run_step(levels: &[u8]) -> usize {
    fn gcd(a: usize, b: usize) -> usize {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }
    levels
        .iter()
        .fold(1usize, |l, &s| l / gcd(l, s as usize) * s as usize)
}

/// Most work of one exchange pass (`runs x candidates x terms^2`) that [`d_optimal`] takes on;
/// a larger request gets no optimal candidate.
pub const MAX_OPTIMAL_WORK: usize = 400_000_000;

/// The seed of the exchange's random starts in [`d_optimal`] (fixed: the choice of design does
/// not depend on the run-order seed).
pub const OPTIMAL_SEED: u64 = 1;

/// D-optimal exact designs (Fedorov exchange, see [`super::optimal`]) over the full factorial
/// of `levels` (categorical factors, Helmert contrasts) for main effects plus the interactions
/// `pairs`, at each of `runs` that is below the full factorial's run count, within
/// [`MAX_OPTIMAL_WORK`] and estimable; named `D-optimal(N)`, one column per factor.
pub fn d_optimal(levels: &[u8], pairs: &[(usize, usize)], runs: &[usize]) -> Vec<OrthogonalArray> {
    let full: usize = levels.iter().map(|&s| s as usize).product();
    let factors: Vec<OptFactor> = levels
        .iter()
        .enumerate()
        .map(|(i, &s)| OptFactor {
            name: format!("f{i}"),
            levels: (0..s).map(|l| l.to_string()).collect(),
            numeric: None,
        })
        .collect();
    let terms = 1
        + levels.iter().map(|&s| s as usize - 1).sum::<usize>()
        + pairs
            .iter()
            .map(|&(x, y)| (levels[x] as usize - 1) * (levels[y] as usize - 1))
            .sum::<usize>();
    let mut out = Vec::new();
    for &n in runs {
        let work = n.saturating_mul(full).saturating_mul(terms * terms);
        if n >= full || n < terms || work > MAX_OPTIMAL_WORK {
            continue;
        }
        let req = Request {
            factors: factors.clone(),
            exclusions: Vec::new(),
            runs: n,
            model: Model::Main,
            criterion: Criterion::D,
            seed: OPTIMAL_SEED,
            starts: 5,
        };
        let Ok(d) = optimal_with_pairs(&req, pairs) else {
            continue;
        };
        let data: Vec<u8> = d.points.iter().flatten().map(|&l| l as u8).collect();
        if let Ok(a) = OrthogonalArray::new(format!("D-optimal({n})"), levels.to_vec(), data) {
            out.push(a);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::gwlp;

    #[test]
    fn the_new_arrays_have_strength_two() {
        let l18 = l18_six_level().unwrap();
        assert_eq!((l18.runs(), l18.level_spec()), (18, "6^1 3^6".to_string()));
        let a = oa12_three_two().unwrap();
        assert_eq!((a.runs(), a.level_spec()), (12, "3^1 2^4".to_string()));
        for a in [l18, a] {
            assert!(
                crate::design::properties::has_strength_by_counting(&a, 2),
                "{}",
                a.name()
            );
        }
        let r = replacement_arrays();
        assert!(r
            .iter()
            .any(|a| a.runs() == 8 && a.level_spec() == "2^4 4^1"));
        assert!(r.iter().all(|a| gwlp::strength(a) >= 2));
    }

    #[test]
    fn fractions_start_above_the_factor_count_and_stop_below_the_full_factorial() {
        // 7 factors: N > 7 gives 8 and 16 runs, 2^(7-4) and 2^(7-3).
        let f = fractions(7, 1);
        let names: Vec<&str> = f.iter().map(|a| a.name()).collect();
        assert_eq!(names, ["2^(7-4)", "2^(7-3)"]);
        // 3 factors: only 4 runs lie between 3 and the full 8 (2^(3-1), resolution III).
        assert_eq!(fractions(3, 1).len(), 1);
        assert!(fractions(3, 5).is_empty());
    }

    #[test]
    fn d_optimal_designs_are_estimable_at_the_model_size() {
        // 4 x 3 main effects: 1 + 3 + 2 = 6 terms; 6 runs cannot balance a 4-level factor.
        let d = d_optimal(&[4, 3], &[], &[6, 12]);
        assert_eq!(d.len(), 1, "12 runs is the full factorial and is not built");
        assert_eq!((d[0].name(), d[0].runs()), ("D-optimal(6)", 6));
        assert!(crate::design::properties::d_efficiency(&d[0]) > 0.5);
        assert_eq!(balanced_run_step(&[4, 3, 2]), 12);
    }

    #[test]
    fn full_factorial_is_in_standard_order_with_full_strength() {
        let f = full_factorial(&[4, 3]).unwrap();
        assert_eq!(f.name(), "full factorial 4x3");
        assert_eq!(
            (f.runs(), f.row(0), f.row(1), f.row(3)),
            (12, &[0u8, 0][..], &[0u8, 1][..], &[1u8, 0][..])
        );
        assert_eq!(gwlp::strength(&f), 2);
        assert!(full_factorial(&[17; 10]).is_none());
    }
}
