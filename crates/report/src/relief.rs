//! Shaded relief: a hillshade with a low sun multiplied onto a depth colour
//! ramp, with a scale bar, a north arrow and a colour legend.

use crate::ReportError;
use crate::canvas::{BLACK, Canvas, GREY, Rgb, WHITE, text_height, text_px};
use crate::grid::{Grid, GridFrame};
use serde::{Deserialize, Serialize};

/// How a shaded relief is drawn. Both maps of a comparison use one style,
/// so their colours and shading compare.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReliefStyle {
    /// Direction the sun shines from, degrees clockwise from north.
    /// Across the track (heading ± 90°) shows across-track ribs best.
    pub sun_azimuth_deg: f64,
    /// Sun elevation above the horizon, degrees (low, 20–30°, exaggerates
    /// small slopes).
    pub sun_elevation_deg: f64,
    /// Vertical exaggeration of the depths before shading.
    pub vertical_exaggeration: f64,
    /// Depths of the two ends of the colour ramp (shallow, deep), m.
    pub depth_range_m: (f64, f64),
    /// Image pixels per grid cell.
    pub pixels_per_cell: usize,
    /// Radius in cells of the mean filter applied to the depths before
    /// the gradients of the hillshade (0: none). Sounding noise is
    /// suppressed; features longer than a few cells, such as wobble ribs,
    /// are kept. The colours use the unsmoothed grid.
    pub shade_smoothing_cells: usize,
}

impl ReliefStyle {
    /// A style for `grids`: sun from starboard across the track of
    /// `heading_rad` at 25°, a 3×3 mean before shading, the vertical
    /// exaggeration of [`auto_vertical_exaggeration`], colour limits the
    /// 1st and 99th percentiles of all grids' depths, and pixels per cell
    /// so the larger side is about 700 px (1 to `MAX_PIXELS_PER_CELL`, 40).
    pub fn for_grids(grids: &[&Grid], heading_rad: f64) -> Self {
        let mut depths: Vec<f64> = grids
            .iter()
            .flat_map(|g| g.values.iter().copied())
            .filter(|v| v.is_finite())
            .collect();
        depths.sort_by(f64::total_cmp);
        let pick = |q: f64| -> f64 {
            if depths.is_empty() {
                0.0
            } else {
                depths[((depths.len() - 1) as f64 * q).round() as usize]
            }
        };
        let (mut lo, mut hi) = (pick(0.01), pick(0.99));
        if !(hi - lo > 1e-3) {
            lo -= 0.05;
            hi += 0.05;
        }
        let side = grids.iter().map(|g| g.nx().max(g.ny())).max().unwrap_or(1).max(1);
        let sun_azimuth_deg = (heading_rad.to_degrees() + 90.0).rem_euclid(360.0);
        Self {
            sun_azimuth_deg,
            sun_elevation_deg: 25.0,
            vertical_exaggeration: auto_vertical_exaggeration(grids, sun_azimuth_deg, 1),
            depth_range_m: (lo, hi),
            // About 700 pixels along the longer side; a short line (a
            // vendor sample file of a few pings) gets large cells rather
            // than a map the size of its title.
            pixels_per_cell: (700 / side).clamp(1, MAX_PIXELS_PER_CELL),
            shade_smoothing_cells: 1,
        }
    }
}

/// Slope (rise over run) that the 95th percentile of the seabed slopes
/// towards the sun is exaggerated to by [`auto_vertical_exaggeration`]
/// (about 11°).
pub const AUTO_EXAGGERATED_SLOPE: f64 = 0.2;
/// Range of [`auto_vertical_exaggeration`].
pub const AUTO_EXAGGERATION_RANGE: (f64, f64) = (1.0, 100.0);

