//! The report of a merged sweep: per map (one for every combination of the grid's axes other
//! than velocity and obliquity) the probability-map SVG with the deterministic critical-angle
//! curve of the nominal inputs, a self-contained HTML page in the style of the study reports, and
//! the per-cell summaries as CSV (numbers in full). Every file is written atomically.

use super::map::{probability_map_svg, ProbabilityMap};
use super::merge::read_result;
use super::model as adapter;
use super::types::{Input, Keep, Level, Sweep};
use super::SweepError;
use crate::format::{csv_row, html_escape as escape_html};
use crate::report::{fmt_num, HTML_CSS};
use polars::prelude::*;
use rayon::prelude::*;
use std::path::Path;

/// One cell's summary as the report reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct CellRow {
    /// Cell index.
    pub cell: u64,
    /// Samples.
    pub n_samples: u64,
    /// P(ricochet).
    pub p: f64,
    /// Wilson interval.
    pub wilson: (f64, f64),
    /// Mean depth, m.
    pub mean_depth_m: f64,
    /// Mean exit angle of the ricochets, deg.
    pub mean_exit_angle_deg: Option<f64>,
}

/// One map of the report and its table.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSection {
    /// What the other axes are for this map ("nose = flat"), empty when there are none.
    pub label: String,
    /// The map's data.
    pub map: ProbabilityMap,
    /// (velocity, obliquity where P first reaches 50 % along the grid, critical angle).
    pub p50_vs_critical: Vec<(f64, Option<f64>, Option<f64>)>,
    /// Cells of this map, velocity-major.
    pub cells: Vec<(f64, f64, CellRow)>,
}

fn col_f64(df: &DataFrame, name: &str) -> Result<Vec<Option<f64>>, SweepError> {
    let e = |e: PolarsError| SweepError::Internal(format!("result column {name}: {e}"));
    Ok(df
        .column(name)
        .map_err(e)?
        .f64()
        .map_err(e)?
        .iter()
        .collect())
}

fn col_u64(df: &DataFrame, name: &str) -> Result<Vec<u64>, SweepError> {
    let e = |e: PolarsError| SweepError::Internal(format!("result column {name}: {e}"));
    Ok(df
        .column(name)
        .map_err(e)?
        .u64()
        .map_err(e)?
        .iter()
        .map(|v| v.unwrap_or(0))
        .collect())
}

/// The per-cell rows of a merged result (the first row of each cell when samples are kept).
pub fn cell_rows(sweep: &Sweep, df: &DataFrame) -> Result<Vec<CellRow>, SweepError> {
    let stride = match sweep.keep {
        Keep::Samples => sweep.samples as usize,
        Keep::Summary => 1,
    };
    let cells = col_u64(df, "cell")?;
    let n = col_u64(df, "n_samples")?;
    let p = col_f64(df, "p_ricochet")?;
    let lo = col_f64(df, "wilson_low")?;
    let hi = col_f64(df, "wilson_high")?;
    let d = col_f64(df, "mean_depth_m")?;
    let a = col_f64(df, "mean_exit_angle_deg")?;
    Ok((0..cells.len())
        .step_by(stride.max(1))
        .map(|i| CellRow {
            cell: cells[i],
            n_samples: n[i],
            p: p[i].unwrap_or(f64::NAN),
            wilson: (lo[i].unwrap_or(f64::NAN), hi[i].unwrap_or(f64::NAN)),
            mean_depth_m: d[i].unwrap_or(f64::NAN),
            mean_exit_angle_deg: a[i],
        })
        .collect())
}

/// The obliquity where P first reaches 0.5 along `bs` (linear between grid points).
fn p50(bs: &[f64], ps: &[f64]) -> Option<f64> {
    if ps.first().is_some_and(|&p| p >= 0.5) {
        return Some(bs[0]);
    }
    (1..bs.len()).find(|&j| ps[j] >= 0.5).map(|j| {
        let (p0, p1) = (ps[j - 1], ps[j]);
        bs[j - 1] + (0.5 - p0) / (p1 - p0) * (bs[j] - bs[j - 1])
    })
}

