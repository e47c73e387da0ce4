//! The report of a study: one data structure ([`Report`], which is also `results.json`), the
//! figures drawn from it, and one exporter per format behind one small trait (HTML, Markdown,
//! JSON, CSV), written together into a report folder that appears whole or not at all.
//!
//! The report knows nothing of how its numbers were made: the study pipeline fills a [`Report`];
//! `ricochet report DIR` reads `results.json` back and redraws every file without rerunning.

mod csv;
mod design_model;
mod folder;
mod html;
mod json;
pub mod limits;
mod markdown;
mod swap;
mod tables;
mod taguchi;
mod types;
pub mod warnings;

pub use design_model::{
    add_contour, AliasRow, ContourSection, DesignModelSection, LackOfFitRow, NamedValue,
    StationaryPoint, SurfaceFactor, SurfaceGeometry, SurfacePoint,
};
pub use folder::{
    check_output_folder, read_results, read_results_text, redraw, write_report,
    write_report_keeping, write_report_with, RunInput,
};
pub(crate) use html::{CSS as HTML_CSS, HEAD as HTML_HEAD};
pub use tables::{fmt_num, fmt_p, poly_text, ReportCell, ReportTable};
pub use taguchi::TaguchiSection;
pub use types::*;

/// Errors from building or writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Writing a file or the folder failed.
    #[error("report folder {path}: {reason}")]
    Folder {
        /// The folder or file concerned.
        path: std::path::PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The output folder cannot take a report (a file, or a folder that is not a ricochet
    /// report): the user's input, refused before anything is written.
    #[error("report folder {path}: {reason}")]
    FolderRefused {
        /// The folder concerned.
        path: std::path::PathBuf,
        /// Why it cannot be used.
        reason: String,
    },
    /// `results.json` could not be read back.
    #[error("{path}: {reason}")]
    Results {
        /// The results file.
        path: std::path::PathBuf,
        /// What was wrong, with line and column for JSON syntax errors.
        reason: String,
    },
}

/// One output file: its name inside the report folder and its bytes.
pub struct OutputFile {
    /// File name (no folders).
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// A drawn figure: file name, caption and SVG text.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File name in the report folder, e.g. `main_effects.svg`.
    pub file: String,
    /// One-line caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// What every exporter receives: the report, its tables and its drawn figures.
pub struct Rendered<'a> {
    /// The report data.
    pub report: &'a Report,
    /// The report's tables, in display order.
    pub tables: Vec<ReportTable>,
    /// The figures, in display order.
    pub figures: Vec<Figure>,
    /// The report's warnings grouped by kind, for the pages.
    pub warning_groups: Vec<warnings::WarningGroup>,
}

/// One output format (hyperfine-style): turn the rendered report into files.
trait Exporter {
    /// The files this format contributes to the report folder.
    fn export(&self, r: &Rendered<'_>) -> Result<Vec<OutputFile>, ReportError>;
}

/// Renders every format's files for `report`, figures included, without writing anything.
pub fn render_all(report: &Report) -> Result<Vec<OutputFile>, ReportError> {
    let rendered = Rendered {
        report,
        tables: tables::tables(report),
        figures: types::draw_figures(report)?,
        warning_groups: warnings::group(&report.warnings),
    };
    let exporters: [&dyn Exporter; 4] = [&html::Html, &markdown::Markdown, &json::Json, &csv::Csv];
    let mut files: Vec<OutputFile> = rendered
        .figures
        .iter()
        .map(|f| OutputFile {
            name: f.file.clone(),
            bytes: f.svg.clone().into_bytes(),
        })
        .collect();
    for e in exporters {
        files.extend(e.export(&rendered)?);
    }
    Ok(files)
}
