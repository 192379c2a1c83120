//! Running sums: the normal equations of the surface fit accumulated over
//! the soundings (one partial sum per lane within a chunk, chunks added in
//! order, so no result depends on the thread count), and the RMS and
//! fitness of one candidate or a population from them.

use super::blocks::BlockPositions;
use super::context::Context;
use super::dispatch::dispatch;
use super::{CHUNK, FitnessEvaluator};
use crate::straight_lanes::LANES;
use crate::surface::solve_spd;
use rayon::prelude::*;
use wobble_motion::ErrorParameters;

/// One pass of normal-equation sums for a surface fit.
#[derive(Debug, Clone, Copy)]
pub(super) struct Accumulator {
    pub(super) ata: [[f64; 6]; 6],
    pub(super) atz: [f64; 6],
    pub(super) zz: f64,
    pub(super) count: usize,
    pub(super) failed: usize,
}

impl Accumulator {
    /// No soundings yet.
    pub(super) fn new() -> Self {
        Self {
            ata: [[0.0; 6]; 6],
            atz: [0.0; 6],
            zz: 0.0,
            count: 0,
            failed: 0,
        }
    }
    /// Adds `other`'s sums of the first `terms` design terms.
    pub(super) fn add(&mut self, other: &Self, terms: usize) {
        for i in 0..terms {
            for j in 0..=i {
                self.ata[i][j] += other.ata[i][j];
            }
            self.atz[i] += other.atz[i];
        }
        self.zz += other.zz;
        self.count += other.count;
        self.failed += other.failed;
    }
}

/// [`Accumulator`] sums kept per lane while a chunk is accumulated.
struct LaneSums {
    ata: [[[f64; LANES]; 6]; 6],
    atz: [[f64; LANES]; 6],
    zz: [f64; LANES],
    count: usize,
    failed: usize,
}

impl LaneSums {
    fn new() -> Self {
        Self {
            ata: [[[0.0; LANES]; 6]; 6],
            atz: [[0.0; LANES]; 6],
            zz: [0.0; LANES],
            count: 0,
            failed: 0,
        }
    }

    /// Adds the first `n` lanes of `block` (reduced by `me`'s reference
    /// surface).
    #[inline(always)]
    fn add_block(&mut self, me: &FitnessEvaluator, block: &BlockPositions, n: usize) {
        let terms = me.surface.terms();
        let mut used = [false; LANES];
        used[..n].copy_from_slice(&block.solved[..n]);
        let (rows, z) = me.reduce_lanes(&block.out, &used);
        for a in 0..terms {
            for b in 0..=a {
                for l in 0..LANES {
                    self.ata[a][b][l] += rows[a][l] * rows[b][l];
                }
            }
            for l in 0..LANES {
                self.atz[a][l] += rows[a][l] * z[l];
            }
        }
        for l in 0..LANES {
            self.zz[l] += z[l] * z[l];
        }
        for l in 0..n {
            if block.solved[l] {
                self.count += 1;
            } else {
                self.failed += 1;
            }
        }
    }

    /// The lanes added up, in lane order.
    fn finish(&self, terms: usize) -> Accumulator {
        let mut acc = Accumulator::new();
        for a in 0..terms {
            for b in 0..=a {
                acc.ata[a][b] = self.ata[a][b].iter().sum();
            }
            acc.atz[a] = self.atz[a].iter().sum();
        }
        acc.zz = self.zz.iter().sum();
        acc.count = self.count;
        acc.failed = self.failed;
        acc
    }
}

/// RMS about the surface from the chunks' sums (added in the order given),
/// m; infinite if any sounding failed or the fit is singular.
fn rms_of<'a>(chunks: impl Iterator<Item = &'a Accumulator>, terms: usize) -> f64 {
    let mut total = Accumulator::new();
    for p in chunks {
        total.add(p, terms);
    }
    if total.failed > 0 || total.count == 0 {
        return f64::INFINITY;
    }
    for a in 0..terms {
        for b in a + 1..terms {
            total.ata[a][b] = total.ata[b][a];
        }
    }
    let Some(coef) = solve_spd(&total.ata, &total.atz, terms) else {
        return f64::INFINITY;
    };
    let explained: f64 = (0..terms).map(|k| coef[k] * total.atz[k]).sum();
    ((total.zz - explained).max(0.0) / total.count as f64).sqrt()
}

impl FitnessEvaluator {
    /// RMS of the residuals about the least-squares surface under `params`,
    /// m (the denominator of Eq 14), in one pass over the soundings. Infinite
    /// if any sounding has no solution under `params`.
    pub fn rms_m(&self, params: &ErrorParameters) -> f64 {
        let ctx = self.context(params);
        let terms = self.surface.terms();
        let chunks = self.len().div_ceil(CHUNK);
        let partial: Vec<Accumulator> = (0..chunks)
            .into_par_iter()
            .map(|chunk| {
                dispatch(
                    ctx.arch,
                    #[inline(always)]
                    || self.surface_sums(&ctx, chunk),
                )
            })
            .collect();
        rms_of(partial.iter(), terms)
    }

