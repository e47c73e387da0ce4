//! One library, thin front-ends: the same input file gives the same answer through every
//! command and through a study, because they all read it with the same library reader.

mod common;

use common::{run, run_study, write};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Every spelling of every outcome the shot-record schema knows, an unknown word and an empty
/// cell; each is the test row of its own group ("lot"), beside four anchor shots that make the
/// group's logit fit well defined (ricochet at 55 and 65 deg, none at 50 and 60 deg).
const SPELLINGS: [&str; 12] = [
    "ricochet",
    "Ricochet",
    " RICOCHET ",
    "no-test",
    "No test",
    "NO_TEST",
    "notest",
    "Penetrate",
    "EMBED",
    "perforate",
    "bounced",
    "",
];

fn shots_file(dir: &Path) -> std::path::PathBuf {
    let mut text = String::from("shot_id,lot,spacing_m,interval_us,obliquity_deg,outcome\n");
    let mut id = 0;
    for (g, word) in SPELLINGS.iter().enumerate() {
        let lot = format!("g{}", g + 1);
        for (x, o) in [
            (50, "embed"),
            (55, "ricochet"),
            (60, "embed"),
            (65, "ricochet"),
            (58, word),
        ] {
            id += 1;
            text.push_str(&format!("S{id},{lot},1,1100,{x},{o}\n"));
        }
    }
    write(dir, "shots.csv", &text)
}

fn json(args: &[&str]) -> Value {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// What a group's test row means: `Some(true)` ricochet, `Some(false)` a non-event, `None`
/// left out.
fn expected_event(word: &str) -> Option<bool> {
    match word.trim().to_ascii_lowercase().as_str() {
        "ricochet" => Some(true),
        "no-test" | "no test" | "no_test" | "notest" | "" => None,
        // penetrate, embed, perforate, and the unknown word by the one rule.
        _ => Some(false),
    }
}

#[test]
fn one_shot_file_gives_the_same_outcome_in_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let shots = shots_file(dir.path());
    let path = shots.to_str().unwrap();

    // 1. velocity: the outcome of every shot, in its canonical spelling.
    let v = json(&["velocity", path, "--format", "json"]);
    let by_id: BTreeMap<String, Value> = v["shots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["shot_id"].as_str().unwrap().to_string(),
                s["outcome"].clone(),
            )
        })
        .collect();
    assert_eq!(by_id.len(), SPELLINGS.len() * 5, "{v}");

    // 2. critical-angle --data, per group.
    let ca = json(&[
        "critical-angle",
        "--data",
        path,
        "--by",
        "lot",
        "--format",
        "json",
    ]);
    let groups: BTreeMap<String, &Value> = ca
        .as_array()
        .unwrap()
        .iter()
        .map(|g| (g["lot"].as_str().unwrap().to_string(), g))
        .collect();

    // 4. a study over the same file (outcomes response, one run per lot).
    let levels: Vec<String> = (1..=SPELLINGS.len()).map(|g| format!("\"g{g}\"")).collect();
    let study = write(
        dir.path(),
        "study.toml",
        &format!(
            "[study]\ntitle = \"spellings\"\n\n[design]\narray = \"full\"\n\n[[factor]]\nname = \"lot\"\nlevels = [{}]\n\n[response]\nsource = \"outcomes\"\ndata = \"shots.csv\"\n",
            levels.join(", ")
        ),
    );
    let out = dir.path().join("report");
    let results = run_study(&study, &out);
    let runs = results["design"]["rows"].as_array().unwrap();
    assert_eq!(runs.len(), SPELLINGS.len());

    for (g, word) in SPELLINGS.iter().enumerate() {
        let lot = format!("g{}", g + 1);
        let test_id = format!("S{}", g * 5 + 5);
        let event = expected_event(word);
        // velocity
        let written = &by_id[&test_id];
        match (event, word.trim()) {
            (_, "") => assert!(written.is_null(), "{lot}: {written}"),
            (None, _) => assert_eq!(written, "no-test", "{lot}"),
            (Some(true), _) => assert_eq!(written, "ricochet", "{lot}"),
            (Some(false), "bounced") => assert_eq!(written, "bounced"),
            (Some(false), w) => assert_eq!(written, &w.to_ascii_lowercase().as_str(), "{lot}"),
        }
        // critical-angle --data: the group's count and its ricochets.
        let grp = groups[&lot];
        let (n, k) = match event {
            None => (4, 2),
            Some(true) => (5, 3),
            Some(false) => (5, 2),
        };
        assert_eq!(
            (
                grp["n"].as_u64().unwrap(),
                grp["n_ricochet"].as_u64().unwrap()
            ),
            (n, k),
            "{lot} ({word:?})"
        );
        // The study's run for this lot gives the same estimate, to the bit.
        let run_of_lot = runs
            .iter()
            .find(|r| r["levels"][0].as_u64() == Some(g as u64 + 1))
            .unwrap();
        assert_eq!(
            run_of_lot["responses"][0].as_f64(),
            grp["critical_obliquity_deg"].as_f64(),
            "{lot} ({word:?})"
        );
        // 3. plan next on this group's shots alone: the same shots counted, the same skipped.
        let mut hist = String::from("shot_id,obliquity_deg,outcome\n");
        for (i, line) in std::fs::read_to_string(&shots)
            .unwrap()
            .lines()
            .skip(1)
            .enumerate()
        {
            if i / 5 == g {
                let f: Vec<&str> = line.split(',').collect();
                hist.push_str(&format!("{},{},{}\n", f[0], f[4], f[5]));
            }
        }
        let h = write(dir.path(), &format!("hist-{lot}.csv"), &hist);
        let next = json(&[
            "plan",
            "next",
            "--method",
            "neyer",
            "--history",
            h.to_str().unwrap(),
            "--low",
            "40",
            "--high",
            "80",
            "--format",
            "json",
        ]);
        assert_eq!(next["n_shots"].as_u64(), Some(n), "{lot}: {next}");
        let skipped = &next["skipped"];
        let (no_test, not_fired) = match (event, word.trim()) {
            (None, "") => (0, 1),
            (None, _) => (1, 0),
            _ => (0, 0),
        };
        assert_eq!(
            (skipped["no_test"].as_u64(), skipped["not_fired"].as_u64()),
            (Some(no_test), Some(not_fired)),
            "{lot}: {next}"
        );
    }
}

