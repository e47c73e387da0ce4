//! Factor columns: text labels turned into level codes.
//!
//! Level order: ascending by value when every label parses as a number (so 800, 900, 1000 sort
//! as numbers), otherwise the order in which labels are first seen in the data. A design may fix
//! the levels instead ([`FactorColumn::with_levels`]); then a label outside the list is an error.
//!
//! Labels that are the same number (`1`, `1.0`, `1e0`) are one level, named as first written:
//! the `_noted` constructors say which spellings were merged.

use super::StatsError;
use std::collections::HashMap;

/// One factor: its name, level labels in order, and the level code of every observation.
#[derive(Debug, Clone, PartialEq)]
pub struct FactorColumn {
    /// Factor name.
    pub name: String,
    /// Level labels; code i is `levels[i]`.
    pub levels: Vec<String>,
    /// Level code of each observation.
    pub codes: Vec<usize>,
}

/// Maps labels to first-seen codes; a linear scan for few levels (the common case, faster than
/// hashing), a hash map beyond that.
struct Coder<'a> {
    labels: Vec<&'a str>,
    map: HashMap<&'a str, usize>,
}

impl<'a> Coder<'a> {
    fn code(&mut self, s: &'a str) -> usize {
        if self.labels.len() <= 16 {
            if let Some(i) = self.labels.iter().position(|l| *l == s) {
                return i;
            }
        } else if let Some(&i) = self.map.get(s) {
            return i;
        }
        let i = self.labels.len();
        self.labels.push(s);
        if self.labels.len() == 17 {
            for (k, l) in self.labels.iter().enumerate() {
                self.map.insert(l, k);
            }
        } else if self.labels.len() > 17 {
            self.map.insert(s, i);
        }
        i
    }
}

impl FactorColumn {
    /// Codes labels in the documented order (numeric ascending, else first seen); labels that
    /// are the same number are one level.
    pub fn from_labels<'a>(name: &str, labels: impl IntoIterator<Item = &'a str>) -> FactorColumn {
        Self::from_labels_noted(name, labels).0
    }

    /// As [`FactorColumn::from_labels`], with one note per level that was written in more than
    /// one way (`'1' and '1.0' are the same number: one level '1'`).
    pub fn from_labels_noted<'a>(
        name: &str,
        labels: impl IntoIterator<Item = &'a str>,
    ) -> (FactorColumn, Vec<String>) {
        let mut coder = Coder {
            labels: Vec::new(),
            map: HashMap::new(),
        };
        let codes: Vec<usize> = labels.into_iter().map(|s| coder.code(s.trim())).collect();
        let levels: Vec<String> = coder.labels.iter().map(|s| s.to_string()).collect();
        let mut col = FactorColumn {
            name: name.to_string(),
            levels,
            codes,
        };
        let notes = col.sort_numeric_levels();
        (col, notes)
    }

    /// As [`FactorColumn::with_levels`], where a label that is not written as a listed level
    /// but is the same number as one (`1.0` for `1`) counts as that level, with a note.
    pub fn with_levels_noted<'a>(
        name: &str,
        labels: impl IntoIterator<Item = &'a str>,
        levels: &[String],
    ) -> Result<(FactorColumn, Vec<String>), StatsError> {
        let numbers: Vec<Option<f64>> = levels.iter().map(|l| number(l)).collect();
        let mut merged: Vec<(usize, String)> = Vec::new();
        let mapped: Vec<String> = labels
            .into_iter()
            .map(|s| {
                let s = s.trim();
                if levels.iter().any(|l| l == s) {
                    return s.to_string();
                }
                match number(s).and_then(|v| numbers.iter().position(|n| *n == Some(v))) {
                    Some(i) => {
                        if !merged.iter().any(|(k, t)| *k == i && t == s) {
                            merged.push((i, s.to_string()));
                        }
                        levels[i].clone()
                    }
                    None => s.to_string(),
                }
            })
            .collect();
        let col = Self::with_levels(name, mapped.iter().map(String::as_str), levels)?;
        let notes = merged
            .iter()
            .map(|(i, s)| {
                format!(
                    "factor '{name}': '{s}' is the same number as the design's level '{}': read as that level",
                    levels[*i]
                )
            })
            .collect();
        Ok((col, notes))
    }

    /// Codes labels against a fixed list of levels (in that order); a label not in the list is
    /// [`StatsError::UnknownLevel`] carrying the observation index, and a listed level with no
    /// observation is [`StatsError::EmptyGroup`].
    pub fn with_levels<'a>(
        name: &str,
        labels: impl IntoIterator<Item = &'a str>,
        levels: &[String],
    ) -> Result<FactorColumn, StatsError> {
        let mut codes = Vec::new();
        for (row, s) in labels.into_iter().enumerate() {
            let s = s.trim();
            match levels.iter().position(|l| l == s) {
                Some(i) => codes.push(i),
                None => {
                    return Err(StatsError::UnknownLevel {
                        factor: name.to_string(),
                        level: s.to_string(),
                        expected: levels.join(", "),
                        row,
                    })
                }
            }
        }
        let col = FactorColumn {
            name: name.to_string(),
            levels: levels.to_vec(),
            codes,
        };
        col.check_no_empty_level()?;
        Ok(col)
    }

    /// Number of levels.
    pub fn n_levels(&self) -> usize {
        self.levels.len()
    }

    /// Observations per level.
    pub fn counts(&self) -> Vec<usize> {
        let mut c = vec![0; self.levels.len()];
        for &k in &self.codes {
            c[k] += 1;
        }
        c
    }

    /// Fails with [`StatsError::EmptyGroup`] when a level has no observation.
    pub fn check_no_empty_level(&self) -> Result<(), StatsError> {
        for (i, &c) in self.counts().iter().enumerate() {
            if c == 0 {
                return Err(StatsError::EmptyGroup {
                    factor: self.name.clone(),
                    level: self.levels[i].clone(),
                });
            }
        }
        Ok(())
    }

    /// Keeps only the observations at `rows`.
    pub fn subset(&self, rows: &[usize]) -> FactorColumn {
        FactorColumn {
            name: self.name.clone(),
            levels: self.levels.clone(),
            codes: rows.iter().map(|&r| self.codes[r]).collect(),
        }
    }

    /// Sorts numeric levels ascending and merges labels of the same value; returns one note per
    /// merged level.
    fn sort_numeric_levels(&mut self) -> Vec<String> {
        let values: Option<Vec<f64>> = self.levels.iter().map(|l| number(l)).collect();
        let Some(values) = values else {
            return Vec::new();
        };
        let mut order: Vec<usize> = (0..self.levels.len()).collect();
        // Stable: among equal values the first-seen spelling comes first and names the level.
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        let mut new_code = vec![0; order.len()];
        let mut levels: Vec<String> = Vec::new();
        let mut spellings: Vec<Vec<String>> = Vec::new();
        let mut last: Option<f64> = None;
        for &old in &order {
            if last != Some(values[old]) {
                levels.push(self.levels[old].clone());
                spellings.push(Vec::new());
                last = Some(values[old]);
            }
            new_code[old] = levels.len() - 1;
            if let Some(s) = spellings.last_mut() {
                s.push(self.levels[old].clone());
            }
        }
        for c in &mut self.codes {
            *c = new_code[*c];
        }
        self.levels = levels;
        spellings
            .iter()
            .zip(&self.levels)
            .filter(|(s, _)| s.len() > 1)
            .map(|(s, l)| {
                let quoted: Vec<String> = s.iter().map(|x| format!("'{x}'")).collect();
                format!(
                    "factor '{}': {} are the same number: one level '{l}'",
                    self.name,
                    quoted.join(" and ")
                )
            })
            .collect()
    }
}

