//! Calibration: least-squares fit of chosen model parameters to measured critical angles.
//! Method: Nelder-Mead simplex (Lagarias et al. 1998 coefficients 1, 2, 1/2, 1/2) on the sum of
//! squared angle residuals, each parameter mapped to [0, 1] over its bounds and clamped there.
//! The objective is piecewise smooth (the bisection tolerance quantises each angle), which a
//! derivative-free simplex tolerates. Also reads the measured-angle CSV (the anchors format).
//! A joint calibration ([`calibrate_joint`]) adds depths of penetration at normal incidence to the
//! same objective ([`depth_targets`]: Li & Chen's closed form and Forrestal's measured shot), so
//! that one set gives both the critical angles and the depths.

use super::critical::search;
use super::discrepancy::Discrepancy;
use super::geometry::{Nose, Projectile, ProjectileSpec};
use super::material::Material;
use super::params::{ModelParams, Provenance, Residual, FITTABLE};
use super::target::{forrestal_s, Target, C40_DENSITY_KG_M3, C40_FC_PA};
use super::trajectory::{Mode, Prepared};
use super::ModelError;
use rayon::prelude::*;
use std::path::Path;

/// One measured critical angle with the shot it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Projectile spec.
    pub spec: ProjectileSpec,
    /// Target.
    pub target: Target,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Measured critical obliquity, deg.
    pub critical_deg: f64,
    /// Line in the source file (1-based, header is line 1).
    pub line: usize,
}

/// Splits one CSV line, honouring double quotes.
fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        match ch {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(ch),
        }
    }
    out.push(cur);
    out.into_iter().map(|s| s.trim().to_string()).collect()
}

