//! `ricochet model`: calibration of the penetration model and the full critical-angle map.
//!
//! ```text
//! ricochet model calibrate --data FILE.csv --fit spall_depth,spall_factor --out params.toml
//!     [--params START.toml] [--name NAME] [--max-evaluations 60]
//! ricochet model map [--velocity-lo-m-s 600 --velocity-hi-m-s 1000 --velocities 41]
//!     [--params P.toml] [--format table|json|csv|markdown]
//! ricochet model validate [--params P.toml] [--data TABLE1.csv] [--holdout TABLE4.csv]
//!     [--format table|json|csv|markdown]
//! ```
//! `validate` refits the set's discrepancy without each calibration row in turn (leave-one-out)
//! and predicts it, and predicts the hold-out ranges (noses without calibration rows); by
//! default over the paper's Tables 1 and 4.
//! `map` runs 4 noses x 3 materials x the velocities on every core (rayon), shows a progress bar
//! on stderr when it is a terminal, and prints its wall time on stderr.

use super::simulate::{model_err, print_record};
use super::{print_json, CliError, CmdResult, Format};
use crate::model::{
    self, calibrate, condition::load_params, map, validate, Material, ModelParams, Target,
};
use clap::{Args, Subcommand};
use serde_json::json;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

/// `model` arguments.
#[derive(Debug, Clone, Args)]
pub struct ModelCmdArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: ModelAction,
}

/// `model` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum ModelAction {
    /// Fit parameters to measured critical angles and save a named parameter set.
    Calibrate(CalibrateArgs),
    /// Critical angles for every nose x material x velocity, with timing.
    Map(MapArgs),
    /// Leave-one-out and hold-out check of the predictive intervals.
    Validate(ValidateArgs),
    /// Fit a set's calibrated discrepancy (predictive intervals) and save the set with it.
    Discrepancy(DiscrepancyArgs),
}

/// `model discrepancy` arguments.
#[derive(Debug, Clone, Args)]
pub struct DiscrepancyArgs {
    /// Measured critical angles (the anchors or Table 1 format).
    #[arg(long)]
    pub data: PathBuf,
    /// Parameter set whose physics angles are used (default: the shipped default set).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Output parameter set (TOML): the input set with its `[discrepancy]` (re)fitted.
    #[arg(long)]
    pub out: PathBuf,
}

