//! `wobble simulate-site` and the seabed options of `wobble simulate`
//! through the binary.

mod common;

use common::{json, ok, refused};
use wobble_survey::interchange::read_survey_dir;

#[test]
fn a_reciprocal_site_over_sand_waves() {
    let tmp = tempfile::tempdir().expect("tmp");
    let site = tmp.path().join("site");
    let s = site.to_str().expect("utf8");
    let out = ok(&[
        "simulate-site",
        s,
        "--pattern",
        "reciprocal",
        "--lines",
        "2",
        "--pings",
        "40",
        "--beams",
        "64",
        "--sand-waves",
        "0.3,25,70",
        "--roughness-m",
        "0.05",
        "--seabed-seed",
        "3",
        "--line-centre",
        "-120,40",
        "--seed",
        "9",
    ]);
    assert!(out.contains("2 reciprocal lines"), "{out}");
    let truth = json(&site.join("truth.json"));
    assert_eq!(truth["format"], "wobble-truth/1");
    assert_eq!(truth["parameters"]["latency_s"].as_f64(), Some(0.010));
    assert_eq!(truth["site"]["pattern"], "reciprocal");
    assert_eq!(truth["site"]["seabed_seed"], 3);
    let lines = truth["lines"].as_array().expect("lines");
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0]["heading_deg"].as_f64(), Some(30.0));
    assert_eq!(lines[1]["heading_deg"].as_f64(), Some(210.0));
    let mut spans = Vec::new();
    for (k, line) in lines.iter().enumerate() {
        let name = line["name"].as_str().expect("name");
        assert_eq!(name, format!("line{}", k + 1));
        let dir = site.join(name);
        // Each line keeps its own truth.json (for `wobble report`), with the
        // site's errors and seabed.
        let own = json(&dir.join("truth.json"));
        assert_eq!(own["parameters"], truth["parameters"]);
        assert_eq!(own["seabed"], truth["seabed"]);
        let survey = read_survey_dir(&dir).expect("an interchange directory");
        assert_eq!(survey.pings().len(), 40);
        // The line passes through the site's centre at its middle.
        let nav = survey.navigation().samples();
        let (north, east) = nav
            .iter()
            .map(|p| (p.north_m, p.east_m))
            .fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let n = nav.len() as f64;
        assert!(
            (north / n + 120.0).abs() < 1.0 && (east / n - 40.0).abs() < 1.0,
            "{north} {east}"
        );
        spans.push(survey.attitude().span_s());
    }
    assert!(spans[0].1 < spans[1].0, "attitude records overlap: {spans:?}");
    // Crests at 70° from north: the wave vector at -20°.
    let waves = truth["seabed"]["components"].as_array().expect("components");
    let direction = waves.last().expect("sand waves")["direction_rad"]
        .as_f64()
        .expect("rad");
    assert!((direction - (-20f64).to_radians()).abs() < 1e-12, "{direction}");

    // A smaller site over the same directory leaves no stale line behind.
    ok(&["simulate-site", s, "--lines", "1", "--pings", "10", "--beams", "32"]);
    assert!(site.join("line1").join("beams.csv").is_file());
    assert!(!site.join("line2").exists());
    assert_eq!(
        json(&site.join("truth.json"))["lines"].as_array().map(Vec::len),
        Some(1)
    );
}

#[test]
fn cross_and_star_sites_and_a_bank() {
    let tmp = tempfile::tempdir().expect("tmp");
    let site = tmp.path().join("star");
    ok(&[
        "simulate-site",
        site.to_str().expect("utf8"),
        "--pattern",
        "star",
        "--lines",
        "3",
        "--pings",
        "20",
        "--beams",
        "32",
        "--bank",
        "1,60,45",
        "--heading-deg",
        "10",
    ]);
    let truth = json(&site.join("truth.json"));
    let headings: Vec<f64> = truth["lines"]
        .as_array()
        .expect("lines")
        .iter()
        .map(|l| l["heading_deg"].as_f64().expect("heading"))
        .collect();
    assert_eq!(headings, [10.0, 70.0, 130.0]);
    assert_eq!(truth["seabed"]["kind"], "relief");
    assert_eq!(truth["seabed"]["banks"][0]["height_m"].as_f64(), Some(1.0));
    assert!(site.join("line3").join("attitude.csv").is_file());
    let cross = tmp.path().join("cross");
    ok(&[
        "simulate-site",
        cross.to_str().expect("utf8"),
        "--pattern",
        "cross",
        "--pings",
        "10",
        "--beams",
        "32",
    ]);
    assert_eq!(
        json(&cross.join("truth.json"))["lines"][1]["heading_deg"].as_f64(),
        Some(120.0)
    );
}

