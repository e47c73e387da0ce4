//! `report.md`: the same content as the HTML page, for wikis and notebooks; figures are linked
//! as the SVG files beside it. Every string the report did not write itself (names, labels,
//! notes, warnings, file names, numbers' text) goes through [`crate::format::markdown_text`],
//! so a renderer shows it as text, never as HTML, a link, emphasis, a heading or a table.

use super::{Exporter, OutputFile, Rendered, Report, ReportCell, ReportError, ReportTable};

/// The Markdown exporter.
pub(super) struct Markdown;

use crate::format::{markdown_cell, markdown_text as text};

/// A text cell, escaped.
fn cell(s: &str) -> String {
    text(s)
}

fn table_md(t: &ReportTable, o: &mut String) {
    o.push_str(&format!(
        "### {}\n\n| {} |\n|{}\n",
        text(&t.title),
        t.header
            .iter()
            .map(|h| cell(h))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(t.header.len())
    ));
    for row in &t.rows {
        let cells: Vec<String> = row
            .iter()
            .map(|c| match c {
                // The report's own word for a failed check, bold.
                ReportCell::Text(v) if v == "NO" => "**NO**".to_string(),
                ReportCell::Text(v) => cell(v),
                // A number's text (digits, sign, point, exponent) holds nothing to escape.
                ReportCell::Num(_) | ReportCell::Empty => markdown_cell(&c.display()),
                // "< 0.0001": the `<` as an entity, like every `<` in report.md.
                ReportCell::P(_) => text(&c.display()),
            })
            .collect();
        o.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    o.push('\n');
}

/// A file name as a link destination: every byte but ASCII letters, digits, `.`, `-` and `_`
/// percent-encoded, so no name can end the link or start another.
fn link_destination(file: &str) -> String {
    let mut o = String::with_capacity(file.len());
    for b in file.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'.' | b'-' | b'_') {
            o.push(char::from(b));
        } else {
            o.push_str(&format!("%{b:02X}"));
        }
    }
    o
}

/// A figure as an image link to its SVG file, the caption as its text.
fn figure_md(f: &super::Figure, o: &mut String) {
    o.push_str(&format!(
        "![{}]({})\n\n",
        text(&f.caption),
        link_destination(&f.file)
    ));
}

/// The ANOVA sections' pooling notes as (section title, note), leaving out a note the warnings
/// already hold, so the page does not say it twice.
pub(super) fn pooling_notes(rep: &Report) -> Vec<(&str, &str)> {
    rep.anova
        .iter()
        .filter(|a| {
            !a.pooling_note.is_empty()
                && !rep
                    .warnings
                    .iter()
                    .any(|w| a.pooling_note.contains(w.as_str()))
        })
        .map(|a| (a.title.as_str(), a.pooling_note.as_str()))
        .collect()
}

/// The facts of how the run was made, as (name, value) pairs.
pub(super) fn run_facts(r: &Report) -> Vec<(String, String)> {
    let i = &r.run;
    vec![
        ("study".into(), i.study.clone()),
        ("study file".into(), i.study_file.clone()),
        ("study file SHA-256".into(), i.study_sha256.clone()),
        ("ricochet version".into(), i.ricochet_version.clone()),
        (
            "seed".into(),
            i.seed
                .map(|s| s.to_string())
                .unwrap_or_else(|| "none (no randomisation)".into()),
        ),
        ("worker threads".into(), i.jobs.to_string()),
        ("run time".into(), format!("{:.3} s", i.elapsed_s)),
        (
            "regenerate".into(),
            "ricochet report DIR (from results.json)".into(),
        ),
    ]
}

impl Exporter for Markdown {
    fn export(&self, r: &Rendered<'_>) -> Result<Vec<OutputFile>, ReportError> {
        let rep = r.report;
        let mut o = format!("# {}\n\n", text(&rep.run.title));
        if !rep.run.description.is_empty() {
            o.push_str(&format!("{}\n\n", text(&rep.run.description)));
        }
        o.push_str(&format!(
            "Response: **{}**, from {}. Design: {} ({}).\n\n> {}\n\n",
            text(&super::with_unit(&rep.response.name, &rep.response.unit)),
            text(&rep.response.source),
            text(&rep.design.array),
            text(&rep.design.chosen),
            text(&rep.headline)
        ));
        let groups = &r.warning_groups;
        if !rep.warnings.is_empty() {
            o.push_str(&format!(
                "{}\n\n",
                text(&super::warnings::summary(&rep.warnings, groups))
            ));
        }
        let (general, beside) = super::design_model::split_figures(&r.tables, &r.figures);
        if !general.is_empty() {
            o.push_str("## Figures\n\n");
            for f in general {
                figure_md(f, &mut o);
            }
        }
        if !groups.is_empty() {
            o.push_str("## Warnings\n\n");
            for g in groups {
                let subject = if g.subject.is_empty() {
                    String::new()
                } else {
                    format!("{}: ", g.subject)
                };
                o.push_str(&format!(
                    "- **W{}** {}{}\n",
                    g.id,
                    text(&subject),
                    text(&g.text)
                ));
                for d in &g.details {
                    o.push_str(&format!("  - {}\n", text(d)));
                }
            }
            o.push('\n');
        }
        o.push_str("## Tables\n\n");
        for t in &r.tables {
            table_md(t, &mut o);
            for f in beside.iter().filter(|b| b.0 == t.id).flat_map(|b| &b.1) {
                figure_md(f, &mut o);
            }
        }
        for (title, note) in pooling_notes(rep) {
            o.push_str(&format!("{}: {}\n\n", text(title), text(note)));
        }
        o.push_str("## How this run was made\n\n| | |\n|---|---|\n");
        for (k, v) in run_facts(rep) {
            o.push_str(&format!("| {} | {} |\n", cell(&k), cell(&v)));
        }
        Ok(vec![OutputFile {
            name: "report.md".into(),
            bytes: o.into_bytes(),
        }])
    }
}
