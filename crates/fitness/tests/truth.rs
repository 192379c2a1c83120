//! Georeferencing simulated lines with their true parameters reproduces the
//! simulator's seabed; the fast evaluator equals the reference path.

use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, reference, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn combined() -> ErrorParameters {
    ErrorParameters::PAPER_COMBINED
}

fn check_truth(config: SimConfig) -> (f64, f64) {
    let sim = simulate(&config).expect("simulates");
    let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
    let eval = FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Plane, 0.1).expect("prepares");
    assert_eq!(eval.len(), sim.true_soundings.len());
    let positions = eval.positions(&config.errors);
    let mut max_err: f64 = 0.0;
    let mut sum2 = 0.0;
    for (p, t) in positions.iter().zip(&sim.true_soundings) {
        let p = p.expect("solves");
        let d = (p.z - t[2]).abs().max((p.x - t[0]).abs()).max((p.y - t[1]).abs());
        max_err = max_err.max(d);
        sum2 += (p.z - t[2]).powi(2);
    }
    (max_err, (sum2 / positions.len() as f64).sqrt())
}

#[test]
fn true_parameters_reproduce_the_seabed_straight_rays() {
    let (max_err, rms) = check_truth(SimConfig {
        pings: 60,
        errors: combined(),
        ..SimConfig::default()
    });
    println!("straight: max {max_err:e} m, rms {rms:e} m");
    assert!(max_err < 2e-4, "{max_err}");
}

#[test]
fn true_parameters_reproduce_the_seabed_with_a_profile() {
    let (max_err, rms) = check_truth(SimConfig {
        pings: 30,
        svp: true,
        errors: combined(),
        ..SimConfig::default()
    });
    println!("svp: max {max_err:e} m, rms {rms:e} m");
    assert!(max_err < 2e-4, "{max_err}");
}

#[test]
fn true_parameters_reproduce_the_seabed_deep() {
    let (max_err, rms) = check_truth(SimConfig {
        pings: 30,
        sonar: wobble_sim::SonarKind::Em1002,
        errors: combined(),
        ..SimConfig::default()
    });
    println!("em1002: max {max_err:e} m, rms {rms:e} m");
    assert!(max_err < 2e-3, "{max_err}");
}

#[test]
fn fast_path_equals_reference_path() {
    let sim = simulate(&SimConfig {
        pings: 40,
        errors: combined(),
        slope_deg: 3.0,
        ..SimConfig::default()
    })
    .expect("simulates");
    let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
    for surface in [SurfaceKind::Plane, SurfaceKind::Quadric] {
        let eval = FitnessEvaluator::from_soundings(&sim.survey, &soundings, surface, 0.1).expect("prepares");
        for params in [
            ErrorParameters::NONE,
            combined(),
            ErrorParameters {
                latency_s: -0.04,
                roll_scale: 0.96,
                ..combined()
            },
        ] {
            let fast = eval.rms_m(&params);
            let reference =
                reference::residuals(&sim.survey, &params, &eval.soundings().to_vec(), surface).expect("solves");
            let rel = (fast - reference.rms_m).abs() / reference.rms_m;
            assert!(rel < 1e-9, "{surface:?} {params:?}: {fast} vs {}", reference.rms_m);
            let fast_res = eval.residuals(&params).expect("solves");
            for (a, b) in fast_res.iter().zip(&reference.residuals) {
                assert!((a - b).abs() < 1e-9 * reference.rms_m.max(1e-3), "{a} vs {b}");
            }
        }
    }
}

mod installations {
    use super::*;
    use proptest::prelude::*;
    use wobble_frames::Mount;
    use wobble_survey::{Installation, RayOrigin};

    proptest! {
        #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

        /// Reversed transmitters, receive heads tilted up to 50° to either
        /// side and turned end for end, lever arms up to 1 m: every beam the
        /// simulator forms (in front of both faces, steered at most 75° from
        /// broadside, as a real array) georeferences back to its true
        /// position with the true parameters, i.e. the evaluator's root of
        /// the two cones is the beam's.
        #[test]
        fn every_formed_beam_of_any_installation_comes_back(
            tx_reversed in any::<bool>(),
            rx_reversed in any::<bool>(),
            rx_roll_deg in -50.0f64..50.0,
            pitches in prop::array::uniform2(-3.0f64..3.0),
            headings in prop::array::uniform2(-2.0f64..2.0),
            levers in prop::array::uniform6(-1.0f64..1.0),
            seed in 0u64..1000,
            svp in any::<bool>(),
        ) {
            let turn = |reversed: bool| if reversed { 180.0 } else { 0.0 };
            let installation = Installation {
                lever_arm_tx_m: glam::DVec3::new(levers[0], levers[1], 1.0 + 0.5 * levers[2]),
                lever_arm_rx_m: glam::DVec3::new(levers[3], levers[4], 1.0 + 0.5 * levers[5]),
                mount_tx: Mount::from_degrees(0.5, pitches[0], turn(tx_reversed) + headings[0]),
                mount_rx: Mount::from_degrees(rx_roll_deg, pitches[1], turn(rx_reversed) + headings[1]),
                ref_below_waterline_m: 0.5,
                sound_speed_ms: 1500.0,
                ray_origin: RayOrigin::Midpoint,
            };
            let (max_err, _) = check_truth(SimConfig {
                seed,
                pings: 8,
                errors: combined(),
                installation: Some(installation),
                max_steer_deg: 75.0,
                svp,
                ..SimConfig::default()
            });
            prop_assert!(max_err < 2e-4, "max error {max_err} m (profile: {svp})");
        }
    }
}
