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

/// Largest |sin r₁| for which [`asin_poly`] is used.
pub(crate) const ASIN_POLY_MAX: f64 = 0.5;
const ASIN_TERMS: usize = 26;
/// Maclaurin coefficients of asin(s)/s in s²: c₀ = 1,
/// cₙ = cₙ₋₁ · (2n − 1)² / (2n (2n + 1)).
const ASIN_COEFFICIENTS: [f64; ASIN_TERMS] = {
    let mut c = [0.0; ASIN_TERMS];
    c[0] = 1.0;
    let mut n = 1;
    while n < ASIN_TERMS {
        let k = n as f64;
        c[n] = c[n - 1] * (2.0 * k - 1.0) * (2.0 * k - 1.0) / (2.0 * k * (2.0 * k + 1.0));
        n += 1;
    }
    c
};

/// asin by its Maclaurin series (Horner in s², no branch, so that it
/// vectorises); for |s| ≤ [`ASIN_POLY_MAX`] the truncation error is below
/// 1e-18 (the next term is c₂₆·0.25²⁶ ≈ 5e-19).
#[inline(always)]
pub(crate) fn asin_poly(s: f64) -> f64 {
    // Estrin's scheme in t = s² (written out, no loop, so that callers'
    // lane loops stay innermost): a dependency chain of five levels instead
    // of Horner's twenty-five.
    const C: [f64; ASIN_TERMS] = ASIN_COEFFICIENTS;
    let t = s * s;
    let t2 = t * t;
    let t4 = t2 * t2;
    let t8 = t4 * t4;
    let t16 = t8 * t8;
    let pair = |i: usize| C[i] + C[i + 1] * t;
    let quad = |i: usize| pair(i) + pair(i + 2) * t2;
    let oct = |i: usize| quad(i) + quad(i + 4) * t4;
    // Terms 0..16, then 16..24 and 24..26.
    let low = oct(0) + oct(8) * t8;
    let high = oct(16) + pair(24) * t8;
    let acc = low + high * t16;
    s * acc
}

/// Taylor sin and cos of a small angle, with no branch (callers check
/// |d| ≤ [`SMALL`] themselves).
#[inline(always)]
pub(crate) fn sin_cos_taylor(d: f64) -> (f64, f64) {
    // Horner in d² with the factorials' reciprocals (multiplications only:
    // a division per term would dominate the vectorised kernel).
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const S7: f64 = -1.0 / 5040.0;
    const S9: f64 = 1.0 / 362_880.0;
    const C2: f64 = -1.0 / 2.0;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    const C8: f64 = 1.0 / 40_320.0;
    const C10: f64 = -1.0 / 3_628_800.0;
    let d2 = d * d;
    let s = d + d * d2 * (S3 + d2 * (S5 + d2 * (S7 + d2 * S9)));
    let c = 1.0 + d2 * (C2 + d2 * (C4 + d2 * (C6 + d2 * (C8 + d2 * C10))));
    (s, c)
}

/// The largest angle step [`sin_cos_taylor`] is exact for.
pub(crate) const SMALL_ANGLE_RAD: f64 = SMALL;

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
        fn asin_series_is_exact(s in -ASIN_POLY_MAX..ASIN_POLY_MAX) {
            let exact = s.asin();
            prop_assert!((asin_poly(s) - exact).abs() <= 4.0 * f64::EPSILON * exact.abs().max(1e-300), "{} vs {}", asin_poly(s), exact);
        }

        #[test]
        fn small_sin_cos_is_exact(d in -0.05f64..0.05) {
            let (s, c) = sin_cos_small(d);
            prop_assert!((s - d.sin()).abs() <= 2.0 * f64::EPSILON * d.abs().max(1e-300));
            prop_assert!((c - d.cos()).abs() <= 2.0 * f64::EPSILON);
        }
    }
}
