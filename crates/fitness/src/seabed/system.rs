//! The surface's normal equations `(G + μ·P)·s = b`: `G = Σ w·wᵀ` from the
//! soundings' bilinear weights, `P = RᵀR` the curvature penalty, both on one
//! fixed sparsity pattern (a node couples to its 3×3 neighbours and to the
//! nodes two away along north and east), so the symbolic Cholesky
//! factorisation is computed once per grid and reused for every numeric one.
//!
//! The penalty approximates `∫ (s_nn² + 2·s_ne² + s_ee²) dA` (the thin-plate
//! energy; a plane costs nothing) by second differences: for a sinusoid of
//! wavenumber k it is `k⁴·∫s²`, so against a data term of `ρ·∫(s − z)²`
//! (ρ soundings per m²) the fit passes a wavelength λ with the gain
//! `1 / (1 + (μ/ρ)·(2π/λ)⁴)`: half strength at `λ = L = 2π·(μ/ρ)^¼`, i.e.
//! `μ = ρ·(L/2π)⁴`, which is how a smoothing length is turned into a weight.

use super::grid::SeabedGrid;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, factorize_symbolic_cholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};
use rand::{RngExt as _, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::{Arc, Mutex};

/// The sparsity pattern (lower triangle, compressed columns), the penalty
/// on it and the reusable symbolic factorisation.
#[derive(Debug, Clone)]
pub struct SurfaceSystem {
    symbolic_pattern: SymbolicSparseColMat<u32>,
    symbolic: Arc<SymbolicCholesky<u32>>,
    /// The values of the last factorisation dropped, for the next one: the
    /// factor of a 1 m grid holds about a hundred values per node, and
    /// fresh pages for each of a site's factorisations cost more time than
    /// filling them (a factor is only needed by one computation at a
    /// time, so this adds nothing to the peak memory).
    spare: SpareFactor,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    /// `P = RᵀR` on the pattern.
    penalty: Vec<f64>,
    /// Per cell of the grid's rectangle, the slots of the ten entries
    /// (a ≥ b in node order) a sounding in it adds to, in the order of
    /// [`CELL_PAIRS`]; zeros for inactive cells.
    cell_slots: Vec<[u32; 10]>,
}

/// The ten (a, b) corner pairs of a cell's 4×4 outer product that reach
/// the lower triangle (each unordered pair once, diagonals included).
const CELL_PAIRS: [(usize, usize); 10] = [
    (0, 0),
    (1, 1),
    (2, 2),
    (3, 3),
    (0, 1),
    (0, 2),
    (0, 3),
    (1, 2),
    (1, 3),
    (2, 3),
];

/// A numeric factorisation of `G + μ·P`; its values go back to the
/// system when it is dropped.
pub struct Factored<'a> {
    system: &'a SurfaceSystem,
    values: Vec<f64>,
}

impl Drop for Factored<'_> {
    fn drop(&mut self) {
        self.system.spare.put(std::mem::take(&mut self.values));
    }
}

/// The values of one factorisation kept for the next (a copy of the system
/// starts without one).
#[derive(Debug, Default)]
struct SpareFactor(Mutex<Vec<f64>>);

impl SpareFactor {
    fn take(&self) -> Vec<f64> {
        self.0.lock().map(|mut v| std::mem::take(&mut *v)).unwrap_or_default()
    }

    fn put(&self, values: Vec<f64>) {
        if let Ok(mut spare) = self.0.lock() {
            if values.capacity() > spare.capacity() {
                *spare = values;
            }
        }
    }
}

impl Clone for SpareFactor {
    fn clone(&self) -> Self {
        Self::default()
    }
}

/// Errors of the sparse algebra (out of memory, or a matrix that is not
/// positive definite: a grid part with too few soundings to fix a plane).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SystemError {
    /// The factorisation failed.
    #[error("the seabed surface's normal equations could not be factorised ({0})")]
    Factorisation(String),
}

