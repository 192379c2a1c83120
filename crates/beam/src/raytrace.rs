//! Ray tracing for a one-way travel time: straight rays and constant-gradient
//! layers through a sound-speed profile (Snell's law).

use crate::GeometryError;
use serde::{Deserialize, Serialize};

/// A sound-speed profile: depths (m below the static waterline, strictly
/// increasing) and speeds (m/s, positive). Constant above the first and below
/// the last point; linear (constant gradient) between points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SoundSpeedProfile {
    depth_m: Vec<f64>,
    speed_ms: Vec<f64>,
}

/// Where a traced ray ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayEnd {
    /// Horizontal distance travelled, m.
    pub horizontal_m: f64,
    /// Depth reached, m.
    pub depth_m: f64,
}

impl SoundSpeedProfile {
    /// Validates a profile: at least one point, finite, depths strictly
    /// increasing, speeds in (0, 10000) m/s.
    pub fn new(depth_m: Vec<f64>, speed_ms: Vec<f64>) -> Result<Self, GeometryError> {
        if depth_m.is_empty() || depth_m.len() != speed_ms.len() {
            return Err(GeometryError::InvalidProfile(format!(
                "{} depths and {} speeds",
                depth_m.len(),
                speed_ms.len()
            )));
        }
        for i in 0..depth_m.len() {
            if !depth_m[i].is_finite() || !(speed_ms[i] > 0.0 && speed_ms[i] < 10_000.0) {
                return Err(GeometryError::InvalidProfile(format!(
                    "point {i} is not finite or not a sound speed"
                )));
            }
            if i > 0 && depth_m[i] <= depth_m[i - 1] {
                return Err(GeometryError::InvalidProfile(format!(
                    "depth {} m at point {i} does not increase",
                    depth_m[i]
                )));
            }
        }
        Ok(Self { depth_m, speed_ms })
    }
    /// Depths, m.
    pub fn depths_m(&self) -> &[f64] {
        &self.depth_m
    }
    /// Speeds, m/s.
    pub fn speeds_ms(&self) -> &[f64] {
        &self.speed_ms
    }
    /// Sound speed at `depth_m` (constant outside the profile).
    pub fn speed_at(&self, depth_m: f64) -> f64 {
        let n = self.depth_m.len();
        if depth_m <= self.depth_m[0] {
            return self.speed_ms[0];
        }
        if depth_m >= self.depth_m[n - 1] {
            return self.speed_ms[n - 1];
        }
        let i = self.depth_m.partition_point(|&d| d <= depth_m) - 1;
        let w = (depth_m - self.depth_m[i]) / (self.depth_m[i + 1] - self.depth_m[i]);
        self.speed_ms[i] + w * (self.speed_ms[i + 1] - self.speed_ms[i])
    }
}

/// A straight ray from depth `start_depth_m` with `cos_from_vertical` (the
/// launch direction's vertical component) for `one_way_time_s` at
/// `sound_speed_ms`.
pub fn trace_straight(start_depth_m: f64, cos_from_vertical: f64, one_way_time_s: f64, sound_speed_ms: f64) -> RayEnd {
    let range = sound_speed_ms * one_way_time_s;
    let sin = (1.0 - cos_from_vertical * cos_from_vertical).max(0.0).sqrt();
    RayEnd {
        horizontal_m: range * sin,
        depth_m: start_depth_m + range * cos_from_vertical,
    }
}

