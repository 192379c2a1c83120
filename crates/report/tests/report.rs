//! End-to-end: simulate a line with wobble errors, calibrate, apply, and
//! report; check the files, the numbers and the all-or-nothing writing.

use std::collections::HashSet;
use std::path::Path;
use std::sync::OnceLock;
use wobble_calibrate::{CalibrationConfig, CorrectedSounding, apply_calibration, calibrate};
use wobble_motion::ErrorParameters;
use wobble_report::{
    GridFormat, KeyedSounding, REPORT_FILES, ReportError, ReportInput, ReportOptions, TEMP_PREFIX, build_report,
    write_report,
};
use wobble_sim::{SimConfig, simulate};

fn combined() -> ErrorParameters {
    ErrorParameters::PAPER_COMBINED
}

fn keyed(s: &[CorrectedSounding]) -> Vec<KeyedSounding> {
    s.iter()
        .map(|s| KeyedSounding {
            ping: s.ping,
            beam: s.beam,
            north_m: s.north_m,
            east_m: s.east_m,
            depth_m: s.depth_m,
        })
        .collect()
}

/// Simulates 150 pings with `errors`, calibrates with the default
/// configuration and builds the report input.
fn case(errors: ErrorParameters) -> ReportInput {
    let sim = simulate(&SimConfig {
        pings: 150,
        errors,
        seed: 7,
        ..SimConfig::default()
    })
    .expect("sim");
    let cal = calibrate(&sim.survey, &CalibrationConfig::default(), &mut |_| {}).expect("calibrates");
    let (before, _) = apply_calibration(&sim.survey, &ErrorParameters::NONE);
    let (after, _) = apply_calibration(&sim.survey, &cal.parameters);
    let truth: Vec<f64> = sim.true_soundings.iter().map(|p| p[2]).collect();
    let mut input =
        ReportInput::from_survey(&sim.survey, &keyed(&before), &keyed(&after), Some(&truth)).expect("input");
    input.set_calibration(&cal.to_document());
    input.title = "simulated combined case".into();
    input.command_line = "wobble report --test <here> & \"quoted\"".into();
    input
}

fn combined_case() -> &'static ReportInput {
    static CASE: OnceLock<ReportInput> = OnceLock::new();
    CASE.get_or_init(|| case(combined()))
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(TEMP_PREFIX))
        .collect()
}

/// What a GeoTIFF says of itself.
struct GeoTiffTags {
    width: u32,
    height: u32,
    scale: Vec<f64>,
    tie: Vec<f64>,
    epsg: Option<u16>,
}

fn read_geotiff(path: &Path) -> (GeoTiffTags, Vec<f32>) {
    use tiff::decoder::{Decoder, DecodingResult};
    use tiff::tags::Tag;
    let bytes = std::fs::read(path).expect("tif");
    let mut decoder = Decoder::new(std::io::Cursor::new(bytes)).expect("a TIFF");
    let (width, height) = decoder.dimensions().expect("size");
    let scale = decoder.get_tag_f64_vec(Tag::ModelPixelScaleTag).expect("scale");
    let tie = decoder.get_tag_f64_vec(Tag::ModelTiepointTag).expect("tie point");
    // The projected CRS key (3072) and its value.
    let epsg = decoder
        .get_tag_u16_vec(Tag::GeoKeyDirectoryTag)
        .ok()
        .and_then(|k| k.chunks(4).skip(1).find(|e| e[0] == 3072).map(|e| e[3]));
    assert_eq!(decoder.get_tag_ascii_string(Tag::GdalNodata).expect("nodata"), "-9999");
    let DecodingResult::F32(values) = decoder.read_image().expect("pixels") else {
        panic!("not float32");
    };
    assert_eq!(values.len(), (width * height) as usize);
    (
        GeoTiffTags {
            width,
            height,
            scale,
            tie,
            epsg,
        },
        values,
    )
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>, usize) {
    let bytes = std::fs::read(path).expect("png");
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    let channels = info.color_type.samples();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf, channels)
}

