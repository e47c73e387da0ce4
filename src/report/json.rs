//! `results.json`: the whole [`super::Report`] for programs, and the input of `ricochet report`.

use super::{Exporter, OutputFile, Rendered, ReportError};

/// The JSON exporter.
pub(super) struct Json;

/// `results.json`'s bytes for `report`: pretty JSON and a final line break.
pub(super) fn results_bytes(report: &super::Report) -> Result<Vec<u8>, ReportError> {
    let mut bytes = serde_json::to_vec_pretty(report).map_err(|e| ReportError::Folder {
        path: "results.json".into(),
        reason: e.to_string(),
    })?;
    bytes.push(b'\n');
    Ok(bytes)
}

impl Exporter for Json {
    fn export(&self, r: &Rendered<'_>) -> Result<Vec<OutputFile>, ReportError> {
        Ok(vec![OutputFile {
            name: "results.json".into(),
            bytes: results_bytes(r.report)?,
        }])
    }
}
