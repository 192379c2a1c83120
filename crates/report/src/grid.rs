//! Gridding soundings (mean depth per cell), the default resolution rule,
//! the ripple-energy measure, and the ESRI ASCII grid and XYZ writers.

use crate::ReportError;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The frame a [`Grid`]'s axes are in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum GridFrame {
    /// x is east, y is north (map view, what GIS tools expect).
    EastNorth,
    /// x is across track (positive to starboard), y is along track, for a
    /// line of direction `heading_rad` (from north, clockwise):
    /// `along = n·cos h + e·sin h`, `across = −n·sin h + e·cos h`, the
    /// convention of `wobble_fitness::quality::gridded_depth_std`.
    Track {
        /// Line direction, rad from north.
        heading_rad: f64,
    },
}

impl GridFrame {
    /// Grid coordinates (x, y) of a point (north, east), m.
    pub fn to_grid(&self, north_m: f64, east_m: f64) -> (f64, f64) {
        match *self {
            Self::EastNorth => (east_m, north_m),
            Self::Track { heading_rad } => {
                let (s, c) = heading_rad.sin_cos();
                (-north_m * s + east_m * c, north_m * c + east_m * s)
            }
        }
    }
}

/// The extent of a grid in its frame: lower-left corner and size in cells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridGeometry {
    /// The frame.
    pub frame: GridFrame,
    /// x of the left edge of column 0, m.
    pub x0_m: f64,
    /// y of the lower edge of row 0, m.
    pub y0_m: f64,
    /// Cell size, m (square cells).
    pub cell_m: f64,
    /// Number of columns (along x).
    pub nx: usize,
    /// Number of rows (along y).
    pub ny: usize,
}

/// Most cells along one side of a grid; coarser cells are used beyond.
pub const MAX_GRID_SIDE: usize = 4000;

impl GridGeometry {
    /// The smallest geometry of cell `cell_m` (enlarged if needed so that
    /// neither side exceeds [`MAX_GRID_SIDE`] cells) covering every point
    /// (north, east, _) of every set, with a one-cell margin. Non-finite
    /// points are ignored.
    pub fn covering(sets: &[&[[f64; 3]]], frame: GridFrame, cell_m: f64) -> Self {
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in sets.iter().flat_map(|s| s.iter()) {
            if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
                continue;
            }
            let (x, y) = frame.to_grid(p[0], p[1]);
            x_lo = x_lo.min(x);
            x_hi = x_hi.max(x);
            y_lo = y_lo.min(y);
            y_hi = y_hi.max(y);
        }
        if x_lo > x_hi {
            (x_lo, x_hi, y_lo, y_hi) = (0.0, 0.0, 0.0, 0.0);
        }
        let mut cell = if cell_m.is_finite() && cell_m > 0.0 {
            cell_m
        } else {
            1.0
        };
        let span = (x_hi - x_lo).max(y_hi - y_lo);
        if span / cell > (MAX_GRID_SIDE - 3) as f64 {
            cell = span / (MAX_GRID_SIDE - 3) as f64;
        }
        let x0_m = (x_lo / cell).floor() * cell - cell;
        let y0_m = (y_lo / cell).floor() * cell - cell;
        let nx = (((x_hi - x0_m) / cell).floor() as usize + 2).min(MAX_GRID_SIDE);
        let ny = (((y_hi - y0_m) / cell).floor() as usize + 2).min(MAX_GRID_SIDE);
        Self {
            frame,
            x0_m,
            y0_m,
            cell_m: cell,
            nx,
            ny,
        }
    }

    /// The cell (column, row) holding grid coordinates (x, y), if inside.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let i = ((x - self.x0_m) / self.cell_m).floor();
        let j = ((y - self.y0_m) / self.cell_m).floor();
        if i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny {
            Some((i as usize, j as usize))
        } else {
            None
        }
    }
}

/// A grid of mean depth per cell. Row 0 is the lowest y (south in
/// [`GridFrame::EastNorth`]); `values[row * nx + column]`, NaN where a
/// cell holds no sounding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Where the grid lies.
    pub geometry: GridGeometry,
    /// Mean depth per cell, m, positive down; NaN for empty cells.
    pub values: Vec<f64>,
    /// Soundings per cell.
    pub counts: Vec<u32>,
}

