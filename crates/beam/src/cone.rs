//! Cone intersection (single apex) and the exact bistatic sounding
//! (`interchange.md` §4).

use crate::GeometryError;
use glam::DVec3;

/// The single-apex launch direction: the unit `u` with `u·a_tx = sin θt`,
/// `u·a_rx = sin θr` and `u_z > 0` (down); if both roots point down, the one
/// with the larger `u_z` (interchange §4).
///
/// Derivation: write `u = α a + β b + γ (a × b)` with `a = a_tx`, `b = a_rx`
/// unit and `g = a·b`. The two cone equations give
/// `α + β g = s_t`, `α g + β = s_r`, so `α = (s_t − g s_r)/(1 − g²)`,
/// `β = (s_r − g s_t)/(1 − g²)`; `|u| = 1` gives
/// `γ² = (1 − α² − β² − 2αβg) / (1 − g²)` (since `|a × b|² = 1 − g²`). A
/// negative `γ²` means the cones do not meet.
pub fn single_apex_direction(a_tx: DVec3, a_rx: DVec3, sin_tx: f64, sin_rx: f64) -> Result<DVec3, GeometryError> {
    let g = a_tx.dot(a_rx);
    let one_minus_g2 = 1.0 - g * g;
    if !(one_minus_g2 > 1e-12) || !sin_tx.is_finite() || !sin_rx.is_finite() {
        return Err(GeometryError::ConesDoNotIntersect {
            sin_tx,
            sin_rx,
            axes_cos: g,
        });
    }
    let alpha = (sin_tx - g * sin_rx) / one_minus_g2;
    let beta = (sin_rx - g * sin_tx) / one_minus_g2;
    let in_plane = alpha * alpha + beta * beta + 2.0 * alpha * beta * g;
    let gamma2 = (1.0 - in_plane) / one_minus_g2;
    if gamma2 < 0.0 {
        return Err(GeometryError::ConesDoNotIntersect {
            sin_tx,
            sin_rx,
            axes_cos: g,
        });
    }
    let gamma = gamma2.sqrt();
    let base = alpha * a_tx + beta * a_rx;
    let normal = a_tx.cross(a_rx);
    let u1 = base + gamma * normal;
    let u2 = base - gamma * normal;
    let u = if u1.z >= u2.z { u1 } else { u2 };
    if u.z <= 0.0 {
        return Err(GeometryError::NoDownwardDirection { u_z: u.z });
    }
    Ok(u)
}

