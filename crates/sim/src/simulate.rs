//! The simulator: forward geometry of interchange §4, then error injection
//! (§3).

use crate::intersect::intersect_straight;
use crate::motion::VesselMotion;
use crate::seabed::{Bank, Seabed, SeabedDepth, Undulation};
use crate::sonar::{SonarKind, SonarModel};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use thiserror::Error;
use wobble_beam::{SoundSpeedProfile, acoustic_centre_m, trace_constant_gradient};
use wobble_motion::{AttitudeSample, AttitudeSeries, ErrorParameters};
use wobble_survey::interchange::representable_radians;
use wobble_survey::{BeamRecord, Installation, Navigation, NavigationSample, Ping, Survey, TruthDocument};

/// Errors of the simulator.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A configuration value is out of range.
    #[error("invalid simulation setting: {0}")]
    Config(String),
    /// The motion or error model failed (e.g. angles out of domain).
    #[error(transparent)]
    Motion(#[from] wobble_motion::MotionError),
    /// Geometry failed for a beam.
    #[error(transparent)]
    Geometry(#[from] wobble_beam::GeometryError),
    /// The survey could not be built.
    #[error(transparent)]
    Survey(#[from] wobble_survey::SurveyError),
}

/// What to simulate. Every field has a default (see [`Default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Random seed: the same seed gives the same survey, bit for bit.
    pub seed: u64,
    /// Sonar kind.
    pub sonar: SonarKind,
    /// Number of pings.
    pub pings: usize,
    /// Beams per ping (`None`: the sonar's default).
    pub beams: Option<usize>,
    /// Nominal depth, m (`None`: 20 m for EM2040, 180 m for EM1002).
    pub depth_m: Option<f64>,
    /// Planar slope, degrees, dipping towards `slope_direction_deg`.
    pub slope_deg: f64,
    /// Direction of steepest descent of the slope, degrees from north.
    pub slope_direction_deg: f64,
    /// Random roughness amplitude, m (sum of short sinusoids).
    pub roughness_m: f64,
    /// Sand waves: (amplitude m, wavelength m), one sinusoid whose crests
    /// run along [`Self::sand_wave_crest_direction_rad`].
    pub sand_waves: Option<(f64, f64)>,
    /// Direction of the sand waves' crests, rad clockwise from north
    /// (`None`: the wave vector at heading + 0.3 rad, so crests at about
    /// 73° to the track). Absolute, not relative to the line, because the
    /// seabed belongs to the site: lines of other headings see the same
    /// crests.
    pub sand_wave_crest_direction_rad: Option<f64>,
    /// A bank whose crest passes through the middle of the line
    /// ([`Self::line_centre_m`], or the middle ping's position).
    pub bank: Option<BankConfig>,
    /// Seed of the seabed's random parts (roughness components, sand-wave
    /// phase), drawn from their own generator so that lines of different
    /// [`Self::seed`] over one `seabed_seed` share the seabed (`None`: they
    /// are drawn first from the motion and noise generator of `seed`, so
    /// every line has its own seabed).
    pub seabed_seed: Option<u64>,
    /// Replace the generated seabed with this one (the seabed options and
    /// `seabed_seed` then play no part).
    pub seabed: Option<Seabed>,
    /// The errors to inject.
    pub errors: ErrorParameters,
    /// Where the local frame's origin is on the earth (WGS 84 latitude,
    /// longitude, degrees), so that outputs can be written in geographic or
    /// projected coordinates (`None`: the survey has no geodetic anchor).
    pub origin_deg: Option<(f64, f64)>,
    /// Trace rays through a sound-speed profile (written as svp.csv).
    pub svp: bool,
    /// Depth noise, 1σ, as a fraction of depth.
    pub depth_noise_fraction: f64,
    /// Fraction of beams dropped at random.
    pub dropout_fraction: f64,
    /// Line direction, degrees from north.
    pub heading_deg: f64,
    /// Speed over ground, m/s.
    pub speed_ms: f64,
    /// Multiplies every motion amplitude (1: the paper's 3–4° roll).
    pub motion_scale: f64,
    /// Time of the first ping, s (a large epoch exercises f64 times).
    pub start_time_s: f64,
    /// The true installation, replacing the sonar's own (for example one
    /// read from a vendor file: reversed or tilted arrays, real lever arms).
    /// With `svp` its ray origin must be the interchange midpoint, which is
    /// how the simulator traces profile rays.
    pub installation: Option<Installation>,
    /// Beams whose transmit or receive steering, relative to its own array,
    /// would exceed this many degrees are not formed (a head tilted to one
    /// side covers only part of the fan); 90 forms every beam of the fan.
    pub max_steer_deg: f64,
    /// (north, east) the line passes through at its middle ping, m (`None`:
    /// the line starts at the origin). Lines of one site share the seabed
    /// and the local frame; centring them on one point makes them overlap.
    pub line_centre_m: Option<(f64, f64)>,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            sonar: SonarKind::Em2040,
            pings: 400,
            beams: None,
            depth_m: None,
            slope_deg: 0.0,
            slope_direction_deg: 45.0,
            roughness_m: 0.0,
            sand_waves: None,
            sand_wave_crest_direction_rad: None,
            bank: None,
            seabed_seed: None,
            seabed: None,
            errors: ErrorParameters::NONE,
            origin_deg: None,
            svp: false,
            depth_noise_fraction: 0.0003,
            dropout_fraction: 0.02,
            heading_deg: 30.0,
            speed_ms: 4.0,
            motion_scale: 1.0,
            start_time_s: 1_700_000_000.0,
            installation: None,
            max_steer_deg: 90.0,
            line_centre_m: None,
        }
    }
}

