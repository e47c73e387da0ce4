//! Properties of any design given as a matrix of numeric settings (the CSV that `design
//! fractional`, `ccd`, `bbd`, `dsd` or `optimal` prints, or a user's own): exact GWLP, strength
//! and resolution of the level pattern, main-effects D-efficiency, the correlations between main
//! effects and two-factor interactions (for the colour map), and the power of each factor's F
//! test for a given effect and scatter. Columns named `run` or `block` are not factors.

use super::power::{power, PowerInput};
use super::{gwlp, properties, DesignError, OrthogonalArray};
use serde::Serialize;

/// A design matrix: factor names and one row of settings per run.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignMatrix {
    /// Factor names.
    pub names: Vec<String>,
    /// Settings, one row per run.
    pub rows: Vec<Vec<f64>>,
}

/// Reads a CSV design: a header of names, then numeric cells (errors name file, line, column).
pub fn read_csv(text: &str, file: &str) -> Result<DesignMatrix, DesignError> {
    let bad = |line: usize, detail: String| DesignError::Parse {
        file: file.to_string(),
        line,
        detail,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines
        .next()
        .ok_or_else(|| bad(0, "empty file, expected a header of factor names".into()))?;
    let head: Vec<String> = head
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let keep: Vec<usize> = (0..head.len())
        .filter(|&i| !matches!(head[i].to_ascii_lowercase().as_str(), "run" | "block"))
        .collect();
    let mut rows = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        if cells.len() != head.len() {
            return Err(bad(
                i + 1,
                format!(
                    "{} fields, expected {} as in the header",
                    cells.len(),
                    head.len()
                ),
            ));
        }
        let row = keep
            .iter()
            .map(|&c| {
                cells[c]
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        bad(
                            i + 1,
                            format!(
                                "column '{}' holds '{}', expected a number",
                                head[c], cells[c]
                            ),
                        )
                    })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(bad(0, "no runs after the header".into()));
    }
    if keep.is_empty() {
        return Err(bad(1, "no factor columns".into()));
    }
    Ok(DesignMatrix {
        names: keep.iter().map(|&c| head[c].clone()).collect(),
        rows,
    })
}

/// The power of one factor's test.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FactorPower {
    /// Factor name.
    pub factor: String,
    /// Distinct settings.
    pub levels: usize,
    /// Power (absent when no error degrees of freedom are left).
    pub power: Option<f64>,
}

/// What `design properties` reports.
#[derive(Debug, Clone, Serialize)]
pub struct MatrixProperties {
    /// Runs N.
    pub runs: usize,
    /// Factor names.
    pub factors: Vec<String>,
    /// The distinct settings of each factor, ascending.
    pub levels: Vec<Vec<f64>>,
    /// GWLP `[A_0, ..., A_k]` of the level pattern, rounded from the exact values.
    pub gwlp: Vec<f64>,
    /// The same exactly (`p` or `p/q`).
    pub gwlp_exact: Vec<String>,
    /// Resolution (first j with A_j > 0), absent when every A_j is 0.
    pub resolution: Option<usize>,
    /// Strength.
    pub strength: usize,
    /// Main-effects D-efficiency with orthonormal contrasts of the levels.
    pub d_efficiency: f64,
    /// Main effects, then two-factor interactions `A:B`.
    pub terms: Vec<String>,
    /// |r| between every pair of terms (centred columns; 0 where a column is constant).
    pub abs_correlation: Vec<Vec<f64>>,
    /// The largest |r| between two different terms.
    pub max_abs_correlation: f64,
    /// Error degrees of freedom of the main-effects model, N - 1 - sum(s_i - 1).
    pub error_df: usize,
    /// Power of each factor's F test, when an effect and sd were given.
    pub power: Option<Vec<FactorPower>>,
}

/// The effect to detect, the scatter and the significance level, for the power column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerAsk {
    /// Difference between two level means.
    pub effect: f64,
    /// Standard deviation of one run.
    pub sd: f64,
    /// Significance level.
    pub alpha: f64,
}

fn centred(v: &[f64]) -> Vec<f64> {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    v.iter().map(|x| x - m).collect()
}

fn abs_r(a: &[f64], b: &[f64]) -> f64 {
    let (aa, bb, ab) = a.iter().zip(b).fold((0.0, 0.0, 0.0), |(p, q, r), (x, y)| {
        (p + x * x, q + y * y, r + x * y)
    });
    if aa <= 1e-24 || bb <= 1e-24 {
        0.0
    } else {
        (ab / (aa * bb).sqrt()).abs().min(1.0)
    }
}

