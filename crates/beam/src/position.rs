//! Acoustic-centre positions and the sounding position (Eq 11, interchange §4).

use crate::GeometryError;
use crate::cone::{bistatic_straight, single_apex_direction};
use crate::raytrace::{SoundSpeedProfile, trace_constant_gradient, trace_constant_gradient_with_sensitivity};
use glam::DVec3;
use serde::{Deserialize, Serialize};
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

/// Where the virtual concentric array of [`RayModel::Profile`] starts its
/// ray.
///
/// interchange §4 places both cones and the ray at the midpoint
/// `M = ½(O_tx + O_rx)` of the acoustic centres ([`RayOrigin::Midpoint`],
/// the interchange contract and the default). The cones are not
/// centred there, though: the tx cone has its apex at `O_tx`, the rx cone at
/// `O_rx`, and starting both at `M` moves the sounding by about half the
/// tx–rx separation across the beam (0.1–0.2 m on dual-head EM2040s whose
/// RX heads sit 0.38 m from the TX; see `docs/validation.md`).
/// [`RayOrigin::BistaticOffset`] starts the same ray (same launch direction
/// `u`, Snell constant and one-way time) at `M + δ` instead, with `δ` chosen
/// so that for a constant sound speed the end point satisfies the three
/// bistatic equations of interchange §4 to first order in `|d|/range`.
///
/// **Derivation.** Let `d = O_tx − O_rx`, `u` the single-apex direction
/// (`u·a_tx = sin θt`, `u·a_rx = sin θr`, `|u| = 1`), `R = c·twtt/2` and
/// `P = O + R·u` the end of a straight ray from `O`. With `e = O − O_tx`,
/// `|P − O_tx| = R + e·u + O(|e|²/R)`, so the tx equation
/// `(P − O_tx)·a_tx − |P − O_tx| sin θt` equals `e·(a_tx − (a_tx·u) u) +
/// O(|e|²/R) = e·t̂ + O(|e|²/R)`, with `t̂` the component of `a_tx` across the
/// beam. Likewise the rx equation is `(O − O_rx)·r̂ + O(|e|²/R)`,
/// `r̂ = a_rx − (a_rx·u) u`, and the range equation
/// `|P − O_tx| + |P − O_rx| − 2R = u·(2O − O_tx − O_rx) + O(|e|²/R)`.
/// With `O = M + δ` (so `O − O_tx = δ − ½d`, `O − O_rx = δ + ½d`,
/// `2O − O_tx − O_rx = 2δ`) all three first-order terms vanish when
///
/// ```text
/// t̂·δ =  ½ d·t̂
/// r̂·δ = −½ d·r̂
/// u·δ =  0
/// ```
///
/// a 3×3 system solved by Cramer's rule. Its determinant is
/// `u·(t̂ × r̂) = γ(1 − (a_tx·a_rx)²)`, `γ` the component of `u` normal to
/// the plane of the two axes: it vanishes only where the two cones are
/// tangent (the beam lies in the plane of the axes), and there `δ = 0` is
/// kept (the midpoint model). Near tangency `|δ|` grows like `|d|/γ`, as
/// the exact bistatic solution's sensitivity does (with orthogonal axes
/// `γ² = 1 − sin²θt − sin²θr`: `γ = cos θr`, 0.26 at θr = 75°, for a beam
/// not steered along track). When the centres
/// coincide `d = 0`, so `δ = 0` and the two origins give identical
/// results. The ray is then traced through the profile from `O` (its depth
/// `O_z` is where the trace starts) exactly as from `M`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RayOrigin {
    /// The midpoint `M` of the tx and rx acoustic centres (interchange §4).
    #[default]
    Midpoint,
    /// `M + δ`, consistent to first order with the exact bistatic
    /// straight-ray geometry (see the type's documentation).
    BistaticOffset,
}

