//! `wobble simulate`'s options: a line with known errors, in the units the
//! user gives them (milliseconds, degrees), and the line simulated into an
//! interchange directory.

use crate::{AppError, read_line};
use std::path::{Path, PathBuf};
use wobble_motion::ErrorParameters;
use wobble_sim::{BankConfig, SimConfig, SonarKind};
use wobble_survey::{InstallationPatch, interchange};

/// Sand waves on the simulated seabed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SandWaves {
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Wavelength, m.
    pub wavelength_m: f64,
    /// Crest direction, degrees clockwise from north (`None`: the
    /// simulator's, about 73° to the first line's track).
    pub crests_deg: Option<f64>,
}

/// A bank (negative height: a trough) of cos² cross-section whose crest
/// passes through the line's middle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bank {
    /// Height of the crest above the surrounding seabed, m.
    pub height_m: f64,
    /// Full width at the base, m.
    pub width_m: f64,
    /// Crest direction, degrees clockwise from north (`None`: that of the
    /// sand waves' default crests).
    pub crest_direction_deg: Option<f64>,
}

/// What to simulate on a line: errors, sonar, seabed, motion, seeds.
/// `Default` is `wobble simulate`'s defaults: the paper's combined errors
/// ([`ErrorParameters::PAPER_COMBINED`]) on an EM2040-like line of 400 pings.
#[derive(Debug, Clone, PartialEq)]
pub struct LineOptions {
    /// Random seed (same seed, same survey).
    pub seed: u64,
    /// Injected latency, ms (attitude late by this much).
    pub latency_ms: f64,
    /// Injected roll scale (recorded roll = scale × true roll).
    pub roll_scale: f64,
    /// Injected yaw misalignment of the motion sensor, degrees.
    pub yaw_deg: f64,
    /// Injected lever-arm error along x (forward), m.
    pub lever_dx: f64,
    /// Injected lever-arm error along y (starboard), m.
    pub lever_dy: f64,
    /// The local frame's origin on the earth (latitude, longitude, degrees
    /// WGS 84), written to origin.json.
    pub origin: Option<(f64, f64)>,
    /// Injected boresight roll of the sonar head against the motion
    /// sensor, degrees (interchange §3b).
    pub boresight_roll_deg: f64,
    /// Injected boresight pitch, degrees.
    pub boresight_pitch_deg: f64,
    /// Injected boresight heading, degrees.
    pub boresight_heading_deg: f64,
    /// Injected surface sound speed error, m/s.
    pub sss_error_m_per_s: f64,
    /// Number of pings.
    pub pings: usize,
    /// Beams per ping (`None`: the sonar's).
    pub beams: Option<usize>,
    /// Nominal depth, m (`None`: the sonar's).
    pub depth_m: Option<f64>,
    /// Seabed slope, degrees.
    pub slope_deg: f64,
    /// Random seabed roughness amplitude, m.
    pub roughness_m: f64,
    /// Sand waves.
    pub sand_waves: Option<SandWaves>,
    /// A bank or trough.
    pub bank: Option<Bank>,
    /// Seed of the seabed's random parts (`None`: drawn from `seed`).
    pub seabed_seed: Option<u64>,
    /// The point the line passes at its middle ping, m north and east of
    /// the local origin (`None`: the line starts at the origin).
    pub line_centre: Option<(f64, f64)>,
    /// Sonar to imitate.
    pub sonar: SonarKind,
    /// Trace rays through a sound-speed profile.
    pub svp: bool,
    /// Depth noise, 1σ, as a fraction of depth.
    pub noise_fraction: f64,
    /// Line direction, degrees clockwise from north.
    pub heading_deg: f64,
    /// Speed over ground, m/s.
    pub speed_ms: f64,
    /// Multiplies every motion amplitude.
    pub motion_scale: f64,
    /// Take the true installation from this input instead of the sonar's.
    pub installation_from: Option<PathBuf>,
    /// The receive head of `installation_from` whose installation is taken.
    pub head: u8,
    /// The user's installation over that of `installation_from`.
    pub installation: InstallationPatch,
    /// Beams steered further than this from their array's broadside are
    /// not formed, degrees.
    pub max_steer_deg: f64,
}

