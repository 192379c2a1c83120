//! # wobble-calibrate
//!
//! Turns a survey into a calibration of its installation's errors. It
//! builds the fitness problem from a survey, a sounding selection, the set
//! of parameters to solve and their bounds; runs a global search of
//! `wobble-evolve` (DE by default, or the paper's GA) on a subsample;
//! polishes the best candidate by Levenberg–Marquardt least squares on all
//! selected soundings (faer); reports 1σ uncertainties (s²(JᵀJ)⁻¹) and
//! correlations, with typed warnings when a parameter is poorly observable
//! or ends on a bound; refuses, with a typed [`CalibrateError`], data that
//! cannot support a calibration; calibrates a site of several lines with
//! one shared seabed surface, the patch test's site errors with the wobble
//! errors, and states what the lines cannot determine; writes the
//! `calibration.json` documents; applies a calibration to produce
//! corrected soundings, and turns one into a corrected installation.
//!
//! The flow is in `calibrate`, `site` and `split_half`; what they share
//! sits below them (`config`, `error`, `objective`, `refine`, `relief`,
//! `warning`, `params`), and `document` above them, so no module imports
//! from one that imports from it.
//!
//! May depend on: `wobble-frames`, `wobble-motion`, `wobble-survey`,
//! `wobble-fitness`, `wobble-evolve`, `faer`, `glam`, `rand`,
//! `rand_chacha`, `rayon` (each line alone beside the site's planes), `serde`,
//! `serde_json`, `thiserror`.
//!
//! ```
//! use wobble_calibrate::{Parameter, ParameterSet};
//! let set: ParameterSet = "latency,roll_scale".parse().unwrap();
//! assert!(set.contains(Parameter::Latency) && !set.contains(Parameter::LeverArmX));
//! ```

mod apply;
mod calibrate;
mod config;
mod document;
mod error;
mod feasibility;
mod installation;
mod objective;
mod observability;
mod params;
mod progress;
mod refine;
mod relief;
mod site;
mod split_half;
mod warning;

pub use apply::{CorrectedSounding, apply_calibration};
pub use calibrate::{
    Calibration, JointCalibration, PerLine, calibrate, calibrate_joint, calibrate_owned, inconsistent_lines,
    per_line_checks,
};
pub use config::{CalibrationConfig, GlobalMethod};
pub use document::add_per_line;
pub use error::{CalibrateError, ConfigError, FlatAreaShortfall, Insufficient, RefinementError};
pub use feasibility::{MotionSummary, summarize_motion};
pub use installation::{CorrectedInstallation, corrected_installation};
pub use objective::{Joint, Objective};
pub use observability::{Correlated, LeftOut, LeftOutReason, Observability, WeakDirection, advice, reportable_sigma};
pub use params::{Bounds, Parameter, ParameterSet};
pub use progress::{ProgressEvent, Stage};
pub use refine::{Refinement, refine};
pub use relief::{RELIEF_RATIO, Relief};
pub use site::{
    LadderRung, PreparedSite, SiteCalibration, SiteOptions, SiteSurfaceReport, calibrate_site, prepare_site,
    prepare_site_and_lines,
};
pub use split_half::{HalfComparison, SplitHalf, SupportedCalibration, calibrate_supported, split_half};
pub use warning::{Warning, WarningCode};
