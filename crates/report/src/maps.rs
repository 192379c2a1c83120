//! Maps of one value per cell (such as the RMS residual about a seabed
//! surface) on a sequential colour ramp, several grids side by side on one
//! colour scale, with a colour bar, a north arrow and a scale bar.

use crate::ReportError;
use crate::canvas::{BLACK, Canvas, Rgb, WHITE};
use crate::grid::Grid;
use crate::relief::{MAX_PIXELS_PER_CELL, frame_bearing, layout_maps, north_arrow};

/// Dark violet (low) through blue and green to yellow (high), after
/// viridis: ordered in lightness, readable in grey, and none of its colours
/// is white (an empty cell).
const RAMP: [(f64, Rgb); 5] = [
    (0.0, [68, 1, 84]),
    (0.25, [59, 82, 139]),
    (0.5, [33, 145, 140]),
    (0.75, [94, 201, 98]),
    (1.0, [253, 231, 37]),
];

/// The colour of `value` on the ramp from `lo` to `hi` (clamped at the
/// ends; the middle of the ramp when the range is empty or not finite).
pub(crate) fn value_colour(value: f64, lo: f64, hi: f64) -> Rgb {
    let t = if hi > lo { (value - lo) / (hi - lo) } else { 0.5 };
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.5 };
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

/// Pixels per cell so the larger side of the largest grid is about 700 px.
fn pixels_per_cell(grids: &[(&Grid, &str)]) -> usize {
    let side = grids.iter().map(|(g, _)| g.nx().max(g.ny())).max().unwrap_or(1).max(1);
    (700 / side).clamp(1, MAX_PIXELS_PER_CELL)
}

fn map_canvas(grid: &Grid, range: (f64, f64), s: usize) -> Canvas {
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut c = Canvas::new(nx * s, ny * s, WHITE);
    for j in 0..ny {
        for i in 0..nx {
            let v = grid.get(i, j);
            if !v.is_finite() {
                continue;
            }
            let row = ny - 1 - j;
            c.fill_rect(
                (i * s) as i64,
                (row * s) as i64,
                s as i64,
                s as i64,
                value_colour(v, range.0, range.1),
            );
        }
    }
    c
}

/// Colour bar (high end at the top) labelled `label`, then a north arrow.
fn legend(c: &mut Canvas, x: i64, y: i64, h: i64, bearing: f64, label: &str, (lo, hi): (f64, f64)) {
    c.text(x, y, label, 2, BLACK);
    let bar_top = y + 26;
    let bar_h = (h - 190).clamp(60, 300);
    for k in 0..bar_h {
        let t = 1.0 - k as f64 / (bar_h - 1).max(1) as f64;
        c.fill_rect(x, bar_top + k, 20, 1, value_colour(lo + t * (hi - lo), lo, hi));
    }
    c.rect(x - 1, bar_top - 1, 22, bar_h + 2, BLACK);
    let span = (hi - lo).abs();
    let decimals = if span < 0.05 {
        4
    } else if span < 0.5 {
        3
    } else if span < 5.0 {
        2
    } else {
        1
    };
    for (t, v) in [(0.0, hi), (0.5, 0.5 * (lo + hi)), (1.0, lo)] {
        let yy = bar_top + (t * (bar_h - 1) as f64).round() as i64;
        c.fill_rect(x + 21, yy, 5, 1, BLACK);
        c.text(x + 30, yy - 7, &format!("{v:.decimals$}"), 2, BLACK);
    }
    north_arrow(c, x as f64 + 30.0, (bar_top + bar_h + 60) as f64, bearing);
}

/// Renders `grids` (one value per cell, NaN empty) side by side on one
/// colour scale `range` (low, high), the colour bar labelled `label`, as a
/// PNG. All grids should share one cell size and frame (the first's are
/// used for the scale bar and the north arrow).
pub(crate) fn render_value_maps_png(
    grids: &[(&Grid, &str)],
    range: (f64, f64),
    label: &str,
) -> Result<Vec<u8>, ReportError> {
    let Some((first, _)) = grids.first() else {
        return Err(ReportError::Input("no grid to draw".into()));
    };
    let s = pixels_per_cell(grids);
    let maps: Vec<Canvas> = grids.iter().map(|(g, _)| map_canvas(g, range, s)).collect();
    let titles: Vec<&str> = grids.iter().map(|(_, t)| *t).collect();
    let bearing = frame_bearing(&first.geometry.frame);
    layout_maps(&maps, &titles, first.geometry.cell_m, s, &mut |c, x, y, h| {
        legend(c, x, y, h, bearing, label, range)
    })
    .to_png()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GridFrame;

    #[test]
    fn ramp_is_ordered_and_clamped() {
        assert_eq!(value_colour(0.0, 0.0, 1.0), RAMP[0].1);
        assert_eq!(value_colour(2.0, 0.0, 1.0), RAMP[4].1);
        assert_eq!(value_colour(f64::NAN, 0.0, 1.0), value_colour(0.5, 0.0, 1.0));
        // Lightness grows along the ramp.
        let light = |c: Rgb| 0.3 * c[0] as f64 + 0.59 * c[1] as f64 + 0.11 * c[2] as f64;
        let steps: Vec<f64> = (0..=10)
            .map(|k| light(value_colour(k as f64 / 10.0, 0.0, 1.0)))
            .collect();
        assert!(steps.windows(2).all(|w| w[1] > w[0]), "{steps:?}");
    }

    #[test]
    fn maps_draw_side_by_side() {
        let pts: Vec<[f64; 3]> = (0..400)
            .map(|k| [(k / 20) as f64, (k % 20) as f64, (k % 7) as f64 * 0.01])
            .collect();
        let g = Grid::covering(&pts, GridFrame::EastNorth, 1.0);
        let one = render_value_maps_png(&[(&g, "A")], (0.0, 0.06), "RMS (m)").expect("one");
        let two = render_value_maps_png(&[(&g, "A"), (&g, "B")], (0.0, 0.06), "RMS (m)").expect("two");
        assert!(two.len() > one.len());
        assert!(render_value_maps_png(&[], (0.0, 1.0), "X").is_err());
    }
}
