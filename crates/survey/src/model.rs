//! The survey data model.

use crate::SurveyError;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use wobble_beam::{RayOrigin, SoundSpeedProfile};
use wobble_frames::Mount;
use wobble_motion::AttitudeSeries;

/// The installation: where the arrays are and how they are turned
/// (`installation.json`, interchange §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Installation {
    /// Lever arm from the reference point (IMU) to the tx acoustic centre,
    /// vessel frame, m.
    pub lever_arm_tx_m: DVec3,
    /// Lever arm to the rx acoustic centre, vessel frame, m.
    pub lever_arm_rx_m: DVec3,
    /// Rotation of the tx array relative to the vessel.
    pub mount_tx: Mount,
    /// Rotation of the rx array relative to the vessel.
    pub mount_rx: Mount,
    /// Depth of the reference point below the static waterline, m.
    pub ref_below_waterline_m: f64,
    /// Sound speed at the arrays, m/s.
    pub sound_speed_ms: f64,
    /// Where a ray traced through the survey's profile starts (ignored
    /// without a profile: straight rays are exact bistatic). The
    /// interchange contract (§4) is [`RayOrigin::Midpoint`], the default,
    /// and the only origin `installation.json` can express; the vendor
    /// readers of `wobble-formats` choose [`RayOrigin::BistaticOffset`].
    ///
    /// Not in the serde form of the struct: the `.wbs` encoding
    /// ([`crate::binary`]) carries it after the survey when it is not the
    /// midpoint, so that midpoint surveys encode byte for byte as before it
    /// existed and older `.wbs` files read as midpoint surveys.
    #[serde(skip)]
    pub ray_origin: RayOrigin,
}

impl Default for Installation {
    fn default() -> Self {
        Self {
            lever_arm_tx_m: DVec3::ZERO,
            lever_arm_rx_m: DVec3::ZERO,
            mount_tx: Mount::default(),
            mount_rx: Mount::default(),
            ref_below_waterline_m: 0.0,
            sound_speed_ms: 1500.0,
            ray_origin: RayOrigin::Midpoint,
        }
    }
}

impl Installation {
    /// Checks that every value is finite and the sound speed plausible.
    pub fn validate(&self) -> Result<(), SurveyError> {
        let all = [
            self.lever_arm_tx_m.to_array(),
            self.lever_arm_rx_m.to_array(),
            [
                self.mount_tx.roll_rad,
                self.mount_tx.pitch_rad,
                self.mount_tx.heading_rad,
            ],
            [
                self.mount_rx.roll_rad,
                self.mount_rx.pitch_rad,
                self.mount_rx.heading_rad,
            ],
        ];
        if all.iter().flatten().any(|v| !v.is_finite()) || !self.ref_below_waterline_m.is_finite() {
            return Err(SurveyError::Invalid("installation holds a non-finite value".into()));
        }
        if !(self.sound_speed_ms > 1000.0 && self.sound_speed_ms < 2000.0) {
            return Err(SurveyError::Invalid(format!(
                "installation sound speed {} m/s is not a sound speed in water",
                self.sound_speed_ms
            )));
        }
        Ok(())
    }
}

/// One navigation fix of the reference point, local level frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NavigationSample {
    /// Time, s.
    pub time_s: f64,
    /// North, m.
    pub north_m: f64,
    /// East, m.
    pub east_m: f64,
}

/// Navigation of the reference point: validated (≥ 2 samples, finite,
/// strictly increasing times), linearly interpolated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Navigation {
    samples: Vec<NavigationSample>,
}

impl Navigation {
    /// Validates the samples.
    pub fn new(samples: Vec<NavigationSample>) -> Result<Self, SurveyError> {
        if samples.len() < 2 {
            return Err(SurveyError::Invalid(format!(
                "navigation needs at least 2 samples, got {}",
                samples.len()
            )));
        }
        for (i, s) in samples.iter().enumerate() {
            if !(s.time_s.is_finite() && s.north_m.is_finite() && s.east_m.is_finite()) {
                return Err(SurveyError::Invalid(format!("navigation sample {i} is not finite")));
            }
            if i > 0 && s.time_s <= samples[i - 1].time_s {
                return Err(SurveyError::Invalid(format!(
                    "navigation sample {i}: time does not increase"
                )));
            }
        }
        Ok(Self { samples })
    }
    /// The samples.
    pub fn samples(&self) -> &[NavigationSample] {
        &self.samples
    }
    /// First and last time, s.
    pub fn span_s(&self) -> (f64, f64) {
        (self.samples[0].time_s, self.samples[self.samples.len() - 1].time_s)
    }
    /// (north, east) at `time_s`, or `None` outside the span.
    pub fn position_at(&self, time_s: f64) -> Option<(f64, f64)> {
        let (start, end) = self.span_s();
        if !(time_s >= start && time_s <= end) {
            return None;
        }
        let upper = self.samples.partition_point(|s| s.time_s <= time_s);
        let i = upper.saturating_sub(1).min(self.samples.len() - 2);
        let (a, b) = (self.samples[i], self.samples[i + 1]);
        let w = (time_s - a.time_s) / (b.time_s - a.time_s);
        Some((
            a.north_m + w * (b.north_m - a.north_m),
            a.east_m + w * (b.east_m - a.east_m),
        ))
    }
}

