//! Line charts and overlaid histograms drawn with the built-in font.

use crate::canvas::{BLACK, Canvas, GREY, LIGHT_GREY, Rgb, WHITE, text_height, text_px};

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

const LEFT: i64 = 96;
const BOTTOM: i64 = 58;
const TOP: i64 = 34;
const RIGHT: i64 = 16;

/// The distance from a chart's left edge to its plot: room for the vertical
/// y label (at 6 px) and, right of it, the widest y tick label.
fn left_margin(y_tick_labels: impl Iterator<Item = String>) -> i64 {
    let widest = y_tick_labels.map(|l| text_px(&l, 2)).max().unwrap_or(0) as i64;
    LEFT.max(6 + text_height(2) as i64 + 8 + widest + 10)
}

/// Draws `chart` into the rectangle (x, y, w, h) of `c`.
pub(crate) fn draw_chart(c: &mut Canvas, x: i64, y: i64, w: i64, h: i64, chart: &Chart) {
    c.fill_rect(x, y, w, h, WHITE);
    let ph = h - TOP - BOTTOM;
    let ((x0, x1), (y0, mut y1)) = data_range(&chart.content);
    // Room above the data for the legend, so it hides none of it.
    let entries = match &chart.content {
        Content::Lines(s) => s.len(),
        Content::Histogram { bars, .. } => bars.len(),
    } + chart.notes.len();
    if entries > 0 && ph > 0 {
        let frac = ((entries as i64 * 22 + 26) as f64 / ph as f64).min(0.6);
        y1 = y0 + (y1 - y0) / (1.0 - frac);
    }
    // Grid and ticks; the plot starts right of the widest y tick label and
    // the vertical y label.
    let (xt, xs) = nice_ticks(x0, x1, 8);
    let (yt, ys) = match &chart.content {
        // A histogram counts: whole-number ticks only.
        Content::Histogram { .. } => count_ticks(y0, y1, 6),
        Content::Lines(_) => nice_ticks(y0, y1, 6),
    };
    let left = left_margin(yt.iter().map(|t| tick_label(*t, ys)));
    let (px, py, pw) = (x + left, y + TOP, w - left - RIGHT);
    c.text(px, y + 8, &chart.title, 2, BLACK);
    let sx = |v: f64| px as f64 + (v - x0) / (x1 - x0) * pw as f64;
    let sy = |v: f64| (py + ph) as f64 - (v - y0) / (y1 - y0) * ph as f64;
    for t in &xt {
        let tx = sx(*t).round() as i64;
        c.fill_rect(tx, py, 1, ph, LIGHT_GREY);
        c.fill_rect(tx, py + ph, 1, 6, BLACK);
        c.text_centred(tx, py + ph + 10, &tick_label(*t, xs), 2, BLACK);
    }
    for t in &yt {
        let ty = sy(*t).round() as i64;
        c.fill_rect(px, ty, pw, 1, LIGHT_GREY);
        c.fill_rect(px - 6, ty, 6, 1, BLACK);
        c.text_right(px - 10, ty - 7, &tick_label(*t, ys), 2, BLACK);
    }
    if y0 < 0.0 && y1 > 0.0 {
        c.fill_rect(px, sy(0.0).round() as i64, pw, 1, GREY);
    }
    c.text_centred(px + pw / 2, py + ph + 34, &chart.x_label, 2, BLACK);
    c.text_vertical(x + 6, py + ph / 2, &chart.y_label, 2, BLACK);
    // Data.
    let mut legend: Vec<(String, Rgb, bool, bool)> = Vec::new();
    match &chart.content {
        Content::Lines(series) => {
            for s in series {
                let mut prev: Option<(f64, f64)> = None;
                let mut phase = 0.0;
                let dash = s.dashed.then_some((8.0, 5.0));
                for (vx, vy) in &s.points {
                    if !(vx.is_finite() && vy.is_finite()) {
                        prev = None;
                        continue;
                    }
                    let p = (sx(*vx), sy(*vy));
                    if let Some(q) = prev {
                        phase = c.line(q, p, s.color, 2.5, dash, phase);
                    }
                    c.fill_rect(p.0 as i64 - 2, p.1 as i64 - 2, 5, 5, s.color);
                    prev = Some(p);
                }
                legend.push((s.label.clone(), s.color, s.dashed, false));
            }
        }
        Content::Histogram { edges, bars } => {
            for b in bars {
                let mut last_top: Option<f64> = None;
                for (k, count) in b.counts.iter().enumerate() {
                    if k + 1 >= edges.len() {
                        break;
                    }
                    let (l, r) = (sx(edges[k]), sx(edges[k + 1]));
                    let top = sy(*count);
                    let bottom = sy(0.0);
                    c.blend_rect(
                        l.round() as i64,
                        top.round() as i64,
                        (r.round() - l.round()).max(1.0) as i64,
                        (bottom - top).round() as i64,
                        b.color,
                        0.3,
                    );
                    // Step outline.
                    let from = last_top.unwrap_or(bottom);
                    c.line((l, from), (l, top), b.color, 2.0, None, 0.0);
                    c.line((l, top), (r, top), b.color, 2.0, None, 0.0);
                    last_top = Some(top);
                }
                if let (Some(t), Some(e)) = (last_top, edges.last()) {
                    let r = sx(*e);
                    c.line((r, t), (r, sy(0.0)), b.color, 2.0, None, 0.0);
                }
                legend.push((b.label.clone(), b.color, false, true));
            }
        }
    }
    c.rect(px, py, pw, ph + 1, BLACK);
    // Legend, top right inside the plot.
    let rows = legend.len() + chart.notes.len();
    if rows > 0 {
        let text_w = legend
            .iter()
            .map(|l| text_px(&l.0, 2) + 40)
            .chain(chart.notes.iter().map(|n| text_px(n, 2)))
            .max()
            .unwrap_or(0) as i64;
        let (bw, bh) = (text_w + 20, rows as i64 * 22 + 10);
        let (bx, by) = (px + pw - bw - 8, py + 8);
        c.blend_rect(bx, by, bw, bh, WHITE, 0.85);
        c.rect(bx, by, bw, bh, GREY);
        for (k, (label, color, dashed, filled)) in legend.iter().enumerate() {
            let ly = by + 8 + k as i64 * 22;
            if *filled {
                c.blend_rect(bx + 10, ly, 28, 14, *color, 0.3);
                c.rect(bx + 10, ly, 28, 14, *color);
            } else {
                let dash = dashed.then_some((8.0, 5.0));
                c.line(
                    ((bx + 10) as f64, (ly + 7) as f64),
                    ((bx + 38) as f64, (ly + 7) as f64),
                    *color,
                    2.5,
                    dash,
                    0.0,
                );
            }
            c.text(bx + 48, ly, label, 2, BLACK);
        }
        for (k, note) in chart.notes.iter().enumerate() {
            let ly = by + 8 + (legend.len() + k) as i64 * 22;
            c.text(bx + 10, ly, note, 2, BLACK);
        }
    }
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
        // Counts take whole-number ticks: 0, 1 on an axis to 1.38.
        assert_eq!(count_ticks(0.0, 1.38, 6), (vec![0.0, 1.0], 1.0));
        assert_eq!(count_ticks(0.0, 60.0, 6).1, 10.0);
        // Short labels keep the usual margin; long ones push the plot right
        // of the vertical y label instead of under it.
        assert_eq!(left_margin(["0.05".to_string()].into_iter()), LEFT);
        let long = "-0.0125".to_string();
        assert!(left_margin([long.clone()].into_iter()) >= 6 + text_height(2) as i64 + text_px(&long, 2) as i64);
        assert_eq!(tick_label(-1e-17, s), "0.00");
        let (_, s) = nice_ticks(0.0, 1.0, 4);
        assert_eq!(tick_label(0.25, s), "0.25");
        assert_eq!(tick_label(12.0, 5.0), "12");
    }
}