/// A bank to put on the generated seabed (see [`Bank`] for the profile).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BankConfig {
    /// Height of the crest above the surrounding seabed, m (negative: a
    /// trough); its magnitude must be under half the nominal depth.
    pub height_m: f64,
    /// Full width at the base, m.
    pub width_m: f64,
    /// Direction of the crest line, rad clockwise from north (`None`: that
    /// of the sand waves' default, the normal at heading + 0.3 rad, so the
    /// line crosses the bank obliquely).
    pub crest_direction_rad: Option<f64>,
}

/// A simulated line.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The survey as the sonar recorded it (errors injected).
    pub survey: Survey,
    /// The injected errors and the seabed, for `truth.json`.
    pub truth: TruthDocument,
    /// The true attitude (before injection).
    pub true_attitude: AttitudeSeries,
    /// The true installation: before the lever-arm errors and with the true
    /// sound speed at the arrays; its mounts are the ones written (the true
    /// mount of each array is the boresight rotation times it, §3b).
    pub true_installation: Installation,
    /// The true sounding positions (north, east, depth), in the order of the
    /// survey's pings and beams.
    pub true_soundings: Vec<[f64; 3]>,
    /// The seabed.
    pub seabed: Seabed,
    /// The true vessel motion.
    pub motion: VesselMotion,
}

fn check(config: &SimConfig) -> Result<(), SimError> {
    let bad = |m: &str| Err(SimError::Config(m.into()));
    if config.pings == 0 {
        return bad("pings must be at least 1");
    }
    if let Some(b) = config.beams {
        if !(2..=2000).contains(&b) {
            return bad("beams must be between 2 and 2000");
        }
    }
    if let Some(d) = config.depth_m {
        if !(d.is_finite() && d > 2.0 && d < 12_000.0) {
            return bad("depth must be between 2 and 12000 m");
        }
    }
    if !(config.slope_deg.is_finite() && config.slope_deg.abs() < 30.0) {
        return bad("slope must be within ±30°");
    }
    if !(config.heading_deg.is_finite() && config.slope_direction_deg.is_finite()) {
        return bad("the heading and the slope's direction must be finite");
    }
    if !(config.roughness_m.is_finite() && config.roughness_m >= 0.0) {
        return bad("roughness must be a non-negative number of metres");
    }
    if !(0.0..0.9).contains(&config.dropout_fraction) {
        return bad("dropout fraction must be in [0, 0.9)");
    }
    if !(config.depth_noise_fraction.is_finite() && (0.0..0.05).contains(&config.depth_noise_fraction)) {
        return bad("depth noise fraction must be in [0, 0.05)");
    }
    if !(config.speed_ms.is_finite() && config.speed_ms > 0.0 && config.speed_ms < 20.0) {
        return bad("speed must be in (0, 20) m/s");
    }
    if !(config.max_steer_deg > 0.0 && config.max_steer_deg <= 90.0) {
        return bad("the largest steering angle must be in (0, 90] degrees");
    }
    if let Some((north_m, east_m)) = config.line_centre_m {
        if !(north_m.is_finite() && east_m.is_finite() && north_m.abs() < 1e7 && east_m.abs() < 1e7) {
            return bad("the line centre must be finite and within 10 000 km of the origin");
        }
    }
    if let Some((amplitude_m, wavelength_m)) = config.sand_waves {
        if !(amplitude_m.is_finite() && amplitude_m >= 0.0) {
            return bad("the sand waves' amplitude must be a non-negative number of metres");
        }
        if !(wavelength_m.is_finite() && wavelength_m > 0.0) {
            return bad("the sand waves' wavelength must be a positive number of metres");
        }
    }
    if let Some(direction) = config.sand_wave_crest_direction_rad {
        if !direction.is_finite() {
            return bad("the sand waves' crest direction must be finite");
        }
    }
    if let Some(bank) = &config.bank {
        let finite = bank.height_m.is_finite()
            && bank.width_m.is_finite()
            && bank.crest_direction_rad.is_none_or(|d| d.is_finite());
        if !finite {
            return bad("the bank's height, width and crest direction must be finite");
        }
        if !(bank.width_m > 0.0) {
            return bad("the bank's width must be a positive number of metres");
        }
    }
    if let Some(seabed) = &config.seabed {
        seabed.validate()?;
    }
    if let Some(installation) = &config.installation {
        installation
            .validate()
            .map_err(|e| SimError::Config(format!("installation: {e}")))?;
        if config.svp && installation.ray_origin != wobble_survey::RayOrigin::Midpoint {
            return bad(
                "with a sound-speed profile the installation's ray origin must be the midpoint (the simulator traces from it)",
            );
        }
    }
    let e = &config.errors;
    if !(e.latency_s.abs() < 1.0 && (0.5..1.5).contains(&e.roll_scale) && e.yaw_misalignment_rad.abs() < 0.5) {
        return bad("errors out of range (|latency| < 1 s, roll scale 0.5–1.5, |yaw| < 28°)");
    }
    if !(e.lever_arm_error_x_m.abs() < 50.0 && e.lever_arm_error_y_m.abs() < 50.0) {
        return bad("lever-arm errors must be within ±50 m");
    }
    if let Some((lat, lon)) = config.origin_deg {
        if !(lat.is_finite() && lat.abs() < 90.0 && lon.is_finite() && lon.abs() <= 360.0) {
            return bad("the origin must be a finite latitude within ±90° and a finite longitude");
        }
    }
    let limit = 0.5;
    if !(e.boresight_roll_rad.abs() < limit
        && e.boresight_pitch_rad.abs() < limit
        && e.boresight_heading_rad.abs() < limit
        && e.surface_sound_speed_error_m_per_s.abs() < 100.0)
    {
        return bad("site errors out of range (|boresight angles| < 28°, |surface sound speed error| < 100 m/s)");
    }
    Ok(())
}

