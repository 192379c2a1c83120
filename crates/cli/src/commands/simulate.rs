//! `wobble simulate`: a line with known errors into an interchange directory.
//! Its line options ([`LineArgs`]) are `wobble simulate-site`'s too.

use crate::input::read_survey_head;
use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use wobble_motion::ErrorParameters;
use wobble_sim::{BankConfig, SimConfig, SonarKind, simulate as run_simulation};
use wobble_survey::interchange;

/// Sonar kinds on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SonarArg {
    /// EM2040-like: 256 beams over ±65°, 3 sectors, 8 Hz, ~20 m.
    Em2040,
    /// EM1002-like: 111 beams, 1 Hz, ~180 m.
    Em1002,
}

/// `--sand-waves AMP_M,WAVELENGTH_M[,CRESTS_DEG]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SandWavesArg {
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Wavelength, m.
    pub wavelength_m: f64,
    /// Crest direction, degrees clockwise from north.
    pub crests_deg: Option<f64>,
}

/// `--bank HEIGHT_M,WIDTH_M[,CREST_DIRECTION_DEG]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BankArg {
    /// Height of the crest above the surrounding seabed, m.
    pub height_m: f64,
    /// Full width at the base, m.
    pub width_m: f64,
    /// Crest direction, degrees clockwise from north.
    pub crest_direction_deg: Option<f64>,
}

/// `count` to `count + optional` comma-separated finite numbers.
fn numbers(text: &str, count: usize, optional: usize, usage: &str) -> Result<Vec<f64>, String> {
    let values = text
        .split(',')
        .map(|part| match part.trim().parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("`{part}` is not a finite number (expected {usage})")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    if !(count..=count + optional).contains(&values.len()) {
        return Err(format!("expected {usage}, got {} numbers", values.len()));
    }
    Ok(values)
}

fn parse_sand_waves(text: &str) -> Result<SandWavesArg, String> {
    let v = numbers(text, 2, 1, "AMP_M,WAVELENGTH_M[,CRESTS_DEG]")?;
    Ok(SandWavesArg {
        amplitude_m: v[0],
        wavelength_m: v[1],
        crests_deg: v.get(2).copied(),
    })
}

fn parse_bank(text: &str) -> Result<BankArg, String> {
    let v = numbers(text, 2, 1, "HEIGHT_M,WIDTH_M[,CREST_DIRECTION_DEG]")?;
    Ok(BankArg {
        height_m: v[0],
        width_m: v[1],
        crest_direction_deg: v.get(2).copied(),
    })
}

fn parse_origin(text: &str) -> Result<(f64, f64), String> {
    let v = numbers(text, 2, 0, "LAT,LON")?;
    if !(v[0].abs() < 90.0) {
        return Err(format!("latitude {} is not within ±90°", v[0]));
    }
    Ok((v[0], v[1]))
}

fn parse_point(text: &str) -> Result<(f64, f64), String> {
    let v = numbers(text, 2, 0, "NORTH_M,EAST_M")?;
    Ok((v[0], v[1]))
}

/// Arguments of `wobble simulate`.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SimulateArgs {
    /// Output interchange directory (created; existing survey files are replaced).
    pub outdir: PathBuf,
    /// What to simulate.
    #[command(flatten)]
    pub line: LineArgs,
}

