//! # wobble-calibrate
//!
//! Thin glue that turns a survey into a calibration: it builds the fitness
//! problem from a survey, a sounding selection, the set of parameters to
//! solve and their bounds; runs a global search of `wobble-evolve` (DE by
//! default, or the paper's GA) on a subsample; polishes the best candidate by
//! Levenberg–Marquardt least squares on all selected soundings (faer QR);
//! reports 1σ uncertainties (s²(JᵀJ)⁻¹) and correlations, with warnings
//! when a parameter is poorly observable or ends on a bound; refuses data
//! that cannot support a calibration; calibrates a site of several lines
//! with one shared seabed surface, the patch test's site errors with the
//! wobble errors, and states what the lines cannot determine; applies a
//! calibration to produce corrected soundings, and turns one into a
//! corrected installation.
//!
//! May depend on: `wobble-frames`, `wobble-motion`, `wobble-survey`,
//! `wobble-fitness`, `wobble-evolve`, `faer`, `rand`, `serde`, `thiserror`.
//!
//! ```
//! use wobble_calibrate::{Parameter, ParameterSet};
//! let set: ParameterSet = "latency,roll_scale".parse().unwrap();
//! assert!(set.contains(Parameter::Latency) && !set.contains(Parameter::LeverArmX));
//! ```

mod apply;
mod calibrate;
mod feasibility;
mod installation;
mod observability;
mod params;
mod refine;
mod site;
mod split_half;
mod warning;

pub use apply::{CorrectedSounding, apply_calibration};
pub use calibrate::{
    CalibrateError, Calibration, CalibrationConfig, GlobalMethod, Joint, JointCalibration, Objective, PerLine,
    ProgressEvent, calibrate, calibrate_joint, calibrate_owned, per_line_checks,
};
pub use feasibility::{MotionSummary, summarize_motion};
pub use installation::{CorrectedInstallation, corrected_installation};
pub use observability::{Correlated, LeftOut, LeftOutReason, Observability, WeakDirection, advice, reportable_sigma};
pub use params::{Bounds, Parameter, ParameterSet};
pub use refine::{Refinement, refine};
pub use site::{LadderRung, RELIEF_RATIO, Relief, SiteCalibration, SiteOptions, SiteSurfaceReport, calibrate_site};
pub use split_half::{HalfComparison, SplitHalf, SupportedCalibration, calibrate_supported, split_half};
pub use warning::{Warning, WarningCode};
