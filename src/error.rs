//! What kind of failure an error is, decided by its type: the user's input, or an internal
//! failure. Every stage's error type implements [`Classify`] here, in one place, so a front-end
//! (the CLI's exit code, a study's report) never decides by matching an error's text.
//!
//! This module owns only the classification; each error type, its variants and its messages
//! live in its own stage.

use crate::data::DataError;
use crate::design::DesignError;
use crate::io::IoError;
use crate::model::ModelError;
use crate::plan::PlanError;
use crate::plot::PlotError;
use crate::report::ReportError;
use crate::stats::StatsError;
use crate::study::StudyError;
use crate::table::TableError;

/// The two kinds of failure a front-end tells apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Bad input: a file, flag or value the user can fix (exit code 2).
    Input,
    /// A failure of ricochet or of the machine (exit code 1).
    Internal,
}

/// An error that knows its own kind.
pub trait Classify {
    /// Whether this error is the user's input or an internal failure.
    fn kind(&self) -> ErrorKind;
}

use ErrorKind::{Input, Internal};

impl Classify for IoError {
    fn kind(&self) -> ErrorKind {
        match self {
            IoError::WouldOverwriteInput(_) => Input,
            IoError::Write { source, .. } => io_kind(source),
        }
    }
}

/// An operating-system error on an output path the user named: a folder where a file was asked
/// for, a missing parent folder, no permission or a read-only file system are the user's to fix
/// (exit 2); anything else (disk full, an I/O failure) is internal.
fn io_kind(e: &std::io::Error) -> ErrorKind {
    use std::io::ErrorKind as K;
    match e.kind() {
        K::IsADirectory
        | K::NotADirectory
        | K::NotFound
        | K::PermissionDenied
        | K::ReadOnlyFilesystem
        | K::InvalidFilename
        | K::AlreadyExists => Input,
        _ => Internal,
    }
}

impl Classify for TableError {
    fn kind(&self) -> ErrorKind {
        match self {
            TableError::Polars { .. } => Internal,
            _ => Input,
        }
    }
}

impl Classify for DataError {
    fn kind(&self) -> ErrorKind {
        match self {
            DataError::Table(e) => e.kind(),
            DataError::Io(e) => e.kind(),
            DataError::Polars(_) | DataError::Fit(_) => Internal,
            DataError::Map { .. } | DataError::Schema { .. } | DataError::Design(_) => Input,
        }
    }
}

impl Classify for ModelError {
    fn kind(&self) -> ErrorKind {
        match self {
            ModelError::Domain(_)
            | ModelError::Params { .. }
            | ModelError::Data { .. }
            | ModelError::StepLimit(_) => Input,
            ModelError::Numerical(_) | ModelError::Internal(_) => Internal,
        }
    }
}

impl Classify for StatsError {
    /// The statistics engine refuses data, never fails on its own: every refusal is input.
    fn kind(&self) -> ErrorKind {
        Input
    }
}

impl Classify for DesignError {
    fn kind(&self) -> ErrorKind {
        match self {
            DesignError::Verification { .. } => Internal,
            _ => Input,
        }
    }
}

impl Classify for PlotError {
    /// A figure the report cannot draw is ricochet's failure: the data were checked before.
    fn kind(&self) -> ErrorKind {
        Internal
    }
}

impl Classify for ReportError {
    fn kind(&self) -> ErrorKind {
        match self {
            ReportError::FolderRefused { .. } | ReportError::Results { .. } => Input,
            ReportError::Plot(_) | ReportError::Folder { .. } => Internal,
        }
    }
}

impl Classify for PlanError {
    fn kind(&self) -> ErrorKind {
        match self {
            PlanError::Model(e) => e.kind(),
            PlanError::Data(e) => e.kind(),
            PlanError::Design(e) => e.kind(),
            PlanError::Spec(_) | PlanError::History(_) => Input,
            PlanError::Stats(_) | PlanError::Plot(_) => Internal,
        }
    }
}

impl Classify for StudyError {
    fn kind(&self) -> ErrorKind {
        match self {
            StudyError::Report(e) => e.kind(),
            StudyError::Table(e) => e.kind(),
            StudyError::DataStage(e) => e.kind(),
            StudyError::ModelStage(e) | StudyError::ModelAt { source: e, .. } => e.kind(),
            StudyError::Statistics(e) => e.kind(),
            StudyError::Factorial(e) => e.kind(),
            StudyError::At { source, .. } => source.kind(),
            StudyError::Read { .. }
            | StudyError::Parse { .. }
            | StudyError::Invalid { .. }
            | StudyError::Data(_)
            | StudyError::Model(_)
            | StudyError::Stats(_) => Input,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn kinds_follow_the_type_not_the_text() {
        let refused = ReportError::FolderRefused {
            path: PathBuf::from("r"),
            reason: "anything at all".into(),
        };
        assert_eq!(refused.kind(), Input);
        // A folder failure whose text happens to say "refusing" is still internal.
        let failed = ReportError::Folder {
            path: PathBuf::from("r"),
            reason: "refusing to cooperate: disk full".into(),
        };
        assert_eq!(failed.kind(), Internal);
        assert_eq!(StudyError::Report(failed).kind(), Internal);
        assert_eq!(
            StudyError::DataStage(DataError::Polars("x".into())).kind(),
            Internal
        );
        assert_eq!(
            StudyError::ModelStage(ModelError::Domain("v".into())).kind(),
            Input
        );
        assert_eq!(
            PlanError::Model(ModelError::Internal("x".into())).kind(),
            Internal
        );
    }

    #[test]
    fn an_output_path_that_is_a_folder_is_input_a_full_disk_internal() {
        use std::io::{Error, ErrorKind as K};
        let w = |k: K| IoError::Write {
            path: PathBuf::from("out"),
            source: Error::from(k),
        };
        assert_eq!(w(K::IsADirectory).kind(), Input);
        assert_eq!(w(K::NotFound).kind(), Input);
        assert_eq!(w(K::PermissionDenied).kind(), Input);
        assert_eq!(w(K::StorageFull).kind(), Internal);
        assert_eq!(w(K::Other).kind(), Internal);
    }
}