/// A vertical exaggeration that makes the 95th percentile of |slope
/// towards the sun| (over all `grids`, after the mean filter of
/// `smoothing_cells`) [`AUTO_EXAGGERATED_SLOPE`], within
/// [`AUTO_EXAGGERATION_RANGE`]: strong on a flat seabed, where wobble
/// slopes are a few thousandths, mild on sand waves, so neither is
/// invisible nor saturated. Rounded to two significant digits.
pub fn auto_vertical_exaggeration(grids: &[&Grid], sun_azimuth_deg: f64, smoothing_cells: usize) -> f64 {
    let mut slopes = Vec::new();
    for g in grids {
        let (nx, ny) = (g.nx(), g.ny());
        let v = smooth(&fill_holes(g), nx, ny, smoothing_cells);
        let a = sun_azimuth_deg.to_radians() - frame_bearing(&g.geometry.frame);
        let (sx, sy) = (a.sin(), a.cos());
        let cell = g.geometry.cell_m;
        for j in 1..ny.saturating_sub(1) {
            for i in 1..nx.saturating_sub(1) {
                let dx = (v[j * nx + i + 1] - v[j * nx + i - 1]) / (2.0 * cell);
                let dy = (v[(j + 1) * nx + i] - v[(j - 1) * nx + i]) / (2.0 * cell);
                let s = (dx * sx + dy * sy).abs();
                if s.is_finite() {
                    slopes.push(s);
                }
            }
        }
    }
    let (lo, hi) = AUTO_EXAGGERATION_RANGE;
    if slopes.is_empty() {
        return lo;
    }
    slopes.sort_by(f64::total_cmp);
    let p95 = slopes[(slopes.len() - 1) * 95 / 100];
    let ve = if p95 > 0.0 { AUTO_EXAGGERATED_SLOPE / p95 } else { hi };
    let ve = ve.clamp(lo, hi);
    let p = 10f64.powf(ve.log10().floor() - 1.0);
    (ve / p).round() * p
}

/// A vertical exaggeration as shown: one decimal below 10, none above.
pub(crate) fn format_exaggeration(v: f64) -> String {
    if v < 10.0 { format!("{v:.1}") } else { format!("{v:.0}") }
}

/// Bearing of the grid's y axis, rad from north.
pub(crate) fn frame_bearing(frame: &GridFrame) -> f64 {
    match *frame {
        GridFrame::EastNorth => 0.0,
        GridFrame::Track { heading_rad } => heading_rad,
    }
}

/// Fills empty cells with at least 5 filled neighbours (of 8) by their
/// mean: single missing cells inside the swath, not its edges.
pub(crate) fn fill_holes(grid: &Grid) -> Vec<f64> {
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut out = grid.values.clone();
    for j in 0..ny {
        for i in 0..nx {
            if grid.get(i, j).is_finite() {
                continue;
            }
            let (mut s, mut n) = (0.0, 0);
            for dj in -1i64..=1 {
                for di in -1i64..=1 {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    if (di, dj) == (0, 0) || a < 0 || b < 0 {
                        continue;
                    }
                    let v = grid.get(a as usize, b as usize);
                    if v.is_finite() {
                        s += v;
                        n += 1;
                    }
                }
            }
            if n >= 5 {
                out[j * nx + i] = s / n as f64;
            }
        }
    }
    out
}

/// Mean of the filled cells within `radius` cells (a square window) of each
/// filled cell; empty cells stay NaN.
pub(crate) fn smooth(values: &[f64], nx: usize, ny: usize, radius: usize) -> Vec<f64> {
    if radius == 0 {
        return values.to_vec();
    }
    let r = radius as i64;
    let mut out = vec![f64::NAN; values.len()];
    for j in 0..ny as i64 {
        for i in 0..nx as i64 {
            if !values[(j as usize) * nx + i as usize].is_finite() {
                continue;
            }
            let (mut s, mut n) = (0.0, 0);
            for b in (j - r).max(0)..=(j + r).min(ny as i64 - 1) {
                for a in (i - r).max(0)..=(i + r).min(nx as i64 - 1) {
                    let v = values[b as usize * nx + a as usize];
                    if v.is_finite() {
                        s += v;
                        n += 1;
                    }
                }
            }
            out[j as usize * nx + i as usize] = s / n as f64;
        }
    }
    out
}

