//! What a checked configuration fixes before the motion is drawn: the
//! sonar, the nominal depth, the line's duration and middle, the seabed (its
//! random parts in their fixed order) and the sound-speed profile.

use super::config::{SimConfig, check};
use crate::SimError;
use crate::seabed::{Bank, Seabed, Undulation};
use crate::sonar::SonarModel;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use wobble_beam::SoundSpeedProfile;

/// A shallow-water summer profile with a thermocline, scaled to `depth_m`.
pub(super) fn default_profile(depth_m: f64) -> Result<SoundSpeedProfile, SimError> {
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
pub(super) struct Setup {
    pub(super) sonar: SonarModel,
    pub(super) depth_m: f64,
    pub(super) duration_s: f64,
    pub(super) middle_m: (f64, f64),
    pub(super) seabed: Seabed,
    pub(super) rng: ChaCha8Rng,
}

pub(super) fn setup(config: &SimConfig) -> Result<Setup, SimError> {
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
pub(super) fn record_margin_s(sonar: &SonarModel, depth_m: f64) -> f64 {
    let max_twtt = 2.0 * 1.5 * depth_m / sonar.half_swath_rad.cos() / 1400.0;
    2.0 + max_twtt
}

impl SimConfig {
    /// The seabed [`simulate`](super::simulate) would make of this configuration, without
    /// simulating the line.
    pub fn seabed(&self) -> Result<Seabed, SimError> {
        Ok(setup(self)?.seabed)
    }
    /// Seconds of attitude and navigation [`simulate`](super::simulate) records before the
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
