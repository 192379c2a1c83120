//! Assembling the report: grids, figures, numbers, HTML; and writing it.

use crate::ReportError;
use crate::canvas::{AFTER, BEFORE};
use crate::diagnostics::{
    BinStat, RollRateDiagnostic, bin_residuals, histogram, plane_residuals, quantile, roll_rate_diagnostic,
    shared_edges,
};
use crate::grid::{Grid, GridFrame, GridGeometry, default_resolution_m, nice_ceil, ripple_energy, xyz_text};
use crate::grid_files::{grid_crs, grids_in};
use crate::html::{Figure, Picture};
use crate::input::{CellStdSummary, ReportInput, ReportOptions, ReportSummary, change_percent};
use crate::plots::{Bars, Chart, Content, Series, charts_svg};
use crate::relief::{ReliefStyle, render_relief_compare_png, render_relief_png};
use crate::write::{ReportFile, commit_files};
use std::path::Path;
use wobble_fitness::quality::{DepthDifferenceStats, depth_difference_stats, gridded_depth_std};
use wobble_survey::LocalFrame;

/// Every file name a report may write (and so may replace or remove):
/// the grids in either format, so that switching formats leaves no stale
/// grid behind.
pub const REPORT_FILES: [&str; 13] = [
    "report.html",
    "relief_before.png",
    "relief_after.png",
    "relief_compare.png",
    "profile_residuals.svg",
    "depth_differences.svg",
    "cell_std.svg",
    "grid_before.tif",
    "grid_after.tif",
    "grid_before.asc",
    "grid_after.asc",
    "soundings_after.xyz",
    "summary.json",
];

fn to_points(bins: &[BinStat], rms: bool) -> Vec<(f64, f64)> {
    // Gaps between non-adjacent bins break the line.
    let mut out = Vec::new();
    for (k, b) in bins.iter().enumerate() {
        if k > 0 {
            let w = (bins[1].centre - bins[0].centre).abs();
            if (b.centre - bins[k - 1].centre) > 1.5 * w {
                out.push((f64::NAN, f64::NAN));
            }
        }
        out.push((b.centre, if rms { b.rms_m } else { b.mean_m }));
    }
    out
}

fn series(label: &str, color: [u8; 3], dashed: bool, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.into(),
        color,
        dashed,
        points,
    }
}

/// The profile diagnostics as one SVG: (a) the residual by beam angle and
/// (b) the outer beams' residual against roll rate, one above the other.
fn profile_svg(
    beam_before: &[BinStat],
    beam_after: &[BinStat],
    roll_before: &RollRateDiagnostic,
    roll_after: &RollRateDiagnostic,
    options: &ReportOptions,
) -> String {
    let left = Chart {
        title: format!(
            "(a) Residual about a plane by beam angle, {}° bins",
            options.beam_bin_deg
        ),
        x_label: "Beam angle (°), port \u{2212} / starboard +".into(),
        y_label: "Residual (m)".into(),
        content: Content::Lines(vec![
            series("Before, mean", BEFORE, false, to_points(beam_before, false)),
            series("After, mean", AFTER, false, to_points(beam_after, false)),
            series("Before, RMS", BEFORE, true, to_points(beam_before, true)),
            series("After, RMS", AFTER, true, to_points(beam_after, true)),
        ]),
        notes: vec![],
    };
    let right = Chart {
        title: format!(
            "(b) Outer beams (|angle| ≥ {}°) against roll rate",
            options.outer_beam_deg
        ),
        x_label: "Roll rate at transmit (°/s)".into(),
        y_label: "Mean residual (m)".into(),
        content: Content::Lines(vec![
            series("Before, port", BEFORE, false, to_points(&roll_before.port, false)),
            series(
                "Before, starboard",
                BEFORE,
                true,
                to_points(&roll_before.starboard, false),
            ),
            series("After, port", AFTER, false, to_points(&roll_after.port, false)),
            series("After, starboard", AFTER, true, to_points(&roll_after.starboard, false)),
        ]),
        notes: vec![],
    };
    charts_svg("Profile diagnostics", &[&left, &right], 1100, 560)
}