/// Hillshade of `grid` (after filling single holes and a mean filter of
/// `smoothing_cells` radius): the cosine of the angle between the surface
/// normal and the sun, in [0, 1]; a flat cell gives sin(elevation). Depths
/// are exaggerated by `vertical_exaggeration`; gradients by Horn's 3×3
/// operator where all neighbours are filled, central or one-sided
/// differences otherwise. NaN for empty cells.
pub fn hillshade(
    grid: &Grid,
    sun_azimuth_deg: f64,
    sun_elevation_deg: f64,
    vertical_exaggeration: f64,
    smoothing_cells: usize,
) -> Vec<f64> {
    let values = smooth(&fill_holes(grid), grid.nx(), grid.ny(), smoothing_cells);
    let (nx, ny) = (grid.nx(), grid.ny());
    let cell = grid.geometry.cell_m;
    let at = |i: i64, j: i64| -> f64 {
        if i < 0 || j < 0 || i as usize >= nx || j as usize >= ny {
            f64::NAN
        } else {
            values[j as usize * nx + i as usize]
        }
    };
    let a = sun_azimuth_deg.to_radians() - frame_bearing(&grid.geometry.frame);
    let e = sun_elevation_deg.to_radians();
    let sun = [a.sin() * e.cos(), a.cos() * e.cos(), e.sin()];
    let ve = vertical_exaggeration;
    let mut out = vec![f64::NAN; nx * ny];
    for j in 0..ny as i64 {
        for i in 0..nx as i64 {
            let z = at(i, j);
            if !z.is_finite() {
                continue;
            }
            let n: [f64; 9] = [
                at(i - 1, j + 1),
                at(i, j + 1),
                at(i + 1, j + 1),
                at(i - 1, j),
                z,
                at(i + 1, j),
                at(i - 1, j - 1),
                at(i, j - 1),
                at(i + 1, j - 1),
            ];
            let (dzdx, dzdy) = if n.iter().all(|v| v.is_finite()) {
                (
                    ((n[2] + 2.0 * n[5] + n[8]) - (n[0] + 2.0 * n[3] + n[6])) / (8.0 * cell),
                    ((n[0] + 2.0 * n[1] + n[2]) - (n[6] + 2.0 * n[7] + n[8])) / (8.0 * cell),
                )
            } else {
                (difference(n[3], z, n[5], cell), difference(n[7], z, n[1], cell))
            };
            // Elevation is −depth: the normal of h = −ve·z is (ve·∂z/∂x, ve·∂z/∂y, 1).
            let (gx, gy) = (ve * dzdx, ve * dzdy);
            let norm = (gx * gx + gy * gy + 1.0).sqrt();
            let shade = (gx * sun[0] + gy * sun[1] + sun[2]) / norm;
            out[j as usize * nx + i as usize] = shade.max(0.0);
        }
    }
    out
}

fn difference(before: f64, here: f64, after: f64, step: f64) -> f64 {
    match (before.is_finite(), after.is_finite()) {
        (true, true) => (after - before) / (2.0 * step),
        (true, false) => (here - before) / step,
        (false, true) => (after - here) / step,
        (false, false) => 0.0,
    }
}

const RAMP: [(f64, Rgb); 7] = [
    (0.0, [215, 48, 39]),
    (0.18, [252, 141, 89]),
    (0.36, [254, 224, 144]),
    (0.52, [200, 230, 160]),
    (0.68, [102, 194, 165]),
    (0.84, [50, 136, 189]),
    (1.0, [45, 60, 150]),
];

