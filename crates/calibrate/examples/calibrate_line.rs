//! Calibrate a line through the library: simulate a short EM2040 line with
//! known motion-sensor integration errors, calibrate it, and print the
//! truth beside the estimate and its 1σ.
//!
//! `cargo run --release -p wobble-calibrate --example calibrate_line`

use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The paper's combined case: 10 ms, roll scale 1.02, yaw 2°, lever arms 0.5 m.
    let truth = ErrorParameters::PAPER_COMBINED;
    let sim = simulate(&SimConfig {
        pings: 300,
        errors: truth,
        seed: 3,
        ..SimConfig::default()
    })?;
    let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {})?;
    let names = ["latency s", "roll scale", "yaw rad", "lever arm x m", "lever arm y m"];
    let (t, e) = (truth.to_array(), cal.parameters.to_array());
    for (k, name) in names.iter().enumerate() {
        let sigma = cal.sigma[k].map_or("–".into(), |s| format!("{s:.2e}"));
        println!("{name:<14} truth {:+.5}  estimate {:+.5} ± {sigma}", t[k], e[k]);
    }
    println!(
        "RMS about the seabed: {:.2} cm before, {:.2} cm after",
        cal.rms_before_m * 100.0,
        cal.rms_after_m * 100.0
    );
    for w in &cal.warnings {
        println!("warning: {}", w.message);
    }
    Ok(())
}
