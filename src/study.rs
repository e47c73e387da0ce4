//! A study: the TOML file that names factors, levels, the array, where the responses come from
//! and how to analyse them ([`spec`], documented for users in `designs/README.md`), and the
//! pipeline that joins the stages: design -> responses (model or data) -> statistics -> a
//! [`crate::report::Report`]. Writing the report folder is the caller's (`ricochet run`).
//!
//! ```no_run
//! use ricochet::study::{self, Study};
//! let s = Study::embedded_default();
//! let report = study::run(&s, &study::RunOptions { jobs: None, quiet: true }).unwrap();
//! println!("{}", report.headline);
//! ```

mod analysis;
mod check;
mod design_kinds;
mod extras;
mod ranking;
mod resolve;
mod responses;
pub mod spec;
mod surface;
mod taguchi;

use crate::report::{self, Report};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub use design_kinds::{DesignModel, FactorCoding, Term};
pub use resolve::{plan, Plan, ResolvedFactor};

/// Name of the embedded default study.
pub const DEFAULT_NAME: &str = "xue2016-l9";
/// The embedded default study (`designs/xue2016-l9.toml`), run by `ricochet run` with no file.
pub const DEFAULT_TEXT: &str = include_str!("../designs/xue2016-l9.toml");

/// Data files the embedded default study names, shipped inside the binary so that
/// `ricochet run` works from any folder: (path as written in the study, contents).
const EMBEDDED_DATA: [(&str, &str); 2] = [
    (
        "../datasets/paper_table4_simulated_ranges.csv",
        include_str!("../datasets/paper_table4_simulated_ranges.csv"),
    ),
    (
        "../datasets/paper_table1_critical_angles.csv",
        include_str!("../datasets/paper_table1_critical_angles.csv"),
    ),
];

