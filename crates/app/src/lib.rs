//! # wobble-app
//!
//! The application layer: user options → configurations → runs, what the
//! `wobble` command line and the Python module share. Each face maps its
//! own syntax (clap arguments, Python keyword arguments) onto the plain
//! option structs here, with their defaults; the structs build the
//! simulator's and the calibration's configurations and run them, so an
//! option exists for both faces or for neither, and both build it alike.
//!
//! - [`LineOptions`] → [`LineConfig`] (a [`wobble_sim::SimConfig`] and the
//!   warnings of reading the installation it takes), simulated and written
//!   by [`LineConfig::simulate`] (`wobble simulate`);
//!   [`SiteSimulationOptions`] → [`SiteRun`], [`SiteRun::simulate`]
//!   (`wobble simulate-site`);
//! - [`CalibrateOptions`] → [`wobble_calibrate::CalibrationConfig`] and
//!   [`wobble_calibrate::SiteOptions`]; [`calibrate_line`] (`wobble
//!   calibrate LINE`, with or without the split-half check);
//!   [`calibrate_joint`] → [`JointRun`] → [`JointRun::check_lines`] →
//!   [`CheckedJoint::to_document`] (`wobble calibrate L1 L2 … --joint`: one
//!   shared seabed surface, or a plane per line, then each line alone);
//! - [`InstallationValues`] (the values to enter, and
//!   `--out-installation`'s files), [`write_selection_report`]
//!   (`--selection-report`);
//! - [`read_line`], [`read_heads_in`] (`wobble_formats::read_any_heads_in`
//!   with the names the outputs give each line), [`read_inputs`] (several
//!   inputs in one local frame), [`read_installation`];
//! - [`corrected_soundings`] (`wobble apply`'s soundings);
//! - [`parse`]: the option values by name, as Python passes them;
//! - [`AppError`]: every refusal, worded as the user reads it.
//!
//! Printing, progress bars and file formats of the outputs stay in the
//! faces; nothing here knows clap or pyo3.
//!
//! May depend on: `wobble-motion`, `wobble-survey`, `wobble-formats`,
//! `wobble-sim`, `wobble-fitness`, `wobble-calibrate`, `thiserror`,
//! `serde_json`.

mod apply;
mod calibrate;
mod calibrate_options;
mod error;
mod input;
mod installation_values;
mod joint;
pub mod parse;
mod selection_report;
mod simulate;
mod simulate_site;

pub use apply::{Corrected, corrected_soundings, skipped_warning};
pub use calibrate::{LineCalibration, calibrate_line};
pub use calibrate_options::{CalibrateOptions, Surface};
pub use error::AppError;
pub use input::{ReadLine, read_heads_in, read_inputs, read_installation, read_line};
pub use installation_values::{InstallationValues, remaining_path};
pub use joint::{
    CheckedJoint, JointEstimate, JointRun, LineChecks, PlanesComparison, calibrate_joint, calibrate_joint_releasing,
    uses_site_surface,
};
pub use selection_report::write_selection_report;
pub use simulate::{Bank, LineConfig, LineOptions, SandWaves, SimulatedLine};
pub use simulate_site::{SiteRun, SiteSimulationOptions, line_dirs};
pub use wobble_formats::Heads;
