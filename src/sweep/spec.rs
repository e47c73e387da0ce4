//! The sweep spec (TOML): its serde types with unknown keys rejected, and the checks of every
//! value (a syntax, type or range error names the file, the line and the key) on the way to the
//! resolved [`Sweep`] of [`super::types`]. `designs/sweeps/README.md` is the user's description
//! of this format; keep the two in step.

use super::model as adapter;
use super::types::{Axis, Distribution, Input, Inputs, Keep, Level, Scatter, Sweep};
use super::SweepError;
use crate::model::ModelParams;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Most samples per cell a spec may ask for.
pub const MAX_SAMPLES: u64 = 10_000_000;
/// Most grid cells a spec may have.
pub const MAX_CELLS: u64 = 10_000_000;
// ---------------------------------------------------------------------------------------------
// The file as written.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    sweep: MetaSpec,
    #[serde(default)]
    model: ModelSpec,
    grid: GridSpec,
    #[serde(default)]
    scatter: ScatterSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MetaSpec {
    name: Option<String>,
    title: String,
    #[serde(default)]
    description: String,
    seed: u64,
    samples: u64,
    #[serde(default)]
    keep: Keep,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ModelSpec {
    params: Option<String>,
    nose: Option<String>,
    material: Option<String>,
    diameter_mm: Option<f64>,
    mass_g: Option<f64>,
    target_fc_mpa: Option<f64>,
    target_density_kg_m3: Option<f64>,
    yaw_deg: Option<f64>,
    velocity_m_s: Option<f64>,
    obliquity_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RangeSpec {
    from: f64,
    to: f64,
    step: f64,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum NumAxis {
    List(Vec<f64>),
    Range(RangeSpec),
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct GridSpec {
    nose: Option<Vec<String>>,
    material: Option<Vec<String>>,
    diameter_mm: Option<NumAxis>,
    mass_g: Option<NumAxis>,
    target_fc_mpa: Option<NumAxis>,
    target_density_kg_m3: Option<NumAxis>,
    yaw_deg: Option<NumAxis>,
    velocity_m_s: Option<NumAxis>,
    obliquity_deg: Option<NumAxis>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ScatterSpec {
    diameter_mm: Option<Distribution>,
    mass_g: Option<Distribution>,
    target_fc_mpa: Option<Distribution>,
    target_density_kg_m3: Option<Distribution>,
    yaw_deg: Option<Distribution>,
    velocity_m_s: Option<Distribution>,
    obliquity_deg: Option<Distribution>,
}

impl GridSpec {
    fn numeric(&self, input: Input) -> Option<&NumAxis> {
        match input {
            Input::DiameterMm => self.diameter_mm.as_ref(),
            Input::MassG => self.mass_g.as_ref(),
            Input::TargetFcMpa => self.target_fc_mpa.as_ref(),
            Input::TargetDensityKgM3 => self.target_density_kg_m3.as_ref(),
            Input::YawDeg => self.yaw_deg.as_ref(),
            Input::VelocityMS => self.velocity_m_s.as_ref(),
            Input::ObliquityDeg => self.obliquity_deg.as_ref(),
            Input::Nose | Input::Material => None,
        }
    }
}

impl ScatterSpec {
    fn get(&self, input: Input) -> Option<Distribution> {
        match input {
            Input::DiameterMm => self.diameter_mm,
            Input::MassG => self.mass_g,
            Input::TargetFcMpa => self.target_fc_mpa,
            Input::TargetDensityKgM3 => self.target_density_kg_m3,
            Input::YawDeg => self.yaw_deg,
            Input::VelocityMS => self.velocity_m_s,
            Input::ObliquityDeg => self.obliquity_deg,
            Input::Nose | Input::Material => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Parsing and checks.

/// 1-based line of byte offset `pos` in `text`.
fn line_at(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())].matches('\n').count() + 1
}

/// The line of `key` inside table `[table]` (or of a dotted `table.key`), else its first line.
pub fn key_line(text: &str, table: &str, key: &str) -> Option<usize> {
    let starts_key = |l: &str, k: &str| {
        l.strip_prefix(k)
            .is_some_and(|r| r.trim_start().starts_with('='))
    };
    let mut current = String::new();
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.starts_with('[') {
            current = l.trim_matches(['[', ']']).trim().to_string();
            if key.is_empty() && current == table {
                return Some(i + 1);
            }
            continue;
        }
        if current == table && !key.is_empty() && starts_key(l, key) {
            return Some(i + 1);
        }
        if current.is_empty() && starts_key(l, &format!("{table}.{key}")) {
            return Some(i + 1);
        }
    }
    None
}

/// Adds to an unknown-distribution message that posterior draws are not available: none of the
/// shipped parameter sets carries a posterior (calibration is a least-squares fit).
fn posterior_note(message: String) -> String {
    if message.contains("`posterior`") {
        format!(
            "{message}; draws from a calibrated set's posterior are not available: no shipped \
             parameter set has one (`ricochet model calibrate` is a least-squares fit)"
        )
    } else {
        message
    }
}

/// The dotted key assigned on line `line` (`sweep.samples`), when the line assigns one.
fn key_at_line(text: &str, line: usize) -> Option<String> {
    let mut table = String::new();
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.starts_with('[') {
            table = l.trim_matches(['[', ']']).trim().to_string();
        }
        if i + 1 == line {
            let (k, _) = l.split_once('=')?;
            let k = k.trim();
            return Some(if table.is_empty() {
                k.to_string()
            } else {
                format!("{table}.{k}")
            });
        }
    }
    None
}

struct Checker<'a> {
    text: &'a str,
    path: &'a Path,
}

impl Checker<'_> {
    fn err(&self, table: &str, key: &str, message: impl Into<String>) -> SweepError {
        let full = if key.is_empty() {
            table.to_string()
        } else {
            format!("{table}.{key}")
        };
        SweepError::Spec {
            path: self.path.to_path_buf(),
            line: key_line(self.text, table, key).or_else(|| key_line(self.text, table, "")),
            key: Some(full),
            message: message.into(),
        }
    }
}

/// Reads and checks a spec file; `samples` overrides the samples per cell (`--samples`).
pub fn load(path: &Path, samples: Option<u64>) -> Result<Sweep, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|e| SweepError::File {
        path: path.to_path_buf(),
        message: format!("cannot read the sweep spec: {e}"),
    })?;
    parse(&text, path, samples)
}

