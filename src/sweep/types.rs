//! The resolved sweep: the model inputs a grid axis or a scatter can name, the values of a cell
//! or a sample, the scatter distributions, and [`Sweep`], the checked spec that the runner, the
//! merge and the report share. Its canonical JSON is hashed (SHA-256) into the spec hash every
//! part carries. Parsing and checking the TOML file is [`super::spec`]'s.

use crate::model::ModelParams;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// A normal or lognormal scatter must keep this many standard deviations inside the model's
/// domain for every cell (a draw beyond it is then a 2e-9 event per draw, and an error).
pub const DOMAIN_SIGMAS: f64 = 6.0;

/// What a sweep keeps: every sample, or per-cell summaries only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Keep {
    /// One row per sample.
    #[default]
    Samples,
    /// One row per cell.
    Summary,
}

/// A model input a grid axis or a scatter can name, in the canonical order of the cell index
/// (the last one, obliquity, varies fastest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Input {
    /// Nose shape name.
    #[serde(rename = "nose")]
    Nose,
    /// Projectile material name.
    #[serde(rename = "material")]
    Material,
    /// Shank diameter, mm.
    #[serde(rename = "diameter_mm")]
    DiameterMm,
    /// Projectile mass, g.
    #[serde(rename = "mass_g")]
    MassG,
    /// Target unconfined compressive strength, MPa.
    #[serde(rename = "target_fc_mpa")]
    TargetFcMpa,
    /// Target density, kg/m^3.
    #[serde(rename = "target_density_kg_m3")]
    TargetDensityKgM3,
    /// Yaw at impact, deg.
    #[serde(rename = "yaw_deg")]
    YawDeg,
    /// Impact velocity, m/s.
    #[serde(rename = "velocity_m_s")]
    VelocityMS,
    /// Obliquity from the target normal, deg.
    #[serde(rename = "obliquity_deg")]
    ObliquityDeg,
}

impl Input {
    /// Every input, in canonical order.
    pub const ALL: [Input; 9] = [
        Input::Nose,
        Input::Material,
        Input::DiameterMm,
        Input::MassG,
        Input::TargetFcMpa,
        Input::TargetDensityKgM3,
        Input::YawDeg,
        Input::VelocityMS,
        Input::ObliquityDeg,
    ];

    /// The key (and column) name.
    pub fn name(self) -> &'static str {
        match self {
            Input::Nose => "nose",
            Input::Material => "material",
            Input::DiameterMm => "diameter_mm",
            Input::MassG => "mass_g",
            Input::TargetFcMpa => "target_fc_mpa",
            Input::TargetDensityKgM3 => "target_density_kg_m3",
            Input::YawDeg => "yaw_deg",
            Input::VelocityMS => "velocity_m_s",
            Input::ObliquityDeg => "obliquity_deg",
        }
    }

    /// Whether the input is text (nose, material) rather than a number.
    pub fn is_text(self) -> bool {
        matches!(self, Input::Nose | Input::Material)
    }
}

/// A grid level: a name or a number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Level {
    /// A number.
    Num(f64),
    /// A name.
    Text(String),
}

impl Level {
    /// The level as a number (None for a name).
    pub fn num(&self) -> Option<f64> {
        match self {
            Level::Num(x) => Some(*x),
            Level::Text(_) => None,
        }
    }
}

/// The values of every input for one cell or one sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// Nose name (default shape parameters).
    pub nose: String,
    /// Material name.
    pub material: String,
    /// Diameter, mm.
    pub diameter_mm: f64,
    /// Mass, g; None: the paper's 80 g steel body's length in the material.
    pub mass_g: Option<f64>,
    /// Target strength, MPa (S from Forrestal's fit).
    pub target_fc_mpa: f64,
    /// Target density, kg/m^3.
    pub target_density_kg_m3: f64,
    /// Yaw at impact, deg.
    pub yaw_deg: f64,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Obliquity, deg.
    pub obliquity_deg: f64,
}

impl Inputs {
    /// The value of a numeric input (None for text inputs and an unset mass).
    pub fn get(&self, input: Input) -> Option<f64> {
        match input {
            Input::Nose | Input::Material => None,
            Input::DiameterMm => Some(self.diameter_mm),
            Input::MassG => self.mass_g,
            Input::TargetFcMpa => Some(self.target_fc_mpa),
            Input::TargetDensityKgM3 => Some(self.target_density_kg_m3),
            Input::YawDeg => Some(self.yaw_deg),
            Input::VelocityMS => Some(self.velocity_m_s),
            Input::ObliquityDeg => Some(self.obliquity_deg),
        }
    }

    /// Sets a numeric input (text inputs are left alone).
    pub fn set(&mut self, input: Input, value: f64) {
        match input {
            Input::Nose | Input::Material => {}
            Input::DiameterMm => self.diameter_mm = value,
            Input::MassG => self.mass_g = Some(value),
            Input::TargetFcMpa => self.target_fc_mpa = value,
            Input::TargetDensityKgM3 => self.target_density_kg_m3 = value,
            Input::YawDeg => self.yaw_deg = value,
            Input::VelocityMS => self.velocity_m_s = value,
            Input::ObliquityDeg => self.obliquity_deg = value,
        }
    }

