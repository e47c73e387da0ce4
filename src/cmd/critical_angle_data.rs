//! `ricochet critical-angle --data SHOTS.csv --by nose,material [--link logit|probit]`: the
//! critical obliquity of each group from its ricochet / no-ricochet outcomes (the data source of
//! the `critical-angle` verb; the model source lives in `critical_angle.rs`).
//!
//! Outcome "ricochet" is the event; "no-test" rows are left out; every other outcome is a
//! non-event (one outside ricochet, penetrate, embed, perforate and no-test with a warning naming
//! the line). Rows with no outcome or no obliquity are left out with a warning naming the line;
//! an obliquity outside [0, 90) deg or a shot id used twice is an input error (exit 2).
//! Groups come out in order of their `--by` values, numerically for a numeric column; in CSV the
//! numbers are written in full (shortest round-trip form), in the table and Markdown to 2 decimals.
//! With `--covariate velocity_m_s [--at velocity_m_s=900]` each group is also fitted as
//! `P = F(b0 + b1 obliquity + c velocity)` ([`crate::stats::binomial`]: Firth's penalised
//! estimate under separation, any link) and gains `method`, `ci_method` (`profile likelihood`,
//! or `profile penalised likelihood` under Firth), `terms: [{term, estimate, std_error, ci_low,
//! ci_high}]`, `deviance`, `hosmer_lemeshow` and `at: [{velocity_m_s, critical_obliquity_deg,
//! ci_low, ci_high}]` (95 % profile intervals, Fieller-type: the likelihood-ratio test of each
//! candidate angle; an end is null when open, and the term or point then gains `ci_notes`
//! saying why: open out to the search's limit, or not evaluable).
//! JSON: an array with one object per group: the `--by` columns, `critical_obliquity_deg`,
//! `ci_low`, `ci_high` (95 % profile likelihood; null when open), `n`, `n_ricochet`, `status`,
//! `p10_deg`/`p90_deg`, and, when no estimate exists, `bracket` = [highest obliquity without
//! ricochet, lowest with] (either may be null) with `critical_obliquity_deg` null.

use super::grid::print_rows;
use super::{print_json, CliError, CmdResult, Format};
use crate::data::binary::{fit, BinaryFit, Link, Separation};
use crate::data::checks::OBLIQUITY_DOMAIN_DEG;
use crate::data::outcome::read_outcome;
use crate::stats::binomial;
use crate::table::{ChunkedTable, Table, TableError};
use serde_json::{json, Map, Value};
use std::collections::{BTreeMap, HashSet};
use std::ops::ControlFlow;
use std::path::Path;

/// Rows of the shots file read at a time.
const CHUNK_ROWS: usize = 1 << 18;

/// The columns of one chunk of the shots file, parsed as the whole file used to be (numbers
/// cell by cell, so a bad cell names its line).
struct ShotColumns {
    obliquity: Vec<Option<f64>>,
    outcome: Vec<Option<String>>,
    keys: Vec<Vec<Option<String>>>,
    shot_id: Option<Vec<Option<String>>>,
    covariates: Vec<Vec<Option<f64>>>,
}

impl ShotColumns {
    /// Parses a chunk's columns, in the order their errors are reported.
    fn read(t: &Table, by: &[String], cov: &Covariates) -> Result<Self, TableError> {
        Ok(Self {
            obliquity: t.numbers("obliquity_deg")?,
            outcome: t.text("outcome")?,
            keys: by.iter().map(|n| t.text(n)).collect::<Result<_, _>>()?,
            shot_id: if t.has_column("shot_id") {
                Some(t.text("shot_id")?)
            } else {
                None
            },
            covariates: cov
                .names
                .iter()
                .map(|n| t.numbers(n))
                .collect::<Result<_, _>>()?,
        })
    }
}

/// What the first pass over the shots file learns: which `--by` columns hold only numbers, and
/// the hashes of the shot ids seen more than once (the rows whose ids are compared as text).
struct ShotsFacts {
    numeric: Vec<bool>,
    repeated: HashSet<u64>,
    hasher: polars::prelude::PlRandomState,
}

