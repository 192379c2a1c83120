//! The report of a calibration site: several lines over one seabed,
//! calibrated with one shared seabed surface (`wobble calibrate L1 L2
//! --joint`). The surface is rebuilt from the lines with the cell size and
//! smoothing length recorded in `calibration.json` (`seabed_surface`), once
//! at the calibrated parameters ("after") and once refitted at no
//! correction ("before"); the report shows the surface as a shaded relief,
//! the residuals about it before and after as maps of the RMS residual per
//! cell (one colour scale) and as a histogram, the RMS of each line, the
//! parameter table, and each line's own shaded relief before and after.
//!
//! Here the report's files, its input and summary and the two entry points;
//! in submodules the settings read from `calibration.json` (`settings`),
//! the surface refitted to the lines (`fit`), the grids drawn from it
//! (`grids`) and each line's soundings (`lines`).

mod fit;
mod grids;
mod lines;
mod page;
mod settings;

pub use settings::{RecordedSettings, SiteSurfaceSettings};

use crate::ReportError;
use crate::diagnostics::{quantile, shared_edges};
use crate::grid::{GridFrame, GridGeometry};
use crate::grid_files::{grid_crs, resampled_in};
use crate::html::{Figure, Picture};
use crate::input::{ReportInput, ReportOptions, change_percent};
use crate::maps::render_value_maps_png;
use crate::relief::render_relief_png;
use crate::report::{REPORT_FILES, histogram_svg, relief_maps, relief_style};
use crate::write::{ReportFile, commit_files};
use crate::{line_heading_rad, render_relief_compare_png};
use fit::{fit, rms_of};
use glam::DVec3;
use grids::{map_summary, rms_grid, surface_grid};
use lines::{line_soundings, prepare};
use serde::{Deserialize, Serialize};
use std::path::Path;
use wobble_fitness::{FitnessEvaluator, SurfaceKind, fit_surface};
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, Survey};

/// The files of a site report with fixed names (each line adds
/// [`site_line_relief_file`]; the surface grid is written in one of its two
/// formats); a site report replaces or removes only these, the line files
/// and the single-line report's [`REPORT_FILES`].
pub const SITE_REPORT_FILES: [&str; 7] = [
    "report.html",
    "site_surface.png",
    "site_surface.tif",
    "site_surface.asc",
    "site_residual_maps.png",
    "site_residuals.svg",
    "site_summary.json",
];

/// The file of line `index` (0-based)'s shaded relief before and after:
/// `line1_relief_compare.png` for the first.
pub fn site_line_relief_file(index: usize) -> String {
    format!("line{}_relief_compare.png", index + 1)
}

/// Whether `name` is a line relief file of a site report.
fn is_line_relief_file(name: &str) -> bool {
    name.strip_prefix("line")
        .and_then(|rest| rest.strip_suffix("_relief_compare.png"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// One line of a site.
#[derive(Debug, Clone, Copy)]
pub struct SiteLine<'a> {
    /// Name shown (e.g. the input path).
    pub name: &'a str,
    /// The line's survey, uncorrected.
    pub survey: &'a Survey,
}

/// Everything a site report is made from.
#[derive(Debug, Clone)]
pub struct SiteReportInput<'a> {
    /// Title of the page (e.g. the lines' names).
    pub title: String,
    /// The lines, in the order of the calibration.
    pub lines: Vec<SiteLine<'a>>,
    /// The site's `calibration.json`: its parameters are applied; its
    /// `seabed_surface` says how to rebuild the surface (see
    /// [`SiteSurfaceSettings::from_calibration`]).
    pub calibration: CalibrationDocument,
    /// The command line that made the report.
    pub command_line: String,
}

/// How a site report is made. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiteReportOptions {
    /// Options of each line's shaded relief (resolution, sun, exaggeration;
    /// the sun and exaggeration options also apply to the surface's relief).
    pub line: ReportOptions,
    /// Cell of the residual maps, m (`None`: the smallest quarter metre,
    /// and at least the surface's cell, that holds about 50 soundings at the
    /// site's density).
    pub residual_cell_m: Option<f64>,
    /// Fewest soundings for a cell of the residual maps to be drawn
    /// (default 5).
    pub min_cell_soundings: usize,
}

