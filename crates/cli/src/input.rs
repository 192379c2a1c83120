//! Reading any supported input into a survey (see `wobble_formats::read_any`).

use anyhow::Result;
use std::path::Path;
use wobble_survey::Survey;

/// Reads an interchange directory, a binary (`.wbs`) survey, or a Kongsberg
/// `.all` / `.kmall` or GSF file; the conversion's warnings go to stderr.
pub fn read_survey(path: &Path) -> Result<Survey> {
    let (survey, warnings) = wobble_formats::read_any(path)?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    Ok(survey)
}
