//! The simulator's errors.

use thiserror::Error;

/// Errors of the simulator.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A configuration value is out of range.
    #[error("invalid simulation setting: {0}")]
    Config(String),
    /// The motion or error model failed (e.g. angles out of domain).
    #[error(transparent)]
    Motion(#[from] wobble_motion::MotionError),
    /// Geometry failed for a beam.
    #[error(transparent)]
    Geometry(#[from] wobble_beam::GeometryError),
    /// The survey could not be built.
    #[error(transparent)]
    Survey(#[from] wobble_survey::SurveyError),
}
