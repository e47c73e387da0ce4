//! `report.html`: one self-contained page (inline CSS and SVG, no scripts, no external
//! references, nothing fetched from the network) that a browser opens from disk.

use super::{Exporter, OutputFile, Rendered, ReportError, ReportTable};

/// The HTML exporter.
pub(super) struct Html;

pub(crate) use crate::format::html_escape as escape;

/// The head of every HTML page up to the title: the character set, and a viewport so that a
/// phone lays the page out at its own width instead of a shrunken desktop one.
pub(crate) const HEAD: &str = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";

/// The stylesheet of every HTML page (study reports and sweep reports). Tables scroll inside
/// their own box (`display:block` with `overflow-x:auto`), figures scale to the page, and long
/// words (paths, hashes, equations) wrap, so no page scrolls sideways on a 390 px phone.
pub(crate) const CSS: &str = "body{font-family:system-ui,sans-serif;margin:2rem auto;max-width:1100px;padding:0 1rem;color:#222;line-height:1.45}\
h1{font-size:1.6rem;margin-bottom:.2rem}h2{font-size:1.2rem;margin-top:2rem;border-bottom:1px solid #ccc}\
.answer{background:#eef6fb;border-left:4px solid #0072b2;padding:.7rem 1rem;font-size:1.1rem}\
.warn{background:#fff4e5;border-left:4px solid #d55e00;padding:.5rem 1rem}\
table{border-collapse:collapse;margin:.6rem 0 1.2rem;font-size:.92rem;display:block;overflow-x:auto;max-width:100%}\
p,li,h1,h2,h3,figcaption,.meta td{overflow-wrap:anywhere}\
th,td{border:1px solid #ccc;padding:.25rem .6rem;text-align:right}th{background:#f3f3f3}\
td:first-child,th:first-child{text-align:left}td.bad{background:#fde0dc;font-weight:bold}\
figure{margin:1rem 0}figcaption{font-size:.9rem;color:#555}svg{max-width:100%;height:auto}\
.meta td{text-align:left}.warnsum{margin-top:-.4rem;font-size:.95rem}details{margin:.2rem 0}";

fn table_html(t: &ReportTable, out: &mut String) {
    out.push_str(&format!("<h3>{}</h3>\n<table>\n<tr>", escape(&t.title)));
    for h in &t.header {
        out.push_str(&format!("<th>{}</th>", escape(h)));
    }
    out.push_str("</tr>\n");
    for row in &t.rows {
        out.push_str("<tr>");
        for c in row {
            let v = c.display();
            let class = if v == "NO" { " class=\"bad\"" } else { "" };
            out.push_str(&format!("<td{class}>{}</td>", escape(&v)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
}

/// A figure: its SVG inline, its caption and file name under it.
fn figure_html(f: &super::Figure, out: &mut String) {
    out.push_str(&format!(
        "<figure>\n{}\n<figcaption>{} ({})</figcaption>\n</figure>\n",
        inline_svg(&f.svg),
        escape(&f.caption),
        escape(&f.file)
    ));
}

/// Strips the XML prolog and the namespace declaration (HTML's parser puts `<svg>` in the SVG
/// namespace by itself), so the page holds no URL at all.
fn inline_svg(svg: &str) -> String {
    let body = match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    };
    body.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

impl Exporter for Html {
    fn export(&self, r: &Rendered<'_>) -> Result<Vec<OutputFile>, ReportError> {
        let rep = r.report;
        let mut o = String::new();
        o.push_str(HEAD);
        o.push_str(&format!(
            "<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
            escape(&rep.run.title)
        ));
        o.push_str(&format!("<h1>{}</h1>\n", escape(&rep.run.title)));
        if !rep.run.description.is_empty() {
            o.push_str(&format!("<p>{}</p>\n", escape(&rep.run.description)));
        }
        o.push_str(&format!(
            "<p>Response: <b>{}</b>, from {}. Design: {} ({}).</p>\n",
            escape(&super::with_unit(&rep.response.name, &rep.response.unit)),
            escape(&rep.response.source),
            escape(&rep.design.array),
            escape(&rep.design.chosen)
        ));
        o.push_str(&format!(
            "<p class=\"answer\">{}</p>\n",
            escape(&rep.headline)
        ));
        let groups = &r.warning_groups;
        if !rep.warnings.is_empty() {
            o.push_str(&format!(
                "<p class=\"warnsum\">{}</p>\n",
                escape(&super::warnings::summary(&rep.warnings, groups))
            ));
        }
        let (general, beside) = super::design_model::split_figures(&r.tables, &r.figures);
        if !general.is_empty() {
            o.push_str("<h2>Figures</h2>\n");
            for f in general {
                figure_html(f, &mut o);
            }
        }
        if !groups.is_empty() {
            o.push_str("<h2 id=\"warnings\">Warnings</h2>\n<div class=\"warn\"><ul>\n");
            for g in groups {
                o.push_str(&format!("<li><b>W{}</b> ", g.id));
                if !g.subject.is_empty() {
                    o.push_str(&format!("{}: ", escape(&g.subject)));
                }
                o.push_str(&escape(&g.text));
                if !g.details.is_empty() {
                    o.push_str(&format!(
                        "<details><summary>each of the {}</summary><ul>",
                        g.details.len()
                    ));
                    for d in &g.details {
                        o.push_str(&format!("<li>{}</li>", escape(d)));
                    }
                    o.push_str("</ul></details>");
                }
                o.push_str("</li>\n");
            }
            o.push_str("</ul></div>\n");
        }
        o.push_str("<h2>Tables</h2>\n");
        for t in &r.tables {
            table_html(t, &mut o);
            for f in beside.iter().filter(|b| b.0 == t.id).flat_map(|b| &b.1) {
                figure_html(f, &mut o);
            }
        }
        for (title, note) in super::markdown::pooling_notes(rep) {
            o.push_str(&format!("<p>{}: {}</p>\n", escape(title), escape(note)));
        }
        o.push_str("<h2>How this run was made</h2>\n<table class=\"meta\">\n");
        for (k, v) in super::markdown::run_facts(rep) {
            o.push_str(&format!(
                "<tr><th>{}</th><td>{}</td></tr>\n",
                escape(&k),
                escape(&v)
            ));
        }
        o.push_str("</table>\n</body>\n</html>\n");
        Ok(vec![OutputFile {
            name: "report.html".into(),
            bytes: o.into_bytes(),
        }])
    }
}
