//! Soundings a block of [`LANES`] at a time: gathering a block's inputs
//! from the prepared arrays and the candidate's context, running the
//! vectorised straight-ray or profile kernel on it, and the scalar path for
//! the lanes a kernel flags.

use super::context::Context;
use super::dispatch::dispatch;
use super::prepare::Rays;
use super::{CHUNK, FitnessEvaluator};
use crate::profile_lanes::{LaunchInputs, LaunchTangents};
use crate::straight_lanes::{
    BlockInputs, BlockOutputs, Derivatives, LANES, PoseDerivatives, pose_block, straight_block,
};
use glam::DVec3;
use wobble_beam::sounding_position_from_sines;

/// Positions of one block of soundings.
#[derive(Clone, Copy)]
pub(super) struct BlockPositions {
    pub(super) out: BlockOutputs,
    /// Whether the lane has a solution.
    pub(super) solved: [bool; LANES],
}

impl BlockPositions {
    /// The position of `lane`, if it has a solution.
    #[inline(always)]
    pub(super) fn get(&self, lane: usize) -> Option<DVec3> {
        self.solved[lane].then(|| DVec3::new(self.out.x[lane], self.out.y[lane], self.out.z[lane]))
    }
}

impl FitnessEvaluator {
    /// Calls `f(i, position)` for every sounding `i` of chunk `chunk`, in
    /// order, computing them a block at a time.
    #[inline]
    pub(super) fn for_each_position(&self, ctx: &Context, chunk: usize, mut f: impl FnMut(usize, Option<DVec3>)) {
        let end = ((chunk + 1) * CHUNK).min(self.len());
        for start in (chunk * CHUNK..end).step_by(LANES) {
            let n = LANES.min(end - start);
            let block = self.block_positions(ctx, start, n);
            for lane in 0..n {
                f(start + lane, block.get(lane));
            }
        }
    }

    /// Positions of soundings `start..start + n` (n ≤ [`LANES`]): straight
    /// rays through the vectorised kernel, with the lanes it flags (and
    /// every profile sounding) on the scalar path.
    #[inline]
    pub(super) fn block_positions(&self, ctx: &Context, start: usize, n: usize) -> BlockPositions {
        dispatch(
            ctx.arch,
            #[inline(always)]
            || self.block_positions_inline(ctx, start, n),
        )
    }

    /// [`Self::block_positions`] for callers already inside a dispatched
    /// operation.
    #[inline(always)]
    pub(super) fn block_positions_inline(&self, ctx: &Context, start: usize, n: usize) -> BlockPositions {
        self.block_positions_inline_with(ctx, start, n, None)
    }

    /// [`Self::block_positions_inline`], with the kernel's exact
    /// derivatives written to `derivatives` when given.
    #[inline(always)]
    pub(super) fn block_positions_inline_with(
        &self,
        ctx: &Context,
        start: usize,
        n: usize,
        derivatives: Option<&mut Derivatives>,
    ) -> BlockPositions {
        let out = match self.rays {
            Rays::Straight(_) => self.block_kernel_with(ctx, ctx.sound_speed_ms, start, n, derivatives),
            Rays::Profile(..) => self.profile_block(ctx, start, n, derivatives),
        };
        let mut block = BlockPositions {
            out,
            solved: [true; LANES],
        };
        for lane in 0..n {
            if block.out.flagged[lane] {
                match self.sounding(ctx, start + lane) {
                    Some(p) => {
                        block.out.x[lane] = p.x;
                        block.out.y[lane] = p.y;
                        block.out.z[lane] = p.z;
                    }
                    None => block.solved[lane] = false,
                }
            }
        }
        block
    }

    /// Gathers soundings `start..start + n` and runs the vectorised kernel,
    /// with the exact derivatives (lever arms, yaw, roll scale) when asked.
    #[inline(always)]
    fn block_kernel_with(
        &self,
        ctx: &Context,
        sound_speed_ms: f64,
        start: usize,
        n: usize,
        mut derivatives: Option<&mut Derivatives>,
    ) -> BlockOutputs {
        let b = self.gather_block(ctx, sound_speed_ms, start, n, derivatives.as_deref_mut());
        let mut o = BlockOutputs::default();
        straight_block(&ctx.block, &b, &mut o, derivatives);
        o
    }