/// The colour of `depth_m` on the ramp from `shallow_m` (red) through
/// yellow and green to `deep_m` (dark blue); clamped at the ends.
pub fn depth_colour(depth_m: f64, shallow_m: f64, deep_m: f64) -> [u8; 3] {
    let t = if (deep_m - shallow_m).abs() > 0.0 {
        ((depth_m - shallow_m) / (deep_m - shallow_m)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let t = if t.is_finite() { t } else { 0.5 };
    for w in RAMP.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let f = (t - t0) / (t1 - t0);
            let mut c = [0u8; 3];
            for k in 0..3 {
                c[k] = (c0[k] as f64 + f * (c1[k] as f64 - c0[k] as f64)).round() as u8;
            }
            return c;
        }
    }
    RAMP[RAMP.len() - 1].1
}

/// Brightness multiplier for a hillshade value: a flat cell 0.85, a slope
/// facing the sun brighter, one facing away darker (clamped to 0.1–1.25).
fn brightness(shade: f64, sun_elevation_deg: f64) -> f64 {
    let flat = sun_elevation_deg.to_radians().sin().max(0.05);
    (0.85 * shade / flat).clamp(0.1, 1.25)
}

fn shaded_pixel(depth: f64, shade: f64, style: &ReliefStyle) -> Rgb {
    let c = depth_colour(depth, style.depth_range_m.0, style.depth_range_m.1);
    let b = brightness(shade, style.sun_elevation_deg);
    let mut out = [0u8; 3];
    for k in 0..3 {
        // Above 1 the colour moves towards white rather than saturating.
        let v = c[k] as f64;
        out[k] = if b <= 1.0 {
            (v * b).round() as u8
        } else {
            (v + (255.0 - v) * (b - 1.0) * 1.6).clamp(0.0, 255.0).round() as u8
        };
    }
    out
}

/// The map of one grid: one block of `pixels_per_cell`² pixels per cell,
/// top row = highest y; empty cells white.
fn map_canvas(grid: &Grid, style: &ReliefStyle) -> Canvas {
    let s = style.pixels_per_cell.max(1);
    let (nx, ny) = (grid.nx(), grid.ny());
    let depth = fill_holes(grid);
    let shade = hillshade(
        grid,
        style.sun_azimuth_deg,
        style.sun_elevation_deg,
        style.vertical_exaggeration,
        style.shade_smoothing_cells,
    );
    let mut c = Canvas::new(nx * s, ny * s, WHITE);
    for j in 0..ny {
        for i in 0..nx {
            let (z, h) = (depth[j * nx + i], shade[j * nx + i]);
            if !(z.is_finite() && h.is_finite()) {
                continue;
            }
            let px = shaded_pixel(z, h, style);
            let row = ny - 1 - j;
            c.fill_rect((i * s) as i64, (row * s) as i64, s as i64, s as i64, px);
        }
    }
    c
}

const MARGIN: usize = 12;
const TITLE_H: usize = 30;
/// Largest block of pixels drawn for one grid cell.
pub(crate) const MAX_PIXELS_PER_CELL: usize = 40;
/// Narrowest column a map is laid out in (room for its title and the
/// scale bar's labels), pixels.
const MIN_MAP_SLOT: usize = 240;
const LEGEND_W: usize = 140;
const FOOT_H: usize = 64;

