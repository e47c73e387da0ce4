//! End-to-end tests of studies whose `[design]` is not an orthogonal array (issue 18 item 7):
//! `ricochet run` on the shipped `designs/example-*.toml` studies and on data studies written
//! here, through the release binary, with the numbers checked against independent sources:
//! - Montgomery, *Design and Analysis of Experiments*, 5th ed. (2001), Example 11-1, fitted by
//!   statsmodels 0.15 OLS (`python3 scripts/statsmodels_design_study.py`, run on this machine;
//!   its printed values are pasted below) and the book's printed optimum;
//! - a CCD whose response is an exact quadratic in natural units (the fit must give back its
//!   coefficients; the stationary point derived by hand beside the test);
//! - a 2^(4-1) fraction with a known linear response plus one aliased interaction
//!   (statsmodels' F tests, printed by the same script);
//! - the shipped model studies: their fitted coefficients recomputed here from the design rows
//!   and responses in `results.json` by an independent least-squares solve (nalgebra SVD).

mod common;
use common::run_study;

use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1.0),
        "{what}: {got} against {want}"
    );
}

fn coefficient(r: &Value, term: &str) -> (f64, f64) {
    let c = r["design_model"]["coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["term"] == term)
        .unwrap_or_else(|| panic!("no coefficient {term}"));
    (num(&c["estimate"]), num(&c["std_error"]))
}

fn rank_f(r: &Value, factor: &str) -> f64 {
    num(&r["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["factor"] == factor)
        .unwrap()["f"])
}

#[test]
fn montgomery_example_11_1_as_a_data_study() {
    let tmp = tempfile::tempdir().unwrap();
    let r = run_study(
        &repo("designs/example-ccd-montgomery.toml"),
        &tmp.path().join("m"),
    );
    let m = &r["design_model"];
    assert_eq!(m["kind"], "ccd");
    // statsmodels OLS on the file's 13 runs coded x = (X - 85) / 5, (X - 175) / 5.
    let want = [
        ("(Intercept)", 79.9399546064002, 0.11908861952488153),
        ("time_min", 0.9950502525881344, 0.09415493095946749),
        ("temperature_f", 0.5152027956221398, 0.09415493095946743),
        ("time_min^2", -1.3764492825947503, 0.10098416879564495),
        ("temperature_f^2", -1.0013359983829129, 0.10098416879564495),
        (
            "time_min:temperature_f",
            0.2500000000000156,
            0.133145126731529,
        ),
    ];
    for (term, b, se) in want {
        let (gb, gse) = coefficient(&r, term);
        close(gb, b, 1e-9, term);
        close(gse, se, 1e-9, term);
    }
    // The book's coded fit: 79.94 + 0.995 x1 + 0.515 x2 - 1.376 x1^2 - 1.001 x2^2 + 0.250 x1 x2.
    close(coefficient(&r, "time_min^2").0, -1.376, 4e-4, "book");
    close(num(&m["r_squared"]), 0.9827306765050121, 1e-9, "R^2");
    assert_eq!(m["df_residual"], 7);
    let l = &m["lack_of_fit"];
    close(
        num(&l["ss_lack_of_fit"]),
        0.2843734936259406,
        1e-9,
        "SS lof",
    );
    close(num(&l["ss_pure_error"]), 0.212, 1e-9, "SS pe");
    assert_eq!(
        (l["df_lack_of_fit"].as_u64(), l["df_pure_error"].as_u64()),
        (Some(3), Some(4))
    );
    close(num(&l["f"]), 1.7885125385279546, 1e-9, "F lof");
    close(num(&l["p"]), 0.28856398823360424, 1e-7, "p lof");
    // Each factor's partial F (its linear, square and cross-product terms dropped together).
    close(rank_f(&r, "time_min"), 100.33308701292037, 1e-8, "F time");
    close(
        rank_f(&r, "temperature_f"),
        43.929793628364926,
        1e-8,
        "F temperature",
    );
    // Stationary point: statsmodels' coefficients solved by hand (x_s = -B^-1 b / 2), and the
    // book's printed maximum 80.21 at 86.95 min, 176.53 F.
    let s = &m["stationary"];
    assert_eq!(s["nature"], "maximum");
    assert_eq!(s["inside"], true);
    close(
        num(&s["natural"][0]["value"]),
        86.94615216481719,
        1e-9,
        "time",
    );
    close(
        num(&s["natural"][1]["value"]),
        176.5292329569,
        1e-9,
        "temperature",
    );
    close(num(&s["response"]), 80.21239303617307, 1e-9, "optimum");
    assert!((num(&s["natural"][0]["value"]) - 86.95).abs() < 0.005);
    assert!((num(&s["natural"][1]["value"]) - 176.53).abs() < 0.005);
    assert!((num(&s["response"]) - 80.21).abs() < 0.005);
    let h = r["headline"].as_str().unwrap();
    assert!(h.contains("maximum of yield_pct = 80.21 %"), "{h}");
    assert!(h.contains("lack of fit p = 0.2886"), "{h}");
    // The ANOVA splits the residual into lack of fit and pure error.
    let rows: Vec<&str> = r["anova"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["source"].as_str().unwrap())
        .collect();
    assert!(
        rows.ends_with(&["Error", "Lack of fit", "Pure error", "Total"]),
        "{rows:?}"
    );
    // The centre runs are one run of the study with five rows.
    let design = r["design"]["rows"].as_array().unwrap();
    assert_eq!(design.len(), 9);
    assert_eq!(design[8]["responses"].as_array().unwrap().len(), 5);
    let md = fs::read_to_string(tmp.path().join("m/report.md")).unwrap();
    assert!(md.contains("Stationary point: a maximum"), "{md}");
}

/// y = 50 + 2 X1 + 0.4 X2 - 0.05 X1^2 - 0.001 X2^2 - 0.002 X1 X2.
fn known_quadratic(x1: f64, x2: f64) -> f64 {
    50.0 + 2.0 * x1 + 0.4 * x2 - 0.05 * x1 * x1 - 0.001 * x2 * x2 - 0.002 * x1 * x2
}

#[test]
fn a_ccd_gives_back_a_known_quadratic_and_its_maximum() {
    // Rotatable CCD, x1 on 10-20, x2 on 100-200: the axial runs at 15 -+ 5 sqrt(2) = 7.93 /
    // 22.07 and 150 -+ 50 sqrt(2) = 79.29 / 220.71 (two decimals more than the levels as
    // written), so the data file carries those values and y at them, exactly.
    let tmp = tempfile::tempdir().unwrap();
    let pts = [
        (10.0, 100.0),
        (20.0, 100.0),
        (10.0, 200.0),
        (20.0, 200.0),
        (7.93, 150.0),
        (22.07, 150.0),
        (15.0, 79.29),
        (15.0, 220.71),
        (15.0, 150.0),
    ];
    let mut csv = String::from("x1,x2,y\n");
    for (a, b) in pts {
        csv.push_str(&format!("{a},{b},{}\n", known_quadratic(a, b)));
    }
    common::write(tmp.path(), "quad.csv", &csv);
    let study = common::write(
        tmp.path(),
        "quad.toml",
        "[study]\ntitle = \"known quadratic\"\n[design]\nkind = \"ccd\"\ncenter = 1\n\
         [[factor]]\nname = \"x1\"\nlevels = [10, 20]\n[[factor]]\nname = \"x2\"\nlevels = [100, 200]\n\
         [response]\nsource = \"column\"\ndata = \"quad.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    let m = &r["design_model"];
    let nat: Vec<f64> = m["natural_coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| num(&c["value"]))
        .collect();
    // Order: intercept, x1, x2, x1^2, x2^2, x1 x2.
    for (got, want) in nat.iter().zip([50.0, 2.0, 0.4, -0.05, -0.001, -0.002]) {
        close(*got, want, 1e-7, "natural coefficient");
    }
    // By hand: dy/dX1 = 2 - 0.1 X1 - 0.002 X2 = 0 and dy/dX2 = 0.4 - 0.002 X2 - 0.002 X1 = 0
    // give X2 = 200 - X1 and 1.6 = 0.098 X1: X1 = 16.3265306..., X2 = 183.6734694...; the
    // Hessian [[-0.1, -0.002], [-0.002, -0.002]] has det 1.96e-4 > 0 and trace < 0: a maximum,
    // at coded (0.265, 0.673), inside the region.
    let x1 = 1.6 / 0.098;
    let x2 = 200.0 - x1;
    let s = &m["stationary"];
    assert_eq!(s["nature"], "maximum");
    assert_eq!(s["inside"], true);
    close(num(&s["natural"][0]["value"]), x1, 1e-7, "X1");
    close(num(&s["natural"][1]["value"]), x2, 1e-7, "X2");
    close(num(&s["response"]), known_quadratic(x1, x2), 1e-9, "y max");
    // An exact fit: nothing left over.
    close(num(&m["r_squared"]), 1.0, 1e-9, "R^2");
}

#[test]
fn a_box_behnken_design_gives_back_a_known_quadratic() {
    // BBD for three factors: the 12 edge midpoints (each pair at -+1, the third at 0) and 3
    // centre runs (Box & Behnken 1960); a on 0-10, b on 20-40, c on 1-3, so every run sits at
    // a written level or its midpoint. y is an exact quadratic in natural units, the centre
    // rows one run with three equal replicates (no pure error, so no lack-of-fit test).
    let want = [
        2.0, 0.3, 0.1, -0.5, -0.02, -0.001, 0.25, 0.004, -0.01, 0.002,
    ];
    let y = |a: f64, b: f64, c: f64| {
        want[0]
            + want[1] * a
            + want[2] * b
            + want[3] * c
            + want[4] * a * a
            + want[5] * b * b
            + want[6] * c * c
            + want[7] * a * b
            + want[8] * a * c
            + want[9] * b * c
    };
    let nat = |i: usize, v: i32| {
        [[0.0, 5.0, 10.0], [20.0, 30.0, 40.0], [1.0, 2.0, 3.0]][i][(v + 1) as usize]
    };
    let mut csv = String::from("a,b,c,y\n");
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        for (u, v) in [(-1, -1), (1, -1), (-1, 1), (1, 1)] {
            let mut x = [0; 3];
            x[i] = u;
            x[j] = v;
            let (a, b, c) = (nat(0, x[0]), nat(1, x[1]), nat(2, x[2]));
            csv.push_str(&format!("{a},{b},{c},{}\n", y(a, b, c)));
        }
    }
    for _ in 0..3 {
        csv.push_str(&format!("5,30,2,{}\n", y(5.0, 30.0, 2.0)));
    }
    let tmp = tempfile::tempdir().unwrap();
    common::write(tmp.path(), "bbd.csv", &csv);
    let study = common::write(
        tmp.path(),
        "bbd.toml",
        "[study]\ntitle = \"bbd\"\n[design]\nkind = \"bbd\"\n\
         [[factor]]\nname = \"a\"\nlevels = [0, 10]\n[[factor]]\nname = \"b\"\nlevels = [20, 40]\n\
         [[factor]]\nname = \"c\"\nlevels = [1, 3]\n\
         [response]\nsource = \"column\"\ndata = \"bbd.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    assert_eq!(r["design"]["rows"].as_array().unwrap().len(), 13);
    let m = &r["design_model"];
    assert!(m["lack_of_fit"].is_null());
    let got: Vec<f64> = m["natural_coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| num(&c["value"]))
        .collect();
    assert_eq!(got.len(), 10);
    for (g, w) in got.iter().zip(want) {
        close(*g, w, 1e-8, "natural coefficient");
    }
}

#[test]
fn a_fraction_fits_main_effects_and_reports_its_aliases() {
    // 2^(4-1) with D = ABC in Yates order; y = 10 + 3 A - 2 B + 0.5 C + D + 0.25 A B in coded
    // units. AB is aliased with CD, so it falls into the 3-df residual (SS = 8 x 0.25^2 = 0.5);
    // statsmodels: F(A) = 432, F(B) = 192, F(C) = 12, F(D) = 48 on 1 and 3 df.
    let tmp = tempfile::tempdir().unwrap();
    let mut csv = String::from("charge_g,nose,yaw_deg,cure_days,y\n");
    for c in [-1.0, 1.0] {
        for b in [-1.0, 1.0] {
            for a in [-1.0, 1.0] {
                let d: f64 = a * b * c;
                let y = 10.0 + 3.0 * a - 2.0 * b + 0.5 * c + d + 0.25 * a * b;
                let charge = if a < 0.0 { 60 } else { 90 };
                let nose = if b < 0.0 { "flat" } else { "ogive" };
                let yaw = if c < 0.0 { 0 } else { 4 };
                let cure = if d < 0.0 { 28 } else { 56 };
                csv.push_str(&format!("{charge},{nose},{yaw},{cure},{y}\n"));
            }
        }
    }
    common::write(tmp.path(), "frac.csv", &csv);
    let study = common::write(
        tmp.path(),
        "frac.toml",
        "[study]\ntitle = \"fraction\"\n[design]\nkind = \"fractional\"\ngenerators = [\"D = ABC\"]\nresolution = 4\n\
         [[factor]]\nname = \"charge_g\"\nlevels = [60, 90]\n[[factor]]\nname = \"nose\"\nlevels = [\"flat\", \"ogive\"]\n\
         [[factor]]\nname = \"yaw_deg\"\nlevels = [0, 4]\n[[factor]]\nname = \"cure_days\"\nlevels = [28, 56]\n\
         [response]\nsource = \"column\"\ndata = \"frac.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    for (f, want) in [
        ("charge_g", 432.0),
        ("nose", 192.0),
        ("yaw_deg", 12.0),
        ("cure_days", 48.0),
    ] {
        close(rank_f(&r, f), want, 1e-9, f);
    }
    let m = &r["design_model"];
    assert_eq!(m["df_residual"], 3);
    close(coefficient(&r, "charge_g").0, 3.0, 1e-12, "A");
    close(coefficient(&r, "yaw_deg").0, 0.5, 1e-12, "C");
    // A two-level text factor is coded -1/+1 too (flat, ogive): its coefficient is B's.
    close(coefficient(&r, "nose").0, -2.0, 1e-12, "B");
    let props = m["properties"].as_array().unwrap();
    assert!(
        props
            .iter()
            .any(|p| p[0] == "defining relation" && p[1] == "I = ABCD"),
        "{props:?}"
    );
    let ab = m["aliases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["effect"] == "charge_g:nose")
        .unwrap();
    assert_eq!(ab["aliases"][0], "yaw_deg:cure_days");
    assert!(m["model"]
        .as_str()
        .unwrap()
        .starts_with("main effects only"));
    // The ranking's order and the headline from it: A, B, D significant at 5 %, C (p = 0.0405)
    // as well.
    let h = r["headline"].as_str().unwrap();
    assert!(h.starts_with("charge_g (F = 432"), "{h}");
    // A requested interaction that is not clear is refused, naming it and its alias.
    let bad = common::write(
        tmp.path(),
        "bad.toml",
        &fs::read_to_string(&study).unwrap().replace(
            "resolution = 4\n",
            "resolution = 4\ninteractions = [[\"charge_g\", \"nose\"]]\n",
        ),
    );
    let o = common::run(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        tmp.path().join("bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("design.interactions") && e.contains("yaw_deg:cure_days"),
        "{e}"
    );
}

/// Least squares by SVD on the model matrix built here from the design rows of `results.json`
/// (`levels` 1-based) and the factors' level labels, numeric factors coded by `coding`.
fn refit(r: &Value, columns: &dyn Fn(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let factors = r["factors"].as_array().unwrap();
    let mut rows = Vec::new();
    let mut y = Vec::new();
    for d in r["design"]["rows"].as_array().unwrap() {
        let x: Vec<f64> = d["levels"]
            .as_array()
            .unwrap()
            .iter()
            .zip(factors)
            .map(|(l, f)| {
                let label = f["levels"][l.as_u64().unwrap() as usize - 1]
                    .as_str()
                    .unwrap();
                label.parse::<f64>().unwrap()
            })
            .collect();
        for v in d["responses"].as_array().unwrap() {
            rows.push(columns(&x));
            y.push(num(v));
        }
    }
    let p = rows[0].len();
    let a = nalgebra::DMatrix::from_fn(rows.len(), p, |i, j| rows[i][j]);
    let b = nalgebra::DVector::from_vec(y);
    let sol = a.svd(true, true).solve(&b, 1e-12).unwrap();
    sol.iter().copied().collect()
}

#[test]
fn the_shipped_ccd_study_fits_the_quadratic_of_its_responses() {
    let tmp = tempfile::tempdir().unwrap();
    let r = run_study(
        &repo("designs/example-ccd-velocity.toml"),
        &tmp.path().join("c"),
    );
    // 13 runs with 5 centre runs: 9 distinct points, each computed once by the model.
    assert_eq!(r["design"]["rows"].as_array().unwrap().len(), 9);
    assert!(r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("one value per point")));
    let labels: Vec<String> = r["factors"][0]["levels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(labels, ["758.58", "800", "900", "1000", "1041.42"]);
    let b = refit(&r, &|x| {
        let (u, v) = ((x[0] - 900.0) / 100.0, (x[1] - 10.0) / 2.0);
        vec![1.0, u, v, u * u, v * v, u * v]
    });
    for (term, want) in [
        "(Intercept)",
        "velocity_m_s",
        "diameter_mm",
        "velocity_m_s^2",
        "diameter_mm^2",
        "velocity_m_s:diameter_mm",
    ]
    .iter()
    .zip(b)
    {
        close(coefficient(&r, term).0, want, 1e-8, term);
    }
    assert!(r["design_model"]["stationary"]["nature"].is_string());
}

#[test]
fn the_shipped_screening_studies_run_and_fit_main_effects() {
    let tmp = tempfile::tempdir().unwrap();
    let fr = run_study(
        &repo("designs/example-fraction.toml"),
        &tmp.path().join("f"),
    );
    assert_eq!(fr["design"]["rows"].as_array().unwrap().len(), 8);
    assert_eq!(fr["design_model"]["df_residual"], 3);
    let dsd = run_study(&repo("designs/example-dsd.toml"), &tmp.path().join("d"));
    assert_eq!(dsd["design"]["rows"].as_array().unwrap().len(), 9);
    let b = refit(&dsd, &|x| {
        vec![1.0, (x[0] - 900.0) / 100.0, (x[1] - 10.0) / 2.0]
    });
    close(coefficient(&dsd, "velocity_m_s").0, b[1], 1e-8, "velocity");
    close(coefficient(&dsd, "diameter_mm").0, b[2], 1e-8, "diameter");
    let opt = run_study(&repo("designs/example-optimal.toml"), &tmp.path().join("o"));
    let rows = opt["design"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 12);
    // The exclusion holds: no aluminium run above 900 m/s.
    let f = opt["factors"].as_array().unwrap();
    for d in rows {
        let lv = d["levels"].as_array().unwrap();
        let mat = f[1]["levels"][lv[1].as_u64().unwrap() as usize - 1]
            .as_str()
            .unwrap();
        let v: f64 = f[2]["levels"][lv[2].as_u64().unwrap() as usize - 1]
            .as_str()
            .unwrap()
            .parse()
            .unwrap();
        assert!(!(mat == "aluminium" && v > 900.0), "{d}");
    }
    assert_eq!(opt["design_model"]["kind"], "optimal");
    assert!(opt["anova"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .any(|r| r["source"] == "material:velocity_m_s"));
}

fn study_with_design(dir: &Path, design: &str) -> PathBuf {
    common::write(
        dir,
        "s.toml",
        &format!(
            "[study]\ntitle = \"t\"\n[design]\n{design}\n[[factor]]\nname = \"velocity_m_s\"\nlevels = [800, 1000]\nmodel = \"velocity_m_s\"\n\
             [[factor]]\nname = \"nose\"\nlevels = [\"flat\", \"ogive\"]\nmodel = \"nose\"\n[response]\nsource = \"model-critical-angle\"\n"
        ),
    )
}

/// Runs a study of each `(design, line, needle)` case: exit 2, the message naming the file,
/// the line and the needle, and no report folder.
fn expect_exit_2(dir: &Path, cases: &[(&str, &str, &str)]) {
    let out = dir.join("out");
    for &(design, line, needle) in cases {
        let s = study_with_design(dir, design);
        let o = common::run(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{design}: {e}");
        assert!(
            e.contains("s.toml") && e.contains(line) && e.contains(needle),
            "{design}: {e}"
        );
        assert!(!out.exists(), "{design}: no report folder");
    }
}

#[test]
fn bad_design_keys_exit_2_naming_file_line_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        ("kind = \"ccd\"\nalhpa = 1.5", "line 5", "alhpa"),
        ("kind = \"ccd\"\nruns = 8", "line 5", "design.runs"),
        ("kind = \"ccd\"\nalpha = \"sideways\"", "line 5", "sideways"),
        ("kind = \"ccd\"", "", "factor 'nose'"),
        (
            "kind = \"fractional\"\nruns = 4\ncenter = 2",
            "line 6",
            "centre runs need every factor numeric",
        ),
        ("kind = \"fractional\"\nruns = 6", "line 5", "power of 2"),
        ("kind = \"hexagonal\"", "line 4", "hexagonal"),
        ("interactions = []", "", "needs `array"),
        (
            "kind = \"optimal\"\nruns = 4\nexclude = [\"nose >> 3\"]",
            "line 6",
            "design.exclude",
        ),
    ];
    expect_exit_2(tmp.path(), &cases);
}

#[test]
fn plan_sheet_lists_every_run_of_a_ccd_at_its_natural_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sheet");
    let o = common::run(&[
        "plan",
        "sheet",
        "--study",
        repo("designs/example-ccd-velocity.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = fs::read_to_string(out.join("run_sheet.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
    // Header + 13 runs: 4 cube, 4 axial, 5 centre.
    assert_eq!(lines.len(), 14, "{csv}");
    assert!(csv.contains("1041.42") && csv.contains("12.83"), "{csv}");
    assert_eq!(
        lines
            .iter()
            .filter(|l| l.contains(",900,") || l.ends_with(",900"))
            .count(),
        7,
        "{csv}"
    );
}

/// The ANOVA row of `source`: (SS, F, p).
fn anova_row(r: &Value, source: &str) -> (f64, f64, f64) {
    let row = r["anova"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["source"] == source)
        .unwrap_or_else(|| panic!("no ANOVA row {source}"));
    (num(&row["ss"]), num(&row["f"]), num(&row["p"]))
}

/// Checks every `(source, ss, F, p)` row and `(term, estimate, std_error)` coefficient.
fn check_fit(r: &Value, rows: &[(&str, f64, f64, f64)], coefs: &[(&str, f64, f64)]) {
    for &(s, ss, f, p) in rows {
        let (a, b, c) = anova_row(r, s);
        close(a, ss, 1e-8, &format!("SS {s}"));
        close(b, f, 1e-8, &format!("F {s}"));
        close(c, p, 1e-7, &format!("p {s}"));
    }
    for &(t, b, se) in coefs {
        let (x, y) = coefficient(r, t);
        close(x, b, 1e-9, &format!("coefficient {t}"));
        close(y, se, 1e-8, &format!("std error {t}"));
    }
}

#[test]
fn a_blocked_ccd_fits_the_block_first_and_matches_statsmodels() {
    // `python3 scripts/statsmodels_design_study.py`, part 3 (statsmodels 0.15 OLS): the
    // orthogonally blocked CCD, blocks = 2, 6 centre runs (4 with the cube, 2 with the axial
    // runs at alpha = sqrt(1.5), written 78.88 / 91.12 and 168.88 / 181.12); y a quadratic plus
    // 1.5 in block 2 plus noise, the rows printed by the script.
    let tmp = tempfile::tempdir().unwrap();
    let rows = "80,170,1,76.67\n90,170,1,77.861\n80,180,1,77.402\n90,180,1,79.468\n85,175,1,80.604\n\
                85,175,1,80.277\n85,175,1,79.892\n85,175,1,80.171\n78.88,175,2,78.962\n91.12,175,2,81.776\n\
                85,168.88,2,79.412\n85,181.12,2,81.233\n85,175,2,81.655\n85,175,2,81.416\n";
    common::write(tmp.path(), "ccd.csv", &format!("time,temp,block,y\n{rows}"));
    let study = common::write(
        tmp.path(),
        "ccd.toml",
        "[study]\ntitle = \"blocked ccd\"\n[design]\nkind = \"ccd\"\nblocks = 2\ncenter = 6\n\
         [[factor]]\nname = \"time\"\nlevels = [80, 90]\n[[factor]]\nname = \"temp\"\nlevels = [170, 180]\n\
         [response]\nsource = \"column\"\ndata = \"ccd.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    check_fit(
        &r,
        &[
            (
                "block",
                9.883983246207602,
                79.4862457460714,
                4.53541733836474e-05,
            ),
            (
                "time",
                6.4187599744689585,
                51.61918226757892,
                0.0001798416960332728,
            ),
            (
                "temp",
                2.9823752368685703,
                23.984036099584657,
                0.0017584321768522651,
            ),
            (
                "time^2",
                5.645305637780747,
                45.39912098783598,
                0.0002679632727245915,
            ),
            (
                "temp^2",
                5.9779433604238,
                48.07416839613305,
                0.00022447104841231624,
            ),
            (
                "time:temp",
                0.19140624999998246,
                1.5392745865559945,
                0.2546925311679857,
            ),
        ],
        &[
            ("(Intercept)", 80.97638925613595, 0.14270672490803557),
            ("block", 0.8489449004984451, 0.09522116955057275),
            ("time", 0.9578328820505297, 0.13331658549210348),
            ("temp", 0.6528979673978614, 0.13331658549210337),
            ("time^2", -1.0688004846904704, 0.15862546930208662),
            ("temp^2", -1.0998382265846072, 0.15862546930208662),
            ("time:temp", 0.21875000000001016, 0.1763153047305146),
        ],
    );
    let m = &r["design_model"];
    assert_eq!(m["df_residual"], 7);
    // The block is no axis of the surface: the blocked CCD's report has its contour figure
    // (the block factor once kept it out).
    assert!(m["contour"].is_object(), "no contour: {}", m["contour"]);
    assert!(tmp.path().join("out/contour.svg").exists());
    close(num(&m["r_squared"]), 0.9738521860743714, 1e-9, "R^2");
    // The block is its own ANOVA row, never ranked among the factors.
    let ranked: Vec<&str> = r["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["factor"].as_str().unwrap())
        .collect();
    assert_eq!(ranked.len(), 2, "{ranked:?}");
    assert!(!ranked.contains(&"block"));
    // The design table carries the block column; the stationary point is the quadratic's
    // (statsmodels' coefficients solved by hand: b = (0.95783, 0.65290), B = [[-1.06880,
    // 0.10938], [0.10938, -1.09984]]: x_s = -B^-1 b / 2 = (0.4795, 0.3445)), a maximum.
    assert!(r["factors"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f["name"] == "block"));
    let st = &m["stationary"];
    assert_eq!(st["nature"], "maximum");
    let b = [0.9578328820505297, 0.6528979673978614];
    let bb = [
        [-1.0688004846904704, 0.21875000000001016 / 2.0],
        [0.21875000000001016 / 2.0, -1.0998382265846072],
    ];
    let det = bb[0][0] * bb[1][1] - bb[0][1] * bb[1][0];
    let xs = [
        -0.5 * (bb[1][1] * b[0] - bb[0][1] * b[1]) / det,
        -0.5 * (-bb[1][0] * b[0] + bb[0][0] * b[1]) / det,
    ];
    close(num(&st["coded"][0]), xs[0], 1e-9, "x1 stationary");
    close(num(&st["coded"][1]), xs[1], 1e-9, "x2 stationary");
}

#[test]
fn a_folded_fraction_in_two_blocks_matches_statsmodels() {
    // `python3 scripts/statsmodels_design_study.py`, part 4: 2^(5-2) with D = AB, E = AC
    // (resolution III), then its full fold-over fired as block 2 (the default); after the fold
    // I = BCDE, so AB, AC, AD and AE are clear and BC = DE, BD = CE, BE = CD are not.
    let tmp = tempfile::tempdir().unwrap();
    // The principal fraction (D = A*B, E = A*C in every run), then its mirror image.
    let coded = "-1,-1,-1,1,1,1,51.701\n1,-1,-1,-1,-1,1,50.849\n-1,1,-1,-1,1,1,43.763\n1,1,-1,1,-1,1,49.255\n\
                 -1,-1,1,1,-1,1,51.873\n1,-1,1,-1,1,1,53.804\n-1,1,1,-1,-1,1,44.33\n1,1,1,1,1,1,53.97\n\
                 1,1,1,-1,-1,2,53.854\n-1,1,1,1,1,2,49.99\n1,-1,1,1,-1,2,54.545\n-1,-1,1,-1,1,2,53.478\n\
                 1,1,-1,-1,1,2,53.753\n-1,1,-1,1,-1,2,46.235\n1,-1,-1,1,1,2,53.885\n-1,-1,-1,-1,-1,2,50.048\n";
    let levels: [[&str; 2]; 5] = [
        ["60", "90"],
        ["flat", "ogive"],
        ["0", "4"],
        ["28", "56"],
        ["L1", "L2"],
    ];
    let mut csv = String::from("charge_g,nose,yaw_deg,cure_days,lot,block,y\n");
    for line in coded.lines() {
        let v: Vec<&str> = line.split(',').collect();
        let mut cells: Vec<String> = (0..5)
            .map(|i| levels[i][usize::from(v[i] == "1")].to_string())
            .collect();
        cells.push(v[5].into());
        cells.push(v[6].into());
        csv.push_str(&(cells.join(",") + "\n"));
    }
    common::write(tmp.path(), "fold.csv", &csv);
    let study = common::write(
        tmp.path(),
        "fold.toml",
        "[study]\ntitle = \"fold\"\n[design]\nkind = \"fractional\"\ngenerators = [\"D = AB\", \"E = AC\"]\nfold_over = \"full\"\n\
         [[factor]]\nname = \"charge_g\"\nlevels = [60, 90]\n[[factor]]\nname = \"nose\"\nlevels = [\"flat\", \"ogive\"]\n\
         [[factor]]\nname = \"yaw_deg\"\nlevels = [0, 4]\n[[factor]]\nname = \"cure_days\"\nlevels = [28, 56]\n\
         [[factor]]\nname = \"lot\"\nlevels = [\"L1\", \"L2\"]\n\
         [response]\nsource = \"column\"\ndata = \"fold.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    check_fit(
        &r,
        &[
            (
                "block",
                16.48969056250002,
                89.78532213845344,
                0.00022121431366379856,
            ),
            (
                "charge_g",
                66.00343806250001,
                359.3845455271269,
                7.525653536100512e-06,
            ),
            (
                "nose",
                39.16569306250001,
                213.2547214918273,
                2.719452246568571e-05,
            ),
            (
                "yaw_deg",
                16.71787656250007,
                91.02778047566942,
                0.00021407362221014976,
            ),
            (
                "cure_days",
                3.586289062500004,
                19.52711711221808,
                0.006898730371752884,
            ),
            (
                "lot",
                11.147251562499985,
                60.696079693183655,
                0.0005580078893821493,
            ),
            (
                "charge_g:nose",
                26.345122562500016,
                143.4475260215241,
                7.155966895449977e-05,
            ),
            (
                "charge_g:yaw_deg",
                0.016065562500002684,
                0.0874759716642922,
                0.7793002012863364,
            ),
            (
                "charge_g:cure_days",
                4.823514062499998,
                26.26372898262942,
                0.0036921432412768238,
            ),
            (
                "charge_g:lot",
                0.013398062500000418,
                0.07295160288388639,
                0.7978802539708001,
            ),
        ],
        &[
            ("(Intercept)", 50.95831250000003, 0.10713801335777104),
            ("block", 1.0151874999999941, 0.10713801335777097),
            ("charge_g", 2.0310624999999933, 0.10713801335777101),
            ("nose", -1.5645625000000072, 0.10713801335777101),
            ("lot", 0.8346875000000034, 0.10713801335777098),
            ("charge_g:cure_days", -0.5490625000000029, 0.107138013357771),
        ],
    );
    let m = &r["design_model"];
    assert_eq!(m["df_residual"], 5);
    let prop = |name: &str| -> String {
        m["properties"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p[0] == name)
            .unwrap_or_else(|| panic!("no property {name}"))[1]
            .as_str()
            .unwrap()
            .to_string()
    };
    // The engine's defining relation of the 16 runs fired, and the fraction's before.
    assert_eq!(prop("defining relation"), "I = BCDE");
    assert_eq!(prop("resolution"), "4");
    assert!(prop("before the fold-over").contains("I = ABD = ACE = BCDE"));
    assert!(prop("blocks").contains("the fold-over fired as its own block"));
    assert_eq!(r["ranking"].as_array().unwrap().len(), 5);
    // Each factor's share is of all the terms that hold it (its partial F): with interactions
    // in the model the shares overlap, and the headline says so.
    let headline = r["headline"].as_str().unwrap();
    assert!(
        headline.contains("% of the variation with its interactions"),
        "{headline}"
    );
}

#[test]
fn blocks_confounding_two_factor_interactions_drop_them_and_say_so() {
    // The full 2^3 in four blocks (runs = 8, blocks = 4): the block generators must span two
    // dimensions of interaction columns without a main effect; of AB, AC, BC, ABC the only
    // such span is {AB, AC, BC} (any span holding ABC holds a main effect: ABC x AB = C), so
    // all three two-factor interactions are confounded with blocks (Montgomery, DAE 5th ed.,
    // section 7.7, the 2^3 in four blocks) and the model is blocks (3 df) and main effects.
    // Blocks numbered as the engine does: 1 + [AB odd] + 2 [AC odd] over the 0/1 levels.
    let tmp = tempfile::tempdir().unwrap();
    let mut csv = String::from("a,b,c,block,y\n");
    for c in 0..2 {
        for b in 0..2 {
            for a in 0..2 {
                let block = 1 + (a + b) % 2 + 2 * ((a + c) % 2);
                let y = 10 + a + 2 * b + 3 * c + block;
                csv.push_str(&format!("{a},{b},{c},{block},{y}\n"));
            }
        }
    }
    common::write(tmp.path(), "d.csv", &csv);
    let study = common::write(
        tmp.path(),
        "s.toml",
        "[study]\ntitle = \"four blocks\"\n[design]\nkind = \"fractional\"\nruns = 8\nblocks = 4\n\
         [[factor]]\nname = \"a\"\nlevels = [0, 1]\n[[factor]]\nname = \"b\"\nlevels = [0, 1]\n\
         [[factor]]\nname = \"c\"\nlevels = [0, 1]\n\
         [response]\nsource = \"column\"\ndata = \"d.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    let model = r["design_model"]["model"].as_str().unwrap();
    assert!(
        model.contains("a:b, a:c and b:c confounded with blocks and left out of the model"),
        "{model}"
    );
    let rows = r["anova"][0]["rows"].as_array().unwrap();
    assert_eq!(rows[0]["source"], "block");
    assert_eq!(rows[0]["df"], 3);
    // y is exact in the blocks and main effects: the coefficients are half the effects.
    close(coefficient(&r, "a").0, 0.5, 1e-12, "a");
    close(coefficient(&r, "c").0, 1.5, 1e-12, "c");
    // The run sheet of the study lists each run with its block.
    let o = common::run(&[
        "plan",
        "sheet",
        "--study",
        study.to_str().unwrap(),
        "--out",
        tmp.path().join("sheet").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Each run carries its block: the four blocks of two runs each.
    let sheet = fs::read_to_string(tmp.path().join("sheet/run_sheet.csv")).unwrap();
    let header: Vec<&str> = sheet.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "block")
        .expect("a block column");
    let mut per_block = std::collections::BTreeMap::new();
    for line in sheet.lines().skip(1) {
        *per_block
            .entry(line.split(',').nth(col).unwrap().to_string())
            .or_insert(0) += 1;
    }
    let want: std::collections::BTreeMap<String, i32> =
        (1..=4).map(|b| (b.to_string(), 2)).collect();
    assert_eq!(per_block, want, "{sheet}");
}

#[test]
fn bad_block_and_fold_keys_exit_2_naming_file_line_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (
            "kind = \"ccd\"\nblocks = 2\nalpha = \"face\"",
            "line 5",
            "design.blocks",
        ),
        ("kind = \"ccd\"\nblocks = 3", "line 5", "design.blocks"),
        ("kind = \"bbd\"\nblocks = 2", "line 5", "design.blocks"),
        (
            "kind = \"fractional\"\nruns = 4\nblocks = 3",
            "line 6",
            "design.blocks",
        ),
        (
            "kind = \"fractional\"\nruns = 4\nfold_over = \"yaw\"",
            "line 6",
            "design.fold_over",
        ),
        (
            "kind = \"fractional\"\nruns = 4\nfold_over_block = false",
            "line 6",
            "design.fold_over_block",
        ),
        (
            "kind = \"ccd\"\nfold_over = \"full\"",
            "line 5",
            "design.fold_over",
        ),
        // The full 2^2 has no defining word: its mirror image repeats its runs.
        (
            "kind = \"fractional\"\nruns = 4\nfold_over = \"full\"",
            "line 6",
            "repeats the fraction's runs",
        ),
    ];
    expect_exit_2(tmp.path(), &cases);
}

#[test]
fn the_shipped_blocked_studies_run_and_fit_the_block_first() {
    let tmp = tempfile::tempdir().unwrap();
    for (name, runs) in [("example-ccd-blocked", 14), ("example-foldover", 16)] {
        let r = run_study(
            &repo(&format!("designs/{name}.toml")),
            &tmp.path().join(name),
        );
        let rows = r["anova"][0]["rows"].as_array().unwrap();
        assert_eq!(rows[0]["source"], "block", "{name}");
        assert_eq!(rows[0]["df"], 1, "{name}");
        // The runs fired: the design's `runs` property where it has one (the CCD, whose
        // repeated centre runs are one row each of the design table), else the table's rows.
        let fired = r["design_model"]["properties"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p[0] == "runs")
            .map_or(r["design"]["rows"].as_array().unwrap().len(), |p| {
                p[1].as_str().unwrap().parse().unwrap()
            });
        assert_eq!(fired, runs, "{name}: runs fired");
        assert!(r["ranking"]
            .as_array()
            .unwrap()
            .iter()
            .all(|e| e["factor"] != "block"));
    }
}