/// Traces a downgoing ray through constant-gradient layers for
/// `one_way_time_s`. `snell_constant` is `sin(launch angle from vertical) /
/// c_arrays` (s/m); interchange §4 takes the speed at the arrays, which
/// steered the beams. In each layer with gradient `g` the ray is a circular
/// arc:
/// time `t = (1/g)·ln[(c_b/c_a)·(1 + cos β_a)/(1 + cos β_b)]`,
/// horizontal `x = (cos β_a − cos β_b)/(p g) = p (c_b² − c_a²)/(g (cos β_a + cos β_b))`
/// (the second form is stable as `p → 0`), `cos β = √(1 − p²c²)`. Within the
/// last layer the end speed for a remaining time τ is, exactly,
/// `c = 2K/(1 + K²p²)` with `K = e^{gτ} c_a/(1 + cos β_a)`. All three are
/// evaluated in forms without cancellation (log1p, expm1, depth
/// differences instead of speed differences divided by g), so that weak
/// gradients lose no accuracy.
pub fn trace_constant_gradient(
    profile: &SoundSpeedProfile,
    start_depth_m: f64,
    snell_constant: f64,
    one_way_time_s: f64,
) -> Result<RayEnd, GeometryError> {
    if !(start_depth_m.is_finite() && snell_constant.is_finite() && one_way_time_s.is_finite() && one_way_time_s >= 0.0)
    {
        return Err(GeometryError::InvalidInput("non-finite ray input"));
    }
    let p = snell_constant.abs();
    let depths = &profile.depth_m;
    let speeds = &profile.speed_ms;
    let n = depths.len();
    let mut z = start_depth_m;
    let mut c = profile.speed_at(z);
    let mut x = 0.0;
    let mut remaining = one_way_time_s;
    // Index of the next profile point strictly below z.
    let mut next = depths.partition_point(|&d| d <= z);
    loop {
        let cos_a2 = 1.0 - p * p * c * c;
        if cos_a2 <= 0.0 {
            return Err(GeometryError::RayTurned { depth_m: z });
        }
        let cos_a = cos_a2.sqrt();
        // Layer bottom and its speed; a layer with no bottom is constant.
        let (bottom, c_b, gradient) = if next >= n {
            (f64::INFINITY, c, 0.0)
        } else if next == 0 {
            (depths[0], speeds[0], 0.0)
        } else {
            let g = (speeds[next] - speeds[next - 1]) / (depths[next] - depths[next - 1]);
            (depths[next], speeds[next], g)
        };
        if gradient.abs() < 1e-12 {
            let vertical_speed = c * cos_a;
            let dz = bottom - z;
            let t_layer = dz / vertical_speed;
            if t_layer >= remaining {
                let dz = remaining * vertical_speed;
                return Ok(RayEnd {
                    horizontal_m: x + remaining * c * c * p,
                    depth_m: z + dz,
                });
            }
            x += dz * p * c / cos_a;
            remaining -= t_layer;
        } else {
            let cos_b2 = 1.0 - p * p * c_b * c_b;
            if cos_b2 <= 0.0 {
                // The ray turns inside this layer; if the time runs out
                // before it turns we could still end, but a bottom-detect
                // beam never does that: report it.
                return Err(GeometryError::RayTurned { depth_m: z });
            }
            let cos_b = cos_b2.sqrt();
            let dz_layer = bottom - z;
            // t = ln[(c_b/c)(1 + cos_a)/(1 + cos_b)]/g written without
            // cancellation: the ratio is 1 + q with
            // q = (c_b − c)·B/(c(1 + cos_b)), B = (1 + cos_a) + c p²(c_b + c)/(cos_a + cos_b),
            // and (c_b − c)/g is the layer thickness.
            let b = (1.0 + cos_a) + c * p * p * (c_b + c) / (cos_a + cos_b);
            let q = (c_b - c) * b / (c * (1.0 + cos_b));
            let t_layer = dz_layer * b / (c * (1.0 + cos_b)) * ln_1p_over_x(q);
            if t_layer >= remaining {
                // The speed reached after τ is c_end = 2K/(1 + K²p²),
                // K = e^{gτ} c/(1 + cos_a); with u = e^{gτ}, A = 1 + cos_a:
                // c_end − c = c (u − 1)(A(u + 1) − 2u)/(A + u²(2 − A)), so
                // dz = c · (e^{gτ} − 1)/g · (A(u + 1) − 2u)/(A + u²(2 − A)).
                let gt = gradient * remaining;
                let u = gt.exp();
                let a = 1.0 + cos_a;
                let dz = c * expm1_over_g(gradient, remaining) * (a * (u + 1.0) - 2.0 * u) / (a + u * u * (2.0 - a));
                let c_end = c + gradient * dz;
                let cos_end = (1.0 - p * p * c_end * c_end).max(0.0).sqrt();
                return Ok(RayEnd {
                    horizontal_m: x + p * dz * (c_end + c) / (cos_a + cos_end),
                    depth_m: z + dz,
                });
            }
            x += p * dz_layer * (c_b + c) / (cos_a + cos_b);
            remaining -= t_layer;
        }
        z = bottom;
        c = c_b;
        next += 1;
    }
}

