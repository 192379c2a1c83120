//! The crate's error type and the non-fatal warnings readers collect.

use std::path::{Path, PathBuf};

use serde::Serialize;

/// Everything that can go wrong while reading a sonar file.
///
/// Each variant names the file (empty when decoding bytes that did not come
/// from a file), the absolute byte offset and the datagram/record and field
/// concerned, so that a message points at the exact byte.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FormatError {
    /// The operating system failed to open, seek or read the file.
    #[error("{}: I/O error at byte {offset}: {cause}", file.display())]
    Io {
        /// File being read.
        file: PathBuf,
        /// Byte offset of the failed operation.
        offset: u64,
        /// Underlying error (said in the message, so not also a `source`).
        cause: std::io::Error,
    },
    /// A field does not fit in the bytes left in its datagram.
    #[error(
        "{}: {datagram} at byte {offset}: field `{field}` needs {needed} bytes but only {available} remain",
        file.display()
    )]
    Truncated {
        /// File being read.
        file: PathBuf,
        /// Absolute byte offset of the field.
        offset: u64,
        /// Datagram or record type, e.g. `N`, `#MRZ`, `SWATH_BATHYMETRY_PING`.
        datagram: String,
        /// Field being read.
        field: &'static str,
        /// Bytes the field needs.
        needed: u64,
        /// Bytes left.
        available: u64,
    },
    /// A field holds a value that cannot be right (bad marker, count or length).
    #[error("{}: {datagram} at byte {offset}: field `{field}`: {reason}", file.display())]
    Invalid {
        /// File being read.
        file: PathBuf,
        /// Absolute byte offset of the field.
        offset: u64,
        /// Datagram or record type.
        datagram: String,
        /// Field concerned.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A stored checksum does not match the bytes.
    #[error(
        "{}: {datagram} at byte {offset}: checksum {stored:#x} stored, {computed:#x} computed",
        file.display()
    )]
    Checksum {
        /// File being read.
        file: PathBuf,
        /// Absolute byte offset of the datagram.
        offset: u64,
        /// Datagram or record type.
        datagram: String,
        /// Checksum stored in the file.
        stored: u32,
        /// Checksum of the bytes read.
        computed: u32,
    },
    /// The file was read, but what it holds cannot make a survey (no
    /// attitude, no installation, too few positions …).
    #[error("{}: cannot build a survey: {reason}", file.display())]
    Survey {
        /// File read.
        file: PathBuf,
        /// What is missing or inconsistent.
        reason: String,
    },
    /// The file is none of the supported formats.
    #[error("{}: unknown format: {reason}", file.display())]
    UnknownFormat {
        /// File being read.
        file: PathBuf,
        /// Why detection failed.
        reason: String,
    },
}

impl FormatError {
    /// The same error with `file` filled in (decoders leave it empty).
    pub fn with_file(mut self, path: &Path) -> Self {
        match &mut self {
            FormatError::Io { file, .. }
            | FormatError::Truncated { file, .. }
            | FormatError::Invalid { file, .. }
            | FormatError::Checksum { file, .. }
            | FormatError::Survey { file, .. }
            | FormatError::UnknownFormat { file, .. } => {
                if file.as_os_str().is_empty() {
                    *file = path.to_path_buf();
                }
            }
        }
        self
    }

    /// The byte offset the error refers to, if any.
    pub fn offset(&self) -> Option<u64> {
        match self {
            FormatError::Io { offset, .. }
            | FormatError::Truncated { offset, .. }
            | FormatError::Invalid { offset, .. }
            | FormatError::Checksum { offset, .. } => Some(*offset),
            FormatError::UnknownFormat { .. } | FormatError::Survey { .. } => None,
        }
    }

    pub(crate) fn io(file: &Path, offset: u64, cause: std::io::Error) -> Self {
        FormatError::Io {
            file: file.to_path_buf(),
            offset,
            cause,
        }
    }
}

/// A problem a reader recovered from: it skipped bytes, a datagram or the
/// truncated tail of the file, and went on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Warning {
    /// Absolute byte offset where the problem was found.
    pub offset: u64,
    /// What happened, in words.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "byte {}: {}", self.offset, self.message)
    }
}
