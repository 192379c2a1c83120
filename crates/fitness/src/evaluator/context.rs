//! What one candidate fixes for a whole evaluation: the corrected lever
//! arms and array axes, the kernel's constants, the true sound speed and
//! steering scale, and the transmit pose of every event (computed once per
//! candidate, as every sounding of an event shares it).

use super::FitnessEvaluator;
use super::dispatch::dispatch;
use super::prepare::Rays;
use crate::attitude_table::Candidate;
use crate::straight_lanes::{
    BlockConstants, BlockInputs, BlockOutputs, LANES, PoseDerivatives, boresight_axes, pose_block,
};
use glam::DVec3;
use wobble_beam::{ArrayPose, RayModel};
use wobble_motion::ErrorParameters;

/// What one candidate fixes for a whole evaluation.
pub(super) struct Context {
    pub(super) arch: pulp::Arch,
    pub(super) candidate: Candidate,
    pub(super) tx_poses: Vec<ArrayPose>,
    /// How every event's transmit pose changes with the parameters (for
    /// exact derivatives); `None` where the pose came from the scalar path.
    pub(super) tx_derivatives: Vec<Option<PoseDerivatives>>,
    pub(super) lever_rx: DVec3,
    pub(super) block: BlockConstants,
    /// The recorded steering sines times this are the true ones (§3b).
    pub(super) sine_scale: f64,
    /// The true sound speed at the arrays, m/s (§3b).
    pub(super) sound_speed_ms: f64,
}

impl FitnessEvaluator {
    /// What `params` fixes for a whole evaluation.
    pub(super) fn context(&self, params: &ErrorParameters) -> Context {
        self.context_with(params, false)
    }

    /// [`Self::context`], with the transmit poses' derivatives if asked
    /// (for [`Self::linearize`]).
    pub(super) fn context_with(&self, params: &ErrorParameters, with_derivatives: bool) -> Context {
        let candidate = Candidate::new(params);
        let (tx_poses, tx_derivatives) = self.tx_poses(params, with_derivatives);
        let lever_rx = params.correct_lever_arm(self.lever_rx);
        let recorded_c = self.recorded_sound_speed_ms();
        Context {
            arch: pulp::Arch::new(),
            candidate,
            tx_poses,
            tx_derivatives,
            lever_rx,
            sine_scale: params.steering_sine_scale(recorded_c),
            sound_speed_ms: params.true_sound_speed_ms(recorded_c),
            block: BlockConstants {
                sin_yaw: candidate.sin_yaw,
                cos_yaw: candidate.cos_yaw,
                inv_roll_scale_minus_one: candidate.inv_roll_scale_minus_one,
                inv_roll_scale: 1.0 / params.roll_scale,
                lever_rx,
                rx_axis_vessel: params.boresight_matrix() * self.rx_axis_vessel,
                ref_below_waterline_m: self.ref_below_waterline_m,
                boresight_axes: boresight_axes(params.boresight_pitch_rad, params.boresight_heading_rad),
                sound_speed_ms: params.true_sound_speed_ms(recorded_c),
            },
        }
    }

    /// Transmit poses of every event under `params`, [`LANES`] at a time
    /// through the vectorised attitude kernel (flagged lanes on the scalar
    /// path), and their derivatives if `with_derivatives` (else an empty
    /// vector).
    fn tx_poses(
        &self,
        params: &ErrorParameters,
        with_derivatives: bool,
    ) -> (Vec<ArrayPose>, Vec<Option<PoseDerivatives>>) {
        dispatch(
            pulp::Arch::new(),
            #[inline(always)]
            || self.tx_poses_inline(params, with_derivatives),
        )
    }

