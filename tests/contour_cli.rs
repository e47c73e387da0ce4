//! The contour figure of a response-surface study, end to end through the binary: the CCD
//! example's report holds `contour.svg` beside the design-model tables (HTML and Markdown),
//! `results.json` holds its data, `ricochet report` redraws it byte for byte, and a
//! three-factor Box-Behnken study plots the two factors ranked highest with the third held at
//! its centre.

mod common;

use ricochet::plot::svg_check::check_svg;
use serde_json::Value;
use std::path::Path;

/// The field `field` of each entry of the array `v`.
fn fields<'a>(v: &'a Value, field: &str) -> Vec<&'a Value> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|e| &e[field])
        .collect()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn the_ccd_report_holds_the_contour_beside_the_design_model_tables() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/example-ccd-montgomery.toml");
    let r = common::run_study(&study, &out);
    let c = &r["design_model"]["contour"];
    // The plotted stationary point is the report's own (the tables' canonical analysis) and the
    // book's maximum: 80.21 % at 86.95 min, 176.53 F (Montgomery 2001, Example 11-1).
    let s = &c["plot"]["stationary"];
    let table = &r["design_model"]["stationary"]["natural"];
    assert!((num(&s["x"]) - num(&table[0]["value"])).abs() < 1e-6, "{s}");
    assert!((num(&s["y"]) - num(&table[1]["value"])).abs() < 1e-6, "{s}");
    assert!((num(&s["x"]) - 86.95).abs() < 0.005 && (num(&s["y"]) - 176.53).abs() < 0.005);
    assert_eq!(s["label"], "maximum, 80.21 %");
    // Nine distinct points, the centre with its five runs; 13 runs in all.
    let pts = c["plot"]["points"].as_array().unwrap();
    assert_eq!(pts.len(), 9);
    assert_eq!(
        pts.iter().map(|p| p["runs"].as_u64().unwrap()).sum::<u64>(),
        13
    );
    assert!(pts.iter().any(|p| p["runs"] == 5 && num(&p["x"]) == 85.0));
    let caption = c["caption"].as_str().unwrap();
    assert!(caption.contains("a maximum of 80.21 %"), "{caption}");
    // The file, listed in the manifest, a well-formed SVG with its labels.
    assert!(r["manifest"]
        .as_array()
        .unwrap()
        .contains(&"contour.svg".into()));
    let svg = std::fs::read_to_string(out.join("contour.svg")).unwrap();
    let sum = check_svg(&svg).unwrap();
    for label in [
        "time (min)",
        "temperature (F)",
        "yield (%)",
        "×5",
        "maximum, 80.21 %",
        "region of the design",
    ] {
        assert!(
            sum.texts.iter().any(|t| t == label),
            "{label}: {:?}",
            sum.texts
        );
    }
    // HTML: the figure right after the stationary-point table, not among the other figures.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let stat = html.find("<h3>Stationary point").unwrap();
    let fig = html.find("(contour.svg)</figcaption>").unwrap();
    let next = html[stat..].find("</table>").unwrap() + stat;
    assert!(
        fig > next && !html[next..fig].contains("<h3>"),
        "not beside the table"
    );
    assert_eq!(html.matches("(contour.svg)</figcaption>").count(), 1);
    // Markdown: the image link after the stationary-point table.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let stat = md.find("### Stationary point").unwrap();
    let link = md.find("](contour.svg)").unwrap();
    assert!(link > stat && !md[stat + 4..link].contains("### "), "{md}");
    // `ricochet report` redraws it from results.json, byte for byte.
    std::fs::remove_file(out.join("contour.svg")).unwrap();
    let o = common::run(&["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(out.join("contour.svg")).unwrap(),
        svg
    );
}

/// The generating surface of the Box-Behnken fixture in coded units u, v, w.
fn surface(u: f64, v: f64, w: f64) -> f64 {
    50.0 + 3.0 * u - 2.0 * v + w - 4.0 * u * u - 3.0 * v * v - w * w + u * v + 0.5 * u * w
        - 0.5 * v * w
}

