//! The check of published figures against the data (the "paper check"): printed level sums
//! audited by the stats engine at their printed precision, a published polynomial beside the
//! refit of the data it claims to fit, and two published series compared at equal x; and the
//! limits on a study's own numbers ([`check_limits`]), checked before any work.

use super::analysis::{factor_columns, flatten, goal};
use super::resolve::Plan;
use super::responses::Observations;
use super::spec::{CheckSpec, SeriesSpec};
use super::{Study, StudyError};
use crate::data::join::level_key;
use crate::report::{self, fmt_num, LevelSumCheck, PaperCheck, PolynomialCheck, SeriesComparison};
use crate::stats::{audit, range, regress};

/// Most x values a study's regression predicts at (`analysis.regression.predict`).
pub const MAX_PREDICT_POINTS: usize = 1000;
/// Most trajectories (`outputs.trajectories.obliquity_deg`) or curve velocities
/// (`outputs.critical_curves.velocities_m_s`) a study draws: each is a model run or search.
pub const MAX_FIGURE_RUNS: usize = 200;

/// Checks the study's numbers against their limits before any stage runs, each error naming
/// the study file, line and key: `predict = [nan]` and `obliquity_deg = []` failed inside the
/// statistics and plotting stages (exit 1) before.
pub(crate) fn check_limits(study: &Study) -> Result<(), StudyError> {
    let spec = &study.spec;
    let a = &spec.analysis;
    if !(a.level.is_finite() && a.level > 0.0 && a.level < 1.0) {
        let msg = format!("{:?}: expected a confidence level between 0 and 1", a.level);
        return Err(study.invalid("analysis.level", "level", msg));
    }
    if let Some(g) = &a.regression {
        let key = "analysis.regression";
        if !(1..=regress::MAX_POLYNOMIAL_DEGREE).contains(&g.degree) {
            let msg = format!(
                "degree {}: expected 1 to {}",
                g.degree,
                regress::MAX_POLYNOMIAL_DEGREE
            );
            return Err(study.invalid(&format!("{key}.degree"), "degree", msg));
        }
        finite_list(
            study,
            &format!("{key}.predict"),
            "predict",
            &g.predict,
            0,
            MAX_PREDICT_POINTS,
        )?;
    }
    let domain = |key: &str, needle: &str, v: f64, obl: f64| {
        crate::model::validity::check_shot_domain(v, obl)
            .map_err(|e| study.invalid(key, &format!("{needle} ="), e.to_string()))
    };
    if let Some(v) = spec.model.velocity_m_s {
        domain("model.velocity_m_s", "velocity_m_s", v, 0.0)?;
    }
    if let Some(d) = spec
        .model
        .diameter_mm
        .filter(|d| !(d.is_finite() && *d > 0.0 && *d <= 1000.0))
    {
        let msg = format!("{d:?} mm: expected a finite diameter above 0 and at most 1000 mm");
        return Err(study.invalid("model.diameter_mm", "diameter_mm", msg));
    }
    if let Some(t) = &spec.outputs.trajectories {
        let key = "outputs.trajectories.obliquity_deg";
        finite_list(
            study,
            key,
            "obliquity_deg",
            &t.obliquity_deg,
            1,
            MAX_FIGURE_RUNS,
        )?;
        domain(
            "outputs.trajectories.velocity_m_s",
            "velocity_m_s",
            t.velocity_m_s,
            0.0,
        )?;
        for &o in &t.obliquity_deg {
            domain(key, "obliquity_deg", t.velocity_m_s, o)?;
        }
    }
    if let Some(c) = &spec.outputs.critical_curves {
        let key = "outputs.critical_curves.velocities_m_s";
        finite_list(
            study,
            key,
            "velocities_m_s",
            &c.velocities_m_s,
            1,
            MAX_FIGURE_RUNS,
        )?;
        for &v in &c.velocities_m_s {
            domain(key, "velocities_m_s", v, 0.0)?;
        }
    }
    if let Some(p) = spec.check.as_ref().and_then(|c| c.polynomial.as_ref()) {
        let n = regress::MAX_POLYNOMIAL_DEGREE + 1;
        finite_list(
            study,
            "check.polynomial.published",
            "published",
            &p.published,
            1,
            n,
        )?;
    }
    Ok(())
}