impl Grid {
    /// Grids the points (north, east, depth) onto `geometry`: the mean
    /// depth of the soundings in each cell. Points outside or non-finite
    /// are ignored.
    pub fn from_points(points: &[[f64; 3]], geometry: GridGeometry) -> Self {
        let n = geometry.nx * geometry.ny;
        let mut sum = vec![0.0; n];
        let mut counts = vec![0u32; n];
        for p in points {
            if !(p[0].is_finite() && p[1].is_finite() && p[2].is_finite()) {
                continue;
            }
            let (x, y) = geometry.frame.to_grid(p[0], p[1]);
            if let Some((i, j)) = geometry.cell_of(x, y) {
                sum[j * geometry.nx + i] += p[2];
                counts[j * geometry.nx + i] += 1;
            }
        }
        let values = sum
            .iter()
            .zip(&counts)
            .map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
            .collect();
        Self {
            geometry,
            values,
            counts,
        }
    }

    /// Grids `points` on the smallest geometry covering them.
    pub fn covering(points: &[[f64; 3]], frame: GridFrame, cell_m: f64) -> Self {
        Self::from_points(points, GridGeometry::covering(&[points], frame, cell_m))
    }

    /// Columns.
    pub fn nx(&self) -> usize {
        self.geometry.nx
    }
    /// Rows.
    pub fn ny(&self) -> usize {
        self.geometry.ny
    }
    /// The value of column `i`, row `j` (NaN if empty or outside).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if i < self.geometry.nx && j < self.geometry.ny {
            self.values[j * self.geometry.nx + i]
        } else {
            f64::NAN
        }
    }
    /// Number of cells holding at least one sounding.
    pub fn filled_cells(&self) -> usize {
        self.counts.iter().filter(|&&c| c > 0).count()
    }

    /// The grid as an ESRI ASCII grid (`.asc`): header `ncols`, `nrows`,
    /// `xllcorner`, `yllcorner`, `cellsize`, `NODATA_value` (−9999), then
    /// rows from the top (north) down, depth in m positive down, mm
    /// precision. Only grids in [`GridFrame::EastNorth`] can be written
    /// (x = east = ESRI x, y = north = ESRI y).
    pub fn to_esri_ascii(&self) -> Result<String, ReportError> {
        if self.geometry.frame != GridFrame::EastNorth {
            return Err(ReportError::Input(
                "only east/north grids can be written as ESRI ASCII grids".into(),
            ));
        }
        let g = &self.geometry;
        let mut s = String::with_capacity(g.nx * g.ny * 9 + 200);
        let _ = writeln!(s, "ncols {}", g.nx);
        let _ = writeln!(s, "nrows {}", g.ny);
        let _ = writeln!(s, "xllcorner {:.3}", g.x0_m);
        let _ = writeln!(s, "yllcorner {:.3}", g.y0_m);
        let _ = writeln!(s, "cellsize {}", g.cell_m);
        let _ = writeln!(s, "NODATA_value -9999");
        for j in (0..g.ny).rev() {
            for i in 0..g.nx {
                if i > 0 {
                    s.push(' ');
                }
                let v = self.values[j * g.nx + i];
                if v.is_finite() {
                    let _ = write!(s, "{v:.3}");
                } else {
                    s.push_str("-9999");
                }
            }
            s.push('\n');
        }
        Ok(s)
    }

    /// Writes [`Self::to_esri_ascii`] to `path` (temporary file, then
    /// rename).
    pub fn write_esri_ascii(&self, path: &Path) -> Result<(), ReportError> {
        let text = self.to_esri_ascii()?;
        crate::write::write_file_atomically(path, text.as_bytes())
    }
}

/// Smallest default cell size, m.
pub const MIN_DEFAULT_RESOLUTION_M: f64 = 0.1;

