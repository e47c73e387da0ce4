//! The range-day run sheet: the design's runs in their randomised firing order, each with its
//! conditions, the charge to load for its velocity, the model's predicted outcome, and empty
//! cells for what the range records (screen interval, yaw, outcome), as a CSV in exactly the log
//! schema of [`crate::data::schema`] (so the filled-in sheet is a log `ricochet velocity` reads)
//! and as a printable HTML page.
//!
//! The array and the firing order come from the design engine ([`crate::design::assign::plan`],
//! [`crate::design::runsheet::RunSheet`]). A factor whose name is a log column (`nose`,
//! `material`, `mass_g`, `diameter_mm`, `charge_g`, `obliquity_deg`) fills that column; the
//! planned `velocity_m_s` gives the charge through the inverse of a straight-line charge-velocity
//! fit of earlier logs (velocities from the data stage, the fit and its inverse from the
//! statistics stage); other factors, and the plan (run number, planned velocity, model
//! prediction), go into `notes`, since the log schema has no columns for them.

use super::seed::Condition;
use super::PlanError;
use crate::data::process::{process, VelocityOptions};
use crate::data::schema::{read_log, ColumnMap};
use crate::design::assign::{self, Factor};
use crate::design::runsheet::{Options, RunSheet};
use crate::model::{self, Mode, Target};
use crate::stats::regress;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The log columns of the sheet, in the order of [`crate::data::schema::CANONICAL_COLUMNS`].
pub const SHEET_COLUMNS: &[&str] = crate::data::schema::CANONICAL_COLUMNS;

/// Factor names that map onto a log column directly.
const DIRECT: &[&str] = &[
    "nose",
    "material",
    "mass_g",
    "diameter_mm",
    "charge_g",
    "obliquity_deg",
];

/// A straight-line fit of velocity against charge from earlier logs, for inverse prediction.
#[derive(Debug, Clone)]
pub struct ChargeFit {
    fit: regress::Fit,
    /// Shots used.
    pub n: usize,
    /// The log(s) it came from.
    pub source: String,
}

impl ChargeFit {
    /// Fits `velocity_m_s = b0 + b1 charge_g` to the good shots of a log that carry a charge.
    pub fn from_log(path: &Path) -> Result<Self, PlanError> {
        let log = read_log(path, &ColumnMap::default())?;
        let processed = process(&log, &VelocityOptions::default());
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for s in &processed.shots {
            if let Some(c) = log.number("charge_g", s.row) {
                x.push(c);
                y.push(s.impact_velocity_m_s.unwrap_or(s.velocity_m_s));
            }
        }
        if x.len() < 3 {
            return Err(PlanError::Spec(format!(
                "{}: {} good shots with a charge_g; a charge-velocity fit needs at least 3",
                path.display(),
                x.len()
            )));
        }
        let fit = regress::polynomial(&x, &y, 1, true)
            .map_err(|e| PlanError::Stats(format!("{}: {e}", path.display())))?;
        Ok(Self {
            fit,
            n: x.len(),
            source: path.display().to_string(),
        })
    }

    /// The charge (g) whose fitted velocity is `velocity_m_s`, with its 95 % prediction interval.
    pub fn charge_for(&self, velocity_m_s: f64) -> Result<(f64, Option<[f64; 2]>), PlanError> {
        let inv = self
            .fit
            .inverse(velocity_m_s, 0.95)
            .map_err(|e| PlanError::Stats(format!("{}: {velocity_m_s} m/s: {e}", self.source)))?;
        Ok((inv.x, inv.pi))
    }
}

/// What a sheet is built from.
#[derive(Debug, Clone, Default)]
pub struct SheetSpec {
    /// Factors and their levels.
    pub factors: Vec<Factor>,
    /// Values held fixed for every run (`nose=ogive,velocity_m_s=900,...`).
    pub fixed: BTreeMap<String, String>,
    /// Copies of the array.
    pub replicates: usize,
    /// Seed of the firing order.
    pub seed: u64,
    /// Screen spacing to pre-fill, m.
    pub spacing_m: Option<f64>,
    /// Last screen to target face, m.
    pub screen_to_target_m: Option<f64>,
    /// Prefix of the shot ids (`S` gives S001, S002, ...).
    pub id_prefix: String,
    /// A design given whole (a study's), instead of the smallest array that fits the factors.
    pub design: Option<SheetDesign>,
}

