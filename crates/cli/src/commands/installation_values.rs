//! The calibration as the values a user enters in the acquisition or
//! processing software, and `--out-installation`: the corrected
//! installation.json and the calibration of what it cannot hold.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use wobble_calibrate::{Calibration, Parameter, corrected_installation};
use wobble_survey::{CalibrationDocument, Installation, ParameterValues, interchange};

/// Where the calibration of what the corrected installation cannot hold is
/// written beside `installation_path`: `NAME.remaining.json`.
pub(super) fn remaining_path(installation_path: &Path) -> PathBuf {
    let stem = installation_path
        .file_stem()
        .map_or_else(|| "installation".into(), |s| s.to_string_lossy().into_owned());
    installation_path.with_file_name(format!("{stem}.remaining.json"))
}

/// Prints the corrected installation values and the motion-sensor and
/// sonar settings the calibration implies; with `out`, writes the corrected
/// installation there and the remaining calibration beside it.
pub(super) fn report_installation(cal: &Calibration, installation: &Installation, out: Option<&Path>) -> Result<()> {
    let split = corrected_installation(installation, &cal.parameters);
    let new = &split.installation;
    let p = &cal.parameters;
    let xyz = |v: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2]);
    let angles = |m: &wobble_frames::Mount| {
        let [r, pi, h] = m.to_degrees();
        format!("({r:.4}, {pi:.4}, {h:.4})")
    };
    println!(
        "\nvalues to enter (wobble's conventions: vessel frame x forward, y starboard, z down; from the motion sensor):"
    );
    if cal.solved.contains(Parameter::LeverArmX) || cal.solved.contains(Parameter::LeverArmY) {
        println!(
            "  lever arm to the tx array, m: {} → {}",
            xyz(installation.lever_arm_tx_m.to_array()),
            xyz(new.lever_arm_tx_m.to_array())
        );
        println!(
            "  lever arm to the rx array, m: {} → {}",
            xyz(installation.lever_arm_rx_m.to_array()),
            xyz(new.lever_arm_rx_m.to_array())
        );
    }
    let boresight = [
        Parameter::BoresightRoll,
        Parameter::BoresightPitch,
        Parameter::BoresightHeading,
    ];
    if boresight.iter().any(|b| cal.solved.contains(*b)) {
        println!(
            "  tx mount (roll, pitch, heading), deg: {} → {}",
            angles(&installation.mount_tx),
            angles(&new.mount_tx)
        );
        println!(
            "  rx mount (roll, pitch, heading), deg: {} → {}",
            angles(&installation.mount_rx),
            angles(&new.mount_rx)
        );
    }
    if cal.solved.contains(Parameter::Latency) {
        let ms = p.latency_s * 1e3;
        println!(
            "  motion-sensor time delay: {ms:+.2} ms (positive: the attitude is late: stamp it {:.2} ms {})",
            ms.abs(),
            if ms >= 0.0 { "earlier" } else { "later" }
        );
    }
    if cal.solved.contains(Parameter::RollScale) {
        println!(
            "  roll scale: the recorded roll is {:.5} × the true roll: scale the sensor's roll by {:.5}",
            p.roll_scale,
            1.0 / p.roll_scale
        );
    }
    if cal.solved.contains(Parameter::YawMisalignment) {
        println!(
            "  motion-sensor yaw alignment: its axes are turned {:+.3}° about z (clockwise from above) against the \
             vessel's",
            p.yaw_misalignment_rad.to_degrees()
        );
    }
    if cal.solved.contains(Parameter::SurfaceSoundSpeed) {
        println!(
            "  sound speed at the transducer: the sonar's was {:+.2} m/s off the true one (check the probe; a new \
             installation value cannot undo beams already steered with it)",
            p.surface_sound_speed_error_m_per_s
        );
    }
    let Some(path) = out else {
        return Ok(());
    };
    interchange::write_installation(path, new).with_context(|| format!("writing {}", path.display()))?;
    let remaining = remaining_path(path);
    let doc = CalibrationDocument {
        format: wobble_survey::CALIBRATION_FORMAT.into(),
        parameters: ParameterValues::from(split.remaining),
        uncertainty_1sigma: Default::default(),
        rms_before_m: None,
        rms_after_m: None,
        soundings_used: None,
        evaluations: None,
        extra: serde_json::Map::new(),
    };
    doc.write(&remaining)
        .with_context(|| format!("writing {}", remaining.display()))?;
    println!(
        "wrote {} (lever arms and mounts corrected) and {} (what an installation cannot hold: latency, roll \
         scale, yaw alignment, sound speed); `wobble apply LINE --installation {} --calibration {}` equals \
         `wobble apply LINE --calibration` with the whole calibration",
        path.display(),
        remaining.display(),
        path.display(),
        remaining.display()
    );
    Ok(())
}
