//! One line: its true attitude and navigation, its pings block by block
//! (random numbers drawn serially, geometry in parallel), then the injected
//! errors, the survey and its truth.

use super::Simulation;
use super::config::SimConfig;
use super::geometry::{ArrayFrame, LineGeometry};
use super::setup::{Setup, default_profile, record_margin_s, setup};
use crate::SimError;
use crate::motion::VesselMotion;
use crate::seabed::{Seabed, SeabedDepth};
use crate::sonar::SonarModel;
use glam::DVec3;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use wobble_beam::SoundSpeedProfile;
use wobble_motion::{AttitudeSample, AttitudeSeries};
use wobble_survey::{Installation, Navigation, NavigationSample, Survey, TruthDocument};

/// Pings per block: the noise and dropouts of a block are drawn serially
/// (the generator's order is the fixtures'), then its pings' geometry runs
/// in parallel. A block bounds the memory the draws take; 64 pings are
/// tens of milliseconds of geometry against well under one of drawing.
const PINGS_PER_BLOCK: usize = 64;

/// A line up to its pings: everything [`simulate`](super::simulate) makes before the forward
/// geometry. That is all a site needs of a line to place the next one in
/// time, so a site prepares its lines one after another and then finishes
/// them side by side.
pub(crate) struct PreparedLine {
    config: SimConfig,
    sonar: SonarModel,
    depth_m: f64,
    seabed: Seabed,
    rng: ChaCha8Rng,
    motion: VesselMotion,
    profile: Option<SoundSpeedProfile>,
    installation: Installation,
    true_attitude: AttitudeSeries,
    navigation: Navigation,
    noise: Normal<f64>,
    /// The recorded attitude, or why the errors could not be injected:
    /// reported only after the pings, so that an error of a ping is the
    /// one reported.
    recorded_attitude: Result<AttitudeSeries, wobble_motion::MotionError>,
}

/// Prepares one line (see [`PreparedLine`]).
pub(crate) fn prepare(config: &SimConfig) -> Result<PreparedLine, SimError> {
    let Setup {
        sonar,
        depth_m,
        duration_s: duration,
        middle_m,
        seabed,
        mut rng,
    } = setup(config)?;
    let heading = config.heading_deg.to_radians();
    let mut motion = VesselMotion::random(&mut rng, heading, config.speed_ms, config.motion_scale);
    let profile = if config.svp {
        Some(default_profile(depth_m)?)
    } else {
        None
    };
    let mut installation = config
        .installation
        .clone()
        .unwrap_or_else(|| sonar.installation.clone());
    if let Some(p) = &profile {
        installation.sound_speed_ms = p.speed_at(installation.ref_below_waterline_m + installation.lever_arm_tx_m.z);
    }

    // True attitude and navigation, with a margin of 2 s plus the longest
    // travel time around the pings.
    let t0 = config.start_time_s;
    if config.line_centre_m.is_some() {
        let half_m = 0.5 * duration * config.speed_ms;
        motion.start_m = (middle_m.0 - half_m * heading.cos(), middle_m.1 - half_m * heading.sin());
    }
    let margin = record_margin_s(&sonar, depth_m);
    let attitude_step = 1.0 / sonar.attitude_rate_hz;
    let n_att = ((duration + 2.0 * margin) / attitude_step).ceil() as usize + 1;
    let true_attitude = AttitudeSeries::new(
        (0..n_att)
            .map(|i| {
                let tau = -margin + i as f64 * attitude_step;
                AttitudeSample::new(
                    t0 + tau,
                    motion.roll_at(tau),
                    motion.pitch_at(tau),
                    motion.heading_at(tau),
                    motion.heave_at(tau),
                )
            })
            .collect(),
    )?;
    let nav_step = 1.0 / sonar.navigation_rate_hz;
    let n_nav = ((duration + 2.0 * margin) / nav_step).ceil() as usize + 1;
    let navigation = Navigation::new(
        (0..n_nav)
            .map(|i| {
                let tau = -margin + i as f64 * nav_step;
                let (north_m, east_m) = motion.position_at(tau);
                NavigationSample {
                    time_s: t0 + tau,
                    north_m,
                    east_m,
                }
            })
            .collect(),
    )?;

    let noise = Normal::new(0.0, (config.depth_noise_fraction * depth_m).max(0.0))
        .map_err(|e| SimError::Config(e.to_string()))?;
    // The errors (§3) are injected into the attitude here, where a site can
    // see when the recorded attitude ends; the lever arms follow in
    // `finish`.
    let recorded_attitude = config.errors.inject_series(&true_attitude);
    Ok(PreparedLine {
        config: config.clone(),
        sonar,
        depth_m,
        seabed,
        rng,
        motion,
        profile,
        installation,
        true_attitude,
        navigation,
        noise,
        recorded_attitude,
    })
}

