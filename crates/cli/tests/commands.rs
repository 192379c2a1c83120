//! The main job end to end through the binary: simulate, calibrate (single
//! and joint), apply, report and batch.

use std::path::Path;
mod common;

use common::{ok, refused, wobble};

/// A calibration.json written by hand with the simulator's default errors
/// (the paper's combined case) and nothing else.
fn write_combined_calibration(path: &Path) {
    std::fs::write(
        path,
        r#"{"format": "wobble-calibration/1", "parameters": {"latency_s": 0.01, "roll_scale": 1.02,
            "yaw_misalignment_deg": 2.0, "lever_arm_error_x_m": 0.5, "lever_arm_error_y_m": 0.5}}"#,
    )
    .expect("write");
}

fn simulate(dir: &Path, seed: &str) {
    ok(&[
        "simulate",
        dir.to_str().expect("utf8"),
        "--pings",
        "160",
        "--seed",
        seed,
    ]);
}

#[test]
fn simulate_calibrate_apply_report() {
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    simulate(&line, "5");
    let cal = tmp.path().join("calibration.json");
    let out = ok(&[
        "calibrate",
        line.to_str().expect("utf8"),
        "--out",
        cal.to_str().expect("utf8"),
        "--quiet",
    ]);
    assert!(
        out.contains("latency") && out.contains("RMS about the surface"),
        "{out}"
    );
    let doc: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&cal).expect("written")).expect("json");
    assert_eq!(doc["format"], "wobble-calibration/1");
    let latency = doc["parameters"]["latency_s"].as_f64().expect("latency");
    assert!((latency - 0.010).abs() < 3e-4, "{latency}");
    let csv = tmp.path().join("s.csv");
    ok(&[
        "apply",
        line.to_str().expect("utf8"),
        "--calibration",
        cal.to_str().expect("utf8"),
        "--out",
        csv.to_str().expect("utf8"),
    ]);
    let text = std::fs::read_to_string(&csv).expect("csv");
    // A simulation without --origin has no geodetic anchor: the local frame, said so.
    assert!(text.starts_with("# CRS: the survey's local frame"), "{}", &text[..80]);
    assert_eq!(text.lines().nth(1), Some("ping,beam,north_m,east_m,depth_m"));
    assert!(text.lines().count() > 30_000);
    let xyz = tmp.path().join("s.xyz");
    ok(&[
        "apply",
        line.to_str().expect("utf8"),
        "--calibration",
        cal.to_str().expect("utf8"),
        "--out",
        xyz.to_str().expect("utf8"),
        "--format",
        "xyz",
    ]);
    let first = std::fs::read_to_string(&xyz).expect("xyz");
    assert!(first.starts_with("# CRS:"), "{}", &first[..60]);
    assert_eq!(first.lines().nth(1).expect("line").split(' ').count(), 3);
    let report = tmp.path().join("report");
    let out = ok(&[
        "report",
        line.to_str().expect("utf8"),
        "--calibration",
        cal.to_str().expect("utf8"),
        "--out",
        report.to_str().expect("utf8"),
    ]);
    assert!(out.contains("cell std"), "{out}");
    for f in ["report.html", "relief_compare.png", "cell_std.svg", "grid_after.tif"] {
        assert!(report.join(f).exists(), "{f}");
    }
    assert!(out.contains("grids in the survey's local frame"), "{out}");
}