    /// The kernel's inputs for soundings `start..start + n` (lanes past `n`
    /// repeat the last sounding), and the transmit-pose derivatives when
    /// asked.
    #[inline(always)]
    fn gather_block(
        &self,
        ctx: &Context,
        sound_speed_ms: f64,
        start: usize,
        n: usize,
        mut derivatives: Option<&mut Derivatives>,
    ) -> BlockInputs {
        let mut b = BlockInputs::default();
        // The block's own slices, indexed below `n`: no bounds check per lane.
        let s_event = &self.s_event[start..start + n];
        let s_rx_step = &self.s_rx_step[start..start + n];
        let s_twtt = &self.s_twtt[start..start + n];
        let s_sin_tx = &self.s_sin_tx[start..start + n];
        let s_sin_rx = &self.s_sin_rx[start..start + n];
        for lane in 0..LANES {
            // Lanes past `n` repeat the last sounding; their results are dropped.
            let i = lane.min(n - 1);
            let event = s_event[i] as usize;
            let ev = &self.events[event];
            let rx_time = ev.time_s + s_twtt[i];
            let (north, east) = if rx_time < ev.nav_end_s {
                // The elapsed time as the reference path sees it: `rx_time`
                // rounded at the magnitude of absolute (epoch) seconds.
                let elapsed = rx_time - ev.time_s;
                (ev.north_m + ev.v_north_ms * elapsed, ev.east_m + ev.v_east_ms * elapsed)
            } else {
                self.navigation_at(rx_time, ev.nav_index)
            };
            let hint = ev.rx_attitude_hint(s_rx_step[i]);
            let (row, w) = self.attitude.locate(rx_time + ctx.candidate.latency_s, hint);
            let tx = &ctx.tx_poses[event];
            b.set_attitude(lane, row, w);
            b.rx_north[lane] = north;
            b.rx_east[lane] = east;
            b.tx_x[lane] = tx.centre_m.x;
            b.tx_y[lane] = tx.centre_m.y;
            b.tx_z[lane] = tx.centre_m.z;
            b.tx_ax[lane] = tx.axis.x;
            b.tx_ay[lane] = tx.axis.y;
            b.tx_az[lane] = tx.axis.z;
            b.sin_tx[lane] = s_sin_tx[i] * ctx.sine_scale;
            b.sin_rx[lane] = s_sin_rx[i] * ctx.sine_scale;
            b.path_m[lane] = sound_speed_ms * s_twtt[i];
            if let Some(d) = derivatives.as_deref_mut() {
                // A transmit pose from the scalar path has no derivatives:
                // the lane is flagged, so its differences are taken instead.
                match ctx.tx_derivatives[event] {
                    Some(t) => d.set_tx(lane, &t),
                    None => b.w[lane] = f64::NAN,
                }
            }
        }
        b
    }

