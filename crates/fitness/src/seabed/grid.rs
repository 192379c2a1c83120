//! The geometry of a seabed grid: square cells of one size in the local
//! (north, east) frame, with nodes only where there are soundings (plus a
//! pad, so that soundings moved by a trial correction stay on the grid), and
//! bilinear interpolation between the four nodes of a cell.

/// Nodes and cells of a regular grid, only the part near data active.
#[derive(Debug, Clone)]
pub struct SeabedGrid {
    origin_north_m: f64,
    origin_east_m: f64,
    cell_m: f64,
    /// Cells along north and east.
    cells_north: usize,
    cells_east: usize,
    /// Node (r, c) → active index, `u32::MAX` where inactive; row-major over
    /// `(cells_north + 1) × (cells_east + 1)` nodes.
    node_index: Vec<u32>,
    /// Active index → (r, c).
    node_position: Vec<(u32, u32)>,
    /// Whether cell (r, c) is active (all four corners are then active).
    cell_active: Vec<bool>,
}

/// Where a point falls: the four corner nodes of its cell (active indices,
/// in the order (r, c), (r + 1, c), (r, c + 1), (r + 1, c + 1)) and the
/// bilinear weights, with their derivatives along north and east (per m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridPoint {
    /// The cell, as an index over the grid's whole rectangle of cells
    /// (row-major).
    pub cell: u32,
    /// Active node indices.
    pub nodes: [u32; 4],
    /// Interpolation weights (sum 1).
    pub weights: [f64; 4],
    /// ∂weights/∂north, per m.
    pub d_north: [f64; 4],
    /// ∂weights/∂east, per m.
    pub d_east: [f64; 4],
}

/// Largest number of nodes a grid may have (memory guard: about 100 B per
/// node in the solver).
pub const MAX_GRID_NODES: usize = 20_000_000;

