//! Sounding positions with their derivatives, handed out chunk by chunk, for
//! objectives that fit their own surface (a seabed grid shared by several
//! lines) and so need each sounding's horizontal motion as well as its
//! depth change.

use super::blocks::BlockPositions;
use super::context::Context;
use super::dispatch::dispatch;
use super::linearize::{MAX_LINEARIZED, single_perturbation};
use super::{CHUNK, FitnessEvaluator};
use crate::straight_lanes::{BlockOutputs, Derivatives, EXACT_PARAMETERS, LANES};
use glam::DVec3;
use rayon::prelude::*;
use wobble_motion::ErrorParameters;

/// One sounding's position (north, east, depth; m) under a candidate and
/// the derivatives of that position with respect to each perturbed
/// parameter (per unit of the parameter; only the first `k` are set).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoundingJacobian {
    /// Position, m.
    pub position: DVec3,
    /// ∂position/∂parameter j.
    pub d_position: [DVec3; MAX_LINEARIZED],
}

impl FitnessEvaluator {
    /// Number of chunks the soundings are processed in (in order; each
    /// holds at most 4096 consecutive soundings).
    pub fn chunks(&self) -> usize {
        self.len().div_ceil(CHUNK)
    }

    /// Positions of the soundings of `chunks` under `base` and their
    /// derivatives for each `perturbed[j]` (a step of `steps[j]` in one
    /// parameter), given to `visit` one chunk at a time with the index of
    /// the chunk's first sounding. Chunks are visited in parallel; the results come back in
    /// chunk order, so a reduction over them does not depend on the thread
    /// count. A single-parameter step of a parameter the kernel
    /// differentiates (lever arms, yaw, roll scale, latency) is exact; any
    /// other perturbation, and soundings the kernel leaves to the scalar
    /// path, take the forward difference over the step. `None` if a
    /// sounding has no solution or more than [`MAX_LINEARIZED`] parameters
    /// are asked for.
    pub fn sounding_jacobians<T: Send>(
        &self,
        base: &ErrorParameters,
        perturbed: &[ErrorParameters],
        steps: &[f64],
        chunks: std::ops::Range<usize>,
        visit: impl Fn(usize, &[SoundingJacobian]) -> T + Sync,
    ) -> Option<Vec<T>> {
        let k = perturbed.len();
        if k > MAX_LINEARIZED || steps.len() != k {
            return None;
        }
        let sets: Vec<Context> = std::iter::once(base)
            .chain(perturbed)
            .enumerate()
            .map(|(j, p)| self.context_with(p, j == 0))
            .collect();
        let exact: Vec<Option<usize>> = perturbed
            .iter()
            .zip(steps)
            .map(|(p, &h)| single_perturbation(base, p, h, self.site_derivatives_exact()))
            .collect();
        (chunks.start.min(self.chunks())..chunks.end.min(self.chunks()))
            .into_par_iter()
            .map(|chunk| {
                let rows = dispatch(
                    sets[0].arch,
                    #[inline(always)]
                    || self.chunk_jacobians(&sets, &exact, steps, chunk),
                )?;
                Some(visit(chunk * CHUNK, &rows))
            })
            .collect()
    }

    /// Positions of the soundings of `chunks` under `params`, given to
    /// `visit` one chunk at a time (in parallel; results in chunk order), without storing a
    /// position per sounding. `None` if a sounding has no solution.
    pub fn sounding_positions<T: Send>(
        &self,
        params: &ErrorParameters,
        chunks: std::ops::Range<usize>,
        visit: impl Fn(usize, &[DVec3]) -> T + Sync,
    ) -> Option<Vec<T>> {
        let ctx = self.context(params);
        (chunks.start.min(self.chunks())..chunks.end.min(self.chunks()))
            .into_par_iter()
            .map(|chunk| {
                let mut rows = Vec::with_capacity(CHUNK);
                let mut ok = true;
                self.for_each_position(&ctx, chunk, |_, p| match p {
                    Some(p) => rows.push(p),
                    None => ok = false,
                });
                ok.then(|| visit(chunk * CHUNK, &rows))
            })
            .collect()
    }

