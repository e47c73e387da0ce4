//! The outcome of a fired shot, as a shot record writes it: one type, one reader, one rule.
//!
//! This module owns the spelling of outcomes. Every command that reads an `outcome` column
//! (`velocity`, `critical-angle --data`, `plan next`, a study's `outcomes` response) reads it
//! through [`read_outcome`], so a row means the same thing everywhere:
//!
//! - the words are `ricochet`, `penetrate`, `embed`, `perforate` and `no-test`, compared without
//!   case and surrounding space, with `_` or a space accepted for the hyphen and `notest` for
//!   `no-test` ("No test", "NO_TEST" and "no-test" are one word);
//! - an empty cell is a shot not fired (or not recorded): [`OutcomeCell::Empty`];
//! - "ricochet" is the event; penetrate, embed and perforate are non-events; "no-test" is left out;
//! - any other word is [`OutcomeCell::Unknown`]: counted as a non-event (the contract of
//!   `critical-angle --data`: every outcome but ricochet and no-test is a non-event), and every
//!   reader warns about it with [`OutcomeCell::warning`], naming the file and line.
//!
//! It does not know how a row's other columns are checked (that is [`super::checks`]).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// A known shot outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// The projectile left the target on the impact side (the event).
    Ricochet,
    /// The projectile entered the target.
    Penetrate,
    /// The projectile came to rest inside the target.
    Embed,
    /// The projectile passed through the target.
    Perforate,
    /// The shot does not count (misfire, screen failure, a shot declared void).
    NoTest,
}

/// Every known outcome, in the order they are listed in messages.
pub const OUTCOMES: [Outcome; 5] = [
    Outcome::Ricochet,
    Outcome::Penetrate,
    Outcome::Embed,
    Outcome::Perforate,
    Outcome::NoTest,
];

impl Outcome {
    /// The canonical spelling (`ricochet`, `penetrate`, `embed`, `perforate`, `no-test`).
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Ricochet => "ricochet",
            Outcome::Penetrate => "penetrate",
            Outcome::Embed => "embed",
            Outcome::Perforate => "perforate",
            Outcome::NoTest => "no-test",
        }
    }

    /// Reads a word in any accepted spelling; `None` when it is no outcome.
    pub fn parse(text: &str) -> Option<Outcome> {
        let trimmed = text.trim();
        // The common case, a canonical word in any case, without allocating (a log may hold
        // ten million of them).
        if let Some(o) = OUTCOMES
            .into_iter()
            .find(|o| trimmed.eq_ignore_ascii_case(o.as_str()))
        {
            return Some(o);
        }
        let word = trimmed.to_ascii_lowercase().replace(['_', ' '], "-");
        Some(match word.as_str() {
            "ricochet" => Outcome::Ricochet,
            "penetrate" => Outcome::Penetrate,
            "embed" => Outcome::Embed,
            "perforate" => Outcome::Perforate,
            "no-test" | "notest" => Outcome::NoTest,
            _ => return None,
        })
    }

    /// Is this the event of a ricochet fit (`Some(true)`), a non-event (`Some(false)`), or left
    /// out (`None`, for no-test)?
    pub fn event(self) -> Option<bool> {
        match self {
            Outcome::Ricochet => Some(true),
            Outcome::NoTest => None,
            Outcome::Penetrate | Outcome::Embed | Outcome::Perforate => Some(false),
        }
    }

    /// The canonical spellings joined for a message: "ricochet, penetrate, embed, perforate,
    /// no-test".
    pub fn list() -> String {
        OUTCOMES.map(Outcome::as_str).join(", ")
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<crate::model::trajectory::Outcome> for Outcome {
    fn from(o: crate::model::trajectory::Outcome) -> Self {
        use crate::model::trajectory::Outcome as Model;
        match o {
            Model::Ricochet => Outcome::Ricochet,
            Model::Embed => Outcome::Embed,
            Model::Perforate => Outcome::Perforate,
        }
    }
}

/// What one `outcome` cell of a shot record holds.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum OutcomeCell {
    /// No outcome written: the shot was not fired, or not recorded.
    Empty,
    /// A known outcome.
    Known(Outcome),
    /// A word that is no outcome, as written (trimmed); counted as a non-event, with a warning.
    Unknown(String),
}