#[test]
fn the_input_from_a_survey_is_consistent() {
    let input = combined_case();
    let n = input.before.len();
    assert!(n > 30_000, "{n}");
    assert_eq!(input.after.len(), n);
    assert_eq!(input.truth_depth_m.as_ref().map(Vec::len), Some(n));
    assert!(input.beam_angle_deg.iter().all(|a| a.abs() < 75.0));
    let max_rate = input.roll_rate_deg_s.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(max_rate > 1.0 && max_rate < 10.0, "{max_rate}");
    assert!((input.heading_rad.to_degrees() - 30.0).abs() < 3.0);
    assert_eq!(input.parameters.len(), 5);
    assert!((input.parameters[0].estimate - 10.0).abs() < 1.0, "latency in ms");
    let c = input.correlation.as_ref().expect("correlation");
    assert_eq!(c.names.len(), 5);
    assert!((c.matrix[0][0] - 1.0).abs() < 1e-9);
}

#[test]
fn ripple_energy_drops_on_the_combined_case() {
    let (s, _) = build_report(combined_case(), &ReportOptions::default()).expect("report");
    println!(
        "ripple {:.3e} -> {:.3e}; cell std max {:.4} -> {:.4}, mean {:.4} -> {:.4}",
        s.ripple_energy_before_m2,
        s.ripple_energy_after_m2,
        s.cell_std_before.max_m,
        s.cell_std_after.max_m,
        s.cell_std_before.mean_m,
        s.cell_std_after.mean_m
    );
    assert!(s.ripple_energy_after_m2 < 0.5 * s.ripple_energy_before_m2);
    assert!(s.cell_std_after.mean_m < s.cell_std_before.mean_m);
    assert!(s.cell_std_mean_change_percent < -20.0);
    assert!(s.depth_difference_after.std_m < s.depth_difference_before.std_m);
    assert_eq!(s.depth_difference_reference, "truth");
    // The first difference (one cell) sees it too.
    let (s1, _) = build_report(
        combined_case(),
        &ReportOptions {
            ripple_lag_m: 0.0,
            ..ReportOptions::default()
        },
    )
    .expect("report");
    assert!(s1.ripple_energy_after_m2 < s1.ripple_energy_before_m2);
}