impl RayOrigin {
    /// Where the ray starts for arrays `tx` and `rx` and the single-apex
    /// launch direction `u`: `M`, or `M + δ` (see [`RayOrigin`]).
    pub fn origin_m(self, tx: &ArrayPose, rx: &ArrayPose, u: DVec3) -> DVec3 {
        let mid = 0.5 * (tx.centre_m + rx.centre_m);
        match self {
            RayOrigin::Midpoint => mid,
            RayOrigin::BistaticOffset => mid + bistatic_offset(tx, rx, u),
        }
    }
}

/// `δ` of [`RayOrigin::BistaticOffset`]: the solution of `t̂·δ = ½ d·t̂`,
/// `r̂·δ = −½ d·r̂`, `u·δ = 0` (Cramer's rule; the third right-hand side is
/// zero), or zero where the determinant vanishes (tangent cones).
fn bistatic_offset(tx: &ArrayPose, rx: &ArrayPose, u: DVec3) -> DVec3 {
    let d = tx.centre_m - rx.centre_m;
    let t = tx.axis - tx.axis.dot(u) * u;
    let r = rx.axis - rx.axis.dot(u) * u;
    let r_cross_u = r.cross(u);
    let u_cross_t = u.cross(t);
    let det = t.dot(r_cross_u);
    if !(det.abs() > 1e-9) {
        return DVec3::ZERO;
    }
    let delta = (0.5 * d.dot(t) * r_cross_u - 0.5 * d.dot(r) * u_cross_t) * (1.0 / det);
    if delta.is_finite() { delta } else { DVec3::ZERO }
}

/// How sound travels.
#[derive(Debug, Clone, Copy)]
pub enum RayModel<'a> {
    /// Straight rays at one speed (exact bistatic geometry).
    Straight {
        /// Sound speed, m/s.
        sound_speed_ms: f64,
    },
    /// Constant-gradient layers from the ray origin, launched along the
    /// single-apex direction (virtual concentric array, interchange §4).
    Profile {
        /// The profile.
        profile: &'a SoundSpeedProfile,
        /// Sound speed at the arrays (which steered the beams), m/s.
        sound_speed_at_arrays_ms: f64,
        /// Where the ray starts: the midpoint of the centres (interchange
        /// §4) or the bistatic offset start.
        origin: RayOrigin,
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
/// straight rays, or the virtual-concentric-array trace through a profile
/// from the [`RayOrigin`] of the model.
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
            origin,
        } => {
            let u = single_apex_direction(tx.axis, rx.axis, sin_tx, sin_rx)?;
            let start = origin.origin_m(tx, rx, u);
            let horizontal = DVec3::new(u.x, u.y, 0.0);
            let sin_vertical = horizontal.length();
            let end = trace_constant_gradient(profile, start.z, sin_vertical / sound_speed_at_arrays_ms, 0.5 * twtt_s)?;
            Ok(profile_end(
                start,
                horizontal,
                sin_vertical,
                end.horizontal_m,
                end.depth_m,
            ))
        }
    }
}

/// The sounding at the end of a profile ray from `start` whose launch
/// direction has the horizontal part `horizontal` (length `sin_vertical`)
/// after `horizontal_m` across and at depth `depth_m`.
#[inline(always)]
fn profile_end(start: DVec3, horizontal: DVec3, sin_vertical: f64, horizontal_m: f64, depth_m: f64) -> DVec3 {
    let direction = if sin_vertical > 0.0 {
        horizontal / sin_vertical
    } else {
        DVec3::ZERO
    };
    DVec3::new(
        start.x + horizontal_m * direction.x,
        start.y + horizontal_m * direction.y,
        depth_m,
    )
}

/// How the two arrays' poses move per unit of some parameter: the rates of
/// change of each acoustic centre and each axis (level frame). Axis rates
/// must keep the axes unit (`axis·rate = 0`, as a rotation's do).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PoseTangent {
    /// d`O_tx`, m per unit.
    pub tx_centre: DVec3,
    /// d`a_tx` per unit.
    pub tx_axis: DVec3,
    /// d`O_rx`, m per unit.
    pub rx_centre: DVec3,
    /// d`a_rx` per unit.
    pub rx_axis: DVec3,
}

