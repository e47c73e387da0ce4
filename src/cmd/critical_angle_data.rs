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
//! `P = F(b0 + b1 obliquity + c velocity)` ([`crate::stats::binomial`]: Firth's estimate under
//! separation with the logit link) and gains `method`, `terms: [{term, estimate, std_error}]`,
//! `deviance`, `hosmer_lemeshow` and `at: [{velocity_m_s, critical_obliquity_deg, ci_low,
//! ci_high}]` (95 % Wald intervals).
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
use crate::table::{read_table, CsvOptions};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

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

/// One group's shots: obliquity, event, covariate values.
type Group = (Vec<f64>, Vec<bool>, Vec<Vec<f64>>);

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
    // All text: a number column is then parsed cell by cell, so bad cells name their line.
    let table = read_table(path, CsvOptions { all_text: true }).map_err(CliError::input)?;
    let obliquity = table.numbers("obliquity_deg").map_err(CliError::input)?;
    let outcome = table.text("outcome").map_err(CliError::input)?;
    let mut keys = Vec::new();
    let mut numeric = Vec::new();
    for name in by {
        let text = table.text(name).map_err(CliError::input)?;
        // A column whose every cell is a number is keyed by number in the JSON.
        numeric.push(text.iter().flatten().all(|s| s.parse::<f64>().is_ok()));
        keys.push(text);
    }
    let shot_id = if table.has_column("shot_id") {
        Some(table.text("shot_id").map_err(CliError::input)?)
    } else {
        None
    };
    let covariates: Vec<Vec<Option<f64>>> = cov
        .names
        .iter()
        .map(|n| table.numbers(n).map_err(CliError::input))
        .collect::<Result<_, _>>()?;
    // A shot id used more than once: every row of it is left out, as `velocity` rejects them
    // (the data checks' rule), with one warning per id naming its lines.
    let mut lines_of_id: BTreeMap<&str, Vec<u64>> = BTreeMap::new();
    if let Some(ids) = &shot_id {
        for (row, cell) in ids.iter().enumerate() {
            if let Some(id) = cell.as_deref().map(str::trim).filter(|s| !s.is_empty()) {
                lines_of_id.entry(id).or_default().push(table.line(row));
            }
        }
    }
    lines_of_id.retain(|_, lines| lines.len() > 1);
    for (id, lines) in &lines_of_id {
        let list: Vec<String> = lines.iter().map(u64::to_string).collect();
        eprintln!(
            "warning: {}: lines {}: duplicate shot_id '{id}'; rows left out",
            path.display(),
            list.join(", ")
        );
    }
    let mut groups: BTreeMap<GroupKey, Group> = BTreeMap::new();
    for row in 0..table.height() {
        let line = table.line(row);
        if let Some(id) = shot_id.as_ref().and_then(|c| c[row].as_deref()) {
            if lines_of_id.contains_key(id.trim()) {
                continue;
            }
        }
        let (Some(x), Some(o)) = (obliquity[row], outcome[row].as_deref()) else {
            eprintln!(
                "warning: {}: line {line}: no {}; row left out",
                path.display(),
                if obliquity[row].is_none() {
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
        let z: Option<Vec<f64>> = covariates.iter().map(|c| c[row]).collect();
        let Some(z) = z else {
            eprintln!(
                "warning: {}: line {line}: a covariate ({}) is empty; row left out",
                path.display(),
                cov.names.join(", ")
            );
            continue;
        };
        let key: GroupKey = keys
            .iter()
            .zip(&numeric)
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
        let entry = groups.entry(key).or_default();
        entry.0.push(x);
        entry.1.push(event);
        entry.2.push(z);
    }
    let mut out = Vec::new();
    for (key, (x, y, z)) in &groups {
        let f = fit(x, y, link).map_err(CliError::internal)?;
        let mut m = Map::new();
        for ((name, (_, value)), &is_num) in by.iter().zip(key).zip(&numeric) {
            let v = match value {
                None => Value::Null,
                Some(s) if is_num => s.parse::<f64>().map_or_else(|_| json!(s), |n| json!(n)),
                Some(s) => json!(s),
            };
            m.insert(name.clone(), v);
        }
        m.extend(group_json(&f));
        if !cov.names.is_empty() {
            let c = covariate_json(x, z, y, link, cov).map_err(|e| {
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
