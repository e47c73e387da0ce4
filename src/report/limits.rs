//! Limits on the numbers of a `results.json` read back by `ricochet report`: every number finite
//! and within [`MAX_RESULTS_MAGNITUDE`], every standard error non-negative, checked on the text
//! before any figure is drawn, naming the line and key. A standard error of -1e308 made the
//! figures' axis ranges infinite and `report` hang.
//!
//! This module owns only the check; reading and writing the report stay in `folder`.

use super::ReportError;
use std::path::Path;

/// Largest magnitude of any number in `results.json`: far beyond any angle, velocity, sum of
/// squares or F ratio of a firing test, and small enough that sums and squares stay finite
/// (1e100 squared is 1e200).
pub const MAX_RESULTS_MAGNITUDE: f64 = 1e100;

/// Checks every number of a `results.json` text (`path` names it in errors).
pub fn check_numbers(text: &str, path: &Path) -> Result<(), ReportError> {
    let bytes = text.as_bytes();
    let (mut i, mut line) = (0usize, 1usize);
    let mut last_key = String::new();
    while i < bytes.len() {
        match bytes[i] {
            b'\n' => {
                line += 1;
                i += 1;
            }
            b'"' => {
                let (s, end) = string_at(bytes, i);
                // A string followed by ':' is a key.
                let mut j = end;
                while j < bytes.len() && bytes[j].is_ascii_whitespace() && bytes[j] != b'\n' {
                    j += 1;
                }
                if bytes.get(j) == Some(&b':') {
                    last_key = s;
                }
                i = end;
            }
            b'-' | b'0'..=b'9' => {
                let start = i;
                while i < bytes.len()
                    && matches!(bytes[i], b'-' | b'+' | b'.' | b'e' | b'E' | b'0'..=b'9')
                {
                    i += 1;
                }
                let token = &text[start..i];
                check_one(token, &last_key, line, path)?;
            }
            _ => i += 1,
        }
    }
    Ok(())
}

/// The string starting at the quote at `start` (escapes kept as written) and the index after
/// its closing quote.
fn string_at(bytes: &[u8], start: usize) -> (String, usize) {
    let mut i = start + 1;
    while i < bytes.len() && bytes[i] != b'"' {
        i += if bytes[i] == b'\\' { 2 } else { 1 };
    }
    let end = i.min(bytes.len());
    (
        String::from_utf8_lossy(&bytes[start + 1..end]).into_owned(),
        (end + 1).min(bytes.len()),
    )
}

fn check_one(token: &str, key: &str, line: usize, path: &Path) -> Result<(), ReportError> {
    let bad = |reason: String| ReportError::Results {
        path: path.to_path_buf(),
        reason: format!("line {line}: key \"{key}\": {reason}"),
    };
    let Ok(v) = token.parse::<f64>() else {
        // Not a number token (the JSON parser reports the syntax).
        return Ok(());
    };
    if !(v.is_finite() && v.abs() <= MAX_RESULTS_MAGNITUDE) {
        return Err(bad(format!(
            "{token}: expected a finite number of magnitude at most {MAX_RESULTS_MAGNITUDE:e}"
        )));
    }
    if key.contains("std_error") && v < 0.0 {
        return Err(bad(format!("{token}: a standard error cannot be negative")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str) -> Result<(), String> {
        check_numbers(text, Path::new("r/results.json")).map_err(|e| e.to_string())
    }

    #[test]
    fn ordinary_numbers_pass() {
        check("{\"a\": 1.5, \"b\": [-2e-300, 0, 3E+5], \"std_error\": 0.25}").unwrap();
        // Digits inside strings are text, not numbers.
        check("{\"name\": \"1e999\", \"x\": 2}").unwrap();
    }

    #[test]
    fn huge_and_negative_standard_errors_name_line_and_key() {
        // Issue 16: a standard error of -1e308 made `report` hang.
        let e = check("{\n\"levels\": [\n{\"mean\": 3, \"std_error\": -1e308}]}").unwrap_err();
        assert!(
            e.contains("line 3") && e.contains("std_error") && e.contains("-1e308"),
            "{e}"
        );
        let e = check("{\"std_error\": -0.5}").unwrap_err();
        assert!(e.contains("cannot be negative"), "{e}");
        let e = check("{\n\"f\": 1e101}").unwrap_err();
        assert!(e.contains("line 2") && e.contains("\"f\""), "{e}");
        let e = check("{\"f\": 1e400}").unwrap_err();
        assert!(e.contains("1e400"), "{e}");
    }
}
