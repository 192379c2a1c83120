//! Project automation for wobble, one module per subcommand:
//! [`fixtures`] (`cargo xtask simulate [--check]`), [`paper`]
//! (`cargo xtask paper-tables`, with the relief sections of [`relief`] and
//! the patch-test sections of [`patch_test`]) and [`patch_test`] alone
//! (`cargo xtask patch-test`).
//!
//! May use: sim, survey, calibrate, fitness, motion.

pub mod fixtures;
pub mod paper;
pub mod patch_test;
pub mod relief;

use std::path::PathBuf;

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(PathBuf::from).unwrap_or(here)
}
