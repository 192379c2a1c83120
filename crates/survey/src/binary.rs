//! Compact binary surveys (`.wbs`: bincode 2 with serde), kept behind this
//! one module so that a move to another encoding is one change.
//!
//! Three versions, told apart by the 8-byte magic:
//!
//! * `WOBBLE1\n` + the bincode of the [`Survey`] — every survey whose ray
//!   origin is the interchange midpoint ([`RayOrigin::Midpoint`]) and whose
//!   transmit sectors have no phase centres of their own;
//! * `WOBBLE2\n` + the same bytes + the bincode of the [`RayOrigin`] — a
//!   survey with another origin (the vendor readers' bistatic offset start).
//!   Older readers refuse it ("bad magic") instead of tracing its rays from
//!   the wrong origin;
//! * `WOBBLE3\n` + the same bytes + the bincode of the [`RayOrigin`] and
//!   of the [`TxSectorOffsets`] — a survey whose transmit sectors leave
//!   from their own phase centres. Older readers refuse it.
//!
//! A version-1 file therefore reads as a midpoint survey (it has no place
//! for another origin), and versions 1 and 2 as surveys without sector
//! offsets. Each survey is written in the lowest version that holds it, so
//! a survey that needs no later version has the bytes of version 1.

use crate::{Survey, SurveyError, TxSectorOffsets};
use std::path::Path;
use wobble_beam::RayOrigin;

const MAGIC: &[u8; 8] = b"WOBBLE1\n";
const MAGIC_V2: &[u8; 8] = b"WOBBLE2\n";
const MAGIC_V3: &[u8; 8] = b"WOBBLE3\n";

fn config() -> impl bincode::config::Config {
    bincode::config::standard()
        .with_fixed_int_encoding()
        .with_limit::<{ 1 << 31 }>()
}

fn binary_error(e: impl std::fmt::Display) -> SurveyError {
    SurveyError::Binary(e.to_string())
}

/// Encodes a survey to bytes, in the lowest version that holds it.
pub fn encode(survey: &Survey) -> Result<Vec<u8>, SurveyError> {
    let installation = survey.installation();
    let origin = installation.ray_origin;
    let sectors = &installation.tx_sector_offsets;
    let version = if !sectors.tables().is_empty() {
        3
    } else if origin != RayOrigin::Midpoint {
        2
    } else {
        1
    };
    let mut out = [MAGIC, MAGIC_V2, MAGIC_V3][version - 1].to_vec();
    out.extend_from_slice(&bincode::serde::encode_to_vec(survey, config()).map_err(binary_error)?);
    if version >= 2 {
        out.extend_from_slice(&bincode::serde::encode_to_vec(origin, config()).map_err(binary_error)?);
    }
    if version >= 3 {
        out.extend_from_slice(&bincode::serde::encode_to_vec(sectors, config()).map_err(binary_error)?);
    }
    Ok(out)
}

/// Decodes bytes made by [`encode`] (any version). The survey is not
/// re-validated here; [`read_survey`] does that.
pub fn decode(bytes: &[u8]) -> Result<Survey, SurveyError> {
    let (body, version) = if let Some(body) = bytes.strip_prefix(MAGIC.as_slice()) {
        (body, 1)
    } else if let Some(body) = bytes.strip_prefix(MAGIC_V2.as_slice()) {
        (body, 2)
    } else if let Some(body) = bytes.strip_prefix(MAGIC_V3.as_slice()) {
        (body, 3)
    } else {
        return Err(SurveyError::Binary("not a wobble binary file (bad magic)".into()));
    };
    let (mut survey, used): (Survey, usize) =
        bincode::serde::decode_from_slice(body, config()).map_err(binary_error)?;
    let mut rest = &body[used..];
    if version >= 2 {
        let (origin, used): (RayOrigin, usize) =
            bincode::serde::decode_from_slice(rest, config()).map_err(binary_error)?;
        rest = &rest[used..];
        survey = survey.with_ray_origin(origin);
    }
    if version >= 3 {
        let (sectors, used): (TxSectorOffsets, usize) =
            bincode::serde::decode_from_slice(rest, config()).map_err(binary_error)?;
        rest = &rest[used..];
        survey = survey.with_tx_sector_offsets(sectors);
    }
    if !rest.is_empty() {
        return Err(SurveyError::Binary(format!("{} trailing bytes", rest.len())));
    }
    Ok(survey)
}

/// Writes a survey atomically.
pub fn write_survey(path: &Path, survey: &Survey) -> Result<(), SurveyError> {
    crate::interchange::write_atomically(path, &encode(survey)?)
}

/// Reads a survey written by [`write_survey`], re-validating it.
pub fn read_survey(path: &Path) -> Result<Survey, SurveyError> {
    let bytes = std::fs::read(path).map_err(|e| SurveyError::io(path, e))?;
    let survey = decode(&bytes).map_err(|e| match e {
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
