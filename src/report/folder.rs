//! Writing a report folder whole or not at all, owning only what the writer wrote.
//!
//! Every file goes into a fresh temporary folder beside the target (`.NAME.tmp-PID-N`), which
//! then takes the target's place in one step (Linux `renameat2(RENAME_EXCHANGE)`), so the report
//! is never missing: a reader sees the old report or the new one. `results.json` lists the
//! files written (`manifest`); on a re-run only those are replaced. Every other entry (a
//! person's notes, photos, CSVs, links, even to nowhere) is moved back into the new folder by
//! rename, never copied, opened or followed. A folder holding a special file (FIFO, socket,
//! device) or one of the run's own inputs is refused before any work, and so is a name a
//! report did not write that the new report would. Folders left by a killed run of this
//! writer (the name pattern, its `results.json` with a manifest inside, the owner's pid dead)
//! are cleaned by the next run on the same folder, a person's files in them moved back first.

use super::{render_all, swap, OutputFile, Report, ReportError, SCHEMA};
use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// The results file: the report's data, its manifest and the marker of a writer's folder.
const RESULTS: &str = "results.json";
/// `results.json` while it is written into a temporary folder.
const PART: &str = ".results.json.part";
/// Room a folder's name needs for its temporary siblings (`.NAME.tmp-PID-NANOS-SEQ`) within
/// the 255-byte limit of a file name.
const MAX_NAME_BYTES: usize = 200;

/// An input of the run that the report folder must not hold: what it is (a study key such as
/// `response.data`, or "the study file") and its path.
pub type RunInput = (String, PathBuf);

