//! What does a motion-sensor latency do to the attitude a sonar records,
//! and how does the inverse map take it back out? Injects 20 ms of latency
//! and a 2 % roll-scale error into a rolling vessel's attitude, then
//! corrects the recorded series with the same parameters.
//!
//! `cargo run --release -p wobble-motion --example latency`

use wobble_motion::{AttitudeSample, AttitudeSeries, ErrorParameters, MotionError};

fn main() -> Result<(), MotionError> {
    // 5° of roll with an 8 s period, sampled at 50 Hz for 20 s.
    let samples = (0..1000).map(|i| {
        let t = i as f64 * 0.02;
        let roll = 5f64.to_radians() * (std::f64::consts::TAU * t / 8.0).sin();
        AttitudeSample::new(t, roll, 0.0, 0.0, 0.0)
    });
    let truth = AttitudeSeries::new(samples.collect())?;
    let errors = ErrorParameters {
        latency_s: 0.020,
        roll_scale: 1.02,
        ..ErrorParameters::NONE
    };
    let recorded = errors.inject_series(&truth)?;
    println!("time s | true roll° | recorded roll° | corrected roll°");
    for t in [2.0, 4.0, 6.0, 8.0] {
        let true_roll = truth.sample_at(t)?.roll_rad.to_degrees();
        let recorded_roll = recorded.sample_at(t)?.roll_rad.to_degrees();
        let corrected_roll = errors.corrected_sample(&recorded, t)?.roll_rad.to_degrees();
        println!("{t:6.1} | {true_roll:10.4} | {recorded_roll:14.4} | {corrected_roll:15.4}");
    }
    Ok(())
}
