//! Explores global-search budgets: `cargo xtask measure budget POP GENS SUBSAMPLE SEEDS`.
use std::time::Instant;
use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

/// Calibrates one simulated line `seeds` times with a global search of
/// `pop` members, `gens` generations on `sub` soundings; prints each run's
/// errors and the worst.
pub fn run(pop: usize, gens: usize, sub: usize, seeds: usize) {
    let truth = ErrorParameters {
        latency_s: 0.040,
        roll_scale: 0.97,
        yaw_misalignment_rad: -3f64.to_radians(),
        lever_arm_error_x_m: -2.0,
        lever_arm_error_y_m: 1.5,
        ..Default::default()
    };
    let sim = simulate(&SimConfig {
        pings: 200,
        errors: truth,
        seed: 11,
        ..SimConfig::default()
    })
    .expect("sim");
    let mut worst = [0.0f64; 5];
    let t = Instant::now();
    for seed in 0..seeds as u64 {
        let config = CalibrationConfig {
            seed,
            population: Some(pop),
            generations: gens,
            global_soundings: sub,
            ..CalibrationConfig::default()
        };
        let cal = calibrate(&sim.survey, &config, &mut |_| {}).expect("cal");
        let e = cal.parameters.to_array();
        let t = truth.to_array();
        for i in 0..5 {
            worst[i] = worst[i].max((e[i] - t[i]).abs());
        }
        let g = cal.global_best.map(|g| g.to_array()).unwrap_or_default();
        println!(
            "seed {seed}: global latency {:.2} ms, final err {:.4} ms {:.6} {:.4} deg {:.4} {:.4}",
            g[0] * 1e3,
            (e[0] - t[0]) * 1e3,
            e[1] - t[1],
            (e[2] - t[2]).to_degrees(),
            e[3] - t[3],
            e[4] - t[4]
        );
    }
    println!(
        "pop {pop} gens {gens} sub {sub}: {:.2} s per calibration; worst errors {:.4} ms {:.6} {:.4} deg {:.4} m {:.4} m",
        t.elapsed().as_secs_f64() / seeds as f64,
        worst[0] * 1e3,
        worst[1],
        worst[2].to_degrees(),
        worst[3],
        worst[4]
    );
}
