//! Matching shots to the rows of a design by their factor levels, so that a per-row response
//! (a critical angle, a measured ricochet angle, a velocity) can flow into range analysis and
//! ANOVA; and the level sets used to reject a shot whose level the design lacks.
//!
//! Levels compare by a normalised key: a cell that parses as a number compares as that number
//! (`30`, `30.0` and `3e1` are one level); text compares trimmed and case-insensitively.

use super::schema::ShotLog;
use super::DataError;
use crate::table::Table;
use std::collections::{BTreeSet, HashMap, HashSet};

/// The normalised comparison key of a level.
pub fn level_key(value: &str) -> String {
    let t = value.trim();
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => {
            // Normalise -0 and integral floats so that "30" and "30.0" agree.
            let x = if x == 0.0 { 0.0 } else { x };
            format!("{x:?}")
        }
        _ => t.to_lowercase(),
    }
}

/// The allowed levels of each factor of a design.
#[derive(Debug, Clone, Default)]
pub struct DesignLevels {
    /// Factor (column) names.
    pub factors: Vec<String>,
    /// Normalised keys of each factor's levels.
    pub allowed: Vec<HashSet<String>>,
    shown: Vec<BTreeSet<String>>,
}

impl DesignLevels {
    /// The levels of `factor` as written in the design, sorted.
    pub fn display_levels(&self, factor: &str) -> Vec<String> {
        self.factors
            .iter()
            .position(|f| f == factor)
            .map(|i| self.shown[i].iter().cloned().collect())
            .unwrap_or_default()
    }
}

/// The columns a design file and a shot log are matched on when no factors are named: those of
/// these that both files have.
pub const LOG_FACTOR_COLUMNS: [&str; 6] = [
    "charge_g",
    "nose",
    "material",
    "mass_g",
    "diameter_mm",
    "obliquity_deg",
];

/// The levels of a design file (CSV or Parquet) that a shot log is checked against: the named
/// factor columns, or by default those of [`LOG_FACTOR_COLUMNS`] that the design and the log
/// share.
pub fn design_levels_for_log(
    path: &std::path::Path,
    factors: &[String],
    log: &super::schema::ShotLog,
) -> Result<DesignLevels, DataError> {
    let table = crate::table::read_table(path, crate::table::CsvOptions::default())?;
    let factors: Vec<String> = if factors.is_empty() {
        LOG_FACTOR_COLUMNS
            .iter()
            .filter(|f| {
                table.has_column(f)
                    && (log.text_column(f).is_some() || log.number_column(f).is_some())
            })
            .map(|f| f.to_string())
            .collect()
    } else {
        factors.to_vec()
    };
    if factors.is_empty() {
        return Err(DataError::Design(format!(
            "{}: the design shares no factor column with the log (give --factors)",
            path.display()
        )));
    }
    Ok(Design::from_table(&table, &factors)?.levels())
}

/// A design's factor columns: one row of levels per run.
#[derive(Debug, Clone)]
pub struct Design {
    /// Factor names, in the order of `rows[i]`.
    pub factors: Vec<String>,
    /// Levels as written, `rows[run][factor]`.
    pub rows: Vec<Vec<String>>,
}

impl Design {
    /// Builds a design from rows of levels; every row must have one level per factor.
    pub fn new(factors: Vec<String>, rows: Vec<Vec<String>>) -> Result<Self, DataError> {
        if factors.is_empty() {
            return Err(DataError::Design("no factor columns given".into()));
        }
        for (i, r) in rows.iter().enumerate() {
            if r.len() != factors.len() {
                return Err(DataError::Design(format!(
                    "run {}: {} levels for {} factors",
                    i + 1,
                    r.len(),
                    factors.len()
                )));
            }
        }
        Ok(Self { factors, rows })
    }

    /// Reads the named factor columns of a design table; an empty cell is an error naming its line.
    pub fn from_table(table: &Table, factors: &[String]) -> Result<Self, DataError> {
        let mut columns = Vec::new();
        for f in factors {
            columns.push(table.text(f)?);
        }
        let mut rows = Vec::with_capacity(table.height());
        for row in 0..table.height() {
            let mut levels = Vec::with_capacity(factors.len());
            for (f, col) in factors.iter().zip(&columns) {
                match &col[row] {
                    Some(v) => levels.push(v.clone()),
                    None => {
                        return Err(DataError::Design(format!(
                            "{}: line {}: column '{f}' is empty (every run needs a level)",
                            table.path().display(),
                            table.line(row)
                        )))
                    }
                }
            }
            rows.push(levels);
        }
        Self::new(factors.to_vec(), rows)
    }

