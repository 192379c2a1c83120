//! `--selection-report`: what the flat-area selection keeps of a line, cell
//! by cell (centre, soundings, curvature, roughness, kept), written as JSON
//! for inspection.

use crate::AppError;
use std::path::Path;
use wobble_fitness::{FlatAreaReport, SelectionConfig};
use wobble_survey::{Survey, SurveyError, interchange};

/// Runs `selection` on `survey` and writes the flat-area selection's report
/// to `path` (pretty JSON, written atomically). Returns the report, or
/// `None` (and writes nothing) when the selection has no flat-area step.
pub fn write_selection_report(
    survey: &Survey,
    selection: &SelectionConfig,
    path: &Path,
) -> Result<Option<FlatAreaReport>, AppError> {
    let (_, report) = wobble_fitness::select_soundings(survey, selection);
    let Some(report) = report else {
        return Ok(None);
    };
    let written = |source| AppError::Write {
        path: path.into(),
        source,
    };
    let text = serde_json::to_string_pretty(&report).map_err(|e| {
        written(SurveyError::BadDocument {
            path: path.into(),
            message: e.to_string(),
        })
    })?;
    interchange::write_atomically(path, text.as_bytes()).map_err(written)?;
    Ok(Some(report))
}