/// Reads measured critical angles from CSV text. Columns (by header name): `nose`, `psi`
/// (optional CRH / cone calibres), `diameter_mm`, `mass_kg` or `mass_g`, `material` or
/// `projectile`, `target_fc_mpa` (a number or a grade such as C40), `target_density_kg_m3`, `S`,
/// `velocity_m_s`, and the angle in `measured` or `critical_obliquity_deg`. When a `quantity`
/// column exists only rows with `critical_obliquity_deg` are used.
pub fn parse_measurements(text: &str, origin: &str) -> Result<Vec<Measurement>, ModelError> {
    let err = |line: usize, msg: String| ModelError::Data {
        path: origin.to_string(),
        message: format!("line {line}: {msg}"),
    };
    // Blank lines and `#` comment lines (the datasets/ files open with their source) are
    // skipped; line numbers stay those of the file.
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let cols: Vec<String> = split_csv(header)
        .into_iter()
        .map(|c| c.to_ascii_lowercase())
        .collect();
    let idx = |names: &[&str]| names.iter().find_map(|n| cols.iter().position(|c| c == n));
    let c_nose = idx(&["nose"]).ok_or_else(|| err(1, "no 'nose' column".into()))?;
    let c_vel = idx(&["velocity_m_s"]).ok_or_else(|| err(1, "no 'velocity_m_s' column".into()))?;
    let c_meas = idx(&["measured", "critical_obliquity_deg"])
        .ok_or_else(|| err(1, "no 'measured' or 'critical_obliquity_deg' column".into()))?;
    let c_qty = idx(&["quantity"]);
    let c_psi = idx(&["psi", "crh"]);
    let c_d = idx(&["diameter_mm"]);
    let c_mkg = idx(&["mass_kg"]);
    let c_mg = idx(&["mass_g"]);
    let c_mat = idx(&["material", "projectile"]);
    let c_fc = idx(&["target_fc_mpa"]);
    let c_rho = idx(&["target_density_kg_m3"]);
    let c_s = idx(&["s", "target_s"]);
    let mut out = Vec::new();
    for (i, raw) in lines {
        let line = i + 1;
        let f = split_csv(raw);
        let get = |c: Option<usize>| {
            c.and_then(|c| f.get(c))
                .map(String::as_str)
                .filter(|s| !s.is_empty())
        };
        if let Some(q) = get(c_qty) {
            if q != "critical_obliquity_deg" {
                continue;
            }
        }
        let num = |c: Option<usize>, field: &str| -> Result<Option<f64>, ModelError> {
            match get(c) {
                None => Ok(None),
                Some(s) => s
                    .parse::<f64>()
                    .map(Some)
                    .map_err(|_| err(line, format!("field '{field}' = '{s}': expected a number"))),
            }
        };
        let nose_name =
            get(Some(c_nose)).ok_or_else(|| err(line, "field 'nose' is empty".into()))?;
        let mut nose = Nose::from_name(nose_name).map_err(|e| err(line, e.to_string()))?;
        if let Some(psi) = num(c_psi, "psi")? {
            nose = nose.with_psi(psi);
        }
        let material = match get(c_mat) {
            Some(m) => Material::from_name(m).map_err(|e| err(line, e.to_string()))?,
            None => Material::from_name("steel").map_err(|e| err(line, e.to_string()))?,
        };
        let mass_kg = match (num(c_mkg, "mass_kg")?, num(c_mg, "mass_g")?) {
            (Some(m), _) => Some(m),
            (None, Some(g)) => Some(g / 1000.0),
            _ => None,
        };
        let diameter_m = num(c_d, "diameter_mm")?
            .map(|d| d / 1000.0)
            .unwrap_or(0.010);
        let fc_pa = match get(c_fc) {
            None => C40_FC_PA,
            Some(s) => {
                let t = s.trim_start_matches(['C', 'c']);
                t.parse::<f64>().map(|v| v * 1e6).map_err(|_| {
                    err(
                        line,
                        format!("field 'target_fc_mpa' = '{s}': expected MPa or a grade like C40"),
                    )
                })?
            }
        };
        let rho = num(c_rho, "target_density_kg_m3")?.unwrap_or(C40_DENSITY_KG_M3);
        let mut target = Target::new(fc_pa, rho);
        target.s = num(c_s, "S")?.unwrap_or_else(|| forrestal_s(fc_pa));
        let velocity_m_s = num(Some(c_vel), "velocity_m_s")?
            .ok_or_else(|| err(line, "field 'velocity_m_s' is empty".into()))?;
        let critical_deg = num(Some(c_meas), "measured")?
            .ok_or_else(|| err(line, "the measured angle is empty".into()))?;
        if !(0.0..90.0).contains(&critical_deg) || !velocity_m_s.is_finite() || velocity_m_s <= 0.0
        {
            return Err(err(
                line,
                format!(
                    "angle {critical_deg} deg / velocity {velocity_m_s} m/s outside 0-90 deg / > 0"
                ),
            ));
        }
        let spec = ProjectileSpec {
            nose,
            material,
            diameter_m,
            mass_kg,
            length_m: None,
            cg_from_tip_m: None,
        };
        // The row's body and target must be inside the model's domain, said with the line.
        Projectile::new(&spec).map_err(|e| err(line, e.to_string()))?;
        target.validate().map_err(|e| err(line, e.to_string()))?;
        out.push(Measurement {
            spec,
            target,
            velocity_m_s,
            critical_deg,
            line,
        });
    }
    if out.is_empty() {
        return Err(err(1, "no critical-angle rows".into()));
    }
    Ok(out)
}

/// Reads measured critical angles from a CSV file (see [`parse_measurements`]).
pub fn load_measurements(path: &Path) -> Result<Vec<Measurement>, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Data {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    parse_measurements(&text, &path.display().to_string())
}

/// Model critical angles for the measurements with `params` and an optional friction override;
/// a row with no ricochet up to the scan limit counts as 90 deg.
pub fn model_angles(
    data: &[Measurement],
    params: &ModelParams,
    friction: Option<f64>,
) -> Result<Vec<f64>, ModelError> {
    data.par_iter()
        .map(|m| {
            let p = Projectile::new(&m.spec)?;
            let mut t = m.target.clone();
            if let Some(mu) = friction {
                t.friction = mu;
            }
            let prep = Prepared::new(&p, &t, params)?;
            Ok(search(&prep, m.velocity_m_s)?
                .critical_obliquity_deg
                .unwrap_or(90.0))
        })
        .collect()
}

