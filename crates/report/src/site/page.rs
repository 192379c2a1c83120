//! The self-contained HTML page of a site report.

use super::{SiteReportInput, SiteReportSummary, SiteSurfaceSettings};
use crate::GridFormat;
use crate::html::{
    Figure, correlation_table, escape, estimate_text, figures, grid_files_text, num, page_foot, page_head, pct,
    warnings_list,
};
use crate::input::{ParameterRow, ReportInput, change_percent, display_name};
use std::fmt::Write as _;
use wobble_survey::{CalibrationDocument, ParameterUncertainties, ParameterValues};

fn change_class(v: f64) -> &'static str {
    if v < 0.0 {
        "good"
    } else if v > 0.0 {
        "bad"
    } else {
        ""
    }
}

/// The parameter rows of the calibration's `planes_estimate` (a plane per
/// line on the same lines), if it has one.
fn planes_rows(doc: &CalibrationDocument) -> Option<Vec<ParameterRow>> {
    let planes = doc.extra.get("planes_estimate")?;
    let parameters: ParameterValues = serde_json::from_value(planes.get("parameters")?.clone()).ok()?;
    let uncertainty_1sigma: ParameterUncertainties = planes
        .get("uncertainty_1sigma")
        .and_then(|u| serde_json::from_value(u.clone()).ok())
        .unwrap_or_default();
    let planes_doc = CalibrationDocument {
        format: doc.format.clone(),
        parameters,
        uncertainty_1sigma,
        rms_before_m: None,
        rms_after_m: None,
        soundings_used: None,
        evaluations: None,
        extra: serde_json::Map::new(),
    };
    let mut t = ReportInput::default();
    t.set_calibration(&planes_doc);
    Some(t.parameters)
}

/// Each line calibrated alone, as `calibration.json`'s `per_line` records
/// it: (line, the five values in display units, or the error).
fn per_line_rows(doc: &CalibrationDocument) -> Vec<(String, Result<[f64; 5], String>)> {
    let Some(entries) = doc.extra.get("per_line").and_then(|v| v.as_array()) else {
        return Vec::new();
    };
    entries
        .iter()
        .map(|e| {
            let line = e.get("line").and_then(|l| l.as_str()).unwrap_or("?").to_string();
            let values = match e.get("calibration").and_then(|c| c.get("parameters")) {
                Some(p) => match serde_json::from_value::<ParameterValues>(p.clone()) {
                    Ok(p) => Ok([
                        p.latency_s * 1e3,
                        p.roll_scale,
                        p.yaw_misalignment_deg,
                        p.lever_arm_error_x_m,
                        p.lever_arm_error_y_m,
                    ]),
                    Err(err) => Err(format!("unreadable: {err}")),
                },
                None => Err(e
                    .get("error")
                    .map(|v| v.as_str().map_or_else(|| v.to_string(), str::to_string))
                    .unwrap_or_else(|| "no calibration".into())),
            };
            (line, values)
        })
        .collect()
}

