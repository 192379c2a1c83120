//! Every refusal of the application layer, worded as the user reads it: the
//! CLI prints the chain after `error: `, Python raises it as `WobbleError`.

use std::path::PathBuf;
use thiserror::Error;
use wobble_calibrate::CalibrateError;
use wobble_formats::InputError;
use wobble_sim::{SimError, SiteWriteError};
use wobble_survey::SurveyError;

/// Why an option, a read, a simulation or a calibration was refused.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AppError {
    /// A sonar name that is not one of the simulator's.
    #[error("unknown sonar `{0}` (expected em2040 or em1002)")]
    UnknownSonar(String),
    /// A site pattern name that is not one of the simulator's.
    #[error("unknown pattern `{0}` (expected reciprocal, cross or star)")]
    UnknownPattern(String),
    /// A global search method that does not parse.
    #[error("invalid method `{value}`: {reason}")]
    InvalidMethod {
        /// What was given.
        value: String,
        /// The parser's words.
        reason: String,
    },
    /// A set of parameters to solve that does not parse.
    #[error("invalid solve `{value}`: {reason}")]
    InvalidSolve {
        /// What was given.
        value: String,
        /// The parser's words.
        reason: String,
    },
    /// A surface name that is not one of a line's.
    #[error("invalid surface `{0}`: expected plane or quadric")]
    InvalidSurface(String),
    /// A ping range whose end is not after its start.
    #[error("invalid pings `{first}:{end}`: B must be greater than A")]
    InvalidPings {
        /// First ping position.
        first: usize,
        /// Position after the last.
        end: usize,
    },
    /// A range of beam angles outside 0 ≤ MIN < MAX ≤ 90.
    #[error("invalid beam_angles `{min}:{max}`: need 0 ≤ MIN < MAX ≤ 90")]
    InvalidBeamAngles {
        /// Smallest |steering| kept, degrees.
        min: f64,
        /// Largest |steering| kept, degrees.
        max: f64,
    },
    /// A tuple option with the wrong count of numbers or a non-finite one.
    #[error("invalid {name}: expected {usage}")]
    InvalidNumbers {
        /// The option.
        name: &'static str,
        /// What it takes.
        usage: &'static str,
    },
    /// The user's installation.json could not be read.
    #[error("reading installation {}", path.display())]
    Installation {
        /// The file.
        path: PathBuf,
        /// Why.
        source: SurveyError,
    },
    /// The input whose installation a simulation takes could not be read.
    #[error("taking the installation from {}", path.display())]
    InstallationFrom {
        /// The input.
        path: PathBuf,
        /// Why.
        source: Box<AppError>,
    },
    /// An input that could not be read (boxed: the reader's error is large,
    /// and every result of this crate carries this type).
    #[error(transparent)]
    Input(Box<InputError>),
    /// An input that held no survey.
    #[error("no survey read")]
    NothingRead,
    /// The simulator refused the line.
    #[error("simulating")]
    Simulate(#[source] SimError),
    /// The simulator refused the site.
    #[error("simulating the site")]
    SimulateSite(#[source] SimError),
    /// A simulated site could not be written.
    #[error(transparent)]
    WriteSite(#[from] SiteWriteError),
    /// A survey or document could not be written.
    #[error("writing {}", path.display())]
    Write {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        source: SurveyError,
    },
    /// A line could not be calibrated.
    #[error("calibrating {label}")]
    Calibrate {
        /// The line's name.
        label: String,
        /// Why.
        source: CalibrateError,
    },
    /// Site errors asked of what cannot determine them: one line, or a
    /// plane per line.
    #[error(
        "boresight and surface sound speed errors need a calibration site: several lines over one seabed, \
         calibrated with --joint and a shared seabed surface (a plane per line absorbs a constant tilt of each line)"
    )]
    SiteErrorsNeedASite,
    /// The lines of a site could not be calibrated on their shared seabed
    /// surface.
    #[error("site calibration")]
    CalibrateSite(#[source] CalibrateError),
    /// Lines could not be calibrated jointly with a plane per line.
    #[error("joint calibration")]
    CalibrateJoint(#[source] CalibrateError),
    /// A receive head that is neither a number from 1 nor `all`.
    #[error("`{0}` is not a receive head: give 1, 2, … or all")]
    InvalidHead(String),
    /// A surface name that is not one of a joint calibration's.
    #[error("invalid surface `{0}`: expected plane, quadric or seabed")]
    InvalidJointSurface(String),
    /// A line could not be calibrated with the split-half check.
    #[error("calibrating {label} with the split-half check")]
    SplitHalf {
        /// The line's name.
        label: String,
        /// Why.
        source: CalibrateError,
    },
    /// `apply` found no sounding it could correct.
    #[error("no sounding could be corrected")]
    NothingCorrected,
}

impl From<InputError> for AppError {
    fn from(e: InputError) -> Self {
        Self::Input(Box::new(e))
    }
}