impl SurfaceSystem {
    /// The pattern and penalty of `grid` (penalty rows only where every node
    /// of a stencil is active).
    pub fn new(grid: &SeabedGrid) -> Result<Self, SystemError> {
        let n = grid.nodes();
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::with_capacity(7 * n);
        col_ptr.push(0u32);
        const OFFSETS: [(i64, i64); 13] = [
            (0, 0),
            (1, 0),
            (2, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
            (0, 2),
            (-1, -1),
            (0, -1),
            (1, -1),
            (-1, 0),
            (-2, 0),
            (0, -2),
        ];
        let mut rows = Vec::with_capacity(13);
        for j in 0..n {
            let (r, c) = grid.node_rc(j);
            rows.clear();
            for (dr, dc) in OFFSETS {
                if let Some(i) = grid.node_at(r + dr, c + dc) {
                    if i as usize >= j {
                        rows.push(i);
                    }
                }
            }
            rows.sort_unstable();
            rows.dedup();
            row_idx.extend_from_slice(&rows);
            col_ptr.push(row_idx.len() as u32);
        }
        let symbolic_pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr.clone(), None, row_idx.clone());
        let symbolic = factorize_symbolic_cholesky(
            symbolic_pattern.as_ref(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(|e| SystemError::Factorisation(format!("{e:?}")))?;
        let mut system = Self {
            symbolic_pattern,
            symbolic: Arc::new(symbolic),
            spare: SpareFactor::default(),
            col_ptr,
            row_idx,
            penalty: Vec::new(),
            cell_slots: Vec::new(),
        };
        let mut cell_slots = vec![[0u32; 10]; grid.cells()];
        for (cell, slots) in cell_slots.iter_mut().enumerate() {
            let Some(nodes) = grid.cell_nodes(cell) else { continue };
            for (k, &(a, b)) in CELL_PAIRS.iter().enumerate() {
                let (hi, lo) = (nodes[a].max(nodes[b]), nodes[a].min(nodes[b]));
                // The pattern holds every pair of one cell's corners.
                slots[k] = system.slot(hi, lo).map_or(u32::MAX, |s| s as u32);
            }
        }
        system.cell_slots = cell_slots;
        system.penalty = vec![0.0; system.row_idx.len()];
        let h = grid.cell_m();
        // The stencils, scaled so that the sum of squares approximates the
        // integral: a second difference is Δ²s/h², over an area h².
        let second = [1.0 / h, -2.0 / h, 1.0 / h];
        let cross = std::f64::consts::SQRT_2 / h;
        let twist = [cross, -cross, -cross, cross];
        let mut penalty = std::mem::take(&mut system.penalty);
        for j in 0..n {
            let (r, c) = grid.node_rc(j);
            let along_north = [grid.node_at(r - 1, c), Some(j as u32), grid.node_at(r + 1, c)];
            let along_east = [grid.node_at(r, c - 1), Some(j as u32), grid.node_at(r, c + 1)];
            let cell = [
                Some(j as u32),
                grid.node_at(r + 1, c),
                grid.node_at(r, c + 1),
                grid.node_at(r + 1, c + 1),
            ];
            system.add_outer(&along_north, &second, &mut penalty);
            system.add_outer(&along_east, &second, &mut penalty);
            system.add_outer(&cell, &twist, &mut penalty);
        }
        system.penalty = penalty;
        Ok(system)
    }

    /// Adds `c·cᵀ` over `nodes` (if all are active) to `values`.
    fn add_outer(&self, nodes: &[Option<u32>], coefficients: &[f64], values: &mut [f64]) {
        if nodes.iter().any(Option::is_none) {
            return;
        }
        for (a, na) in nodes.iter().enumerate() {
            for (b, nb) in nodes.iter().enumerate() {
                let (na, nb) = (na.unwrap_or(0), nb.unwrap_or(0));
                if na >= nb {
                    if let Some(slot) = self.slot(na, nb) {
                        values[slot] += coefficients[a] * coefficients[b];
                    }
                }
            }
        }
    }

    fn slot_in(col_ptr: &[u32], row_idx: &[u32], row: u32, col: u32) -> Option<usize> {
        let (start, end) = (col_ptr[col as usize] as usize, col_ptr[col as usize + 1] as usize);
        row_idx[start..end].binary_search(&row).ok().map(|k| start + k)
    }

    /// Position of entry (row ≥ col) in the values, if on the pattern.
    #[inline]
    pub fn slot(&self, row: u32, col: u32) -> Option<usize> {
        Self::slot_in(&self.col_ptr, &self.row_idx, row, col)
    }

    /// Number of stored entries (lower triangle).
    pub fn entries(&self) -> usize {
        self.row_idx.len()
    }

    /// Number of unknowns.
    pub fn nodes(&self) -> usize {
        self.col_ptr.len() - 1
    }

    /// Adds the outer product of a sounding's weights (in cell `cell` of
    /// the grid's rectangle, an active one) to `values`: `w·wᵀ` on the
    /// lower triangle, each unordered pair of corners once.
    #[inline]
    pub fn add_weights(&self, cell: u32, weights: &[f64; 4], values: &mut [f64]) {
        let slots = &self.cell_slots[cell as usize];
        for (k, &(a, b)) in CELL_PAIRS.iter().enumerate() {
            if let Some(v) = values.get_mut(slots[k] as usize) {
                *v += weights[a] * weights[b];
            }
        }
    }

    /// Factorises `G + μ·P` (`gram` the values of G on the pattern).
    pub fn factor(&self, gram: &[f64], mu: f64) -> Result<Factored<'_>, SystemError> {
        self.factor_in_place(gram.to_vec(), mu)
    }

    /// [`Self::factor`] taking G's values, which become `G + μ·P` (no
    /// second copy of the matrix beside the factorisation).
    pub fn factor_in_place(&self, mut values: Vec<f64>, mu: f64) -> Result<Factored<'_>, SystemError> {
        for (v, p) in values.iter_mut().zip(&self.penalty) {
            *v += mu * p;
        }
        let matrix = SparseColMatRef::new(self.symbolic_pattern.as_ref(), &values);
        let mut factor = self.spare.take();
        factor.clear();
        factor
            .try_reserve_exact(self.symbolic.len_val())
            .map_err(|e| SystemError::Factorisation(format!("{e:?}")))?;
        factor.resize(self.symbolic.len_val(), 0.0);
        // One thread: faer's parallel kernels were measured slower than
        // sequential ones on this machine's two shared cores.
        let par = Par::Seq;
        let mut scratch = MemBuffer::try_new(
            self.symbolic
                .factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| SystemError::Factorisation(format!("{e:?}")))?;
        let outcome = self
            .symbolic
            .factorize_numeric_llt(
                &mut factor,
                matrix,
                Side::Lower,
                Default::default(),
                par,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map(|_| ());
        // Dropped on failure too, so that the values go back.
        let factored = Factored {
            system: self,
            values: factor,
        };
        outcome
            .map(|()| factored)
            .map_err(|e| SystemError::Factorisation(format!("{e:?}")))
    }

    /// `y = A·x` for the symmetric matrix whose lower triangle is `values`.
    pub fn multiply(&self, values: &[f64], x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.nodes()];
        for col in 0..self.nodes() {
            for slot in self.col_ptr[col] as usize..self.col_ptr[col + 1] as usize {
                let row = self.row_idx[slot] as usize;
                y[row] += values[slot] * x[col];
                if row != col {
                    y[col] += values[slot] * x[row];
                }
            }
        }
        y
    }

