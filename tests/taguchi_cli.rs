//! End-to-end tests of the report's Taguchi section (issue 14 item 4): `ricochet run` on the
//! shipped studies, the numbers in `results.json` against hand derivations and statsmodels /
//! scipy output run on the same data (scripts in the comments), and the redraw from
//! `results.json`.

#[allow(dead_code)]
mod common;

use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};

fn run_study(study: &str, out: &Path) -> Value {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(study);
    let o = common::run(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1.0)
}

fn column<'a>(table: &'a Value, factor: &str) -> &'a Value {
    table["factors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["factor"] == factor)
        .unwrap_or_else(|| panic!("no column {factor} in {table}"))
}

fn out_dir(tmp: &tempfile::TempDir, name: &str) -> PathBuf {
    tmp.path().join(name)
}

#[test]
fn table6_response_tables_pareto_and_confirmation() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = out_dir(&tmp, "t6");
    let r = run_study("designs/xue2016-table6.toml", &dir);
    let t = &r["taguchi"]["analysis"];
    // Means: the paper's printed sums 171, 179, 202 (nose) and 169, 184, 199 over 3 runs each
    // (material, as the nine results give; the paper prints 172, 181 for two of them), velocity
    // from runs (1, 6, 8), (2, 4, 9), (3, 5, 7): 186/3, 179/3, 187/3. Delta: 31/3, 10, 8/3.
    assert_eq!(t["means"]["balanced"], true);
    let nose = column(&t["means"], "nose");
    for (m, want) in nose["means"]
        .as_array()
        .unwrap()
        .iter()
        .zip([57.0, 179.0 / 3.0, 202.0 / 3.0])
    {
        assert!(close(num(m), want, 1e-12), "{nose}");
    }
    assert!(close(num(&nose["delta"]), 31.0 / 3.0, 1e-12));
    assert_eq!(nose["rank"], 1);
    assert_eq!(column(&t["means"], "material")["rank"], 2);
    assert!(close(
        num(&column(&t["means"], "velocity_m_s")["delta"]),
        8.0 / 3.0,
        1e-12
    ));
    // S/N larger-the-better of one observation is 20 log10 y; level means (numpy 2, scipy
    // 1.17.1 on the nine results): nose 35.08523720816006, 35.47468455962507,
    // 36.56180906724231 (Delta 1.4765718590822487); material Delta 1.4633669370005578.
    let sn = &t["sn"];
    let nose_sn = column(sn, "nose");
    for (m, want) in nose_sn["means"].as_array().unwrap().iter().zip([
        35.08523720816006,
        35.47468455962507,
        36.56180906724231,
    ]) {
        assert!(close(num(m), want, 1e-12), "{nose_sn}");
    }
    assert!(close(
        num(&column(sn, "material")["delta"]),
        1.4633669370005578,
        1e-12
    ));
    // Pareto on the ANOVA as designed (2 error df): F(nose) = 10.36, t^2 = 2F^2/(1 + 2F) for
    // F(2, 2) against t(2) at equal p, so 3.143727128398215; line t(0.975, 2) = 4.302652729749464.
    let p = &t["pareto"];
    assert!(close(num(&p["critical"]), 4.302652729749464, 1e-12));
    let bar = &p["bars"][0];
    assert_eq!(bar["term"], "nose");
    assert!(close(num(&bar["value"]), 3.143727128398215, 1e-9), "{p}");
    // Confirmation with velocity pooled: 184/3 + 6 + 5 = 217/3, n_eff = 9/5, V_e = 22/3 on
    // 4 df; scipy f.ppf(0.95, 1, 4) = 7.708647422176786: +- 5.604070003922898 (mean),
    // +- 9.377402716361896 (one confirmation run).
    let c = &t["confirmation"][0];
    assert_eq!(c["of"], "mean");
    assert!(close(num(&c["predicted"]), 217.0 / 3.0, 1e-12));
    assert!(close(num(&c["n_eff_taguchi"]), 1.8, 1e-12));
    assert_eq!(c["r"], 1);
    assert!(close(
        num(&c["ci_mean"][1]) - 217.0 / 3.0,
        5.604070003922898,
        1e-9
    ));
    assert!(close(
        num(&c["ci_confirmation"][0]),
        217.0 / 3.0 - 9.377402716361896,
        1e-9
    ));
    // S/N: statsmodels 0.15 OLS sn ~ C(nose, Sum) + C(mat, Sum) at nose = 3, mat = 3:
    // 37.282995074844266, mse_resid 0.17390214941764834 on 4 df; with n_eff = 9/5,
    // +- 0.8629891063492173 (mean) and +- 1.4440569772335086 (r = 1).
    let s = &t["confirmation"][1];
    assert_eq!(s["of"], "S/N ratio");
    assert!(close(num(&s["predicted"]), 37.282995074844266, 1e-12));
    assert!(close(num(&s["v_error"]), 0.17390214941764834, 1e-9));
    assert!(close(
        num(&s["ci_mean"][1]) - num(&s["predicted"]),
        0.8629891063492173,
        1e-9
    ));
    let h = num(&s["ci_confirmation"][1]) - num(&s["predicted"]);
    assert!(close(h, 1.4440569772335086, 1e-9));
    // In L9(3^4) with the factors in columns 1-3 every pair is aliased with the third factor.
    for pair in t["pairs"].as_array().unwrap() {
        assert_eq!(pair["estimable"], false, "{pair}");
        assert_eq!(pair["aliased_with"].as_array().unwrap().len(), 1, "{pair}");
    }
    for f in [
        "taguchi_pareto.svg",
        "taguchi_residuals.svg",
        "taguchi_interaction_1.svg",
        "taguchi_means.csv",
        "taguchi_sn.csv",
        "taguchi_confirmation.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let csv = fs::read_to_string(dir.join("taguchi_means.csv")).unwrap();
    assert!(csv.contains("Delta") && csv.contains("Rank"), "{csv}");
    let svg = fs::read_to_string(dir.join("taguchi_interaction_1.svg")).unwrap();
    assert!(
        svg.contains("aliased with velocity_m_s"),
        "not marked aliased"
    );
    let html = fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("Response table for means"));
}

