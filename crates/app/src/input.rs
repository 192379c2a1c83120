//! Reading any input (`wobble_formats::read_any_heads_in`) with the user's
//! installation over the input's own, and naming the lines read as the
//! outputs name them. The conversion's warnings are handed back, for the
//! face to show (the CLI on stderr, Python as `UserWarning`s).

use crate::AppError;
use std::path::{Path, PathBuf};
use wobble_formats::Heads;
use wobble_survey::{InstallationPatch, Survey};

/// One receive head of an input, read.
#[derive(Debug, Clone)]
pub struct ReadLine {
    /// The line's name: the path, with the head when the input was read by
    /// head (`PATH (head 2)`).
    pub name: String,
    /// The survey.
    pub survey: Survey,
    /// The conversion's warnings (vendor files).
    pub warnings: Vec<String>,
}

/// The installation fields of an `installation.json` (every key but
/// `format` optional) that override or complete an input's installation.
pub fn read_installation(path: &Path) -> Result<InstallationPatch, AppError> {
    wobble_survey::interchange::read_installation_patch(path).map_err(|source| AppError::Installation {
        path: path.into(),
        source,
    })
}

/// Reads RX head `head` (1-based) of an interchange directory, a binary
/// (`.wbs`) survey or a vendor file: the survey and the conversion's
/// warnings.
pub fn read_line(path: &Path, head: u8, installation: &InstallationPatch) -> Result<(Survey, Vec<String>), AppError> {
    let read = read_heads_in(path, Heads::One(head), installation, &mut None)?
        .pop()
        .ok_or(AppError::NothingRead)?;
    Ok((read.survey, read.warnings))
}

/// Reads the chosen RX heads of an input in a shared local frame: a vendor
/// file is read with the origin in `origin_deg` (latitude, longitude) when
/// it holds one, and sets it from its own first fix when it does not, so
/// every vendor file of one run lands in the frame of the first (the lines
/// of a site must overlap in one frame).
pub fn read_heads_in(
    path: &Path,
    heads: Heads,
    installation: &InstallationPatch,
    origin_deg: &mut Option<(f64, f64)>,
) -> Result<Vec<ReadLine>, AppError> {
    let reads = wobble_formats::read_any_heads_in(path, heads, installation, *origin_deg)?;
    if origin_deg.is_none() {
        *origin_deg = reads.iter().find_map(|r| r.origin_deg);
    }
    let several = reads.len() > 1 || heads != Heads::One(1);
    Ok(reads
        .into_iter()
        .map(|r| ReadLine {
            name: if several {
                format!("{} (head {})", path.display(), r.rx_head)
            } else {
                path.display().to_string()
            },
            survey: r.survey,
            warnings: r.warnings,
        })
        .collect())
}

/// Reads the chosen RX heads of every input, in order, in one local frame
/// (see [`read_heads_in`]): the lines of `wobble calibrate L1 L2 …`. A
/// refusal names the input that could not be read.
pub fn read_inputs(
    paths: &[PathBuf],
    heads: Heads,
    installation: &InstallationPatch,
) -> Result<Vec<ReadLine>, AppError> {
    let mut origin_deg = None;
    let mut lines = Vec::new();
    for path in paths {
        lines.extend(read_heads_in(path, heads, installation, &mut origin_deg)?);
    }
    Ok(lines)
}
