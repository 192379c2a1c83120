//! Reading any supported input into a survey: an interchange directory, a
//! binary `.wbs` survey, or a Kongsberg `.all` / `.kmall` or GSF file. The
//! one place the CLI and the Python bindings share.

use crate::{Format, FormatError, detect_format};
use std::path::{Path, PathBuf};
use thiserror::Error;
use wobble_survey::{InstallationPatch, Survey, SurveyError, SurveyReader, binary, interchange::InterchangeReader};

/// Why an input could not be read.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum InputError {
    /// Nothing at the path.
    #[error("{0}: no such file or directory")]
    NotFound(PathBuf),
    /// Something there, but no survey wobble reads.
    #[error("{path}: {reason}")]
    Unrecognised {
        /// The path.
        path: PathBuf,
        /// What was expected.
        reason: &'static str,
    },
    /// An interchange directory or `.wbs` file that failed to read.
    #[error("reading {kind} {}: {cause}", path.display())]
    Survey {
        /// "interchange survey" or "binary survey".
        kind: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause (said in the message).
        cause: SurveyError,
    },
    /// An interchange or binary survey (one RX head) asked for another head.
    #[error("{}: no RX head {head} (an interchange or .wbs survey has one)", path.display())]
    NoSuchHead {
        /// The path.
        path: PathBuf,
        /// The head asked for (1-based).
        head: u8,
    },
    /// A vendor file that failed to read or convert.
    #[error("reading {format} file {}: {cause}", path.display())]
    Vendor {
        /// The detected format.
        format: Format,
        /// The path.
        path: PathBuf,
        /// The cause (said in the message).
        cause: FormatError,
    },
}

/// Whether `path` is a vendor sonar file (by extension or content).
fn vendor_format(path: &Path) -> Option<Format> {
    if !path.is_file() {
        return None;
    }
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let by_ext = matches!(ext.as_deref(), Some("all" | "kmall" | "gsf"));
    match detect_format(path) {
        Ok(f) if by_ext || ext.as_deref() != Some("wbs") => Some(f),
        _ => None,
    }
}

/// Which receive heads of an input to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Heads {
    /// One head, 1-based (interchange and `.wbs` surveys have only head 1).
    One(u8),
    /// Every head: one survey each.
    All,
}

/// One survey read by [`read_any_heads`].
#[derive(Debug, Clone)]
pub struct HeadRead {
    /// The survey.
    pub survey: Survey,
    /// The conversion's warnings, each prefixed with the path.
    pub warnings: Vec<String>,
    /// The RX head (1-based).
    pub rx_head: u8,
    /// The origin (latitude, longitude, degrees) of the survey's local
    /// frame, for a vendor file (`None` for interchange and `.wbs` surveys,
    /// which are in their own local frame).
    pub origin_deg: Option<(f64, f64)>,
}

/// [`read_any`] for the chosen RX heads: `Heads::One(n)` gives head `n` (an
/// error if the input has none), `Heads::All` one survey per head.
pub fn read_any_heads(path: &Path, heads: Heads) -> Result<Vec<HeadRead>, InputError> {
    read_any_heads_with(path, heads, &InstallationPatch::default())
}

/// [`read_any_heads`] with the user's installation (`--installation
/// FILE.json`, [`wobble_survey::interchange::read_installation_patch`]):
/// every field it gives replaces the input's own, and it completes a
/// vendor file that lacks fields (such a file is refused without them).
pub fn read_any_heads_with(
    path: &Path,
    heads: Heads,
    installation: &InstallationPatch,
) -> Result<Vec<HeadRead>, InputError> {
    read_any_heads_in(path, heads, installation, None)
}

