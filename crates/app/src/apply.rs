//! `wobble apply`'s soundings: every sounding georeferenced with a
//! calibration's errors corrected.

use crate::AppError;
use wobble_calibrate::{CorrectedSounding, apply_calibration};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

/// The corrected soundings and how many could not be corrected.
#[derive(Debug, Clone)]
pub struct Corrected {
    /// The soundings, in survey order.
    pub soundings: Vec<CorrectedSounding>,
    /// Soundings left out.
    pub skipped: usize,
}

impl Corrected {
    /// The warning about the soundings left out (`None` when none were).
    pub fn skipped_warning(&self) -> Option<String> {
        (self.skipped > 0).then(|| skipped_warning(self.skipped))
    }
}

/// The warning about `skipped` soundings left out.
pub fn skipped_warning(skipped: usize) -> String {
    format!("{skipped} soundings could not be corrected (outside the attitude record or no geometric solution)")
}

/// Every sounding of `survey` with `params` corrected; refused when none
/// could be.
pub fn corrected_soundings(survey: &Survey, params: &ErrorParameters) -> Result<Corrected, AppError> {
    let (soundings, skipped) = apply_calibration(survey, params);
    if soundings.is_empty() {
        return Err(AppError::NothingCorrected);
    }
    Ok(Corrected { soundings, skipped })
}
