//! `ricochet simulate`: one shot through the penetration model.
//!
//! ```text
//! ricochet simulate --nose ogive --material 35CrMnSi --velocity-m-s 900 --obliquity-deg 60 \
//!     [--diameter-mm 10 --mass-g 80 --length-mm L --crh 3 --cone-length-calibres 1.5] \
//!     [--target-fc-mpa 40 --target-density-kg-m3 2400 --target-s S --target-thickness-mm T] \
//!     [--friction 0.1 --free-surface none|ramp|spall|reflection|cover --yaw-deg 0 --params params.toml] \
//!     [--trajectory FILE.csv] [--format table|json|csv|markdown]
//! ```
//! Also holds the projectile/target/parameter flags shared by every model command.

use super::{print_json, CliError, CmdResult, Format};
use crate::model::{
    self, condition::load_params, Condition, FreeSurface, ModelError, ModelParams, Projectile,
    Target,
};
use clap::Args;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Projectile, target and parameter flags shared by `simulate`, `critical-angle` and `model`.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Nose shape: flat, hemispherical (hemisphere), ogive, conical (cone).
    #[arg(long, default_value = "ogive")]
    pub nose: String,
    /// Material: 35CrMnSi (35CrMnSiA, steel), aluminium (aluminum, al), tungsten (wha).
    #[arg(long, default_value = "35CrMnSi")]
    pub material: String,
    /// Shank diameter, mm (default 10, the paper's projectile).
    #[arg(long, allow_negative_numbers = true)]
    pub diameter_mm: Option<f64>,
    /// Mass, g (default: the paper's 80 g steel body's length in this material).
    #[arg(long, allow_negative_numbers = true)]
    pub mass_g: Option<f64>,
    /// Total length, mm (default: from the mass and density).
    #[arg(long, allow_negative_numbers = true)]
    pub length_mm: Option<f64>,
    /// Calibre-radius-head of an ogive nose (default 3).
    #[arg(long, allow_negative_numbers = true)]
    pub crh: Option<f64>,
    /// Cone length in calibres (default 1.5).
    #[arg(long, allow_negative_numbers = true)]
    pub cone_length_calibres: Option<f64>,
    /// Cone half-angle, deg (instead of the length).
    #[arg(long, allow_negative_numbers = true)]
    pub cone_half_angle_deg: Option<f64>,
    /// Target unconfined compressive strength, MPa (default 40, C40).
    #[arg(long, allow_negative_numbers = true)]
    pub target_fc_mpa: Option<f64>,
    /// Target density, kg/m^3 (default 2400).
    #[arg(long, allow_negative_numbers = true)]
    pub target_density_kg_m3: Option<f64>,
    /// Strength coefficient S (default Forrestal's 82.6 fc^-0.544).
    #[arg(long, allow_negative_numbers = true)]
    pub target_s: Option<f64>,
    /// Target thickness, mm (default: a half-space).
    #[arg(long, allow_negative_numbers = true)]
    pub target_thickness_mm: Option<f64>,
    /// Coulomb friction coefficient (default 0.1).
    #[arg(long, allow_negative_numbers = true)]
    pub friction: Option<f64>,
    /// Free-surface treatment: none, ramp, spall, reflection or cover (overrides the parameter set).
    #[arg(long)]
    pub free_surface: Option<String>,
    /// Yaw at impact, deg (overrides the parameter set).
    #[arg(long, allow_hyphen_values = true)]
    pub yaw_deg: Option<f64>,
    /// Parameter set (TOML); default: the set calibrated on the paper's Table 1.
    #[arg(long)]
    pub params: Option<PathBuf>,
}

