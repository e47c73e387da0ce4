//! The rejects file: one CSV row per rejected record with its source line, shot id, reason codes
//! and reasons, written atomically and never over an input.

use super::process::Reject;
use super::DataError;
use crate::io::{refuse_to_overwrite, write_atomic};
use std::path::Path;

use crate::format::csv_field;

/// The rejects as CSV text: `line,shot_id,code,reason` (codes and reasons joined by "; ").
pub fn rejects_csv(source: &Path, rejects: &[Reject]) -> String {
    let mut out = format!(
        "# rejects from {}\nline,shot_id,code,reason\n",
        source.display()
    );
    for r in rejects {
        let codes: Vec<&str> = r.reasons.iter().map(|x| x.code()).collect();
        out.push_str(&format!(
            "{},{},{},{}\n",
            r.line,
            csv_field(r.shot_id.as_deref().unwrap_or("")),
            csv_field(&codes.join("; ")),
            csv_field(&r.reason())
        ));
    }
    out
}

/// Writes the rejects file atomically, refusing to replace any of `inputs`.
pub fn write_rejects(
    path: &Path,
    source: &Path,
    rejects: &[Reject],
    inputs: &[&Path],
) -> Result<(), DataError> {
    refuse_to_overwrite(path, inputs)?;
    write_atomic(path, rejects_csv(source, rejects).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::checks::RejectReason;

    #[test]
    fn rejects_csv_quotes_and_lists_reasons() {
        let r = Reject {
            row: 0,
            line: 7,
            shot_id: Some("S,1".into()),
            reasons: vec![RejectReason::IntervalZero, RejectReason::MissingShotId],
        };
        let text = rejects_csv(Path::new("log.csv"), &[r]);
        assert_eq!(
            text,
            "# rejects from log.csv\nline,shot_id,code,reason\n7,\"S,1\",interval_zero; missing_shot_id,interval_us is zero; shot_id is empty\n"
        );
    }

    #[test]
    fn refuses_to_write_over_the_log() {
        let dir = tempfile::tempdir().unwrap();
        let log = dir.path().join("log.csv");
        std::fs::write(&log, "shot_id\n").unwrap();
        let e = write_rejects(&log, &log, &[], &[&log]).unwrap_err();
        assert!(e.to_string().contains("refusing to overwrite"), "{e}");
        assert_eq!(std::fs::read_to_string(&log).unwrap(), "shot_id\n");
    }
}
