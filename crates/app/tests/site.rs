//! The joint and site calibration through the application layer: the lines
//! read into one frame, the same estimates and document as the calibration
//! crate's own calls, refusals that name what is wrong, and the further
//! outputs (the corrected installation, the selection report).

use std::path::{Path, PathBuf};
use wobble_app::{
    AppError, CalibrateOptions, Heads, InstallationValues, JointEstimate, LineOptions, SandWaves,
    SiteSimulationOptions, Surface, calibrate_joint, line_dirs, read_inputs, remaining_path, uses_site_surface,
    write_selection_report,
};
use wobble_calibrate::{GlobalMethod, ParameterSet};
use wobble_survey::{CalibrationDocument, InstallationPatch, Survey};

/// A small reciprocal pair over sand waves, written under `dir`.
fn small_site(dir: &Path) -> Vec<PathBuf> {
    let options = SiteSimulationOptions {
        line: LineOptions {
            pings: 120,
            beams: Some(64),
            seed: 3,
            sand_waves: Some(SandWaves {
                amplitude_m: 0.2,
                wavelength_m: 25.0,
                crests_deg: Some(100.0),
            }),
            ..LineOptions::default()
        },
        ..SiteSimulationOptions::default()
    };
    let run = options.config().expect("config");
    let site = run.simulate(dir).expect("simulate");
    line_dirs(dir, &site)
}

fn read(paths: &[PathBuf]) -> Vec<(String, Survey)> {
    read_inputs(paths, Heads::One(1), &InstallationPatch::default())
        .expect("read")
        .into_iter()
        .map(|r| (r.name, r.survey))
        .collect()
}

fn json(doc: &CalibrationDocument) -> String {
    serde_json::to_string_pretty(doc).expect("json")
}

#[test]
fn a_site_through_the_app_layer_is_the_calibration_crates_site() {
    let tmp = tempfile::tempdir().expect("tmp");
    let paths = small_site(tmp.path());
    let lines = read(&paths);
    let names: Vec<String> = lines.iter().map(|(n, _)| n.clone()).collect();
    assert_eq!(names, paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>());
    let surveys: Vec<Survey> = lines.iter().map(|(_, s)| s.clone()).collect();
    let options = CalibrateOptions::default();
    assert!(uses_site_surface(2, &options) && !uses_site_surface(1, &options));

    // The calibration crate's own calls, which the flow must equal.
    let config = options.site_config().expect("site config");
    let direct =
        wobble_calibrate::calibrate_site(&surveys, &config, &options.site_options(), &mut |_| {}).expect("direct");
    let (per_line, inconsistent) = wobble_calibrate::per_line_checks(&surveys, &config, &direct.calibration);
    let mut want = direct.to_document();
    wobble_calibrate::add_per_line(&mut want, &names, &per_line, &inconsistent);

    let run = calibrate_joint(lines, &options, &mut |_| {}).expect("site");
    assert!(run.no_overlap.is_none() && run.fallback_note().is_none());
    let JointEstimate::Site(site) = &run.estimate else {
        panic!("two overlapping lines are a site");
    };
    assert_eq!(**site, direct);
    assert_eq!(run.recorded_installation(), surveys[0].installation());
    let comparison = run.estimate.planes_comparison();
    assert_eq!(
        comparison.iter().map(|c| c.parameter).collect::<Vec<_>>(),
        direct.planes.solved.members()
    );
    assert!(
        comparison
            .iter()
            .all(|c| c.minus_site_sigmas.is_some_and(f64::is_finite))
    );
    let checked = run.check_lines();
    assert_eq!(checked.checks.per_line, per_line);
    assert_eq!(json(&checked.to_document()), json(&want));
    // The injected 10 ms latency, found over the sand waves.
    let latency_s = checked.estimate.calibration().parameters.latency_s;
    assert!((latency_s - 0.010).abs() < 1e-3, "latency {latency_s} s");
}

