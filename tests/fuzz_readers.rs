//! Fuzzing that stays (issue 16, item 8): one target per reader (timer-log CSV, shot record,
//! factorial file, study TOML, parameter TOML, results.json, Parquet, array CSV), seeded from the
//! shipped files in datasets/, designs/, params/ and tests/data, and a deterministic mutation loop
//! over them: byte flips, truncation, duplication of a slice or a line, deletion of a line, and
//! numbers swapped for 1e400, nan, -0, huge or tiny values. Every case calls the library reader
//! directly inside `catch_unwind` on its own thread with a time limit: a panic, an abort-like
//! failure or a case over the limit fails the test and prints the case (reader, seed file, case
//! number) so it can be replayed and kept below as a regression test.
//!
//! CI runs `FUZZ_CASES` (default 400) cases per reader with a fixed seed; run more locally with
//! `FUZZ_CASES=5000 cargo test --test fuzz_readers`, and another sequence with `FUZZ_SEED=N`.

use ricochet::data::schema::{read_log, ColumnMap};
use ricochet::model::ModelParams;
use ricochet::stats::factorial::{from_table, FactorialRequest};
use ricochet::study::Study;
use ricochet::table::{read_csv_bytes, read_parquet, read_table, CsvOptions};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// Wall-clock limit of one case (debug build, a busy 2-core machine).
const CASE_TIMEOUT: Duration = Duration::from_secs(20);

/// SplitMix64: a tiny deterministic generator, the same sequence on every platform.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

/// Values a number is swapped for: overflow, not-a-number, signed zero, the extremes of the
/// integer and floating types, a subnormal, and plain bad signs.
const HOSTILE_NUMBERS: [&str; 12] = [
    "1e400",
    "nan",
    "-0",
    "inf",
    "1e308",
    "-1e308",
    "1e-320",
    "18446744073709551615",
    "-9223372036854775809",
    "1e300",
    "0",
    "-1",
];

/// Spans of the numeric tokens of `bytes`.
fn number_spans(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i].is_ascii_digit() {
            let s = i;
            while i < bytes.len()
                && (bytes[i].is_ascii_digit()
                    || matches!(bytes[i], b'.' | b'e' | b'E' | b'-' | b'+'))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Line spans (start, end including the newline).
fn line_spans(bytes: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut s = 0;
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'\n' {
            out.push((s, i + 1));
            s = i + 1;
        }
    }
    if s < bytes.len() {
        out.push((s, bytes.len()));
    }
    out
}

/// One to three mutations of `seed`.
fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..1 + rng.below(3) {
        match rng.below(7) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            1 => b.truncate(rng.below(b.len() + 1)),
            2 if !b.is_empty() => {
                let s = rng.below(b.len());
                let e = (s + 1 + rng.below(64)).min(b.len());
                let at = rng.below(b.len() + 1);
                let copy = b[s..e].to_vec();
                b.splice(at..at, copy);
            }
            3 | 4 => {
                let spans = number_spans(&b);
                if !spans.is_empty() {
                    let (s, e) = spans[rng.below(spans.len())];
                    let v = HOSTILE_NUMBERS[rng.below(HOSTILE_NUMBERS.len())];
                    b.splice(s..e, v.bytes());
                }
            }
            5 => {
                let lines = line_spans(&b);
                if !lines.is_empty() {
                    let (s, e) = lines[rng.below(lines.len())];
                    b.drain(s..e);
                }
            }
            _ => {
                let lines = line_spans(&b);
                if !lines.is_empty() {
                    let (s, e) = lines[rng.below(lines.len())];
                    let copy = b[s..e].to_vec();
                    b.splice(e..e, copy);
                }
            }
        }
    }
    b
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped files of `dir` ending in `ext` whose name passes `keep`.
fn seeds(dir: &str, ext: &str, keep: impl Fn(&str) -> bool) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap_or_else(|e| panic!("{dir}: {e}"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension().is_some_and(|x| x == ext)
                && keep(&p.file_name().unwrap().to_string_lossy())
        })
        .collect();
    out.sort();
    assert!(!out.is_empty(), "no seeds in {dir}");
    out
}

