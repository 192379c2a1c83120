//! `wobble calibrate LINE`: one line calibrated, with or without the
//! split-half check, and its calibration.json document.

use crate::{AppError, CalibrateOptions};
use std::borrow::Cow;
use wobble_calibrate::{Calibration, ProgressEvent, SupportedCalibration};
use wobble_survey::{CalibrationDocument, Survey};

/// A line's calibration.
#[derive(Debug, Clone)]
pub struct LineCalibration {
    /// The calibration (with the split-half check: of the parameters both
    /// halves support).
    pub calibration: Calibration,
    /// The split-half check's result, when it was asked for.
    pub supported: Option<SupportedCalibration>,
}

impl LineCalibration {
    /// The calibration.json document (with `split_half` when checked).
    pub fn to_document(&self) -> CalibrationDocument {
        match &self.supported {
            Some(s) => s.to_document(),
            None => self.calibration.to_document(),
        }
    }
}

/// Calibrates one line; `label` names it in the refusal. The site errors
/// (boresight, surface sound speed) are refused: one line cannot determine
/// them. An owned survey is
/// dropped once it is prepared (see [`wobble_calibrate::calibrate_owned`]);
/// the split-half check calibrates the halves alone and reports no
/// progress.
pub fn calibrate_line(
    survey: Cow<'_, Survey>,
    label: &str,
    options: &CalibrateOptions,
    progress: &mut dyn FnMut(ProgressEvent),
) -> Result<LineCalibration, AppError> {
    let config = options.config()?;
    if config.solve.has_site() {
        return Err(AppError::SiteErrorsNeedASite);
    }
    if options.split_half {
        let supported =
            wobble_calibrate::calibrate_supported(&survey, &config).map_err(|source| AppError::SplitHalf {
                label: label.into(),
                source,
            })?;
        return Ok(LineCalibration {
            calibration: supported.calibration.clone(),
            supported: Some(supported),
        });
    }
    let calibration = match survey {
        Cow::Owned(survey) => wobble_calibrate::calibrate_owned(survey, &config, progress),
        Cow::Borrowed(survey) => wobble_calibrate::calibrate(survey, &config, progress),
    }
    .map_err(|source| AppError::Calibrate {
        label: label.into(),
        source,
    })?;
    Ok(LineCalibration {
        calibration,
        supported: None,
    })
}