/// A design given whole: the array's name, each factor's column and every run's levels.
#[derive(Debug, Clone, PartialEq)]
pub struct SheetDesign {
    /// Name of the array (`L18(2^1 3^7)`, `full 2x3`, ...).
    pub array: String,
    /// Column of each factor, 1-based.
    pub columns: Vec<usize>,
    /// 0-based level of each factor in each standard-order run.
    pub runs: Vec<Vec<usize>>,
}

/// One run of the sheet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SheetRow {
    /// Firing order, 1-based.
    pub run: usize,
    /// Array row (standard order), 1-based.
    pub std_order: usize,
    /// Shot id.
    pub shot_id: String,
    /// Every factor and fixed value of this run.
    pub conditions: BTreeMap<String, String>,
    /// Planned impact velocity, m/s.
    pub velocity_m_s: Option<f64>,
    /// Charge to load, g (from the factor, or the charge-velocity fit).
    pub charge_g: Option<f64>,
    /// 95 % prediction interval of that charge, g.
    pub charge_pi_g: Option<[f64; 2]>,
    /// The model's predicted outcome at the run's velocity and obliquity.
    pub predicted_outcome: Option<String>,
    /// The model's critical obliquity at the run's velocity, deg.
    pub model_critical_deg: Option<f64>,
    /// Log columns (canonical name -> cell text) as written to the CSV.
    pub cells: BTreeMap<&'static str, String>,
}

/// A built sheet.
#[derive(Debug, Clone, Serialize)]
pub struct Sheet {
    /// The array used.
    pub array: String,
    /// Seed of the order.
    pub seed: u64,
    /// Runs in firing order.
    pub rows: Vec<SheetRow>,
    /// Where the charges came from.
    pub charge_source: Option<String>,
    /// Factor and fixed columns the log schema does not have (e.g. `velocity_m_s`), written after
    /// the log columns so that the CSV carries every column of the design.
    pub extra_columns: Vec<String>,
}

/// The conditions of the rows that are not log columns, in name order.
fn extra_columns(rows: &[SheetRow]) -> Vec<String> {
    let mut names: Vec<String> = rows
        .iter()
        .flat_map(|r| r.conditions.keys())
        .filter(|k| !SHEET_COLUMNS.contains(&k.as_str()))
        .cloned()
        .collect();
    names.sort();
    names.dedup();
    names
}

/// A row's cells before its notes: every column empty, then the shot id, the condition's
/// columns that go to the log as they are, the charge and the screen geometry.
fn row_cells(
    spec: &SheetSpec,
    shot_id: &str,
    cond: &BTreeMap<String, String>,
    charge_g: Option<f64>,
) -> BTreeMap<&'static str, String> {
    let mut cells: BTreeMap<&'static str, String> =
        SHEET_COLUMNS.iter().map(|&c| (c, String::new())).collect();
    cells.insert("shot_id", shot_id.to_string());
    for &d in DIRECT {
        if let Some(v) = cond.get(d) {
            cells.insert(d, v.clone());
        }
    }
    if let Some(c) = charge_g {
        cells.insert("charge_g", format!("{c:.2}"));
    }
    if let Some(s) = spec.spacing_m {
        cells.insert("spacing_m", format!("{s}"));
    }
    if let Some(s) = spec.screen_to_target_m {
        cells.insert("screen_to_target_m", format!("{s}"));
    }
    cells
}

fn parse_number(name: &str, v: &str) -> Result<f64, PlanError> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| PlanError::Spec(format!("{name} = '{v}' is not a number")))
}

