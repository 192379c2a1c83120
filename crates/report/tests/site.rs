//! The site report on a small simulated calibration site: a reciprocal
//! pair over sand waves with the combined errors, calibrated with one
//! shared seabed surface; the surface rebuilt from the calibration, the
//! residuals about it before and after, the files, determinism, the
//! all-or-nothing writing and refused input.

use std::path::Path;
use std::sync::OnceLock;
use wobble_calibrate::{CalibrationConfig, SiteOptions, calibrate_site};
use wobble_motion::ErrorParameters;
use wobble_report::{
    REPORT_FILES, ReportError, SITE_REPORT_FILES, SiteLine, SiteReportInput, SiteReportOptions, SiteSurfaceSettings,
    TEMP_PREFIX, build_site_report, site_line_relief_file, write_site_report,
};
use wobble_sim::{SimConfig, SiteConfig, simulate_site};
use wobble_survey::{CalibrationDocument, Survey};

struct Case {
    surveys: Vec<Survey>,
    names: Vec<String>,
    calibration: CalibrationDocument,
}

/// Two reciprocal lines of 150 pings over 0.3 m sand waves (25 m, crests
/// 70° to the track) with 5 cm roughness, the combined errors, calibrated
/// as `wobble calibrate --joint` does.
fn case() -> &'static Case {
    static CASE: OnceLock<Case> = OnceLock::new();
    CASE.get_or_init(|| {
        let line = SimConfig {
            pings: 150,
            errors: ErrorParameters::PAPER_COMBINED,
            sand_waves: Some((0.3, 25.0)),
            sand_wave_crest_direction_rad: Some((SimConfig::default().heading_deg + 70.0).to_radians()),
            roughness_m: 0.05,
            ..SimConfig::default()
        };
        let site = simulate_site(&SiteConfig {
            seed: 5,
            line,
            ..SiteConfig::default()
        })
        .expect("simulates");
        let surveys = site.into_surveys();
        let result = calibrate_site(
            &surveys,
            &CalibrationConfig::default(),
            &SiteOptions::default(),
            &mut |_| {},
        )
        .expect("calibrates");
        Case {
            names: (1..=surveys.len()).map(|k| format!("line{k}")).collect(),
            surveys,
            calibration: result.to_document(),
        }
    })
}

fn input<'a>(case: &'a Case, calibration: CalibrationDocument) -> SiteReportInput<'a> {
    SiteReportInput {
        title: "test site".into(),
        lines: case
            .names
            .iter()
            .zip(&case.surveys)
            .map(|(name, survey)| SiteLine { name, survey })
            .collect(),
        calibration,
        command_line: "wobble report line1 line2 --calibration cal.json --out r".into(),
    }
}

fn surface_number(doc: &CalibrationDocument, key: &str) -> f64 {
    doc.extra["seabed_surface"][key].as_f64().expect("number")
}

/// Width, height and the number of distinct colours of a PNG.
fn decode(bytes: &[u8]) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let pixels: std::collections::HashSet<&[u8]> = buf[..info.buffer_size()].chunks(3).collect();
    (info.width, info.height, pixels.len())
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(TEMP_PREFIX))
        .collect()
}

