//! Why a record is rejected: the reasons, each with a clear message, and the whole-file checks
//! (duplicate shot ids, masses that differ from their lot, levels the design lacks).
//!
//! Per-row timing checks live with the velocity computation in [`super::process`]; this file
//! owns the reasons and the checks that need more than one row.

use super::join::{level_key, DesignLevels};
use super::schema::ShotLog;
use polars::prelude::PlHashMap;
use serde::Serialize;
use std::fmt;

/// Plausibility limits and tolerances for the checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckOptions {
    /// Lowest plausible velocity, m/s (default 100).
    pub v_min_m_s: f64,
    /// Highest plausible velocity, m/s (default 3000).
    pub v_max_m_s: f64,
    /// Largest allowed deviation of a projectile's mass from its lot median, percent (default 2).
    pub mass_tol_pct: f64,
    /// Smallest lot (same nose and material) on which the mass check runs (default 3).
    pub min_lot_size: usize,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            v_min_m_s: 100.0,
            v_max_m_s: 3000.0,
            mass_tol_pct: 2.0,
            min_lot_size: 3,
        }
    }
}

/// One reason a record was rejected.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum RejectReason {
    /// No shot id.
    MissingShotId,
    /// The interval cell is empty.
    IntervalMissing,
    /// The interval is zero.
    IntervalZero,
    /// The interval is negative.
    IntervalNegative {
        /// The interval read, us.
        interval_us: f64,
    },
    /// Spacing or a screen position is missing or not positive.
    SpacingInvalid {
        /// The column.
        column: String,
        /// What was found.
        found: String,
    },
    /// A timer channel did not trigger.
    ChannelNotTriggered {
        /// The timing column.
        column: String,
        /// The timer's mark, if any (empty cell otherwise).
        mark: Option<String>,
    },
    /// A number column holds text.
    NotANumber {
        /// The column.
        column: String,
        /// The text found.
        value: String,
    },
    /// Screen positions or trigger times are not increasing.
    ScreensOutOfOrder {
        /// What is out of order.
        detail: String,
    },
    /// The velocity is outside the plausible range.
    VelocityOutOfRange {
        /// The velocity, m/s.
        velocity_m_s: f64,
        /// Lower limit, m/s.
        min_m_s: f64,
        /// Upper limit, m/s.
        max_m_s: f64,
    },
    /// The shot id occurs on more than one row (every occurrence is rejected).
    DuplicateShotId {
        /// The id.
        shot_id: String,
        /// All lines where it occurs.
        lines: Vec<u64>,
    },
    /// The projectile mass is too far from the median of its lot.
    MassOffLot {
        /// The mass, g.
        mass_g: f64,
        /// The lot's median, g.
        lot_median_g: f64,
        /// The tolerance, percent.
        tol_pct: f64,
        /// The lot, as "nose/material".
        lot: String,
    },
    /// A number outside the range its quantity can take (an obliquity of 95 deg, a negative mass).
    OutOfDomain {
        /// The column.
        column: String,
        /// The value read.
        value: f64,
        /// The range it must lie in, in words.
        expected: &'static str,
    },
    /// A factor level the design does not have.
    LevelNotInDesign {
        /// The factor column.
        column: String,
        /// The level found ("" for an empty cell).
        value: String,
        /// The levels the design has.
        allowed: Vec<String>,
    },
}

impl RejectReason {
    /// A short machine-readable code, e.g. `interval_zero`.
    pub fn code(&self) -> &'static str {
        match self {
            RejectReason::MissingShotId => "missing_shot_id",
            RejectReason::IntervalMissing => "interval_missing",
            RejectReason::IntervalZero => "interval_zero",
            RejectReason::IntervalNegative { .. } => "interval_negative",
            RejectReason::SpacingInvalid { .. } => "spacing_invalid",
            RejectReason::ChannelNotTriggered { .. } => "channel_not_triggered",
            RejectReason::NotANumber { .. } => "not_a_number",
            RejectReason::ScreensOutOfOrder { .. } => "screens_out_of_order",
            RejectReason::VelocityOutOfRange { .. } => "velocity_out_of_range",
            RejectReason::DuplicateShotId { .. } => "duplicate_shot_id",
            RejectReason::MassOffLot { .. } => "mass_off_lot",
            RejectReason::LevelNotInDesign { .. } => "level_not_in_design",
            RejectReason::OutOfDomain { .. } => "out_of_domain",
        }
    }
}

