//! A calibration turned into the installation values a user enters in the
//! acquisition or processing software: the part of the estimate an
//! installation can hold (the lever arms, and the boresight as new mount
//! angles) moved into a corrected installation, and what remains for the
//! motion sensor and the sound speed.

use wobble_frames::Mount;
use wobble_motion::ErrorParameters;
use wobble_survey::Installation;

/// The installation a calibration implies, and the errors it cannot hold.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedInstallation {
    /// The installation with the lever-arm errors removed (interchange §3:
    /// recorded − (Δx, Δy, 0)) and both mounts turned by the boresight
    /// (§3b: `R_bs · R_mount`).
    pub installation: Installation,
    /// What the installation cannot hold: latency, roll scale, yaw
    /// misalignment (motion-sensor settings) and the surface sound speed
    /// error (the beams were steered with the recorded speed, which a new
    /// `sound_speed_ms` would not undo). Applying these to the survey with
    /// [`Self::installation`] gives the same soundings as applying the
    /// whole calibration to the survey as recorded.
    pub remaining: ErrorParameters,
}

/// Splits `params` into a corrected `installation` and the remaining
/// errors (see [`CorrectedInstallation`]).
pub fn corrected_installation(installation: &Installation, params: &ErrorParameters) -> CorrectedInstallation {
    let boresight = params.boresight_matrix();
    let turn = |mount: &Mount| Mount::from_matrix(boresight * mount.r_vessel_from_array().m);
    let corrected = Installation {
        lever_arm_tx_m: params.correct_lever_arm(installation.lever_arm_tx_m),
        lever_arm_rx_m: params.correct_lever_arm(installation.lever_arm_rx_m),
        mount_tx: turn(&installation.mount_tx),
        mount_rx: turn(&installation.mount_rx),
        ..installation.clone()
    };
    CorrectedInstallation {
        installation: corrected,
        remaining: ErrorParameters {
            lever_arm_error_x_m: 0.0,
            lever_arm_error_y_m: 0.0,
            boresight_roll_rad: 0.0,
            boresight_pitch_rad: 0.0,
            boresight_heading_rad: 0.0,
            ..*params
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::apply::apply_calibration;
    use wobble_sim::{SimConfig, simulate};

    /// The corrected installation with the remaining errors reproduces the
    /// soundings of the whole calibration to 1e-9 m, and the installation
    /// is not the recorded one (the test could not pass by returning it).
    #[test]
    fn the_corrected_installation_reproduces_the_calibrated_soundings() {
        let params = ErrorParameters {
            boresight_roll_rad: 0.3f64.to_radians(),
            boresight_pitch_rad: (-0.5f64).to_radians(),
            boresight_heading_rad: 1.2f64.to_radians(),
            surface_sound_speed_error_m_per_s: 3.0,
            ..ErrorParameters::PAPER_COMBINED
        };
        let sim = simulate(&SimConfig {
            pings: 40,
            errors: params,
            ..SimConfig::default()
        })
        .expect("simulates");
        let split = corrected_installation(sim.survey.installation(), &params);
        assert_ne!(&split.installation, sim.survey.installation());
        let corrected_survey = wobble_survey::Survey::new(
            split.installation.clone(),
            sim.survey.attitude().clone(),
            sim.survey.navigation().clone(),
            sim.survey.pings().to_vec(),
            sim.survey.svp().cloned(),
        )
        .expect("valid");
        let (whole, skipped_whole) = apply_calibration(&sim.survey, &params);
        let (parts, skipped_parts) = apply_calibration(&corrected_survey, &split.remaining);
        assert_eq!(whole.len(), parts.len());
        assert_eq!(skipped_whole, skipped_parts);
        let mut worst = 0.0f64;
        for (a, b) in whole.iter().zip(&parts) {
            assert_eq!((a.ping, a.beam), (b.ping, b.beam));
            worst = worst
                .max((a.north_m - b.north_m).abs())
                .max((a.east_m - b.east_m).abs())
                .max((a.depth_m - b.depth_m).abs());
        }
        assert!(worst < 1e-9, "{worst} m");
    }
}
