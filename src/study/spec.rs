//! The study file (TOML): its serde types, with unknown keys rejected, and the parse that turns a
//! syntax or type error into one line naming the file, line and key. `designs/README.md` is the
//! user's description of this format; keep the two in step.

use super::StudyError;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A whole study file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Name, title, description, seed.
    pub study: StudyMeta,
    /// The array.
    pub design: DesignSpec,
    /// The factors, in order (`[[factor]]` tables).
    #[serde(rename = "factor")]
    pub factors: Vec<FactorSpec>,
    /// Where the response comes from.
    pub response: ResponseSpec,
    /// Model settings for what no factor sets.
    #[serde(default)]
    pub model: ModelSpec,
    /// Analysis options.
    #[serde(default)]
    pub analysis: AnalysisSpec,
    /// Extra outputs.
    #[serde(default)]
    pub outputs: OutputSpec,
    /// Published figures to check against the data.
    pub check: Option<CheckSpec>,
}

/// `[study]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyMeta {
    /// Name (defaults to the file stem); names the default report folder.
    pub name: Option<String>,
    /// Title of the report.
    pub title: String,
    /// A paragraph for the report.
    #[serde(default)]
    pub description: String,
    /// Seed for anything random (recorded in the report).
    pub seed: Option<u64>,
}

/// `[design]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The kind of design (default `array`).
    #[serde(default)]
    pub kind: DesignKind,
    /// For `array`: a catalogue name (`L9`, `L18`, ...), `auto` (smallest that fits) or `full`
    /// (full factorial).
    pub array: Option<String>,
    /// Two-factor interactions to estimate, e.g. `[["nose", "velocity_m_s"]]`.
    #[serde(default)]
    pub interactions: Vec<[String; 2]>,
    /// For `fractional` and `optimal`: the run count (a fraction: a power of 2).
    pub runs: Option<usize>,
    /// For `fractional`: generators over the factor letters (`"D = ABC"`), instead of `runs`.
    pub generators: Option<Vec<String>>,
    /// For `fractional`: the least resolution accepted.
    pub resolution: Option<usize>,
    /// For `fractional`, `ccd`, `bbd`: centre runs (a fraction: default 0).
    pub center: Option<usize>,
    /// For `ccd`: the axial distance, `rotatable` (default), `face`, `orthogonal` or a number.
    pub alpha: Option<AlphaSpec>,
    /// For `ccd`: whether the factors' low/high levels are the cube points (`cube`, default) or
    /// the axial points (`axial`).
    pub levels_at: Option<LevelsAt>,
    /// For `optimal`: `d` (default) or `i`.
    pub criterion: Option<crate::design::optimal::Criterion>,
    /// For `optimal`: exclusions (`"nose=aluminium & velocity_m_s>900"`), any match excludes.
    #[serde(default)]
    pub exclude: Vec<String>,
    /// For `optimal`: random starts of the exchange (default 20).
    pub starts: Option<usize>,
    /// For `fractional` (2^q blocks) and `ccd` (2: the factorial and axial blocks): blocks.
    pub blocks: Option<usize>,
    /// For `fractional`: `full` (every sign reversed) or a factor name (its signs reversed).
    pub fold_over: Option<String>,
    /// For `fractional` with `fold_over`: whether the folded half is fired as its own block
    /// (default true).
    pub fold_over_block: Option<bool>,
}

/// The kinds of design a study can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DesignKind {
    /// A catalogue orthogonal array, `auto` or `full` (the `array` key).
    #[default]
    Array,
    /// A regular two-level fraction 2^(k-p).
    Fractional,
    /// A central composite design.
    Ccd,
    /// A Box-Behnken design.
    Bbd,
    /// A D- or I-optimal exact design from the candidate set of the levels.
    Optimal,
    /// A definitive screening design.
    Dsd,
}

impl DesignKind {
    /// The kind as the study file writes it.
    pub fn name(self) -> &'static str {
        match self {
            DesignKind::Array => "array",
            DesignKind::Fractional => "fractional",
            DesignKind::Ccd => "ccd",
            DesignKind::Bbd => "bbd",
            DesignKind::Optimal => "optimal",
            DesignKind::Dsd => "dsd",
        }
    }
}

/// A CCD's axial distance: a named choice or a number.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum AlphaSpec {
    /// `rotatable`, `face` or `orthogonal`.
    Named(String),
    /// The distance in coded units.
    Value(f64),
}

/// What a CCD factor's two levels are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LevelsAt {
    /// Low and high are the cube points (coded -1 and +1).
    Cube,
    /// Low and high are the axial points (coded -alpha and +alpha).
    Axial,
}