fn level_text(l: &Level) -> String {
    match l {
        Level::Text(s) => s.clone(),
        Level::Num(x) => fmt_num(*x),
    }
}

/// Builds the map sections of a sweep from its cell rows (runs the critical-angle searches).
pub fn sections(sweep: &Sweep, rows: &[CellRow]) -> Result<Vec<MapSection>, SweepError> {
    let need = |input: Input| {
        sweep
            .axis(input)
            .filter(|a| a.levels.len() >= 2)
            .ok_or_else(|| {
                SweepError::Usage(format!(
                    "the report draws P(ricochet) over velocity and obliquity: the sweep '{}' needs \
                     grid axes velocity_m_s and obliquity_deg with at least two levels each",
                    sweep.name
                ))
            })
    };
    let (va, ba) = (need(Input::VelocityMS)?, need(Input::ObliquityDeg)?);
    let vs: Vec<f64> = va.levels.iter().filter_map(Level::num).collect();
    let bs: Vec<f64> = ba.levels.iter().filter_map(Level::num).collect();
    let others: Vec<usize> = (0..sweep.axes.len())
        .filter(|&k| !matches!(sweep.axes[k].input, Input::VelocityMS | Input::ObliquityDeg))
        .collect();
    let vk = sweep
        .axes
        .iter()
        .position(|a| a.input == Input::VelocityMS)
        .expect("axis");
    let bk = sweep
        .axes
        .iter()
        .position(|a| a.input == Input::ObliquityDeg)
        .expect("axis");
    let mut groups: Vec<(Vec<usize>, Vec<&CellRow>)> = Vec::new();
    for r in rows {
        let idx = sweep.level_indices(r.cell);
        let key: Vec<usize> = others.iter().map(|&k| idx[k]).collect();
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    let mut out = Vec::new();
    for (key, cells) in groups {
        let label = others
            .iter()
            .zip(&key)
            .map(|(&k, &i)| {
                format!(
                    "{} = {}",
                    sweep.axes[k].input.name(),
                    level_text(&sweep.axes[k].levels[i])
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        let mut p = vec![vec![f64::NAN; bs.len()]; vs.len()];
        let mut table = Vec::new();
        for r in &cells {
            let idx = sweep.level_indices(r.cell);
            p[idx[vk]][idx[bk]] = r.p;
            table.push((vs[idx[vk]], bs[idx[bk]], (*r).clone()));
        }
        let any_cell = cells[0].cell;
        let critical: Vec<Option<f64>> = vs
            .par_iter()
            .map(|&v| {
                let mut inp = sweep.cell_inputs(any_cell);
                inp.velocity_m_s = v;
                adapter::critical_angle_deg(&inp, &sweep.params)
                    .map_err(|e| SweepError::Internal(format!("critical angle at {v} m/s: {e}")))
            })
            .collect::<Result<_, _>>()?;
        let p50s: Vec<(f64, Option<f64>, Option<f64>)> = vs
            .iter()
            .enumerate()
            .map(|(i, &v)| (v, p50(&bs, &p[i]), critical[i]))
            .collect();
        let title = if label.is_empty() {
            format!("P(ricochet): {}", sweep.title)
        } else {
            format!("P(ricochet), {label}")
        };
        out.push(MapSection {
            label,
            map: ProbabilityMap {
                title,
                velocities_m_s: vs.clone(),
                obliquities_deg: bs.clone(),
                p,
                critical: vs
                    .iter()
                    .zip(&critical)
                    .filter_map(|(&v, c)| c.map(|c| (v, c)))
                    .collect(),
            },
            p50_vs_critical: p50s,
            cells: table,
        });
    }
    Ok(out)
}

/// The answer sentence of a section: how far the 50 % line lies from the deterministic curve.
fn answer(s: &MapSection) -> String {
    let diffs: Vec<f64> = s
        .p50_vs_critical
        .iter()
        .filter_map(|&(_, p, c)| Some(p? - c?))
        .collect();
    if diffs.is_empty() {
        return "The 50 % line and the deterministic critical angle do not both lie inside the grid \
                at any velocity."
            .to_string();
    }
    let lo = diffs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = diffs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!(
        "At the {} velocities where both exist, the obliquity of 50 % ricochet lies {} to {} deg \
         from the deterministic critical angle of the nominal inputs (negative: the scatter makes \
         ricochet likely below it).",
        diffs.len(),
        fmt_num(lo),
        fmt_num(hi)
    )
}

fn facts(sweep: &Sweep, result: &Path) -> Vec<(String, String)> {
    let mut f = vec![
        ("result".to_string(), result.display().to_string()),
        ("spec hash".to_string(), sweep.hash()),
        ("seed".to_string(), sweep.seed.to_string()),
        ("samples per cell".to_string(), sweep.samples.to_string()),
        ("cells".to_string(), sweep.cells().to_string()),
        (
            "kept".to_string(),
            format!("{:?}", sweep.keep).to_lowercase(),
        ),
        (
            "parameter set".to_string(),
            format!("{} ({})", sweep.params.name, sweep.params_origin),
        ),
        (
            "nominal".to_string(),
            format!(
                "{} {}, {} mm, {}, fc {} MPa, density {} kg/m^3, yaw {} deg",
                sweep.base.nose,
                sweep.base.material,
                sweep.base.diameter_mm,
                sweep
                    .base
                    .mass_g
                    .map(|m| format!("{m} g"))
                    .unwrap_or_else(|| "mass from the paper's 80 g steel body".into()),
                sweep.base.target_fc_mpa,
                sweep.base.target_density_kg_m3,
                sweep.base.yaw_deg
            ),
        ),
    ];
    for s in &sweep.scatter {
        f.push((
            format!("scatter of {}", s.input.name()),
            s.distribution.describe(),
        ));
    }
    f
}

fn cells_csv(sections: &[MapSection]) -> String {
    let header = [
        "map",
        "velocity_m_s",
        "obliquity_deg",
        "cell",
        "n_samples",
        "p_ricochet",
        "wilson_low",
        "wilson_high",
        "mean_depth_m",
        "mean_exit_angle_deg",
    ];
    let mut o = csv_row(&header);
    o.push('\n');
    for s in sections {
        for (v, b, r) in &s.cells {
            let row = [
                s.label.clone(),
                v.to_string(),
                b.to_string(),
                r.cell.to_string(),
                r.n_samples.to_string(),
                r.p.to_string(),
                r.wilson.0.to_string(),
                r.wilson.1.to_string(),
                r.mean_depth_m.to_string(),
                r.mean_exit_angle_deg
                    .map(|a| a.to_string())
                    .unwrap_or_default(),
            ];
            o.push_str(&csv_row(&row));
            o.push('\n');
        }
    }
    o
}

fn svg_body(svg: &str) -> String {
    let body = svg.find("<svg").map(|i| &svg[i..]).unwrap_or(svg);
    body.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

fn section_html(o: &mut String, s: &MapSection, file: &str, svg: &str) {
    let e = escape_html;
    if !s.label.is_empty() {
        o.push_str(&format!("<h2>{}</h2>\n", e(&s.label)));
    }
    o.push_str(&format!("<p class=\"answer\">{}</p>\n", e(&answer(s))));
    o.push_str(&format!(
        "<figure>\n{}\n<figcaption>P(ricochet) over impact velocity and obliquity, shaded from 0 \
         (white) to 1 (dark blue); the 50 % contour in orange, 10 % and 90 % in grey; the \
         deterministic critical angle of the nominal inputs in black ({})</figcaption>\n</figure>\n",
        svg_body(svg),
        e(file)
    ));
    o.push_str("<h3>50 % line against the critical angle</h3>\n<table>\n<tr><th>velocity (m/s)</th><th>obliquity of P = 50 % (deg)</th><th>critical angle, nominal (deg)</th><th>difference (deg)</th></tr>\n");
    for &(v, p, c) in &s.p50_vs_critical {
        let f = |x: Option<f64>| x.map(fmt_num).unwrap_or_else(|| "-".into());
        let d = p.zip(c).map(|(p, c)| p - c);
        o.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            fmt_num(v),
            f(p),
            f(c),
            f(d)
        ));
    }
    o.push_str("</table>\n<h3>Cells</h3>\n<table>\n<tr><th>velocity (m/s)</th><th>obliquity (deg)</th><th>samples</th><th>P(ricochet)</th><th>95 % Wilson interval</th><th>mean depth (mm)</th><th>mean exit angle (deg)</th></tr>\n");
    for (v, b, r) in &s.cells {
        o.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} to {}</td><td>{}</td><td>{}</td></tr>\n",
            fmt_num(*v),
            fmt_num(*b),
            r.n_samples,
            fmt_num(r.p),
            fmt_num(r.wilson.0),
            fmt_num(r.wilson.1),
            fmt_num(r.mean_depth_m * 1e3),
            r.mean_exit_angle_deg.map(fmt_num).unwrap_or_else(|| "-".into())
        ));
    }
    o.push_str("</table>\n");
}

