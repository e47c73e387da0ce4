//! The tables as CSV, one file per table (`design.csv`, `range.csv`, `anova.csv`, ...), with
//! every digit of every number.

use super::{Exporter, OutputFile, Rendered, ReportError};

/// The CSV exporter.
pub(super) struct Csv;

use crate::format::csv_field as field;

impl Exporter for Csv {
    fn export(&self, r: &Rendered<'_>) -> Result<Vec<OutputFile>, ReportError> {
        Ok(r.tables
            .iter()
            .map(|t| {
                let mut o = t
                    .header
                    .iter()
                    .map(|h| field(h))
                    .collect::<Vec<_>>()
                    .join(",");
                o.push('\n');
                for row in &t.rows {
                    o.push_str(
                        &row.iter()
                            .map(|c| field(&c.exact()))
                            .collect::<Vec<_>>()
                            .join(","),
                    );
                    o.push('\n');
                }
                OutputFile {
                    name: format!("{}.csv", t.id),
                    bytes: o.into_bytes(),
                }
            })
            .collect())
    }
}