/// Builds the sheet; `charge` gives charges for velocities, `params` the model's parameter set.
pub fn build(
    spec: &SheetSpec,
    charge: Option<&ChargeFit>,
    params: Option<&Path>,
) -> Result<Sheet, PlanError> {
    if spec.factors.is_empty() {
        return Err(PlanError::Spec(
            "a run sheet needs at least one factor (e.g. --factor obliquity_deg=55,60,65)".into(),
        ));
    }
    for f in &spec.factors {
        if spec.fixed.contains_key(&f.name) {
            return Err(PlanError::Spec(format!(
                "'{}' is both a factor and a fixed value",
                f.name
            )));
        }
    }
    let options = Options {
        replicates: spec.replicates.max(1),
        blocks: 1,
        seed: spec.seed,
    };
    let runs = match &spec.design {
        Some(d) => RunSheet::from_design(
            &d.array,
            &spec.factors,
            d.columns.clone(),
            &d.runs,
            &options,
        )?,
        None => RunSheet::build(&assign::plan(&spec.factors, &[])?, &options)?,
    };
    let mut crit_cache: BTreeMap<String, Option<f64>> = BTreeMap::new();
    let mut rows = Vec::new();
    for r in &runs.rows {
        let mut cond: BTreeMap<String, String> = spec.fixed.clone();
        for (name, value) in runs.factors.iter().zip(&r.values) {
            cond.insert(name.clone(), value.clone());
        }
        let velocity = cond
            .get("velocity_m_s")
            .map(|v| parse_number("velocity_m_s", v))
            .transpose()?;
        let obliquity = cond
            .get("obliquity_deg")
            .map(|v| parse_number("obliquity_deg", v))
            .transpose()?;
        let (charge_g, charge_pi_g) = match (cond.get("charge_g"), velocity, charge) {
            (Some(c), _, _) => (Some(parse_number("charge_g", c)?), None),
            (None, Some(v), Some(fit)) => {
                let (c, pi) = fit.charge_for(v)?;
                (Some(c), pi)
            }
            _ => (None, None),
        };
        let (predicted_outcome, model_critical_deg) = match velocity {
            Some(v) => predict(&cond, v, obliquity, params, &mut crit_cache)?,
            None => (None, None),
        };
        let shot_id = format!("{}{:03}", spec.id_prefix, r.run);
        let mut cells = row_cells(spec, &shot_id, &cond, charge_g);
        let mut notes = vec![format!("plan run {}", r.run)];
        if let Some(v) = velocity {
            notes.push(format!("velocity {v} m/s"));
        }
        for (k, v) in &cond {
            if !DIRECT.contains(&k.as_str()) && k != "velocity_m_s" {
                notes.push(format!("{k}={v}"));
            }
        }
        if let Some(p) = &predicted_outcome {
            notes.push(format!("model: {p}"));
        }
        if let Some(c) = model_critical_deg {
            notes.push(format!("model critical {c:.1} deg"));
        }
        cells.insert("notes", notes.join("; "));
        rows.push(SheetRow {
            run: r.run,
            std_order: r.std_order,
            shot_id,
            conditions: cond,
            velocity_m_s: velocity,
            charge_g,
            charge_pi_g,
            predicted_outcome,
            model_critical_deg,
            cells,
        });
    }
    Ok(Sheet {
        array: runs.array,
        seed: runs.seed,
        extra_columns: extra_columns(&rows),
        rows,
        charge_source: charge
            .map(|c| format!("straight-line fit of {} shots in {}", c.n, c.source)),
    })
}

