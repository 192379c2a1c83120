//! A calibration site: lines over one seabed with relief, calibrated with a
//! shared seabed surface, recover the errors that a plane per line gets
//! wrong; on flat ground the shared surface costs little.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wobble_calibrate::{
    CalibrationConfig, ProgressEvent, SiteCalibration, SiteOptions, Stage, calibrate, calibrate_site,
};
use wobble_motion::ErrorParameters;
use wobble_sim::{Bank, Seabed, SimConfig, Undulation, simulate};
use wobble_survey::Survey;

/// Sand waves (amplitude, wavelength, crest direction from north in
/// degrees) plus random roughness of `roughness_m` over 4–40 m
/// wavelengths, around 20 m.
fn relief(seed: u64, sand: Option<(f64, f64, f64)>, roughness_m: f64) -> Seabed {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut components = Vec::new();
    if roughness_m > 0.0 {
        for _ in 0..12 {
            components.push(Undulation {
                amplitude_m: roughness_m * rng.random_range(0.3..1.0) / 12f64.sqrt(),
                wavelength_m: rng.random_range(4.0..40.0),
                direction_rad: rng.random_range(0.0..std::f64::consts::TAU),
                phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
            });
        }
    }
    if let Some((amplitude_m, wavelength_m, crests_deg)) = sand {
        components.push(Undulation {
            amplitude_m,
            wavelength_m,
            direction_rad: (crests_deg + 90.0).to_radians(),
            phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
        });
    }
    Seabed::Undulating {
        depth_m: 20.0,
        slope_north: 0.0,
        slope_east: 0.0,
        components,
    }
}

/// `headings.len()` lines of `pings` pings through the origin over `seabed`.
fn site(seabed: &Seabed, headings: &[f64], pings: usize, seed: u64, errors: ErrorParameters) -> Vec<Survey> {
    headings
        .iter()
        .enumerate()
        .map(|(i, &heading_deg)| {
            simulate(&SimConfig {
                seed: seed + i as u64,
                pings,
                heading_deg,
                line_centre_m: Some((0.0, 0.0)),
                seabed: Some(seabed.clone()),
                errors,
                start_time_s: 1_700_000_000.0 + 1000.0 * i as f64,
                ..SimConfig::default()
            })
            .expect("simulates")
            .survey
        })
        .collect()
}

fn report(name: &str, truth: &ErrorParameters, r: &SiteCalibration) {
    let t = truth.to_array();
    let s = r.calibration.parameters.to_array();
    let p = r.planes.parameters.to_array();
    println!(
        "{name}: cell {} m, L {} m, nodes {}, relief {:.3} m, offsets {:?}",
        r.surface.cell_m, r.surface.smoothing_m, r.surface.nodes, r.surface.relief_m, r.surface.line_offsets_m
    );
    for rung in &r.surface.ladder {
        println!(
            "  L {:5.1} m noise {:.5} m edf {:.0} excess {:+.1} σ",
            rung.smoothing_m, rung.noise_m, rung.effective_parameters, rung.excess_sigmas
        );
    }
    for k in 0..5 {
        println!(
            "  {k}: truth {:+.6} site {:+.6} ± {:.6} (z {:+.2}) planes {:+.6} ± {:.6} (z {:+.2})",
            t[k],
            s[k],
            r.calibration.sigma[k].unwrap_or(f64::NAN),
            (s[k] - t[k]) / r.calibration.sigma[k].unwrap_or(f64::NAN),
            p[k],
            r.planes.sigma[k].unwrap_or(f64::NAN),
            (p[k] - t[k]) / r.planes.sigma[k].unwrap_or(f64::NAN),
        );
    }
    println!("  warnings {:?}", r.calibration.warnings);
}

/// The acceptance tolerances of the seabed-site work: latency 0.3 ms, roll
/// scale 3·10⁻⁴, yaw 0.03°, lever arms 1 cm, and each within 3σ.
fn assert_recovered(truth: &ErrorParameters, r: &SiteCalibration) {
    let t = truth.to_array();
    let s = r.calibration.parameters.to_array();
    // In the order of `ErrorParameters::to_array`.
    let tolerance = [3e-4, 3e-4, 0.03f64.to_radians(), 0.01, 0.01];
    for k in 0..5 {
        let error = (s[k] - t[k]).abs();
        let sigma = r.calibration.sigma[k].expect("σ");
        assert!(
            error <= tolerance[k],
            "parameter {k}: error {error} above {}",
            tolerance[k]
        );
        assert!(
            error <= 3.0 * sigma,
            "parameter {k}: error {error} beyond 3σ = {}",
            3.0 * sigma
        );
    }
}

#[test]
fn reciprocal_pair_over_sand_waves() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let seabed = relief(11, Some((0.3, 25.0, 30.0 + 70.0)), 0.05);
    let lines = site(&seabed, &[30.0, 210.0], 800, 40, truth);
    let r = calibrate_site(
        &lines,
        &CalibrationConfig::default(),
        &SiteOptions::default(),
        &mut |_| {},
    )
    .expect("site");
    report("sand waves, crests 70° to the track", &truth, &r);
    assert_recovered(&truth, &r);
}

#[test]
fn reciprocal_pair_over_sand_waves_crests_30_degrees_to_the_track() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let seabed = relief(12, Some((0.3, 25.0, 30.0 + 30.0)), 0.05);
    let lines = site(&seabed, &[30.0, 210.0], 800, 50, truth);
    let r = calibrate_site(
        &lines,
        &CalibrationConfig::default(),
        &SiteOptions::default(),
        &mut |_| {},
    )
    .expect("site");
    report("sand waves, crests 30° to the track", &truth, &r);
    assert_recovered(&truth, &r);
}

