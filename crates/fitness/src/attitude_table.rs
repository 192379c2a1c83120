//! The attitude table of the prepared evaluator: the recorded attitude laid
//! out per sample, and the corrected attitude at arbitrary times, without a
//! transcendental call per sounding where an exact identity avoids it.
//!
//! Per attitude sample the sines and cosines of the recorded roll, pitch and
//! heading are stored once (they do not depend on the candidate). At a time
//! between samples `i` and `i+1` the recorded angle is `x_i + δ`, with
//! `δ = w·(x_{i+1} − x_i)` small, so `sin(x_i + δ) = sin x_i cos δ + cos x_i sin δ`
//! with short Taylor series for `sin δ`, `cos δ` (in `series`: exact to
//! ~1e-22 for |δ| ≤ 0.05 rad; larger steps fall back to the library
//! functions). The
//! yaw-misalignment inverse (Eq 3 transposed) acts on the sines directly and
//! `cos p = √(1 − sin²p)`; only a roll scale ≠ 1 needs one `asin`.

use crate::series::{SMALL_ANGLE_RAD, sin_cos_taylor};
use glam::{DMat3, DVec3};
use wobble_motion::{AttitudeSeries, ErrorParameters};

/// sin and cos of a small angle by Taylor series, else the library.
#[inline(always)]
fn sin_cos_small(d: f64) -> (f64, f64) {
    if d.abs() > SMALL_ANGLE_RAD {
        return d.sin_cos();
    }
    sin_cos_taylor(d)
}

/// One recorded attitude sample and its step to the next, laid out
/// together so that a lookup touches two cache lines.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct AttitudeRow {
    pub(crate) sin_roll: f64,
    pub(crate) cos_roll: f64,
    pub(crate) d_roll: f64,
    pub(crate) sin_pitch: f64,
    pub(crate) cos_pitch: f64,
    pub(crate) d_pitch: f64,
    pub(crate) sin_heading: f64,
    pub(crate) cos_heading: f64,
    pub(crate) d_heading: f64,
    pub(crate) heave: f64,
    pub(crate) d_heave: f64,
    pub(crate) inv_dt: f64,
}

/// Precomputed recorded attitude.
#[derive(Debug, Clone)]
pub(crate) struct AttitudeTable {
    time: Vec<f64>,
    rows: Vec<AttitudeRow>,
}

/// Per-evaluation constants of a candidate.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    pub(crate) latency_s: f64,
    pub(crate) sin_yaw: f64,
    pub(crate) cos_yaw: f64,
    roll_scale_is_one: bool,
    pub(crate) inv_roll_scale_minus_one: f64,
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
    /// Heap bytes held.
    pub(crate) fn heap_bytes(&self) -> usize {
        self.time.capacity() * std::mem::size_of::<f64>() + self.rows.capacity() * std::mem::size_of::<AttitudeRow>()
    }

    /// Samples held.
    pub(crate) fn len(&self) -> usize {
        self.time.len()
    }

    pub(crate) fn new(att: &AttitudeSeries) -> Self {
        let n = att.len();
        let t = att.times_s();
        let (r, p, h, z) = (att.roll_rad(), att.pitch_rad(), att.heading_rad(), att.heave_m());
        let step = |x: &[f64], i: usize| if i + 1 < n { x[i + 1] - x[i] } else { 0.0 };
        let rows = (0..n)
            .map(|i| AttitudeRow {
                sin_roll: r[i].sin(),
                cos_roll: r[i].cos(),
                d_roll: step(r, i),
                sin_pitch: p[i].sin(),
                cos_pitch: p[i].cos(),
                d_pitch: step(p, i),
                sin_heading: h[i].sin(),
                cos_heading: h[i].cos(),
                d_heading: step(h, i),
                heave: z[i],
                d_heave: step(z, i),
                inv_dt: if i + 1 < n { 1.0 / (t[i + 1] - t[i]) } else { 0.0 },
            })
            .collect();
        Self { time: t.to_vec(), rows }
    }

    /// The sample interval holding `tau` (walking from sample `hint`) and
    /// the interpolation weight in it.
    #[inline(always)]
    pub(crate) fn locate(&self, tau: f64, hint: u32) -> (&AttitudeRow, f64) {
        let t = &self.time;
        let last = t.len() - 2;
        let mut i = (hint as usize).min(last);
        while i < last && tau >= t[i + 1] {
            i += 1;
        }
        while i > 0 && tau < t[i] {
            i -= 1;
        }
        let row = &self.rows[i];
        (row, ((tau - t[i]) * row.inv_dt).clamp(0.0, 1.0))
    }

    /// Corrected `R_level_from_vessel` and heave at `time_s` (interchange §3
    /// inverse), walking from sample `hint`.
    #[inline]
    pub(crate) fn corrected(&self, c: &Candidate, time_s: f64, hint: u32) -> (DMat3, f64) {
        let (row, w) = self.locate(time_s + c.latency_s, hint);
        let (sd, cd) = sin_cos_small(w * row.d_roll);
        let sin_roll_rec = row.sin_roll * cd + row.cos_roll * sd;
        let (sd, cd) = sin_cos_small(w * row.d_pitch);
        let sin_pitch_rec = row.sin_pitch * cd + row.cos_pitch * sd;
        let (sd, cd) = sin_cos_small(w * row.d_heading);
        let sh = row.sin_heading * cd + row.cos_heading * sd;
        let ch = row.cos_heading * cd - row.sin_heading * sd;
        let heave = row.heave + w * row.d_heave;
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
