//! Attitude (vessel → level) and mount (array → vessel) rotations.

use crate::rotation::{Array, Level, Rotation, Vessel, rot_x, rot_y, rot_z};
use glam::DMat3;
use serde::{Deserialize, Serialize};

/// Roll, pitch and heading of the vessel, radians (interchange §1).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Attitude {
    /// Roll about vessel x, radians, positive starboard down.
    pub roll_rad: f64,
    /// Pitch about vessel y, radians, positive bow up.
    pub pitch_rad: f64,
    /// Heading about z, radians, positive clockwise from north.
    pub heading_rad: f64,
}

impl Attitude {
    /// An attitude from radians.
    pub const fn new(roll_rad: f64, pitch_rad: f64, heading_rad: f64) -> Self {
        Self {
            roll_rad,
            pitch_rad,
            heading_rad,
        }
    }
    /// An attitude from degrees (the unit of files and the CLI).
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, heading_deg: f64) -> Self {
        Self::new(roll_deg.to_radians(), pitch_deg.to_radians(), heading_deg.to_radians())
    }
    /// `R_att = R_z(h) · R_y(p) · R_x(r)` (interchange §1, Eq 6 matrices):
    /// maps vessel-frame vectors into the local level frame.
    pub fn r_level_from_vessel(&self) -> Rotation<Level, Vessel> {
        Rotation::from_matrix(rot_z(self.heading_rad) * rot_y(self.pitch_rad) * rot_x(self.roll_rad))
    }
}

/// Rotation of a transducer array relative to the vessel frame, radians,
/// composed like the attitude (`R_mount = R_z(h) · R_y(p) · R_x(r)`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Mount {
    /// Roll of the array about vessel x, radians.
    pub roll_rad: f64,
    /// Pitch of the array about vessel y, radians.
    pub pitch_rad: f64,
    /// Heading of the array about vessel z, radians.
    pub heading_rad: f64,
}

