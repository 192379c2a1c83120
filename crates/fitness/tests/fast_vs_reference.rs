//! Property: the prepared evaluator equals the plain reference path to 1e-9
//! relative, in the RMS and in every residual, on random surveys and random
//! parameter vectors within the calibrator's default bounds — with the
//! interchange midpoint ray origin and with the vendor readers' bistatic
//! offset origin — with the §3b site errors (boresight, surface sound
//! speed) as well as the five wobble errors, and with transmit sectors
//! leaving from their own phase centres.

use proptest::prelude::*;
use wobble_beam::RayOrigin;
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, reference, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SonarKind, simulate};
use wobble_survey::{SectorTable, TxSectorOffsets};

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
        site in SITE,
        sectors in proptest::option::weighted(0.5, proptest::array::uniform9(-0.3f64..0.3)),
    ) {
        check_case(seed, deep, svp, slope_deg, quadric, latency_s, roll_scale, yaw_deg, dx, dy, injected_latency, site, sectors)?;
    }
}

/// Site errors within the calibrator's default bounds: boresight roll,
/// pitch and heading (degrees), surface sound speed error (m/s).
type Site = (f64, f64, f64, f64);
const SITE: (
    std::ops::Range<f64>,
    std::ops::Range<f64>,
    std::ops::Range<f64>,
    std::ops::Range<f64>,
) = (-5.0..5.0, -5.0..5.0, -5.0..5.0, -30.0..30.0);

/// `params` with the site errors `site`.
fn with_site(params: ErrorParameters, (roll_deg, pitch_deg, heading_deg, dc): Site) -> ErrorParameters {
    ErrorParameters {
        boresight_roll_rad: roll_deg.to_radians(),
        boresight_pitch_rad: pitch_deg.to_radians(),
        boresight_heading_rad: heading_deg.to_radians(),
        surface_sound_speed_error_m_per_s: dc,
        ..params
    }
}

/// One case of [`prepared_equals_reference`].
#[allow(clippy::too_many_arguments, reason = "the property's inputs, one by one")]
fn check_case(
    seed: u64,
    deep: bool,
    svp: bool,
    slope_deg: f64,
    quadric: bool,
    latency_s: f64,
    roll_scale: f64,
    yaw_deg: f64,
    dx: f64,
    dy: f64,
    injected_latency: f64,
    site: Site,
    sectors: Option<[f64; 9]>,
) -> Result<(), TestCaseError> {
    let sim = simulate(&SimConfig {
        seed,
        pings: if deep { 6 } else { 12 },
        beams: Some(48),
        sonar: if deep { SonarKind::Em1002 } else { SonarKind::Em2040 },
        svp,
        slope_deg,
        errors: ErrorParameters {
            latency_s: injected_latency,
            roll_scale: 1.01,
            ..ErrorParameters::NONE
        },
        ..SimConfig::default()
    })
    .expect("simulates");
    let survey = match sectors {
        // Three-sector pings (EM2040) get these phase centres, one-sector
        // pings (EM1002) the first.
        Some(o) => {
            let v = |k: usize| glam::DVec3::new(o[3 * k], o[3 * k + 1], o[3 * k + 2]);
            let tables = vec![
                SectorTable {
                    sectors: 3,
                    offsets_m: vec![v(0), v(1), v(2)],
                },
                SectorTable {
                    sectors: 1,
                    offsets_m: vec![v(0)],
                },
            ];
            sim.survey
                .with_tx_sector_offsets(TxSectorOffsets::new(tables).expect("valid"))
        }
        None => sim.survey,
    };
    let surface = if quadric {
        SurfaceKind::Quadric
    } else {
        SurfaceKind::Plane
    };
    let (soundings, _) = select_soundings(&survey, &SelectionConfig::default());
    let eval = FitnessEvaluator::from_soundings(&survey, &soundings, surface, 0.06).expect("prepares");
    let params = with_site(
        ErrorParameters {
            latency_s,
            roll_scale,
            yaw_misalignment_rad: yaw_deg.to_radians(),
            lever_arm_error_x_m: dx,
            lever_arm_error_y_m: dy,
            ..Default::default()
        },
        site,
    );
    let fast = eval.rms_m(&params);
    let reference = reference::residuals(&survey, &params, &eval.soundings().to_vec(), surface).expect("solves");
    // A residual is a difference of depths: besides 1e-9 of the RMS, the
    // two paths' roundings of the depths themselves (polynomial series
    // and a layered trace against libm, ~1e-12 of a 180 m depth) are
    // allowed.
    let depth_m = sim.seabed.nominal_depth_m().abs();
    let tolerance_m = 1e-9 * reference.rms_m + 1e-12 * depth_m;
    prop_assert!(
        (fast - reference.rms_m).abs() <= tolerance_m,
        "{} vs {}",
        fast,
        reference.rms_m
    );
    let residuals = eval.residuals(&params).expect("solves");
    prop_assert_eq!(residuals.len(), reference.residuals.len());
    for (a, b) in residuals.iter().zip(&reference.residuals) {
        prop_assert!((a - b).abs() <= tolerance_m, "{} vs {}", a, b);
    }
    Ok(())
}

