//! The prepared fitness evaluator: everything that does not depend on the
//! candidate parameters is computed once (navigation at every transmit and
//! receive time, attitude sample intervals, shared transmit events, sines
//! of the steering angles, a reference surface for conditioning); each
//! evaluation then re-georeferences and accumulates the surface-fit normal
//! equations in one pass, split into fixed chunks across threads and
//! reduced in chunk order, so the result does not depend on the thread count.

use crate::kernel::{AttitudeTable, Candidate};
use crate::lanes::{
    BlockConstants, BlockInputs, BlockOutputs, Derivatives, EXACT_PARAMETERS, LANES, PoseDerivatives, boresight_axes,
    pose_block, straight_block,
};
use crate::profile_lanes::{LaunchInputs, LaunchTangents, Layers};
use crate::selection::{SelectionConfig, SoundingIndex, SoundingRuns, select_soundings};
use crate::surface::{SurfaceKind, fit_surface, solve_spd};
use glam::DVec3;
use rayon::prelude::*;
use thiserror::Error;
use wobble_beam::{ArrayPose, RayModel, sounding_position_from_sines};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

mod jacobian;
pub use jacobian::SoundingJacobian;

/// Errors building an evaluator.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum FitnessError {
    /// Too few soundings survive the selection.
    #[error("only {found} soundings selected; at least {needed} are needed")]
    TooFewSoundings {
        /// Soundings selected.
        found: usize,
        /// Soundings needed.
        needed: usize,
    },
}

const CHUNK: usize = 4096;
/// One block in this many is georeferenced for the conditioning centre.
const CONDITIONING_STRIDE: usize = 16;

/// Selected soundings that the evaluator left out because their recorded
/// geometry has no solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unsolvable {
    /// How many.
    pub count: usize,
    /// The first of them.
    pub first: SoundingIndex,
}

/// One pass of normal-equation sums for a surface fit.
#[derive(Debug, Clone, Copy)]
struct Accumulator {
    ata: [[f64; 6]; 6],
    atz: [f64; 6],
    zz: f64,
    count: usize,
    failed: usize,
}