impl Mount {
    /// A mount from radians.
    pub const fn new(roll_rad: f64, pitch_rad: f64, heading_rad: f64) -> Self {
        Self {
            roll_rad,
            pitch_rad,
            heading_rad,
        }
    }
    /// A mount from degrees.
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, heading_deg: f64) -> Self {
        Self::new(roll_deg.to_radians(), pitch_deg.to_radians(), heading_deg.to_radians())
    }
    /// The mount angles in degrees `[roll, pitch, heading]`.
    pub fn to_degrees(&self) -> [f64; 3] {
        [
            self.roll_rad.to_degrees(),
            self.pitch_rad.to_degrees(),
            self.heading_rad.to_degrees(),
        ]
    }
    /// Maps array-frame vectors into the vessel frame.
    pub fn r_vessel_from_array(&self) -> Rotation<Vessel, Array> {
        Rotation::from_matrix(rot_z(self.heading_rad) * rot_y(self.pitch_rad) * rot_x(self.roll_rad))
    }
    /// The mount whose [`Self::r_vessel_from_array`] is the rotation `m`:
    /// with `R = R_z(h)·R_y(p)·R_x(r)`, `R₃₁ = −sin p`, `R₃₂ = cos p·sin r`,
    /// `R₃₃ = cos p·cos r`, `R₂₁ = sin h·cos p`, `R₁₁ = cos h·cos p`, so
    /// `p = asin(−R₃₁)`, `r = atan2(R₃₂, R₃₃)`, `h = atan2(R₂₁, R₁₁)` (pitch
    /// within ±90°, roll and heading within ±180°; at ±90° pitch roll and
    /// heading are one angle, all put in the heading).
    pub fn from_matrix(m: DMat3) -> Self {
        // glam is column-major: `m.col(j)[i]` is R_{i+1, j+1}.
        let (r11, r21, r31) = (m.x_axis.x, m.x_axis.y, m.x_axis.z);
        let (r32, r33) = (m.y_axis.z, m.z_axis.z);
        let pitch_rad = (-r31).clamp(-1.0, 1.0).asin();
        if r32.hypot(r33) < 1e-12 {
            // Gimbal lock: R = R_z(h ∓ r)·R_y(±90°); keep r = 0.
            let (r12, r22) = (m.y_axis.x, m.y_axis.y);
            return Self::new(0.0, pitch_rad, (-r12).atan2(r22));
        }
        Self::new(r32.atan2(r33), pitch_rad, r21.atan2(r11))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::FrameVec;
    use glam::DVec3;
    use proptest::prelude::*;

    fn assert_mat_close(a: DMat3, b: DMat3, tol: f64) {
        for (ca, cb) in [(a.x_axis, b.x_axis), (a.y_axis, b.y_axis), (a.z_axis, b.z_axis)] {
            assert!((ca - cb).length() < tol, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn eq6_matrices_match_the_printed_forms() {
        let (r, p, k) = (0.3_f64, -0.2_f64, 1.1_f64);
        // Eq 6 written row by row.
        let rx = DMat3::from_cols_array_2d(&[[1.0, 0.0, 0.0], [0.0, r.cos(), -r.sin()], [0.0, r.sin(), r.cos()]])
            .transpose();
        let ry = DMat3::from_cols_array_2d(&[[p.cos(), 0.0, p.sin()], [0.0, 1.0, 0.0], [-p.sin(), 0.0, p.cos()]])
            .transpose();
        let rz = DMat3::from_cols_array_2d(&[[k.cos(), -k.sin(), 0.0], [k.sin(), k.cos(), 0.0], [0.0, 0.0, 1.0]])
            .transpose();
        assert_mat_close(rot_x(r), rx, 1e-15);
        assert_mat_close(rot_y(p), ry, 1e-15);
        assert_mat_close(rot_z(k), rz, 1e-15);
    }

    proptest! {
        #[test]
        fn a_mount_comes_back_from_its_matrix(
            roll in -3.1f64..3.1, pitch in -1.5f64..1.5, heading in -3.1f64..3.1,
        ) {
            let m = Mount::new(roll, pitch, heading);
            let back = Mount::from_matrix(m.r_vessel_from_array().m);
            prop_assert!((back.roll_rad - roll).abs() < 1e-9, "{back:?}");
            prop_assert!((back.pitch_rad - pitch).abs() < 1e-9, "{back:?}");
            prop_assert!((back.heading_rad - heading).abs() < 1e-9, "{back:?}");
        }
    }

    #[test]
    fn sign_conventions() {
        // Positive roll: the starboard (+y) axis goes down (+z in level).
        let roll = Attitude::from_degrees(10.0, 0.0, 0.0).r_level_from_vessel();
        let stbd = roll * FrameVec::<Vessel>::new(0.0, 1.0, 0.0);
        assert!(stbd.v.z > 0.1);
        // Positive pitch: the bow (+x) goes up (-z in level).
        let pitch = Attitude::from_degrees(0.0, 10.0, 0.0).r_level_from_vessel();
        let bow = pitch * FrameVec::<Vessel>::new(1.0, 0.0, 0.0);
        assert!(bow.v.z < -0.1);
        // Heading 90°: the bow points east.
        let head = Attitude::from_degrees(0.0, 0.0, 90.0).r_level_from_vessel();
        let bow = head * FrameVec::<Vessel>::new(1.0, 0.0, 0.0);
        assert!((bow.v - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
    }

    proptest! {
        #[test]
        fn rotations_are_orthonormal_with_unit_determinant(
            r in -3.2f64..3.2, p in -1.6f64..1.6, h in -7.0f64..7.0
        ) {
            let m = Attitude::new(r, p, h).r_level_from_vessel().m;
            prop_assert!((m.determinant() - 1.0).abs() < 1e-12);
            assert_mat_close(m * m.transpose(), DMat3::IDENTITY, 1e-12);
            for e in [rot_x(r), rot_y(p), rot_z(h)] {
                prop_assert!((e.determinant() - 1.0).abs() < 1e-12);
                assert_mat_close(e.transpose() * e, DMat3::IDENTITY, 1e-12);
            }
        }

        #[test]
        fn composition_order_is_heading_pitch_roll(
            r in -1.0f64..1.0, p in -1.0f64..1.0, h in -3.2f64..3.2,
            x in -5.0f64..5.0, y in -5.0f64..5.0, z in -5.0f64..5.0
        ) {
            let v = DVec3::new(x, y, z);
            // Roll first (innermost), then pitch, then heading.
            let stepwise = rot_z(h) * (rot_y(p) * (rot_x(r) * v));
            let composed = Attitude::new(r, p, h).r_level_from_vessel().apply(v);
            prop_assert!((stepwise - composed).length() < 1e-12);
            let mount = Mount::new(r, p, h).r_vessel_from_array().apply(v);
            prop_assert!((stepwise - mount).length() < 1e-12);
        }

        #[test]
        fn inverse_undoes_rotation(r in -1.0f64..1.0, p in -1.0f64..1.0, h in -3.2f64..3.2) {
            let rot = Attitude::new(r, p, h).r_level_from_vessel();
            let v = FrameVec::<Vessel>::new(1.0, 2.0, 3.0);
            let back = rot.inverse() * (rot * v);
            prop_assert!((back.v - v.v).length() < 1e-12);
        }
    }
}