impl Default for SiteReportOptions {
    fn default() -> Self {
        Self {
            line: ReportOptions::default(),
            residual_cell_m: None,
            min_cell_soundings: 5,
        }
    }
}

/// One line's numbers in a site report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiteLineSummary {
    /// Name of the line.
    pub name: String,
    /// Soundings of the line on the surface.
    pub soundings: usize,
    /// RMS residual about the surface refitted at no correction, m.
    pub rms_before_m: f64,
    /// RMS residual about the surface at the calibrated parameters, m.
    pub rms_after_m: f64,
    /// Change of the RMS, % (negative: a reduction).
    pub rms_change_percent: f64,
    /// Fraction of the line's area (4 m cells) another line also covers.
    pub overlap: f64,
    /// The line's vertical offset against the first line, m (after).
    pub offset_m: f64,
    /// Line direction, degrees from north.
    pub heading_deg: f64,
    /// Cell of the line's shaded relief, m.
    pub relief_resolution_m: f64,
}

/// The cells of a residual map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ResidualMapSummary {
    /// Cells drawn (with at least the options' fewest soundings).
    pub cells: usize,
    /// Median of the cells' RMS residual, m.
    pub median_m: f64,
    /// 95th percentile of the cells' RMS residual, m.
    pub p95_m: f64,
}

/// The numbers of a site report (also written as `site_summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiteReportSummary {
    /// Each line's numbers, in input order.
    pub lines: Vec<SiteLineSummary>,
    /// Soundings over all lines.
    pub soundings: usize,
    /// RMS residual of all soundings about the surface refitted at no
    /// correction, m.
    pub rms_before_m: f64,
    /// RMS residual about the surface at the calibrated parameters, m.
    pub rms_after_m: f64,
    /// Change of the RMS, %.
    pub rms_change_percent: f64,
    /// Whether the cell size and smoothing length are the calibration's
    /// (`seabed_surface`) rather than chosen here.
    pub surface_from_calibration: bool,
    /// Cell of the surface, m.
    pub cell_m: f64,
    /// Smoothing length of the surface, m.
    pub smoothing_m: f64,
    /// Nodes of the surface (after).
    pub nodes: usize,
    /// RMS of the surface's nodes about their own plane, m: the relief.
    pub relief_m: f64,
    /// Soundings per m² over the area covered.
    pub density_per_m2: f64,
    /// Cell of the residual maps, m.
    pub residual_cell_m: f64,
    /// The residual map before correction.
    pub residual_map_before: ResidualMapSummary,
    /// The residual map after correction.
    pub residual_map_after: ResidualMapSummary,
    /// The CRS of the surface's grid file, as
    /// [`wobble_survey::Crs::describe`] says it.
    pub surface_grid_crs: String,
    /// Its EPSG code, if it has one.
    pub surface_grid_epsg: Option<u32>,
    /// Files written, by name.
    pub files: Vec<String>,
}

