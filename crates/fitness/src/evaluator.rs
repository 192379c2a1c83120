//! The prepared fitness evaluator: [`FitnessEvaluator`], how it is built
//! and what it answers.
//!
//! Everything that does not depend on the candidate parameters is computed
//! once (navigation at every transmit and receive time, attitude sample
//! intervals, shared transmit events, sines of the steering angles, a
//! reference surface for conditioning); each evaluation then
//! re-georeferences and accumulates the surface-fit normal equations in one
//! pass, split into fixed chunks across threads and reduced in chunk order,
//! so the result does not depend on the thread count.
//!
//! The parts, in the order an evaluation meets them: `prepare` builds the
//! per-sounding arrays and transmit events from a survey, `conditioning`
//! centres, scales and reduces them by a reference surface, `context`
//! fixes what one candidate changes for every sounding (transmit poses,
//! kernel constants), `blocks` gathers soundings a block at a time into
//! the vectorised kernels under the machine's best instruction set,
//! `sums` keeps the running normal-equation sums behind the RMS, and
//! `linearize` and `jacobian` the derivatives behind Gauss–Newton steps.

use crate::attitude_table::AttitudeTable;
use crate::selection::{SelectionConfig, select_soundings};
use crate::soundings::{SoundingIndex, SoundingRuns};
use crate::surface::{SurfaceKind, fit_surface};
use glam::DVec3;
use rayon::prelude::*;
use thiserror::Error;
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

mod blocks;
mod conditioning;
mod context;
mod dispatch;
mod jacobian;
mod linearize;
mod prepare;
mod sums;

pub use jacobian::SoundingJacobian;
pub use linearize::{Linearization, MAX_LINEARIZED};
use prepare::{Event, Rays};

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

/// Soundings per chunk: the unit of parallel work, and of the fixed order
/// in which partial sums are added.
const CHUNK: usize = 4096;

/// Selected soundings that the evaluator left out because their recorded
/// geometry has no solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Unsolvable {
    /// How many.
    pub count: usize,
    /// The first of them.
    pub first: SoundingIndex,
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
    /// Transmit events (one per ping and sector), one cache line each.
    events: Vec<Event>,
    // Navigation (the receive positions are interpolated per evaluation,
    // exactly as `Navigation::position_at` does, instead of stored).
    nav_time: Vec<f64>,
    nav_north: Vec<f64>,
    nav_east: Vec<f64>,
    // Soundings, one entry each (a structure of arrays, so that a block's
    // gather reads consecutive values).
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
    // Conditioning, found while preparing (`conditioning`).
    centre_n: f64,
    centre_e: f64,
    /// 1 / the horizontal scale of the reduced coordinates (a power of two).
    inv_scale: f64,
    reference_coefficients: [f64; 6],
    latency_margin_s: f64,
    rms_uncorrected_m: f64,
    unsolvable: Option<Unsolvable>,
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

    use wobble_sim::{SimConfig, simulate};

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
}
