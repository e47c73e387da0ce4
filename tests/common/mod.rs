//! Helpers shared by the end-to-end test files that run the analysis commands: write an input
//! file, run the built binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the `ricochet` binary with `args`.
pub fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .output()
        .expect("binary runs")
}

/// Runs the `ricochet` binary with `head` (each kept whole: paths) followed by the
/// whitespace-separated words of `tail` (the literal flags and values).
#[allow(dead_code)] // not every test file that includes this module runs the binary this way
pub fn run_split(head: &[&str], tail: &str) -> Output {
    let mut args: Vec<&str> = head.to_vec();
    args.extend(tail.split_whitespace());
    run(&args)
}

/// Runs `ricochet CMD FILE TAIL` on a temporary file `name` holding `text` (`tail` split as in
/// [`run_split`]).
#[allow(dead_code)] // not every test file that includes this module runs the binary this way
pub fn run_on(name: &str, text: &str, cmd: &str, tail: &str) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), name, text);
    run_split(&[cmd, f.to_str().unwrap()], tail)
}

/// The standard error of a run refused as bad input (exit 2; its stdout shown otherwise).
#[allow(dead_code)] // not every test file that includes this module checks refusals
pub fn refused(o: &Output) -> String {
    assert_eq!(
        o.status.code(),
        Some(2),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `ricochet run STUDY --out OUT --quiet`, asserts it succeeded and returns its
/// `results.json`.
#[allow(dead_code)] // not every test file that includes this module runs studies
pub fn run_study(study: &Path, out: &Path) -> serde_json::Value {
    let o = run(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        o.status.success(),
        "{}: {}",
        study.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap()
}
