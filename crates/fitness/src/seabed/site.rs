//! One seabed surface shared by the lines of a calibration site: the
//! soundings of every line, re-georeferenced under one candidate, against
//! one regularised grid surface (and one vertical offset per line after the
//! first, for tide and draft differences between lines). Gives what a
//! Gauss–Newton step on the parameters with the surface eliminated needs
//! (the reduced normal equations `JᵀMJ` and the matching surface update),
//! the cost of a trial, and the surface alone at fixed parameters with its
//! noise estimate for any smoothing length.
//!
//! Residual of sounding i of line l: `r = z − S(n, e) − d_l`, S the
//! bilinear surface. Its derivative in a parameter q is
//! `∂z/∂q − S_n·∂n/∂q − S_e·∂e/∂q` (the sounding also slides across the
//! surface's slope: yaw and lever-arm errors move soundings by metres), and
//! in the surface nodes `−w` (the bilinear weights). The cost is
//! `Φ = Σr² + μ·sᵀPs`.

use super::grid::{GridPoint, SeabedGrid};
use super::layout::SiteLayout;
use super::system::{Factored, HatTraces, SurfaceSystem};
use super::{SeabedSurfaceConfig, SiteError};
use crate::evaluator::{FitnessEvaluator, MAX_LINEARIZED, SoundingJacobian};
use faer::Mat;
use glam::DVec3;
use wobble_motion::ErrorParameters;

/// The lines of a site on one grid.
pub struct SiteSurface<'a> {
    lines: Vec<&'a FitnessEvaluator>,
    grid: SeabedGrid,
    system: SurfaceSystem,
    density_per_m2: f64,
    soundings: usize,
    line_offsets: bool,
    line_overlap: Vec<f64>,
}

/// The reduced Gauss–Newton system at (parameters, surface, offsets).
#[derive(Debug, Clone)]
pub struct SiteLinearization {
    /// Parameters in the system: the `k` perturbed ones, then one offset per
    /// line after the first (when fitted).
    pub unknowns: usize,
    /// `JᵀMJ`, row-major (M removes what the surface absorbs).
    pub reduced_jtj: Vec<f64>,
    /// Right-hand side: the Gauss–Newton step `δ` solves `JᵀMJ·δ = rhs`.
    pub rhs: Vec<f64>,
    /// Surface update for δ = 0 (the surface's own Gauss–Newton step).
    surface_shift: Vec<f64>,
    /// What that update alone takes off Φ in the linearised model, m²
    /// (zero when the surface is already the one fitted at these
    /// parameters): a step `δ` is predicted to take off this and
    /// `2·rhsᵀδ − δᵀ·JᵀMJ·δ`.
    pub shift_reduction: f64,
    /// Surface update per unit of each unknown (nodes × unknowns).
    surface_gain: Mat<f64>,
    /// Φ = Σr² + μ·sᵀPs at the linearisation point.
    pub cost: f64,
    /// Σr², m².
    pub sum_sq_m2: f64,
    /// Soundings.
    pub count: usize,
}

impl SiteLinearization {
    /// The surface after a step `delta` of the unknowns (`surface` the one
    /// linearised about): the surface's least-squares response.
    pub fn surface_after(&self, surface: &[f64], delta: &[f64]) -> Vec<f64> {
        (0..surface.len())
            .map(|i| {
                let mut s = surface[i] + self.surface_shift[i];
                for (j, d) in delta.iter().enumerate() {
                    s += self.surface_gain[(i, j)] * d;
                }
                s
            })
            .collect()
    }
}

/// The surface fitted at fixed parameters, for one smoothing length.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceEstimate {
    /// Smoothing length, m.
    pub smoothing_m: f64,
    /// Node values, m.
    pub surface: Vec<f64>,
    /// Line offsets (first line 0), m.
    pub offsets_m: Vec<f64>,
    /// Σr², m².
    pub sum_sq_m2: f64,
    /// Soundings.
    pub count: usize,
    /// Traces of the fit's hat matrix (estimated): its effective number of
    /// parameters and what it absorbs of the residual degrees of freedom
    /// (`None` when not asked for).
    pub hat: Option<HatTraces>,
}

