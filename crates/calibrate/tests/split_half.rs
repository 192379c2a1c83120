//! The split-half check on simulated lines: the halves of a line whose
//! model holds agree within their combined σ, and the check names the
//! parameter whose halves were given different errors.

use wobble_calibrate::{CalibrationConfig, Parameter, SplitHalf, calibrate, calibrate_supported, split_half};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};

const COMBINED: ErrorParameters = ErrorParameters::PAPER_COMBINED;

#[test]
fn halves_of_a_simulated_line_agree_within_their_sigma() {
    let mut zs = Vec::new();
    for seed in [11, 12, 13] {
        let sim = simulate(&SimConfig {
            seed,
            pings: 400,
            errors: COMBINED,
            ..SimConfig::default()
        })
        .expect("simulation");
        let h = split_half(&sim.survey, &CalibrationConfig::default()).expect("halves calibrate");
        assert_eq!(h.first_pings, (0, 200));
        assert_eq!(h.second_pings, (200, 400));
        assert_eq!(h.comparisons.len(), 5, "every parameter compared");
        for c in &h.comparisons {
            println!(
                "seed {seed} {:<18} {:+.6} {:+.6} z {:.2}",
                c.parameter.cli_name(),
                c.first,
                c.second,
                c.z
            );
            zs.push(c.z);
        }
        assert!(h.inconsistent().is_empty(), "seed {seed}: {:?}", h.inconsistent());
    }
    // Honest σ: the halves' differences are not all far inside their σ either.
    let rms_z = (zs.iter().map(|z| z * z).sum::<f64>() / zs.len() as f64).sqrt();
    println!("RMS z over {} comparisons: {rms_z:.2}", zs.len());
    assert!(rms_z > 0.3 && rms_z < SplitHalf::LIMIT_SIGMA, "RMS z {rms_z}");
}

/// One line recorded twice, 10 ms apart in latency: the attitude of the
/// first recording before the middle ping, of the second after it.
fn spliced_latencies() -> wobble_survey::Survey {
    let line = |latency_s: f64| {
        simulate(&SimConfig {
            seed: 21,
            pings: 400,
            errors: ErrorParameters { latency_s, ..COMBINED },
            ..SimConfig::default()
        })
        .expect("simulation")
        .survey
    };
    let (early, late) = (line(0.005), line(0.015));
    let middle = &early.pings()[200];
    let t_mid = early.pings()[200].tx_time_s(&middle.beams[0]);
    let samples: Vec<_> = early
        .attitude()
        .samples()
        .filter(|s| s.time_s < t_mid)
        .chain(late.attitude().samples().filter(|s| s.time_s >= t_mid))
        .collect();
    let (installation, _, navigation, pings, svp) = early.into_parts();
    let attitude = wobble_motion::AttitudeSeries::new(samples).expect("attitude");
    wobble_survey::Survey::new(installation, attitude, navigation, pings, svp).expect("survey")
}

#[test]
fn halves_with_different_latency_are_flagged() {
    let h = split_half(&spliced_latencies(), &CalibrationConfig::default()).expect("halves calibrate");
    let latency = h
        .comparisons
        .iter()
        .find(|c| c.parameter == Parameter::Latency)
        .expect("latency compared");
    println!("{latency:?}");
    assert!((latency.difference - 0.010).abs() < 0.002, "{latency:?}");
    assert!(h.inconsistent().contains(&Parameter::Latency), "{:?}", h.comparisons);
}

/// Only the supported parameters are estimated. A line whose latency
/// changes half way has no constant installation: with the latency held at
/// zero the others disagree between the halves too, and the line is
/// refused with each parameter named. On a consistent line nothing is
/// dropped and the result is the plain calibration's. (The CLI test on the
/// R2Sonic line shows a partial result: only the across-track lever arm.)
#[test]
fn only_supported_parameters_are_estimated() {
    let e = calibrate_supported(&spliced_latencies(), &CalibrationConfig::default()).expect_err("refused");
    let text = e.to_string();
    assert!(
        text.contains("supports none of the parameters") && text.contains("latency"),
        "{text}"
    );

    let sim = simulate(&SimConfig {
        seed: 12,
        pings: 400,
        errors: COMBINED,
        ..SimConfig::default()
    })
    .expect("simulation");
    let config = CalibrationConfig::default();
    let s = calibrate_supported(&sim.survey, &config).expect("supported");
    assert!(s.dropped.is_empty(), "{:?}", s.dropped);
    assert_eq!(s.checks.len(), 1);
    let plain = calibrate(&sim.survey, &config, &mut |_| {}).expect("plain");
    assert_eq!(s.calibration.parameters, plain.parameters);
}