    /// `sᵀ·P·s`.
    pub fn penalty_of(&self, s: &[f64]) -> f64 {
        let ps = self.multiply(&self.penalty, s);
        ps.iter().zip(s).map(|(a, b)| a * b).sum()
    }

    /// `P·s`.
    pub fn penalty_times(&self, s: &[f64]) -> Vec<f64> {
        self.multiply(&self.penalty, s)
    }

    /// Estimates of the traces that set the residual degrees of freedom of
    /// the surface fit: with the hat matrix `S = B·H⁻¹·Bᵀ` (H = G + μP),
    /// `E[Σr²] = σ²·(n − 2·tr S + tr SᵀS)`, and by the cyclic property
    /// `tr S = tr(H⁻¹G)`, `tr SᵀS = tr(H⁻¹G·H⁻¹G)`. Hutchinson's estimator
    /// with `probes` Rademacher vectors from a fixed seed (deterministic;
    /// relative error about `sqrt(2 / (probes · trace))`).
    pub fn hat_traces(&self, factored: &Factored, gram: &[f64], probes: usize) -> HatTraces {
        let n = self.nodes();
        let mut rng = ChaCha8Rng::seed_from_u64(0x005e_abed);
        let probes = probes.max(1);
        let z: Vec<Vec<f64>> = (0..probes)
            .map(|_| (0..n).map(|_| if rng.random::<bool>() { 1.0 } else { -1.0 }).collect())
            .collect();
        // Columns: H⁻¹·G·z for each probe, then H⁻¹·z.
        let mut rhs = Mat::<f64>::zeros(n, 2 * probes);
        for (p, zp) in z.iter().enumerate() {
            let gz = self.multiply(gram, zp);
            for i in 0..n {
                rhs[(i, p)] = gz[i];
                rhs[(i, probes + p)] = zp[i];
            }
        }
        factored.solve_in_place(&mut rhs);
        let (mut trace, mut trace_squared) = (0.0, 0.0);
        for (p, zp) in z.iter().enumerate() {
            trace += (0..n).map(|i| zp[i] * rhs[(i, p)]).sum::<f64>();
            let x: Vec<f64> = (0..n).map(|i| rhs[(i, p)]).collect();
            let gx = self.multiply(gram, &x);
            trace_squared += (0..n).map(|i| rhs[(i, probes + p)] * gx[i]).sum::<f64>();
        }
        HatTraces {
            trace: trace / probes as f64,
            trace_squared: trace_squared / probes as f64,
        }
    }
}

