//! End-to-end tests of the `wobble` binary: `inspect` on the real sample
//! files (counts as in `shared/data/README.md`), `--json`, `calibrate` and
//! `apply` on vendor files, error messages, and the simulate → calibrate →
//! apply round trip.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn wobble(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wobble"))
        .args(args)
        .output()
        .expect("run wobble")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn sample(rel: &str) -> Option<PathBuf> {
    wobble_testdata::sample(rel)
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn inspect_all_matches_readme() {
    let Some(p) = sample("all/em2040_0077_20221109_123655_Belgica.all") else {
        return;
    };
    let o = wobble(&["inspect", s(&p)]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    // README: 1:4 A:8 C:4 I:1 N:10 P:8 R:1 U:1 X:9 Y:9 h:4 n:82
    assert!(
        out.contains("1:4 A:8 C:4 I:1 N:10 P:8 R:1 U:1 X:9 Y:9 h:4 n:82"),
        "{out}"
    );
    assert!(out.contains("pings       5 (10 ping datagrams, 2 RX heads)"), "{out}");
    assert!(out.contains("beams/ping  256 (256 valid)"), "{out}");
    assert!(out.contains("sonar EM2040"), "{out}");
    assert!(out.contains("A sensor 1, active: 404 samples"), "{out}");
    assert!(out.contains("100.0 Hz"), "{out}");
    assert!(out.contains("depth       15.01–15.38 m"), "{out}");
    assert!(out.contains("2022-11-09 12:36"), "{out}");
}

#[test]
fn inspect_kmall_matches_readme() {
    let Some(p) = sample("kmall/em2040p_eg_-7360358516350552537.kmall") else {
        return;
    };
    let o = wobble(&["inspect", s(&p)]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    // README: #IIP:1 #IOP:1 #MRZ(v3):25 #SKM(v1):1 #SPO:2 #CPO:2 #SVP(v1):1 #SVT:2 #SCL(v0):1
    for c in [
        "#IIP(v0):1",
        "#IOP(v0):1",
        "#MRZ(v3):25",
        "#SKM(v1):1",
        "#SPO(v0):2",
        "#CPO(v0):2",
        "#SVP(v1):1",
        "#SVT(v0):2",
        "#SCL(v0):1",
    ] {
        assert!(out.contains(c), "{c} in {out}");
    }
    assert!(out.contains("pings       25 "), "{out}");
    assert!(out.contains("512 (444–479 valid)"), "{out}");
    assert!(out.contains("#SKM sensor 0: 102 samples"), "{out}");
    assert!(out.contains("sonar EM2040P"), "{out}");
}

#[test]
fn inspect_gsf_matches_readme() {
    let Some(p) = sample("gsf/em302_GSF3_08_test_file.gsf") else {
        return;
    };
    let o = wobble(&["inspect", s(&p)]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    for c in [
        "HEADER:1",
        "SWATH_BATHY_SUMMARY:1",
        "COMMENT:2",
        "HISTORY:1",
        "PROCESSING_PARAMETERS:1",
        "SOUND_VELOCITY_PROFILE:1",
        "SWATH_BATHYMETRY_PING:8",
        "ATTITUDE:111",
    ] {
        assert!(out.contains(c), "{c} in {out}");
    }
    assert!(out.contains("pings       8 "), "{out}");
    assert!(out.contains("beams/ping  432"), "{out}");
    assert!(out.contains("10675 samples"), "{out}");
    assert!(out.contains("4 null"), "{out}");
    assert!(out.contains("profiles    1 (591 points)"), "{out}");
    assert!(out.contains("sonar EM302"), "{out}");
}

#[test]
fn inspect_json_parses() {
    let Some(p) = sample("all/em710_g_-7041029013895133878.all") else {
        return;
    };
    let o = wobble(&["inspect", s(&p), "--json"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("valid JSON");
    assert_eq!(v["format"], "all");
    assert_eq!(v["pings"], 10);
    assert_eq!(v["datagram_counts"]["N"], 10);
    assert_eq!(v["datagram_counts"]["A"], 4);
    assert_eq!(v["sonar_model"], "EM710");
    assert_eq!(v["attitude"][0]["samples"], 406);
}

#[test]
fn calibrate_a_short_sample_file_fails_clearly() {
    let Some(p) = sample("all/em710_g_-7041029013895133878.all") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("calibration.json");
    let o = wobble(&["calibrate", s(&p), "--out", s(&out), "--quiet"]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("too few pings") || err.contains("too little motion") || err.contains("span only"),
        "{err}"
    );
    assert!(err.contains("em710_g"), "the message names the file: {err}");
    // The conversion's warnings reach the user too.
    assert!(err.contains("warning:") && err.contains("skipped"), "{err}");
    assert!(!out.exists());
}

#[test]
fn apply_accepts_a_vendor_file() {
    let Some(p) = sample("kmall/em2042_OS02_-7271638332082878302.kmall") else {
        return;
    };
    let dir = tempfile::tempdir().expect("temp dir");
    let cal = dir.path().join("none.json");
    std::fs::write(
        &cal,
        r#"{"format": "wobble-calibration/1",
            "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                           "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0},
            "uncertainty_1sigma": {"latency_s": null, "roll_scale": null, "yaw_misalignment_deg": null,
                                   "lever_arm_error_x_m": null, "lever_arm_error_y_m": null},
            "rms_before_m": 0.0, "rms_after_m": 0.0, "soundings_used": 0, "evaluations": 0}"#,
    )
    .expect("write");
    let out = dir.path().join("soundings.csv");
    let o = wobble(&["apply", s(&p), "--calibration", s(&cal), "--out", s(&out)]);
    let (stdout, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(stdout.contains("corrected soundings"), "{stdout}");
    let csv = std::fs::read_to_string(&out).expect("output");
    let rows: Vec<&str> = csv.lines().collect();
    // A vendor file is anchored to the earth: UTM in the zone of its data.
    assert!(rows[0].starts_with("# CRS: EPSG:32"), "{}", rows[0]);
    assert_eq!(rows[1], "ping,beam,northing_m,easting_m,depth_m");
    assert!(rows.len() > 1000, "{} rows", rows.len());
    // Depths of the EM2042 OS02 line: 8.0–10.1 m below the water line.
    let depth: f64 = rows[2].rsplit(',').next().and_then(|d| d.parse().ok()).expect("depth");
    assert!((7.5..10.5).contains(&depth), "{depth}");
    let column = |row: &str, k: usize| -> f64 { row.split(',').nth(k).and_then(|v| v.parse().ok()).expect("number") };
    assert!(
        (100_000.0..900_000.0).contains(&column(rows[2], 3)),
        "easting {}",
        rows[2]
    );
    // The same soundings in WGS 84 and in the local frame: one sounding's
    // geographic position lies within a few hundred metres of its local
    // position's distance from the origin (a line's extent), and the local
    // CSV keeps north and east.
    for (crs, header) in [
        ("EPSG:4326", "ping,beam,latitude_deg,longitude_deg,depth_m"),
        ("local", "ping,beam,north_m,east_m,depth_m"),
    ] {
        let other = dir.path().join(format!("{}.csv", crs.replace(':', "_")));
        let o = wobble(&[
            "apply",
            s(&p),
            "--calibration",
            s(&cal),
            "--out",
            s(&other),
            "--crs",
            crs,
        ]);
        assert!(o.status.success(), "{crs}: {}", text(&o).1);
        let other = std::fs::read_to_string(&other).expect("output");
        let lines: Vec<&str> = other.lines().collect();
        assert_eq!(lines[1], header);
        assert_eq!(lines.len(), rows.len());
        let (a, b) = (column(lines[2], 2), column(lines[2], 3));
        if crs == "local" {
            assert!(a.hypot(b) < 2000.0, "{a} {b}");
        } else {
            assert!(a.abs() <= 90.0 && b.abs() <= 180.0, "{a} {b}");
        }
    }

    // A calibration written by hand (a manual patch test, another tool):
    // only `format` and `parameters`, or a null uncertainty. Zero
    // parameters give the same soundings as the full document above.
    for (name, document) in [
        (
            "minimal.json",
            r#"{"format": "wobble-calibration/1",
                "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                               "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0}}"#,
        ),
        (
            "null.json",
            r#"{"format": "wobble-calibration/1", "uncertainty_1sigma": null,
                "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                               "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0}}"#,
        ),
    ] {
        let hand = dir.path().join(name);
        std::fs::write(&hand, document).expect("write");
        let again = dir.path().join(format!("{name}.csv"));
        let o = wobble(&["apply", s(&p), "--calibration", s(&hand), "--out", s(&again)]);
        assert!(o.status.success(), "{name}: {}", text(&o).1);
        assert_eq!(std::fs::read_to_string(&again).expect("output"), csv, "{name}");
    }
}

#[test]
fn bad_paths_name_the_file() {
    for cmd in ["inspect", "calibrate"] {
        let o = wobble(&[cmd, "/nonexistent/dir/line_0001.all"]);
        let (_, err) = text(&o);
        assert!(!o.status.success());
        assert!(err.contains("/nonexistent/dir/line_0001.all"), "{cmd}: {err}");
    }
    // A file that is no sonar file at all.
    let dir = tempfile::tempdir().expect("temp dir");
    let junk = dir.path().join("notes.txt");
    std::fs::write(&junk, "not a sonar file").expect("write");
    let o = wobble(&["inspect", s(&junk)]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("notes.txt"), "{err}");
    // A damaged .all: the error names the file.
    let bad = dir.path().join("broken.all");
    std::fs::write(&bad, [0u8; 64]).expect("write");
    let o = wobble(&["calibrate", s(&bad), "--quiet"]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("broken.all"), "{err}");
}

#[test]
fn simulate_calibrate_apply_round_trip() {
    let dir = tempfile::tempdir().expect("temp dir");
    let line = dir.path().join("line");
    let cal = dir.path().join("calibration.json");
    let out = dir.path().join("corrected.csv");
    let o = wobble(&["simulate", s(&line), "--pings", "160"]);
    assert!(o.status.success(), "{}", text(&o).1);
    let o = wobble(&["calibrate", s(&line), "--out", s(&cal), "--quiet"]);
    assert!(o.status.success(), "{}", text(&o).1);
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&cal).expect("cal")).expect("json");
    let p = &doc["parameters"];
    // The simulation's defaults: 10 ms, 1.02, 2°, 0.5 m, 0.5 m.
    assert!((p["latency_s"].as_f64().unwrap_or(0.0) - 0.010).abs() < 0.001, "{p}");
    assert!((p["roll_scale"].as_f64().unwrap_or(0.0) - 1.02).abs() < 0.002, "{p}");
    assert!(
        (p["yaw_misalignment_deg"].as_f64().unwrap_or(0.0) - 2.0).abs() < 0.2,
        "{p}"
    );
    let o = wobble(&["apply", s(&line), "--calibration", s(&cal), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o).1);
    let n = std::fs::read_to_string(&out).expect("out").lines().count();
    assert!(n > 10_000, "{n}");
}

