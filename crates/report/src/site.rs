//! The report of a calibration site: several lines over one seabed,
//! calibrated with one shared seabed surface (`wobble calibrate L1 L2
//! --joint`). The surface is rebuilt from the lines with the cell size and
//! smoothing length recorded in `calibration.json` (`seabed_surface`), once
//! at the calibrated parameters ("after") and once refitted at no
//! correction ("before"); the report shows the surface as a shaded relief,
//! the residuals about it before and after as maps of the RMS residual per
//! cell (one colour scale) and as a histogram, the RMS of each line, the
//! parameter table, and each line's own shaded relief before and after.

use crate::diagnostics::{quantile, shared_edges};
use crate::grid::{Grid, GridFrame, GridGeometry, MAX_GRID_SIDE};
use crate::grid_files::{grid_crs, resampled_in};
use crate::html::{Figure, Picture};
use crate::input::{ReportError, ReportInput, ReportOptions, change_percent};
use crate::maps::render_value_maps_png;
use crate::relief::render_relief_png;
use crate::report::{REPORT_FILES, histogram_svg, relief_maps, relief_style};
use crate::write::{ReportFile, commit_files};
use crate::{line_heading_rad, render_relief_compare_png};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::path::Path;
use wobble_fitness::seabed::{SeabedSurfaceConfig, SiteError, SiteSurface};
use wobble_fitness::{FitnessEvaluator, SelectionConfig, SurfaceKind, fit_surface, select_soundings};
use wobble_motion::ErrorParameters;
use wobble_survey::{CalibrationDocument, ParameterValues, Survey};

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

/// How the shared seabed surface is rebuilt.
#[derive(Debug, Clone, PartialEq)]
pub struct SiteSurfaceSettings {
    /// Cell size, m (`None`: chosen from the sounding density, as
    /// `wobble calibrate` does).
    pub cell_m: Option<f64>,
    /// Smoothing length, m (`None`: four cells).
    pub smoothing_m: Option<f64>,
    /// The parameters the grid's extent is laid out at first: the
    /// calibration lays it out at a plane per line's estimate
    /// (`planes_estimate`); `None`: at the parameters being fitted.
    pub layout_parameters: Option<ErrorParameters>,
    /// Whether the cell size and smoothing length come from the
    /// calibration's `seabed_surface`.
    pub from_calibration: bool,
    /// The grid's pad, the line offsets, the latency margin and the
    /// sounding selection the calibration used (`seabed_surface.pad_m`,
    /// `line_offsets`, `latency_margin_s`, `selection`), where it records
    /// them (`None`: `wobble calibrate`'s defaults).
    pub recorded: RecordedSettings,
}

/// What a site calibration records of how its surface was set up, beyond
/// the cell size and smoothing length (each `None` where not recorded).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordedSettings {
    /// Pad around the data, m.
    pub pad_m: Option<f64>,
    /// Whether line offsets were fitted.
    pub line_offsets: Option<bool>,
    /// Latency margin of the prepared soundings, s.
    pub latency_margin_s: Option<f64>,
    /// The sounding selection.
    pub selection: Option<SelectionConfig>,
}

