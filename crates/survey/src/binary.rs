//! Compact binary surveys (bincode 2 with serde), kept behind this one
//! module so that a move to another encoding is one change.

use crate::{Survey, SurveyError};
use std::path::Path;

const MAGIC: &[u8; 8] = b"WOBBLE1\n";

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_fixed_int_encoding()
        .with_limit::<{ 1 << 31 }>()
}

/// Encodes a survey to bytes.
pub fn encode<T: serde::Serialize>(value: &T) -> Result<Vec<u8>, SurveyError> {
    let mut out = MAGIC.to_vec();
    let body = bincode::serde::encode_to_vec(value, config()).map_err(|e| SurveyError::Binary(e.to_string()))?;
    out.extend_from_slice(&body);
    Ok(out)
}

/// Decodes bytes made by [`encode`].
pub fn decode<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, SurveyError> {
    let body = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or_else(|| SurveyError::Binary("not a wobble binary file (bad magic)".into()))?;
    let (value, used) =
        bincode::serde::decode_from_slice(body, config()).map_err(|e| SurveyError::Binary(e.to_string()))?;
    if used != body.len() {
        return Err(SurveyError::Binary(format!("{} trailing bytes", body.len() - used)));
    }
    Ok(value)
}

/// Writes a survey (and anything serialisable beside it) atomically.
pub fn write_survey(path: &Path, survey: &Survey) -> Result<(), SurveyError> {
    crate::interchange::write_atomically(path, &encode(survey)?)
}

/// Reads a survey written by [`write_survey`], re-validating it.
pub fn read_survey(path: &Path) -> Result<Survey, SurveyError> {
    let bytes = std::fs::read(path).map_err(|e| SurveyError::io(path, e))?;
    let survey: Survey = decode(&bytes).map_err(|e| match e {
        SurveyError::Binary(m) => SurveyError::Binary(format!("{}: {m}", path.display())),
        other => other,
    })?;
    let (i, a, n, p, s) = survey.into_parts();
    // Re-validate: the attitude series was validated when written, but the
    // bytes could have been changed.
    let a =
        wobble_motion::AttitudeSeries::new(a.samples().collect()).map_err(|e| SurveyError::Invalid(e.to_string()))?;
    Survey::new(i, a, n, p, s)
}
