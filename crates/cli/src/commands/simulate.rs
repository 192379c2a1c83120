//! `wobble simulate`: a line with known errors into an interchange directory.
//! Its line options ([`LineArgs`]) are `wobble simulate-site`'s too; they
//! map onto [`wobble_app::LineOptions`], whose defaults they show.

use crate::input::print_warnings;
use anyhow::Result;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use wobble_app::{Bank, LineOptions, SandWaves};
use wobble_sim::SonarKind;

/// Sonar kinds on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum SonarArg {
    /// EM2040-like: 256 beams over ±65°, 3 sectors, 8 Hz, ~20 m.
    Em2040,
    /// EM1002-like: 111 beams, 1 Hz, ~180 m.
    Em1002,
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

fn parse_sand_waves(text: &str) -> Result<SandWaves, String> {
    let v = numbers(text, 2, 1, "AMP_M,WAVELENGTH_M[,CRESTS_DEG]")?;
    Ok(SandWaves {
        amplitude_m: v[0],
        wavelength_m: v[1],
        crests_deg: v.get(2).copied(),
    })
}

fn parse_bank(text: &str) -> Result<Bank, String> {
    let v = numbers(text, 2, 1, "HEIGHT_M,WIDTH_M[,CREST_DIRECTION_DEG]")?;
    Ok(Bank {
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
    #[arg(long, default_value_t = LineOptions::default().seed)]
    pub seed: u64,
    /// Injected latency, milliseconds (attitude late by this much).
    #[arg(long, default_value_t = LineOptions::default().latency_ms)]
    pub latency_ms: f64,
    /// Injected roll scale (recorded roll = scale × true roll).
    #[arg(long, default_value_t = LineOptions::default().roll_scale)]
    pub roll_scale: f64,
    /// Injected yaw misalignment of the motion sensor, degrees.
    #[arg(long, default_value_t = LineOptions::default().yaw_deg)]
    pub yaw_deg: f64,
    /// Injected lever-arm error along x (forward), metres.
    #[arg(long, default_value_t = LineOptions::default().lever_dx)]
    pub lever_dx: f64,
    /// Injected lever-arm error along y (starboard), metres.
    #[arg(long, default_value_t = LineOptions::default().lever_dy)]
    pub lever_dy: f64,
    /// Where the local frame's origin is on the earth: LAT,LON (WGS 84, degrees), written to
    /// origin.json so that outputs can be in geographic or UTM coordinates.
    #[arg(long, value_parser = parse_origin)]
    pub origin: Option<(f64, f64)>,
    /// Injected boresight roll of the sonar head against the motion sensor, degrees
    /// (interchange §3b).
    #[arg(long, default_value_t = LineOptions::default().boresight_roll_deg)]
    pub boresight_roll_deg: f64,
    /// Injected boresight pitch, degrees (§3b).
    #[arg(long, default_value_t = LineOptions::default().boresight_pitch_deg)]
    pub boresight_pitch_deg: f64,
    /// Injected boresight heading, degrees (§3b).
    #[arg(long, default_value_t = LineOptions::default().boresight_heading_deg)]
    pub boresight_heading_deg: f64,
    /// Injected surface sound speed error, m/s: the sonar's speed at its arrays is the true
    /// one plus this (§3b).
    #[arg(long, default_value_t = LineOptions::default().sss_error_m_per_s)]
    pub sss_error_m_per_s: f64,
    /// Number of pings.
    #[arg(long, default_value_t = LineOptions::default().pings)]
    pub pings: usize,
    /// Beams per ping (default: 256 for em2040, 111 for em1002).
    #[arg(long)]
    pub beams: Option<usize>,
    /// Nominal depth, metres (default: 20 for em2040, 180 for em1002).
    #[arg(long)]
    pub depth_m: Option<f64>,
    /// Seabed slope, degrees.
    #[arg(long, default_value_t = LineOptions::default().slope_deg)]
    pub slope_deg: f64,
    /// Random seabed roughness amplitude, metres (12 sinusoids of 4–40 m wavelength).
    #[arg(long, default_value_t = LineOptions::default().roughness_m)]
    pub roughness_m: f64,
    /// Sand waves: amplitude and wavelength, metres, and the crests' direction, degrees clockwise
    /// from north (default: at about 73° to the first line's track).
    #[arg(long, value_name = "AMP_M,WAVELENGTH_M[,CRESTS_DEG]", value_parser = parse_sand_waves, allow_hyphen_values = true)]
    pub sand_waves: Option<SandWaves>,
    /// A bank (negative height: a trough) of cos² cross-section whose crest passes through the
    /// line's middle (--line-centre): height and full width at the base, metres, and the crest's
    /// direction, degrees clockwise from north (default: that of the sand waves' default crests).
    #[arg(long, value_name = "HEIGHT_M,WIDTH_M[,CREST_DIRECTION_DEG]", value_parser = parse_bank, allow_hyphen_values = true)]
    pub bank: Option<Bank>,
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
    #[arg(long, default_value_t = LineOptions::default().noise_fraction)]
    pub noise_fraction: f64,
    /// Line direction, degrees clockwise from north.
    #[arg(long, default_value_t = LineOptions::default().heading_deg)]
    pub heading_deg: f64,
    /// Speed over ground, metres per second.
    #[arg(long, default_value_t = LineOptions::default().speed_ms)]
    pub speed_ms: f64,
    /// Multiplies every motion amplitude (1: roll 3–4°, pitch 1–2°, heave 0.2–0.4 m).
    #[arg(long, default_value_t = LineOptions::default().motion_scale)]
    pub motion_scale: f64,
    /// Take the true installation (lever arms, mount angles, water line, sound speed) from this
    /// input instead of the sonar's: an interchange directory, a .wbs survey, or a Kongsberg
    /// .all/.kmall or GSF file (RX head --head). The simulated rays start at the interchange midpoint.
    #[arg(long)]
    pub installation_from: Option<PathBuf>,
    /// With --installation-from: the receive head whose installation is taken (1, 2, …).
    #[arg(long, default_value_t = LineOptions::default().head, value_parser = clap::value_parser!(u8).range(1..), requires = "installation_from")]
    pub head: u8,
    #[command(flatten)]
    pub installation: crate::input::InstallationArg,
    /// Beams steered more than this many degrees from their array's broadside are not formed
    /// (about 75 for a receive head tilted to one side; 90 forms the whole fan).
    #[arg(long, default_value_t = LineOptions::default().max_steer_deg)]
    pub max_steer_deg: f64,
}

impl From<SonarArg> for SonarKind {
    fn from(sonar: SonarArg) -> Self {
        match sonar {
            SonarArg::Em2040 => SonarKind::Em2040,
            SonarArg::Em1002 => SonarKind::Em1002,
        }
    }
}

impl LineArgs {
    /// The line's options (`--installation` read only with
    /// `--installation-from`, the one input it applies to here).
    pub fn options(&self) -> Result<LineOptions> {
        let installation = match &self.installation_from {
            Some(_) => self.installation.patch()?,
            None => Default::default(),
        };
        Ok(LineOptions {
            seed: self.seed,
            latency_ms: self.latency_ms,
            roll_scale: self.roll_scale,
            yaw_deg: self.yaw_deg,
            lever_dx: self.lever_dx,
            lever_dy: self.lever_dy,
            origin: self.origin,
            boresight_roll_deg: self.boresight_roll_deg,
            boresight_pitch_deg: self.boresight_pitch_deg,
            boresight_heading_deg: self.boresight_heading_deg,
            sss_error_m_per_s: self.sss_error_m_per_s,
            pings: self.pings,
            beams: self.beams,
            depth_m: self.depth_m,
            slope_deg: self.slope_deg,
            roughness_m: self.roughness_m,
            sand_waves: self.sand_waves,
            bank: self.bank,
            seabed_seed: self.seabed_seed,
            line_centre: self.line_centre,
            sonar: self.sonar.into(),
            svp: self.svp,
            noise_fraction: self.noise_fraction,
            heading_deg: self.heading_deg,
            speed_ms: self.speed_ms,
            motion_scale: self.motion_scale,
            installation_from: self.installation_from.clone(),
            head: self.head,
            installation,
            max_steer_deg: self.max_steer_deg,
        })
    }
}

/// `wobble simulate`.
pub fn simulate(args: SimulateArgs) -> Result<()> {
    let line = args.line.options()?.config()?;
    print_warnings(&line.warnings);
    let written = line.simulate(&args.outdir)?;
    println!(
        "wrote {} ({} pings, {} soundings, truth.json with the injected errors)",
        args.outdir.display(),
        written.pings,
        written.soundings
    );
    Ok(())
}