/// One detected beam.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    /// Beam number within the ping.
    pub beam: u32,
    /// Transmit time of this beam's sector, s.
    pub tx_time_s: f64,
    /// Two-way travel time, s (received at `tx_time_s + twtt_s`).
    pub twtt_s: f64,
    /// Transmit steering θt, rad, positive forward.
    pub tx_steer_rad: f64,
    /// Receive steering θr, rad, positive to starboard.
    pub rx_steer_rad: f64,
    /// Transmit sector (0 when unknown).
    pub sector: u16,
}

impl Beam {
    /// Receive time, s.
    pub fn rx_time_s(&self) -> f64 {
        self.tx_time_s + self.twtt_s
    }
}

/// One ping: its number and its beams (in beam order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ping {
    /// Ping number.
    pub ping: u64,
    /// The beams.
    pub beams: Vec<Beam>,
}

/// A survey line: everything needed to georeference its soundings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Survey {
    installation: Installation,
    attitude: AttitudeSeries,
    navigation: Navigation,
    pings: Vec<Ping>,
    svp: Option<SoundSpeedProfile>,
}

impl Survey {
    /// Builds and validates a survey: installation finite, pings in
    /// increasing number, beams finite with positive travel time and |steering| < 90°,
    /// every beam's transmit and receive time inside both the attitude and
    /// the navigation spans.
    pub fn new(
        installation: Installation,
        attitude: AttitudeSeries,
        navigation: Navigation,
        pings: Vec<Ping>,
        svp: Option<SoundSpeedProfile>,
    ) -> Result<Self, SurveyError> {
        installation.validate()?;
        let (a0, a1) = attitude.span_s();
        let (n0, n1) = navigation.span_s();
        for (index, ping) in pings.iter().enumerate() {
            if index > 0 && ping.ping <= pings[index - 1].ping {
                return Err(SurveyError::Invalid(format!(
                    "ping {} follows ping {}: ping numbers must increase",
                    ping.ping,
                    pings[index - 1].ping
                )));
            }
            for beam in &ping.beams {
                let fields = [beam.tx_time_s, beam.twtt_s, beam.tx_steer_rad, beam.rx_steer_rad];
                if fields.iter().any(|v| !v.is_finite()) {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: non-finite value",
                        ping.ping, beam.beam
                    )));
                }
                if beam.twtt_s.is_nan() || beam.twtt_s <= 0.0 {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: two-way travel time {} s is not positive",
                        ping.ping, beam.beam, beam.twtt_s
                    )));
                }
                if beam.tx_steer_rad.abs() >= std::f64::consts::FRAC_PI_2
                    || beam.rx_steer_rad.abs() >= std::f64::consts::FRAC_PI_2
                {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: steering angle beyond ±90°",
                        ping.ping, beam.beam
                    )));
                }
                let (t0, t1) = (beam.tx_time_s, beam.rx_time_s());
                if t0 < a0 || t1 > a1 {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: time {t0:.6}..{t1:.6} s is outside the attitude span {a0:.6}..{a1:.6} s",
                        ping.ping, beam.beam
                    )));
                }
                if t0 < n0 || t1 > n1 {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: time {t0:.6}..{t1:.6} s is outside the navigation span {n0:.6}..{n1:.6} s",
                        ping.ping, beam.beam
                    )));
                }
            }
        }
        Ok(Self {
            installation,
            attitude,
            navigation,
            pings,
            svp,
        })
    }

    /// The installation.
    pub fn installation(&self) -> &Installation {
        &self.installation
    }
    /// The recorded attitude.
    pub fn attitude(&self) -> &AttitudeSeries {
        &self.attitude
    }
    /// The navigation.
    pub fn navigation(&self) -> &Navigation {
        &self.navigation
    }
    /// The pings.
    pub fn pings(&self) -> &[Ping] {
        &self.pings
    }
    /// The sound-speed profile, if any.
    pub fn svp(&self) -> Option<&SoundSpeedProfile> {
        self.svp.as_ref()
    }
    /// Where rays traced through the profile start
    /// ([`Installation::ray_origin`]).
    pub fn ray_origin(&self) -> RayOrigin {
        self.installation.ray_origin
    }
    /// The same survey with rays traced from `origin` (nothing else
    /// changes; no re-validation is needed).
    pub fn with_ray_origin(mut self, origin: RayOrigin) -> Self {
        self.installation.ray_origin = origin;
        self
    }
    /// Number of beams in all pings.
    pub fn beam_count(&self) -> usize {
        self.pings.iter().map(|p| p.beams.len()).sum()
    }
    /// A copy restricted to pings with index (position) in `range`.
    pub fn with_ping_range(&self, range: std::ops::Range<usize>) -> Self {
        let end = range.end.min(self.pings.len());
        let start = range.start.min(end);
        Self {
            pings: self.pings[start..end].to_vec(),
            ..self.clone()
        }
    }
    /// Takes the survey apart.
    pub fn into_parts(
        self,
    ) -> (
        Installation,
        AttitudeSeries,
        Navigation,
        Vec<Ping>,
        Option<SoundSpeedProfile>,
    ) {
        (self.installation, self.attitude, self.navigation, self.pings, self.svp)
    }
}
