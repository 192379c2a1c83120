//! The inner loop of the prepared evaluator: corrected attitude and array
//! poses at arbitrary times, without a transcendental call per sounding
//! where an exact identity avoids it.
//!
//! Per attitude sample the sines and cosines of the recorded roll, pitch and
//! heading are stored once (they do not depend on the candidate). At a time
//! between samples `i` and `i+1` the recorded angle is `x_i + δ`, with
//! `δ = w·(x_{i+1} − x_i)` small, so `sin(x_i + δ) = sin x_i cos δ + cos x_i sin δ`
//! with short Taylor series for `sin δ`, `cos δ` (exact to ~1e-22 for
//! |δ| ≤ 0.05 rad; larger steps fall back to the library functions). The
//! yaw-misalignment inverse (Eq 3 transposed) acts on the sines directly and
//! `cos p = √(1 − sin²p)`; only a roll scale ≠ 1 needs one `asin`.

use glam::{DMat3, DVec3};
use wobble_motion::{AttitudeSeries, ErrorParameters};

const SMALL: f64 = 0.05;

/// sin and cos of a small angle by Taylor series, else the library.
#[inline(always)]
fn sin_cos_small(d: f64) -> (f64, f64) {
    if d.abs() > SMALL {
        return d.sin_cos();
    }
    let d2 = d * d;
    let s = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))));
    let c = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))));
    (s, c)
}

/// Precomputed recorded attitude.
#[derive(Debug, Clone)]
pub(crate) struct AttitudeTable {
    time: Vec<f64>,
    inv_dt: Vec<f64>,
    d_roll: Vec<f64>,
    sin_roll: Vec<f64>,
    cos_roll: Vec<f64>,
    d_pitch: Vec<f64>,
    sin_pitch: Vec<f64>,
    cos_pitch: Vec<f64>,
    d_heading: Vec<f64>,
    sin_heading: Vec<f64>,
    cos_heading: Vec<f64>,
    heave: Vec<f64>,
    d_heave: Vec<f64>,
}

/// Per-evaluation constants of a candidate.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    latency_s: f64,
    sin_yaw: f64,
    cos_yaw: f64,
    roll_scale_is_one: bool,
    inv_roll_scale_minus_one: f64,
}

impl Candidate {
    pub(crate) fn new(p: &ErrorParameters) -> Self {
        let (sin_yaw, cos_yaw) = p.yaw_misalignment_rad.sin_cos();
        Self {
            latency_s: p.latency_s,
            sin_yaw,
            cos_yaw,
            roll_scale_is_one: p.roll_scale == 1.0,
            inv_roll_scale_minus_one: 1.0 / p.roll_scale - 1.0,
        }
    }
}

impl AttitudeTable {
    pub(crate) fn new(att: &AttitudeSeries) -> Self {
        let n = att.len();
        let diff = |x: &[f64]| -> Vec<f64> { (0..n).map(|i| if i + 1 < n { x[i + 1] - x[i] } else { 0.0 }).collect() };
        let t = att.times_s();
        Self {
            time: t.to_vec(),
            inv_dt: (0..n)
                .map(|i| if i + 1 < n { 1.0 / (t[i + 1] - t[i]) } else { 0.0 })
                .collect(),
            d_roll: diff(att.roll_rad()),
            sin_roll: att.roll_rad().iter().map(|x| x.sin()).collect(),
            cos_roll: att.roll_rad().iter().map(|x| x.cos()).collect(),
            d_pitch: diff(att.pitch_rad()),
            sin_pitch: att.pitch_rad().iter().map(|x| x.sin()).collect(),
            cos_pitch: att.pitch_rad().iter().map(|x| x.cos()).collect(),
            d_heading: diff(att.heading_rad()),
            sin_heading: att.heading_rad().iter().map(|x| x.sin()).collect(),
            cos_heading: att.heading_rad().iter().map(|x| x.cos()).collect(),
            heave: att.heave_m().to_vec(),
            d_heave: diff(att.heave_m()),
        }
    }