#[test]
fn reciprocal_pair_over_rough_seabed() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let seabed = relief(13, None, 0.1);
    let lines = site(&seabed, &[30.0, 210.0], 800, 60, truth);
    let r = calibrate_site(
        &lines,
        &CalibrationConfig::default(),
        &SiteOptions::default(),
        &mut |_| {},
    )
    .expect("site");
    report("roughness 0.1 m", &truth, &r);
    assert_recovered(&truth, &r);
}

#[test]
fn reciprocal_pair_over_a_bank() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let seabed = Seabed::Relief {
        depth_m: 20.0,
        slope_north: 0.0,
        slope_east: 0.0,
        components: Vec::new(),
        banks: vec![Bank {
            height_m: 1.0,
            width_m: 60.0,
            crest_direction_rad: 100f64.to_radians(),
            crest_north_m: 0.0,
            crest_east_m: 0.0,
        }],
    };
    let lines = site(&seabed, &[30.0, 210.0], 800, 70, truth);
    let r = calibrate_site(
        &lines,
        &CalibrationConfig::default(),
        &SiteOptions::default(),
        &mut |_| {},
    )
    .expect("site");
    report("bank 1 m × 60 m", &truth, &r);
    assert_recovered(&truth, &r);
}

#[test]
fn flat_seabed_costs_little_against_a_plane_per_line() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let lines = site(&Seabed::flat(20.0), &[30.0, 210.0], 800, 80, truth);
    let r = calibrate_site(
        &lines,
        &CalibrationConfig::default(),
        &SiteOptions::default(),
        &mut |_| {},
    )
    .expect("site");
    report("flat", &truth, &r);
    assert_recovered(&truth, &r);
    for k in 0..5 {
        let (site, plane) = (r.calibration.sigma[k].expect("σ"), r.planes.sigma[k].expect("σ"));
        assert!(
            site <= 1.3 * plane,
            "parameter {k}: σ {site} against the planes' {plane}"
        );
    }
}

/// One line over relief: every estimate outside its 3σ comes with a
/// warning that names the relief; a flat line gets no such warning.
#[test]
fn one_line_over_relief_is_named() {
    let truth = ErrorParameters::PAPER_COMBINED;
    for (roughness_m, seed) in [(0.1, 8), (0.0, 9)] {
        let sim = simulate(&SimConfig {
            seed,
            pings: 800,
            roughness_m,
            errors: truth,
            ..SimConfig::default()
        })
        .expect("simulates");
        let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
        let relief = cal.relief.expect("checked");
        let named = cal
            .warnings
            .iter()
            .any(|w| w.code == wobble_calibrate::WarningCode::Relief && w.message.starts_with("relief:"));
        let t = truth.to_array();
        let e = cal.parameters.to_array();
        let outside = (0..5).any(|k| (e[k] - t[k]).abs() > 3.0 * cal.sigma[k].expect("σ"));
        println!(
            "roughness {roughness_m}: {relief:?}, outside 3σ: {outside}, warnings {:?}",
            cal.warnings
        );
        assert!(!outside || named, "an estimate outside 3σ without a relief warning");
        assert_eq!(
            named,
            roughness_m > 0.0,
            "relief named over {roughness_m} m roughness: {named}"
        );
    }
}

/// A large site is first refined on a quarter of its soundings on cells
/// twice the size, the ladder walked at that minimum and the whole site
/// refined once: the same minimum as refining the whole site throughout
/// (within a few hundredths of σ, the same σ), in one of its steps.
#[test]
fn the_subsample_first_reaches_the_whole_sites_minimum() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let seabed = relief(12, Some((0.3, 25.0, 30.0 + 70.0)), 0.05);
    let lines = site(&seabed, &[30.0, 210.0], 500, 50, truth);
    let run = |subsample_above: usize| {
        let mut stages = Vec::new();
        let result = calibrate_site(
            &lines,
            &CalibrationConfig::default(),
            &SiteOptions {
                subsample_above,
                ..SiteOptions::default()
            },
            &mut |e| {
                if let ProgressEvent::Stage(s) = e {
                    stages.push(s);
                }
            },
        )
        .expect("site");
        (result, stages)
    };
    let ((whole, whole_stages), (first, first_stages)) = (run(usize::MAX), run(0));
    // The five alone: the subsample refined once, while the site is
    // prepared, and the whole site from its minimum after the ladder.
    use Stage::*;
    assert_eq!(
        first_stages,
        [PrepareLines, Planes, Layout, Subsample, Ladder, WholeSite, Summary]
    );
    assert_eq!(
        whole_stages,
        [PrepareLines, Planes, Layout, WholeSite, Ladder, WholeSite, Summary]
    );
    let (a, b) = (
        whole.calibration.parameters.to_array(),
        first.calibration.parameters.to_array(),
    );
    for k in 0..5 {
        let sigma = whole.calibration.sigma[k].expect("σ");
        let other = first.calibration.sigma[k].expect("σ");
        assert!(
            (a[k] - b[k]).abs() <= 0.05 * sigma,
            "parameter {k}: {} vs {} (σ {sigma})",
            a[k],
            b[k]
        );
        assert!(
            (sigma - other).abs() <= 0.01 * sigma,
            "parameter {k}: σ {sigma} vs {other}"
        );
    }
    assert_eq!(whole.surface.smoothing_m, first.surface.smoothing_m);
    // One step of the whole site from the subsample's minimum, ended by
    // its cost falling as its linearisation predicted.
    assert_eq!(first.iterations, 1, "against {} throughout", whole.iterations);
    assert_recovered(&truth, &first);
}