#[test]
fn a_study_reads_a_log_with_the_settings_of_velocity() {
    // A log whose headers differ (a column map, the timer in ms) and a velocity limit that
    // rejects one shot: the study's [response.log] takes the flags of `ricochet velocity` by
    // their snake-case names, and the two give the same velocities, to the bit.
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "log.csv",
        "Shot,Charge (g),dt (ms),Base (m)\nA,60,1.25,1.0\nB,80,1.00,1.0\nC,60,1.30,1.0\nD,80,0.95,1.0\nE,80,0.20,1.0\n",
    );
    write(
        dir.path(),
        "map.toml",
        "[columns]\nshot_id = \"Shot\"\ncharge_g = \"Charge (g)\"\ninterval_us = \"dt (ms)\"\nspacing_m = \"Base (m)\"\n\n[scale]\ninterval_us = 1000.0\n",
    );
    let log = dir.path().join("log.csv");
    let map = dir.path().join("map.toml");
    let v = json(&[
        "velocity",
        log.to_str().unwrap(),
        "--map",
        map.to_str().unwrap(),
        "--v-max-m-s",
        "2000",
        "--timer-resolution-us",
        "0.5",
        "--format",
        "json",
    ]);
    // E (5000 m/s) is above the limit.
    assert_eq!(v["rejected"][0]["shot_id"], "E", "{v}");
    let by_charge = |charge: f64| -> Vec<f64> {
        v["shots"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["charge_g"].as_f64() == Some(charge))
            .map(|s| s["velocity_m_s"].as_f64().unwrap())
            .collect()
    };
    let study = write(
        dir.path(),
        "study.toml",
        "[study]\ntitle = \"mapped\"\n\n[design]\narray = \"full\"\n\n[[factor]]\nname = \"charge_g\"\ncolumn = \"Charge (g)\"\nlevels = [60, 80]\n\n[response]\nsource = \"velocity\"\ndata = \"log.csv\"\nunmatched = \"warn\"\n\n[response.log]\nmap = \"map.toml\"\nv_max_m_s = 2000\ntimer_resolution_us = 0.5\n",
    );
    let out = dir.path().join("report");
    let results = run_study(&study, &out);
    for (run_index, charge) in [(0, 60.0), (1, 80.0)] {
        let got: Vec<f64> = results["design"]["rows"][run_index]["responses"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(got, by_charge(charge), "charge {charge}");
    }
    // A setting out of range names the study's key.
    let bad = write(
        dir.path(),
        "bad.toml",
        &std::fs::read_to_string(&study)
            .unwrap()
            .replace("v_max_m_s = 2000", "v_max_m_s = 50"),
    );
    let o = run(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("response.log.v_min_m_s"), "{err}");
}

