//! Model outputs beyond the design's responses: a sweep of nose-tip trajectories at one velocity
//! (like Fig. 9 of the paper) and critical angle against velocity per nose with published values
//! overlaid (like its Tables 1 and 4). Both run through the model on the caller's rayon pool.

use super::responses::{model_params, prepare};
use super::{Study, StudyError};
use crate::model::{critical, Mode, TrajectoryPoint};
use crate::plot::{CriticalCurve, PaperPoint, PaperRange, TrajectoryPath, TrajectoryPlot};
use crate::progress::Progress;
use crate::report::{CriticalAngleData, Report};
use rayon::prelude::*;

/// Adds the figures the study's `[outputs]` asks for.
pub fn add(study: &Study, rep: &mut Report, quiet: bool) -> Result<(), StudyError> {
    let out = &study.spec.outputs;
    if out.trajectories.is_none() && out.critical_curves.is_none() {
        return Ok(());
    }
    let params = model_params(study)?;
    if let Some(t) = &out.trajectories {
        let prep = prepare(
            &t.nose,
            &t.material,
            study.spec.model.diameter_mm.unwrap_or(10.0),
            &params,
        )?;
        let paths: Vec<Result<TrajectoryPath, StudyError>> = t
            .obliquity_deg
            .par_iter()
            .map(|&o| {
                let mut rec: Vec<TrajectoryPoint> = Vec::new();
                let shot = prep
                    .shot(t.velocity_m_s, o, Mode::Full, Some(&mut rec))
                    .map_err(StudyError::model_at(format!("trajectory at {o} deg")))?;
                let step = (rec.len() / 400).max(1);
                let mut pts: Vec<(f64, f64)> = rec
                    .iter()
                    .step_by(step)
                    .map(|p| (p.tip_x_m * 1e3, p.tip_y_m * 1e3))
                    .collect();
                if let Some(last) = rec.last() {
                    pts.push((last.tip_x_m * 1e3, last.tip_y_m * 1e3));
                }
                Ok(TrajectoryPath {
                    obliquity_deg: o,
                    outcome: shot.outcome.as_str().to_string(),
                    points_mm: pts,
                })
            })
            .collect();
        rep.figures.trajectories = Some(TrajectoryPlot {
            title: format!(
                "Nose-tip paths: {} nose, {}, {} m/s, C40 target",
                t.nose, t.material, t.velocity_m_s
            ),
            velocity_m_s: t.velocity_m_s,
            paths: paths.into_iter().collect::<Result<_, _>>()?,
        });
    }
    if let Some(c) = &out.critical_curves {
        let preps = c
            .noses
            .iter()
            .map(|n| {
                prepare(
                    n,
                    &c.material,
                    study.spec.model.diameter_mm.unwrap_or(10.0),
                    &params,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        let jobs: Vec<(usize, f64)> = (0..c.noses.len())
            .flat_map(|i| c.velocities_m_s.iter().map(move |&v| (i, v)))
            .collect();
        let bar = Progress::new(jobs.len() as u64, "critical-angle curves", quiet);
        let res: Vec<Result<Option<f64>, StudyError>> = jobs
            .par_iter()
            .map(|&(i, v)| {
                let r = critical::search(&preps[i], v)
                    .map(|a| a.critical_obliquity_deg)
                    .map_err(StudyError::model_at(format!("{} at {v} m/s", c.noses[i])));
                bar.inc();
                r
            })
            .collect();
        bar.finish();
        let mut curves: Vec<CriticalCurve> = c
            .noses
            .iter()
            .map(|n| CriticalCurve {
                nose: format!("{n} (model)"),
                points: Vec::new(),
            })
            .collect();
        for (&(i, v), r) in jobs.iter().zip(res) {
            match r? {
                Some(a) => curves[i].points.push((v, a)),
                None => rep.warnings.push(format!(
                    "model: {} at {v} m/s ricochets at no scanned obliquity; left out of the curve",
                    c.noses[i]
                )),
            }
        }
        curves.retain(|k| !k.points.is_empty());
        let ranges = match &c.ranges {
            Some(p) => read_ranges(study, p)?,
            None => Vec::new(),
        };
        let points = match &c.points {
            Some(p) => read_points(study, p)?,
            None => Vec::new(),
        };
        rep.figures.critical_angle = Some(CriticalAngleData {
            title: format!(
                "Critical ricochet obliquity against velocity ({}, C40)",
                c.material
            ),
            curves,
            ranges,
            ranges_label: c.ranges_label.clone().unwrap_or_else(|| "published".into()),
            points,
            points_label: c.points_label.clone().unwrap_or_else(|| "published".into()),
        });
    }
    Ok(())
}

/// A table and the text of some of its columns.
type TextColumns = (crate::table::Table, Vec<Vec<Option<String>>>);

fn table_columns(study: &Study, file: &str, cols: &[&str]) -> Result<TextColumns, StudyError> {
    let path = study.data_path(file);
    let t = study.read_data("outputs.critical_curves", file)?;
    let mut out = Vec::new();
    for c in cols {
        if !t.has_column(c) {
            return Err(StudyError::Data(format!(
                "{}: no column '{c}'; expected columns {}; the file has: {}",
                path.display(),
                cols.join(", "),
                t.column_names().join(", ")
            )));
        }
        out.push(t.text(c).map_err(StudyError::from)?);
    }
    Ok((t, out))
}

fn num(
    study: &Study,
    file: &str,
    t: &crate::table::Table,
    row: usize,
    col: &str,
    v: &Option<String>,
) -> Result<f64, StudyError> {
    v.as_deref()
        .and_then(|s| s.trim().parse::<f64>().ok())
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            StudyError::Data(format!(
                "{}: line {}: column '{col}' is empty or not a number",
                study.data_path(file).display(),
                t.line(row)
            ))
        })
}

/// Published ranges: columns `nose, velocity_m_s, low_deg, high_deg`.
fn read_ranges(study: &Study, file: &str) -> Result<Vec<PaperRange>, StudyError> {
    let names = ["nose", "velocity_m_s", "low_deg", "high_deg"];
    let (t, c) = table_columns(study, file, &names)?;
    (0..t.height())
        .map(|r| {
            Ok(PaperRange {
                nose: c[0][r].clone().unwrap_or_default(),
                velocity_m_s: num(study, file, &t, r, names[1], &c[1][r])?,
                low_deg: num(study, file, &t, r, names[2], &c[2][r])?,
                high_deg: num(study, file, &t, r, names[3], &c[3][r])?,
            })
        })
        .collect()
}

/// Published points: columns `nose, velocity_m_s, critical_obliquity_deg`.
fn read_points(study: &Study, file: &str) -> Result<Vec<PaperPoint>, StudyError> {
    let names = ["nose", "velocity_m_s", "critical_obliquity_deg"];
    let (t, c) = table_columns(study, file, &names)?;
    (0..t.height())
        .map(|r| {
            Ok(PaperPoint {
                nose: c[0][r].clone().unwrap_or_default(),
                velocity_m_s: num(study, file, &t, r, names[1], &c[1][r])?,
                angle_deg: num(study, file, &t, r, names[2], &c[2][r])?,
            })
        })
        .collect()
}