impl SurfaceEstimate {
    /// Residual degrees of freedom with `other` further parameters fitted
    /// (the calibration's): `n − (2·tr S − tr SᵀS) − offsets − other`.
    /// (`None` without the traces).
    pub fn residual_dof(&self, other: usize) -> Option<f64> {
        let fitted = self.hat?.absorbed() + self.offsets_m.len().saturating_sub(1) as f64 + other as f64;
        Some((self.count as f64 - fitted).max(1.0))
    }
    /// Noise estimate `Σr² / residual_dof(other)`, m² (`None` without the
    /// traces).
    pub fn noise_variance_m2(&self, other: usize) -> Option<f64> {
        Some(self.sum_sq_m2 / self.residual_dof(other)?)
    }
}

/// The surface's normal equations at fixed parameters (see
/// [`SiteSurface::surface_equations`]).
#[derive(Debug, Clone)]
pub struct SurfaceEquations {
    gram: Vec<f64>,
    b_z: Vec<f64>,
    /// Per node and offset: Σw of that line's soundings.
    line_weights: Mat<f64>,
    line_counts: Vec<f64>,
    line_z: Vec<f64>,
    zz: f64,
    count: usize,
    /// The depths above are less this one (the first sounding's), so that
    /// `zz` and the rest are sums over the relief and the noise rather than
    /// the depth and Σr² from their expansion keeps its digits; the
    /// thin-plate penalty does not see a constant, so the fitted surface is
    /// the one of the depths themselves less it.
    reference_m: Option<f64>,
}

/// One sounding's part of the linearisation.
struct Record {
    point: GridPoint,
    residual: f64,
    jacobian: [f64; MAX_LINEARIZED],
}

/// One chunk's sums over the parameters: the first `k` unknowns are the
/// parameters, the next (when the line has an offset) its offset, whose
/// derivative is −1.
#[derive(Default)]
struct ChunkSums {
    jtj: [[f64; MAX_LINEARIZED + 1]; MAX_LINEARIZED + 1],
    jtr: [f64; MAX_LINEARIZED + 1],
    sum_sq: f64,
}

impl ChunkSums {
    #[inline]
    fn add(&mut self, rec: &Record, k: usize, offset: bool) {
        let mut j = [0.0; MAX_LINEARIZED + 1];
        j[..k].copy_from_slice(&rec.jacobian[..k]);
        let n = if offset {
            j[k] = -1.0;
            k + 1
        } else {
            k
        };
        for a in 0..n {
            self.jtr[a] += j[a] * rec.residual;
            for c in 0..n {
                self.jtj[a][c] += j[a] * j[c];
            }
        }
        self.sum_sq += rec.residual * rec.residual;
    }
}

/// Chunks processed together before their records are merged in order.
const BATCH_CHUNKS: usize = 16;

/// Hutchinson probes for the hat matrix's traces: the relative error of
/// the residual degrees of freedom is about `sqrt(2·tr S / probes) / n`,
/// below 10⁻³ for any site with more than a few thousand soundings.
const PROBES: usize = 4;

impl<'a> SiteSurface<'a> {
    /// The lines' soundings under `params` define the grid (with the pad);
    /// no memory per sounding beyond the lines' ([`SiteLayout::streamed`]).
    pub fn new(
        lines: Vec<&'a FitnessEvaluator>,
        params: &ErrorParameters,
        config: &SeabedSurfaceConfig,
    ) -> Result<Self, SiteError> {
        let layout = SiteLayout::streamed(&lines, params, config)?;
        Self::on_layout(lines, layout)
    }

