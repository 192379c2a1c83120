//! Project automation for wobble, one module per subcommand:
//! [`fixtures`] (`cargo xtask simulate [--check]`) and [`paper`]
//! (`cargo xtask paper-tables`, with the relief sections of [`relief`]).
//!
//! May use: sim, survey, calibrate, fitness, motion.

pub mod fixtures;
pub mod paper;
pub mod relief;

use std::path::PathBuf;

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(PathBuf::from).unwrap_or(here)
}
