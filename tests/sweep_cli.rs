//! End-to-end tests of `ricochet sweep`: sharded runs merged equal the unsharded run bit for
//! bit, bad specs and refused merges exit 2 naming what is wrong, the report draws the map, and
//! the Slurm scripts cover only the shards not yet written.

mod common;

use common::{run, write};
use std::path::Path;
use std::process::Output;

const SPEC: &str = r#"[sweep]
title = "small sweep"
seed = 11
samples = 3
keep = "samples"

[grid]
velocity_m_s = [700, 900, 1100]
obliquity_deg = { from = 55, to = 75, step = 10 }

[scatter]
velocity_m_s = { distribution = "lognormal", sigma = 0.01 }
yaw_deg = { distribution = "normal", sd = 1.5 }
"#;

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn ok(args: &[&str]) -> String {
    let o = run(args);
    let (out, err) = text(&o);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}\nstdout: {out}\nstderr: {err}"
    );
    out
}

fn fails(args: &[&str], code: i32) -> String {
    let o = run(args);
    let (out, err) = text(&o);
    assert_eq!(
        o.status.code(),
        Some(code),
        "{args:?}\nstdout: {out}\nstderr: {err}"
    );
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn three_shards_merged_equal_the_unsharded_run_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = write(d, "small.toml", SPEC);
    let (one, three) = (d.join("one"), d.join("three"));
    ok(&["sweep", "run", s(&spec), "--out", s(&one), "--samples", "4"]);
    for k in ["1/3", "2/3", "3/3"] {
        ok(&[
            "sweep",
            "run",
            s(&spec),
            "--shard",
            k,
            "--out",
            s(&three),
            "--samples",
            "4",
        ]);
    }
    let (r1, r3) = (d.join("r1.parquet"), d.join("r3.parquet"));
    ok(&["sweep", "merge", s(&one), "--out", s(&r1)]);
    ok(&["sweep", "merge", s(&three), "--out", s(&r3)]);
    assert_eq!(std::fs::read(&r1).unwrap(), std::fs::read(&r3).unwrap());
    let c1 = ok(&["sweep", "merge", s(&one), "--format", "csv"]);
    let c3 = ok(&["sweep", "merge", s(&three), "--format", "csv"]);
    assert_eq!(c1, c3);
    // 9 cells x 4 samples, in cell and sample order, numbers in full.
    let lines: Vec<&str> = c1.lines().collect();
    assert_eq!(lines.len(), 1 + 36);
    let header: Vec<&str> = lines[0].split(',').collect();
    for col in [
        "cell",
        "sample",
        "velocity_m_s",
        "obliquity_deg",
        "drawn_velocity_m_s",
        "drawn_yaw_deg",
        "outcome",
        "depth_m",
        "exit_angle_deg",
        "p_ricochet",
        "wilson_low",
        "wilson_high",
        "mean_depth_m",
        "mean_exit_angle_deg",
    ] {
        assert!(header.contains(&col), "{col} missing from {header:?}");
    }
    for (i, l) in lines[1..].iter().enumerate() {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[0], (i / 4).to_string());
        assert_eq!(f[1], (i % 4).to_string());
    }
    // The drawn velocity is printed in full: it reads back to a number off the grid value.
    let vi = header
        .iter()
        .position(|h| *h == "drawn_velocity_m_s")
        .unwrap();
    let v: f64 = lines[1].split(',').nth(vi).unwrap().parse().unwrap();
    assert!(v != 700.0 && (v / 700.0 - 1.0).abs() < 0.06, "{v}");
    // A shard already written for the same spec is skipped.
    let again = ok(&[
        "sweep",
        "run",
        s(&spec),
        "--shard",
        "2/3",
        "--out",
        s(&three),
        "--samples",
        "4",
    ]);
    assert!(again.contains("skipped"), "{again}");
}

#[test]
fn summaries_kept_per_cell_equal_those_of_the_samples() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = write(d, "a.toml", SPEC);
    let b = write(
        d,
        "b.toml",
        &SPEC.replace("keep = \"samples\"", "keep = \"summary\""),
    );
    for (spec, out) in [(&a, "pa"), (&b, "pb")] {
        ok(&[
            "sweep",
            "run",
            s(spec),
            "--shard",
            "1/2",
            "--out",
            s(&d.join(out)),
        ]);
        ok(&[
            "sweep",
            "run",
            s(spec),
            "--shard",
            "2/2",
            "--out",
            s(&d.join(out)),
        ]);
    }
    let ca = ok(&["sweep", "merge", s(&d.join("pa")), "--format", "csv"]);
    let cb = ok(&["sweep", "merge", s(&d.join("pb")), "--format", "csv"]);
    let cols = [
        "cell",
        "n_samples",
        "n_ricochet",
        "p_ricochet",
        "wilson_low",
        "wilson_high",
        "mean_depth_m",
        "n_exit_angle",
        "mean_exit_angle_deg",
    ];
    let pick = |csv: &str, every: usize| -> Vec<Vec<String>> {
        let mut it = csv.lines();
        let h: Vec<&str> = it.next().unwrap().split(',').collect();
        let idx: Vec<usize> = cols
            .iter()
            .map(|c| h.iter().position(|x| x == c).unwrap())
            .collect();
        it.step_by(every)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                idx.iter().map(|&i| f[i].to_string()).collect()
            })
            .collect()
    };
    let (sa, sb) = (pick(&ca, 3), pick(&cb, 1));
    assert_eq!(sa.len(), 9);
    assert_eq!(sa, sb);
}

