//! Coverage of the 1σ uncertainties: `cargo xtask measure coverage [SEEDS] [PINGS]`.
//! Simulates the combined case with fresh seeds and counts how often |estimate − truth| ≤ 1σ and ≤ 2σ.
use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

/// Counts, over `seeds` simulated lines of `pings` pings, how often each
/// estimate lies within 1σ and 2σ of the truth.
pub fn run(seeds: usize, pings: usize) {
    let truth = ErrorParameters::PAPER_COMBINED;
    let t = truth.to_array();
    let (mut one, mut two) = ([0usize; 5], [0usize; 5]);
    let mut z2 = [0.0f64; 5];
    for seed in 0..seeds as u64 {
        let sim = simulate(&SimConfig {
            seed: 1000 + seed,
            pings,
            errors: truth,
            ..SimConfig::default()
        })
        .expect("sim");
        let cal = calibrate(
            &sim.survey,
            &CalibrationConfig {
                seed,
                ..CalibrationConfig::default()
            },
            &mut |_| {},
        )
        .expect("cal");
        let e = cal.parameters.to_array();
        for k in 0..5 {
            let s = cal.sigma[k].expect("sigma");
            let z = (e[k] - t[k]) / s;
            z2[k] += z * z;
            if z.abs() <= 1.0 {
                one[k] += 1;
            }
            if z.abs() <= 2.0 {
                two[k] += 1;
            }
        }
    }
    let names = ["latency", "roll_scale", "yaw", "lever_x", "lever_y"];
    for k in 0..5 {
        println!(
            "{:<10} within 1σ {:>3}/{seeds} ({:.0} %), within 2σ {:>3}/{seeds} ({:.0} %), rms z {:.2}",
            names[k],
            one[k],
            100.0 * one[k] as f64 / seeds as f64,
            two[k],
            100.0 * two[k] as f64 / seeds as f64,
            (z2[k] / seeds as f64).sqrt()
        );
    }
}