/// A shallow-water summer profile with a thermocline, scaled to `depth_m`.
fn default_profile(depth_m: f64) -> Result<SoundSpeedProfile, SimError> {
    let scale = (depth_m / 20.0).max(1.0);
    let depths = [0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 14.0, 20.0, 30.0, 60.0];
    let speeds = [
        1512.0, 1511.5, 1510.0, 1505.0, 1499.0, 1495.0, 1492.5, 1491.5, 1491.0, 1490.5,
    ];
    Ok(SoundSpeedProfile::new(
        depths.iter().map(|d| d * scale).collect(),
        speeds.to_vec(),
    )?)
}

/// The wave vector's direction when no crest direction is given: 0.3 rad
/// off the heading, which every simulation made without one depends on.
fn default_wave_direction_rad(config: &SimConfig) -> f64 {
    config.heading_deg.to_radians() + 0.3
}

/// The seabed of `config`, its random parts drawn from `rng`, and the bank
/// (if any) through `middle_m`. The draws (12 roughness components, then
/// the sand-wave phase) keep their order so that seeds keep their seabeds.
fn build_seabed(config: &SimConfig, depth_m: f64, middle_m: (f64, f64), rng: &mut ChaCha8Rng) -> Seabed {
    if let Some(s) = &config.seabed {
        return s.clone();
    }
    let dir = config.slope_direction_deg.to_radians();
    let slope = config.slope_deg.to_radians().tan();
    let (slope_north, slope_east) = (slope * dir.cos(), slope * dir.sin());
    let mut components = Vec::new();
    if config.roughness_m > 0.0 {
        for _ in 0..12 {
            components.push(Undulation {
                amplitude_m: config.roughness_m * rng.random_range(0.3..1.0) / 12f64.sqrt(),
                wavelength_m: rng.random_range(4.0..40.0),
                direction_rad: rng.random_range(0.0..std::f64::consts::TAU),
                phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
            });
        }
    }
    if let Some((amplitude_m, wavelength_m)) = config.sand_waves {
        let direction_rad = match config.sand_wave_crest_direction_rad {
            // The wave vector is normal to the crests, on the side that
            // gives the default's wave vector back for the default's crests.
            Some(crests) => crests - std::f64::consts::FRAC_PI_2,
            None => default_wave_direction_rad(config),
        };
        components.push(Undulation {
            amplitude_m,
            wavelength_m,
            direction_rad,
            phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
        });
    }
    if let Some(bank) = &config.bank {
        let crest_direction_rad = bank
            .crest_direction_rad
            .unwrap_or_else(|| default_wave_direction_rad(config) + std::f64::consts::FRAC_PI_2);
        return Seabed::Relief {
            depth_m,
            slope_north,
            slope_east,
            components,
            banks: vec![Bank {
                height_m: bank.height_m,
                width_m: bank.width_m,
                crest_direction_rad,
                crest_north_m: middle_m.0,
                crest_east_m: middle_m.1,
            }],
        };
    }
    if components.is_empty() {
        Seabed::Plane {
            depth_m,
            slope_north,
            slope_east,
        }
    } else {
        Seabed::Undulating {
            depth_m,
            slope_north,
            slope_east,
            components,
        }
    }
}

