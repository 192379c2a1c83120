//! A validated, linearly interpolating attitude time series.

use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use thiserror::Error;
use wobble_frames::Attitude;

/// Errors of the motion layer.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MotionError {
    /// The series has fewer than two samples.
    #[error("attitude series needs at least 2 samples, got {0}")]
    TooFewSamples(usize),
    /// Sample `index` holds a NaN or infinite value in `field`.
    #[error("attitude sample {index}: {field} is not finite")]
    NotFinite {
        /// Sample index (0-based).
        index: usize,
        /// Field name.
        field: &'static str,
    },
    /// Times do not strictly increase at sample `index`.
    #[error("attitude sample {index}: time {time_s} s does not increase (previous {previous_s} s)")]
    TimeNotIncreasing {
        /// Sample index (0-based).
        index: usize,
        /// Its time, s.
        time_s: f64,
        /// The previous sample's time, s.
        previous_s: f64,
    },
    /// A time outside the series' span was asked for.
    #[error("time {time_s} s is outside the attitude span {start_s}..{end_s} s")]
    OutOfRange {
        /// The requested time, s.
        time_s: f64,
        /// First sample time, s.
        start_s: f64,
        /// Last sample time, s.
        end_s: f64,
    },
    /// The yaw-misalignment map left the domain of arcsine.
    #[error("roll {roll_rad} rad / pitch {pitch_rad} rad too large for the yaw-misalignment model")]
    OutOfDomain {
        /// Roll, rad.
        roll_rad: f64,
        /// Pitch, rad.
        pitch_rad: f64,
    },
}

/// One attitude sample: time, roll, pitch, heading and heave.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct AttitudeSample {
    /// Time, s (the survey's common clock).
    pub time_s: f64,
    /// Roll, rad, positive starboard down.
    pub roll_rad: f64,
    /// Pitch, rad, positive bow up.
    pub pitch_rad: f64,
    /// Heading, rad, clockwise from north.
    pub heading_rad: f64,
    /// Heave of the reference point, m, positive up.
    pub heave_m: f64,
}

impl AttitudeSample {
    /// A sample from its fields (SI units).
    pub const fn new(time_s: f64, roll_rad: f64, pitch_rad: f64, heading_rad: f64, heave_m: f64) -> Self {
        Self {
            time_s,
            roll_rad,
            pitch_rad,
            heading_rad,
            heave_m,
        }
    }
    /// The rotation part.
    pub fn attitude(&self) -> Attitude {
        Attitude::new(self.roll_rad, self.pitch_rad, self.heading_rad)
    }
}

/// A time series of attitude samples, validated on construction: at least
/// two samples, finite values, strictly increasing times. Heading is
/// unwrapped (continuous) so that interpolation never crosses ±180° the long
/// way. Stored as a structure of arrays.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttitudeSeries {
    time_s: Vec<f64>,
    roll_rad: Vec<f64>,
    pitch_rad: Vec<f64>,
    heading_rad: Vec<f64>,
    heave_m: Vec<f64>,
}

impl AttitudeSeries {
    /// Validates and stores the samples; heading is unwrapped.
    pub fn new(samples: Vec<AttitudeSample>) -> Result<Self, MotionError> {
        if samples.len() < 2 {
            return Err(MotionError::TooFewSamples(samples.len()));
        }
        let n = samples.len();
        let mut series = Self {
            time_s: Vec::with_capacity(n),
            roll_rad: Vec::with_capacity(n),
            pitch_rad: Vec::with_capacity(n),
            heading_rad: Vec::with_capacity(n),
            heave_m: Vec::with_capacity(n),
        };
        let mut previous_heading = 0.0;
        for (index, s) in samples.iter().enumerate() {
            for (field, value) in [
                ("time_s", s.time_s),
                ("roll", s.roll_rad),
                ("pitch", s.pitch_rad),
                ("heading", s.heading_rad),
                ("heave_m", s.heave_m),
            ] {
                if !value.is_finite() {
                    return Err(MotionError::NotFinite { index, field });
                }
            }
            if let Some(&previous_s) = series.time_s.last()
                && s.time_s <= previous_s
            {
                return Err(MotionError::TimeNotIncreasing {
                    index,
                    time_s: s.time_s,
                    previous_s,
                });
            }
            let heading = if index == 0 {
                s.heading_rad
            } else {
                unwrap_near(s.heading_rad, previous_heading)
            };
            previous_heading = heading;
            series.time_s.push(s.time_s);
            series.roll_rad.push(s.roll_rad);
            series.pitch_rad.push(s.pitch_rad);
            series.heading_rad.push(heading);
            series.heave_m.push(s.heave_m);
        }
        Ok(series)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Always false (a series has at least two samples).
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// First and last sample times, s.
    pub fn span_s(&self) -> (f64, f64) {
        (self.time_s[0], self.time_s[self.time_s.len() - 1])
    }

    /// Sample times, s.
    pub fn times_s(&self) -> &[f64] {
        &self.time_s
    }
    /// Roll, rad.
    pub fn roll_rad(&self) -> &[f64] {
        &self.roll_rad
    }
    /// Pitch, rad.
    pub fn pitch_rad(&self) -> &[f64] {
        &self.pitch_rad
    }
    /// Heading, rad, unwrapped.
    pub fn heading_rad(&self) -> &[f64] {
        &self.heading_rad
    }
    /// Heave, m, positive up.
    pub fn heave_m(&self) -> &[f64] {
        &self.heave_m
    }

    /// The stored sample `index` (heading unwrapped).
    pub fn sample(&self, index: usize) -> Option<AttitudeSample> {
        (index < self.len()).then(|| {
            AttitudeSample::new(
                self.time_s[index],
                self.roll_rad[index],
                self.pitch_rad[index],
                self.heading_rad[index],
                self.heave_m[index],
            )
        })
    }

    /// All samples, in order (heading unwrapped).
    pub fn samples(&self) -> impl Iterator<Item = AttitudeSample> + '_ {
        (0..self.len()).filter_map(|i| self.sample(i))
    }

