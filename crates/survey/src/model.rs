//! The survey data model.

use crate::{SurveyError, TxSectorOffsets};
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
    /// Where each transmit sector leaves the TX array, relative to
    /// `lever_arm_tx_m` ([`TxSectorOffsets::NONE`] by default: every
    /// sector from the lever arm). Not in the serde form either: `.wbs`
    /// carries it after the survey when it is not zero, as it does the ray
    /// origin.
    #[serde(skip)]
    pub tx_sector_offsets: TxSectorOffsets,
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
            tx_sector_offsets: TxSectorOffsets::NONE,
        }
    }
}

impl Installation {
    /// The lever arm from the reference point to the phase centre of
    /// transmit sector `sector` of a ping with `sectors_in_ping` sectors
    /// ([`Ping::sector_count`]), vessel frame, m.
    pub fn tx_sector_lever_arm_m(&self, sectors_in_ping: u16, sector: u16) -> DVec3 {
        let offset = self.tx_sector_offsets.offset_m(sectors_in_ping, sector);
        // A zero offset is not added: a −0.0 component of the lever arm
        // stays −0.0, so a survey without offsets keeps every bit.
        if offset == DVec3::ZERO {
            self.lever_arm_tx_m
        } else {
            self.lever_arm_tx_m + offset
        }
    }

    /// Checks that every value is finite and the sound speed plausible.
    pub fn validate(&self) -> Result<(), SurveyError> {
        self.tx_sector_offsets.validate()?;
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

/// One detected beam as recorded: a row of the interchange beam table
/// (`beams.csv`, interchange §3), its transmit time included. A [`Ping`]
/// stores it as a [`Beam`] and the transmit time once per transmit event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BeamRecord {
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

impl BeamRecord {
    /// Receive time, s.
    pub fn rx_time_s(&self) -> f64 {
        self.tx_time_s + self.twtt_s
    }
}

/// One detected beam as a [`Ping`] stores it (32 bytes): its transmit
/// time is the ping's transmit event `tx_event` ([`Ping::tx_time_s`]),
/// shared by the beams of one sector instead of repeated per beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beam {
    /// Two-way travel time, s (received at the transmit time plus this).
    pub twtt_s: f64,
    /// Transmit steering θt, rad, positive forward.
    pub tx_steer_rad: f64,
    /// Receive steering θr, rad, positive to starboard.
    pub rx_steer_rad: f64,
    /// Beam number within the ping.
    pub beam: u32,
    /// Transmit sector (0 when unknown).
    pub sector: u16,
    /// Position of this beam's transmit time in [`Ping::tx_times_s`].
    pub tx_event: u16,
}

/// One ping: its number, its beams (in beam order) and their transmit
/// times, each distinct time once.
///
/// Build it with [`Ping::from_records`] or [`Ping::push`]; the fields are
/// public for reading and editing, and [`Survey::new`] checks that every
/// beam's `tx_event` names one of `tx_times_s`. Its serde form (and so the
/// `.wbs` encoding) is a list of [`BeamRecord`]s, as before beams shared
/// their transmit times.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(into = "PingRecords", try_from = "PingRecords")]
pub struct Ping {
    /// Ping number.
    pub ping: u64,
    /// The distinct transmit times of the ping's beams, s.
    pub tx_times_s: Vec<f64>,
    /// The beams.
    pub beams: Vec<Beam>,
}

/// Most distinct transmit times one ping can hold (a beam names its
/// ping's transmit time by a 16-bit position).
pub const MAX_TX_TIMES_PER_PING: usize = u16::MAX as usize + 1;

impl Ping {
    /// An empty ping.
    pub fn new(ping: u64) -> Self {
        Self {
            ping,
            ..Self::default()
        }
    }

    /// A ping of the given beams, in order.
    pub fn from_records(ping: u64, records: impl IntoIterator<Item = BeamRecord>) -> Result<Self, SurveyError> {
        let records = records.into_iter();
        let mut me = Self::new(ping);
        me.beams.reserve_exact(records.size_hint().0);
        for r in records {
            me.push(r)?;
        }
        Ok(me)
    }