#[test]
fn the_site_report_rebuilds_the_surface_and_shows_the_residuals_fall() {
    let case = case();
    let doc = &case.calibration;
    let (summary, files) = build_site_report(&input(case, doc.clone()), &SiteReportOptions::default()).expect("builds");

    // The surface is the calibration's: same cells and smoothing, and (up
    // to the calibration's last solver step) the same relief and RMS.
    assert!(summary.surface_from_calibration);
    assert_eq!(summary.cell_m, surface_number(doc, "cell_m"));
    assert_eq!(summary.smoothing_m, surface_number(doc, "smoothing_m"));
    assert_eq!(summary.nodes as f64, surface_number(doc, "nodes"));
    let relief = surface_number(doc, "relief_m");
    assert!(
        (summary.relief_m - relief).abs() <= 1e-3 * relief,
        "{} vs {relief}",
        summary.relief_m
    );
    let close = |a: f64, b: Option<f64>| {
        let b = b.expect("recorded");
        assert!((a - b).abs() <= 1e-3 * b, "{a} vs recorded {b}");
    };
    close(summary.rms_after_m, doc.rms_after_m);
    close(summary.rms_before_m, doc.rms_before_m);

    // Correcting the wobble brings every line, and the maps, onto the
    // shared surface.
    assert!(summary.rms_after_m < 0.5 * summary.rms_before_m, "{summary:?}");
    assert_eq!(summary.lines.len(), 2);
    for l in &summary.lines {
        assert!(l.rms_after_m < 0.5 * l.rms_before_m, "{l:?}");
        assert!(l.overlap > 0.8, "{l:?}");
    }
    assert_eq!(
        summary.lines.iter().map(|l| l.soundings).sum::<usize>(),
        summary.soundings
    );
    assert!(summary.residual_map_before.cells > 100);
    assert!(summary.residual_map_after.p95_m < summary.residual_map_before.median_m);

    // The files: one relief per line, every image embedded in the page.
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    // Every fixed name but the surface grid of the other format.
    for n in SITE_REPORT_FILES.iter().filter(|n| **n != "site_surface.asc") {
        assert!(names.contains(n), "{n} missing from {names:?}");
    }
    for k in 0..2 {
        assert!(names.contains(&site_line_relief_file(k).as_str()));
    }
    assert_eq!(summary.files, names);
    let bytes_of = |n: &str| &files.iter().find(|f| f.name == n).expect(n).bytes;
    let pngs: Vec<&str> = names.iter().copied().filter(|n| n.ends_with(".png")).collect();
    assert_eq!(pngs.len(), 4);
    for n in &pngs {
        let (w, h, colours) = decode(bytes_of(n));
        assert!(w > 300 && h > 300, "{n}: {w} × {h}");
        assert!(colours > 5, "{n} has {colours} colours");
    }
    let html = String::from_utf8(bytes_of("report.html").clone()).expect("utf8");
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), pngs.len());
    assert_eq!(html.matches("<img").count(), pngs.len());
    // The histogram inline, as written to its file.
    let svg = String::from_utf8(bytes_of("site_residuals.svg").clone()).expect("utf8");
    let doc = roxmltree::Document::parse(&svg).expect("the chart is XML");
    assert!(
        doc.descendants()
            .any(|n| n.has_tag_name("text") && n.text() == Some("Residual about the shared seabed surface, all lines"))
    );
    assert!(html.contains(svg.trim_end()));
    assert_eq!(html.matches("<svg ").count(), 1);
    for needle in [
        "shared seabed surface",
        "a plane per line",
        "line1",
        "line2",
        "yaw_misalignment",
        "as recorded in calibration.json",
    ] {
        assert!(html.contains(needle), "the page lacks `{needle}`");
    }
    // The surface grid: a GeoTIFF in the local frame (the simulation has
    // no anchor), one cell per node.
    let mut tif = tiff::decoder::Decoder::new(std::io::Cursor::new(bytes_of("site_surface.tif").clone())).expect("tif");
    let scale = tif.get_tag_f64_vec(tiff::tags::Tag::ModelPixelScaleTag).expect("scale");
    assert_eq!(scale[0], summary.cell_m);
    assert!(tif.get_tag_u16_vec(tiff::tags::Tag::GeoKeyDirectoryTag).is_err());
    assert_eq!(summary.surface_grid_epsg, None);
    assert!(html.contains("site_surface.tif</code>: GeoTIFF grids"));
    let json: serde_json::Value = serde_json::from_slice(bytes_of("site_summary.json")).expect("json");
    assert_eq!(json["lines"].as_array().map(Vec::len), Some(2));
}

