//! The critical-angle map: every nose x material x velocity, in parallel with rayon, with a
//! progress callback (the CLI puts an indicatif bar on it), each cell with the calibrated
//! discrepancy's prediction when the set has one. Owns no printing.

use super::critical::{search, CriticalAngle};
use super::discrepancy::Prediction;
use super::geometry::{Nose, Projectile, ProjectileSpec};
use super::material::Material;
use super::params::ModelParams;
use super::target::Target;
use super::trajectory::Prepared;
use super::ModelError;
use rayon::prelude::*;
use serde::Serialize;

/// One cell of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapCell {
    /// Nose name.
    pub nose: String,
    /// Material name.
    pub material: String,
    /// Critical angle result.
    pub critical: CriticalAngle,
    /// Predictive distribution of a measured critical angle (None without a discrepancy fit in
    /// the set, or without a physics angle).
    pub prediction: Option<Prediction>,
}

/// The paper's four noses with the default shape parameters.
pub fn paper_noses() -> Vec<Nose> {
    ["flat", "hemispherical", "ogive", "conical"]
        .iter()
        .map(|n| Nose::from_name(n).expect("built-in nose names parse"))
        .collect()
}

/// Evenly spaced velocities from `lo` to `hi` inclusive, `n` of them.
pub fn velocities(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// Computes the map of critical angles; `progress` is called once per finished cell.
pub fn critical_map(
    noses: &[Nose],
    materials: &[Material],
    velocities_m_s: &[f64],
    diameter_m: f64,
    target: &Target,
    params: &ModelParams,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<MapCell>, ModelError> {
    let mut preps = Vec::new();
    for nose in noses {
        for mat in materials {
            let spec = ProjectileSpec {
                material: *mat,
                diameter_m,
                ..ProjectileSpec::paper(*nose)
            };
            let p = Projectile::new(&spec)?;
            preps.push(Prepared::new(&p, target, params)?);
        }
    }
    // The discrepancy's posterior once for the whole map.
    let fit = match &params.discrepancy {
        Some(d) => Some(d.fit(&d.data)?),
        None => None,
    };
    let jobs: Vec<(usize, f64)> = (0..preps.len())
        .flat_map(|i| velocities_m_s.iter().map(move |&v| (i, v)))
        .collect();
    jobs.par_iter()
        .map(|&(i, v)| {
            let prep = &preps[i];
            let c = search(prep, v);
            progress();
            c.map(|critical| {
                let nose = prep.projectile.nose.name();
                let prediction = match (&fit, critical.critical_obliquity_deg) {
                    (Some(f), Some(a)) => {
                        Some(f.predict(nose, prep.projectile.material.name, v, a))
                    }
                    _ => None,
                };
                MapCell {
                    nose: nose.to_string(),
                    material: prep.projectile.material.name.to_string(),
                    critical,
                    prediction,
                }
            })
        })
        .collect()
}
