//! Calibrations of simulated lines on the installations of the real sonar
//! files in `../shared/data`: transmitters mounted at 180°, receive heads
//! tilted ±35° to one side, lever arms and mount angles of real ships (each
//! file's installation as `wobble_formats` reads it, one per RX head).
//! The simulator forms only the beams such an array can: in front of its
//! face and at most 75° from broadside, so a tilted head sees one side of
//! the fan. Every fourth installation traces its rays through a sound-speed
//! profile. The injected errors (the paper's combined case) must come back
//! within the tolerances of the committed fixtures (`tests/fixtures.rs`).

use std::path::{Path, PathBuf};
use wobble_calibrate::{CalibrationConfig, calibrate};
use wobble_formats::survey::{ReadOptions, read_surveys};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};
use wobble_survey::{Installation, RayOrigin};

fn data_dir() -> PathBuf {
    PathBuf::from(wobble_testdata::DATA_DIR)
}

use wobble_testdata::missing;

/// (file and head, installation) of every head of every sample file that
/// reads (the cut files hold few position fixes: the navigation is
/// extrapolated, which does not touch the installation).
fn installations(dir: &Path) -> Vec<(String, Installation)> {
    let options = ReadOptions {
        nav_extrapolation_s: 10.0,
        ..ReadOptions::default()
    };
    // XTF gives no waterline; the simulation does not depend on it.
    let xtf_options = ReadOptions {
        installation: wobble_survey::InstallationPatch {
            ref_below_waterline_m: Some(0.0),
            ..Default::default()
        },
        ..options.clone()
    };
    let mut out = Vec::new();
    // GSF holds no installation (arrays at the reference point), so it adds nothing here.
    for sub in ["all", "kmall", "xtf"] {
        let options = if sub == "xtf" { &xtf_options } else { &options };
        let Ok(entries) = std::fs::read_dir(dir.join(sub)) else {
            continue;
        };
        let mut files: Vec<PathBuf> = entries.filter_map(|e| Some(e.ok()?.path())).collect();
        files.sort();
        for path in files {
            let name = path
                .file_name()
                .map_or(String::new(), |n| n.to_string_lossy().into_owned());
            match read_surveys(&path, options) {
                Ok(reads) => {
                    for r in reads {
                        out.push((format!("{name} head {}", r.rx_head), r.survey.installation().clone()));
                    }
                }
                Err(e) => println!("{name}: not read ({e})"),
            }
        }
    }
    out
}

/// The committed fixtures' tolerances: latency ms, roll scale, yaw °,
/// lever x m, lever y m.
const TOLERANCE: [f64; 5] = [0.3, 5e-4, 0.05, 0.01, 0.01];
/// From SI to the units of [`TOLERANCE`].
const UNIT: [f64; 5] = [1e3, 1.0, 180.0 / std::f64::consts::PI, 1.0, 1.0];

/// The estimate's errors in the units of [`TOLERANCE`].
fn errors(estimate: &ErrorParameters, truth: &ErrorParameters) -> [f64; 5] {
    let (e, t) = (estimate.to_array(), truth.to_array());
    std::array::from_fn(|i| (e[i] - t[i]) * UNIT[i])
}

const COMBINED: ErrorParameters = ErrorParameters::PAPER_COMBINED;

