//! What to simulate: [`SimConfig`] with its defaults, and the checks a
//! configuration passes before anything is drawn.

use crate::SimError;
use crate::seabed::Seabed;
use crate::sonar::SonarKind;
use wobble_motion::ErrorParameters;
use wobble_survey::Installation;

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

/// A bank to put on the generated seabed (see [`Bank`](crate::Bank) for the profile).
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

pub(super) fn check(config: &SimConfig) -> Result<(), SimError> {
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
