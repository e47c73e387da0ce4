//! Reads an array from CSV text: an optional header line (no integer fields, for example
//! `c1,...,ck`), then one run per line of integer levels. Levels are 1-based (the Taguchi
//! convention) unless a 0 appears anywhere, in which case the whole file is read as 0-based.
//! Every error names the file and line and says what was expected.

use super::array::OrthogonalArray;
use super::DesignError;

/// An array read from a file, with the level base it was written in.
#[derive(Debug, Clone)]
pub struct ParsedArray {
    /// The array (0-based internally).
    pub array: OrthogonalArray,
    /// True when the file used levels 1..=s, false for 0..s.
    pub one_based: bool,
}

/// Most columns read from an array file: the exact word-length pattern's cost and memory grow
/// with the square of the columns (4 runs x 1000 columns: 0.4 s, 90 MB; x 4000: 8 s, 1.2 GB).
pub const MAX_ARRAY_COLUMNS: usize = 1000;
/// Most runs read from an array file.
pub const MAX_ARRAY_RUNS: usize = 8192;
/// Most pairwise work runs^2 x columns (the distance distribution between runs): 2^32 byte
/// comparisons, a few seconds (OA(4096, 255) is at the limit).
pub const MAX_ARRAY_PAIR_WORK: u64 = 1 << 32;

fn err(file: &str, line: usize, detail: impl Into<String>) -> DesignError {
    DesignError::Parse {
        file: file.to_string(),
        line,
        detail: detail.into(),
    }
}

/// Refuses an array too large for the pairwise work, before any level is parsed.
fn check_size(file: &str, line: usize, columns: usize, runs: usize) -> Result<(), DesignError> {
    if columns > MAX_ARRAY_COLUMNS {
        return Err(err(
            file,
            line,
            format!("{columns} columns: expected at most {MAX_ARRAY_COLUMNS}"),
        ));
    }
    if runs > MAX_ARRAY_RUNS {
        return Err(err(
            file,
            line,
            format!("{runs} runs: expected at most {MAX_ARRAY_RUNS}"),
        ));
    }
    let work = (runs as u64) * (runs as u64) * (columns as u64);
    if work > MAX_ARRAY_PAIR_WORK {
        return Err(err(
            file,
            line,
            format!(
                "{runs} runs x {columns} columns: runs^2 x columns = {work}, expected at most \
                 {MAX_ARRAY_PAIR_WORK} (the pairwise distances between runs)"
            ),
        ));
    }
    Ok(())
}