/// Parses and checks spec text; `origin` names it in errors and anchors relative paths.
pub fn parse(text: &str, origin: &Path, samples: Option<u64>) -> Result<Sweep, SweepError> {
    let file: SpecFile = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_at(text, s.start));
        SweepError::Spec {
            path: origin.to_path_buf(),
            line,
            key: line.and_then(|l| key_at_line(text, l)),
            message: posterior_note(e.message().trim().replace('\n', " ")),
        }
    })?;
    let ck = Checker { text, path: origin };
    let meta = &file.sweep;
    let name = match &meta.name {
        Some(n) => n.clone(),
        None => origin
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sweep".into()),
    };
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
    {
        return Err(ck.err(
            "sweep",
            "name",
            format!(
                "'{name}': expected letters, digits, '.', '_' or '-' (it names files and jobs)"
            ),
        ));
    }
    if meta.title.trim().is_empty() {
        return Err(ck.err("sweep", "title", "empty: give the report a title"));
    }
    if let Some(n) = samples.filter(|n| !(1..=MAX_SAMPLES).contains(n)) {
        return Err(SweepError::Usage(format!(
            "--samples {n}: expected 1 to {MAX_SAMPLES} samples per cell"
        )));
    }
    let samples = samples.unwrap_or(meta.samples);
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(ck.err(
            "sweep",
            "samples",
            format!("{samples}: expected 1 to {MAX_SAMPLES} samples per cell"),
        ));
    }
    let (params, params_origin) = load_params(&ck, &file.model, origin)?;
    let base = base_inputs(&ck, &file.model, &file.grid, &params)?;
    let axes = grid_axes(&ck, &file.grid, &base, &params)?;
    let mut sweep = Sweep {
        name,
        title: meta.title.clone(),
        description: meta.description.clone(),
        seed: meta.seed,
        samples,
        keep: meta.keep,
        base,
        axes,
        scatter: Vec::new(),
        params,
        params_origin,
    };
    if sweep.cells() > MAX_CELLS {
        return Err(ck.err(
            "grid",
            "",
            format!("{} cells: at most {MAX_CELLS}", sweep.cells()),
        ));
    }
    sweep.scatter = scatters(&ck, &file.scatter, &sweep)?;
    Ok(sweep)
}

