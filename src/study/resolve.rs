//! Turning the study's factors and array choice into runs: which array, which column each
//! factor takes, and every run's factor levels. Checks names and levels, pointing at the line.
//! Also where a run writes its report ([`Study::report_dir`], never outside `reports/` unless
//! the command line says so) and which files it reads ([`Study::input_files`]).

use super::spec::{self, ModelRole, ResponseSource};
use super::{Study, StudyError};
use crate::design::{assign, catalogue};
use std::path::{Path, PathBuf};

impl Study {
    /// The report folder of a run: `out` when the command line gives one (anywhere), else the
    /// study's `[outputs] dir`, else `reports/NAME`. A folder from the study must stay under
    /// `reports/` (of the working folder) also once links are followed; the name must be one
    /// plain folder name.
    pub fn report_dir(&self, out: Option<&Path>) -> Result<PathBuf, StudyError> {
        // The name is recorded in the report whatever the folder; one taken from the file stem
        // is checked here (a `[study] name` was checked where it was parsed).
        spec::check_folder_name(&self.name).map_err(|why| {
            let what = format!("the study name (the file stem) {:?}", self.name);
            self.key_error("study.name", &what, why)
        })?;
        if let Some(o) = out {
            return Ok(o.to_path_buf());
        }
        let (key, dir) = match &self.spec.outputs.dir {
            Some(d) => {
                spec::check_reports_dir(d)
                    .map_err(|why| self.key_error("outputs.dir", &format!("{d:?}"), why))?;
                ("outputs.dir", PathBuf::from(d))
            }
            None => ("study.name", Path::new("reports").join(&self.name)),
        };
        let inside = match (
            crate::io::resolved_path(Path::new("reports")),
            crate::io::resolved_path(&dir),
        ) {
            (Ok(root), Ok(d)) => d.starts_with(&root) && d != root,
            _ => false,
        };
        if !inside {
            return Err(self.key_error(
                key,
                &format!("{:?}", dir.display().to_string()),
                "leads out of reports/ through a link",
            ));
        }
        Ok(dir)
    }

    fn key_error(&self, key: &str, value: &str, why: &str) -> StudyError {
        StudyError::Invalid {
            path: self.origin.clone(),
            line: spec::key_line(&self.text, key),
            key: key.to_string(),
            message: format!("{value} {why}; a study writes its report under reports/ (give --out for a folder elsewhere)"),
        }
    }

    /// The files a run of this study reads, each with the key that names it (the study file
    /// itself as "the study file"): the report folder must not hold any of them.
    pub fn input_files(&self) -> Vec<(String, PathBuf)> {
        let s = &self.spec;
        let mut v = Vec::new();
        if !self.embedded {
            v.push(("the study file".to_string(), self.origin.clone()));
        }
        let mut add = |key: &str, p: Option<&str>| {
            if let Some(p) = p {
                v.push((key.to_string(), self.data_path(p)));
            }
        };
        add("response.data", s.response.data.as_deref());
        add("model.params", s.model.params.as_deref());
        if let Some(c) = &s.outputs.critical_curves {
            add("outputs.critical_curves.ranges", c.ranges.as_deref());
            add("outputs.critical_curves.points", c.points.as_deref());
        }
        if let Some(c) = &s.check {
            if let Some(p) = &c.polynomial {
                add("check.polynomial.series.data", Some(&p.series.data));
            }
            for cmp in &c.compare {
                add("check.compare.a.data", Some(&cmp.a.data));
                add("check.compare.b.data", Some(&cmp.b.data));
            }
        }
        if let Some(map) = s.response.log.as_ref().and_then(|l| l.map.as_ref()) {
            v.push(("response.log.map".to_string(), self.base_dir.join(map)));
        }
        v
    }
}

/// Most levels a factor may list (a full factorial holds at most
/// [`MAX_FULL_FACTORIAL_RUNS`] runs, so more could never be run); 20 000 levels took minutes in
/// the duplicate check.
pub const MAX_FACTOR_LEVELS: usize = 10_000;
/// Most runs of a study's full factorial, checked on the product of the level counts before any
/// run is built.
pub const MAX_FULL_FACTORIAL_RUNS: usize = 10_000;