impl PreparedLine {
    /// The end of the line's last record, s: the latest of its true and
    /// recorded attitude and its navigation. When the errors could not be
    /// injected the line fails in [`Self::finish`], and this is the end of
    /// the others.
    pub(crate) fn records_end_s(&self) -> f64 {
        [
            Some(self.true_attitude.span_s().1),
            self.recorded_attitude.as_ref().ok().map(|a| a.span_s().1),
            Some(self.navigation.span_s().1),
        ]
        .into_iter()
        .flatten()
        .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The pings (forward geometry of §4), then the lever-arm errors, the
    /// survey and its truth.
    pub(crate) fn finish(self) -> Result<Simulation, SimError> {
        let PreparedLine {
            config,
            sonar,
            depth_m,
            seabed,
            mut rng,
            motion,
            profile,
            installation,
            true_attitude,
            navigation,
            noise,
            recorded_attitude,
        } = self;
        let sector_tilts_rad: Vec<f64> = (0..sonar.sectors)
            .map(|s| {
                if sonar.sectors == 1 {
                    0.0
                } else {
                    (-0.5 + s as f64 / (sonar.sectors - 1) as f64) * 1f64.to_radians()
                }
            })
            .collect();
        let beam_local = (0..sonar.beams)
            .map(|beam_index| {
                let across = sonar.beam_angle_rad(beam_index);
                let tilt = sector_tilts_rad
                    .get(sonar.sector_of(beam_index))
                    .copied()
                    .unwrap_or(0.0);
                DVec3::new(tilt.sin(), tilt.cos() * across.sin(), tilt.cos() * across.cos())
            })
            .collect();
        // The sonar's own idea of the sound speed at its arrays (§3b).
        let recorded_sound_speed_ms = installation.sound_speed_ms + config.errors.surface_sound_speed_error_m_per_s;
        let geometry = LineGeometry {
            attitude: &true_attitude,
            navigation: &navigation,
            ref_below_waterline_m: installation.ref_below_waterline_m,
            tx_arrays: (0..sonar.sectors.max(1))
                .map(|sector| {
                    let mut array = ArrayFrame::new(&installation, true, config.errors.boresight_matrix());
                    let sectors = u16::try_from(sonar.sectors).unwrap_or(u16::MAX);
                    array.lever_arm_m = installation.tx_sector_lever_arm_m(sectors, sector as u16);
                    array
                })
                .collect(),
            rx_array: ArrayFrame::new(&installation, false, config.errors.boresight_matrix()),
            seabed: SeabedDepth::new(&seabed),
            profile: profile.as_ref(),
            sonar: &sonar,
            beam_local,
            depth_m,
            c: installation.sound_speed_ms,
            recorded_sine_scale: recorded_sound_speed_ms / installation.sound_speed_ms,
            max_sin_steer: config.max_steer_deg.to_radians().sin(),
            t0: config.start_time_s,
        };

        // `check` makes every sonar form at least two beams.
        let beams_per_ping = sonar.beams.max(1);
        let mut pings = Vec::with_capacity(config.pings);
        let mut true_soundings = Vec::new();
        let mut draws = Vec::with_capacity(PINGS_PER_BLOCK.min(config.pings) * beams_per_ping);
        for first in (0..config.pings).step_by(PINGS_PER_BLOCK) {
            let block = first..(first + PINGS_PER_BLOCK).min(config.pings);
            // Every random number for every beam, in one fixed order (noise,
            // then dropout, beam after beam, ping after ping), so that
            // dropouts do not shift the noise of the others and a seed
            // keeps its survey.
            draws.clear();
            for _ in 0..block.len() * beams_per_ping {
                let epsilon = noise.sample(&mut rng);
                let dropped = rng.random_range(0.0..1.0) < config.dropout_fraction;
                draws.push((!dropped).then_some(epsilon));
            }
            let block_pings: Vec<_> = block
                .into_par_iter()
                .zip(draws.par_chunks(beams_per_ping))
                .map(|(ping_index, ping_draws)| geometry.ping(ping_index, ping_draws))
                .collect();
            // In ping order, so the first error is the one a serial loop
            // would have stopped at.
            for ping in block_pings {
                let (ping, soundings) = ping?;
                pings.push(ping);
                true_soundings.extend(soundings);
            }
        }
        drop(geometry);

        // The errors (§3): attitude (injected in `prepare`), then lever arms;
        // the §3b boresight and sound speed went into the geometry above.
        let recorded_attitude = recorded_attitude?;
        let mut recorded_installation = installation.clone();
        recorded_installation.lever_arm_tx_m = config.errors.record_lever_arm(installation.lever_arm_tx_m);
        recorded_installation.lever_arm_rx_m = config.errors.record_lever_arm(installation.lever_arm_rx_m);
        recorded_installation.sound_speed_ms = recorded_sound_speed_ms;
        let survey = Survey::new(recorded_installation, recorded_attitude, navigation, pings, profile)?;
        let survey = match config.origin_deg {
            Some((lat, lon)) => survey.with_origin(wobble_survey::LocalFrame::new(lat, lon)),
            None => survey,
        };

        let seabed_json = serde_json::to_value(&seabed).map_err(|e| SimError::Config(e.to_string()))?;
        let mut truth = TruthDocument::new(config.errors, seabed_json);
        truth.extra.insert("seed".into(), config.seed.into());
        if let Some(seabed_seed) = config.seabed_seed {
            truth.extra.insert("seabed_seed".into(), seabed_seed.into());
        }
        truth.extra.insert(
            "sonar".into(),
            serde_json::to_value(config.sonar).map_err(|e| SimError::Config(e.to_string()))?,
        );
        truth
            .extra
            .insert("depth_noise_fraction".into(), config.depth_noise_fraction.into());
        truth.extra.insert(
            "motion".into(),
            serde_json::to_value(&motion).map_err(|e| SimError::Config(e.to_string()))?,
        );
        Ok(Simulation {
            survey,
            truth,
            true_attitude,
            true_installation: installation,
            true_soundings,
            seabed,
            motion,
        })
    }
}