/// `wobble report` of an anchored survey: GeoTIFF grids in its UTM zone
/// by default (the tags read back; `gdalinfo`, when installed, agrees),
/// ESRI ASCII grids with `--grid-format asc` (the GeoTIFFs then removed);
/// an unknown format is refused.
#[test]
fn report_grids_are_geotiff_in_the_data_crs() {
    use tiff::decoder::Decoder;
    use tiff::tags::Tag;
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    let s = |p: &Path| p.to_str().expect("utf8").to_string();
    ok(&["simulate", &s(&line), "--pings", "160", "--origin=-33.86,151.21"]);
    let cal = tmp.path().join("combined.json");
    write_combined_calibration(&cal);
    let report = tmp.path().join("report");
    let out = ok(&["report", &s(&line), "--calibration", &s(&cal), "--out", &s(&report)]);
    assert!(out.contains("grids in EPSG:32756 (WGS 84 / UTM zone 56S)"), "{out}");
    for name in ["grid_before.tif", "grid_after.tif"] {
        let path = report.join(name);
        let mut decoder =
            Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).expect("opens"))).expect("a TIFF");
        let (width, height) = decoder.dimensions().expect("size");
        assert!(width > 20 && height > 20, "{width} × {height}");
        let tie = decoder.get_tag_f64_vec(Tag::ModelTiepointTag).expect("tie point");
        // Sydney's UTM zone 56S: easting ~334 km, northing ~6252 km.
        assert!(
            (300_000.0..370_000.0).contains(&tie[3]) && (6_200_000.0..6_300_000.0).contains(&tie[4]),
            "{tie:?}"
        );
        let keys = decoder.get_tag_u16_vec(Tag::GeoKeyDirectoryTag).expect("GeoKeys");
        assert_eq!(&keys[12..16], &[3072, 0, 1, 32756]);
        if let Ok(info) = std::process::Command::new("gdalinfo").arg(&path).output() {
            let text = String::from_utf8_lossy(&info.stdout);
            assert!(text.contains("UTM zone 56S"), "{text}");
            assert!(text.contains(&format!("Size is {width}, {height}")), "{text}");
        }
    }
    let html = std::fs::read_to_string(report.join("report.html")).expect("html");
    assert!(html.contains("EPSG:32756 (WGS 84 / UTM zone 56S)"));
    ok(&[
        "report",
        &s(&line),
        "--calibration",
        &s(&cal),
        "--out",
        &s(&report),
        "--grid-format",
        "asc",
    ]);
    assert!(
        std::fs::read_to_string(report.join("grid_after.asc"))
            .expect("asc")
            .starts_with("ncols ")
    );
    assert!(!report.join("grid_after.tif").exists());
    refused(
        &[
            "report",
            &s(&line),
            "--calibration",
            &s(&cal),
            "--out",
            &s(&report),
            "--grid-format",
            "png",
        ],
        "unknown grid format",
    );
}

