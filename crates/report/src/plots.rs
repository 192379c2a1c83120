//! Line charts and overlaid histograms as SVG: axes with round ticks,
//! labels as real text (any Unicode, e.g. σ and m²), a legend, dashed
//! series and notes.

use crate::canvas::{BLACK, GREY, LIGHT_GREY, Rgb};
use crate::svg::{Svg, hex, path_data, px};

/// One line of a line chart; a non-finite y breaks the line.
#[derive(Debug, Clone)]
pub(crate) struct Series {
    pub(crate) label: String,
    pub(crate) color: Rgb,
    pub(crate) dashed: bool,
    pub(crate) points: Vec<(f64, f64)>,
}

/// One set of counts of a histogram.
#[derive(Debug, Clone)]
pub(crate) struct Bars {
    pub(crate) label: String,
    pub(crate) color: Rgb,
    pub(crate) counts: Vec<f64>,
}

/// What a chart shows.
#[derive(Debug, Clone)]
pub(crate) enum Content {
    /// Lines (with a dot at each point).
    Lines(Vec<Series>),
    /// Overlaid histograms on shared bin `edges` (one more than counts).
    Histogram { edges: Vec<f64>, bars: Vec<Bars> },
}

/// A chart with title and axis labels.
#[derive(Debug, Clone)]
pub(crate) struct Chart {
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) content: Content,
    /// Lines of text drawn under the legend.
    pub(crate) notes: Vec<String>,
}

/// Tick positions of a "nice" step covering [lo, hi], and the step.
pub(crate) fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
        return (vec![lo], 1.0);
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    (ticks, step)
}

/// [`nice_ticks`] with a step of at least 1, for axes that count.
pub(crate) fn count_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let (ticks, step) = nice_ticks(lo, hi, target);
    if step >= 1.0 || !(hi > lo) {
        return (ticks, step);
    }
    let first = lo.ceil() as i64;
    let last = hi.floor() as i64;
    ((first..=last).map(|k| k as f64).collect(), 1.0)
}

/// Formats a tick value with as many decimals as the step needs.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let mut decimals = 0usize;
    while decimals < 6 {
        let scaled = step * 10f64.powi(decimals as i32);
        if (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0) {
            break;
        }
        decimals += 1;
    }
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

fn data_range(content: &Content) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    match content {
        Content::Lines(series) => {
            for (x, y) in series.iter().flat_map(|s| s.points.iter()) {
                if x.is_finite() && y.is_finite() {
                    x0 = x0.min(*x);
                    x1 = x1.max(*x);
                    y0 = y0.min(*y);
                    y1 = y1.max(*y);
                }
            }
        }
        Content::Histogram { edges, bars } => {
            if let (Some(a), Some(b)) = (edges.first(), edges.last()) {
                x0 = *a;
                x1 = *b;
            }
            y0 = 0.0;
            y1 = bars.iter().flat_map(|b| b.counts.iter()).fold(0.0f64, |m, v| m.max(*v));
        }
    }
    if x0 > x1 {
        (x0, x1) = (0.0, 1.0);
    }
    if y0 > y1 {
        (y0, y1) = (0.0, 1.0);
    }
    if !(x1 - x0 > 0.0) {
        x0 -= 0.5;
        x1 += 0.5;
    }
    if !(y1 - y0 > 0.0) {
        let pad = (y0.abs() * 0.1).max(1e-3);
        y0 -= pad;
        y1 += pad;
    }
    if let Content::Lines(_) = content {
        let pad = 0.08 * (y1 - y0);
        y0 -= pad;
        y1 += pad;
    } else {
        y1 *= 1.08;
    }
    ((x0, x1), (y0, y1))
}

/// Font sizes of a chart, px.
const TITLE_PX: f64 = 18.0;
const LABEL_PX: f64 = 16.0;
const TICK_PX: f64 = 14.0;
const LEGEND_PX: f64 = 15.0;
/// Height of one legend row, px.
const ROW_PX: f64 = 22.0;
/// Margins of the plot inside a chart's rectangle, px.
const LEFT: f64 = 84.0;
const TOP: f64 = 42.0;
const BOTTOM: f64 = 64.0;
const RIGHT: f64 = 18.0;
/// Dash pattern of dashed series, px on and off.
const DASH: &str = "8 5";