/// Histograms of `before` and `after` on shared bin `edges`, as an SVG.
pub(crate) fn histogram_svg(
    title: &str,
    x_label: &str,
    y_label: &str,
    edges: Vec<f64>,
    before: &[f64],
    after: &[f64],
    notes: Vec<String>,
) -> String {
    let chart = Chart {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        content: Content::Histogram {
            bars: vec![
                Bars {
                    label: "Before".into(),
                    color: BEFORE,
                    counts: histogram(before, &edges),
                },
                Bars {
                    label: "After".into(),
                    color: AFTER,
                    counts: histogram(after, &edges),
                },
            ],
            edges,
        },
        notes,
    };
    charts_svg(title, &[&chart], 1100, 600)
}

fn zs(points: &[[f64; 3]]) -> Vec<f64> {
    points.iter().map(|p| p[2]).collect()
}

fn finite_pairs(a: &[f64], b: &[f64]) -> (Vec<f64>, Vec<f64>) {
    a.iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (*x, *y))
        .unzip()
}

fn stats_against(depth: &[f64], reference: &[f64]) -> DepthDifferenceStats {
    let (d, r) = finite_pairs(depth, reference);
    depth_difference_stats(&d, &r)
}

fn rms(v: &[f64]) -> f64 {
    let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    (f.iter().map(|x| x * x).sum::<f64>() / f.len().max(1) as f64).sqrt()
}