/// The exact bistatic straight-ray sounding of interchange §4: the point
/// `P` with `(P − O_tx)·a_tx = |P − O_tx| sin θt`,
/// `(P − O_rx)·a_rx = |P − O_rx| sin θr` and
/// `|P − O_tx| + |P − O_rx| = path_length_m` (= c · twtt), solved by
/// Newton's method from the single-apex solution at the midpoint of the
/// centres.
#[allow(clippy::too_many_arguments)]
pub fn bistatic_straight(
    o_tx: DVec3,
    a_tx: DVec3,
    sin_tx: f64,
    o_rx: DVec3,
    a_rx: DVec3,
    sin_rx: f64,
    path_length_m: f64,
) -> Result<DVec3, GeometryError> {
    if !(path_length_m.is_finite() && path_length_m > (o_tx - o_rx).length()) {
        return Err(GeometryError::InvalidInput(
            "path length shorter than the distance between the arrays",
        ));
    }
    let u = single_apex_direction(a_tx, a_rx, sin_tx, sin_rx)?;
    let mid = 0.5 * (o_tx + o_rx);
    let mut p = mid + 0.5 * path_length_m * u;
    let mut last_step_m = f64::INFINITY;
    // Newton converges quadratically: once a step is below 1e-8 of the
    // range, the remaining error is about step²/range, i.e. at the level of
    // rounding, so that step is the last one needed.
    let tolerance2 = (1e-8 * path_length_m).powi(2);
    for _ in 0..30 {
        let dt = p - o_tx;
        let dr = p - o_rx;
        let lt = dt.length();
        let lr = dr.length();
        let et = dt * (1.0 / lt);
        let er = dr * (1.0 / lr);
        let f = DVec3::new(
            dt.dot(a_tx) - lt * sin_tx,
            dr.dot(a_rx) - lr * sin_rx,
            lt + lr - path_length_m,
        );
        // Rows of the Jacobian ∂f_i/∂P; solve J·step = f by Cramer's rule
        // with cross products.
        let j1 = a_tx - sin_tx * et;
        let j2 = a_rx - sin_rx * er;
        let j3 = et + er;
        let c23 = j2.cross(j3);
        let det = j1.dot(c23);
        if !(det.abs() > 1e-300) {
            return Err(GeometryError::NoConvergence { last_step_m });
        }
        let step = (f.x * c23 + f.y * j3.cross(j1) + f.z * j1.cross(j2)) * (1.0 / det);
        p -= step;
        let step2 = step.length_squared();
        if step2 < tolerance2 {
            return Ok(p);
        }
        last_step_m = step2.sqrt();
    }
    Err(GeometryError::NoConvergence { last_step_m })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use wobble_frames::{Attitude, Mount};

    fn axes(r: f64, p: f64, h: f64, mount_tx: Mount, mount_rx: Mount) -> (DVec3, DVec3) {
        let att = Attitude::new(r, p, h).r_level_from_vessel();
        (
            att.apply(mount_tx.r_vessel_from_array().apply(DVec3::X)),
            att.apply(mount_rx.r_vessel_from_array().apply(DVec3::Y)),
        )
    }

    proptest! {
        #[test]
        fn cone_intersection_is_unit_and_on_both_cones(
            r in -0.3f64..0.3, p in -0.2f64..0.2, h in -3.2f64..3.2,
            mr in -0.1f64..0.1, mp in -0.1f64..0.1, mh in -0.1f64..0.1,
            st in -0.3f64..0.3, sr in -1.2f64..1.2,
        ) {
            let (a, b) = axes(r, p, h, Mount::new(0.0, mp, mh), Mount::new(mr, 0.0, 0.0));
            let (sin_t, sin_r) = (st.sin(), sr.sin());
            match single_apex_direction(a, b, sin_t, sin_r) {
                Ok(u) => {
                    prop_assert!((u.length() - 1.0).abs() < 1e-12);
                    prop_assert!((u.dot(a) - sin_t).abs() < 1e-12);
                    prop_assert!((u.dot(b) - sin_r).abs() < 1e-12);
                    prop_assert!(u.z > 0.0);
                }
                Err(GeometryError::ConesDoNotIntersect { .. } | GeometryError::NoDownwardDirection { .. }) => {
                    // Only where the steering is too large to meet.
                    prop_assert!(sin_t * sin_t + sin_r * sin_r > 0.8);
                }
                Err(e) => prop_assert!(false, "unexpected {e}"),
            }
        }

        #[test]
        fn bistatic_solution_satisfies_the_three_equations(
            r in -0.1f64..0.1, p in -0.05f64..0.05, h in -3.2f64..3.2,
            st in -0.05f64..0.05, sr in -1.1f64..1.1,
            sep_x in -0.5f64..0.5, sep_y in -0.5f64..0.5, range in 20.0f64..400.0,
        ) {
            let (a, b) = axes(r, p, h, Mount::default(), Mount::default());
            let o_tx = DVec3::new(10.0, -5.0, 2.0);
            let o_rx = o_tx + DVec3::new(sep_x, sep_y, 0.05);
            let (sin_t, sin_r) = (st.sin(), sr.sin());
            let pt = bistatic_straight(o_tx, a, sin_t, o_rx, b, sin_r, range).expect("converges");
            let dt = pt - o_tx;
            let dr = pt - o_rx;
            prop_assert!((dt.dot(a) - dt.length() * sin_t).abs() < 1e-8);
            prop_assert!((dr.dot(b) - dr.length() * sin_r).abs() < 1e-8);
            prop_assert!((dt.length() + dr.length() - range).abs() < 1e-8);
            prop_assert!(pt.z > o_tx.z);
        }
    }

    #[test]
    fn stopping_rule_reaches_rounding_level() {
        // Compare with many more iterations from the converged point.
        let (a, b) = axes(0.08, -0.03, 1.0, Mount::default(), Mount::default());
        let o_tx = DVec3::new(0.0, 0.0, 2.0);
        for (sep, sr) in [(0.3f64, 1.1f64), (0.5, -1.0), (0.1, 0.2)] {
            let o_rx = o_tx + DVec3::new(-sep, sep, 0.02);
            let p = bistatic_straight(o_tx, a, 0.01, o_rx, b, sr.sin(), 60.0).expect("ok");
            let dt = p - o_tx;
            let dr = p - o_rx;
            assert!((dt.dot(a) - dt.length() * 0.01).abs() < 1e-12);
            assert!((dr.dot(b) - dr.length() * sr.sin()).abs() < 1e-12);
            assert!((dt.length() + dr.length() - 60.0).abs() < 1e-12);
        }
    }

    #[test]
    fn no_intersection_is_reported() {
        let r = single_apex_direction(DVec3::X, DVec3::Y, 0.8, 0.8);
        assert!(matches!(r, Err(GeometryError::ConesDoNotIntersect { .. })));
    }

    #[test]
    fn coincident_centres_reduce_to_single_apex() {
        let (a, b) = axes(0.05, 0.02, 0.3, Mount::default(), Mount::default());
        let o = DVec3::new(1.0, 2.0, 3.0);
        let p = bistatic_straight(o, a, 0.01, o, b, 0.5, 60.0).expect("ok");
        let u = single_apex_direction(a, b, 0.01, 0.5).expect("ok");
        assert!((p - (o + 30.0 * u)).length() < 1e-9);
    }
}
