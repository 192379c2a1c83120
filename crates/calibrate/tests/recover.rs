//! End-to-end: simulate, inject known errors, recover them.

use std::time::Instant;
use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn combined() -> ErrorParameters {
    ErrorParameters::PAPER_COMBINED
}

#[test]
fn recovers_the_combined_case() {
    let sim = simulate(&SimConfig {
        pings: 300,
        errors: combined(),
        seed: 7,
        ..SimConfig::default()
    })
    .expect("sim");
    let t = Instant::now();
    let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
    let truth = combined();
    let p = cal.parameters;
    println!(
        "{:.3} s, {} evals, {} soundings; latency {:.4} ms roll {:.6} yaw {:.4} deg dx {:.4} dy {:.4}; sigma {:?}; rms {:.4} -> {:.4}; global {:?}",
        t.elapsed().as_secs_f64(),
        cal.evaluations,
        cal.soundings_used,
        p.latency_s * 1e3,
        p.roll_scale,
        p.yaw_misalignment_rad.to_degrees(),
        p.lever_arm_error_x_m,
        p.lever_arm_error_y_m,
        cal.sigma,
        cal.rms_before_m,
        cal.rms_after_m,
        cal.global_best
    );
    assert!((p.latency_s - truth.latency_s).abs() < 0.3e-3);
    assert!((p.roll_scale - truth.roll_scale).abs() < 5e-4);
    assert!((p.yaw_misalignment_rad - truth.yaw_misalignment_rad).abs().to_degrees() < 0.05);
    assert!((p.lever_arm_error_x_m - truth.lever_arm_error_x_m).abs() < 0.01);
    assert!((p.lever_arm_error_y_m - truth.lever_arm_error_y_m).abs() < 0.01);
}
