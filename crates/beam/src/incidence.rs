//! The paper's beam incidence vector (Eqs 7–10) and the depth row of Eq 11.

use glam::DVec3;
use wobble_frames::{Attitude, Mount};

/// The beam incidence vector of Eqs 7–10 in the transducer frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamIncidence {
    /// Unit vector `(x, y, z)` of Eq 9 (x forward, y starboard, z down).
    pub unit: DVec3,
    /// θ of Eq 10: angle from the vertical, rad.
    pub theta_rad: f64,
    /// Φ of Eq 10: azimuth `atan2(y, x)`, rad.
    pub phi_rad: f64,
}

/// Eqs 7–10: `x = x_t` (Eq 7, from the tx steering), `y = y_r` (Eq 8, from
/// the rx steering), `z = sqrt(1 − x² − y²)` (Eq 9), `θ = atan(√(x²+y²)/z)`,
/// `Φ = atan(y/x)` (Eq 10, taken as `atan2` so the quadrant is kept).
///
/// Eq 7 gives `x_t = sin θt`. Eq 8 with the paper's `R(θr)` gives
/// `y_r = −sin θr`; `interchange.md` counts rx steering positive to
/// starboard (+y), so here `y = +sin θr` (the paper's θr has the opposite
/// sign). Returns `None` when `x² + y² > 1` (the cones do not meet).
pub fn beam_incidence_eq7_10(tx_steer_rad: f64, rx_steer_rad: f64) -> Option<BeamIncidence> {
    let x = tx_steer_rad.sin();
    let y = rx_steer_rad.sin();
    let z2 = 1.0 - (x * x + y * y);
    if z2 < 0.0 {
        return None;
    }
    let z = z2.sqrt();
    Some(BeamIncidence {
        unit: DVec3::new(x, y, z),
        theta_rad: (x * x + y * y).sqrt().atan2(z),
        phi_rad: y.atan2(x),
    })
}

/// The depth row of Eq 11 as a matrix product: the third row of
/// `R_y(p) · R_x(r) · R_mount` (heading does not change the vertical), so
/// that `depth = row · v_array`. This is what R11, R12, R13 of Eq 11 stand for.
pub fn depth_row_matrix(roll_rad: f64, pitch_rad: f64, mount: &Mount) -> DVec3 {
    let m = Attitude::new(roll_rad, pitch_rad, 0.0).r_level_from_vessel().m * mount.r_vessel_from_array().m;
    m.row(2)
}

/// A closed form of the same row, derived step by step (see docs/model.md):
/// `q = [−sin p, cos p sin r, cos p cos r]` is the third row of
/// `R_y(p)R_x(r)`; then `w = qᵀR_z(ΔH)`, `v = wᵀR_y(ΔP)`, `row = vᵀR_x(ΔR)`.
/// Equals [`depth_row_matrix`] (property-tested) and, where the paper's
/// printed R11–R13 are defined (ΔP ≠ 0, |p| < 90°), equals those too.
pub fn depth_row_closed_form(roll_rad: f64, pitch_rad: f64, mount: &Mount) -> DVec3 {
    let (sr, cr) = roll_rad.sin_cos();
    let (sp, cp) = pitch_rad.sin_cos();
    let (s_h, c_h) = mount.heading_rad.sin_cos();
    let (s_p, c_p) = mount.pitch_rad.sin_cos();
    let (s_r, c_r) = mount.roll_rad.sin_cos();
    let q = [-sp, cp * sr, cp * cr];
    let w = [q[0] * c_h + q[1] * s_h, -q[0] * s_h + q[1] * c_h, q[2]];
    let v = [w[0] * c_p - w[2] * s_p, w[1], w[0] * s_p + w[2] * c_p];
    DVec3::new(v[0], v[1] * c_r + v[2] * s_r, -v[1] * s_r + v[2] * c_r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::single_apex_direction;
    use proptest::prelude::*;

    /// R11–R13 exactly as printed in Eq 11 (ΔR rx roll mount, ΔP tx pitch
    /// mount, ΔH tx heading mount).
    fn paper_r11_r13(r: f64, p: f64, dr: f64, dp: f64, dh: f64) -> DVec3 {
        let r11 = dp.cos() * p.cos() * (dh.sin() * r.sin() - dh.cos() * p.tan() - dp.tan() * r.cos());
        let r12 = dr.cos()
            * (dh.cos() * p.cos() * (r.sin() + dh.tan() * p.tan())
                + dr.tan() * dp.sin() * p.cos() * (dh.sin() * r.sin() + r.cos() / dp.tan() - dh.cos() * p.tan()));
        let r13 = dr.cos()
            * (dp.sin() * p.cos() * (dh.sin() * r.sin() + r.cos() / dp.tan() - dh.cos() * p.tan())
                - dr.tan() * dh.cos() * p.cos() * (dh.tan() * p.tan() + r.sin()));
        DVec3::new(r11, r12, r13)
    }

    proptest! {
        #[test]
        fn closed_form_equals_matrix_product(
            r in -0.5f64..0.5, p in -0.5f64..0.5, mr in -0.6f64..0.6, mp in -0.6f64..0.6, mh in -3.1f64..3.1
        ) {
            let mount = Mount::new(mr, mp, mh);
            let a = depth_row_matrix(r, p, &mount);
            let b = depth_row_closed_form(r, p, &mount);
            prop_assert!((a - b).length() < 1e-14);
        }

        #[test]
        fn paper_printed_form_equals_matrix_product_where_defined(
            r in -0.5f64..0.5, p in -0.5f64..0.5, mr in -0.6f64..0.6, mp in 0.01f64..0.6, mh in -1.5f64..1.5
        ) {
            let a = depth_row_matrix(r, p, &Mount::new(mr, mp, mh));
            let b = paper_r11_r13(r, p, mr, mp, mh);
            prop_assert!((a - b).length() < 1e-12, "{a:?} vs {b:?}");
        }

        #[test]
        fn eq7_10_agree_with_exact_model_for_equal_attitudes(
            r in -0.2f64..0.2, p in -0.1f64..0.1, h in -3.2f64..3.2, st in -0.1f64..0.1, sr in -1.1f64..1.1
        ) {
            let att = Attitude::new(r, p, h).r_level_from_vessel();
            let inc = beam_incidence_eq7_10(st, sr).expect("meets");
            let u_paper = att.apply(inc.unit);
            let u_exact = single_apex_direction(att.apply(DVec3::X), att.apply(DVec3::Y), st.sin(), sr.sin()).expect("meets");
            prop_assert!((u_paper - u_exact).length() < 1e-12);
            // Eq 10 angles describe the same unit vector.
            let back = DVec3::new(inc.theta_rad.sin() * inc.phi_rad.cos(), inc.theta_rad.sin() * inc.phi_rad.sin(), inc.theta_rad.cos());
            prop_assert!((back - inc.unit).length() < 1e-12);
        }
    }

    #[test]
    fn printed_form_is_singular_at_zero_tx_pitch_mount() {
        // cot ΔP at ΔP = 0: the printed R12/R13 are NaN or infinite there,
        // while the matrix product is fine.
        let printed = paper_r11_r13(0.05, 0.02, 0.01, 0.0, 0.0);
        assert!(
            !printed.is_finite()
                || (printed - depth_row_matrix(0.05, 0.02, &Mount::new(0.01, 0.0, 0.0))).length() > 0.0
        );
        assert!(depth_row_closed_form(0.05, 0.02, &Mount::new(0.01, 0.0, 0.0)).is_finite());
    }
}