    /// [`Self::rms_m`] of several candidates (a population), each value the
    /// same as `rms_m` gives: the candidates are split into one group per
    /// thread, and each group makes one pass over the soundings, so a
    /// block's inputs are loaded once for all of the group's candidates.
    pub fn rms_many(&self, params: &[ErrorParameters]) -> Vec<f64> {
        if params.is_empty() {
            return Vec::new();
        }
        let contexts: Vec<Context> = params.par_iter().map(|p| self.context(p)).collect();
        let terms = self.surface.terms();
        let chunks = self.len().div_ceil(CHUNK);
        let groups = rayon::current_num_threads().clamp(1, contexts.len());
        let per_group = contexts.len().div_ceil(groups);
        let group =
            |g: usize| &contexts[(g * per_group).min(contexts.len())..((g + 1) * per_group).min(contexts.len())];
        let partial: Vec<Vec<Accumulator>> = (0..chunks * groups)
            .into_par_iter()
            .map(|task| {
                let (members, chunk) = (group(task % groups), task / groups);
                dispatch(
                    contexts[0].arch,
                    #[inline(always)]
                    || self.surface_sums_many(members, chunk),
                )
            })
            .collect();
        (0..contexts.len())
            .map(|i| {
                let (g, k) = (i / per_group, i % per_group);
                rms_of((0..chunks).map(|c| &partial[c * groups + g][k]), terms)
            })
            .collect()
    }

    /// Fitness of Eq 14: `1 / RMS`.
    pub fn fitness(&self, params: &ErrorParameters) -> f64 {
        1.0 / self.rms_m(params)
    }

    /// The surface-fit normal equations of one chunk under `ctx`, with one
    /// partial sum per lane (so that the accumulation vectorises), added
    /// lane by lane at the end: a fixed order, whatever the thread count.
    #[inline(always)]
    fn surface_sums(&self, ctx: &Context, chunk: usize) -> Accumulator {
        let mut sums = LaneSums::new();
        let end = ((chunk + 1) * CHUNK).min(self.len());
        for start in (chunk * CHUNK..end).step_by(LANES) {
            let n = LANES.min(end - start);
            let block = self.block_positions_inline(ctx, start, n);
            sums.add_block(self, &block, n);
        }
        sums.finish(self.surface.terms())
    }

    /// [`Self::surface_sums`] for several candidates in one pass over the
    /// chunk (each block's soundings are in cache for all of them); each
    /// candidate's sums are exactly those of `surface_sums`.
    #[inline(always)]
    fn surface_sums_many(&self, contexts: &[Context], chunk: usize) -> Vec<Accumulator> {
        let mut sums: Vec<LaneSums> = contexts.iter().map(|_| LaneSums::new()).collect();
        let end = ((chunk + 1) * CHUNK).min(self.len());
        for start in (chunk * CHUNK..end).step_by(LANES) {
            let n = LANES.min(end - start);
            for (ctx, s) in contexts.iter().zip(sums.iter_mut()) {
                let block = self.block_positions_inline(ctx, start, n);
                s.add_block(self, &block, n);
            }
        }
        sums.iter().map(|s| s.finish(self.surface.terms())).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::selection::{SelectionConfig, select_soundings};
    use crate::surface::SurfaceKind;
    use wobble_sim::{SimConfig, simulate};

    /// A population evaluated at once gives every candidate's `rms_m`
    /// exactly, whatever the thread count (straight and profile rays).
    #[test]
    fn rms_many_equals_rms_m_bit_for_bit() {
        for (surface, svp) in [
            (SurfaceKind::Plane, false),
            (SurfaceKind::Quadric, false),
            (SurfaceKind::Quadric, true),
        ] {
            let sim = simulate(&SimConfig {
                seed: 9,
                pings: 40,
                svp,
                ..SimConfig::default()
            })
            .expect("simulates");
            let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
            let eval = FitnessEvaluator::from_soundings(&sim.survey, &soundings, surface, 0.06).expect("ok");
            let params: Vec<ErrorParameters> = (0..7)
                .map(|i| ErrorParameters {
                    latency_s: 0.004 * i as f64 - 0.01,
                    roll_scale: 1.0 + 0.003 * i as f64,
                    yaw_misalignment_rad: 0.01 * i as f64,
                    lever_arm_error_x_m: 0.1 * i as f64,
                    lever_arm_error_y_m: -0.05 * i as f64,
                    ..Default::default()
                })
                .collect();
            let one_by_one: Vec<f64> = params.iter().map(|p| eval.rms_m(p)).collect();
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .expect("pool");
                let many = pool.install(|| eval.rms_many(&params));
                assert_eq!(many, one_by_one, "{threads} threads");
            }
            assert!(eval.rms_many(&[]).is_empty());
        }
    }
}
