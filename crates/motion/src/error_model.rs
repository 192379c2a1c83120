//! The four wobble error models of `interchange.md` §3 and the site
//! (patch-test) errors of §3b, forward and inverse.

use crate::series::{AttitudeSample, AttitudeSeries, MotionError};
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};
use wobble_frames::Mount;

/// How many parameters [`ErrorParameters::to_all_array`] holds: the five of
/// §3 and the four of §3b.
pub const PARAMETER_COUNT: usize = 9;

/// The parameters the calibrator estimates (`interchange.md` §3 and §3b).
/// All zero (roll scale one) for a perfect system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorParameters {
    /// Latency Δt, s: the attitude sample stamped t holds the true motion at t − Δt.
    pub latency_s: f64,
    /// Roll scale ρ: recorded roll (before yaw misalignment) = ρ · true roll.
    pub roll_scale: f64,
    /// Yaw misalignment Δκ of the motion sensor, rad (Eq 3).
    pub yaw_misalignment_rad: f64,
    /// Lever-arm error Δx, m: recorded lever arms = true + (Δx, Δy, 0).
    pub lever_arm_error_x_m: f64,
    /// Lever-arm error Δy, m.
    pub lever_arm_error_y_m: f64,
    /// Boresight roll δr of the sonar head against the motion sensor, rad
    /// (§3b).
    #[serde(default)]
    pub boresight_roll_rad: f64,
    /// Boresight pitch δp, rad (§3b).
    #[serde(default)]
    pub boresight_pitch_rad: f64,
    /// Boresight heading δh, rad (§3b).
    #[serde(default)]
    pub boresight_heading_rad: f64,
    /// Surface sound speed error Δc, m/s: the speed the sonar used at its
    /// arrays is the true one plus Δc (§3b).
    #[serde(default)]
    pub surface_sound_speed_error_m_per_s: f64,
}

impl Default for ErrorParameters {
    fn default() -> Self {
        Self::NONE
    }
}

impl ErrorParameters {
    /// A perfect system.
    pub const NONE: Self = Self {
        latency_s: 0.0,
        roll_scale: 1.0,
        yaw_misalignment_rad: 0.0,
        lever_arm_error_x_m: 0.0,
        lever_arm_error_y_m: 0.0,
        boresight_roll_rad: 0.0,
        boresight_pitch_rad: 0.0,
        boresight_heading_rad: 0.0,
        surface_sound_speed_error_m_per_s: 0.0,
    };

    /// The paper's combined case (Yun et al. 2022), wobble's standard test:
    /// latency 10 ms, roll scale 1.02, yaw misalignment 2°, lever-arm
    /// errors 0.5 m in x and y.
    pub const PAPER_COMBINED: Self = Self {
        latency_s: 0.010,
        roll_scale: 1.02,
        yaw_misalignment_rad: 2f64.to_radians(),
        lever_arm_error_x_m: 0.5,
        lever_arm_error_y_m: 0.5,
        ..Self::NONE
    };

    /// wobble's patch-test case: [`Self::PAPER_COMBINED`] and the site errors
    /// boresight roll 0.3°, pitch −0.5°, heading 1.2° and a surface sound
    /// speed error of 3 m/s (interchange §3b).
    pub const PATCH_TEST_EXAMPLE: Self = Self {
        boresight_roll_rad: 0.3f64.to_radians(),
        boresight_pitch_rad: (-0.5f64).to_radians(),
        boresight_heading_rad: 1.2f64.to_radians(),
        surface_sound_speed_error_m_per_s: 3.0,
        ..Self::PAPER_COMBINED
    };

    /// The five wobble parameters of §3 as a vector in the fixed order
    /// `[latency_s, roll_scale, yaw_misalignment_rad, lever_arm_error_x_m, lever_arm_error_y_m]`.
    pub fn to_array(&self) -> [f64; 5] {
        [
            self.latency_s,
            self.roll_scale,
            self.yaw_misalignment_rad,
            self.lever_arm_error_x_m,
            self.lever_arm_error_y_m,
        ]
    }

    /// The inverse of [`Self::to_array`] (no site errors).
    pub fn from_array(v: [f64; 5]) -> Self {
        Self {
            latency_s: v[0],
            roll_scale: v[1],
            yaw_misalignment_rad: v[2],
            lever_arm_error_x_m: v[3],
            lever_arm_error_y_m: v[4],
            ..Self::NONE
        }
    }