impl SiteSurfaceSettings {
    /// The settings a `calibration.json` records: `seabed_surface.cell_m`
    /// and `smoothing_m` (which must be positive numbers when the section
    /// is there; its `kind`, when given, must be `shared_grid`) and
    /// `planes_estimate.parameters`. A document without `seabed_surface`
    /// (a joint calibration with a plane per line) gives the defaults.
    pub fn from_calibration(doc: &CalibrationDocument) -> Result<Self, ReportError> {
        let layout_parameters = doc
            .extra
            .get("planes_estimate")
            .and_then(|p| p.get("parameters"))
            .and_then(|v| serde_json::from_value::<ParameterValues>(v.clone()).ok())
            .map(ErrorParameters::from)
            .filter(|p| p.to_array().iter().all(|v| v.is_finite()));
        let Some(surface) = doc.extra.get("seabed_surface") else {
            return Ok(Self {
                cell_m: None,
                smoothing_m: None,
                layout_parameters,
                from_calibration: false,
                recorded: RecordedSettings::default(),
            });
        };
        let bad = |m: String| ReportError::Input(format!("calibration seabed_surface: {m}"));
        let fields = surface.as_object().ok_or_else(|| bad("is not an object".into()))?;
        if let Some(kind) = fields.get("kind") {
            if kind.as_str() != Some("shared_grid") {
                return Err(bad(format!("kind {kind} is not \"shared_grid\", the only one known")));
            }
        }
        let positive = |key: &str| -> Result<f64, ReportError> {
            match fields.get(key) {
                None => Err(bad(format!("{key} is missing"))),
                Some(v) => match v.as_f64() {
                    Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                    _ => Err(bad(format!("{key} = {v} is not a positive number of metres"))),
                },
            }
        };
        let optional_positive = |key: &str| -> Result<Option<f64>, ReportError> {
            if fields.get(key).is_none() {
                return Ok(None);
            }
            positive(key).map(Some)
        };
        let line_offsets = match fields.get("line_offsets") {
            None => None,
            Some(v) => Some(
                v.as_bool()
                    .ok_or_else(|| bad(format!("line_offsets = {v} is not true or false")))?,
            ),
        };
        let selection = match fields.get("selection") {
            None => None,
            Some(v) => {
                Some(serde_json::from_value::<SelectionConfig>(v.clone()).map_err(|e| bad(format!("selection: {e}")))?)
            }
        };
        Ok(Self {
            cell_m: Some(positive("cell_m")?),
            smoothing_m: Some(positive("smoothing_m")?),
            layout_parameters,
            from_calibration: true,
            recorded: RecordedSettings {
                pad_m: optional_positive("pad_m")?,
                line_offsets,
                latency_margin_s: optional_positive("latency_margin_s")?,
                selection,
            },
        })
    }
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

/// A surface fitted to the lines at one set of parameters, with what the
/// report needs of it (the site surface itself borrows the evaluators).
struct Fit {
    cell_m: f64,
    smoothing_m: f64,
    density_per_m2: f64,
    /// (north, east, depth) of every node, m.
    nodes: Vec<[f64; 3]>,
    offsets_m: Vec<f64>,
    overlap: Vec<f64>,
    /// Per line: (north, east, residual) of each sounding, m.
    residuals: Vec<Vec<[f64; 3]>>,
}

fn site_error(what: &str, e: &SiteError) -> ReportError {
    ReportError::Input(format!("the seabed surface cannot be fitted {what}: {e}"))
}

/// The surface fitted at `params`, its grid laid out at the first of
/// `layouts` under which every sounding stays on the grid.
fn fit(
    evaluators: &[&FitnessEvaluator],
    layouts: &[ErrorParameters],
    params: &ErrorParameters,
    cell_m: Option<f64>,
    smoothing_m: Option<f64>,
    recorded: &RecordedSettings,
    what: &str,
) -> Result<Fit, ReportError> {
    let mut last = SiteError::NoSoundings;
    for layout in layouts {
        let defaults = SeabedSurfaceConfig::default();
        let config = SeabedSurfaceConfig {
            cell_m,
            pad_m: recorded.pad_m.unwrap_or(defaults.pad_m),
            line_offsets: recorded.line_offsets.unwrap_or(defaults.line_offsets),
            ..defaults
        };
        let surface = match SiteSurface::new(evaluators.to_vec(), layout, &config) {
            Ok(s) => s,
            Err(e @ (SiteError::OffGrid | SiteError::Unsolvable)) => {
                last = e;
                continue;
            }
            Err(e) => return Err(site_error(what, &e)),
        };
        let smoothing = smoothing_m.unwrap_or(4.0 * surface.grid().cell_m());
        let attempt = surface.fit_surfaces(params, &[smoothing]).and_then(|estimates| {
            let estimate = estimates.into_iter().next().ok_or(SiteError::NoSoundings)?;
            let residuals = surface.residuals(params, &estimate)?;
            Ok((estimate, residuals))
        });
        let (estimate, residuals) = match attempt {
            Ok(r) => r,
            Err(e @ (SiteError::OffGrid | SiteError::Unsolvable)) => {
                last = e;
                continue;
            }
            Err(e) => return Err(site_error(what, &e)),
        };
        let grid = surface.grid();
        let nodes = (0..grid.nodes())
            .map(|i| {
                let (n, e) = grid.node_location(i);
                [n, e, estimate.surface[i]]
            })
            .collect();
        return Ok(Fit {
            cell_m: grid.cell_m(),
            smoothing_m: smoothing,
            density_per_m2: surface.density_per_m2(),
            nodes,
            offsets_m: estimate.offsets_m.clone(),
            overlap: surface.line_overlap().to_vec(),
            residuals,
        });
    }
    Err(site_error(what, &last))
}

fn rms_of(points: &[[f64; 3]]) -> f64 {
    let (sum, n) = points
        .iter()
        .filter(|p| p[2].is_finite())
        .fold((0.0, 0usize), |(s, n), p| (s + p[2] * p[2], n + 1));
    if n == 0 { f64::NAN } else { (sum / n as f64).sqrt() }
}

/// The surface's nodes next to a cell holding a sounding of `data`, as a
/// grid with one cell per node (coarsened by whole blocks of nodes if a
/// side would exceed [`MAX_GRID_SIDE`]); the pad nodes around the data,
/// which only the penalty sets, are left out.
fn surface_grid(fit: &Fit, data: &[Vec<[f64; 3]>]) -> Result<Grid, ReportError> {
    let cell = fit.cell_m;
    let key = |v: f64| (v / cell).floor() as i64;
    let occupied: HashSet<(i64, i64)> = data
        .iter()
        .flatten()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .map(|p| (key(p[0]), key(p[1])))
        .collect();
    // Node lattice indices (row along north, column along east): the
    // grid's origin is a multiple of the cell size.
    let shown: Vec<(i64, i64, f64)> = fit
        .nodes
        .iter()
        .filter(|p| p[2].is_finite())
        .map(|p| ((p[0] / cell).round() as i64, (p[1] / cell).round() as i64, p[2]))
        .filter(|&(r, c, _)| {
            [(r - 1, c - 1), (r - 1, c), (r, c - 1), (r, c)]
                .iter()
                .any(|k| occupied.contains(k))
        })
        .collect();
    let (Some(r0), Some(r1), Some(c0), Some(c1)) = (
        shown.iter().map(|s| s.0).min(),
        shown.iter().map(|s| s.0).max(),
        shown.iter().map(|s| s.1).min(),
        shown.iter().map(|s| s.1).max(),
    ) else {
        return Err(ReportError::Input(
            "the seabed surface has no node near a sounding".into(),
        ));
    };
    let side = ((r1 - r0).max(c1 - c0) + 1) as usize;
    let block = side.div_ceil(MAX_GRID_SIDE).max(1);
    let nx = (c1 - c0) as usize / block + 1;
    let ny = (r1 - r0) as usize / block + 1;
    let geometry = GridGeometry {
        frame: GridFrame::EastNorth,
        x0_m: (c0 as f64 - 0.5) * cell,
        y0_m: (r0 as f64 - 0.5) * cell,
        cell_m: cell * block as f64,
        nx,
        ny,
    };
    let mut sum = vec![0.0; nx * ny];
    let mut counts = vec![0u32; nx * ny];
    for (r, c, v) in shown {
        let k = ((r - r0) as usize / block) * nx + (c - c0) as usize / block;
        sum[k] += v;
        counts[k] += 1;
    }
    let values = sum
        .iter()
        .zip(&counts)
        .map(|(s, &n)| if n > 0 { s / f64::from(n) } else { f64::NAN })
        .collect();
    Ok(Grid {
        geometry,
        values,
        counts,
    })
}

/// The RMS residual per cell of `geometry` (cells with fewer than `min`
/// soundings empty).
fn rms_grid(points: &[[f64; 3]], geometry: GridGeometry, min: usize) -> Grid {
    let squared: Vec<[f64; 3]> = points.iter().map(|p| [p[0], p[1], p[2] * p[2]]).collect();
    let mut grid = Grid::from_points(&squared, geometry);
    for (v, &n) in grid.values.iter_mut().zip(&grid.counts) {
        *v = if (n as usize) >= min.max(1) { v.sqrt() } else { f64::NAN };
    }
    grid
}

fn map_summary(grid: &Grid) -> ResidualMapSummary {
    let values: Vec<f64> = grid.values.iter().copied().filter(|v| v.is_finite()).collect();
    ResidualMapSummary {
        cells: values.len(),
        median_m: quantile(&values, 0.5),
        p95_m: quantile(&values, 0.95),
    }
}

/// The latency bound of `wobble calibrate`'s defaults, s.
const CALIBRATE_LATENCY_BOUND_S: f64 = 0.05;

fn prepare(
    line: &SiteLine<'_>,
    index: usize,
    params: &ErrorParameters,
    recorded: &RecordedSettings,
) -> Result<FitnessEvaluator, ReportError> {
    // The soundings the calibration used: its recorded selection and
    // latency margin, or `wobble calibrate`'s defaults (the default
    // selection, less those whose transmit or receive time within the
    // latency bound, ±50 ms or the calibrated latency if larger, plus 1 ms
    // leaves the attitude record); so the surface is the calibration's.
    let margin = recorded
        .latency_margin_s
        .unwrap_or_else(|| params.latency_s.abs().max(CALIBRATE_LATENCY_BOUND_S) + 1e-3);
    let default_selection = SelectionConfig::default();
    let selection = recorded.selection.as_ref().unwrap_or(&default_selection);
    let (soundings, _) = select_soundings(line.survey, selection);
    FitnessEvaluator::from_selection(line.survey, soundings, SurfaceKind::Plane, margin)
        .map_err(|e| ReportError::Input(format!("line {} ({}): {e}", index + 1, line.name)))
}

/// What a line's own shaded relief shows: its soundings before and after
/// correction (those with a solution under both), with their ping numbers.
fn line_soundings(
    line: &SiteLine<'_>,
    evaluator: &FitnessEvaluator,
    params: &ErrorParameters,
) -> (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<u64>) {
    let before = evaluator.positions(&ErrorParameters::NONE);
    let after = evaluator.positions(params);
    let pings = line.survey.pings();
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for ((s, b), a) in evaluator.soundings().iter().zip(before).zip(after) {
        if let (Some(b), Some(a), Some(p)) = (b, a, pings.get(s.ping as usize)) {
            out.0.push(b.to_array());
            out.1.push(a.to_array());
            out.2.push(p.ping);
        }
    }
    out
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
    let html = crate::site_html::page(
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

    fn doc(extra: serde_json::Value) -> CalibrationDocument {
        let mut v = serde_json::json!({
            "format": "wobble-calibration/1",
            "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                           "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0}
        });
        if let (Some(m), Some(e)) = (v.as_object_mut(), extra.as_object()) {
            m.extend(e.clone());
        }
        serde_json::from_value(v).expect("document")
    }

    #[test]
    fn settings_from_the_calibration() {
        let s = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({}))).expect("plain");
        assert!(!s.from_calibration && s.cell_m.is_none() && s.layout_parameters.is_none());
        let s = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({
            "seabed_surface": {"kind": "shared_grid", "cell_m": 0.75, "smoothing_m": 3.0},
            "planes_estimate": {"parameters": {"latency_s": 0.01, "roll_scale": 1.0, "yaw_misalignment_deg": 1.0,
                                "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0}}
        })))
        .expect("site");
        assert_eq!((s.cell_m, s.smoothing_m), (Some(0.75), Some(3.0)));
        assert!(s.from_calibration);
        assert_eq!(s.layout_parameters.map(|p| p.latency_s), Some(0.01));
        for bad in [
            serde_json::json!({"seabed_surface": {"kind": "shared_grid", "cell_m": -1.0, "smoothing_m": 3.0}}),
            serde_json::json!({"seabed_surface": {"kind": "shared_grid", "cell_m": "x", "smoothing_m": 3.0}}),
            serde_json::json!({"seabed_surface": {"kind": "shared_grid", "cell_m": 1.0}}),
            serde_json::json!({"seabed_surface": {"kind": "tin", "cell_m": 1.0, "smoothing_m": 3.0}}),
            serde_json::json!({"seabed_surface": 3}),
        ] {
            let e = SiteSurfaceSettings::from_calibration(&doc(bad.clone())).expect_err("refused");
            assert!(e.to_string().contains("seabed_surface"), "{bad}: {e}");
        }
    }
}

