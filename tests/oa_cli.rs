//! End-to-end tests of `ricochet oa` and `ricochet design` on real files, run through the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ricochet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .output()
        .expect("the ricochet binary runs")
}

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference/oa")
        .join(name)
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    serde_json::from_str(&stdout(o)).unwrap_or_else(|e| panic!("{e}: {}", stdout(o)))
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

#[test]
fn list_json_has_name_runs_levels_strength() {
    let o = ricochet(&["oa", "list", "--format", "json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    let arr = v.as_array().unwrap();
    assert!(arr.len() >= 18);
    for e in arr {
        assert!(
            e["name"].is_string()
                && e["runs"].is_u64()
                && e["levels"].is_array()
                && e["strength"].is_u64()
        );
        assert_eq!(e["strength"], 2, "{}", e["name"]);
    }
    let l18 = arr.iter().find(|e| e["name"] == "L18(2^1 3^7)").unwrap();
    assert_eq!(l18["levels"], serde_json::json!([2, 3, 3, 3, 3, 3, 3, 3]));
    assert_eq!(l18["runs"], 18);
}

#[test]
fn show_csv_matches_the_printed_tables() {
    for (name, file) in [
        ("L9", "L9_3^4.csv"),
        ("l18", "L18_2^1_3^7.csv"),
        ("L16(4^5)", "L16_4^5.csv"),
        ("L27", "L27_3^13.csv"),
    ] {
        let o = ricochet(&["oa", "show", name, "--format", "csv"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let want = std::fs::read_to_string(reference(file))
            .unwrap()
            .replace("\r\n", "\n");
        assert_eq!(stdout(&o), want, "{name}");
    }
    let o = ricochet(&["oa", "show", "L36(2^11 3^12)", "--format", "json"]);
    let v = json(&o);
    assert_eq!(v["runs"], 36);
    assert_eq!(v["levels"].as_array().unwrap().len(), 23);
    assert_eq!(v["rows"].as_array().unwrap().len(), 36);
    let o = ricochet(&["oa", "show", "L9"]);
    assert!(stdout(&o).contains("L9(3^4)"));
}

#[test]
fn unknown_name_lists_the_catalogue() {
    let o = ricochet(&["oa", "show", "L17"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("L17") && stderr(&o).contains("L36(2^3 3^13)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn constructed_arrays_verify_through_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let o = ricochet(&[
        "oa",
        "construct",
        "--family",
        "rao-hamming",
        "--levels",
        "3",
        "--runs",
        "81",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert_eq!(text.lines().count(), 82);
    assert_eq!(text.lines().next().unwrap().split(',').count(), 40);
    let f = write(&dir, "rh81.csv", &text);
    let v = json(&ricochet(&["oa", "verify", &f, "--format", "json"]));
    assert_eq!(v["strength"], 2);
    assert_eq!(v["balanced"], true);
    let o = ricochet(&[
        "oa",
        "construct",
        "--family",
        "bush",
        "--levels",
        "5",
        "--strength",
        "3",
        "--format",
        "json",
    ]);
    let v = json(&o);
    assert_eq!(
        (v["runs"].as_u64(), v["strength"].as_u64()),
        (Some(125), Some(3))
    );
    for (family, extra) in [
        ("addelman-kempthorne", vec!["--levels", "3"]),
        ("hadamard", vec!["--runs", "20"]),
        ("plackett-burman", vec!["--runs", "12"]),
        ("bose", vec!["--levels", "7"]),
        ("replacement", vec!["--runs", "32"]),
        (
            "difference-scheme",
            vec!["--runs", "36", "--spec", "2^3 3^13"],
        ),
    ] {
        let mut args = vec!["oa", "construct", "--family", family, "--format", "json"];
        args.extend(extra);
        let o = ricochet(&args);
        assert!(o.status.success(), "{family}: {}", stderr(&o));
        assert_eq!(json(&o)["strength"], 2, "{family}");
    }
    let o = ricochet(&["oa", "construct", "--family", "hadamard", "--runs", "92"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn verify_reference_l18() {
    let f = reference("L18_2^1_3^7.csv");
    let o = ricochet(&[
        "oa",
        "verify",
        f.to_str().unwrap(),
        "--levels",
        "2,3,3,3,3,3,3,3",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["strength"], 2);
    assert_eq!(v["balanced"], true);
    assert!((v["d_efficiency"].as_f64().unwrap() - 1.0).abs() < 1e-12);
    // properties.json: GWLP of L18 = [1, 0, 0, 28, 52.5, 52.5, 70, 33, 6].
    let g: Vec<f64> = v["gwlp"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = [1.0, 0.0, 0.0, 28.0, 52.5, 52.5, 70.0, 33.0, 6.0];
    assert!(
        g.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-9),
        "{g:?}"
    );
    // Claiming strength 3 fails the check.
    let o = ricochet(&["oa", "verify", f.to_str().unwrap(), "--strength", "3"]);
    assert_eq!(o.status.code(), Some(3));
    assert!(stderr(&o).contains("strength 3"), "{}", stderr(&o));
}

#[test]
fn malformed_files_exit_2_naming_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "ragged.csv",
            "c1,c2,c3\n1,1,1\n1,2\n2,1,2\n2,2,1\n",
            vec![],
            ":3:",
            "ragged",
        ),
        (
            "word.csv",
            "c1,c2\n1,1\n1,two\n2,1\n2,2\n",
            vec![],
            ":3:",
            "'two'",
        ),
        (
            "range.csv",
            "c1,c2\n1,1\n1,2\n2,3\n2,1\n",
            vec!["--levels", "2,2"],
            ":4:",
            "1..=2",
        ),
        ("empty.csv", "", vec![], "empty.csv", "empty"),
        ("header.csv", "c1,c2\n", vec![], "header.csv", "no runs"),
    ];
    for (name, text, extra, at, what) in cases {
        let f = write(&dir, name, text);
        let mut args = vec!["oa", "verify", f.as_str()];
        args.extend(extra);
        let o = ricochet(&args);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(name) && e.contains(at) && e.contains(what),
            "{name}: {e}"
        );
    }
}

#[test]
fn balanced_but_not_orthogonal_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    // Every column holds 1 and 2 twice, but c1 and c2 are the same column: not orthogonal.
    let f = write(&dir, "bad.csv", "c1,c2,c3\n1,1,1\n1,1,2\n2,2,1\n2,2,2\n");
    let o = ricochet(&["oa", "verify", &f, "--format", "json"]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["balanced"], true);
    assert_eq!(v["strength"], 1);
    assert!(stderr(&o).contains("c1-c2"), "{}", stderr(&o));
}

#[test]
fn design_plan_writes_a_reproducible_run_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let out_s = out.to_str().unwrap();
    let args = [
        "design",
        "plan",
        "--factor",
        "nose=flat,hemispherical,ogive,conical",
        "--factor",
        "velocity_m_s=800,900,1000",
        "--replicates",
        "2",
        "--seed",
        "7",
        "--out",
        out_s,
    ];
    let o = ricochet(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    // Issue 18: the 4 x 3 full factorial (12 runs, balanced) rather than L16(4^5) with a dummy
    // level; twice replicated, 24 shots.
    assert!(
        stdout(&o).contains("full factorial 4x3") && stdout(&o).contains("column"),
        "{}",
        stdout(&o)
    );
    let first = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = first.lines().collect();
    assert_eq!(lines[0], "run,block,replicate,std_order,nose,velocity_m_s");
    assert_eq!(lines.len(), 1 + 24);
    assert!(ricochet(&args).status.success());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), first);
    // JSON out and summary, with an interaction.
    let jout = dir.path().join("runs.json");
    let o = ricochet(&[
        "design",
        "plan",
        "--factor",
        "a=lo,hi",
        "--factor",
        "b=lo,hi",
        "--factor",
        "c=lo,hi",
        "--interaction",
        "a:b",
        "--out",
        jout.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = json(&o);
    assert_eq!(v["array"], "L8(2^7)");
    assert_eq!(v["interactions"][0]["columns"], serde_json::json!([3]));
    let sheet: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&jout).unwrap()).unwrap();
    assert_eq!(sheet["rows"].as_array().unwrap().len(), 8);
}

#[test]
fn design_plan_says_when_nothing_fits() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    // 30 x 30 x 30 levels: the full factorial (27000 runs) is beyond the candidates' 10000.
    let levels = (1..=30)
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let fa = format!("a={levels}");
    let fb = format!("b={levels}");
    let fc = format!("c={levels}");
    let o = ricochet(&[
        "design",
        "plan",
        "--factor",
        &fa,
        "--factor",
        &fb,
        "--factor",
        &fc,
        "--interaction",
        "a:b",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no array"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    // `ricochet oa construct ... | head -1` on a 2 MB array (far more than a pipe buffer holds):
    // the reader goes away after one line. The binary must stop without a panic message (Rust's
    // "failed printing to stdout: Broken pipe", exit 101); with SIGPIPE at its default it ends
    // by the signal, like `cat`.
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args([
            "oa",
            "construct",
            "--family",
            "rao-hamming",
            "--levels",
            "2",
            "--runs",
            "1024",
            "--format",
            "csv",
        ])
        .env("RUST_BACKTRACE", "1")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("c1,c2,"), "{first}");
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(out.status.code(), Some(101), "{err}");
}
