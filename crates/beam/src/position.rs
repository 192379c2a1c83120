//! Acoustic-centre positions and the sounding position (Eq 11, interchange §4).

use crate::GeometryError;
use crate::cone::{bistatic_straight, single_apex_direction};
use crate::raytrace::{SoundSpeedProfile, trace_constant_gradient};
use glam::DVec3;
use wobble_frames::{Level, Rotation, Vessel};

/// An array at one instant, in the level frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArrayPose {
    /// Acoustic centre, m (north, east, depth below the static waterline).
    pub centre_m: DVec3,
    /// Unit array axis (tx: `R_att·R_mount_tx·e_x`; rx: `R_att·R_mount_rx·e_y`).
    pub axis: DVec3,
}

/// What the sonar measured for one beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamObservation {
    /// Transmit steering θt, rad, positive forward.
    pub tx_steer_rad: f64,
    /// Receive steering θr, rad, positive to starboard.
    pub rx_steer_rad: f64,
    /// Two-way travel time, s.
    pub twtt_s: f64,
}

/// How sound travels.
#[derive(Debug, Clone, Copy)]
pub enum RayModel<'a> {
    /// Straight rays at one speed (exact bistatic geometry).
    Straight {
        /// Sound speed, m/s.
        sound_speed_ms: f64,
    },
    /// Constant-gradient layers from the midpoint of the centres, launched
    /// along the single-apex direction (virtual concentric array).
    Profile {
        /// The profile.
        profile: &'a SoundSpeedProfile,
        /// Sound speed at the arrays (which steered the beams), m/s.
        sound_speed_at_arrays_ms: f64,
    },
}

/// The acoustic centre of an array (interchange §4):
/// `O = ref + R_att · lever_arm`, with `ref = (north, east,
/// ref_below_waterline − heave)`. This is where the paper's Eq 11 adds
/// draft and heave, and where the induced heave (Eq 4) arises.
pub fn acoustic_centre_m(
    north_m: f64,
    east_m: f64,
    ref_below_waterline_m: f64,
    heave_m: f64,
    r_level_from_vessel: &Rotation<Level, Vessel>,
    lever_arm_vessel_m: DVec3,
) -> DVec3 {
    DVec3::new(north_m, east_m, ref_below_waterline_m - heave_m) + r_level_from_vessel.apply(lever_arm_vessel_m)
}

/// The sounding position for one beam (interchange §4): exact bistatic
/// straight rays, or the virtual-concentric-array trace through a profile.
pub fn sounding_position(
    tx: &ArrayPose,
    rx: &ArrayPose,
    beam: &BeamObservation,
    rays: &RayModel<'_>,
) -> Result<DVec3, GeometryError> {
    sounding_position_from_sines(
        tx,
        rx,
        beam.tx_steer_rad.sin(),
        beam.rx_steer_rad.sin(),
        beam.twtt_s,
        rays,
    )
}