    /// Corrected `R_level_from_vessel` and heave at `time_s` (interchange §3
    /// inverse), walking from sample `hint`.
    #[inline]
    pub(crate) fn corrected(&self, c: &Candidate, time_s: f64, hint: u32) -> (DMat3, f64) {
        let t = &self.time;
        let last = t.len() - 2;
        let tau = time_s + c.latency_s;
        let mut i = (hint as usize).min(last);
        while i < last && tau >= t[i + 1] {
            i += 1;
        }
        while i > 0 && tau < t[i] {
            i -= 1;
        }
        let w = ((tau - t[i]) * self.inv_dt[i]).clamp(0.0, 1.0);
        let (sd, cd) = sin_cos_small(w * self.d_roll[i]);
        let sin_roll_rec = self.sin_roll[i] * cd + self.cos_roll[i] * sd;
        let (sd, cd) = sin_cos_small(w * self.d_pitch[i]);
        let sin_pitch_rec = self.sin_pitch[i] * cd + self.cos_pitch[i] * sd;
        let (sd, cd) = sin_cos_small(w * self.d_heading[i]);
        let sh = self.sin_heading[i] * cd + self.cos_heading[i] * sd;
        let ch = self.cos_heading[i] * cd - self.sin_heading[i] * sd;
        let heave = self.heave[i] + w * self.d_heave[i];
        // Undo yaw misalignment (Eq 3 transposed) on the sines.
        let sin_r1 = (c.cos_yaw * sin_roll_rec - c.sin_yaw * sin_pitch_rec).clamp(-1.0, 1.0);
        let sp = (c.sin_yaw * sin_roll_rec + c.cos_yaw * sin_pitch_rec).clamp(-1.0, 1.0);
        let cp = (1.0 - sp * sp).sqrt();
        let cos_r1 = (1.0 - sin_r1 * sin_r1).sqrt();
        // Undo roll scale: r = r1/ρ = r1 + (1/ρ − 1)·r1.
        let (sr, cr) = if c.roll_scale_is_one {
            (sin_r1, cos_r1)
        } else {
            let (sd, cd) = sin_cos_small(c.inv_roll_scale_minus_one * sin_r1.asin());
            (sin_r1 * cd + cos_r1 * sd, cos_r1 * cd - sin_r1 * sd)
        };
        // R_z(h)·R_y(p)·R_x(r), columns.
        let m = DMat3::from_cols(
            DVec3::new(ch * cp, sh * cp, -sp),
            DVec3::new(ch * sp * sr - sh * cr, sh * sp * sr + ch * cr, cp * sr),
            DVec3::new(ch * sp * cr + sh * sr, sh * sp * cr - ch * sr, cp * cr),
        );
        (m, heave)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use wobble_motion::AttitudeSample;

    fn series() -> AttitudeSeries {
        AttitudeSeries::new(
            (0..3000)
                .map(|i| {
                    let t = 100.0 + i as f64 * 0.01;
                    AttitudeSample::new(
                        t,
                        0.07 * (0.7 * t).sin(),
                        0.03 * (0.9 * t).cos(),
                        1.0 + 0.02 * (0.05 * t).sin(),
                        0.3 * t.sin(),
                    )
                })
                .collect(),
        )
        .expect("valid")
    }

    proptest! {
        #[test]
        fn fast_attitude_equals_reference(
            t in 101.0f64..128.0, latency in -0.05f64..0.05, scale in 0.95f64..1.05, yaw in -0.09f64..0.09
        ) {
            let att = series();
            let table = AttitudeTable::new(&att);
            let p = ErrorParameters { latency_s: latency, roll_scale: scale, yaw_misalignment_rad: yaw, ..ErrorParameters::NONE };
            let (m, heave) = table.corrected(&Candidate::new(&p), t, 0);
            let reference = p.corrected_sample(&att, t).expect("inside");
            let r = reference.attitude().r_level_from_vessel().m;
            prop_assert!((m.x_axis - r.x_axis).length() < 1e-14);
            prop_assert!((m.y_axis - r.y_axis).length() < 1e-14);
            prop_assert!((m.z_axis - r.z_axis).length() < 1e-14);
            prop_assert!((heave - reference.heave_m).abs() < 1e-14);
        }

        #[test]
        fn small_sin_cos_is_exact(d in -0.05f64..0.05) {
            let (s, c) = sin_cos_small(d);
            prop_assert!((s - d.sin()).abs() <= 2.0 * f64::EPSILON * d.abs().max(1e-300));
            prop_assert!((c - d.cos()).abs() <= 2.0 * f64::EPSILON);
        }
    }
}
