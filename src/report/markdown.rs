//! `report.md`: the same content as the HTML page, for wikis and notebooks; figures are linked
//! as the SVG files beside it.

use super::{Exporter, OutputFile, Rendered, Report, ReportError, ReportTable};

/// The Markdown exporter.
pub(super) struct Markdown;

use crate::format::markdown_cell as cell;

fn table_md(t: &ReportTable, o: &mut String) {
    o.push_str(&format!(
        "### {}\n\n| {} |\n|{}\n",
        t.title,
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
            .map(|c| {
                let v = cell(&c.display());
                if v == "NO" {
                    "**NO**".to_string()
                } else {
                    v
                }
            })
            .collect();
        o.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    o.push('\n');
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
        let mut o = format!("# {}\n\n", rep.run.title);
        if !rep.run.description.is_empty() {
            o.push_str(&format!("{}\n\n", rep.run.description));
        }
        o.push_str(&format!(
            "Response: **{}**, from {}. Design: {} ({}).\n\n> {}\n\n",
            super::with_unit(&rep.response.name, &rep.response.unit),
            rep.response.source,
            rep.design.array,
            rep.design.chosen,
            rep.headline
        ));
        let groups = super::warnings::group(&rep.warnings);
        if !rep.warnings.is_empty() {
            o.push_str(&format!(
                "{}\n\n",
                super::warnings::summary(&rep.warnings, &groups)
            ));
        }
        if !r.figures.is_empty() {
            o.push_str("## Figures\n\n");
            for f in &r.figures {
                o.push_str(&format!("![{}]({})\n\n", f.caption, f.file));
            }
        }
        if !groups.is_empty() {
            o.push_str("## Warnings\n\n");
            for g in &groups {
                let subject = if g.subject.is_empty() {
                    String::new()
                } else {
                    format!("{}: ", g.subject)
                };
                o.push_str(&format!("- **W{}** {subject}{}\n", g.id, g.text));
                for d in &g.details {
                    o.push_str(&format!("  - {d}\n"));
                }
            }
            o.push('\n');
        }
        o.push_str("## Tables\n\n");
        for t in &r.tables {
            table_md(t, &mut o);
        }
        for a in &rep.anova {
            // Notes already listed among the warnings are not repeated.
            if !a.pooling_note.is_empty()
                && !rep
                    .warnings
                    .iter()
                    .any(|w| a.pooling_note.contains(w.as_str()))
            {
                o.push_str(&format!("{}: {}\n\n", a.title, a.pooling_note));
            }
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
