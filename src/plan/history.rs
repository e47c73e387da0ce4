//! Reading the history of a sequential test from a shot-record file in the log schema of
//! [`crate::data::schema`] (the file `ricochet velocity` reads): the stimulus column
//! (`obliquity_deg` by default) and `outcome`, read by [`crate::data::outcome`]: "ricochet" is
//! the event; penetrate, embed, perforate and unknown words (with a warning) are non-events;
//! "no-test" rows and rows whose outcome is still empty (a run sheet not yet fired) are skipped
//! and counted. A header-only file is an empty history, not an error.
//! With a condition, rows whose `nose` / `material` (when the file has those columns) differ
//! from it are left out and counted.

use super::{PlanError, Shot};
use crate::data::outcome::{read_outcome, Outcome, OutcomeCell};
use crate::table::{read_table, CsvOptions, TableError};
use serde::Serialize;
use std::path::Path;

/// The shots read and what was skipped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct History {
    /// Shots in file order.
    pub shots: Vec<Shot>,
    /// Rows with outcome "no-test".
    pub no_test: usize,
    /// Rows with an empty outcome (not fired yet).
    pub not_fired: usize,
    /// Rows of another nose or material than the condition.
    pub other_condition: usize,
    /// Warnings about rows (an unknown outcome word), naming file and line.
    pub warnings: Vec<String>,
}

/// Reads a history. `filter` is `(nose, material)` of the condition, if any.
pub fn read_history(
    path: &Path,
    stimulus_column: &str,
    filter: Option<(&str, &str)>,
) -> Result<History, PlanError> {
    let mut out = History {
        shots: Vec::new(),
        no_test: 0,
        not_fired: 0,
        other_condition: 0,
        warnings: Vec::new(),
    };
    let table = match read_table(path, CsvOptions::default()) {
        Ok(t) => t,
        Err(TableError::NoRows { .. }) => return Ok(out),
        Err(e) => return Err(PlanError::History(e.to_string())),
    };
    let err = |e: TableError| PlanError::History(e.to_string());
    for col in [stimulus_column, "outcome"] {
        if !table.has_column(col) {
            return Err(PlanError::History(format!(
                "{}: no column '{col}' (a history needs {stimulus_column} and outcome; columns: {})",
                path.display(),
                table.column_names().join(", ")
            )));
        }
    }
    let x = table.numbers(stimulus_column).map_err(err)?;
    let outcome = table.text("outcome").map_err(err)?;
    let text_or_none = |name: &str| -> Result<Option<Vec<Option<String>>>, PlanError> {
        if table.has_column(name) {
            table.text(name).map(Some).map_err(err)
        } else {
            Ok(None)
        }
    };
    let nose = text_or_none("nose")?;
    let material = text_or_none("material")?;
    for row in 0..table.height() {
        let line = table.line(row);
        // The one reading of an outcome cell (crate::data::outcome): an unknown word is a
        // non-event with a warning, as in every other command.
        let cell = read_outcome(outcome[row].as_deref());
        let event = match &cell {
            OutcomeCell::Empty => {
                out.not_fired += 1;
                continue;
            }
            OutcomeCell::Known(Outcome::NoTest) => {
                out.no_test += 1;
                continue;
            }
            other => {
                out.warnings.extend(other.warning(path, line));
                other.event() == Some(true)
            }
        };
        if let Some((want_nose, want_material)) = filter {
            let differs = |col: &Option<Vec<Option<String>>>, want: &str| {
                col.as_ref()
                    .and_then(|c| c[row].as_deref())
                    .is_some_and(|v| !v.trim().eq_ignore_ascii_case(want))
            };
            if differs(&nose, want_nose) || differs(&material, want_material) {
                out.other_condition += 1;
                continue;
            }
        }
        let stimulus = x[row].filter(|v| v.is_finite()).ok_or_else(|| {
            PlanError::History(format!(
                "{}: line {line}: column '{stimulus_column}' is empty or not a number (a fired shot needs its stimulus)",
                path.display()
            ))
        })?;
        if stimulus_column == "obliquity_deg"
            && !crate::data::checks::OBLIQUITY_DOMAIN_DEG.contains(&stimulus)
        {
            return Err(PlanError::History(format!(
                "{}: line {line}: column 'obliquity_deg': {stimulus} is outside 0 <= obliquity < 90 deg",
                path.display()
            )));
        }
        out.shots.push(Shot { stimulus, event });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> tempfile::NamedTempFile {
        let f = tempfile::Builder::new().suffix(".csv").tempfile().unwrap();
        std::fs::write(f.path(), text).unwrap();
        f
    }

    #[test]
    fn an_impossible_obliquity_names_its_line() {
        let f = write("obliquity_deg,outcome\n60,ricochet\n-10,embed\n");
        let e = read_history(f.path(), "obliquity_deg", None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 3: column 'obliquity_deg': -10 is outside 0 <= obliquity < 90"),
            "{e}"
        );
    }

    #[test]
    fn reads_events_skips_and_filters() {
        let f = write(
            "shot_id,nose,material,obliquity_deg,outcome\n\
             1,ogive,35CrMnSi,60,ricochet\n2,ogive,35CrMnSi,55,embed\n3,flat,35CrMnSi,50,ricochet\n\
             4,ogive,35CrMnSi,58,no-test\n5,ogive,35CrMnSi,57,\n6,Ogive,35crmnsi,57,Penetrate\n",
        );
        let h = read_history(f.path(), "obliquity_deg", Some(("ogive", "35CrMnSi"))).unwrap();
        let got: Vec<(f64, bool)> = h.shots.iter().map(|s| (s.stimulus, s.event)).collect();
        assert_eq!(got, vec![(60.0, true), (55.0, false), (57.0, false)]);
        assert_eq!((h.no_test, h.not_fired, h.other_condition), (1, 1, 1));
    }

    #[test]
    fn header_only_is_empty_and_unknown_outcome_names_the_line() {
        let f = write("shot_id,obliquity_deg,outcome\n");
        assert!(read_history(f.path(), "obliquity_deg", None)
            .unwrap()
            .shots
            .is_empty());
        // An unknown word is a non-event with a warning naming its line (one rule everywhere).
        let f = write("shot_id,obliquity_deg,outcome\n1,60,bounce\n2,50,No test\n");
        let h = read_history(f.path(), "obliquity_deg", None).unwrap();
        assert_eq!(h.shots.len(), 1);
        assert!(!h.shots[0].event);
        assert_eq!(h.no_test, 1);
        assert!(
            h.warnings.len() == 1
                && h.warnings[0].contains("line 2")
                && h.warnings[0].contains("bounce"),
            "{:?}",
            h.warnings
        );
        let f = write("shot_id,outcome\n1,ricochet\n");
        let e = read_history(f.path(), "obliquity_deg", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no column 'obliquity_deg'"), "{e}");
    }
}