/// The next shot of a sequential test as a one-row sheet (none when the test has stopped): the
/// condition, the obliquity the design asks for, the charge for the condition's velocity, the
/// model's predicted outcome, and in the notes the shots that follow a ricochet and a
/// non-ricochet, so that the range can fire on without asking again.
pub fn sequential(
    req: &super::next::NextRequest,
    source: &dyn super::prior::PriorSource,
    shots: &[super::Shot],
    spec: &SheetSpec,
    charge: Option<&ChargeFit>,
) -> Result<(Sheet, super::next::NextAnswer), PlanError> {
    let condition = req.condition.ok_or_else(|| {
        PlanError::Spec("a sequential sheet needs a condition (--condition)".into())
    })?;
    let answer = super::next::next(req, source, shots)?;
    let mut rows = Vec::new();
    if !answer.decision.stop {
        let x = answer.step.stimulus;
        let follow = |event: bool| -> Result<String, PlanError> {
            let mut h = shots.to_vec();
            h.push(super::Shot { stimulus: x, event });
            let a = super::next::next(req, source, &h)?;
            Ok(if a.decision.stop {
                format!("stop ({})", a.decision.reason.text())
            } else {
                format!("{:.2} deg", a.step.stimulus)
            })
        };
        let notes = format!(
            "sequential {} shot {}: {}; after a ricochet next {}; otherwise next {}",
            answer.method.name(),
            shots.len() + 1,
            answer.step.phase,
            follow(true)?,
            follow(false)?
        );
        let mut cond: BTreeMap<String, String> = BTreeMap::new();
        cond.insert("nose".into(), condition.nose.clone());
        cond.insert("material".into(), condition.material.clone());
        cond.insert("velocity_m_s".into(), condition.velocity_m_s.to_string());
        cond.insert("obliquity_deg".into(), format!("{x:.2}"));
        if let Some(m) = condition.mass_g {
            cond.insert("mass_g".into(), m.to_string());
        }
        if let Some(d) = condition.diameter_mm {
            cond.insert("diameter_mm".into(), d.to_string());
        }
        let (charge_g, charge_pi_g) = match charge {
            Some(fit) => {
                let (c, pi) = fit.charge_for(condition.velocity_m_s)?;
                (Some(c), pi)
            }
            None => (None, None),
        };
        let mut cache = BTreeMap::new();
        let (predicted_outcome, model_critical_deg) = predict(
            &cond,
            condition.velocity_m_s,
            Some(x),
            req.params,
            &mut cache,
        )?;
        let run = shots.len() + 1;
        let shot_id = format!("{}{:03}", spec.id_prefix, run);
        let mut cells = row_cells(spec, &shot_id, &cond, charge_g);
        let model = predicted_outcome
            .as_deref()
            .map_or(String::new(), |p| format!("; model: {p}"));
        cells.insert("notes", format!("{notes}{model}"));
        rows.push(SheetRow {
            run,
            std_order: run,
            shot_id,
            conditions: cond,
            velocity_m_s: Some(condition.velocity_m_s),
            charge_g,
            charge_pi_g,
            predicted_outcome,
            model_critical_deg,
            cells,
        });
    }
    let sheet = Sheet {
        array: format!("sequential {}", answer.method.name()),
        seed: spec.seed,
        extra_columns: extra_columns(&rows),
        rows,
        charge_source: charge
            .map(|c| format!("straight-line fit of {} shots in {}", c.n, c.source)),
    };
    Ok((sheet, answer))
}

/// The model's outcome at (velocity, obliquity) and critical angle at the velocity for a run.
fn predict(
    cond: &BTreeMap<String, String>,
    velocity: f64,
    obliquity: Option<f64>,
    params: Option<&Path>,
    cache: &mut BTreeMap<String, Option<f64>>,
) -> Result<(Option<String>, Option<f64>), PlanError> {
    let mut text = format!("velocity_m_s={velocity}");
    for key in ["nose", "material", "mass_g", "diameter_mm"] {
        if let Some(v) = cond.get(key) {
            text.push_str(&format!(",{key}={v}"));
        }
    }
    let c = Condition::parse(&text)?;
    let projectile = c.projectile()?;
    let prm = c.params(params)?;
    let prep = model::Prepared::new(&projectile, &Target::c40(), &prm)?;
    let outcome = match obliquity {
        Some(o) => Some(
            prep.shot(velocity, o, Mode::Decide, None)?
                .outcome
                .as_str()
                .to_string(),
        ),
        None => None,
    };
    let crit = match cache.get(&text) {
        Some(v) => *v,
        None => {
            let v = model::critical::search(&prep, velocity)?.critical_obliquity_deg;
            cache.insert(text, v);
            v
        }
    };
    Ok((outcome, crit))
}

use crate::format::{csv_field as csv_cell, html_escape};