/// A case the property once found: deep water through a profile, a quadric
/// and large errors, where the residuals' absolute rounding (1.2·10⁻¹⁰ m
/// of a 180 m depth) exceeded 10⁻⁹ of a small RMS.
#[test]
fn deep_profile_quadric_case() {
    check_case(
        653,
        true,
        true,
        2.987231654735314,
        true,
        -0.03327073296598259,
        0.95,
        4.959506296533767,
        -1.691425950495527,
        2.113871772519763,
        -0.004354451997767695,
        (0.0, 0.0, 0.0, 0.0),
        None,
    )
    .expect("prepared equals reference");
}

/// A simulated line with a sound-speed profile, read as a vendor file
/// would be: rays from the bistatic offset origin instead of the
/// interchange midpoint.
fn offset_origin_survey(seed: u64, deep: bool) -> wobble_survey::Survey {
    let sim = simulate(&SimConfig {
        seed,
        pings: if deep { 6 } else { 12 },
        beams: Some(48),
        sonar: if deep { SonarKind::Em1002 } else { SonarKind::Em2040 },
        svp: true,
        errors: ErrorParameters {
            latency_s: 0.004,
            roll_scale: 1.01,
            ..ErrorParameters::NONE
        },
        ..SimConfig::default()
    })
    .expect("simulates");
    assert!(sim.survey.svp().is_some());
    sim.survey.with_ray_origin(RayOrigin::BistaticOffset)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// The prepared evaluator honours the survey's ray origin: with a
    /// profile and the bistatic offset start it equals the reference path
    /// to 1e-9 relative, in the RMS and in every residual.
    #[test]
    fn prepared_equals_reference_with_the_offset_origin(
        seed in 0u64..1000,
        deep in proptest::bool::weighted(0.3),
        quadric in proptest::bool::ANY,
        latency_s in -0.05f64..0.05,
        roll_scale in 0.95f64..1.05,
        yaw_deg in -5.0f64..5.0,
        dx in -3.0f64..3.0,
        dy in -3.0f64..3.0,
        site in SITE,
    ) {
        let survey = offset_origin_survey(seed, deep);
        let surface = if quadric { SurfaceKind::Quadric } else { SurfaceKind::Plane };
        let (soundings, _) = select_soundings(&survey, &SelectionConfig::default());
        let eval = FitnessEvaluator::from_soundings(&survey, &soundings, surface, 0.06).expect("prepares");
        let params = with_site(ErrorParameters {
            latency_s,
            roll_scale,
            yaw_misalignment_rad: yaw_deg.to_radians(),
            lever_arm_error_x_m: dx,
            lever_arm_error_y_m: dy,
            ..Default::default()
        }, site);
        let fast = eval.rms_m(&params);
        let reference = reference::residuals(&survey, &params, &eval.soundings().to_vec(), surface).expect("solves");
        prop_assert!((fast - reference.rms_m).abs() <= 1e-9 * reference.rms_m, "{} vs {}", fast, reference.rms_m);
        let residuals = eval.residuals(&params).expect("solves");
        prop_assert_eq!(residuals.len(), reference.residuals.len());
        for (a, b) in residuals.iter().zip(&reference.residuals) {
            prop_assert!((a - b).abs() <= 1e-9 * reference.rms_m, "{} vs {}", a, b);
        }
    }
}