impl ShotsFacts {
    /// Reads the whole file once; an error in a column is the one the whole file read at once
    /// gives (the first bad cell of the first column in the order of [`ShotColumns::read`]).
    fn gather(
        table: &ChunkedTable,
        keep: &dyn Fn(&str) -> bool,
        by: &[String],
        cov: &Covariates,
    ) -> Result<Self, CliError> {
        use std::hash::BuildHasher;
        let hasher = polars::prelude::PlRandomState::default();
        let mut numeric = vec![true; by.len()];
        let mut hashes: Vec<u64> = Vec::new();
        // (column stage, error): the first error of each stage, in file order.
        let mut first_error: BTreeMap<usize, TableError> = BTreeMap::new();
        table
            .for_each(CHUNK_ROWS, keep, &|_| false, &mut |t| {
                let stage_errors = column_errors(&t, by, cov);
                for (stage, e) in stage_errors {
                    first_error.entry(stage).or_insert(e);
                }
                if !first_error.is_empty() {
                    return Ok::<_, TableError>(ControlFlow::Continue(()));
                }
                for (j, name) in by.iter().enumerate() {
                    let text = t.text(name)?;
                    numeric[j] &= text.iter().flatten().all(|s| s.parse::<f64>().is_ok());
                }
                if t.has_column("shot_id") {
                    let ids = t.text("shot_id")?;
                    hashes.extend(ids.iter().flatten().map(|id| hasher.hash_one(id.trim())));
                }
                Ok(ControlFlow::Continue(()))
            })
            .map_err(CliError::input)?;
        if let Some((_, e)) = first_error.into_iter().next() {
            return Err(CliError::input(e));
        }
        hashes.sort_unstable();
        let repeated = hashes
            .windows(2)
            .filter(|w| w[0] == w[1])
            .map(|w| w[0])
            .collect();
        Ok(Self {
            numeric,
            repeated,
            hasher,
        })
    }
}

/// The errors of a chunk's columns by stage (obliquity 0, outcome 1, the `--by` columns, the
/// shot id, the covariates), as [`ShotColumns::read`] would meet them one after the other.
fn column_errors(t: &Table, by: &[String], cov: &Covariates) -> Vec<(usize, TableError)> {
    let mut errors = Vec::new();
    if let Err(e) = t.numbers("obliquity_deg") {
        errors.push((0, e));
    }
    if let Err(e) = t.text("outcome") {
        errors.push((1, e));
    }
    for (j, name) in by.iter().enumerate() {
        if let Err(e) = t.text(name) {
            errors.push((2 + j, e));
        }
    }
    let after = 2 + by.len();
    if t.has_column("shot_id") {
        if let Err(e) = t.text("shot_id") {
            errors.push((after, e));
        }
    }
    for (j, name) in cov.names.iter().enumerate() {
        if let Err(e) = t.numbers(name) {
            errors.push((after + 1 + j, e));
        }
    }
    errors
}

/// A usable row held back until its shot id is known to be unique: group, obliquity, event,
/// covariates.
type HeldRow = (GroupKey, f64, bool, Vec<f64>);

/// The rows of each shot id whose hash was seen twice: line, and the row when it was usable.
/// An id on more than one line is a repeated shot: all its rows are left out (as `velocity`
/// rejects them); an id on one line was a hash collision, and its row is used after all.
#[derive(Default)]
struct ExactIds(BTreeMap<String, Vec<(u64, Option<HeldRow>)>>);

