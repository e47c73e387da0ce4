//! Writing a report folder whole or not at all: every file goes into a fresh temporary folder
//! beside the target, which is then renamed into place (a previous report there is moved aside
//! first and removed after). A failed run leaves the old report, or nothing, never half of one.
//! Files a person put in the old report folder (anything but the report's own kinds: .json, .md,
//! .html, .svg, .csv) are carried over into the new one, never deleted.

use super::{render_all, Report, ReportError, SCHEMA};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

fn folder_err(path: &Path, reason: impl std::fmt::Display) -> ReportError {
    ReportError::Folder {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

fn refused(path: &Path, reason: &str) -> ReportError {
    ReportError::FolderRefused {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    }
}

fn sibling(dir: &Path, tag: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "report".into());
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.subsec_nanos())
        .unwrap_or(0);
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!(".{name}.{tag}-{}-{nanos}", std::process::id()))
}

/// Renders `report` in every format and puts the files in `dir`, replacing a previous report
/// there. Refuses to replace a folder that is not a ricochet report (no `results.json`).
/// Returns the names of the files written.
pub fn write_report(dir: &Path, report: &Report) -> Result<Vec<String>, ReportError> {
    write_report_keeping(dir, report, None)
}

/// Like [`write_report`], but `results_json` (when given) is written as `results.json` byte for
/// byte: `ricochet report` keeps the original file rather than a re-serialised copy.
pub fn write_report_keeping(
    dir: &Path,
    report: &Report,
    results_json: Option<Vec<u8>>,
) -> Result<Vec<String>, ReportError> {
    let mut files = render_all(report)?;
    if let Some(bytes) = results_json {
        for f in files.iter_mut().filter(|f| f.name == "results.json") {
            f.bytes = bytes.clone();
        }
    }
    if dir.exists() {
        if !dir.is_dir() {
            return Err(refused(dir, "exists and is not a folder"));
        }
        let empty = fs::read_dir(dir)
            .map_err(|e| folder_err(dir, e))?
            .next()
            .is_none();
        if !empty && !dir.join("results.json").is_file() {
            return Err(refused(dir, "exists, is not empty and holds no results.json: refusing to replace a folder that is not a ricochet report"));
        }
    }
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(parent).map_err(|e| folder_err(parent, e))?;
    let tmp = sibling(dir, "tmp");
    let fill = || -> Result<(), ReportError> {
        fs::create_dir(&tmp).map_err(|e| folder_err(&tmp, e))?;
        for f in &files {
            crate::io::write_atomic(&tmp.join(&f.name), &f.bytes)
                .map_err(|e| folder_err(&tmp, e))?;
        }
        Ok(())
    };
    if let Err(e) = fill() {
        let _ = fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if let Err(e) = carry_over_foreign_files(dir, &tmp, &files) {
        let _ = fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let old = sibling(dir, "old");
    let had_old = dir.exists();
    if had_old {
        if let Err(e) = fs::rename(dir, &old) {
            let _ = fs::remove_dir_all(&tmp);
            return Err(folder_err(
                dir,
                format!("cannot move the previous report aside: {e}"),
            ));
        }
    }
    if let Err(e) = fs::rename(&tmp, dir) {
        if had_old {
            let _ = fs::rename(&old, dir);
        }
        let _ = fs::remove_dir_all(&tmp);
        return Err(folder_err(
            dir,
            format!("cannot move the new report into place: {e}"),
        ));
    }
    if had_old {
        let _ = fs::remove_dir_all(&old);
    }
    Ok(files.into_iter().map(|f| f.name).collect())
}

/// Copies into `tmp` the files of the old report folder `dir` that no report writes: not one of
/// the new report's files and not of a kind a report is made of (a stale figure of an earlier
/// run goes; a person's `notes.txt` stays).
fn carry_over_foreign_files(
    dir: &Path,
    tmp: &Path,
    files: &[super::OutputFile],
) -> Result<(), ReportError> {
    if !dir.is_dir() {
        return Ok(());
    }
    const REPORT_KINDS: [&str; 5] = ["json", "md", "html", "svg", "csv"];
    for entry in fs::read_dir(dir).map_err(|e| folder_err(dir, e))? {
        let entry = entry.map_err(|e| folder_err(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let ours = files.iter().any(|f| f.name == name)
            || Path::new(&name)
                .extension()
                .is_some_and(|x| REPORT_KINDS.contains(&x.to_string_lossy().as_ref()));
        if ours {
            continue;
        }
        let from = entry.path();
        let to = tmp.join(&name);
        let copied = if from.is_dir() {
            copy_tree(&from, &to)
        } else {
            fs::copy(&from, &to).map(|_| ())
        };
        copied.map_err(|e| {
            folder_err(
                &from,
                format!("cannot carry it over into the new report: {e}"),
            )
        })?;
    }
    Ok(())
}

/// Copies a folder and everything in it.
fn copy_tree(from: &Path, to: &Path) -> std::io::Result<()> {
    fs::create_dir_all(to)?;
    for entry in fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            fs::copy(entry.path(), target)?;
        }
    }
    Ok(())
}

/// Reads `DIR/results.json` back into a [`Report`].
pub fn read_results(dir: &Path) -> Result<Report, ReportError> {
    read_results_text(dir).map(|(r, _)| r)
}

/// Reads `DIR/results.json` back into a [`Report`], returning its text too.
pub fn read_results_text(dir: &Path) -> Result<(Report, String), ReportError> {
    let path = dir.join("results.json");
    let text = fs::read_to_string(&path).map_err(|e| ReportError::Results {
        path: path.clone(),
        reason: format!("cannot read: {e}"),
    })?;
    let report: Report = serde_json::from_str(&text).map_err(|e| ReportError::Results {
        path: path.clone(),
        reason: format!("line {}, column {}: {e}", e.line(), e.column()),
    })?;
    super::limits::check_numbers(&text, &path)?;
    if report.schema != SCHEMA {
        return Err(ReportError::Results {
            path,
            reason: format!("schema is {:?}, expected {SCHEMA:?}", report.schema),
        });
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
            ranking: "nose matters most".into(),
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
        assert_eq!(read_results(&dir).unwrap(), sample());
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
    fn a_persons_files_survive_a_new_report_and_stale_figures_do_not() {
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("rep");
        write_report(&dir, &sample()).unwrap();
        fs::write(dir.join("my_notes.txt"), "shot 4 was a double feed").unwrap();
        fs::create_dir(dir.join("photos")).unwrap();
        fs::write(dir.join("photos").join("shot4.jpg"), [0xff, 0xd8]).unwrap();
        fs::write(dir.join("half_normal_old_run.svg"), "<svg/>").unwrap();
        write_report(&dir, &sample()).unwrap();
        assert_eq!(
            fs::read_to_string(dir.join("my_notes.txt")).unwrap(),
            "shot 4 was a double feed"
        );
        assert_eq!(
            fs::read(dir.join("photos").join("shot4.jpg")).unwrap(),
            [0xff, 0xd8]
        );
        assert!(!dir.join("half_normal_old_run.svg").exists());
        assert!(dir.join("results.json").is_file());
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