    /// Appends a beam; its transmit time joins the ping's transmit times
    /// unless an equal one is there (equal bits). An error when the ping
    /// would hold more than [`MAX_TX_TIMES_PER_PING`] distinct times.
    pub fn push(&mut self, r: BeamRecord) -> Result<(), SurveyError> {
        let bits = r.tx_time_s.to_bits();
        // Beams come sector by sector: the last time is nearly always it.
        let found = match self.tx_times_s.last() {
            Some(t) if t.to_bits() == bits => Some(self.tx_times_s.len() - 1),
            _ => self.tx_times_s.iter().position(|t| t.to_bits() == bits),
        };
        let tx_event = match found {
            Some(k) => k,
            None => {
                if self.tx_times_s.len() == MAX_TX_TIMES_PER_PING {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: more than {MAX_TX_TIMES_PER_PING} distinct transmit times in one ping",
                        self.ping, r.beam
                    )));
                }
                self.tx_times_s.push(r.tx_time_s);
                self.tx_times_s.len() - 1
            }
        };
        self.beams.push(Beam {
            twtt_s: r.twtt_s,
            tx_steer_rad: r.tx_steer_rad,
            rx_steer_rad: r.rx_steer_rad,
            beam: r.beam,
            sector: r.sector,
            tx_event: tx_event as u16,
        });
        Ok(())
    }

    /// Transmit time of `beam` (one of this ping's), s.
    #[inline]
    pub fn tx_time_s(&self, beam: &Beam) -> f64 {
        self.tx_times_s[beam.tx_event as usize]
    }

    /// Receive time of `beam` (one of this ping's), s.
    #[inline]
    pub fn rx_time_s(&self, beam: &Beam) -> f64 {
        self.tx_time_s(beam) + beam.twtt_s
    }

    /// `beam` (one of this ping's) with its transmit time.
    pub fn record(&self, beam: &Beam) -> BeamRecord {
        BeamRecord {
            beam: beam.beam,
            tx_time_s: self.tx_time_s(beam),
            twtt_s: beam.twtt_s,
            tx_steer_rad: beam.tx_steer_rad,
            rx_steer_rad: beam.rx_steer_rad,
            sector: beam.sector,
        }
    }

    /// How many transmit sectors the ping has: one more than the highest
    /// sector number of its beams (0 for a ping without beams). A last
    /// sector none of whose beams was detected is not counted.
    pub fn sector_count(&self) -> u16 {
        self.beams.iter().map(|b| b.sector.saturating_add(1)).max().unwrap_or(0)
    }

    /// The beams with their transmit times, in order.
    pub fn records(&self) -> impl ExactSizeIterator<Item = BeamRecord> + '_ {
        self.beams.iter().map(|b| self.record(b))
    }
}

/// The serde form of a [`Ping`]: its number and its beams as records.
#[derive(Serialize, Deserialize)]
#[serde(rename = "Ping")]
struct PingRecords {
    ping: u64,
    beams: Vec<BeamRecord>,
}

impl From<Ping> for PingRecords {
    fn from(p: Ping) -> Self {
        Self {
            beams: p.records().collect(),
            ping: p.ping,
        }
    }
}

impl TryFrom<PingRecords> for Ping {
    type Error = SurveyError;
    fn try_from(p: PingRecords) -> Result<Self, SurveyError> {
        Ping::from_records(p.ping, p.beams)
    }
}