#[test]
fn bad_specs_exit_2_naming_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("parts");
    let cases = [
        (
            SPEC.replace("seed = 11", "seed = 11\nseeds = 3"),
            "line 4",
            "seeds",
        ),
        (
            SPEC.replace("samples = 3", "samples = \"three\""),
            "line 4",
            "sweep.samples",
        ),
        (
            SPEC.replace("[700, 900, 1100]", "[700, 900, -5]"),
            "line 8",
            "grid.velocity_m_s",
        ),
        (
            SPEC.replace("step = 10", "step = 15"),
            "line 9",
            "grid.obliquity_deg",
        ),
        (
            SPEC.replace("sd = 1.5", "sd = 0"),
            "line 13",
            "scatter.yaw_deg",
        ),
        (
            SPEC.replace("\"lognormal\"", "\"posterior\""),
            "line 12",
            "posterior",
        ),
        (
            SPEC.replace("[grid]", "[grid]\ncolour = [\"red\"]"),
            "line 8",
            "colour",
        ),
    ];
    for (k, (body, line, key)) in cases.iter().enumerate() {
        let spec = write(d, &format!("bad{k}.toml"), body);
        let err = fails(&["sweep", "run", s(&spec), "--out", s(&out)], 2);
        assert!(err.contains(&format!("bad{k}.toml")), "{err}");
        assert!(err.contains(line) && err.contains(key), "case {k}: {err}");
    }
    assert!(!out.exists(), "no parts for a bad spec");
    let spec = write(d, "good.toml", SPEC);
    let err = fails(
        &["sweep", "run", s(&spec), "--shard", "4/3", "--out", s(&out)],
        2,
    );
    assert!(err.contains("--shard"), "{err}");
    let err = fails(
        &["sweep", "run", s(&spec), "--samples", "0", "--out", s(&out)],
        2,
    );
    assert!(err.contains("--samples 0"), "{err}");
}

#[test]
fn merges_of_another_spec_or_a_missing_or_doubled_shard_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let a = write(d, "a.toml", SPEC);
    let b = write(d, "b.toml", &SPEC.replace("seed = 11", "seed = 12"));
    let (pa, pb) = (d.join("pa"), d.join("pb"));
    for k in ["1/3", "3/3"] {
        ok(&[
            "sweep",
            "run",
            s(&a),
            "--shard",
            k,
            "--out",
            s(&pa),
            "--samples",
            "1",
        ]);
    }
    ok(&[
        "sweep",
        "run",
        s(&b),
        "--shard",
        "2/3",
        "--out",
        s(&pb),
        "--samples",
        "1",
    ]);
    let err = fails(&["sweep", "merge", s(&pa), "--format", "csv"], 2);
    assert!(
        err.contains("missing")
            && err.contains("shard 2/3")
            && err.contains("part-00002-of-00003.parquet"),
        "{err}"
    );
    // Shard 2 of another spec: named by its file.
    let other = pa.join("part-00002-of-00003.parquet");
    std::fs::copy(pb.join("part-00002-of-00003.parquet"), &other).unwrap();
    let err = fails(
        &["sweep", "merge", s(&pa), "--out", s(&d.join("r.parquet"))],
        2,
    );
    assert!(
        err.contains("another spec") && err.contains("part-00002-of-00003.parquet"),
        "{err}"
    );
    assert!(!d.join("r.parquet").exists());
    // Running into a folder holding another spec's part of the same shard is refused too.
    let err = fails(
        &[
            "sweep",
            "run",
            s(&a),
            "--shard",
            "2/3",
            "--out",
            s(&pa),
            "--samples",
            "1",
        ],
        2,
    );
    assert!(err.contains("another spec"), "{err}");
    std::fs::remove_file(&other).unwrap();
    ok(&[
        "sweep",
        "run",
        s(&a),
        "--shard",
        "2/3",
        "--out",
        s(&pa),
        "--samples",
        "1",
    ]);
    ok(&["sweep", "merge", s(&pa), "--format", "csv"]);
    // A doubled shard: the same part under a second name.
    std::fs::copy(
        pa.join("part-00001-of-00003.parquet"),
        pa.join("copy.parquet"),
    )
    .unwrap();
    let err = fails(&["sweep", "merge", s(&pa), "--format", "csv"], 2);
    assert!(
        err.contains("shard 1/3") && err.contains("twice") && err.contains("copy.parquet"),
        "{err}"
    );
    // A part of another split.
    std::fs::remove_file(pa.join("copy.parquet")).unwrap();
    ok(&[
        "sweep",
        "run",
        s(&a),
        "--shard",
        "1/2",
        "--out",
        s(&pa),
        "--samples",
        "1",
    ]);
    let err = fails(&["sweep", "merge", s(&pa), "--format", "csv"], 2);
    assert!(
        err.contains("another split") && err.contains("part-00001-of-00002.parquet"),
        "{err}"
    );
    // An empty folder, and --format parquet without --out.
    std::fs::create_dir(d.join("empty")).unwrap();
    let err = fails(
        &["sweep", "merge", s(&d.join("empty")), "--format", "csv"],
        2,
    );
    assert!(err.contains("no sweep parts"), "{err}");
    fails(&["sweep", "merge", s(&pb)], 2);
}