/// A factor after checking.
#[derive(Debug, Clone)]
pub struct ResolvedFactor {
    /// Name.
    pub name: String,
    /// Level labels.
    pub levels: Vec<String>,
    /// Meaning to the model.
    pub model: Option<ModelRole>,
    /// Data column that holds this factor's levels.
    pub column: String,
}

/// The resolved design.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Factors in study order.
    pub factors: Vec<ResolvedFactor>,
    /// Array name.
    pub array: String,
    /// How it was chosen.
    pub chosen: String,
    /// Column of each factor, 1-based.
    pub columns: Vec<usize>,
    /// Columns left for error, 1-based.
    pub error_columns: Vec<usize>,
    /// Level index (0-based) of each factor in each run.
    pub runs: Vec<Vec<usize>>,
    /// Requested interactions, as factor index pairs.
    pub interactions: Vec<(usize, usize)>,
    /// Notes about the design for the report.
    pub warnings: Vec<String>,
    /// For a design other than an orthogonal array: the design and the model it supports.
    pub model: Option<super::design_kinds::DesignModel>,
}

impl Plan {
    /// Index of the factor called `name`.
    pub fn factor_index(&self, name: &str) -> Option<usize> {
        self.factors.iter().position(|f| f.name == name)
    }
    /// The level label of factor `f` in run `r`.
    pub fn label(&self, r: usize, f: usize) -> &str {
        &self.factors[f].levels[self.runs[r][f]]
    }
    /// The runs of the run sheet: each run as often as the design repeats it (centre runs,
    /// a repeated optimal point), in standard order.
    pub fn sheet_runs(&self) -> Vec<Vec<usize>> {
        match &self.model {
            Some(m) => self
                .runs
                .iter()
                .zip(&m.replicates)
                .flat_map(|(r, &n)| std::iter::repeat_n(r.clone(), n))
                .collect(),
            None => self.runs.clone(),
        }
    }
}

fn factors(study: &Study) -> Result<Vec<ResolvedFactor>, StudyError> {
    let spec = &study.spec;
    if spec.factors.is_empty() {
        return Err(study.invalid(
            "factor",
            "[study]",
            "the study has no [[factor]] tables; expected at least one",
        ));
    }
    let mut out: Vec<ResolvedFactor> = Vec::new();
    for f in &spec.factors {
        let needle = format!("\"{}\"", f.name);
        if out.iter().any(|o| o.name == f.name) {
            return Err(study.invalid(
                "factor.name",
                &needle,
                format!("factor '{}' is declared twice", f.name),
            ));
        }
        let levels: Vec<String> = f.levels.iter().map(|l| l.label()).collect();
        if levels.len() < 2 {
            return Err(study.invalid(
                "factor.levels",
                &needle,
                format!(
                    "factor '{}' has {} level(s); expected at least 2",
                    f.name,
                    levels.len()
                ),
            ));
        }
        if levels.len() > MAX_FACTOR_LEVELS {
            return Err(study.invalid(
                "factor.levels",
                &needle,
                format!(
                    "factor '{}' has {} levels; expected at most {MAX_FACTOR_LEVELS}",
                    f.name,
                    levels.len()
                ),
            ));
        }
        let mut seen = std::collections::HashSet::new();
        for l in &levels {
            if !seen.insert(crate::data::join::level_key(l)) {
                return Err(study.invalid(
                    "factor.levels",
                    &needle,
                    format!("factor '{}' lists level '{l}' twice", f.name),
                ));
            }
        }
        if spec.response.source == ResponseSource::ModelCriticalAngle {
            let role = f.model.ok_or_else(|| {
                study.invalid("factor.model", &needle, format!("factor '{}' has no `model` key: with source = \"model-critical-angle\" every factor must say what its levels mean to the model (nose, material, velocity_m_s or diameter_mm)", f.name))
            })?;
            check_model_levels(study, &f.name, role, &levels)?;
            if out.iter().any(|o| o.model == Some(role)) {
                return Err(study.invalid(
                    "factor.model",
                    &needle,
                    format!("two factors set the same model input ({role:?})"),
                ));
            }
        }
        out.push(ResolvedFactor {
            name: f.name.clone(),
            levels,
            model: f.model,
            column: f.column.clone().unwrap_or_else(|| f.name.clone()),
        });
    }
    Ok(out)
}