/// A survey line: everything needed to georeference its soundings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Survey {
    installation: Installation,
    attitude: AttitudeSeries,
    navigation: Navigation,
    pings: Vec<Ping>,
    svp: Option<SoundSpeedProfile>,
    /// Where the local level frame is on the earth, when known (vendor
    /// files: their first fix; interchange: `origin.json`). Not in the serde
    /// form: `.wbs` files do not carry it.
    #[serde(skip)]
    origin: Option<crate::LocalFrame>,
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
                let Some(&tx_time_s) = ping.tx_times_s.get(beam.tx_event as usize) else {
                    return Err(SurveyError::Invalid(format!(
                        "ping {} beam {}: transmit event {} of {}",
                        ping.ping,
                        beam.beam,
                        beam.tx_event,
                        ping.tx_times_s.len()
                    )));
                };
                let fields = [tx_time_s, beam.twtt_s, beam.tx_steer_rad, beam.rx_steer_rad];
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
                let (t0, t1) = (tx_time_s, tx_time_s + beam.twtt_s);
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
            origin: None,
        })
    }

    /// The survey with its local frame anchored to the earth at `origin`.
    pub fn with_origin(mut self, origin: crate::LocalFrame) -> Self {
        self.origin = Some(origin);
        self
    }

    /// Where the local level frame is on the earth, if known.
    pub fn origin(&self) -> Option<&crate::LocalFrame> {
        self.origin.as_ref()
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
    /// The same survey with its transmit sectors leaving from `offsets`
    /// (not validated here: [`Survey::new`] and
    /// [`Survey::with_installation`] check them).
    pub fn with_tx_sector_offsets(mut self, offsets: TxSectorOffsets) -> Self {
        self.installation.tx_sector_offsets = offsets;
        self
    }
    /// The same survey with another installation (validated; the beams
    /// and series need no re-validation, they do not depend on it).
    pub fn with_installation(mut self, installation: Installation) -> Result<Self, SurveyError> {
        installation.validate()?;
        self.installation = installation;
        Ok(self)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn record(beam: u32, tx_time_s: f64, sector: u16) -> BeamRecord {
        BeamRecord {
            beam,
            tx_time_s,
            twtt_s: 0.03 + f64::from(beam) * 1e-4,
            tx_steer_rad: 0.01 * f64::from(sector),
            rx_steer_rad: -0.5 + 0.01 * f64::from(beam),
            sector,
        }
    }

    #[test]
    fn a_beam_is_32_bytes() {
        assert_eq!(std::mem::size_of::<Beam>(), 32);
    }

    #[test]
    fn a_ping_keeps_each_distinct_transmit_time_once_and_gives_the_records_back() {
        // Three sectors, the middle one interleaved with the first.
        let times = [10.0, 10.00085, 10.0017];
        let records: Vec<BeamRecord> = (0..30u32)
            .map(|b| {
                let sector = [0, 1, 0, 1, 2][(b % 5) as usize];
                record(b, times[sector as usize], sector)
            })
            .collect();
        let ping = Ping::from_records(7, records.clone()).expect("valid");
        assert_eq!(ping.tx_times_s, vec![10.0, 10.00085, 10.0017]);
        assert_eq!(ping.records().collect::<Vec<_>>(), records);
        for (b, r) in ping.beams.iter().zip(&records) {
            assert_eq!(ping.tx_time_s(b).to_bits(), r.tx_time_s.to_bits());
            assert_eq!(ping.rx_time_s(b).to_bits(), r.rx_time_s().to_bits());
        }
    }

    #[test]
    fn times_equal_in_value_but_not_in_bits_stay_apart() {
        let ping = Ping::from_records(1, [record(0, 0.0, 0), record(1, -0.0, 0)]).expect("valid");
        assert_eq!(ping.tx_times_s.len(), 2);
        assert_eq!(ping.record(&ping.beams[1]).tx_time_s.to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn the_serde_form_is_the_list_of_records() {
        #[derive(Serialize)]
        struct Before {
            ping: u64,
            beams: Vec<BeamRecord>,
        }
        let records: Vec<BeamRecord> = (0..12)
            .map(|b| record(b, 5.0 + f64::from(b / 4) * 1e-3, (b / 4) as u16))
            .collect();
        let ping = Ping::from_records(3, records.clone()).expect("valid");
        let config = bincode::config::standard();
        let now = bincode::serde::encode_to_vec(&ping, config).expect("valid");
        let before = bincode::serde::encode_to_vec(
            &Before {
                ping: 3,
                beams: records,
            },
            config,
        )
        .expect("valid");
        assert_eq!(now, before);
        let (back, _): (Ping, usize) = bincode::serde::decode_from_slice(&now, config).expect("valid");
        assert_eq!(back, ping);
    }

    #[test]
    fn too_many_distinct_transmit_times_are_an_error_naming_the_ping_and_beam() {
        let mut ping = Ping::new(9);
        for b in 0..MAX_TX_TIMES_PER_PING as u32 {
            ping.push(record(b, f64::from(b), 0)).expect("valid");
        }
        let e = ping.push(record(70_000, -1.0, 0)).expect_err("an error").to_string();
        assert!(e.contains("ping 9 beam 70000"), "{e}");
        // A time already there still joins.
        ping.push(record(70_001, 3.0, 0)).expect("valid");
    }

    #[test]
    fn a_survey_refuses_a_beam_naming_a_missing_transmit_time() {
        let attitude = AttitudeSeries::new(
            (0..3)
                .map(|i| wobble_motion::AttitudeSample {
                    time_s: f64::from(i),
                    roll_rad: 0.0,
                    pitch_rad: 0.0,
                    heading_rad: 0.0,
                    heave_m: 0.0,
                })
                .collect(),
        )
        .expect("valid");
        let navigation = Navigation::new(
            (0..3)
                .map(|i| NavigationSample {
                    time_s: f64::from(i),
                    north_m: 0.0,
                    east_m: 0.0,
                })
                .collect(),
        )
        .expect("valid");
        let mut ping = Ping::from_records(1, [record(0, 0.5, 0)]).expect("valid");
        ping.beams[0].tx_event = 1;
        let e = Survey::new(Installation::default(), attitude, navigation, vec![ping], None).expect_err("an error");
        assert!(e.to_string().contains("ping 1 beam 0: transmit event 1 of 1"), "{e}");
    }
}
