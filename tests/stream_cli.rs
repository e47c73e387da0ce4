//! A log read in chunks gives the same bytes as the log read in one chunk (issue 16 item 7):
//! `velocity` and `summary` in every format, on the shipped logs and on logs made to put
//! duplicate ids, mass lots, comments and quoted line breaks across chunk boundaries, at chunk
//! sizes from one row up; `critical-angle --data` on its shots file and on a long one.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs the binary; returns (exit code, stdout, stderr) as bytes and text.
fn run(args: &[&str]) -> (i32, Vec<u8>, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = common::run(args);
    (
        status.code().unwrap_or(-1),
        stdout,
        String::from_utf8_lossy(&stderr).into_owned(),
    )
}

/// `args` with `--chunk-rows N` gives the stdout, stderr and exit code of `args` alone (the
/// default chunk holds every row of these files).
fn same_in_chunks(args: &[&str], chunks: &[usize]) {
    let whole = run(args);
    for n in chunks {
        let text = n.to_string();
        let mut chunked: Vec<&str> = args.to_vec();
        chunked.extend(["--chunk-rows", &text]);
        let got = run(&chunked);
        assert_eq!(got.0, whole.0, "exit code, chunk {n}: {args:?}");
        assert!(
            got.1 == whole.1,
            "stdout differs at chunk {n}: {args:?}\n--- whole\n{}\n--- chunked\n{}",
            String::from_utf8_lossy(&whole.1),
            String::from_utf8_lossy(&got.1)
        );
        assert_eq!(got.2, whole.2, "stderr, chunk {n}: {args:?}");
    }
}

/// A log with what must be seen across chunks: an id repeated far apart (three times, once on a
/// row with its own faults), another repeated on neighbouring rows, a lot of seven with one
/// mass off, comment and blank lines mid-file, a quoted note over two lines, an unknown
/// outcome word, a row without an id.
fn tricky_log(dir: &Path) -> PathBuf {
    let mut text = String::from(
        "# made for tests/stream_cli.rs\nshot_id,charge_g,nose,material,mass_g,spacing_m,interval_us,outcome,notes\n",
    );
    let rows = [
        "S1,30,ogive,steel,80.00,1,1250,ricochet,",
        "S2,30,ogive,steel,80.05,1,1249.5,embed,",
        "S3,40,ogive,steel,86.00,1,1100,penetrate,mass off",
        "# a note in the middle",
        "",
        "S4,40,OGIVE,Steel,79.95,1,1101,ricochett,\"two\nlines\"",
        "S1,40,ogive,steel,80.00,1,0,ricochet,again",
        "S5,30,flat,steel,50.00,1,1251,ricochet,",
        ",30,flat,steel,50.00,1,1251,ricochet,no id",
        "S6,40,flat,steel,50.01,1,1098,no test,",
        "S6,40,flat,steel,50.00,1,1097,embed,twice in a row",
        "S7,30,ogive,steel,80.02,1,---,ricochet,no trigger",
        "S8,30,ogive,steel,79.99,1,1248,ricochet,",
        "S1,30,ogive,steel,80.01,1,1252,ricochet,third time",
        "S9,40,ogive,steel,80.03,1,1102,embed,",
    ];
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    common::write(dir, "tricky.csv", &text)
}

#[test]
fn velocity_in_chunks_is_byte_identical_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let tricky = tricky_log(dir.path());
    let logs = [
        tricky,
        repo("datasets/example_timer_log.csv"),
        repo("tests/data/log_rejects.csv"),
        repo("tests/data/log_screens.csv"),
        repo("tests/data/crlf.csv"),
    ];
    for log in &logs {
        for format in ["table", "json", "csv", "markdown"] {
            same_in_chunks(&["velocity", s(log), "--format", format], &[1, 2, 3, 7, 16]);
        }
    }
}

#[test]
fn summary_in_chunks_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let tricky = tricky_log(dir.path());
    let example = repo("datasets/example_timer_log.csv");
    for log in [&tricky, &example] {
        for format in ["table", "json", "csv"] {
            same_in_chunks(
                &[
                    "summary",
                    s(log),
                    "--format",
                    format,
                    "--target-velocity-m-s",
                    "850",
                ],
                &[1, 4, 13],
            );
        }
    }
    same_in_chunks(
        &["summary", s(&tricky), "--by", "nose", "--format", "json"],
        &[1, 5],
    );
}

#[test]
fn rejects_file_and_parquet_logs_in_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let tricky = tricky_log(dir.path());
    let whole = dir.path().join("whole.csv");
    let chunked = dir.path().join("chunked.csv");
    assert_eq!(run(&["velocity", s(&tricky), "--rejects", s(&whole)]).0, 0);
    assert_eq!(
        run(&[
            "velocity",
            s(&tricky),
            "--rejects",
            s(&chunked),
            "--chunk-rows",
            "2"
        ])
        .0,
        0
    );
    let whole_text = std::fs::read_to_string(&whole).unwrap();
    assert_eq!(whole_text, std::fs::read_to_string(&chunked).unwrap());
    // S1 three times (lines 3, 10, 17: S4's note spans lines 8-9), S6 twice (13, 14), S3 off
    // its lot's median: the nine ogive/steel masses sorted put 80.01 fifth.
    assert!(
        whole_text.contains("duplicate shot_id 'S1' (lines 3, 10, 17)"),
        "{whole_text}"
    );
    assert!(
        whole_text.contains("duplicate shot_id 'S6' (lines 13, 14)"),
        "{whole_text}"
    );
    assert!(
        whole_text.contains("median 80.01 of lot ogive/steel"),
        "{whole_text}"
    );
    assert!(
        whole_text.contains("interval_zero; duplicate_shot_id"),
        "{whole_text}"
    );
    assert!(whole_text.contains("mass_g 86 differs"), "{whole_text}");
    let parquet = repo("tests/data/parquet/log_double.parquet");
    for format in ["table", "json"] {
        same_in_chunks(&["velocity", s(&parquet), "--format", format], &[1, 7, 50]);
    }
}

