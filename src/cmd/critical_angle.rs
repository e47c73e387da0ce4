//! `ricochet critical-angle`: the critical ricochet obliquity, from the model or from data.
//!
//! ```text
//! ricochet critical-angle --nose ogive --material 35CrMnSi --velocity-m-s 900 [model flags]
//!     [--format table|json|csv|markdown]
//! ricochet critical-angle --data SHOTS.csv --by nose,material [--link logit|probit|cloglog]
//!     [--covariate velocity_m_s --at velocity_m_s=900]
//! ```
//! With `--data` the binary outcomes of measured shots are fitted instead (the data engine).
//! `prediction` is the calibrated discrepancy's predictive mean, sd and interval of a measured
//! critical angle (`{mean_deg, sd_deg, low_deg, high_deg, level}`; null when the parameter set
//! has no `[discrepancy]` fit); `critical_obliquity_deg` is the physics model's alone.

use super::simulate::{build, echo, model_err, print_record, ModelArgs};
use super::{CliError, CmdResult, Format};
use crate::data::binary::Link;
use crate::model;
use clap::Args;
use serde_json::json;
use std::path::PathBuf;

/// `critical-angle` arguments.
#[derive(Debug, Clone, Args)]
pub struct CriticalAngleArgs {
    /// Projectile, target and parameters (model source).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Impact velocity, m/s (model source).
    #[arg(long, allow_hyphen_values = true)]
    pub velocity_m_s: Option<f64>,
    /// Measured shots (CSV): fit the critical angle from binary outcomes instead of the model.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Group the data by these columns (comma-separated), e.g. nose,material.
    #[arg(long, value_delimiter = ',')]
    pub by: Vec<String>,
    /// Covariate columns of the binary-outcome fit (e.g. velocity_m_s), comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub covariate: Vec<String>,
    /// Covariate values to give the critical angle at, e.g. velocity_m_s=900 (repeatable;
    /// several comma-separated values give several points). Its 95 % interval is the profile
    /// (likelihood-ratio, Fieller-type) interval, of the penalised likelihood under Firth
    /// (`ci_method` in the JSON).
    #[arg(long)]
    pub at: Vec<String>,
    /// Link function of the binary-outcome fit.
    #[arg(long, value_enum, default_value_t = Link::Logit)]
    pub link: Link,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Runs `critical-angle`.
pub fn run(args: CriticalAngleArgs) -> CmdResult {
    if let Some(path) = &args.data {
        return super::critical_angle_data::run(
            path,
            &args.by,
            &args.covariate,
            &args.at,
            args.link,
            args.format,
        );
    }
    let v = args.velocity_m_s.ok_or_else(|| {
        CliError::input("--velocity-m-s is required (or --data for measured shots)")
    })?;
    let (p, t, prm) = build(&args.model)?;
    let c = model::critical_angle(&p, &t, &prm, v).map_err(model_err)?;
    // The calibrated discrepancy's predictive distribution (null without a fit in the set).
    let prediction =
        model::validate::prediction(&prm, &p, v, c.critical_obliquity_deg).map_err(model_err)?;
    let mut rows = vec![
        ("critical_obliquity_deg", json!(c.critical_obliquity_deg)),
        ("prediction", json!(prediction)),
        ("bracket_deg", json!(c.bracket_deg)),
        ("velocity_m_s", json!(v)),
        ("monotone", json!(c.monotone)),
        // What "monotone" was checked at: a narrower band can pass between scanned angles.
        ("scan_step_deg", json!(prm.scan_step_deg)),
        ("all_ricochet_above_deg", json!(c.all_ricochet_above_deg)),
        ("second_bracket_deg", json!(c.second_bracket_deg)),
        ("scan_transitions_deg", json!(c.scan_transitions_deg)),
        ("status", json!(c.status)),
        ("shots", json!(c.shots)),
    ];
    rows.extend(echo(&p, &t, &prm));
    let mut warnings = Vec::new();
    if let Some(angle) = c.critical_obliquity_deg {
        let prep = model::Prepared::new(&p, &t, &prm).map_err(model_err)?;
        let shot = prep
            .shot(v, angle.min(89.9), model::Mode::Decide, None)
            .map_err(model_err)?;
        warnings = shot.warnings;
    }
    if !c.monotone {
        warnings.push(format!(
            "the outcome is not monotone in obliquity (transitions near {:?} deg)",
            c.scan_transitions_deg
        ));
    }
    rows.push(("warnings", json!(warnings)));
    print_record(&rows, args.format)
}