/// What `simulate` derives from a checked configuration before drawing
/// the motion: the sonar, the nominal depth, the line's duration and
/// middle, the seabed, and the generator the motion and noise come from.
struct Setup {
    sonar: SonarModel,
    depth_m: f64,
    duration_s: f64,
    middle_m: (f64, f64),
    seabed: Seabed,
    rng: ChaCha8Rng,
}

fn setup(config: &SimConfig) -> Result<Setup, SimError> {
    check(config)?;
    let sonar = SonarModel::new(config.sonar, config.beams);
    let depth_m = config.depth_m.unwrap_or_else(|| sonar.nominal_depth_m());
    if let Some(bank) = &config.bank {
        if !(bank.height_m.abs() < 0.5 * depth_m) {
            return Err(SimError::Config(format!(
                "the bank's height ({} m) must be under half the depth ({depth_m} m)",
                bank.height_m
            )));
        }
    }
    let heading = config.heading_deg.to_radians();
    let duration_s = (config.pings as f64 - 1.0) * sonar.ping_interval_s;
    let middle_m = config.line_centre_m.unwrap_or_else(|| {
        let half_m = 0.5 * duration_s * config.speed_ms;
        (half_m * heading.cos(), half_m * heading.sin())
    });
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let seabed = match config.seabed_seed {
        None => build_seabed(config, depth_m, middle_m, &mut rng),
        Some(seabed_seed) => build_seabed(config, depth_m, middle_m, &mut ChaCha8Rng::seed_from_u64(seabed_seed)),
    };
    Ok(Setup {
        sonar,
        depth_m,
        duration_s,
        middle_m,
        seabed,
        rng,
    })
}

/// Seconds of attitude and navigation recorded before the first ping and
/// after the last: 2 s plus the longest two-way travel time.
fn record_margin_s(sonar: &SonarModel, depth_m: f64) -> f64 {
    let max_twtt = 2.0 * 1.5 * depth_m / sonar.half_swath_rad.cos() / 1400.0;
    2.0 + max_twtt
}

impl SimConfig {
    /// The seabed [`simulate`] would make of this configuration, without
    /// simulating the line.
    pub fn seabed(&self) -> Result<Seabed, SimError> {
        Ok(setup(self)?.seabed)
    }
    /// Seconds of attitude and navigation [`simulate`] records before the
    /// first ping and after the last.
    pub(crate) fn record_margin_s(&self) -> Result<f64, SimError> {
        check(self)?;
        let sonar = SonarModel::new(self.sonar, self.beams);
        Ok(record_margin_s(
            &sonar,
            self.depth_m.unwrap_or_else(|| sonar.nominal_depth_m()),
        ))
    }
}

/// One array as the poses need it: its lever arm, and its steering axis and
/// face normal in the vessel frame. They are fixed for the line, so they are
/// worked out once instead of rotating through the mount in every pose
/// (the same vectors, so every pose keeps its bits). The array's true mount
/// is the boresight rotation times the written one (interchange §3b).
#[derive(Debug, Clone, Copy)]
struct ArrayFrame {
    lever_arm_m: DVec3,
    axis_vessel: DVec3,
    normal_vessel: DVec3,
}

impl ArrayFrame {
    fn new(installation: &Installation, tx: bool, boresight: glam::DMat3) -> Self {
        let (lever_arm_m, mount, axis) = if tx {
            (installation.lever_arm_tx_m, installation.mount_tx, DVec3::X)
        } else {
            (installation.lever_arm_rx_m, installation.mount_rx, DVec3::Y)
        };
        let r_mount = mount.r_vessel_from_array();
        Self {
            lever_arm_m,
            axis_vessel: boresight * r_mount.apply(axis),
            normal_vessel: boresight * r_mount.apply(DVec3::Z),
        }
    }
}

/// The pose of one array at a time: its acoustic centre and axis.
#[derive(Debug, Clone, Copy)]
struct Pose {
    centre: DVec3,
    axis: DVec3,
    /// The array face's outward normal (the array frame's z, down for a
    /// flat array): beams are formed only in front of it.
    normal: DVec3,
}

/// What a beam's solution records: the true sounding, the two-way travel
/// time and the sines of the transmit and receive steering.
type Solved = (DVec3, f64, f64, f64);

/// Pings per block: the noise and dropouts of a block are drawn serially
/// (the generator's order is the fixtures'), then its pings' geometry runs
/// in parallel. A block bounds the memory the draws take; 64 pings are
/// tens of milliseconds of geometry against well under one of drawing.
const PINGS_PER_BLOCK: usize = 64;

