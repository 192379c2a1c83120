//! Property: the prepared evaluator equals the plain reference path to 1e-9
//! relative, in the RMS and in every residual, on random surveys and random
//! parameter vectors within the calibrator's default bounds.

use proptest::prelude::*;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, reference, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SonarKind, simulate};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn prepared_equals_reference(
        seed in 0u64..1000,
        deep in proptest::bool::weighted(0.2),
        svp in proptest::bool::weighted(0.3),
        slope_deg in 0.0f64..5.0,
        quadric in proptest::bool::ANY,
        latency_s in -0.05f64..0.05,
        roll_scale in 0.95f64..1.05,
        yaw_deg in -5.0f64..5.0,
        dx in -3.0f64..3.0,
        dy in -3.0f64..3.0,
        injected_latency in -0.03f64..0.03,
    ) {
        let sim = simulate(&SimConfig {
            seed,
            pings: if deep { 6 } else { 12 },
            beams: Some(48),
            sonar: if deep { SonarKind::Em1002 } else { SonarKind::Em2040 },
            svp,
            slope_deg,
            errors: ErrorParameters { latency_s: injected_latency, roll_scale: 1.01, ..ErrorParameters::NONE },
            ..SimConfig::default()
        }).expect("simulates");
        let surface = if quadric { SurfaceKind::Quadric } else { SurfaceKind::Plane };
        let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
        let eval = FitnessEvaluator::from_soundings(&sim.survey, &soundings, surface, 0.06).expect("prepares");
        let params = ErrorParameters {
            latency_s,
            roll_scale,
            yaw_misalignment_rad: yaw_deg.to_radians(),
            lever_arm_error_x_m: dx,
            lever_arm_error_y_m: dy,
        };
        let fast = eval.rms_m(&params);
        let reference = reference::residuals(&sim.survey, &params, eval.soundings(), surface).expect("solves");
        prop_assert!((fast - reference.rms_m).abs() <= 1e-9 * reference.rms_m, "{} vs {}", fast, reference.rms_m);
        let residuals = eval.residuals(&params).expect("solves");
        prop_assert_eq!(residuals.len(), reference.residuals.len());
        for (a, b) in residuals.iter().zip(&reference.residuals) {
            prop_assert!((a - b).abs() <= 1e-9 * reference.rms_m, "{} vs {}", a, b);
        }
    }
}