fn page(
    sweep: &Sweep,
    sections: &[MapSection],
    svgs: &[(String, String)],
    result: &Path,
) -> String {
    let e = escape_html;
    let mut o = String::new();
    o.push_str(crate::report::HTML_HEAD);
    o.push_str(&format!(
        "<title>{}</title>\n<style>{HTML_CSS}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        e(&sweep.title),
        e(&sweep.title)
    ));
    if !sweep.description.is_empty() {
        o.push_str(&format!("<p>{}</p>\n", e(&sweep.description)));
    }
    for (s, (file, svg)) in sections.iter().zip(svgs) {
        section_html(&mut o, s, file, svg);
    }
    o.push_str("<h2>How this sweep was made</h2>\n<table class=\"meta\">\n");
    for (k, v) in facts(sweep, result) {
        o.push_str(&format!("<tr><td>{}</td><td>{}</td></tr>\n", e(&k), e(&v)));
    }
    o.push_str("</table>\n</body>\n</html>\n");
    o
}

/// Renders the report of the merged result at `result`: (file name, bytes) of every file.
pub fn render(result: &Path) -> Result<Vec<(String, Vec<u8>)>, SweepError> {
    let (sweep, df) = read_result(result)?;
    let rows = cell_rows(&sweep, &df)?;
    let secs = sections(&sweep, &rows)?;
    let names: Vec<String> = if secs.len() == 1 {
        vec!["probability_map.svg".to_string()]
    } else {
        (1..=secs.len())
            .map(|k| format!("probability_map_{k}.svg"))
            .collect()
    };
    let mut svgs = Vec::new();
    for (s, n) in secs.iter().zip(&names) {
        svgs.push((n.clone(), probability_map_svg(&s.map)?));
    }
    let html = page(&sweep, &secs, &svgs, result);
    let mut files: Vec<(String, Vec<u8>)> =
        svgs.into_iter().map(|(n, s)| (n, s.into_bytes())).collect();
    files.push(("cells.csv".to_string(), cells_csv(&secs).into_bytes()));
    files.push(("report.html".to_string(), html.into_bytes()));
    Ok(files)
}

/// Writes the report of `result` into `dir`, every file atomically; returns the file names.
pub fn write(result: &Path, dir: &Path) -> Result<Vec<String>, SweepError> {
    let files = render(result)?;
    for (name, bytes) in &files {
        let p = dir.join(name);
        crate::io::refuse_to_overwrite(&p, &[result])?;
        crate::io::write_atomic(&p, bytes)?;
    }
    Ok(files.into_iter().map(|(n, _)| n).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p50_interpolates_the_first_crossing() {
        let bs = [40.0, 50.0, 60.0];
        assert_eq!(p50(&bs, &[0.0, 0.25, 0.75]), Some(55.0));
        assert_eq!(p50(&bs, &[0.6, 0.7, 0.8]), Some(40.0));
        assert_eq!(p50(&bs, &[0.0, 0.1, 0.2]), None);
    }
}
