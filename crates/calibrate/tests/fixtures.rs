//! The acceptance of the calibrator on every committed fixture: recover the
//! injected parameters within the tolerances, and correct the depths to
//! within 1 cm of the truth with no sounding beyond 0.2 % of depth.

use std::path::PathBuf;
use wobble_calibrate::{CalibrationConfig, apply_calibration, calibrate};
use wobble_fitness::quality::depth_difference_stats;
use wobble_fitness::{FlatAreaConfig, SelectionConfig};
use wobble_motion::ErrorParameters;
use wobble_survey::{TruthDocument, binary};

fn fixture(name: &str) -> (wobble_survey::Survey, ErrorParameters) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let survey = binary::read_survey(&dir.join(format!("{name}.wbs"))).expect("fixture reads");
    let truth = TruthDocument::read(&dir.join(format!("{name}.truth.json"))).expect("truth reads");
    (survey, truth.parameters.into())
}

/// Returns (parameter errors [ms, -, deg, m, m], max |Δz| m, γ %).
fn run(name: &str, selection: SelectionConfig) -> ([f64; 5], f64, f64) {
    let (survey, truth) = fixture(name);
    let config = CalibrationConfig {
        selection,
        ..CalibrationConfig::default()
    };
    let cal = calibrate(&survey, &config, &mut |_| {}).expect("calibrates");
    let e = cal.parameters.to_array();
    let t = truth.to_array();
    let errors = [
        (e[0] - t[0]) * 1e3,
        e[1] - t[1],
        (e[2] - t[2]).to_degrees(),
        e[3] - t[3],
        e[4] - t[4],
    ];
    let (corrected, _) = apply_calibration(&survey, &cal.parameters);
    let (reference, _) = apply_calibration(&survey, &truth);
    assert_eq!(corrected.len(), reference.len());
    let depth: Vec<f64> = corrected.iter().map(|s| s.depth_m).collect();
    let ref_depth: Vec<f64> = reference.iter().map(|s| s.depth_m).collect();
    let stats = depth_difference_stats(&depth, &ref_depth);
    println!(
        "{name}: errors latency {:+.4} ms, roll {:+.6}, yaw {:+.4}°, dx {:+.4} m, dy {:+.4} m; max|Δz| {:.4} m, γ {:.3} %; warnings {:?}",
        errors[0], errors[1], errors[2], errors[3], errors[4], stats.max_abs_m, stats.beyond_0_2_percent, cal.warnings
    );
    (errors, stats.max_abs_m, stats.beyond_0_2_percent)
}

fn assert_within_tolerances(name: &str) {
    let (e, max_dz, gamma) = run(name, SelectionConfig::default());
    assert!(e[0].abs() <= 0.3, "{name}: latency error {} ms", e[0]);
    assert!(e[1].abs() <= 5e-4, "{name}: roll scale error {}", e[1]);
    assert!(e[2].abs() <= 0.05, "{name}: yaw error {}°", e[2]);
    assert!(e[3].abs() <= 0.01, "{name}: lever x error {} m", e[3]);
    assert!(e[4].abs() <= 0.01, "{name}: lever y error {} m", e[4]);
    assert!(max_dz <= 0.010, "{name}: max |Δz| {max_dz} m");
    assert_eq!(gamma, 0.0, "{name}: γ {gamma} %");
}

#[test]
fn control_returns_zero() {
    assert_within_tolerances("control");
}
#[test]
fn roll_scale() {
    assert_within_tolerances("roll_scale");
}
#[test]
fn latency() {
    assert_within_tolerances("latency");
}
#[test]
fn yaw_misalignment() {
    assert_within_tolerances("yaw");
}
#[test]
fn lever_arms() {
    assert_within_tolerances("lever_arm");
}
#[test]
fn combined() {
    assert_within_tolerances("combined");
}
#[test]
fn deep_em1002_with_profile() {
    assert_within_tolerances("deep_em1002");
}

#[test]
fn sand_waves_with_and_without_flat_area_selection() {
    // Honest report: the plane cannot follow sand waves, so without
    // selection their relief leaks into the estimate; the quadric and the
    // flat-area selection are the remedies. Printed for docs/results.md.
    let plain = run("sand_waves", SelectionConfig::default());
    let flat = run(
        "sand_waves",
        SelectionConfig {
            flat_area: Some(FlatAreaConfig::default()),
            ..SelectionConfig::default()
        },
    );
    println!("sand waves: without selection {plain:?}\nwith flat-area selection {flat:?}");
}

/// Georeferencing each fixture with its true parameters reproduces the
/// simulator's seabed within the injected noise: the depth residuals about
/// the true seabed have mean ≈ 0 and standard deviation ≈ the injected
/// 0.03 % of depth.
#[test]
fn true_parameters_reproduce_each_fixture_seabed() {
    for name in [
        "control",
        "roll_scale",
        "latency",
        "yaw",
        "lever_arm",
        "combined",
        "sand_waves",
        "deep_em1002",
    ] {
        let (survey, truth_params) = fixture(name);
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
        let truth = TruthDocument::read(&dir.join(format!("{name}.truth.json"))).expect("truth");
        let seabed: wobble_sim::Seabed = serde_json::from_value(truth.seabed.clone()).expect("seabed");
        let noise_fraction = truth.extra["depth_noise_fraction"].as_f64().expect("noise");
        let (soundings, _) = apply_calibration(&survey, &truth_params);
        let residuals: Vec<f64> = soundings
            .iter()
            .map(|s| s.depth_m - seabed.depth_at(s.north_m, s.east_m))
            .collect();
        let n = residuals.len() as f64;
        let mean = residuals.iter().sum::<f64>() / n;
        let std = (residuals.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt();
        let expected = noise_fraction * seabed.nominal_depth_m();
        println!(
            "{name}: {} soundings, residual mean {mean:+.2e} m, std {std:.5} m (injected {expected:.5} m)",
            residuals.len()
        );
        assert!(mean.abs() < 4.0 * expected / n.sqrt(), "{name}: mean {mean}");
        assert!((std / expected - 1.0).abs() < 0.05, "{name}: std {std} vs {expected}");
    }
}

/// Without correction, the paper's Table 1 indices for our single-error
/// fixtures are of the same order as the paper's (max |Δz| within a factor
/// of five); docs/results.md has the full table and why they differ.
#[test]
fn uncorrected_table1_indices_are_of_the_papers_order() {
    for (name, paper_max_m) in [
        ("roll_scale", 0.073),
        ("latency", 0.110),
        ("yaw", 0.090),
        ("lever_arm", 0.097),
        ("combined", 0.160),
    ] {
        let (survey, truth) = fixture(name);
        let (before, _) = apply_calibration(&survey, &ErrorParameters::NONE);
        let (reference, _) = apply_calibration(&survey, &truth);
        let d: Vec<f64> = before.iter().map(|s| s.depth_m).collect();
        let r: Vec<f64> = reference.iter().map(|s| s.depth_m).collect();
        let s = depth_difference_stats(&d, &r);
        println!(
            "{name}: max {:.4} m (paper {paper_max_m}), σ {:.4} m, μ {:+.4} m, γ {:.2} %",
            s.max_abs_m, s.std_m, s.mean_m, s.beyond_0_2_percent
        );
        let ratio = s.max_abs_m / paper_max_m;
        assert!((0.2..5.0).contains(&ratio), "{name}: ratio {ratio}");
    }
}