#[test]
fn unbalanced_timer_log_uses_least_squares_means() {
    // statsmodels 0.15 on the study's 50 velocities (cells 1, 10, 10, 10, 10, 9):
    // ols('y ~ C(charge, Sum)*C(nose, Sum)'), predictions over the 6 cells averaged over charge:
    // nose 916.2722546500295, 917.3388531256954 (raw level means 964.2 and 913.8: the single
    // flat / 60 g shot drags the raw flat mean up). anova_lm(typ=3): nose F 0.14092763589674887
    // (sqrt 0.3754032976636578), charge:nose F 0.3505351047432553 on 2 df, p 0.706260020608913,
    // scipy t.isf(p/2, 44) = 0.3793400246120962.
    let tmp = tempfile::tempdir().unwrap();
    let dir = out_dir(&tmp, "tl");
    let r = run_study("designs/example-timer-log.toml", &dir);
    let t = &r["taguchi"]["analysis"];
    assert_eq!(t["means"]["balanced"], false);
    let nose = column(&t["means"], "nose");
    let m: Vec<f64> = nose["means"].as_array().unwrap().iter().map(num).collect();
    assert!(close(m[0], 916.2722546500295, 1e-12), "{m:?}");
    assert!(close(m[1], 917.3388531256954, 1e-12), "{m:?}");
    let raw: Vec<f64> = nose["raw_means"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    assert!(raw[0] - raw[1] > 40.0, "{raw:?}");
    let bars = t["pareto"]["bars"].as_array().unwrap();
    let bar = |term: &str| num(&bars.iter().find(|b| b["term"] == term).unwrap()["value"]);
    assert!(close(bar("nose"), 0.3754032976636578, 1e-9));
    assert!(close(bar("charge_g:nose"), 0.3793400246120962, 1e-9));
    let html = fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("unbalanced"),
        "the report does not say which means"
    );
}

#[test]
fn the_section_is_redrawn_from_results_json() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = out_dir(&tmp, "l9");
    run_study("designs/xue2016-table6.toml", &dir);
    let before = fs::read_to_string(dir.join("taguchi_pareto.svg")).unwrap();
    fs::remove_file(dir.join("taguchi_pareto.svg")).unwrap();
    let o = common::run(&["report", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        fs::read_to_string(dir.join("taguchi_pareto.svg")).unwrap(),
        before
    );
}
