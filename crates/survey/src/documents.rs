//! `truth.json` and `calibration.json` (interchange §2 and §5).

use crate::SurveyError;
use serde::{Deserialize, Serialize};
use std::path::Path;
use wobble_motion::ErrorParameters;

/// The parameters as written in files (angles in degrees): the five of
/// interchange §3, always present, and the §3b site errors, present when
/// solved (or injected); a missing one reads as zero, not solved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParameterValues {
    /// Latency, s.
    pub latency_s: f64,
    /// Roll scale.
    pub roll_scale: f64,
    /// Yaw misalignment, degrees.
    pub yaw_misalignment_deg: f64,
    /// Lever-arm error x, m.
    pub lever_arm_error_x_m: f64,
    /// Lever-arm error y, m.
    pub lever_arm_error_y_m: f64,
    /// Boresight roll, degrees (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight_roll_deg: Option<f64>,
    /// Boresight pitch, degrees (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight_pitch_deg: Option<f64>,
    /// Boresight heading, degrees (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight_heading_deg: Option<f64>,
    /// Surface sound speed error, m/s (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_sound_speed_error_m_per_s: Option<f64>,
}

/// `Some` for a non-zero value: a site error that is exactly zero is not
/// written (a reader treats a missing one as zero).
fn non_zero(v: f64) -> Option<f64> {
    (v != 0.0).then_some(v)
}

impl From<ErrorParameters> for ParameterValues {
    /// The five always; a §3b site error only where it is non-zero.
    fn from(p: ErrorParameters) -> Self {
        Self {
            latency_s: p.latency_s,
            roll_scale: p.roll_scale,
            yaw_misalignment_deg: p.yaw_misalignment_rad.to_degrees(),
            lever_arm_error_x_m: p.lever_arm_error_x_m,
            lever_arm_error_y_m: p.lever_arm_error_y_m,
            boresight_roll_deg: non_zero(p.boresight_roll_rad.to_degrees()),
            boresight_pitch_deg: non_zero(p.boresight_pitch_rad.to_degrees()),
            boresight_heading_deg: non_zero(p.boresight_heading_rad.to_degrees()),
            surface_sound_speed_error_m_per_s: non_zero(p.surface_sound_speed_error_m_per_s),
        }
    }
}

impl From<ParameterValues> for ErrorParameters {
    fn from(p: ParameterValues) -> Self {
        let deg = |v: Option<f64>| v.unwrap_or(0.0).to_radians();
        Self {
            latency_s: p.latency_s,
            roll_scale: p.roll_scale,
            yaw_misalignment_rad: p.yaw_misalignment_deg.to_radians(),
            lever_arm_error_x_m: p.lever_arm_error_x_m,
            lever_arm_error_y_m: p.lever_arm_error_y_m,
            boresight_roll_rad: deg(p.boresight_roll_deg),
            boresight_pitch_rad: deg(p.boresight_pitch_deg),
            boresight_heading_rad: deg(p.boresight_heading_deg),
            surface_sound_speed_error_m_per_s: p.surface_sound_speed_error_m_per_s.unwrap_or(0.0),
        }
    }
}

/// 1σ uncertainties, same keys as [`ParameterValues`]; `None` (JSON null)
/// where a method gives none or the parameter was not solved.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ParameterUncertainties {
    /// Latency, s.
    pub latency_s: Option<f64>,
    /// Roll scale.
    pub roll_scale: Option<f64>,
    /// Yaw misalignment, degrees.
    pub yaw_misalignment_deg: Option<f64>,
    /// Lever-arm error x, m.
    pub lever_arm_error_x_m: Option<f64>,
    /// Lever-arm error y, m.
    pub lever_arm_error_y_m: Option<f64>,
    /// Boresight roll, degrees (§3b; absent unless solved).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight_roll_deg: Option<f64>,
    /// Boresight pitch, degrees (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight_pitch_deg: Option<f64>,
    /// Boresight heading, degrees (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boresight_heading_deg: Option<f64>,
    /// Surface sound speed error, m/s (§3b).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface_sound_speed_error_m_per_s: Option<f64>,
}

/// `truth.json`: the errors a simulation injected and its seabed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthDocument {
    /// Always `wobble-truth/1`.
    pub format: String,
    /// The injected parameters.
    pub parameters: ParameterValues,
    /// The true seabed model (shape defined by the simulator).
    pub seabed: serde_json::Value,
    /// Anything else the simulator records (seed, motion, sonar).
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// `calibration.json` (interchange §5), plus optional fields wobble adds.
///
/// Only `format` and `parameters` are required: a calibration from a
/// manual patch test or from another tool holds no uncertainties, RMS or
/// counts, and `uncertainty_1sigma` may be `null` (interchange §5: "null
/// where a method gives none"). What is absent reads as `None` and is not
/// written back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationDocument {
    /// Always `wobble-calibration/1`.
    pub format: String,
    /// The estimated parameters.
    pub parameters: ParameterValues,
    /// Their 1σ uncertainties (least-squares covariance s²(JᵀJ)⁻¹); all
    /// `None` when the document gives none or `null`.
    #[serde(default, deserialize_with = "null_as_default")]
    pub uncertainty_1sigma: ParameterUncertainties,
    /// RMS of the residuals about the fitted surface before correction, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_before_m: Option<f64>,
    /// RMS after correction, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rms_after_m: Option<f64>,
    /// Soundings used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soundings_used: Option<usize>,
    /// Fitness evaluations spent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<usize>,
    /// Anything else (solved set, correlation matrix, warnings, method).
    #[serde(flatten)]
    pub extra: serde_json::Map<String, serde_json::Value>,
}