fn cases() -> usize {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400)
}

fn base_seed() -> u64 {
    std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(16)
}

/// Runs `read` on `input` on its own thread: Err with the panic message or the timeout.
fn run_case<F>(read: F, input: Vec<u8>) -> Result<(), String>
where
    F: Fn(&[u8]) + Send + Sync + 'static + Clone,
{
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| read(&input)));
            let _ = tx.send(r.map_err(|p| {
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "a panic".into())
            }));
        })
        .expect("a fuzz thread starts");
    match rx.recv_timeout(CASE_TIMEOUT) {
        Ok(r) => r,
        Err(_) => Err(format!("no answer within {CASE_TIMEOUT:?} (a hang)")),
    }
}

/// The generator of one reader's cases.
fn reader_rng(name: &str, seed: u64) -> Rng {
    Rng(seed
        ^ name
            .bytes()
            .fold(0u64, |h, b| h.wrapping_mul(31) ^ b as u64))
}

/// The mutation loop of one reader over its seeds; panics listing every failing case.
fn fuzz<F>(name: &str, seed_bytes: &[(String, Vec<u8>)], read: F)
where
    F: Fn(&[u8]) + Send + Sync + 'static + Clone,
{
    // The seeds themselves first: the shipped files must read without a panic.
    let mut failures = Vec::new();
    for (file, bytes) in seed_bytes {
        if let Err(e) = run_case(read.clone(), bytes.clone()) {
            failures.push(format!("{name}: seed {file} unmutated: {e}"));
        }
    }
    let mut rng = Rng(base_seed()
        ^ name
            .bytes()
            .fold(0u64, |h, b| h.wrapping_mul(31) ^ b as u64));
    for case in 0..cases() {
        let (file, bytes) = &seed_bytes[case % seed_bytes.len()];
        let input = mutate(bytes, &mut rng);
        if let Err(e) = run_case(read.clone(), input.clone()) {
            let shown = String::from_utf8_lossy(&input[..input.len().min(400)]).into_owned();
            failures.push(format!(
                "{name}: case {case} from {file}: {e}\n--- input (first 400 bytes):\n{shown}"
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} failing case(s):\n{}",
        failures.len(),
        failures.join("\n\n")
    );
}

fn load(paths: &[PathBuf]) -> Vec<(String, Vec<u8>)> {
    paths
        .iter()
        .map(|p| (p.display().to_string(), std::fs::read(p).unwrap()))
        .collect()
}

/// Writes `bytes` to a fresh temporary file called `name` and calls `f` with its path.
fn with_file(name: &str, bytes: &[u8], f: impl FnOnce(&Path)) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    f(&p);
}

#[test]
fn timer_log_reader_survives_mutations() {
    let seeds = load(
        &[
            seeds("datasets", "csv", |n| n.contains("timer_log")),
            seeds("tests/data", "csv", |n| {
                n.starts_with("log_") || n == "crlf.csv" || n == "bom.csv"
            }),
        ]
        .concat(),
    );
    fuzz("timer log", &seeds, |b| {
        with_file("log.csv", b, |p| {
            if let Ok(log) = read_log(p, &ColumnMap::default()) {
                let _ = ricochet::data::process::process(&log, &Default::default());
            }
        })
    });
}

#[test]
fn shot_record_reader_survives_mutations() {
    let seeds = load(&seeds("tests/data", "csv", |n| n.starts_with("shots_")));
    fuzz("shot record", &seeds, |b| {
        with_file("shots.csv", b, |p| {
            let _ = ricochet::plan::history::read_history(p, "obliquity_deg", None);
            let _ = ricochet::plan::history::read_history(
                p,
                "velocity_m_s",
                Some(("ogive", "35CrMnSi")),
            );
        })
    });
}

#[test]
fn factorial_reader_survives_mutations() {
    let seeds = load(
        &[
            seeds("datasets", "csv", |n| {
                n.starts_with("paper_table6_l9") || n.starts_with("paper_table7")
            }),
            seeds("tests/data", "csv", |n| {
                [
                    "anova_unbalanced.csv",
                    "oneway_tukey.csv",
                    "l9_missing_run.csv",
                    "regress_lof.csv",
                ]
                .contains(&n)
            }),
        ]
        .concat(),
    );
    fuzz("factorial", &seeds, |b| {
        let Ok(t) = read_csv_bytes(
            Path::new("f.csv"),
            b.to_vec(),
            CsvOptions { all_text: true },
        ) else {
            return;
        };
        // Whatever the columns, ask for the last as the response and the others as factors.
        let names = t.column_names();
        if let Some((y, xs)) = names.split_last() {
            let req = FactorialRequest {
                responses: vec![y.clone()],
                factors: xs.iter().take(3).cloned().collect(),
                levels: Vec::new(),
            };
            let _ = from_table(&t, &req);
        }
    });
}

#[test]
fn study_reader_survives_mutations() {
    let seeds = load(&seeds("designs", "toml", |_| true));
    fuzz("study", &seeds, |b| {
        let text = String::from_utf8_lossy(b).into_owned();
        let origin = PathBuf::from("fuzz.toml");
        if let Ok(s) = Study::from_text(text, origin, root().join("designs"), "fuzz") {
            let _ = ricochet::study::plan(&s);
        }
    });
}

#[test]
fn parameter_reader_survives_mutations() {
    let seeds = load(&seeds("params", "toml", |_| true));
    fuzz("parameters", &seeds, |b| {
        let _ = ModelParams::from_toml(&String::from_utf8_lossy(b), "fuzz.toml");
    });
}

#[test]
fn results_json_reader_survives_mutations() {
    let study = Study::load(&root().join("designs/xue2016-table6.toml")).unwrap();
    let opts = ricochet::study::RunOptions {
        jobs: Some(1),
        quiet: true,
    };
    let rep = ricochet::study::run(&study, &opts).unwrap();
    let json = serde_json::to_string_pretty(&rep).unwrap().into_bytes();
    fuzz(
        "results.json",
        &[("xue2016-table6 results.json".into(), json)],
        |b| {
            let dir = tempfile::tempdir().expect("a temporary folder");
            std::fs::write(dir.path().join("results.json"), b).unwrap();
            let _ = ricochet::report::read_results_text(dir.path());
        },
    );
}

/// A Parquet copy of a CSV seed: every column as text, and as f64 where it is numeric.
fn parquet_of(path: &Path) -> Vec<u8> {
    use polars::prelude::{Column, DataFrame, ParquetWriter};
    let t = read_table(path, CsvOptions::default()).unwrap();
    let mut cols = Vec::new();
    for name in t.column_names() {
        let c = match t.numbers(&name) {
            Ok(v) => Column::new(name.as_str().into(), v),
            Err(_) => Column::new(name.as_str().into(), t.text(&name).unwrap()),
        };
        cols.push(c);
    }
    let mut df = DataFrame::new(t.height(), cols).unwrap();
    let mut buf = Vec::new();
    ParquetWriter::new(&mut buf).finish(&mut df).unwrap();
    buf
}

fn parquet_seeds() -> Vec<(String, Vec<u8>)> {
    let csvs = [
        root().join("datasets/example_timer_log.csv"),
        root().join("datasets/paper_table6_l9.csv"),
        root().join("tests/data/shots_binary.csv"),
    ];
    csvs.iter()
        .map(|p| (format!("{} as Parquet", p.display()), parquet_of(p)))
        .collect()
}

/// The Parquet reader.
#[test]
fn parquet_reader_survives_mutations() {
    let seeds = parquet_seeds();
    fuzz("parquet", &seeds, |b| {
        with_file("t.parquet", b, |p| {
            let _ = read_parquet(p);
        })
    });
}

#[test]
fn array_csv_reader_survives_mutations() {
    let dir = tempfile::tempdir().unwrap();
    let mut seeds = load(&seeds("tests/data", "csv", |n| n == "design.csv"));
    for name in ["L9", "L18", "L16", "L8"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_ricochet"))
            .args(["oa", "show", name, "--format", "csv"])
            .output()
            .unwrap();
        assert!(out.status.success(), "oa show {name}");
        let p = dir.path().join(format!("{name}.csv"));
        std::fs::write(&p, &out.stdout).unwrap();
        seeds.push((format!("oa show {name}"), out.stdout));
    }
    fuzz("array csv", &seeds, |b| {
        let text = String::from_utf8_lossy(b);
        if let Ok(a) = ricochet::design::csv::parse(&text, "a.csv", None) {
            let _ = ricochet::design::properties::properties(&a.array);
        }
    });
}

/// Cases found by this loop and by the campaign, kept as regression tests.
mod found {
    use super::*;

    #[test]
    fn parquet_case_19_of_seed_16_is_an_error_not_a_panic() {
        // Found by this loop: polars asserted `offset + length <= self.length` on a mutated copy
        // of paper_table6_l9.csv as Parquet; the reader now turns the panic into an error.
        let seeds = parquet_seeds();
        let mut rng = reader_rng("parquet", 16);
        let mut input = Vec::new();
        for case in 0..=19 {
            input = mutate(&seeds[case % seeds.len()].1, &mut rng);
        }
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("case19.parquet");
        std::fs::write(&p, &input).unwrap();
        let r = std::panic::catch_unwind(|| read_parquet(&p).map(|_| ()));
        let e = r
            .expect("no panic")
            .expect_err("a corrupt file is an error");
        assert!(e.to_string().contains("case19.parquet"), "{e}");
    }

    #[test]
    fn a_results_json_with_a_standard_error_of_minus_1e308_is_refused() {
        // Issue 16: `report` hung on it (the figures' axis ranges became infinite).
        let study = Study::load(&root().join("designs/xue2016-table6.toml")).unwrap();
        let opts = ricochet::study::RunOptions {
            jobs: Some(1),
            quiet: true,
        };
        let rep = ricochet::study::run(&study, &opts).unwrap();
        let json = serde_json::to_string_pretty(&rep).unwrap();
        let at = json
            .find("\"std_error\": 1")
            .expect("a numeric standard error");
        let end = at + json[at..].find([',', '\n']).unwrap();
        let bad = format!("{}\"std_error\": -1e308{}", &json[..at], &json[end..]);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("results.json"), &bad).unwrap();
        ricochet::report::read_results_text(dir.path()).expect_err("-1e308 refused");
        std::fs::write(dir.path().join("results.json"), &json).unwrap();
        ricochet::report::read_results_text(dir.path()).expect("the report as written reads back");
        let e = {
            std::fs::write(dir.path().join("results.json"), &bad).unwrap();
            ricochet::report::read_results_text(dir.path())
                .unwrap_err()
                .to_string()
        };
        assert!(
            e.contains("results.json") && e.contains("std_error") && e.contains("-1e308"),
            "{e}"
        );
    }

    #[test]
    fn an_array_of_20000_columns_is_refused_before_the_pairwise_work() {
        let header: Vec<String> = (1..=20_000).map(|i| format!("c{i}")).collect();
        let row: Vec<&str> = (0..20_000)
            .map(|i| if i % 2 == 0 { "1" } else { "2" })
            .collect();
        let text = format!(
            "{}\n{}\n{}\n{}\n{}\n",
            header.join(","),
            row.join(","),
            row.join(","),
            row.join(","),
            row.join(",")
        );
        let e = ricochet::design::csv::parse(&text, "wide.csv", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("wide.csv") && e.contains("20000 columns"), "{e}");
    }

    #[test]
    fn parameter_files_with_absurd_steps_and_tolerances_are_refused_naming_the_line() {
        let base = include_str!("../params/default.toml");
        for (key, bad) in [
            ("scan_step_deg", "1e-9"),
            ("tol_deg", "1e-300"),
            ("rtol", "1e300"),
            ("rtol", "1e-300"),
            ("inertial_coefficient", "1e300"),
            ("shank_static_factor", "1e300"),
        ] {
            let text: String = base
                .lines()
                .map(|l| {
                    if l.starts_with(&format!("{key} =")) {
                        format!("{key} = {bad}")
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n");
            let e = ModelParams::from_toml(&text, "p.toml")
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("p.toml: line ") && e.contains(key),
                "{key} = {bad}: {e}"
            );
        }
    }
}
