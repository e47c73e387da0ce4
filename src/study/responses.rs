//! Getting each run's response: from the penetration model (the critical ricochet obliquity,
//! runs in parallel on the caller's rayon pool with a progress bar), from a measured column of a
//! data file, or estimated per run from shot outcomes (logit/probit). Data rows are matched to
//! runs by their factor levels through `data::join`; nothing unmatched is dropped silently.

use super::resolve::Plan;
use super::spec::{ModelRole, ResponseSource};
use super::{Study, StudyError};
use crate::data::outcome::read_outcome;
use crate::data::{binary, join};
use crate::model::{self, ModelParams, Prepared};
use crate::progress::Progress;
use crate::table::Table;
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::PathBuf;

/// Every run's observations and where they came from.
#[derive(Debug, Clone)]
pub struct Observations {
    /// Response values of each run (several with replicates).
    pub per_run: Vec<Vec<f64>>,
    /// Notes of each run.
    pub notes: Vec<Vec<String>>,
    /// Study-level warnings.
    pub warnings: Vec<String>,
    /// Response name.
    pub name: String,
    /// Response unit.
    pub unit: String,
    /// Where the values came from, in words.
    pub source: String,
    /// For a measured column: the values as the statistics engine reads a factorial file
    /// (exact decimals centred on the first one), in file order, so the study's analysis is bit
    /// for bit that of `ricochet anova` / `ricochet range` on the same file.
    pub exact: Option<ExactResponses>,
}

/// A measured column read exactly: the reference subtracted and every matched row, in file
/// order, as (run index, centred value).
#[derive(Debug, Clone)]
pub struct ExactResponses {
    /// The reference (the column's first value).
    pub offset: crate::stats::decimal::Offset,
    /// (run, value - reference) of every matched row, in file order.
    pub rows: Vec<(usize, f64)>,
}

/// A name or unit the study gives, else the source's default.
fn or_default(given: &Option<String>, default: &str) -> String {
    given.clone().unwrap_or_else(|| default.to_string())
}

/// Collects the responses of every run of `plan`.
pub fn collect(study: &Study, plan: &Plan, quiet: bool) -> Result<Observations, StudyError> {
    let r = &study.spec.response;
    if r.log.is_some() && r.source != ResponseSource::Velocity {
        return Err(study.invalid(
            "response.log",
            "[response.log]",
            "the log settings apply to `source = \"velocity\"` only",
        ));
    }
    match r.source {
        ResponseSource::ModelCriticalAngle => from_model(study, plan, quiet),
        ResponseSource::Column => from_column(study, plan),
        ResponseSource::Outcomes => from_outcomes(study, plan),
        ResponseSource::Velocity => from_velocity(study, plan),
    }
}

/// The model inputs of one run.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ModelInputs {
    pub nose: String,
    pub material: String,
    pub velocity_m_s: f64,
    pub diameter_mm: f64,
}

/// Loads the study's parameter set (or the calibrated default).
pub(crate) fn model_params(study: &Study) -> Result<ModelParams, StudyError> {
    match &study.spec.model.params {
        Some(p) => {
            let path = study.data_path(p);
            if !path.is_file() {
                return Err(study.invalid(
                    "model.params",
                    &format!("\"{p}\""),
                    format!("parameter file {} does not exist", path.display()),
                ));
            }
            ModelParams::load(&path).map_err(StudyError::from)
        }
        None => Ok(ModelParams::default_calibrated()),
    }
}

/// Builds the prepared model of a projectile (nose, material, diameter) on the C40 target.
pub(crate) fn prepare(
    nose: &str,
    material: &str,
    diameter_mm: f64,
    params: &ModelParams,
) -> Result<Prepared, StudyError> {
    let me = |e: model::ModelError| {
        StudyError::model_at(format!("{nose}/{material}/{diameter_mm} mm"))(e)
    };
    let condition = model::Condition {
        diameter_mm: Some(diameter_mm),
        ..model::Condition::new(nose, material, f64::NAN)
    };
    condition.prepare(params).map_err(me)
}

fn run_inputs(study: &Study, plan: &Plan, r: usize) -> ModelInputs {
    let m = &study.spec.model;
    let mut x = ModelInputs {
        nose: m.nose.clone().unwrap_or_else(|| "ogive".into()),
        material: m.material.clone().unwrap_or_else(|| "35CrMnSi".into()),
        velocity_m_s: m.velocity_m_s.unwrap_or(900.0),
        diameter_mm: m.diameter_mm.unwrap_or(10.0),
    };
    for (f, fac) in plan.factors.iter().enumerate() {
        let label = plan.label(r, f);
        match fac.model {
            Some(ModelRole::Nose) => x.nose = label.to_string(),
            Some(ModelRole::Material) => x.material = label.to_string(),
            // Levels were checked to be positive numbers when the plan was resolved.
            Some(ModelRole::VelocityMS) => x.velocity_m_s = label.parse().unwrap_or(f64::NAN),
            Some(ModelRole::DiameterMm) => x.diameter_mm = label.parse().unwrap_or(f64::NAN),
            None => {}
        }
    }
    x
}