    /// The set of levels of each factor.
    pub fn levels(&self) -> DesignLevels {
        let mut allowed = vec![HashSet::new(); self.factors.len()];
        let mut shown = vec![BTreeSet::new(); self.factors.len()];
        for r in &self.rows {
            for (i, v) in r.iter().enumerate() {
                allowed[i].insert(level_key(v));
                shown[i].insert(v.clone());
            }
        }
        DesignLevels {
            factors: self.factors.clone(),
            allowed,
            shown,
        }
    }
}

/// The shots matched to one design run and their response.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResponse {
    /// Indices (into the shots given) of the shots on this run.
    pub shots: Vec<usize>,
    /// Mean response of those shots (None when none matched).
    pub mean: Option<f64>,
    /// Sample standard deviation (two-pass; None with fewer than two shots).
    pub sd: Option<f64>,
}

/// A shot that matched no run (or more than one).
#[derive(Debug, Clone, PartialEq)]
pub struct Unmatched {
    /// Index into the shots given.
    pub shot: usize,
    /// Why it did not match.
    pub reason: String,
}

/// The result of matching shots to a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Joined {
    /// One entry per design run, in design order.
    pub runs: Vec<RunResponse>,
    /// Shots that could not be placed.
    pub unmatched: Vec<Unmatched>,
}