impl SeabedGrid {
    /// A grid of `cell_m` cells covering the points (north, east) with
    /// every cell within `pad_m` of a point's cell active. `None` if there
    /// are no points, the cell size is not positive, or the grid would be
    /// larger than [`MAX_GRID_NODES`].
    pub fn covering(points: impl Iterator<Item = (f64, f64)> + Clone, cell_m: f64, pad_m: f64) -> Option<Self> {
        if !(cell_m.is_finite() && cell_m > 0.0 && pad_m.is_finite() && pad_m >= 0.0) {
            return None;
        }
        let (mut n0, mut n1, mut e0, mut e1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for (n, e) in points.clone() {
            if !(n.is_finite() && e.is_finite()) {
                return None;
            }
            n0 = n0.min(n);
            n1 = n1.max(n);
            e0 = e0.min(e);
            e1 = e1.max(e);
        }
        if !(n0 <= n1 && e0 <= e1) {
            return None;
        }
        let pad_cells = (pad_m / cell_m).ceil() as usize;
        let margin = (pad_cells + 1) as f64 * cell_m;
        // Origin on a multiple of the cell size, so grids of one site agree.
        let origin_north_m = ((n0 - margin) / cell_m).floor() * cell_m;
        let origin_east_m = ((e0 - margin) / cell_m).floor() * cell_m;
        let cells_north = ((n1 + margin - origin_north_m) / cell_m).ceil() as usize;
        let cells_east = ((e1 + margin - origin_east_m) / cell_m).ceil() as usize;
        let nodes = (cells_north + 1).checked_mul(cells_east + 1)?;
        if nodes > MAX_GRID_NODES {
            return None;
        }
        let mut occupied = vec![false; cells_north * cells_east];
        for (n, e) in points {
            let r = ((n - origin_north_m) / cell_m).floor() as usize;
            let c = ((e - origin_east_m) / cell_m).floor() as usize;
            occupied[r * cells_east + c] = true;
        }
        // Dilate by `pad_cells` (separably: rows, then columns).
        let dilate = |src: &[bool], len: usize, stride: usize, count: usize| {
            let mut out = vec![false; src.len()];
            for line in 0..count {
                let at = |i: usize| line * (if stride == 1 { len } else { 1 }) + i * stride;
                let mut last: Option<usize> = None;
                let mut next = vec![usize::MAX; len];
                let mut upcoming = usize::MAX;
                for i in (0..len).rev() {
                    if src[at(i)] {
                        upcoming = i;
                    }
                    next[i] = upcoming;
                }
                for i in 0..len {
                    if src[at(i)] {
                        last = Some(i);
                    }
                    let near_last = last.is_some_and(|l| i - l <= pad_cells);
                    let near_next = next[i] != usize::MAX && next[i] - i <= pad_cells;
                    out[at(i)] = near_last || near_next;
                }
            }
            out
        };
        let along_east = dilate(&occupied, cells_east, 1, cells_north);
        let cell_active = dilate(&along_east, cells_north, cells_east, cells_east);
        let node_cols = cells_east + 1;
        let mut node_index = vec![u32::MAX; nodes];
        for r in 0..cells_north {
            for c in 0..cells_east {
                if cell_active[r * cells_east + c] {
                    for (dr, dc) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        node_index[(r + dr) * node_cols + c + dc] = 0;
                    }
                }
            }
        }
        let mut node_position = Vec::new();
        for (i, slot) in node_index.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = node_position.len() as u32;
                node_position.push(((i / node_cols) as u32, (i % node_cols) as u32));
            }
        }
        Some(Self {
            origin_north_m,
            origin_east_m,
            cell_m,
            cells_north,
            cells_east,
            node_index,
            node_position,
            cell_active,
        })
    }

    /// Cell size, m.
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }
    /// Number of active nodes.
    pub fn nodes(&self) -> usize {
        self.node_position.len()
    }
    /// Number of cells of the grid's rectangle, active or not.
    pub fn cells(&self) -> usize {
        self.cell_active.len()
    }
    /// The corner nodes of cell `cell` (rectangle index) in the order of
    /// [`GridPoint::nodes`], if the cell is active.
    pub fn cell_nodes(&self, cell: usize) -> Option<[u32; 4]> {
        if !*self.cell_active.get(cell)? {
            return None;
        }
        let (r, c) = (cell / self.cells_east, cell % self.cells_east);
        let cols = self.cells_east + 1;
        let base = r * cols + c;
        Some([
            self.node_index[base],
            self.node_index[base + cols],
            self.node_index[base + 1],
            self.node_index[base + cols + 1],
        ])
    }
    /// Number of active cells.
    pub fn active_cells(&self) -> usize {
        self.cell_active.iter().filter(|a| **a).count()
    }
    /// (north, east) of active node `i`, m.
    pub fn node_location(&self, i: usize) -> (f64, f64) {
        let (r, c) = self.node_position[i];
        (
            self.origin_north_m + r as f64 * self.cell_m,
            self.origin_east_m + c as f64 * self.cell_m,
        )
    }
    /// Active index of node (r, c), if it is active.
    pub(crate) fn node_at(&self, r: i64, c: i64) -> Option<u32> {
        if r < 0 || c < 0 || r as usize > self.cells_north || c as usize > self.cells_east {
            return None;
        }
        let i = self.node_index[r as usize * (self.cells_east + 1) + c as usize];
        (i != u32::MAX).then_some(i)
    }
    /// (r, c) of active node `i`.
    pub(crate) fn node_rc(&self, i: usize) -> (i64, i64) {
        let (r, c) = self.node_position[i];
        (i64::from(r), i64::from(c))
    }

    /// Where (north, east) falls, if on an active cell.
    #[inline]
    pub fn locate(&self, north_m: f64, east_m: f64) -> Option<GridPoint> {
        let u = (north_m - self.origin_north_m) / self.cell_m;
        let v = (east_m - self.origin_east_m) / self.cell_m;
        if !(u >= 0.0 && v >= 0.0 && u < self.cells_north as f64 && v < self.cells_east as f64) {
            return None;
        }
        let (r, c) = (u.floor() as usize, v.floor() as usize);
        if !self.cell_active[r * self.cells_east + c] {
            return None;
        }
        let (fx, fy) = (u - r as f64, v - c as f64);
        let cols = self.cells_east + 1;
        let base = r * cols + c;
        let nodes = [
            self.node_index[base],
            self.node_index[base + cols],
            self.node_index[base + 1],
            self.node_index[base + cols + 1],
        ];
        let h = 1.0 / self.cell_m;
        Some(GridPoint {
            cell: (r * self.cells_east + c) as u32,
            nodes,
            weights: [(1.0 - fx) * (1.0 - fy), fx * (1.0 - fy), (1.0 - fx) * fy, fx * fy],
            d_north: [-(1.0 - fy) * h, (1.0 - fy) * h, -fy * h, fy * h],
            d_east: [-(1.0 - fx) * h, -fx * h, (1.0 - fx) * h, fx * h],
        })
    }
}

