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
    trace::<false>(profile, start_depth_m, snell_constant, one_way_time_s).map(|(end, _)| end)
}

/// A traced ray's end and how it moves with the start depth `z₀` and the
/// Snell constant `p` at a fixed one-way time (see
/// [`trace_constant_gradient_with_sensitivity`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaySensitivity {
    /// The end, bit for bit what [`trace_constant_gradient`] gives.
    pub end: RayEnd,
    /// ∂(horizontal distance)/∂z₀.
    pub d_horizontal_d_start: f64,
    /// ∂(horizontal distance)/∂p, m²/s.
    pub d_horizontal_d_snell: f64,
    /// ∂(end depth)/∂z₀.
    pub d_depth_d_start: f64,
    /// ∂(end depth)/∂p, m²/s.
    pub d_depth_d_snell: f64,
}

/// [`trace_constant_gradient`] and the end's partial derivatives with
/// respect to the start depth `z₀` and the Snell constant `p` at fixed
/// one-way time `τ` (interchange §4's trace, differentiated).
///
/// **Derivation.** Along a downgoing ray `dt/dz = 1/(c cos β)` and
/// `dx/dz = p c/cos β`, `cos β = √(1 − p²c²)`, so the end depth `Z` solves
/// `τ = ∫_{z₀}^{Z} dz/(c cos β)` and `X = ∫_{z₀}^{Z} p c/cos β dz`.
/// Differentiating under the integral, `∂/∂p [1/(c cos β)] = p c/cos³β` and
/// `∂/∂p [p c/cos β] = c/cos³β`, both multiples of one integral
/// `I = ∫_{z₀}^{Z} c/cos³β dz`. Implicit differentiation of the time
/// equation (`c₀, cos β₀` at the start, `c_Z, cos β_Z` at the end) gives
///
/// ```text
/// ∂Z/∂z₀ = c_Z cos β_Z / (c₀ cos β₀)        ∂Z/∂p = −c_Z cos β_Z · p I
/// ∂X/∂z₀ = p (c_Z² − c₀²) / (c₀ cos β₀)      ∂X/∂p = I cos²β_Z
/// ```
///
/// In a layer of constant gradient `g` (`dz = dc/g`),
/// `∫ c (1 − p²c²)^{−3/2} dc = (1 − p²c²)^{−1/2}/p²`, so the layer adds
/// `(1/cos β_b − 1/cos β_a)/(g p²) = Δz (c_a + c_b)/((cos β_a + cos β_b) cos β_a cos β_b)`
/// to `I` (the second form, with `Δz` the layer's thickness, has no
/// cancellation and holds for `g → 0` and `p → 0`). With a constant speed
/// it reduces to the straight ray's `∂Z/∂p = −c³τp/cos β`, `∂X/∂p = c²τ`.
/// The derivatives hold where the ray does not turn; across a profile
/// point (a kink of `c(z)`) they are one-sided.
pub fn trace_constant_gradient_with_sensitivity(
    profile: &SoundSpeedProfile,
    start_depth_m: f64,
    snell_constant: f64,
    one_way_time_s: f64,
) -> Result<RaySensitivity, GeometryError> {
    let (end, s) = trace::<true>(profile, start_depth_m, snell_constant, one_way_time_s)?;
    let p = snell_constant.abs();
    Ok(RaySensitivity {
        end,
        d_horizontal_d_start: p * (s.c_end - s.c_start) * (s.c_end + s.c_start) / (s.c_start * s.cos_start),
        d_horizontal_d_snell: s.integral * s.cos_end * s.cos_end,
        d_depth_d_start: s.c_end * s.cos_end / (s.c_start * s.cos_start),
        d_depth_d_snell: -s.c_end * s.cos_end * p * s.integral,
    })
}

/// What [`trace`] gathers for the sensitivities: the speed and cos β at
/// both ends and `I = ∫ c/cos³β dz`.
#[derive(Debug, Clone, Copy, Default)]
struct Gathered {
    c_start: f64,
    cos_start: f64,
    c_end: f64,
    cos_end: f64,
    integral: f64,
}