impl Default for LineOptions {
    fn default() -> Self {
        let errors = ErrorParameters::PAPER_COMBINED;
        let sim = SimConfig::default();
        Self {
            seed: sim.seed,
            latency_ms: errors.latency_s * 1e3,
            roll_scale: errors.roll_scale,
            yaw_deg: errors.yaw_misalignment_rad.to_degrees(),
            lever_dx: errors.lever_arm_error_x_m,
            lever_dy: errors.lever_arm_error_y_m,
            origin: None,
            boresight_roll_deg: 0.0,
            boresight_pitch_deg: 0.0,
            boresight_heading_deg: 0.0,
            sss_error_m_per_s: 0.0,
            pings: sim.pings,
            beams: None,
            depth_m: None,
            slope_deg: 0.0,
            roughness_m: 0.0,
            sand_waves: None,
            bank: None,
            seabed_seed: None,
            line_centre: None,
            sonar: sim.sonar,
            svp: false,
            noise_fraction: sim.depth_noise_fraction,
            heading_deg: sim.heading_deg,
            speed_ms: sim.speed_ms,
            motion_scale: sim.motion_scale,
            installation_from: None,
            head: 1,
            installation: InstallationPatch::default(),
            max_steer_deg: sim.max_steer_deg,
        }
    }
}

/// A line's simulator configuration and the warnings of reading the input
/// its installation was taken from.
#[derive(Debug, Clone)]
pub struct LineConfig {
    /// The configuration.
    pub config: SimConfig,
    /// Warnings of reading `installation_from` (none without it).
    pub warnings: Vec<String>,
}

impl LineOptions {
    /// The injected errors, in SI units.
    pub fn errors(&self) -> ErrorParameters {
        ErrorParameters {
            latency_s: self.latency_ms * 1e-3,
            roll_scale: self.roll_scale,
            yaw_misalignment_rad: self.yaw_deg.to_radians(),
            lever_arm_error_x_m: self.lever_dx,
            lever_arm_error_y_m: self.lever_dy,
            boresight_roll_rad: self.boresight_roll_deg.to_radians(),
            boresight_pitch_rad: self.boresight_pitch_deg.to_radians(),
            boresight_heading_rad: self.boresight_heading_deg.to_radians(),
            surface_sound_speed_error_m_per_s: self.sss_error_m_per_s,
        }
    }

    /// The simulator's configuration, without reading `installation_from`.
    pub fn config_without_installation(&self) -> SimConfig {
        SimConfig {
            seed: self.seed,
            sonar: self.sonar,
            pings: self.pings,
            beams: self.beams,
            depth_m: self.depth_m,
            slope_deg: self.slope_deg,
            roughness_m: self.roughness_m,
            sand_waves: self.sand_waves.map(|w| (w.amplitude_m, w.wavelength_m)),
            sand_wave_crest_direction_rad: self.sand_waves.and_then(|w| w.crests_deg).map(f64::to_radians),
            bank: self.bank.map(|b| BankConfig {
                height_m: b.height_m,
                width_m: b.width_m,
                crest_direction_rad: b.crest_direction_deg.map(f64::to_radians),
            }),
            seabed_seed: self.seabed_seed,
            line_centre_m: self.line_centre,
            svp: self.svp,
            depth_noise_fraction: self.noise_fraction,
            heading_deg: self.heading_deg,
            speed_ms: self.speed_ms,
            motion_scale: self.motion_scale,
            max_steer_deg: self.max_steer_deg,
            origin_deg: self.origin,
            errors: self.errors(),
            ..SimConfig::default()
        }
    }

    /// The simulator's configuration, the installation read from
    /// `installation_from` when given (its rays start at the interchange
    /// midpoint, as every simulated survey's do).
    pub fn config(&self) -> Result<LineConfig, AppError> {
        let mut config = self.config_without_installation();
        let mut warnings = Vec::new();
        if let Some(path) = &self.installation_from {
            let (survey, read_warnings) =
                read_line(path, self.head, &self.installation).map_err(|e| AppError::InstallationFrom {
                    path: path.clone(),
                    source: Box::new(e),
                })?;
            config.installation = Some(wobble_survey::Installation {
                ray_origin: wobble_survey::RayOrigin::Midpoint,
                ..survey.installation().clone()
            });
            warnings = read_warnings;
        }
        Ok(LineConfig { config, warnings })
    }
}

/// What [`LineConfig::simulate`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimulatedLine {
    /// Pings written.
    pub pings: usize,
    /// Soundings written.
    pub soundings: usize,
}

impl LineConfig {
    /// `wobble simulate`: the line simulated and written, with
    /// `truth.json`, as an interchange directory.
    pub fn simulate(&self, outdir: &Path) -> Result<SimulatedLine, AppError> {
        let sim = wobble_sim::simulate(&self.config).map_err(AppError::Simulate)?;
        interchange::write_survey_dir(outdir, &sim.survey, Some(&sim.truth)).map_err(|source| AppError::Write {
            path: outdir.into(),
            source,
        })?;
        Ok(SimulatedLine {
            pings: sim.survey.pings().len(),
            soundings: sim.survey.beam_count(),
        })
    }
}
