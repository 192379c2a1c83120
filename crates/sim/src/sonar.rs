//! Sonar models: beam fan, sectors, ping rate, installation.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use wobble_frames::Mount;
use wobble_survey::{Installation, RayOrigin};

/// Which kind of system to imitate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SonarKind {
    /// Kongsberg EM2040-like shallow-water system (~20 m).
    Em2040,
    /// Kongsberg EM1002-like system (~180 m).
    Em1002,
}

/// The sonar's geometry and timing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SonarModel {
    /// The kind.
    pub kind: SonarKind,
    /// Beams per ping.
    pub beams: usize,
    /// Half swath, rad (beams equiangular over ±this, roll-stabilised).
    pub half_swath_rad: f64,
    /// Transmit sectors (beams split evenly across track).
    pub sectors: usize,
    /// Delay between consecutive sectors' transmissions, s.
    pub sector_delay_s: f64,
    /// Ping interval, s.
    pub ping_interval_s: f64,
    /// Attitude sample rate, Hz.
    pub attitude_rate_hz: f64,
    /// Navigation sample rate, Hz.
    pub navigation_rate_hz: f64,
    /// The true installation.
    pub installation: Installation,
}

impl SonarModel {
    /// Defaults for a kind. `beams` overrides the default beam count.
    pub fn new(kind: SonarKind, beams: Option<usize>) -> Self {
        match kind {
            SonarKind::Em2040 => Self {
                kind,
                beams: beams.unwrap_or(256),
                half_swath_rad: 65f64.to_radians(),
                sectors: 3,
                sector_delay_s: 0.0008,
                ping_interval_s: 0.125,
                attitude_rate_hz: 100.0,
                navigation_rate_hz: 10.0,
                installation: Installation {
                    lever_arm_tx_m: DVec3::new(1.30, 0.10, 2.10),
                    lever_arm_rx_m: DVec3::new(1.05, 0.25, 2.12),
                    mount_tx: Mount::from_degrees(0.10, -0.20, 0.30),
                    mount_rx: Mount::from_degrees(-0.15, 0.10, 0.20),
                    ref_below_waterline_m: 0.30,
                    sound_speed_ms: 1500.0,
                    ray_origin: RayOrigin::Midpoint,
                    tx_sector_offsets: wobble_survey::TxSectorOffsets::NONE,
                },
            },
            SonarKind::Em1002 => Self {
                kind,
                beams: beams.unwrap_or(111),
                half_swath_rad: 65f64.to_radians(),
                sectors: 1,
                sector_delay_s: 0.0,
                ping_interval_s: 1.0,
                attitude_rate_hz: 50.0,
                navigation_rate_hz: 5.0,
                installation: Installation {
                    lever_arm_tx_m: DVec3::new(2.40, -0.30, 3.10),
                    lever_arm_rx_m: DVec3::new(2.10, -0.05, 3.12),
                    mount_tx: Mount::from_degrees(0.05, 0.15, -0.20),
                    mount_rx: Mount::from_degrees(0.20, -0.05, 0.10),
                    ref_below_waterline_m: 0.50,
                    sound_speed_ms: 1500.0,
                    ray_origin: RayOrigin::Midpoint,
                    tx_sector_offsets: wobble_survey::TxSectorOffsets::NONE,
                },
            },
        }
    }
    /// Nominal depth for the kind, m.
    pub fn nominal_depth_m(&self) -> f64 {
        match self.kind {
            SonarKind::Em2040 => 20.0,
            SonarKind::Em1002 => 180.0,
        }
    }
    /// Across-track pointing angle of beam `index` (level frame), rad,
    /// positive to starboard.
    pub fn beam_angle_rad(&self, index: usize) -> f64 {
        if self.beams <= 1 {
            return 0.0;
        }
        -self.half_swath_rad + 2.0 * self.half_swath_rad * index as f64 / (self.beams - 1) as f64
    }
    /// Sector of beam `index`.
    pub fn sector_of(&self, index: usize) -> usize {
        (index * self.sectors / self.beams.max(1)).min(self.sectors.saturating_sub(1))
    }
}
