//! # wobble-motion
//!
//! The motion sensor's data and how they go wrong: a validated attitude time
//! series with linear interpolation (heading unwrapped), and the four wobble
//! error models of `interchange.md` §3 — latency, roll scale, yaw
//! misalignment (Yun et al. 2022 Eq 3, combined as in Eq 12) and X/Y
//! lever-arm errors (with the induced-heave error of Eq 4) — each with a
//! forward map (inject into true data) and an inverse map (correct recorded
//! data), composed in the §3 order; and the site errors of §3b that change
//! the installation rather than the attitude (boresight rotation of the
//! sonar head, surface sound speed error).
//!
//! SI units inside: seconds, radians, metres.
//!
//! May depend on: `wobble-frames`, `glam`, `serde`, `thiserror`.
//!
//! ```
//! use wobble_motion::{AttitudeSample, AttitudeSeries, ErrorParameters};
//! let samples: Vec<AttitudeSample> = (0..100)
//!     .map(|i| {
//!         let t = i as f64 * 0.02;
//!         AttitudeSample::new(t, 0.05 * t.sin(), 0.02 * t.cos(), 0.3, 0.1 * t.sin())
//!     })
//!     .collect();
//! let truth = AttitudeSeries::new(samples).unwrap();
//! let errors = ErrorParameters { latency_s: 0.01, roll_scale: 1.02, ..ErrorParameters::NONE };
//! let recorded = errors.inject_series(&truth).unwrap();
//! let corrected = errors.corrected_sample(&recorded, 1.0).unwrap();
//! let expected = truth.sample_at(1.0).unwrap();
//! assert!((corrected.roll_rad - expected.roll_rad).abs() < 1e-12);
//! ```

mod error_model;
mod series;

pub use error_model::{ErrorParameters, PARAMETER_COUNT, induced_heave_error_m};
pub use series::{AttitudeSample, AttitudeSeries, MotionError};