#[test]
fn joint_and_batch() {
    let tmp = tempfile::tempdir().expect("tmp");
    let a = tmp.path().join("lines/a");
    let b = tmp.path().join("lines/b");
    simulate(&a, "6");
    simulate(&b, "7");
    let refused = wobble(&["calibrate", a.to_str().expect("utf8"), b.to_str().expect("utf8")]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--joint"));
    let joint = tmp.path().join("joint.json");
    let out = ok(&[
        "calibrate",
        a.to_str().expect("utf8"),
        b.to_str().expect("utf8"),
        "--joint",
        "--quiet",
        "--out",
        joint.to_str().expect("utf8"),
    ]);
    // The two lines run over the same seabed: one shared seabed surface.
    assert!(out.contains("site estimate over 2 lines"), "{out}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&joint).expect("written")).expect("json");
    assert_eq!(doc["per_line"].as_array().map(|v| v.len()), Some(2));
    assert_eq!(doc["seabed_surface"]["kind"], "shared_grid");
    assert!(doc["seabed_surface"]["smoothing_m"].as_f64().is_some_and(|l| l > 0.0));
    assert!(doc["planes_estimate"]["parameters"].is_object());
    let planes = ok(&[
        "calibrate",
        a.to_str().expect("utf8"),
        b.to_str().expect("utf8"),
        "--joint",
        "--surface",
        "plane",
        "--quiet",
        "--out",
        joint.to_str().expect("utf8"),
    ]);
    assert!(planes.contains("joint estimate over 2 lines"), "{planes}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&joint).expect("written")).expect("json");
    assert!(doc.get("seabed_surface").is_none());
    // A broken line in the batch is reported without stopping the others.
    let bad = tmp.path().join("lines/c");
    std::fs::create_dir_all(&bad).expect("dir");
    std::fs::write(bad.join("beams.csv"), "nonsense\n").expect("write");
    let results = tmp.path().join("results");
    let lines = tmp.path().join("lines");
    ok(&[
        "batch",
        lines.to_str().expect("utf8"),
        "--out",
        results.to_str().expect("utf8"),
        "--jobs",
        "2",
    ]);
    let summary = std::fs::read_to_string(results.join("summary.csv")).expect("summary");
    assert_eq!(summary.lines().filter(|l| l.contains(",ok,")).count(), 2, "{summary}");
    assert_eq!(
        summary.lines().filter(|l| l.contains(",failed,")).count(),
        1,
        "{summary}"
    );
    assert!(results.join("a.calibration.json").exists());
}

#[test]
fn negative_injected_values_are_accepted() {
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("neg");
    ok(&[
        "simulate",
        line.to_str().expect("utf8"),
        "--pings",
        "20",
        "--latency-ms",
        "-25",
        "--yaw-deg",
        "-3",
        "--lever-dx",
        "-1.5",
        "--heading-deg",
        "0",
    ]);
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(line.join("truth.json")).expect("truth")).expect("json");
    assert_eq!(truth["parameters"]["latency_s"].as_f64(), Some(-0.025));
    assert_eq!(truth["parameters"]["lever_arm_error_x_m"].as_f64(), Some(-1.5));
}

#[test]
fn simulate_on_the_installation_of_another_input() {
    let tmp = tempfile::tempdir().expect("tmp");
    // A source with its own installation: an EM1002-like line.
    let source = tmp.path().join("source");
    ok(&[
        "simulate",
        source.to_str().expect("utf8"),
        "--pings",
        "20",
        "--sonar",
        "em1002",
    ]);
    let line = tmp.path().join("line");
    ok(&[
        "simulate",
        line.to_str().expect("utf8"),
        "--pings",
        "20",
        "--installation-from",
        source.to_str().expect("utf8"),
        "--max-steer-deg",
        "60",
    ]);
    let read = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("installation.json")).expect("reads")).expect("json")
    };
    let (a, b) = (read(&source), read(&line));
    // The source's recorded installation holds its lever-arm errors; the new
    // line adds its own to the same true installation, so the mounts match.
    assert_eq!(a["mount_tx_deg"], b["mount_tx_deg"]);
    assert_eq!(a["mount_rx_deg"], b["mount_rx_deg"]);
    assert_eq!(a["ref_below_waterline_m"], b["ref_below_waterline_m"]);
    // No beam steered beyond 60° from broadside.
    let beams = std::fs::read_to_string(line.join("beams.csv")).expect("reads");
    let mut rows = 0;
    for row in beams.lines().skip(1).filter(|l| !l.starts_with('#')) {
        let rx: f64 = row.split(',').nth(5).expect("rx column").parse().expect("number");
        assert!(rx.abs() <= 60.0 + 1e-9, "{row}");
        rows += 1;
    }
    assert!(rows > 1000, "{rows} beams");
    let out = wobble(&[
        "simulate",
        line.to_str().expect("utf8"),
        "--installation-from",
        "/no/such/input",
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/no/such/input"));
}

#[test]
fn receive_heads_are_chosen_with_head() {
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    simulate(&line, "3");
    let line = line.to_str().expect("utf8");
    let out = wobble(&["calibrate", line, "--head", "2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no RX head 2"));
    let out = wobble(&["calibrate", line, "--head", "0"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not a receive head"));
    let Some(dual) = wobble_testdata::sample("all/em2040_0077_20221109_123655_Belgica.all") else {
        return;
    };
    let dual = dual.to_str().expect("utf8");
    let stderr = |args: &[&str]| {
        let out = wobble(args);
        assert!(!out.status.success(), "{args:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    assert!(stderr(&["calibrate", dual, "--head", "3"]).contains("RX head 3 requested, the file has 2"));
    assert!(stderr(&["calibrate", dual, "--head", "all"]).contains("has 2 receive heads: add --joint"));
    // Both heads read and calibrated together: these 4 s are too short.
    let joint = stderr(&["calibrate", dual, "--head", "all", "--joint", "--quiet"]);
    assert!(joint.contains("too few pings: 6"), "{joint}");
    let head2 = stderr(&["calibrate", dual, "--head", "2", "--quiet"]);
    assert!(
        head2.contains("(head 2)") && head2.contains("too few pings: 3"),
        "{head2}"
    );
    let Some(gsf) = wobble_testdata::sample("gsf/em302_GSF3_08_test_file.gsf") else {
        return;
    };
    let gsf = gsf.to_str().expect("utf8");
    assert!(stderr(&["calibrate", gsf, "--head", "2"]).contains("RX head 2 requested, a GSF file is read as one head"));
}

/// The memory budget, measured on the binary: a 5·10^5-sounding line read
/// from its interchange files and calibrated peaks at most at 110 bytes of
/// resident memory per sounding (the survey, the evaluator, the binary and
/// the allocator all included; the relief check's seabed surface on 4 m
/// cells adds about 12 B to the calibration's 92 B). Linux only (the peak
/// is `VmHWM`).
#[test]
fn a_half_million_sounding_calibration_stays_within_110_bytes_per_sounding() {
    if !Path::new("/proc/self/status").exists() {
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let line = dir.path().join("line");
    let line = line.to_str().expect("utf8");
    ok(&["simulate", line, "--pings", "2000"]);
    let out = dir.path().join("c.json");
    let text = ok(&["calibrate", line, "--out", out.to_str().expect("utf8"), "--quiet"]);
    let report = text
        .lines()
        .find(|l| l.starts_with("peak resident memory"))
        .expect("the peak is reported");
    let per_sounding: f64 = report
        .split('(')
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|b| b.parse().ok())
        .expect("bytes per sounding");
    let soundings = text.contains("501779 soundings");
    assert!(soundings, "the default 2000-ping line: {text}");
    assert!(per_sounding <= 110.0, "{report}");
}

/// `wobble plan-site` prints the three patterns with a σ for what each
/// determines and a dash for what it cannot (the boresight heading on a
/// reciprocal pair), and refuses a depth that is not positive.
#[test]
fn plan_site_prints_what_each_pattern_determines() {
    let out = ok(&["plan-site", "--depth-m", "20", "--swath-deg", "120", "--pings", "150"]);
    let row = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("no row {name}: {out}"))
            .to_string()
    };
    let flat = row("reciprocal pair over flat ground");
    assert!(flat.contains('—'), "{flat}");
    let cross = row("two reciprocal pairs crossing over the slope");
    assert!(!cross.contains('—'), "{cross}");
    assert!(out.contains("boresight_heading (deg)"), "{out}");
    refused(&["plan-site", "--depth-m", "-3"], "--depth-m must be a positive");
}

/// `calibrate --out-installation`: the values to enter are printed, the
/// corrected installation.json holds the true lever arms (recorded − error),
/// and applying it with the remaining calibration gives the soundings of
/// the whole calibration.
#[test]
fn the_corrected_installation_applies_as_the_calibration() {
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    simulate(&line, "6");
    let (cal, inst) = (tmp.path().join("cal.json"), tmp.path().join("inst.json"));
    let s = |p: &Path| p.to_str().expect("utf8").to_string();
    let out = ok(&[
        "calibrate",
        &s(&line),
        "--out",
        &s(&cal),
        "--out-installation",
        &s(&inst),
        "--quiet",
    ]);
    assert!(out.contains("values to enter"), "{out}");
    assert!(out.contains("motion-sensor time delay: +"), "{out}");
    let remaining = tmp.path().join("inst.remaining.json");
    let recorded = common::json(&line.join("installation.json"));
    let corrected = common::json(&inst);
    let remaining_doc = common::json(&remaining);
    assert_eq!(remaining_doc["parameters"]["lever_arm_error_x_m"].as_f64(), Some(0.0));
    // The simulation's lever errors are +0.5 m in x and y.
    for (k, error) in [(0, 0.5), (1, 0.5), (2, 0.0)] {
        let (r, c) = (
            recorded["lever_arm_tx_m"][k].as_f64().expect("number"),
            corrected["lever_arm_tx_m"][k].as_f64().expect("number"),
        );
        assert!((r - c - error).abs() < 0.02, "axis {k}: recorded {r}, corrected {c}");
    }
    let (whole, parts) = (tmp.path().join("whole.csv"), tmp.path().join("parts.csv"));
    ok(&["apply", &s(&line), "--calibration", &s(&cal), "--out", &s(&whole)]);
    ok(&[
        "apply",
        &s(&line),
        "--installation",
        &s(&inst),
        "--calibration",
        &s(&remaining),
        "--out",
        &s(&parts),
    ]);
    let rows = |p: &Path| -> Vec<Vec<f64>> {
        std::fs::read_to_string(p)
            .expect("reads")
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
            .collect()
    };
    let (a, b) = (rows(&whole), rows(&parts));
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 1000);
    for (x, y) in a.iter().zip(&b) {
        for (u, v) in x.iter().zip(y) {
            // The CSV's 4 decimals: at most one unit of the last one apart.
            assert!((u - v).abs() <= 1.0001e-4, "{x:?} vs {y:?}");
        }
    }
}

/// Output into a pipe that is already closed (`wobble … | head`) ends the
/// process quietly: no panic, no backtrace.
#[test]
fn a_closed_pipe_ends_the_process_quietly() {
    use std::process::{Command, Stdio};
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    simulate(&line, "7");
    let mut child = Command::new(env!("CARGO_BIN_EXE_wobble"))
        .args(["calibrate", line.to_str().expect("utf8"), "--quiet", "--out"])
        .arg(tmp.path().join("cal.json"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runs");
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("waits");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// A simulation with `--origin` is anchored: origin.json is written, `apply`
/// writes UTM by default (the zone of the origin) and WGS 84 on request, a
/// LAS file with the CRS that the las crate reads back,
/// and the UTM and geographic positions of a sounding are the same point
/// (checked through the library's own inverse to a millimetre); without an
/// anchor a geodetic CRS is refused with the reason.
#[test]
fn an_anchored_simulation_applies_in_utm_and_wgs84() {
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    let s = |p: &Path| p.to_str().expect("utf8").to_string();
    ok(&["simulate", &s(&line), "--pings", "160", "--origin", "54.18,7.89"]);
    let origin = common::json(&line.join("origin.json"));
    assert_eq!(origin["latitude_deg"].as_f64(), Some(54.18));
    let cal = tmp.path().join("none.json");
    write_combined_calibration(&cal);
    let read = |crs: &str| -> (String, Vec<Vec<f64>>) {
        let out = tmp.path().join(format!("{}.csv", crs.replace(':', "_")));
        ok(&[
            "apply",
            &s(&line),
            "--calibration",
            &s(&cal),
            "--out",
            &s(&out),
            "--crs",
            crs,
        ]);
        let text = std::fs::read_to_string(&out).expect("csv");
        let first = text.lines().next().expect("comment").to_string();
        let rows = text
            .lines()
            .skip(2)
            .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
            .collect();
        (first, rows)
    };
    let (utm_crs, utm) = read("auto");
    assert!(utm_crs.contains("EPSG:32632 (WGS 84 / UTM zone 32N)"), "{utm_crs}");
    let (geo_crs, geo) = read("EPSG:4326");
    assert!(geo_crs.contains("EPSG:4326"), "{geo_crs}");
    let (_, local) = read("local");
    assert_eq!(utm.len(), geo.len());
    let frame = wobble_survey::LocalFrame::new(54.18, 7.89);
    let projector = wobble_survey::Crs::Utm { zone: 32, north: true }
        .projector(&frame)
        .expect("sets up");
    for ((u, g), l) in utm.iter().zip(&geo).zip(&local).step_by(97) {
        // The printed UTM position, back through the inverse, is the local one.
        let (n, e) = projector.unproject(u[2], u[3]).expect("inverts");
        assert!((n - l[2]).abs() < 2e-3 && (e - l[3]).abs() < 2e-3, "{u:?} vs {l:?}");
        // And the geographic position is the frame's map of it.
        let (lat, lon) = frame.to_geographic(l[2], l[3]);
        assert!((lat - g[2]).abs() < 1e-8 && (lon - g[3]).abs() < 1e-8, "{g:?}");
        assert_eq!(u[4], g[4]);
    }
    // LAS: the las crate's reader finds every sounding, the CRS's WKT, and
    // the UTM positions with z the height (−depth).
    let las_path = tmp.path().join("soundings.las");
    ok(&[
        "apply",
        &s(&line),
        "--calibration",
        &s(&cal),
        "--out",
        &s(&las_path),
        "--format",
        "las",
    ]);
    let mut reader = las::Reader::from_path(&las_path).expect("reads");
    let wkt = String::from_utf8_lossy(reader.header().get_wkt_crs_bytes().expect("a CRS")).into_owned();
    assert!(wkt.contains("UTM zone 32N") && wkt.contains("\"32632\""), "{wkt}");
    let points: Vec<las::Point> = reader.points().map(|p| p.expect("point")).collect();
    assert_eq!(points.len(), utm.len());
    for (p, u) in points.iter().zip(&utm).step_by(101) {
        assert!((p.x - u[3]).abs() < 2e-4 && (p.y - u[2]).abs() < 2e-4, "{p:?} vs {u:?}");
        assert!((p.z + u[4]).abs() < 2e-4, "{p:?} vs {u:?}");
    }
    // LAZ: the same points, compressed (smaller than the LAS), read back
    // through LASzip.
    let laz_path = tmp.path().join("soundings.laz");
    ok(&[
        "apply",
        &s(&line),
        "--calibration",
        &s(&cal),
        "--out",
        &s(&laz_path),
        "--format",
        "laz",
    ]);
    let mut reader = las::Reader::from_path(&laz_path).expect("reads the LAZ");
    assert!(reader.header().point_format().is_compressed);
    assert!(reader.header().get_wkt_crs_bytes().is_some());
    let compressed: Vec<las::Point> = reader.points().map(|p| p.expect("point")).collect();
    assert_eq!(compressed, points);
    let size = |p: &Path| std::fs::metadata(p).expect("written").len();
    assert!(
        size(&laz_path) < size(&las_path),
        "{} vs {}",
        size(&laz_path),
        size(&las_path)
    );
    let bare = tmp.path().join("bare");
    ok(&["simulate", &s(&bare), "--pings", "160"]);
    refused(
        &[
            "apply",
            &s(&bare),
            "--calibration",
            &s(&cal),
            "--out",
            &s(&tmp.path().join("x.csv")),
            "--crs",
            "EPSG:4326",
        ],
        "no geodetic anchor",
    );
}

/// `wobble grid`: a GeoTIFF in the UTM zone of an anchored survey whose
/// tags the tiff crate reads back (size, pixel scale, tie point inside the
/// data's UTM extent, the EPSG code, nodata) and whose filled cells hold the
/// depths; `gdalinfo`, when installed, agrees on the CRS and the size. An
/// `.asc` output is an ESRI ASCII grid; EPSG:4326 is refused.
#[test]
fn grid_writes_a_geotiff_in_the_data_crs() {
    use tiff::decoder::{Decoder, DecodingResult};
    use tiff::tags::Tag;
    let tmp = tempfile::tempdir().expect("tmp");
    let line = tmp.path().join("line");
    let s = |p: &Path| p.to_str().expect("utf8").to_string();
    ok(&["simulate", &s(&line), "--pings", "160", "--origin=-33.86,151.21"]);
    let cal = tmp.path().join("none.json");
    write_combined_calibration(&cal);
    let tif = tmp.path().join("depth.tif");
    let out = ok(&[
        "grid",
        &s(&line),
        "--calibration",
        &s(&cal),
        "--out",
        &s(&tif),
        "--resolution",
        "2",
    ]);
    assert!(out.contains("EPSG:32756"), "{out}");
    let mut decoder = Decoder::new(std::io::BufReader::new(std::fs::File::open(&tif).expect("opens"))).expect("a TIFF");
    let (width, height) = decoder.dimensions().expect("size");
    assert!(width > 20 && height > 20, "{width} × {height}");
    assert_eq!(
        decoder.get_tag_f64_vec(Tag::ModelPixelScaleTag).expect("scale"),
        vec![2.0, 2.0, 0.0]
    );
    let tie = decoder.get_tag_f64_vec(Tag::ModelTiepointTag).expect("tie point");
    // Sydney's UTM zone 56S: easting ~334 km, northing ~6252 km.
    assert!(
        (300_000.0..370_000.0).contains(&tie[3]) && (6_200_000.0..6_300_000.0).contains(&tie[4]),
        "{tie:?}"
    );
    let keys = decoder.get_tag_u16_vec(Tag::GeoKeyDirectoryTag).expect("GeoKeys");
    assert_eq!(&keys[12..16], &[3072, 0, 1, 32756]);
    let DecodingResult::F32(values) = decoder.read_image().expect("pixels") else {
        panic!("not float32");
    };
    let filled: Vec<f32> = values.iter().copied().filter(|v| *v != -9999.0).collect();
    assert!(
        filled.len() > values.len() / 4,
        "{} of {} filled",
        filled.len(),
        values.len()
    );
    assert!(filled.iter().all(|d| (15.0..25.0).contains(d)), "depths about 20 m");
    if let Ok(info) = std::process::Command::new("gdalinfo").arg(&tif).output() {
        let text = String::from_utf8_lossy(&info.stdout);
        assert!(text.contains("UTM zone 56S"), "{text}");
        assert!(text.contains(&format!("Size is {width}, {height}")), "{text}");
    }
    let asc = tmp.path().join("depth.asc");
    ok(&[
        "grid",
        &s(&line),
        "--calibration",
        &s(&cal),
        "--out",
        &s(&asc),
        "--resolution",
        "2",
    ]);
    assert!(std::fs::read_to_string(&asc).expect("asc").starts_with("ncols "));
    refused(
        &[
            "grid",
            &s(&line),
            "--calibration",
            &s(&cal),
            "--out",
            &s(&tif),
            "--crs",
            "EPSG:4326",
        ],
        "a grid needs square cells",
    );
}