/// A depth of penetration at normal incidence that a joint calibration fits with the angles.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthTarget {
    /// What the depth is (source and shot).
    pub label: String,
    /// Projectile spec.
    pub spec: ProjectileSpec,
    /// Target.
    pub target: Target,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Target depth, m.
    pub depth_m: f64,
}

/// Weight of a depth residual in a joint calibration, deg per unit relative error: a depth 10 %
/// off counts as a critical angle 3 deg off, the two tolerances issue 12 sets (depths within
/// 10 %, Table 1 within 3 deg RMS).
pub const DEPTH_WEIGHT_DEG: f64 = 30.0;

/// Li & Chen (2003, IJIE 28:93) closed-form depth of a rigid projectile at normal incidence, m:
/// X/d = (2/pi) N ln[(1 + I/N) / (1 + k pi / (4N))] + k when that exceeds the crater depth k,
/// else sqrt[(4 k I / pi) (1 + k pi / (4N)) / (1 + I/N)], with I = M V^2 / (S fc d^3),
/// N = M / (N* rho d^3) and k = 0.707 + H/d (friction neglected).
pub fn li_chen_depth_m(p: &Projectile, t: &Target, velocity_m_s: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let d = p.diameter_m;
    let i = p.mass_kg * velocity_m_s * velocity_m_s / (t.s * t.fc_pa * d.powi(3));
    let n = p.mass_kg / (p.nose.nstar_closed_form() * t.density_kg_m3 * d.powi(3));
    let k = 0.707 + p.nose.length_calibres();
    let deep = (2.0 / pi) * n * ((1.0 + i / n) / (1.0 + k * pi / (4.0 * n))).ln() + k;
    let xd = if deep > k {
        deep
    } else {
        ((4.0 * k * i / pi) * (1.0 + k * pi / (4.0 * n)) / (1.0 + i / n)).sqrt()
    };
    xd * d
}

/// Issue 12's depth targets: Li & Chen's closed form for the paper's four 10 mm, 80 g steel
/// bodies into C40 at 300, 600 and 1000 m/s, and Forrestal et al.'s (1994, IJIE 15:395) shot 14
/// as tabulated by Li & Chen 2003 Table 2 (0.906 kg, 26.9 mm, CRH 2, 277 m/s into fc 35.2 MPa,
/// 2370 kg/m^3, S 12): 173 mm measured.
pub fn depth_targets() -> Result<Vec<DepthTarget>, ModelError> {
    let mut out = Vec::new();
    for nose in ["flat", "hemispherical", "ogive", "conical"] {
        let spec = ProjectileSpec::paper(Nose::from_name(nose)?);
        let p = Projectile::new(&spec)?;
        let t = Target::c40();
        for v in [300.0, 600.0, 1000.0] {
            out.push(DepthTarget {
                label: format!("Li & Chen closed form, {nose} at {v} m/s"),
                depth_m: li_chen_depth_m(&p, &t, v),
                spec: spec.clone(),
                target: t.clone(),
                velocity_m_s: v,
            });
        }
    }
    let spec = ProjectileSpec {
        diameter_m: 0.0269,
        mass_kg: Some(0.906),
        ..ProjectileSpec::paper(Nose::Ogive { crh: 2.0 })
    };
    out.push(DepthTarget {
        label: "Forrestal et al. 1994 shot 14 (measured)".into(),
        spec,
        target: Target {
            s: 12.0,
            ..Target::new(35.2e6, 2370.0)
        },
        velocity_m_s: 277.0,
        depth_m: 0.173,
    });
    Ok(out)
}

/// Model depths at normal incidence for the targets with `params` and an optional friction.
pub fn model_depths(
    targets: &[DepthTarget],
    params: &ModelParams,
    friction: Option<f64>,
) -> Result<Vec<f64>, ModelError> {
    targets
        .par_iter()
        .map(|d| {
            let p = Projectile::new(&d.spec)?;
            let mut t = d.target.clone();
            if let Some(mu) = friction {
                t.friction = mu;
            }
            let prep = Prepared::new(&p, &t, params)?;
            Ok(prep.shot(d.velocity_m_s, 0.0, Mode::Full, None)?.depth_m)
        })
        .collect()
}