/// The origin matters (the test above could not pass by ignoring it): on
/// the EM2040-like simulation (tx and rx centres 0.3 m apart) the two
/// origins move soundings by millimetres to centimetres, and the prepared
/// evaluator's positions follow the survey's origin exactly.
#[test]
fn prepared_positions_follow_the_ray_origin() {
    let offset = offset_origin_survey(7, false);
    let midpoint = offset.clone().with_ray_origin(RayOrigin::Midpoint);
    let (soundings, _) = select_soundings(&offset, &SelectionConfig::default());
    let params = ErrorParameters {
        latency_s: 0.01,
        roll_scale: 1.02,
        ..ErrorParameters::NONE
    };
    let mut largest_shift = 0.0f64;
    for (survey, other) in [(&offset, &midpoint), (&midpoint, &offset)] {
        let eval = FitnessEvaluator::from_soundings(survey, &soundings, SurfaceKind::Plane, 0.06).expect("prepares");
        let fast = eval.positions(&params);
        let own = reference::georeference(survey, &params, &eval.soundings().to_vec());
        let theirs = reference::georeference(other, &params, &eval.soundings().to_vec());
        for ((f, a), b) in fast.iter().zip(&own).zip(&theirs) {
            let (f, a, b) = (
                f.expect("solves"),
                a.clone().expect("solves"),
                b.clone().expect("solves"),
            );
            assert!((f - a).length() <= 1e-9 * (1.0 + a.length()), "{f:?} vs {a:?}");
            largest_shift = largest_shift.max((a - b).length());
        }
    }
    assert!(largest_shift > 0.005, "the origins differ by only {largest_shift} m");
}

/// `survey` with its profile replaced by a dense one: `points` depths over
/// the same range, speeds rounded to 0.1 m/s as vendor profiles record
/// them (so many layers have zero gradient), with a small ripple so that
/// the gradients also change sign.
fn with_dense_profile(survey: wobble_survey::Survey, points: usize) -> wobble_survey::Survey {
    let profile = survey.svp().expect("has a profile");
    let d = profile.depths_m();
    let (z0, z1) = (d[0], d[d.len() - 1]);
    let depths: Vec<f64> = (0..points)
        .map(|k| z0 + (z1 - z0) * k as f64 / (points - 1) as f64)
        .collect();
    let speeds = depths
        .iter()
        .map(|&z| ((profile.speed_at(z) + 0.4 * (z / 1.7).sin()) * 10.0).round() / 10.0)
        .collect();
    let dense = wobble_beam::SoundSpeedProfile::new(depths, speeds).expect("valid");
    wobble_survey::Survey::new(
        survey.installation().clone(),
        survey.attitude().clone(),
        survey.navigation().clone(),
        survey.pings().to_vec(),
        Some(dense),
    )
    .expect("valid")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// Dense profiles (100–400 points, many layers of zero gradient), both
    /// ray origins: the prepared evaluator's lockstep trace equals the
    /// reference path to 1e-9 relative, in the RMS and in every residual.
    #[test]
    fn prepared_equals_reference_with_a_dense_profile(
        seed in 0u64..1000,
        deep in proptest::bool::weighted(0.3),
        points in 100usize..400,
        offset in proptest::bool::ANY,
        latency_s in -0.05f64..0.05,
        roll_scale in 0.95f64..1.05,
        yaw_deg in -5.0f64..5.0,
        dx in -3.0f64..3.0,
        dy in -3.0f64..3.0,
        site in SITE,
    ) {
        let survey = offset_origin_survey(seed, deep)
            .with_ray_origin(if offset { RayOrigin::BistaticOffset } else { RayOrigin::Midpoint });
        let survey = with_dense_profile(survey, points);
        let (soundings, _) = select_soundings(&survey, &SelectionConfig::default());
        let eval = FitnessEvaluator::from_soundings(&survey, &soundings, SurfaceKind::Quadric, 0.06).expect("prepares");
        let params = with_site(ErrorParameters {
            latency_s,
            roll_scale,
            yaw_misalignment_rad: yaw_deg.to_radians(),
            lever_arm_error_x_m: dx,
            lever_arm_error_y_m: dy,
            ..Default::default()
        }, site);
        let fast = eval.rms_m(&params);
        let reference = reference::residuals(&survey, &params, &eval.soundings().to_vec(), SurfaceKind::Quadric).expect("solves");
        prop_assert!((fast - reference.rms_m).abs() <= 1e-9 * reference.rms_m, "{} vs {}", fast, reference.rms_m);
        let residuals = eval.residuals(&params).expect("solves");
        prop_assert_eq!(residuals.len(), reference.residuals.len());
        for (a, b) in residuals.iter().zip(&reference.residuals) {
            prop_assert!((a - b).abs() <= 1e-9 * reference.rms_m, "{} vs {}", a, b);
        }
    }
}