    /// The rows of one chunk for [`Self::sounding_jacobians`].
    #[inline(always)]
    fn chunk_jacobians(
        &self,
        sets: &[Context],
        exact: &[Option<usize>],
        steps: &[f64],
        chunk: usize,
    ) -> Option<Vec<SoundingJacobian>> {
        let k = exact.len();
        let analytic = exact.iter().any(Option::is_some);
        let unsolved = BlockPositions {
            out: BlockOutputs::default(),
            solved: [false; LANES],
        };
        let mut blocks = [unsolved; MAX_LINEARIZED + 1];
        let mut derivatives = Derivatives::new(exact.iter().flatten().any(|&i| i >= EXACT_PARAMETERS));
        let end = ((chunk + 1) * CHUNK).min(self.len());
        let mut rows = Vec::with_capacity(end.saturating_sub(chunk * CHUNK));
        for start in (chunk * CHUNK..end).step_by(LANES) {
            let n = LANES.min(end - start);
            blocks[0] = if analytic {
                self.block_positions_inline_with(&sets[0], start, n, Some(&mut derivatives))
            } else {
                self.block_positions_inline(&sets[0], start, n)
            };
            for j in 0..k {
                if exact[j].is_none() {
                    blocks[j + 1] = self.block_positions_inline(&sets[j + 1], start, n);
                }
            }
            for lane in 0..n {
                let position = blocks[0].get(lane)?;
                let mut d_position = [DVec3::ZERO; MAX_LINEARIZED];
                for j in 0..k {
                    d_position[j] = match exact[j] {
                        // The scalar path computed this lane: no exact
                        // derivative, so a forward difference.
                        Some(_) if blocks[0].out.flagged[lane] => {
                            (self.sounding(&sets[j + 1], start + lane)? - position) / steps[j]
                        }
                        Some(axis) => derivatives.position(axis, lane),
                        None => (blocks[j + 1].get(lane)? - position) / steps[j],
                    };
                }
                rows.push(SoundingJacobian { position, d_position });
            }
        }
        Some(rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{SelectionConfig, SurfaceKind};
    use wobble_sim::{SimConfig, simulate};

    /// The exact derivatives agree with central differences of the
    /// positions, and the positions with `positions_all`.
    #[test]
    fn jacobians_match_differences_of_positions() {
        let sim = simulate(&SimConfig {
            pings: 30,
            errors: ErrorParameters::PAPER_COMBINED,
            ..SimConfig::default()
        })
        .expect("simulates");
        check_jacobians(&sim.survey);
    }

    /// The same with every transmit sector leaving from its own phase
    /// centre, offsets large enough (half a metre) that a pose posed from
    /// the wrong sector's lever arm would fail the yaw, roll-scale and
    /// latency derivatives.
    #[test]
    fn jacobians_match_differences_with_sector_phase_centres() {
        use glam::DVec3;
        use wobble_survey::{SectorTable, TxSectorOffsets};
        let sim = simulate(&SimConfig {
            pings: 30,
            errors: ErrorParameters::PAPER_COMBINED,
            ..SimConfig::default()
        })
        .expect("simulates");
        let offsets = TxSectorOffsets::new(vec![SectorTable {
            sectors: 3,
            offsets_m: vec![
                DVec3::new(0.3, -0.5, 0.1),
                DVec3::new(-0.2, 0.05, -0.1),
                DVec3::new(0.1, 0.5, 0.2),
            ],
        }])
        .expect("valid");
        let survey = sim.survey.with_tx_sector_offsets(offsets);
        assert_eq!(survey.pings()[0].sector_count(), 3);
        check_jacobians(&survey);
    }

    fn check_jacobians(survey: &wobble_survey::Survey) {
        let evaluator = FitnessEvaluator::new(survey, &SelectionConfig::default(), SurfaceKind::Plane).expect("builds");
        let base = ErrorParameters {
            latency_s: 0.004,
            roll_scale: 1.01,
            yaw_misalignment_rad: 0.01,
            lever_arm_error_x_m: 0.2,
            lever_arm_error_y_m: -0.1,
            boresight_roll_rad: 0.005,
            boresight_pitch_rad: -0.01,
            boresight_heading_rad: 0.02,
            surface_sound_speed_error_m_per_s: 3.0,
        };
        // Latency steps are coarse because epoch times are quantised to
        // 2⁻²² s; the attitude is piecewise linear in time, so a latency
        // difference straddling a sample has a kink: those soundings (a few
        // per cent) are allowed to disagree.
        let steps = [1e-3, 1e-3, 1e-5, 1e-5, 1e-4, 1e-5, 1e-5, 1e-5, 1e-2];
        let moves: [fn(&mut ErrorParameters, f64); 9] = [
            |p, h| p.lever_arm_error_x_m += h,
            |p, h| p.lever_arm_error_y_m += h,
            |p, h| p.yaw_misalignment_rad += h,
            |p, h| p.roll_scale += h,
            |p, h| p.latency_s += h,
            |p, h| p.boresight_roll_rad += h,
            |p, h| p.boresight_pitch_rad += h,
            |p, h| p.boresight_heading_rad += h,
            |p, h| p.surface_sound_speed_error_m_per_s += h,
        ];
        let perturbed: Vec<ErrorParameters> = moves
            .iter()
            .zip(steps)
            .map(|(m, h)| {
                let mut p = base;
                m(&mut p, h);
                p
            })
            .collect();
        let rows: Vec<SoundingJacobian> = evaluator
            .sounding_jacobians(&base, &perturbed, &steps, 0..evaluator.chunks(), |_, r| r.to_vec())
            .expect("solvable")
            .concat();
        let positions = evaluator.positions_all(&base).expect("solvable");
        assert_eq!(rows.len(), positions.len());
        for (j, (m, h)) in moves.iter().zip(steps).enumerate() {
            let (mut plus, mut minus) = (base, base);
            m(&mut plus, h);
            m(&mut minus, -h);
            let p_plus = evaluator.positions_all(&plus).expect("solvable");
            let p_minus = evaluator.positions_all(&minus).expect("solvable");
            let (tolerance, allowed) = if j == 4 { (3e-3, rows.len() / 20) } else { (1e-4, 0) };
            let mut disagreeing = 0;
            for (i, row) in rows.iter().enumerate() {
                assert!((row.position - positions[i]).length() < 1e-9);
                let central = (p_plus[i] - p_minus[i]) / (2.0 * h);
                let scale = central.length().max(1e-3);
                if (row.d_position[j] - central).length() > tolerance * scale + 1e-6 {
                    disagreeing += 1;
                }
            }
            assert!(
                disagreeing <= allowed,
                "parameter {j}: {disagreeing} of {} disagree",
                rows.len()
            );
        }
        let chunked: Vec<DVec3> = evaluator
            .sounding_positions(&base, 0..evaluator.chunks(), |_, p| p.to_vec())
            .expect("solvable")
            .concat();
        assert_eq!(chunked, positions);
    }
}
