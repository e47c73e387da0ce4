//! Per-condition summaries of good shots: count, mean, SD and CV of velocity, grouped by any
//! columns of the log (charge, nose, material, ...), gathered shot by shot into per-group
//! compensated sums, with an explicitly two-pass variance (the group mean first, then the sum
//! of squared deviations over a second walk of the same shots): memory holds the groups, not
//! the shots.

use super::process::GoodShot;
use super::schema::ShotLog;
use super::DataError;
use crate::sum::NeumaierSum as Sum;
use serde::Serialize;

/// The value of a grouping column in one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum KeyValue {
    /// A numeric column (None for an empty cell).
    Number(Option<f64>),
    /// A text column (None for an empty cell).
    Text(Option<String>),
}

/// The summary of one condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupSummary {
    /// The grouping columns and their values, in `by` order.
    #[serde(skip)]
    pub keys: Vec<(String, KeyValue)>,
    /// Number of good shots.
    pub n: usize,
    /// Mean measured velocity, m/s.
    pub mean_velocity_m_s: f64,
    /// Sample SD of the measured velocity, m/s (None with one shot).
    pub sd_velocity_m_s: Option<f64>,
    /// Coefficient of variation, percent (None with one shot; `cv_pct` in JSON, as every percent).
    #[serde(rename = "cv_pct")]
    pub cv_percent: Option<f64>,
    /// Mean impact velocity, m/s (None when no shot has one).
    pub mean_impact_velocity_m_s: Option<f64>,
}

/// Groups the good shots by the canonical columns `by` and summarises their velocities; with no
/// `by` columns there is one group of all shots.
pub fn summarise(
    log: &ShotLog,
    shots: &[GoodShot],
    by: &[String],
) -> Result<Vec<GroupSummary>, DataError> {
    let mut columns = SummaryColumns::new(log, by)?;
    for s in shots {
        columns.push(log, s);
    }
    let mut deviations = columns.deviations();
    for s in shots {
        deviations.push(log, s);
    }
    Ok(deviations.finish())
}

/// The value of one `by` column on one row, as a hashable, ordered key.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum Key {
    /// A number by its bits (-0 as 0), or None for an empty cell.
    Number(Option<u64>),
    /// A text cell, or None for an empty one.
    Text(Option<String>),
}

impl Key {
    fn number(x: Option<f64>) -> Self {
        Key::Number(x.map(|v| if v == 0.0 { 0.0f64 } else { v }.to_bits()))
    }

    /// Ascending, empty cells last (the order of the printed groups).
    fn cmp(&self, other: &Key) -> std::cmp::Ordering {
        use std::cmp::Ordering;
        match (self, other) {
            (Key::Number(a), Key::Number(b)) => match (a, b) {
                (Some(a), Some(b)) => f64::from_bits(*a).total_cmp(&f64::from_bits(*b)),
                (None, None) => Ordering::Equal,
                (None, _) => Ordering::Greater,
                (_, None) => Ordering::Less,
            },
            (Key::Text(a), Key::Text(b)) => match (a, b) {
                (Some(a), Some(b)) => a.cmp(b),
                (None, None) => Ordering::Equal,
                (None, _) => Ordering::Greater,
                (_, None) => Ordering::Less,
            },
            (Key::Number(_), Key::Text(_)) => Ordering::Less,
            (Key::Text(_), Key::Number(_)) => Ordering::Greater,
        }
    }

    fn value(&self) -> KeyValue {
        match self {
            Key::Number(b) => KeyValue::Number(b.map(f64::from_bits)),
            Key::Text(t) => KeyValue::Text(t.clone()),
        }
    }
}

/// One group's running sums.
#[derive(Debug, Clone, Default)]
struct Group {
    n: usize,
    velocity: Sum,
    impact: Sum,
    n_impact: usize,
    /// Second pass: squared deviations from the group mean, and the deviations themselves.
    ss: Sum,
    dev: Sum,
}

/// The good shots' groups, gathered shot by shot (from a whole log or from the chunks of a
/// streamed one): per distinct combination of the `by` values a count and compensated sums of
/// the velocity and impact velocity, so that memory holds the groups, not the shots. The SD is
/// two-pass: [`SummaryColumns::deviations`] starts the second walk over the same shots.
#[derive(Debug)]
pub struct SummaryColumns {
    by: Vec<String>,
    numeric: Vec<bool>,
    groups: std::collections::HashMap<Vec<Key>, Group>,
}

