//! Notes on the balance of factorial data: which level combinations are empty, which factors
//! are not orthogonal in the data (so that type I sums of squares depend on the order of the
//! terms), which type of sums of squares the table uses, and pooling that breaks the model's
//! hierarchy.
//!
//! Two factors are orthogonal in the data when their table of counts is proportional,
//! `n_ij n = n_i. n_.j` for every pair of levels (an orthogonal array with every run present,
//! or any complete factorial with equal counts). A missing run breaks that, even when every
//! populated cell has one observation.

use super::anova::{Cells, SsType};
use super::factor::FactorColumn;
use std::collections::HashMap;

/// The notes for a fitted table: `terms` are every term (name, factor indices), `active` the
/// indices of the unpooled ones.
pub fn notes(
    factors: &[FactorColumn],
    cells: &Cells,
    terms: &[(String, Vec<usize>)],
    active: &[usize],
    ss_type: SsType,
) -> Vec<String> {
    let mut out = Vec::new();
    for (name, fs) in terms.iter().filter(|(_, fs)| fs.len() > 1) {
        let text = empty_cells_text(fs, factors, cells);
        if !text.is_empty() {
            out.push(format!("interaction '{name}'{text}"));
        }
    }
    let mut pairs = Vec::new();
    for i in 0..factors.len() {
        for j in i + 1..factors.len() {
            if let Some(why) = not_orthogonal(i, j, factors, cells) {
                pairs.push(format!(
                    "'{}' and '{}' ({why})",
                    factors[i].name, factors[j].name
                ));
            }
        }
    }
    let unequal = cells.count.iter().any(|&k| k != cells.count[0]);
    if !pairs.is_empty() {
        out.push(format!(
            "unbalanced data: factors not orthogonal in these data: {}",
            pairs.join("; ")
        ));
    }
    if (unequal || !pairs.is_empty()) && active.len() > 1 {
        out.push(format!(
            "unbalanced data: sequential (type I) sums of squares depend on the order of the terms; this table uses type {}",
            ss_type.label()
        ));
    }
    for (t, (name, fs)) in terms.iter().enumerate() {
        if active.contains(&t) {
            continue;
        }
        for &u in active {
            let (outer, ufs) = &terms[u];
            if ufs.len() > fs.len() && fs.iter().all(|f| ufs.contains(f)) {
                out.push(format!(
                    "pooling '{name}' while keeping '{outer}' breaks the model hierarchy ('{outer}' contains '{name}'): the '{outer}' row then also carries '{name}'; pool '{outer}' too, or keep '{name}'"
                ));
            }
        }
    }
    out
}

/// Why factors `i` and `j` are not orthogonal in the data (empty combinations or counts that
/// are not proportional), or `None` when they are.
fn not_orthogonal(i: usize, j: usize, factors: &[FactorColumn], cells: &Cells) -> Option<String> {
    let (li, lj) = (factors[i].n_levels(), factors[j].n_levels());
    let mut table: HashMap<(usize, usize), u128> = HashMap::new();
    let mut row = vec![0u128; li];
    let mut col = vec![0u128; lj];
    for (lv, &k) in cells.levels.iter().zip(&cells.count) {
        *table.entry((lv[i], lv[j])).or_default() += k as u128;
        row[lv[i]] += k as u128;
        col[lv[j]] += k as u128;
    }
    let n = cells.n as u128;
    let full = (li as u128) * (lj as u128);
    if (table.len() as u128) < full {
        let text = empty_cells_text(&[i, j], factors, cells);
        let text = text.trim_start_matches("; ").to_string();
        return Some(if text.is_empty() {
            format!(
                "{} of {full} level combinations empty",
                full - table.len() as u128
            )
        } else {
            text
        });
    }
    table
        .iter()
        .any(|(&(a, b), &c)| c * n != row[a] * col[b])
        .then(|| "counts not proportional".to_string())
}

/// The level combinations of `fs` with no observation, in words (at most ten named), or an
/// empty string when every combination is present or there are over a million.
pub fn empty_cells_text(fs: &[usize], factors: &[FactorColumn], cells: &Cells) -> String {
    let empty = empty_cells(fs, factors, cells, 10);
    if empty.0.is_empty() {
        return String::new();
    }
    let more = if empty.1 > empty.0.len() {
        format!(" and {} more", empty.1 - empty.0.len())
    } else {
        String::new()
    };
    format!("; no observation at {}{more}", empty.0.join("; "))
}

/// Up to `max` empty combinations of the levels of `fs` (as `a=x, b=y`) and how many there
/// are; nothing when the grid has over a million combinations.
fn empty_cells(
    fs: &[usize],
    factors: &[FactorColumn],
    cells: &Cells,
    max: usize,
) -> (Vec<String>, usize) {
    let dims: Vec<usize> = fs.iter().map(|&f| factors[f].n_levels()).collect();
    let Some(total) = dims
        .iter()
        .try_fold(1usize, |a, &d| a.checked_mul(d))
        .filter(|&t| t <= 1_000_000)
    else {
        return (Vec::new(), 0);
    };
    let mut seen = vec![false; total];
    for lv in &cells.levels {
        let mut key = 0;
        let mut stride = 1;
        for (&f, &d) in fs.iter().zip(&dims) {
            key += lv[f] * stride;
            stride *= d;
        }
        seen[key] = true;
    }
    let mut names = Vec::new();
    let mut count = 0;
    for (key, _) in seen.iter().enumerate().filter(|(_, s)| !**s) {
        count += 1;
        if names.len() < max {
            let mut rest = key;
            let parts: Vec<String> = fs
                .iter()
                .zip(&dims)
                .map(|(&f, &d)| {
                    let i = rest % d;
                    rest /= d;
                    format!("{}={}", factors[f].name, factors[f].levels[i])
                })
                .collect();
            names.push(parts.join(", "));
        }
    }
    (names, count)
}