#[test]
fn planes_per_line_are_the_calibration_crates_joint_calibration() {
    let tmp = tempfile::tempdir().expect("tmp");
    let paths = small_site(tmp.path());
    let lines = read(&paths);
    let names: Vec<String> = lines.iter().map(|(n, _)| n.clone()).collect();
    let surveys: Vec<Survey> = lines.iter().map(|(_, s)| s.clone()).collect();
    let options = CalibrateOptions {
        surface: Some(Surface::Plane),
        method: GlobalMethod::None,
        ..CalibrateOptions::default()
    };
    assert!(!uses_site_surface(2, &options));
    let config = options.config().expect("config");
    let direct = wobble_calibrate::calibrate_joint(&surveys, &config, &mut |_| {}).expect("direct");
    let run = calibrate_joint(lines.clone(), &options, &mut |_| {}).expect("planes");
    let JointEstimate::Planes(joint) = &run.estimate else {
        panic!("a plane per line was asked for");
    };
    assert_eq!(**joint, direct.joint);
    assert!(run.estimate.planes_comparison().is_empty());
    assert_eq!(
        json(&run.check_lines().to_document()),
        json(&direct.to_document(&names))
    );

    // A plane per line cannot see the site errors.
    let site_errors = CalibrateOptions {
        solve: Some(ParameterSet::site()),
        ..options
    };
    let e = calibrate_joint(lines, &site_errors, &mut |_| {}).expect_err("site errors on planes");
    assert!(matches!(e, AppError::SiteErrorsNeedASite), "{e}");
    assert!(e.to_string().contains("need a calibration site"), "{e}");
}

#[test]
fn a_bad_line_path_is_refused_with_its_name() {
    let tmp = tempfile::tempdir().expect("tmp");
    let paths = small_site(tmp.path());
    let missing = tmp.path().join("line9");
    let e = read_inputs(
        &[paths[0].clone(), missing.clone()],
        Heads::One(1),
        &InstallationPatch::default(),
    )
    .expect_err("missing line");
    assert_eq!(
        e.to_string(),
        format!("{}: no such file or directory", missing.display())
    );
    let e = read_inputs(&[paths[0].clone()], Heads::One(2), &InstallationPatch::default()).expect_err("head 2");
    assert!(e.to_string().contains("no RX head 2"), "{e}");
    let e = calibrate_joint(Vec::new(), &CalibrateOptions::default(), &mut |_| {}).expect_err("no line");
    assert!(matches!(e, AppError::NothingRead), "{e}");
}