fn check_model_levels(
    study: &Study,
    factor: &str,
    role: ModelRole,
    levels: &[String],
) -> Result<(), StudyError> {
    use crate::model::{Material, Nose};
    for l in levels {
        let bad = match role {
            ModelRole::Nose => Nose::from_name(l).err().map(|e| e.to_string()),
            ModelRole::Material => Material::from_name(l).err().map(|e| e.to_string()),
            ModelRole::VelocityMS | ModelRole::DiameterMm => match l.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => None,
                _ => Some(format!("level '{l}' is not a positive number")),
            },
        };
        if let Some(msg) = bad {
            return Err(study.invalid(
                "factor.levels",
                &format!("\"{factor}\""),
                format!("factor '{factor}': {msg}"),
            ));
        }
    }
    Ok(())
}

/// Resolves the design of `study`.
pub fn plan(study: &Study) -> Result<Plan, StudyError> {
    let factors = factors(study)?;
    let spec = &study.spec;
    let mut interactions = Vec::new();
    for pair in &spec.design.interactions {
        let mut idx = [0usize; 2];
        for (k, name) in pair.iter().enumerate() {
            idx[k] = factors
                .iter()
                .position(|f| &f.name == name)
                .ok_or_else(|| {
                    study.invalid(
                        "design.interactions",
                        &format!("\"{name}\""),
                        format!("unknown factor '{name}' (factors: {})", names(&factors)),
                    )
                })?;
        }
        if idx[0] == idx[1] {
            return Err(study.invalid(
                "design.interactions",
                &format!("\"{}\"", pair[0]),
                "an interaction needs two different factors",
            ));
        }
        interactions.push((idx[0], idx[1]));
    }
    super::design_kinds::check_keys(study)?;
    if spec.design.kind != super::spec::DesignKind::Array {
        let b = super::design_kinds::build(study, &factors, &interactions)?;
        return Ok(Plan {
            columns: (1..=b.factors.len()).collect(),
            factors: b.factors,
            array: b.array,
            chosen: format!("kind = \"{}\", named in the study", spec.design.kind.name()),
            error_columns: Vec::new(),
            runs: b.runs,
            interactions,
            warnings: b.warnings,
            model: Some(b.model),
        });
    }
    let array_text = spec.design.array.clone().unwrap_or_default();
    let array_key = array_text.trim().to_string();
    let needle = format!("\"{}\"", array_text);
    let level_counts: Vec<usize> = factors.iter().map(|f| f.levels.len()).collect();
    let mut warnings = Vec::new();
    let (array, chosen, columns, error_columns, runs) = if array_key.eq_ignore_ascii_case("full") {
        // The run count is checked before any run is built (it is the product of the counts).
        let count = level_counts
            .iter()
            .try_fold(1usize, |acc, &n| acc.checked_mul(n))
            .filter(|&n| n <= MAX_FULL_FACTORIAL_RUNS);
        let Some(_) = count else {
            return Err(study.invalid("design.array", &needle, format!("a full factorial of these factors ({}) has more than {MAX_FULL_FACTORIAL_RUNS} runs (use \"auto\" for an orthogonal array)", level_counts.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" x "))));
        };
        let runs = full_factorial(&level_counts);
        let name = format!(
            "full factorial {}",
            level_counts
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join("x")
        );
        (
            name,
            "full factorial, named in the study".to_string(),
            (1..=factors.len()).collect(),
            Vec::new(),
            runs,
        )
    } else {
        let dfs: Vec<assign::Factor> = factors
            .iter()
            .map(|f| assign::Factor {
                name: f.name.clone(),
                levels: f.levels.clone(),
            })
            .collect();
        let ints: Vec<(String, String)> = interactions
            .iter()
            .map(|&(a, b)| (factors[a].name.clone(), factors[b].name.clone()))
            .collect();
        let auto = array_key.eq_ignore_ascii_case("auto");
        let assignment = if auto {
            assign::plan(&dfs, &ints)
                .map_err(|e| study.invalid("design.array", &needle, format!("{e}")))?
        } else {
            let named = catalogue::lookup(&array_key)
                .map_err(|e| study.invalid("design.array", &needle, e.to_string()))?;
            let a = assign::plan(&dfs, &ints)
                .ok()
                .filter(|a| a.array.name() == named.name());
            match a {
                Some(a) => a,
                None => assign_in_order(study, &needle, named, &dfs, !ints.is_empty())?,
            }
        };
        for (f, fac) in factors.iter().enumerate() {
            if assignment.uses_dummy_levels(f) {
                warnings.push(format!("factor '{}' uses dummy levels on a {}-level column: its levels are not equally replicated", fac.name, assignment.array.levels()[assignment.columns[f]]));
            }
        }
        let runs: Vec<Vec<usize>> = (0..assignment.array.runs())
            .map(|r| {
                (0..factors.len())
                    .map(|f| assignment.factor_level(r, f))
                    .collect()
            })
            .collect();
        (
            assignment.array.name().to_string(),
            if auto {
                "chosen automatically as the smallest array that fits".to_string()
            } else {
                "named in the study".to_string()
            },
            assignment.columns.iter().map(|c| c + 1).collect(),
            assignment.error_columns.iter().map(|c| c + 1).collect(),
            runs,
        )
    };
    if error_columns.is_empty() && !array.starts_with("full") {
        warnings.push(format!("the design {array} is saturated: no column is left for error, so the ANOVA has no error term unless a term is pooled or runs are replicated"));
    }
    Ok(Plan {
        factors,
        array,
        chosen,
        columns,
        error_columns,
        runs,
        interactions,
        warnings,
        model: None,
    })
}