/// A round length (1, 2 or 5 × 10ⁿ m) not above `max_m`.
fn round_length(max_m: f64) -> f64 {
    if !(max_m > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(max_m.log10().floor());
    for m in [5.0, 2.0, 1.0] {
        if m * p <= max_m {
            return m * p;
        }
    }
    p
}

fn format_length(m: f64) -> String {
    if m >= 1.0 {
        format!("{m:.0} m")
    } else {
        format!("{m} m")
    }
}

/// A scale bar at (x, y): alternating black and white halves of a round
/// length, ticks at 0, ½ and 1, labelled.
fn scale_bar(c: &mut Canvas, x: i64, y: i64, max_px: f64, px_per_m: f64) {
    let length = round_length(max_px / px_per_m);
    let w = (length * px_per_m).round() as i64;
    let h = 8;
    c.fill_rect(x, y, w / 2, h, BLACK);
    c.fill_rect(x + w / 2, y, w - w / 2, h, WHITE);
    c.rect(x, y, w, h, BLACK);
    for t in [0, w / 2, w - 1] {
        c.fill_rect(x + t, y - 4, 1, h + 8, BLACK);
    }
    let ty = y + h + 7;
    c.text_centred(x, ty, "0", 2, BLACK);
    c.text_centred(x + w / 2, ty, &format_depth_label(length / 2.0), 2, BLACK);
    c.text_centred(x + w, ty, &format_length(length), 2, BLACK);
}

fn format_depth_label(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else if (v * 10.0 - (v * 10.0).round()).abs() < 1e-9 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// A north arrow centred on (ax, ay) for a grid whose y axis points to
/// `bearing` (rad from north), labelled N at its tip.
pub(crate) fn north_arrow(c: &mut Canvas, ax: f64, ay: f64, bearing: f64) {
    // North in grid coordinates (x right, y up), then image (y down).
    let (dx, dy) = (-bearing.sin(), -bearing.cos());
    let len = 20.0;
    let tip = (ax + dx * len, ay + dy * len);
    let tail = (ax - dx * len, ay - dy * len);
    c.line(tail, tip, BLACK, 2.0, None, 0.0);
    let (px, py) = (-dy, dx);
    for side in [1.0, -1.0] {
        c.line(
            tip,
            (tip.0 - dx * 9.0 + side * px * 6.0, tip.1 - dy * 9.0 + side * py * 6.0),
            BLACK,
            2.0,
            None,
            0.0,
        );
    }
    c.text_centred(
        (tip.0 + dx * 13.0) as i64,
        (tip.1 + dy * 13.0) as i64 - 7,
        "N",
        2,
        BLACK,
    );
}

/// Colour legend, north arrow and sun note in a column at (x, y) of
/// height `h`.
fn legend(c: &mut Canvas, x: i64, y: i64, h: i64, frame: &GridFrame, style: &ReliefStyle) {
    c.text(x, y, "DEPTH (m)", 2, BLACK);
    let bar_top = y + 26;
    let bar_h = (h - 190).clamp(60, 300);
    let (lo, hi) = style.depth_range_m;
    for k in 0..bar_h {
        let t = k as f64 / (bar_h - 1).max(1) as f64;
        let col = depth_colour(lo + t * (hi - lo), lo, hi);
        c.fill_rect(x, bar_top + k, 20, 1, col);
    }
    c.rect(x - 1, bar_top - 1, 22, bar_h + 2, BLACK);
    let decimals = if hi - lo < 0.5 {
        3
    } else if hi - lo < 5.0 {
        2
    } else {
        1
    };
    for (t, v) in [(0.0, lo), (0.5, 0.5 * (lo + hi)), (1.0, hi)] {
        let yy = bar_top + (t * (bar_h - 1) as f64).round() as i64;
        c.fill_rect(x + 21, yy, 5, 1, BLACK);
        c.text(x + 30, yy - 7, &format!("{v:.decimals$}"), 2, BLACK);
    }
    // North arrow.
    let ax = x as f64 + 30.0;
    let ay = (bar_top + bar_h + 60) as f64;
    let bearing = frame_bearing(frame);
    north_arrow(c, ax, ay, bearing);
    // Sun: a disc on the side the light comes from, a ray to the centre.
    let sc = (x as f64 + 30.0, ay + 70.0);
    let sa = style.sun_azimuth_deg.to_radians() - bearing;
    let (sdx, sdy) = (sa.sin(), -sa.cos());
    let disc = (sc.0 + sdx * 20.0, sc.1 + sdy * 20.0);
    const SUN: Rgb = [235, 165, 0];
    c.line(disc, sc, SUN, 2.0, Some((4.0, 3.0)), 0.0);
    for yy in -5i64..=5 {
        for xx in -5i64..=5 {
            if xx * xx + yy * yy <= 25 {
                c.set(disc.0 as i64 + xx, disc.1 as i64 + yy, SUN);
            }
        }
    }
    c.fill_rect(sc.0 as i64 - 2, sc.1 as i64 - 2, 5, 5, BLACK);
    let ty = (sc.1 + 32.0) as i64;
    c.text(x, ty, &format!("SUN {:.0}°", style.sun_azimuth_deg), 2, BLACK);
    c.text(x, ty + 20, &format!("ELEV {:.0}°", style.sun_elevation_deg), 2, BLACK);
    c.text(
        x,
        ty + 40,
        &format!("VE {}×", format_exaggeration(style.vertical_exaggeration)),
        2,
        BLACK,
    );
}

/// Renders the shaded relief of one grid as a PNG: `title` above, a colour
/// legend, north arrow and sun direction on the right, a scale bar below.
pub fn render_relief_png(grid: &Grid, style: &ReliefStyle, title: &str) -> Result<Vec<u8>, ReportError> {
    render_maps(&[(grid, title)], style)?.to_png()
}

/// Renders grids side by side with one style (same colour limits, sun and
/// exaggeration) and one legend and scale bar, as a PNG.
pub fn render_relief_compare_png(grids: &[(&Grid, &str)], style: &ReliefStyle) -> Result<Vec<u8>, ReportError> {
    render_maps(grids, style)?.to_png()
}

fn render_maps(grids: &[(&Grid, &str)], style: &ReliefStyle) -> Result<Canvas, ReportError> {
    let Some((first, _)) = grids.first() else {
        return Err(ReportError::Input("no grid to draw".into()));
    };
    let maps: Vec<Canvas> = grids.iter().map(|(g, _)| map_canvas(g, style)).collect();
    let titles: Vec<&str> = grids.iter().map(|(_, t)| *t).collect();
    let frame = first.geometry.frame;
    Ok(layout_maps(
        &maps,
        &titles,
        first.geometry.cell_m,
        style.pixels_per_cell,
        &mut |c, x, y, h| legend(c, x, y, h, &frame, style),
    ))
}

/// Lays maps out side by side, each under its title, with one scale bar
/// (for `cell_m` cells of `pixels_per_cell` pixels) below and a legend
/// column on the right, drawn by `legend(canvas, x, y, height)`.
pub(crate) fn layout_maps(
    maps: &[Canvas],
    titles: &[&str],
    cell_m: f64,
    pixels_per_cell: usize,
    legend: &mut dyn FnMut(&mut Canvas, i64, i64, i64),
) -> Canvas {
    let count = maps.len().max(1);
    // Each map sits in a column at least as wide as its title.
    let title_w = titles.iter().map(|t| text_px(t, 2) + 16).max().unwrap_or(0);
    let map_w = maps
        .iter()
        .map(|m| m.width)
        .max()
        .unwrap_or(1)
        .max(title_w)
        .max(MIN_MAP_SLOT);
    let map_h = maps.iter().map(|m| m.height).max().unwrap_or(1);
    let gap = 24;
    let width = MARGIN * 2 + count * map_w + (count - 1) * gap + LEGEND_W;
    let height = (MARGIN + TITLE_H + map_h + FOOT_H).max(MARGIN + TITLE_H + 420);
    let mut c = Canvas::new(width, height, WHITE);
    for (k, (m, title)) in maps.iter().zip(titles).enumerate() {
        let x = (MARGIN + k * (map_w + gap)) as i64;
        let y = (MARGIN + TITLE_H) as i64;
        c.text(x, MARGIN as i64 + 4, title, 2, BLACK);
        c.blit(m, x, y);
        c.rect(x - 1, y - 1, m.width as i64 + 2, m.height as i64 + 2, GREY);
    }
    let px_per_m = pixels_per_cell.max(1) as f64 / cell_m;
    let bar_y = (MARGIN + TITLE_H + map_h + 18) as i64;
    scale_bar(
        &mut c,
        MARGIN as i64 + 8,
        bar_y,
        (map_w as f64 * 0.4).max(40.0),
        px_per_m,
    );
    let note = format!("CELL {} m", format_depth_label(cell_m));
    let right = (MARGIN + count * map_w + (count - 1) * gap) as i64;
    if (text_px(&note, 2) as i64) < right / 2 {
        c.text_right(right, bar_y + 15, &note, 2, GREY);
    }
    let lx = right + 18;
    legend(
        &mut c,
        lx,
        (MARGIN + TITLE_H) as i64,
        (map_h.max(420) - text_height(2)) as i64,
    );
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_ends_and_clamps() {
        assert_eq!(depth_colour(10.0, 10.0, 20.0), RAMP[0].1);
        assert_eq!(depth_colour(30.0, 10.0, 20.0), RAMP[6].1);
        assert_eq!(depth_colour(f64::NAN, 10.0, 20.0), depth_colour(15.0, 10.0, 20.0));
    }

    #[test]
    fn flat_grid_shades_as_sin_elevation() {
        let pts: Vec<[f64; 3]> = (0..100).map(|k| [(k / 10) as f64, (k % 10) as f64, 20.0]).collect();
        let g = Grid::covering(&pts, GridFrame::EastNorth, 1.0);
        let h = hillshade(&g, 90.0, 30.0, 10.0, 1);
        let finite: Vec<f64> = h.iter().copied().filter(|v| v.is_finite()).collect();
        assert!(!finite.is_empty());
        assert!(finite.iter().all(|v| (v - 0.5).abs() < 1e-9));
    }

    #[test]
    fn slope_facing_the_sun_is_brighter() {
        // Shallower to the east: the slope faces west, a western sun lights it.
        let pts: Vec<[f64; 3]> = (0..400)
            .map(|k| {
                let (n, e) = ((k / 20) as f64, (k % 20) as f64);
                [n, e, 20.0 - 0.01 * e]
            })
            .collect();
        let g = Grid::covering(&pts, GridFrame::EastNorth, 1.0);
        let east = hillshade(&g, 90.0, 25.0, 10.0, 0);
        let west = hillshade(&g, 270.0, 25.0, 10.0, 0);
        let k = 10 * g.nx() + 10;
        assert!(west[k] > 25f64.to_radians().sin() && east[k] < west[k]);
    }

    #[test]
    fn a_small_grid_is_drawn_large_and_its_titles_do_not_overlap() {
        // A few pings of a vendor sample file: a grid of 5 × 4 cells.
        let pts: Vec<[f64; 3]> = (0..20)
            .map(|k| [(k / 5) as f64 * 5.0, (k % 5) as f64 * 5.0, 15.0])
            .collect();
        let g = Grid::covering(&pts, GridFrame::EastNorth, 5.0);
        let style = ReliefStyle::for_grids(&[&g], 0.0);
        assert_eq!(style.pixels_per_cell, MAX_PIXELS_PER_CELL);
        let titles = ["BEFORE CORRECTION", "AFTER CORRECTION"];
        let canvas = render_maps(&[(&g, titles[0]), (&g, titles[1])], &style).expect("draws");
        let slot = text_px(titles[0], 2) + 16;
        assert!(
            canvas.width >= 2 * slot.max(MIN_MAP_SLOT) + 2 * MARGIN + LEGEND_W,
            "{}",
            canvas.width
        );
        // A large grid keeps its cells small.
        let big: Vec<[f64; 3]> = (0..40_000)
            .map(|k| [(k / 200) as f64, (k % 200) as f64, 15.0])
            .collect();
        let g = Grid::covering(&big, GridFrame::EastNorth, 1.0);
        assert!(ReliefStyle::for_grids(&[&g], 0.0).pixels_per_cell <= 4);
    }

    #[test]
    fn round_lengths() {
        assert_eq!(round_length(37.0), 20.0);
        assert_eq!(round_length(120.0), 100.0);
        assert_eq!(round_length(0.7), 0.5);
    }
}
