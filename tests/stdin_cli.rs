//! `-` reads standard input wherever a command takes a file (issue 14 item 9): for each reading
//! command, the output from `-` with the file on standard input is byte for byte the output from
//! the file's path; errors name `<stdin>`; a second `-` is refused.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// Runs the binary from the repository root with `stdin` fed to its standard input.
fn run_with_stdin(args: &[&str], stdin: &[u8], cwd: &Path) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .current_dir(cwd)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs");
    let mut pipe = child.stdin.take().unwrap();
    match pipe.write_all(stdin) {
        Ok(()) => {}
        // A command that refuses its arguments exits before it reads its input, so the write
        // may find the pipe closed: the exit code and message are what the test checks.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
        Err(e) => panic!("writing the child's standard input: {e}"),
    }
    drop(pipe);
    child.wait_with_output().unwrap()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The command with `file` in place of `-`, then with `file` on standard input: same output.
fn same_from_stdin(args: &[&str], file: &str) {
    let with_path: Vec<String> = args
        .iter()
        .map(|a| match *a {
            "-" => file.to_string(),
            "--data=-" => format!("--data={file}"),
            _ => a.to_string(),
        })
        .collect();
    let with_path: Vec<&str> = with_path.iter().map(String::as_str).collect();
    let from_file = run_with_stdin(&with_path, b"", root());
    assert!(
        from_file.status.success(),
        "{with_path:?}: {}",
        String::from_utf8_lossy(&from_file.stderr)
    );
    let bytes = std::fs::read(root().join(file)).unwrap();
    let from_stdin = run_with_stdin(args, &bytes, root());
    assert!(
        from_stdin.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&from_stdin.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&from_stdin.stdout),
        String::from_utf8_lossy(&from_file.stdout),
        "{args:?}"
    );
    assert!(!from_stdin.stdout.is_empty(), "{args:?} printed nothing");
}

#[test]
fn every_reading_command_takes_dash() {
    // (the command, with `-` where the file goes; the file)
    let cases = [
        ("velocity - --format csv", "datasets/example_timer_log.csv"),
        ("velocity - --format json", "tests/data/parquet/log_double.parquet"),
        ("summary - --format json", "datasets/example_timer_log.csv"),
        (
            "anova - --response ricochet_angle_deg --factors nose,material,velocity_m_s --format json",
            "datasets/paper_table6_l9.csv",
        ),
        (
            "range - --response ricochet_angle_deg --factors nose,material,velocity_m_s",
            "datasets/paper_table6_l9.csv",
        ),
        (
            "regress - --y ricochet_angle_deg --x velocity_m_s --degree 2 --format json",
            "datasets/paper_table7_angle_vs_velocity.csv",
        ),
        (
            "critical-angle --data - --by nose,material --format json",
            "tests/data/shots_binary.csv",
        ),
        (
            "plan next --method neyer --history - --format json",
            "tests/data/plan/history_langlie.csv",
        ),
        (
            "critical-angle --data=- --by nose,material",
            "tests/data/shots_binary.csv",
        ),
    ];
    for (command, file) in cases {
        let args: Vec<&str> = command.split_whitespace().collect();
        same_from_stdin(&args, file);
    }
}

#[test]
fn errors_name_stdin_and_a_second_dash_is_refused() {
    let out = run_with_stdin(
        &["regress", "-", "--y", "b", "--x", "a"],
        b"a,b\n1,x\n",
        root(),
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("<stdin>") && err.contains("line 2"), "{err}");
    assert!(
        !err.contains("ricochet-stdin-"),
        "the temporary copy is not named: {err}"
    );

    let out = run_with_stdin(&["audit", "-", "--published", "-"], b"x\n", root());
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("more than once"));
}

#[test]
fn a_study_on_stdin_reads_its_data_from_the_working_folder() {
    let dir = tempfile::tempdir().unwrap();
    let study = std::fs::read(root().join("designs/xue2016-table7.toml")).unwrap();
    let out_dir = dir.path().join("t7");
    let out = run_with_stdin(
        &["run", "-", "--out", out_dir.to_str().unwrap(), "--quiet"],
        &study,
        &root().join("designs"),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let results = std::fs::read_to_string(out_dir.join("results.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&results).unwrap();
    // The same quadratic as the study read from its file (R^2 0.993 in the README's tour).
    let r2 = json["regression"]["r_squared"].as_f64().unwrap();
    assert!((r2 - 0.993).abs() < 5e-4, "{r2}");
}