/// `model validate` arguments.
#[derive(Debug, Clone, Args)]
pub struct ValidateArgs {
    /// Parameter set (default: the shipped default set).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Measured critical angles (the anchors or Table 1 format; default: the paper's Table 1).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Ranges of the critical angle (nose, velocity_m_s, low_deg, high_deg; default: the paper's
    /// Table 4); the rows of noses without calibration data are the hold-out.
    #[arg(long)]
    pub holdout: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `model calibrate` arguments.
#[derive(Debug, Clone, Args)]
pub struct CalibrateArgs {
    /// Measured critical angles (CSV, the anchors format).
    #[arg(long)]
    pub data: PathBuf,
    /// Parameters to fit, comma-separated, each once (spall_depth, spall_factor,
    /// spall_dynamic_factor, spall_velocity_exponent, ramp_depth, pulse_length,
    /// shank_static_factor, inertial_coefficient, yaw_deg, friction).
    #[arg(long, value_delimiter = ',', required = true)]
    pub fit: Vec<String>,
    /// Output parameter set (TOML).
    #[arg(long)]
    pub out: PathBuf,
    /// Starting parameter set (default: the shipped default set, params/default.toml).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Name of the saved set (default: `calibrated-<data file stem>`).
    #[arg(long)]
    pub name: Option<String>,
    /// Cap on objective evaluations (at least 1; the simplex may finish the step it is in).
    #[arg(long, default_value_t = 60, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_evaluations: u64,
    /// Fit depths with the angles: add Li & Chen's closed-form depths (four noses, 300-1000 m/s)
    /// and Forrestal's measured shot at normal incidence to the objective (10 % counts as 3 deg).
    #[arg(long)]
    pub joint: bool,
    /// Output format of the residual table.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// `model map` arguments.
#[derive(Debug, Clone, Args)]
pub struct MapArgs {
    /// Lowest velocity, m/s.
    #[arg(long, default_value_t = 600.0)]
    pub velocity_lo_m_s: f64,
    /// Highest velocity, m/s.
    #[arg(long, default_value_t = 1000.0)]
    pub velocity_hi_m_s: f64,
    /// Number of velocities.
    #[arg(long, default_value_t = 41)]
    pub velocities: usize,
    /// Parameter set (default: the set calibrated on Table 1).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// Runs `model`.
pub fn run(args: ModelCmdArgs) -> CmdResult {
    match args.action {
        ModelAction::Calibrate(a) => run_calibrate(a),
        ModelAction::Map(a) => run_map(a),
        ModelAction::Validate(a) => run_validate(a),
        ModelAction::Discrepancy(a) => run_discrepancy(a),
    }
}

fn run_discrepancy(a: DiscrepancyArgs) -> CmdResult {
    let data = calibrate::load_measurements(&a.data).map_err(model_err)?;
    let params = load_params(a.params.as_deref()).map_err(model_err)?;
    let mut inputs = vec![a.data.as_path()];
    inputs.extend(a.params.as_deref());
    crate::io::refuse_to_overwrite(&a.out, &inputs)?;
    let fitted = validate::with_discrepancy(&params, &data).map_err(model_err)?;
    let command = format!(
        "ricochet {}",
        std::env::args().skip(1).collect::<Vec<_>>().join(" ")
    );
    let mut text = format!("# Discrepancy fitted by: {command}\n");
    text.push_str(&fitted.to_toml().map_err(model_err)?);
    crate::io::write_atomic(&a.out, text.as_bytes())?;
    eprintln!(
        "saved {} with its discrepancy fitted on {} rows",
        a.out.display(),
        data.len()
    );
    Ok(())
}

fn run_validate(a: ValidateArgs) -> CmdResult {
    let params = load_params(a.params.as_deref()).map_err(model_err)?;
    let v = validate::validate_files(&params, a.data.as_deref(), a.holdout.as_deref())
        .map_err(model_err)?;
    if a.format == Format::Json {
        return print_json(&v);
    }
    let f = |x: f64| format!("{x:.2}");
    let mut rows: Vec<Vec<String>> = Vec::new();
    for r in &v.loo {
        rows.push(vec![
            "loo".into(),
            r.nose.clone(),
            r.velocity_m_s.to_string(),
            f(r.measured_deg),
            String::new(),
            f(r.physics_deg),
            f(r.predicted_deg),
            f(r.sd_deg),
            f(r.low_deg),
            f(r.high_deg),
        ]);
    }
    for r in &v.holdout {
        rows.push(vec![
            "holdout".into(),
            r.nose.clone(),
            r.velocity_m_s.to_string(),
            f(r.range_low_deg),
            f(r.range_high_deg),
            f(r.physics_deg),
            f(r.predicted_deg),
            String::new(),
            f(r.low_deg),
            f(r.high_deg),
        ]);
    }
    let header = [
        "set",
        "nose",
        "velocity_m_s",
        "measured_or_low_deg",
        "range_high_deg",
        "physics_deg",
        "predicted_deg",
        "sd_deg",
        "low_deg",
        "high_deg",
    ];
    let summary = format!(
        "leave-one-out RMS {:.2} deg, {} of {} inside their {:.0} % intervals; hold-out: {} of {} \
         ranges overlapped; physics alone: RMS {:.2} deg, {} of {} hold-out cells within 2 deg \
         (set {}, priors {})",
        v.rms_deg,
        v.loo_covered,
        v.loo.len(),
        100.0 * v.level,
        v.holdout_overlap,
        v.holdout.len(),
        v.physics_rms_deg,
        v.physics_holdout_within_2_deg,
        v.holdout.len(),
        v.params,
        v.priors
    );
    match a.format {
        Format::Csv => {
            println!("{}", header.join(","));
            for r in &v.loo {
                println!(
                    "loo,{},{},{},,{},{},{},{},{}",
                    r.nose,
                    r.velocity_m_s,
                    r.measured_deg,
                    r.physics_deg,
                    r.predicted_deg,
                    r.sd_deg,
                    r.low_deg,
                    r.high_deg
                );
            }
            for r in &v.holdout {
                println!(
                    "holdout,{},{},{},{},{},{},,{},{}",
                    r.nose,
                    r.velocity_m_s,
                    r.range_low_deg,
                    r.range_high_deg,
                    r.physics_deg,
                    r.predicted_deg,
                    r.low_deg,
                    r.high_deg
                );
            }
        }
        Format::Markdown => {
            println!("| {} |", header.join(" | "));
            println!("|{}", "---|".repeat(header.len()));
            for r in &rows {
                println!("| {} |", r.join(" | "));
            }
            println!("\n{summary}");
        }
        _ => {
            let widths: Vec<usize> = (0..header.len())
                .map(|j| {
                    rows.iter()
                        .map(|r| r[j].len())
                        .max()
                        .unwrap_or(0)
                        .max(header[j].len())
                })
                .collect();
            let line = |cells: Vec<&str>| {
                cells
                    .iter()
                    .zip(&widths)
                    .map(|(c, w)| format!("{c:>w$}"))
                    .collect::<Vec<_>>()
                    .join("  ")
            };
            println!("{}", line(header.to_vec()));
            for r in &rows {
                println!("{}", line(r.iter().map(String::as_str).collect()));
            }
            println!("{summary}");
        }
    }
    Ok(())
}

fn run_calibrate(a: CalibrateArgs) -> CmdResult {
    let data = calibrate::load_measurements(&a.data).map_err(model_err)?;
    let start = match &a.params {
        Some(p) => ModelParams::load(p).map_err(model_err)?,
        None => ModelParams::default_calibrated(),
    };
    let mut inputs = vec![a.data.as_path()];
    if let Some(p) = &a.params {
        inputs.push(p.as_path());
    }
    crate::io::refuse_to_overwrite(&a.out, &inputs)?;
    // Checked before the fit, which can take minutes: an --out that cannot be a file.
    if a.out.is_dir() {
        return Err(CliError::input(format!(
            "--out {}: is a folder; name the parameter file to write",
            a.out.display()
        )));
    }
    for (i, name) in a.fit.iter().enumerate() {
        if a.fit[..i].contains(name) {
            return Err(CliError::input(format!(
                "--fit: '{name}' is listed twice; name each parameter once"
            )));
        }
    }
    let command = format!(
        "ricochet {}",
        std::env::args().skip(1).collect::<Vec<_>>().join(" ")
    );
    let t0 = Instant::now();
    let depths = if a.joint {
        calibrate::depth_targets().map_err(model_err)?
    } else {
        Vec::new()
    };
    let cal = calibrate::calibrate_joint(
        &data,
        &depths,
        &start,
        &a.fit,
        a.max_evaluations as usize,
        &command,
    )
    .map_err(model_err)?;
    if cal.rms_deg >= cal.start_rms_deg - 1e-9 {
        eprintln!(
            "warning: the fit found nothing better than its start (RMS {:.2} deg): the fitted \
             parameters may do nothing there (e.g. spall_factor with spall_depth 0); start from \
             another set with --params",
            cal.start_rms_deg
        );
    }
    let mut params = cal.params;
    params.name = a.name.clone().unwrap_or_else(|| {
        format!(
            "calibrated-{}",
            a.data
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        )
    });
    params.description = format!(
        "fitted {} to {} measured critical angles in {}",
        a.fit.join(", "),
        data.len(),
        a.data.display()
    );
    let mut text = format!("# Made by: {}\n", params.provenance.command);
    if let Some(mu) = cal.friction {
        text.push_str(&format!(
            "# Fitted friction (saved in the set as `friction`; --friction overrides it): {mu}\n"
        ));
    }
    text.push_str(&params.to_toml().map_err(model_err)?);
    crate::io::write_atomic(&a.out, text.as_bytes())?;
    eprintln!(
        "calibrated in {:.1} s ({} evaluations), RMS {:.2} deg, saved {}",
        t0.elapsed().as_secs_f64(),
        cal.evaluations,
        cal.rms_deg,
        a.out.display()
    );
    if a.format == Format::Json {
        return print_json(&json!({
            "name": params.name,
            "fitted": a.fit.iter().map(|n| (n.clone(), params.get(n).or(cal.friction))).collect::<Vec<_>>(),
            "rms_deg": cal.rms_deg,
            "residuals": params.provenance.residuals,
            "out": a.out.display().to_string(),
        }));
    }
    let mut rows = vec![
        ("name", json!(params.name)),
        ("rms_deg", json!(cal.rms_deg)),
    ];
    for n in &a.fit {
        let v = if n == "friction" {
            cal.friction
        } else {
            params.get(n)
        };
        rows.push((n.as_str(), json!(v)));
    }
    let res: Vec<String> = params
        .provenance
        .residuals
        .iter()
        .map(|r| {
            format!(
                "{} {} m/s: measured {} model {:.1}",
                r.nose, r.velocity_m_s, r.measured_deg, r.model_deg
            )
        })
        .collect();
    rows.push(("residuals", json!(res)));
    print_record(&rows, a.format)
}

/// Most velocities `model map` takes (`--velocities`): 12 critical-angle searches each, so
/// 10 000 is already hours of work; 2^64 - 1 overflowed the allocation.
pub const MAX_MAP_VELOCITIES: usize = 10_000;

fn run_map(a: MapArgs) -> CmdResult {
    if !(a.velocity_lo_m_s.is_finite()
        && a.velocity_hi_m_s.is_finite()
        && a.velocity_lo_m_s > 0.0
        && a.velocity_hi_m_s >= a.velocity_lo_m_s
        && a.velocities >= 1)
    {
        return Err(CliError::input(
            "--velocity-lo-m-s, --velocity-hi-m-s, --velocities: expected finite 0 < lo <= hi and a count >= 1",
        ));
    }
    if a.velocities > MAX_MAP_VELOCITIES {
        return Err(CliError::input(format!(
            "--velocities {}: expected at most {MAX_MAP_VELOCITIES}",
            a.velocities
        )));
    }
    let params = match &a.params {
        Some(p) => ModelParams::load(p).map_err(model_err)?,
        None => ModelParams::default_calibrated(),
    };
    let noses = map::paper_noses();
    let materials = Material::all();
    let vs = map::velocities(a.velocity_lo_m_s, a.velocity_hi_m_s, a.velocities);
    let total = (noses.len() * materials.len() * vs.len()) as u64;
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} critical angles {elapsed}",
            )
            .map_err(CliError::internal)?,
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let t0 = Instant::now();
    let cells = map::critical_map(
        &noses,
        &materials,
        &vs,
        model::geometry::PAPER_DIAMETER_M,
        &Target::c40(),
        &params,
        &|| bar.inc(1),
    )
    .map_err(model_err)?;
    bar.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    eprintln!(
        "map: {} critical angles in {:.2} s on {} threads ({:.1} ms each)",
        cells.len(),
        wall,
        rayon::current_num_threads(),
        1e3 * wall / cells.len().max(1) as f64
    );
    match a.format {
        Format::Json => print_json(&cells),
        Format::Csv => {
            println!(
                "nose,material,velocity_m_s,critical_obliquity_deg,monotone,predicted_deg,\
                 predicted_sd_deg,predicted_low_deg,predicted_high_deg"
            );
            let full = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
            for c in &cells {
                let p = c.prediction.as_ref();
                println!(
                    "{},{},{},{},{},{},{},{},{}",
                    c.nose,
                    c.material,
                    c.critical.velocity_m_s,
                    full(c.critical.critical_obliquity_deg),
                    c.critical.monotone,
                    full(p.map(|p| p.mean_deg)),
                    full(p.map(|p| p.sd_deg)),
                    full(p.map(|p| p.low_deg)),
                    full(p.map(|p| p.high_deg)),
                );
            }
            Ok(())
        }
        Format::Markdown | Format::Table => {
            let md = a.format == Format::Markdown;
            if md {
                println!("| nose | material | velocity_m_s | critical_obliquity_deg | monotone |\n|---|---|---|---|---|");
            } else {
                println!(
                    "{:<14} {:<10} {:>10} {:>10} {:>9}",
                    "nose", "material", "v_m_s", "crit_deg", "monotone"
                );
            }
            for c in &cells {
                let crit = c
                    .critical
                    .critical_obliquity_deg
                    .map(|x| format!("{x:.1}"))
                    .unwrap_or_else(|| "none".into());
                if md {
                    println!(
                        "| {} | {} | {} | {} | {} |",
                        c.nose, c.material, c.critical.velocity_m_s, crit, c.critical.monotone
                    );
                } else {
                    println!(
                        "{:<14} {:<10} {:>10.1} {:>10} {:>9}",
                        c.nose, c.material, c.critical.velocity_m_s, crit, c.critical.monotone
                    );
                }
            }
            Ok(())
        }
    }
}