/// A generous estimate of the width of `text` at `size` px: the charts are
/// laid out before any font is chosen, so this errs wide (DejaVu Sans, the
/// widest of the fonts asked for, averages about 0.6 em).
fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * 0.62 * size
}

/// A tick label with a true minus sign.
fn tick_text(v: f64, step: f64) -> String {
    tick_label(v, step).replace('-', "\u{2212}")
}

/// The distance from a chart's left edge to its plot: room for the rotated
/// y label and, right of it, the widest y tick label.
fn left_margin<'a>(y_tick_labels: impl Iterator<Item = &'a str>) -> f64 {
    let widest = y_tick_labels.map(|l| text_width(l, TICK_PX)).fold(0.0, f64::max);
    LEFT.max(8.0 + LABEL_PX + 12.0 + widest + 10.0)
}

/// One entry of a legend: a line sample (dashed or not) or a filled swatch.
struct LegendEntry<'a> {
    label: &'a str,
    color: Rgb,
    dashed: bool,
    filled: bool,
}

/// Draws `chart` into the rectangle (x, y, w, h) of `svg`.
pub(crate) fn draw_chart(svg: &mut Svg, (x, y, w, h): (f64, f64, f64, f64), chart: &Chart) {
    let ph = h - TOP - BOTTOM;
    let ((x0, x1), (y0, mut y1)) = data_range(&chart.content);
    // Room above the data for the legend, so it hides none of it.
    let entries = match &chart.content {
        Content::Lines(s) => s.len(),
        Content::Histogram { bars, .. } => bars.len(),
    } + chart.notes.len();
    if entries > 0 && ph > 0.0 {
        let frac = ((entries as f64 * ROW_PX + 26.0) / ph).min(0.6);
        y1 = y0 + (y1 - y0) / (1.0 - frac);
    }
    let (xt, xs) = nice_ticks(x0, x1, 8);
    let (yt, ys) = match &chart.content {
        // A histogram counts: whole-number ticks only.
        Content::Histogram { .. } => count_ticks(y0, y1, 6),
        Content::Lines(_) => nice_ticks(y0, y1, 6),
    };
    let y_labels: Vec<String> = yt.iter().map(|t| tick_text(*t, ys)).collect();
    let left = left_margin(y_labels.iter().map(String::as_str));
    let (px0, py0, pw) = (x + left, y + TOP, w - left - RIGHT);
    let sx = |v: f64| px0 + (v - x0) / (x1 - x0) * pw;
    let sy = |v: f64| py0 + ph - (v - y0) / (y1 - y0) * ph;
    let size = |s: f64| px(s);
    let (title_px, label_px, tick_px, legend_px) = (size(TITLE_PX), size(LABEL_PX), size(TICK_PX), size(LEGEND_PX));

    svg.open_group(&[("class", "panel")]);
    svg.text(
        px0,
        y + 26.0,
        &chart.title,
        &[("class", "title"), ("font-size", &title_px), ("font-weight", "600")],
    );
    // Grid lines and ticks.
    let axis = hex(BLACK);
    let grid = hex(LIGHT_GREY);
    for t in &xt {
        let tx = sx(*t);
        svg.line((tx, py0), (tx, py0 + ph), &[("stroke", &grid), ("stroke-width", "1")]);
        svg.line(
            (tx, py0 + ph),
            (tx, py0 + ph + 6.0),
            &[("stroke", &axis), ("stroke-width", "1")],
        );
        svg.text(
            tx,
            py0 + ph + 22.0,
            &tick_text(*t, xs),
            &[("class", "tick-x"), ("font-size", &tick_px), ("text-anchor", "middle")],
        );
    }
    for (t, label) in yt.iter().zip(&y_labels) {
        let ty = sy(*t);
        svg.line((px0, ty), (px0 + pw, ty), &[("stroke", &grid), ("stroke-width", "1")]);
        svg.line((px0 - 6.0, ty), (px0, ty), &[("stroke", &axis), ("stroke-width", "1")]);
        svg.text(
            px0 - 10.0,
            ty + 0.35 * TICK_PX,
            label,
            &[("class", "tick-y"), ("font-size", &tick_px), ("text-anchor", "end")],
        );
    }
    if y0 < 0.0 && y1 > 0.0 {
        let zy = sy(0.0);
        svg.line(
            (px0, zy),
            (px0 + pw, zy),
            &[("stroke", &hex(GREY)), ("stroke-width", "1")],
        );
    }
    svg.text(
        px0 + pw / 2.0,
        py0 + ph + 50.0,
        &chart.x_label,
        &[
            ("class", "x-label"),
            ("font-size", &label_px),
            ("text-anchor", "middle"),
        ],
    );
    let (lx, ly) = (x + 8.0 + LABEL_PX, py0 + ph / 2.0);
    let rotate = format!("rotate(-90 {} {})", px(lx), px(ly));
    svg.text(
        lx,
        ly,
        &chart.y_label,
        &[
            ("class", "y-label"),
            ("font-size", &label_px),
            ("text-anchor", "middle"),
            ("transform", &rotate),
        ],
    );

    // Data.
    let mut legend: Vec<LegendEntry<'_>> = Vec::new();
    match &chart.content {
        Content::Lines(series) => {
            for s in series {
                let colour = hex(s.color);
                let d = path_data(s.points.iter().map(|&(vx, vy)| {
                    if vx.is_finite() && vy.is_finite() {
                        (sx(vx), sy(vy))
                    } else {
                        (f64::NAN, f64::NAN)
                    }
                }));
                let mut attrs: Vec<(&str, &str)> = vec![
                    ("class", "series"),
                    ("d", &d),
                    ("fill", "none"),
                    ("stroke", &colour),
                    ("stroke-width", "2.5"),
                    ("stroke-linejoin", "round"),
                ];
                if s.dashed {
                    attrs.push(("stroke-dasharray", DASH));
                }
                svg.empty("path", &attrs);
                for &(vx, vy) in &s.points {
                    if vx.is_finite() && vy.is_finite() {
                        let (cx, cy) = (px(sx(vx)), px(sy(vy)));
                        svg.empty("circle", &[("cx", &cx), ("cy", &cy), ("r", "2.5"), ("fill", &colour)]);
                    }
                }
                legend.push(LegendEntry {
                    label: &s.label,
                    color: s.color,
                    dashed: s.dashed,
                    filled: false,
                });
            }
        }
        Content::Histogram { edges, bars } => {
            let bottom = sy(0.0);
            for b in bars {
                let colour = hex(b.color);
                // The step outline: up the left edge of the first bin,
                // along each bin's top, down the right edge of the last.
                let mut outline: Vec<(f64, f64)> = Vec::new();
                for (k, count) in b.counts.iter().enumerate() {
                    if k + 1 >= edges.len() {
                        break;
                    }
                    let (l, r, top) = (sx(edges[k]), sx(edges[k + 1]), sy(*count));
                    if outline.is_empty() {
                        outline.push((l, bottom));
                    }
                    outline.push((l, top));
                    outline.push((r, top));
                }
                if let Some(&(r, _)) = outline.last() {
                    outline.push((r, bottom));
                }
                let d = path_data(outline.iter().copied());
                let filled = if d.is_empty() { String::new() } else { format!("{d} Z") };
                svg.empty(
                    "path",
                    &[
                        ("d", &filled),
                        ("fill", &colour),
                        ("fill-opacity", "0.3"),
                        ("stroke", "none"),
                    ],
                );
                svg.empty(
                    "path",
                    &[
                        ("class", "series"),
                        ("d", &d),
                        ("fill", "none"),
                        ("stroke", &colour),
                        ("stroke-width", "2"),
                    ],
                );
                legend.push(LegendEntry {
                    label: &b.label,
                    color: b.color,
                    dashed: false,
                    filled: true,
                });
            }
        }
    }
    svg.rect(
        px0,
        py0,
        pw,
        ph,
        &[
            ("class", "plot-area"),
            ("fill", "none"),
            ("stroke", &axis),
            ("stroke-width", "1"),
        ],
    );

    // Legend and notes, top right inside the plot.
    let rows = legend.len() + chart.notes.len();
    if rows > 0 {
        let text_w = legend
            .iter()
            .map(|l| text_width(l.label, LEGEND_PX) + 38.0)
            .chain(chart.notes.iter().map(|n| text_width(n, LEGEND_PX)))
            .fold(0.0, f64::max);
        let (bw, bh) = (text_w + 20.0, rows as f64 * ROW_PX + 10.0);
        let (bx, by) = (px0 + pw - bw - 8.0, py0 + 8.0);
        svg.open_group(&[("class", "legend")]);
        svg.rect(
            bx,
            by,
            bw,
            bh,
            &[
                ("fill", "#ffffff"),
                ("fill-opacity", "0.85"),
                ("stroke", &hex(GREY)),
                ("stroke-width", "1"),
            ],
        );
        for (k, e) in legend.iter().enumerate() {
            let mid = by + 5.0 + (k as f64 + 0.5) * ROW_PX;
            let colour = hex(e.color);
            if e.filled {
                svg.rect(
                    bx + 10.0,
                    mid - 7.0,
                    28.0,
                    14.0,
                    &[
                        ("fill", &colour),
                        ("fill-opacity", "0.3"),
                        ("stroke", &colour),
                        ("stroke-width", "2"),
                    ],
                );
            } else {
                let mut attrs: Vec<(&str, &str)> = vec![("stroke", &colour), ("stroke-width", "2.5")];
                if e.dashed {
                    attrs.push(("stroke-dasharray", DASH));
                }
                svg.line((bx + 10.0, mid), (bx + 38.0, mid), &attrs);
            }
            svg.text(
                bx + 48.0,
                mid + 0.35 * LEGEND_PX,
                e.label,
                &[("class", "legend-label"), ("font-size", &legend_px)],
            );
        }
        for (k, note) in chart.notes.iter().enumerate() {
            let mid = by + 5.0 + ((legend.len() + k) as f64 + 0.5) * ROW_PX;
            svg.text(
                bx + 10.0,
                mid + 0.35 * LEGEND_PX,
                note,
                &[("class", "note"), ("font-size", &legend_px)],
            );
        }
        svg.close_group();
    }
    svg.close_group();
}