/// The format tag of `truth.json`.
pub const TRUTH_FORMAT: &str = "wobble-truth/1";
/// The format tag of `calibration.json`.
pub const CALIBRATION_FORMAT: &str = "wobble-calibration/1";

impl TruthDocument {
    /// A truth document for injected parameters and a seabed.
    pub fn new(parameters: ErrorParameters, seabed: serde_json::Value) -> Self {
        Self {
            format: TRUTH_FORMAT.into(),
            parameters: parameters.into(),
            seabed,
            extra: serde_json::Map::new(),
        }
    }
    /// Reads and checks the format tag.
    pub fn read(path: &Path) -> Result<Self, SurveyError> {
        read_json(path, TRUTH_FORMAT)
    }
}

impl CalibrationDocument {
    /// Reads and checks the format tag.
    pub fn read(path: &Path) -> Result<Self, SurveyError> {
        read_json(path, CALIBRATION_FORMAT)
    }
    /// Writes atomically (temporary file, then rename).
    pub fn write(&self, path: &Path) -> Result<(), SurveyError> {
        let text = serde_json::to_string_pretty(self).map_err(|e| SurveyError::BadDocument {
            path: path.into(),
            message: e.to_string(),
        })?;
        crate::atomic::write_atomically(path, text.as_bytes())
    }
}

/// A JSON `null` as the type's default (serde's `default` covers only a
/// missing key).
fn null_as_default<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Default + Deserialize<'de>,
{
    Ok(Option::<T>::deserialize(deserializer)?.unwrap_or_default())
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path, format: &str) -> Result<T, SurveyError> {
    let text = std::fs::read_to_string(path).map_err(|e| SurveyError::io(path, e))?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| SurveyError::BadDocument {
        path: path.into(),
        message: format!("line {}: {e}", e.line()),
    })?;
    match value.get("format").and_then(|f| f.as_str()) {
        Some(f) if f == format => {}
        Some(other) => {
            return Err(SurveyError::BadDocument {
                path: path.into(),
                message: format!("unknown format `{other}` (expected `{format}`)"),
            });
        }
        None => {
            return Err(SurveyError::BadDocument {
                path: path.into(),
                message: format!("missing field `format` (expected `{format}`)"),
            });
        }
    }
    serde_json::from_value(value).map_err(|e| SurveyError::BadDocument {
        path: path.into(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMETERS: &str = r#""parameters": {"latency_s": 0.012, "roll_scale": 1.01, "yaw_misalignment_deg": 0.5,
        "lever_arm_error_x_m": 0.1, "lever_arm_error_y_m": -0.2}"#;

    fn read(text: &str) -> Result<CalibrationDocument, SurveyError> {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("calibration.json");
        std::fs::write(&path, text).expect("write");
        CalibrationDocument::read(&path)
    }

    #[test]
    fn a_hand_written_calibration_needs_only_format_and_parameters() {
        let doc = read(&format!(r#"{{"format": "wobble-calibration/1", {PARAMETERS}}}"#)).expect("minimal");
        assert_eq!(doc.parameters.latency_s, 0.012);
        assert_eq!(doc.uncertainty_1sigma, ParameterUncertainties::default());
        assert_eq!(
            (doc.rms_before_m, doc.soundings_used, doc.evaluations),
            (None, None, None)
        );
        let doc = read(&format!(
            r#"{{"format": "wobble-calibration/1", {PARAMETERS}, "uncertainty_1sigma": null}}"#
        ))
        .expect("null uncertainty");
        assert_eq!(doc.uncertainty_1sigma, ParameterUncertainties::default());
        let doc = read(&format!(
            r#"{{"format": "wobble-calibration/1", {PARAMETERS}, "uncertainty_1sigma": {{"latency_s": 0.001}}}}"#
        ))
        .expect("one uncertainty");
        assert_eq!(doc.uncertainty_1sigma.latency_s, Some(0.001));
        assert_eq!(doc.uncertainty_1sigma.roll_scale, None);
        // Absent fields are not written back as nulls.
        let text = serde_json::to_string(&doc).expect("json");
        assert!(
            !text.contains("rms_before_m") && !text.contains("evaluations"),
            "{text}"
        );
    }

    #[test]
    fn parameters_and_format_stay_required() {
        let e = read(r#"{"format": "wobble-calibration/1"}"#).expect_err("no parameters");
        assert!(e.to_string().contains("parameters"), "{e}");
        let e = read(&format!(r#"{{{PARAMETERS}}}"#)).expect_err("no format");
        assert!(e.to_string().contains("format"), "{e}");
        let e = read(&format!(
            r#"{{"format": "wobble-calibration/1", {PARAMETERS}, "rms_before_m": "big"}}"#
        ))
        .expect_err("a present field must be valid");
        assert!(e.to_string().contains("invalid type"), "{e}");
    }

    #[test]
    fn a_full_calibration_round_trips_unchanged() {
        let text = format!(
            r#"{{"format": "wobble-calibration/1", {PARAMETERS},
            "uncertainty_1sigma": {{"latency_s": 0.0002, "roll_scale": null, "yaw_misalignment_deg": 0.01,
                                   "lever_arm_error_x_m": 0.003, "lever_arm_error_y_m": 0.004}},
            "rms_before_m": 0.12, "rms_after_m": 0.03, "soundings_used": 1000, "evaluations": 500,
            "warnings": ["w"]}}"#
        );
        let doc = read(&text).expect("full");
        let again: serde_json::Value = serde_json::to_value(&doc).expect("json");
        let original: serde_json::Value = serde_json::from_str(&text).expect("json");
        assert_eq!(again, original);
    }
}