fn from_model(study: &Study, plan: &Plan, quiet: bool) -> Result<Observations, StudyError> {
    let params = model_params(study)?;
    let inputs: Vec<ModelInputs> = (0..plan.runs.len())
        .map(|r| run_inputs(study, plan, r))
        .collect();
    let mut prepared: HashMap<(String, String, u64), Prepared> = HashMap::new();
    for x in &inputs {
        let key = (x.nose.clone(), x.material.clone(), x.diameter_mm.to_bits());
        if let std::collections::hash_map::Entry::Vacant(slot) = prepared.entry(key) {
            slot.insert(prepare(&x.nose, &x.material, x.diameter_mm, &params)?);
        }
    }
    let bar = Progress::new(inputs.len() as u64, "model runs", quiet);
    // Per run: the angle, notes on the search, and warnings on the model's domain (also notes).
    type RunResult = Result<(f64, Vec<String>, Vec<String>), StudyError>;
    let results: Vec<RunResult> = inputs
        .par_iter()
        .enumerate()
        .map(|(r, x)| {
            let prep = &prepared[&(x.nose.clone(), x.material.clone(), x.diameter_mm.to_bits())];
            let out = model::critical::search(prep, x.velocity_m_s)
                .map_err(StudyError::model_at(format!("run {}", r + 1)))
                .and_then(|c| {
                    let mut notes = Vec::new();
                    if !c.monotone {
                        notes.push(format!("outcome not monotone in obliquity (transitions near {:?} deg)", c.scan_transitions_deg));
                    }
                    if c.status != "ok" {
                        notes.push(c.status.clone());
                    }
                    let mut domain: Vec<String> =
                        model::validity::nose_pressure_warning(prep, x.velocity_m_s)
                            .into_iter()
                            .collect();
                    domain.extend(model::validity::calibration_range_warnings(prep, x.velocity_m_s));
                    notes.extend(domain.iter().cloned());
                    match c.critical_obliquity_deg {
                        Some(a) => Ok((a, notes, domain)),
                        None => Err(StudyError::Model(format!(
                            "run {} ({} {} at {} m/s): no ricochet up to {} deg, so no critical angle",
                            r + 1, x.nose, x.material, x.velocity_m_s, c.bracket_deg[1]
                        ))),
                    }
                });
            bar.inc();
            out
        })
        .collect();
    bar.finish();
    let mut per_run = Vec::new();
    let mut notes = Vec::new();
    let mut warnings = Vec::new();
    for (r, res) in results.into_iter().enumerate() {
        let (a, n, domain) = res?;
        warnings.extend(domain.iter().map(|w| format!("run {}: {w}", r + 1)));
        per_run.push(vec![a]);
        notes.push(n);
    }
    let r = &study.spec.response;
    Ok(Observations {
        exact: None,
        per_run,
        notes,
        warnings,
        name: or_default(&r.name, "critical_obliquity_deg"),
        unit: or_default(&r.unit, "deg"),
        source: format!(
            "the penetration model (critical ricochet obliquity, {} parameter set, C40 target)",
            if study.spec.model.params.is_some() {
                "the study's"
            } else {
                "the calibrated default"
            }
        ),
    })
}

fn data_file(study: &Study) -> Result<(PathBuf, Table), StudyError> {
    let r = &study.spec.response;
    let d = study.required(
        r.data.as_ref(),
        "response.data",
        "[response]",
        "this response source needs `data = \"FILE.csv\"` (relative to the study file)",
    )?;
    let t = study.read_data("response.data", d)?;
    Ok((study.data_path(d), t))
}

fn require_column(
    study: &Study,
    path: &std::path::Path,
    t: &Table,
    col: &str,
    key: &str,
) -> Result<(), StudyError> {
    if t.has_column(col) {
        Ok(())
    } else {
        Err(StudyError::Data(format!(
            "{}: no column '{col}' (named by `{key}` in {}); the file has: {}",
            path.display(),
            study.origin.display(),
            t.column_names().join(", ")
        )))
    }
}