/// The R2Sonic XTF: `inspect` names the sonar and serial; `calibrate`
/// refuses it by the missing field's name until `--installation` gives
/// the waterline, then writes a calibration with the split-half check.
#[test]
fn xtf_is_refused_without_an_installation_and_calibrates_with_one() {
    let Some(p) = sample("xtf/r2sonic2026_0009_150708_R2Testing.xtf") else {
        return;
    };
    let o = wobble(&["inspect", s(&p)]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("sonar R2Sonic 2026, serial 100996-2026"), "{out}");
    assert!(out.contains("107:1204 3:1203 65:923"), "{out}");
    assert!(out.contains("pings       923"), "{out}");
    assert!(out.contains("3 sensor 0: 1203 samples"), "{out}");
    assert!(out.contains("19.2 pings/s"), "{out}");

    let dir = tempfile::tempdir().expect("temp dir");
    let cal = dir.path().join("calibration.json");
    let o = wobble(&["calibrate", s(&p), "--quiet", "--out", s(&cal)]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("ref_below_waterline_m") && err.contains("--installation"),
        "{err}"
    );
    assert!(!cal.exists(), "nothing written on a refusal");

    let inst = dir.path().join("installation.json");
    std::fs::write(
        &inst,
        r#"{"format": "wobble-interchange/1", "ref_below_waterline_m": 0.0}"#,
    )
    .expect("write");
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, r#"{"format": "wobble-interchange/1", "lever_arm_rx_m": [1, 2]}"#).expect("write");
    let o = wobble(&[
        "calibrate",
        s(&p),
        "--installation",
        s(&bad),
        "--quiet",
        "--out",
        s(&cal),
    ]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("bad.json") && err.contains("lever_arm_rx_m"), "{err}");

    // With the header's installation the halves agree on no parameter
    // (docs/validation.md): refused, each parameter named, nothing written.
    let split = |installation: &Path| {
        wobble(&[
            "calibrate",
            s(&p),
            "--installation",
            s(installation),
            "--split-half",
            "--quiet",
            "--out",
            s(&cal),
        ])
    };
    let o = split(&inst);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("the line supports none of the parameters"), "{err}");
    for name in [
        "latency",
        "roll_scale",
        "yaw_misalignment",
        "lever_arm_x",
        "lever_arm_y",
    ] {
        assert!(err.contains(name), "{name}: {err}");
    }
    assert!(!cal.exists(), "nothing written on a refusal");

    // Without the check the same line calibrates, with the σ's caveat.
    let o = wobble(&[
        "calibrate",
        s(&p),
        "--installation",
        s(&inst),
        "--quiet",
        "--out",
        s(&cal),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("--split-half checks them"), "{out}");

    // Zero lever arms: only what the halves agree on is estimated.
    let zero = dir.path().join("zero.json");
    std::fs::write(
        &zero,
        r#"{"format": "wobble-interchange/1", "ref_below_waterline_m": 0.0,
            "lever_arm_tx_m": [0, 0, 0], "lever_arm_rx_m": [0, 0, 0]}"#,
    )
    .expect("write");
    let o = split(&zero);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("split-half check (pings 0:460 against 460:921)"), "{out}");
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&cal).expect("read")).expect("json");
    let checks = doc["split_half"]["checks"].as_array().expect("checks");
    assert_eq!(checks[0]["parameters"].as_array().expect("rows").len(), 5);
    let last = checks.last().expect("a check")["parameters"].as_array().expect("rows");
    assert!(!last.is_empty());
    for r in last {
        assert_eq!(r["consistent"], true, "every estimated parameter is supported: {r}");
        let key = r["parameter"].as_str().expect("key");
        assert!(doc["uncertainty_1sigma"][key].is_number(), "{key}: {doc}");
    }
    let dropped = doc["split_half"]["not_estimated"].as_array().expect("not_estimated");
    let warnings = doc["warnings"].as_array().expect("warnings");
    for d in dropped {
        let key = d.as_str().expect("key");
        assert!(
            doc["uncertainty_1sigma"][key].is_null(),
            "{key} is not estimated: {doc}"
        );
        assert!(
            warnings
                .iter()
                .any(|w| w.as_str().is_some_and(|w| w.contains("not estimated"))),
            "{doc}"
        );
    }
    assert_eq!(dropped.len() + last.len(), 5);
    let xyz = dir.path().join("soundings.xyz");
    let o = wobble(&[
        "apply",
        s(&p),
        "--installation",
        s(&zero),
        "--calibration",
        s(&cal),
        "--out",
        s(&xyz),
        "--format",
        "xyz",
    ]);
    assert!(o.status.success(), "{}", text(&o).1);
    assert!(std::fs::metadata(&xyz).expect("written").len() > 1000);
}