/// What the forward geometry of every beam of a line reads: fixed for the
/// line and shared by the threads that work on its pings. A ping's result
/// depends only on this, its index and its draws, so the survey does not
/// depend on how many threads there are.
struct LineGeometry<'a> {
    attitude: &'a AttitudeSeries,
    navigation: &'a Navigation,
    ref_below_waterline_m: f64,
    /// The transmit array as each sector leaves it (its own phase centre).
    tx_arrays: Vec<ArrayFrame>,
    rx_array: ArrayFrame,
    seabed: SeabedDepth<'a>,
    profile: Option<&'a SoundSpeedProfile>,
    sonar: &'a SonarModel,
    /// Each beam's direction in the frame turned by the heading: roll- and
    /// pitch-stabilised, across track, with its sector's along-track tilt.
    /// It depends only on the beam's number.
    beam_local: Vec<DVec3>,
    depth_m: f64,
    /// The true sound speed at the arrays, m/s.
    c: f64,
    /// The recorded steering sine over the true one, `c_rec / c`: the sonar
    /// steered with the recorded speed `c_rec = c + Δc` (§3b).
    recorded_sine_scale: f64,
    max_sin_steer: f64,
    t0: f64,
}

impl LineGeometry<'_> {
    /// The pose of `array` at `t`, and the vessel's heading then.
    fn pose_at(&self, t: f64, array: &ArrayFrame) -> Result<(Pose, f64), SimError> {
        let s = self.attitude.sample_at(t)?;
        let (north, east) = self
            .navigation
            .position_at(t)
            .ok_or_else(|| SimError::Config(format!("time {t} outside the navigation")))?;
        let r = s.attitude().r_level_from_vessel();
        let centre = acoustic_centre_m(
            north,
            east,
            self.ref_below_waterline_m,
            s.heave_m,
            &r,
            array.lever_arm_m,
        );
        let normal = r.apply(array.normal_vessel);
        let axis = r.apply(array.axis_vessel);
        Ok((Pose { centre, axis, normal }, s.heading_rad))
    }

    /// Ping `ping_index` and its true soundings; `draws` holds each beam's
    /// depth noise, `None` for a dropped beam.
    fn ping(&self, ping_index: usize, draws: &[Option<f64>]) -> Result<(Ping, Vec<[f64; 3]>), SimError> {
        let sonar = self.sonar;
        let ping_time = self.t0 + ping_index as f64 * sonar.ping_interval_s;
        let mut beams = Vec::with_capacity(draws.len());
        let mut soundings = Vec::with_capacity(draws.len());
        // Every beam of a sector has the sector's transmit time, so one pose
        // and one heading serve them all. Each is worked out at its sector's
        // first beam that is not dropped, as it always was: a sector whose
        // beams all drop never asks for it (nor fails on it).
        let mut tx_poses: Vec<Option<(Pose, f64, f64)>> = vec![None; sonar.sectors.max(1)];
        for (beam_index, draw) in draws.iter().enumerate() {
            let Some(epsilon) = *draw else {
                continue;
            };
            let sector = sonar.sector_of(beam_index);
            let tx_time_s = ping_time + sector as f64 * sonar.sector_delay_s;
            let (tx, sh, ch) = match tx_poses.get(sector).copied().flatten() {
                Some(cached) => cached,
                None => {
                    let array = &self.tx_arrays[sector.min(self.tx_arrays.len() - 1)];
                    let (tx, heading_tx) = self.pose_at(tx_time_s, array)?;
                    let (sh, ch) = heading_tx.sin_cos();
                    if let Some(slot) = tx_poses.get_mut(sector) {
                        *slot = Some((tx, sh, ch));
                    }
                    (tx, sh, ch)
                }
            };
            let local = self.beam_local[beam_index];
            let dir = DVec3::new(ch * local.x - sh * local.y, sh * local.x + ch * local.y, local.z);
            let solved = match self.profile {
                None => self.solve_straight(epsilon, &tx, tx_time_s, dir)?,
                Some(prof) => self.solve_profile(epsilon, &tx, tx_time_s, dir, prof)?,
            };
            let Some((point, twtt_s, sin_tx, sin_rx)) = solved else {
                continue;
            };
            let (sin_tx, sin_rx) = (sin_tx * self.recorded_sine_scale, sin_rx * self.recorded_sine_scale);
            if sin_tx.abs() > self.max_sin_steer || sin_rx.abs() > self.max_sin_steer {
                // Beyond what the arrays steer: not formed.
                continue;
            }
            beams.push(BeamRecord {
                beam: beam_index as u32,
                tx_time_s,
                twtt_s,
                // Snapped to values that survive the degree files bit for bit.
                tx_steer_rad: representable_radians(sin_tx.clamp(-1.0, 1.0).asin()),
                rx_steer_rad: representable_radians(sin_rx.clamp(-1.0, 1.0).asin()),
                sector: sector as u16,
            });
            soundings.push(point.to_array());
        }
        Ok((Ping::from_records(ping_index as u64, beams)?, soundings))
    }

    /// A straight-ray beam: the seabed hit, then the receive time iterated
    /// (six times at most) with the receive array's pose at it.
    ///
    /// The iteration reads the two-way time only through the receive time
    /// `tx_time_s + twtt`, an f64 whose step at an epoch of 1.7e9 s is
    /// 2.4e-7 s. Once a new receive time has the bits of the one before, the
    /// pose, and so the next two-way time, repeats itself: the remaining
    /// iterations could change nothing, and stopping there gives the bits
    /// the six iterations give, with fewer poses.
    fn solve_straight(&self, epsilon: f64, tx: &Pose, tx_time_s: f64, dir: DVec3) -> Result<Option<Solved>, SimError> {
        let c = self.c;
        let Some(point) = intersect_straight(&self.seabed, epsilon, tx.centre, dir) else {
            return Ok(None);
        };
        let mut twtt = 2.0 * (point - tx.centre).length() / c;
        let mut rx_time_s = tx_time_s + twtt;
        let mut rx = self.pose_at(rx_time_s, &self.rx_array)?.0;
        for _ in 0..6 {
            twtt = ((point - tx.centre).length() + (point - rx.centre).length()) / c;
            let t = tx_time_s + twtt;
            if t.to_bits() == rx_time_s.to_bits() {
                break;
            }
            rx_time_s = t;
            rx = self.pose_at(t, &self.rx_array)?.0;
        }
        let dt = point - tx.centre;
        let dr = point - rx.centre;
        if dt.dot(tx.normal) <= 0.0 || dr.dot(rx.normal) <= 0.0 {
            // Behind an array's face: no beam is formed there.
            return Ok(None);
        }
        let sin_tx = dt.dot(tx.axis) / dt.length();
        let sin_rx = dr.dot(rx.axis) / dr.length();
        Ok(Some((point, twtt, sin_tx, sin_rx)))
    }

    /// A beam traced through the profile from the arrays' midpoint: the
    /// receive time iterated (five times at most), then once more to check
    /// that it has converged.
    ///
    /// Each step, `hit`, reads the two-way time only through the receive
    /// time `tx_time_s + twtt`, so, as in [`Self::solve_straight`], a
    /// receive time with the bits of the one before is a fixed point: the
    /// iteration stops there and the check reuses that step's result, the
    /// bits the full iteration gives. A step that misses the seabed leaves
    /// the two-way time as it was, so the check would miss it too: the beam
    /// is not formed.
    fn solve_profile(
        &self,
        epsilon: f64,
        tx: &Pose,
        tx_time_s: f64,
        dir: DVec3,
        profile: &SoundSpeedProfile,
    ) -> Result<Option<Solved>, SimError> {
        let c = self.c;
        let hit = |rx_time_s: f64| -> Result<Option<(f64, DVec3, Pose)>, SimError> {
            let rx = self.pose_at(rx_time_s, &self.rx_array)?.0;
            let mid = 0.5 * (tx.centre + rx.centre);
            Ok(intersect_profile(&self.seabed, epsilon, mid, dir, profile, c)?.map(|(tau, point)| (tau, point, rx)))
        };
        let mut twtt = 2.0 * self.depth_m / c;
        let mut last: Option<(u64, (f64, DVec3, Pose))> = None;
        for _ in 0..5 {
            let rx_time_s = tx_time_s + twtt;
            if last.as_ref().is_some_and(|(bits, _)| *bits == rx_time_s.to_bits()) {
                break;
            }
            let Some(step) = hit(rx_time_s)? else {
                return Ok(None);
            };
            twtt = 2.0 * step.0;
            last = Some((rx_time_s.to_bits(), step));
        }
        // Converge the receive time once more for this launch.
        let rx_time_s = tx_time_s + twtt;
        let (tau, point, rx) = match last {
            Some((bits, step)) if bits == rx_time_s.to_bits() => step,
            _ => match hit(rx_time_s)? {
                Some(step) => step,
                None => return Ok(None),
            },
        };
        let twtt_final = 2.0 * tau;
        if (twtt_final - twtt).abs() > 1e-9 {
            // Not converged: skip the beam rather than record an inconsistent one.
            return Ok(None);
        }
        if dir.dot(tx.normal) <= 0.0 || dir.dot(rx.normal) <= 0.0 {
            // Behind an array's face: no beam is formed there.
            return Ok(None);
        }
        Ok(Some((point, twtt_final, dir.dot(tx.axis), dir.dot(rx.axis))))
    }
}