    /// The interval holding `time_s`: `(i, w)` with the value
    /// `(1 − w)·x[i] + w·x[i+1]`, or `None` outside the span.
    pub fn locate(&self, time_s: f64) -> Option<(usize, f64)> {
        let (start, end) = self.span_s();
        if !(time_s >= start && time_s <= end) {
            return None;
        }
        let upper = self.time_s.partition_point(|&t| t <= time_s);
        let i = upper.saturating_sub(1).min(self.len() - 2);
        let w = (time_s - self.time_s[i]) / (self.time_s[i + 1] - self.time_s[i]);
        Some((i, w))
    }

    /// Linear interpolation of every channel at `time_s`.
    pub fn sample_at(&self, time_s: f64) -> Result<AttitudeSample, MotionError> {
        let (i, w) = self.locate(time_s).ok_or_else(|| {
            let (start_s, end_s) = self.span_s();
            MotionError::OutOfRange { time_s, start_s, end_s }
        })?;
        Ok(self.interpolate(i, w, time_s))
    }

    /// Interpolates with a located interval (see [`Self::locate`]).
    pub fn interpolate(&self, i: usize, w: f64, time_s: f64) -> AttitudeSample {
        let lerp = |x: &[f64]| x[i] + w * (x[i + 1] - x[i]);
        AttitudeSample::new(
            time_s,
            lerp(&self.roll_rad),
            lerp(&self.pitch_rad),
            lerp(&self.heading_rad),
            lerp(&self.heave_m),
        )
    }
}

/// Unwraps `angle_rad` to the branch nearest `reference_rad`.
/// Leaves `angle_rad` bit-for-bit unchanged when it is already within π of
/// the reference, so unwrapping an unwrapped series is the identity.
fn unwrap_near(angle_rad: f64, reference_rad: f64) -> f64 {
    if (angle_rad - reference_rad).abs() <= PI {
        return angle_rad;
    }
    let diff = (angle_rad - reference_rad + PI).rem_euclid(TAU) - PI;
    reference_rad + diff
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, h_deg: f64) -> AttitudeSample {
        AttitudeSample::new(t, 0.0, 0.0, h_deg.to_radians(), 0.0)
    }

    #[test]
    fn rejects_bad_series() {
        assert_eq!(
            AttitudeSeries::new(vec![sample(0.0, 0.0)]),
            Err(MotionError::TooFewSamples(1))
        );
        assert!(matches!(
            AttitudeSeries::new(vec![sample(0.0, 0.0), sample(0.0, 1.0)]),
            Err(MotionError::TimeNotIncreasing { index: 1, .. })
        ));
        let mut bad = sample(1.0, 0.0);
        bad.roll_rad = f64::NAN;
        assert!(matches!(
            AttitudeSeries::new(vec![sample(0.0, 0.0), bad]),
            Err(MotionError::NotFinite {
                index: 1,
                field: "roll"
            })
        ));
    }

    #[test]
    fn heading_is_unwrapped_across_north() {
        let s = AttitudeSeries::new(vec![sample(0.0, 359.0), sample(1.0, 1.0), sample(2.0, 3.0)]).expect("valid");
        let mid = s.sample_at(0.5).expect("inside");
        assert!((mid.heading_rad.to_degrees() - 360.0).abs() < 1e-9);
        let later = s.sample_at(1.5).expect("inside");
        assert!((later.heading_rad.to_degrees() - 362.0).abs() < 1e-9);
    }

    #[test]
    fn interpolation_is_linear_and_bounded() {
        let s = AttitudeSeries::new(vec![
            AttitudeSample::new(0.0, 0.0, 0.1, 0.0, 1.0),
            AttitudeSample::new(2.0, 0.2, 0.3, 0.0, -1.0),
        ])
        .expect("valid");
        let m = s.sample_at(0.5).expect("inside");
        assert!((m.roll_rad - 0.05).abs() < 1e-15);
        assert!((m.heave_m - 0.5).abs() < 1e-15);
        assert!(s.sample_at(2.0).is_ok());
        assert!(matches!(s.sample_at(2.0001), Err(MotionError::OutOfRange { .. })));
        assert!(s.sample_at(f64::NAN).is_err());
    }
}