/// Builds every file of the site report in memory, with its numbers.
pub fn build_site_report(
    input: &SiteReportInput<'_>,
    options: &SiteReportOptions,
) -> Result<(SiteReportSummary, Vec<ReportFile>), ReportError> {
    if input.lines.is_empty() {
        return Err(ReportError::Input("a site report needs at least one line".into()));
    }
    if let Some(c) = options.residual_cell_m {
        if !(c.is_finite() && c > 0.0) {
            return Err(ReportError::Input(format!(
                "residual map cell {c} m is not a positive size"
            )));
        }
    }
    let doc = &input.calibration;
    let params = ErrorParameters::from(doc.parameters);
    if !params.to_array().iter().all(|v| v.is_finite()) {
        return Err(ReportError::Input(
            "the calibration's parameters are not all finite numbers".into(),
        ));
    }
    let settings = SiteSurfaceSettings::from_calibration(doc)?;
    let evaluators: Vec<FitnessEvaluator> = input
        .lines
        .iter()
        .enumerate()
        .map(|(k, line)| prepare(line, k, &params, &settings.recorded))
        .collect::<Result<_, _>>()?;
    let refs: Vec<&FitnessEvaluator> = evaluators.iter().collect();

    // The surface at the calibrated parameters, laid out as the
    // calibration laid it out; then refitted at no correction, on the same
    // cells and with the same smoothing length.
    let mut layouts: Vec<ErrorParameters> = settings.layout_parameters.into_iter().collect();
    layouts.push(params);
    let after = fit(
        &refs,
        &layouts,
        &params,
        settings.cell_m,
        settings.smoothing_m,
        &settings.recorded,
        "at the calibrated parameters",
    )?;
    layouts.push(ErrorParameters::NONE);
    let before = fit(
        &refs,
        &layouts,
        &ErrorParameters::NONE,
        Some(after.cell_m),
        Some(after.smoothing_m),
        &settings.recorded,
        "at no correction",
    )?;

    // Residual maps on one geometry and one colour scale.
    let residual_cell = options.residual_cell_m.unwrap_or_else(|| {
        let side = (50.0 / after.density_per_m2.max(1e-9)).sqrt();
        ((side * 4.0).ceil() / 4.0).max(after.cell_m).max(0.25)
    });
    let all_before: Vec<[f64; 3]> = before.residuals.iter().flatten().copied().collect();
    let all_after: Vec<[f64; 3]> = after.residuals.iter().flatten().copied().collect();
    let geometry = GridGeometry::covering(&[&all_before, &all_after], GridFrame::EastNorth, residual_cell);
    let map_before = rms_grid(&all_before, geometry, options.min_cell_soundings);
    let map_after = rms_grid(&all_after, geometry, options.min_cell_soundings);
    let cell_values: Vec<f64> = map_before
        .values
        .iter()
        .chain(&map_after.values)
        .copied()
        .filter(|v| v.is_finite())
        .collect();
    let top = quantile(&cell_values, 0.99);
    let range = (0.0, if top > 0.0 { top } else { 1e-3 });
    let maps_png = render_value_maps_png(
        &[(&map_before, "BEFORE CORRECTION"), (&map_after, "AFTER CORRECTION")],
        range,
        "RMS (m)",
    )?;

    // Histogram of the residuals, all lines.
    let r_before: Vec<f64> = all_before.iter().map(|p| p[2]).collect();
    let r_after: Vec<f64> = all_after.iter().map(|p| p[2]).collect();
    let (rms_before, rms_after) = (rms_of(&all_before), rms_of(&all_after));
    let edges = shared_edges(&[&r_before, &r_after], options.line.histogram_bins, true);
    let histogram = histogram_svg(
        "Residual about the shared seabed surface, all lines",
        "Residual (m)",
        "Soundings per bin",
        edges,
        &r_before,
        &r_after,
        vec![
            format!("RMS before {} m", crate::report::fmt_m(rms_before)),
            format!("RMS after {} m", crate::report::fmt_m(rms_after)),
        ],
    );

    // The surface itself.
    let first_heading = line_heading_rad(input.lines[0].survey);
    let surface = surface_grid(&after, &after.residuals)?;
    let surface_style = relief_style(&[&surface], first_heading, &options.line);
    let surface_png = render_relief_png(&surface, &surface_style, "SHARED SEABED SURFACE")?;
    // The surface grid file in the UTM zone of the first line's anchor when
    // it has one, as the single-line report's grids.
    let origin = input.lines[0].survey.origin();
    let surface_crs = grid_crs(origin)?;
    let surface_file = options.line.grid_format.file_name("site_surface");
    let surface_bytes = options
        .line
        .grid_format
        .encode(&resampled_in(&surface, origin, surface_crs)?, surface_crs)?;
    let node_points: Vec<DVec3> = after.nodes.iter().map(|p| DVec3::from_array(*p)).collect();
    let relief_m = fit_surface(&node_points, SurfaceKind::Plane).rms_m;

    // Each line: its RMS about the surface and its own relief.
    let mut lines = Vec::with_capacity(input.lines.len());
    let mut line_images: Vec<(String, Vec<u8>, String)> = Vec::with_capacity(input.lines.len());
    for (k, (line, evaluator)) in input.lines.iter().zip(&evaluators).enumerate() {
        let (b, a, ping) = line_soundings(line, evaluator, &params);
        if b.len() < crate::MIN_SOUNDINGS {
            return Err(ReportError::Input(format!(
                "line {} ({}): {} soundings could be corrected; at least {} are needed",
                k + 1,
                line.name,
                b.len(),
                crate::MIN_SOUNDINGS
            )));
        }
        let heading = line_heading_rad(line.survey);
        let maps = relief_maps(&b, &a, &ping, heading, &options.line)?;
        let (title_b, title_a) = (
            format!("LINE {} BEFORE CORRECTION", k + 1),
            format!("LINE {} AFTER CORRECTION", k + 1),
        );
        let png = render_relief_compare_png(
            &[(&maps.before, title_b.as_str()), (&maps.after, title_a.as_str())],
            &maps.style,
        )?;
        let (lb, la) = (rms_of(&before.residuals[k]), rms_of(&after.residuals[k]));
        lines.push(SiteLineSummary {
            name: line.name.to_string(),
            soundings: after.residuals[k].len(),
            rms_before_m: lb,
            rms_after_m: la,
            rms_change_percent: change_percent(lb, la),
            overlap: after.overlap.get(k).copied().unwrap_or(f64::NAN),
            offset_m: after.offsets_m.get(k).copied().unwrap_or(0.0),
            heading_deg: heading.to_degrees().rem_euclid(360.0),
            relief_resolution_m: maps.geometry.cell_m,
        });
        line_images.push((
            site_line_relief_file(k),
            png,
            format!(
                "Line {} ({}): its own shaded relief before and after correction, one colour ramp and one sun for both (sun from {:.0}°, vertical exaggeration {}×, cells of {} m), as the single-line report draws it.",
                k + 1,
                line.name,
                maps.style.sun_azimuth_deg,
                crate::relief::format_exaggeration(maps.style.vertical_exaggeration),
                maps.geometry.cell_m
            ),
        ));
    }

    let mut names: Vec<String> = [
        "report.html",
        "site_surface.png",
        surface_file.as_str(),
        "site_residual_maps.png",
        "site_residuals.svg",
        "site_summary.json",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    names.extend((0..input.lines.len()).map(site_line_relief_file));
    let summary = SiteReportSummary {
        soundings: all_after.len(),
        rms_before_m: rms_before,
        rms_after_m: rms_after,
        rms_change_percent: change_percent(rms_before, rms_after),
        surface_from_calibration: settings.from_calibration,
        cell_m: after.cell_m,
        smoothing_m: after.smoothing_m,
        nodes: after.nodes.len(),
        relief_m,
        density_per_m2: after.density_per_m2,
        residual_cell_m: geometry.cell_m,
        residual_map_before: map_summary(&map_before),
        residual_map_after: map_summary(&map_after),
        surface_grid_crs: surface_crs.describe(),
        surface_grid_epsg: surface_crs.epsg(),
        lines,
        files: names,
    };

    let source = if settings.from_calibration {
        "the cell size and smoothing length recorded in calibration.json"
    } else {
        "calibration.json records no seabed surface, so the cell size is chosen from the sounding density and the smoothing length is four cells"
    };
    let mut images: Vec<(&str, Picture<'_>, String)> = vec![
        (
            "site_surface.png",
            Picture::Png(&surface_png),
            format!(
                "The shared seabed surface at the calibrated parameters ({} nodes of {} m, smoothing length {} m: {source}), shown where there are soundings; sun from {:.0}° at {:.0}°, vertical exaggeration {}×, colour limits {:.2}–{:.2} m. Its depths are the first line's (each other line carries its own vertical offset). Also written as the grid {} in {}.",
                summary.nodes,
                summary.cell_m,
                summary.smoothing_m,
                surface_style.sun_azimuth_deg,
                surface_style.sun_elevation_deg,
                crate::relief::format_exaggeration(surface_style.vertical_exaggeration),
                surface_style.depth_range_m.0,
                surface_style.depth_range_m.1,
                surface_file,
                summary.surface_grid_crs
            ),
        ),
        (
            "site_residual_maps.png",
            Picture::Png(&maps_png),
            format!(
                "RMS residual about the shared surface per {} m cell (cells with at least {} soundings), all lines together: before, about the surface refitted to the uncorrected soundings; after, about the surface at the calibrated parameters. One colour scale for both, 0 to {} m (99th percentile of both maps' cells). Motion-sensor errors show as bands where the lines disagree with the surface.",
                summary.residual_cell_m,
                options.min_cell_soundings,
                crate::report::fmt_m(range.1)
            ),
        ),
        (
            "site_residuals.svg",
            Picture::Svg(&histogram),
            "Histograms of every sounding's residual about the shared surface, before and after, on the same bins."
                .to_string(),
        ),
    ];
    for (name, bytes, caption) in &line_images {
        images.push((name.as_str(), Picture::Png(bytes), caption.clone()));
    }
    let figure_list: Vec<Figure<'_>> = images
        .iter()
        .map(|(name, picture, caption)| Figure {
            name,
            picture: *picture,
            caption,
        })
        .collect();
    let mut table = ReportInput::default();
    table.set_calibration(doc);
    let html = page::html(
        input,
        &settings,
        &summary,
        &table,
        &figure_list,
        options.line.grid_format,
    );
    let summary_json =
        serde_json::to_vec_pretty(&summary).map_err(|e| ReportError::Input(format!("site summary: {e}")))?;
    let file = |name: &str, bytes: Vec<u8>| ReportFile {
        name: name.into(),
        bytes,
    };
    let mut files = vec![
        file("report.html", html.into_bytes()),
        file("site_surface.png", surface_png),
        file(&surface_file, surface_bytes),
        file("site_residual_maps.png", maps_png),
        file("site_residuals.svg", histogram.into_bytes()),
        file("site_summary.json", summary_json),
    ];
    for (name, bytes, _) in line_images {
        files.push(file(&name, bytes));
    }
    Ok((summary, files))
}

/// Writes the site report into `dir` (created if missing): `report.html`
/// (every image embedded), the images and grid of [`SITE_REPORT_FILES`],
/// `site_summary.json` and one [`site_line_relief_file`] per line. Only
/// these names, other lines' relief files of an earlier site report and
/// the single-line report's [`REPORT_FILES`] are replaced or removed;
/// other files in `dir` are left alone. All or nothing, as
/// [`crate::write_report`].
pub fn write_site_report(
    dir: &Path,
    input: &SiteReportInput<'_>,
    options: &SiteReportOptions,
) -> Result<SiteReportSummary, ReportError> {
    let (summary, files) = build_site_report(input, options)?;
    let mut stale: Vec<String> = REPORT_FILES
        .iter()
        .chain(SITE_REPORT_FILES.iter())
        .map(|s| s.to_string())
        .collect();
    if let Ok(entries) = std::fs::read_dir(dir) {
        let mut old: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| is_line_relief_file(n))
            .collect();
        old.sort();
        stale.extend(old);
    }
    let stale: Vec<&str> = stale.iter().map(String::as_str).collect();
    commit_files(dir, &files, &stale)?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_relief_names() {
        assert_eq!(site_line_relief_file(0), "line1_relief_compare.png");
        assert!(is_line_relief_file("line12_relief_compare.png"));
        assert!(!is_line_relief_file("line_relief_compare.png"));
        assert!(!is_line_relief_file("linex_relief_compare.png"));
        assert!(!is_line_relief_file("relief_compare.png"));
    }
}
