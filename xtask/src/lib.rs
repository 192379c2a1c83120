//! Project automation for wobble, one module per subcommand:
//! [`fixtures`] (`cargo xtask simulate [--check]`), [`paper`]
//! (`cargo xtask paper-tables`, with the relief sections of [`relief`] and
//! the patch-test sections of [`patch_test`]), [`patch_test`] alone
//! (`cargo xtask patch-test`), the measurement harnesses of [`measure`]
//! (`cargo xtask measure NAME`), [`validate_formats`]
//! (`cargo xtask validate-formats`, the tables of `docs/validation.md`) and
//! [`svp_csv`] (`cargo xtask svp-csv FILE`).
//!
//! May use: any wobble library crate (frames, beam, motion, survey,
//! formats, sim, fitness, evolve, calibrate), glam, pulp, rand.

pub mod fixtures;
pub mod measure;
pub mod paper;
pub mod patch_test;
pub mod relief;
pub mod svp_csv;
pub mod validate_formats;

use std::path::PathBuf;

/// The workspace root (the parent of this crate's directory).
pub fn workspace_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent().map(PathBuf::from).unwrap_or(here)
}
