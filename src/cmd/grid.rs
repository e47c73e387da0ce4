//! Printing rows of cells as an aligned text table, CSV or Markdown: the one table printer the
//! subcommands share.

use super::Format;

/// Column alignment of the text table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Every column left-aligned (mixed text columns).
    Left,
    /// The first column left-aligned (labels), the rest right-aligned (numbers).
    LabelsThenNumbers,
}

use crate::format::{csv_field as csv_cell, markdown_cell};

/// A number as a cell in `format`: in CSV in full (Rust's shortest round-trip form), an absent one
/// empty; in the table and Markdown to `decimals` places, an absent one "-".
pub fn number_cell(format: Format, x: Option<f64>, decimals: usize) -> String {
    match (x, format == Format::Csv) {
        (Some(x), true) => x.to_string(),
        (Some(x), false) => format!("{x:.decimals$}"),
        (None, true) => String::new(),
        (None, false) => "-".to_string(),
    }
}

/// Renders `rows` under `headers` in `format` (JSON is rendered as the text table).
pub fn render(format: Format, headers: &[&str], rows: &[Vec<String>], align: Align) -> String {
    let mut width: Vec<usize> = Vec::new();
    if matches!(format, Format::Table | Format::Json) {
        width = headers.iter().map(|h| h.chars().count()).collect();
        for r in rows {
            widen(&mut width, r);
        }
    }
    let mut out = String::new();
    out.push_str(&header_lines(format, headers, &width, align));
    for r in rows {
        out.push_str(&row_line(format, r, &width, align));
    }
    out
}

/// Widens the table's column widths to hold `row` (for a table printed as it is produced: the
/// widths of every row first, then [`header_lines`] and each [`row_line`]).
pub fn widen(width: &mut [usize], row: &[String]) {
    for (w, c) in width.iter_mut().zip(row) {
        *w = (*w).max(c.chars().count());
    }
}

/// The header line(s) of a table in `format`, newline-terminated (`width`: the column widths
/// of the text table, unused by the other formats).
pub fn header_lines(format: Format, headers: &[&str], width: &[usize], align: Align) -> String {
    match format {
        Format::Csv => {
            let line = headers.iter().map(|h| csv_cell(h)).collect::<Vec<_>>();
            format!("{}\n", line.join(","))
        }
        Format::Markdown => {
            let cells = headers.iter().map(|h| markdown_cell(h)).collect::<Vec<_>>();
            format!(
                "| {} |\n|{}|\n",
                cells.join(" | "),
                vec!["---"; headers.len()].join("|")
            )
        }
        Format::Table | Format::Json => table_line(headers, width, align),
    }
}

/// One row of a table in `format`, newline-terminated.
pub fn row_line(format: Format, row: &[String], width: &[usize], align: Align) -> String {
    match format {
        Format::Csv => {
            let line = row.iter().map(|c| csv_cell(c)).collect::<Vec<_>>();
            format!("{}\n", line.join(","))
        }
        Format::Markdown => {
            let cells = row.iter().map(|c| markdown_cell(c)).collect::<Vec<_>>();
            format!("| {} |\n", cells.join(" | "))
        }
        Format::Table | Format::Json => table_line(row, width, align),
    }
}

/// One line of the text table: cells padded to `width`, two spaces apart, no trailing blanks.
fn table_line<S: AsRef<str>>(cells: &[S], width: &[usize], align: Align) -> String {
    let padded: Vec<String> = cells
        .iter()
        .zip(width)
        .enumerate()
        .map(|(i, (c, &w))| {
            let c = c.as_ref();
            if i > 0 && align == Align::LabelsThenNumbers {
                format!("{c:>w$}")
            } else {
                format!("{c:<w$}")
            }
        })
        .collect();
    format!("{}\n", padded.join("  ").trim_end())
}

/// Prints rows with labels left and numbers right (statistics tables).
pub fn print_grid(format: Format, headers: &[&str], rows: &[Vec<String>]) {
    print!(
        "{}",
        render(format, headers, rows, Align::LabelsThenNumbers)
    );
}

/// Prints rows with every column left-aligned (records with text columns).
pub fn print_rows(format: Format, headers: &[&str], rows: &[Vec<String>]) {
    print!("{}", render(format, headers, rows, Align::Left));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<Vec<String>> {
        vec![
            vec!["nose".into(), "1.5".into()],
            vec!["a, \"b\"".into(), "10".into()],
        ]
    }

    #[test]
    fn csv_quotes_commas_and_quotes() {
        let s = render(Format::Csv, &["source", "ss"], &rows(), Align::Left);
        assert_eq!(s, "source,ss\nnose,1.5\n\"a, \"\"b\"\"\",10\n");
    }

    #[test]
    fn table_aligns_numbers_right_after_the_label() {
        let s = render(
            Format::Table,
            &["source", "ss"],
            &rows(),
            Align::LabelsThenNumbers,
        );
        assert_eq!(s, "source   ss\nnose    1.5\na, \"b\"   10\n");
        let s = render(Format::Table, &["source", "ss"], &rows(), Align::Left);
        assert_eq!(s, "source  ss\nnose    1.5\na, \"b\"  10\n");
    }

    #[test]
    fn markdown_escapes_pipes() {
        let r = vec![vec!["a|b".to_string(), "1".to_string()]];
        let s = render(Format::Markdown, &["x", "y"], &r, Align::Left);
        assert_eq!(s, "| x | y |\n|---|---|\n| a\\|b | 1 |\n");
    }
}