#[test]
fn ripple_energy_is_unchanged_on_an_error_free_control() {
    let input = case(ErrorParameters::NONE);
    let (s, _) = build_report(&input, &ReportOptions::default()).expect("report");
    let ratio = s.ripple_energy_after_m2 / s.ripple_energy_before_m2;
    println!("control ripple ratio {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.1, "{ratio}");
    assert!(s.cell_std_mean_change_percent.abs() < 10.0);
}

#[test]
fn the_report_files_are_complete_and_the_images_not_blank() {
    let dir = tempfile::tempdir().expect("tempdir");
    let summary = write_report(dir.path(), combined_case(), &ReportOptions::default()).expect("writes");
    for name in &summary.files {
        assert!(dir.path().join(name).is_file(), "{name}");
    }
    // Every name but the grids of the other format.
    assert_eq!(summary.files.len(), REPORT_FILES.len() - 2);
    let mut sizes = std::collections::HashMap::new();
    for name in summary.files.iter().filter(|n| n.ends_with(".png")) {
        let (w, h, buf, channels) = decode(&dir.path().join(name));
        assert_eq!(buf.len(), (w * h) as usize * channels, "{name}");
        let colours: HashSet<&[u8]> = buf.chunks(channels).collect();
        assert!(colours.len() > 500, "{name}: only {} colours", colours.len());
        let mean = buf.iter().map(|&b| b as f64).sum::<f64>() / buf.len() as f64;
        let var = buf.iter().map(|&b| (b as f64 - mean).powi(2)).sum::<f64>() / buf.len() as f64;
        assert!(var > 10.0, "{name}: variance {var}");
        sizes.insert(name.clone(), (w, h));
    }
    let (wb, hb) = sizes["relief_before.png"];
    let (wc, hc) = sizes["relief_compare.png"];
    assert_eq!(sizes["relief_after.png"], (wb, hb));
    assert!(wc > wb + wb / 2 && hc == hb, "{wc}×{hc} vs {wb}×{hb}");
    assert!(hb > 300 && wb > 300);

    // The charts: SVG that parses, with their size, text and a path per
    // series; the page holds each one as it is in its file.
    let html = std::fs::read_to_string(dir.path().join("report.html")).expect("html");
    for (name, view_box, series, texts) in [
        (
            "profile_residuals.svg",
            "0 0 1100 1120",
            8,
            &["Residual (m)", "Roll rate at transmit (°/s)", "After, starboard"][..],
        ),
        (
            "depth_differences.svg",
            "0 0 1100 600",
            2,
            &["Depth differences: depth \u{2212} true depth", "Soundings per bin"][..],
        ),
        (
            "cell_std.svg",
            "0 0 1100 600",
            2,
            &[
                "Depth σ in a cell (m)",
                "Depth σ per 28 m × 7 m cell (196 m², along × across track)",
            ][..],
        ),
    ] {
        let text = std::fs::read_to_string(dir.path().join(name)).expect("svg");
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(doc.root_element().attribute("viewBox"), Some(view_box), "{name}");
        let count = doc
            .descendants()
            .filter(|n| n.has_tag_name("path") && n.attribute("class") == Some("series"))
            .filter(|n| n.attribute("d").is_some_and(|d| d.contains('L')))
            .count();
        assert_eq!(count, series, "{name}: series drawn");
        for t in texts {
            assert!(
                doc.descendants().any(|n| n.has_tag_name("text") && n.text() == Some(t)),
                "{name}: no text {t}"
            );
        }
        assert!(html.contains(text.trim_end()), "{name} is not in the page as written");
    }
    // Self-contained: the maps embedded, nothing loaded from elsewhere.
    assert_eq!(html.matches("src=\"data:image/png;base64,").count(), 3);
    assert_eq!(html.matches("<svg ").count(), 3);
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    for needle in [
        "latency",
        "roll_scale",
        "lever_arm_y",
        " ± ",
        "Correlation",
        "\u{2212}5.9 %",
        "\u{2212}11.2 %",
        "wobble report --test &lt;here&gt; &amp; &quot;quoted&quot;",
        "largest per-cell depth std",
        "<figure id=\"profile_residuals\">",
        "GeoTIFF grids of mean depth",
    ] {
        assert!(html.contains(needle), "missing {needle}");
    }

    // The GeoTIFF grid: the maps' geometry (the simulation has no anchor:
    // the local frame, so no GeoKeys), its values the filled cells.
    assert_eq!(summary.grid_epsg, None);
    let (tags, values) = read_geotiff(&dir.path().join("grid_after.tif"));
    assert_eq!(
        (tags.width, tags.height),
        (summary.grid_nx as u32, summary.grid_ny as u32)
    );
    assert_eq!(tags.scale, vec![summary.resolution_m, summary.resolution_m, 0.0]);
    assert!(tags.epsg.is_none());
    let filled = values.iter().filter(|v| **v != wobble_report::GEOTIFF_NODATA).count();
    assert_eq!(filled, summary.filled_cells_after);
    let p = combined_case().after[0];
    let (x0, top) = (tags.tie[3], tags.tie[4]);
    assert!(p[1] > x0 && p[1] < x0 + tags.width as f64 * summary.resolution_m);
    assert!(p[0] < top && p[0] > top - tags.height as f64 * summary.resolution_m);

    // XYZ: east north depth.
    let xyz = std::fs::read_to_string(dir.path().join("soundings_after.xyz")).expect("xyz");
    assert_eq!(xyz.lines().count(), combined_case().after.len());
    let first: Vec<f64> = xyz
        .lines()
        .next()
        .expect("line")
        .split_whitespace()
        .map(|v| v.parse().expect("number"))
        .collect();
    assert!((first[0] - p[1]).abs() < 1e-3 && (first[1] - p[0]).abs() < 1e-3);
    assert!(temporaries(dir.path()).is_empty());
}

/// `GridFormat::EsriAscii`: ESRI ASCII grids of the same geometry, and
/// the GeoTIFFs of an earlier report in the directory removed.
#[test]
fn esri_ascii_grids_on_request() {
    let dir = tempfile::tempdir().expect("tempdir");
    write_report(dir.path(), combined_case(), &ReportOptions::default()).expect("GeoTIFF first");
    assert!(dir.path().join("grid_after.tif").is_file());
    let summary = write_report(
        dir.path(),
        combined_case(),
        &ReportOptions {
            grid_format: GridFormat::EsriAscii,
            ..ReportOptions::default()
        },
    )
    .expect("writes");
    assert!(!dir.path().join("grid_after.tif").exists() && !dir.path().join("grid_before.tif").exists());
    assert!(summary.files.contains(&"grid_before.asc".to_string()));
    let html = std::fs::read_to_string(dir.path().join("report.html")).expect("html");
    assert!(html.contains("ESRI ASCII grids of mean depth"));
    let asc = std::fs::read_to_string(dir.path().join("grid_after.asc")).expect("asc");
    let lines: Vec<&str> = asc.lines().collect();
    let field = |k: usize| -> f64 {
        lines[k]
            .split_whitespace()
            .nth(1)
            .and_then(|v| v.parse().ok())
            .expect("header value")
    };
    assert!(lines[0].starts_with("ncols ") && lines[4].starts_with("cellsize "));
    let (ncols, nrows) = (field(0) as usize, field(1) as usize);
    assert_eq!((ncols, nrows), (summary.grid_nx, summary.grid_ny));
    assert_eq!(lines.len(), 6 + nrows);
    assert!(lines[6..].iter().all(|l| l.split_whitespace().count() == ncols));
    let filled = lines[6..]
        .iter()
        .flat_map(|l| l.split_whitespace())
        .filter(|v| *v != "-9999")
        .count();
    assert_eq!(filled, summary.filled_cells_after);
    // Soundings lie within the grid (x = east, y = north).
    let (x0, y0, cell) = (field(2), field(3), field(4));
    let p = combined_case().after[0];
    assert!(p[1] > x0 && p[1] < x0 + ncols as f64 * cell);
    assert!(p[0] > y0 && p[0] < y0 + nrows as f64 * cell);
}

/// A survey with a geodetic anchor: the grids in the anchor's UTM zone
/// (54.18° N 7.89° E: EPSG:32632), their GeoKeys saying so, the soundings
/// where the projection puts them; the page names the CRS.
#[test]
fn anchored_grids_are_in_utm() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut input = combined_case().clone();
    input.origin_deg = Some([54.18, 7.89]);
    let summary = write_report(dir.path(), &input, &ReportOptions::default()).expect("writes");
    assert_eq!(summary.grid_epsg, Some(32632));
    assert!(summary.grid_crs.contains("UTM zone 32N"), "{}", summary.grid_crs);
    let html = std::fs::read_to_string(dir.path().join("report.html")).expect("html");
    assert!(html.contains("EPSG:32632 (WGS 84 / UTM zone 32N)"));
    let (tags, values) = read_geotiff(&dir.path().join("grid_after.tif"));
    assert_eq!(tags.epsg, Some(32632));
    let cell = tags.scale[0];
    assert!(cell > 0.0 && tags.scale[1] == cell);
    // Each sounding's projected position falls in a filled cell.
    let frame = wobble_survey::LocalFrame::new(54.18, 7.89);
    let projector = wobble_survey::Crs::Utm { zone: 32, north: true }
        .projector(&frame)
        .expect("projector");
    for p in input.after.iter().step_by(997) {
        let (n, e) = projector.project(p[0], p[1]).expect("projects");
        let i = ((e - tags.tie[3]) / cell).floor();
        let j = ((tags.tie[4] - n) / cell).floor();
        assert!(
            i >= 0.0 && j >= 0.0 && i < tags.width as f64 && j < tags.height as f64,
            "{n} {e}"
        );
        let v = values[j as usize * tags.width as usize + i as usize];
        assert!(
            v != wobble_report::GEOTIFF_NODATA && (f64::from(v) - p[2]).abs() < 1.0,
            "{v} vs {}",
            p[2]
        );
    }
    let mut bad = input.clone();
    bad.origin_deg = Some([f64::NAN, 7.0]);
    assert!(matches!(
        build_report(&bad, &ReportOptions::default()),
        Err(ReportError::Input(_))
    ));
}

