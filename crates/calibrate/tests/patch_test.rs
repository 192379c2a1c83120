//! The patch test and the wobble in one adjustment: on a calibration site
//! the boresight angles and the surface sound speed error (interchange §3b)
//! are solved with the five wobble errors over one shared seabed surface;
//! what a site cannot observe is left out and named, not returned from the
//! prior.

use wobble_calibrate::{
    CalibrationConfig, LeftOutReason, Parameter, ParameterSet, SiteCalibration, SiteOptions, calibrate_site,
};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, SitePattern, simulate_site};
use wobble_survey::Survey;

/// The paper's combined wobble errors plus a patch test's: boresight roll
/// 0.3°, pitch −0.5°, heading 1.2°, surface sound speed error 3 m/s.
fn errors() -> ErrorParameters {
    ErrorParameters {
        boresight_roll_rad: 0.3f64.to_radians(),
        boresight_pitch_rad: (-0.5f64).to_radians(),
        boresight_heading_rad: 1.2f64.to_radians(),
        surface_sound_speed_error_m_per_s: 3.0,
        ..ErrorParameters::PAPER_COMBINED
    }
}

/// A site of `lines` EM2040-like lines at 20 m in `pattern` over `line`'s
/// seabed, with [`errors`].
fn site(pattern: SitePattern, lines: usize, seed: u64, line: SimConfig) -> Vec<Survey> {
    simulate_site(&SiteConfig {
        pattern,
        lines,
        seed,
        line: SimConfig {
            errors: errors(),
            ..line
        },
        ..SiteConfig::default()
    })
    .expect("simulates")
    .lines
    .into_iter()
    .map(|l| l.survey)
    .collect()
}

fn solve(lines: &[Survey], solve: ParameterSet) -> SiteCalibration {
    let config = CalibrationConfig {
        solve,
        ..CalibrationConfig::default()
    };
    calibrate_site(lines, &config, &SiteOptions::default(), &mut |_| {}).expect("calibrates")
}

fn print(name: &str, r: &SiteCalibration) {
    let truth = errors().to_all_array();
    let values = r.calibration.parameters.to_all_array();
    println!(
        "{name}: smoothing {} m, relief {:.3} m",
        r.surface.smoothing_m, r.surface.relief_m
    );
    for p in Parameter::ALL {
        let k = p.index();
        println!(
            "  {:<20} {:>12.5} ± {:<10} truth {:>10.5} {}",
            p.cli_name(),
            p.to_display(values[k]),
            r.calibration.sigma[k].map_or("-".into(), |s| format!("{:.5}", p.to_display(s))),
            p.to_display(truth[k]),
            p.display_unit()
        );
    }
    for w in &r.calibration.warnings {
        println!("  warning: {w}");
    }
}

/// Each of `expected` is solved, within `tolerance` (display units) of the
/// truth and within 3σ of it.
fn check(r: &SiteCalibration, expected: &[(Parameter, f64)]) {
    let truth = errors().to_all_array();
    let values = r.calibration.parameters.to_all_array();
    for &(p, tolerance) in expected {
        let k = p.index();
        assert!(r.calibration.solved.contains(p), "{} was not solved", p.cli_name());
        let error = values[k] - truth[k];
        let sigma = r.calibration.sigma[k].expect("a σ");
        assert!(
            p.to_display(error).abs() <= tolerance,
            "{}: error {} {} beyond {tolerance}",
            p.cli_name(),
            p.to_display(error),
            p.display_unit()
        );
        assert!(
            error.abs() <= 3.0 * sigma,
            "{}: error {} is {:.1}σ",
            p.cli_name(),
            p.to_display(error),
            error / sigma
        );
    }
}

/// The five wobble errors within the seabed-site tolerances; the patch
/// test's within the acceptance limits (0.01° roll, 0.03° pitch, 0.1°
/// heading, 0.5 m/s).
const ALL_NINE: [(Parameter, f64); 9] = [
    (Parameter::Latency, 0.5),
    (Parameter::RollScale, 5e-4),
    (Parameter::YawMisalignment, 0.05),
    (Parameter::LeverArmX, 0.02),
    (Parameter::LeverArmY, 0.02),
    (Parameter::BoresightRoll, 0.01),
    (Parameter::BoresightPitch, 0.03),
    (Parameter::BoresightHeading, 0.1),
    (Parameter::SurfaceSoundSpeed, 0.5),
];

/// Two reciprocal pairs crossing over a 5° slope: every one of the nine is
/// observable and recovered.
#[test]
fn a_crossing_pair_of_reciprocal_pairs_over_a_slope_recovers_all_nine() {
    let lines = site(
        SitePattern::Cross,
        4,
        11,
        SimConfig {
            pings: 400,
            slope_deg: 5.0,
            slope_direction_deg: 0.0,
            ..SimConfig::default()
        },
    );
    let r = solve(&lines, ParameterSet::site());
    print("cross over a 5° slope", &r);
    assert!(r.observability.left_out.is_empty(), "{:?}", r.observability.left_out);
    check(&r, &ALL_NINE);
}

/// The same over a slope with sand waves and roughness.
#[test]
fn the_same_over_sand_waves_on_a_slope() {
    let lines = site(
        SitePattern::Cross,
        4,
        12,
        SimConfig {
            pings: 400,
            slope_deg: 5.0,
            slope_direction_deg: 0.0,
            sand_waves: Some((0.25, 30.0)),
            roughness_m: 0.04,
            ..SimConfig::default()
        },
    );
    let r = solve(&lines, ParameterSet::site());
    print("cross over sand waves on a 5° slope", &r);
    check(&r, &ALL_NINE);
}

/// One reciprocal pair over flat ground sees boresight roll but not the
/// boresight heading or pitch: those are left out with the reason and the
/// line that would fix them, and not written to calibration.json.
#[test]
fn a_reciprocal_pair_over_flat_ground_says_what_it_cannot_see() {
    let lines = site(
        SitePattern::Reciprocal,
        2,
        13,
        SimConfig {
            pings: 400,
            ..SimConfig::default()
        },
    );
    let r = solve(&lines, ParameterSet::site());
    print("reciprocal pair over flat ground", &r);
    let left: Vec<Parameter> = r.observability.left_out.iter().map(|l| l.parameter).collect();
    for p in [Parameter::BoresightHeading, Parameter::BoresightPitch] {
        assert!(left.contains(&p), "{} reported: left out {left:?}", p.cli_name());
        assert!(!r.calibration.solved.contains(p));
        assert!(r.calibration.sigma[p.index()].is_none());
    }
    assert!(
        r.observability
            .left_out
            .iter()
            .any(|l| matches!(l.reason, LeftOutReason::NotObservable { .. })),
        "{:?}",
        r.observability.left_out
    );
    let doc = r.to_document();
    assert!(doc.parameters.boresight_heading_deg.is_none());
    assert!(doc.parameters.boresight_pitch_deg.is_none());
    let text = serde_json::to_string(&doc).expect("serialises");
    assert!(text.contains("boresight_heading is not"), "{text}");
    check(&r, &[(Parameter::BoresightRoll, 0.01)]);
}
