//! Where a site's surface lies: the grid over the lines' soundings, its
//! sparse system (pattern, penalty, symbolic factorisation), the sounding
//! density and the lines' overlap. It holds no reference to the lines, so
//! a calibration can make it while the surveys are still there and put the
//! lines on it after they are released.

use super::grid::SeabedGrid;
use super::system::SurfaceSystem;
use super::{SeabedSurfaceConfig, SiteError};
use crate::evaluator::FitnessEvaluator;
use std::cell::Cell;
use wobble_motion::ErrorParameters;

/// The grid, system, density and overlap of a site's lines (see
/// [`super::SiteSurface::on_layout`]).
pub struct SiteLayout {
    pub(super) grid: SeabedGrid,
    pub(super) system: SurfaceSystem,
    pub(super) density_per_m2: f64,
    pub(super) soundings: usize,
    pub(super) line_offsets: bool,
    pub(super) line_overlap: Vec<f64>,
}

impl SiteLayout {
    /// The lines' soundings under `params` define the grid (with the pad).
    /// Their horizontal positions are computed once and held while the
    /// layout is made (16 B per sounding): for a caller whose peak memory
    /// comes later (a site calibration). [`Self::streamed`] holds none.
    pub fn new(
        lines: &[&FitnessEvaluator],
        params: &ErrorParameters,
        config: &SeabedSurfaceConfig,
    ) -> Result<Self, SiteError> {
        if lines.is_empty() || lines.iter().any(|l| l.is_empty()) {
            return Err(SiteError::NoSoundings);
        }
        let horizontal = lines
            .iter()
            .map(|line| {
                line.sounding_positions(params, 0..line.chunks(), |_, rows| {
                    rows.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>()
                })
                .map(|parts| parts.concat())
                .ok_or(SiteError::Unsolvable)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let points = horizontal
            .iter()
            .enumerate()
            .flat_map(|(l, line)| line.iter().map(move |&(n, e)| (l, n, e)));
        Self::from_points(lines, points, config)
    }

    /// [`Self::new`] without holding the positions: they are recomputed in
    /// batches for each of the walks over them (for a caller at its peak
    /// memory, such as a single line's relief check).
    pub fn streamed(
        lines: &[&FitnessEvaluator],
        params: &ErrorParameters,
        config: &SeabedSurfaceConfig,
    ) -> Result<Self, SiteError> {
        if lines.is_empty() || lines.iter().any(|l| l.is_empty()) {
            return Err(SiteError::NoSoundings);
        }
        // The first walk finds whether every chunk is solvable; the layout
        // made from a walk that skipped one is then discarded.
        let unsolvable = Cell::new(false);
        let layout = Self::from_points(lines, Horizontal::new(lines, params, &unsolvable), config);
        if unsolvable.get() {
            return Err(SiteError::Unsolvable);
        }
        layout
    }

    /// The layout from the soundings' (line, north, east), walked three
    /// times (the density grid, the overlap, the grid).
    fn from_points(
        lines: &[&FitnessEvaluator],
        points: impl Iterator<Item = (usize, f64, f64)> + Clone,
        config: &SeabedSurfaceConfig,
    ) -> Result<Self, SiteError> {
        let soundings: usize = lines.iter().map(|l| l.len()).sum();
        // Density over the area the soundings cover at 4 m resolution.
        let coarse =
            SeabedGrid::covering(points.clone().map(|(_, n, e)| (n, e)), 4.0, 0.0).ok_or(SiteError::TooLarge {
                cell_m: 4.0,
                max: super::grid::MAX_GRID_NODES,
            })?;
        let (occupied_cells, line_overlap) = occupancy(&coarse, points.clone(), lines.len());
        let density_per_m2 = soundings as f64 / (occupied_cells as f64 * 16.0).max(1.0);
        let cell_m = config.cell_m.unwrap_or_else(|| {
            let spacing_m = density_per_m2.powf(-0.5);
            (((3.0 * spacing_m) * 4.0).ceil().max(1.0) / 4.0).max(config.min_cell_m)
        });
        let grid = SeabedGrid::covering(points.map(|(_, n, e)| (n, e)), cell_m, config.pad_m.max(cell_m)).ok_or(
            SiteError::TooLarge {
                cell_m,
                max: super::grid::MAX_GRID_NODES,
            },
        )?;
        let system = SurfaceSystem::new(&grid)?;
        Ok(Self {
            line_offsets: config.line_offsets && lines.len() > 1,
            grid,
            system,
            density_per_m2,
            soundings,
            line_overlap,
        })
    }

    /// For each line, the fraction of its area (4 m cells) that another
    /// line also covers.
    pub fn line_overlap(&self) -> &[f64] {
        &self.line_overlap
    }

    /// The grid.
    pub fn grid(&self) -> &SeabedGrid {
        &self.grid
    }
}

/// The soundings' (line, north, east) under fixed parameters, line after
/// line, recomputed in batches of chunks (in parallel) as they are walked.
/// An unsolvable chunk is skipped and sets `unsolvable`.
#[derive(Clone)]
struct Horizontal<'s, 'a> {
    lines: &'s [&'a FitnessEvaluator],
    unsolvable: &'s Cell<bool>,
    params: ErrorParameters,
    line: usize,
    next_chunk: usize,
    buffer: Vec<(f64, f64)>,
    at: usize,
}

impl<'s, 'a> Horizontal<'s, 'a> {
    fn new(lines: &'s [&'a FitnessEvaluator], params: &ErrorParameters, unsolvable: &'s Cell<bool>) -> Self {
        Self {
            lines,
            unsolvable,
            params: *params,
            line: 0,
            next_chunk: 0,
            buffer: Vec::new(),
            at: 0,
        }
    }
}