impl GridPoint {
    /// The surface's value and slopes (∂/∂north, ∂/∂east) here.
    #[inline]
    pub fn evaluate(&self, surface: &[f64]) -> (f64, f64, f64) {
        let mut value = 0.0;
        let mut slope_north = 0.0;
        let mut slope_east = 0.0;
        for k in 0..4 {
            let s = surface[self.nodes[k] as usize];
            value += self.weights[k] * s;
            slope_north += self.d_north[k] * s;
            slope_east += self.d_east[k] * s;
        }
        (value, slope_north, slope_east)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_interpolation_reproduces_a_plane_and_its_slopes() {
        let points: Vec<(f64, f64)> = (0..50).map(|i| (i as f64 * 0.7, (i % 9) as f64 * 1.3)).collect();
        let grid = SeabedGrid::covering(points.iter().copied(), 1.0, 3.0).expect("grid");
        let plane = |n: f64, e: f64| 20.0 + 0.1 * n - 0.05 * e;
        let surface: Vec<f64> = (0..grid.nodes())
            .map(|i| {
                let (n, e) = grid.node_location(i);
                plane(n, e)
            })
            .collect();
        for &(n, e) in &points {
            let p = grid.locate(n + 0.3, e - 0.2).expect("on the grid");
            let (value, sn, se) = p.evaluate(&surface);
            assert!((value - plane(n + 0.3, e - 0.2)).abs() < 1e-9);
            assert!((sn - 0.1).abs() < 1e-9 && (se + 0.05).abs() < 1e-9);
            assert!((p.weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn only_cells_near_data_are_active() {
        let points = [(0.0, 0.0), (100.0, 100.0)];
        let grid = SeabedGrid::covering(points.iter().copied(), 1.0, 2.0).expect("grid");
        // Two islands of (1 + 2·2)² cells each, 6×6 nodes each.
        assert_eq!(grid.active_cells(), 2 * 25);
        assert_eq!(grid.nodes(), 2 * 36);
        assert!(grid.locate(50.0, 50.0).is_none());
        assert!(grid.locate(1.9, -1.9).is_some());
        assert!(grid.locate(3.1, 0.0).is_none());
    }

    #[test]
    fn bad_input_gives_no_grid() {
        assert!(SeabedGrid::covering(std::iter::empty(), 1.0, 1.0).is_none());
        assert!(SeabedGrid::covering([(f64::NAN, 0.0)].into_iter(), 1.0, 1.0).is_none());
        assert!(SeabedGrid::covering([(0.0, 0.0)].into_iter(), 0.0, 1.0).is_none());
        assert!(SeabedGrid::covering([(0.0, 0.0), (1e9, 1e9)].into_iter(), 0.01, 1.0).is_none());
    }
}
