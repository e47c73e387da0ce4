//! The README cannot rot: every `ricochet` command in its `sh` code blocks is run, in order, by
//! bash in a temporary copy of the files the repository ships (datasets, designs, params, test
//! data), and must exit 0. A later command may use what an earlier one wrote (`L18.csv`,
//! `fitted.toml`, `sweep-parts`, a report folder).
//!
//! Not run here: lines that are not `ricochet` commands (`cargo install`/`run`/`test`, which CI
//! itself runs, and the benchmark scripts, which take minutes), and lines marked `(cluster)`,
//! which need a Slurm cluster: `scripts/slurm-check` runs those on a real one-node Slurm in CI.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The logical lines of the README's `sh` blocks: continuation lines (`\` at the end) joined.
fn commands(readme: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut pending: Option<(usize, String)> = None;
    for (i, line) in readme.lines().enumerate() {
        let t = line.trim_end();
        if t.starts_with("```") {
            in_sh = t == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let (start, mut text) = pending.take().unwrap_or((i + 1, String::new()));
        match t.strip_suffix('\\') {
            Some(head) => {
                text.push_str(head.trim());
                text.push(' ');
                pending = Some((start, text));
            }
            None => {
                text.push_str(t.trim());
                out.push((start, text));
            }
        }
    }
    out
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

#[test]
fn every_readme_command_runs_against_the_shipped_files() {
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    let all = commands(&readme);
    let tmp = tempfile::tempdir().unwrap();
    for dir in [
        "datasets",
        "designs",
        "params",
        "tests/data",
        "tests/reference",
        "reports",
    ] {
        copy_tree(&repo(dir), &tmp.path().join(dir));
    }
    let bin = env!("CARGO_BIN_EXE_ricochet");
    let mut ran = 0;
    let mut failures = Vec::new();
    for (line, cmd) in &all {
        if !cmd.starts_with("ricochet ") || cmd.contains("(cluster)") {
            continue;
        }
        let out = Command::new("bash")
            .arg("-c")
            .arg(format!("ricochet() {{ \"{bin}\" \"$@\"; }}\n{cmd}"))
            .current_dir(tmp.path())
            .output()
            .expect("bash runs");
        ran += 1;
        if !out.status.success() {
            failures.push(format!(
                "README.md line {line}: `{cmd}` exited {:?}:\n{}",
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    // The README's tour has more than 40 commands; a parser that found none would pass vacuously.
    assert!(ran >= 40, "only {ran} README commands found");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn continuation_lines_are_joined_and_other_blocks_ignored() {
    let text =
        "x\n```sh\nricochet a \\\n    --b 1\nricochet c # note\n```\n```toml\nricochet d\n```\n";
    let c = commands(text);
    assert_eq!(
        c,
        vec![
            (3, "ricochet a --b 1".to_string()),
            (5, "ricochet c # note".to_string())
        ]
    );
}

#[test]
fn shipped_files_name_no_folder_of_the_machine_they_were_written_on() {
    // The data files cite the paper (authors, journal, DOI, table), not a local copy of it.
    let mut offenders = Vec::new();
    for dir in ["datasets", "designs", "params", "docs"] {
        let Ok(entries) = std::fs::read_dir(repo(dir)) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if let Ok(text) = std::fs::read_to_string(&p) {
                for bad in ["/work/", "/root/", "/home/", "/tmp/"] {
                    if text.contains(bad) {
                        offenders.push(format!("{} names {bad}", p.display()));
                    }
                }
            }
        }
    }
    let readme = std::fs::read_to_string(repo("README.md")).unwrap();
    if readme.contains("/work/") {
        offenders.push("README.md names /work/".into());
    }
    assert!(offenders.is_empty(), "{offenders:?}");
}
