//! The self-contained HTML page.

use crate::GridFormat;
use crate::input::{Correlation, ReportInput, ReportOptions, ReportSummary};
use base64::Engine as _;
use std::fmt::Write as _;

/// The paper's measured-data change of the largest cell std, % (Yun et al.
/// 2022, §4.2: 0.729 → 0.686 m).
pub const PAPER_MAX_STD_CHANGE_PERCENT: f64 = -5.9;
/// The paper's measured-data change of the mean cell std, % (0.215 →
/// 0.191 m).
pub const PAPER_MEAN_STD_CHANGE_PERCENT: f64 = -11.2;

/// Escapes text for HTML.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

pub(crate) fn num(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}").replace('-', "\u{2212}")
    } else {
        "\u{2014}".into()
    }
}

pub(crate) fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.1} %").replace('-', "\u{2212}")
    } else {
        "\u{2014}".into()
    }
}

/// Decimals that show `sigma` to two significant digits (estimate alike).
pub(crate) fn decimals_for(sigma: Option<f64>, estimate: f64) -> usize {
    let s = sigma.filter(|s| *s > 0.0 && s.is_finite()).unwrap_or_else(|| {
        let e = estimate.abs();
        if e > 0.0 { e * 1e-3 } else { 1e-3 }
    });
    ((1.0 - s.log10().floor()).max(0.0) as usize).min(8)
}

/// What a figure shows: a raster picture or a chart.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Picture<'a> {
    /// PNG bytes, embedded as a data URL.
    Png(&'a [u8]),
    /// An SVG document, written into the page as it is, so its text is
    /// text (searchable, sharp at any zoom).
    Svg(&'a str),
}

/// One figure of a page: its file name, picture and caption.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Figure<'a> {
    /// The file the picture is also written to.
    pub(crate) name: &'a str,
    /// The picture.
    pub(crate) picture: Picture<'a>,
    /// The caption, plain text.
    pub(crate) caption: &'a str,
}

/// The `id` of a figure's element: its file name without the extension,
/// so `report.html#profile_residuals` opens at that figure.
pub(crate) fn figure_id(name: &str) -> &str {
    name.rsplit_once('.').map_or(name, |(stem, _)| stem)
}

/// Appends `figures` as `<figure>` elements.
pub(crate) fn figures(h: &mut String, figures: &[Figure<'_>]) {
    for f in figures {
        let body = match f.picture {
            Picture::Png(bytes) => format!(
                "<img alt=\"{}\" src=\"data:image/png;base64,{}\">",
                escape(f.name),
                base64::engine::general_purpose::STANDARD.encode(bytes)
            ),
            Picture::Svg(svg) => svg.trim_end().to_string(),
        };
        let _ = writeln!(
            h,
            "<figure id=\"{}\">{}<figcaption><b>{}</b> — {}</figcaption></figure>",
            escape(figure_id(f.name)),
            body,
            escape(f.name),
            escape(f.caption)
        );
    }
}

/// The end of a report page: the command line that made it and the
/// version of the report that wrote it.
pub(crate) fn page_foot(h: &mut String, command_line: &str) {
    h.push_str("<h2>Command line</h2>\n");
    let shown = if command_line.is_empty() {
        "(not given)".to_string()
    } else {
        escape(command_line)
    };
    let _ = writeln!(h, "<pre>{shown}</pre>");
    let _ = writeln!(
        h,
        "<p>Made by wobble-report {}.</p>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION")
    );
}

/// Says in which format and coordinates the grid files `names` are.
pub(crate) fn grid_files_text(names: &[String], format: GridFormat, crs: &str) -> String {
    let list = names
        .iter()
        .map(|n| format!("<code>{}</code>", escape(n)))
        .collect::<Vec<_>>()
        .join(", ");
    let what = match format {
        GridFormat::GeoTiff => {
            "GeoTIFF grids of mean depth (float32, m, positive down, nodata −9999; the CRS in the GeoKeys) that GIS tools open in place"
        }
        GridFormat::EsriAscii => {
            "ESRI ASCII grids of mean depth (m, positive down; x = east, y = north; NODATA −9999), which carry no CRS of their own"
        }
    };
    format!("{list}: {what}; coordinates in {}.", escape(crs))
}