/// [`read_any_heads_with`] with the origin (latitude, longitude, degrees) of
/// a vendor file's local frame (`None`: its first fix; see
/// [`crate::survey::ReadOptions::origin_deg`]): vendor files read with the
/// origin of the first share its frame, as the lines of a calibration site
/// must. Interchange and `.wbs` surveys keep their own frame.
pub fn read_any_heads_in(
    path: &Path,
    heads: Heads,
    installation: &InstallationPatch,
    origin_deg: Option<(f64, f64)>,
) -> Result<Vec<HeadRead>, InputError> {
    let Some(format) = vendor_format(path) else {
        // Interchange and binary surveys: one head.
        if let Heads::One(head) = heads {
            if head != 1 && path.exists() {
                return Err(InputError::NoSuchHead {
                    path: path.into(),
                    head,
                });
            }
        }
        let mut survey = read_survey_input(path)?;
        let mut warnings = Vec::new();
        if !installation.is_empty() {
            let given = installation.over(survey.installation());
            survey = survey.with_installation(given).map_err(|cause| InputError::Survey {
                kind: "the given installation for",
                path: path.into(),
                cause,
            })?;
            warnings.push(format!(
                "{}: installation: {} from the given installation file",
                path.display(),
                crate::survey::given_fields(installation)
            ));
        }
        return Ok(vec![HeadRead {
            survey,
            warnings,
            rx_head: 1,
            origin_deg: None,
        }]);
    };
    let vendor_error = |cause| InputError::Vendor {
        format,
        path: path.into(),
        cause,
    };
    let prefixed = |warnings: Vec<String>| warnings.iter().map(|w| format!("{}: {w}", path.display())).collect();
    match heads {
        Heads::One(head) => {
            let options = crate::survey::ReadOptions {
                rx_head: head,
                installation: installation.clone(),
                origin_deg,
                ..crate::survey::ReadOptions::default()
            };
            // (A file without this head is the reader's error: "no RX head n".)
            let read = crate::survey::read_survey_head(path, &options).map_err(vendor_error)?;
            Ok(vec![HeadRead {
                survey: read.survey,
                warnings: prefixed(read.warnings),
                rx_head: head,
                origin_deg: Some(read.origin_deg),
            }])
        }
        Heads::All => Ok(crate::survey::read_surveys(
            path,
            &crate::survey::ReadOptions {
                installation: installation.clone(),
                origin_deg,
                ..crate::survey::ReadOptions::default()
            },
        )
        .map_err(vendor_error)?
        .into_iter()
        .map(|r| HeadRead {
            warnings: prefixed(r.warnings),
            survey: r.survey,
            rx_head: r.rx_head,
            origin_deg: Some(r.origin_deg),
        })
        .collect()),
    }
}

/// Reads an interchange directory, a binary (`.wbs`) survey, or a Kongsberg
/// `.all` / `.kmall` or GSF file (RX head 1 of a dual-head system). Returns
/// the survey and the conversion's warnings, each prefixed with the path.
pub fn read_any(path: &Path) -> Result<(Survey, Vec<String>), InputError> {
    let mut reads = read_any_heads(path, Heads::One(1))?;
    let read = reads.pop().ok_or_else(|| InputError::NoSuchHead {
        path: path.into(),
        head: 1,
    })?;
    Ok((read.survey, read.warnings))
}

/// An input that is not a vendor file: an interchange directory or a
/// `.wbs` survey (or the error saying what it is not).
fn read_survey_input(path: &Path) -> Result<Survey, InputError> {
    if !path.exists() {
        return Err(InputError::NotFound(path.into()));
    }
    let interchange = InterchangeReader;
    if interchange.can_read(path) {
        return interchange.read(path).map_err(|cause| InputError::Survey {
            kind: "interchange survey",
            path: path.into(),
            cause,
        });
    }
    if path.extension().is_some_and(|e| e == "wbs") {
        return binary::read_survey(path).map_err(|cause| InputError::Survey {
            kind: "binary survey",
            path: path.into(),
            cause,
        });
    }
    if path.is_dir() {
        return Err(InputError::Unrecognised {
            path: path.into(),
            reason: "a directory without beams.csv is not an interchange survey",
        });
    }
    Err(InputError::Unrecognised {
        path: path.into(),
        reason: "unrecognised input (expected an interchange directory, a .wbs survey, or a .all, .kmall or .gsf file)",
    })
}
