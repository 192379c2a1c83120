//! Conditioning: the centre, the horizontal scale and the reference surface
//! of the uncorrected soundings, found once while preparing, and the
//! reduction of positions by them. Sums of squares of coordinates kilometres
//! from the origin, or of depths tens of metres below it, would lose the
//! millimetres the fit is about; reduced, the coordinates lie within ±1 and
//! the depths are small departures from the reference surface.

use super::sums::Accumulator;
use super::{CHUNK, FitnessError, FitnessEvaluator, Unsolvable};
use crate::straight_lanes::{BlockOutputs, LANES};
use crate::surface::solve_spd;
use glam::DVec3;
use rayon::prelude::*;
use wobble_motion::ErrorParameters;

/// One block in this many is georeferenced for the conditioning centre.
const CONDITIONING_STRIDE: usize = 16;

/// The least power of two ≥ `x` (1 for `x` ≤ 1 or not finite).
fn power_of_two_at_least(x: f64) -> f64 {
    let mut p = 1.0;
    while p < x && x.is_finite() {
        p *= 2.0;
    }
    p
}

impl FitnessEvaluator {
    /// Finds the centre, scale and reference surface from the uncorrected
    /// soundings (in two streaming passes that store no position), leaves
    /// out the soundings with no solution (an error if fewer than `needed`
    /// remain) and records the uncorrected RMS.
    pub(super) fn condition(&mut self, needed: usize) -> Result<(), FitnessError> {
        let surface = self.surface;
        // First pass: centre and extent; second: the normal equations of
        // the reference surface.
        let ctx = self.context(&ErrorParameters::NONE);
        let chunks = self.len().div_ceil(CHUNK);
        let first: Vec<(DVec3, DVec3, DVec3, usize)> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let (mut sum, mut lo, mut hi) = (
                    DVec3::ZERO,
                    DVec3::splat(f64::INFINITY),
                    DVec3::splat(f64::NEG_INFINITY),
                );
                // Every sixteenth block is plenty for a centre and an extent
                // that only condition the sums.
                let end = ((c + 1) * CHUNK).min(self.len());
                let mut count = 0usize;
                for start in (c * CHUNK..end).step_by(CONDITIONING_STRIDE * LANES) {
                    let n = LANES.min(end - start);
                    let block = self.block_positions(&ctx, start, n);
                    for lane in 0..n {
                        if let Some(p) = block.get(lane) {
                            sum += p;
                            lo = lo.min(p);
                            hi = hi.max(p);
                            count += 1;
                        }
                    }
                }
                (sum, lo, hi, count)
            })
            .collect();
        let (mut sum, mut lo, mut hi) = (
            DVec3::ZERO,
            DVec3::splat(f64::INFINITY),
            DVec3::splat(f64::NEG_INFINITY),
        );
        let mut count = 0;
        for (s, l, h, n) in first {
            sum += s;
            lo = lo.min(l);
            hi = hi.max(h);
            count += n;
        }
        let centre = if count > 0 { sum / count as f64 } else { DVec3::ZERO };
        self.centre_n = centre.x;
        self.centre_e = centre.y;
        let extent = (centre.x - lo.x)
            .max(hi.x - centre.x)
            .max(centre.y - lo.y)
            .max(hi.y - centre.y)
            .max(1.0);
        // A power of two at least the extent: dividing by it is multiplying
        // by its exact reciprocal, so the hot loop multiplies.
        self.inv_scale = 1.0 / power_of_two_at_least(extent);
        // Reference coefficients start at zero; reduced() then gives z − 0.
        let terms = surface.terms();
        let partial: Vec<(Accumulator, Vec<usize>)> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut acc = Accumulator::new();
                let mut row = [0.0; 6];
                let mut missing = Vec::new();
                self.for_each_position(&ctx, c, |i, p| {
                    let Some(p) = p else {
                        missing.push(i);
                        return;
                    };
                    let (x, y, _) = self.reduced(p);
                    let z = p.z - centre.z;
                    surface.design_row(x, y, &mut row);
                    for a in 0..terms {
                        for b in 0..=a {
                            acc.ata[a][b] += row[a] * row[b];
                        }
                        acc.atz[a] += row[a] * z;
                    }
                    acc.zz += z * z;
                    acc.count += 1;
                });
                (acc, missing)
            })
            .collect();
        // Soundings with no solution for their recorded geometry (cones
        // that do not meet, a ray that turns) are left out and counted; the
        // sums above already skip them.
        let mut missing: Vec<usize> = partial.iter().flat_map(|(_, m)| m.iter().copied()).collect();
        missing.sort_unstable();
        missing.dedup();
        if let Some(&first) = missing.first() {
            self.unsolvable = Some(Unsolvable {
                count: missing.len(),
                first: self.soundings.get(first).expect("a kept sounding"),
            });
            self.remove_soundings(&missing);
            if self.soundings.len() < needed {
                return Err(FitnessError::TooFewSoundings {
                    found: self.soundings.len(),
                    needed,
                });
            }
        }
        let mut total = Accumulator::new();
        for (p, _) in &partial {
            total.add(p, terms);
        }
        for a in 0..terms {
            for b in a + 1..terms {
                total.ata[a][b] = total.ata[b][a];
            }
        }
        let mut coefficients = solve_spd(&total.ata, &total.atz, terms).unwrap_or([0.0; 6]);
        // These are the normal equations of the uncorrected soundings, so
        // their RMS about the surface comes for free.
        let explained: f64 = (0..terms).map(|k| coefficients[k] * total.atz[k]).sum();
        self.rms_uncorrected_m = if total.count > 0 && solve_spd(&total.ata, &total.atz, terms).is_some() {
            ((total.zz - explained).max(0.0) / total.count as f64).sqrt()
        } else {
            f64::INFINITY
        };
        coefficients[0] += centre.z;
        self.reference_coefficients = coefficients;
        Ok(())
    }

    /// Centred, scaled horizontal coordinates of `p` and its depth less the
    /// reference surface there.
    #[inline]
    pub(super) fn reduced(&self, p: DVec3) -> (f64, f64, f64) {
        let x = (p.x - self.centre_n) * self.inv_scale;
        let y = (p.y - self.centre_e) * self.inv_scale;
        let mut row = [0.0; 6];
        self.surface.design_row(x, y, &mut row);
        let terms = self.surface.terms();
        let reference: f64 = (0..terms).map(|k| row[k] * self.reference_coefficients[k]).sum();
        (x, y, p.z - reference)
    }

    /// Design rows (1, x, y, x², xy, y² in centred, scaled coordinates) and
    /// reference-reduced depths of a block's lanes, as [`Self::reduced`]
    /// computes them; lanes not `used` are exact zeros (selects, not
    /// products, so that a NaN there cannot leak in).
    #[inline(always)]
    pub(super) fn reduce_lanes(&self, out: &BlockOutputs, used: &[bool; LANES]) -> ([[f64; LANES]; 6], [f64; LANES]) {
        let coef = self.reference_coefficients;
        let mut rows = [[0.0; LANES]; 6];
        let mut z = [0.0; LANES];
        for l in 0..LANES {
            let x = if used[l] {
                (out.x[l] - self.centre_n) * self.inv_scale
            } else {
                0.0
            };
            let y = if used[l] {
                (out.y[l] - self.centre_e) * self.inv_scale
            } else {
                0.0
            };
            let row = [if used[l] { 1.0 } else { 0.0 }, x, y, x * x, x * y, y * y];
            // All six terms (the coefficients beyond the surface's are
            // zero): no inner loop, so that the lane loop vectorises.
            let reference = row[0] * coef[0]
                + row[1] * coef[1]
                + row[2] * coef[2]
                + row[3] * coef[3]
                + row[4] * coef[4]
                + row[5] * coef[5];
            z[l] = if used[l] { out.z[l] - reference } else { 0.0 };
            for k in 0..6 {
                rows[k][l] = row[k];
            }
        }
        (rows, z)
    }
}
