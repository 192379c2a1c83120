//! The prepared fitness evaluator: everything that does not depend on the
//! candidate parameters is computed once (navigation at every transmit and
//! receive time, attitude sample intervals, shared transmit events, sines
//! of the steering angles, a reference surface for conditioning); each
//! evaluation then re-georeferences and accumulates the surface-fit normal
//! equations in one pass, split into fixed chunks across threads and
//! reduced in chunk order, so the result does not depend on the thread count.

use crate::kernel::{AttitudeTable, Candidate};
use crate::selection::{SelectionConfig, SoundingIndex, select_soundings};
use crate::surface::{SurfaceKind, fit_surface, solve_spd};
use glam::DVec3;
use rayon::prelude::*;
use thiserror::Error;
use wobble_beam::{ArrayPose, BeamObservation, RayModel, SoundSpeedProfile, sounding_position};
use wobble_motion::ErrorParameters;
use wobble_survey::Survey;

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
    /// A sounding could not be georeferenced even without correction.
    #[error("sounding (ping {ping}, beam {beam}) cannot be georeferenced: {message}")]
    Georeference {
        /// Ping position.
        ping: u32,
        /// Beam position.
        beam: u32,
        /// Why.
        message: String,
    },
}

const CHUNK: usize = 4096;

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

/// Owned ray model.
#[derive(Debug, Clone)]
enum Rays {
    Straight(f64),
    Profile(SoundSpeedProfile, f64),
}

/// Precomputed fitness of one survey selection.
#[derive(Debug, Clone)]
pub struct FitnessEvaluator {
    attitude: AttitudeTable,
    lever_tx: DVec3,
    lever_rx: DVec3,
    tx_axis_vessel: DVec3,
    rx_axis_vessel: DVec3,
    ref_below_waterline_m: f64,
    rays: Rays,
    // Transmit events (one per ping and sector).
    ev_time: Vec<f64>,
    ev_north: Vec<f64>,
    ev_east: Vec<f64>,
    ev_index: Vec<u32>,
    // Soundings.
    s_event: Vec<u32>,
    s_rx_time: Vec<f64>,
    s_rx_north: Vec<f64>,
    s_rx_east: Vec<f64>,
    s_rx_index: Vec<u32>,
    s_tx_steer: Vec<f64>,
    s_rx_steer: Vec<f64>,
    s_twtt: Vec<f64>,
    soundings: Vec<SoundingIndex>,
    surface: SurfaceKind,
    centre_n: f64,
    centre_e: f64,
    scale: f64,
    reference_coefficients: [f64; 6],
    latency_margin_s: f64,
}

/// Default margin of latency the evaluator supports, s.
pub const DEFAULT_LATENCY_MARGIN_S: f64 = 0.1;