fn load_params(
    ck: &Checker<'_>,
    m: &ModelSpec,
    origin: &Path,
) -> Result<(ModelParams, String), SweepError> {
    match &m.params {
        None => Ok((
            adapter::default_params(),
            "shipped default (params/default.toml)".to_string(),
        )),
        Some(rel) => {
            let p: PathBuf = origin
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .map(|d| d.join(rel))
                .unwrap_or_else(|| PathBuf::from(rel));
            let params = adapter::load_params(&p).map_err(|e| ck.err("model", "params", e))?;
            Ok((params, rel.clone()))
        }
    }
}

fn base_inputs(
    ck: &Checker<'_>,
    m: &ModelSpec,
    g: &GridSpec,
    params: &ModelParams,
) -> Result<Inputs, SweepError> {
    let first = |a: Option<&NumAxis>| match a {
        Some(NumAxis::List(v)) => v.first().copied(),
        Some(NumAxis::Range(r)) => Some(r.from),
        None => None,
    };
    let need = |input: Input, given: Option<f64>| -> Result<f64, SweepError> {
        given.or_else(|| first(g.numeric(input))).ok_or_else(|| {
            ck.err(
                "grid",
                input.name(),
                "missing: give the input on the grid or in [model]",
            )
        })
    };
    let base = Inputs {
        nose: m
            .nose
            .clone()
            .or_else(|| g.nose.as_ref().and_then(|v| v.first().cloned()))
            .unwrap_or_else(|| "ogive".into()),
        material: m
            .material
            .clone()
            .or_else(|| g.material.as_ref().and_then(|v| v.first().cloned()))
            .unwrap_or_else(|| "35CrMnSi".into()),
        diameter_mm: m.diameter_mm.unwrap_or(adapter::PAPER_DIAMETER_MM),
        mass_g: m.mass_g,
        target_fc_mpa: m.target_fc_mpa.unwrap_or(adapter::C40_FC_MPA),
        target_density_kg_m3: m.target_density_kg_m3.unwrap_or(adapter::C40_DENSITY_KG_M3),
        yaw_deg: m.yaw_deg.unwrap_or(params.yaw_deg),
        velocity_m_s: need(Input::VelocityMS, m.velocity_m_s)?,
        obliquity_deg: need(Input::ObliquityDeg, m.obliquity_deg)?,
    };
    // Each [model] value on its own, so the error names its key.
    for input in Input::ALL {
        let given = match input {
            Input::Nose => m.nose.is_some(),
            Input::Material => m.material.is_some(),
            Input::DiameterMm => m.diameter_mm.is_some(),
            Input::MassG => m.mass_g.is_some(),
            Input::TargetFcMpa => m.target_fc_mpa.is_some(),
            Input::TargetDensityKgM3 => m.target_density_kg_m3.is_some(),
            Input::YawDeg => m.yaw_deg.is_some(),
            Input::VelocityMS => m.velocity_m_s.is_some(),
            Input::ObliquityDeg => m.obliquity_deg.is_some(),
        };
        if given {
            adapter::check(&base, params).map_err(|e| ck.err("model", input.name(), e))?;
        }
    }
    Ok(base)
}

fn expand(ck: &Checker<'_>, input: Input, a: &NumAxis) -> Result<Vec<f64>, SweepError> {
    let key = input.name();
    match a {
        NumAxis::List(v) => Ok(v.clone()),
        NumAxis::Range(r) => {
            let ok = r.from.is_finite() && r.to.is_finite() && r.step.is_finite();
            if !ok || r.step <= 0.0 || r.to < r.from {
                return Err(ck.err(
                    "grid",
                    key,
                    format!(
                        "from {} to {} step {}: expected finite numbers, from <= to and step > 0",
                        r.from, r.to, r.step
                    ),
                ));
            }
            let n = (r.to - r.from) / r.step;
            let k = n.round();
            if (n - k).abs() > 1e-9 * k.max(1.0) || k >= 100_000.0 {
                return Err(ck.err(
                    "grid",
                    key,
                    format!(
                        "from {} to {} is not a whole number of steps of {} (at most 100000)",
                        r.from, r.to, r.step
                    ),
                ));
            }
            Ok((0..=k as u64).map(|i| r.from + r.step * i as f64).collect())
        }
    }
}