/// Errors of a study; each names the study file and, where it applies, the line and key or the
/// data file, line and column.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The file cannot be read.
    #[error("{path}: cannot read the study file: {source}")]
    Read {
        /// The study file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, or a value of the wrong type.
    #[error("{}: {}{message}", path.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Parse {
        /// The study file.
        path: PathBuf,
        /// The line, when known.
        line: Option<usize>,
        /// What was wrong, naming the key.
        message: String,
    },
    /// A value that parses but cannot be used (unknown factor, no array fits, ...).
    #[error("{}: {}key `{key}`: {message}", path.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Invalid {
        /// The study file.
        path: PathBuf,
        /// The line, when known.
        line: Option<usize>,
        /// The key concerned.
        key: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A data file that is missing, unreadable or lacks what the study needs.
    #[error("{0}")]
    Data(String),
    /// The model failed on a run.
    #[error("model: {0}")]
    Model(String),
    /// The statistics engine refused the data.
    #[error("statistics: {0}")]
    Stats(String),
    /// A data file that cannot be read (file, line and column in the message).
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// The data stage refused or failed on a file (a log, a column map, a join).
    #[error(transparent)]
    DataStage(#[from] crate::data::DataError),
    /// The model refused or failed (a parameter set, a run outside its domain).
    #[error("model: {0}")]
    ModelStage(#[from] crate::model::ModelError),
    /// The model refused or failed on one run or figure (`context` says which).
    #[error("model: {context}: {source}")]
    ModelAt {
        /// The run or figure, in words ("run 3", "trajectory at 60 deg").
        context: String,
        /// The model's error.
        source: crate::model::ModelError,
    },
    /// A measured column that the factorial reader refuses (file, line and column named).
    #[error(transparent)]
    Factorial(#[from] crate::stats::factorial::FactorialError),
    /// The statistics engine refused the data.
    #[error("statistics: {0}")]
    Statistics(#[from] crate::stats::StatsError),
    /// Drawing the report failed.
    #[error(transparent)]
    Report(#[from] report::ReportError),
    /// An error of a later stage (model, data, statistics, figures), tied to the study file and
    /// the key whose work raised it; its kind is that of the stage's error.
    #[error("{}: {}key `{key}`: {source}", path.display(), line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    At {
        /// The study file.
        path: PathBuf,
        /// The line of the key, when the file has it.
        line: Option<usize>,
        /// The study key (`response`, `analysis.regression`, `outputs.trajectories`, ...).
        key: String,
        /// The stage's error.
        source: Box<StudyError>,
    },
}

impl StudyError {
    /// A model error on one run or figure, keeping its type.
    pub fn model_at(context: impl Into<String>) -> impl FnOnce(crate::model::ModelError) -> Self {
        let context = context.into();
        move |source| StudyError::ModelAt { context, source }
    }

    /// Ties a stage's error to the study file and `key` (its line found from `needle`); errors
    /// that already name the study file pass unchanged.
    pub(crate) fn at_key(self, study: &Study, key: &str, needle: &str) -> StudyError {
        match self {
            StudyError::Read { .. }
            | StudyError::Parse { .. }
            | StudyError::Invalid { .. }
            | StudyError::At { .. } => self,
            other => StudyError::At {
                path: study.origin.clone(),
                line: spec::line_of(&study.text, needle),
                key: key.to_string(),
                source: Box::new(other),
            },
        }
    }

    /// Whether the error is the user's input (exit 2) rather than an internal failure, by its
    /// type ([`crate::error::Classify`]).
    pub fn is_input(&self) -> bool {
        use crate::error::{Classify, ErrorKind};
        self.kind() == ErrorKind::Input
    }
}

/// A loaded study: its parsed spec, its text (for line numbers and the hash) and where it came from.
#[derive(Debug, Clone)]
pub struct Study {
    /// The parsed file.
    pub spec: spec::StudySpec,
    /// The file's text.
    pub text: String,
    /// The file, or `embedded:NAME`.
    pub origin: PathBuf,
    /// Folder that relative data paths start from.
    pub base_dir: PathBuf,
    /// Study name: `[study] name`, else the file stem.
    pub name: String,
    /// Whether this is the embedded default (its data files come from the binary).
    pub embedded: bool,
}

impl Study {
    /// Reads and parses a study file.
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(path).map_err(|source| StudyError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "study".into());
        let base = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        Study::from_text(text, path.to_path_buf(), base, &stem)
    }

    /// Reads a study given on standard input (copied to `copy`): its data paths are relative to
    /// the working folder, its default name is `stdin`, and messages name it `<stdin>`.
    pub fn from_stdin(copy: &Path) -> Result<Study, StudyError> {
        let text = std::fs::read_to_string(copy).map_err(|source| StudyError::Read {
            path: PathBuf::from("<stdin>"),
            source,
        })?;
        Study::from_text(text, PathBuf::from("<stdin>"), PathBuf::from("."), "stdin")
    }

    /// Parses study text from `origin`, with data paths relative to `base_dir`.
    pub fn from_text(
        text: String,
        origin: PathBuf,
        base_dir: PathBuf,
        default_name: &str,
    ) -> Result<Study, StudyError> {
        let spec = spec::parse(&text, &origin)?;
        let name = spec
            .study
            .name
            .clone()
            .unwrap_or_else(|| default_name.to_string());
        Ok(Study {
            spec,
            text,
            origin,
            base_dir,
            name,
            embedded: false,
        })
    }

    /// The embedded default study; its data paths start from `designs/` under the working folder.
    pub fn embedded_default() -> Study {
        let mut s = Study::from_text(
            DEFAULT_TEXT.to_string(),
            PathBuf::from(format!("embedded:{DEFAULT_NAME}")),
            PathBuf::from("designs"),
            DEFAULT_NAME,
        )
        .expect("the embedded default study parses (tested)");
        s.embedded = true;
        s
    }

    /// The report folder: `[outputs] dir`, else `reports/NAME`.
    pub fn default_out_dir(&self) -> PathBuf {
        self.spec
            .outputs
            .dir
            .as_ref()
            .map(PathBuf::from)
            .unwrap_or_else(|| Path::new("reports").join(&self.name))
    }

    /// A data path from the study, resolved against the study's folder.
    pub(crate) fn data_path(&self, p: &str) -> PathBuf {
        let path = Path::new(p);
        if path.is_absolute() {
            path.to_path_buf()
        } else {
            self.base_dir.join(path)
        }
    }

    /// Reads a data file named in the study (`key` is the study key that names it), as text
    /// columns; a missing file is an error naming the key and its line.
    pub(crate) fn read_data(&self, key: &str, p: &str) -> Result<crate::table::Table, StudyError> {
        use crate::table::{read_csv_bytes, read_table, CsvOptions};
        let opts = CsvOptions { all_text: true };
        let path = self.data_path(p);
        if self.embedded && !path.is_file() {
            if let Some((_, text)) = EMBEDDED_DATA.iter().find(|(name, _)| *name == p) {
                return read_csv_bytes(&path, text.as_bytes().to_vec(), opts)
                    .map_err(StudyError::from);
            }
        }
        if !path.is_file() {
            return Err(self.invalid(
                key,
                &format!("\"{p}\""),
                format!("data file {} does not exist", path.display()),
            ));
        }
        read_table(&path, opts).map_err(StudyError::from)
    }

    /// An [`StudyError::Invalid`] pointing at the first line holding `needle`.
    pub(crate) fn invalid(
        &self,
        key: &str,
        needle: &str,
        message: impl Into<String>,
    ) -> StudyError {
        StudyError::Invalid {
            path: self.origin.clone(),
            line: spec::line_of(&self.text, needle),
            key: key.to_string(),
            message: message.into(),
        }
    }

    /// `value`, or the [`StudyError::Invalid`] of [`Study::invalid`] when the key is absent.
    pub(crate) fn required<'v, T>(
        &self,
        value: Option<&'v T>,
        key: &str,
        needle: &str,
        message: &str,
    ) -> Result<&'v T, StudyError> {
        value.ok_or_else(|| self.invalid(key, needle, message))
    }
}