impl Accumulator {
    fn new() -> Self {
        Self {
            ata: [[0.0; 6]; 6],
            atz: [0.0; 6],
            zz: 0.0,
            count: 0,
            failed: 0,
        }
    }
    fn add(&mut self, other: &Self, terms: usize) {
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

/// Owned ray model.
#[derive(Debug, Clone)]
enum Rays {
    Straight(f64),
    /// The profile's layers, the speed at the arrays, the ray origin.
    Profile(Box<Layers>, f64, wobble_beam::RayOrigin),
}

/// The interval `i` (≤ len − 2) with `times[i] ≤ t < times[i + 1]`, as
/// `partition_point(|x| x <= t) − 1` clamped, found by walking from `hint`
/// (updated). `times` has at least two entries and `t` lies in its span.
#[inline]
fn walk_interval(times: &[f64], t: f64, hint: &mut usize) -> usize {
    let last = times.len() - 2;
    let mut i = (*hint).min(last);
    while i < last && times[i + 1] <= t {
        i += 1;
    }
    while i > 0 && times[i] > t {
        i -= 1;
    }
    *hint = i;
    i
}

/// The least power of two ≥ `x` (1 for `x` ≤ 1 or not finite).
fn power_of_two_at_least(x: f64) -> f64 {
    let mut p = 1.0;
    while p < x && x.is_finite() {
        p *= 2.0;
    }
    p
}

/// Which parameter with an exact derivative (0: lever-arm error x, 1:
/// lever-arm error y, 2: yaw misalignment, 3: roll scale, 4: latency, and
/// when `site_exact` (straight rays) 5–8: boresight roll, pitch, heading and
/// the surface sound speed error; the order of `lanes::Derivatives`)
/// `perturbed` moves by `step` (up to the rounding of the sum) with
/// everything else as in `base`, if that is all it does.
fn single_perturbation(
    base: &ErrorParameters,
    perturbed: &ErrorParameters,
    step: f64,
    site_exact: bool,
) -> Option<usize> {
    if !(step != 0.0) {
        return None;
    }
    let order = |p: &ErrorParameters| {
        [
            p.lever_arm_error_x_m,
            p.lever_arm_error_y_m,
            p.yaw_misalignment_rad,
            p.roll_scale,
            p.latency_s,
            p.boresight_roll_rad,
            p.boresight_pitch_rad,
            p.boresight_heading_rad,
            p.surface_sound_speed_error_m_per_s,
        ]
    };
    let mut found = None;
    for (index, (from, to)) in order(base).into_iter().zip(order(perturbed)).enumerate() {
        if to == from {
            continue;
        }
        // `x + step − x` is `step` up to the rounding of the sum.
        if found.is_some() || (to - from - step).abs() > 4.0 * f64::EPSILON * (from.abs() + step.abs()) {
            return None;
        }
        found = Some(index);
    }
    found.filter(|&i| i < EXACT_PARAMETERS || site_exact)
}

/// A transmit event (ping and sector) and what is needed of the navigation
/// at and after it.
#[derive(Debug, Clone, Copy)]
struct Event {
    time_s: f64,
    /// Reference point at transmit, m.
    north_m: f64,
    east_m: f64,
    /// Velocity of the navigation interval holding the transmit time, and
    /// that interval's end: a receive time inside it is at
    /// `north + v·elapsed` without a walk.
    v_north_ms: f64,
    v_east_ms: f64,
    nav_end_s: f64,
    /// Navigation and attitude intervals holding the transmit time.
    nav_index: u32,
    attitude_index: u32,
    /// Which of [`FitnessEvaluator::tx_lever_offsets_m`] this event's
    /// sector leaves from.
    tx_lever: u32,
}

impl Event {
    /// Where the walk to a sounding's receive-time attitude interval
    /// starts: this event's interval plus the sounding's stored step.
    #[inline(always)]
    fn rx_attitude_hint(&self, step: u16) -> u32 {
        self.attitude_index + u32::from(step)
    }
}

/// What one candidate fixes for a whole evaluation.
struct Context {
    arch: pulp::Arch,
    candidate: Candidate,
    tx_poses: Vec<ArrayPose>,
    /// How every event's transmit pose changes with the parameters (for
    /// exact derivatives); `None` where the pose came from the scalar path.
    tx_derivatives: Vec<Option<PoseDerivatives>>,
    lever_rx: DVec3,
    block: BlockConstants,
    /// The recorded steering sines times this are the true ones (§3b).
    sine_scale: f64,
    /// The true sound speed at the arrays, m/s (§3b).
    sound_speed_ms: f64,
}

/// Positions of one block of soundings.
#[derive(Clone, Copy)]
struct BlockPositions {
    out: BlockOutputs,
    /// Whether the lane has a solution.
    solved: [bool; LANES],
}

impl BlockPositions {
    #[inline(always)]
    fn get(&self, lane: usize) -> Option<DVec3> {
        self.solved[lane].then(|| DVec3::new(self.out.x[lane], self.out.y[lane], self.out.z[lane]))
    }
}

/// Precomputed fitness of one survey selection.
#[derive(Debug, Clone)]
pub struct FitnessEvaluator {
    /// Shared between an evaluator and its [`Self::subset`]s.
    attitude: std::sync::Arc<AttitudeTable>,
    lever_tx: DVec3,
    /// The distinct transmit sector phase-centre offsets of the events
    /// (the first is zero): each event's transmit lever arm is `lever_tx`
    /// plus one of them, so the poses of one offset share one lever arm
    /// and keep their exact derivatives.
    tx_lever_offsets_m: Vec<DVec3>,
    /// The events of each offset, when there is more than one offset
    /// (empty otherwise: every event has offset 0).
    events_by_lever: Vec<Vec<u32>>,
    lever_rx: DVec3,
    tx_axis_vessel: DVec3,
    rx_axis_vessel: DVec3,
    ref_below_waterline_m: f64,
    rays: Rays,
    // Transmit events (one per ping and sector).
    /// Transmit events (one per ping and sector), one cache line each.
    events: Vec<Event>,
    // Navigation (the receive positions are interpolated per evaluation,
    // exactly as `Navigation::position_at` does, instead of stored).
    nav_time: Vec<f64>,
    nav_north: Vec<f64>,
    nav_east: Vec<f64>,
    // Soundings.
    s_event: Vec<u32>,
    /// The receive time's attitude interval as a step from the transmit
    /// event's (a walking hint: saturated steps only cost a longer walk).
    s_rx_step: Vec<u16>,
    s_sin_tx: Vec<f64>,
    s_sin_rx: Vec<f64>,
    s_twtt: Vec<f64>,
    /// Which survey sounding each one is, as runs of consecutive beams.
    soundings: SoundingRuns,
    surface: SurfaceKind,
    centre_n: f64,
    centre_e: f64,
    /// 1 / the horizontal scale of the reduced coordinates (a power of two).
    inv_scale: f64,
    reference_coefficients: [f64; 6],
    latency_margin_s: f64,
    rms_uncorrected_m: f64,
    unsolvable: Option<Unsolvable>,
}

/// Most parameters [`FitnessEvaluator::linearize`] handles at once.
pub const MAX_LINEARIZED: usize = 9;

/// Gauss–Newton sums of [`FitnessEvaluator::linearize`].
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// `JᵀJ`, k×k row-major.
    pub jtj: Vec<f64>,
    /// `Jᵀr`.
    pub jtr: Vec<f64>,
    /// `rᵀr`, m².
    pub sum_sq_m2: f64,
    /// Soundings.
    pub count: usize,
}

#[derive(Debug, Clone, Copy, Default)]
struct LinearSums {
    ata: [[f64; 6]; 6],
    atz: [f64; 6],
    dtd: [[f64; MAX_LINEARIZED]; MAX_LINEARIZED],
    dta: [[f64; 6]; MAX_LINEARIZED],
    dtz: [f64; MAX_LINEARIZED],
    zz: f64,
    count: usize,
}

impl LinearSums {
    fn add(&mut self, o: &Self) {
        for a in 0..6 {
            for b in 0..6 {
                self.ata[a][b] += o.ata[a][b];
            }
            self.atz[a] += o.atz[a];
        }
        for j in 0..MAX_LINEARIZED {
            for l in 0..MAX_LINEARIZED {
                self.dtd[j][l] += o.dtd[j][l];
            }
            for a in 0..6 {
                self.dta[j][a] += o.dta[j][a];
            }
            self.dtz[j] += o.dtz[j];
        }
        self.zz += o.zz;
        self.count += o.count;
    }
}

/// Default margin of latency the evaluator supports, s.
pub const DEFAULT_LATENCY_MARGIN_S: f64 = 0.1;

impl FitnessEvaluator {
    /// Selects soundings with `selection` and prepares them, supporting
    /// candidate latencies within ±`DEFAULT_LATENCY_MARGIN_S` (0.1 s).
    pub fn new(survey: &Survey, selection: &SelectionConfig, surface: SurfaceKind) -> Result<Self, FitnessError> {
        let (soundings, _) = select_soundings(survey, selection);
        Self::from_soundings(survey, &soundings, surface, DEFAULT_LATENCY_MARGIN_S)
    }

    /// Prepares the given soundings. Soundings whose transmit or receive
    /// time ± `latency_margin_s` leaves the attitude span are dropped, so
    /// any candidate latency within the margin is well defined.
    pub fn from_soundings(
        survey: &Survey,
        soundings: &[SoundingIndex],
        surface: SurfaceKind,
        latency_margin_s: f64,
    ) -> Result<Self, FitnessError> {
        Self::from_selection(survey, soundings.to_vec(), surface, latency_margin_s)
    }

    /// [`Self::from_soundings`] taking the selection by value: it is
    /// released (turned into runs of consecutive beams) before the
    /// evaluator's own arrays are allocated, so it is not part of the peak.
    pub fn from_selection(
        survey: &Survey,
        soundings: Vec<SoundingIndex>,
        surface: SurfaceKind,
        latency_margin_s: f64,
    ) -> Result<Self, FitnessError> {
        let table = std::sync::Arc::new(AttitudeTable::new(survey.attitude()));
        Self::build(survey, soundings, surface, latency_margin_s, table)
    }

    /// An evaluator over other soundings of the same survey (e.g. a
    /// subsample), with this one's surface and latency margin, sharing its
    /// precomputed attitude table instead of building another (one table
    /// is ~100 B per attitude sample). `survey` must be the survey this
    /// evaluator was built from; if its attitude record differs in length,
    /// a table of its own is built.
    pub fn subset(&self, survey: &Survey, soundings: &[SoundingIndex]) -> Result<Self, FitnessError> {
        let table = if self.attitude.len() == survey.attitude().len() {
            self.attitude.clone()
        } else {
            std::sync::Arc::new(AttitudeTable::new(survey.attitude()))
        };
        Self::build(survey, soundings.to_vec(), self.surface, self.latency_margin_s, table)
    }