#[test]
fn the_example_report_draws_the_probability_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/sweeps/example.toml");
    let parts = d.join("parts");
    ok(&[
        "sweep",
        "run",
        s(&example),
        "--out",
        s(&parts),
        "--samples",
        "1",
        "--quiet",
    ]);
    let result = d.join("result.parquet");
    ok(&["sweep", "merge", s(&parts), "--out", s(&result)]);
    let rep = d.join("report");
    ok(&["sweep", "report", s(&result), "--out", s(&rep)]);
    let svg = std::fs::read_to_string(rep.join("probability_map.svg")).unwrap();
    for label in [
        "P(ricochet) = 50 %",
        "critical angle, nominal inputs",
        "impact velocity (m/s)",
        "obliquity from the normal (deg)",
    ] {
        assert!(svg.contains(label), "{label} missing from the map");
    }
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    assert!(
        html.contains("<svg") && html.contains("Wilson") && !html.contains("http://"),
        "report.html"
    );
    let cells = std::fs::read_to_string(rep.join("cells.csv")).unwrap();
    assert_eq!(cells.lines().count(), 1 + 11 * 10);
    // A parts folder is not a result.
    let err = fails(
        &[
            "sweep",
            "report",
            s(&parts.join("part-00001-of-00001.parquet")),
            "--out",
            s(&rep),
        ],
        2,
    );
    assert!(err.contains("not a merged sweep result"), "{err}");
}

#[test]
fn slurm_scripts_run_one_shard_per_task_and_skip_written_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let spec = write(d, "small.toml", SPEC);
    let out = d.join("slurm");
    ok(&[
        "sweep",
        "slurm",
        s(&spec),
        "--tasks",
        "3",
        "--out",
        s(&out),
        "--samples",
        "1",
    ]);
    let array = std::fs::read_to_string(out.join("sweep.sbatch")).unwrap();
    assert!(array.lines().any(|l| l == "#SBATCH --array=0-2"), "{array}");
    assert!(
        array.contains("--shard \"$((SLURM_ARRAY_TASK_ID + 1))/3\"")
            && array.contains("--samples 1"),
        "{array}"
    );
    let submit = std::fs::read_to_string(out.join("submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterok:"), "{submit}");
    let merge = std::fs::read_to_string(out.join("merge.sbatch")).unwrap();
    assert!(
        merge.contains("sweep merge") && merge.contains("result.parquet"),
        "{merge}"
    );
    // Shard 2 written (as a finished task would): the array holds tasks 0 and 2 only.
    ok(&[
        "sweep",
        "run",
        s(&spec),
        "--shard",
        "2/3",
        "--out",
        s(&out.join("parts")),
        "--samples",
        "1",
    ]);
    let o = ok(&[
        "sweep",
        "slurm",
        s(&spec),
        "--tasks",
        "3",
        "--out",
        s(&out),
        "--samples",
        "1",
    ]);
    assert!(o.contains("2/3"), "{o}");
    let array = std::fs::read_to_string(out.join("sweep.sbatch")).unwrap();
    assert!(array.lines().any(|l| l == "#SBATCH --array=0,2"), "{array}");
    fails(
        &["sweep", "slurm", s(&spec), "--tasks", "0", "--out", s(&out)],
        2,
    );
}
