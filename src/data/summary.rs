//! Per-condition summaries of good shots: count, mean, SD and CV of velocity, grouped by any
//! columns of the log (charge, nose, material, ...), computed by a polars lazy group-by with an
//! explicitly two-pass variance (the group mean first, then the sum of squared deviations).

use super::process::GoodShot;
use super::schema::ShotLog;
use super::DataError;
use crate::table::TextColumn;
use polars::prelude::*;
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
    /// Coefficient of variation, percent (None with one shot).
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
    columns.summarise()
}

/// One `by` column of the good shots.
#[derive(Debug)]
enum KeyColumn {
    /// A text column of the log.
    Text(TextColumn),
    /// A numeric column of the log.
    Number(Vec<Option<f64>>),
}

/// The columns of the good shots that [`summarise`] groups, gathered shot by shot (from a
/// whole log or from the chunks of a streamed one): the `by` values, the velocity and the
/// impact velocity, a few bytes per shot.
#[derive(Debug)]
pub struct SummaryColumns {
    by: Vec<String>,
    keys: Vec<KeyColumn>,
    velocity_m_s: Vec<f64>,
    impact_m_s: Vec<Option<f64>>,
}

impl SummaryColumns {
    /// Empty columns for grouping by `by`; a name the log (`log`: any chunk of it) has no column
    /// for is an error listing the columns it has.
    pub fn new(log: &ShotLog, by: &[String]) -> Result<Self, DataError> {
        let mut keys = Vec::new();
        for name in by {
            if log.text_column(name).is_some() {
                keys.push(KeyColumn::Text(TextColumn::default()));
            } else if log.number_column(name).is_some() {
                keys.push(KeyColumn::Number(Vec::new()));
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
            keys,
            velocity_m_s: Vec::new(),
            impact_m_s: Vec::new(),
        })
    }

    /// Adds one good shot (`shot.row` indexes `log`).
    pub fn push(&mut self, log: &ShotLog, shot: &GoodShot) {
        for (name, key) in self.by.iter().zip(&mut self.keys) {
            match key {
                KeyColumn::Text(c) => c.push(log.text_at(name, shot.row)),
                KeyColumn::Number(c) => c.push(log.number(name, shot.row)),
            }
        }
        self.velocity_m_s.push(shot.velocity_m_s);
        self.impact_m_s.push(shot.impact_velocity_m_s);
    }

    /// The summary of every group, in the order of the `by` values (nulls last).
    pub fn summarise(self) -> Result<Vec<GroupSummary>, DataError> {
        let by = self.by;
        let n_rows = self.velocity_m_s.len();
        let mut columns: Vec<Column> = Vec::new();
        let mut numeric = Vec::new();
        for (name, key) in by.iter().zip(self.keys) {
            match key {
                KeyColumn::Text(c) => {
                    let values: Vec<Option<&str>> = c.iter().collect();
                    columns.push(Column::new(name.as_str().into(), values));
                    numeric.push(false);
                }
                KeyColumn::Number(values) => {
                    columns.push(Column::new(name.as_str().into(), values));
                    numeric.push(true);
                }
            }
        }
        let group_names: Vec<String> = if by.is_empty() {
            columns.push(Column::new("all".into(), vec!["all"; n_rows]));
            vec!["all".to_string()]
        } else {
            by.to_vec()
        };
        columns.push(Column::new("velocity_m_s".into(), self.velocity_m_s));
        columns.push(Column::new("impact_m_s".into(), self.impact_m_s));
        group(
            DataFrame::new(n_rows, columns)?,
            &by,
            &group_names,
            &numeric,
        )
    }
}

/// The polars group-by of the gathered columns, and its result as [`GroupSummary`]s.
fn group(
    frame: DataFrame,
    by: &[String],
    group_names: &[String],
    numeric: &[bool],
) -> Result<Vec<GroupSummary>, DataError> {
    let v = || col("velocity_m_s");
    let deviation = || v() - v().mean();
    let keys: Vec<Expr> = group_names.iter().map(|n| col(n.as_str())).collect();
    let sort_by: Vec<PlSmallStr> = group_names
        .iter()
        .map(|n| PlSmallStr::from(n.as_str()))
        .collect();
    let out = frame
        .lazy()
        .group_by(keys)
        .agg([
            len().cast(DataType::Float64).alias("n"),
            v().mean().alias("mean"),
            (deviation() * deviation()).sum().alias("ss"),
            col("impact_m_s").mean().alias("impact_mean"),
        ])
        .sort(
            sort_by,
            SortMultipleOptions::default().with_nulls_last(true),
        )
        .collect()?;
    let f64s = |name: &str| -> Result<Vec<Option<f64>>, DataError> {
        Ok(out
            .column(name)?
            .cast(&DataType::Float64)?
            .f64()?
            .iter()
            .collect())
    };
    let (n, mean, ss, impact) = (f64s("n")?, f64s("mean")?, f64s("ss")?, f64s("impact_mean")?);
    let mut key_columns: Vec<Vec<KeyValue>> = Vec::new();
    for (name, &is_num) in by.iter().zip(numeric) {
        let c = out.column(name)?;
        key_columns.push(if is_num {
            c.f64()?.iter().map(KeyValue::Number).collect()
        } else {
            c.str()?
                .iter()
                .map(|s| KeyValue::Text(s.map(String::from)))
                .collect()
        });
    }
    let mut groups = Vec::with_capacity(out.height());
    for g in 0..out.height() {
        let count = n[g].unwrap_or(0.0) as usize;
        let m = mean[g].unwrap_or(f64::NAN);
        let sd = (count > 1).then(|| (ss[g].unwrap_or(0.0) / (count as f64 - 1.0)).sqrt());
        groups.push(GroupSummary {
            keys: by
                .iter()
                .cloned()
                .zip(key_columns.iter().map(|c| c[g].clone()))
                .collect(),
            n: count,
            mean_velocity_m_s: m,
            sd_velocity_m_s: sd,
            cv_percent: sd.map(|s| 100.0 * s / m),
            mean_impact_velocity_m_s: impact[g],
        });
    }
    Ok(groups)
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