/// The default grid resolution, m: 1.5 × the larger of the median
/// across-track spacing (distance between consecutive soundings of the
/// same ping) and the median along-track spacing (distance between the
/// centroids of consecutive pings), rounded up to 1, 2 or 5 × 10ⁿ
/// (e.g. 0.5, 0.75 → 1, 1.2 → 2) — so nearly every cell inside the swath
/// holds a sounding even at the outer beams. `ping` gives the ping number
/// of each point; when empty (or of a different length) every point counts
/// as one ping and only consecutive spacings are used. At least
/// [`MIN_DEFAULT_RESOLUTION_M`]; 1 m when there is too little data.
pub fn default_resolution_m(points: &[[f64; 3]], ping: &[u64]) -> f64 {
    let dist = |a: &[f64; 3], b: &[f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let have_pings = ping.len() == points.len();
    let mut across = Vec::new();
    let mut centroids: Vec<(f64, f64)> = Vec::new();
    let mut acc = (0.0, 0.0, 0usize);
    for k in 0..points.len() {
        let new_ping = k == 0 || (have_pings && ping[k] != ping[k - 1]);
        if new_ping && acc.2 > 0 {
            centroids.push((acc.0 / acc.2 as f64, acc.1 / acc.2 as f64));
            acc = (0.0, 0.0, 0);
        }
        if k > 0 && !new_ping {
            let d = dist(&points[k], &points[k - 1]);
            if d.is_finite() {
                across.push(d);
            }
        }
        if points[k][0].is_finite() && points[k][1].is_finite() {
            acc = (acc.0 + points[k][0], acc.1 + points[k][1], acc.2 + 1);
        }
    }
    if acc.2 > 0 {
        centroids.push((acc.0 / acc.2 as f64, acc.1 / acc.2 as f64));
    }
    let mut along: Vec<f64> = centroids
        .windows(2)
        .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
        .collect();
    let a = median(&mut across);
    let b = if have_pings { median(&mut along) } else { None };
    let spacing = match (a, b) {
        (Some(a), Some(b)) => a.max(b),
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => return 1.0,
    };
    if !(spacing > 0.0) {
        return 1.0;
    }
    nice_ceil(1.5 * spacing).max(MIN_DEFAULT_RESOLUTION_M)
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

/// The smallest 1, 2 or 5 × 10ⁿ not below `x` (> 0).
pub(crate) fn nice_ceil(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * p >= x * (1.0 - 1e-9) {
            return m * p;
        }
    }
    10.0 * p
}

/// Default along-track lag of [`ripple_energy`], m.
pub const DEFAULT_RIPPLE_LAG_M: f64 = 4.0;

/// Ripple energy of a track-aligned grid, m²: for each across-track column,
/// the variance of the depth difference between cells `lag_m` apart along
/// the track (rounded to whole cells, at least one), pooled over all
/// columns (weighted by the number of differences). A constant along-track
/// slope does not count; along-track wobble — the across-track ribs of a
/// shaded relief — does, as does genuine seabed relief (compare before
/// and after on the same data). A lag of about a quarter of a wobble
/// wavelength (roll period × speed / 4, a few metres) passes the wobble
/// and suppresses sounding noise better than the first difference (one
/// cell). On a [`GridFrame::EastNorth`] grid the columns run north. NaN if
/// the grid has no two filled cells `lag` apart.
pub fn ripple_energy(grid: &Grid, lag_m: f64) -> f64 {
    let g = &grid.geometry;
    let lag = if lag_m.is_finite() {
        ((lag_m / g.cell_m).round() as usize).max(1)
    } else {
        1
    };
    let (mut pooled, mut count) = (0.0, 0usize);
    for i in 0..g.nx {
        let diffs: Vec<f64> = (0..g.ny.saturating_sub(lag))
            .filter_map(|j| {
                let d = grid.get(i, j + lag) - grid.get(i, j);
                d.is_finite().then_some(d)
            })
            .collect();
        if diffs.len() < 3 {
            continue;
        }
        let mean = diffs.iter().sum::<f64>() / diffs.len() as f64;
        pooled += diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>();
        count += diffs.len() - 1;
    }
    if count == 0 { f64::NAN } else { pooled / count as f64 }
}

/// Ripple energy of soundings (north, east, depth): gridded track-aligned
/// with cell `cell_m` for a line of direction `heading_rad`, then
/// [`ripple_energy`] with `lag_m`.
pub fn ripple_energy_of_points(points: &[[f64; 3]], heading_rad: f64, cell_m: f64, lag_m: f64) -> f64 {
    let grid = Grid::covering(points, GridFrame::Track { heading_rad }, cell_m);
    ripple_energy(&grid, lag_m)
}

/// The XYZ text of soundings (north, east, depth): one `east north depth`
/// line per sounding (m, mm precision; x = east first, as GIS tools
/// expect). Non-finite soundings are skipped.
pub fn xyz_text(points: &[[f64; 3]]) -> String {
    let mut s = String::with_capacity(points.len() * 36);
    for p in points {
        if p.iter().all(|v| v.is_finite()) {
            let _ = writeln!(s, "{:.3} {:.3} {:.3}", p[1], p[0], p[2]);
        }
    }
    s
}

/// Writes [`xyz_text`] of `points` to `path` (temporary file, then rename).
pub fn write_xyz(path: &Path, points: &[[f64; 3]]) -> Result<(), ReportError> {
    crate::write::write_file_atomically(path, xyz_text(points).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ceil_rounds_up() {
        assert_eq!(nice_ceil(0.75), 1.0);
        assert_eq!(nice_ceil(1.2), 2.0);
        assert_eq!(nice_ceil(0.5), 0.5);
        assert!((nice_ceil(0.031) - 0.05).abs() < 1e-12);
        assert_eq!(nice_ceil(6.0), 10.0);
    }

    #[test]
    fn grid_means_and_esri_layout() {
        let pts = vec![
            [0.5, 0.5, 10.0],
            [0.6, 0.4, 12.0],
            [1.5, 2.5, 20.0],
            [f64::NAN, 0.0, 1.0],
        ];
        let grid = Grid::covering(&pts, GridFrame::EastNorth, 1.0);
        assert_eq!(grid.filled_cells(), 2);
        let g = grid.geometry;
        let (i, j) = g.cell_of(0.5, 0.5).expect("inside");
        assert_eq!(grid.get(i, j), 11.0);
        let text = grid.to_esri_ascii().expect("east/north");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], format!("ncols {}", g.nx));
        assert_eq!(lines[1], format!("nrows {}", g.ny));
        assert!(lines[5].starts_with("NODATA_value"));
        assert_eq!(lines.len(), 6 + g.ny);
        // The north-most data row (north 1.5, east 2.5) comes before the
        // southern one.
        let row_of = |v: &str| lines.iter().position(|l| l.contains(v)).expect("value");
        assert!(row_of("20.000") < row_of("11.000"));
        let track = Grid::covering(&pts, GridFrame::Track { heading_rad: 0.3 }, 1.0);
        assert!(track.to_esri_ascii().is_err());
    }

    #[test]
    fn default_resolution_follows_spacing() {
        // Pings 0.5 m apart (north), beams 0.2 m apart (east).
        let mut pts = Vec::new();
        let mut ping = Vec::new();
        for p in 0..20u64 {
            for b in 0..50 {
                pts.push([p as f64 * 0.5, b as f64 * 0.2, 20.0]);
                ping.push(p);
            }
        }
        assert_eq!(default_resolution_m(&pts, &ping), 1.0);
        assert_eq!(default_resolution_m(&pts, &[]), 0.5);
        assert_eq!(default_resolution_m(&[], &[]), 1.0);
    }

    #[test]
    fn ripple_energy_sees_along_track_waves_not_slopes() {
        let make = |amp: f64| -> Vec<[f64; 3]> {
            let mut v = Vec::new();
            for a in 0..200 {
                for c in 0..40 {
                    let (along, across) = (a as f64 * 0.5 + 0.25, c as f64 * 0.5 - 9.75);
                    let z = 20.0 + 0.01 * along + amp * across * (along / 5.0).sin();
                    v.push([along, across, z]);
                }
            }
            v
        };
        let flat = ripple_energy_of_points(&make(0.0), 0.0, 0.5, 1.0);
        let wavy = ripple_energy_of_points(&make(0.002), 0.0, 0.5, 1.0);
        assert!(flat < 1e-20, "{flat}");
        assert!(wavy > 1e-6, "{wavy}");
    }

    #[test]
    fn xyz_is_east_north_depth() {
        assert_eq!(xyz_text(&[[1.0, 2.0, 3.0]]), "2.000 1.000 3.000\n");
    }
}
