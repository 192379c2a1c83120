//! Reading any supported input into a survey.

use anyhow::{Context, Result, bail};
use std::path::Path;
use wobble_formats::{Format, detect_format};
use wobble_survey::{Survey, SurveyReader, binary, interchange::InterchangeReader};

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

/// Reads an interchange directory, a binary (`.wbs`) survey, or a Kongsberg
/// `.all` / `.kmall` or GSF file (RX head 1 of a dual-head system; the
/// conversion's warnings go to stderr).
pub fn read_survey(path: &Path) -> Result<Survey> {
    if !path.exists() {
        bail!("{}: no such file or directory", path.display());
    }
    let interchange = InterchangeReader;
    if interchange.can_read(path) {
        return interchange
            .read(path)
            .with_context(|| format!("reading interchange survey {}", path.display()));
    }
    if path.extension().is_some_and(|e| e == "wbs") {
        return binary::read_survey(path).with_context(|| format!("reading binary survey {}", path.display()));
    }
    if path.is_dir() {
        bail!(
            "{}: a directory without beams.csv is not an interchange survey",
            path.display()
        );
    }
    if let Some(format) = vendor_format(path) {
        let (survey, warnings) =
            wobble_formats::read_survey(path).with_context(|| format!("reading {format} file {}", path.display()))?;
        for w in &warnings {
            eprintln!("warning: {}: {w}", path.display());
        }
        return Ok(survey);
    }
    bail!(
        "{}: unrecognised input (expected an interchange directory, a .wbs survey, or a .all, .kmall or .gsf file)",
        path.display()
    )
}