/// Result of a calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The fitted parameter set (with provenance filled in).
    pub params: ModelParams,
    /// Fitted friction, if friction was fitted.
    pub friction: Option<f64>,
    /// RMS residual, deg.
    pub rms_deg: f64,
    /// Objective evaluations.
    pub evaluations: usize,
    /// RMS residual at the starting point, deg (equal to `rms_deg` when the fit found nothing
    /// better: the fitted parameters may do nothing there).
    pub start_rms_deg: f64,
}

/// The bounds of each name to fit (from [`FITTABLE`]); an unknown name or none is refused.
pub fn fit_bounds(names: &[String]) -> Result<Vec<(f64, f64)>, ModelError> {
    let mut bounds = Vec::new();
    for n in names {
        let b = FITTABLE.iter().find(|(k, _, _)| k == n).ok_or_else(|| {
            let all: Vec<&str> = FITTABLE.iter().map(|f| f.0).collect();
            ModelError::Domain(format!(
                "cannot fit '{n}': fittable parameters are {}",
                all.join(", ")
            ))
        })?;
        bounds.push((b.1, b.2));
    }
    if names.is_empty() {
        return Err(ModelError::Domain("--fit names no parameter".into()));
    }
    Ok(bounds)
}

/// The fitted parameters mapped to the unit cube over their bounds, and back onto a set.
struct Scaling<'a> {
    start: &'a ModelParams,
    names: &'a [String],
    bounds: Vec<(f64, f64)>,
    friction0: f64,
}

impl Scaling<'_> {
    /// The starting point in unit coordinates.
    fn start_point(&self) -> Vec<f64> {
        self.names
            .iter()
            .zip(&self.bounds)
            .map(|(n, (lo, hi))| {
                let v = if n == "friction" {
                    self.start.friction.unwrap_or(self.friction0)
                } else {
                    self.start.get(n).unwrap_or(0.0)
                };
                ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
            })
            .collect()
    }

    /// The set (and friction, when fitted) at unit coordinates `u`, clamped to the bounds.
    fn apply(&self, u: &[f64]) -> (ModelParams, Option<f64>) {
        let mut p = self.start.clone();
        let mut mu = None;
        for (k, n) in self.names.iter().enumerate() {
            let (lo, hi) = self.bounds[k];
            let v = lo + (hi - lo) * u[k].clamp(0.0, 1.0);
            if n == "friction" {
                mu = Some(v);
            }
            p.set(n, v);
        }
        (p, mu)
    }
}

/// A minimum found by [`nelder_mead`].
struct Simplex {
    best: Vec<f64>,
    start_value: f64,
    evaluations: usize,
}

