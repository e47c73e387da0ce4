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
        let velocities = curve_velocities(&c.velocities_m_s);
        let jobs: Vec<(usize, f64)> = (0..c.noses.len())
            .flat_map(|i| velocities.iter().map(move |&v| (i, v)))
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
                marked_m_s: c.velocities_m_s.clone(),
            })
            .collect();
        let mut missing: Vec<Vec<f64>> = vec![Vec::new(); c.noses.len()];
        for (&(i, v), r) in jobs.iter().zip(res) {
            match r? {
                Some(a) => curves[i].points.push((v, a)),
                None => missing[i].push(v),
            }
        }
        for (nose, vs) in c
            .noses
            .iter()
            .zip(&missing)
            .filter(|(_, vs)| !vs.is_empty())
        {
            let list: Vec<String> = vs.iter().map(|v| crate::report::fmt_num(*v)).collect();
            rep.warnings.push(format!(
                "model: {nose} at {} m/s ricochets at no scanned obliquity; left out of the curve",
                list.join(", ")
            ));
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

/// Points per curve between the slowest and fastest velocity asked for, so that the drawn line
/// follows the model instead of joining the study's few velocities by straight segments.
const CURVE_SAMPLES: usize = 21;

/// The velocities a critical-angle curve is computed at: the ones asked for, and an even grid of
/// [`CURVE_SAMPLES`] over their span, sorted, without repeats.
fn curve_velocities(asked_m_s: &[f64]) -> Vec<f64> {
    let lo = asked_m_s.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = asked_m_s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut all: Vec<f64> = asked_m_s.to_vec();
    if lo < hi {
        let step = (hi - lo) / (CURVE_SAMPLES - 1) as f64;
        all.extend((1..CURVE_SAMPLES - 1).map(|k| lo + step * k as f64));
    }
    all.sort_by(f64::total_cmp);
    all.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs().max(1.0));
    all
}

#[cfg(test)]
mod curve_tests {
    use super::curve_velocities;

    #[test]
    fn curve_velocities_keep_the_asked_ones_and_fill_the_span() {
        let v = curve_velocities(&[1000.0, 800.0, 850.0, 900.0, 950.0]);
        // 21 even points over 800-1000 are every 10 m/s, which hold the five asked for.
        assert_eq!(v.len(), 21);
        assert_eq!(v[0], 800.0);
        assert_eq!(v[20], 1000.0);
        assert!(v.windows(2).all(|w| (w[1] - w[0] - 10.0).abs() < 1e-9));
        assert_eq!(curve_velocities(&[900.0]), vec![900.0]);
        // An asked velocity off the grid is kept: 19 interior grid points, 800, 803 and 1000.
        assert_eq!(curve_velocities(&[800.0, 1000.0, 803.0]).len(), 22);
    }
}
