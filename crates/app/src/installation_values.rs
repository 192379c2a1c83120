//! A calibration as the values a user enters in the acquisition or
//! processing software (`wobble calibrate`'s "values to enter"), and
//! `--out-installation`: the corrected installation.json and, beside it,
//! the calibration of what an installation cannot hold.

use crate::AppError;
use std::path::{Path, PathBuf};
use wobble_calibrate::{Calibration, CorrectedInstallation, Parameter, ParameterSet, corrected_installation};
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, Installation, ParameterValues, interchange};

/// The installation values a calibration implies: the corrected
/// installation, and which of its parts and of the motion-sensor and sonar
/// settings the calibration determined (a value is `Some` when its
/// parameter was solved).
#[derive(Debug, Clone, PartialEq)]
pub struct InstallationValues {
    /// The installation as recorded.
    pub recorded: Installation,
    /// The corrected installation and what it cannot hold.
    pub corrected: CorrectedInstallation,
    /// Whether a lever-arm error was solved (the lever arms change).
    pub lever_arms: bool,
    /// Whether a boresight angle was solved (the mounts change).
    pub mounts: bool,
    /// Motion-sensor time delay, s (positive: the attitude is late).
    pub latency_s: Option<f64>,
    /// The recorded roll over the true roll.
    pub roll_scale: Option<f64>,
    /// The motion sensor's axes turned about z against the vessel's, rad
    /// (clockwise from above).
    pub yaw_misalignment_rad: Option<f64>,
    /// The sonar's sound speed at the transducer minus the true one, m/s.
    pub surface_sound_speed_error_m_per_s: Option<f64>,
}

impl InstallationValues {
    /// The values `calibration` implies for `installation`, as recorded.
    pub fn new(calibration: &Calibration, installation: &Installation) -> Self {
        Self::of(&calibration.parameters, calibration.solved, installation)
    }

    /// The values the estimate `parameters`, of which `solved` were solved
    /// (as a calibration.json records them), imply for `installation`.
    pub fn of(parameters: &ErrorParameters, solved: ParameterSet, installation: &Installation) -> Self {
        let p = parameters;
        let solved = |q: Parameter| solved.contains(q);
        Self {
            recorded: installation.clone(),
            corrected: corrected_installation(installation, p),
            lever_arms: solved(Parameter::LeverArmX) || solved(Parameter::LeverArmY),
            mounts: [
                Parameter::BoresightRoll,
                Parameter::BoresightPitch,
                Parameter::BoresightHeading,
            ]
            .into_iter()
            .any(solved),
            latency_s: solved(Parameter::Latency).then_some(p.latency_s),
            roll_scale: solved(Parameter::RollScale).then_some(p.roll_scale),
            yaw_misalignment_rad: solved(Parameter::YawMisalignment).then_some(p.yaw_misalignment_rad),
            surface_sound_speed_error_m_per_s: solved(Parameter::SurfaceSoundSpeed)
                .then_some(p.surface_sound_speed_error_m_per_s),
        }
    }

    /// The values to enter as JSON, degrees at the edge: `lever_arm_tx_m`,
    /// `lever_arm_rx_m` (`{"recorded": [x, y, z], "corrected": [x, y, z]}`,
    /// null unless a lever-arm error was solved), `mount_tx_deg`,
    /// `mount_rx_deg` (roll, pitch, heading likewise, null unless a
    /// boresight angle was solved), `latency_s`, `roll_scale`,
    /// `yaw_misalignment_deg`, `surface_sound_speed_error_m_per_s` (null
    /// unless solved) and `remaining`, [`Self::remaining_document`].
    pub fn to_json(&self) -> serde_json::Value {
        let (old, new) = (&self.recorded, &self.corrected.installation);
        let pair = |show: bool, recorded: [f64; 3], corrected: [f64; 3]| {
            if show {
                serde_json::json!({"recorded": recorded, "corrected": corrected})
            } else {
                serde_json::Value::Null
            }
        };
        serde_json::json!({
            "lever_arm_tx_m": pair(self.lever_arms, old.lever_arm_tx_m.to_array(), new.lever_arm_tx_m.to_array()),
            "lever_arm_rx_m": pair(self.lever_arms, old.lever_arm_rx_m.to_array(), new.lever_arm_rx_m.to_array()),
            "mount_tx_deg": pair(self.mounts, old.mount_tx.to_degrees(), new.mount_tx.to_degrees()),
            "mount_rx_deg": pair(self.mounts, old.mount_rx.to_degrees(), new.mount_rx.to_degrees()),
            "latency_s": self.latency_s,
            "roll_scale": self.roll_scale,
            "yaw_misalignment_deg": self.yaw_misalignment_rad.map(f64::to_degrees),
            "surface_sound_speed_error_m_per_s": self.surface_sound_speed_error_m_per_s,
            "remaining": self.remaining_document(),
        })
    }

    /// The calibration of what the corrected installation cannot hold
    /// (latency, roll scale, yaw alignment, sound speed), as a
    /// calibration.json document without statistics.
    pub fn remaining_document(&self) -> CalibrationDocument {
        CalibrationDocument {
            format: wobble_survey::CALIBRATION_FORMAT.into(),
            parameters: ParameterValues::from(self.corrected.remaining),
            uncertainty_1sigma: Default::default(),
            rms_before_m: None,
            rms_after_m: None,
            soundings_used: None,
            evaluations: None,
            extra: serde_json::Map::new(),
        }
    }

    /// Writes the corrected installation to `path` and the remaining
    /// calibration beside it ([`remaining_path`]); returns that path.
    /// Applying the two to a line gives the soundings of the whole
    /// calibration applied to the line as recorded.
    pub fn write(&self, path: &Path) -> Result<PathBuf, AppError> {
        let written = |path: &Path| {
            let path = path.to_path_buf();
            move |source| AppError::Write { path, source }
        };
        interchange::write_installation(path, &self.corrected.installation).map_err(written(path))?;
        let remaining = remaining_path(path);
        self.remaining_document()
            .write(&remaining)
            .map_err(written(&remaining))?;
        Ok(remaining)
    }
}

/// Where the calibration of what the corrected installation cannot hold is
/// written beside `installation_path`: `NAME.remaining.json`.
pub fn remaining_path(installation_path: &Path) -> PathBuf {
    let stem = installation_path
        .file_stem()
        .map_or_else(|| "installation".into(), |s| s.to_string_lossy().into_owned());
    installation_path.with_file_name(format!("{stem}.remaining.json"))
}