/// [`sounding_position`] from the sines of the steering angles (which do
/// not change between evaluations, so callers in loops compute them once).
pub fn sounding_position_from_sines(
    tx: &ArrayPose,
    rx: &ArrayPose,
    sin_tx: f64,
    sin_rx: f64,
    twtt_s: f64,
    rays: &RayModel<'_>,
) -> Result<DVec3, GeometryError> {
    match *rays {
        RayModel::Straight { sound_speed_ms } => bistatic_straight(
            tx.centre_m,
            tx.axis,
            sin_tx,
            rx.centre_m,
            rx.axis,
            sin_rx,
            sound_speed_ms * twtt_s,
        ),
        RayModel::Profile {
            profile,
            sound_speed_at_arrays_ms,
        } => {
            let u = single_apex_direction(tx.axis, rx.axis, sin_tx, sin_rx)?;
            let mid = 0.5 * (tx.centre_m + rx.centre_m);
            let horizontal = DVec3::new(u.x, u.y, 0.0);
            let sin_vertical = horizontal.length();
            let end = trace_constant_gradient(profile, mid.z, sin_vertical / sound_speed_at_arrays_ms, 0.5 * twtt_s)?;
            let direction = if sin_vertical > 0.0 {
                horizontal / sin_vertical
            } else {
                DVec3::ZERO
            };
            Ok(DVec3::new(
                mid.x + end.horizontal_m * direction.x,
                mid.y + end.horizontal_m * direction.y,
                end.depth_m,
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wobble_frames::Attitude;

    /// The paper's §2 magnitudes (Eqs 1 and 2), reproduced with the geometry:
    /// depth H = R cos(θ + r) for a beam at θ with roll r.
    fn relative_depth_error(theta_deg: f64, roll_deg: f64, roll_err_deg: f64) -> f64 {
        let h = |r: f64| (theta_deg + r).to_radians().cos();
        (h(roll_deg + roll_err_deg) - h(roll_deg)).abs() / h(roll_deg)
    }

    #[test]
    fn eq1_latency_magnitude() {
        // 3 ms at 0.019°/ms, θ = 60°, r = 2° → about 0.2 % of depth.
        let e = relative_depth_error(60.0, 2.0, 0.019 * 3.0);
        let linear = 0.019 * 3.0_f64.to_radians() * 62f64.to_radians().tan() / 1.0;
        assert!((0.0015..0.0025).contains(&e), "{e}");
        assert!((e - 0.019f64.to_radians() * 3.0 * 62f64.to_radians().tan()).abs() < 1e-4);
        assert!(linear > 0.0);
    }

    #[test]
    fn eq2_roll_scale_magnitude() {
        // ρ = 1.014, r = 4°, θ = 60° → beyond 0.2 %.
        let e = relative_depth_error(60.0, 4.0, 0.014 * 4.0);
        assert!(e > 0.002, "{e}");
        assert!(relative_depth_error(60.0, 4.0, 0.013 * 4.0) < e);
    }

    #[test]
    fn eq3_yaw_misalignment_magnitude() {
        // Δκ = 2°, r = 4°, p = 2°: the roll error sin Δκ·sin p − (1 − cos Δκ) sin r
        // is ≈ 0.07°; at θ = 60° that is ≈ 0.25 % of depth, beyond 0.2 %.
        let (k, r, p) = (2f64.to_radians(), 4f64.to_radians(), 2f64.to_radians());
        let roll_rec = (k.cos() * r.sin() + k.sin() * p.sin()).asin();
        let roll_err_deg = (roll_rec - r).to_degrees();
        assert!((roll_err_deg - 0.0674).abs() < 0.002, "{roll_err_deg}");
        let e = relative_depth_error(60.0, 4.0, roll_err_deg);
        assert!(e > 0.002, "{e}");
    }

    #[test]
    fn acoustic_centre_includes_heave_and_lever_arm() {
        let att = Attitude::from_degrees(0.0, 0.0, 90.0).r_level_from_vessel();
        let o = acoustic_centre_m(100.0, 200.0, 1.5, 0.2, &att, DVec3::new(2.0, 0.0, 1.0));
        assert!((o - DVec3::new(100.0, 202.0, 2.3)).length() < 1e-12);
    }

    #[test]
    fn profile_and_straight_agree_for_constant_speed_and_coincident_centres() {
        let prof = SoundSpeedProfile::new(vec![0.0, 100.0], vec![1500.0, 1500.0]).expect("valid");
        let att = Attitude::from_degrees(3.0, 1.0, 30.0).r_level_from_vessel();
        let pose_tx = ArrayPose {
            centre_m: DVec3::new(0.0, 0.0, 2.0),
            axis: att.apply(DVec3::X),
        };
        let pose_rx = ArrayPose {
            centre_m: DVec3::new(0.0, 0.0, 2.0),
            axis: att.apply(DVec3::Y),
        };
        let beam = BeamObservation {
            tx_steer_rad: 0.01,
            rx_steer_rad: 0.9,
            twtt_s: 0.05,
        };
        let a = sounding_position(
            &pose_tx,
            &pose_rx,
            &beam,
            &RayModel::Straight { sound_speed_ms: 1500.0 },
        )
        .expect("ok");
        let b = sounding_position(
            &pose_tx,
            &pose_rx,
            &beam,
            &RayModel::Profile {
                profile: &prof,
                sound_speed_at_arrays_ms: 1500.0,
            },
        )
        .expect("ok");
        assert!((a - b).length() < 1e-9, "{a:?} {b:?}");
    }
}
