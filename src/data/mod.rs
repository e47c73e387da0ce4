//! Measured gun-test data: foil-screen timer logs and shot records.
//!
//! This stage owns the log schema and its column map ([`schema`]), velocities with their
//! uncertainties and the drag extrapolation to the target face ([`velocity`]), the checks that
//! reject a record with a reason ([`checks`], [`process`]) and the rejects file ([`rejects`]),
//! the one reading of a shot outcome ([`outcome`]) and of the log options ([`settings`]),
//! per-condition summaries ([`summary`]), logs of any length in chunks ([`stream`], with the
//! duplicate-id check in bounded memory, [`spill`]), binary-outcome (ricochet / no ricochet) maximum-likelihood
//! fits ([`binary`]) and the matching of shots to design rows ([`join`]). It reads files through
//! [`crate::table`]; it does not know the statistics of the design (range analysis, ANOVA) that
//! consume its per-row responses.

pub mod binary;
pub mod checks;
pub mod join;
pub mod outcome;
pub mod process;
pub mod rejects;
pub mod schema;
pub mod settings;
pub mod spill;
pub mod stream;
pub mod summary;
pub mod velocity;

use std::path::PathBuf;

/// Errors from the data stage; each names the file (and line or column) where it applies.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The table reader failed (file, line and column are in the message).
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    /// A column map (TOML) that cannot be used.
    #[error("{path}: column map: {message}")]
    Map {
        /// The map file.
        path: PathBuf,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The log lacks columns the schema requires.
    #[error("{path}: {message}")]
    Schema {
        /// The log file.
        path: PathBuf,
        /// What is missing and what was expected.
        message: String,
    },
    /// Input to a fit that cannot be fitted (empty, mismatched lengths, not finite).
    #[error("fit: {0}")]
    Fit(String),
    /// A design file or factor list that cannot be used for matching.
    #[error("design: {0}")]
    Design(String),
    /// polars failed on a frame built here.
    #[error("polars: {0}")]
    Polars(String),
    /// An output file could not be written.
    #[error(transparent)]
    Io(#[from] crate::io::IoError),
}

impl From<polars::prelude::PolarsError> for DataError {
    fn from(e: polars::prelude::PolarsError) -> Self {
        DataError::Polars(e.to_string())
    }
}
