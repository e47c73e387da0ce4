//! The report's warnings grouped for reading: warnings of one kind (the same text once the
//! numbers are masked) become one entry naming the runs or lines they concern ("runs 1, 4, 7:
//! ..."), numbered so that the design table can refer to them instead of repeating them.
//! `results.json` keeps the flat list; only the HTML and Markdown pages group.

/// Warnings of one kind.
#[derive(Debug, Clone, PartialEq)]
pub struct WarningGroup {
    /// Its number in the list, from 1 (`W1`, `W2`, ... in the design table).
    pub id: usize,
    /// What it concerns: `runs 1, 4, 7`, `../data.csv, lines 10, 16`, or empty.
    pub subject: String,
    /// The first warning's text (without its run or line prefix).
    pub text: String,
    /// Every member's text when they differ (empty when all say the same).
    pub details: Vec<String>,
    /// The runs (1-based) the group concerns.
    pub runs: Vec<usize>,
}

/// One warning split into what it concerns and what it says.
struct Parsed {
    run: Option<usize>,
    place: Option<(String, usize)>,
    rest: String,
}

fn parse(w: &str) -> Parsed {
    if let Some(tail) = w.strip_prefix("run ") {
        if let Some((n, rest)) = tail.split_once(": ") {
            if let Ok(run) = n.parse::<usize>() {
                return Parsed {
                    run: Some(run),
                    place: None,
                    rest: rest.to_string(),
                };
            }
        }
    }
    if let Some(i) = w.find(": line ") {
        let tail = &w[i + ": line ".len()..];
        if let Some((n, rest)) = tail.split_once(": ") {
            if let Ok(line) = n.parse::<usize>() {
                return Parsed {
                    run: None,
                    place: Some((w[..i].to_string(), line)),
                    rest: rest.to_string(),
                };
            }
        }
    }
    Parsed {
        run: None,
        place: None,
        rest: w.to_string(),
    }
}

/// The text with every run of digits (and a decimal point or sign inside a number) replaced by
/// `#`: warnings that differ only in their figures are of one kind.
fn kind(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_number = false;
    for c in text.chars() {
        let numeric = c.is_ascii_digit() || (in_number && (c == '.' || c == 'e'));
        if numeric {
            if !in_number {
                out.push('#');
            }
            in_number = true;
        } else {
            in_number = false;
            out.push(c);
        }
    }
    out
}

fn numbers(prefix: &str, items: &[usize]) -> String {
    let list: Vec<String> = items.iter().map(|n| n.to_string()).collect();
    format!(
        "{prefix}{} {}",
        if items.len() > 1 { "s" } else { "" },
        list.join(", ")
    )
}

/// Groups `warnings` by kind, in the order each kind first appears.
pub fn group(warnings: &[String]) -> Vec<WarningGroup> {
    let mut keys: Vec<String> = Vec::new();
    let mut members: Vec<Vec<Parsed>> = Vec::new();
    for w in warnings {
        let p = parse(w);
        let key = format!(
            "{}|{}|{}",
            p.run.is_some(),
            p.place.as_ref().map(|x| x.0.as_str()).unwrap_or(""),
            kind(&p.rest)
        );
        match keys.iter().position(|k| *k == key) {
            Some(i) => members[i].push(p),
            None => {
                keys.push(key);
                members.push(vec![p]);
            }
        }
    }
    members
        .into_iter()
        .enumerate()
        .map(|(i, m)| {
            let runs: Vec<usize> = m.iter().filter_map(|p| p.run).collect();
            let lines: Vec<usize> = m
                .iter()
                .filter_map(|p| p.place.as_ref().map(|x| x.1))
                .collect();
            let subject = if !runs.is_empty() {
                numbers("run", &runs)
            } else if let Some((file, _)) = &m[0].place {
                format!("{file}, {}", numbers("line", &lines))
            } else {
                String::new()
            };
            let all_same = m.iter().all(|p| p.rest == m[0].rest);
            WarningGroup {
                id: i + 1,
                subject,
                text: m[0].rest.clone(),
                details: if all_same || m.len() == 1 {
                    Vec::new()
                } else {
                    m.iter()
                        .map(|p| match (p.run, &p.place) {
                            (Some(r), _) => format!("run {r}: {}", p.rest),
                            (None, Some((_, l))) => format!("line {l}: {}", p.rest),
                            _ => p.rest.clone(),
                        })
                        .collect()
                },
                runs,
            }
        })
        .collect()
}

/// The one-line summary under the answer: how many warnings, of how many kinds.
pub fn summary(warnings: &[String], groups: &[WarningGroup]) -> String {
    if warnings.is_empty() {
        return String::new();
    }
    format!(
        "{} warning{} of {} kind{}, listed after the figures.",
        warnings.len(),
        if warnings.len() == 1 { "" } else { "s" },
        groups.len(),
        if groups.len() == 1 { "" } else { "s" }
    )
}

/// A design-table note with the text of a warning about its run replaced by the warning's
/// number (`see W2`): the notes do not repeat the warnings.
pub fn note_reference(note: &str, run: usize, groups: &[WarningGroup]) -> String {
    groups
        .iter()
        .find(|g| {
            g.runs.contains(&run)
                && (g.text == note
                    || g.details
                        .iter()
                        .any(|d| d.ends_with(note) && d.starts_with(&format!("run {run}: "))))
        })
        .map(|g| format!("see W{}", g.id))
        .unwrap_or_else(|| note.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_of_one_kind_are_one_entry_naming_their_runs() {
        let w: Vec<String> = [
            "run 1: the conical nose is a hold-out prediction",
            "run 2: the conical nose is a hold-out prediction",
            "run 1: mean nose pressure 598 MPa exceeds the yield strength 503 MPa",
            "run 4: mean nose pressure 1416 MPa exceeds the yield strength 503 MPa",
            "record rejected: ../log.csv: line 10: interval_us is zero",
            "record rejected: ../log.csv: line 22: interval_us is zero",
            "saturated design",
        ]
        .map(String::from)
        .to_vec();
        let g = group(&w);
        assert_eq!(g.len(), 4);
        assert_eq!(g[0].subject, "runs 1, 2");
        assert!(g[0].details.is_empty());
        assert_eq!(g[1].subject, "runs 1, 4");
        assert_eq!(g[1].details.len(), 2);
        assert_eq!(g[2].subject, "record rejected: ../log.csv, lines 10, 22");
        assert_eq!(g[2].text, "interval_us is zero");
        assert_eq!(g[3].subject, "");
        assert_eq!(
            summary(&w, &g),
            "7 warnings of 4 kinds, listed after the figures."
        );
        assert_eq!(
            note_reference("the conical nose is a hold-out prediction", 2, &g),
            "see W1"
        );
        assert_eq!(
            note_reference(
                "mean nose pressure 1416 MPa exceeds the yield strength 503 MPa",
                4,
                &g
            ),
            "see W2"
        );
        assert_eq!(note_reference("1 shot(s)", 1, &g), "1 shot(s)");
    }
}