/// `simulate` arguments.
#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    /// Projectile, target and parameters.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Impact velocity, m/s.
    #[arg(long, allow_hyphen_values = true)]
    pub velocity_m_s: f64,
    /// Obliquity from the target normal, deg (0 <= obliquity < 90).
    #[arg(long, allow_hyphen_values = true)]
    pub obliquity_deg: f64,
    /// Write the time series (tip and CoM path, velocity, yaw, force, moment) to this CSV.
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Maps a model error to a CLI error: domain and file errors are input (exit 2), and so is a
/// shot the integrator's caps cannot follow to a decision (extreme input: a kilometre-long body,
/// a micrometre one); numerical and internal failures exit 1.
pub fn model_err(e: ModelError) -> CliError {
    match e {
        ModelError::Domain(_) | ModelError::Params { .. } | ModelError::Data { .. } => {
            CliError::input(e)
        }
        ModelError::StepLimit(m) => CliError::input(format!(
            "integration stopped: {m}; the shot is beyond what the integrator's caps follow \
             (t_max_s and max_steps in a parameter set)"
        )),
        _ => CliError::internal(e),
    }
}

impl ModelArgs {
    /// The library's model condition these flags describe, at a velocity and obliquity.
    pub fn condition(&self, velocity_m_s: f64, obliquity_deg: f64) -> Result<Condition, CliError> {
        let free_surface = match &self.free_surface {
            Some(fs) => Some(FreeSurface::from_name(fs).map_err(model_err)?),
            None => None,
        };
        Ok(Condition {
            nose: self.nose.clone(),
            material: self.material.clone(),
            velocity_m_s,
            obliquity_deg,
            diameter_mm: self.diameter_mm,
            mass_g: self.mass_g,
            length_mm: self.length_mm,
            crh: self.crh,
            cone_length_calibres: self.cone_length_calibres,
            cone_half_angle_deg: self.cone_half_angle_deg,
            target_fc_mpa: self.target_fc_mpa,
            target_density_kg_m3: self.target_density_kg_m3,
            target_s: self.target_s,
            target_thickness_mm: self.target_thickness_mm,
            friction: self.friction,
            free_surface,
            yaw_deg: self.yaw_deg,
        })
    }
}

/// Builds projectile, target and parameters from the shared flags.
pub fn build(a: &ModelArgs) -> Result<(Projectile, Target, ModelParams), CliError> {
    let c = a.condition(f64::NAN, 0.0)?;
    let projectile = c.projectile().map_err(model_err)?;
    let target = c.target().map_err(model_err)?;
    let base = load_params(a.params.as_deref()).map_err(model_err)?;
    let params = c.params(&base).map_err(model_err)?;
    Ok((projectile, target, params))
}

/// The parameters a model command echoes.
pub fn echo(p: &Projectile, t: &Target, prm: &ModelParams) -> Vec<(&'static str, Value)> {
    vec![
        ("nose", json!(p.nose.name())),
        ("nose_psi", json!(p.nose.psi())),
        ("material", json!(p.material.name)),
        ("mass_kg", json!(p.mass_kg)),
        ("diameter_m", json!(p.diameter_m)),
        ("length_m", json!(p.length_m)),
        ("cg_from_tip_m", json!(p.cg_from_tip_m)),
        (
            "transverse_inertia_kg_m2",
            json!(p.transverse_inertia_kg_m2),
        ),
        ("target_fc_pa", json!(t.fc_pa)),
        ("target_density_kg_m3", json!(t.density_kg_m3)),
        ("target_s", json!(t.s)),
        ("target_thickness_m", json!(t.thickness_m)),
        // The set's own (fitted) friction applies unless --friction named one.
        ("friction", json!(prm.friction.unwrap_or(t.friction))),
        ("free_surface", json!(prm.free_surface)),
        ("deformation", json!(prm.deformation)),
        ("yaw_deg", json!(prm.yaw_deg)),
        ("params", json!(prm.name)),
    ]
}