fn grid_axes(
    ck: &Checker<'_>,
    g: &GridSpec,
    base: &Inputs,
    params: &ModelParams,
) -> Result<Vec<Axis>, SweepError> {
    let mut axes = Vec::new();
    for input in Input::ALL {
        let key = input.name();
        let levels: Vec<Level> = match input {
            Input::Nose => match &g.nose {
                Some(v) => v.iter().map(|s| Level::Text(s.clone())).collect(),
                None => continue,
            },
            Input::Material => match &g.material {
                Some(v) => v.iter().map(|s| Level::Text(s.clone())).collect(),
                None => continue,
            },
            _ => match g.numeric(input) {
                Some(a) => expand(ck, input, a)?.into_iter().map(Level::Num).collect(),
                None => continue,
            },
        };
        if levels.is_empty() {
            return Err(ck.err("grid", key, "no levels: give at least one"));
        }
        for (i, l) in levels.iter().enumerate() {
            if levels[..i].contains(l) {
                return Err(ck.err("grid", key, format!("level {l:?} is given twice")));
            }
            let mut inp = base.clone();
            inp.set_level(input, l);
            adapter::check(&inp, params).map_err(|e| ck.err("grid", key, e))?;
        }
        axes.push(Axis { input, levels });
    }
    Ok(axes)
}

