//! The grids the site report draws: the surface near the data, and the RMS
//! residual per cell with its summary.

use super::ResidualMapSummary;
use super::fit::Fit;
use crate::ReportError;
use crate::diagnostics::quantile;
use crate::grid::{Grid, GridFrame, GridGeometry, MAX_GRID_SIDE};
use std::collections::HashSet;

/// The surface's nodes next to a cell holding a sounding of `data`, as a
/// grid with one cell per node (coarsened by whole blocks of nodes if a
/// side would exceed [`MAX_GRID_SIDE`]); the pad nodes around the data,
/// which only the penalty sets, are left out.
pub(super) fn surface_grid(fit: &Fit, data: &[Vec<[f64; 3]>]) -> Result<Grid, ReportError> {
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
pub(super) fn rms_grid(points: &[[f64; 3]], geometry: GridGeometry, min: usize) -> Grid {
    let squared: Vec<[f64; 3]> = points.iter().map(|p| [p[0], p[1], p[2] * p[2]]).collect();
    let mut grid = Grid::from_points(&squared, geometry);
    for (v, &n) in grid.values.iter_mut().zip(&grid.counts) {
        *v = if (n as usize) >= min.max(1) { v.sqrt() } else { f64::NAN };
    }
    grid
}

pub(super) fn map_summary(grid: &Grid) -> ResidualMapSummary {
    let values: Vec<f64> = grid.values.iter().copied().filter(|v| v.is_finite()).collect();
    ResidualMapSummary {
        cells: values.len(),
        median_m: quantile(&values, 0.5),
        p95_m: quantile(&values, 0.95),
    }
}