    /// Sets an input from a grid level.
    pub fn set_level(&mut self, input: Input, level: &Level) {
        match (input, level) {
            (Input::Nose, Level::Text(s)) => self.nose = s.clone(),
            (Input::Material, Level::Text(s)) => self.material = s.clone(),
            (i, Level::Num(x)) => self.set(i, *x),
            _ => {}
        }
    }
}

/// The scatter of one input around its cell value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "lowercase", deny_unknown_fields)]
pub enum Distribution {
    /// value = nominal + sd z, z standard normal.
    Normal {
        /// Standard deviation, in the input's unit.
        sd: f64,
    },
    /// value = nominal exp(sigma z): the nominal is the median, sigma about the coefficient of
    /// variation when small.
    Lognormal {
        /// Standard deviation of the logarithm.
        sigma: f64,
    },
    /// value = nominal + half_width (2u - 1), u uniform on (0, 1).
    Uniform {
        /// Half the width of the interval, in the input's unit.
        half_width: f64,
    },
}

impl Distribution {
    /// The draw for a standard normal `z` and a uniform `u` (each distribution uses one).
    pub fn apply(&self, nominal: f64, z: f64, u: f64) -> f64 {
        match *self {
            Distribution::Normal { sd } => nominal + sd * z,
            Distribution::Lognormal { sigma } => nominal * (sigma * z).exp(),
            Distribution::Uniform { half_width } => nominal + half_width * (2.0 * u - 1.0),
        }
    }

    /// The interval a draw stays in for the domain check: +-6 sd, exp(+-6 sigma), the interval.
    pub fn extremes(&self, nominal: f64) -> [f64; 2] {
        let k = DOMAIN_SIGMAS;
        match *self {
            Distribution::Normal { sd } => [nominal - k * sd, nominal + k * sd],
            Distribution::Lognormal { sigma } => {
                [nominal * (-k * sigma).exp(), nominal * (k * sigma).exp()]
            }
            Distribution::Uniform { half_width } => [nominal - half_width, nominal + half_width],
        }
    }

    /// A one-line description ("normal, sd 1.5").
    pub fn describe(&self) -> String {
        match *self {
            Distribution::Normal { sd } => format!("normal, sd {sd}"),
            Distribution::Lognormal { sigma } => {
                format!("lognormal, sigma {sigma} (median at the cell value)")
            }
            Distribution::Uniform { half_width } => format!("uniform, +-{half_width}"),
        }
    }
}

/// A grid axis: an input and its levels, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The input.
    pub input: Input,
    /// Its levels.
    pub levels: Vec<Level>,
}

/// A scattered input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scatter {
    /// The input.
    pub input: Input,
    /// Its distribution around the cell value.
    pub distribution: Distribution,
}

/// A resolved, checked sweep: what every part, the merge and the report agree on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// Name (file stem by default).
    pub name: String,
    /// Title of the report.
    pub title: String,
    /// A paragraph for the report.
    pub description: String,
    /// Seed of the random streams.
    pub seed: u64,
    /// Samples per cell (after `--samples`).
    pub samples: u64,
    /// What to keep.
    pub keep: Keep,
    /// Values of the inputs no axis sets.
    pub base: Inputs,
    /// Grid axes, in canonical input order.
    pub axes: Vec<Axis>,
    /// Scattered inputs, in canonical input order.
    pub scatter: Vec<Scatter>,
    /// The model parameter set (its whole content, so the hash changes with it).
    pub params: ModelParams,
    /// Where the parameter set came from (a path, or the shipped default).
    pub params_origin: String,
}

impl Sweep {
    /// Number of grid cells.
    pub fn cells(&self) -> u64 {
        self.axes.iter().map(|a| a.levels.len() as u64).product()
    }

    /// Level index of every axis for cell `c` (row-major, last axis fastest).
    pub fn level_indices(&self, cell: u64) -> Vec<usize> {
        let mut rest = cell;
        let mut idx = vec![0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.levels.len() as u64;
            idx[k] = (rest % n) as usize;
            rest /= n;
        }
        idx
    }

    /// The nominal inputs of cell `c`.
    pub fn cell_inputs(&self, cell: u64) -> Inputs {
        let mut inp = self.base.clone();
        for (a, &i) in self.axes.iter().zip(&self.level_indices(cell)) {
            inp.set_level(a.input, &a.levels[i]);
        }
        inp
    }

    /// The axis of `input`, when it is on the grid.
    pub fn axis(&self, input: Input) -> Option<&Axis> {
        self.axes.iter().find(|a| a.input == input)
    }

    /// Canonical JSON of the sweep (what the hash covers and the parts carry).
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).expect("a sweep serialises to JSON")
    }

    /// SHA-256 of the canonical JSON, lower-case hex.
    pub fn hash(&self) -> String {
        let digest = Sha256::digest(self.canonical_json().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// Reads a sweep back from its canonical JSON (a part's or a result's metadata).
    pub fn from_json(text: &str) -> Result<Sweep, serde_json::Error> {
        serde_json::from_str(text)
    }
}