/// A sounding traced through a profile (the [`RayModel::Profile`] branch
/// of [`sounding_position_from_sines`], bit for bit the same position) and
/// its derivatives along each of `tangents`, or `None` for the derivatives
/// where they are not defined (a vertical launch, whose horizontal
/// direction is undefined, or tangent cones).
///
/// The chain of interchange §4's virtual-concentric-array model:
/// - the single-apex direction `u` (`u·a_tx = sin θt`, `u·a_rx = sin θr`,
///   `u·u = 1`) moves by `du` with `a_tx·du = −u·da_tx`,
///   `a_rx·du = −u·da_rx`, `u·du = 0` (Cramer's rule; the determinant is
///   `u·(a_tx × a_rx)`);
/// - the origin: `dM = ½(dO_tx + dO_rx)`, plus for the bistatic offset
///   `dδ` from differentiating its 3×3 system `N δ = b` (rows `t̂`, `r̂`, `u`):
///   `N dδ = db − dN δ` (see [`RayOrigin`]);
/// - the Snell constant `p = |u_h|/c_arrays` and the horizontal direction
///   `ĥ = u_h/|u_h|` (`u_h` the horizontal part of `u`):
///   `d|u_h| = ĥ·du_h`, `dĥ = (du_h − ĥ(ĥ·du_h))/|u_h|`;
/// - the trace end `(X, Z)` through
///   [`trace_constant_gradient_with_sensitivity`] in the start depth
///   `O_z` and `p`;
/// - `P = (O_x + X ĥ_x, O_y + X ĥ_y, Z)`.
#[allow(clippy::too_many_arguments)]
pub fn profile_sounding_with_tangents<const N: usize>(
    tx: &ArrayPose,
    rx: &ArrayPose,
    sin_tx: f64,
    sin_rx: f64,
    twtt_s: f64,
    profile: &SoundSpeedProfile,
    sound_speed_at_arrays_ms: f64,
    origin: RayOrigin,
    tangents: &[PoseTangent; N],
) -> Result<(DVec3, Option<[DVec3; N]>), GeometryError> {
    let u = single_apex_direction(tx.axis, rx.axis, sin_tx, sin_rx)?;
    let start = origin.origin_m(tx, rx, u);
    let horizontal = DVec3::new(u.x, u.y, 0.0);
    let sin_vertical = horizontal.length();
    let snell = sin_vertical / sound_speed_at_arrays_ms;
    let s = trace_constant_gradient_with_sensitivity(profile, start.z, snell, 0.5 * twtt_s)?;
    let position = profile_end(start, horizontal, sin_vertical, s.end.horizontal_m, s.end.depth_m);
    let (a, b) = (tx.axis, rx.axis);
    let (bu, ua) = (b.cross(u), u.cross(a));
    let det_u = a.dot(bu);
    if !(sin_vertical > 1e-9 && det_u.abs() > 1e-12) {
        return Ok((position, None));
    }
    let direction = horizontal / sin_vertical;
    // The bistatic offset's system, as `bistatic_offset` sets it up.
    let offset = match origin {
        RayOrigin::Midpoint => None,
        RayOrigin::BistaticOffset => {
            let d = tx.centre_m - rx.centre_m;
            let t = a - a.dot(u) * u;
            let r = b - b.dot(u) * u;
            let (ru, ut) = (r.cross(u), u.cross(t));
            let det = t.dot(ru);
            let delta = bistatic_offset(tx, rx, u);
            // Where the offset is kept at zero it does not move.
            (det.abs() > 1e-9 && delta != DVec3::ZERO).then_some((d, t, r, ru, ut, t.cross(r), det, delta))
        }
    };
    let mut out = [DVec3::ZERO; N];
    for (k, tangent) in tangents.iter().enumerate() {
        let du = (-u.dot(tangent.tx_axis) * bu - u.dot(tangent.rx_axis) * ua) * (1.0 / det_u);
        let mut d_origin = 0.5 * (tangent.tx_centre + tangent.rx_centre);
        if let Some((d, t, r, ru, ut, tr, det, delta)) = offset {
            let dd = tangent.tx_centre - tangent.rx_centre;
            let dt = tangent.tx_axis - (tangent.tx_axis.dot(u) + a.dot(du)) * u - a.dot(u) * du;
            let dr = tangent.rx_axis - (tangent.rx_axis.dot(u) + b.dot(du)) * u - b.dot(u) * du;
            let e1 = 0.5 * (dd.dot(t) + d.dot(dt)) - dt.dot(delta);
            let e2 = -0.5 * (dd.dot(r) + d.dot(dr)) - dr.dot(delta);
            let e3 = -du.dot(delta);
            d_origin += (e1 * ru + e2 * ut + e3 * tr) * (1.0 / det);
        }
        let dh = DVec3::new(du.x, du.y, 0.0);
        let d_sin_vertical = direction.dot(dh);
        let d_direction = (dh - direction * d_sin_vertical) * (1.0 / sin_vertical);
        let dp = d_sin_vertical / sound_speed_at_arrays_ms;
        let dx = s.d_horizontal_d_start * d_origin.z + s.d_horizontal_d_snell * dp;
        let dz = s.d_depth_d_start * d_origin.z + s.d_depth_d_snell * dp;
        out[k] = DVec3::new(
            d_origin.x + dx * direction.x + s.end.horizontal_m * d_direction.x,
            d_origin.y + dx * direction.y + s.end.horizontal_m * d_direction.y,
            dz,
        );
    }
    Ok((position, out.iter().all(|v| v.is_finite()).then_some(out)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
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
                origin: RayOrigin::Midpoint,
            },
        )
        .expect("ok");
        assert!((a - b).length() < 1e-9, "{a:?} {b:?}");
    }

    /// Level-frame axes of a tx array (mount `mt`) and an rx array (mount
    /// `mr`) under attitude (`r`, `p`, `h`), radians.
    fn array_axes(att: (f64, f64, f64), mt: (f64, f64, f64), mr: (f64, f64, f64)) -> (DVec3, DVec3) {
        let a = Attitude::new(att.0, att.1, att.2).r_level_from_vessel();
        let tx = wobble_frames::Mount::new(mt.0, mt.1, mt.2).r_vessel_from_array();
        let rx = wobble_frames::Mount::new(mr.0, mr.1, mr.2).r_vessel_from_array();
        (a.apply(tx.apply(DVec3::X)), a.apply(rx.apply(DVec3::Y)))
    }

    fn constant(c: f64) -> SoundSpeedProfile {
        SoundSpeedProfile::new(vec![0.0, 1000.0], vec![c, c]).expect("valid")
    }

    /// The three bistatic equations of interchange §4 at `p`.
    fn bistatic_residuals(tx: &ArrayPose, rx: &ArrayPose, beam: &BeamObservation, c: f64, p: DVec3) -> [f64; 3] {
        let (dt, dr) = (p - tx.centre_m, p - rx.centre_m);
        [
            dt.dot(tx.axis) - dt.length() * beam.tx_steer_rad.sin(),
            dr.dot(rx.axis) - dr.length() * beam.rx_steer_rad.sin(),
            dt.length() + dr.length() - c * beam.twtt_s,
        ]
    }

    proptest! {
        /// For a constant sound speed the offset-start trace satisfies the
        /// three bistatic equations of interchange §4 to first order: what
        /// is left, and its distance from the exact solution, are
        /// O(|d|²/range) (|d| ≤ 2.2 m, range 10–400 m, tilted and reversed RX
        /// heads; over 2·10⁵ random cases the constants were 0.8 and 1.3).
        #[test]
        fn offset_start_is_bistatic_to_first_order(
            r in -0.2f64..0.2, p in -0.1f64..0.1, h in -3.2f64..3.2,
            mt_p in -0.05f64..0.05, mt_h in -0.05f64..0.05,
            mr_r in -0.7f64..0.7, mr_p in -0.05f64..0.05, reversed in proptest::bool::ANY,
            dx in -1.5f64..1.5, dy in -1.5f64..1.5, dz in -0.3f64..0.3,
            range in 10.0f64..400.0, st in -0.15f64..0.15, sr in -1.1f64..1.1,
        ) {
            let (a_tx, a_rx) = array_axes(
                (r, p, h),
                (0.0, mt_p, mt_h),
                (mr_r, mr_p, if reversed { std::f64::consts::PI } else { 0.0 }),
            );
            let c = 1500.0;
            let d = DVec3::new(dx, dy, dz);
            let tx = ArrayPose { centre_m: DVec3::new(3.0, -1.0, 2.0), axis: a_tx };
            let rx = ArrayPose { centre_m: tx.centre_m - d, axis: a_rx };
            let beam = BeamObservation { tx_steer_rad: st, rx_steer_rad: sr, twtt_s: 2.0 * range / c };
            let u = single_apex_direction(a_tx, a_rx, st.sin(), sr.sin());
            prop_assume!(u.as_ref().is_ok_and(|u| u.z > 0.2));
            let prof = constant(c);
            let offset = RayModel::Profile { profile: &prof, sound_speed_at_arrays_ms: c, origin: RayOrigin::BistaticOffset };
            let p_offset = sounding_position(&tx, &rx, &beam, &offset).expect("traces");
            let exact = bistatic_straight(tx.centre_m, a_tx, st.sin(), rx.centre_m, a_rx, sr.sin(), c * beam.twtt_s)
                .expect("converges");
            let second_order = d.length_squared() / range;
            let residual = bistatic_residuals(&tx, &rx, &beam, c, p_offset);
            for f in residual {
                prop_assert!(f.abs() <= 2.0 * second_order + 1e-9, "{residual:?} vs {second_order}");
            }
            prop_assert!((p_offset - exact).length() <= 3.0 * second_order + 1e-9,
                "{p_offset:?} {exact:?} {second_order}");
        }

        /// With coincident centres the offset start is the midpoint model,
        /// bit for bit, through any profile.
        #[test]
        fn coincident_centres_give_the_midpoint_model_exactly(
            r in -0.2f64..0.2, p in -0.1f64..0.1, h in -3.2f64..3.2, mr_r in -0.7f64..0.7,
            st in -0.15f64..0.15, sr in -1.1f64..1.1, twtt in 0.01f64..0.3,
        ) {
            let (a_tx, a_rx) = array_axes((r, p, h), (0.0, 0.0, 0.0), (mr_r, 0.0, 0.0));
            let o = DVec3::new(1.0, 2.0, 3.0);
            let tx = ArrayPose { centre_m: o, axis: a_tx };
            let rx = ArrayPose { centre_m: o, axis: a_rx };
            let beam = BeamObservation { tx_steer_rad: st, rx_steer_rad: sr, twtt_s: twtt };
            let prof = layered();
            let model = |origin| RayModel::Profile { profile: &prof, sound_speed_at_arrays_ms: 1505.0, origin };
            let a = sounding_position(&tx, &rx, &beam, &model(RayOrigin::Midpoint));
            let b = sounding_position(&tx, &rx, &beam, &model(RayOrigin::BistaticOffset));
            prop_assert_eq!(a, b);
        }
    }

    fn layered() -> SoundSpeedProfile {
        SoundSpeedProfile::new(
            vec![2.0, 5.0, 10.0, 30.0, 120.0, 400.0],
            vec![1510.0, 1508.0, 1500.0, 1490.0, 1492.0, 1488.0],
        )
        .expect("valid")
    }

    /// A dual-head EM2040 at 15 m (RX head 0.38 m to starboard of the TX,
    /// tilted 35°): the midpoint start is off by decimetres — about half the
    /// separation across the beam — the offset start by millimetres.
    #[test]
    fn offset_start_removes_the_half_separation_error() {
        let (a_tx, a_rx) = array_axes((0.02, 0.01, 0.5), (0.0, 0.0, 0.0), (0.62, 0.0, 0.0));
        let tx = ArrayPose {
            centre_m: DVec3::new(0.0, 0.0, 4.0),
            axis: a_tx,
        };
        let shift = Attitude::new(0.02, 0.01, 0.5)
            .r_level_from_vessel()
            .apply(DVec3::new(0.0, 0.38, 0.05));
        let rx = ArrayPose {
            centre_m: tx.centre_m + shift,
            axis: a_rx,
        };
        let c = 1498.0;
        let prof = constant(c);
        // Beams 2°–62° from the vertical (rx steering relative to the
        // 35°-tilted head).
        for sr in [-0.45f64, -0.2, 0.0, 0.3, 0.6] {
            let u = single_apex_direction(a_tx, a_rx, 0.0, sr.sin()).expect("meet");
            assert!(u.z > 0.25, "{sr}: {u:?}");
            let beam = BeamObservation {
                tx_steer_rad: 0.0,
                rx_steer_rad: sr,
                twtt_s: 0.02 / sr.cos().max(0.3),
            };
            let exact = sounding_position(&tx, &rx, &beam, &RayModel::Straight { sound_speed_ms: c }).expect("ok");
            let model = |origin| RayModel::Profile {
                profile: &prof,
                sound_speed_at_arrays_ms: c,
                origin,
            };
            let mid = sounding_position(&tx, &rx, &beam, &model(RayOrigin::Midpoint)).expect("ok");
            let off = sounding_position(&tx, &rx, &beam, &model(RayOrigin::BistaticOffset)).expect("ok");
            assert!((off - exact).length() < 0.005, "{sr}: {off:?} vs {exact:?}");
            assert!((mid - exact).length() > 0.1, "{sr}: {mid:?} vs {exact:?}");
        }
    }

    /// Tangent cones (the beam in the plane of the two axes, here a tilted
    /// RX head steered to its end-fire direction): the determinant is zero,
    /// `δ = 0` is kept and the result is the midpoint model's, no panic.
    #[test]
    fn tangent_cones_fall_back_to_the_midpoint() {
        let a_rx = DVec3::new(0.0, 0.6, 0.8).normalize();
        let tx = ArrayPose {
            centre_m: DVec3::new(0.0, 0.0, 2.0),
            axis: DVec3::X,
        };
        let rx = ArrayPose {
            centre_m: DVec3::new(-0.7, 0.3, 2.1),
            axis: a_rx,
        };
        let u = single_apex_direction(tx.axis, rx.axis, 0.0, 1.0).expect("tangent but downward");
        assert!((u - a_rx).length() < 1e-12);
        assert_eq!(bistatic_offset(&tx, &rx, u), DVec3::ZERO);
        let beam = BeamObservation {
            tx_steer_rad: 0.0,
            rx_steer_rad: std::f64::consts::FRAC_PI_2,
            twtt_s: 0.04,
        };
        let prof = layered();
        let model = |origin| RayModel::Profile {
            profile: &prof,
            sound_speed_at_arrays_ms: 1505.0,
            origin,
        };
        let a = sounding_position(&tx, &rx, &beam, &model(RayOrigin::Midpoint));
        let b = sounding_position(&tx, &rx, &beam, &model(RayOrigin::BistaticOffset));
        assert_eq!(a, b);
        // Nearly tangent: a finite answer or a typed error, never a panic.
        for sr in [1.0 - 1e-12, 1.0 - 1e-9, 1.0 - 1e-6] {
            let beam = BeamObservation {
                rx_steer_rad: f64::asin(sr),
                ..beam
            };
            if let Ok(p) = sounding_position(&tx, &rx, &beam, &model(RayOrigin::BistaticOffset)) {
                assert!(p.is_finite());
            }
        }
    }

    proptest! {
        /// The tangents of a profile sounding equal central differences of
        /// [`sounding_position_from_sines`] along random pose motions
        /// (translations of both centres, rotations of both axes), for both
        /// origins, and the position is that function's, bit for bit.
        #[test]
        fn profile_tangents_match_differences(
            r in -0.2f64..0.2, p in -0.1f64..0.1, h in -3.2f64..3.2, mr_r in -0.7f64..0.7,
            dx in -0.5f64..0.5, dy in -0.5f64..0.5, dz in -0.2f64..0.2,
            st in -0.15f64..0.15, sr in -1.0f64..1.0, twtt in 0.01f64..0.1,
            w in proptest::array::uniform12(-1.0f64..1.0), offset in proptest::bool::ANY,
        ) {
            let (a_tx, a_rx) = array_axes((r, p, h), (0.0, 0.0, 0.0), (mr_r, 0.0, 0.0));
            let tx = ArrayPose { centre_m: DVec3::new(1.0, 2.0, 3.0), axis: a_tx };
            let rx = ArrayPose { centre_m: DVec3::new(1.0 + dx, 2.0 + dy, 3.0 + dz), axis: a_rx };
            let u = single_apex_direction(a_tx, a_rx, st.sin(), sr.sin());
            prop_assume!(u.as_ref().is_ok_and(|u| u.z > 0.3 && u.truncate().length() > 0.05));
            let prof = layered();
            let origin = if offset { RayOrigin::BistaticOffset } else { RayOrigin::Midpoint };
            let c0 = 1505.0;
            let v = |i: usize| DVec3::new(w[i], w[i + 1], w[i + 2]);
            let (omega_tx, omega_rx) = (v(6), v(9));
            let tangent = PoseTangent {
                tx_centre: v(0),
                tx_axis: omega_tx.cross(a_tx),
                rx_centre: v(3),
                rx_axis: omega_rx.cross(a_rx),
            };
            let (position, tangents) = profile_sounding_with_tangents(
                &tx, &rx, st.sin(), sr.sin(), twtt, &prof, c0, origin, &[tangent],
            ).expect("traces");
            let model = RayModel::Profile { profile: &prof, sound_speed_at_arrays_ms: c0, origin };
            prop_assert_eq!(position, sounding_position_from_sines(&tx, &rx, st.sin(), sr.sin(), twtt, &model).expect("traces"));
            let moved = |step: f64| {
                let turn = |omega: DVec3, axis: DVec3| if omega.length() > 0.0 {
                    glam::DQuat::from_axis_angle(omega.normalize(), step * omega.length()) * axis
                } else {
                    axis
                };
                let tx = ArrayPose { centre_m: tx.centre_m + step * tangent.tx_centre, axis: turn(omega_tx, a_tx) };
                let rx = ArrayPose { centre_m: rx.centre_m + step * tangent.rx_centre, axis: turn(omega_rx, a_rx) };
                sounding_position_from_sines(&tx, &rx, st.sin(), sr.sin(), twtt, &model)
            };
            let hstep = 1e-6;
            let (Ok(plus), Ok(minus)) = (moved(hstep), moved(-hstep)) else {
                return Ok(());
            };
            // A start depth crossing a profile point within the step has a
            // one-sided derivative: skip such cases.
            let start = origin.origin_m(&tx, &rx, u.expect("meets"));
            prop_assume!(prof.depths_m().iter().all(|d| (d - start.z).abs() > 1e-3));
            let fd = (plus - minus) / (2.0 * hstep);
            let exact = tangents.expect("defined")[0];
            prop_assert!((exact - fd).length() <= 1e-5 * (1.0 + fd.length()), "{exact:?} vs {fd:?}");
        }
    }

    /// The default is the interchange contract's midpoint.
    #[test]
    fn midpoint_origin_is_the_default() {
        assert_eq!(RayOrigin::default(), RayOrigin::Midpoint);
    }
}