/// Matches each shot (its levels, in the design's factor order) to the design run with the same
/// levels, and gives each run the mean and SD of its shots' responses.
pub fn join(
    design: &Design,
    shot_levels: &[Vec<Option<String>>],
    responses: &[f64],
) -> Result<Joined, DataError> {
    if shot_levels.len() != responses.len() {
        return Err(DataError::Design(format!(
            "{} shots but {} responses",
            shot_levels.len(),
            responses.len()
        )));
    }
    let mut index: HashMap<Vec<String>, Vec<usize>> = HashMap::new();
    for (run, levels) in design.rows.iter().enumerate() {
        index
            .entry(levels.iter().map(|v| level_key(v)).collect())
            .or_default()
            .push(run);
    }
    let mut runs: Vec<Vec<usize>> = vec![Vec::new(); design.rows.len()];
    let mut unmatched = Vec::new();
    for (shot, levels) in shot_levels.iter().enumerate() {
        if levels.len() != design.factors.len() {
            return Err(DataError::Design(format!(
                "shot {shot}: {} levels for {} factors",
                levels.len(),
                design.factors.len()
            )));
        }
        if let Some(i) = levels.iter().position(Option::is_none) {
            unmatched.push(Unmatched {
                shot,
                reason: format!("no level for {}", design.factors[i]),
            });
            continue;
        }
        let key: Vec<String> = levels
            .iter()
            .map(|v| level_key(v.as_deref().unwrap_or("")))
            .collect();
        match index.get(&key).map(Vec::as_slice) {
            Some([run]) => runs[*run].push(shot),
            Some(many) => unmatched.push(Unmatched {
                shot,
                reason: format!(
                    "levels match runs {} (the design repeats them; assign the run explicitly)",
                    many.iter()
                        .map(|r| (r + 1).to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
            None => unmatched.push(Unmatched {
                shot,
                reason: format!(
                    "no run has levels {}",
                    design
                        .factors
                        .iter()
                        .zip(levels)
                        .map(|(f, v)| format!("{f}={}", v.as_deref().unwrap_or("")))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            }),
        }
    }
    let runs = runs
        .into_iter()
        .map(|shots| {
            let values: Vec<f64> = shots.iter().map(|&s| responses[s]).collect();
            let (mean, sd) = mean_sd(&values);
            RunResponse { shots, mean, sd }
        })
        .collect();
    Ok(Joined { runs, unmatched })
}

/// The levels of `factors` for the given log rows, as [`join`] takes them: text columns as
/// written, numeric columns as their numbers; a factor the log lacks is an error.
pub fn shot_levels(
    log: &ShotLog,
    rows: &[usize],
    factors: &[String],
) -> Result<Vec<Vec<Option<String>>>, DataError> {
    let mut columns: Vec<Vec<Option<String>>> = Vec::with_capacity(factors.len());
    for f in factors {
        let col: Vec<Option<String>> = if let Some(c) = log.text_column(f) {
            rows.iter().map(|&r| c.get(r).map(str::to_string)).collect()
        } else if let Some(c) = log.number_column(f) {
            rows.iter()
                .map(|&r| c[r].value().map(|v| v.to_string()))
                .collect()
        } else {
            return Err(DataError::Design(format!(
                "{}: the log has no column '{f}' to match the design on",
                log.path.display()
            )));
        };
        columns.push(col);
    }
    Ok((0..rows.len())
        .map(|i| columns.iter().map(|c| c[i].clone()).collect())
        .collect())
}

/// Two-pass mean and sample SD (None for the mean of nothing, the SD of fewer than two).
pub fn mean_sd(values: &[f64]) -> (Option<f64>, Option<f64>) {
    if values.is_empty() {
        return (None, None);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (Some(mean), None);
    }
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    (Some(mean), Some((ss / (n - 1.0)).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &str) -> Option<String> {
        Some(v.to_string())
    }

    #[test]
    fn velocities_of_a_log_flow_to_design_runs() {
        use crate::data::process::{process, VelocityOptions};
        use crate::data::schema::{log_from_text, ColumnMap};
        let text = "shot_id,nose,charge_g,spacing_m,interval_us\n1,ogive,60,1,1250\n2,ogive,60,1,1000\n3,flat,80,1,1250\n4,conical,60,1,1250\n";
        let log = log_from_text(text, &ColumnMap::default()).unwrap();
        let p = process(&log, &VelocityOptions::default());
        let factors = vec!["nose".to_string(), "charge_g".to_string()];
        let design = Design::new(
            factors.clone(),
            vec![
                vec!["ogive".into(), "60".into()],
                vec!["flat".into(), "80".into()],
            ],
        )
        .unwrap();
        let rows: Vec<usize> = p.shots.iter().map(|s| s.row).collect();
        let levels = shot_levels(&log, &rows, &factors).unwrap();
        let v: Vec<f64> = p.shots.iter().map(|s| s.velocity_m_s).collect();
        let j = join(&design, &levels, &v).unwrap();
        // Run 1: 800 and 1000 m/s -> mean 900; run 2: 800; shot 4 (conical) unmatched.
        assert_eq!(j.runs[0].mean, Some(900.0));
        assert_eq!(j.runs[1].mean, Some(800.0));
        assert_eq!(j.unmatched.len(), 1);
        assert_eq!(j.unmatched[0].shot, 3);
        assert!(shot_levels(&log, &rows, &["material".to_string()]).is_err());
    }

    #[test]
    fn keys_normalise_numbers_and_case() {
        assert_eq!(level_key("30"), level_key("30.0"));
        assert_eq!(level_key(" Ogive "), level_key("ogive"));
        assert_ne!(level_key("30"), level_key("30.5"));
    }

    #[test]
    fn shots_flow_to_runs_and_strays_are_listed() {
        let design = Design::new(
            vec!["nose".into(), "charge_g".into()],
            vec![
                vec!["ogive".into(), "30".into()],
                vec!["flat".into(), "30".into()],
                vec!["ogive".into(), "40".into()],
            ],
        )
        .unwrap();
        let shots = vec![
            vec![s("Ogive"), s("30.0")],
            vec![s("flat"), s("30")],
            vec![s("ogive"), s("30")],
            vec![s("conical"), s("30")],
            vec![None, s("40")],
        ];
        let responses = [60.0, 52.0, 62.0, 55.0, 58.0];
        let j = join(&design, &shots, &responses).unwrap();
        assert_eq!(j.runs[0].shots, vec![0, 2]);
        assert_eq!(j.runs[0].mean, Some(61.0));
        // SD of {60, 62}: sqrt(((-1)^2 + 1^2) / 1) = sqrt(2).
        assert_eq!(j.runs[0].sd, Some(2f64.sqrt()));
        assert_eq!(j.runs[1].mean, Some(52.0));
        assert_eq!(j.runs[2].mean, None);
        assert_eq!(j.unmatched.len(), 2);
        assert_eq!(j.unmatched[0].shot, 3);
        assert!(j.unmatched[0].reason.contains("nose=conical"));
        assert_eq!(j.unmatched[1].reason, "no level for nose");
        let levels = design.levels();
        assert!(levels.allowed[1].contains(&level_key("40.0")));
        assert_eq!(levels.display_levels("nose"), vec!["flat", "ogive"]);
    }
}