#[test]
fn a_three_factor_bbd_holds_the_third_factor_at_its_centre() {
    // a in [10, 20], b in [100, 200], c in [1, 3]: coded u = (a - 15) / 5, v = (b - 150) / 50,
    // w = (c - 2) / 1. The response is the quadratic above exactly, so the fit returns it and
    // the plotted slice must equal it with the held factor at its centre (coded 0).
    let dir = tempfile::tempdir().unwrap();
    let natural = [(15.0, 5.0), (150.0, 50.0), (2.0, 1.0)];
    let mut coded: Vec<[f64; 3]> = Vec::new();
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
            let mut p = [0.0; 3];
            p[i] = s;
            p[j] = t;
            coded.push(p);
        }
    }
    coded.extend([[0.0; 3]; 3]);
    let mut csv = String::from("a,b,c,y\n");
    for p in &coded {
        let n: Vec<f64> = (0..3).map(|k| natural[k].0 + natural[k].1 * p[k]).collect();
        csv.push_str(&format!(
            "{},{},{},{}\n",
            n[0],
            n[1],
            n[2],
            surface(p[0], p[1], p[2])
        ));
    }
    common::write(dir.path(), "bbd.csv", &csv);
    let study = common::write(
        dir.path(),
        "bbd.toml",
        r#"[study]
name = "bbd-fixture"
title = "A three-factor Box-Behnken study"

[design]
kind = "bbd"
center = 3

[[factor]]
name = "a"
levels = [10, 20]

[[factor]]
name = "b"
levels = [100, 200]

[[factor]]
name = "c"
levels = [1, 3]

[response]
source = "column"
data = "bbd.csv"
column = "y"
name = "y"
"#,
    );
    let out = dir.path().join("report");
    let r = common::run_study(&study, &out);
    let c = &r["design_model"]["contour"];
    let p = &c["plot"];
    let names = ["a", "b", "c"];
    let ranked: Vec<&str> = fields(&r["ranking"], "factor")
        .into_iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(p["x_label"], ranked[0]);
    assert_eq!(p["y_label"], ranked[1]);
    let idx = |n: &str| names.iter().position(|m| *m == n).unwrap();
    let (fx, fy, held) = (idx(ranked[0]), idx(ranked[1]), idx(ranked[2]));
    let caption = c["caption"].as_str().unwrap();
    let held_text = format!("{} = {}", names[held], natural[held].0);
    assert!(caption.contains(&held_text), "{caption}");
    assert!(caption.contains("held at the centre"), "{caption}");
    // The slice against the generating surface, with the held factor at coded 0.
    let q = &p["surface"];
    let at = |x: f64, y: f64| {
        num(&q["intercept"])
            + num(&q["x"]) * x
            + num(&q["y"]) * y
            + num(&q["xx"]) * x * x
            + num(&q["yy"]) * y * y
            + num(&q["xy"]) * x * y
    };
    for (cx, cy) in [(0.0, 0.0), (1.0, -1.0), (-0.5, 0.7), (1.2, 1.1)] {
        let mut u = [0.0; 3];
        u[fx] = cx;
        u[fy] = cy;
        let (x, y) = (
            natural[fx].0 + natural[fx].1 * cx,
            natural[fy].0 + natural[fy].1 * cy,
        );
        let want = surface(u[0], u[1], u[2]);
        assert!(
            (at(x, y) - want).abs() < 1e-8,
            "at ({x}, {y}): {} vs {want}",
            at(x, y)
        );
    }
    // Projected onto the plane: 4 corners of 1 run, 4 edge midpoints of 2, the centre of 3.
    let mut runs: Vec<u64> = fields(&p["points"], "runs")
        .into_iter()
        .map(|n| n.as_u64().unwrap())
        .collect();
    runs.sort_unstable();
    assert_eq!(runs, vec![1, 1, 1, 1, 2, 2, 2, 2, 3]);
    let svg = std::fs::read_to_string(out.join("contour.svg")).unwrap();
    let sum = check_svg(&svg).unwrap();
    assert!(sum.texts.iter().any(|t| t == "×3"), "{:?}", sum.texts);
}