fn scatters(ck: &Checker<'_>, s: &ScatterSpec, sweep: &Sweep) -> Result<Vec<Scatter>, SweepError> {
    let mut out = Vec::new();
    for input in Input::ALL {
        let Some(d) = s.get(input) else { continue };
        let key = input.name();
        let (what, v) = match d {
            Distribution::Normal { sd } => ("sd", sd),
            Distribution::Lognormal { sigma } => ("sigma", sigma),
            Distribution::Uniform { half_width } => ("half_width", half_width),
        };
        if !(v.is_finite() && v > 0.0) || (what == "sigma" && v > 1.0) {
            return Err(ck.err(
                "scatter",
                key,
                format!(
                    "{what} = {v}: expected a finite value > 0{}",
                    if what == "sigma" { " and <= 1" } else { "" }
                ),
            ));
        }
        if input == Input::MassG && sweep.base.mass_g.is_none() && sweep.axis(input).is_none() {
            return Err(ck.err(
                "scatter",
                key,
                "a mass scatter needs a nominal mass: set [model] mass_g or a grid axis",
            ));
        }
        // Every cell's value, moved to the extremes of the scatter, must stay in the domain.
        for cell in 0..sweep.cells() {
            let nominal = sweep.cell_inputs(cell);
            let centre = nominal.get(input).expect("numeric input with a value");
            for x in d.extremes(centre) {
                let mut inp = nominal.clone();
                inp.set(input, x);
                adapter::check(&inp, &sweep.params).map_err(|e| {
                    ck.err(
                        "scatter",
                        key,
                        format!(
                            "{} around {centre} reaches {x} ({}): {e}",
                            d.describe(),
                            if matches!(d, Distribution::Uniform { .. }) {
                                "an end of the interval"
                            } else {
                                "6 standard deviations"
                            }
                        ),
                    )
                })?;
            }
        }
        out.push(Scatter {
            input,
            distribution: d,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
[sweep]
title = "t"
seed = 7
samples = 3

[grid]
velocity_m_s = { from = 600, to = 1100, step = 250 }
obliquity_deg = [40, 60.5]
nose = ["ogive", "flat"]

[scatter]
velocity_m_s = { distribution = "lognormal", sigma = 0.01 }
yaw_deg = { distribution = "normal", sd = 1.5 }
"#;

    fn parse_err(text: &str) -> String {
        parse(text, Path::new("s.toml"), None)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_good_spec_resolves_in_canonical_order() {
        let s = parse(GOOD, Path::new("dir/ex.toml"), None).unwrap();
        assert_eq!(s.name, "ex");
        let names: Vec<_> = s.axes.iter().map(|a| a.input.name()).collect();
        assert_eq!(names, ["nose", "velocity_m_s", "obliquity_deg"]);
        assert_eq!(s.cells(), 2 * 3 * 2);
        let v: Vec<_> = s.axes[1].levels.iter().map(|l| l.num().unwrap()).collect();
        assert_eq!(v, [600.0, 850.0, 1100.0]);
        // Cell 7 = nose 1 (flat), velocity 0 (600), obliquity 1 (60.5): row-major, last fastest.
        let c = s.cell_inputs(7);
        assert_eq!(
            (c.nose.as_str(), c.velocity_m_s, c.obliquity_deg),
            ("flat", 600.0, 60.5)
        );
        assert_eq!(s.base.yaw_deg, ModelParams::default_calibrated().yaw_deg);
        assert_eq!(s.scatter.len(), 2);
        assert_eq!(s.hash().len(), 64);
        assert_eq!(Sweep::from_json(&s.canonical_json()).unwrap(), s);
    }

    #[test]
    fn the_hash_follows_samples_and_seed() {
        let a = parse(GOOD, Path::new("s.toml"), None).unwrap();
        let b = parse(GOOD, Path::new("s.toml"), Some(4)).unwrap();
        let c = parse(
            &GOOD.replace("seed = 7", "seed = 8"),
            Path::new("s.toml"),
            None,
        )
        .unwrap();
        assert_ne!(a.hash(), b.hash());
        assert_ne!(a.hash(), c.hash());
        assert_eq!(
            a.hash(),
            parse(GOOD, Path::new("s.toml"), None).unwrap().hash()
        );
    }

    #[test]
    fn errors_name_the_line_and_key() {
        let e = parse_err(&GOOD.replace("seed = 7", "seed = 7\ncolour = 1"));
        assert!(e.contains("line 5") && e.contains("colour"), "{e}");
        let e = parse_err(&GOOD.replace("samples = 3", "samples = \"many\""));
        assert!(e.contains("line 5") && e.contains("samples"), "{e}");
        let e = parse_err(&GOOD.replace("obliquity_deg = [40, 60.5]", "obliquity_deg = [40, 95]"));
        assert!(
            e.contains("line 9") && e.contains("grid.obliquity_deg") && e.contains("95"),
            "{e}"
        );
        let e = parse_err(&GOOD.replace("sd = 1.5", "sd = -1"));
        assert!(
            e.contains("line 14") && e.contains("scatter.yaw_deg"),
            "{e}"
        );
        let e = parse_err(&GOOD.replace("sigma = 0.01", "sd = 0.01"));
        assert!(e.contains("line 13") && e.contains("sd"), "{e}");
        let e = parse_err(&GOOD.replace("\"flat\"", "\"blunt\""));
        assert!(e.contains("grid.nose") && e.contains("blunt"), "{e}");
        let e = parse_err(&GOOD.replace("step = 250", "step = 300"));
        assert!(e.contains("line 8") && e.contains("whole number"), "{e}");
        let e = parse_err(&GOOD.replace("samples = 3", "samples = 0"));
        assert!(e.contains("sweep.samples"), "{e}");
        let e = parse_err(&GOOD.replace("normal\", sd", "gamma\", sd"));
        assert!(e.contains("line 14") && e.contains("gamma"), "{e}");
    }

    #[test]
    fn a_scatter_that_leaves_the_domain_is_refused() {
        // Obliquity 60.5 + 6 x 5 = 90.5 >= 90: the model's domain ends below 90 deg.
        let text = format!("{GOOD}obliquity_deg = {{ distribution = \"normal\", sd = 5 }}\n");
        let e = parse_err(&text);
        assert!(
            e.contains("scatter.obliquity_deg") && e.contains("90.5"),
            "{e}"
        );
        let text =
            format!("{GOOD}obliquity_deg = {{ distribution = \"uniform\", half_width = 4 }}\n");
        assert!(parse(&text, Path::new("s.toml"), None).is_ok());
    }

    #[test]
    fn key_line_finds_keys_in_their_table() {
        let t = "[a]\nx = 1\n[b]\nx = 2\ny=3\n";
        assert_eq!(key_line(t, "b", "x"), Some(4));
        assert_eq!(key_line(t, "b", "y"), Some(5));
        assert_eq!(key_line(t, "b", ""), Some(3));
        assert_eq!(key_line(t, "c", "x"), None);
    }
}