/// Adds a chunk's usable rows to their groups, with the warnings and errors of the row loop.
fn group_rows(
    path: &Path,
    t: &Table,
    c: &ShotColumns,
    facts: &ShotsFacts,
    ids: &mut ExactIds,
    groups: &mut BTreeMap<GroupKey, Group>,
    cov: &Covariates,
) -> Result<(), CliError> {
    use std::hash::BuildHasher;
    for row in 0..t.height() {
        let line = t.line(row);
        let suspect = c
            .shot_id
            .as_ref()
            .and_then(|c| c[row].as_deref())
            .map(str::trim)
            .filter(|id| facts.repeated.contains(&facts.hasher.hash_one(id)));
        if let Some(id) = suspect {
            ids.0.entry(id.to_string()).or_default().push((line, None));
        }
        let (Some(x), Some(o)) = (c.obliquity[row], c.outcome[row].as_deref()) else {
            eprintln!(
                "warning: {}: line {line}: no {}; row left out",
                path.display(),
                if c.obliquity[row].is_none() {
                    "obliquity_deg"
                } else {
                    "outcome"
                }
            );
            continue;
        };
        if !OBLIQUITY_DOMAIN_DEG.contains(&x) {
            return Err(CliError::input(format!(
                "{}: line {line}: column 'obliquity_deg': {x} is outside 0 <= obliquity < 90 deg",
                path.display()
            )));
        }
        let cell = read_outcome(Some(o));
        if let Some(warning) = cell.warning(path, line) {
            eprintln!("warning: {warning}");
        }
        let Some(event) = cell.event() else {
            continue;
        };
        let z: Option<Vec<f64>> = c.covariates.iter().map(|col| col[row]).collect();
        let Some(z) = z else {
            eprintln!(
                "warning: {}: line {line}: a covariate ({}) is empty; row left out",
                path.display(),
                cov.names.join(", ")
            );
            continue;
        };
        let key: GroupKey = c
            .keys
            .iter()
            .zip(&facts.numeric)
            .map(|(k, &is_num)| {
                let text = k[row].clone();
                let number = text
                    .as_deref()
                    .filter(|_| is_num)
                    .and_then(|t| t.trim().parse::<f64>().ok())
                    .map(OrderedNumber);
                (number, text)
            })
            .collect();
        if let Some(id) = suspect {
            if let Some(last) = ids.0.get_mut(id).and_then(|rows| rows.last_mut()) {
                last.1 = Some((key, x, event, z));
            }
            continue;
        }
        add_shot(groups, key, x, event, z);
    }
    Ok(())
}

/// Adds one usable shot to its group.
fn add_shot(
    groups: &mut BTreeMap<GroupKey, Group>,
    key: GroupKey,
    x: f64,
    event: bool,
    z: Vec<f64>,
) {
    let entry = groups.entry(key).or_default();
    entry.0.push(x);
    entry.1.push(event);
    entry.2.extend(z);
}

/// Settles the held-back rows: a repeated id's rows are left out with one warning naming its
/// lines; a row whose id turned out unique joins its group.
fn settle_repeated(path: &Path, ids: ExactIds, groups: &mut BTreeMap<GroupKey, Group>) {
    for (id, rows) in ids.0 {
        if rows.len() > 1 {
            let lines: Vec<String> = rows.iter().map(|(l, _)| l.to_string()).collect();
            eprintln!(
                "warning: {}: lines {}: duplicate shot_id '{id}'; rows left out",
                path.display(),
                lines.join(", ")
            );
            continue;
        }
        for (_, held) in rows {
            if let Some((key, x, event, z)) = held {
                add_shot(groups, key, x, event, z);
            }
        }
    }
}

/// The values of the `--by` columns of one group: the number (for ordering a numeric column) and
/// the text as written.
type GroupKey = Vec<(Option<OrderedNumber>, Option<String>)>;

/// An f64 ordered by `total_cmp`, to sort numeric group keys by value (800 before 1000).
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrderedNumber(f64);

impl Eq for OrderedNumber {}