impl SummaryColumns {
    /// Empty groups for grouping by `by`; a name the log (`log`: any chunk of it) has no column
    /// for is an error listing the columns it has.
    pub fn new(log: &ShotLog, by: &[String]) -> Result<Self, DataError> {
        let mut numeric = Vec::new();
        for name in by {
            if log.text_column(name).is_some() {
                numeric.push(false);
            } else if log.number_column(name).is_some() {
                numeric.push(true);
            } else {
                return Err(DataError::Schema {
                    path: log.path.clone(),
                    message: format!(
                        "cannot group by '{name}': the log has no such column (grouping columns: {})",
                        log.text
                            .keys()
                            .chain(log.numbers.keys())
                            .copied()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
            }
        }
        Ok(Self {
            by: by.to_vec(),
            numeric,
            groups: std::collections::HashMap::new(),
        })
    }

    fn key(&self, log: &ShotLog, shot: &GoodShot) -> Vec<Key> {
        self.by
            .iter()
            .zip(&self.numeric)
            .map(|(name, &num)| {
                if num {
                    Key::number(log.number(name, shot.row))
                } else {
                    Key::Text(log.text_at(name, shot.row).map(str::to_string))
                }
            })
            .collect()
    }

    /// Adds one good shot (`shot.row` indexes `log`): first pass.
    pub fn push(&mut self, log: &ShotLog, shot: &GoodShot) {
        let key = self.key(log, shot);
        let g = self.groups.entry(key).or_default();
        g.n += 1;
        g.velocity.add(shot.velocity_m_s);
        if let Some(v) = shot.impact_velocity_m_s {
            g.impact.add(v);
            g.n_impact += 1;
        }
    }

    /// The second pass, over the same shots in any order: their deviations from the group means.
    pub fn deviations(self) -> SummaryDeviations {
        SummaryDeviations { columns: self }
    }
}

/// The second pass of [`SummaryColumns`].
#[derive(Debug)]
pub struct SummaryDeviations {
    columns: SummaryColumns,
}

impl SummaryDeviations {
    /// Adds the deviation of one good shot from its group's mean.
    pub fn push(&mut self, log: &ShotLog, shot: &GoodShot) {
        let key = self.columns.key(log, shot);
        if let Some(g) = self.columns.groups.get_mut(&key) {
            let e = shot.velocity_m_s - g.velocity.total() / g.n as f64;
            g.ss.add(e * e);
            g.dev.add(e);
        }
    }

    /// The summary of every group, in the order of the `by` values (ascending, empty cells
    /// last).
    pub fn finish(self) -> Vec<GroupSummary> {
        let SummaryColumns { by, groups, .. } = self.columns;
        let mut groups: Vec<(Vec<Key>, Group)> = groups.into_iter().collect();
        groups.sort_by(|(a, _), (b, _)| {
            a.iter()
                .zip(b)
                .map(|(x, y)| x.cmp(y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        groups
            .into_iter()
            .map(|(key, g)| {
                let n = g.n as f64;
                let m = g.velocity.total() / n;
                // Two-pass sum of squares, corrected by the summed deviations.
                let ss = (g.ss.total() - g.dev.total() * g.dev.total() / n).max(0.0);
                let sd = (g.n > 1).then(|| (ss / (n - 1.0)).sqrt());
                GroupSummary {
                    keys: by.iter().cloned().zip(key.iter().map(Key::value)).collect(),
                    n: g.n,
                    mean_velocity_m_s: m,
                    sd_velocity_m_s: sd,
                    cv_percent: sd.map(|s| 100.0 * s / m),
                    mean_impact_velocity_m_s: (g.n_impact > 0)
                        .then(|| g.impact.total() / g.n_impact as f64),
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::process::{process, VelocityOptions};
    use crate::data::schema::{log_from_table, ColumnMap};
    use crate::table::{read_csv_bytes, CsvOptions};
    use std::path::Path;

    #[test]
    fn groups_by_charge_with_two_pass_sd() {
        // Spacing 1 m: intervals 1250, 1000, 1250 us give 800, 1000, 800 m/s (charge 30 g: mean
        // 800, SD 0; charge 40 g: 1000 and 1250 us -> 1000 and 800). Charge 40: mean 900,
        // SD = sqrt((100^2 + 100^2) / 1) = 141.4213562373095, CV = 15.713484026367723 %.
        let text = "shot_id,charge_g,spacing_m,interval_us\n1,30,1,1250\n2,40,1,1000\n3,30,1,1250\n4,40,1,1250\n5,50,1,1000\n";
        let t = read_csv_bytes(
            Path::new("l.csv"),
            text.as_bytes().to_vec(),
            CsvOptions::default(),
        )
        .unwrap();
        let log = log_from_table(&t, &ColumnMap::default()).unwrap();
        let p = process(&log, &VelocityOptions::default());
        let g = summarise(&log, &p.shots, &["charge_g".to_string()]).unwrap();
        assert_eq!(g.len(), 3);
        assert_eq!(g[0].keys[0].1, KeyValue::Number(Some(30.0)));
        assert_eq!(
            (g[0].n, g[0].mean_velocity_m_s, g[0].sd_velocity_m_s),
            (2, 800.0, Some(0.0))
        );
        assert_eq!(g[1].n, 2);
        assert!((g[1].sd_velocity_m_s.unwrap() - 141.421_356_237_309_5).abs() < 1e-9);
        assert!((g[1].cv_percent.unwrap() - 15.713484026367723).abs() < 1e-9);
        assert_eq!(g[2].sd_velocity_m_s, None);
        let all = summarise(&log, &p.shots, &[]).unwrap();
        assert_eq!(all[0].n, 5);
        assert!(summarise(&log, &p.shots, &["nose".to_string()]).is_err());
    }
}
