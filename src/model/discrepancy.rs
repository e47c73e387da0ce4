//! Calibrated model discrepancy and predictive intervals (the framework of Kennedy & O'Hagan
//! 2001, "Bayesian calibration of computer models", JRSS B 63:425, with the physics parameters
//! held fixed at their calibrated values):
//!
//! ```text
//! theta_measured = theta_model(nose, v) + delta(nose, v) + eps
//! delta(nose, v) = mu + b (v - v_ref) / (100 m/s) + u_nose
//! ```
//! plus, for a projectile material without data, an offset m ~ N(0, s_m^2) independent of
//! everything fitted; with priors mu ~ N(0, s_mu^2) (the mean offset: the physics was fitted to the same kind of
//! data, so no sign is preferred), b ~ N(0, s_b^2) (deg per 100 m/s), u_nose ~ N(0, tau^2)
//! independently per nose (a nose without data keeps its prior), eps ~ N(0, sigma^2) the
//! measurement scatter of a critical angle, and a log-normal prior on sigma.
//!
//! Given sigma the model is linear and Gaussian: the posterior of (mu, b, u) is found by QR of
//! the prior-augmented least-squares system (nalgebra), and the marginal likelihood of the
//! residuals r = theta_measured - theta_model is N(0, X V0 X' + sigma^2 I) (Cholesky). sigma is
//! integrated out on a grid of 161 points uniform in ln sigma over +-4 prior sds. A prediction of
//! a new measurement is the mixture over that grid of N(theta_model + x'theta_n, x' V_n x +
//! sigma^2): its mean, sd and equal-tailed interval (mixture quantiles by bisection).
//!
//! The fit is stored in the parameter set (`[discrepancy]`, its priors and the rows it was
//! fitted on) and recomputed on load: it takes microseconds.

use super::ModelError;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use statrs::function::erf::erfc;

/// A residual of a calibration, saved with the parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// Nose name.
    pub nose: String,
    /// Projectile material (canonical name; files without it: 35CrMnSiA, the paper's).
    #[serde(default = "paper_material")]
    pub material: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Measured critical obliquity, deg.
    pub measured_deg: f64,
    /// Model critical obliquity, deg.
    pub model_deg: f64,
}

/// The material of a residual row that does not name one: the paper's steel.
fn paper_material() -> String {
    super::material::STEEL_35CRMNSI.name.to_string()
}

/// Points of the ln sigma grid.
const SIGMA_GRID: usize = 161;
/// Half-width of the grid, in prior sds of ln sigma.
const SIGMA_GRID_HALF_WIDTH: f64 = 4.0;

/// The discrepancy settings and data saved in a parameter set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Discrepancy {
    /// One line on the method (informative).
    pub method: String,
    /// Probability content of the predictive interval (0.95).
    pub level: f64,
    /// Velocity at which the slope term is zero, m/s.
    pub reference_velocity_m_s: f64,
    /// Prior sd of the mean offset mu, deg.
    pub prior_offset_sd_deg: f64,
    /// Prior sd of the velocity slope b, deg per 100 m/s.
    pub prior_slope_sd_deg_per_100_m_s: f64,
    /// Prior sd tau of each nose's own offset, deg.
    pub prior_nose_sd_deg: f64,
    /// Prior sd of the offset of a projectile material without data, deg.
    pub prior_material_sd_deg: f64,
    /// Prior median of the measurement scatter sigma, deg.
    pub prior_scatter_median_deg: f64,
    /// Prior sd of ln sigma.
    pub prior_scatter_log_sd: f64,
    /// The rows the discrepancy is fitted on: measured and physics angles.
    pub data: Vec<Residual>,
}

impl Default for Discrepancy {
    fn default() -> Self {
        Discrepancy {
            method: "Kennedy & O'Hagan (2001) discrepancy: per-nose offset + velocity slope, \
                     Gaussian priors, sigma integrated on a grid"
                .into(),
            level: 0.95,
            reference_velocity_m_s: 900.0,
            prior_offset_sd_deg: 5.0,
            prior_slope_sd_deg_per_100_m_s: 5.0,
            prior_nose_sd_deg: 3.0,
            prior_material_sd_deg: 5.0,
            prior_scatter_median_deg: 2.0,
            prior_scatter_log_sd: std::f64::consts::LN_2,
            data: Vec::new(),
        }
    }
}

/// A predictive distribution of a measured critical angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Prediction {
    /// Predictive mean, deg.
    pub mean_deg: f64,
    /// Predictive sd, deg.
    pub sd_deg: f64,
    /// Lower end of the equal-tailed interval, deg.
    pub low_deg: f64,
    /// Upper end, deg.
    pub high_deg: f64,
    /// Probability content of the interval.
    pub level: f64,
}