impl fmt::Display for RejectReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RejectReason::MissingShotId => write!(f, "shot_id is empty"),
            RejectReason::IntervalMissing => write!(f, "interval_us is empty (no timer reading)"),
            RejectReason::IntervalZero => write!(f, "interval_us is zero"),
            RejectReason::IntervalNegative { interval_us } => {
                write!(f, "interval_us is negative ({interval_us}); channels swapped?")
            }
            RejectReason::SpacingInvalid { column, found } => {
                write!(f, "{column} is {found} (expected a positive distance in metres)")
            }
            RejectReason::ChannelNotTriggered { column, mark } => match mark {
                Some(m) => write!(f, "channel did not trigger: {column} reads '{m}'"),
                None => write!(f, "channel did not trigger: {column} is empty"),
            },
            RejectReason::NotANumber { column, value } => {
                write!(f, "{column}: '{value}' is not a number")
            }
            RejectReason::ScreensOutOfOrder { detail } => write!(f, "screens out of order: {detail}"),
            RejectReason::VelocityOutOfRange {
                velocity_m_s,
                min_m_s,
                max_m_s,
            } => write!(
                f,
                "velocity {velocity_m_s:.1} m/s outside the plausible range {min_m_s}-{max_m_s} m/s"
            ),
            RejectReason::DuplicateShotId { shot_id, lines } => {
                let list: Vec<String> = lines.iter().map(u64::to_string).collect();
                write!(f, "duplicate shot_id '{shot_id}' (lines {})", list.join(", "))
            }
            RejectReason::MassOffLot {
                mass_g,
                lot_median_g,
                tol_pct,
                lot,
            } => write!(
                f,
                "mass_g {mass_g} differs by {:.2} % from the median {lot_median_g} of lot {lot} (tolerance {tol_pct} %)",
                100.0 * (mass_g - lot_median_g).abs() / lot_median_g
            ),
            RejectReason::OutOfDomain {
                column,
                value,
                expected,
            } => write!(f, "{column} is {value} (expected {expected})"),
            RejectReason::LevelNotInDesign {
                column,
                value,
                allowed,
            } => write!(
                f,
                "{column} '{value}' is not a level of the design (levels: {})",
                allowed.join(", ")
            ),
        }
    }
}

/// The obliquities a shot can have, deg: from normal incidence up to (not at) grazing.
pub const OBLIQUITY_DOMAIN_DEG: std::ops::Range<f64> = 0.0..90.0;

/// The reason a finite number in `column` lies outside what its quantity can take, if it does:
/// obliquity and yaw magnitude in [0, 90) deg, masses, diameters and lengths above 0.
pub fn domain_reason(column: &str, value: f64) -> Option<RejectReason> {
    let (ok, expected) = match column {
        "obliquity_deg" => (
            OBLIQUITY_DOMAIN_DEG.contains(&value),
            "0 <= obliquity < 90 deg",
        ),
        "yaw_deg" => (value.abs() < 90.0, "|yaw| < 90 deg"),
        "mass_g" | "diameter_mm" => (value > 0.0, "a value > 0"),
        _ => (true, ""),
    };
    (!ok).then(|| RejectReason::OutOfDomain {
        column: column.into(),
        value,
        expected,
    })
}

/// Rows whose shot id occurs more than once: `(row, reason)` for every occurrence.
///
/// Found by sorting `(hash of id, row)` pairs in parallel and comparing the ids of equal hashes:
/// memory is walked in order, where a map of ten million ids would miss the cache on every row.
pub fn duplicate_ids(log: &ShotLog) -> Vec<(usize, RejectReason)> {
    use rayon::prelude::*;
    use std::hash::BuildHasher;
    let state = polars::prelude::PlRandomState::default();
    let mut keyed: Vec<(u64, usize)> = (0..log.height())
        .into_par_iter()
        .filter_map(|row| log.shot_id.get(row).map(|id| (state.hash_one(id), row)))
        .collect();
    keyed.par_sort_unstable();
    let mut out = Vec::new();
    let mut start = 0;
    while start < keyed.len() {
        let mut end = start + 1;
        while end < keyed.len() && keyed[end].0 == keyed[start].0 {
            end += 1;
        }
        if end - start > 1 {
            // Equal hashes: group the rows by their id (a collision keeps ids apart), rows
            // ascending within each id.
            let mut rows: Vec<(&str, usize)> = keyed[start..end]
                .iter()
                .map(|&(_, row)| (log.shot_id.get(row).unwrap_or_default(), row))
                .collect();
            rows.sort_unstable();
            for group in rows.chunk_by(|a, b| a.0 == b.0).filter(|g| g.len() > 1) {
                let lines: Vec<u64> = group.iter().map(|&(_, r)| log.lines[r]).collect();
                for &(id, row) in group {
                    out.push((
                        row,
                        RejectReason::DuplicateShotId {
                            shot_id: id.to_string(),
                            lines: lines.clone(),
                        },
                    ));
                }
            }
        }
        start = end;
    }
    out.sort_by_key(|(row, _)| *row);
    out
}

/// Small integer codes for the normalised levels of a text column (None: column absent).
fn level_codes(log: &ShotLog, name: &str) -> Vec<u32> {
    let Some(col) = log.text_column(name) else {
        return vec![0; log.height()];
    };
    let mut raw: PlHashMap<Option<&str>, u32> = PlHashMap::default();
    let mut keys: PlHashMap<String, u32> = PlHashMap::default();
    col.iter()
        .map(|v| {
            *raw.entry(v).or_insert_with(|| {
                let key = v.map(level_key).unwrap_or_default();
                let next = keys.len() as u32;
                *keys.entry(key).or_insert(next)
            })
        })
        .collect()
}