/// A level as written: text or a number.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum LevelValue {
    /// A text level.
    Text(String),
    /// An integer level.
    Int(i64),
    /// A real level.
    Real(f64),
}

impl LevelValue {
    /// The level as text (numbers in their shortest form).
    pub fn label(&self) -> String {
        match self {
            LevelValue::Text(s) => s.clone(),
            LevelValue::Int(i) => i.to_string(),
            LevelValue::Real(x) => format!("{x}"),
        }
    }
}

/// What a factor's levels mean to the penetration model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModelRole {
    /// Nose shape names (flat, hemispherical, ogive, conical).
    Nose,
    /// Projectile material names (35CrMnSi, aluminium, tungsten).
    Material,
    /// Impact velocity, m/s.
    VelocityMS,
    /// Projectile diameter, mm.
    DiameterMm,
}

/// One `[[factor]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FactorSpec {
    /// Factor name (with unit where it has one, e.g. `velocity_m_s`).
    pub name: String,
    /// Level values, in level order.
    pub levels: Vec<LevelValue>,
    /// What the levels mean to the model (needed when the response comes from the model).
    pub model: Option<ModelRole>,
    /// The data column whose values are this factor's levels (defaults to the name).
    pub column: Option<String>,
}

/// Where the response comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ResponseSource {
    /// The model's critical ricochet obliquity for each run.
    ModelCriticalAngle,
    /// A measured column of a data file, matched to runs by the factor columns.
    Column,
    /// Critical obliquity estimated per run from shot outcomes (logit or probit).
    Outcomes,
    /// Impact velocity of each shot from a foil-screen timer log (the data stage's checks apply;
    /// rejected records are listed in the report's warnings).
    Velocity,
}

/// What a study does with a data row that matches no run (`unmatched` under `[response]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Unmatched {
    /// Stop with an error naming the row (the default).
    #[default]
    Error,
    /// Leave the row out and list it in the report's warnings.
    Warn,
}

/// `[response]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResponseSpec {
    /// The source.
    pub source: ResponseSource,
    /// Response name for the report (defaults by source).
    pub name: Option<String>,
    /// Unit (defaults to `deg` for angles).
    pub unit: Option<String>,
    /// Data file (CSV or Parquet), relative to the study file.
    pub data: Option<String>,
    /// For `column`: the response column.
    pub column: Option<String>,
    /// For `outcomes`: the obliquity column (default `obliquity_deg`).
    pub obliquity_column: Option<String>,
    /// For `outcomes`: the outcome column (default `outcome`).
    pub outcome_column: Option<String>,
    /// For `outcomes`: `logit` (default) or `probit`.
    pub link: Option<String>,
    /// A data row that matches no run: `error` (default) or `warn` (left out, listed in the
    /// report's warnings with its line and reason).
    #[serde(default)]
    pub unmatched: Unmatched,
    /// For `velocity`: how the timer log is read and checked, the options of `ricochet
    /// velocity` (`[response.log]`: `map`, `drag`, `cd`, `v_min_m_s`, ...); paths relative to
    /// the study file.
    pub log: Option<crate::data::settings::LogSettings>,
}

/// `[model]`: values used where no factor gives them.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Parameter-set file (TOML) relative to the study file; default: the calibrated set.
    pub params: Option<String>,
    /// Nose when no factor sets it (default ogive).
    pub nose: Option<String>,
    /// Material when no factor sets it (default 35CrMnSi).
    pub material: Option<String>,
    /// Velocity when no factor sets it, m/s (default 900).
    pub velocity_m_s: Option<f64>,
    /// Diameter when no factor sets it, mm (default 10, the paper's).
    pub diameter_mm: Option<f64>,
}

/// `[analysis]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// `larger` (default) or `smaller`: which direction is better, for the best level.
    #[serde(default = "default_goal")]
    pub goal: String,
    /// S/N ratio: `larger-the-better`, `smaller-the-better`, `nominal-i`, `nominal-ii`.
    pub sn: Option<String>,
    /// Terms to pool into the error, by name (a second, pooled ANOVA table).
    #[serde(default)]
    pub pool: Vec<String>,
    /// Pool by the automatic rule instead.
    #[serde(default)]
    pub pool_auto: bool,
    /// Confidence level of every interval (default 0.95).
    #[serde(default = "default_level")]
    pub level: f64,
    /// Regression of the response on a numeric factor.
    pub regression: Option<RegressionSpec>,
}