/// Lines with a geodetic anchor: the surface grid resampled into the
/// anchor's UTM zone (EPSG:32632 at 54.18° N 7.89° E), as GeoTIFF or, on
/// request, an ESRI ASCII grid; about as many cells filled as nodes shown.
#[test]
fn anchored_lines_give_a_utm_surface_grid() {
    let case = case();
    let frame = wobble_survey::LocalFrame::new(54.18, 7.89);
    let surveys: Vec<Survey> = case.surveys.iter().map(|s| s.clone().with_origin(frame)).collect();
    let site_input = SiteReportInput {
        lines: case
            .names
            .iter()
            .zip(&surveys)
            .map(|(name, survey)| SiteLine { name, survey })
            .collect(),
        ..input(case, case.calibration.clone())
    };
    let (summary, files) = build_site_report(&site_input, &SiteReportOptions::default()).expect("builds");
    assert_eq!(summary.surface_grid_epsg, Some(32632));
    let bytes = &files.iter().find(|f| f.name == "site_surface.tif").expect("tif").bytes;
    let mut tif = tiff::decoder::Decoder::new(std::io::Cursor::new(bytes.clone())).expect("tif");
    let keys = tif
        .get_tag_u16_vec(tiff::tags::Tag::GeoKeyDirectoryTag)
        .expect("GeoKeys");
    assert!(keys.chunks(4).skip(1).any(|k| k == [3072, 0, 1, 32632]), "{keys:?}");
    let tie = tif.get_tag_f64_vec(tiff::tags::Tag::ModelTiepointTag).expect("tie");
    assert!(
        (tie[3] - 427_000.0).abs() < 3_000.0 && (tie[4] - 6_004_000.0).abs() < 6_000.0,
        "{tie:?}"
    );
    let tiff::decoder::DecodingResult::F32(values) = tif.read_image().expect("pixels") else {
        panic!("not float32");
    };
    let filled = values.iter().filter(|v| **v != wobble_report::GEOTIFF_NODATA).count();
    let options = SiteReportOptions {
        line: wobble_report::ReportOptions {
            grid_format: wobble_report::GridFormat::EsriAscii,
            ..wobble_report::ReportOptions::default()
        },
        ..SiteReportOptions::default()
    };
    let (_, files) = build_site_report(&site_input, &options).expect("builds");
    let asc = files.iter().find(|f| f.name == "site_surface.asc").expect("asc");
    let text = String::from_utf8(asc.bytes.clone()).expect("utf8");
    let asc_filled = text
        .lines()
        .skip(6)
        .flat_map(|l| l.split_whitespace())
        .filter(|v| *v != "-9999")
        .count();
    assert_eq!(asc_filled, filled, "the same grid in either format");
    assert!(!files.iter().any(|f| f.name == "site_surface.tif"));
    // Compare with the local grid of the unanchored lines.
    let (_, local) =
        build_site_report(&input(case, case.calibration.clone()), &SiteReportOptions::default()).expect("builds");
    let local_bytes = &local.iter().find(|f| f.name == "site_surface.tif").expect("tif").bytes;
    let mut local_tif = tiff::decoder::Decoder::new(std::io::Cursor::new(local_bytes.clone())).expect("tif");
    let tiff::decoder::DecodingResult::F32(local_values) = local_tif.read_image().expect("pixels") else {
        panic!("not float32");
    };
    let local_filled = local_values
        .iter()
        .filter(|v| **v != wobble_report::GEOTIFF_NODATA)
        .count();
    assert!(
        filled.abs_diff(local_filled) * 20 <= local_filled,
        "{filled} vs {local_filled}"
    );
}

#[test]
fn the_site_report_is_deterministic() {
    let case = case();
    let options = SiteReportOptions::default();
    let (_, a) = build_site_report(&input(case, case.calibration.clone()), &options).expect("first");
    let (_, b) = build_site_report(&input(case, case.calibration.clone()), &options).expect("second");
    assert_eq!(a, b);
}