impl Iterator for Horizontal<'_, '_> {
    type Item = (usize, f64, f64);
    fn next(&mut self) -> Option<Self::Item> {
        while self.at >= self.buffer.len() {
            let line = self.lines.get(self.line)?;
            if self.next_chunk >= line.chunks() {
                self.line += 1;
                self.next_chunk = 0;
                continue;
            }
            // A few chunks at a time: enough for both cores, little memory.
            let end = (self.next_chunk + 4).min(line.chunks());
            let parts = line
                .sounding_positions(&self.params, self.next_chunk..end, |_, rows| {
                    rows.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>()
                })
                .unwrap_or_else(|| {
                    self.unsolvable.set(true);
                    Vec::new()
                });
            self.buffer = parts.concat();
            self.at = 0;
            self.next_chunk = end;
        }
        let (n, e) = self.buffer[self.at];
        self.at += 1;
        Some((self.line, n, e))
    }
}

/// The number of cells of `grid` with soundings, and per line the fraction
/// of its occupied cells that another line occupies too.
fn occupancy(grid: &SeabedGrid, points: impl Iterator<Item = (usize, f64, f64)>, lines: usize) -> (usize, Vec<f64>) {
    // Per cell, the lines that occupy it (a bit each; lines past 64 share
    // the last bit, which only makes their overlap look larger).
    let mut lines_in = vec![0u64; grid.cells()];
    for (l, n, e) in points {
        if let Some(g) = grid.locate(n, e) {
            lines_in[g.cell as usize] |= 1 << l.min(63);
        }
    }
    let occupied = lines_in.iter().filter(|m| **m != 0).count();
    let overlap = (0..lines)
        .map(|l| {
            let bit = 1u64 << l.min(63);
            let (mut own, mut shared) = (0usize, 0usize);
            for &mask in &lines_in {
                if mask & bit != 0 {
                    own += 1;
                    shared += usize::from(mask & !bit != 0);
                }
            }
            shared as f64 / own.max(1) as f64
        })
        .collect();
    (occupied, overlap)
}
