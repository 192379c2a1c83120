//! The calibration as the values a user enters in the acquisition or
//! processing software, printed, and `--out-installation`: the corrected
//! installation.json and the calibration of what it cannot hold, written
//! by `wobble_app::InstallationValues`.

use anyhow::Result;
use std::path::Path;
use wobble_app::InstallationValues;
use wobble_calibrate::Calibration;
use wobble_survey::Installation;

/// Prints the corrected installation values and the motion-sensor and
/// sonar settings the calibration implies; with `out`, writes the corrected
/// installation there and the remaining calibration beside it.
pub(super) fn report_installation(cal: &Calibration, installation: &Installation, out: Option<&Path>) -> Result<()> {
    let values = InstallationValues::new(cal, installation);
    let (old, new) = (&values.recorded, &values.corrected.installation);
    let xyz = |v: [f64; 3]| format!("({:.4}, {:.4}, {:.4})", v[0], v[1], v[2]);
    let angles = |m: &wobble_frames::Mount| {
        let [r, pi, h] = m.to_degrees();
        format!("({r:.4}, {pi:.4}, {h:.4})")
    };
    println!(
        "\nvalues to enter (wobble's conventions: vessel frame x forward, y starboard, z down; from the motion sensor):"
    );
    if values.lever_arms {
        println!(
            "  lever arm to the tx array, m: {} → {}",
            xyz(old.lever_arm_tx_m.to_array()),
            xyz(new.lever_arm_tx_m.to_array())
        );
        println!(
            "  lever arm to the rx array, m: {} → {}",
            xyz(old.lever_arm_rx_m.to_array()),
            xyz(new.lever_arm_rx_m.to_array())
        );
    }
    if values.mounts {
        println!(
            "  tx mount (roll, pitch, heading), deg: {} → {}",
            angles(&old.mount_tx),
            angles(&new.mount_tx)
        );
        println!(
            "  rx mount (roll, pitch, heading), deg: {} → {}",
            angles(&old.mount_rx),
            angles(&new.mount_rx)
        );
    }
    if let Some(latency_s) = values.latency_s {
        let ms = latency_s * 1e3;
        println!(
            "  motion-sensor time delay: {ms:+.2} ms (positive: the attitude is late: stamp it {:.2} ms {})",
            ms.abs(),
            if ms >= 0.0 { "earlier" } else { "later" }
        );
    }
    if let Some(roll_scale) = values.roll_scale {
        println!(
            "  roll scale: the recorded roll is {:.5} × the true roll: scale the sensor's roll by {:.5}",
            roll_scale,
            1.0 / roll_scale
        );
    }
    if let Some(yaw_rad) = values.yaw_misalignment_rad {
        println!(
            "  motion-sensor yaw alignment: its axes are turned {:+.3}° about z (clockwise from above) against the \
             vessel's",
            yaw_rad.to_degrees()
        );
    }
    if let Some(error_m_per_s) = values.surface_sound_speed_error_m_per_s {
        println!(
            "  sound speed at the transducer: the sonar's was {:+.2} m/s off the true one (check the probe; a new \
             installation value cannot undo beams already steered with it)",
            error_m_per_s
        );
    }
    let Some(path) = out else {
        return Ok(());
    };
    let remaining = values.write(path)?;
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