    /// All nine parameters: [`Self::to_array`]'s five, then `[boresight_roll_rad,
    /// boresight_pitch_rad, boresight_heading_rad, surface_sound_speed_error_m_per_s]`.
    pub fn to_all_array(&self) -> [f64; PARAMETER_COUNT] {
        let [a, b, c, d, e] = self.to_array();
        [
            a,
            b,
            c,
            d,
            e,
            self.boresight_roll_rad,
            self.boresight_pitch_rad,
            self.boresight_heading_rad,
            self.surface_sound_speed_error_m_per_s,
        ]
    }

    /// The inverse of [`Self::to_all_array`].
    pub fn from_all_array(v: [f64; PARAMETER_COUNT]) -> Self {
        Self {
            boresight_roll_rad: v[5],
            boresight_pitch_rad: v[6],
            boresight_heading_rad: v[7],
            surface_sound_speed_error_m_per_s: v[8],
            ..Self::from_array([v[0], v[1], v[2], v[3], v[4]])
        }
    }

    /// Whether any §3b site error is non-zero.
    pub fn has_site_errors(&self) -> bool {
        self.boresight_roll_rad != 0.0
            || self.boresight_pitch_rad != 0.0
            || self.boresight_heading_rad != 0.0
            || self.surface_sound_speed_error_m_per_s != 0.0
    }

    /// The boresight rotation R_bs = R_z(δh)·R_y(δp)·R_x(δr) (§3b): the
    /// true mount of each array is `R_bs · R_mount`, with `R_mount` the
    /// installation file's.
    pub fn boresight_matrix(&self) -> DMat3 {
        Mount::new(
            self.boresight_roll_rad,
            self.boresight_pitch_rad,
            self.boresight_heading_rad,
        )
        .r_vessel_from_array()
        .m
    }

    /// The true sound speed at the arrays, m/s, for the recorded one
    /// (`installation.json`'s `sound_speed_ms`): `c_rec − Δc` (§3b).
    pub fn true_sound_speed_ms(&self, recorded_sound_speed_ms: f64) -> f64 {
        recorded_sound_speed_ms - self.surface_sound_speed_error_m_per_s
    }

    /// The factor from a recorded steering sine to the true one:
    /// `sin θ_true = sin θ_rec · (c_rec − Δc) / c_rec` (§3b: the beams were
    /// steered with the recorded speed, so the phase delay they applied
    /// points them where `sin θ / c` is what was intended).
    pub fn steering_sine_scale(&self, recorded_sound_speed_ms: f64) -> f64 {
        self.true_sound_speed_ms(recorded_sound_speed_ms) / recorded_sound_speed_ms
    }

    /// Forward angle map, steps 2 and 3 of §3 (Eq 12 without the latency
    /// term): true (roll, pitch) → recorded (roll, pitch), rad.
    ///
    /// `r1 = ρ·r`, then `[sin r_rec, sin p_rec] = [[cos Δκ, sin Δκ], [−sin Δκ, cos Δκ]] · [sin r1, sin p]` (Eq 3).
    pub fn record_angles(&self, roll_rad: f64, pitch_rad: f64) -> Result<(f64, f64), MotionError> {
        let roll_scaled = self.roll_scale * roll_rad;
        let (sin_k, cos_k) = self.yaw_misalignment_rad.sin_cos();
        let (sr, sp) = (roll_scaled.sin(), pitch_rad.sin());
        let sin_roll_rec = cos_k * sr + sin_k * sp;
        let sin_pitch_rec = -sin_k * sr + cos_k * sp;
        // asin is well defined only if both stay in [-1, 1] and the true
        // angles are on the principal branch.
        if sin_roll_rec.abs() > 1.0
            || sin_pitch_rec.abs() > 1.0
            || roll_scaled.abs() > std::f64::consts::FRAC_PI_2
            || pitch_rad.abs() > std::f64::consts::FRAC_PI_2
        {
            return Err(MotionError::OutOfDomain { roll_rad, pitch_rad });
        }
        Ok((sin_roll_rec.asin(), sin_pitch_rec.asin()))
    }

