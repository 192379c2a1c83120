//! A beam whose recorded geometry has no solution (its transmit and receive
//! cones do not meet) is left out of a calibration and of `apply` with a
//! warning naming it, instead of failing the line.

use wobble_calibrate::{CalibrationConfig, apply_calibration, calibrate};
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, simulate};
use wobble_survey::Survey;

#[test]
fn beams_without_a_solution_are_left_out_and_named() {
    let truth = ErrorParameters::PAPER_COMBINED;
    let sim = simulate(&SimConfig {
        pings: 400,
        errors: truth,
        ..SimConfig::default()
    })
    .expect("simulates");
    let beams_before = sim.survey.beam_count();
    let (inst, att, nav, mut pings, svp) = sim.survey.into_parts();
    // Cones of half-angle 90° − 60° about two nearly orthogonal axes do not meet.
    let spoiled = [(17usize, 40usize), (203, 100)];
    for &(p, b) in &spoiled {
        let beam = &mut pings[p].beams[b];
        beam.tx_steer_rad = 60f64.to_radians();
        beam.rx_steer_rad = 60f64.to_radians();
    }
    let (ping_number, beam_number) = (pings[17].ping, pings[17].beams[40].beam);
    let survey = Survey::new(inst, att, nav, pings, svp).expect("valid survey");

    let eval = FitnessEvaluator::new(&survey, &SelectionConfig::default(), SurfaceKind::Plane).expect("prepares");
    let u = eval.unsolvable().expect("two are left out");
    assert_eq!(u.count, 2);
    assert_eq!((u.first.ping, u.first.beam), (17, 40));
    assert_eq!(eval.len(), beams_before - 2);

    let cal = calibrate(&survey, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
    let warning = cal
        .warnings
        .iter()
        .find(|w| w.code == wobble_calibrate::WarningCode::Unsolvable && w.message.contains("left out"))
        .unwrap_or_else(|| panic!("no warning in {:?}", cal.warnings));
    assert!(
        warning.message.starts_with("2 selected soundings")
            && warning
                .message
                .contains(&format!("ping {ping_number} beam {beam_number}")),
        "{warning}"
    );
    let e = cal.parameters;
    assert!((e.latency_s - truth.latency_s).abs() < 3e-4, "{e:?}");
    assert!((e.roll_scale - truth.roll_scale).abs() < 5e-4, "{e:?}");

    let (corrected, skipped) = apply_calibration(&survey, &cal.parameters);
    assert_eq!(skipped, 2);
    assert_eq!(corrected.len(), beams_before - 2);
}