#[test]
fn rewriting_keeps_foreign_files_and_replaces_ours() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut input = combined_case().clone();
    write_report(dir.path(), &input, &ReportOptions::default()).expect("first");
    std::fs::write(dir.path().join("notes.txt"), "mine").expect("foreign");
    std::fs::write(dir.path().join("relief_before.png.bak"), "mine too").expect("foreign");
    let old_html = std::fs::read_to_string(dir.path().join("report.html")).expect("html");
    input.title = "second run".into();
    let summary = write_report(
        dir.path(),
        &input,
        &ReportOptions {
            write_xyz: false,
            ..ReportOptions::default()
        },
    )
    .expect("second");
    let new_html = std::fs::read_to_string(dir.path().join("report.html")).expect("html");
    assert_ne!(old_html, new_html);
    assert!(new_html.contains("second run"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("notes.txt")).expect("kept"),
        "mine"
    );
    assert!(dir.path().join("relief_before.png.bak").is_file());
    // Our own stale file from the first run is gone, as it is not part of
    // this report.
    assert!(!summary.files.contains(&"soundings_after.xyz".to_string()));
    assert!(!dir.path().join("soundings_after.xyz").exists());
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn a_failed_write_leaves_the_old_report_intact() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut input = combined_case().clone();
    let first = write_report(dir.path(), &input, &ReportOptions::default()).expect("first");
    // Something that cannot be replaced by a file: a directory where a
    // chart must be renamed to.
    std::fs::remove_file(dir.path().join("cell_std.svg")).expect("remove");
    std::fs::create_dir(dir.path().join("cell_std.svg")).expect("obstacle");
    std::fs::write(dir.path().join("cell_std.svg").join("inside"), "x").expect("inside");
    let old: Vec<(String, Vec<u8>)> = first
        .files
        .iter()
        .filter(|n| *n != "cell_std.svg")
        .map(|n| (n.clone(), std::fs::read(dir.path().join(n)).expect("old")))
        .collect();
    input.title = "must not appear".into();
    let err = write_report(dir.path(), &input, &ReportOptions::default()).expect_err("fails");
    assert!(matches!(err, ReportError::Io { .. }), "{err}");
    assert!(err.to_string().contains("cell_std.svg"), "{err}");
    for (name, bytes) in &old {
        assert_eq!(
            &std::fs::read(dir.path().join(name)).expect("still there"),
            bytes,
            "{name} changed"
        );
    }
    assert!(dir.path().join("cell_std.svg").join("inside").is_file());
    assert!(temporaries(dir.path()).is_empty(), "{:?}", temporaries(dir.path()));
}

