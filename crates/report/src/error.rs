//! The report's errors.

use std::path::PathBuf;
use thiserror::Error;

/// Errors of the report.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The input is inconsistent or too small.
    #[error("cannot make a report: {0}")]
    Input(String),
    /// An image could not be encoded.
    #[error("cannot encode an image: {0}")]
    Image(String),
    /// A file or directory could not be written, renamed or read.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The error.
        /// The cause (said in the message, so not also a `source`).
        cause: std::io::Error,
    },
}

impl ReportError {
    pub(crate) fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            cause,
        }
    }
}