#[cfg(test)]
mod recorded_tests {
    use super::*;

    fn doc(surface: serde_json::Value) -> CalibrationDocument {
        serde_json::from_value(serde_json::json!({
            "format": "wobble-calibration/1",
            "parameters": {"latency_s": 0.0, "roll_scale": 1.0, "yaw_misalignment_deg": 0.0,
                           "lever_arm_error_x_m": 0.0, "lever_arm_error_y_m": 0.0},
            "seabed_surface": surface,
        }))
        .expect("document")
    }

    /// The pad, line offsets, latency margin and selection a calibration
    /// records are read back; absent, they are the defaults; malformed, an
    /// error that names the field.
    #[test]
    fn recorded_settings_are_read_back() {
        let selection = serde_json::to_value(SelectionConfig {
            max_across_track_m: Some(40.0),
            ..SelectionConfig::default()
        })
        .expect("serialises");
        let s = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({
            "kind": "shared_grid", "cell_m": 1.0, "smoothing_m": 2.0, "pad_m": 5.0,
            "line_offsets": false, "latency_margin_s": 0.2, "selection": selection,
        })))
        .expect("settings");
        assert_eq!(s.recorded.pad_m, Some(5.0));
        assert_eq!(s.recorded.line_offsets, Some(false));
        assert_eq!(s.recorded.latency_margin_s, Some(0.2));
        assert_eq!(s.recorded.selection.and_then(|c| c.max_across_track_m), Some(40.0));
        let plain = SiteSurfaceSettings::from_calibration(&doc(serde_json::json!({
            "kind": "shared_grid", "cell_m": 1.0, "smoothing_m": 2.0,
        })))
        .expect("settings");
        assert_eq!(plain.recorded, RecordedSettings::default());
        for (bad, field) in [
            (
                serde_json::json!({"cell_m": 1.0, "smoothing_m": 2.0, "pad_m": -1.0}),
                "pad_m",
            ),
            (
                serde_json::json!({"cell_m": 1.0, "smoothing_m": 2.0, "line_offsets": 3}),
                "line_offsets",
            ),
            (
                serde_json::json!({"cell_m": 1.0, "smoothing_m": 2.0, "selection": 7}),
                "selection",
            ),
        ] {
            let e = SiteSurfaceSettings::from_calibration(&doc(bad)).expect_err("refused");
            assert!(e.to_string().contains(field), "{e}");
        }
    }
}
