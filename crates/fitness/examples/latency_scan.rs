//! How flat is the seabed under a candidate correction? Scans the latency
//! of a line recorded with a 15 ms motion-sensor latency (the `latency`
//! fixture) and prints the RMS residual about a fitted plane for each
//! candidate: the flattest seabed is at the true latency.
//!
//! `cargo run --release -p wobble-fitness --example latency_scan`

use std::path::Path;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind};
use wobble_motion::ErrorParameters;
use wobble_survey::{TruthDocument, binary};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let fixtures = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures"));
    let survey = binary::read_survey(&fixtures.join("latency.wbs"))?;
    let truth = TruthDocument::read(&fixtures.join("latency.truth.json"))?;
    let evaluator = FitnessEvaluator::new(&survey, &SelectionConfig::default(), SurfaceKind::Plane)?;
    println!(
        "{} soundings selected; true latency {} ms",
        evaluator.len(),
        truth.parameters.latency_s * 1e3
    );
    let mut best = (f64::INFINITY, 0.0);
    for ms in (0..=30).step_by(3) {
        let candidate = ErrorParameters {
            latency_s: ms as f64 * 1e-3,
            ..ErrorParameters::NONE
        };
        let rms_m = evaluator.rms_m(&candidate);
        println!("latency {ms:2} ms: RMS {:.2} cm", rms_m * 100.0);
        if rms_m < best.0 {
            best = (rms_m, candidate.latency_s);
        }
    }
    println!("flattest at {} ms", best.1 * 1e3);
    Ok(())
}