impl FitnessEvaluator {
    /// Selects soundings with `selection` and prepares them, supporting
    /// candidate latencies within ±[`DEFAULT_LATENCY_MARGIN_S`].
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
        let att = survey.attitude();
        let inst = survey.installation();
        let (a0, a1) = att.span_s();
        let margin = latency_margin_s.abs();
        let nav = survey.navigation();
        let mut me = Self {
            attitude: AttitudeTable::new(att),
            lever_tx: inst.lever_arm_tx_m,
            lever_rx: inst.lever_arm_rx_m,
            tx_axis_vessel: inst.mount_tx.r_vessel_from_array().apply(DVec3::X),
            rx_axis_vessel: inst.mount_rx.r_vessel_from_array().apply(DVec3::Y),
            ref_below_waterline_m: inst.ref_below_waterline_m,
            rays: match survey.svp() {
                Some(p) => Rays::Profile(p.clone(), inst.sound_speed_ms),
                None => Rays::Straight(inst.sound_speed_ms),
            },
            ev_time: Vec::new(),
            ev_north: Vec::new(),
            ev_east: Vec::new(),
            ev_index: Vec::new(),
            s_event: Vec::new(),
            s_rx_time: Vec::new(),
            s_rx_north: Vec::new(),
            s_rx_east: Vec::new(),
            s_rx_index: Vec::new(),
            s_tx_steer: Vec::new(),
            s_rx_steer: Vec::new(),
            s_twtt: Vec::new(),
            soundings: Vec::new(),
            surface,
            centre_n: 0.0,
            centre_e: 0.0,
            scale: 1.0,
            reference_coefficients: [0.0; 6],
            latency_margin_s: margin,
        };
        let mut last_event: Option<(u32, u64)> = None; // (ping, tx time bits)
        for s in soundings {
            let Some(ping) = survey.pings().get(s.ping as usize) else {
                continue;
            };
            let Some(beam) = ping.beams.get(s.beam as usize) else {
                continue;
            };
            let (t_tx, t_rx) = (beam.tx_time_s, beam.rx_time_s());
            if t_tx - margin < a0 || t_rx + margin > a1 {
                continue;
            }
            let (Some((tn, te)), Some((rn, re))) = (nav.position_at(t_tx), nav.position_at(t_rx)) else {
                continue;
            };
            let (Some((ti, _)), Some((ri, _))) = (att.locate(t_tx), att.locate(t_rx)) else {
                continue;
            };
            let key = (s.ping, t_tx.to_bits());
            if last_event != Some(key) {
                // A new transmit event (pings are contiguous in survey order).
                me.ev_time.push(t_tx);
                me.ev_north.push(tn);
                me.ev_east.push(te);
                me.ev_index.push(ti as u32);
                last_event = Some(key);
            }
            me.s_event.push((me.ev_time.len() - 1) as u32);
            me.s_rx_time.push(t_rx);
            me.s_rx_north.push(rn);
            me.s_rx_east.push(re);
            me.s_rx_index.push(ri as u32);
            me.s_tx_steer.push(beam.tx_steer_rad);
            me.s_rx_steer.push(beam.rx_steer_rad);
            me.s_twtt.push(beam.twtt_s);
            me.soundings.push(*s);
        }
        let needed = surface.terms() + 10;
        if me.soundings.len() < needed {
            return Err(FitnessError::TooFewSoundings {
                found: me.soundings.len(),
                needed,
            });
        }
        // Conditioning: centre, scale and a reference surface from the
        // uncorrected soundings.
        let positions = me.positions(&ErrorParameters::NONE);
        let mut points = Vec::with_capacity(positions.len());
        for (i, p) in positions.iter().enumerate() {
            match p {
                Some(p) => points.push(*p),
                None => {
                    return Err(FitnessError::Georeference {
                        ping: me.soundings[i].ping,
                        beam: me.soundings[i].beam,
                        message: "no solution for the recorded geometry".into(),
                    });
                }
            }
        }
        let fit = fit_surface(&points, surface);
        me.centre_n = fit.centre_scale.0;
        me.centre_e = fit.centre_scale.1;
        me.scale = fit.centre_scale.2;
        for (i, c) in fit.coefficients.iter().enumerate() {
            me.reference_coefficients[i] = *c;
        }
        Ok(me)
    }

    /// The soundings used, in order.
    pub fn soundings(&self) -> &[SoundingIndex] {
        &self.soundings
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

    fn tx_poses(&self, params: &ErrorParameters) -> Vec<ArrayPose> {
        let candidate = Candidate::new(params);
        let lever = params.correct_lever_arm(self.lever_tx);
        (0..self.ev_time.len())
            .map(|e| {
                self.pose(
                    &candidate,
                    self.ev_time[e],
                    self.ev_index[e],
                    self.ev_north[e],
                    self.ev_east[e],
                    lever,
                    self.tx_axis_vessel,
                )
            })
            .collect()
    }

    #[inline]
    fn sounding(&self, candidate: &Candidate, tx_poses: &[ArrayPose], lever_rx: DVec3, i: usize) -> Option<DVec3> {
        let tx = &tx_poses[self.s_event[i] as usize];
        let rx = self.pose(
            candidate,
            self.s_rx_time[i],
            self.s_rx_index[i],
            self.s_rx_north[i],
            self.s_rx_east[i],
            lever_rx,
            self.rx_axis_vessel,
        );
        let obs = BeamObservation {
            tx_steer_rad: self.s_tx_steer[i],
            rx_steer_rad: self.s_rx_steer[i],
            twtt_s: self.s_twtt[i],
        };
        let rays = match &self.rays {
            Rays::Straight(c) => RayModel::Straight { sound_speed_ms: *c },
            Rays::Profile(p, c) => RayModel::Profile {
                profile: p,
                sound_speed_at_arrays_ms: *c,
            },
        };
        sounding_position(tx, &rx, &obs, &rays).ok()
    }

    /// Georeferenced positions (north, east, depth) of every sounding under
    /// `params`; `None` where the geometry has no solution.
    pub fn positions(&self, params: &ErrorParameters) -> Vec<Option<DVec3>> {
        let tx = self.tx_poses(params);
        let candidate = Candidate::new(params);
        let lever_rx = params.correct_lever_arm(self.lever_rx);
        let mut out = vec![None; self.len()];
        out.par_chunks_mut(CHUNK).enumerate().for_each(|(c, chunk)| {
            for (k, slot) in chunk.iter_mut().enumerate() {
                *slot = self.sounding(&candidate, &tx, lever_rx, c * CHUNK + k);
            }
        });
        out
    }

    #[inline]
    fn reduced(&self, p: DVec3) -> (f64, f64, f64) {
        let x = (p.x - self.centre_n) / self.scale;
        let y = (p.y - self.centre_e) / self.scale;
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
        let tx = self.tx_poses(params);
        let candidate = Candidate::new(params);
        let lever_rx = params.correct_lever_arm(self.lever_rx);
        let terms = self.surface.terms();
        let chunks = self.len().div_ceil(CHUNK);
        let partial: Vec<Accumulator> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut acc = Accumulator::new();
                let mut row = [0.0; 6];
                for i in c * CHUNK..((c + 1) * CHUNK).min(self.len()) {
                    let Some(p) = self.sounding(&candidate, &tx, lever_rx, i) else {
                        acc.failed += 1;
                        continue;
                    };
                    let (x, y, z) = self.reduced(p);
                    self.surface.design_row(x, y, &mut row);
                    for a in 0..terms {
                        for b in 0..=a {
                            acc.ata[a][b] += row[a] * row[b];
                        }
                        acc.atz[a] += row[a] * z;
                    }
                    acc.zz += z * z;
                    acc.count += 1;
                }
                acc
            })
            .collect();
        let mut total = Accumulator::new();
        for p in &partial {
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

    /// Fitness of Eq 14: `1 / RMS`.
    pub fn fitness(&self, params: &ErrorParameters) -> f64 {
        1.0 / self.rms_m(params)
    }

    /// Residuals about the least-squares surface under `params` (two
    /// passes: positions, then the fit), m, in sounding order; for
    /// least-squares refinement. `None` if any sounding has no solution.
    pub fn residuals(&self, params: &ErrorParameters) -> Option<Vec<f64>> {
        let points: Option<Vec<DVec3>> = self.positions(params).into_iter().collect();
        let points = points?;
        let reduced: Vec<DVec3> = points
            .iter()
            .map(|p| {
                let (x, y, z) = self.reduced(*p);
                DVec3::new(x, y, z)
            })
            .collect();
        Some(fit_surface(&reduced, self.surface).residuals)
    }
}