fn folder_err(path: &Path, reason: impl std::fmt::Display) -> ReportError {
    ReportError::Folder {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

fn refused(path: &Path, reason: impl std::fmt::Display) -> ReportError {
    ReportError::FolderRefused {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

/// Whether `name` is one plain path component (what a manifest may list).
fn plain_name(name: &str) -> bool {
    let mut c = Path::new(name).components();
    matches!((c.next(), c.next()), (Some(Component::Normal(n)), None) if n == name)
        && !name.contains(['/', '\\', '\0'])
}

/// The absolute, link-resolved folder a report for `dir` goes to, refused when it cannot be
/// one (the root, a link that leads nowhere, a name too long for its temporary siblings).
fn target(dir: &Path) -> Result<PathBuf, ReportError> {
    let t = crate::io::resolved_path(dir).map_err(|e| folder_err(dir, e))?;
    let Some(name) = t.file_name() else {
        return Err(refused(
            dir,
            "names the root of the file system, not a folder in it",
        ));
    };
    if name.len() > MAX_NAME_BYTES {
        return Err(refused(
            dir,
            format!("its name is {} bytes long; expected at most {MAX_NAME_BYTES} (its temporary siblings need room)", name.len()),
        ));
    }
    if fs::symlink_metadata(&t).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(refused(
            dir,
            "is a link that leads nowhere (dangling or a loop)",
        ));
    }
    Ok(t)
}

fn parent_and_name(t: &Path) -> (&Path, String) {
    let parent = t
        .parent()
        .expect("a resolved target has a parent (checked in target())");
    let name = t
        .file_name()
        .expect("checked in target()")
        .to_string_lossy()
        .into_owned();
    (parent, name)
}

/// The manifest of a `results.json`: `None` when the file has none (an older writer's report)
/// or is not JSON; names that are not one plain component are dropped.
fn read_manifest(results: &Path) -> Option<Vec<String>> {
    let text = fs::read_to_string(results).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let list = v.get("manifest")?.as_array()?;
    Some(
        list.iter()
            .filter_map(|n| n.as_str())
            .filter(|n| plain_name(n))
            .map(str::to_string)
            .collect(),
    )
}

/// What is in the existing report folder: `None` if there is none; else its manifest (`None`
/// for an older writer's report without one).
type Existing = Option<Option<Vec<String>>>;

/// Checks that `t` can take a report, before any work: a folder (or nothing), empty or a
/// ricochet report, with no special file anywhere in it and none of `inputs` inside it.
fn inspect(t: &Path, inputs: &[RunInput]) -> Result<Existing, ReportError> {
    let meta = match fs::metadata(t) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(folder_err(t, e)),
    };
    if !meta.is_dir() {
        return Err(refused(t, "exists and is not a folder"));
    }
    let results = t.join(RESULTS);
    let has_results = fs::symlink_metadata(&results).is_ok_and(|m| m.is_file());
    let empty = fs::read_dir(t)
        .map_err(|e| folder_err(t, e))?
        .next()
        .is_none();
    if !empty && !has_results {
        return Err(refused(t, "exists, is not empty and holds no results.json: refusing to replace a folder that is not a ricochet report"));
    }
    if let Some((p, kind)) = swap::find_special(t).map_err(|e| folder_err(t, e))? {
        return Err(refused(t, format!("holds {}, {kind}: a report folder may hold files, folders and links but no special file (the writer neither reads nor moves one); remove it or write the report elsewhere", p.display())));
    }
    for (what, input) in inputs {
        if fs::canonicalize(input).is_ok_and(|c| c.starts_with(t)) {
            return Err(refused(t, format!("holds {} ({what}), an input of this run: a run replaces its report folder, so the folder must not hold the run's inputs; move the input out or write the report elsewhere (--out)", input.display())));
        }
    }
    Ok(Some(if has_results {
        read_manifest(&results)
    } else {
        Some(Vec::new())
    }))
}

/// Checks, before any work, that a report can be written to `dir`: refuses a path that is not
/// a folder, a folder that is not a ricochet report, one that holds a FIFO, socket or device
/// (anywhere inside, links not followed) and one that holds any of `inputs` (canonical paths,
/// sub-folders included).
pub fn check_output_folder(dir: &Path, inputs: &[RunInput]) -> Result<(), ReportError> {
    inspect(&target(dir)?, inputs).map(|_| ())
}

/// The regular files of the existing folder `t` that the writer owns: those its manifest lists
/// (for an older report without a manifest, those the new report writes).
fn owned_entries(
    t: &Path,
    manifest: Option<&[String]>,
    new_names: &[String],
) -> Result<BTreeSet<String>, ReportError> {
    let mut owned = BTreeSet::new();
    for entry in fs::read_dir(t).map_err(|e| folder_err(t, e))? {
        let entry = entry.map_err(|e| folder_err(t, e))?;
        let Ok(name) = entry.file_name().into_string() else {
            continue;
        };
        let listed = match manifest {
            Some(m) => m.contains(&name),
            None => new_names.contains(&name),
        };
        if listed && entry.file_type().is_ok_and(|ft| ft.is_file()) {
            owned.insert(name);
        }
    }
    Ok(owned)
}

/// Refuses to write a name that exists in `t` but is not the writer's.
fn check_collisions(
    t: &Path,
    owned: &BTreeSet<String>,
    new_names: &[String],
) -> Result<(), ReportError> {
    for n in new_names {
        if !owned.contains(n) && fs::symlink_metadata(t.join(n)).is_ok() {
            return Err(refused(t, format!("holds {n}, which the new report would write but which is not a file this writer wrote (not in results.json's manifest, or not a plain file); move or rename it, or write the report elsewhere")));
        }
    }
    Ok(())
}

static SEQUENCE: AtomicU64 = AtomicU64::new(0);

/// A fresh sibling name `.NAME.TAG-PID-NANOS-SEQ` of the target.
fn sibling(parent: &Path, name: &str, tag: &str) -> PathBuf {
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let seq = SEQUENCE.fetch_add(1, Ordering::Relaxed);
    parent.join(format!(
        ".{name}.{tag}-{}-{nanos}-{seq}",
        std::process::id()
    ))
}

/// The owner's pid when `entry` is named like a temporary or old folder of the report `name`.
fn stale_pid(entry: &str, name: &str) -> Option<u32> {
    let rest = entry.strip_prefix('.')?.strip_prefix(name)?;
    let rest = rest
        .strip_prefix(".tmp-")
        .or_else(|| rest.strip_prefix(".old-"))?;
    let (pid, tail) = rest.split_once('-')?;
    if tail.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Removes the folders a killed run of this writer left beside `parent/name`: only those named
/// like its own, with its marker (a `results.json` with a manifest, or nothing but a part of
/// one) and whose owner is not running. The files the manifest lists go; anything else is
/// moved back into the report folder when its name is free there and not one the new report
/// writes, else the folder stays as it is. Best effort: a folder that cannot be cleaned stays.
fn clean_stale(parent: &Path, name: &str, new_names: &[String]) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    let target = parent.join(name);
    for entry in entries.flatten() {
        let Some(pid) = entry.file_name().to_str().and_then(|f| stale_pid(f, name)) else {
            continue;
        };
        if pid == std::process::id() || swap::pid_alive(pid) {
            continue;
        }
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            let _ = clean_one(&entry.path(), &target, new_names);
        }
    }
}

fn clean_one(stale: &Path, target: &Path, new_names: &[String]) -> std::io::Result<()> {
    let names: Vec<String> = fs::read_dir(stale)?
        .map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect::<Result<_, _>>()?;
    let only_part = names.iter().all(|n| n == PART);
    let results = stale.join(RESULTS);
    let manifest = if only_part {
        Vec::new()
    } else if fs::symlink_metadata(&results).is_ok_and(|m| m.is_file()) {
        match read_manifest(&results) {
            Some(m) => m,
            None => return Ok(()),
        }
    } else {
        return Ok(());
    };
    let ours = |n: &String| {
        (n == RESULTS || n == PART || manifest.contains(n))
            && fs::symlink_metadata(stale.join(n)).is_ok_and(|m| m.is_file())
    };
    let mut names = names;
    // A person's entries first, then the writer's files, results.json (the marker) last.
    names.sort_by_key(|n| (ours(n), n == RESULTS));
    for n in &names {
        let p = stale.join(n);
        if ours(n) {
            fs::remove_file(&p)?;
        } else if target.is_dir() && !new_names.contains(n) {
            swap::rename_noreplace(&p, &target.join(n))?;
        } else {
            // Its name is taken in the report folder: the leftover stays, marker and all.
            return Ok(());
        }
    }
    fs::remove_dir(stale)
}

/// Renders `report` with its manifest in `results.json`; `keep` (an earlier `results.json`) is
/// used byte for byte when it holds the same report and manifest.
fn render_with_manifest(
    report: &Report,
    keep: Option<Vec<u8>>,
) -> Result<Vec<OutputFile>, ReportError> {
    let mut files = render_all(report)?;
    let mut with = report.clone();
    with.manifest = files.iter().map(|f| f.name.clone()).collect();
    let kept = keep.filter(|b| serde_json::from_slice::<Report>(b).is_ok_and(|r| r == with));
    let bytes = match kept {
        Some(b) => b,
        None => super::json::results_bytes(&with)?,
    };
    for f in files.iter_mut().filter(|f| f.name == RESULTS) {
        f.bytes = bytes.clone();
    }
    Ok(files)
}

fn write_new(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Writes `files` into a fresh temporary folder beside the target, `results.json` (the marker)
/// first and whole; on an error the folder is removed.
fn fill_temporary(parent: &Path, name: &str, files: &[OutputFile]) -> Result<PathBuf, ReportError> {
    let tmp = sibling(parent, name, "tmp");
    fs::create_dir(&tmp).map_err(|e| folder_err(&tmp, e))?;
    let fill = || -> std::io::Result<()> {
        for f in files.iter().filter(|f| f.name == RESULTS) {
            write_new(&tmp.join(PART), &f.bytes)?;
            fs::rename(tmp.join(PART), tmp.join(RESULTS))?;
        }
        for f in files.iter().filter(|f| f.name != RESULTS) {
            write_new(&tmp.join(&f.name), &f.bytes)?;
        }
        fs::File::open(&tmp)?.sync_all()
    };
    if let Err(e) = fill() {
        // The folder is fresh and holds only what was just written.
        let _ = fs::remove_dir_all(&tmp);
        return Err(folder_err(&tmp, e));
    }
    Ok(tmp)
}

/// After the swap: moves every entry of the previous folder the writer does not own back into
/// the report folder by rename, then removes the writer's own files, `results.json` (the
/// marker of a leftover) last, then the emptied folder: a kill at any point leaves a folder the
/// next run recognises and cleans.
fn move_back(old: &Path, t: &Path, owned: &BTreeSet<String>) -> Result<(), ReportError> {
    let mut problems = Vec::new();
    let mut names: Vec<std::ffi::OsString> = fs::read_dir(old)
        .map_err(|e| folder_err(old, e))?
        .map(|e| e.map(|e| e.file_name()))
        .collect::<Result<_, _>>()
        .map_err(|e| folder_err(old, e))?;
    let is_owned = |n: &std::ffi::OsStr| n.to_str().is_some_and(|n| owned.contains(n));
    // Foreign entries first, then the writer's files, results.json last.
    names.sort_by_key(|n| (is_owned(n), n == RESULTS));
    for name in names {
        let from = old.join(&name);
        let done = if is_owned(&name) {
            fs::remove_file(&from)
        } else {
            swap::rename_noreplace(&from, &t.join(&name))
        };
        if let Err(e) = done {
            problems.push(format!("{}: {e}", name.to_string_lossy()));
        }
    }
    if problems.is_empty() {
        if let Err(e) = fs::remove_dir(old) {
            problems.push(format!("cannot remove the previous folder: {e}"));
        }
    }
    if problems.is_empty() {
        return Ok(());
    }
    Err(folder_err(
        t,
        format!(
            "the new report is in place, but these entries of the previous folder could not be moved back ({}); they are in {}",
            problems.join("; "),
            old.display()
        ),
    ))
}

/// Renders `report` in every format and puts the files in `dir`, replacing a previous report
/// there and keeping everything else in it. Refuses to replace a folder that is not a ricochet
/// report (no `results.json`). Returns the names of the files written.
pub fn write_report(dir: &Path, report: &Report) -> Result<Vec<String>, ReportError> {
    write_report_with(dir, report, None, &[])
}

/// Like [`write_report`], but `results_json` (when given) is written as `results.json` byte for
/// byte when it holds the same report and manifest: `ricochet report` keeps the original file
/// rather than a re-serialised copy.
pub fn write_report_keeping(
    dir: &Path,
    report: &Report,
    results_json: Option<Vec<u8>>,
) -> Result<Vec<String>, ReportError> {
    write_report_with(dir, report, results_json, &[])
}

/// Like [`write_report_keeping`], and refuses a folder that holds any of the run's `inputs`
/// (see [`check_output_folder`], which a caller runs before its work as well).
pub fn write_report_with(
    dir: &Path,
    report: &Report,
    results_json: Option<Vec<u8>>,
    inputs: &[RunInput],
) -> Result<Vec<String>, ReportError> {
    let t = target(dir)?;
    let existing = inspect(&t, inputs)?;
    let files = render_with_manifest(report, results_json)?;
    let names: Vec<String> = files.iter().map(|f| f.name.clone()).collect();
    let (parent, name) = parent_and_name(&t);
    fs::create_dir_all(parent).map_err(|e| folder_err(parent, e))?;
    clean_stale(parent, &name, &names);
    let Some(manifest) = existing else {
        let tmp = fill_temporary(parent, &name, &files)?;
        return match swap::rename_noreplace(&tmp, &t) {
            Ok(()) => Ok(names),
            Err(e) => {
                let _ = fs::remove_dir_all(&tmp);
                Err(folder_err(
                    &t,
                    format!("cannot move the new report into place: {e}"),
                ))
            }
        };
    };
    let owned = owned_entries(&t, manifest.as_deref(), &names)?;
    check_collisions(&t, &owned, &names)?;
    let tmp = fill_temporary(parent, &name, &files)?;
    let old = match swap::exchange(&tmp, &t, &sibling(parent, &name, "old")) {
        Ok(old) => old,
        Err(e) => {
            // Nothing moved: the temporary folder holds only the new report.
            let _ = fs::remove_dir_all(&tmp);
            return Err(folder_err(
                &t,
                format!("cannot swap the new report in: {e}"),
            ));
        }
    };
    move_back(&old, &t, &owned)?;
    Ok(names)
}

/// Redraws the report in `dir` from its `results.json` into `out` (default: `dir` itself,
/// `results.json` kept byte for byte when it already holds the manifest). Returns the report,
/// the folder written and the files.
pub fn redraw(
    dir: &Path,
    out: Option<&Path>,
) -> Result<(Report, PathBuf, Vec<String>), ReportError> {
    let (report, text) = read_results_text(dir)?;
    let dest = out.unwrap_or(dir).to_path_buf();
    let same = match (
        crate::io::resolved_path(dir),
        crate::io::resolved_path(&dest),
    ) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let inputs: Vec<RunInput> = if same {
        Vec::new()
    } else {
        vec![("the results being redrawn".into(), dir.join(RESULTS))]
    };
    let files = write_report_with(&dest, &report, Some(text.into_bytes()), &inputs)?;
    Ok((report, dest, files))
}

/// Reads `DIR/results.json` back into a [`Report`].
pub fn read_results(dir: &Path) -> Result<Report, ReportError> {
    read_results_text(dir).map(|(r, _)| r)
}

/// Reads `DIR/results.json` back into a [`Report`], returning its text too.
pub fn read_results_text(dir: &Path) -> Result<(Report, String), ReportError> {
    let path = dir.join(RESULTS);
    let err = |reason: String| ReportError::Results {
        path: path.clone(),
        reason,
    };
    match fs::metadata(&path) {
        Ok(m) if !m.is_file() => return Err(err("is not a regular file".into())),
        Err(e) => return Err(err(format!("cannot read: {e}"))),
        Ok(_) => {}
    }
    let text = fs::read_to_string(&path).map_err(|e| err(format!("cannot read: {e}")))?;
    let report: Report = serde_json::from_str(&text)
        .map_err(|e| err(format!("line {}, column {}: {e}", e.line(), e.column())))?;
    super::limits::check_numbers(&text, &path)?;
    if report.schema != SCHEMA {
        return Err(err(format!(
            "schema is {:?}, expected {SCHEMA:?}",
            report.schema
        )));
    }
    Ok((report, text))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::svg_check::check_svg;
    use crate::plot::{ContributionBar, FactorEffect, LevelEffect};
    use crate::report::*;

    fn sample() -> Report {
        Report {
            schema: SCHEMA.into(),
            run: RunInfo {
                study: "t".into(),
                title: "Test <study> & co".into(),
                ricochet_version: "0".into(),
                jobs: 1,
                ..Default::default()
            },
            response: ResponseInfo {
                name: "eta".into(),
                unit: "deg".into(),
                source: "a test".into(),
            },
            factors: vec![FactorInfo {
                name: "nose".into(),
                column: 1,
                levels: vec!["a".into(), "b".into()],
            }],
            design: DesignInfo {
                array: "L4".into(),
                chosen: "named".into(),
                error_columns: vec![3],
                rows: vec![
                    DesignRow {
                        run: 1,
                        levels: vec![1],
                        responses: vec![1.5],
                        notes: vec![],
                    },
                    DesignRow {
                        run: 2,
                        levels: vec![2],
                        responses: vec![2.5],
                        notes: vec!["x, \"y\"".into()],
                    },
                ],
            },
            headline: "nose matters most".into(),
            warnings: vec!["saturated".into()],
            figures: FigureData {
                main_effects: Some(MainEffectsData {
                    y_label: "eta (deg)".into(),
                    grand_mean: 2.0,
                    factors: vec![FactorEffect {
                        factor: "nose".into(),
                        levels: vec![
                            LevelEffect {
                                level: "a".into(),
                                mean: 1.5,
                                std_error: None,
                            },
                            LevelEffect {
                                level: "b".into(),
                                mean: 2.5,
                                std_error: None,
                            },
                        ],
                    }],
                }),
                contribution: vec![ContributionBar {
                    source: "nose".into(),
                    percent: 100.0,
                    pooled: false,
                }],
                ..Default::default()
            },
            ..Default::default()
        }
    }

    #[test]
    fn writes_every_format_and_reads_back() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        let names = write_report(&dir, &sample()).unwrap();
        for n in [
            "report.html",
            "report.md",
            "results.json",
            "design.csv",
            "main_effects.svg",
            "contribution.svg",
        ] {
            assert!(names.iter().any(|m| m == n), "{n} missing from {names:?}");
            assert!(dir.join(n).is_file());
        }
        let back = read_results(&dir).unwrap();
        let mut listed = back.manifest.clone();
        listed.sort();
        let mut written = names.clone();
        written.sort();
        assert_eq!(listed, written);
        assert_eq!(
            Report {
                manifest: vec![],
                ..back
            },
            sample()
        );
        let html = fs::read_to_string(dir.join("report.html")).unwrap();
        let s = check_svg(&html).unwrap();
        assert!(s.count("svg") >= 2);
        assert!(html.contains("Test &lt;study&gt; &amp; co"));
        for bad in ["http:", "https:", "src=", "<script", "@import", "url("] {
            assert!(!html.contains(bad), "{bad} in html");
        }
        let csv = fs::read_to_string(dir.join("design.csv")).unwrap();
        assert!(csv.contains("\"x, \"\"y\"\"\""), "{csv}");
        // Only the report folder remains beside it: no temporary or old folders.
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
        // Writing again replaces the folder whole.
        write_report(&dir, &sample()).unwrap();
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_persons_files_survive_a_new_report_and_only_the_writers_stale_files_go() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        write_report(&dir, &sample()).unwrap();
        fs::write(dir.join("my_notes.txt"), "shot 4 was a double feed").unwrap();
        fs::create_dir(dir.join("photos")).unwrap();
        fs::write(dir.join("photos").join("shot4.jpg"), [0xff, 0xd8]).unwrap();
        // A person's SVG stays; a figure the writer wrote last time and not now goes.
        fs::write(dir.join("sketch.svg"), "<svg/>").unwrap();
        let mut r = sample();
        r.figures.contribution.clear();
        write_report(&dir, &r).unwrap();
        assert!(!dir.join("contribution.svg").exists());
        assert_eq!(
            fs::read_to_string(dir.join("my_notes.txt")).unwrap(),
            "shot 4 was a double feed"
        );
        assert_eq!(
            fs::read(dir.join("photos").join("shot4.jpg")).unwrap(),
            [0xff, 0xd8]
        );
        assert_eq!(
            fs::read_to_string(dir.join("sketch.svg")).unwrap(),
            "<svg/>"
        );
        assert!(dir.join("results.json").is_file());
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_name_the_writer_did_not_write_is_never_replaced() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        let mut r = sample();
        r.figures.contribution.clear();
        write_report(&dir, &r).unwrap();
        // The next report writes contribution.svg, which a person has put there meanwhile.
        fs::write(dir.join("contribution.svg"), "mine").unwrap();
        let e = write_report(&dir, &sample()).unwrap_err();
        assert!(matches!(e, ReportError::FolderRefused { .. }), "{e}");
        assert!(e.to_string().contains("contribution.svg"), "{e}");
        assert_eq!(
            fs::read_to_string(dir.join("contribution.svg")).unwrap(),
            "mine"
        );
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_hostile_manifest_cannot_name_files_outside_the_folder() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        write_report(&dir, &sample()).unwrap();
        fs::write(d.path().join("outside.txt"), "keep").unwrap();
        let text = fs::read_to_string(dir.join("results.json")).unwrap();
        let hostile = text.replace(
            "\"manifest\": [",
            "\"manifest\": [\"../outside.txt\", \"/etc/passwd\", \".\", \"..\", ",
        );
        assert_ne!(text, hostile);
        fs::write(dir.join("results.json"), hostile).unwrap();
        write_report(&dir, &sample()).unwrap();
        assert_eq!(
            fs::read_to_string(d.path().join("outside.txt")).unwrap(),
            "keep"
        );
        assert!(dir.join("report.html").is_file());
    }

    #[test]
    fn an_older_report_without_a_manifest_keeps_what_it_does_not_write() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        fs::create_dir(&dir).unwrap();
        // An older writer's report: results.json without a manifest, a person's CSV beside it.
        let old = super::super::json::results_bytes(&sample()).unwrap();
        fs::write(dir.join("results.json"), old).unwrap();
        fs::write(dir.join("report.md"), "old").unwrap();
        fs::write(dir.join("shots.csv"), "a,b\n").unwrap();
        write_report(&dir, &sample()).unwrap();
        assert_ne!(fs::read_to_string(dir.join("report.md")).unwrap(), "old");
        assert_eq!(fs::read_to_string(dir.join("shots.csv")).unwrap(), "a,b\n");
        assert!(!read_results(&dir).unwrap().manifest.is_empty());
    }

    #[test]
    fn redraw_keeps_results_json_byte_for_byte() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        write_report(&dir, &sample()).unwrap();
        let before = fs::read(dir.join("results.json")).unwrap();
        fs::remove_file(dir.join("report.md")).unwrap();
        let (_, _, files) = redraw(&dir, None).unwrap();
        assert!(files.iter().any(|f| f == "report.md"));
        assert_eq!(fs::read(dir.join("results.json")).unwrap(), before);
        // Into another folder: the results being redrawn may not be inside it.
        let e = redraw(&dir, Some(d.path())).unwrap_err();
        assert!(matches!(e, ReportError::FolderRefused { .. }), "{e}");
        redraw(&dir, Some(&d.path().join("copy"))).unwrap();
        assert_eq!(
            fs::read(d.path().join("copy/results.json")).unwrap(),
            before
        );
    }

    #[test]
    fn a_dangling_or_looping_link_as_the_folder_is_refused_and_kept() {
        let d = tempfile::tempdir().unwrap();
        let dangling = d.path().join("dangling");
        std::os::unix::fs::symlink(d.path().join("nothing"), &dangling).unwrap();
        let looping = d.path().join("loop");
        std::os::unix::fs::symlink("loop", &looping).unwrap();
        for link in [&dangling, &looping] {
            let e = write_report(link, &sample()).unwrap_err();
            assert!(matches!(e, ReportError::FolderRefused { .. }), "{e}");
            assert!(fs::symlink_metadata(link).unwrap().file_type().is_symlink());
        }
        assert!(!d.path().join("nothing").exists());
        let e = write_report(Path::new("/"), &sample()).unwrap_err();
        assert!(matches!(e, ReportError::FolderRefused { .. }), "{e}");
    }

    #[test]
    fn a_link_to_a_report_folder_writes_into_the_folder_and_stays_a_link() {
        let d = tempfile::tempdir().unwrap();
        let real = d.path().join("real");
        write_report(&real, &sample()).unwrap();
        let link = d.path().join("link");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        fs::remove_file(real.join("report.md")).unwrap();
        write_report(&link, &sample()).unwrap();
        assert!(real.join("report.md").is_file());
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[test]
    fn stale_names_are_recognised_only_for_their_own_folder() {
        assert_eq!(stale_pid(".rep.tmp-123-456-7", "rep"), Some(123));
        assert_eq!(stale_pid(".rep.old-9-1", "rep"), Some(9));
        assert_eq!(stale_pid(".rep.tmp-123", "rep"), None);
        assert_eq!(stale_pid(".repx.tmp-1-2", "rep"), None);
        assert_eq!(stale_pid(".rep.new-1-2", "rep"), None);
        assert_eq!(stale_pid(".rep.tmp-x1-2", "rep"), None);
        assert_eq!(stale_pid("rep.tmp-1-2", "rep"), None);
    }

    #[test]
    fn refuses_to_replace_a_folder_that_is_not_a_report() {
        let d = tempfile::tempdir().unwrap();
        fs::write(d.path().join("precious.txt"), "keep").unwrap();
        assert!(write_report(d.path(), &sample()).is_err());
        assert!(d.path().join("precious.txt").is_file());
    }

    #[test]
    fn a_failed_render_leaves_nothing() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        let mut r = sample();
        r.figures.contribution = vec![ContributionBar {
            source: "x".into(),
            percent: f64::NAN,
            pooled: false,
        }];
        assert!(write_report(&dir, &r).is_err());
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 0);
    }

    #[test]
    fn results_with_unknown_fields_are_rejected_with_the_line() {
        let d = tempfile::tempdir().unwrap();
        fs::write(
            d.path().join("results.json"),
            "{\n \"schema\": \"x\",\n \"bogus\": 1\n}",
        )
        .unwrap();
        let e = read_results(d.path()).unwrap_err().to_string();
        assert!(e.contains("line 3"), "{e}");
    }
}