#[test]
fn seabed_options_of_simulate() {
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    ok(&[
        "simulate",
        line.to_str().expect("utf8"),
        "--pings",
        "10",
        "--beams",
        "32",
        "--bank",
        "-0.5,40",
        "--sand-waves",
        "0.2,30",
        "--line-centre",
        "-10,-20",
        "--seabed-seed",
        "4",
    ]);
    let truth = json(&line.join("truth.json"));
    assert_eq!(truth["seabed_seed"], 4);
    assert_eq!(truth["seabed"]["banks"][0]["crest_north_m"].as_f64(), Some(-10.0));
    assert_eq!(truth["seabed"]["banks"][0]["height_m"].as_f64(), Some(-0.5));
}

#[test]
fn bad_site_options_are_refused_with_a_message() {
    let tmp = tempfile::tempdir().expect("tmp");
    let out = tmp.path().join("bad");
    let o = out.to_str().expect("utf8");
    refused(&["simulate-site", o, "--lines", "0"], "1 to 64 lines");
    refused(&["simulate-site", o, "--line-centre", "nan,0"], "not a finite number");
    refused(&["simulate-site", o, "--sand-waves", "0.3,-25"], "wavelength");
    refused(&["simulate-site", o, "--bank", "1,inf"], "not a finite number");
    refused(&["simulate-site", o, "--bank", "1"], "HEIGHT_M,WIDTH_M");
    refused(&["simulate", o, "--bank", "1,0"], "width");
    assert!(!out.exists());
}

/// The patch test through the binary: site errors injected by
/// `simulate-site`, written to truth.json, and solved by `calibrate --joint`
/// by default on a crossing site over a slope; a reciprocal pair over flat
/// ground names what it cannot see and leaves it out of calibration.json;
/// one line refuses them.
#[test]
fn the_patch_test_from_simulation_to_calibration() {
    let tmp = tempfile::tempdir().expect("tmp");
    let errors = [
        "--boresight-roll-deg",
        "0.3",
        "--boresight-pitch-deg",
        "-0.5",
        "--boresight-heading-deg",
        "1.2",
        "--sss-error-m-per-s",
        "3",
        "--pings",
        "300",
    ];
    let cross = tmp.path().join("cross");
    let c = cross.to_str().expect("utf8");
    let mut args = vec![
        "simulate-site",
        c,
        "--pattern",
        "cross",
        "--lines",
        "4",
        "--slope-deg",
        "5",
    ];
    args.extend(errors);
    ok(&args);
    let truth = json(&cross.join("truth.json"));
    assert_eq!(truth["parameters"]["boresight_heading_deg"].as_f64(), Some(1.2));
    assert_eq!(
        truth["parameters"]["surface_sound_speed_error_m_per_s"].as_f64(),
        Some(3.0)
    );
    let out_json = tmp.path().join("cross.json");
    let lines: Vec<String> = (1..=4)
        .map(|k| cross.join(format!("line{k}")).display().to_string())
        .collect();
    let mut calibrate: Vec<&str> = vec!["calibrate"];
    calibrate.extend(lines.iter().map(String::as_str));
    calibrate.extend(["--joint", "--quiet", "--out", out_json.to_str().expect("utf8")]);
    let printed = ok(&calibrate);
    assert!(printed.contains("boresight_heading"), "{printed}");
    let cal = json(&out_json);
    let p = &cal["parameters"];
    let close = |key: &str, truth: f64, tolerance: f64| {
        let v = p[key].as_f64().unwrap_or(f64::NAN);
        assert!((v - truth).abs() <= tolerance, "{key} = {v}, truth {truth}");
    };
    close("boresight_roll_deg", 0.3, 0.01);
    close("boresight_pitch_deg", -0.5, 0.03);
    close("boresight_heading_deg", 1.2, 0.1);
    close("surface_sound_speed_error_m_per_s", 3.0, 0.5);
    close("latency_s", 0.010, 5e-4);
    assert!(cal["uncertainty_1sigma"]["boresight_heading_deg"].as_f64().is_some());
    assert_eq!(cal["observability"]["left_out"].as_array().map(Vec::len), Some(0));

    let pair = tmp.path().join("pair");
    let s = pair.to_str().expect("utf8");
    let mut args = vec!["simulate-site", s, "--lines", "2"];
    args.extend(errors);
    ok(&args);
    let pair_json = tmp.path().join("pair.json");
    let (l1, l2) = (pair.join("line1"), pair.join("line2"));
    let printed = ok(&[
        "calibrate",
        l1.to_str().expect("utf8"),
        l2.to_str().expect("utf8"),
        "--joint",
        "--quiet",
        "--out",
        pair_json.to_str().expect("utf8"),
    ]);
    assert!(printed.contains("boresight_heading is not observable"), "{printed}");
    let cal = json(&pair_json);
    assert!(
        cal["parameters"].get("boresight_heading_deg").is_none(),
        "{}",
        cal["parameters"]
    );
    let left: Vec<&str> = cal["observability"]["left_out"]
        .as_array()
        .expect("a list")
        .iter()
        .filter_map(|l| l["parameter"].as_str())
        .collect();
    assert!(left.contains(&"boresight_heading_deg"), "{left:?}");

    refused(
        &["calibrate", l1.to_str().expect("utf8"), "--solve", "site", "--quiet"],
        "need a calibration site",
    );
}