/// What to simulate on a line: errors, sonar, seabed, motion, seeds.
#[derive(Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct LineArgs {
    /// Random seed (same seed, same survey).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Injected latency, milliseconds (attitude late by this much).
    #[arg(long, default_value_t = 10.0)]
    pub latency_ms: f64,
    /// Injected roll scale (recorded roll = scale × true roll).
    #[arg(long, default_value_t = 1.02)]
    pub roll_scale: f64,
    /// Injected yaw misalignment of the motion sensor, degrees.
    #[arg(long, default_value_t = 2.0)]
    pub yaw_deg: f64,
    /// Injected lever-arm error along x (forward), metres.
    #[arg(long, default_value_t = 0.5)]
    pub lever_dx: f64,
    /// Injected lever-arm error along y (starboard), metres.
    #[arg(long, default_value_t = 0.5)]
    pub lever_dy: f64,
    /// Where the local frame's origin is on the earth: LAT,LON (WGS 84, degrees), written to
    /// origin.json so that outputs can be in geographic or UTM coordinates.
    #[arg(long, value_parser = parse_origin)]
    pub origin: Option<(f64, f64)>,
    /// Injected boresight roll of the sonar head against the motion sensor, degrees
    /// (interchange §3b).
    #[arg(long, default_value_t = 0.0)]
    pub boresight_roll_deg: f64,
    /// Injected boresight pitch, degrees (§3b).
    #[arg(long, default_value_t = 0.0)]
    pub boresight_pitch_deg: f64,
    /// Injected boresight heading, degrees (§3b).
    #[arg(long, default_value_t = 0.0)]
    pub boresight_heading_deg: f64,
    /// Injected surface sound speed error, m/s: the sonar's speed at its arrays is the true
    /// one plus this (§3b).
    #[arg(long, default_value_t = 0.0)]
    pub sss_error_m_per_s: f64,
    /// Number of pings.
    #[arg(long, default_value_t = 400)]
    pub pings: usize,
    /// Beams per ping (default: 256 for em2040, 111 for em1002).
    #[arg(long)]
    pub beams: Option<usize>,
    /// Nominal depth, metres (default: 20 for em2040, 180 for em1002).
    #[arg(long)]
    pub depth_m: Option<f64>,
    /// Seabed slope, degrees.
    #[arg(long, default_value_t = 0.0)]
    pub slope_deg: f64,
    /// Random seabed roughness amplitude, metres (12 sinusoids of 4–40 m wavelength).
    #[arg(long, default_value_t = 0.0)]
    pub roughness_m: f64,
    /// Sand waves: amplitude and wavelength, metres, and the crests' direction, degrees clockwise
    /// from north (default: at about 73° to the first line's track).
    #[arg(long, value_name = "AMP_M,WAVELENGTH_M[,CRESTS_DEG]", value_parser = parse_sand_waves, allow_hyphen_values = true)]
    pub sand_waves: Option<SandWavesArg>,
    /// A bank (negative height: a trough) of cos² cross-section whose crest passes through the
    /// line's middle (--line-centre): height and full width at the base, metres, and the crest's
    /// direction, degrees clockwise from north (default: that of the sand waves' default crests).
    #[arg(long, value_name = "HEIGHT_M,WIDTH_M[,CREST_DIRECTION_DEG]", value_parser = parse_bank, allow_hyphen_values = true)]
    pub bank: Option<BankArg>,
    /// Seed of the seabed's random parts (roughness, sand-wave phase), apart from --seed: lines
    /// of other seeds over one seabed seed see one seabed (default: drawn from --seed).
    #[arg(long)]
    pub seabed_seed: Option<u64>,
    /// The point the line passes through at its middle ping, metres north and east of the local
    /// origin (default: the line starts at the origin).
    #[arg(long, value_name = "NORTH_M,EAST_M", value_parser = parse_point, allow_hyphen_values = true)]
    pub line_centre: Option<(f64, f64)>,
    /// Sonar to imitate.
    #[arg(long, value_enum, default_value_t = SonarArg::Em2040)]
    pub sonar: SonarArg,
    /// Trace rays through a sound-speed profile (writes svp.csv).
    #[arg(long)]
    pub svp: bool,
    /// Depth noise, 1σ, as a fraction of depth.
    #[arg(long, default_value_t = 0.0003)]
    pub noise_fraction: f64,
    /// Line direction, degrees clockwise from north.
    #[arg(long, default_value_t = 30.0)]
    pub heading_deg: f64,
    /// Speed over ground, metres per second.
    #[arg(long, default_value_t = 4.0)]
    pub speed_ms: f64,
    /// Multiplies every motion amplitude (1: roll 3–4°, pitch 1–2°, heave 0.2–0.4 m).
    #[arg(long, default_value_t = 1.0)]
    pub motion_scale: f64,
    /// Take the true installation (lever arms, mount angles, water line, sound speed) from this
    /// input instead of the sonar's: an interchange directory, a .wbs survey, or a Kongsberg
    /// .all/.kmall or GSF file (RX head --head). The simulated rays start at the interchange midpoint.
    #[arg(long)]
    pub installation_from: Option<PathBuf>,
    /// With --installation-from: the receive head whose installation is taken (1, 2, …).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..), requires = "installation_from")]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
    /// Beams steered more than this many degrees from their array's broadside are not formed
    /// (about 75 for a receive head tilted to one side; 90 forms the whole fan).
    #[arg(long, default_value_t = 90.0)]
    pub max_steer_deg: f64,
}

impl LineArgs {
    /// The configuration of the line (the installation read from
    /// `--installation-from`, if given).
    pub fn config(&self) -> Result<SimConfig> {
        let mut config = self.config_without_installation();
        if let Some(path) = &self.installation_from {
            let survey = read_survey_head(path, self.head, &self.installation.patch()?)
                .with_context(|| format!("taking the installation from {}", path.display()))?;
            config.installation = Some(wobble_survey::Installation {
                ray_origin: wobble_survey::RayOrigin::Midpoint,
                ..survey.installation().clone()
            });
        }
        Ok(config)
    }

    fn config_without_installation(&self) -> SimConfig {
        SimConfig {
            seed: self.seed,
            sonar: match self.sonar {
                SonarArg::Em2040 => SonarKind::Em2040,
                SonarArg::Em1002 => SonarKind::Em1002,
            },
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
            errors: ErrorParameters {
                latency_s: self.latency_ms * 1e-3,
                roll_scale: self.roll_scale,
                yaw_misalignment_rad: self.yaw_deg.to_radians(),
                lever_arm_error_x_m: self.lever_dx,
                lever_arm_error_y_m: self.lever_dy,
                boresight_roll_rad: self.boresight_roll_deg.to_radians(),
                boresight_pitch_rad: self.boresight_pitch_deg.to_radians(),
                boresight_heading_rad: self.boresight_heading_deg.to_radians(),
                surface_sound_speed_error_m_per_s: self.sss_error_m_per_s,
            },
            ..SimConfig::default()
        }
    }
}

/// `wobble simulate`.
pub fn simulate(args: SimulateArgs) -> Result<()> {
    let config = args.line.config()?;
    let sim = run_simulation(&config).context("simulating")?;
    interchange::write_survey_dir(&args.outdir, &sim.survey, Some(&sim.truth))
        .with_context(|| format!("writing {}", args.outdir.display()))?;
    println!(
        "wrote {} ({} pings, {} soundings, truth.json with the injected errors)",
        args.outdir.display(),
        sim.survey.pings().len(),
        sim.survey.beam_count()
    );
    Ok(())
}
