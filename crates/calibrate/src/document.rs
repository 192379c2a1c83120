//! The `calibration.json` documents (interchange §5 with wobble's extra
//! fields): of one line, of a site, of a split-half checked line, and of
//! several lines calibrated jointly with each line's own calibration.

use crate::calibrate::{Calibration, JointCalibration, PerLine};
use crate::params::Parameter;
use crate::site::SiteCalibration;
use crate::split_half::{SplitHalf, SupportedCalibration};
use wobble_survey::{CalibrationDocument, ParameterUncertainties, ParameterValues};

impl Calibration {
    /// The parameters as written in files: the five always, a §3b site
    /// error when it was solved or is not zero (interchange §5: a missing
    /// one is zero, not solved).
    pub fn parameter_values(&self) -> ParameterValues {
        let site = |p: Parameter| {
            let value = self.parameters.to_all_array()[p.index()];
            (self.solved.contains(p) || value != 0.0).then(|| p.to_file(value))
        };
        ParameterValues {
            boresight_roll_deg: site(Parameter::BoresightRoll),
            boresight_pitch_deg: site(Parameter::BoresightPitch),
            boresight_heading_deg: site(Parameter::BoresightHeading),
            surface_sound_speed_error_m_per_s: site(Parameter::SurfaceSoundSpeed),
            ..ParameterValues::from(self.parameters)
        }
    }

    /// The `calibration.json` document (interchange §5) with wobble's extra
    /// fields (solved set, correlation, warnings, method, motion).
    pub fn to_document(&self) -> CalibrationDocument {
        let s = |p: Parameter| self.sigma[p.index()].map(|v| p.to_file(v));
        let mut extra = serde_json::Map::new();
        extra.insert(
            "solved".into(),
            self.solved
                .members()
                .iter()
                .map(|p| p.file_key())
                .collect::<Vec<_>>()
                .into(),
        );
        if let Some(c) = &self.correlation {
            extra.insert("correlation".into(), serde_json::to_value(c).unwrap_or_default());
        }
        extra.insert(
            "warnings".into(),
            self.warnings
                .iter()
                .map(|w| w.message.clone())
                .collect::<Vec<_>>()
                .into(),
        );
        extra.insert(
            "warning_codes".into(),
            self.warnings.iter().map(|w| w.code.as_str()).collect::<Vec<_>>().into(),
        );
        extra.insert("method".into(), serde_json::to_value(self.method).unwrap_or_default());
        extra.insert("motion".into(), serde_json::to_value(self.motion).unwrap_or_default());
        if let Some(relief) = &self.relief {
            extra.insert("relief".into(), serde_json::to_value(relief).unwrap_or_default());
        }
        CalibrationDocument {
            format: "wobble-calibration/1".into(),
            parameters: self.parameter_values(),
            uncertainty_1sigma: ParameterUncertainties {
                latency_s: s(Parameter::Latency),
                roll_scale: s(Parameter::RollScale),
                yaw_misalignment_deg: s(Parameter::YawMisalignment),
                lever_arm_error_x_m: s(Parameter::LeverArmX),
                lever_arm_error_y_m: s(Parameter::LeverArmY),
                boresight_roll_deg: s(Parameter::BoresightRoll),
                boresight_pitch_deg: s(Parameter::BoresightPitch),
                boresight_heading_deg: s(Parameter::BoresightHeading),
                surface_sound_speed_error_m_per_s: s(Parameter::SurfaceSoundSpeed),
            },
            rms_before_m: Some(self.rms_before_m),
            rms_after_m: Some(self.rms_after_m),
            soundings_used: Some(self.soundings_used),
            evaluations: Some(self.evaluations),
            extra,
        }
    }
}

impl SiteCalibration {
    /// The `calibration.json` document: the site estimate, with
    /// `seabed_surface` (the surface used: kind, cell size, smoothing
    /// length, the ladder, the relief found, the line offsets and overlaps)
    /// and `planes_estimate` (what a plane per line gives on the same
    /// lines).
    pub fn to_document(&self) -> CalibrationDocument {
        let mut doc = self.calibration.to_document();
        let mut surface = serde_json::to_value(&self.surface).unwrap_or_default();
        if let Some(map) = surface.as_object_mut() {
            map.insert("kind".into(), "shared_grid".into());
        }
        doc.extra.insert("seabed_surface".into(), surface);
        doc.extra.insert("observability".into(), self.observability.to_json());
        let planes = self.planes.to_document();
        doc.extra.insert(
            "planes_estimate".into(),
            serde_json::json!({
                "parameters": planes.parameters,
                "uncertainty_1sigma": planes.uncertainty_1sigma,
            }),
        );
        doc
    }
}

impl SupportedCalibration {
    /// `calibration.json`: the final calibration's document with every check
    /// (`split_half.checks`), the parameters not estimated
    /// (`split_half.not_estimated`) and [`Self::warnings`] joined to its
    /// warnings.
    pub fn to_document(&self) -> CalibrationDocument {
        let mut doc = self.calibration.to_document();
        let checks: Vec<serde_json::Value> = self.checks.iter().map(SplitHalf::to_json).collect();
        let dropped: Vec<&str> = self.dropped.iter().map(|p| p.file_key()).collect();
        doc.extra.insert(
            "split_half".into(),
            serde_json::json!({"checks": checks, "not_estimated": dropped}),
        );
        let extra = self.warnings();
        if let Some(serde_json::Value::Array(list)) = doc.extra.get_mut("warnings") {
            list.extend(extra.iter().map(|w| serde_json::Value::from(w.message.clone())));
        }
        if let Some(serde_json::Value::Array(list)) = doc.extra.get_mut("warning_codes") {
            list.extend(extra.iter().map(|w| serde_json::Value::from(w.code.as_str())));
        }
        doc
    }
}

impl JointCalibration {
    /// The `calibration.json` document of the joint estimate, with each
    /// line's own calibration and the inconsistent lines recorded by
    /// [`add_per_line`] (`names` names the lines, in order).
    pub fn to_document(&self, names: &[String]) -> CalibrationDocument {
        let mut doc = self.joint.to_document();
        add_per_line(&mut doc, names, &self.per_line, &self.inconsistent);
        doc
    }
}

/// Records in `doc` the lines' `names` (`lines`), each line's own
/// calibration document or the error that refused it (`per_line`), and
/// the lines whose own estimate differs from the joint one (`inconsistent`:
/// line name, parameter, difference in combined σ), as
/// [`crate::per_line_checks`] gives them.
pub fn add_per_line(
    doc: &mut CalibrationDocument,
    names: &[String],
    per_line: &PerLine,
    inconsistent: &[(usize, Parameter, f64)],
) {
    let lines_json: Vec<serde_json::Value> = names
        .iter()
        .zip(per_line)
        .map(|(name, r)| match r {
            Ok(c) => serde_json::json!({"line": name.clone(), "calibration": c.to_document()}),
            Err(e) => serde_json::json!({"line": name.clone(), "error": e.to_string()}),
        })
        .collect();
    let inconsistent: Vec<serde_json::Value> = inconsistent
        .iter()
        .map(|(line, p, z)| serde_json::json!({"line": &names[*line], "parameter": p.file_key(), "sigma": z}))
        .collect();
    doc.extra.insert("lines".into(), names.to_vec().into());
    doc.extra.insert("per_line".into(), lines_json.into());
    doc.extra.insert("inconsistent".into(), inconsistent.into());
}
