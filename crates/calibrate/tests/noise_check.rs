//! The noise check of a site: over relief, a reciprocal pair's least
//! determined combination (the sound speed error with roll scale and
//! boresight) is biased by the soundings' range noise by many of its σ; the
//! check finds the bias by doubling the noise variance and widens the σ of
//! what moves so that they cover the truth.

use wobble_calibrate::{
    CalibrationConfig, LeftOutReason, Parameter, ParameterSet, SiteCalibration, SiteOptions, WarningCode,
    calibrate_site,
};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, SitePattern, simulate_site};
use wobble_survey::Survey;

/// A reciprocal pair of `line`s from site seed `seed`.
fn reciprocal(seed: u64, line: SimConfig) -> Vec<Survey> {
    simulate_site(&SiteConfig {
        pattern: SitePattern::Reciprocal,
        lines: 2,
        seed,
        line,
        ..SiteConfig::default()
    })
    .expect("simulates")
    .into_surveys()
}

/// A line of `pings` at 20 m over sand waves and roughness, with the
/// paper's combined wobble errors and depth noise `noise_fraction` of depth.
fn sand_wave_line(pings: usize, noise_fraction: f64) -> SimConfig {
    SimConfig {
        errors: ErrorParameters::PAPER_COMBINED,
        pings,
        sand_waves: Some((0.3, 25.0)),
        sand_wave_crest_direction_rad: Some(100f64.to_radians()),
        roughness_m: 0.05,
        depth_noise_fraction: noise_fraction,
        ..SimConfig::default()
    }
}

/// A reciprocal pair of 400-ping [`sand_wave_line`]s.
fn pair(seed: u64, noise_fraction: f64) -> Vec<Survey> {
    reciprocal(seed, sand_wave_line(400, noise_fraction))
}

/// The five and the patch test's roll, pitch and sound speed (a reciprocal
/// pair cannot see the boresight heading).
fn solve(lines: &[Survey], noise_check: bool) -> SiteCalibration {
    let config = CalibrationConfig {
        solve: ParameterSet::site().without(Parameter::BoresightHeading),
        ..CalibrationConfig::default()
    };
    let options = SiteOptions {
        noise_check,
        ..SiteOptions::default()
    };
    calibrate_site(lines, &config, &options, &mut |_| {}).expect("calibrates")
}

/// (error, σ) of `p` (σ `None` when it is not reported).
fn error_of(r: &SiteCalibration, p: Parameter) -> (f64, Option<f64>) {
    let truth = ErrorParameters::PAPER_COMBINED.to_all_array();
    let k = p.index();
    (
        r.calibration.parameters.to_all_array()[k] - truth[k],
        r.calibration.sigma[k],
    )
}

/// Each of `parameters` that is reported is within 3σ of the truth.
fn assert_covered(r: &SiteCalibration, parameters: &[Parameter]) {
    for &p in parameters {
        let (error, sigma) = error_of(r, p);
        if let Some(sigma) = sigma {
            println!(
                "{}: error {:.3e} {}, σ {:.3e}",
                p.cli_name(),
                p.to_display(error),
                p.display_unit(),
                p.to_display(sigma)
            );
            assert!(
                error.abs() <= 3.0 * sigma,
                "{}: error {error} beyond 3σ = {}",
                p.cli_name(),
                3.0 * sigma
            );
        }
    }
}

fn set_by_noise(r: &SiteCalibration, p: Parameter) -> bool {
    r.calibration
        .warnings
        .iter()
        .any(|w| w.code == WarningCode::SetByNoise && w.message.starts_with(p.cli_name()))
        || r.observability
            .left_out
            .iter()
            .any(|l| l.parameter == p && matches!(l.reason, LeftOutReason::SetByNoise { .. }))
}

#[test]
fn the_noise_check_widens_what_the_range_noise_biases() {
    let lines = pair(5, 0.0006);
    let without = solve(&lines, false);
    let with = solve(&lines, true);
    for w in &with.calibration.warnings {
        println!("warning [{}]: {}", w.code.as_str(), w.message);
    }
    // Without the check the sound speed error is far outside its σ.
    let (error, sigma) = error_of(&without, Parameter::SurfaceSoundSpeed);
    let sigma = sigma.expect("reported without the check");
    println!("without the check: Δc error {error:.4} m/s, σ {sigma:.4}");
    assert!(error.abs() > 4.0 * sigma, "no bias to catch: {error} vs σ {sigma}");
    // With it, what moved is named and every reported σ covers the truth.
    assert!(set_by_noise(&with, Parameter::SurfaceSoundSpeed));
    assert_covered(
        &with,
        &[
            Parameter::RollScale,
            Parameter::SurfaceSoundSpeed,
            Parameter::BoresightRoll,
            Parameter::BoresightPitch,
        ],
    );
    // The estimate itself is not changed by the check.
    assert_eq!(with.calibration.parameters, without.calibration.parameters);
}

#[test]
fn the_noise_check_leaves_a_flat_pair_alone() {
    let lines = reciprocal(
        1,
        SimConfig {
            errors: ErrorParameters::PAPER_COMBINED,
            pings: 600,
            depth_noise_fraction: 0.0003,
            ..SimConfig::default()
        },
    );
    let r = solve(&lines, true);
    for w in &r.calibration.warnings {
        println!("warning [{}]: {}", w.code.as_str(), w.message);
    }
    assert!(Parameter::ALL.iter().all(|&p| !set_by_noise(&r, p)));
}

/// All nine on a 600-ping reciprocal pair over sand waves with no site
/// errors (the site of `wobble simulate-site mid --lines 2 --pings 600
/// --sand-waves 0.3,25,100 --roughness-m 0.05`). The pair hardly sees
/// boresight heading with yaw misalignment; at the refinement's minimum
/// the smoothing check finds them moving by less than 2σ, and one
/// Gauss–Newton step on the noisier soundings moves them by a fraction of
/// what their minimum moves: the noise check refines the noisier site to
/// its minimum, and widens their σ to cover the truth. With one step this
/// test fails: neither is widened, and the command above reads heading
/// 0.080 ± 0.009° for a true 0.
#[test]
fn the_noise_check_covers_heading_with_yaw_on_a_reciprocal_pair() {
    let lines = reciprocal(
        SimConfig::default().seed,
        sand_wave_line(600, SimConfig::default().depth_noise_fraction),
    );
    let config = CalibrationConfig {
        solve: ParameterSet::site(),
        ..CalibrationConfig::default()
    };
    let r = calibrate_site(&lines, &config, &SiteOptions::default(), &mut |_| {}).expect("calibrates");
    for w in &r.calibration.warnings {
        println!("warning [{}]: {}", w.code.as_str(), w.message);
    }
    assert!(set_by_noise(&r, Parameter::BoresightHeading) || set_by_noise(&r, Parameter::YawMisalignment));
    assert_covered(&r, &[Parameter::YawMisalignment, Parameter::BoresightHeading]);
}