#[test]
fn anova_and_a_study_over_one_file_give_the_same_bits() {
    // Responses near 1e9 with four decimals, unequal replicates (5, 3, 4, 2, 4, 3 rows per
    // cell) and the rows in no particular order: the study's column response is read by the
    // statistics engine's factorial reader, so its ANOVA is `ricochet anova`'s to the last bit.
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("a,b,y\n");
    let counts = [[5, 3, 4], [2, 4, 3]];
    let mut rows = Vec::new();
    for (i, a) in ["lo", "hi"].iter().enumerate() {
        for (j, b) in ["x", "y", "z"].iter().enumerate() {
            for k in 0..counts[i][j] {
                let v = 1_000_000_000.0 + 0.1234 * (i * 3 + j) as f64 + 0.0571 * (k * k) as f64;
                rows.push(format!("{a},{b},{v:.4}"));
            }
        }
    }
    // A fixed shuffle (every 5th row, cyclically; 5 is prime to the 21 rows): file order
    // differs from run order.
    let n = rows.len();
    for i in 0..n {
        text.push_str(&rows[(i * 5) % n]);
        text.push('\n');
    }
    let data = write(dir.path(), "messy.csv", &text);
    let cli = json(&[
        "anova",
        data.to_str().unwrap(),
        "--response",
        "y",
        "--factors",
        "a,b",
        "--levels",
        "a=lo,hi",
        "--levels",
        "b=x,y,z",
        "--interaction",
        "a:b",
        "--format",
        "json",
    ]);
    let study = write(
        dir.path(),
        "study.toml",
        "[study]\ntitle = \"messy\"\n\n[design]\narray = \"full\"\ninteractions = [[\"a\", \"b\"]]\n\n[[factor]]\nname = \"a\"\nlevels = [\"lo\", \"hi\"]\n\n[[factor]]\nname = \"b\"\nlevels = [\"x\", \"y\", \"z\"]\n\n[response]\nsource = \"column\"\ndata = \"messy.csv\"\ncolumn = \"y\"\n",
    );
    let out = dir.path().join("report");
    let results = run_study(&study, &out);
    let study_rows = results["anova"][0]["rows"].as_array().unwrap();
    let cli_rows = cli["table"]["rows"]
        .as_array()
        .or_else(|| cli["rows"].as_array())
        .unwrap_or_else(|| panic!("no rows in {cli}"));
    let mut compared = 0;
    for s in study_rows {
        let source = s["source"].as_str().unwrap();
        let c = cli_rows
            .iter()
            .find(|c| c["source"].as_str() == Some(source))
            .unwrap_or_else(|| panic!("{source} not in the CLI table {cli}"));
        for key in ["ss", "ms", "f", "p"] {
            assert_eq!(
                s[key].as_f64().map(f64::to_bits),
                c[key].as_f64().map(f64::to_bits),
                "{source} {key}: study {} against anova {}",
                s[key],
                c[key]
            );
        }
        compared += 1;
    }
    // a, b, a:b, Error, Total.
    assert!(compared >= 4, "{study_rows:?}");
}