/// Nelder-Mead (Lagarias et al. 1998: reflection 1, expansion 2, contraction 1/2, shrink 1/2)
/// on the unit cube (points clamped into it), from `x0` with a first simplex 0.25 along each
/// axis, until the simplex is small (or flat once fairly small) or `max_evaluations` is spent
/// (the step in progress is finished).
fn nelder_mead(
    objective: impl Fn(&[f64]) -> Result<f64, ModelError>,
    x0: Vec<f64>,
    max_evaluations: usize,
) -> Result<Simplex, ModelError> {
    let evals = std::cell::Cell::new(0usize);
    let f = |x: &[f64]| {
        evals.set(evals.get() + 1);
        objective(x)
    };
    let k = x0.len();
    let mut simplex: Vec<Vec<f64>> = vec![x0.clone()];
    for j in 0..k {
        let mut x = x0.clone();
        x[j] = if x[j] + 0.25 <= 1.0 {
            x[j] + 0.25
        } else {
            x[j] - 0.25
        };
        simplex.push(x);
    }
    let mut fvals = Vec::with_capacity(k + 1);
    for x in &simplex {
        fvals.push(f(x)?);
    }
    let start_value = fvals[0];
    let clamp = |x: Vec<f64>| -> Vec<f64> { x.into_iter().map(|v| v.clamp(0.0, 1.0)).collect() };
    while evals.get() < max_evaluations {
        let mut order: Vec<usize> = (0..=k).collect();
        order.sort_by(|&a, &b| fvals[a].total_cmp(&fvals[b]));
        simplex = order.iter().map(|&i| simplex[i].clone()).collect();
        fvals = order.iter().map(|&i| fvals[i]).collect();
        let spread = simplex
            .iter()
            .skip(1)
            .flat_map(|x| x.iter().zip(&simplex[0]).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max);
        // Converged when the simplex is small, or flat once it is fairly small: a flat simplex
        // that is still wide sits on a plateau (e.g. a layer of zero depth, where its strength
        // factor does nothing), and must move on rather than stop.
        if spread < 1e-3 || ((fvals[k] - fvals[0]).abs() < 1e-3 && spread < 0.02) {
            break;
        }
        let centroid: Vec<f64> = (0..k)
            .map(|j| simplex[..k].iter().map(|x| x[j]).sum::<f64>() / k as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            clamp(
                (0..k)
                    .map(|j| centroid[j] + t * (simplex[k][j] - centroid[j]))
                    .collect(),
            )
        };
        let xr = along(-1.0);
        let fr = f(&xr)?;
        if fr < fvals[0] {
            let xe = along(-2.0);
            let fe = f(&xe)?;
            if fe < fr {
                simplex[k] = xe;
                fvals[k] = fe;
            } else {
                simplex[k] = xr;
                fvals[k] = fr;
            }
            continue;
        }
        if fr < fvals[k - 1] {
            simplex[k] = xr;
            fvals[k] = fr;
            continue;
        }
        let xc = if fr < fvals[k] {
            along(-0.5)
        } else {
            along(0.5)
        };
        let fc = f(&xc)?;
        if fc < fvals[k].min(fr) {
            simplex[k] = xc;
            fvals[k] = fc;
            continue;
        }
        for i in 1..=k {
            let x: Vec<f64> = (0..k)
                .map(|j| simplex[0][j] + 0.5 * (simplex[i][j] - simplex[0][j]))
                .collect();
            fvals[i] = f(&x)?;
            simplex[i] = x;
        }
    }
    let best = (0..=k)
        .min_by(|&a, &b| fvals[a].total_cmp(&fvals[b]))
        .unwrap_or(0);
    Ok(Simplex {
        best: simplex.swap_remove(best),
        start_value,
        evaluations: evals.get(),
    })
}

/// The residual rows of model angles against the measurements, and their RMS, deg.
pub fn residuals(data: &[Measurement], angles: &[f64]) -> (Vec<Residual>, f64) {
    let residuals: Vec<Residual> = data
        .iter()
        .zip(angles)
        .map(|(m, a)| Residual {
            nose: m.spec.nose.name().to_string(),
            material: m.spec.material.name.to_string(),
            velocity_m_s: m.velocity_m_s,
            measured_deg: m.critical_deg,
            model_deg: *a,
        })
        .collect();
    let rms = (residuals
        .iter()
        .map(|r| (r.model_deg - r.measured_deg).powi(2))
        .sum::<f64>()
        / residuals.len() as f64)
        .sqrt();
    (residuals, rms)
}

/// Fits `names` (from [`FITTABLE`]) to the data by Nelder-Mead, starting from `start`.
pub fn calibrate(
    data: &[Measurement],
    start: &ModelParams,
    names: &[String],
    max_evaluations: usize,
    command: &str,
) -> Result<Calibration, ModelError> {
    calibrate_joint(data, &[], start, names, max_evaluations, command)
}

