//! Simulate a short EM2040 line over a sloping seabed with a known latency
//! and roll-scale error, and write it as an interchange directory (with its
//! `truth.json`) that `wobble calibrate` or any interchange reader takes.
//!
//! `cargo run --release -p wobble-sim --example simulate_line [-- OUT_DIR]`
//! (default: a `wobble-simulated-line` directory in the temporary directory).

use std::path::PathBuf;
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};
use wobble_survey::interchange::write_survey_dir;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .map_or_else(|| std::env::temp_dir().join("wobble-simulated-line"), PathBuf::from);
    let config = SimConfig {
        pings: 200,
        slope_deg: 2.0,
        errors: ErrorParameters {
            latency_s: 0.015,
            roll_scale: 1.01,
            ..ErrorParameters::NONE
        },
        seed: 7,
        ..SimConfig::default()
    };
    let sim = simulate(&config)?;
    write_survey_dir(&out, &sim.survey, Some(&sim.truth))?;
    let depths = sim.true_soundings.iter().map(|p| p[2]);
    let (shallow, deep) = depths.fold((f64::MAX, f64::MIN), |(a, b), d| (a.min(d), b.max(d)));
    println!(
        "wrote {}: {} pings, {} beams, true depths {shallow:.1}–{deep:.1} m, truth.json with the injected errors",
        out.display(),
        sim.survey.pings().len(),
        sim.survey.beam_count()
    );
    Ok(())
}