/// Finds the one-way time at which the ray from `start` along `dir` meets the seabed.
fn intersect_profile(
    seabed: &SeabedDepth<'_>,
    offset_m: f64,
    start: DVec3,
    dir: DVec3,
    profile: &SoundSpeedProfile,
    c_arrays: f64,
) -> Result<Option<(f64, DVec3)>, SimError> {
    let horizontal = DVec3::new(dir.x, dir.y, 0.0);
    let sin_v = horizontal.length();
    let hdir = if sin_v > 0.0 { horizontal / sin_v } else { DVec3::ZERO };
    let p = sin_v / c_arrays;
    let point = |tau: f64| -> Result<DVec3, SimError> {
        let end = trace_constant_gradient(profile, start.z, p, tau)?;
        Ok(DVec3::new(
            start.x + end.horizontal_m * hdir.x,
            start.y + end.horizontal_m * hdir.y,
            end.depth_m,
        ))
    };
    let f = |tau: f64| -> Result<f64, SimError> {
        let q = point(tau)?;
        Ok(q.z - seabed.depth_at(q.x, q.y) - offset_m)
    };
    let (mut lo, mut hi) = (0.0, 0.01);
    if f(lo)? >= 0.0 {
        return Ok(None);
    }
    while f(hi)? < 0.0 {
        hi *= 2.0;
        if hi > 100.0 {
            return Ok(None);
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-14 * hi {
            break;
        }
    }
    let tau = 0.5 * (lo + hi);
    Ok(Some((tau, point(tau)?)))
}

/// A line up to its pings: everything [`simulate`] makes before the forward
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
    /// reported only after the pings, as it always was (an error of a ping
    /// comes first).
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
            // Every random number for every beam, in the order they have
            // always been drawn (noise, then dropout, beam after beam, ping
            // after ping), so that dropouts do not shift the noise of the
            // others and a seed keeps its survey.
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

/// Simulates one line. The pings' geometry runs in parallel (rayon); the
/// survey is the same, bit for bit, whatever the number of threads.
pub fn simulate(config: &SimConfig) -> Result<Simulation, SimError> {
    prepare(config)?.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_survey() {
        let c = SimConfig {
            pings: 10,
            beams: Some(40),
            ..SimConfig::default()
        };
        let a = simulate(&c).expect("sim");
        let b = simulate(&c).expect("sim");
        assert_eq!(a.survey, b.survey);
        let d = simulate(&SimConfig { seed: 2, ..c }).expect("sim");
        assert_ne!(a.survey, d.survey);
    }

    #[test]
    fn soundings_lie_on_the_seabed_with_noise() {
        let c = SimConfig {
            pings: 20,
            beams: Some(64),
            depth_noise_fraction: 0.0,
            dropout_fraction: 0.0,
            ..SimConfig::default()
        };
        let s = simulate(&c).expect("sim");
        assert_eq!(s.true_soundings.len(), 20 * 64);
        for p in &s.true_soundings {
            assert!((p[2] - s.seabed.depth_at(p[0], p[1])).abs() < 1e-6);
        }
    }

    #[test]
    fn svp_line_simulates() {
        let c = SimConfig {
            pings: 4,
            beams: Some(32),
            svp: true,
            ..SimConfig::default()
        };
        let s = simulate(&c).expect("sim");
        assert!(s.survey.svp().is_some());
        assert!(s.survey.beam_count() > 100);
    }

    fn sand_waves(config: &SimConfig) -> Undulation {
        match config.seabed().expect("seabed") {
            Seabed::Undulating { components, .. } => *components.last().expect("a component"),
            other => panic!("not undulating: {other:?}"),
        }
    }

    #[test]
    fn sand_wave_crests_are_absolute_and_default_to_today() {
        let base = SimConfig {
            sand_waves: Some((0.3, 25.0)),
            heading_deg: 40.0,
            ..SimConfig::default()
        };
        let default = sand_waves(&base);
        assert_eq!(default.direction_rad, 40f64.to_radians() + 0.3);
        // The default's crests given explicitly: the same waves.
        let explicit = sand_waves(&SimConfig {
            sand_wave_crest_direction_rad: Some(40f64.to_radians() + 0.3 + std::f64::consts::FRAC_PI_2),
            ..base.clone()
        });
        assert!((explicit.direction_rad - default.direction_rad).abs() < 1e-12);
        assert_eq!(explicit.phase_rad, default.phase_rad);
        // Given crests do not turn with the line.
        let crests = Some(100f64.to_radians());
        let a = sand_waves(&SimConfig {
            sand_wave_crest_direction_rad: crests,
            ..base.clone()
        });
        let b = sand_waves(&SimConfig {
            sand_wave_crest_direction_rad: crests,
            heading_deg: 220.0,
            ..base
        });
        assert_eq!(a.direction_rad, b.direction_rad);
        assert!((a.direction_rad - 10f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn a_seabed_seed_gives_lines_of_other_seeds_one_seabed() {
        let base = SimConfig {
            pings: 10,
            beams: Some(32),
            roughness_m: 0.1,
            sand_waves: Some((0.3, 25.0)),
            sand_wave_crest_direction_rad: Some(1.0),
            line_centre_m: Some((50.0, 50.0)),
            ..SimConfig::default()
        };
        // Without a seabed seed every seed has its own seabed, as always.
        let a = simulate(&base).expect("sim");
        let b = simulate(&SimConfig {
            seed: 2,
            ..base.clone()
        })
        .expect("sim");
        assert_ne!(a.seabed, b.seabed);
        let shared = SimConfig {
            seabed_seed: Some(9),
            ..base
        };
        let c = simulate(&shared).expect("sim");
        let d = simulate(&SimConfig {
            seed: 2,
            heading_deg: 210.0,
            ..shared.clone()
        })
        .expect("sim");
        assert_eq!(c.seabed, d.seabed);
        assert_ne!(c.survey, d.survey);
        assert_eq!(c.truth.extra["seabed_seed"], 9);
        assert!(!a.truth.extra.contains_key("seabed_seed"));
        assert_eq!(shared.seabed().expect("seabed"), c.seabed);
    }

    #[test]
    fn a_bank_under_the_middle_of_the_line_makes_it_shallower() {
        let config = SimConfig {
            pings: 200,
            beams: Some(64),
            depth_noise_fraction: 0.0,
            bank: Some(BankConfig {
                height_m: 1.0,
                width_m: 60.0,
                crest_direction_rad: None,
            }),
            ..SimConfig::default()
        };
        let sim = simulate(&config).expect("sim");
        let Seabed::Relief { banks, .. } = &sim.seabed else {
            panic!("a bank makes a relief seabed: {:?}", sim.seabed);
        };
        // Through the middle ping's position, the crest oblique to the line.
        let half_m = 0.5 * 199.0 * 0.125 * 4.0;
        let heading = 30f64.to_radians();
        assert!((banks[0].crest_north_m - half_m * heading.cos()).abs() < 1e-9);
        assert!((banks[0].crest_east_m - half_m * heading.sin()).abs() < 1e-9);
        assert!((banks[0].crest_direction_rad - (heading + 0.3 + std::f64::consts::FRAC_PI_2)).abs() < 1e-12);
        let shallowest = sim.true_soundings.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let deepest = sim
            .true_soundings
            .iter()
            .map(|p| p[2])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((shallowest - 19.0).abs() < 0.02, "{shallowest}");
        assert!((deepest - 20.0).abs() < 1e-9, "{deepest}");
        assert_eq!(sim.truth.seabed["kind"], "relief");
    }

    #[test]
    fn bad_seabed_options_are_typed_errors() {
        let bad = |c: SimConfig| matches!(simulate(&c), Err(SimError::Config(_)));
        let base = SimConfig {
            pings: 4,
            beams: Some(16),
            ..SimConfig::default()
        };
        let bank = BankConfig {
            height_m: 1.0,
            width_m: 60.0,
            crest_direction_rad: None,
        };
        for config in [
            SimConfig {
                sand_waves: Some((0.3, -25.0)),
                ..base.clone()
            },
            SimConfig {
                sand_waves: Some((f64::NAN, 25.0)),
                ..base.clone()
            },
            SimConfig {
                sand_waves: Some((0.3, 25.0)),
                sand_wave_crest_direction_rad: Some(f64::INFINITY),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig {
                    height_m: f64::NAN,
                    ..bank
                }),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig { width_m: 0.0, ..bank }),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig {
                    crest_direction_rad: Some(f64::NEG_INFINITY),
                    ..bank
                }),
                ..base.clone()
            },
            SimConfig {
                bank: Some(BankConfig { height_m: 15.0, ..bank }),
                ..base.clone()
            },
            SimConfig {
                line_centre_m: Some((f64::NAN, 0.0)),
                ..base.clone()
            },
            SimConfig {
                seabed: Some(Seabed::flat(f64::INFINITY)),
                ..base.clone()
            },
            SimConfig {
                heading_deg: f64::NAN,
                ..base.clone()
            },
        ] {
            assert!(bad(config.clone()), "{config:?}");
            assert!(config.seabed().is_err());
        }
    }

    #[test]
    fn bad_config_is_refused() {
        assert!(
            simulate(&SimConfig {
                pings: 0,
                ..SimConfig::default()
            })
            .is_err()
        );
        assert!(
            simulate(&SimConfig {
                depth_m: Some(-3.0),
                ..SimConfig::default()
            })
            .is_err()
        );
    }
}
