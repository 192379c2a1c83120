//! Reading any supported input into a survey.

use anyhow::{Context, Result, bail};
use std::path::Path;
use wobble_survey::{Survey, SurveyReader, binary, interchange::InterchangeReader};

/// Reads an interchange directory or a binary (`.wbs`) survey.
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
    bail!(
        "{}: unrecognised input (expected an interchange directory or a .wbs survey)",
        path.display()
    )
}