/// A label's value when it is a finite number (`-0` is read as 0).
fn number(label: &str) -> Option<f64> {
    label
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .map(|v| if v == 0.0 { 0.0 } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_levels_keep_first_seen_order() {
        let f = FactorColumn::from_labels("nose", ["ogive", "conical", "ogive", "flat"]);
        assert_eq!(f.levels, vec!["ogive", "conical", "flat"]);
        assert_eq!(f.codes, vec![0, 1, 0, 2]);
    }

    #[test]
    fn numeric_levels_sort_ascending() {
        let f = FactorColumn::from_labels("v", ["900", "1000", "800", "900"]);
        assert_eq!(f.levels, vec!["800", "900", "1000"]);
        assert_eq!(f.codes, vec![1, 2, 0, 1]);
    }

    #[test]
    fn same_number_labels_are_one_level() {
        let (f, notes) = FactorColumn::from_labels_noted("v", ["900", "1000", "900.0", "1e3"]);
        assert_eq!(f.levels, vec!["900", "1000"]);
        assert_eq!(f.codes, vec![0, 1, 0, 1]);
        assert_eq!(
            notes,
            vec![
                "factor 'v': '900' and '900.0' are the same number: one level '900'",
                "factor 'v': '1000' and '1e3' are the same number: one level '1000'"
            ]
        );
        let lv = vec!["1".to_string(), "2".to_string()];
        let (g, notes) = FactorColumn::with_levels_noted("a", ["1.0", "2", "1"], &lv).unwrap();
        assert_eq!(g.codes, vec![0, 1, 0]);
        assert_eq!(notes.len(), 1);
    }

    #[test]
    fn many_levels_switch_to_hashing() {
        let labels: Vec<String> = (0..40).map(|i| format!("L{}", i % 20)).collect();
        let f = FactorColumn::from_labels("x", labels.iter().map(String::as_str));
        assert_eq!(f.n_levels(), 20);
        assert_eq!(f.codes[25], 5);
    }

    #[test]
    fn design_levels_reject_strangers_and_empty_groups() {
        let lv = vec!["a".to_string(), "b".to_string()];
        let e = FactorColumn::with_levels("f", ["a", "c"], &lv).unwrap_err();
        assert!(matches!(e, StatsError::UnknownLevel { row: 1, .. }), "{e}");
        let e = FactorColumn::with_levels("f", ["a", "a"], &lv).unwrap_err();
        assert!(
            matches!(e, StatsError::EmptyGroup { ref level, .. } if level == "b"),
            "{e}"
        );
    }
}