/// The sheet as CSV in the log schema: the canonical columns, then the design's other columns
/// ([`Sheet::extra_columns`], e.g. the planned `velocity_m_s`), which a log reader passes over.
pub fn to_csv(sheet: &Sheet) -> String {
    let mut header: Vec<String> = SHEET_COLUMNS.iter().map(|c| c.to_string()).collect();
    header.extend(sheet.extra_columns.iter().map(|c| csv_cell(c)));
    let mut out = header.join(",");
    out.push('\n');
    for r in &sheet.rows {
        let mut cells: Vec<String> = SHEET_COLUMNS
            .iter()
            .map(|c| csv_cell(r.cells.get(c).map_or("", String::as_str)))
            .collect();
        cells.extend(
            sheet
                .extra_columns
                .iter()
                .map(|c| csv_cell(r.conditions.get(c).map_or("", String::as_str))),
        );
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The sheet as a printable HTML page (one row per shot, blank cells to write in).
pub fn to_html(sheet: &Sheet, title: &str) -> String {
    let mut factor_names: Vec<&String> = sheet
        .rows
        .first()
        .map(|r| r.conditions.keys().collect())
        .unwrap_or_default();
    factor_names.retain(|k| k.as_str() != "velocity_m_s");
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", html_escape(title)));
    h.push_str(
        "<style>\nbody{font-family:sans-serif;font-size:11pt;margin:1.5em}\
         table{border-collapse:collapse;width:100%}\
         th,td{border:1px solid #444;padding:4px 6px;text-align:left}\
         th{background:#eee}td.blank{min-width:5em}\
         @media print{body{margin:0.5cm}tr{page-break-inside:avoid}}\n</style>\n</head>\n<body>\n",
    );
    h.push_str(&format!("<h1>{}</h1>\n", html_escape(title)));
    h.push_str(&format!(
        "<p>Array {}, firing order randomised with seed {}. {} shots. Charges: {}.</p>\n",
        html_escape(&sheet.array),
        sheet.seed,
        sheet.rows.len(),
        html_escape(
            sheet
                .charge_source
                .as_deref()
                .unwrap_or("not computed (no earlier log given)")
        )
    ));
    h.push_str("<table>\n<thead><tr><th>run</th><th>shot_id</th>");
    for f in &factor_names {
        h.push_str(&format!("<th>{}</th>", html_escape(f)));
    }
    h.push_str(
        "<th>velocity_m_s</th><th>charge_g</th><th>model predicts</th>\
         <th>spacing_m</th><th>interval_us</th><th>yaw_deg</th><th>outcome</th><th>notes</th></tr></thead>\n<tbody>\n",
    );
    for r in &sheet.rows {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td>",
            r.run,
            html_escape(&r.shot_id)
        ));
        for f in &factor_names {
            let v = r.conditions.get(*f).map_or("", String::as_str);
            h.push_str(&format!("<td>{}</td>", html_escape(v)));
        }
        let opt = |v: Option<f64>, d: usize| v.map_or(String::new(), |x| format!("{x:.d$}"));
        h.push_str(&format!(
            "<td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td class=\"blank\"></td><td class=\"blank\"></td><td class=\"blank\"></td><td class=\"blank\"></td></tr>\n",
            opt(r.velocity_m_s, 0),
            opt(r.charge_g, 2),
            html_escape(r.predicted_outcome.as_deref().unwrap_or("")),
            html_escape(r.cells.get("spacing_m").map_or("", String::as_str)),
        ));
    }
    h.push_str("</tbody>\n</table>\n</body>\n</html>\n");
    h
}