/// Matches the rows `keep` of `t` (with `values[i]` the response of row `keep[i]`) to runs; each
/// run must get at least one row. Returns, per run, indices into `keep`.
fn match_rows(
    study: &Study,
    plan: &Plan,
    path: &std::path::Path,
    t: &Table,
    keep: &[usize],
    values: &[f64],
    left_out: &mut Vec<String>,
) -> Result<Vec<Vec<usize>>, StudyError> {
    for f in &plan.factors {
        require_column(
            study,
            path,
            t,
            &f.column,
            "factor.column (default: the factor name)",
        )?;
    }
    let design = join::Design::new(
        plan.factors.iter().map(|f| f.name.clone()).collect(),
        (0..plan.runs.len())
            .map(|r| {
                (0..plan.factors.len())
                    .map(|f| plan.label(r, f).to_string())
                    .collect()
            })
            .collect(),
    )
    .map_err(StudyError::from)?;
    let mut levels: Vec<Vec<Option<String>>> = vec![Vec::new(); keep.len()];
    for f in &plan.factors {
        let col = t.text(&f.column).map_err(StudyError::from)?;
        for (i, &row) in keep.iter().enumerate() {
            levels[i].push(col[row].clone());
        }
    }
    let joined = join::join(&design, &levels, values).map_err(StudyError::from)?;
    let warn = study.spec.response.unmatched == super::spec::Unmatched::Warn;
    for u in &joined.unmatched {
        let msg = format!(
            "{}: line {}: {}",
            path.display(),
            t.line(keep[u.shot]),
            u.reason
        );
        if !warn {
            return Err(StudyError::Data(format!(
                "{msg} ({} row(s) unmatched; set `unmatched = \"warn\"` under [response] to leave them out)",
                joined.unmatched.len()
            )));
        }
        left_out.push(format!("row left out: {msg}"));
    }
    for (r, run) in joined.runs.iter().enumerate() {
        if run.shots.is_empty() {
            let lv: Vec<String> = plan
                .factors
                .iter()
                .enumerate()
                .map(|(f, fac)| format!("{}={}", fac.name, plan.label(r, f)))
                .collect();
            return Err(StudyError::Data(format!(
                "{}: no row for run {} ({})",
                path.display(),
                r + 1,
                lv.join(", ")
            )));
        }
    }
    Ok(joined.runs.into_iter().map(|r| r.shots).collect())
}