/// The page. `table` holds the calibration's parameter rows, correlation,
/// recorded RMS and warnings (see [`ReportInput::set_calibration`]);
/// `grid_format` is the surface grid file's.
pub(super) fn html(
    input: &SiteReportInput<'_>,
    settings: &SiteSurfaceSettings,
    summary: &SiteReportSummary,
    table: &ReportInput,
    figure_list: &[Figure<'_>],
    grid_format: GridFormat,
) -> String {
    let doc = &input.calibration;
    let title = if input.title.is_empty() {
        "wobble site report".to_string()
    } else {
        format!("wobble site report \u{2014} {}", input.title)
    };
    let mut h = page_head(&title);
    let _ = writeln!(
        h,
        "<p>{} line{}, {} soundings on one shared seabed surface: {} nodes of {} m, smoothing length {} m ({}); relief {} m RMS about a plane; {:.1} soundings per m².</p>",
        summary.lines.len(),
        if summary.lines.len() == 1 { "" } else { "s" },
        summary.soundings,
        summary.nodes,
        summary.cell_m,
        summary.smoothing_m,
        if settings.from_calibration {
            "as recorded in calibration.json"
        } else {
            "calibration.json records no seabed surface: cell chosen from the sounding density, smoothing length four cells"
        },
        num(summary.relief_m, 3),
        summary.density_per_m2
    );
    if summary.lines.len() == 1 {
        h.push_str("<p class=\"warn\">One line: along a single straight line the wobble is itself a smooth field along the track, and a surface free enough to follow relief follows it too, so the residuals about this surface say little about the calibration. Run a reciprocal or a crossing line over the same seabed.</p>\n");
    }
    if let Some(recorded) = doc.extra.get("lines").and_then(|l| l.as_array()) {
        if recorded.len() != summary.lines.len() {
            let _ = writeln!(
                h,
                "<p class=\"warn\">calibration.json was made from {} lines; this report has {}.</p>",
                recorded.len(),
                summary.lines.len()
            );
        }
    }

    // Residuals about the shared surface.
    h.push_str("<h2>Residuals about the shared seabed surface</h2>\n<table>\n<tr><th class=\"l\">quantity</th><th>before</th><th>after</th><th>change</th></tr>\n");
    let row = |h: &mut String, name: &str, b: f64, a: f64| {
        let c = change_percent(b, a);
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{name}</td><td>{}</td><td>{}</td><td class=\"{}\">{}</td></tr>",
            num(b, 4),
            num(a, 4),
            change_class(c),
            pct(c)
        );
    };
    row(
        &mut h,
        "RMS residual, all soundings (m)",
        summary.rms_before_m,
        summary.rms_after_m,
    );
    if table.rms_before_m.is_finite() || table.rms_after_m.is_finite() {
        row(
            &mut h,
            "RMS residual recorded by the calibration (m)",
            table.rms_before_m,
            table.rms_after_m,
        );
    }
    let cells = format!("{} m cells", summary.residual_cell_m);
    row(
        &mut h,
        &format!("median of the per-cell RMS, {cells} (m)"),
        summary.residual_map_before.median_m,
        summary.residual_map_after.median_m,
    );
    row(
        &mut h,
        &format!("95th percentile of the per-cell RMS, {cells} (m)"),
        summary.residual_map_before.p95_m,
        summary.residual_map_after.p95_m,
    );
    h.push_str("</table>\n<p>Before: the surface refitted to the uncorrected soundings (same cells, same smoothing length); after: the surface at the calibrated parameters. Changes are 100 × (after − before) / before: negative is a reduction.</p>\n");

    // Lines.
    h.push_str("<h2>Lines</h2>\n<table>\n<tr><th>#</th><th class=\"l\">line</th><th>soundings</th><th>direction (°)</th><th>overlap</th><th>offset (m)</th><th>RMS before (m)</th><th>RMS after (m)</th><th>change</th></tr>\n");
    for (k, l) in summary.lines.iter().enumerate() {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td class=\"l\">{}</td><td>{}</td><td>{:.1}</td><td>{:.0} %</td><td>{}</td><td>{}</td><td>{}</td><td class=\"{}\">{}</td></tr>",
            k + 1,
            escape(&l.name),
            l.soundings,
            l.heading_deg,
            100.0 * l.overlap,
            num(l.offset_m, 4),
            num(l.rms_before_m, 4),
            num(l.rms_after_m, 4),
            change_class(l.rms_change_percent),
            pct(l.rms_change_percent)
        );
    }
    h.push_str("</table>\n<p>Overlap: the fraction of a line's area (4 m cells) that another line also covers. Offset: the line's vertical offset against the first line (tide, draft), fitted with the surface.</p>\n");

    // Parameters.
    h.push_str("<h2>Parameters</h2>\n");
    let planes = planes_rows(doc);
    h.push_str("<table>\n<tr><th class=\"l\">parameter</th><th>site estimate ± 1σ</th>");
    if planes.is_some() {
        h.push_str("<th>a plane per line ± 1σ</th>");
    }
    h.push_str("<th class=\"l\">unit</th></tr>\n");
    for (k, p) in table.parameters.iter().enumerate() {
        let _ = write!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td>",
            escape(&p.name),
            estimate_text(p.estimate, p.sigma)
        );
        if let Some(rows) = &planes {
            let text = rows
                .get(k)
                .map_or_else(|| "\u{2014}".to_string(), |q| estimate_text(q.estimate, q.sigma));
            let _ = write!(h, "<td>{text}</td>");
        }
        let _ = writeln!(h, "<td class=\"l\">{}</td></tr>", escape(&p.unit));
    }
    h.push_str("</table>\n");
    if planes.is_some() {
        h.push_str("<p>A plane per line: the same lines, each with its own plane instead of the shared surface; over relief it carries the relief's bias.</p>\n");
    }
    correlation_table(&mut h, table.correlation.as_ref());
    let per_line = per_line_rows(doc);
    if !per_line.is_empty() {
        h.push_str("<h3>Each line alone</h3>\n<table>\n<tr><th class=\"l\">line</th><th>latency (ms)</th><th>roll scale</th><th>yaw (°)</th><th>lever x (m)</th><th>lever y (m)</th></tr>\n");
        for (line, values) in &per_line {
            match values {
                Ok(v) => {
                    let _ = writeln!(
                        h,
                        "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                        escape(line),
                        num(v[0], 3),
                        num(v[1], 5),
                        num(v[2], 3),
                        num(v[3], 3),
                        num(v[4], 3)
                    );
                }
                Err(e) => {
                    let _ = writeln!(
                        h,
                        "<tr><td class=\"l\">{}</td><td class=\"l warn\" colspan=\"5\">{}</td></tr>",
                        escape(line),
                        escape(e)
                    );
                }
            }
        }
        h.push_str("</table>\n<p>Each line calibrated on its own with a plane (recorded by the calibration); over relief these carry the relief's bias.</p>\n");
    }
    let inconsistent = doc.extra.get("inconsistent").and_then(|v| v.as_array());
    let mut warnings = table.warnings.clone();
    for e in inconsistent.into_iter().flatten() {
        if let (Some(line), Some(p), Some(z)) = (
            e.get("line").and_then(|v| v.as_str()),
            e.get("parameter").and_then(|v| v.as_str()),
            e.get("sigma").and_then(|v| v.as_f64()),
        ) {
            warnings.push(format!(
                "{line}: {} alone differs from the site estimate by {z:+.1} σ",
                display_name(p)
            ));
        }
    }
    warnings_list(&mut h, &warnings);

    // Figures.
    h.push_str("<h2>Figures</h2>\n");
    figures(&mut h, figure_list);
    h.push_str("<h2>Files</h2>\n<ul>\n");
    for f in &summary.files {
        let _ = writeln!(h, "<li><a href=\"{0}\">{0}</a></li>", escape(f));
    }
    let grids: Vec<String> = summary
        .files
        .iter()
        .filter(|f| f.starts_with("site_surface.") && !f.ends_with(".png"))
        .cloned()
        .collect();
    let _ = writeln!(
        h,
        "</ul>\n<p>{} The surface grid is the shared surface resampled on cells of its own size. <code>site_summary.json</code> holds this page's numbers; the chart is also written as an <code>.svg</code> file.</p>",
        grid_files_text(&grids, grid_format, &summary.surface_grid_crs)
    );
    page_foot(&mut h, &input.command_line);
    h
}