    /// Soundings `start..start + n` through a sound-speed profile: the rx
    /// poses from the vectorised attitude kernel, then the single-apex
    /// launch, the ray origin and the layered trace in lockstep across the
    /// lanes ([`crate::profile_lanes`]). Flagged lanes go to the scalar
    /// path (the library).
    ///
    /// With `derivatives`, also the exact derivatives of the positions with
    /// respect to the lever-arm errors, yaw misalignment, roll scale and latency
    /// (the order of [`Derivatives`]): each parameter moves both poses as
    /// in [`straight_block`] (a lever-arm
    /// error `e` moves each centre by `−R·e`; κ and ρ turn both arrays),
    /// and the launch, origin and trace are differentiated along that
    /// motion (the chain of `wobble_beam::profile_sounding_with_tangents`).
    /// A lane without them (a transmit pose from the scalar path, a
    /// vertical launch) is flagged, so its differences are taken instead.
    #[inline(always)]
    pub(super) fn profile_block(
        &self,
        ctx: &Context,
        start: usize,
        n: usize,
        derivatives: Option<&mut Derivatives>,
    ) -> BlockOutputs {
        let mut o = BlockOutputs::default();
        let Rays::Profile(layers, _, origin) = &self.rays else {
            o.flagged = [true; LANES];
            return o;
        };
        // (`path_m` is 1.0 · twtt.)
        let b = self.gather_block(ctx, 1.0, start, n, None);
        let mut axis = [DVec3::ZERO; LANES];
        let mut rx_derivatives = [PoseDerivatives::ZERO; LANES];
        pose_block(
            &ctx.block,
            &b,
            &mut o,
            &mut axis,
            derivatives.is_some().then_some(&mut rx_derivatives),
        );
        let mut launch = LaunchInputs {
            tx: [b.tx_x, b.tx_y, b.tx_z],
            tx_axis: [b.tx_ax, b.tx_ay, b.tx_az],
            sin_tx: b.sin_tx,
            sin_rx: b.sin_rx,
            ..LaunchInputs::default()
        };
        for lane in 0..LANES {
            launch.rx[0][lane] = o.x[lane];
            launch.rx[1][lane] = o.y[lane];
            launch.rx[2][lane] = o.z[lane];
            launch.rx_axis[0][lane] = axis[lane].x;
            launch.rx_axis[1][lane] = axis[lane].y;
            launch.rx_axis[2][lane] = axis[lane].z;
            launch.one_way_s[lane] = 0.5 * b.path_m[lane];
        }
        let Some(d) = derivatives else {
            crate::profile_lanes::profile_block(layers, ctx.sound_speed_ms, *origin, &launch, None, &mut o);
            return o;
        };
        // The poses' rates per parameter: Δx, Δy move both centres by
        // −R·e_x, −R·e_y; κ and ρ turn both arrays.
        let mut tangents = LaunchTangents::default();
        for lane in 0..LANES {
            let event = self.s_event[start + lane.min(n - 1)] as usize;
            let Some(t) = ctx.tx_derivatives[event] else {
                o.flagged[lane] = true;
                continue;
            };
            let r = &rx_derivatives[lane];
            let rates = [
                [-t.columns[0], DVec3::ZERO, -r.columns[0], DVec3::ZERO],
                [-t.columns[1], DVec3::ZERO, -r.columns[1], DVec3::ZERO],
                [t.d_centre[0], t.d_axis[0], r.d_centre[0], r.d_axis[0]],
                [t.d_centre[1], t.d_axis[1], r.d_centre[1], r.d_axis[1]],
                [t.d_centre[2], t.d_axis[2], r.d_centre[2], r.d_axis[2]],
            ];
            for (q, motion) in rates.iter().enumerate() {
                for (w, v) in motion.iter().enumerate() {
                    tangents.d[q][w][0][lane] = v.x;
                    tangents.d[q][w][1][lane] = v.y;
                    tangents.d[q][w][2][lane] = v.z;
                }
            }
        }
        crate::profile_lanes::profile_block(
            layers,
            ctx.sound_speed_ms,
            *origin,
            &launch,
            Some((&tangents, d.positions_mut())),
            &mut o,
        );
        o
    }

    /// How many of soundings `start..start + n` the kernel leaves to the
    /// scalar path (for tests).
    #[cfg(test)]
    fn flagged_lanes(&self, ctx: &Context, start: usize, n: usize) -> usize {
        match self.rays {
            Rays::Straight(_) => self.block_kernel_with(ctx, ctx.sound_speed_ms, start, n, None).flagged[..n]
                .iter()
                .filter(|f| **f)
                .count(),
            Rays::Profile(..) => self.profile_block(ctx, start, n, None).flagged[..n]
                .iter()
                .filter(|f| **f)
                .count(),
        }
    }