/// Median of a non-empty slice (sorted copy).
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Rows whose mass differs from the median of its lot (same nose and material) by more than the
/// tolerance; lots smaller than `min_lot_size` are not checked.
pub fn mass_off_lot(log: &ShotLog, options: &CheckOptions) -> Vec<(usize, RejectReason)> {
    let Some(masses) = log.number_column("mass_g") else {
        return Vec::new();
    };
    let (noses, materials) = (level_codes(log, "nose"), level_codes(log, "material"));
    let mut lots: PlHashMap<(u32, u32), Vec<usize>> = PlHashMap::default();
    for (row, cell) in masses.iter().enumerate() {
        if cell.value().is_some_and(f64::is_finite) {
            lots.entry((noses[row], materials[row]))
                .or_default()
                .push(row);
        }
    }
    // The lot as written on its first row (the grouping itself is case-insensitive).
    let lot_name = |row: usize| {
        let part = |name: &str| log.text_at(name, row).unwrap_or("?").to_string();
        format!("{}/{}", part("nose"), part("material"))
    };
    let mut out = Vec::new();
    for rows in lots.into_values() {
        if rows.len() < options.min_lot_size {
            continue;
        }
        let values: Vec<f64> = rows.iter().filter_map(|&r| masses[r].value()).collect();
        let med = median(&values);
        for (&row, &m) in rows.iter().zip(&values) {
            if (m - med).abs() > options.mass_tol_pct / 100.0 * med.abs() {
                out.push((
                    row,
                    RejectReason::MassOffLot {
                        mass_g: m,
                        lot_median_g: med,
                        tol_pct: options.mass_tol_pct,
                        lot: lot_name(rows[0]),
                    },
                ));
            }
        }
    }
    out.sort_by_key(|(row, _)| *row);
    out
}

/// Rows with a factor level the design lacks (factors the log does not have are skipped).
pub fn levels_not_in_design(log: &ShotLog, levels: &DesignLevels) -> Vec<(usize, RejectReason)> {
    let mut out = Vec::new();
    for (factor, allowed) in levels.factors.iter().zip(&levels.allowed) {
        let values: Vec<Option<String>> = if let Some(col) = log.text_column(factor) {
            col.iter().map(|v| v.map(str::to_string)).collect()
        } else if let Some(col) = log.number_column(factor) {
            col.iter()
                .map(|c| c.value().map(|v| v.to_string()))
                .collect()
        } else {
            continue;
        };
        for (row, value) in values.iter().enumerate() {
            let ok = value
                .as_deref()
                .is_some_and(|v| allowed.contains(&level_key(v)));
            if !ok {
                out.push((
                    row,
                    RejectReason::LevelNotInDesign {
                        column: factor.clone(),
                        value: value.clone().unwrap_or_default(),
                        allowed: levels.display_levels(factor),
                    },
                ));
            }
        }
    }
    out.sort_by_key(|(row, _)| *row);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duplicates_are_grouped_by_id_with_every_line() {
        use crate::data::schema::{log_from_text, ColumnMap};
        // Two ids repeated, interleaved, one of them three times; the rest unique; a row without
        // an id is not a duplicate of another row without one.
        let text =
            "shot_id,spacing_m,interval_us\nA,1,1\nB,1,1\nA,1,1\nC,1,1\nB,1,1\nA,1,1\n,1,1\n,1,1\n";
        let log = log_from_text(text, &ColumnMap::default()).unwrap();
        let found: Vec<(usize, String)> = duplicate_ids(&log)
            .into_iter()
            .map(|(row, r)| (row, r.to_string()))
            .collect();
        let a = "duplicate shot_id 'A' (lines 2, 4, 7)".to_string();
        let b = "duplicate shot_id 'B' (lines 3, 6)".to_string();
        assert_eq!(
            found,
            vec![
                (0, a.clone()),
                (1, b.clone()),
                (2, a.clone()),
                (4, b),
                (5, a)
            ]
        );
    }

    #[test]
    fn median_odd_and_even() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn reasons_read_clearly() {
        let r = RejectReason::DuplicateShotId {
            shot_id: "S3".into(),
            lines: vec![4, 9],
        };
        assert_eq!(r.to_string(), "duplicate shot_id 'S3' (lines 4, 9)");
        assert_eq!(r.code(), "duplicate_shot_id");
        let r = RejectReason::MassOffLot {
            mass_g: 84.0,
            lot_median_g: 80.0,
            tol_pct: 2.0,
            lot: "ogive/steel".into(),
        };
        assert_eq!(
            r.to_string(),
            "mass_g 84 differs by 5.00 % from the median 80 of lot ogive/steel (tolerance 2 %)"
        );
    }
}