#[test]
fn combined_errors_are_recovered_on_every_real_installation() {
    let dir = data_dir();
    if missing(&dir) {
        return;
    }
    let found = installations(&dir);
    assert!(
        found.len() >= 10,
        "only {} installations read from {}",
        found.len(),
        dir.display()
    );
    let mut failures = Vec::new();
    for (k, (name, installation)) in found.into_iter().enumerate() {
        let installation = Installation {
            ray_origin: RayOrigin::Midpoint,
            ..installation
        };
        let sim = simulate(&SimConfig {
            seed: 100 + k as u64,
            errors: COMBINED,
            depth_m: Some(25.0),
            installation: Some(installation),
            max_steer_deg: 75.0,
            svp: k % 4 == 1,
            ..SimConfig::default()
        })
        .unwrap_or_else(|e| panic!("{name}: simulation failed: {e}"));
        let cal = match calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {}) {
            Ok(c) => c,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let error = errors(&cal.parameters, &COMBINED);
        let rays = if k % 4 == 1 { "profile" } else { "straight" };
        let mut line = format!("{name} ({rays} rays): {} soundings;", cal.soundings_used);
        if cal.soundings_used < 50_000 {
            failures.push(format!("{name}: only {} soundings used", cal.soundings_used));
        }
        for i in 0..5 {
            let (error, sigma) = (error[i], cal.sigma[i].map_or(f64::NAN, |s| s * UNIT[i]));
            line += &format!(" {error:+.4} (σ {sigma:.4})");
            if !(error.abs() <= TOLERANCE[i]) {
                failures.push(format!("{name}: parameter {i} off by {error} (σ {sigma})"));
            }
        }
        println!("{line}; warnings {:?}", cal.warnings);
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The two heads of a dual-head EM2040 share the motion sensor: simulated
/// with the same motion and errors on Belgica's two installations, they
/// calibrate jointly to the injected errors, and neither head alone
/// disagrees with the joint estimate.
#[test]
fn the_two_heads_of_a_dual_head_system_calibrate_jointly() {
    let path = data_dir().join("all/em2040_0077_20221109_123655_Belgica.all");
    if missing(&path) {
        return;
    }
    let options = ReadOptions {
        nav_extrapolation_s: 10.0,
        ..ReadOptions::default()
    };
    let heads = read_surveys(&path, &options).expect("reads");
    assert_eq!(heads.len(), 2);
    let lines: Vec<_> = heads
        .iter()
        .map(|r| {
            let installation = Installation {
                ray_origin: RayOrigin::Midpoint,
                ..r.survey.installation().clone()
            };
            // The same seed: the same seabed, motion and attitude record.
            simulate(&SimConfig {
                seed: 7,
                errors: COMBINED,
                depth_m: Some(25.0),
                installation: Some(installation),
                max_steer_deg: 75.0,
                ..SimConfig::default()
            })
            .expect("simulates")
            .survey
        })
        .collect();
    assert_eq!(lines[0].attitude(), lines[1].attitude());
    let joint =
        wobble_calibrate::calibrate_joint(&lines, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
    for (i, error) in errors(&joint.joint.parameters, &COMBINED).into_iter().enumerate() {
        println!("parameter {i}: joint error {error:+.5}");
        assert!(error.abs() <= TOLERANCE[i], "parameter {i} off by {error}");
    }
    assert!(joint.per_line.iter().all(Result::is_ok), "{:?}", joint.per_line);
    assert!(joint.inconsistent.is_empty(), "{:?}", joint.inconsistent);
}

/// Random errors across 80 % of the default search bounds (latency ±40 ms,
/// roll scale 0.96–1.04, yaw ±4°, lever arms ±2.4 m), random depths (15–60 m)
/// and line headings, on the simulator's own installation and the real ones
/// in turn: each comes back within the fixtures' tolerances.
#[test]
fn random_errors_within_the_bounds_are_recovered() {
    use rand::{RngExt, SeedableRng};
    let dir = data_dir();
    let mut choices: Vec<Option<Installation>> = vec![None];
    if !missing(&dir) {
        choices.extend(installations(&dir).into_iter().map(|(_, i)| {
            Some(Installation {
                ray_origin: RayOrigin::Midpoint,
                ..i
            })
        }));
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let mut failures = Vec::new();
    for k in 0..12 {
        let truth = ErrorParameters {
            latency_s: rng.random_range(-0.04..0.04),
            roll_scale: rng.random_range(0.96..1.04),
            yaw_misalignment_rad: rng.random_range(-4.0f64..4.0).to_radians(),
            lever_arm_error_x_m: rng.random_range(-2.4..2.4),
            lever_arm_error_y_m: rng.random_range(-2.4..2.4),
            ..ErrorParameters::NONE
        };
        let depth_m = rng.random_range(15.0..60.0);
        let heading_deg = rng.random_range(0.0..360.0);
        let installation = choices[(k * 5) % choices.len()].clone();
        let sim = simulate(&SimConfig {
            seed: 1000 + k as u64,
            errors: truth,
            depth_m: Some(depth_m),
            heading_deg,
            installation,
            max_steer_deg: 75.0,
            ..SimConfig::default()
        })
        .expect("simulates");
        let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
        let (t, errors) = (truth.to_array(), errors(&cal.parameters, &truth));
        println!("case {k}: truth {t:?}, depth {depth_m:.0} m, errors {errors:+.5?}");
        if (0..5).any(|i| errors[i].abs() > TOLERANCE[i]) {
            failures.push(format!("case {k}: truth {t:?}: errors {errors:?}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
