//! How a timer log is read and checked: the column map, the instrument, the drag model and the
//! limits of the checks, as one request type.
//!
//! [`LogSettings`] is the one reading of these options: `ricochet velocity` and `ricochet
//! summary` take it as flags (clap), a study takes it as the `[response.log]` table (serde, the
//! same names in snake case), and both turn it into [`VelocityOptions`] with
//! [`LogSettings::options`], so a study can use everything `velocity` offers and the two give the
//! same velocities for the same log. It does not read the log itself ([`super::schema`]) or run
//! the checks ([`super::process`]).

use super::checks::CheckOptions;
use super::process::{DragChoice, VelocityOptions};
use super::schema::ColumnMap;
use super::velocity::Instrument;
use super::DataError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The options of reading and checking a timer log, shared by the CLI and studies.
#[derive(Debug, Clone, PartialEq, clap::Args, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LogSettings {
    /// Column map (TOML) for logs whose headers differ from the canonical names.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Spacing (screen position) tolerance, +/- mm (rectangular: u = T / sqrt 3).
    #[arg(long, default_value_t = 1.0)]
    pub spacing_tol_mm: f64,
    /// Timer resolution, us (u = q / sqrt 6 for an interval).
    #[arg(long, default_value_t = 0.1)]
    pub timer_resolution_us: f64,
    /// Drag model for the extrapolation to the target face.
    #[arg(long, value_enum, default_value_t = DragChoice::Auto)]
    pub drag: DragChoice,
    /// Drag coefficient C_D for the drag model.
    #[arg(long)]
    pub cd: Option<f64>,
    /// Air density, kg/m^3.
    #[arg(long, default_value_t = 1.225)]
    pub air_density_kg_m3: f64,
    /// Relative standard uncertainty of C_D.
    #[arg(long, default_value_t = 0.1)]
    pub cd_rel_u: f64,
    /// Lowest plausible velocity, m/s.
    #[arg(long, default_value_t = 100.0)]
    pub v_min_m_s: f64,
    /// Highest plausible velocity, m/s.
    #[arg(long, default_value_t = 3000.0)]
    pub v_max_m_s: f64,
    /// Largest deviation of a mass from its lot (nose, material) median, percent.
    #[arg(long, default_value_t = 2.0)]
    pub mass_tol_pct: f64,
    /// Smallest lot on which the mass check runs.
    #[arg(long, default_value_t = 3)]
    pub min_lot_size: usize,
}

impl Default for LogSettings {
    fn default() -> Self {
        let checks = CheckOptions::default();
        let instrument = Instrument::default();
        Self {
            map: None,
            spacing_tol_mm: instrument.spacing_tol_m * 1e3,
            timer_resolution_us: instrument.timer_resolution_us,
            drag: DragChoice::Auto,
            cd: None,
            air_density_kg_m3: 1.225,
            cd_rel_u: 0.1,
            v_min_m_s: checks.v_min_m_s,
            v_max_m_s: checks.v_max_m_s,
            mass_tol_pct: checks.mass_tol_pct,
            min_lot_size: checks.min_lot_size,
        }
    }
}

/// A setting outside what it can take: the setting's name (as a flag or a key) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value}: {expected}")]
pub struct SettingError {
    /// The setting, by its snake-case name (`v_min_m_s`).
    pub name: &'static str,
    /// The value given, as text.
    pub value: String,
    /// What it must be.
    pub expected: String,
}

fn positive(name: &'static str, v: f64) -> Result<f64, SettingError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SettingError {
            name,
            value: v.to_string(),
            expected: "expected a positive number".into(),
        })
    }
}

impl LogSettings {
    /// Checks every setting and builds the pipeline's options (no design levels: a caller with
    /// a design sets `levels`).
    pub fn options(&self) -> Result<VelocityOptions, SettingError> {
        if !(self.v_min_m_s.is_finite()
            && self.v_max_m_s.is_finite()
            && self.v_min_m_s < self.v_max_m_s)
        {
            return Err(SettingError {
                name: "v_min_m_s",
                value: self.v_min_m_s.to_string(),
                expected: format!("must be below v_max_m_s = {}", self.v_max_m_s),
            });
        }
        if let Some(cd) = self.cd {
            positive("cd", cd)?;
        }
        if self.drag == DragChoice::Cd && self.cd.is_none() {
            return Err(SettingError {
                name: "drag",
                value: "cd".into(),
                expected: "needs a drag coefficient (cd)".into(),
            });
        }
        if !(self.cd_rel_u.is_finite() && self.cd_rel_u >= 0.0) {
            return Err(SettingError {
                name: "cd_rel_u",
                value: self.cd_rel_u.to_string(),
                expected: "expected a number >= 0".into(),
            });
        }
        Ok(VelocityOptions {
            instrument: Instrument {
                spacing_tol_m: positive("spacing_tol_mm", self.spacing_tol_mm)? * 1e-3,
                timer_resolution_us: positive("timer_resolution_us", self.timer_resolution_us)?,
            },
            drag: self.drag,
            drag_coefficient: self.cd,
            air_density_kg_m3: Some(positive("air_density_kg_m3", self.air_density_kg_m3)?),
            drag_rel_u: Some(self.cd_rel_u),
            checks: CheckOptions {
                v_min_m_s: self.v_min_m_s,
                v_max_m_s: self.v_max_m_s,
                mass_tol_pct: positive("mass_tol_pct", self.mass_tol_pct)?,
                min_lot_size: self.min_lot_size.max(2),
            },
            levels: None,
        })
    }

    /// The column map: the file named by `map` (relative to `base`), or the canonical names.
    pub fn column_map(&self, base: &Path) -> Result<ColumnMap, DataError> {
        match &self.map {
            Some(p) => ColumnMap::load(&base.join(p)),
            None => Ok(ColumnMap::default()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_pipelines_defaults() {
        let o = LogSettings::default().options().unwrap();
        let d = VelocityOptions::default();
        assert_eq!(o.instrument, d.instrument);
        assert_eq!(o.checks, d.checks);
        assert_eq!(o.drag, d.drag);
        // VelocityOptions leaves these to the pipeline's own defaults (1.225 kg/m^3, 0.1).
        assert_eq!(o.air_density_kg_m3, Some(1.225));
        assert_eq!(o.drag_rel_u, Some(0.1));
    }

    #[test]
    fn the_cli_defaults_equal_the_study_defaults() {
        use clap::Parser;
        #[derive(Parser)]
        struct Cli {
            #[command(flatten)]
            settings: LogSettings,
        }
        let from_flags = Cli::parse_from(["x"]).settings;
        let from_toml: LogSettings = toml::from_str("").unwrap();
        assert_eq!(from_flags, LogSettings::default());
        assert_eq!(from_toml, LogSettings::default());
    }

    #[test]
    fn bad_settings_name_the_setting() {
        let s = LogSettings {
            v_min_m_s: 500.0,
            v_max_m_s: 400.0,
            ..LogSettings::default()
        };
        assert_eq!(s.options().unwrap_err().name, "v_min_m_s");
        let s = LogSettings {
            drag: DragChoice::Cd,
            ..LogSettings::default()
        };
        assert_eq!(s.options().unwrap_err().name, "drag");
        let s = LogSettings {
            mass_tol_pct: -1.0,
            ..LogSettings::default()
        };
        assert_eq!(s.options().unwrap_err().name, "mass_tol_pct");
        let e: Result<LogSettings, _> = toml::from_str("v_minimum = 3");
        assert!(e.is_err());
    }
}