/// The trace of [`trace_constant_gradient`]; with `SENSITIVITY`, also what
/// the derivatives need (the end's arithmetic is the same either way).
#[inline(always)]
fn trace<const SENSITIVITY: bool>(
    profile: &SoundSpeedProfile,
    start_depth_m: f64,
    snell_constant: f64,
    one_way_time_s: f64,
) -> Result<(RayEnd, Gathered), GeometryError> {
    let mut gathered = Gathered::default();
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
    let mut first = true;
    loop {
        let cos_a2 = 1.0 - p * p * c * c;
        if cos_a2 <= 0.0 {
            return Err(GeometryError::RayTurned { depth_m: z });
        }
        let cos_a = cos_a2.sqrt();
        if SENSITIVITY && first {
            gathered.c_start = c;
            gathered.cos_start = cos_a;
            first = false;
        }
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
                if SENSITIVITY {
                    gathered.integral += dz * c / (cos_a * cos_a2);
                    gathered.c_end = c;
                    gathered.cos_end = cos_a;
                }
                return Ok((
                    RayEnd {
                        horizontal_m: x + remaining * c * c * p,
                        depth_m: z + dz,
                    },
                    gathered,
                ));
            }
            x += dz * p * c / cos_a;
            if SENSITIVITY {
                gathered.integral += dz * c / (cos_a * cos_a2);
            }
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
                if SENSITIVITY {
                    gathered.integral += dz * (c + c_end) / ((cos_a + cos_end) * cos_a * cos_end);
                    gathered.c_end = c_end;
                    gathered.cos_end = cos_end;
                }
                return Ok((
                    RayEnd {
                        horizontal_m: x + p * dz * (c_end + c) / (cos_a + cos_end),
                        depth_m: z + dz,
                    },
                    gathered,
                ));
            }
            x += p * dz_layer * (c_b + c) / (cos_a + cos_b);
            if SENSITIVITY {
                gathered.integral += dz_layer * (c + c_b) / ((cos_a + cos_b) * cos_a * cos_b);
            }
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

    /// Central differences of the end in `z₀` and `p`.
    fn differences(prof: &SoundSpeedProfile, z0: f64, p: f64, time: f64) -> [f64; 4] {
        let (hz, hp) = (1e-5, 1e-11);
        let end = |z: f64, q: f64| trace_constant_gradient(prof, z, q, time).expect("traces");
        let (zp, zm) = (end(z0 + hz, p), end(z0 - hz, p));
        let (pp, pm) = (end(z0, p + hp), end(z0, p - hp));
        [
            (zp.horizontal_m - zm.horizontal_m) / (2.0 * hz),
            (pp.horizontal_m - pm.horizontal_m) / (2.0 * hp),
            (zp.depth_m - zm.depth_m) / (2.0 * hz),
            (pp.depth_m - pm.depth_m) / (2.0 * hp),
        ]
    }

    proptest! {
        /// The sensitivities equal central differences of the trace (start
        /// depths away from the profile points, where they are one-sided),
        /// and the end is the plain trace's, bit for bit.
        #[test]
        fn sensitivities_match_differences(z0 in 0.0f64..8.0, angle in 0.0f64..1.1, time in 0.005f64..0.1) {
            let prof = profile();
            prop_assume!(prof.depths_m().iter().all(|d| (d - z0).abs() > 1e-3));
            let p = angle.sin() / prof.speed_at(z0);
            let s = trace_constant_gradient_with_sensitivity(&prof, z0, p, time).expect("traces");
            prop_assert_eq!(s.end, trace_constant_gradient(&prof, z0, p, time).expect("traces"));
            let fd = differences(&prof, z0, p, time);
            let exact = [s.d_horizontal_d_start, s.d_horizontal_d_snell, s.d_depth_d_start, s.d_depth_d_snell];
            // Scales: 1 for the z₀ derivatives, c²τ for the p derivatives.
            let scales = [1.0, 1500.0 * 1500.0 * time, 1.0, 1500.0 * 1500.0 * time];
            for k in 0..4 {
                prop_assert!((exact[k] - fd[k]).abs() <= 1e-5 * scales[k], "{k}: {exact:?} vs {fd:?}");
            }
        }
    }

    /// A constant speed: the straight ray's derivatives in closed form.
    #[test]
    fn sensitivities_of_a_straight_ray() {
        let (c, time, angle) = (1500.0, 0.03, 0.6f64);
        let prof = SoundSpeedProfile::new(vec![0.0, 100.0], vec![c, c]).expect("valid");
        let p = angle.sin() / c;
        let s = trace_constant_gradient_with_sensitivity(&prof, 3.0, p, time).expect("traces");
        let cos = angle.cos();
        assert!((s.d_depth_d_start - 1.0).abs() < 1e-12);
        assert!(s.d_horizontal_d_start.abs() < 1e-12);
        assert!((s.d_horizontal_d_snell - c * c * time).abs() < 1e-9 * c * c * time);
        assert!((s.d_depth_d_snell + c * c * c * time * p / cos).abs() < 1e-9 * c * c * time);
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