/// Most worker threads a study runs on (`--jobs`): each holds a stack and a model; 100 000
/// exhausted the machine instead of failing.
pub const MAX_JOBS: usize = 256;

/// How to run a study.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads for the model rows (default: all cores).
    pub jobs: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
}

/// Writes the paths the report's text names relative to the study file's folder, as the study
/// file names them (`../datasets/log.csv`, not `designs/../datasets/log.csv`).
fn relative_to_study(study: &Study, rep: &mut Report) {
    let base = study.base_dir.display().to_string();
    if base.is_empty() || base == "." {
        return;
    }
    let prefix = format!("{base}/");
    let fix = |s: &mut String| {
        if s.contains(&prefix) {
            *s = s.replace(&prefix, "");
        }
    };
    rep.warnings.iter_mut().for_each(fix);
    fix(&mut rep.response.source);
    for row in &mut rep.design.rows {
        row.notes.iter_mut().for_each(fix);
    }
}

/// Runs the study: resolves the design, gets every run's response, analyses them and returns the
/// report (not yet written anywhere).
pub fn run(study: &Study, options: &RunOptions) -> Result<Report, StudyError> {
    let start = Instant::now();
    let jobs = options
        .jobs
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get().min(MAX_JOBS))
                .unwrap_or(1)
        })
        .max(1);
    if jobs > MAX_JOBS {
        return Err(StudyError::Model(format!(
            "{jobs} worker threads: expected at most {MAX_JOBS}"
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| StudyError::Model(format!("cannot start {jobs} worker threads: {e}")))?;
    check::check_limits(study)?;
    let plan = resolve::plan(study).map_err(|e| e.at_key(study, "design", "[design]"))?;
    let mut warnings = plan.warnings.clone();
    let obs = pool
        .install(|| responses::collect(study, &plan, options.quiet))
        .map_err(|e| e.at_key(study, "response", "[response]"))?;
    warnings.extend(obs.warnings.iter().cloned());
    let mut rep = analysis::analyse(study, &plan, &obs)
        .map_err(|e| e.at_key(study, "analysis", "[analysis]"))?;
    rep.warnings.splice(0..0, warnings);
    if let Some(c) = &study.spec.check {
        let (pc, w) =
            check::check(study, &plan, &obs, c).map_err(|e| e.at_key(study, "check", "[check]"))?;
        rep.paper_check = Some(pc);
        rep.warnings.extend(w);
    }
    pool.install(|| extras::add(study, &mut rep, options.quiet))
        .map_err(|e| e.at_key(study, "outputs", "[outputs"))?;
    relative_to_study(study, &mut rep);
    rep.schema = report::SCHEMA.to_string();
    rep.run = report::RunInfo {
        study: study.name.clone(),
        title: study.spec.study.title.clone(),
        description: study.spec.study.description.clone(),
        study_file: study.origin.display().to_string(),
        study_sha256: Sha256::digest(study.text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect(),
        ricochet_version: env!("CARGO_PKG_VERSION").to_string(),
        seed: study.spec.study.seed,
        jobs,
        elapsed_s: start.elapsed().as_secs_f64(),
    };
    Ok(rep)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_default_parses() {
        let s = Study::embedded_default();
        assert_eq!(s.name, DEFAULT_NAME);
        assert!(s.spec.factors.len() >= 3);
    }

    fn parse(text: &str) -> Result<Study, StudyError> {
        Study::from_text(
            text.to_string(),
            PathBuf::from("t.toml"),
            PathBuf::from("."),
            "t",
        )
    }

    #[test]
    fn unknown_key_names_line_and_key() {
        let t = "[study]\ntitle = \"x\"\n[design]\narray = \"L9\"\nbogus = 1\n[[factor]]\nname=\"a\"\nlevels=[1,2]\n[response]\nsource=\"column\"\n";
        let e = parse(t).unwrap_err().to_string();
        assert!(e.starts_with("t.toml: line 5: "), "{e}");
        assert!(e.contains("bogus"), "{e}");
    }

    #[test]
    fn bad_value_names_line() {
        let t = "[study]\ntitle = \"x\"\n[design]\narray = \"L9\"\n[[factor]]\nname=\"a\"\nlevels=[1,2]\n[response]\nsource=\"telepathy\"\n";
        let e = parse(t).unwrap_err().to_string();
        assert!(e.contains("line 9"), "{e}");
        assert!(e.contains("telepathy") || e.contains("variant"), "{e}");
    }
}