/// Computes every property (see the module header).
pub fn analyse(m: &DesignMatrix, ask: Option<PowerAsk>) -> Result<MatrixProperties, DesignError> {
    let (n, k) = (m.rows.len(), m.names.len());
    let levels: Vec<Vec<f64>> = (0..k)
        .map(|c| {
            let mut v: Vec<f64> = m.rows.iter().map(|r| r[c]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        })
        .collect();
    if let Some(c) = (0..k).find(|&c| levels[c].len() < 2 || levels[c].len() > 255) {
        return Err(DesignError::Spec(format!(
            "factor '{}' has {} distinct settings, expected 2 to 255",
            m.names[c],
            levels[c].len()
        )));
    }
    let data: Vec<u8> = m
        .rows
        .iter()
        .flat_map(|r| {
            r.iter()
                .zip(&levels)
                .map(|(x, lv)| lv.partition_point(|y| y < x) as u8)
        })
        .collect();
    let array = OrthogonalArray::new(
        "design",
        levels.iter().map(|l| l.len() as u8).collect(),
        data,
    )?;
    let g = gwlp::Gwlp::of(&array);
    let cols: Vec<Vec<f64>> = (0..k)
        .map(|c| centred(&m.rows.iter().map(|r| r[c]).collect::<Vec<_>>()))
        .collect();
    let mut terms: Vec<String> = m.names.clone();
    let mut tcols = cols.clone();
    for i in 0..k {
        for j in (i + 1)..k {
            terms.push(format!("{}:{}", m.names[i], m.names[j]));
            tcols.push(centred(
                &cols[i]
                    .iter()
                    .zip(&cols[j])
                    .map(|(a, b)| a * b)
                    .collect::<Vec<_>>(),
            ));
        }
    }
    let abs_correlation: Vec<Vec<f64>> = tcols
        .iter()
        .map(|a| tcols.iter().map(|b| abs_r(a, b)).collect())
        .collect();
    let max_abs_correlation = (0..terms.len())
        .flat_map(|i| ((i + 1)..terms.len()).map(move |j| (i, j)))
        .map(|(i, j)| abs_correlation[i][j])
        .fold(0.0, f64::max);
    let used: usize = 1 + levels.iter().map(|l| l.len() - 1).sum::<usize>();
    let error_df = n.saturating_sub(used);
    let power = ask.map(|a| {
        levels
            .iter()
            .zip(&m.names)
            .map(|(l, name)| FactorPower {
                factor: name.clone(),
                levels: l.len(),
                power: power(&PowerInput {
                    runs: n,
                    levels: l.len(),
                    effect: a.effect,
                    sd: a.sd,
                    alpha: a.alpha,
                    error_df,
                })
                .ok(),
            })
            .collect()
    });
    Ok(MatrixProperties {
        runs: n,
        factors: m.names.clone(),
        levels,
        gwlp: g.values(),
        gwlp_exact: g.exact_strings(),
        resolution: g.resolution(),
        strength: g.strength(),
        d_efficiency: properties::d_efficiency(&array),
        terms,
        abs_correlation,
        max_abs_correlation,
        error_df,
        power,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_fraction_aliases_c_with_ab() {
        // 2^(3-1) with C = AB: C and A:B are the same column (|r| = 1), A and B orthogonal.
        let text = "A,B,C\n-1,-1,1\n1,-1,-1\n-1,1,-1\n1,1,1\n";
        let p = analyse(&read_csv(text, "h.csv").unwrap(), None).unwrap();
        let idx = |t: &str| p.terms.iter().position(|x| x == t).unwrap();
        assert_eq!(p.abs_correlation[idx("C")][idx("A:B")], 1.0);
        assert_eq!(p.abs_correlation[idx("A")][idx("B")], 0.0);
        assert_eq!((p.resolution, p.gwlp_exact[3].as_str()), (Some(3), "1"));
        assert_eq!(p.max_abs_correlation, 1.0);
        assert!((p.d_efficiency - 1.0).abs() < 1e-12);
        assert_eq!(p.error_df, 0);
    }

    #[test]
    fn bad_cells_name_file_line_and_column() {
        let e = read_csv("A,B\n1,2\n1,x\n", "d.csv")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("d.csv:3") && e.contains("'B'") && e.contains("'x'"),
            "{e}"
        );
        let e = read_csv("A,B\n1\n", "d.csv").unwrap_err().to_string();
        assert!(e.contains("d.csv:2"), "{e}");
    }
}