/// The page's head (title, style sheet) and its `<h1>`, up to the body's
/// first paragraph.
pub(crate) fn page_head(title: &str) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\n\
body{{font-family:system-ui,sans-serif;margin:2em auto;max-width:1500px;padding:0 1em;color:#222}}\n\
table{{border-collapse:collapse;margin:0.5em 0 1.5em}}\n\
th,td{{border:1px solid #bbb;padding:0.25em 0.7em;text-align:right}}\n\
th{{background:#eee}} td.l,th.l{{text-align:left}}\n\
img,svg.chart{{max-width:100%;height:auto;border:1px solid #ddd;margin:0.3em 0;display:block}}\n\
figure{{margin:1em 0 2em}} figcaption{{color:#555;font-size:0.95em;max-width:75em}}\n\
pre{{background:#f4f4f4;padding:0.6em;white-space:pre-wrap;word-break:break-all}}\n\
.warn{{color:#8a4b00}} .good{{color:#116611}} .bad{{color:#aa2222}}\n\
</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        escape(title),
        escape(title)
    );
    h
}

/// An estimate with its 1σ (`e ± s`, σ to two significant digits), or the
/// estimate alone to at least three decimals.
pub(crate) fn estimate_text(estimate: f64, sigma: Option<f64>) -> String {
    let d = decimals_for(sigma, estimate);
    match sigma {
        Some(s) => format!("{} ± {}", num(estimate, d), num(s, d)),
        None => num(estimate, d.max(3)),
    }
}

/// The correlation matrix as a table shaded by |r| (nothing without one).
pub(crate) fn correlation_table(h: &mut String, correlation: Option<&Correlation>) {
    if let Some(c) = correlation {
        h.push_str("<h3>Correlation</h3>\n<table>\n<tr><th></th>");
        for n in &c.names {
            let _ = write!(h, "<th>{}</th>", escape(n));
        }
        h.push_str("</tr>\n");
        for (n, r) in c.names.iter().zip(&c.matrix) {
            let _ = write!(h, "<tr><th class=\"l\">{}</th>", escape(n));
            for v in r {
                let a = if v.is_finite() { v.abs().min(1.0) } else { 0.0 };
                let shade = (255.0 - 120.0 * a) as u8;
                let _ = write!(
                    h,
                    "<td style=\"background:rgb(255,{shade},{shade})\">{}</td>",
                    num(*v, 3)
                );
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
    }
}

/// The `Warnings` section: a list, or `None.`
pub(crate) fn warnings_list(h: &mut String, warnings: &[String]) {
    h.push_str("<h2>Warnings</h2>\n");
    if warnings.is_empty() {
        h.push_str("<p>None.</p>\n");
    } else {
        h.push_str("<ul>\n");
        for w in warnings {
            let _ = writeln!(h, "<li class=\"warn\">{}</li>", escape(w));
        }
        h.push_str("</ul>\n");
    }
}

/// The page with its `figures`.
pub(crate) fn page(
    input: &ReportInput,
    options: &ReportOptions,
    summary: &ReportSummary,
    figure_list: &[Figure<'_>],
) -> String {
    let mut h = String::new();
    let title = if input.title.is_empty() {
        "wobble calibration report".to_string()
    } else {
        format!("wobble calibration report \u{2014} {}", input.title)
    };
    h.push_str(&page_head(&title));
    let _ = writeln!(
        h,
        "<p>{} soundings; grid {} × {} cells of {} m (east × north); line direction {:.1}°.</p>",
        summary.soundings,
        summary.grid_nx,
        summary.grid_ny,
        summary.resolution_m,
        input.heading_rad.to_degrees().rem_euclid(360.0)
    );

    // Summary numbers.
    h.push_str("<h2>Before and after</h2>\n<table>\n<tr><th class=\"l\">quantity</th><th>before</th><th>after</th><th>change</th><th class=\"l\">paper, measured data (§4.2)</th></tr>\n");
    let class = |v: f64| {
        if v < 0.0 {
            "good"
        } else if v > 0.0 {
            "bad"
        } else {
            ""
        }
    };
    let row = |h: &mut String, name: &str, b: f64, a: f64, d: usize, paper: &str| {
        let c = crate::change_percent(b, a);
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td class=\"{}\">{}</td><td class=\"l\">{}</td></tr>",
            name,
            num(b, d),
            num(a, d),
            class(c),
            pct(c),
            paper
        );
    };
    row(
        &mut h,
        "RMS about the fitted surface, calibration soundings (m)",
        input.rms_before_m,
        input.rms_after_m,
        4,
        "",
    );
    row(
        &mut h,
        "RMS about a plane, all soundings (m)",
        summary.plane_rms_before_m,
        summary.plane_rms_after_m,
        4,
        "",
    );
    let cells = format!("{} × {} m cells", options.std_cell_along_m, options.std_cell_across_m);
    row(
        &mut h,
        &format!("largest per-cell depth std, {cells} (m)"),
        summary.cell_std_before.max_m,
        summary.cell_std_after.max_m,
        4,
        &format!("{} (0.729 → 0.686 m)", pct(PAPER_MAX_STD_CHANGE_PERCENT)),
    );
    row(
        &mut h,
        &format!("mean per-cell depth std, {cells} (m)"),
        summary.cell_std_before.mean_m,
        summary.cell_std_after.mean_m,
        4,
        &format!("{} (0.215 → 0.191 m)", pct(PAPER_MEAN_STD_CHANGE_PERCENT)),
    );
    row(
        &mut h,
        &format!(
            "ripple energy (along-track {} m difference variance, mm²)",
            options.ripple_lag_m
        ),
        summary.ripple_energy_before_m2 * 1e6,
        summary.ripple_energy_after_m2 * 1e6,
        3,
        "",
    );
    let reference = if summary.depth_difference_reference == "truth" {
        "true depth"
    } else {
        "fitted plane"
    };
    let (db, da) = (&summary.depth_difference_before, &summary.depth_difference_after);
    row(
        &mut h,
        &format!("max |depth − {reference}| (m)"),
        db.max_abs_m,
        da.max_abs_m,
        4,
        "",
    );
    row(
        &mut h,
        &format!("σ of depth − {reference} (m)"),
        db.std_m,
        da.std_m,
        4,
        "",
    );
    row(
        &mut h,
        &format!("μ of depth − {reference} (m)"),
        db.mean_m,
        da.mean_m,
        4,
        "",
    );
    row(
        &mut h,
        "γ: soundings beyond 0.2 % of depth (%)",
        db.beyond_0_2_percent,
        da.beyond_0_2_percent,
        2,
        "",
    );
    let (sb, sa) = (summary.roll_rate_slope_before, summary.roll_rate_slope_after);
    let _ = writeln!(
        h,
        "<tr><td class=\"l\">outer-beam residual vs roll rate, port / starboard (mm per °/s)</td><td>{} / {}</td><td>{} / {}</td><td></td><td class=\"l\"></td></tr>",
        num(sb.0 * 1e3, 2),
        num(sb.1 * 1e3, 2),
        num(sa.0 * 1e3, 2),
        num(sa.1 * 1e3, 2)
    );
    h.push_str("</table>\n<p>Changes are 100 × (after − before) / before: negative is a reduction. The paper's column is Yun et al. (2022) on measured EM1002 data (three lines, 180 m depth); a simulated line need not match it.</p>\n");

    // Parameters.
    h.push_str("<h2>Parameters</h2>\n");
    if input.parameters.is_empty() {
        h.push_str("<p>No parameter table given.</p>\n");
    } else {
        h.push_str("<table>\n<tr><th class=\"l\">parameter</th><th>estimate ± 1σ</th><th class=\"l\">unit</th></tr>\n");
        for p in &input.parameters {
            let value = estimate_text(p.estimate, p.sigma);
            let _ = writeln!(
                h,
                "<tr><td class=\"l\">{}</td><td>{}</td><td class=\"l\">{}</td></tr>",
                escape(&p.name),
                value,
                escape(&p.unit)
            );
        }
        h.push_str("</table>\n");
    }
    correlation_table(&mut h, input.correlation.as_ref());

    // Warnings.
    warnings_list(&mut h, &input.warnings);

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
        .filter(|f| f.starts_with("grid_"))
        .cloned()
        .collect();
    let _ = writeln!(
        h,
        "</ul>\n<p>{} <code>soundings_after.xyz</code> holds the corrected soundings as <code>east north depth</code> in the survey's local frame (metres about its origin). The charts are also written as <code>.svg</code> files.</p>",
        grid_files_text(&grids, options.grid_format, &summary.grid_crs)
    );

    page_foot(&mut h, &input.command_line);
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_and_formats() {
        assert_eq!(escape("<a & 'b'>"), "&lt;a &amp; &#39;b&#39;&gt;");
        assert_eq!(pct(-5.94), "\u{2212}5.9 %");
        assert_eq!(num(f64::NAN, 2), "\u{2014}");
        assert_eq!(decimals_for(Some(0.0123), 1.0), 3);
        assert_eq!(decimals_for(Some(0.6), 10.5), 2);
    }
}
