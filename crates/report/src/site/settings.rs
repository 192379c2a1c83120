//! How the shared seabed surface is rebuilt: the settings a site
//! calibration records in `calibration.json`, read back.

use crate::ReportError;
use wobble_fitness::SelectionConfig;
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, ParameterValues};

/// How the shared seabed surface is rebuilt.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteSurfaceSettings {
    /// Cell size, m (`None`: chosen from the sounding density, as
    /// `wobble calibrate` does).
    pub cell_m: Option<f64>,
    /// Smoothing length, m (`None`: four cells).
    pub smoothing_m: Option<f64>,
    /// The parameters the grid's extent is laid out at first: the
    /// calibration lays it out at a plane per line's estimate
    /// (`planes_estimate`); `None`: at the parameters being fitted.
    pub layout_parameters: Option<ErrorParameters>,
    /// Whether the cell size and smoothing length come from the
    /// calibration's `seabed_surface`.
    pub from_calibration: bool,
    /// The grid's pad, the line offsets, the latency margin and the
    /// sounding selection the calibration used (`seabed_surface.pad_m`,
    /// `line_offsets`, `latency_margin_s`, `selection`), where it records
    /// them (`None`: `wobble calibrate`'s defaults).
    pub recorded: RecordedSettings,
}

/// What a site calibration records of how its surface was set up, beyond
/// the cell size and smoothing length (each `None` where not recorded).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordedSettings {
    /// Pad around the data, m.
    pub pad_m: Option<f64>,
    /// Whether line offsets were fitted.
    pub line_offsets: Option<bool>,
    /// Latency margin of the prepared soundings, s.
    pub latency_margin_s: Option<f64>,
    /// The sounding selection.
    pub selection: Option<SelectionConfig>,
}

impl SiteSurfaceSettings {
    /// The settings a `calibration.json` records: `seabed_surface.cell_m`
    /// and `smoothing_m` (which must be positive numbers when the section
    /// is there; its `kind`, when given, must be `shared_grid`) and
    /// `planes_estimate.parameters`. A document without `seabed_surface`
    /// (a joint calibration with a plane per line) gives the defaults.
    pub fn from_calibration(doc: &CalibrationDocument) -> Result<Self, ReportError> {
        let layout_parameters = doc
            .extra
            .get("planes_estimate")
            .and_then(|p| p.get("parameters"))
            .and_then(|v| serde_json::from_value::<ParameterValues>(v.clone()).ok())
            .map(ErrorParameters::from)
            .filter(|p| p.to_array().iter().all(|v| v.is_finite()));
        let Some(surface) = doc.extra.get("seabed_surface") else {
            return Ok(Self {
                cell_m: None,
                smoothing_m: None,
                layout_parameters,
                from_calibration: false,
                recorded: RecordedSettings::default(),
            });
        };
        let bad = |m: String| ReportError::Input(format!("calibration seabed_surface: {m}"));
        let fields = surface.as_object().ok_or_else(|| bad("is not an object".into()))?;
        if let Some(kind) = fields.get("kind") {
            if kind.as_str() != Some("shared_grid") {
                return Err(bad(format!("kind {kind} is not \"shared_grid\", the only one known")));
            }
        }
        let positive = |key: &str| -> Result<f64, ReportError> {
            match fields.get(key) {
                None => Err(bad(format!("{key} is missing"))),
                Some(v) => match v.as_f64() {
                    Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                    _ => Err(bad(format!("{key} = {v} is not a positive number of metres"))),
                },
            }
        };
        let optional_positive = |key: &str| -> Result<Option<f64>, ReportError> {
            if fields.get(key).is_none() {
                return Ok(None);
            }
            positive(key).map(Some)
        };
        let line_offsets = match fields.get("line_offsets") {
            None => None,
            Some(v) => Some(
                v.as_bool()
                    .ok_or_else(|| bad(format!("line_offsets = {v} is not true or false")))?,
            ),
        };
        let selection = match fields.get("selection") {
            None => None,
            Some(v) => {
                Some(serde_json::from_value::<SelectionConfig>(v.clone()).map_err(|e| bad(format!("selection: {e}")))?)
            }
        };
        Ok(Self {
            cell_m: Some(positive("cell_m")?),
            smoothing_m: Some(positive("smoothing_m")?),
            layout_parameters,
            from_calibration: true,
            recorded: RecordedSettings {
                pad_m: optional_positive("pad_m")?,
                line_offsets,
                latency_margin_s: optional_positive("latency_margin_s")?,
                selection,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(extra: serde_json::Value) -> CalibrationDocument {
        let mut v = serde_json::json!({
            "format": "wobble-calibration/1",
            "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                           "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0}
        });
        if let (Some(m), Some(e)) = (v.as_object_mut(), extra.as_object()) {
            m.extend(e.clone());
        }
        serde_json::from_value(v).expect("document")
    }

    #[test]
    fn settings_from_the_calibration() {
        let s = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({}))).expect("plain");
        assert!(!s.from_calibration && s.cell_m.is_none() && s.layout_parameters.is_none());
        let s = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({
            "seabed_surface": {"kind": "shared_grid", "cell_m": 0.75, "smoothing_m": 3.0},
            "planes_estimate": {"parameters": {"latency_s": 0.01, "roll_scale": 1.0, "yaw_misalignment_deg": 1.0,
                                "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0}}
        })))
        .expect("site");
        assert_eq!((s.cell_m, s.smoothing_m), (Some(0.75), Some(3.0)));
        assert!(s.from_calibration);
        assert_eq!(s.layout_parameters.map(|p| p.latency_s), Some(0.01));
        for bad in [
            serde_json::json!({"seabed_surface": {"kind": "shared_grid", "cell_m": -1.0, "smoothing_m": 3.0}}),
            serde_json::json!({"seabed_surface": {"kind": "shared_grid", "cell_m": "x", "smoothing_m": 3.0}}),
            serde_json::json!({"seabed_surface": {"kind": "shared_grid", "cell_m": 1.0}}),
            serde_json::json!({"seabed_surface": {"kind": "tin", "cell_m": 1.0, "smoothing_m": 3.0}}),
            serde_json::json!({"seabed_surface": 3}),
        ] {
            let e = SiteSurfaceSettings::from_calibration(&doc(bad.clone())).expect_err("refused");
            assert!(e.to_string().contains("seabed_surface"), "{bad}: {e}");
        }
    }
}

#[cfg(test)]
mod recorded_tests {
    use super::*;