#[test]
fn xyz_and_esri_writers_write_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let pts = [[10.0, 20.0, 30.5], [11.0, 21.0, f64::NAN], [12.0, 22.0, 31.0]];
    let path = dir.path().join("points.xyz");
    wobble_report::write_xyz(&path, &pts).expect("xyz");
    assert_eq!(
        std::fs::read_to_string(&path).expect("read"),
        "20.000 10.000 30.500\n22.000 12.000 31.000\n"
    );
    let grid = wobble_report::Grid::covering(&pts, wobble_report::GridFrame::EastNorth, 1.0);
    let asc = dir.path().join("g.asc");
    grid.write_esri_ascii(&asc).expect("asc");
    let text = std::fs::read_to_string(&asc).expect("read");
    assert!(text.starts_with("ncols ") && text.contains("NODATA_value -9999"));
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn inconsistent_input_is_refused() {
    let mut input = ReportInput {
        before: vec![[0.0, 0.0, 20.0]; 20],
        after: vec![[0.0, 0.0, 20.0]; 19],
        beam_angle_deg: vec![0.0; 20],
        roll_rate_deg_s: vec![0.0; 20],
        ..ReportInput::default()
    };
    assert!(matches!(
        build_report(&input, &ReportOptions::default()),
        Err(ReportError::Input(_))
    ));
    input.after.push([0.0, 0.0, 20.0]);
    input.truth_depth_m = Some(vec![20.0; 3]);
    assert!(build_report(&input, &ReportOptions::default()).is_err());
    input.truth_depth_m = None;
    let bad_resolution = ReportOptions {
        resolution_m: Some(-1.0),
        ..ReportOptions::default()
    };
    assert!(build_report(&input, &bad_resolution).is_err());
}