/// Reads one `outcome` cell (`None` is a missing cell).
pub fn read_outcome(cell: Option<&str>) -> OutcomeCell {
    let text = cell.unwrap_or("").trim();
    if text.is_empty() {
        return OutcomeCell::Empty;
    }
    match Outcome::parse(text) {
        Some(o) => OutcomeCell::Known(o),
        None => OutcomeCell::Unknown(text.to_string()),
    }
}

impl OutcomeCell {
    /// The event of a ricochet fit: `Some(true)` for a ricochet, `Some(false)` for a non-event
    /// (an unknown word included), `None` for a row left out (empty or no-test).
    pub fn event(&self) -> Option<bool> {
        match self {
            OutcomeCell::Empty => None,
            OutcomeCell::Known(o) => o.event(),
            OutcomeCell::Unknown(_) => Some(false),
        }
    }

    /// The outcome as the reports write it: the canonical word, the unknown word as written, or
    /// `None` for an empty cell.
    pub fn label(&self) -> Option<&str> {
        match self {
            OutcomeCell::Empty => None,
            OutcomeCell::Known(o) => Some(o.as_str()),
            OutcomeCell::Unknown(w) => Some(w),
        }
    }

    /// The warning (without a `warning:` prefix) every reader gives for an unknown word, naming the
    /// file and line, or `None`.
    pub fn warning(&self, path: &Path, line: u64) -> Option<String> {
        match self {
            OutcomeCell::Unknown(word) => Some(format!(
                "{}: line {line}: column 'outcome': '{word}' is not one of {}; counted as a non-event",
                path.display(),
                Outcome::list()
            )),
            _ => None,
        }
    }
}

/// The warnings for the unknown outcome words of a shot log, one per row, naming file and line.
pub fn log_outcome_warnings(log: &super::schema::ShotLog) -> Vec<String> {
    (0..log.height())
        .filter_map(|row| {
            read_outcome(log.text_at("outcome", row)).warning(&log.path, log.lines[row])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_spelling_of_a_word_is_one_outcome() {
        for text in ["no-test", "No test", "NO_TEST", " notest ", "No-Test"] {
            assert_eq!(
                read_outcome(Some(text)),
                OutcomeCell::Known(Outcome::NoTest),
                "{text}"
            );
        }
        for text in ["Ricochet", " RICOCHET", "ricochet "] {
            assert_eq!(
                read_outcome(Some(text)),
                OutcomeCell::Known(Outcome::Ricochet)
            );
        }
        assert_eq!(read_outcome(Some("Embed")).event(), Some(false));
        assert_eq!(read_outcome(Some("perforate")).event(), Some(false));
        assert_eq!(read_outcome(Some("PENETRATE")).event(), Some(false));
    }

    #[test]
    fn empty_no_test_and_unknown_words_follow_one_rule() {
        assert_eq!(read_outcome(None), OutcomeCell::Empty);
        assert_eq!(read_outcome(Some("  ")), OutcomeCell::Empty);
        assert_eq!(read_outcome(None).event(), None);
        assert_eq!(read_outcome(Some("no test")).event(), None);
        let typo = read_outcome(Some(" ricohet "));
        assert_eq!(typo, OutcomeCell::Unknown("ricohet".into()));
        assert_eq!(typo.event(), Some(false));
        assert_eq!(read_outcome(Some("stuck in target")).event(), Some(false));
        let w = typo.warning(Path::new("shots.csv"), 7).unwrap();
        assert!(
            w.contains("shots.csv: line 7") && w.contains("'ricohet'"),
            "{w}"
        );
        assert!(read_outcome(Some("embed"))
            .warning(Path::new("x"), 1)
            .is_none());
    }

    #[test]
    fn canonical_words_round_trip() {
        for o in OUTCOMES {
            assert_eq!(Outcome::parse(o.as_str()), Some(o));
            assert_eq!(
                serde_json::to_value(o).unwrap(),
                serde_json::json!(o.as_str())
            );
        }
    }
}