    /// [`Self::tx_poses`], inside a dispatched operation.
    #[inline(always)]
    fn tx_poses_inline(
        &self,
        params: &ErrorParameters,
        with_derivatives: bool,
    ) -> (Vec<ArrayPose>, Vec<Option<PoseDerivatives>>) {
        let candidate = Candidate::new(params);
        let tx_axis_vessel = params.boresight_matrix() * self.tx_axis_vessel;
        let events = self.events.len();
        let placeholder = ArrayPose {
            centre_m: DVec3::ZERO,
            axis: DVec3::ZERO,
        };
        let mut poses = vec![placeholder; events];
        let mut derivative_rows = vec![None; if with_derivatives { events } else { 0 }];
        let all: Vec<u32>;
        let groups: &[Vec<u32>] = if self.events_by_lever.is_empty() {
            all = (0..events as u32).collect();
            std::slice::from_ref(&all)
        } else {
            &self.events_by_lever
        };
        for (group, members) in groups.iter().enumerate() {
            // Offset 0 is not added, so that a survey without sector
            // offsets keeps every bit (a −0.0 component stays −0.0).
            let recorded = match group {
                0 => self.lever_tx,
                _ => self.lever_tx + self.tx_lever_offsets_m[group],
            };
            let lever = params.correct_lever_arm(recorded);
            let constants = BlockConstants {
                sin_yaw: candidate.sin_yaw,
                cos_yaw: candidate.cos_yaw,
                inv_roll_scale_minus_one: candidate.inv_roll_scale_minus_one,
                inv_roll_scale: 1.0 / params.roll_scale,
                lever_rx: lever,
                rx_axis_vessel: tx_axis_vessel,
                ref_below_waterline_m: self.ref_below_waterline_m,
                boresight_axes: boresight_axes(params.boresight_pitch_rad, params.boresight_heading_rad),
                sound_speed_ms: params.true_sound_speed_ms(self.recorded_sound_speed_ms()),
            };
            for block in members.chunks(LANES) {
                let n = block.len();
                let mut b = BlockInputs::default();
                for lane in 0..LANES {
                    let e = block[lane.min(n - 1)] as usize;
                    let (row, w) = self.attitude.locate(
                        self.events[e].time_s + candidate.latency_s,
                        self.events[e].attitude_index,
                    );
                    b.set_attitude(lane, row, w);
                    b.rx_north[lane] = self.events[e].north_m;
                    b.rx_east[lane] = self.events[e].east_m;
                }
                let mut out = BlockOutputs::default();
                let mut axis = [DVec3::ZERO; LANES];
                let mut derivatives = [PoseDerivatives::ZERO; LANES];
                pose_block(
                    &constants,
                    &b,
                    &mut out,
                    &mut axis,
                    with_derivatives.then_some(&mut derivatives),
                );
                for (lane, &e) in block.iter().enumerate() {
                    let e = e as usize;
                    if with_derivatives {
                        derivative_rows[e] = (!out.flagged[lane]).then_some(derivatives[lane]);
                    }
                    poses[e] = if out.flagged[lane] {
                        self.pose(
                            &candidate,
                            self.events[e].time_s,
                            self.events[e].attitude_index,
                            self.events[e].north_m,
                            self.events[e].east_m,
                            lever,
                            tx_axis_vessel,
                        )
                    } else {
                        ArrayPose {
                            centre_m: DVec3::new(out.x[lane], out.y[lane], out.z[lane]),
                            axis: axis[lane],
                        }
                    };
                }
            }
        }
        (poses, derivative_rows)
    }

    /// Pose of an array under a candidate (interchange §3 inverse, §4).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn pose(
        &self,
        candidate: &Candidate,
        time_s: f64,
        hint: u32,
        north: f64,
        east: f64,
        lever: DVec3,
        axis_vessel: DVec3,
    ) -> ArrayPose {
        let (r, heave) = self.attitude.corrected(candidate, time_s, hint);
        ArrayPose {
            centre_m: DVec3::new(north, east, self.ref_below_waterline_m - heave) + r * lever,
            axis: r * axis_vessel,
        }
    }

    /// The survey's ray model under a candidate (the true sound speed at the
    /// arrays, §3b), borrowed.
    #[inline(always)]
    pub(super) fn ray_model(&self, ctx: &Context) -> RayModel<'_> {
        match &self.rays {
            Rays::Straight(_) => RayModel::Straight {
                sound_speed_ms: ctx.sound_speed_ms,
            },
            Rays::Profile(layers, _, origin) => RayModel::Profile {
                profile: layers.profile(),
                sound_speed_at_arrays_ms: ctx.sound_speed_ms,
                origin: *origin,
            },
        }
    }

    /// Whether the kernel differentiates the §3b site errors exactly
    /// (straight rays; through a profile they take differences).
    pub(super) fn site_derivatives_exact(&self) -> bool {
        matches!(self.rays, Rays::Straight(_))
    }

    /// The sound speed at the arrays the survey recorded, m/s.
    fn recorded_sound_speed_ms(&self) -> f64 {
        match self.rays {
            Rays::Straight(c) | Rays::Profile(_, c, _) => c,
        }
    }
}
