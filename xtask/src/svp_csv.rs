//! Prints the sound-speed profile of a vendor file as an interchange
//! `svp.csv` (to put a real profile under a simulated line, e.g. for the
//! profile-ray timings of `docs/performance.md`).
//!
//! `cargo xtask svp-csv FILE > svp.csv`

use anyhow::{Result, anyhow};
use std::path::Path;

/// Prints the profile of `path` as `svp.csv` on stdout.
pub fn run(path: &Path) -> Result<()> {
    let (survey, _) = wobble_formats::read_any(path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    let Some(profile) = survey.svp() else {
        return Err(anyhow!("{}: no sound-speed profile", path.display()));
    };
    println!("depth_m,sound_speed_ms");
    for (d, c) in profile.depths_m().iter().zip(profile.speeds_ms()) {
        println!("{d},{c}");
    }
    Ok(())
}