/// A list of numbers: `min..=max` of them, each finite and of magnitude at most 1e100.
fn finite_list(
    study: &Study,
    key: &str,
    needle: &str,
    xs: &[f64],
    min: usize,
    max: usize,
) -> Result<(), StudyError> {
    let needle = format!("{needle} =");
    if xs.len() < min || xs.len() > max {
        let msg = format!("{} values: expected {min} to {max}", xs.len());
        return Err(study.invalid(key, &needle, msg));
    }
    let limit = crate::stats::factorial::MAX_MAGNITUDE;
    if let Some(x) = xs.iter().find(|x| !(x.is_finite() && x.abs() <= limit)) {
        let msg = format!("{x:?}: expected a finite number of magnitude at most {limit:e}");
        return Err(study.invalid(key, &needle, msg));
    }
    Ok(())
}

/// Reads (x, y) pairs of a series from its data file, filtered, sorted by x.
pub(crate) fn read_series(study: &Study, s: &SeriesSpec) -> Result<Vec<(f64, f64)>, StudyError> {
    let path = study.data_path(&s.data);
    let t = study.read_data("data", &s.data)?;
    for c in [&s.x, &s.y].into_iter().chain(s.filter.keys()) {
        if !t.has_column(c) {
            return Err(StudyError::Data(format!(
                "{}: no column '{c}' (named in {}); the file has: {}",
                path.display(),
                study.origin.display(),
                t.column_names().join(", ")
            )));
        }
    }
    let xs = t.numbers(&s.x).map_err(StudyError::from)?;
    let ys = t.numbers(&s.y).map_err(StudyError::from)?;
    let mut filters = Vec::new();
    for (c, v) in &s.filter {
        filters.push((t.text(c).map_err(StudyError::from)?, level_key(v)));
    }
    let mut out = Vec::new();
    for row in 0..t.height() {
        if filters
            .iter()
            .any(|(col, want)| col[row].as_deref().map(level_key).as_ref() != Some(want))
        {
            continue;
        }
        match (xs[row], ys[row]) {
            (Some(x), Some(y)) if x.is_finite() && y.is_finite() => out.push((x, y)),
            _ => {
                return Err(StudyError::Data(format!(
                    "{}: line {}: '{}' or '{}' is empty or not a number",
                    path.display(),
                    t.line(row),
                    s.x,
                    s.y
                )))
            }
        }
    }
    if out.is_empty() {
        return Err(StudyError::Data(format!(
            "{}: no rows match the filter {:?}",
            path.display(),
            s.filter
        )));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
}

/// Linear interpolation in sorted points; None outside their x range.
fn interpolate(pts: &[(f64, f64)], x: f64) -> Option<f64> {
    let w = pts.windows(2).find(|w| w[0].0 <= x && x <= w[1].0)?;
    let (a, b) = (w[0], w[1]);
    Some(if b.0 == a.0 {
        a.1
    } else {
        a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
    })
}

/// Runs the checks; returns the check section and the warnings it raises.
pub fn check(
    study: &Study,
    plan: &Plan,
    obs: &Observations,
    c: &CheckSpec,
) -> Result<(PaperCheck, Vec<String>), StudyError> {
    let mut warnings = Vec::new();
    let mut pc = PaperCheck {
        source: c.source.clone(),
        ..Default::default()
    };
    if !c.level_sums.is_empty() {
        let (y, labels) = flatten(plan, obs);
        let cols = factor_columns(plan, &labels)?;
        let ra = range::analyse(&cols, &y, range::RangeOptions { goal: goal(study)? })
            .map_err(StudyError::from)?;
        let mut published = Vec::new();
        for ls in &c.level_sums {
            let f = plan.factor_index(&ls.factor).ok_or_else(|| {
                study.invalid(
                    "check.level_sums.factor",
                    &format!("\"{}\"", ls.factor),
                    format!("unknown factor '{}'", ls.factor),
                )
            })?;
            if ls.published.len() != plan.factors[f].levels.len() {
                return Err(study.invalid(
                    "check.level_sums.published",
                    &format!("\"{}\"", ls.factor),
                    format!(
                        "{} published sums for the {} levels of '{}'",
                        ls.published.len(),
                        plan.factors[f].levels.len(),
                        ls.factor
                    ),
                ));
            }
            for (i, v) in ls.published.iter().enumerate() {
                published.push(audit::Published {
                    factor: ls.factor.clone(),
                    level: Some((i + 1).to_string()),
                    statistic: audit::Statistic::Sum,
                    text: v.label(),
                    source: format!("{} level {}", ls.factor, i + 1),
                });
            }
        }
        let findings = audit::audit(&ra, &published).map_err(StudyError::from)?;
        for (fd, p) in findings.iter().zip(&published) {
            let level = fd
                .level
                .clone()
                .unwrap_or_else(|| p.level.clone().unwrap_or_default());
            if !fd.follows {
                warnings.push(format!(
                    "{}: the published sum for {} = {level} is {}; the data give {}",
                    c.source,
                    fd.factor,
                    fd.published,
                    fmt_num(fd.computed),
                ));
            }
            pc.level_sums.push(LevelSumCheck {
                factor: fd.factor.clone(),
                level,
                published: fd.published.trim().parse().unwrap_or(f64::NAN),
                computed: fd.computed,
                matches: fd.follows,
            });
        }
    }
    if let Some(p) = &c.polynomial {
        let pts = read_series(study, &p.series)?;
        if p.published.len() < 2 {
            return Err(study.invalid(
                "check.polynomial.published",
                "published",
                "give at least two coefficients, constant first",
            ));
        }
        let (x, y): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
        let fit =
            regress::polynomial(&x, &y, p.published.len() - 1, true).map_err(StudyError::from)?;
        let refit: Vec<f64> = fit.coefficients.iter().map(|c| c.estimate).collect();
        let rows: Vec<[f64; 4]> = pts
            .iter()
            .map(|&(xi, yi)| [xi, yi, horner(&p.published, xi), horner(&refit, xi)])
            .collect();
        if let Some(worst) = rows
            .iter()
            .max_by(|a, b| (a[2] - a[1]).abs().total_cmp(&(b[2] - b[1]).abs()))
        {
            warnings.push(format!(
                "{}: the published polynomial {} gives {} at x = {} where the data it claims to fit ({}) hold {}; the refit is {} (R^2 = {})",
                c.source, report::poly_text(&p.published), fmt_num(worst[2]), fmt_num(worst[0]), p.series.label, fmt_num(worst[1]), report::poly_text(&refit), fmt_num(fit.r_squared)
            ));
        }
        pc.polynomial = Some(PolynomialCheck {
            data: p.series.label.clone(),
            published: p.published.clone(),
            refit,
            rows,
        });
    }
    for cmp in &c.compare {
        let a = read_series(study, &cmp.a)?;
        let b = read_series(study, &cmp.b)?;
        let rows: Vec<[f64; 5]> = b
            .iter()
            .filter_map(|&(xb, yb)| interpolate(&a, xb).map(|ya| [xb, ya, xb, yb, yb - ya]))
            .collect();
        if rows.is_empty() {
            return Err(StudyError::Data(format!(
                "{}: no x of '{}' lies within the x range of '{}'",
                cmp.title, cmp.b.label, cmp.a.label
            )));
        }
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| {
                (l.min(r[4]), h.max(r[4]))
            });
        warnings.push(format!(
            "{}: {} minus {} is {} to {} at equal x",
            cmp.title,
            cmp.b.label,
            cmp.a.label,
            fmt_num(lo),
            fmt_num(hi)
        ));
        pc.comparisons.push(SeriesComparison {
            title: format!(
                "{} ({} interpolated linearly to the x of {})",
                cmp.title, cmp.a.label, cmp.b.label
            ),
            a: cmp.a.label.clone(),
            b: cmp.b.label.clone(),
            rows,
        });
    }
    Ok((pc, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_horner() {
        let pts = [(652.0, 40.0), (743.0, 45.0), (858.0, 50.0)];
        // 805 lies 62/115 of the way from 743 to 858: 45 + 5 * 62/115.
        assert!((interpolate(&pts, 805.0).unwrap() - (45.0 + 5.0 * 62.0 / 115.0)).abs() < 1e-12);
        assert_eq!(interpolate(&pts, 900.0), None);
        // The paper's eq. (54) at v = 652: 65.3 - 65.2 + 0.02 * 652^2 = 8502.18 (its "8000 degrees").
        assert!((horner(&[65.3, -0.1, 0.02], 652.0) - 8502.18).abs() < 1e-9);
    }
}