/// Parses CSV `text` (named `file` in messages); `declared` gives the level count of each column.
pub fn parse(text: &str, file: &str, declared: Option<&[u8]>) -> Result<ParsedArray, DesignError> {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let Some(&(first_no, first)) = lines.first() else {
        return Err(err(
            file,
            0,
            "empty file, expected a header c1,...,ck and runs of integer levels",
        ));
    };
    // A field may be quoted ("1"), as any CSV writer may do: the quotes are not part of it.
    let fields = |l: &str| {
        l.split(',')
            .map(|f| {
                let f = f.trim();
                f.strip_prefix('"')
                    .and_then(|g| g.strip_suffix('"'))
                    .unwrap_or(f)
                    .trim()
                    .to_string()
            })
            .collect::<Vec<_>>()
    };
    let head = fields(first);
    let is_header = head.iter().all(|f| f.parse::<i64>().is_err());
    let width = head.len();
    check_size(file, first_no, width, lines.len() - usize::from(is_header))?;
    let mut rows: Vec<Vec<i64>> = Vec::new();
    let mut row_lines = Vec::new();
    for &(no, l) in lines.iter().skip(usize::from(is_header)) {
        let f = fields(l);
        if f.len() != width {
            return Err(err(
                file,
                no,
                format!(
                    "ragged row: {} fields, expected {width} (as on line {first_no})",
                    f.len()
                ),
            ));
        }
        let mut row = Vec::with_capacity(width);
        for (c, v) in f.iter().enumerate() {
            let x: i64 = v.parse().map_err(|_| {
                err(
                    file,
                    no,
                    format!("column {}: '{v}' is not an integer level", c + 1),
                )
            })?;
            if x < 0 {
                return Err(err(
                    file,
                    no,
                    format!("column {}: level {x} is negative", c + 1),
                ));
            }
            row.push(x);
        }
        rows.push(row);
        row_lines.push(no);
    }
    if rows.is_empty() {
        return Err(err(
            file,
            first_no,
            "header but no runs, expected at least one line of levels",
        ));
    }
    let one_based = !rows.iter().flatten().any(|&x| x == 0);
    let offset = i64::from(one_based);
    if let Some(d) = declared {
        if d.len() != width {
            return Err(err(
                file,
                0,
                format!(
                    "--levels gives {} columns but the file has {width}",
                    d.len()
                ),
            ));
        }
    }
    let levels: Vec<u8> = match declared {
        Some(d) => d.to_vec(),
        None => {
            let mut lv = Vec::with_capacity(width);
            for c in 0..width {
                let max = rows.iter().map(|r| r[c]).max().unwrap_or(0) + 1 - offset;
                if max > 255 {
                    return Err(err(
                        file,
                        0,
                        format!("column {}: {max} levels, expected at most 255", c + 1),
                    ));
                }
                lv.push((max as u8).max(2));
            }
            lv
        }
    };
    let mut data = Vec::with_capacity(rows.len() * width);
    for (row, &no) in rows.iter().zip(&row_lines) {
        for (c, &x) in row.iter().enumerate() {
            let v = x - offset;
            if v < 0 || v >= i64::from(levels[c]) {
                let range = if one_based {
                    format!("1..={}", levels[c])
                } else {
                    format!("0..={}", levels[c] - 1)
                };
                return Err(err(
                    file,
                    no,
                    format!(
                        "column {}: level {x} is outside the declared range {range}",
                        c + 1
                    ),
                ));
            }
            data.push(v as u8);
        }
    }
    let name = std::path::Path::new(file)
        .file_stem()
        .map_or_else(|| file.to_string(), |s| s.to_string_lossy().into_owned());
    let array =
        OrthogonalArray::new(name, levels, data).map_err(|e| err(file, 0, e.to_string()))?;
    Ok(ParsedArray { array, one_based })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_optional_and_base_detected() {
        let p = parse("c1,c2\n1,2\n2,1\n", "a.csv", None).unwrap();
        assert!(p.one_based);
        assert_eq!(p.array.levels(), &[2, 2]);
        let p = parse("0,1\n1,0\n", "a.csv", None).unwrap();
        assert!(!p.one_based);
        assert_eq!(p.array.level(0, 1), 1);
    }

    #[test]
    fn errors_name_file_and_line() {
        let e = parse("c1,c2\n1,2\n1\n", "r.csv", None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r.csv:3:") && e.contains("ragged"), "{e}");
        let e = parse("c1,c2\n1,x\n", "n.csv", None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("n.csv:2:") && e.contains("'x'"), "{e}");
        let e = parse("1,4\n2,1\n", "l.csv", Some(&[2, 3]))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("l.csv:1:") && e.contains("1..=3"), "{e}");
        let e = parse("\n\n", "e.csv", None).unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        assert!(parse("c1,c2\n", "h.csv", None).is_err());
        // An error of the whole file has no line to name (not "line 0").
        let e = parse("1,4\n2,1\n", "w.csv", Some(&[2, 3, 2]))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("w.csv: --levels gives 3 columns"), "{e}");
    }

    #[test]
    fn quoted_levels_are_levels() {
        let p = parse(
            "\"c1\",\"c2\"\n\"1\",\"1\"\n\"1\",\"2\"\n\"2\",\"1\"\n\"2\",\"2\"\n",
            "q.csv",
            None,
        )
        .unwrap();
        assert_eq!(p.array.runs(), 4);
        assert_eq!(p.array.level(3, 1), 1);
    }
}