    fn doc(surface: serde_json::Value) -> CalibrationDocument {
        serde_json::from_value(serde_json::json!({
            "format": "wobble-calibration/1",
            "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                           "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0},
            "seabed_surface": surface,
        }))
        .expect("document")
    }

    /// The pad, line offsets, latency margin and selection a calibration
    /// records are read back; absent, they are the defaults; malformed, an
    /// error that names the field.
    #[test]
    fn recorded_settings_are_read_back() {
        let selection = serde_json::to_value(SelectionConfig {
            max_across_track_m: Some(40.0),
            ..SelectionConfig::default()
        })
        .expect("serialises");
        let s = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({
            "kind": "shared_grid", "cell_m": 1.0, "smoothing_m": 2.0, "pad_m": 5.0,
            "line_offsets": false, "latency_margin_s": 0.2, "selection": selection,
        })))
        .expect("settings");
        assert_eq!(s.recorded.pad_m, Some(5.0));
        assert_eq!(s.recorded.line_offsets, Some(false));
        assert_eq!(s.recorded.latency_margin_s, Some(0.2));
        assert_eq!(s.recorded.selection.and_then(|c| c.max_across_track_m), Some(40.0));
        let plain = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({
            "kind": "shared_grid", "cell_m": 1.0, "smoothing_m": 2.0,
        })))
        .expect("settings");
        assert_eq!(plain.recorded, RecordedSettings::default());
        for (bad, field) in [
            (
                serde_json::json!({"cell_m": 1.0, "smoothing_m": 2.0, "pad_m": -1.0}),
                "pad_m",
            ),
            (
                serde_json::json!({"cell_m": 1.0, "smoothing_m": 2.0, "line_offsets": 3}),
                "line_offsets",
            ),
            (
                serde_json::json!({"cell_m": 1.0, "smoothing_m": 2.0, "selection": 7}),
                "selection",
            ),
        ] {
            let e = SiteSurfaceSettings::from_calibration(&doc(bad)).expect_err("refused");
            assert!(e.to_string().contains(field), "{e}");
        }
    }
}