#[test]
fn the_corrected_installation_and_the_selection_report_are_written() {
    let tmp = tempfile::tempdir().expect("tmp");
    // One line long enough to be calibrated alone.
    let path = tmp.path().join("line");
    let line = LineOptions {
        pings: 200,
        beams: Some(64),
        ..LineOptions::default()
    };
    line.config().expect("config").simulate(&path).expect("simulate");
    let lines = read(&[path]);
    let (name, survey) = &lines[0];
    let options = CalibrateOptions {
        method: GlobalMethod::None,
        flat_area: true,
        ..CalibrateOptions::default()
    };
    let config = options.config().expect("config");
    let report_path = tmp.path().join("selection.json");
    let report = write_selection_report(survey, &config.selection, &report_path)
        .expect("report")
        .expect("a flat-area report");
    assert!(report.soundings_kept > 0 && report.soundings_kept <= report.soundings_before);
    // As JSON values: a cell without a fit has a NaN curvature, written null.
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report_path).expect("reads")).expect("parses");
    assert_eq!(written, serde_json::to_value(&report).expect("value"));
    let no_flat_area = CalibrateOptions::default().config().expect("config").selection;
    let unused = tmp.path().join("unused.json");
    assert!(
        write_selection_report(survey, &no_flat_area, &unused)
            .expect("none")
            .is_none()
    );
    assert!(!unused.exists());

    let line = wobble_app::calibrate_line(
        std::borrow::Cow::Borrowed(survey),
        name,
        &CalibrateOptions {
            method: GlobalMethod::None,
            ..CalibrateOptions::default()
        },
        &mut |_| {},
    )
    .expect("calibrates");
    let values = InstallationValues::new(&line.calibration, survey.installation());
    assert!(values.lever_arms && !values.mounts);
    assert_eq!(values.latency_s, Some(line.calibration.parameters.latency_s));
    assert_eq!(values.surface_sound_speed_error_m_per_s, None);
    assert_eq!(
        InstallationValues::of(
            &line.calibration.parameters,
            line.calibration.solved,
            survey.installation()
        ),
        values
    );
    let shown = values.to_json();
    let corrected_x = values.corrected.installation.lever_arm_tx_m.x;
    assert_eq!(shown["lever_arm_tx_m"]["corrected"][0].as_f64(), Some(corrected_x));
    assert!(shown["mount_tx_deg"].is_null() && shown["surface_sound_speed_error_m_per_s"].is_null());
    assert_eq!(
        shown["yaw_misalignment_deg"].as_f64(),
        Some(line.calibration.parameters.yaw_misalignment_rad.to_degrees())
    );
    assert_eq!(
        shown["remaining"]["parameters"]["lever_arm_error_x_m"].as_f64(),
        Some(0.0)
    );
    let out = tmp.path().join("inst.json");
    let remaining = values.write(&out).expect("writes");
    assert_eq!(remaining, tmp.path().join("inst.remaining.json"));
    assert_eq!(remaining_path(&out), remaining);
    let read_back = wobble_survey::interchange::read_installation_patch(&out).expect("installation.json");
    assert_eq!(
        read_back.lever_arm_tx_m.map(|v| v.to_array()),
        Some(values.corrected.installation.lever_arm_tx_m.to_array())
    );
    let doc = CalibrationDocument::read(&remaining).expect("remaining calibration");
    assert_eq!(doc.parameters.lever_arm_error_x_m, 0.0);
    assert_eq!(doc.parameters.latency_s, line.calibration.parameters.latency_s);
    let e = values
        .write(&tmp.path().join("no-such-dir").join("inst.json"))
        .expect_err("no directory");
    assert!(e.to_string().starts_with("writing "), "{e}");
}

#[test]
fn lines_that_do_not_overlap_fall_back_to_a_plane_per_line_and_say_so() {
    let tmp = tempfile::tempdir().expect("tmp");
    let mut paths = Vec::new();
    for (name, seed, centre) in [("a", 2, (0.0, 0.0)), ("b", 4, (3000.0, 3000.0))] {
        let path = tmp.path().join(name);
        let line = LineOptions {
            pings: 200,
            beams: Some(64),
            seed,
            line_centre: Some(centre),
            ..LineOptions::default()
        };
        line.config().expect("config").simulate(&path).expect("simulate");
        paths.push(path);
    }
    let lines = read(&paths);
    let options = CalibrateOptions {
        method: GlobalMethod::None,
        ..CalibrateOptions::default()
    };
    let run = calibrate_joint(lines.clone(), &options, &mut |_| {}).expect("planes instead");
    assert!(matches!(run.estimate, JointEstimate::Planes(_)));
    assert!(matches!(
        run.no_overlap,
        Some(wobble_calibrate::CalibrateError::NoOverlap { .. })
    ));
    let note = run.fallback_note().expect("a note");
    assert!(note.contains("with a plane per line instead"), "{note}");
    // The wobble errors only: a plane per line cannot see the site errors.
    assert_eq!(run.estimate.calibration().solved, ParameterSet::site().wobble_part());
    // Asked for, the shared surface is refused rather than replaced.
    let seabed = CalibrateOptions {
        surface: Some(Surface::Seabed),
        ..options
    };
    let e = calibrate_joint(lines, &seabed, &mut |_| {}).expect_err("no shared seabed");
    assert!(matches!(
        e,
        AppError::CalibrateSite(wobble_calibrate::CalibrateError::NoOverlap { .. })
    ));
    assert_eq!(e.to_string(), "site calibration");
}
