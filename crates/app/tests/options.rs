//! The options' defaults are the CLI's, they build the configurations the
//! CLI builds, and the runs refuse what the CLI refuses in its words.

use std::borrow::Cow;
use wobble_app::{
    CalibrateOptions, LineOptions, SandWaves, SiteSimulationOptions, calibrate_line, corrected_soundings, line_dirs,
    parse, read_line,
};
use wobble_calibrate::{CalibrationConfig, ParameterSet};
use wobble_motion::ErrorParameters;
use wobble_sim::{SimConfig, SiteConfig, SonarKind};
use wobble_survey::InstallationPatch;

fn small_line(dir: &std::path::Path, pings: usize) -> std::path::PathBuf {
    let out = dir.join("line");
    let options = LineOptions {
        pings,
        beams: Some(32),
        ..LineOptions::default()
    };
    let written = options.config().expect("config").simulate(&out).expect("simulate");
    assert_eq!(written.pings, pings);
    assert!(written.soundings > 0);
    out
}

#[test]
fn defaults_are_the_cli_defaults() {
    let sim = LineOptions::default().config().expect("config").config;
    assert_eq!(sim.seed, 1);
    assert_eq!(sim.pings, 400);
    assert_eq!(sim.errors.latency_s, 0.010);
    assert_eq!(sim.errors.roll_scale, 1.02);
    assert_eq!(sim.errors.yaw_misalignment_rad, 2f64.to_radians());
    assert_eq!(sim.sonar, SonarKind::Em2040);
    let cal = CalibrateOptions::default().config().expect("config");
    assert_eq!(cal, CalibrationConfig::default());
}

#[test]
fn the_default_line_is_the_paper_combined_case_and_nothing_else() {
    let sim = LineOptions::default().config().expect("config").config;
    assert_eq!(sim.errors, ErrorParameters::PAPER_COMBINED);
    assert_eq!(
        sim,
        SimConfig {
            errors: ErrorParameters::PAPER_COMBINED,
            ..SimConfig::default()
        }
    );
    let run = SiteSimulationOptions::default().config().expect("site config");
    assert!(run.warnings.is_empty());
    assert_eq!(
        run.config,
        SiteConfig {
            line: sim,
            ..SiteConfig::default()
        }
    );
    let on_site = CalibrateOptions::default().site_config().expect("site config");
    assert_eq!(on_site.solve, ParameterSet::site());
}

#[test]
fn bad_options_are_refused_with_the_parsers_words() {
    let bad = |f: fn(&mut CalibrateOptions)| {
        let mut o = CalibrateOptions::default();
        f(&mut o);
        o.config().expect_err("bad option").to_string()
    };
    let text = |e: wobble_app::AppError| e.to_string();
    assert!(
        parse::method("sa")
            .map_err(text)
            .expect_err("bad method")
            .contains("unknown method `sa` (expected de, ga or none)")
    );
    assert!(
        parse::solve("latency,pitch")
            .map_err(text)
            .expect_err("bad solve")
            .contains("unknown parameter `pitch`")
    );
    assert!(
        parse::solve("")
            .map_err(text)
            .expect_err("empty solve")
            .contains("no parameter to solve")
    );
    assert!(
        parse::line_surface("cubic")
            .map_err(text)
            .expect_err("bad surface")
            .contains("expected plane or quadric")
    );
    assert!(bad(|o| o.pings = Some((5, 5))).contains("B must be greater than A"));
    assert!(bad(|o| o.beam_angles = Some((60.0, 10.0))).contains("need 0 ≤ MIN < MAX ≤ 90"));
    assert!(
        parse::sonar("em712")
            .map_err(text)
            .expect_err("bad sonar")
            .contains("unknown sonar `em712`")
    );
}

#[test]
fn inputs_are_read_or_refused_as_the_cli_does() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let none = InstallationPatch::default();
    let missing = tmp.path().join("nope");
    let e = read_line(&missing, 1, &none).expect_err("missing");
    assert_eq!(
        e.to_string(),
        format!("{}: no such file or directory", missing.display())
    );
    let e = read_line(tmp.path(), 1, &none).expect_err("empty dir");
    assert!(
        e.to_string()
            .ends_with("a directory without beams.csv is not an interchange survey")
    );
    let line = small_line(tmp.path(), 20);
    let (survey, warnings) = read_line(&line, 1, &none).expect("read");
    assert!(warnings.is_empty());
    assert_eq!(survey.pings().len(), 20);
    let from = LineOptions {
        installation_from: Some(tmp.path().join("nope")),
        ..LineOptions::default()
    };
    let e = from.config().expect_err("no installation to take");
    assert_eq!(
        e.to_string(),
        format!("taking the installation from {}", missing.display())
    );
}

#[test]
fn too_short_a_line_is_refused_with_the_cli_chain() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let line = small_line(tmp.path(), 20);
    let (survey, _) = read_line(&line, 1, &InstallationPatch::default()).expect("read");
    let e =
        calibrate_line(Cow::Borrowed(&survey), "L", &CalibrateOptions::default(), &mut |_| {}).expect_err("too short");
    let source = std::error::Error::source(&e)
        .map(ToString::to_string)
        .unwrap_or_default();
    assert_eq!(e.to_string(), "calibrating L");
    assert!(source.starts_with("cannot calibrate: "), "{source}");
    let corrected = corrected_soundings(&survey, &ErrorParameters::NONE).expect("apply");
    assert_eq!(corrected.soundings.len() + corrected.skipped, survey.beam_count());
    assert!(corrected.soundings.iter().all(|s| (s.depth_m - 20.0).abs() < 5.0));
}

#[test]
fn a_site_is_written_one_directory_per_line() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let options = SiteSimulationOptions {
        line: LineOptions {
            pings: 30,
            beams: Some(24),
            sand_waves: Some(SandWaves {
                amplitude_m: 0.2,
                wavelength_m: 20.0,
                crests_deg: Some(100.0),
            }),
            ..LineOptions::default()
        },
        ..SiteSimulationOptions::default()
    };
    let run = options.config().expect("config");
    let site = run.simulate(tmp.path()).expect("site");
    let dirs = line_dirs(tmp.path(), &site);
    assert_eq!(dirs.len(), 2);
    assert!(dirs.iter().all(|d| d.join("beams.csv").exists()));
    assert!(tmp.path().join("truth.json").exists());
    assert_eq!(run.config.line.sand_waves, Some((0.2, 20.0)));
}