/// The traces of a surface fit's hat matrix S (worked out by the surface
/// system's Hutchinson estimate, `SurfaceSystem::hat_traces`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct HatTraces {
    /// `tr S`: the surface's effective number of parameters.
    pub trace: f64,
    /// `tr SᵀS`.
    pub trace_squared: f64,
}

impl HatTraces {
    /// What the fit takes from `n` residual degrees of freedom:
    /// `2·tr S − tr SᵀS` (for a projection this is its rank).
    pub fn absorbed(&self) -> f64 {
        2.0 * self.trace - self.trace_squared
    }
}

impl Factored<'_> {
    /// Solves for every column of `rhs` in place.
    pub fn solve_in_place(&self, rhs: &mut Mat<f64>) {
        let par = Par::Seq;
        let mut scratch = MemBuffer::new(self.system.symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), par));
        LltRef::new(&self.system.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            par,
            MemStack::new(&mut scratch),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A system over a 28 × 22 m patch of points on 1 m cells.
    fn system() -> SurfaceSystem {
        let points: Vec<(f64, f64)> = (0..40)
            .flat_map(|i| (0..25).map(move |j| (f64::from(i) * 0.7, f64::from(j) * 0.9)))
            .collect();
        let grid = SeabedGrid::covering(points.iter().copied(), 1.0, 1.0).expect("grid");
        SurfaceSystem::new(&grid).expect("system")
    }

    /// Values of a G on the pattern: a positive diagonal.
    fn gram(system: &SurfaceSystem, scale: f64) -> Vec<f64> {
        let mut g = vec![0.0; system.entries()];
        for i in 0..system.nodes() as u32 {
            g[system.slot(i, i).expect("diagonal")] = scale * (1.0 + f64::from(i % 7));
        }
        g
    }

    #[test]
    fn a_factorisation_into_the_last_ones_values_solves_as_a_fresh_one() {
        let system = system();
        let n = system.nodes();
        let rhs = Mat::<f64>::from_fn(n, 2, |i, j| ((i * 3 + j) % 5) as f64 - 2.0);
        // The first factorisation's values go back to the system when it is
        // dropped, and the next one is made into them.
        let spare = |s: &SurfaceSystem| s.spare.0.lock().expect("lock").len();
        drop(system.factor(&gram(&system, 2.0), 0.3).expect("first"));
        assert_eq!(spare(&system), system.symbolic.len_val());
        let reused = system.factor(&gram(&system, 1.0), 0.7).expect("reused");
        assert_eq!(spare(&system), 0, "the spare values were taken");
        // A copy of the system starts without spare values.
        let copy = system.clone();
        assert_eq!(spare(&copy), 0);
        let fresh = copy.factor(&gram(&copy, 1.0), 0.7).expect("fresh");
        let (mut a, mut b) = (rhs.clone(), rhs.clone());
        reused.solve_in_place(&mut a);
        fresh.solve_in_place(&mut b);
        for i in 0..n {
            for j in 0..2 {
                assert_eq!(a[(i, j)].to_bits(), b[(i, j)].to_bits(), "({i}, {j})");
            }
        }
        // And it solves (G + μP)·x = rhs.
        let mut matrix = gram(&system, 1.0);
        for (v, p) in matrix.iter_mut().zip(&system.penalty) {
            *v += 0.7 * p;
        }
        for j in 0..2 {
            let x: Vec<f64> = (0..n).map(|i| a[(i, j)]).collect();
            let back = system.multiply(&matrix, &x);
            for i in 0..n {
                assert!(
                    (back[i] - rhs[(i, j)]).abs() < 1e-9,
                    "({i}, {j}): {} vs {}",
                    back[i],
                    rhs[(i, j)]
                );
            }
        }
    }
}