    fn build(
        survey: &Survey,
        soundings: Vec<SoundingIndex>,
        surface: SurfaceKind,
        latency_margin_s: f64,
        attitude: std::sync::Arc<AttitudeTable>,
    ) -> Result<Self, FitnessError> {
        let n = soundings.len();
        let selection: SoundingRuns = soundings.into_iter().collect();
        let att = survey.attitude();
        let inst = survey.installation();
        let (a0, a1) = att.span_s();
        let margin = latency_margin_s.abs();
        let nav = survey.navigation();
        let mut me = Self {
            attitude,
            lever_tx: inst.lever_arm_tx_m,
            tx_lever_offsets_m: vec![DVec3::ZERO],
            events_by_lever: Vec::new(),
            lever_rx: inst.lever_arm_rx_m,
            tx_axis_vessel: inst.mount_tx.r_vessel_from_array().apply(DVec3::X),
            rx_axis_vessel: inst.mount_rx.r_vessel_from_array().apply(DVec3::Y),
            ref_below_waterline_m: inst.ref_below_waterline_m,
            rays: match survey.svp() {
                Some(p) => Rays::Profile(Box::new(Layers::new(p)), inst.sound_speed_ms, inst.ray_origin),
                None => Rays::Straight(inst.sound_speed_ms),
            },
            events: Vec::new(),
            nav_time: nav.samples().iter().map(|s| s.time_s).collect(),
            nav_north: nav.samples().iter().map(|s| s.north_m).collect(),
            nav_east: nav.samples().iter().map(|s| s.east_m).collect(),
            s_event: Vec::new(),
            s_rx_step: Vec::new(),
            s_sin_tx: Vec::new(),
            s_sin_rx: Vec::new(),
            s_twtt: Vec::new(),
            soundings: SoundingRuns::new(),
            surface,
            centre_n: 0.0,
            centre_e: 0.0,
            inv_scale: 1.0,
            reference_coefficients: [0.0; 6],
            latency_margin_s: margin,
            rms_uncorrected_m: f64::INFINITY,
            unsolvable: None,
        };
        for v in [&mut me.s_sin_tx, &mut me.s_sin_rx, &mut me.s_twtt] {
            v.reserve_exact(n);
        }
        me.s_event.reserve_exact(n);
        me.s_rx_step.reserve_exact(n);
        let mut last_event: Option<(u32, u64, u32)> = None; // (ping, tx time bits, lever)
        let sector_offsets = &inst.tx_sector_offsets;
        let mut sectors_of: Option<(u32, u16)> = None; // (ping, its sector count)
        let (n0, n1) = nav.span_s();
        let att_times = att.times_s();
        let (mut att_hint_tx, mut att_hint_rx, mut nav_hint) = (0, 0, 0);
        for s in selection.iter() {
            let Some(ping) = survey.pings().get(s.ping as usize) else {
                continue;
            };
            let Some(beam) = ping.beams.get(s.beam as usize) else {
                continue;
            };
            let (t_tx, t_rx) = (ping.tx_time_s(beam), ping.rx_time_s(beam));
            if !(t_tx - margin >= a0 && t_rx + margin <= a1) {
                continue;
            }
            // The same spans and intervals as `Navigation::position_at` and
            // `AttitudeSeries::locate`, found by walking from the previous
            // sounding's (soundings come in time order) instead of a binary
            // search per sounding.
            if !(t_tx >= n0 && t_tx <= n1 && t_rx >= n0 && t_rx <= n1) {
                continue;
            }
            let ti = walk_interval(att_times, t_tx, &mut att_hint_tx);
            let ri = walk_interval(att_times, t_rx, &mut att_hint_rx);
            let tx_lever = if sector_offsets.is_zero() {
                0
            } else {
                let sectors = match sectors_of {
                    Some((p, n)) if p == s.ping => n,
                    _ => {
                        let n = ping.sector_count();
                        sectors_of = Some((s.ping, n));
                        n
                    }
                };
                let offset = sector_offsets.offset_m(sectors, beam.sector);
                let found = me.tx_lever_offsets_m.iter().position(|o| *o == offset);
                found.unwrap_or_else(|| {
                    me.tx_lever_offsets_m.push(offset);
                    me.tx_lever_offsets_m.len() - 1
                }) as u32
            };
            let key = (s.ping, t_tx.to_bits(), tx_lever);
            if last_event != Some(key) {
                // A new transmit event (pings are contiguous in survey order).
                let ni = walk_interval(&me.nav_time, t_tx, &mut nav_hint);
                let (tn, te) = me.navigation_at(t_tx, ni as u32);
                let dt = me.nav_time[ni + 1] - me.nav_time[ni];
                me.events.push(Event {
                    time_s: t_tx,
                    north_m: tn,
                    east_m: te,
                    v_north_ms: (me.nav_north[ni + 1] - me.nav_north[ni]) / dt,
                    v_east_ms: (me.nav_east[ni + 1] - me.nav_east[ni]) / dt,
                    nav_end_s: me.nav_time[ni + 1],
                    nav_index: ni as u32,
                    attitude_index: ti as u32,
                    tx_lever,
                });
                last_event = Some(key);
            }
            me.s_event.push((me.events.len() - 1) as u32);
            let tx_index = me.events[me.events.len() - 1].attitude_index as usize;
            me.s_rx_step
                .push(u16::try_from(ri.saturating_sub(tx_index)).unwrap_or(u16::MAX));
            // (Radians for now; their sines are taken in parallel below.)
            me.s_sin_tx.push(beam.tx_steer_rad);
            me.s_sin_rx.push(beam.rx_steer_rad);
            me.s_twtt.push(beam.twtt_s);
            me.soundings.push(s);
        }
        drop(selection);
        if me.tx_lever_offsets_m.len() > 1 {
            me.events_by_lever = vec![Vec::new(); me.tx_lever_offsets_m.len()];
            for (e, event) in me.events.iter().enumerate() {
                me.events_by_lever[event.tx_lever as usize].push(e as u32);
            }
        }
        let needed = surface.terms() + 10;
        if me.soundings.len() < needed {
            return Err(FitnessError::TooFewSoundings {
                found: me.soundings.len(),
                needed,
            });
        }
        me.shrink_to_fit();
        me.s_sin_tx.par_iter_mut().for_each(|v| *v = v.sin());
        me.s_sin_rx.par_iter_mut().for_each(|v| *v = v.sin());
        // Conditioning: centre, scale and a reference surface from the
        // uncorrected soundings.
        // Two streaming passes (no position is stored): centre and extent,
        // then the normal equations of the reference surface.
        let ctx = me.context(&ErrorParameters::NONE);
        let chunks = me.len().div_ceil(CHUNK);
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
                let end = ((c + 1) * CHUNK).min(me.len());
                let mut count = 0usize;
                for start in (c * CHUNK..end).step_by(CONDITIONING_STRIDE * LANES) {
                    let n = LANES.min(end - start);
                    let block = me.block_positions(&ctx, start, n);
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
        me.centre_n = centre.x;
        me.centre_e = centre.y;
        let extent = (centre.x - lo.x)
            .max(hi.x - centre.x)
            .max(centre.y - lo.y)
            .max(hi.y - centre.y)
            .max(1.0);
        // A power of two at least the extent: dividing by it is multiplying
        // by its exact reciprocal, so the hot loop multiplies.
        me.inv_scale = 1.0 / power_of_two_at_least(extent);
        // Reference coefficients start at zero; reduced() then gives z − 0.
        let terms = surface.terms();
        let partial: Vec<(Accumulator, Vec<usize>)> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut acc = Accumulator::new();
                let mut row = [0.0; 6];
                let mut missing = Vec::new();
                me.for_each_position(&ctx, c, |i, p| {
                    let Some(p) = p else {
                        missing.push(i);
                        return;
                    };
                    let (x, y, _) = me.reduced(p);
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
            me.unsolvable = Some(Unsolvable {
                count: missing.len(),
                first: me.soundings.get(first).expect("a kept sounding"),
            });
            me.remove_soundings(&missing);
            if me.soundings.len() < needed {
                return Err(FitnessError::TooFewSoundings {
                    found: me.soundings.len(),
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
        me.rms_uncorrected_m = if total.count > 0 && solve_spd(&total.ata, &total.atz, terms).is_some() {
            ((total.zz - explained).max(0.0) / total.count as f64).sqrt()
        } else {
            f64::INFINITY
        };
        coefficients[0] += centre.z;
        me.reference_coefficients = coefficients;
        Ok(me)
    }

    /// RMS about the least-squares surface with no correction, m (what
    /// [`Self::rms_m`] gives for [`ErrorParameters::NONE`], up to rounding),
    /// computed while preparing.
    pub fn rms_uncorrected_m(&self) -> f64 {
        self.rms_uncorrected_m
    }

    /// Soundings left out because their recorded geometry has no solution
    /// (none when every selected sounding georeferences).
    pub fn unsolvable(&self) -> Option<Unsolvable> {
        self.unsolvable
    }

    /// Removes the soundings at `sorted` (increasing positions).
    fn remove_soundings(&mut self, sorted: &[usize]) {
        // Whether position `i` stays, asked for i = 0, 1, 2, … in turn.
        let survivors = || {
            let mut gone = sorted.iter().peekable();
            move |i: usize| {
                let removed = gone.peek() == Some(&&i);
                if removed {
                    gone.next();
                }
                !removed
            }
        };
        fn retain<T>(v: &mut Vec<T>, mut keep: impl FnMut(usize) -> bool) {
            let mut i = 0;
            v.retain(|_| {
                i += 1;
                keep(i - 1)
            });
            v.shrink_to_fit();
        }
        retain(&mut self.s_event, survivors());
        retain(&mut self.s_rx_step, survivors());
        retain(&mut self.s_sin_tx, survivors());
        retain(&mut self.s_sin_rx, survivors());
        retain(&mut self.s_twtt, survivors());
        let mut keep = survivors();
        self.soundings = std::mem::take(&mut self.soundings)
            .iter()
            .enumerate()
            .filter(|&(i, _)| keep(i))
            .map(|(_, s)| s)
            .collect();
    }

    fn shrink_to_fit(&mut self) {
        self.events.shrink_to_fit();
        self.s_event.shrink_to_fit();
        self.s_rx_step.shrink_to_fit();
        self.s_sin_tx.shrink_to_fit();
        self.s_sin_rx.shrink_to_fit();
        self.s_twtt.shrink_to_fit();
        self.soundings.shrink_to_fit();
    }

    /// Positions of every sounding under `params`, or `None` if any has no
    /// solution (24 bytes per sounding, no option tags).
    pub fn positions_all(&self, params: &ErrorParameters) -> Option<Vec<DVec3>> {
        let ctx = self.context(params);
        let mut out = vec![DVec3::ZERO; self.len()];
        let ok = out
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut ok = true;
                self.for_each_position(&ctx, c, |i, p| match p {
                    Some(p) => chunk[i - c * CHUNK] = p,
                    None => ok = false,
                });
                ok
            })
            .reduce(|| true, |a, b| a && b);
        ok.then_some(out)
    }

    /// The soundings used, in order (as runs of consecutive beams; `to_vec`
    /// gives the plain list).
    pub fn soundings(&self) -> &SoundingRuns {
        &self.soundings
    }
    /// Heap bytes this evaluator holds, by part: `(per_sounding, other)`.
    /// `per_sounding` is the arrays with one entry per sounding (steering
    /// sines, travel time, event index, receive attitude step: 30 B each);
    /// `other` is the transmit events, the navigation, the sounding runs, the
    /// profile's layers and the attitude table (shared with
    /// [`Self::subset`]s, so counted in each).
    pub fn heap_bytes(&self) -> (usize, usize) {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let per_sounding = bytes(&self.s_event)
            + bytes(&self.s_rx_step)
            + bytes(&self.s_sin_tx)
            + bytes(&self.s_sin_rx)
            + bytes(&self.s_twtt);
        let layers = match &self.rays {
            Rays::Profile(layers, ..) => layers.heap_bytes(),
            Rays::Straight(_) => 0,
        };
        let other = bytes(&self.events)
            + bytes(&self.nav_time)
            + bytes(&self.nav_north)
            + bytes(&self.nav_east)
            + self.soundings.heap_bytes()
            + layers
            + self.attitude.heap_bytes();
        (per_sounding, other)
    }

    /// Number of soundings used.
    pub fn len(&self) -> usize {
        self.soundings.len()
    }
    /// Whether no sounding is used (never true for a built evaluator).
    pub fn is_empty(&self) -> bool {
        self.soundings.is_empty()
    }
    /// The surface fitted.
    pub fn surface(&self) -> SurfaceKind {
        self.surface
    }
    /// Largest |latency| a candidate may have, s.
    pub fn latency_margin_s(&self) -> f64 {
        self.latency_margin_s
    }

    /// Pose of an array under a candidate (interchange §3 inverse, §4).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn pose(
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

    /// Transmit poses of every event under `params`, [`LANES`] at a time
    /// through the vectorised attitude kernel (flagged lanes on the scalar
    /// path), and their derivatives if `with_derivatives` (else an empty
    /// vector).
    fn tx_poses(
        &self,
        params: &ErrorParameters,
        with_derivatives: bool,
    ) -> (Vec<ArrayPose>, Vec<Option<PoseDerivatives>>) {
        struct Op<'a> {
            me: &'a FitnessEvaluator,
            params: &'a ErrorParameters,
            with_derivatives: bool,
        }
        impl pulp::WithSimd for Op<'_> {
            type Output = (Vec<ArrayPose>, Vec<Option<PoseDerivatives>>);
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
                self.me.tx_poses_inline(self.params, self.with_derivatives)
            }
        }
        pulp::Arch::new().dispatch(Op {
            me: self,
            params,
            with_derivatives,
        })
    }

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

    /// Navigation at `time_s` (≥ the time of sample `hint`), the same
    /// interval and arithmetic as `Navigation::position_at`.
    #[inline(always)]
    fn navigation_at(&self, time_s: f64, hint: u32) -> (f64, f64) {
        let t = &self.nav_time;
        let last = t.len() - 2;
        let mut i = (hint as usize).min(last);
        while i < last && t[i + 1] <= time_s {
            i += 1;
        }
        let w = (time_s - t[i]) / (t[i + 1] - t[i]);
        (
            self.nav_north[i] + w * (self.nav_north[i + 1] - self.nav_north[i]),
            self.nav_east[i] + w * (self.nav_east[i + 1] - self.nav_east[i]),
        )
    }

    #[inline]
    fn sounding(&self, ctx: &Context, i: usize) -> Option<DVec3> {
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

    /// The survey's ray model under a candidate (the true sound speed at the
    /// arrays, §3b), borrowed.
    #[inline(always)]
    fn ray_model(&self, ctx: &Context) -> RayModel<'_> {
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
    fn site_derivatives_exact(&self) -> bool {
        matches!(self.rays, Rays::Straight(_))
    }

    /// The sound speed at the arrays the survey recorded, m/s.
    fn recorded_sound_speed_ms(&self) -> f64 {
        match self.rays {
            Rays::Straight(c) | Rays::Profile(_, c, _) => c,
        }
    }

    /// What `params` fixes for a whole evaluation.
    fn context(&self, params: &ErrorParameters) -> Context {
        self.context_with(params, false)
    }

    /// [`Self::context`], with the transmit poses' derivatives if asked
    /// (for [`Self::linearize`]).
    fn context_with(&self, params: &ErrorParameters, with_derivatives: bool) -> Context {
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

    /// Calls `f(i, position)` for every sounding `i` of chunk `chunk`, in
    /// order, computing them a block at a time.
    #[inline]
    fn for_each_position(&self, ctx: &Context, chunk: usize, mut f: impl FnMut(usize, Option<DVec3>)) {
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
    fn block_positions(&self, ctx: &Context, start: usize, n: usize) -> BlockPositions {
        struct Op<'a> {
            me: &'a FitnessEvaluator,
            ctx: &'a Context,
            start: usize,
            n: usize,
        }
        impl pulp::WithSimd for Op<'_> {
            type Output = BlockPositions;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> BlockPositions {
                self.me.block_positions_inline(self.ctx, self.start, self.n)
            }
        }
        ctx.arch.dispatch(Op {
            me: self,
            ctx,
            start,
            n,
        })
    }

    /// [`Self::block_positions`] for callers already inside a dispatched
    /// operation.
    #[inline(always)]
    fn block_positions_inline(&self, ctx: &Context, start: usize, n: usize) -> BlockPositions {
        self.block_positions_inline_with(ctx, start, n, None)
    }

    #[inline(always)]
    fn block_positions_inline_with(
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
    fn profile_block(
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

    /// Georeferenced positions (north, east, depth) of every sounding under
    /// `params`; `None` where the geometry has no solution.
    pub fn positions(&self, params: &ErrorParameters) -> Vec<Option<DVec3>> {
        let ctx = self.context(params);
        let mut out = vec![None; self.len()];
        out.par_chunks_mut(CHUNK).enumerate().for_each(|(c, chunk)| {
            self.for_each_position(&ctx, c, |i, p| chunk[i - c * CHUNK] = p);
        });
        out
    }

    #[inline]
    fn reduced(&self, p: DVec3) -> (f64, f64, f64) {
        let x = (p.x - self.centre_n) * self.inv_scale;
        let y = (p.y - self.centre_e) * self.inv_scale;
        let mut row = [0.0; 6];
        self.surface.design_row(x, y, &mut row);
        let terms = self.surface.terms();
        let reference: f64 = (0..terms).map(|k| row[k] * self.reference_coefficients[k]).sum();
        (x, y, p.z - reference)
    }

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
                struct Op<'a> {
                    me: &'a FitnessEvaluator,
                    ctx: &'a Context,
                    chunk: usize,
                }
                impl pulp::WithSimd for Op<'_> {
                    type Output = Accumulator;
                    #[inline(always)]
                    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Accumulator {
                        self.me.surface_sums(self.ctx, self.chunk)
                    }
                }
                ctx.arch.dispatch(Op {
                    me: self,
                    ctx: &ctx,
                    chunk,
                })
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
                struct Op<'a> {
                    me: &'a FitnessEvaluator,
                    contexts: &'a [Context],
                    chunk: usize,
                }
                impl pulp::WithSimd for Op<'_> {
                    type Output = Vec<Accumulator>;
                    #[inline(always)]
                    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Vec<Accumulator> {
                        self.me.surface_sums_many(self.contexts, self.chunk)
                    }
                }
                contexts[0].arch.dispatch(Op {
                    me: self,
                    contexts: group(task % groups),
                    chunk: task / groups,
                })
            })
            .collect();
        (0..contexts.len())
            .map(|i| {
                let (g, k) = (i / per_group, i % per_group);
                rms_of((0..chunks).map(|c| &partial[c * groups + g][k]), terms)
            })
            .collect()
    }

    /// Design rows (1, x, y, x², xy, y² in centred, scaled coordinates) and
    /// reference-reduced depths of a block's lanes, as [`Self::reduced`]
    /// computes them; lanes not `used` are exact zeros (selects, not
    /// products, so that a NaN there cannot leak in).
    #[inline(always)]
    fn reduce_lanes(&self, out: &BlockOutputs, used: &[bool; LANES]) -> ([[f64; LANES]; 6], [f64; LANES]) {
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

    /// The Gauss–Newton sums of one chunk (see [`Self::linearize`]): the
    /// positions under every candidate of `sets` (`sets[0]` the base), the
    /// reduced depths' differences, and one partial sum per lane, added
    /// lane by lane at the end. `None` if any sounding has no solution.
    #[inline(always)]
    fn linear_sums(
        &self,
        sets: &[Context],
        exact: &[Option<usize>],
        steps: &[f64],
        chunk: usize,
    ) -> Option<LinearSums> {
        let k = exact.len();
        let terms = self.surface.terms();
        let coef = self.reference_coefficients;
        let analytic = exact.iter().any(Option::is_some);
        let unsolved = BlockPositions {
            out: BlockOutputs::default(),
            solved: [false; LANES],
        };
        let mut blocks = [unsolved; MAX_LINEARIZED + 1];
        let mut derivatives = Derivatives::new(exact.iter().flatten().any(|&i| i >= EXACT_PARAMETERS));
        // Lane-wise partial sums.
        let mut ata = [[[0.0; LANES]; 6]; 6];
        let mut atz = [[0.0; LANES]; 6];
        let mut dtd = [[[0.0; LANES]; MAX_LINEARIZED]; MAX_LINEARIZED];
        let mut dta = [[[0.0; LANES]; 6]; MAX_LINEARIZED];
        let mut dtz = [[0.0; LANES]; MAX_LINEARIZED];
        let mut zz = [0.0; LANES];
        let mut count = 0;
        let end = ((chunk + 1) * CHUNK).min(self.len());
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
                if !blocks[0].solved[lane] {
                    return None;
                }
            }
            // Reduced coordinates and depths, design rows, differences.
            let mut used = [false; LANES];
            used[..n].fill(true);
            let (rows, z) = self.reduce_lanes(&blocks[0].out, &used);
            let mut d = [[0.0; LANES]; MAX_LINEARIZED];
            for lane in 0..LANES {
                let (x, y) = (rows[1][lane], rows[2][lane]);
                // d(z − reference(x, y)) for an exact derivative.
                let slope_x = coef[1] + 2.0 * coef[3] * x + coef[4] * y;
                let slope_y = coef[2] + coef[4] * x + 2.0 * coef[5] * y;
                for j in 0..k {
                    if let Some(axis) = exact[j] {
                        let dp = derivatives.position(axis, lane);
                        let value = dp.z - (slope_x * dp.x + slope_y * dp.y) * self.inv_scale;
                        d[j][lane] = if used[lane] { value } else { 0.0 };
                    }
                }
            }
            for j in 0..k {
                match exact[j] {
                    Some(_) => {
                        // A lane the scalar path computed has no exact
                        // derivative: forward difference.
                        for lane in 0..n {
                            if blocks[0].out.flagged[lane] {
                                let pj = self.sounding(&sets[j + 1], start + lane)?;
                                d[j][lane] = (self.reduced(pj).2 - z[lane]) / steps[j];
                            }
                        }
                    }
                    None => {
                        let block = &blocks[j + 1];
                        for lane in 0..n {
                            if !block.solved[lane] {
                                return None;
                            }
                        }
                        // Forward differences of the reduced depths, all
                        // lanes at once.
                        let (_, zj) = self.reduce_lanes(&block.out, &used);
                        for lane in 0..LANES {
                            let value = (zj[lane] - z[lane]) / steps[j];
                            d[j][lane] = if used[lane] { value } else { 0.0 };
                        }
                    }
                }
            }
            for a in 0..terms {
                for b in 0..=a {
                    for l in 0..LANES {
                        ata[a][b][l] += rows[a][l] * rows[b][l];
                    }
                }
                for l in 0..LANES {
                    atz[a][l] += rows[a][l] * z[l];
                }
            }
            for j in 0..k {
                for i in 0..=j {
                    for l in 0..LANES {
                        dtd[j][i][l] += d[j][l] * d[i][l];
                    }
                }
                for a in 0..terms {
                    for l in 0..LANES {
                        dta[j][a][l] += d[j][l] * rows[a][l];
                    }
                }
                for l in 0..LANES {
                    dtz[j][l] += d[j][l] * z[l];
                }
            }
            for l in 0..LANES {
                zz[l] += z[l] * z[l];
            }
            count += n;
        }
        let sum = |v: &[f64; LANES]| v.iter().sum::<f64>();
        let mut acc = LinearSums::default();
        for a in 0..terms {
            for b in 0..=a {
                acc.ata[a][b] = sum(&ata[a][b]);
            }
            acc.atz[a] = sum(&atz[a]);
        }
        for j in 0..k {
            for i in 0..=j {
                acc.dtd[j][i] = sum(&dtd[j][i]);
            }
            for a in 0..terms {
                acc.dta[j][a] = sum(&dta[j][a]);
            }
            acc.dtz[j] = sum(&dtz[j]);
        }
        acc.zz = sum(&zz);
        acc.count = count;
        Some(acc)
    }

    /// Fitness of Eq 14: `1 / RMS`.
    pub fn fitness(&self, params: &ErrorParameters) -> f64 {
        1.0 / self.rms_m(params)
    }

    /// Gauss–Newton sums about `base` without storing a residual or a
    /// Jacobian per sounding: with `D` the forward differences of the
    /// (reference-reduced) depths for each `perturbed[j]` over `steps[j]`, `A`
    /// the surface design and `z` the reduced depths, the residuals are
    /// `r = (I − P)z`, the Jacobian `J = (I − P)D` (P the projection onto A),
    /// so `JᵀJ = DᵀD − DᵀA(AᵀA)⁻¹AᵀD`, `Jᵀr = Dᵀz − DᵀA(AᵀA)⁻¹Aᵀz` and
    /// `rᵀr = zᵀz − zᵀA(AᵀA)⁻¹Aᵀz` are sums over soundings, accumulated in
    /// one parallel pass in fixed chunk order. (Subtracting the reference
    /// surface first carries the horizontal motion of the soundings across a
    /// sloping seabed into D.) `None` if any sounding has no solution.
    pub fn linearize(
        &self,
        base: &ErrorParameters,
        perturbed: &[ErrorParameters],
        steps: &[f64],
    ) -> Option<Linearization> {
        let k = perturbed.len().min(steps.len());
        if k > MAX_LINEARIZED {
            return None;
        }
        let terms = self.surface.terms();
        let sets: Vec<Context> = std::iter::once(base)
            .chain(perturbed.iter().take(k))
            .enumerate()
            .map(|(j, p)| self.context_with(p, j == 0))
            .collect();
        // Perturbations of one parameter alone (a lever-arm error, the yaw
        // misalignment, the roll scale or the latency) are differentiated
        // exactly (straight rays: see
        // `lanes::straight_block`; profile rays: `Self::profile_block`), so
        // they cost no georeferencing of their own.
        let exact: Vec<Option<usize>> = perturbed
            .iter()
            .zip(steps)
            .take(k)
            .map(|(p, &h)| single_perturbation(base, p, h, self.site_derivatives_exact()))
            .collect();
        let chunks = self.len().div_ceil(CHUNK);
        let partial: Vec<Option<LinearSums>> = (0..chunks)
            .into_par_iter()
            .map(|chunk| {
                struct Op<'a> {
                    me: &'a FitnessEvaluator,
                    sets: &'a [Context],
                    exact: &'a [Option<usize>],
                    steps: &'a [f64],
                    chunk: usize,
                }
                impl pulp::WithSimd for Op<'_> {
                    type Output = Option<LinearSums>;
                    #[inline(always)]
                    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Option<LinearSums> {
                        self.me.linear_sums(self.sets, self.exact, self.steps, self.chunk)
                    }
                }
                sets[0].arch.dispatch(Op {
                    me: self,
                    sets: &sets,
                    exact: &exact,
                    steps,
                    chunk,
                })
            })
            .collect();
        let mut t = LinearSums::default();
        for p in partial {
            t.add(&p?);
        }
        for a in 0..terms {
            for b in a + 1..terms {
                t.ata[a][b] = t.ata[b][a];
            }
        }
        // (AᵀA)⁻¹ applied to Aᵀz and to each AᵀD column.
        let w = solve_spd(&t.ata, &t.atz, terms)?;
        let mut v = [[0.0; 6]; MAX_LINEARIZED];
        for j in 0..k {
            let mut col = [0.0; 6];
            col[..terms].copy_from_slice(&t.dta[j][..terms]);
            v[j] = solve_spd(&t.ata, &col, terms)?;
        }
        let dot = |a: &[f64; 6], b: &[f64; 6]| (0..terms).map(|i| a[i] * b[i]).sum::<f64>();
        let mut jtj = vec![0.0; k * k];
        let mut jtr = vec![0.0; k];
        for j in 0..k {
            for l in 0..=j {
                let value = t.dtd[j][l] - dot(&t.dta[j], &v[l]);
                jtj[j * k + l] = value;
                jtj[l * k + j] = value;
            }
            jtr[j] = t.dtz[j] - dot(&t.dta[j], &w);
        }
        let mut atz = [0.0; 6];
        atz[..terms].copy_from_slice(&t.atz[..terms]);
        Some(Linearization {
            jtj,
            jtr,
            sum_sq_m2: (t.zz - dot(&atz, &w)).max(0.0),
            count: t.count,
        })
    }

    /// Residuals about the least-squares surface under `params` (two
    /// passes: positions, then the fit), m, in sounding order; for
    /// least-squares refinement. `None` if any sounding has no solution.
    pub fn residuals(&self, params: &ErrorParameters) -> Option<Vec<f64>> {
        let mut points = self.positions_all(params)?;
        for p in points.iter_mut() {
            let (x, y, z) = self.reduced(*p);
            *p = DVec3::new(x, y, z);
        }
        Some(fit_surface(&points, self.surface).residuals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wobble_sim::{SimConfig, SonarKind, simulate};

    proptest::proptest! {
        #[test]
        fn walking_finds_the_binary_search_interval(
            steps in proptest::collection::vec(0.001f64..1.0, 2..40),
            queries in proptest::collection::vec(0.0f64..1.0, 1..40),
        ) {
            let mut times = vec![10.0];
            for s in &steps {
                let next = times[times.len() - 1] + s;
                times.push(next);
            }
            let (t0, t1) = (times[0], times[times.len() - 1]);
            let mut hint = 0;
            for q in queries {
                let t = t0 + q * (t1 - t0);
                let expected = times.partition_point(|&x| x <= t).saturating_sub(1).min(times.len() - 2);
                proptest::prop_assert_eq!(walk_interval(&times, t, &mut hint), expected);
            }
        }
    }

    /// The exact derivatives (lever-arm errors, yaw misalignment, roll
    /// scale, latency, and with straight rays the boresight angles and the
    /// surface sound speed error) give the same Gauss–Newton sums as forward
    /// differences (disguised by a step off by 1e-9 so that they are not
    /// recognised), to the forward differences' own O(step) error, about a
    /// point with every error non-zero: straight rays, and rays through a
    /// profile from either origin (where no lane may fall back to
    /// differences, so that the exact path is the one tested).
    #[test]
    fn exact_derivatives_match_forward_differences() {
        use wobble_beam::RayOrigin;
        for (seed, slope_deg, surface, svp, origin) in [
            (4, 0.0, SurfaceKind::Plane, false, RayOrigin::Midpoint),
            (5, 3.0, SurfaceKind::Quadric, false, RayOrigin::Midpoint),
            (6, 0.0, SurfaceKind::Plane, true, RayOrigin::Midpoint),
            (7, 3.0, SurfaceKind::Quadric, true, RayOrigin::Midpoint),
            (8, 2.0, SurfaceKind::Plane, true, RayOrigin::BistaticOffset),
        ] {
            let sim = simulate(&SimConfig {
                seed,
                pings: 60,
                slope_deg,
                svp,
                ..SimConfig::default()
            })
            .expect("simulates");
            let survey = sim.survey.with_ray_origin(origin);
            let (soundings, _) = select_soundings(&survey, &SelectionConfig::default());
            let eval = FitnessEvaluator::from_soundings(&survey, &soundings, surface, 0.06).expect("ok");
            let base = ErrorParameters {
                latency_s: 0.004,
                roll_scale: 1.01,
                yaw_misalignment_rad: 0.02,
                lever_arm_error_x_m: 0.3,
                lever_arm_error_y_m: -0.2,
                boresight_roll_rad: 0.004,
                boresight_pitch_rad: -0.008,
                boresight_heading_rad: 0.02,
                surface_sound_speed_error_m_per_s: 2.0,
            };
            // Latency's step is 2⁻¹⁶ s, a multiple of the spacing of f64 at
            // epoch times (2⁻²² s near 1.7·10⁹ s), so that the attitude is
            // read exactly that much later; a step of 1e-7 s would move it
            // by 2.4e-7 s. (The refinement needs no step: latency's
            // derivative is exact.)
            let steps = [1e-4, 1e-4, 1e-5, 1e-6, 2f64.powi(-16), 1e-6, 1e-6, 1e-6, 1e-3];
            let k = steps.len();
            let perturb = |index: usize, h: f64| {
                let mut p = base;
                match index {
                    0 => p.lever_arm_error_x_m += h,
                    1 => p.lever_arm_error_y_m += h,
                    2 => p.yaw_misalignment_rad += h,
                    3 => p.roll_scale += h,
                    4 => p.latency_s += h,
                    5 => p.boresight_roll_rad += h,
                    6 => p.boresight_pitch_rad += h,
                    7 => p.boresight_heading_rad += h,
                    _ => p.surface_sound_speed_error_m_per_s += h,
                }
                p
            };
            let exact_set: Vec<ErrorParameters> = (0..k).map(|i| perturb(i, steps[i])).collect();
            for (i, p) in exact_set.iter().enumerate() {
                let expected = (i < EXACT_PARAMETERS || !svp).then_some(i);
                assert_eq!(single_perturbation(&base, p, steps[i], !svp), expected);
            }
            let disguised: Vec<ErrorParameters> = (0..k).map(|i| perturb(i, steps[i] * (1.0 + 1e-9))).collect();
            for (i, p) in disguised.iter().enumerate() {
                assert_eq!(single_perturbation(&base, p, steps[i], !svp), None);
            }
            if svp {
                let ctx = eval.context_with(&base, true);
                let mut flagged = 0;
                for start in (0..eval.len()).step_by(LANES) {
                    let n = LANES.min(eval.len() - start);
                    let mut d = Derivatives::default();
                    let out = eval.profile_block(&ctx, start, n, Some(&mut d));
                    flagged += out.flagged[..n].iter().filter(|f| **f).count();
                }
                assert_eq!(flagged, 0, "seed {seed}: lanes without exact derivatives");
            }
            let exact = eval.linearize(&base, &exact_set, &steps).expect("solves");
            let differences = eval.linearize(&base, &disguised, &steps).expect("solves");
            assert_eq!(exact.sum_sq_m2, differences.sum_sq_m2);
            assert_ne!(exact.jtj, differences.jtj, "both went the same way");
            for i in 0..k {
                for j in 0..k {
                    let (a, b) = (exact.jtj[i * k + j], differences.jtj[i * k + j]);
                    let scale = (exact.jtj[i * k + i] * exact.jtj[j * k + j]).sqrt();
                    assert!((a - b).abs() <= 1e-4 * scale, "seed {seed}: JᵀJ[{i}][{j}] {a} vs {b}");
                }
                let scale = exact.jtj[i * k + i].sqrt() * exact.sum_sq_m2.sqrt();
                let (a, b) = (exact.jtr[i], differences.jtr[i]);
                assert!((a - b).abs() <= 1e-4 * scale, "Jᵀr[{i}] {a} vs {b}");
            }
        }
    }

    /// The prepared evaluator keeps 30 bytes per sounding, and the rest
    /// (events, navigation, sounding runs, attitude table) is small beside
    /// it on a survey of whole swaths: the memory budget of
    /// `docs/performance.md` § Memory.
    #[test]
    fn the_evaluator_keeps_30_bytes_per_sounding() {
        let sim = simulate(&SimConfig {
            seed: 3,
            pings: 400,
            ..SimConfig::default()
        })
        .expect("simulates");
        let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
        let eval = FitnessEvaluator::from_selection(&sim.survey, soundings, SurfaceKind::Plane, 0.06).expect("ok");
        let (per_sounding, other) = eval.heap_bytes();
        assert_eq!(per_sounding, 30 * eval.len());
        assert_eq!(eval.soundings().run_count(), 400, "one run per ping");
        // Mostly the attitude table: ~100 B per attitude sample, ~5 B per
        // sounding at this line's ping and attitude rates.
        assert!(other < 8 * eval.len(), "{other} B besides the {} soundings", eval.len());
    }

    /// A linearisation (exact derivatives and differences, straight and
    /// profile rays) does not depend on the thread count, bit for bit.
    #[test]
    fn linearize_is_the_same_for_any_thread_count() {
        for svp in [false, true] {
            let sim = simulate(&SimConfig {
                seed: 12,
                pings: 40,
                svp,
                ..SimConfig::default()
            })
            .expect("simulates");
            let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
            // Small chunks' worth of soundings: several chunks per thread.
            let eval =
                FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Quadric, 0.06).expect("ok");
            assert!(eval.len() > 2 * CHUNK, "{}", eval.len());
            let base = ErrorParameters {
                latency_s: 0.003,
                roll_scale: 1.004,
                yaw_misalignment_rad: 0.01,
                lever_arm_error_x_m: 0.1,
                lever_arm_error_y_m: -0.1,
                ..Default::default()
            };
            let steps = [1e-4, 1e-4, 1e-4, 1e-5, 1e-6];
            let perturbed: Vec<ErrorParameters> = (0..5)
                .map(|i| {
                    let mut p = base;
                    match i {
                        0 => p.latency_s += steps[0],
                        1 => p.lever_arm_error_x_m += steps[1],
                        2 => p.lever_arm_error_y_m += steps[2],
                        3 => p.yaw_misalignment_rad += steps[3],
                        _ => p.roll_scale += steps[4],
                    }
                    p
                })
                .collect();
            let runs: Vec<Linearization> = [1, 2, 3]
                .iter()
                .map(|&threads| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .expect("pool");
                    pool.install(|| eval.linearize(&base, &perturbed, &steps).expect("solves"))
                })
                .collect();
            assert_eq!(runs[0], runs[1], "svp {svp}");
            assert_eq!(runs[0], runs[2], "svp {svp}");
        }
    }

    /// A subset sharing the attitude table is the same evaluator as one
    /// built from scratch.
    #[test]
    fn subset_equals_a_fresh_evaluator() {
        let sim = simulate(&SimConfig {
            seed: 11,
            pings: 30,
            ..SimConfig::default()
        })
        .expect("simulates");
        let (soundings, _) = select_soundings(&sim.survey, &SelectionConfig::default());
        let full = FitnessEvaluator::from_soundings(&sim.survey, &soundings, SurfaceKind::Quadric, 0.06).expect("ok");
        let some: Vec<SoundingIndex> = soundings.iter().step_by(3).copied().collect();
        let shared = full.subset(&sim.survey, &some).expect("ok");
        let fresh = FitnessEvaluator::from_soundings(&sim.survey, &some, SurfaceKind::Quadric, 0.06).expect("ok");
        assert!(std::sync::Arc::ptr_eq(&shared.attitude, &full.attitude));
        let p = ErrorParameters {
            latency_s: 0.01,
            roll_scale: 1.01,
            ..ErrorParameters::NONE
        };
        assert_eq!(shared.rms_m(&p), fresh.rms_m(&p));
        assert_eq!(shared.soundings(), fresh.soundings());
    }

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