#[test]
fn a_calibration_without_a_seabed_surface_gets_one_of_its_own() {
    let case = case();
    let mut doc = case.calibration.clone();
    doc.extra.remove("seabed_surface");
    doc.extra.remove("planes_estimate");
    let settings = SiteSurfaceSettings::from_calibration(&doc).expect("settings");
    assert!(!settings.from_calibration && settings.cell_m.is_none());
    let options = SiteReportOptions {
        residual_cell_m: Some(4.0),
        ..SiteReportOptions::default()
    };
    let (summary, files) = build_site_report(&input(case, doc), &options).expect("builds");
    assert!(!summary.surface_from_calibration);
    assert_eq!(summary.smoothing_m, 4.0 * summary.cell_m);
    assert_eq!(summary.residual_cell_m, 4.0);
    assert!(summary.rms_after_m < summary.rms_before_m);
    let html = String::from_utf8(files[0].bytes.clone()).expect("utf8");
    assert!(html.contains("records no seabed surface"));
}

#[test]
fn writing_replaces_only_report_files_and_is_all_or_nothing() {
    let case = case();
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("site_report");
    std::fs::create_dir_all(&dir).expect("dir");
    // An earlier single-line report, a site report of three lines, and a
    // file of the user's.
    for n in REPORT_FILES {
        std::fs::write(dir.join(n), "old").expect("write");
    }
    std::fs::write(dir.join(site_line_relief_file(2)), "old").expect("write");
    std::fs::write(dir.join("notes.txt"), "mine").expect("write");
    let site_input = input(case, case.calibration.clone());
    let summary = write_site_report(&dir, &site_input, &SiteReportOptions::default()).expect("writes");
    let mut present: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    present.sort();
    let mut expected = summary.files.clone();
    expected.push("notes.txt".into());
    expected.sort();
    assert_eq!(present, expected);
    assert!(temporaries(&dir).is_empty());

    // A target that cannot be replaced: the write fails and leaves the
    // report as it was.
    let html = std::fs::read(dir.join("report.html")).expect("html");
    std::fs::remove_file(dir.join("site_residuals.svg")).expect("remove");
    std::fs::create_dir(dir.join("site_residuals.svg")).expect("a directory in the way");
    let e = write_site_report(&dir, &site_input, &SiteReportOptions::default()).expect_err("refused");
    assert!(matches!(e, ReportError::Io { .. }), "{e}");
    assert!(e.to_string().contains("site_residuals.svg"), "{e}");
    assert_eq!(std::fs::read(dir.join("report.html")).expect("kept"), html);
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
}

#[test]
fn bad_input_is_refused_with_a_message() {
    let case = case();
    let options = SiteReportOptions::default();
    let mut none = input(case, case.calibration.clone());
    none.lines.clear();
    let e = build_site_report(&none, &options).expect_err("no line");
    assert!(e.to_string().contains("at least one line"), "{e}");

    let mut doc = case.calibration.clone();
    doc.extra.insert(
        "seabed_surface".into(),
        serde_json::json!({"kind": "shared_grid", "cell_m": 0.0, "smoothing_m": 2.0}),
    );
    let e = build_site_report(&input(case, doc), &options).expect_err("bad cell");
    assert!(e.to_string().contains("cell_m"), "{e}");

    let mut doc = case.calibration.clone();
    doc.parameters.latency_s = f64::NAN;
    let e = build_site_report(&input(case, doc), &options).expect_err("NaN");
    assert!(e.to_string().contains("finite"), "{e}");

    let bad_cell = SiteReportOptions {
        residual_cell_m: Some(-1.0),
        ..SiteReportOptions::default()
    };
    assert!(build_site_report(&input(case, case.calibration.clone()), &bad_cell).is_err());

    // A cell so small the grid would be too large: a typed error, no panic.
    let mut doc = case.calibration.clone();
    doc.extra.insert(
        "seabed_surface".into(),
        serde_json::json!({"kind": "shared_grid", "cell_m": 1e-3, "smoothing_m": 2.0}),
    );
    let e = build_site_report(&input(case, doc), &options).expect_err("too fine");
    assert!(e.to_string().contains("seabed surface"), "{e}");
}
