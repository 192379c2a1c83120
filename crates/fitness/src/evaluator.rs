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
    Profile(SoundSpeedProfile, f64, wobble_beam::RayOrigin),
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
    ev_nav_index: Vec<u32>,
    // Navigation (the receive positions are interpolated per evaluation,
    // exactly as `Navigation::position_at` does, instead of stored).
    nav_time: Vec<f64>,
    nav_north: Vec<f64>,
    nav_east: Vec<f64>,
    ev_index: Vec<u32>,
    // Soundings.
    s_event: Vec<u32>,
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

/// Most parameters [`FitnessEvaluator::linearize`] handles at once.
pub const MAX_LINEARIZED: usize = 8;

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
                Some(p) => Rays::Profile(p.clone(), inst.sound_speed_ms, inst.ray_origin),
                None => Rays::Straight(inst.sound_speed_ms),
            },
            ev_time: Vec::new(),
            ev_north: Vec::new(),
            ev_east: Vec::new(),
            ev_nav_index: Vec::new(),
            nav_time: nav.samples().iter().map(|s| s.time_s).collect(),
            nav_north: nav.samples().iter().map(|s| s.north_m).collect(),
            nav_east: nav.samples().iter().map(|s| s.east_m).collect(),
            ev_index: Vec::new(),
            s_event: Vec::new(),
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
        let n = soundings.len();
        for v in [&mut me.s_tx_steer, &mut me.s_rx_steer, &mut me.s_twtt] {
            v.reserve_exact(n);
        }
        me.s_event.reserve_exact(n);
        me.s_rx_index.reserve_exact(n);
        me.soundings.reserve_exact(n);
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
            let (Some((tn, te)), Some(_)) = (nav.position_at(t_tx), nav.position_at(t_rx)) else {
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
                let upper = me.nav_time.partition_point(|&t| t <= t_tx);
                me.ev_nav_index
                    .push(upper.saturating_sub(1).min(me.nav_time.len() - 2) as u32);
                me.ev_index.push(ti as u32);
                last_event = Some(key);
            }
            me.s_event.push((me.ev_time.len() - 1) as u32);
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
        me.shrink_to_fit();
        // Conditioning: centre, scale and a reference surface from the
        // uncorrected soundings.
        // Two streaming passes (no position is stored): centre and extent,
        // then the normal equations of the reference surface.
        let none = ErrorParameters::NONE;
        let tx = me.tx_poses(&none);
        let candidate = Candidate::new(&none);
        let lever_rx = none.correct_lever_arm(me.lever_rx);
        let chunks = me.len().div_ceil(CHUNK);
        let first: Vec<Result<(DVec3, DVec3, DVec3), usize>> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let (mut sum, mut lo, mut hi) = (
                    DVec3::ZERO,
                    DVec3::splat(f64::INFINITY),
                    DVec3::splat(f64::NEG_INFINITY),
                );
                for i in c * CHUNK..((c + 1) * CHUNK).min(me.len()) {
                    let p = me.sounding(&candidate, &tx, lever_rx, i).ok_or(i)?;
                    sum += p;
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                Ok((sum, lo, hi))
            })
            .collect();
        let (mut sum, mut lo, mut hi) = (
            DVec3::ZERO,
            DVec3::splat(f64::INFINITY),
            DVec3::splat(f64::NEG_INFINITY),
        );
        for r in first {
            let (s, l, h) = r.map_err(|i| FitnessError::Georeference {
                ping: me.soundings[i].ping,
                beam: me.soundings[i].beam,
                message: "no solution for the recorded geometry".into(),
            })?;
            sum += s;
            lo = lo.min(l);
            hi = hi.max(h);
        }
        let centre = sum / me.len() as f64;
        me.centre_n = centre.x;
        me.centre_e = centre.y;
        me.scale = (centre.x - lo.x)
            .max(hi.x - centre.x)
            .max(centre.y - lo.y)
            .max(hi.y - centre.y)
            .max(1.0);
        // Reference coefficients start at zero; reduced() then gives z − 0.
        let terms = surface.terms();
        let partial: Vec<Accumulator> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut acc = Accumulator::new();
                let mut row = [0.0; 6];
                for i in c * CHUNK..((c + 1) * CHUNK).min(me.len()) {
                    let Some(p) = me.sounding(&candidate, &tx, lever_rx, i) else {
                        continue;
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
                }
                acc
            })
            .collect();
        let mut total = Accumulator::new();
        for p in &partial {
            total.add(p, terms);
        }
        for a in 0..terms {
            for b in a + 1..terms {
                total.ata[a][b] = total.ata[b][a];
            }
        }
        let mut coefficients = solve_spd(&total.ata, &total.atz, terms).unwrap_or([0.0; 6]);
        coefficients[0] += centre.z;
        me.reference_coefficients = coefficients;
        Ok(me)
    }

    fn shrink_to_fit(&mut self) {
        self.ev_time.shrink_to_fit();
        self.ev_north.shrink_to_fit();
        self.ev_east.shrink_to_fit();
        self.ev_nav_index.shrink_to_fit();
        self.ev_index.shrink_to_fit();
        self.s_event.shrink_to_fit();
        self.s_rx_index.shrink_to_fit();
        self.s_tx_steer.shrink_to_fit();
        self.s_rx_steer.shrink_to_fit();
        self.s_twtt.shrink_to_fit();
        self.soundings.shrink_to_fit();
    }

    /// Positions of every sounding under `params`, or `None` if any has no
    /// solution (24 bytes per sounding, no option tags).
    pub fn positions_all(&self, params: &ErrorParameters) -> Option<Vec<DVec3>> {
        let tx = self.tx_poses(params);
        let candidate = Candidate::new(params);
        let lever_rx = params.correct_lever_arm(self.lever_rx);
        let mut out = vec![DVec3::ZERO; self.len()];
        let ok = out
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                for (k, slot) in chunk.iter_mut().enumerate() {
                    match self.sounding(&candidate, &tx, lever_rx, c * CHUNK + k) {
                        Some(p) => *slot = p,
                        None => return false,
                    }
                }
                true
            })
            .reduce(|| true, |a, b| a && b);
        ok.then_some(out)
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

    /// Navigation at `time_s` (≥ the time of sample `hint`), the same
    /// interval and arithmetic as `Navigation::position_at`.
    #[inline]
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
    fn sounding(&self, candidate: &Candidate, tx_poses: &[ArrayPose], lever_rx: DVec3, i: usize) -> Option<DVec3> {
        let event = self.s_event[i] as usize;
        let tx = &tx_poses[event];
        let rx_time = self.ev_time[event] + self.s_twtt[i];
        let (rx_north, rx_east) = self.navigation_at(rx_time, self.ev_nav_index[event]);
        let rx = self.pose(
            candidate,
            rx_time,
            self.s_rx_index[i],
            rx_north,
            rx_east,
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
            Rays::Profile(p, c, origin) => RayModel::Profile {
                profile: p,
                sound_speed_at_arrays_ms: *c,
                origin: *origin,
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
        let sets: Vec<(Vec<ArrayPose>, Candidate, DVec3)> = std::iter::once(base)
            .chain(perturbed.iter().take(k))
            .map(|p| (self.tx_poses(p), Candidate::new(p), p.correct_lever_arm(self.lever_rx)))
            .collect();
        let chunks = self.len().div_ceil(CHUNK);
        let partial: Vec<Option<LinearSums>> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let mut acc = LinearSums::default();
                let mut row = [0.0; 6];
                let mut d = [0.0; MAX_LINEARIZED];
                for i in c * CHUNK..((c + 1) * CHUNK).min(self.len()) {
                    let (tx, cand, lever) = &sets[0];
                    let p0 = self.sounding(cand, tx, *lever, i)?;
                    let (x, y, z) = self.reduced(p0);
                    for j in 0..k {
                        let (tx, cand, lever) = &sets[j + 1];
                        let pj = self.sounding(cand, tx, *lever, i)?;
                        d[j] = (self.reduced(pj).2 - z) / steps[j];
                    }
                    self.surface.design_row(x, y, &mut row);
                    for a in 0..terms {
                        for b in 0..=a {
                            acc.ata[a][b] += row[a] * row[b];
                        }
                        acc.atz[a] += row[a] * z;
                    }
                    for j in 0..k {
                        for l in 0..=j {
                            acc.dtd[j][l] += d[j] * d[l];
                        }
                        for a in 0..terms {
                            acc.dta[j][a] += d[j] * row[a];
                        }
                        acc.dtz[j] += d[j] * z;
                    }
                    acc.zz += z * z;
                    acc.count += 1;
                }
                Some(acc)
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