impl PartialOrd for OrderedNumber {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for OrderedNumber {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// One group's shots: obliquity, event, covariate values (one row of `names.len()` per shot,
/// back to back).
type Group = (Vec<f64>, Vec<bool>, Vec<f64>);

/// The group's `--by` values, as `nose=ogive, material=35CrMnSi` (or `all shots`).
fn group_label(by: &[String], key: &GroupKey) -> String {
    if by.is_empty() {
        return "all shots".into();
    }
    by.iter()
        .zip(key)
        .map(|(n, (_, v))| format!("{n}={}", v.as_deref().unwrap_or("")))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Confidence level of the reported intervals.
const LEVEL: f64 = 0.95;

/// Runs the data source of `critical-angle`: the shots file, its groups, the covariates and
/// the points to give the critical angle at, as the verb's flags give them.
pub fn run(
    path: &Path,
    by: &[String],
    covariates: &[String],
    at: &[String],
    link: Link,
    format: Format,
) -> CmdResult {
    let at = binomial::parse_at(at, covariates).map_err(CliError::input)?;
    let cov = Covariates {
        names: covariates.to_vec(),
        at,
    };
    run_data(path, by, link, &cov, format)
}

/// Covariates of the binary fit and the settings to give the critical angle at.
pub struct Covariates {
    /// Covariate columns (e.g. velocity_m_s).
    pub names: Vec<String>,
    /// Points (one value per covariate each).
    pub at: Vec<Vec<f64>>,
}

/// The covariate fit of one group: `terms`, `at`, `deviance`, `hosmer_lemeshow`, `method`.
fn covariate_json(
    x: &[f64],
    z: &[Vec<f64>],
    y: &[bool],
    link: Link,
    cov: &Covariates,
) -> Result<Map<String, Value>, String> {
    let columns: Vec<(String, Vec<f64>)> = cov
        .names
        .iter()
        .enumerate()
        .map(|(j, n)| (n.clone(), z.iter().map(|r| r[j]).collect()))
        .collect();
    let f = binomial::fit("obliquity_deg", x, &columns, y, link).map_err(|e| e.to_string())?;
    let mut m = Map::new();
    m.insert("method".into(), json!(f.method));
    m.insert("ci_method".into(), json!(f.ci_method));
    m.insert("terms".into(), json!(f.terms));
    m.insert("deviance".into(), json!(f.deviance));
    m.insert("hosmer_lemeshow".into(), json!(f.hosmer_lemeshow));
    let at: Vec<Value> = cov
        .at
        .iter()
        .map(|pt| {
            let a = f.critical_at(0.5, pt, LEVEL);
            let mut o = Map::new();
            for (n, v) in cov.names.iter().zip(pt) {
                o.insert(n.clone(), json!(v));
            }
            o.insert("critical_obliquity_deg".into(), json!(a.critical));
            o.insert("ci_low".into(), json!(a.ci_low));
            o.insert("ci_high".into(), json!(a.ci_high));
            if !a.ci_notes.is_empty() {
                o.insert("ci_notes".into(), json!(a.ci_notes));
            }
            Value::Object(o)
        })
        .collect();
    m.insert("at".into(), json!(at));
    Ok(m)
}

/// Fits every group of the shots file and prints the result.
pub fn run_data(
    path: &Path,
    by: &[String],
    link: Link,
    cov: &Covariates,
    format: Format,
) -> CmdResult {
    let table = ChunkedTable::open(path).map_err(CliError::input)?;
    let mut wanted: HashSet<&str> = ["obliquity_deg", "outcome", "shot_id"].into();
    wanted.extend(by.iter().map(String::as_str));
    wanted.extend(cov.names.iter().map(String::as_str));
    let keep = |h: &str| wanted.contains(h);
    let shots = ShotsFacts::gather(&table, &keep, by, cov)?;
    let mut suspects = ExactIds::default();
    let mut groups: BTreeMap<GroupKey, Group> = BTreeMap::new();
    table.for_each::<CliError>(CHUNK_ROWS, &keep, &|_| false, &mut |t| {
        let c = ShotColumns::read(&t, by, cov).map_err(CliError::input)?;
        group_rows(path, &t, &c, &shots, &mut suspects, &mut groups, cov)?;
        Ok(ControlFlow::Continue(()))
    })?;
    settle_repeated(path, suspects, &mut groups);
    let mut out = Vec::new();
    for (key, (x, y, z)) in &groups {
        let f = fit(x, y, link).map_err(CliError::internal)?;
        let z: Vec<Vec<f64>> = z
            .chunks(cov.names.len().max(1))
            .map(<[f64]>::to_vec)
            .collect();
        let z = if cov.names.is_empty() { Vec::new() } else { z };
        let mut m = Map::new();
        for ((name, (_, value)), &is_num) in by.iter().zip(key).zip(&shots.numeric) {
            let v = match value {
                None => Value::Null,
                Some(s) if is_num => s.parse::<f64>().map_or_else(|_| json!(s), |n| json!(n)),
                Some(s) => json!(s),
            };
            m.insert(name.clone(), v);
        }
        m.extend(group_json(&f));
        if !cov.names.is_empty() {
            let c = covariate_json(x, &z, y, link, cov).map_err(|e| {
                CliError::input(format!(
                    "{}: group {}: {e}",
                    path.display(),
                    group_label(by, key)
                ))
            })?;
            m.extend(c);
        }
        out.push(Value::Object(m));
    }
    if format == Format::Json {
        return print_json(&out);
    }
    print_groups(&out, by, format);
    Ok(())
}

/// Prints the groups as a table, CSV or Markdown.
fn print_groups(out: &[Value], by: &[String], format: Format) {
    let mut header: Vec<&str> = by.iter().map(String::as_str).collect();
    header.extend([
        "n",
        "n_ricochet",
        "critical_obliquity_deg",
        "ci_low",
        "ci_high",
        "bracket",
        "status",
    ]);
    // CSV is for programs: numbers in full (counts stay integers). Table and Markdown: 2 decimals.
    let full = format == Format::Csv;
    let cell = |v: Option<&Value>| match v {
        Some(Value::Number(n)) if full || n.is_i64() || n.is_u64() => n.to_string(),
        Some(Value::Number(n)) => n
            .as_f64()
            .map_or_else(|| n.to_string(), |x| format!("{x:.2}")),
        Some(Value::String(s)) => s.clone(),
        Some(Value::Array(a)) => format!(
            "[{}]",
            a.iter()
                .map(|v| v.as_f64().map_or("-".into(), |x| format!("{x}")))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        _ if full => String::new(),
        _ => "-".into(),
    };
    let rows: Vec<Vec<String>> = out
        .iter()
        .map(|o| header.iter().map(|h| cell(o.get(*h))).collect())
        .collect();
    print_rows(format, &header, &rows);
}

/// The fitted fields of one group.
pub fn group_json(f: &BinaryFit) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("n".into(), json!(f.n));
    m.insert("n_ricochet".into(), json!(f.n_events));
    m.insert("link".into(), json!(f.link));
    let status = match f.separation {
        Separation::Overlap if f.estimate.is_some_and(|e| e.slope <= 0.0) => "decreasing",
        Separation::Overlap => "estimated",
        Separation::Complete => "completely separated: no finite estimate",
        Separation::Quasi => "quasi-completely separated: no finite estimate",
        Separation::Reversed => "ricochets below non-ricochets: no increasing curve",
        Separation::AllEvents => "every shot ricocheted: the transition lies below the data",
        Separation::NoEvents => "no shot ricocheted: the transition lies above the data",
    };
    let estimate = f.estimate.filter(|e| e.slope > 0.0);
    match estimate {
        Some(e) => {
            let ci = f.quantile_interval(0.5, LEVEL);
            m.insert("critical_obliquity_deg".into(), json!(f.quantile(0.5)));
            m.insert("ci_low".into(), json!(ci.and_then(|c| c.low)));
            m.insert("ci_high".into(), json!(ci.and_then(|c| c.high)));
            m.insert("ci_level".into(), json!(LEVEL));
            m.insert("p10_deg".into(), json!(f.quantile(0.1)));
            m.insert("p90_deg".into(), json!(f.quantile(0.9)));
            m.insert("intercept".into(), json!(e.intercept));
            m.insert("slope_per_deg".into(), json!(e.slope));
            m.insert("se_slope_per_deg".into(), json!(e.se_slope));
            m.insert("log_likelihood".into(), json!(e.log_likelihood));
            if ci.is_some_and(|c| c.low.is_none() || c.high.is_none()) {
                m.insert(
                    "note".into(),
                    json!("the slope is not significant at this level: the interval is open on the null side(s)"),
                );
            }
        }
        None => {
            m.insert("critical_obliquity_deg".into(), Value::Null);
            m.insert("ci_low".into(), Value::Null);
            m.insert("ci_high".into(), Value::Null);
            m.insert(
                "bracket".into(),
                json!([f.bracket.highest_non_event, f.bracket.lowest_event]),
            );
        }
    }
    m.insert("status".into(), json!(status));
    m
}

impl From<TableError> for CliError {
    /// The shots file could not be read as a table: bad input.
    fn from(e: TableError) -> Self {
        CliError::input(e)
    }
}