impl Default for AnalysisSpec {
    fn default() -> Self {
        Self {
            goal: default_goal(),
            sn: None,
            pool: Vec::new(),
            pool_auto: false,
            level: default_level(),
            regression: None,
        }
    }
}

fn default_goal() -> String {
    "larger".into()
}
fn default_level() -> f64 {
    0.95
}
fn default_degree() -> usize {
    1
}
fn default_true() -> bool {
    true
}

/// `[analysis.regression]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegressionSpec {
    /// The numeric factor to regress on.
    pub x: String,
    /// Polynomial degree (default 1).
    #[serde(default = "default_degree")]
    pub degree: usize,
    /// Fit an intercept (default true).
    #[serde(default = "default_true")]
    pub intercept: bool,
    /// x values to predict at, with intervals.
    #[serde(default)]
    pub predict: Vec<f64>,
}

/// `[outputs]`.
#[derive(Debug, Clone, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Report folder, relative to the working directory (default `reports/NAME`).
    pub dir: Option<String>,
    /// A sweep of nose-tip trajectories through the model.
    pub trajectories: Option<TrajectorySpec>,
    /// Critical angle against velocity for several noses through the model.
    pub critical_curves: Option<CurvesSpec>,
}

/// `[outputs.trajectories]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Nose name.
    pub nose: String,
    /// Material name.
    pub material: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Obliquities to sweep, degrees.
    pub obliquity_deg: Vec<f64>,
}

/// `[outputs.critical_curves]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurvesSpec {
    /// Nose names, one curve each.
    pub noses: Vec<String>,
    /// Material name.
    pub material: String,
    /// Velocities, m/s.
    pub velocities_m_s: Vec<f64>,
    /// Published ranges to overlay: a CSV with `nose, velocity_m_s, low_deg, high_deg`.
    pub ranges: Option<String>,
    /// Legend name of the ranges.
    pub ranges_label: Option<String>,
    /// Published points to overlay: a CSV with `nose, velocity_m_s, critical_obliquity_deg`.
    pub points: Option<String>,
    /// Legend name of the points.
    pub points_label: Option<String>,
}

/// `[check]`: published figures held against the data.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckSpec {
    /// Where the published figures come from.
    pub source: String,
    /// Published level sums, one entry per factor.
    #[serde(default)]
    pub level_sums: Vec<LevelSumsSpec>,
    /// A published polynomial and the data it claims to fit.
    pub polynomial: Option<PolynomialSpec>,
    /// Pairs of published series to compare at nearly equal x.
    #[serde(default)]
    pub compare: Vec<CompareSpec>,
}

/// `[[check.level_sums]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelSumsSpec {
    /// Factor name.
    pub factor: String,
    /// The printed sums, in level order, as printed (text keeps the printed precision).
    pub published: Vec<LevelValue>,
}

/// `[check.polynomial]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolynomialSpec {
    /// The data it was fitted to.
    pub series: SeriesSpec,
    /// Published coefficients, constant first.
    pub published: Vec<f64>,
}

/// A series read from a data file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesSpec {
    /// Legend name, e.g. "Table 7 (model)".
    pub label: String,
    /// Data file, relative to the study file.
    pub data: String,
    /// x column.
    pub x: String,
    /// y column.
    pub y: String,
    /// Keep only rows whose columns hold these values.
    #[serde(default)]
    pub filter: BTreeMap<String, String>,
}

/// `[[check.compare]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareSpec {
    /// Title of the comparison.
    pub title: String,
    /// Series A.
    pub a: SeriesSpec,
    /// Series B, each of its points paired with A at the same x (A interpolated linearly).
    pub b: SeriesSpec,
}

/// 1-based line of byte offset `pos` in `text`.
pub fn line_at(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())].matches('\n').count() + 1
}

/// The first line holding `needle` (used to point at a key or value that failed a later check).
pub fn line_of(text: &str, needle: &str) -> Option<usize> {
    text.find(needle).map(|p| line_at(text, p))
}

/// Parses study text; errors name the file, the line and the key.
pub fn parse(text: &str, origin: &Path) -> Result<StudySpec, StudyError> {
    let spec = toml::from_str::<StudySpec>(text).map_err(|e| {
        let line = e.span().map(|s| line_at(text, s.start));
        StudyError::Parse {
            path: origin.to_path_buf(),
            line,
            message: e.message().trim().replace('\n', " "),
        }
    })?;
    let invalid = |key: &str, message: String| StudyError::Invalid {
        path: origin.to_path_buf(),
        line: key_line(text, key),
        key: key.to_string(),
        message,
    };
    if let Some(name) = &spec.study.name {
        if let Err(why) = check_folder_name(name) {
            return Err(invalid("study.name", format!("{name:?} {why}; the name becomes the report folder reports/NAME, so it must be one plain folder name")));
        }
    }
    if let Some(dir) = &spec.outputs.dir {
        if let Err(why) = check_reports_dir(dir) {
            return Err(invalid("outputs.dir", format!("{dir:?} {why}; a study writes its report under reports/ (give --out for a folder elsewhere)")));
        }
    }
    Ok(spec)
}