/// `ln(1 + x)/x`, accurate near 0.
fn ln_1p_over_x(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 - 0.5 * x } else { x.ln_1p() / x }
}

/// `(e^{gτ} − 1)/g`, accurate as g → 0.
fn expm1_over_g(g: f64, tau: f64) -> f64 {
    let gt = g * tau;
    if gt.abs() < 1e-8 {
        tau * (1.0 + 0.5 * gt)
    } else {
        gt.exp_m1() / g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// RK4 integration of the ray equations dx/dt = c² p, dz/dt = c √(1 − p²c²).
    fn integrate(profile: &SoundSpeedProfile, z0: f64, p: f64, time: f64) -> RayEnd {
        let steps = 20_000;
        let h = time / steps as f64;
        let f = |z: f64| {
            let c = profile.speed_at(z);
            (c * c * p, c * (1.0 - p * p * c * c).max(0.0).sqrt())
        };
        let (mut x, mut z) = (0.0, z0);
        for _ in 0..steps {
            let k1 = f(z);
            let k2 = f(z + 0.5 * h * k1.1);
            let k3 = f(z + 0.5 * h * k2.1);
            let k4 = f(z + h * k3.1);
            x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            z += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        RayEnd {
            horizontal_m: x,
            depth_m: z,
        }
    }

    fn profile() -> SoundSpeedProfile {
        SoundSpeedProfile::new(
            vec![2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0],
            vec![1510.0, 1508.0, 1500.0, 1496.0, 1490.0, 1492.0, 1488.0],
        )
        .expect("valid")
    }

    proptest! {
        #[test]
        fn straight_equals_constant_profile(z0 in 0.0f64..10.0, angle in 0.0f64..1.2, time in 0.001f64..0.2) {
            let c = 1500.0;
            let constant = SoundSpeedProfile::new(vec![0.0, 50.0, 300.0], vec![c, c, c]).expect("valid");
            let p = angle.sin() / c;
            let a = trace_constant_gradient(&constant, z0, p, time).expect("traces");
            let b = trace_straight(z0, angle.cos(), time, c);
            prop_assert!((a.depth_m - b.depth_m).abs() < 1e-9);
            prop_assert!((a.horizontal_m - b.horizontal_m).abs() < 1e-9);
        }

        #[test]
        fn constant_gradient_matches_numerical_integration(z0 in 0.0f64..8.0, angle in 0.0f64..1.1, time in 0.005f64..0.1) {
            let prof = profile();
            let p = angle.sin() / prof.speed_at(z0);
            let a = trace_constant_gradient(&prof, z0, p, time).expect("traces");
            let b = integrate(&prof, z0, p, time);
            prop_assert!((a.depth_m - b.depth_m).abs() < 2e-4, "{a:?} {b:?}");
            prop_assert!((a.horizontal_m - b.horizontal_m).abs() < 2e-4, "{a:?} {b:?}");
        }
    }

    #[test]
    fn vertical_ray_in_a_gradient() {
        let prof = SoundSpeedProfile::new(vec![0.0, 100.0], vec![1500.0, 1510.0]).expect("valid");
        let end = trace_constant_gradient(&prof, 0.0, 0.0, 0.05).expect("traces");
        let b = integrate(&prof, 0.0, 0.0, 0.05);
        assert!(end.horizontal_m.abs() < 1e-12);
        assert!((end.depth_m - b.depth_m).abs() < 1e-6);
    }

    #[test]
    fn invalid_profiles_are_rejected() {
        assert!(SoundSpeedProfile::new(vec![], vec![]).is_err());
        assert!(SoundSpeedProfile::new(vec![1.0, 1.0], vec![1500.0, 1500.0]).is_err());
        assert!(SoundSpeedProfile::new(vec![1.0], vec![f64::NAN]).is_err());
    }

    #[test]
    fn turning_ray_is_reported() {
        let prof = SoundSpeedProfile::new(vec![0.0, 10.0], vec![1500.0, 1600.0]).expect("valid");
        let p = 0.95 / 1500.0;
        assert!(matches!(
            trace_constant_gradient(&prof, 0.0, p, 1.0),
            Err(GeometryError::RayTurned { .. })
        ));
    }
}