fn names(f: &[ResolvedFactor]) -> String {
    f.iter()
        .map(|x| x.name.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn full_factorial(counts: &[usize]) -> Vec<Vec<usize>> {
    let mut runs = vec![Vec::new()];
    for &n in counts {
        runs = runs
            .into_iter()
            .flat_map(|r| {
                (0..n).map(move |l| {
                    let mut r = r.clone();
                    r.push(l);
                    r
                })
            })
            .collect();
    }
    runs
}

/// A named array whose automatic assignment is a different array: factors take, in order, the
/// first free column with their level count.
fn assign_in_order(
    study: &Study,
    needle: &str,
    array: crate::design::OrthogonalArray,
    factors: &[assign::Factor],
    has_interactions: bool,
) -> Result<assign::Assignment, StudyError> {
    if has_interactions {
        return Err(study.invalid("design.array", needle, format!("{} cannot carry the requested interactions clear of the main effects; use array = \"auto\"", array.name())));
    }
    let mut used = vec![false; array.columns()];
    let mut columns = Vec::new();
    for f in factors {
        let c = (0..array.columns())
            .find(|&c| !used[c] && array.levels()[c] as usize == f.level_count())
            .ok_or_else(|| {
                study.invalid("design.array", needle, format!("{} ({}) has no free {}-level column for factor '{}'; use array = \"auto\" or another array", array.name(), array.level_spec(), f.level_count(), f.name))
            })?;
        used[c] = true;
        columns.push(c);
    }
    let error_columns = (0..array.columns()).filter(|c| !used[*c]).collect();
    Ok(assign::Assignment {
        array,
        factors: factors.to_vec(),
        columns,
        interactions: Vec::new(),
        error_columns,
    })
}
