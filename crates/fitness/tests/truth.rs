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

/// The combined wobble errors and site errors (interchange §3b) of a
/// patch test: boresight roll 0.3°, pitch −0.5°, heading 1.2°, surface sound
/// speed error 3 m/s.
fn with_site_errors() -> ErrorParameters {
    ErrorParameters::PATCH_TEST_EXAMPLE
}

/// The simulator injects the §3b errors through its own forward geometry
/// (true mounts `R_bs · R_mount`, beams steered with the recorded speed);
/// the evaluator's inverse with the same parameters puts every sounding
/// back, with straight rays, through a profile and in deep water. Leaving
/// any one site error out moves soundings by centimetres or more, so the
/// test cannot pass by ignoring them.
#[test]
fn true_site_errors_reproduce_the_seabed() {
    for (svp, sonar, tolerance_m) in [
        (false, wobble_sim::SonarKind::Em2040, 2e-4),
        (true, wobble_sim::SonarKind::Em2040, 2e-4),
        (false, wobble_sim::SonarKind::Em1002, 2e-3),
    ] {
        let config = SimConfig {
            pings: 30,
            svp,
            sonar,
            slope_deg: 3.0,
            errors: with_site_errors(),
            ..SimConfig::default()
        };
        let (max_err, rms) = check_truth(config.clone());
        println!("site errors, profile {svp}, {sonar:?}: max {max_err:e} m, rms {rms:e} m");
        assert!(max_err < tolerance_m, "{max_err}");
        let sim = simulate(&config).expect("simulates");
        let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
        let eval =
            FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Plane, 0.1).expect("prepares");
        let without: [fn(&mut ErrorParameters); 4] = [
            |p| p.boresight_roll_rad = 0.0,
            |p| p.boresight_pitch_rad = 0.0,
            |p| p.boresight_heading_rad = 0.0,
            |p| p.surface_sound_speed_error_m_per_s = 0.0,
        ];
        for (k, drop) in without.iter().enumerate() {
            let mut params = config.errors;
            drop(&mut params);
            let worst = eval
                .positions(&params)
                .iter()
                .zip(&sim.true_soundings)
                .map(|(p, t)| (p.expect("solves") - glam::DVec3::from_array(*t)).length())
                .fold(0.0, f64::max);
            assert!(
                worst > 0.01,
                "site error {k} left out moves soundings by only {worst} m"
            );
        }
    }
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
            with_site_errors(),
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
                tx_sector_offsets: wobble_survey::TxSectorOffsets::NONE,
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

/// Kongsberg-like transmit sector phase centres (port sector 5 cm to port,
/// starboard 5 cm to starboard, both a centimetre up; the centre sector
/// 1 cm forward) on the simulator's three-sector EM2040.
fn sector_offsets() -> wobble_survey::TxSectorOffsets {
    use glam::DVec3;
    wobble_survey::TxSectorOffsets::new(vec![wobble_survey::SectorTable {
        sectors: 3,
        offsets_m: vec![
            DVec3::new(0.0, -0.055, -0.012),
            DVec3::new(0.01, 0.013, -0.006),
            DVec3::new(0.0, 0.055, -0.012),
        ],
    }])
    .expect("valid")
}

/// The simulator transmits each sector from its own phase centre; with the
/// survey's sector table the evaluator and the reference path put every
/// sounding back (straight rays and through a profile, with the site errors
/// too), and without it soundings move by millimetres: the offsets are
/// used, not ignored.
#[test]
fn true_sector_phase_centres_reproduce_the_seabed() {
    for (svp, errors) in [(false, combined()), (true, with_site_errors())] {
        let base = SimConfig {
            pings: 30,
            svp,
            slope_deg: 3.0,
            errors,
            ..SimConfig::default()
        };
        let mut installation = simulate(&base).expect("simulates").true_installation;
        installation.tx_sector_offsets = sector_offsets();
        let config = SimConfig {
            installation: Some(installation),
            ..base
        };
        let (max_err, rms) = check_truth(config.clone());
        println!("sector phase centres, profile {svp}: max {max_err:e} m, rms {rms:e} m");
        assert!(max_err < 2e-4, "{max_err}");

        let sim = simulate(&config).expect("simulates");
        assert_eq!(sim.survey.installation().tx_sector_offsets, sector_offsets());
        let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
        let plain = reference::georeference(&sim.survey, &config.errors, &soundings);
        let eval =
            FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Plane, 0.1).expect("prepares");
        for (fast, reference) in eval.positions(&config.errors).iter().zip(&plain) {
            let (fast, reference) = (fast.expect("solves"), *reference.as_ref().expect("solves"));
            assert!((fast - reference).length() < 1e-9, "{fast} vs {reference}");
        }
        let without = sim
            .survey
            .clone()
            .with_tx_sector_offsets(wobble_survey::TxSectorOffsets::NONE);
        let eval = FitnessEvaluator::from_soundings(&without, &soundings, SurfaceKind::Plane, 0.1).expect("prepares");
        let worst = eval
            .positions(&config.errors)
            .iter()
            .zip(&sim.true_soundings)
            .map(|(p, t)| (p.expect("solves") - glam::DVec3::from_array(*t)).length())
            .fold(0.0, f64::max);
        assert!(
            worst > 0.005,
            "without the sector table soundings move by only {worst} m"
        );
    }
}
