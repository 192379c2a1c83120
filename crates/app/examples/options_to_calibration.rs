//! The application layer as a new front end would use it: options with the
//! CLI's defaults, a simulated line written as an interchange directory,
//! read back with no installation override, calibrated with the split-half
//! check, and its calibration.json document printed.
//!
//! `cargo run --release -p wobble-app --example options_to_calibration`

use std::borrow::Cow;
use wobble_app::{CalibrateOptions, LineOptions, calibrate_line, read_line};
use wobble_survey::InstallationPatch;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("wobble-app-example-{}", std::process::id()));
    // `wobble simulate DIR --pings 300 --seed 5`: the paper's combined errors.
    let line = LineOptions {
        pings: 300,
        seed: 5,
        ..LineOptions::default()
    };
    let written = line.config()?.simulate(&dir)?;
    println!("simulated {} pings, {} soundings", written.pings, written.soundings);

    // `wobble calibrate DIR --split-half`.
    let (survey, warnings) = read_line(&dir, 1, &InstallationPatch::default())?;
    warnings.iter().for_each(|w| println!("warning: {w}"));
    let options = CalibrateOptions {
        split_half: true,
        ..CalibrateOptions::default()
    };
    let result = calibrate_line(Cow::Owned(survey), "example line", &options, &mut |_| {});
    std::fs::remove_dir_all(&dir)?;
    println!("{}", serde_json::to_string_pretty(&result?.to_document())?);
    Ok(())
}