/// Prints key-value rows in the chosen format.
pub fn print_record(rows: &[(&str, Value)], format: Format) -> CmdResult {
    let text = |v: &Value| match v {
        Value::String(s) => s.clone(),
        Value::Null => String::new(),
        Value::Array(a) => a
            .iter()
            .map(|x| x.as_str().map(str::to_string).unwrap_or(x.to_string()))
            .collect::<Vec<_>>()
            .join("; "),
        other => other.to_string(),
    };
    match format {
        Format::Json => {
            let map: serde_json::Map<String, Value> = rows
                .iter()
                .map(|(k, v)| (k.to_string(), v.clone()))
                .collect();
            print_json(&Value::Object(map))
        }
        Format::Csv => {
            let esc = |s: String| {
                if s.contains([',', '"', '\n']) {
                    format!("\"{}\"", s.replace('"', "\"\""))
                } else {
                    s
                }
            };
            println!(
                "{}",
                rows.iter()
                    .map(|(k, _)| k.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            );
            println!(
                "{}",
                rows.iter()
                    .map(|(_, v)| esc(text(v)))
                    .collect::<Vec<_>>()
                    .join(",")
            );
            Ok(())
        }
        Format::Markdown => {
            println!("| quantity | value |\n|---|---|");
            for (k, v) in rows {
                println!("| {k} | {} |", text(v).replace('|', "\\|"));
            }
            Ok(())
        }
        Format::Table => {
            let w = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
            for (k, v) in rows {
                println!("{k:<w$}  {}", text(v));
            }
            Ok(())
        }
    }
}

fn trajectory_csv(points: &[model::TrajectoryPoint]) -> String {
    let mut s = String::from(
        "t_s,tip_x_m,tip_y_m,cg_x_m,cg_y_m,vx_m_s,vy_m_s,speed_m_s,pitch_deg,yaw_deg,force_x_n,force_y_n,moment_n_m\n",
    );
    for p in points {
        s.push_str(&format!(
            "{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.t_s,
            p.tip_x_m,
            p.tip_y_m,
            p.cg_x_m,
            p.cg_y_m,
            p.vx_m_s,
            p.vy_m_s,
            p.speed_m_s,
            p.pitch_deg,
            p.yaw_deg,
            p.force_x_n,
            p.force_y_n,
            p.moment_n_m
        ));
    }
    s
}

/// Runs `simulate`.
pub fn run(args: SimulateArgs) -> CmdResult {
    let (p, t, prm) = build(&args.model)?;
    let prep = model::Prepared::new(&p, &t, &prm).map_err(model_err)?;
    let mut points = Vec::new();
    let record = args.trajectory.as_ref().map(|_| &mut points);
    let shot = prep
        .shot(
            args.velocity_m_s,
            args.obliquity_deg,
            model::Mode::Full,
            record,
        )
        .map_err(model_err)?;
    if let Some(path) = &args.trajectory {
        let inputs: Vec<&Path> = args.model.params.iter().map(PathBuf::as_path).collect();
        crate::io::refuse_to_overwrite(path, &inputs)?;
        crate::io::write_atomic(path, trajectory_csv(&points).as_bytes())?;
    }
    let mut rows: Vec<(&str, Value)> = vec![
        ("outcome", json!(shot.outcome.as_str())),
        ("velocity_m_s", json!(args.velocity_m_s)),
        ("obliquity_deg", json!(args.obliquity_deg)),
        ("depth_m", json!(shot.depth_m)),
        ("tip_depth_m", json!(shot.tip_depth_m)),
        ("exit_velocity_m_s", json!(shot.exit_velocity_m_s)),
        ("exit_angle_deg", json!(shot.exit_angle_deg)),
        ("final_yaw_deg", json!(shot.final_yaw_deg)),
        ("final_pitch_deg", json!(shot.final_pitch_deg)),
        ("duration_s", json!(shot.duration_s)),
        ("eroded_mass_kg", json!(shot.eroded_mass_kg)),
        ("steps", json!(shot.steps)),
    ];
    rows.extend(echo(&p, &t, &prm));
    rows.push(("warnings", json!(shot.warnings)));
    print_record(&rows, args.format)
}
