//! The survey layer's error type.

use std::path::PathBuf;
use thiserror::Error;

/// Errors reading, writing or validating a survey.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SurveyError {
    /// An I/O error on `path`.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause (said in the message, so not also a `source`).
        cause: std::io::Error,
    },
    /// A required file of a survey directory is missing.
    #[error("{path}: missing file ({what})")]
    MissingFile {
        /// The file.
        path: PathBuf,
        /// What it should hold.
        what: &'static str,
    },
    /// A required column is missing from a CSV header.
    #[error("{path}:{line}: missing column `{column}` in header")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The header's line number (1-based).
        line: usize,
        /// The column.
        column: &'static str,
    },
    /// A field could not be parsed or is not finite.
    #[error("{path}:{line}: column `{column}`: {message}")]
    BadField {
        /// The file.
        path: PathBuf,
        /// Line number (1-based).
        line: usize,
        /// The column.
        column: String,
        /// What is wrong.
        message: String,
    },
    /// A table holds no data rows.
    #[error("{path}: no data rows")]
    EmptyTable {
        /// The file.
        path: PathBuf,
    },
    /// A JSON document is malformed or of an unknown format.
    #[error("{path}: {message}")]
    BadDocument {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The survey is inconsistent (validated at construction).
    #[error("invalid survey: {0}")]
    Invalid(String),
    /// A binary (bincode) encoding or decoding failure.
    #[error("binary survey: {0}")]
    Binary(String),
}

impl SurveyError {
    /// An I/O error with its path.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            cause,
        }
    }
}