/// The posterior of the discrepancy, one Gaussian per grid value of sigma.
#[derive(Debug, Clone)]
pub struct Fit {
    noses: Vec<String>,
    materials: Vec<String>,
    prior_material_var: f64,
    reference_velocity_m_s: f64,
    prior_nose_var: f64,
    level: f64,
    /// (weight, sigma, posterior mean, posterior covariance).
    components: Vec<(f64, f64, DVector<f64>, DMatrix<f64>)>,
}

impl Discrepancy {
    /// Checks the settings.
    pub fn validate(&self) -> Result<(), ModelError> {
        let pos = [
            ("prior_offset_sd_deg", self.prior_offset_sd_deg),
            (
                "prior_slope_sd_deg_per_100_m_s",
                self.prior_slope_sd_deg_per_100_m_s,
            ),
            ("prior_nose_sd_deg", self.prior_nose_sd_deg),
            ("prior_material_sd_deg", self.prior_material_sd_deg),
            ("prior_scatter_median_deg", self.prior_scatter_median_deg),
            ("prior_scatter_log_sd", self.prior_scatter_log_sd),
            ("reference_velocity_m_s", self.reference_velocity_m_s),
        ];
        for (n, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::Domain(format!(
                    "discrepancy.{n} = {v}: expected a finite value > 0"
                )));
            }
        }
        if !(self.level > 0.0 && self.level < 1.0) {
            return Err(ModelError::Domain(format!(
                "discrepancy.level = {}: expected 0 < level < 1",
                self.level
            )));
        }
        for (i, r) in self.data.iter().enumerate() {
            if ![r.velocity_m_s, r.measured_deg, r.model_deg]
                .iter()
                .all(|v| v.is_finite())
            {
                return Err(ModelError::Domain(format!(
                    "discrepancy.data row {}: velocity, measured and model angles must be finite",
                    i + 1
                )));
            }
        }
        Ok(())
    }

    /// The design row of (nose, v) over the columns mu, b, u_noses.
    fn row(noses: &[String], v_ref: f64, nose: &str, velocity_m_s: f64) -> Vec<f64> {
        let mut x = vec![1.0, (velocity_m_s - v_ref) / 100.0];
        x.extend(noses.iter().map(|n| if n == nose { 1.0 } else { 0.0 }));
        x
    }

    /// The posterior given `rows` (measured and physics angles).
    pub fn fit(&self, rows: &[Residual]) -> Result<Fit, ModelError> {
        self.validate()?;
        let mut noses: Vec<String> = rows.iter().map(|r| r.nose.clone()).collect();
        noses.sort();
        noses.dedup();
        let n = rows.len();
        let p = 2 + noses.len();
        let v_ref = self.reference_velocity_m_s;
        let mut x = DMatrix::<f64>::zeros(n, p);
        for (i, r) in rows.iter().enumerate() {
            for (j, v) in Self::row(&noses, v_ref, &r.nose, r.velocity_m_s)
                .into_iter()
                .enumerate()
            {
                x[(i, j)] = v;
            }
        }
        let resid = DVector::from_iterator(n, rows.iter().map(|r| r.measured_deg - r.model_deg));
        let mut prior_sd = vec![
            self.prior_offset_sd_deg,
            self.prior_slope_sd_deg_per_100_m_s,
        ];
        prior_sd.extend(std::iter::repeat_n(self.prior_nose_sd_deg, noses.len()));
        let v0 = DMatrix::from_diagonal(&DVector::from_iterator(p, prior_sd.iter().map(|s| s * s)));
        let xv0xt = &x * &v0 * x.transpose();
        let (ln_med, ln_sd) = (
            self.prior_scatter_median_deg.ln(),
            self.prior_scatter_log_sd,
        );
        let mut comps = Vec::with_capacity(SIGMA_GRID);
        let mut log_w = Vec::with_capacity(SIGMA_GRID);
        for k in 0..SIGMA_GRID {
            let z = -SIGMA_GRID_HALF_WIDTH
                + 2.0 * SIGMA_GRID_HALF_WIDTH * k as f64 / (SIGMA_GRID - 1) as f64;
            let sigma = (ln_med + ln_sd * z).exp();
            // Marginal likelihood of the residuals: N(0, X V0 X' + sigma^2 I).
            let cov = &xv0xt + DMatrix::<f64>::identity(n, n) * (sigma * sigma);
            let chol = cov.cholesky().ok_or_else(|| {
                ModelError::Numerical("discrepancy: marginal covariance not positive".into())
            })?;
            let alpha = chol.solve(&resid);
            let log_det: f64 = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
            let log_lik = -0.5 * (resid.dot(&alpha) + log_det);
            // Prior of ln sigma (normal) on a grid uniform in ln sigma.
            log_w.push(log_lik - 0.5 * z * z);
            // Posterior of the coefficients: least squares on [X / sigma; V0^-1/2] by QR.
            let mut a = DMatrix::<f64>::zeros(n + p, p);
            let mut b = DVector::<f64>::zeros(n + p);
            for i in 0..n {
                for j in 0..p {
                    a[(i, j)] = x[(i, j)] / sigma;
                }
                b[i] = resid[i] / sigma;
            }
            for j in 0..p {
                a[(n + j, j)] = 1.0 / prior_sd[j];
            }
            let qr = a.qr();
            let r = qr.r();
            let qtb = qr.q().transpose() * &b;
            let mean = r.solve_upper_triangular(&qtb).ok_or_else(|| {
                ModelError::Numerical("discrepancy: singular posterior system".into())
            })?;
            let r_inv = r
                .solve_upper_triangular(&DMatrix::<f64>::identity(p, p))
                .ok_or_else(|| {
                    ModelError::Numerical("discrepancy: singular posterior system".into())
                })?;
            let cov_post = &r_inv * r_inv.transpose();
            comps.push((sigma, mean, cov_post));
        }
        let max = log_w.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = log_w.iter().map(|l| (l - max).exp()).collect();
        let total: f64 = w.iter().sum();
        let mut materials: Vec<String> = rows.iter().map(|r| r.material.clone()).collect();
        materials.sort();
        materials.dedup();
        Ok(Fit {
            noses,
            materials,
            prior_material_var: self.prior_material_sd_deg * self.prior_material_sd_deg,
            reference_velocity_m_s: v_ref,
            prior_nose_var: self.prior_nose_sd_deg * self.prior_nose_sd_deg,
            level: self.level,
            components: comps
                .into_iter()
                .zip(w)
                .map(|((s, m, c), w)| (w / total, s, m, c))
                .collect(),
        })
    }

    /// The predictive distribution of a measurement at (nose, material, v) whose physics angle
    /// is `model_deg`, from the fit on the set's own rows.
    pub fn predict(
        &self,
        nose: &str,
        material: &str,
        velocity_m_s: f64,
        model_deg: f64,
    ) -> Result<Prediction, ModelError> {
        Ok(self
            .fit(&self.data)?
            .predict(nose, material, velocity_m_s, model_deg))
    }
}