/// `charts` one above the other, each `width` × `panel_h` px, as one SVG
/// document titled `title` (stacked, so that each keeps its full width in a
/// page and its text its size).
pub(crate) fn charts_svg(title: &str, charts: &[&Chart], width: u32, panel_h: u32) -> String {
    let height = panel_h.saturating_mul(charts.len().max(1) as u32);
    let mut svg = Svg::new(width, height, title);
    for (k, chart) in charts.iter().enumerate() {
        let y = f64::from(panel_h) * k as f64;
        draw_chart(&mut svg, (0.0, y, f64::from(width), f64::from(panel_h)), chart);
    }
    svg.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        let (t, s) = nice_ticks(-0.033, 0.041, 6);
        assert_eq!(s, 0.02);
        assert_eq!(t.len(), 4);
        assert_eq!(tick_label(-0.02, s), "-0.02");
        assert_eq!(tick_text(-0.02, s), "\u{2212}0.02");
        // Counts take whole-number ticks: 0, 1 on an axis to 1.38.
        assert_eq!(count_ticks(0.0, 1.38, 6), (vec![0.0, 1.0], 1.0));
        assert_eq!(count_ticks(0.0, 60.0, 6).1, 10.0);
        // Short labels keep the usual margin; long ones push the plot right
        // of the rotated y label instead of under it.
        assert_eq!(left_margin(["0.05"].into_iter()), LEFT);
        let long = "\u{2212}0.00125";
        assert!(left_margin([long].into_iter()) >= 8.0 + LABEL_PX + text_width(long, TICK_PX));
        assert_eq!(tick_label(-1e-17, s), "0.00");
        let (_, s) = nice_ticks(0.0, 1.0, 4);
        assert_eq!(tick_label(0.25, s), "0.25");
        assert_eq!(tick_label(12.0, 5.0), "12");
    }

    const RED: Rgb = [200, 40, 30];
    const BLUE: Rgb = [30, 80, 200];

    fn lines_chart() -> Chart {
        let wave: Vec<(f64, f64)> = (0..21).map(|k| (k as f64 - 10.0, 0.01 * (k as f64).sin())).collect();
        let mut broken = wave.iter().map(|&(x, y)| (x, 0.5 * y)).collect::<Vec<_>>();
        broken[7].1 = f64::NAN;
        Chart {
            title: "Depth σ per cell <a> & b".into(),
            x_label: "Cell area (m²)".into(),
            y_label: "σ (m)".into(),
            content: Content::Lines(vec![
                Series {
                    label: "Before, mean".into(),
                    color: RED,
                    dashed: false,
                    points: wave,
                },
                Series {
                    label: "After, RMS".into(),
                    color: BLUE,
                    dashed: true,
                    points: broken,
                },
            ]),
            notes: vec!["σ before < 1 m & more".into()],
        }
    }

    fn histogram_chart() -> Chart {
        Chart {
            title: "Residuals".into(),
            x_label: "Residual (m)".into(),
            y_label: "Soundings per bin".into(),
            content: Content::Histogram {
                edges: vec![-0.2, -0.1, 0.0, 0.1, 0.2],
                bars: vec![
                    Bars {
                        label: "Before".into(),
                        color: RED,
                        counts: vec![3.0, 10.0, 12.0, 2.0],
                    },
                    Bars {
                        label: "After".into(),
                        color: BLUE,
                        counts: vec![0.0, 15.0, 14.0, 1.0],
                    },
                ],
            },
            notes: vec![],
        }
    }

    fn attr(node: roxmltree::Node<'_, '_>, name: &str) -> f64 {
        node.attribute(name)
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{name} of {node:?}"))
    }

    /// The SVG parses as XML: an `<svg>` with its viewBox, every label as
    /// text exactly as given (σ, m², and `<`, `&` escaped in the bytes),
    /// one path per series, the dashed one dashed, a gap where y is NaN.
    #[test]
    fn the_svg_is_well_formed_and_says_what_it_was_given() {
        let chart = lines_chart();
        let doc_text = charts_svg("Two panels", &[&chart, &histogram_chart()], 700, 450);
        assert!(doc_text.contains("&lt;a&gt; &amp; b"), "raw text is escaped");
        let doc = roxmltree::Document::parse(&doc_text).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
        assert_eq!(root.attribute("viewBox"), Some("0 0 700 900"));
        let texts: Vec<(String, String)> = root
            .descendants()
            .filter(|n| n.has_tag_name("text"))
            .map(|n| {
                (
                    n.attribute("class").unwrap_or("").to_string(),
                    n.text().unwrap_or("").to_string(),
                )
            })
            .collect();
        let has = |class: &str, text: &str| texts.iter().any(|(c, t)| c == class && t == text);
        assert!(has("title", "Depth σ per cell <a> & b"), "{texts:?}");
        assert!(has("x-label", "Cell area (m²)"));
        assert!(has("y-label", "σ (m)"));
        assert!(has("legend-label", "Before, mean") && has("legend-label", "After, RMS"));
        assert!(has("note", "σ before < 1 m & more"));
        assert!(has("title", "Residuals") && has("y-label", "Soundings per bin"));
        // Negative ticks with a true minus sign.
        assert!(texts.iter().any(|(c, t)| c == "tick-x" && t.starts_with('\u{2212}')));

        let panels: Vec<_> = root.children().filter(|n| n.has_tag_name("g")).collect();
        assert_eq!(panels.len(), 2);
        fn series<'a, 'i>(panel: roxmltree::Node<'a, 'i>) -> Vec<roxmltree::Node<'a, 'i>> {
            panel
                .descendants()
                .filter(|n| n.has_tag_name("path") && n.attribute("class") == Some("series"))
                .collect()
        }
        let lines = series(panels[0]);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].attribute("stroke"), Some("#c8281e"));
        assert_eq!(lines[0].attribute("stroke-dasharray"), None);
        assert_eq!(lines[1].attribute("stroke"), Some("#1e50c8"));
        assert_eq!(lines[1].attribute("stroke-dasharray"), Some("8 5"));
        let moves = |n: roxmltree::Node<'_, '_>| n.attribute("d").unwrap_or("").matches('M').count();
        assert_eq!(moves(lines[0]), 1);
        assert_eq!(moves(lines[1]), 2, "the NaN breaks the line");
        // A dot per finite point: 21 + 20.
        assert_eq!(panels[0].descendants().filter(|n| n.has_tag_name("circle")).count(), 41);
        let bars = series(panels[1]);
        assert_eq!(bars.len(), 2);
        assert!(bars.iter().all(|b| b.attribute("stroke-dasharray").is_none()));
    }

    /// Every tick label lies along the plot area's edge and within it.
    #[test]
    fn ticks_are_inside_the_plot_area() {
        for chart in [lines_chart(), histogram_chart()] {
            let text = charts_svg("one", &[&chart], 800, 500);
            let doc = roxmltree::Document::parse(&text).expect("XML");
            let plot = doc
                .descendants()
                .find(|n| n.attribute("class") == Some("plot-area"))
                .expect("plot area");
            let (x, y, w, h) = (
                attr(plot, "x"),
                attr(plot, "y"),
                attr(plot, "width"),
                attr(plot, "height"),
            );
            assert!(w > 400.0 && h > 300.0, "{w} × {h}");
            let ticks = |class: &str| -> Vec<roxmltree::Node<'_, '_>> {
                doc.descendants()
                    .filter(|n| n.attribute("class") == Some(class))
                    .collect()
            };
            let (xt, yt) = (ticks("tick-x"), ticks("tick-y"));
            assert!(xt.len() >= 3 && yt.len() >= 3, "{} x, {} y ticks", xt.len(), yt.len());
            for t in &xt {
                let tx = attr(*t, "x");
                assert!(
                    tx >= x - 0.05 && tx <= x + w + 0.05,
                    "x tick at {tx} outside {x}..{}",
                    x + w
                );
                assert!(attr(*t, "y") > y + h, "under the plot");
            }
            for t in &yt {
                // The label's baseline is 0.35 em below the tick.
                let ty = attr(*t, "y") - 0.35 * TICK_PX;
                assert!(
                    ty >= y - 0.05 && ty <= y + h + 0.05,
                    "y tick at {ty} outside {y}..{}",
                    y + h
                );
                assert!(attr(*t, "x") < x, "left of the plot");
            }
        }
    }

    /// The same chart gives the same bytes; a changed value changes them.
    #[test]
    fn the_bytes_are_deterministic() {
        let a = charts_svg("t", &[&lines_chart()], 800, 500);
        assert_eq!(a, charts_svg("t", &[&lines_chart()], 800, 500));
        let mut other = lines_chart();
        if let Content::Lines(s) = &mut other.content {
            s[0].points[3].1 += 0.004;
        }
        assert_ne!(a, charts_svg("t", &[&other], 800, 500));
    }

    /// Empty or degenerate input still makes a document, no panic.
    #[test]
    fn degenerate_charts_still_draw() {
        let empty = Chart {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            content: Content::Lines(vec![Series {
                label: "nothing".into(),
                color: RED,
                dashed: false,
                points: vec![(f64::NAN, 1.0), (2.0, f64::INFINITY)],
            }]),
            notes: vec![],
        };
        let hist = Chart {
            content: Content::Histogram {
                edges: vec![],
                bars: vec![],
            },
            ..empty.clone()
        };
        for c in [empty, hist] {
            let text = charts_svg("t", &[&c], 300, 200);
            roxmltree::Document::parse(&text).expect("XML");
        }
    }
}
