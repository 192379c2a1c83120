//! `origin.json`, wobble's geodetic anchor of the local frame: read and
//! written.

use super::{ORIGIN_FORMAT, bad_document, read_text};
use crate::SurveyError;
use std::path::Path;

/// `origin.json`: where the local frame's origin is (WGS 84), and the map
/// from the frame to latitude and longitude ([`crate::LocalFrame`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct OriginFile<'a> {
    format: &'a str,
    latitude_deg: f64,
    longitude_deg: f64,
    /// Always [`ORIGIN_MAP`].
    map: &'a str,
}

/// The one map from the local frame to WGS 84 that `origin.json` names.
const ORIGIN_MAP: &str = "equirectangular about the origin, WGS 84 radii of curvature there";

pub(super) fn read_origin(path: &Path) -> Result<crate::LocalFrame, SurveyError> {
    let text = read_text(path, "the origin")?;
    let file: OriginFile<'_> = serde_json::from_str(&text).map_err(|e| bad_document(path, e.to_string()))?;
    if file.format != ORIGIN_FORMAT {
        return Err(bad_document(
            path,
            format!("format is `{}`, expected `{ORIGIN_FORMAT}`", file.format),
        ));
    }
    if file.map != ORIGIN_MAP {
        return Err(bad_document(
            path,
            format!("map is `{}`, expected `{ORIGIN_MAP}`", file.map),
        ));
    }
    if !(file.latitude_deg.is_finite() && file.latitude_deg.abs() < 90.0) {
        return Err(bad_document(path, "latitude_deg must be a finite number within ±90°"));
    }
    if !(file.longitude_deg.is_finite() && file.longitude_deg.abs() <= 360.0) {
        return Err(bad_document(path, "longitude_deg must be a finite number of degrees"));
    }
    Ok(crate::LocalFrame::new(file.latitude_deg, file.longitude_deg))
}

pub(super) fn origin_json(path: &Path, origin: &crate::LocalFrame) -> Result<String, SurveyError> {
    let (latitude_deg, longitude_deg) = origin.origin_deg();
    let file = OriginFile {
        format: ORIGIN_FORMAT,
        latitude_deg,
        longitude_deg,
        map: ORIGIN_MAP,
    };
    let mut text = serde_json::to_string_pretty(&file).map_err(|e| bad_document(path, e.to_string()))?;
    text.push('\n');
    Ok(text)
}