    /// Position of sounding `i` on the scalar path (the library's
    /// georeferencing, which the kernels are held equal to), `None` if it
    /// has no solution.
    #[inline]
    pub(super) fn sounding(&self, ctx: &Context, i: usize) -> Option<DVec3> {
        let (candidate, lever_rx) = (&ctx.candidate, ctx.lever_rx);
        let event = self.s_event[i] as usize;
        let tx = &ctx.tx_poses[event];
        let rx_time = self.events[event].time_s + self.s_twtt[i];
        let (rx_north, rx_east) = self.navigation_at(rx_time, self.events[event].nav_index);
        let rx = self.pose(
            candidate,
            rx_time,
            self.events[event].rx_attitude_hint(self.s_rx_step[i]),
            rx_north,
            rx_east,
            lever_rx,
            ctx.block.rx_axis_vessel,
        );
        let rays = self.ray_model(ctx);
        let scale = ctx.sine_scale;
        sounding_position_from_sines(
            tx,
            &rx,
            self.s_sin_tx[i] * scale,
            self.s_sin_rx[i] * scale,
            self.s_twtt[i],
            &rays,
        )
        .ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude_table::Candidate;
    use crate::selection::{SelectionConfig, select_soundings};
    use crate::surface::SurfaceKind;
    use wobble_motion::ErrorParameters;
    use wobble_sim::{SimConfig, SonarKind, simulate};

    /// The vectorised blocks equal the scalar path sounding by sounding, and
    /// on ordinary surveys no lane falls back to it.
    #[test]
    fn vectorised_blocks_equal_the_scalar_path_without_fallbacks() {
        for (seed, sonar, svp) in [
            (1, SonarKind::Em2040, false),
            (2, SonarKind::Em1002, false),
            (3, SonarKind::Em2040, false),
            (4, SonarKind::Em2040, true),
        ] {
            let sim = simulate(&SimConfig {
                seed,
                pings: 40,
                sonar,
                svp,
                ..SimConfig::default()
            })
            .expect("simulates");
            let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
            let eval = FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Plane, 0.06).expect("ok");
            let (before, exact) = (eval.rms_uncorrected_m(), eval.rms_m(&ErrorParameters::NONE));
            assert!((before - exact).abs() <= 1e-9 * exact, "{before} vs {exact}");
            for params in [
                ErrorParameters::NONE,
                ErrorParameters {
                    latency_s: -0.04,
                    roll_scale: 0.96,
                    yaw_misalignment_rad: 0.08,
                    lever_arm_error_x_m: -2.5,
                    lever_arm_error_y_m: 2.0,
                    ..Default::default()
                },
            ] {
                let ctx = eval.context(&params);
                let candidate = Candidate::new(&params);
                for (e, fast) in ctx.tx_poses.iter().enumerate() {
                    let offset = eval.tx_lever_offsets_m[eval.events[e].tx_lever as usize];
                    let lever_tx = params.correct_lever_arm(eval.lever_tx + offset);
                    let scalar = eval.pose(
                        &candidate,
                        eval.events[e].time_s,
                        eval.events[e].attitude_index,
                        eval.events[e].north_m,
                        eval.events[e].east_m,
                        lever_tx,
                        eval.tx_axis_vessel,
                    );
                    assert!((fast.centre_m - scalar.centre_m).length() < 1e-12);
                    assert!((fast.axis - scalar.axis).length() < 1e-14);
                }
                let mut flagged = 0;
                for start in (0..eval.len()).step_by(LANES) {
                    let n = LANES.min(eval.len() - start);
                    let block = eval.block_positions(&ctx, start, n);
                    for lane in 0..n {
                        let scalar = eval.sounding(&ctx, start + lane).expect("solves");
                        let fast = block.get(lane).expect("solves");
                        assert!((fast - scalar).length() < 1e-9, "{fast:?} vs {scalar:?}");
                    }
                    flagged += eval.flagged_lanes(&ctx, start, n);
                }
                assert_eq!(flagged, 0, "seed {seed}: {flagged} lanes fell back to the scalar path");
            }
        }
    }
}