fn from_column(study: &Study, plan: &Plan) -> Result<Observations, StudyError> {
    let r = &study.spec.response;
    let col = study.required(
        r.column.as_ref(),
        "response.column",
        "[response]",
        "source = \"column\" needs `column = \"NAME\"`",
    )?;
    let (path, t) = data_file(study)?;
    require_column(study, &path, &t, col, "response.column")?;
    // The one factorial reader's cell rule (stats::factorial): exact decimals, each bad cell
    // named by line and column.
    let decimals = crate::stats::factorial::decimal_column(&t, col)?;
    let offset = decimals
        .first()
        .map(|&d| crate::stats::decimal::Offset::at(d))
        .unwrap_or_default();
    let values: Vec<f64> = decimals.iter().map(|d| d.to_f64()).collect();
    let centred: Vec<f64> = decimals.iter().map(|&d| offset.centre_fixed(d)).collect();
    let all: Vec<usize> = (0..t.height()).collect();
    let mut left_out = Vec::new();
    let rows = match_rows(study, plan, &path, &t, &all, &values, &mut left_out)?;
    let mut exact_rows: Vec<(usize, usize)> = rows
        .iter()
        .enumerate()
        .flat_map(|(run, shots)| shots.iter().map(move |&i| (i, run)))
        .collect();
    exact_rows.sort_unstable();
    let exact = ExactResponses {
        offset,
        rows: exact_rows
            .into_iter()
            .map(|(i, run)| (run, centred[i]))
            .collect(),
    };
    Ok(Observations {
        exact: Some(exact),
        per_run: rows
            .iter()
            .map(|s| s.iter().map(|&i| values[i]).collect())
            .collect(),
        notes: rows
            .iter()
            .map(|s| {
                vec![format!(
                    "line(s) {}",
                    s.iter()
                        .map(|&i| t.line(i).to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )]
            })
            .collect(),
        warnings: left_out,
        name: r.name.clone().unwrap_or_else(|| col.clone()),
        // A measured column has whatever unit the study gives it, none by default.
        unit: r.unit.clone().unwrap_or_default(),
        source: format!("column '{col}' of {}", path.display()),
    })
}

fn from_outcomes(study: &Study, plan: &Plan) -> Result<Observations, StudyError> {
    let r = &study.spec.response;
    let ob = r
        .obliquity_column
        .clone()
        .unwrap_or_else(|| "obliquity_deg".into());
    let oc = r.outcome_column.clone().unwrap_or_else(|| "outcome".into());
    let link: binary::Link = match &r.link {
        Some(l) => l
            .parse()
            .map_err(|e: String| study.invalid("response.link", &format!("\"{l}\""), e))?,
        None => binary::Link::Logit,
    };
    let (path, t) = data_file(study)?;
    require_column(study, &path, &t, &ob, "response.obliquity_column")?;
    require_column(study, &path, &t, &oc, "response.outcome_column")?;
    let obl = t.numbers(&ob).map_err(StudyError::from)?;
    let out = t.text(&oc).map_err(StudyError::from)?;
    let mut keep = Vec::new();
    let mut x = Vec::new();
    let mut ev = Vec::new();
    let mut unknown_words = Vec::new();
    for row in 0..t.height() {
        // The one reading of an outcome cell (crate::data::outcome), as in every command.
        let cell = read_outcome(out[row].as_deref());
        let Some(event) = cell.event() else {
            continue;
        };
        unknown_words.extend(cell.warning(&path, t.line(row)));
        let Some(a) = obl[row].filter(|a| a.is_finite()) else {
            return Err(StudyError::Data(format!(
                "{}: line {}: column '{ob}' is empty or not a number",
                path.display(),
                t.line(row)
            )));
        };
        if !crate::data::checks::OBLIQUITY_DOMAIN_DEG.contains(&a) {
            return Err(StudyError::Data(format!(
                "{}: line {}: column '{ob}': {a} is outside 0 <= obliquity < 90 deg",
                path.display(),
                t.line(row)
            )));
        }
        keep.push(row);
        x.push(a);
        ev.push(event);
    }
    let mut left_out = unknown_words;
    let rows = match_rows(study, plan, &path, &t, &keep, &x, &mut left_out)?;
    let mut per_run = Vec::new();
    let mut notes = Vec::new();
    for (run, shots) in rows.iter().enumerate() {
        let xs: Vec<f64> = shots.iter().map(|&i| x[i]).collect();
        let es: Vec<bool> = shots.iter().map(|&i| ev[i]).collect();
        let fit = binary::fit(&xs, &es, link)
            .map_err(|e| StudyError::Data(format!("{}: run {}: {e}", path.display(), run + 1)))?;
        match fit.quantile(0.5) {
            Some(q) => {
                per_run.push(vec![q]);
                notes.push(vec![format!("{} shots, {} ricochets", fit.n, fit.n_events)]);
            }
            None => {
                return Err(StudyError::Data(format!(
                    "{}: run {}: the outcomes do not give a critical angle ({} shots, {} ricochets; bracket: highest without ricochet {:?}, lowest with {:?}); fire more shots across the transition",
                    path.display(), run + 1, fit.n, fit.n_events, fit.bracket.highest_non_event, fit.bracket.lowest_event
                )))
            }
        }
    }
    Ok(Observations {
        exact: None,
        per_run,
        notes,
        warnings: left_out,
        name: or_default(&r.name, "critical_obliquity_deg"),
        unit: or_default(&r.unit, "deg"),
        source: format!(
            "shot outcomes in {} ({link:?} fit of P(ricochet) against '{ob}', 50 % point)",
            path.display()
        ),
    })
}

fn from_velocity(study: &Study, plan: &Plan) -> Result<Observations, StudyError> {
    use crate::data::process::process;
    use crate::data::schema::read_log;
    let r = &study.spec.response;
    let settings = r.log.clone().unwrap_or_default();
    // The same settings as `ricochet velocity`'s flags, checked before any reading.
    let options = settings.options().map_err(|e| {
        study.invalid(
            &format!("response.log.{}", e.name),
            &e.value,
            e.expected.clone(),
        )
    })?;
    let map = settings
        .column_map(&study.data_path(""))
        .map_err(StudyError::from)?;
    let (path, t) = data_file(study)?;
    let log = read_log(&path, &map).map_err(StudyError::from)?;
    let p = process(&log, &options);
    let mut left_out: Vec<String> = crate::data::outcome::log_outcome_warnings(&log);
    left_out.extend(p.rejected.iter().map(|j| {
        format!(
            "record rejected by the data checks: {}: line {}: {}",
            path.display(),
            j.line,
            j.reason()
        )
    }));
    let keep: Vec<usize> = p.shots.iter().map(|s| s.row).collect();
    let v: Vec<f64> = p
        .shots
        .iter()
        .map(|s| s.impact_velocity_m_s.unwrap_or(s.velocity_m_s))
        .collect();
    let rows = match_rows(study, plan, &path, &t, &keep, &v, &mut left_out)?;
    Ok(Observations {
        exact: None,
        per_run: rows
            .iter()
            .map(|s| s.iter().map(|&i| v[i]).collect())
            .collect(),
        notes: rows
            .iter()
            .map(|s| vec![format!("{} shot(s)", s.len())])
            .collect(),
        warnings: left_out,
        name: or_default(&r.name, "impact_velocity_m_s"),
        unit: or_default(&r.unit, "m/s"),
        source: format!(
            "foil-screen timings in {} (velocity at the target face, data-stage checks applied)",
            path.display()
        ),
    })
}