    /// The lines on a layout made from them ([`SiteLayout::new`] with the
    /// same lines in the same order); `Err(LayoutMismatch)` for other lines.
    pub fn on_layout(lines: Vec<&'a FitnessEvaluator>, layout: SiteLayout) -> Result<Self, SiteError> {
        let soundings: usize = lines.iter().map(|l| l.len()).sum();
        if lines.len() != layout.line_overlap.len() || soundings != layout.soundings {
            return Err(SiteError::LayoutMismatch);
        }
        let SiteLayout {
            grid,
            system,
            density_per_m2,
            soundings,
            line_offsets,
            line_overlap,
        } = layout;
        Ok(Self {
            lines,
            grid,
            system,
            density_per_m2,
            soundings,
            line_offsets,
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
    /// Soundings over all lines.
    pub fn soundings(&self) -> usize {
        self.soundings
    }
    /// Soundings per m² over the area covered.
    pub fn density_per_m2(&self) -> f64 {
        self.density_per_m2
    }
    /// Number of line offsets fitted (lines after the first, or none).
    pub fn offsets(&self) -> usize {
        if self.line_offsets { self.lines.len() - 1 } else { 0 }
    }
    /// The penalty weight of a smoothing length: `μ = ρ·(L/2π)⁴`.
    pub fn weight_of(&self, smoothing_m: f64) -> f64 {
        self.density_per_m2 * (smoothing_m / std::f64::consts::TAU).powi(4)
    }

    fn offset_index(&self, line: usize) -> Option<usize> {
        (self.line_offsets && line > 0).then(|| line - 1)
    }

    /// The surface (and line offsets) fitted at fixed `params` for each
    /// smoothing length: one pass over the soundings, then one
    /// factorisation per length.
    pub fn fit_surfaces(
        &self,
        params: &ErrorParameters,
        smoothing_m: &[f64],
    ) -> Result<Vec<SurfaceEstimate>, SiteError> {
        let equations = self.surface_equations(params)?;
        smoothing_m
            .iter()
            .map(|&l| self.estimate(&equations, l, true))
            .collect()
    }

    /// The surface's normal equations at fixed `params` (one pass over the
    /// soundings), for [`Self::estimate`] at any smoothing length.
    pub fn surface_equations(&self, params: &ErrorParameters) -> Result<SurfaceEquations, SiteError> {
        let nodes = self.grid.nodes();
        let offsets = self.offsets();
        let mut e = SurfaceEquations {
            gram: vec![0.0; self.system.entries()],
            b_z: vec![0.0; nodes],
            line_weights: Mat::<f64>::zeros(nodes, offsets),
            line_counts: vec![0.0; offsets],
            line_z: vec![0.0; offsets],
            zz: 0.0,
            count: 0,
            reference_m: None,
        };
        for (l, line) in self.lines.iter().enumerate() {
            let offset = self.offset_index(l);
            for start in (0..line.chunks()).step_by(BATCH_CHUNKS) {
                let batch = line
                    .sounding_positions(params, start..start + BATCH_CHUNKS, |_, rows| {
                        rows.iter()
                            .map(|p| self.grid.locate(p.x, p.y).map(|g| (g, p.z)))
                            .collect::<Option<Vec<_>>>()
                    })
                    .ok_or(SiteError::Unsolvable)?;
                for chunk in batch {
                    for (g, z) in chunk.ok_or(SiteError::OffGrid)? {
                        let z = z - *e.reference_m.get_or_insert(z);
                        self.system.add_weights(g.cell, &g.weights, &mut e.gram);
                        for k in 0..4 {
                            e.b_z[g.nodes[k] as usize] += g.weights[k] * z;
                            if let Some(o) = offset {
                                e.line_weights[(g.nodes[k] as usize, o)] += g.weights[k];
                            }
                        }
                        if let Some(o) = offset {
                            e.line_counts[o] += 1.0;
                            e.line_z[o] += z;
                        }
                        e.zz += z * z;
                        e.count += 1;
                    }
                }
            }
        }
        Ok(e)
    }

    /// The surface fitted to `equations` at one smoothing length, with its
    /// residual sum of squares and, if `traces`, its hat matrix's traces
    /// (one more solve with 16 right-hand sides).
    pub fn estimate(
        &self,
        equations: &SurfaceEquations,
        smoothing_m: f64,
        traces: bool,
    ) -> Result<SurfaceEstimate, SiteError> {
        let e = equations;
        let nodes = self.grid.nodes();
        let factored = self.system.factor(&e.gram, self.weight_of(smoothing_m))?;
        let (mut surface, offsets_m) =
            self.solve_with_offsets(&factored, &e.b_z, &e.line_weights, &e.line_counts, &e.line_z);
        // Σr² = Σ(z − wᵀs − d)², expanded.
        let gs = self.system.multiply(&e.gram, &surface);
        let mut sum_sq = e.zz - 2.0 * dot(&surface, &e.b_z) + dot(&surface, &gs);
        for o in 0..e.line_counts.len() {
            let d = offsets_m[o + 1];
            let ws: f64 = (0..nodes).map(|i| e.line_weights[(i, o)] * surface[i]).sum();
            sum_sq += -2.0 * d * e.line_z[o] + 2.0 * d * ws + d * d * e.line_counts[o];
        }
        let hat = traces.then(|| self.system.hat_traces(&factored, &e.gram, PROBES));
        let reference = e.reference_m.unwrap_or(0.0);
        for v in &mut surface {
            *v += reference;
        }
        Ok(SurfaceEstimate {
            smoothing_m,
            surface,
            offsets_m,
            sum_sq_m2: sum_sq.max(0.0),
            count: e.count,
            hat,
        })
    }

    /// Solves `[[H, W], [Wᵀ, diag(n)]]·[s; d] = [b; Σz]` by eliminating s
    /// (`W` the lines' summed weights per node). Returns the surface and the
    /// offsets with the first line's 0 prepended.
    fn solve_with_offsets(
        &self,
        factored: &Factored,
        b: &[f64],
        line_weights: &Mat<f64>,
        line_counts: &[f64],
        line_z: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let nodes = b.len();
        let m = line_counts.len();
        let mut rhs = Mat::<f64>::zeros(nodes, m + 1);
        for i in 0..nodes {
            rhs[(i, 0)] = b[i];
            for o in 0..m {
                rhs[(i, o + 1)] = line_weights[(i, o)];
            }
        }
        factored.solve_in_place(&mut rhs);
        // Schur on the offsets: (diag(n) − WᵀH⁻¹W)·d = Σz − WᵀH⁻¹b.
        let mut offsets = vec![0.0; m + 1];
        if m > 0 {
            let schur = Mat::<f64>::from_fn(m, m, |a, c| {
                let wt: f64 = (0..nodes).map(|i| line_weights[(i, a)] * rhs[(i, c + 1)]).sum();
                (if a == c { line_counts[a] } else { 0.0 }) - wt
            });
            let mut r = Mat::<f64>::from_fn(m, 1, |a, _| {
                line_z[a] - (0..nodes).map(|i| line_weights[(i, a)] * rhs[(i, 0)]).sum::<f64>()
            });
            if let Ok(llt) = schur.llt(faer::Side::Lower) {
                faer::linalg::solvers::Solve::solve_in_place(&llt, r.as_mut());
                for a in 0..m {
                    offsets[a + 1] = r[(a, 0)];
                }
            }
        }
        let surface = (0..nodes)
            .map(|i| rhs[(i, 0)] - (0..m).map(|o| rhs[(i, o + 1)] * offsets[o + 1]).sum::<f64>())
            .collect();
        (surface, offsets)
    }

    /// Every sounding's (north, east, residual) about `estimate` under
    /// `params`, line by line in sounding order (residual
    /// `z − S(n, e) − d_line`, m); for pictures of what the surface leaves.
    pub fn residuals(
        &self,
        params: &ErrorParameters,
        estimate: &SurfaceEstimate,
    ) -> Result<Vec<Vec<[f64; 3]>>, SiteError> {
        self.lines
            .iter()
            .enumerate()
            .map(|(l, line)| {
                let d = self.offset_index(l).map_or(0.0, |o| estimate.offsets_m[o + 1]);
                let parts = line
                    .sounding_positions(params, 0..line.chunks(), |_, rows| {
                        rows.iter()
                            .map(|p| {
                                let g = self.grid.locate(p.x, p.y)?;
                                Some([p.x, p.y, p.z - g.evaluate(&estimate.surface).0 - d])
                            })
                            .collect::<Option<Vec<_>>>()
                    })
                    .ok_or(SiteError::Unsolvable)?;
                let mut out = Vec::with_capacity(line.len());
                for part in parts {
                    out.extend(part.ok_or(SiteError::OffGrid)?);
                }
                Ok(out)
            })
            .collect()
    }

    /// The penalty part of Φ, `μ·sᵀPs`, for a smoothing length.
    pub fn penalty_cost(&self, surface: &[f64], smoothing_m: f64) -> f64 {
        self.weight_of(smoothing_m) * self.system.penalty_of(surface)
    }

    /// Φ = Σr² + μ·sᵀPs at (params, surface, offsets); `Err(OffGrid)` if a
    /// sounding is off the grid.
    pub fn cost(
        &self,
        params: &ErrorParameters,
        surface: &[f64],
        offsets_m: &[f64],
        smoothing_m: f64,
    ) -> Result<f64, SiteError> {
        let mut sum_sq = 0.0;
        for (l, line) in self.lines.iter().enumerate() {
            let d = self.offset_index(l).map_or(0.0, |o| offsets_m[o + 1]);
            let parts = line
                .sounding_positions(params, 0..line.chunks(), |_, rows| {
                    let mut s = 0.0;
                    for p in rows {
                        let g = self.grid.locate(p.x, p.y)?;
                        let r = p.z - g.evaluate(surface).0 - d;
                        s += r * r;
                    }
                    Some(s)
                })
                .ok_or(SiteError::Unsolvable)?;
            for part in parts {
                sum_sq += part.ok_or(SiteError::OffGrid)?;
            }
        }
        Ok(sum_sq + self.weight_of(smoothing_m) * self.system.penalty_of(surface))
    }

    /// The reduced Gauss–Newton system about (base, surface, offsets) for
    /// the `perturbed` parameters (steps as in
    /// [`FitnessEvaluator::sounding_jacobians`]) and the line offsets.
    pub fn linearize(
        &self,
        base: &ErrorParameters,
        perturbed: &[ErrorParameters],
        steps: &[f64],
        surface: &[f64],
        offsets_m: &[f64],
        smoothing_m: f64,
    ) -> Result<SiteLinearization, SiteError> {
        let k = perturbed.len();
        if k > MAX_LINEARIZED {
            return Err(SiteError::TooManyParameters);
        }
        let m = self.offsets();
        let unknowns = k + m;
        let nodes = self.grid.nodes();
        let mu = self.weight_of(smoothing_m);
        let mut gram = vec![0.0; self.system.entries()];
        // b_q = Σ w·J_q (nodes × unknowns), b_r = Σ w·r.
        let mut b_q = vec![0.0; nodes * unknowns];
        let mut b_r = vec![0.0; nodes];
        let mut jtj = vec![0.0; unknowns * unknowns];
        let mut jtr = vec![0.0; unknowns];
        let mut sum_sq = 0.0;
        let mut count = 0;
        for (l, line) in self.lines.iter().enumerate() {
            let d = self.offset_index(l).map_or(0.0, |o| offsets_m[o + 1]);
            let offset_column = self.offset_index(l).map(|o| k + o);
            for start in (0..line.chunks()).step_by(BATCH_CHUNKS) {
                // Per chunk, in parallel: the records and the sums over
                // the parameters (k of them, plus this line's offset with
                // derivative −1, as the last of `k + 1`).
                let batch = line
                    .sounding_jacobians(base, perturbed, steps, start..start + BATCH_CHUNKS, |_, rows| {
                        let mut part = ChunkSums::default();
                        let records = rows
                            .iter()
                            .map(|row| {
                                let rec = record(&self.grid, row, surface, d, k)?;
                                part.add(&rec, k, offset_column.is_some());
                                Some(rec)
                            })
                            .collect::<Option<Vec<Record>>>()?;
                        Some((records, part))
                    })
                    .ok_or(SiteError::Unsolvable)?;
                for chunk in batch {
                    let (records, part) = chunk.ok_or(SiteError::OffGrid)?;
                    // Map the chunk's k (+ 1) unknowns to the site's.
                    let local = k + usize::from(offset_column.is_some());
                    let global = |a: usize| if a < k { a } else { offset_column.unwrap_or(a) };
                    for a in 0..local {
                        jtr[global(a)] += part.jtr[a];
                        for c in 0..local {
                            jtj[global(a) * unknowns + global(c)] += part.jtj[a][c];
                        }
                    }
                    sum_sq += part.sum_sq;
                    count += records.len();
                    for rec in &records {
                        let g = &rec.point;
                        self.system.add_weights(g.cell, &g.weights, &mut gram);
                        for (&node, &w) in g.nodes.iter().zip(&g.weights) {
                            let node = node as usize;
                            b_r[node] += w * rec.residual;
                            let row = &mut b_q[node * unknowns..(node + 1) * unknowns];
                            for (b, &jc) in row[..k].iter_mut().zip(&rec.jacobian[..k]) {
                                *b += w * jc;
                            }
                            if let Some(c) = offset_column {
                                row[c] -= w;
                            }
                        }
                    }
                }
            }
        }
        let factored = self.system.factor_in_place(gram, mu)?;
        // Linearised residual r + J·δ − wᵀ·δs; stationarity in δs gives
        // (G + μP)·δs = b_r − μ·P·s + b_q·δ, so δs = a + C·δ.
        let ps = self.system.penalty_times(surface);
        let mut rhs_mat = Mat::<f64>::zeros(nodes, unknowns + 1);
        for i in 0..nodes {
            rhs_mat[(i, 0)] = b_r[i] - mu * ps[i];
            for c in 0..unknowns {
                rhs_mat[(i, c + 1)] = b_q[i * unknowns + c];
            }
        }
        let surface_force: Vec<f64> = (0..nodes).map(|i| rhs_mat[(i, 0)]).collect();
        factored.solve_in_place(&mut rhs_mat);
        let surface_shift: Vec<f64> = (0..nodes).map(|i| rhs_mat[(i, 0)]).collect();
        let shift_reduction = dot(&surface_force, &surface_shift);
        let surface_gain = Mat::<f64>::from_fn(nodes, unknowns, |i, c| rhs_mat[(i, c + 1)]);
        // Stationarity in δ: Jᵀr + JᵀJ·δ − b_qᵀ·δs = 0, so
        // (JᵀJ − b_qᵀC)·δ = −Jᵀr + b_qᵀa.
        let mut reduced_jtj = vec![0.0; unknowns * unknowns];
        let mut rhs = vec![0.0; unknowns];
        for a in 0..unknowns {
            for c in 0..unknowns {
                let bc: f64 = (0..nodes).map(|i| b_q[i * unknowns + a] * surface_gain[(i, c)]).sum();
                reduced_jtj[a * unknowns + c] = jtj[a * unknowns + c] - bc;
            }
            let ba: f64 = (0..nodes).map(|i| b_q[i * unknowns + a] * surface_shift[i]).sum();
            rhs[a] = -jtr[a] + ba;
        }
        // Symmetrise (the two products differ by rounding only).
        for a in 0..unknowns {
            for c in 0..a {
                let v = 0.5 * (reduced_jtj[a * unknowns + c] + reduced_jtj[c * unknowns + a]);
                reduced_jtj[a * unknowns + c] = v;
                reduced_jtj[c * unknowns + a] = v;
            }
        }
        Ok(SiteLinearization {
            unknowns,
            reduced_jtj,
            rhs,
            surface_shift,
            shift_reduction,
            surface_gain,
            cost: sum_sq + mu * dot(surface, &ps),
            sum_sq_m2: sum_sq,
            count,
        })
    }
}

/// A sounding's grid point, residual and parameter derivatives.
#[inline]
fn record(grid: &SeabedGrid, row: &SoundingJacobian, surface: &[f64], offset_m: f64, k: usize) -> Option<Record> {
    let p: DVec3 = row.position;
    let point = grid.locate(p.x, p.y)?;
    let (value, slope_north, slope_east) = point.evaluate(surface);
    let mut jacobian = [0.0; MAX_LINEARIZED];
    for j in 0..k {
        let d = row.d_position[j];
        jacobian[j] = d.z - slope_north * d.x - slope_east * d.y;
    }
    Some(Record {
        point,
        residual: p.z - value - offset_m,
        jacobian,
    })
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests_support {
    use super::*;
    use crate::{SelectionConfig, SurfaceKind};
    use wobble_sim::{Seabed, SimConfig, simulate};

    /// Two short crossing lines over a rough seabed on coarse cells: a
    /// problem small enough to write every matrix out densely.
    pub(super) fn small_site() -> Vec<FitnessEvaluator> {
        (0..2)
            .map(|i| {
                let sim = simulate(&SimConfig {
                    seed: 70 + i,
                    pings: 24,
                    beams: Some(24),
                    heading_deg: 30.0 + 90.0 * i as f64,
                    line_centre_m: Some((0.0, 0.0)),
                    seabed: Some(Seabed::Undulating {
                        depth_m: 20.0,
                        slope_north: 0.01,
                        slope_east: 0.0,
                        components: vec![wobble_sim::Undulation {
                            amplitude_m: 0.3,
                            wavelength_m: 20.0,
                            direction_rad: 1.0,
                            phase_rad: 0.3,
                        }],
                    }),
                    errors: ErrorParameters::PAPER_COMBINED,
                    start_time_s: 1_700_000_000.0 + 500.0 * i as f64,
                    ..SimConfig::default()
                })
                .expect("simulates");
                FitnessEvaluator::new(&sim.survey, &SelectionConfig::default(), SurfaceKind::Plane).expect("prepares")
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::tests_support::*;
    use super::*;
    use faer::Side;
    use faer::linalg::solvers::DenseSolveCore;

    /// The reduced system and the surface update equal the Schur complement
    /// of the full Gauss–Newton normal equations over (parameters, offset,
    /// nodes), written out densely: `[[JᵀJ, Jᵀ(−W)], [(−W)ᵀJ, WᵀW + μP]]`.
    #[test]
    fn reduced_system_is_the_schur_complement_of_the_dense_one() {
        let lines = small_site();
        let refs: Vec<&FitnessEvaluator> = lines.iter().collect();
        let base = ErrorParameters {
            latency_s: 0.008,
            roll_scale: 1.015,
            yaw_misalignment_rad: 0.03,
            lever_arm_error_x_m: 0.4,
            lever_arm_error_y_m: 0.45,
            ..Default::default()
        };
        let site = SiteSurface::new(
            refs,
            &base,
            &SeabedSurfaceConfig {
                cell_m: Some(6.0),
                ..SeabedSurfaceConfig::default()
            },
        )
        .expect("site");
        let smoothing_m = 20.0;
        let mu = site.weight_of(smoothing_m);
        // A surface and offset away from the optimum, so every term counts.
        let fit = site.fit_surfaces(&base, &[smoothing_m]).expect("fits").remove(0);
        let surface: Vec<f64> = fit
            .surface
            .iter()
            .enumerate()
            .map(|(i, s)| s + 0.01 * (i % 3) as f64)
            .collect();
        let offsets = vec![0.0, 0.02];
        let steps = [1e-3, 1e-5];
        let perturbed = [
            ErrorParameters {
                lever_arm_error_x_m: base.lever_arm_error_x_m + steps[0],
                ..base
            },
            ErrorParameters {
                roll_scale: base.roll_scale + steps[1],
                ..base
            },
        ];
        let lin = site
            .linearize(&base, &perturbed, &steps, &surface, &offsets, smoothing_m)
            .expect("linearises");
        // Dense: rows per sounding; columns k = 2 parameters, 1 offset, nodes.
        let (k, m, nodes) = (2, 1, site.grid.nodes());
        let u = k + m;
        let mut rows: Vec<(Vec<f64>, f64)> = Vec::new();
        for (l, line) in lines.iter().enumerate() {
            let jac = line
                .sounding_jacobians(&base, &perturbed, &steps, 0..line.chunks(), |_, r| r.to_vec())
                .expect("solvable")
                .concat();
            for row in jac {
                let rec = record(&site.grid, &row, &surface, offsets[l], k).expect("on grid");
                let mut dense = vec![0.0; u + nodes];
                dense[..k].copy_from_slice(&rec.jacobian[..k]);
                if l == 1 {
                    dense[k] = -1.0;
                }
                for (&n, &w) in rec.point.nodes.iter().zip(&rec.point.weights) {
                    dense[u + n as usize] -= w;
                }
                rows.push((dense, rec.residual));
            }
        }
        let size = u + nodes;
        let mut normal = Mat::<f64>::zeros(size, size);
        let mut gradient = vec![0.0; size];
        for (row, r) in &rows {
            for a in 0..size {
                gradient[a] += row[a] * r;
                for b in 0..size {
                    normal[(a, b)] += row[a] * row[b];
                }
            }
        }
        // Penalty on the node block, and its gradient μ·P·s.
        let unit = |i: usize| (0..nodes).map(|j| f64::from(u8::from(i == j))).collect::<Vec<f64>>();
        for i in 0..nodes {
            let column = site.system.penalty_times(&unit(i));
            for j in 0..nodes {
                normal[(u + j, u + i)] += mu * column[j];
            }
        }
        let ps = site.system.penalty_times(&surface);
        for i in 0..nodes {
            gradient[u + i] += mu * ps[i];
        }
        // Schur complement on the first u unknowns; step −N⁻¹g.
        let inv = normal.llt(Side::Lower).expect("positive definite").inverse();
        let step: Vec<f64> = (0..size)
            .map(|a| -(0..size).map(|b| inv[(a, b)] * gradient[b]).sum::<f64>())
            .collect();
        let small = Mat::<f64>::from_fn(u, u, |a, b| inv[(a, b)]);
        let schur = small.llt(Side::Lower).expect("positive definite").inverse();
        for a in 0..u {
            for b in 0..u {
                let (x, y) = (lin.reduced_jtj[a * u + b], schur[(a, b)]);
                assert!(
                    (x - y).abs() <= 1e-6 * (y.abs() + schur[(a, a)].abs()),
                    "JᵀMJ[{a}][{b}] {x} vs {y}"
                );
            }
        }
        // The reduced step and the surface's response to it.
        let reduced = Mat::<f64>::from_fn(u, u, |a, b| lin.reduced_jtj[a * u + b]);
        let reduced_inv = reduced.llt(Side::Lower).expect("positive definite").inverse();
        let delta: Vec<f64> = (0..u)
            .map(|a| (0..u).map(|b| reduced_inv[(a, b)] * lin.rhs[b]).sum())
            .collect();
        for a in 0..u {
            assert!(
                (delta[a] - step[a]).abs() <= 1e-6 * step[a].abs().max(1e-9),
                "δ[{a}] {} vs {}",
                delta[a],
                step[a]
            );
        }
        let after = lin.surface_after(&surface, &delta);
        for i in 0..nodes {
            assert!((after[i] - surface[i] - step[u + i]).abs() < 1e-7, "node {i}");
        }
        // The cost at the linearisation point.
        let cost = site.cost(&base, &surface, &offsets, smoothing_m).expect("on grid");
        assert!((cost - lin.cost).abs() <= 1e-9 * cost);
    }
}

#[cfg(test)]
mod slope_tests {
    use super::tests_support::*;
    use super::*;

    /// Each residual's derivative (including the slide across the surface's
    /// slope) predicts its change under a small parameter step with the
    /// surface held; soundings that cross a cell edge (a kink of the
    /// bilinear slope) are allowed to disagree.
    #[test]
    fn residual_derivatives_predict_the_change_with_the_surface_held() {
        let lines = small_site();
        let base = ErrorParameters::PAPER_COMBINED;
        let site = SiteSurface::new(
            lines.iter().collect(),
            &base,
            &SeabedSurfaceConfig {
                cell_m: Some(6.0),
                ..SeabedSurfaceConfig::default()
            },
        )
        .expect("site");
        let surface = site.fit_surfaces(&base, &[10.0]).expect("fits").remove(0).surface;
        // Yaw moves soundings sideways by up to ~1 mm per 1e-5 rad here:
        // without the slope term the prediction misses the slope × motion.
        let h = 1e-5;
        let moved = ErrorParameters {
            yaw_misalignment_rad: base.yaw_misalignment_rad + h,
            ..base
        };
        let (mut checked, mut disagree, mut slope_matters) = (0, 0, 0);
        for line in &lines {
            let rows = line
                .sounding_jacobians(&base, &[moved], &[h], 0..line.chunks(), |_, r| r.to_vec())
                .expect("solvable")
                .concat();
            let after = line.positions_all(&moved).expect("solvable");
            for (row, p) in rows.iter().zip(&after) {
                let rec = record(&site.grid, row, &surface, 0.0, 1).expect("on grid");
                let g = site.grid.locate(p.x, p.y).expect("on grid");
                let r_after = p.z - g.evaluate(&surface).0;
                let change = (r_after - rec.residual) / h;
                let scale = change.abs().max(1e-3);
                checked += 1;
                if (change - rec.jacobian[0]).abs() > 1e-3 * scale {
                    disagree += 1;
                }
                if (change - row.d_position[0].z).abs() > 1e-2 * scale {
                    slope_matters += 1;
                }
            }
        }
        assert!(disagree * 100 <= checked, "{disagree} of {checked} disagree");
        assert!(
            slope_matters * 2 > checked,
            "the slope term matters for only {slope_matters} of {checked}"
        );
    }
}