pub(crate) fn fmt_m(v: f64) -> String {
    if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else if v.abs() >= 0.01 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

/// Bins with at least `floor` residuals and a fifth of the median bin's
/// count: the extreme beam angles, reached only when the vessel rolls one
/// way, would otherwise show a biased mean.
fn well_filled(bins: Vec<BinStat>, floor: usize) -> Vec<BinStat> {
    let mut counts: Vec<usize> = bins.iter().map(|b| b.count).collect();
    counts.sort_unstable();
    let median = counts.get(counts.len() / 2).copied().unwrap_or(0);
    let min = floor.max(median / 5);
    bins.into_iter().filter(|b| b.count >= min).collect()
}

/// The map grids of a line before and after correction (one east/north
/// geometry) and the one relief style both are drawn with.
pub(crate) struct ReliefMaps {
    /// The resolution asked for (the geometry's cells may be larger, see
    /// [`GridGeometry::covering`]), m.
    pub(crate) resolution_m: f64,
    /// The geometry of both grids.
    pub(crate) geometry: GridGeometry,
    /// Mean depth per cell before correction.
    pub(crate) before: Grid,
    /// The same after correction.
    pub(crate) after: Grid,
    /// Sun, exaggeration and colour limits shared by both.
    pub(crate) style: ReliefStyle,
}

/// Grids `before` and `after` (north, east, depth) at the options'
/// resolution (or the default from the sounding spacing, `ping` the ping
/// of each sounding) and chooses their shared relief style.
pub(crate) fn relief_maps(
    before: &[[f64; 3]],
    after: &[[f64; 3]],
    ping: &[u64],
    heading: f64,
    options: &ReportOptions,
) -> Result<ReliefMaps, ReportError> {
    let resolution = match options.resolution_m {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => {
            return Err(ReportError::Input(format!("resolution {r} m is not a positive size")));
        }
        None => default_resolution_m(after, ping),
    };
    // Map grids (east/north), one geometry for both.
    let geometry = GridGeometry::covering(&[before, after], GridFrame::EastNorth, resolution);
    let grid_before = Grid::from_points(before, geometry);
    let grid_after = Grid::from_points(after, geometry);
    let style = relief_style(&[&grid_before, &grid_after], heading, options);
    Ok(ReliefMaps {
        resolution_m: resolution,
        geometry,
        before: grid_before,
        after: grid_after,
        style,
    })
}

/// The relief style of `grids` for a line of direction `heading` (rad),
/// with the options' sun, smoothing and exaggeration.
pub(crate) fn relief_style(grids: &[&Grid], heading: f64, options: &ReportOptions) -> ReliefStyle {
    let mut style = ReliefStyle::for_grids(grids, heading);
    if let Some(a) = options.sun_azimuth_deg {
        style.sun_azimuth_deg = a;
    }
    style.sun_elevation_deg = options.sun_elevation_deg;
    style.shade_smoothing_cells = options.shade_smoothing_cells;
    style.vertical_exaggeration = match options.vertical_exaggeration {
        Some(v) if v.is_finite() && v > 0.0 => v,
        _ => crate::relief::auto_vertical_exaggeration(grids, style.sun_azimuth_deg, style.shade_smoothing_cells),
    };
    style
}

/// Builds every file of the report in memory, with its numbers.
pub fn build_report(
    input: &ReportInput,
    options: &ReportOptions,
) -> Result<(ReportSummary, Vec<ReportFile>), ReportError> {
    input.validate()?;
    let heading = input.heading_rad;
    let (before, after) = (&input.before, &input.after);
    let ReliefMaps {
        resolution_m: resolution,
        geometry,
        before: grid_before,
        after: grid_after,
        style,
    } = relief_maps(before, after, &input.ping, heading, options)?;
    let relief_before = render_relief_png(&grid_before, &style, "BEFORE CORRECTION")?;
    let relief_after = render_relief_png(&grid_after, &style, "AFTER CORRECTION")?;
    let relief_compare = render_relief_compare_png(
        &[(&grid_before, "BEFORE CORRECTION"), (&grid_after, "AFTER CORRECTION")],
        &style,
    )?;

    // Residuals and the profile diagnostics.
    let res_before = plane_residuals(before);
    let res_after = plane_residuals(after);
    let beam_before = well_filled(
        bin_residuals(&input.beam_angle_deg, &res_before, options.beam_bin_deg, 1),
        10,
    );
    let beam_after = well_filled(
        bin_residuals(&input.beam_angle_deg, &res_after, options.beam_bin_deg, 1),
        10,
    );
    let rate_bin = match options.roll_rate_bin_deg_s {
        Some(b) if b > 0.0 && b.is_finite() => b,
        _ => {
            let lo = quantile(&input.roll_rate_deg_s, 0.025);
            let hi = quantile(&input.roll_rate_deg_s, 0.975);
            let span = hi - lo;
            if span > 0.0 { nice_ceil(span / 14.0) } else { 0.5 }
        }
    };
    let roll_before = roll_rate_diagnostic(
        &input.beam_angle_deg,
        &input.roll_rate_deg_s,
        &res_before,
        options.outer_beam_deg,
        rate_bin,
        30,
    );
    let roll_after = roll_rate_diagnostic(
        &input.beam_angle_deg,
        &input.roll_rate_deg_s,
        &res_after,
        options.outer_beam_deg,
        rate_bin,
        30,
    );
    let profile = profile_svg(&beam_before, &beam_after, &roll_before, &roll_after, options);

    // Depth differences.
    let (reference, diff_before, diff_after, stats_before, stats_after) = match &input.truth_depth_m {
        Some(truth) => {
            let d = |p: &[[f64; 3]]| -> Vec<f64> { p.iter().zip(truth).map(|(p, t)| p[2] - t).collect() };
            (
                "truth",
                d(before),
                d(after),
                stats_against(&zs(before), truth),
                stats_against(&zs(after), truth),
            )
        }
        None => {
            let plane = |p: &[[f64; 3]], r: &[f64]| -> Vec<f64> { p.iter().zip(r).map(|(p, r)| p[2] - r).collect() };
            (
                "plane",
                res_before.clone(),
                res_after.clone(),
                stats_against(&zs(before), &plane(before, &res_before)),
                stats_against(&zs(after), &plane(after, &res_after)),
            )
        }
    };
    let edges = shared_edges(&[&diff_before, &diff_after], options.histogram_bins, true);
    let what = if reference == "truth" {
        "depth \u{2212} true depth"
    } else {
        "residual about a fitted plane"
    };
    let depth_svg = histogram_svg(
        &format!("Depth differences: {what}"),
        "Depth difference (m)",
        "Soundings per bin",
        edges,
        &diff_before,
        &diff_after,
        vec![
            format!("σ before {} m", fmt_m(stats_before.std_m)),
            format!("σ after {} m", fmt_m(stats_after.std_m)),
        ],
    );

    // Per-cell depth std in the track frame.
    let std_before = gridded_depth_std(
        before,
        heading,
        options.std_cell_along_m,
        options.std_cell_across_m,
        options.std_min_soundings,
    );
    let std_after = gridded_depth_std(
        after,
        heading,
        options.std_cell_along_m,
        options.std_cell_across_m,
        options.std_min_soundings,
    );
    let std_edges = shared_edges(
        &[&std_before.cell_std_m, &std_after.cell_std_m],
        options.histogram_bins.min(40),
        false,
    );
    let cell_svg = histogram_svg(
        &format!(
            "Depth σ per {} m × {} m cell ({} m², along × across track)",
            options.std_cell_along_m,
            options.std_cell_across_m,
            options.std_cell_along_m * options.std_cell_across_m
        ),
        "Depth σ in a cell (m)",
        "Cells per bin",
        std_edges,
        &std_before.cell_std_m,
        &std_after.cell_std_m,
        vec![
            format!(
                "Before: max {} m, mean {} m",
                fmt_m(std_before.max_m),
                fmt_m(std_before.mean_m)
            ),
            format!(
                "After: max {} m, mean {} m",
                fmt_m(std_after.max_m),
                fmt_m(std_after.mean_m)
            ),
        ],
    );

    // Ripple energy on a track-aligned grid.
    let track = GridGeometry::covering(&[before, after], GridFrame::Track { heading_rad: heading }, resolution);
    let ripple_before = ripple_energy(&Grid::from_points(before, track), options.ripple_lag_m);
    let ripple_after = ripple_energy(&Grid::from_points(after, track), options.ripple_lag_m);

    let cs = |s: &wobble_fitness::quality::CellStdStats| CellStdSummary {
        max_m: s.max_m,
        mean_m: s.mean_m,
        cells: s.cell_std_m.len(),
    };
    // The grid files: the same soundings and cell size as the maps, in the
    // UTM zone of the survey's anchor when it has one.
    let origin = input.origin_deg.map(|[lat, lon]| LocalFrame::new(lat, lon));
    let crs = grid_crs(origin.as_ref())?;
    let file_grids = grids_in(&[before, after], origin.as_ref(), crs, resolution)?;
    let grid_names = [
        options.grid_format.file_name("grid_before"),
        options.grid_format.file_name("grid_after"),
    ];
    let mut names: Vec<String> = [
        "report.html",
        "relief_before.png",
        "relief_after.png",
        "relief_compare.png",
        "profile_residuals.svg",
        "depth_differences.svg",
        "cell_std.svg",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    names.extend(grid_names.iter().cloned());
    if options.write_xyz {
        names.push("soundings_after.xyz".into());
    }
    names.push("summary.json".into());
    let summary = ReportSummary {
        soundings: before.len(),
        resolution_m: geometry.cell_m,
        grid_nx: geometry.nx,
        grid_ny: geometry.ny,
        filled_cells_before: grid_before.filled_cells(),
        filled_cells_after: grid_after.filled_cells(),
        grid_crs: crs.describe(),
        grid_epsg: crs.epsg(),
        cell_std_before: cs(&std_before),
        cell_std_after: cs(&std_after),
        cell_std_max_change_percent: change_percent(std_before.max_m, std_after.max_m),
        cell_std_mean_change_percent: change_percent(std_before.mean_m, std_after.mean_m),
        ripple_energy_before_m2: ripple_before,
        ripple_energy_after_m2: ripple_after,
        ripple_energy_change_percent: change_percent(ripple_before, ripple_after),
        depth_difference_reference: reference.into(),
        depth_difference_before: stats_before,
        depth_difference_after: stats_after,
        plane_rms_before_m: rms(&res_before),
        plane_rms_after_m: rms(&res_after),
        roll_rate_slope_before: (
            roll_before.port_slope_m_per_deg_s,
            roll_before.starboard_slope_m_per_deg_s,
        ),
        roll_rate_slope_after: (
            roll_after.port_slope_m_per_deg_s,
            roll_after.starboard_slope_m_per_deg_s,
        ),
        files: names,
    };
    let sun = format!(
        "sun from {:.0}° at {:.0}° elevation, vertical exaggeration {}× ({}), colour limits {:.2}–{:.2} m (1st–99th percentile of both grids), cells of {} m",
        style.sun_azimuth_deg,
        style.sun_elevation_deg,
        crate::relief::format_exaggeration(style.vertical_exaggeration),
        if options.vertical_exaggeration.is_some() {
            "as given"
        } else {
            "chosen from the slopes of the data"
        },
        style.depth_range_m.0,
        style.depth_range_m.1,
        geometry.cell_m
    );
    let captions: Vec<(&str, Picture<'_>, String)> = vec![
        (
            "relief_compare.png",
            Picture::Png(&relief_compare),
            format!(
                "Shaded relief before and after correction, one colour ramp and one sun for both: {sun}. Wobble shows as across-track ribs, strongest at the swath edges."
            ),
        ),
        (
            "profile_residuals.svg",
            Picture::Svg(&profile),
            format!(
                "(a) Residual about a least-squares plane averaged over the line in {}° beam-angle bins (mean solid, RMS dashed); the beam angle is the rx steering, so the outermost bins are reached only when the vessel rolls one way and their mean carries roll-correlated errors. (b) The roll-rate diagnostic (Hughes Clarke 2003): mean residual of the outer beams (|angle| ≥ {}°) per {} °/s roll-rate bin, port solid, starboard dashed; a latency shows as opposite slopes on the two sides. Slopes before: port {:.2}, starboard {:.2} mm per °/s; after: {:.2}, {:.2}.",
                options.beam_bin_deg,
                options.outer_beam_deg,
                rate_bin,
                roll_before.port_slope_m_per_deg_s * 1e3,
                roll_before.starboard_slope_m_per_deg_s * 1e3,
                roll_after.port_slope_m_per_deg_s * 1e3,
                roll_after.starboard_slope_m_per_deg_s * 1e3
            ),
        ),
        (
            "depth_differences.svg",
            Picture::Svg(&depth_svg),
            if reference == "truth" {
                "Histograms of depth minus true depth per sounding, before and after, on the same bins (cf. the paper's Figs 10 and 12).".to_string()
            } else {
                "Histograms of the residuals about a least-squares plane, before and after, on the same bins (no true depth given).".to_string()
            },
        ),
        (
            "cell_std.svg",
            Picture::Svg(&cell_svg),
            format!(
                "Histograms of the depth standard deviation in {} m along × {} m across-track cells with at least {} soundings (cf. the paper's Fig 14).",
                options.std_cell_along_m, options.std_cell_across_m, options.std_min_soundings
            ),
        ),
        (
            "relief_before.png",
            Picture::Png(&relief_before),
            "Shaded relief before correction.".to_string(),
        ),
        (
            "relief_after.png",
            Picture::Png(&relief_after),
            "Shaded relief after correction.".to_string(),
        ),
    ];
    let figure_list: Vec<Figure<'_>> = captions
        .iter()
        .map(|(name, picture, caption)| Figure {
            name,
            picture: *picture,
            caption,
        })
        .collect();
    let html = crate::html::page(input, options, &summary, &figure_list);
    let summary_json = serde_json::to_vec_pretty(&summary).map_err(|e| ReportError::Input(format!("summary: {e}")))?;
    let file = |name: &str, bytes: Vec<u8>| ReportFile {
        name: name.into(),
        bytes,
    };
    let mut files = vec![
        file("report.html", html.into_bytes()),
        file("relief_before.png", relief_before),
        file("relief_after.png", relief_after),
        file("relief_compare.png", relief_compare),
        file("profile_residuals.svg", profile.into_bytes()),
        file("depth_differences.svg", depth_svg.into_bytes()),
        file("cell_std.svg", cell_svg.into_bytes()),
    ];
    for (name, grid) in grid_names.iter().zip(&file_grids) {
        files.push(file(name, options.grid_format.encode(grid, crs)?));
    }
    if options.write_xyz {
        files.push(file("soundings_after.xyz", xyz_text(after).into_bytes()));
    }
    files.push(file("summary.json", summary_json));
    Ok((summary, files))
}

/// Writes the report into `dir` (created if missing): `report.html`,
/// `relief_before.png`, `relief_after.png`, `relief_compare.png`,
/// `profile_residuals.svg`, `depth_differences.svg`, `cell_std.svg`,
/// `grid_before.tif` and `grid_after.tif` (`.asc` with
/// [`crate::GridFormat::EsriAscii`]), `soundings_after.xyz` (unless
/// `options.write_xyz` is false) and `summary.json`. Only these names (see
/// [`REPORT_FILES`]) are replaced or removed; other files in `dir` are left
/// alone. All or nothing: every file is written under a temporary name
/// first, then all are renamed into place; on any failure the old files
/// are put back and no temporary is left.
pub fn write_report(dir: &Path, input: &ReportInput, options: &ReportOptions) -> Result<ReportSummary, ReportError> {
    let (summary, files) = build_report(input, options)?;
    commit_files(dir, &files, &REPORT_FILES)?;
    Ok(summary)
}