    /// Inverse angle map: recorded (roll, pitch) → corrected (roll, pitch),
    /// rad: undo step 3 (the transpose of Eq 3's rotation), then step 2.
    /// Sines are clamped to [-1, 1] so the map is total.
    pub fn correct_angles(&self, roll_rec_rad: f64, pitch_rec_rad: f64) -> (f64, f64) {
        let (sin_k, cos_k) = self.yaw_misalignment_rad.sin_cos();
        let (sr, sp) = (roll_rec_rad.sin(), pitch_rec_rad.sin());
        let sin_roll_scaled = (cos_k * sr - sin_k * sp).clamp(-1.0, 1.0);
        let sin_pitch = (sin_k * sr + cos_k * sp).clamp(-1.0, 1.0);
        (sin_roll_scaled.asin() / self.roll_scale, sin_pitch.asin())
    }

    /// Forward map of a whole series (steps 1–3 of §3): each true sample at τ
    /// becomes a recorded sample stamped τ + Δt with the recorded angles;
    /// heading and heave are unchanged apart from the time shift.
    pub fn inject_series(&self, truth: &AttitudeSeries) -> Result<AttitudeSeries, MotionError> {
        let samples = truth
            .samples()
            .map(|s| {
                let (roll_rad, pitch_rad) = self.record_angles(s.roll_rad, s.pitch_rad)?;
                Ok(AttitudeSample {
                    time_s: s.time_s + self.latency_s,
                    roll_rad,
                    pitch_rad,
                    ..s
                })
            })
            .collect::<Result<Vec<_>, MotionError>>()?;
        AttitudeSeries::new(samples)
    }

    /// Inverse map at one time: interpolate the recorded series at
    /// `t + Δt`, then undo yaw misalignment, then roll scale.
    pub fn corrected_sample(&self, recorded: &AttitudeSeries, time_s: f64) -> Result<AttitudeSample, MotionError> {
        let rec = recorded.sample_at(time_s + self.latency_s)?;
        Ok(self.correct_recorded_sample(rec, time_s))
    }

    /// Undo steps 3 and 2 on an already interpolated recorded sample, and
    /// stamp it with `time_s`.
    pub fn correct_recorded_sample(&self, rec: AttitudeSample, time_s: f64) -> AttitudeSample {
        let (roll_rad, pitch_rad) = self.correct_angles(rec.roll_rad, rec.pitch_rad);
        AttitudeSample {
            time_s,
            roll_rad,
            pitch_rad,
            ..rec
        }
    }

    /// The lever-arm error as a vessel-frame vector (Δx, Δy, 0), m.
    pub fn lever_arm_error_m(&self) -> DVec3 {
        DVec3::new(self.lever_arm_error_x_m, self.lever_arm_error_y_m, 0.0)
    }

    /// Forward lever-arm map: true → recorded lever arm.
    pub fn record_lever_arm(&self, true_lever_arm_m: DVec3) -> DVec3 {
        true_lever_arm_m + self.lever_arm_error_m()
    }

    /// Inverse lever-arm map: recorded → corrected lever arm.
    pub fn correct_lever_arm(&self, recorded_lever_arm_m: DVec3) -> DVec3 {
        recorded_lever_arm_m - self.lever_arm_error_m()
    }
}

