//! Joint calibration across lines recovers what a single line cannot.

use wobble_calibrate::{CalibrationConfig, calibrate, calibrate_joint};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

fn errors() -> ErrorParameters {
    ErrorParameters::PAPER_COMBINED
}

#[test]
fn joint_lines_share_one_parameter_vector_and_tighten_it() {
    // Three short lines with weak motion (a third of the paper's amplitudes),
    // different headings and seeds.
    let lines: Vec<_> = (0..3)
        .map(|i| {
            simulate(&SimConfig {
                seed: 900 + i,
                pings: 160,
                motion_scale: 0.35,
                heading_deg: 30.0 + 120.0 * i as f64,
                errors: errors(),
                ..SimConfig::default()
            })
            .expect("sim")
            .survey
        })
        .collect();
    let config = CalibrationConfig::default();
    let joint = calibrate_joint(&lines, &config, &mut |_| {}).expect("joint");
    let single = calibrate(&lines[0], &config, &mut |_| {}).expect("single");
    let t = errors().to_array();
    let j = joint.joint.parameters.to_array();
    println!(
        "joint {:?}\nsigma joint {:?}\nsigma single {:?}",
        joint.joint.parameters, joint.joint.sigma, single.sigma
    );
    for k in 0..5 {
        let (sj, ss) = (joint.joint.sigma[k].expect("sigma"), single.sigma[k].expect("sigma"));
        assert!(sj < ss, "parameter {k}: joint σ {sj} not below single-line σ {ss}");
        assert!((j[k] - t[k]).abs() < 4.0 * sj, "parameter {k}: {} vs {}", j[k], t[k]);
    }
    assert_eq!(joint.per_line.len(), 3);
    assert!(joint.inconsistent.is_empty(), "{:?}", joint.inconsistent);
}