/// Standard normal CDF.
fn phi(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

impl Fit {
    /// Posterior weights and sigmas of the grid (for reading the fit).
    pub fn scatter_posterior(&self) -> Vec<(f64, f64)> {
        self.components.iter().map(|c| (c.0, c.1)).collect()
    }

    /// Posterior mean of (mu, b) and of each nose offset (nose, value), deg.
    pub fn coefficient_means(&self) -> (f64, f64, Vec<(String, f64)>) {
        let p = 2 + self.noses.len();
        let mut m = vec![0.0; p];
        for (w, _, mean, _) in &self.components {
            for j in 0..p {
                m[j] += w * mean[j];
            }
        }
        let noses = self
            .noses
            .iter()
            .cloned()
            .zip(m[2..].iter().cloned())
            .collect();
        (m[0], m[1], noses)
    }

    /// The predictive distribution of a new measurement at (nose, material, v), physics angle
    /// `model_deg`.
    pub fn predict(
        &self,
        nose: &str,
        material: &str,
        velocity_m_s: f64,
        model_deg: f64,
    ) -> Prediction {
        let x = DVector::from_vec(Discrepancy::row(
            &self.noses,
            self.reference_velocity_m_s,
            nose,
            velocity_m_s,
        ));
        // A nose without data keeps its prior offset, independent of everything fitted.
        // So does a material without data (the offset of its own, prior only).
        let mut unseen = if self.noses.iter().any(|n| n == nose) {
            0.0
        } else {
            self.prior_nose_var
        };
        if !self.materials.iter().any(|m| m == material) {
            unseen += self.prior_material_var;
        }
        let parts: Vec<(f64, f64, f64)> = self
            .components
            .iter()
            .map(|(w, s, mean, cov)| {
                let mu = model_deg + x.dot(mean);
                let var = (cov * &x).dot(&x) + s * s + unseen;
                (*w, mu, var)
            })
            .collect();
        let mean: f64 = parts.iter().map(|(w, m, _)| w * m).sum();
        let second: f64 = parts.iter().map(|(w, m, v)| w * (v + m * m)).sum();
        let sd = (second - mean * mean).max(0.0).sqrt();
        let cdf = |q: f64| -> f64 {
            parts
                .iter()
                .map(|(w, m, v)| w * phi((q - m) / v.sqrt()))
                .sum()
        };
        let quantile = |prob: f64| -> f64 {
            let (mut lo, mut hi) = (mean - 50.0 * sd - 1.0, mean + 50.0 * sd + 1.0);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if cdf(mid) < prob {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let tail = 0.5 * (1.0 - self.level);
        Prediction {
            mean_deg: mean,
            sd_deg: sd,
            low_deg: quantile(tail),
            high_deg: quantile(1.0 - tail),
            level: self.level,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(nose: &str, v: f64, measured: f64, model: f64) -> Residual {
        Residual {
            nose: nose.into(),
            material: "35CrMnSiA".into(),
            velocity_m_s: v,
            measured_deg: measured,
            model_deg: model,
        }
    }

    /// With one sigma (a prior sd of ln sigma so small that the grid is one point in effect)
    /// and one observation, the posterior is the textbook conjugate normal: for y = x'theta +
    /// eps, theta ~ N(0, V0), the predictive at the same x has mean x'V0x / (x'V0x + s^2) y and
    /// variance x'V0x s^2 / (x'V0x + s^2) + s^2. Here x = (1, 0, 1) at v = v_ref: x'V0x =
    /// 5^2 + 3^2 = 34, s = 2: mean 34/38 y, variance 34 * 4 / 38 + 4.
    #[test]
    fn one_point_matches_the_conjugate_normal() {
        let d = Discrepancy {
            prior_scatter_log_sd: 1e-9,
            ..Discrepancy::default()
        };
        let fit = d.fit(&[row("flat", 900.0, 60.0, 55.0)]).unwrap();
        let p = fit.predict("flat", "35CrMnSiA", 900.0, 55.0);
        assert!(
            (p.mean_deg - (55.0 + 34.0 / 38.0 * 5.0)).abs() < 1e-6,
            "{p:?}"
        );
        let var: f64 = 34.0 * 4.0 / 38.0 + 4.0;
        assert!((p.sd_deg - var.sqrt()).abs() < 1e-6, "{p:?}");
        // A single Gaussian: the 95 % interval is mean +- 1.959964 sd.
        assert!((p.high_deg - p.mean_deg - 1.959964 * var.sqrt()).abs() < 1e-5);
        assert!((p.mean_deg - p.low_deg - 1.959964 * var.sqrt()).abs() < 1e-5);
        // An unseen nose: its own offset keeps its prior variance 9; the shared offset's
        // posterior is that of mu given y with u_flat integrated: V(mu | y) = 25 - 25^2 / 38,
        // mean 25 / 38 y.
        let q = fit.predict("ogive", "35CrMnSiA", 900.0, 55.0);
        assert!(
            (q.mean_deg - (55.0 + 25.0 / 38.0 * 5.0)).abs() < 1e-6,
            "{q:?}"
        );
        let var_q: f64 = 25.0 - 625.0 / 38.0 + 9.0 + 4.0;
        assert!((q.sd_deg - var_q.sqrt()).abs() < 1e-6, "{q:?}");
        // An unseen material adds its prior variance 25, and moves nothing.
        let w = fit.predict("ogive", "tungsten", 900.0, 55.0);
        assert!((w.mean_deg - q.mean_deg).abs() < 1e-12);
        assert!((w.sd_deg - (var_q + 25.0).sqrt()).abs() < 1e-6, "{w:?}");
    }

    /// A discrepancy that is exactly an offset and a slope is recovered from enough points.
    #[test]
    fn a_linear_discrepancy_is_learnt() {
        let mut rows = Vec::new();
        for (k, nose) in ["flat", "ogive"].iter().enumerate() {
            for i in 0..6 {
                let v = 750.0 + 60.0 * i as f64;
                let model = 60.0;
                let truth = model + 1.0 + 4.0 * (v - 900.0) / 100.0 + [0.5, -0.5][k];
                rows.push(row(nose, v, truth, model));
            }
        }
        let fit = Discrepancy::default().fit(&rows).unwrap();
        let (mu, b, _) = fit.coefficient_means();
        assert!((b - 4.0).abs() < 0.05, "slope {b}");
        assert!((mu - 1.0).abs() < 0.3, "offset {mu}");
        let p = fit.predict("flat", "35CrMnSiA", 1000.0, 60.0);
        assert!((p.mean_deg - (60.0 + 1.5 + 4.0)).abs() < 0.1, "{p:?}");
        // Noise-free data pull sigma toward the bottom of its grid: a narrow interval.
        assert!(p.sd_deg < 1.0, "{p:?}");
        assert!(p.low_deg < p.mean_deg && p.mean_deg < p.high_deg);
    }

    #[test]
    fn bad_settings_are_refused() {
        let d = Discrepancy {
            level: 1.5,
            ..Discrepancy::default()
        };
        assert!(d.validate().is_err());
        let d = Discrepancy {
            prior_nose_sd_deg: 0.0,
            ..Discrepancy::default()
        };
        assert!(d
            .validate()
            .unwrap_err()
            .to_string()
            .contains("prior_nose_sd_deg"));
    }
}