#[test]
fn critical_angle_data_in_chunks_matches_and_finds_ids_across_chunks() {
    let shots = repo("tests/data/shots_binary.csv");
    let whole = run(&[
        "critical-angle",
        "--data",
        s(&shots),
        "--by",
        "nose",
        "--format",
        "json",
    ]);
    assert_eq!(whole.0, 0, "{}", whole.2);
    // A long file (chunks of 2^18 rows): the same shots 40 000 times over with fresh ids give
    // the same groups with 40 000 times the counts; an id repeated 300 000 rows apart is found.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(&shots).unwrap();
    let body: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    let mut long = String::from("shot_id,nose,material,obliquity_deg,outcome\n");
    let mut n = 0usize;
    while n < 300_000 {
        for line in &body {
            let rest = line.split_once(',').unwrap().1;
            long.push_str(&format!("x{n},{rest}\n"));
            n += 1;
        }
    }
    let long_path = common::write(dir.path(), "long.csv", &long);
    let (code, out, err) = run(&[
        "critical-angle",
        "--data",
        s(&long_path),
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert!(v[0]["n"].as_u64().unwrap() > 250_000, "{v}");
    long.push_str(&format!("x0,{}\n", body[0].split_once(',').unwrap().1));
    let long_path = common::write(dir.path(), "long_dup.csv", &long);
    // A repeated id 300,000 rows apart, in another chunk: both rows are left out with a
    // warning (as `velocity` rejects them) and the others are fitted.
    let (code, out, err) = run(&[
        "critical-angle",
        "--data",
        s(&long_path),
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("duplicate shot_id 'x0'; rows left out"),
        "{err}"
    );
    let w: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(
        w[0]["n"].as_u64().unwrap() + 1,
        v[0]["n"].as_u64().unwrap(),
        "one shot fewer than without the repeat"
    );
}

/// An unbalanced factorial file with what the streamed reader must see across chunks: numeric
/// levels written two ways (`800` and `800.0` are one level) and out of order, text levels in
/// first-seen order, a comment and a blank line mid-file, responses with many digits.
fn factorial_file(dir: &Path) -> PathBuf {
    let mut text = String::from("# made for tests/stream_cli.rs\nnose,velocity,y1,y2\n");
    let noses = ["ogive", "flat", "conical"];
    let velocities = ["900", "800", "1000", "800.0"];
    for i in 0..40usize {
        if i == 17 {
            text.push_str("# a note\n\n");
        }
        // Fixed pseudo-random responses: 60 + a nose and velocity effect + a wobble.
        let nose = noses[(i * 7 + i / 5) % 3];
        let velocity = velocities[(i * 3 + i / 7) % 4];
        let y1 = 60.0 + (i % 3) as f64 * 1.25 + ((i * 37) % 11) as f64 * 0.0173;
        let y2 = 59.5 + ((i * 13) % 7) as f64 * 0.311;
        text.push_str(&format!("{nose},{velocity},{y1:.4},{y2:.3}\n"));
    }
    common::write(dir, "factorial.csv", &text)
}

/// The JSON of `args` without its `diagnostics` key.
fn json_without_diagnostics(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    let mut v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    v.as_object_mut().unwrap().remove("diagnostics");
    v
}

#[test]
fn anova_streamed_into_cells_matches_the_whole_file_reader() {
    let dir = tempfile::tempdir().unwrap();
    let file = factorial_file(dir.path());
    let table6 = repo("datasets/paper_table6_l9.csv");
    let cases: Vec<Vec<&str>> = vec![
        vec![s(&file), "--response", "y1", "--factors", "nose,velocity"],
        vec![
            s(&file),
            "--response",
            "y1,y2",
            "--factors",
            "velocity,nose",
            "--interaction",
            "nose:velocity",
            "--ss-type",
            "III",
            "--compare",
            "nose",
            "--optimum",
        ],
        vec![
            s(&file),
            "--response",
            "y2",
            "--factors",
            "nose,velocity",
            "--levels",
            "nose=conical,flat,ogive",
            "--ss-type",
            "II",
            "--pool-auto",
        ],
        vec![s(&file), "--response", "y1", "--factors", "nose"],
        vec![
            s(&table6),
            "--response",
            "ricochet_angle_deg",
            "--factors",
            "nose,material,velocity_m_s",
            "--pool",
            "velocity_m_s",
            "--compare",
            "material",
        ],
    ];
    for case in &cases {
        let mut args = vec!["anova"];
        args.extend(case);
        // The whole-file reader (taken with --diagnostics) and the cells give the same report,
        // in every format and at every chunk size.
        let mut json = args.clone();
        json.extend(["--format", "json"]);
        let streamed = json_without_diagnostics(&json);
        let mut whole = json.clone();
        whole.push("--diagnostics");
        assert_eq!(streamed, json_without_diagnostics(&whole), "{args:?}");
        for format in ["table", "json", "csv"] {
            let mut a = args.clone();
            a.extend(["--format", format]);
            same_in_chunks(&a, &[1, 2, 7]);
        }
    }
    // Errors name the same line at any chunk size (a factor's error before a response's).
    let bad = common::write(
        dir.path(),
        "bad.csv",
        "nose,y\nogive,1\nflat,x\nogive,3\n,4\n",
    );
    let args = ["anova", s(&bad), "--response", "y", "--factors", "nose"];
    let (code, _, err) = run(&args);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("line 5") && err.contains("'nose'"), "{err}");
    same_in_chunks(&args, &[1, 2, 3]);
}