/// The paper's Eq 4: the induced-heave error (m, positive up) caused by
/// lever-arm errors Δx, Δy at roll r and pitch p:
/// `ΔH = Δx·sin p − Δy·sin r·cos p`. It is exactly the change of
/// `−(R_att · (Δx, Δy, 0))_z`, the height of the lever-arm error vector in
/// the level frame (the third row of `R_y(p)·R_x(r)` is `[−sin p, cos p sin r, cos p cos r]`).
pub fn induced_heave_error_m(dx_m: f64, dy_m: f64, roll_rad: f64, pitch_rad: f64) -> f64 {
    dx_m * pitch_rad.sin() - dy_m * roll_rad.sin() * pitch_rad.cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use wobble_frames::{Attitude, FrameVec, Vessel};

    fn truth_series() -> AttitudeSeries {
        let samples = (0..2000)
            .map(|i| {
                let t = i as f64 * 0.01;
                AttitudeSample::new(
                    t,
                    0.06 * (0.7 * t).sin() + 0.01 * (2.3 * t).cos(),
                    0.03 * (0.5 * t + 0.4).sin(),
                    0.2 + 0.01 * t,
                    0.3 * (0.6 * t).sin(),
                )
            })
            .collect();
        AttitudeSeries::new(samples).expect("valid")
    }

    proptest! {
        #[test]
        fn inverse_after_forward_is_identity_for_angles(
            roll in -0.7f64..0.7, pitch in -0.5f64..0.5,
            scale in 0.8f64..1.2, yaw in -0.2f64..0.2,
        ) {
            let p = ErrorParameters { roll_scale: scale, yaw_misalignment_rad: yaw, ..ErrorParameters::NONE };
            let (rr, pr) = p.record_angles(roll, pitch).expect("in domain");
            let (rc, pc) = p.correct_angles(rr, pr);
            prop_assert!((rc - roll).abs() < 1e-10);
            prop_assert!((pc - pitch).abs() < 1e-10);
        }

        #[test]
        fn inverse_after_forward_is_identity_for_series(
            latency in -0.08f64..0.08, scale in 0.9f64..1.1, yaw in -0.1f64..0.1,
            dx in -3.0f64..3.0, dy in -3.0f64..3.0, index in 100usize..1900,
        ) {
            // At sample times the composition is exact; between samples the
            // linear interpolation of the (nonlinearly) recorded angles differs
            // from the interpolated truth only at second order.
            let truth = truth_series();
            let t = truth.times_s()[index];
            let p = ErrorParameters { latency_s: latency, roll_scale: scale, yaw_misalignment_rad: yaw,
                lever_arm_error_x_m: dx, lever_arm_error_y_m: dy, ..ErrorParameters::NONE };
            let recorded = p.inject_series(&truth).expect("in domain");
            let corrected = p.corrected_sample(&recorded, t).expect("inside");
            let expected = truth.sample_at(t).expect("inside");
            prop_assert!((corrected.roll_rad - expected.roll_rad).abs() < 1e-10);
            prop_assert!((corrected.pitch_rad - expected.pitch_rad).abs() < 1e-10);
            prop_assert!((corrected.heading_rad - expected.heading_rad).abs() < 1e-10);
            prop_assert!((corrected.heave_m - expected.heave_m).abs() < 1e-10);
            let lever = DVec3::new(1.2, -0.4, 2.0);
            prop_assert!((p.correct_lever_arm(p.record_lever_arm(lever)) - lever).length() < 1e-12);
        }

        #[test]
        fn eq4_is_the_vertical_of_the_rotated_lever_error(
            dx in -3.0f64..3.0, dy in -3.0f64..3.0, roll in -0.3f64..0.3, pitch in -0.3f64..0.3, h in -3.0f64..3.0
        ) {
            let r = Attitude::new(roll, pitch, h).r_level_from_vessel();
            let v = r * FrameVec::<Vessel>::new(dx, dy, 0.0);
            // z is down; heave is up.
            prop_assert!((-v.v.z - induced_heave_error_m(dx, dy, roll, pitch)).abs() < 1e-12);
        }
    }

    #[test]
    fn latency_delays_every_channel() {
        let truth = truth_series();
        let p = ErrorParameters {
            latency_s: 0.015,
            ..ErrorParameters::NONE
        };
        let recorded = p.inject_series(&truth).expect("ok");
        let rec = recorded.sample_at(5.0).expect("inside");
        let late = truth.sample_at(5.0 - 0.015).expect("inside");
        assert!((rec.roll_rad - late.roll_rad).abs() < 1e-15);
        assert!((rec.heave_m - late.heave_m).abs() < 1e-15);
    }

    #[test]
    fn eq4_paper_magnitude() {
        // Δx = Δy = 1 m, r = 4°, p = 2° → about 0.035 m (paper §2.4): the two
        // terms' magnitudes add to 0.035 m (0.0349 + 0.0697 partially cancel
        // when signs agree; the paper quotes the Δx sin p + Δy sin r cos p
        // size of the larger-order effect).
        let r = 4f64.to_radians();
        let p = 2f64.to_radians();
        let dx_term = 1.0 * p.sin();
        let dy_term = 1.0 * r.sin() * p.cos();
        assert!((dx_term - 0.0349).abs() < 1e-3);
        assert!((dy_term - 0.0697).abs() < 1e-3);
        let worst = induced_heave_error_m(1.0, -1.0, r, p);
        assert!((worst - (dx_term + dy_term)).abs() < 1e-15);
        let same_sign = induced_heave_error_m(1.0, 1.0, r, p).abs();
        assert!((same_sign - 0.0348).abs() < 1e-3, "{same_sign}");
    }

    #[test]
    fn out_of_domain_is_an_error() {
        let p = ErrorParameters {
            yaw_misalignment_rad: 0.5,
            ..ErrorParameters::NONE
        };
        assert!(p.record_angles(1.4, 1.4).is_err());
    }
}
