//! The plain-text interchange format (`interchange.md` §2): reader and
//! atomic writer of a survey directory.
//!
//! A survey directory holds `installation.json`, `attitude.csv`,
//! `navigation.csv`, `beams.csv`, optionally `svp.csv`, and for simulations
//! `truth.json` (read with [`crate::TruthDocument::read`]). Angles are
//! degrees in the files and radians in the model. Every error names the
//! file, and for tables the line (1-based, as in the file) and the column.
//!
//! Writing then reading gives back an equal survey, every `f64` bit for bit:
//! numbers are written with Rust's shortest round-trip formatting and read
//! with its correctly rounded parser, and angles are written as the degree
//! value whose `to_radians()` is the model's value (see
//! [`degrees_for_file`]; the one exception, angles with no exact degree
//! double, is documented there).
//!
//! The directory's file names and the reading entry points are here; the
//! pieces live in submodules: `installation_file` (`installation.json` both
//! ways), `origin_file` (`origin.json`), `ordered_tables` (the attitude,
//! navigation and sound-speed tables), `beams` (`beams.csv`), `write` (the
//! directory written, through the crate's atomic writer), `table` (the CSV
//! tables streamed in blocks), `json` (the JSON reader) and `angle`
//! (degrees in the files).

mod angle;
mod beams;
mod installation_file;
mod json;
mod ordered_tables;
mod origin_file;
mod table;
mod write;

pub use crate::atomic::write_atomically;
pub use angle::{degrees_for_file, representable_radians};
pub use installation_file::{SECTOR_OFFSETS_KEY, read_installation_patch, write_installation};
pub use write::write_survey_dir;

use crate::{Survey, SurveyError, SurveyReader};
use installation_file::read_installation;
use ordered_tables::{read_attitude, read_navigation, read_svp};
use origin_file::read_origin;
use std::path::Path;

/// The format tag of `installation.json`.
pub const INTERCHANGE_FORMAT: &str = "wobble-interchange/1";
/// The installation file's name.
pub const INSTALLATION_FILE: &str = "installation.json";
/// The attitude table's name.
pub const ATTITUDE_FILE: &str = "attitude.csv";
/// The navigation table's name.
pub const NAVIGATION_FILE: &str = "navigation.csv";
/// The beams table's name.
pub const BEAMS_FILE: &str = "beams.csv";
/// The (optional) sound-speed profile table's name.
pub const SVP_FILE: &str = "svp.csv";
/// The (optional, simulations only) truth document's name.
pub const TRUTH_FILE: &str = "truth.json";
/// File name of the optional geodetic anchor of the local frame (a wobble
/// extension of interchange §2, described in the README: not part of the shared
/// contract, which leaves the origin arbitrary).
pub const ORIGIN_FILE: &str = "origin.json";
/// The format tag of [`ORIGIN_FILE`].
pub const ORIGIN_FORMAT: &str = "wobble-origin/1";

/// The interchange format as a [`SurveyReader`]: recognises a directory
/// holding `beams.csv` and reads it with [`read_survey_dir`].
#[derive(Debug, Clone, Copy, Default)]
pub struct InterchangeReader;

impl SurveyReader for InterchangeReader {
    fn format_name(&self) -> &'static str {
        "interchange"
    }
    fn can_read(&self, path: &Path) -> bool {
        path.is_dir() && path.join(BEAMS_FILE).is_file()
    }
    fn read(&self, path: &Path) -> Result<Survey, SurveyError> {
        read_survey_dir(path)
    }
}

/// How [`read_survey_dir_with`] reads the CSV files. The options change
/// only speed and memory, never the survey read or the error reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadOptions {
    /// Bytes read from a file at a time ([`ReadOptions::DEFAULT_BLOCK_BYTES`]
    /// by default). Each block is cut after its last line end (the rest
    /// starts the next block; a line longer than a block makes the block
    /// longer), and the blocks after the header are parsed in parallel.
    /// Smaller blocks hold less text at once; a few blocks per thread are
    /// in flight. Values below 1 count as 1.
    pub block_bytes: usize,
}

impl ReadOptions {
    /// The default block size, 256 KiB: large enough that the per-block
    /// costs vanish, small enough that the text in flight stays a few MiB.
    pub const DEFAULT_BLOCK_BYTES: usize = 256 << 10;
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            block_bytes: Self::DEFAULT_BLOCK_BYTES,
        }
    }
}

/// Reads the survey directory `dir` (interchange §2): `installation.json`,
/// `attitude.csv`, `navigation.csv`, `beams.csv` and, if present, `svp.csv`
/// and wobble's `origin.json` (the local frame's geodetic anchor).
///
/// Rows of `beams.csv` are grouped into pings by the `ping` column; pings
/// are sorted by number, beams keep their order in the file. An optional
/// `sector` column fills [`Beam::sector`](crate::Beam::sector) (default 0). Every beam must be
/// inside the attitude and the navigation spans (checked here, so that the
/// error names `beams.csv`, the line and the column).
///
/// The CSV files are streamed in blocks parsed in parallel (rayon's current
/// pool); the result and the error do not depend on the number of threads.
/// Of several errors in one file, the one reported is an I/O error, else
/// the first invalid UTF-8, else the first error in file order (a header
/// error before the rows').
pub fn read_survey_dir(dir: &Path) -> Result<Survey, SurveyError> {
    read_survey_dir_with(dir, &ReadOptions::default())
}

/// [`read_survey_dir`] with explicit [`ReadOptions`].
pub fn read_survey_dir_with(dir: &Path, options: &ReadOptions) -> Result<Survey, SurveyError> {
    let installation = read_installation(&dir.join(INSTALLATION_FILE))?;
    let attitude = read_attitude(&dir.join(ATTITUDE_FILE), options)?;
    let navigation = read_navigation(&dir.join(NAVIGATION_FILE), options)?;
    let pings = beams::read_beams(&dir.join(BEAMS_FILE), &attitude, &navigation, options)?;
    let svp_path = dir.join(SVP_FILE);
    let svp = if svp_path.exists() {
        Some(read_svp(&svp_path, options)?)
    } else {
        None
    };
    let survey = Survey::new(installation, attitude, navigation, pings, svp)?;
    let origin_path = dir.join(ORIGIN_FILE);
    Ok(if origin_path.exists() {
        survey.with_origin(read_origin(&origin_path)?)
    } else {
        survey
    })
}

/// The file's text; [`SurveyError::MissingFile`] when it does not exist.
fn read_text(path: &Path, what: &'static str) -> Result<String, SurveyError> {
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => SurveyError::MissingFile {
            path: path.into(),
            what,
        },
        _ => SurveyError::io(path, e),
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.as_bytes().get(..e.utf8_error().valid_up_to()).unwrap_or_default();
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        table::not_utf8(path, line)
    })
}

fn bad_document(path: &Path, message: impl Into<String>) -> SurveyError {
    SurveyError::BadDocument {
        path: path.into(),
        message: message.into(),
    }
}