#[test]
fn range_anova_and_a_study_give_the_same_least_squares_means_on_unbalanced_data() {
    // Additive cell means mu + a_i + b_j with mu = 100, a = (0, 10), b = (0, 4): 100, 104, 110,
    // 114; counts 3, 1, 1, 3 (unbalanced), the triples spread -1, 0, +1 about their cell mean.
    // The main-effects model fits the cell means exactly, so the least-squares means are, by
    // hand: a1 = 100 + 0 + 2 = 102, a2 = 112 (range 10); b1 = 100 + 5 + 0 = 105, b2 = 109
    // (range 4). The raw means are a1 = (300 + 104)/4 = 101, a2 = (110 + 342)/4 = 113 (range
    // 12) and b1 = (300 + 110)/4 = 102.5, b2 = (104 + 342)/4 = 111.5 (range 9): B's effect is
    // more than doubled by the imbalance.
    let dir = tempfile::tempdir().unwrap();
    let text = "a,b,y\na1,b1,99\na1,b1,100\na1,b1,101\na1,b2,104\na2,b1,110\na2,b2,113\na2,b2,114\na2,b2,115\n";
    let data = write(dir.path(), "unbalanced.csv", text);
    let d = data.to_str().unwrap();
    let range = json(&[
        "range",
        d,
        "--response",
        "y",
        "--factors",
        "a,b",
        "--format",
        "json",
    ]);
    let factor = |name: &str| {
        range["factors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["factor"] == name)
            .unwrap()
            .clone()
    };
    let (a, b) = (factor("a"), factor("b"));
    assert_eq!(a["basis"], "least-squares");
    let means = |f: &Value| -> Vec<f64> { serde_json::from_value(f["means"].clone()).unwrap() };
    let raw = |f: &Value| -> Vec<f64> { serde_json::from_value(f["raw_means"].clone()).unwrap() };
    for (got, want) in means(&a)
        .iter()
        .chain(&means(&b))
        .zip([102.0, 112.0, 105.0, 109.0])
    {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    assert_eq!(raw(&a), [101.0, 113.0]);
    assert_eq!(raw(&b), [102.5, 111.5]);
    assert!((b["range_means"].as_f64().unwrap() - 4.0).abs() < 1e-12);
    // `anova` on the same file prints the same least-squares means.
    let anova = json(&[
        "anova",
        d,
        "--response",
        "y",
        "--factors",
        "a,b",
        "--format",
        "json",
    ]);
    for m in anova["lsmeans"].as_array().unwrap() {
        let f = factor(m["factor"].as_str().unwrap());
        let levels: Vec<String> = serde_json::from_value(f["levels"].clone()).unwrap();
        let i = levels
            .iter()
            .position(|l| l == m["level"].as_str().unwrap())
            .unwrap();
        assert_eq!(
            means(&f)[i].to_bits(),
            m["mean"].as_f64().unwrap().to_bits(),
            "{m}"
        );
    }
    // And a study over the file ranks by them.
    let study = write(
        dir.path(),
        "study.toml",
        "[study]\ntitle = \"unbalanced\"\n\n[design]\narray = \"full\"\n\n[[factor]]\nname = \"a\"\nlevels = [\"a1\", \"a2\"]\n\n[[factor]]\nname = \"b\"\nlevels = [\"b1\", \"b2\"]\n\n[response]\nsource = \"column\"\ndata = \"unbalanced.csv\"\ncolumn = \"y\"\n",
    );
    let results = run_study(&study, &dir.path().join("report"));
    let rb = results["range"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["factor"] == "b")
        .unwrap()
        .clone();
    assert_eq!(rb["basis"], "least-squares");
    assert_eq!(rb["means"], b["means"]);
}

/// `regress` and `anova` give observation diagnostics in one shape (issue 14: one name and type
/// per quantity). Expected values: statsmodels 0.15 `ols("y ~ x").get_influence()` on
/// tests/data/regress_lof.csv (rows 0, 5 and 11: fitted, internally and externally studentized
/// residual, hat diagonal, Cook's distance).
#[test]
fn regress_diagnostics_have_the_shape_of_anova_and_match_statsmodels() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/regress_lof.csv");
    let v = json(&[
        "regress",
        data.to_str().unwrap(),
        "--y",
        "y",
        "--x",
        "x",
        "--format",
        "json",
    ]);
    let obs = v["diagnostics"]["observations"].as_array().unwrap();
    assert_eq!(obs.len(), 12);
    let want = [
        (
            0,
            2.952293783303731,
            -1.2376283869075095,
            -1.2758922963976567,
            0.22557726465364109,
            0.22308365947026257,
        ),
        (
            5,
            3.7717566607460036,
            2.329094310647464,
            3.2666124032850203,
            0.0905861456483126,
            0.27017450752188443,
        ),
        (
            11,
            5.41068241563055,
            -0.20352696014476432,
            -0.1934837797412492,
            0.3321492007104795,
            0.010300721802631255,
        ),
    ];
    let close = |a: &Value, b: f64| (a.as_f64().unwrap() - b).abs() <= 1e-9 * b.abs().max(1.0);
    for (i, fitted, r, t, h, d) in want {
        let o = &obs[i];
        assert!(
            close(&o["fitted"], fitted) && close(&o["standardized"], r),
            "{o}"
        );
        assert!(
            close(&o["studentized"], t) && close(&o["leverage"], h),
            "{o}"
        );
        assert!(close(&o["cooks_d"], d), "{o}");
    }
    // The file's first data row is line 4 (two comment lines, then the header).
    assert_eq!(obs[0]["line"], 4);
    let anova = json(&[
        "anova",
        data.to_str().unwrap(),
        "--response",
        "y",
        "--factors",
        "x",
        "--diagnostics",
        "--format",
        "json",
    ]);
    let keys = |o: &Value| o.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(
        keys(&obs[0]),
        keys(&anova["diagnostics"]["observations"][0])
    );
}