/// Longest study name: a report folder's name needs room for its temporary siblings.
pub const MAX_NAME_BYTES: usize = 200;

/// Checks that `name` is one plain path component: not empty, `.` or `..`, no `/` or `\`, no
/// NUL or other control character, at most [`MAX_NAME_BYTES`] bytes. Says what is wrong.
pub fn check_folder_name(name: &str) -> Result<(), &'static str> {
    if name.is_empty() {
        Err("is empty")
    } else if name == "." || name == ".." {
        Err("names the current or the parent folder")
    } else if name.contains(['/', '\\']) {
        Err("holds a path separator (/ or \\)")
    } else if name.chars().any(char::is_control) {
        Err("holds a control character (NUL, a line break, ...)")
    } else if name.len() > MAX_NAME_BYTES {
        Err("is longer than 200 bytes")
    } else {
        Ok(())
    }
}

/// Checks that an `[outputs] dir` stays under `reports/` as written: relative, its first
/// component `reports` (a leading `./` allowed), then at least one folder, each a plain name.
pub fn check_reports_dir(dir: &str) -> Result<(), &'static str> {
    use std::path::Component;
    if dir.chars().any(char::is_control) || dir.contains('\\') {
        return Err("holds a control character or a backslash");
    }
    let p = Path::new(dir);
    if p.is_absolute() {
        return Err("is an absolute path");
    }
    let mut parts = Vec::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::Normal(n) => parts.push(n.to_string_lossy().into_owned()),
            _ => return Err("leaves its folder (`..`) or starts at a root"),
        }
    }
    if parts.first().map(String::as_str) != Some("reports") {
        return Err("is not under reports/");
    }
    if parts.len() < 2 {
        return Err("is reports/ itself, not a folder in it");
    }
    if parts.iter().any(|n| check_folder_name(n).is_err()) {
        return Err("holds a folder name that is not a plain name");
    }
    Ok(())
}

/// The line of `key` (`table.key`, e.g. `study.name`) in study text: the first line in the
/// `[table]` section that assigns the key (`None` when no line does).
pub fn key_line(text: &str, key: &str) -> Option<usize> {
    let (table, leaf) = key.rsplit_once('.').unwrap_or(("", key));
    let mut section = String::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            section = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            continue;
        }
        if section == table {
            if let Some(rest) = t.strip_prefix(leaf) {
                if rest.trim_start().starts_with('=') {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folder_names_are_one_plain_component() {
        for ok in ["xue2016-l9", "t6 v1.2", ".hidden", "ünïcode"] {
            assert_eq!(check_folder_name(ok), Ok(()), "{ok}");
        }
        for bad in [
            "",
            ".",
            "..",
            "a/b",
            "/abs",
            "a\\b",
            "a\0b",
            "bell\u{7}",
            "new\nline",
        ] {
            assert!(check_folder_name(bad).is_err(), "{bad:?}");
        }
        assert!(check_folder_name(&"x".repeat(201)).is_err());
        assert!(check_folder_name(&"x".repeat(200)).is_ok());
    }

    #[test]
    fn outputs_dirs_stay_under_reports() {
        for ok in ["reports/a", "./reports/a/b", "reports/a/"] {
            assert_eq!(check_reports_dir(ok), Ok(()), "{ok}");
        }
        for bad in [
            "",
            "reports",
            "reports/",
            "../x",
            "/tmp/x",
            "reports/../x",
            "reports/a/../../x",
            "x/reports/a",
            "./x",
            "reports\\..\\x",
        ] {
            assert!(check_reports_dir(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn key_line_finds_the_key_in_its_table() {
        let t = "[study]\ntitle = \"name = x\"\nname   = \"n\"\n[[factor]]\nname = \"f\"\n[outputs]\ndir = \"d\"\n";
        assert_eq!(key_line(t, "study.name"), Some(3));
        assert_eq!(key_line(t, "outputs.dir"), Some(7));
        assert_eq!(key_line(t, "factor.name"), Some(5));
    }
}
