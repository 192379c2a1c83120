//! Measures fitness throughput: `cargo run --release -p wobble-fitness --example fitness_throughput -- [pings] [evals]`.
use std::time::Instant;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let pings: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(400);
    let evals: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let t = Instant::now();
    let sim = simulate(&SimConfig {
        pings,
        dropout_fraction: 0.0,
        ..SimConfig::default()
    })
    .expect("sim");
    let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
    let eval = FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Plane, 0.06).expect("prep");
    eprintln!("setup {:.2} s, {} soundings", t.elapsed().as_secs_f64(), eval.len());
    let p = ErrorParameters {
        latency_s: 0.01,
        roll_scale: 1.02,
        yaw_misalignment_rad: 0.03,
        lever_arm_error_x_m: 0.5,
        lever_arm_error_y_m: 0.5,
    };
    let _ = eval.rms_m(&p);
    let t = Instant::now();
    let mut acc = 0.0;
    for i in 0..evals {
        let q = ErrorParameters {
            latency_s: 0.01 + i as f64 * 1e-5,
            ..p
        };
        acc += eval.rms_m(&q);
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "{} soundings x {} evals: {:.3} s, {:.1} M sounding-evals/s, {:.1} ns/sounding (checksum {acc:.6})",
        eval.len(),
        evals,
        dt,
        eval.len() as f64 * evals as f64 / dt / 1e6,
        dt / (eval.len() as f64 * evals as f64) * 1e9
    );
}