/// Parses `key=value,key=value` into fixed values.
pub fn parse_fixed(text: &str) -> Result<BTreeMap<String, String>, PlanError> {
    let mut out = BTreeMap::new();
    for part in text.split(',').filter(|p| !p.trim().is_empty()) {
        let (k, v) = part.split_once('=').ok_or_else(|| {
            PlanError::Spec(format!(
                "fixed value '{part}' is not key=value (e.g. nose=ogive)"
            ))
        })?;
        out.insert(k.trim().to_string(), v.trim().to_string());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SheetSpec {
        SheetSpec {
            factors: vec![
                Factor::new("obliquity_deg", &["55", "65"]),
                Factor::new("nose", &["ogive", "flat"]),
            ],
            fixed: parse_fixed("material=35CrMnSi,velocity_m_s=900").unwrap(),
            replicates: 2,
            seed: 7,
            spacing_m: Some(1.0),
            screen_to_target_m: None,
            id_prefix: "S".into(),
            design: None,
        }
    }

    #[test]
    fn a_given_design_is_used_whole_with_its_name() {
        // A full 2 x 2 factorial given whole: four runs per replicate, each level pair once,
        // not the smallest orthogonal array (an L4 would give the same count, so the name and
        // std_order of every run are checked against the design).
        let design = SheetDesign {
            array: "full 2x2".into(),
            columns: vec![1, 2],
            runs: vec![vec![0, 0], vec![0, 1], vec![1, 0], vec![1, 1]],
        };
        let s = build(
            &SheetSpec {
                design: Some(design.clone()),
                ..spec()
            },
            None,
            None,
        )
        .unwrap();
        assert_eq!(s.array, "full 2x2");
        assert_eq!(s.rows.len(), 8);
        for r in &s.rows {
            let levels = &design.runs[r.std_order - 1];
            let want = [
                ["55", "65"][levels[0]].to_string(),
                ["ogive", "flat"][levels[1]].to_string(),
            ];
            assert_eq!(r.cells["obliquity_deg"], want[0]);
            assert_eq!(r.cells["nose"], want[1]);
        }
        let bad = SheetDesign {
            runs: vec![vec![0, 2]],
            ..design
        };
        assert!(build(
            &SheetSpec {
                design: Some(bad),
                ..spec()
            },
            None,
            None
        )
        .is_err());
    }

    #[test]
    fn sheet_has_every_run_in_the_log_schema() {
        let sheet = build(&spec(), None, None).unwrap();
        // Four runs of the 2 x 2 design, twice.
        assert_eq!(sheet.rows.len(), 8);
        let csv = to_csv(&sheet);
        let header = csv.lines().next().unwrap();
        // The log columns, then the design's column the log schema lacks (the fixed velocity).
        assert_eq!(header, format!("{},velocity_m_s", SHEET_COLUMNS.join(",")));
        assert!(csv.lines().skip(1).all(|l| l.ends_with(",900")));
        for (k, r) in sheet.rows.iter().enumerate() {
            assert_eq!(r.run, k + 1);
            assert_eq!(r.shot_id, format!("S{:03}", k + 1));
            assert_eq!(r.cells["interval_us"], "");
            assert_eq!(r.cells["outcome"], "");
            assert!(r.predicted_outcome.is_some());
        }
        let mut combos: Vec<(String, String)> = sheet
            .rows
            .iter()
            .map(|r| (r.cells["nose"].clone(), r.cells["obliquity_deg"].clone()))
            .collect();
        combos.sort();
        combos.dedup();
        assert_eq!(combos.len(), 4);
        let html = to_html(&sheet, "Range day");
        assert!(html.contains("<td>S001</td>") && html.ends_with("</html>\n"));
    }

    #[test]
    fn predicted_outcome_follows_the_model_critical_angle() {
        let sheet = build(&spec(), None, None).unwrap();
        for r in &sheet.rows {
            let o: f64 = r.cells["obliquity_deg"].parse().unwrap();
            let crit = r.model_critical_deg.unwrap();
            // Away from the transition (> 1 deg), the outcome must agree with the angle.
            if (o - crit).abs() > 1.0 {
                let expect_ricochet = o > crit;
                assert_eq!(
                    r.predicted_outcome.as_deref() == Some("ricochet"),
                    expect_ricochet,
                    "{o} vs {crit}"
                );
            }
        }
    }

    #[test]
    fn a_factor_cannot_also_be_fixed() {
        let mut s = spec();
        s.fixed.insert("nose".into(), "ogive".into());
        assert!(build(&s, None, None).is_err());
    }
}