/// [`calibrate`] with depths at normal incidence in the same objective: the sum of squared angle
/// residuals (deg) plus, for each depth, ([`DEPTH_WEIGHT_DEG`] x the relative depth error)^2.
pub fn calibrate_joint(
    data: &[Measurement],
    depths: &[DepthTarget],
    start: &ModelParams,
    names: &[String],
    max_evaluations: usize,
    command: &str,
) -> Result<Calibration, ModelError> {
    let scaling = Scaling {
        start,
        names,
        bounds: fit_bounds(names)?,
        friction0: data.first().map(|m| m.target.friction).unwrap_or(0.1),
    };
    let objective = |u: &[f64]| -> Result<f64, ModelError> {
        let (p, mu) = scaling.apply(u);
        let angles = model_angles(data, &p, mu)?;
        let z = model_depths(depths, &p, mu)?;
        let depth_sq: f64 = z
            .iter()
            .zip(depths)
            .map(|(z, d)| (DEPTH_WEIGHT_DEG * (z / d.depth_m - 1.0)).powi(2))
            .sum();
        Ok(angles
            .iter()
            .zip(data)
            .map(|(a, m)| (a - m.critical_deg).powi(2))
            .sum::<f64>()
            + depth_sq)
    };
    let fit = nelder_mead(objective, scaling.start_point(), max_evaluations)?;
    let start_rms_deg = (fit.start_value / (data.len() + depths.len()).max(1) as f64).sqrt();
    let (mut params, friction) = scaling.apply(&fit.best);
    let angles = model_angles(data, &params, friction)?;
    let (residuals, rms) = residuals(data, &angles);
    let z = model_depths(depths, &params, friction)?;
    let worst_depth = z
        .iter()
        .zip(depths)
        .map(|(z, d)| (z / d.depth_m - 1.0).abs())
        .fold(0.0, f64::max);
    let joint = if depths.is_empty() {
        String::new()
    } else {
        format!(
            " plus {} normal-incidence depths (Li & Chen's closed form, Forrestal's shot), each \
             weighted {DEPTH_WEIGHT_DEG} deg per unit relative error (worst {:.1} % off)",
            depths.len(),
            100.0 * worst_depth
        )
    };
    // The discrepancy is refitted on the new physics angles (the start set's priors kept).
    params.discrepancy = Some(Discrepancy {
        data: residuals.clone(),
        ..start.discrepancy.clone().unwrap_or_default()
    });
    params.provenance = Provenance {
        command: command.to_string(),
        method: format!(
            "Nelder-Mead (1, 2, 1/2, 1/2) on the sum of squared critical-angle residuals{joint}, \
             parameters scaled to their bounds, {} evaluations",
            fit.evaluations
        ),
        fitted: names.to_vec(),
        rms_deg: rms,
        residuals,
    };
    Ok(Calibration {
        params,
        friction,
        rms_deg: rms,
        evaluations: fit.evaluations,
        start_rms_deg,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_anchor_file_rows() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/reference/penetration/anchors.csv"
        );
        let rows = load_measurements(Path::new(path)).unwrap();
        // Table 1: six critical angles (the normal-depth row is skipped by its quantity).
        assert_eq!(rows.len(), 6);
        assert_eq!(rows[0].critical_deg, 51.0);
        assert_eq!(rows[0].spec.nose, Nose::Flat);
        assert_eq!(rows[5].velocity_m_s, 1020.0);
        assert_eq!(rows[0].target.fc_pa, 40e6);
    }

    #[test]
    fn rows_outside_the_domain_name_their_line() {
        let head = "nose,material,velocity_m_s,measured,diameter_mm\n";
        for (row, want) in [
            ("ogive,steel,900,60,-10\n", "diameter"),
            ("ogive,steel,inf,60,10\n", "velocity"),
            ("ogive,steel,1e400,60,10\n", "velocity"),
        ] {
            let text = format!("{head}ogive,steel,900,60,10\n{row}");
            let e = parse_measurements(&text, "c.csv").unwrap_err().to_string();
            assert!(
                e.contains("c.csv: line 3:") && e.contains(want),
                "{row}: {e}"
            );
        }
    }

    #[test]
    fn bad_fields_name_the_line() {
        let e =
            parse_measurements("nose,velocity_m_s,measured\nogive,fast,60\n", "x.csv").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        assert!(e.to_string().contains("velocity_m_s"), "{e}");
    }
}
