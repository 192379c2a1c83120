//! Kongsberg EM `.all` datagrams (EM Series datagram formats, 850-160692).
//!
//! Every datagram is framed as
//! `u32 length | STX 0x02 | type | u16 model | u32 date | u32 time_ms |
//! u16 counter | u16 serial | body … | ETX 0x03 | u16 checksum`,
//! where `length` counts the bytes after itself and the checksum is the
//! 16-bit sum of the bytes between STX and ETX. [`AllReader`] checks both,
//! skips damaged datagrams with a [`Warning`], re-synchronises after damaged
//! framing, and stops with a warning (keeping what it read) when the file
//! ends mid-datagram.
//!
//! Units: times are `f64` seconds since 1970-01-01 UTC, angles are degrees
//! *as in the file* (so `.all` beam pointing angles are **positive to
//! port**), distances metres, sound speeds m/s, travel times seconds.
//!
//! Decoded: raw range and angle 78 (`N`), attitude (`A`), network attitude
//! velocity 110 (`n`), position (`P`), installation parameters (`I`, `i`,
//! `r`), sound speed profile (`U`), XYZ 88 (`X`) and runtime parameters
//! (`R`). Other types are framed, checked and counted, but not decoded.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Serialize;

use crate::cursor::{Cursor, Endian};
use crate::framing::{FrameReader, Framing, Verdict};
use crate::{FormatError, Warning};

/// STX byte that starts every datagram after the length field.
pub const STX: u8 = 0x02;
/// ETX byte that ends every datagram body, before the checksum.
pub const ETX: u8 = 0x03;

/// Datagram type bytes decoded by this module.
pub mod types {
    /// Attitude 65.
    pub const ATTITUDE: u8 = b'A';
    /// Installation parameters at start of line.
    pub const INSTALLATION: u8 = b'I';
    /// Installation parameters at end of line.
    pub const INSTALLATION_STOP: u8 = b'i';
    /// Remote information (installation parameter text).
    pub const INSTALLATION_REMOTE: u8 = b'r';
    /// Raw range and angle 78.
    pub const RAW_RANGE_ANGLE_78: u8 = b'N';
    /// Network attitude velocity 110.
    pub const NETWORK_ATTITUDE: u8 = b'n';
    /// Position.
    pub const POSITION: u8 = b'P';
    /// Runtime parameters.
    pub const RUNTIME: u8 = b'R';
    /// Sound speed profile.
    pub const SOUND_SPEED_PROFILE: u8 = b'U';
    /// XYZ 88.
    pub const XYZ_88: u8 = b'X';
}

/// Seconds since 1970-01-01 for a Kongsberg `yyyymmdd` date and milliseconds
/// since midnight. Returns NaN when the date is not a calendar date.
pub fn kongsberg_time(date: u32, time_ms: u32) -> f64 {
    let y = (date / 10_000) as i64;
    let m = ((date / 100) % 100) as i64;
    let d = (date % 100) as i64;
    if !(1..=12).contains(&m) || !(1..=31).contains(&d) || y < 1900 {
        return f64::NAN;
    }
    days_from_civil(y, m, d) as f64 * 86_400.0 + time_ms as f64 / 1000.0
}

/// Days since 1970-01-01 of a proleptic Gregorian date.
pub(crate) fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The common header of every `.all` datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AllHeader {
    /// Byte offset of the datagram (of its length field) in the file.
    pub offset: u64,
    /// Length field: bytes after the length field itself.
    pub length: u32,
    /// Datagram type byte, e.g. `b'N'`.
    pub datagram_type: u8,
    /// EM model number, e.g. 2040, 710, 2045 (= EM2040C).
    pub model: u16,
    /// Date as `yyyymmdd`.
    pub date: u32,
    /// Milliseconds since midnight.
    pub time_ms: u32,
    /// Ping counter, or the sequential counter of non-ping datagrams
    /// (survey line number in `I`).
    pub counter: u16,
    /// System serial number (tells the two RX heads of a dual-RX system apart).
    pub serial: u16,
}

impl AllHeader {
    /// Datagram time in seconds since 1970-01-01 (NaN for an invalid date).
    pub fn time(&self) -> f64 {
        kongsberg_time(self.date, self.time_ms)
    }

    /// The type as text, as in the EM datagram formats tables: `"N"`, `"A"`, `"1"`.
    pub fn type_name(&self) -> String {
        type_name(self.datagram_type)
    }
}

/// Type byte as text: the ASCII character, or `0xNN` when not printable.
pub fn type_name(t: u8) -> String {
    if t.is_ascii_graphic() {
        (t as char).to_string()
    } else {
        format!("0x{t:02X}")
    }
}

/// One transmit sector of a raw range and angle 78 datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TxSector {
    /// Tilt angle re TX array, degrees (along-ship steering, positive forward).
    pub tilt_angle_deg: f64,
    /// Focus range, m (0 = no focusing).
    pub focus_range_m: f64,
    /// Signal length, s.
    pub signal_length_s: f64,
    /// Sector transmit delay re the first TX pulse of the ping, s.
    pub transmit_delay_s: f64,
    /// Centre frequency, Hz.
    pub centre_frequency_hz: f64,
    /// Mean absorption coefficient, dB/km.
    pub mean_absorption_db_per_km: f64,
    /// Signal waveform identifier (0 = CW, 1 = FM up, 2 = FM down).
    pub waveform: u8,
    /// Transmit sector number / TX array index.
    pub sector_number: u8,
    /// Signal bandwidth, Hz.
    pub bandwidth_hz: f64,
}

/// One receive beam of a raw range and angle 78 datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RxBeam {
    /// Beam pointing angle re RX array, degrees, **positive to port**.
    pub pointing_angle_deg: f64,
    /// Index into [`RawRangeAngle::tx_sectors`] of the sector this beam belongs to.
    pub sector_index: u8,
    /// Detection info byte: bit 7 clear = valid detection (bits 0–3: 0 amplitude,
    /// 1 phase); bit 7 set = invalid (low bits give the reason).
    pub detection_info: u8,
    /// Length of the detection window, samples.
    pub detection_window_samples: u16,
    /// Quality factor (250 · sd / range).
    pub quality_factor: u8,
    /// Doppler correction (D corr), in units of the datagram's `doppler_scale`.
    pub doppler_correction: i8,
    /// Two-way travel time, s.
    pub two_way_travel_time_s: f64,
    /// Reflectivity (BS), dB.
    pub reflectivity_db: f64,
    /// Real-time cleaning info (negative = flagged out).
    pub cleaning_info: i8,
}

impl RxBeam {
    /// True when the sonar flags the detection as valid (bit 7 of detection info clear).
    pub fn is_valid(&self) -> bool {
        self.detection_info & 0x80 == 0
    }
}

/// Raw range and angle 78 (`N`): per-sector transmit data and per-beam
/// travel times and angles for one RX head and ping.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RawRangeAngle {
    /// Common header (`counter` = ping counter, `serial` = RX head serial).
    pub header: AllHeader,
    /// Sound speed at the transducer, m/s.
    pub sound_speed_m_s: f64,
    /// Number of valid detections stated by the sonar.
    pub num_valid_detections: u16,
    /// Sampling frequency, Hz.
    pub sampling_frequency_hz: f64,
    /// Doppler correction scale factor.
    pub doppler_scale: u32,
    /// Transmit sectors.
    pub tx_sectors: Vec<TxSector>,
    /// Receive beams.
    pub beams: Vec<RxBeam>,
}

impl RawRangeAngle {
    /// Transmit time of sector `i` (ping time + sector transmit delay), s since epoch.
    pub fn sector_transmit_time(&self, i: usize) -> Option<f64> {
        self.tx_sectors.get(i).map(|s| self.header.time() + s.transmit_delay_s)
    }
}

/// One beam of an XYZ 88 datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct XyzBeam {
    /// Depth z from the transmit transducer, m (positive down).
    pub depth_m: f64,
    /// Across-track y, m (positive starboard).
    pub across_m: f64,
    /// Along-track x, m (positive forward).
    pub along_m: f64,
    /// Detection window length, samples.
    pub detection_window_samples: u16,
    /// Quality factor.
    pub quality_factor: u8,
    /// Beam incidence angle adjustment, degrees.
    pub incidence_angle_adjustment_deg: f64,
    /// Detection info (bit 7 clear = valid).
    pub detection_info: u8,
    /// Real-time cleaning info.
    pub cleaning_info: i8,
    /// Reflectivity, dB.
    pub reflectivity_db: f64,
}

impl XyzBeam {
    /// True when the detection is valid (bit 7 of detection info clear).
    pub fn is_valid(&self) -> bool {
        self.detection_info & 0x80 == 0
    }
}

/// XYZ 88 (`X`): the sonar's own soundings for one RX head and ping.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Xyz88 {
    /// Common header (`counter` = ping counter, `serial` = RX head serial).
    pub header: AllHeader,
    /// Vessel heading, degrees.
    pub heading_deg: f64,
    /// Sound speed at the transducer, m/s.
    pub sound_speed_m_s: f64,
    /// Transmit transducer depth re water level at ping time, m.
    pub tx_transducer_depth_m: f64,
    /// Number of valid detections stated by the sonar.
    pub num_valid_detections: u16,
    /// Sampling frequency, Hz.
    pub sampling_frequency_hz: f64,
    /// Scanning info byte.
    pub scanning_info: u8,
    /// Beams.
    pub beams: Vec<XyzBeam>,
}

/// One attitude sample of an `A` datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AttitudeSample {
    /// Sample time, s since epoch (datagram time + offset).
    pub time: f64,
    /// Sensor status word.
    pub status: u16,
    /// Roll, degrees (Kongsberg: positive port up).
    pub roll_deg: f64,
    /// Pitch, degrees (positive bow up).
    pub pitch_deg: f64,
    /// Heave, m (as recorded; behaves as positive down in these files).
    pub heave_m: f64,
    /// Heading, degrees.
    pub heading_deg: f64,
}

/// Attitude (`A`): a block of motion-sensor samples.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attitude {
    /// Common header (`counter` = attitude counter).
    pub header: AllHeader,
    /// Sensor system descriptor (see [`SensorDescriptor`]).
    pub sensor_descriptor: u8,
    /// Samples.
    pub samples: Vec<AttitudeSample>,
}

/// Meaning of the `A` datagram's sensor system descriptor byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SensorDescriptor(pub u8);

impl SensorDescriptor {
    /// Motion sensor number, 1-based (bits 4–5).
    pub fn sensor_number(self) -> u8 {
        ((self.0 >> 4) & 0x03) + 1
    }
    /// Heading from this sensor is used in real time (bit 0 set).
    pub fn heading_active(self) -> bool {
        self.0 & 0x01 != 0
    }
    /// Roll from this sensor is used in real time (bit 1 clear).
    pub fn roll_active(self) -> bool {
        self.0 & 0x02 == 0
    }
    /// Pitch from this sensor is used in real time (bit 2 clear).
    pub fn pitch_active(self) -> bool {
        self.0 & 0x04 == 0
    }
    /// Heave from this sensor is used in real time (bit 3 clear).
    pub fn heave_active(self) -> bool {
        self.0 & 0x08 == 0
    }
}

/// One sample of a network attitude velocity 110 datagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NetworkAttitudeSample {
    /// Sample time, s since epoch.
    pub time: f64,
    /// Roll, degrees.
    pub roll_deg: f64,
    /// Pitch, degrees.
    pub pitch_deg: f64,
    /// Heave, m.
    pub heave_m: f64,
    /// Heading, degrees.
    pub heading_deg: f64,
    /// Length of the raw sensor input message that followed the sample.
    pub raw_len: u8,
}

/// Network attitude velocity 110 (`n`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NetworkAttitude {
    /// Common header.
    pub header: AllHeader,
    /// Sensor system descriptor byte.
    pub sensor_descriptor: u8,
    /// Samples.
    pub samples: Vec<NetworkAttitudeSample>,
}

/// Position (`P`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Position {
    /// Common header.
    pub header: AllHeader,
    /// Latitude, degrees (negative south).
    pub latitude_deg: f64,
    /// Longitude, degrees (negative west).
    pub longitude_deg: f64,
    /// Measure of fix quality, m.
    pub fix_quality_m: f64,
    /// Speed over ground, m/s (`None` when the sensor gave none).
    pub speed_m_s: Option<f64>,
    /// Course over ground, degrees.
    pub course_deg: Option<f64>,
    /// Vessel heading, degrees.
    pub heading_deg: Option<f64>,
    /// Position system descriptor (bits 0–1: system number; bit 7 set: active).
    pub system_descriptor: u8,
    /// The input datagram as received (normally NMEA text).
    pub input: String,
}

/// One point of a sound speed profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SoundSpeedPoint {
    /// Depth, m.
    pub depth_m: f64,
    /// Sound speed, m/s.
    pub sound_speed_m_s: f64,
}

/// Sound speed profile (`U`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoundSpeedProfile {
    /// Common header (time the profile was taken into use).
    pub header: AllHeader,
    /// Time the profile was made, s since epoch (NaN if the date is invalid).
    pub profile_time: f64,
    /// Depth resolution, m.
    pub depth_resolution_m: f64,
    /// Points, shallow to deep as in the file.
    pub points: Vec<SoundSpeedPoint>,
}

/// Location and orientation of one array or sensor from installation parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArrayInstallation {
    /// Lever arm (x forward, y starboard, z down), m, re the vessel reference point.
    pub position_m: DVec3,
    /// Mount roll, degrees.
    pub roll_deg: f64,
    /// Mount pitch, degrees.
    pub pitch_deg: f64,
    /// Mount heading, degrees.
    pub heading_deg: f64,
}

/// Installation parameters (`I` at start of line, `i` at stop, `r` remote).
///
/// The body is ASCII `KEY=value,` text. Typed helpers read the keys that
/// matter for georeferencing; everything is in [`Installation::params`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Installation {
    /// Common header (`counter` = survey line number, `serial` = system serial).
    pub header: AllHeader,
    /// Serial number of the second sonar head (0 if none).
    pub secondary_serial: u16,
    /// The raw text.
    pub text: String,
    /// `KEY=value` pairs in file order.
    pub params: Vec<(String, String)>,
}

impl Installation {
    /// Parses `KEY=value,KEY=value` text.
    pub fn parse_text(text: &str) -> Vec<(String, String)> {
        text.split([',', '\n', '\r'])
            .filter_map(|item| {
                let (k, v) = item.split_once('=')?;
                let k = k.trim();
                if k.is_empty() {
                    return None;
                }
                Some((k.to_string(), v.trim().to_string()))
            })
            .collect()
    }

    /// The value of `key` (first occurrence).
    pub fn get(&self, key: &str) -> Option<&str> {
        self.params.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The value of `key` as a number.
    pub fn get_f64(&self, key: &str) -> Option<f64> {
        self.get(key)?.trim().parse().ok()
    }

    /// The value of `key` as an integer.
    pub fn get_u32(&self, key: &str) -> Option<u32> {
        self.get(key)?.trim().parse().ok()
    }

    /// Keys `{prefix}X/Y/Z` and `{prefix}R/P/{heading_key}` as an installation.
    fn block(&self, prefix: &str, heading: &str) -> Option<ArrayInstallation> {
        let g = |s: &str| self.get_f64(&format!("{prefix}{s}"));
        Some(ArrayInstallation {
            position_m: DVec3::new(g("X")?, g("Y")?, g("Z")?),
            roll_deg: g("R").unwrap_or(0.0),
            pitch_deg: g("P").unwrap_or(0.0),
            heading_deg: g(heading).unwrap_or(0.0),
        })
    }

    /// Transducer array `n` (1–3): `S{n}X/Y/Z`, mount `S{n}R/P/H`.
    /// With STC = 3 (dual RX), S1 = TX, S2 = RX head 1, S3 = RX head 2.
    pub fn array(&self, n: u8) -> Option<ArrayInstallation> {
        self.block(&format!("S{n}"), "H")
    }

    /// Motion sensor `n` (1 = `MS*`, 2 = `NS*`): lever arm and roll/pitch/heading offsets.
    pub fn motion_sensor(&self, n: u8) -> Option<ArrayInstallation> {
        let prefix = match n {
            1 => "MS",
            2 => "NS",
            _ => return None,
        };
        self.block(prefix, "G")
    }

    /// Position system `n` (1–3) antenna lever arm `P{n}X/Y/Z`, m.
    pub fn position_sensor(&self, n: u8) -> Option<DVec3> {
        let g = |s: &str| self.get_f64(&format!("P{n}{s}"));
        Some(DVec3::new(g("X")?, g("Y")?, g("Z")?))
    }

    /// Waterline `WLZ`, m (z of the water line re the reference point, positive down).
    pub fn waterline_m(&self) -> Option<f64> {
        self.get_f64("WLZ")
    }

    /// System transducer configuration `STC` (0 single TX+RX, 1 single head,
    /// 2 dual head, 3 single TX + dual RX, 4 dual TX + dual RX …).
    pub fn transducer_configuration(&self) -> Option<u32> {
        self.get_u32("STC")
    }

    /// Serial numbers: TX (`TXS`), RX head 1 (`R1S`), RX head 2 (`R2S`), main head (`SMH`).
    pub fn serial(&self, key: &str) -> Option<u32> {
        self.get_u32(key)
    }

    /// Which array (1–3) is the receiver for datagrams with system serial `serial`.
    ///
    /// Dual RX (STC 3 or 4): `R1S` → S2, `R2S` → S3. Single TX + single RX
    /// (STC 0): S2. Single head (STC 1): S1. Dual head (STC 2): the header
    /// serial equal to the main head (`SMH`) → S1, else S2.
    pub fn rx_array_for_serial(&self, serial: u16) -> Option<u8> {
        let serial = u32::from(serial);
        match self.transducer_configuration().unwrap_or(0) {
            3 | 4 => {
                if self.serial("R1S") == Some(serial) {
                    Some(2)
                } else if self.serial("R2S") == Some(serial) {
                    Some(3)
                } else {
                    None
                }
            }
            1 => Some(1),
            2 => {
                if self.serial("SMH") == Some(serial) {
                    Some(1)
                } else {
                    Some(2)
                }
            }
            _ => Some(2),
        }
    }

    /// Which array (1–3) transmits (S1 except for dual-head systems, where each head does).
    pub fn tx_array_for_serial(&self, serial: u16) -> u8 {
        match self.transducer_configuration().unwrap_or(0) {
            2 => self.rx_array_for_serial(serial).unwrap_or(1),
            _ => 1,
        }
    }

    /// Active roll/pitch sensor setting `ARO`, heave `AHE`, heading `AHS`, position `APS`.
    pub fn active_sensor(&self, key: &str) -> Option<u32> {
        self.get_u32(key)
    }
}

/// Runtime parameters (`R`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Runtime {
    /// Common header.
    pub header: AllHeader,
    /// Operator station status.
    pub operator_station_status: u8,
    /// Processing unit status.
    pub pu_status: u8,
    /// BSP status.
    pub bsp_status: u8,
    /// Sonar head / transceiver status.
    pub sonar_head_status: u8,
    /// Mode byte (ping mode, pulse type …).
    pub mode: u8,
    /// Filter identifier.
    pub filter_id: u8,
    /// Minimum depth, m.
    pub min_depth_m: f64,
    /// Maximum depth, m.
    pub max_depth_m: f64,
    /// Absorption coefficient, dB/km.
    pub absorption_db_per_km: f64,
    /// Transmit pulse length, s.
    pub tx_pulse_length_s: f64,
    /// Transmit beamwidth, degrees.
    pub tx_beamwidth_deg: f64,
    /// Transmit power re maximum, dB.
    pub tx_power_db: i8,
    /// Receive beamwidth, degrees.
    pub rx_beamwidth_deg: f64,
    /// Receive bandwidth, Hz.
    pub rx_bandwidth_hz: f64,
    /// Mode 2 / receiver fixed gain byte.
    pub mode2: u8,
    /// TVG law crossover angle, degrees.
    pub tvg_crossover_deg: u8,
    /// Source of sound speed at transducer.
    pub sound_speed_source: u8,
    /// Maximum port swath width, m.
    pub max_port_swath_m: u16,
    /// Beam spacing.
    pub beam_spacing: u8,
    /// Maximum port coverage, degrees.
    pub max_port_coverage_deg: u8,
    /// Yaw and pitch stabilisation mode.
    pub stabilisation: u8,
    /// Maximum starboard coverage, degrees (absent in short datagrams).
    pub max_starboard_coverage_deg: Option<u8>,
    /// Maximum starboard swath width, m.
    pub max_starboard_swath_m: Option<u16>,
    /// Transmit along tilt, degrees.
    pub tx_along_tilt_deg: Option<f64>,
    /// Filter identifier 2.
    pub filter_id2: Option<u8>,
}

/// A decoded `.all` datagram.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub enum AllDatagram {
    /// `N`
    RawRangeAngle(RawRangeAngle),
    /// `X`
    Xyz(Xyz88),
    /// `A`
    Attitude(Attitude),
    /// `n`
    NetworkAttitude(NetworkAttitude),
    /// `P`
    Position(Position),
    /// `I`, `i`, `r`
    Installation(Installation),
    /// `U`
    SoundSpeedProfile(SoundSpeedProfile),
    /// `R`
    Runtime(Runtime),
    /// Any other type: framed and checked but not decoded.
    Other(AllHeader),
}

impl AllDatagram {
    /// The common header.
    pub fn header(&self) -> &AllHeader {
        match self {
            AllDatagram::RawRangeAngle(d) => &d.header,
            AllDatagram::Xyz(d) => &d.header,
            AllDatagram::Attitude(d) => &d.header,
            AllDatagram::NetworkAttitude(d) => &d.header,
            AllDatagram::Position(d) => &d.header,
            AllDatagram::Installation(d) => &d.header,
            AllDatagram::SoundSpeedProfile(d) => &d.header,
            AllDatagram::Runtime(d) => &d.header,
            AllDatagram::Other(h) => h,
        }
    }
}

/// `.all` framing rules.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AllFraming {
    pub(crate) endian: Endian,
}

/// Smallest length field: header (16) + ETX + checksum.
const MIN_LENGTH: u32 = 19;

impl AllFraming {
    fn plausible(endian: Endian, head: &[u8]) -> Option<u64> {
        let (len, rest) = head.split_first_chunk::<4>()?;
        let len = match endian {
            Endian::Little => u32::from_le_bytes(*len),
            Endian::Big => u32::from_be_bytes(*len),
        };
        let [stx, t, m0, m1] = *rest.first_chunk::<4>()?;
        let model = match endian {
            Endian::Little => u16::from_le_bytes([m0, m1]),
            Endian::Big => u16::from_be_bytes([m0, m1]),
        };
        if stx != STX || !(0x30..=0x7a).contains(&t) || len < MIN_LENGTH || model == 0 || model > 9999 {
            return None;
        }
        Some(u64::from(len) + 4)
    }
}

impl Framing for AllFraming {
    const HEAD: usize = 8;
    const UNIT: &'static str = "datagram";

    fn total_len(&self, head: &[u8]) -> Option<u64> {
        Self::plausible(self.endian, head)
    }

    fn verify(&self, dgm: &[u8], _offset: u64) -> Verdict {
        let n = dgm.len();
        if n < 4 + MIN_LENGTH as usize {
            return Verdict::Resync("datagram too short".into());
        }
        let t = type_name(dgm.get(5).copied().unwrap_or(0));
        if dgm.get(n - 3) != Some(&ETX) {
            return Verdict::Resync(format!("{t}: no ETX where the length field says"));
        }
        let stored = match (dgm.get(n - 2), dgm.get(n - 1)) {
            (Some(&a), Some(&b)) => match self.endian {
                Endian::Little => u16::from_le_bytes([a, b]),
                Endian::Big => u16::from_be_bytes([a, b]),
            },
            _ => return Verdict::Resync("datagram too short".into()),
        };
        let computed = dgm
            .get(5..n - 3)
            .unwrap_or(&[])
            .iter()
            .fold(0u16, |s, &b| s.wrapping_add(u16::from(b)));
        if stored != computed {
            return Verdict::Skip(format!("{t}: checksum {stored:#06x} stored, {computed:#06x} computed"));
        }
        Verdict::Ok
    }
}

/// Decodes one complete, framed datagram (`dgm` starts at its length field).
/// `offset` is its position in the file, used in errors.
pub fn decode_datagram(dgm: &[u8], offset: u64, big_endian: bool) -> Result<AllDatagram, FormatError> {
    let endian = if big_endian { Endian::Big } else { Endian::Little };
    decode(dgm, offset, endian)
}

fn datagram_label(t: u8) -> &'static str {
    match t {
        types::RAW_RANGE_ANGLE_78 => "N (raw range and angle 78)",
        types::XYZ_88 => "X (XYZ 88)",
        types::ATTITUDE => "A (attitude)",
        types::NETWORK_ATTITUDE => "n (network attitude velocity 110)",
        types::POSITION => "P (position)",
        types::INSTALLATION => "I (installation parameters)",
        types::INSTALLATION_STOP => "i (installation parameters, stop)",
        types::INSTALLATION_REMOTE => "r (remote information)",
        types::SOUND_SPEED_PROFILE => "U (sound speed profile)",
        types::RUNTIME => "R (runtime parameters)",
        _ => ".all datagram",
    }
}

pub(crate) fn decode(dgm: &[u8], offset: u64, endian: Endian) -> Result<AllDatagram, FormatError> {
    let t = dgm.get(5).copied().unwrap_or(0);
    let mut c = Cursor::new(dgm, offset, endian, datagram_label(t));
    let length = c.u32("length")?;
    let stx = c.u8("STX")?;
    if stx != STX {
        return Err(c.invalid("STX", format!("{stx:#04x} instead of 0x02")));
    }
    let datagram_type = c.u8("type")?;
    let header = AllHeader {
        offset,
        length,
        datagram_type,
        model: c.u16("model")?,
        date: c.u32("date")?,
        time_ms: c.u32("time")?,
        counter: c.u16("counter")?,
        serial: c.u16("serial number")?,
    };
    // Body: from here to just before ETX.
    let body_len = dgm.len().saturating_sub(c.pos() + 3);
    let mut b = c.sub(body_len, "body")?;
    Ok(match datagram_type {
        types::RAW_RANGE_ANGLE_78 => AllDatagram::RawRangeAngle(decode_n(header, &mut b)?),
        types::XYZ_88 => AllDatagram::Xyz(decode_x(header, &mut b)?),
        types::ATTITUDE => AllDatagram::Attitude(decode_a(header, &mut b)?),
        types::NETWORK_ATTITUDE => AllDatagram::NetworkAttitude(decode_net(header, &mut b)?),
        types::POSITION => AllDatagram::Position(decode_p(header, &mut b)?),
        types::INSTALLATION | types::INSTALLATION_STOP | types::INSTALLATION_REMOTE => {
            AllDatagram::Installation(decode_i(header, &mut b)?)
        }
        types::SOUND_SPEED_PROFILE => AllDatagram::SoundSpeedProfile(decode_u(header, &mut b)?),
        types::RUNTIME => AllDatagram::Runtime(decode_r(header, &mut b)?),
        _ => AllDatagram::Other(header),
    })
}

fn decode_n(header: AllHeader, b: &mut Cursor<'_>) -> Result<RawRangeAngle, FormatError> {
    let sound_speed_m_s = f64::from(b.u16("sound speed at transducer")?) / 10.0;
    let ntx = b.u16("number of transmit sectors")? as usize;
    let nrx = b.u16("number of receiver beams")? as usize;
    let num_valid_detections = b.u16("number of valid detections")?;
    let sampling_frequency_hz = f64::from(b.f32("sampling frequency")?);
    let doppler_scale = b.u32("Dscale")?;
    b.check_count(ntx, 24, "transmit sectors")?;
    let mut tx_sectors = Vec::with_capacity(ntx);
    for _ in 0..ntx {
        tx_sectors.push(TxSector {
            tilt_angle_deg: f64::from(b.i16("tilt angle")?) / 100.0,
            focus_range_m: f64::from(b.u16("focus range")?) / 10.0,
            signal_length_s: f64::from(b.f32("signal length")?),
            transmit_delay_s: f64::from(b.f32("sector transmit delay")?),
            centre_frequency_hz: f64::from(b.f32("centre frequency")?),
            mean_absorption_db_per_km: f64::from(b.u16("mean absorption coefficient")?) / 100.0,
            waveform: b.u8("signal waveform identifier")?,
            sector_number: b.u8("transmit sector number")?,
            bandwidth_hz: f64::from(b.f32("signal bandwidth")?),
        });
    }
    b.check_count(nrx, 16, "receiver beams")?;
    let mut beams = Vec::with_capacity(nrx);
    for _ in 0..nrx {
        let pointing_angle_deg = f64::from(b.i16("beam pointing angle")?) / 100.0;
        let sector_index = b.u8("transmit sector number")?;
        let detection_info = b.u8("detection info")?;
        let detection_window_samples = b.u16("detection window length")?;
        let quality_factor = b.u8("quality factor")?;
        let doppler_correction = b.i8("D corr")?;
        let two_way_travel_time_s = f64::from(b.f32("two way travel time")?);
        let reflectivity_db = f64::from(b.i16("reflectivity")?) / 10.0;
        let cleaning_info = b.i8("real time cleaning info")?;
        b.skip(1, "spare")?;
        beams.push(RxBeam {
            pointing_angle_deg,
            sector_index,
            detection_info,
            detection_window_samples,
            quality_factor,
            doppler_correction,
            two_way_travel_time_s,
            reflectivity_db,
            cleaning_info,
        });
    }
    Ok(RawRangeAngle {
        header,
        sound_speed_m_s,
        num_valid_detections,
        sampling_frequency_hz,
        doppler_scale,
        tx_sectors,
        beams,
    })
}

fn decode_x(header: AllHeader, b: &mut Cursor<'_>) -> Result<Xyz88, FormatError> {
    let heading_deg = f64::from(b.u16("heading of vessel")?) / 100.0;
    let sound_speed_m_s = f64::from(b.u16("sound speed at transducer")?) / 10.0;
    let tx_transducer_depth_m = f64::from(b.f32("transmit transducer depth")?);
    let n = b.u16("number of beams")? as usize;
    let num_valid_detections = b.u16("number of valid detections")?;
    let sampling_frequency_hz = f64::from(b.f32("sampling frequency")?);
    let scanning_info = b.u8("scanning info")?;
    b.skip(3, "spare")?;
    b.check_count(n, 20, "beams")?;
    let mut beams = Vec::with_capacity(n);
    for _ in 0..n {
        beams.push(XyzBeam {
            depth_m: f64::from(b.f32("depth z")?),
            across_m: f64::from(b.f32("acrosstrack distance y")?),
            along_m: f64::from(b.f32("alongtrack distance x")?),
            detection_window_samples: b.u16("detection window length")?,
            quality_factor: b.u8("quality factor")?,
            incidence_angle_adjustment_deg: f64::from(b.i8("beam incidence angle adjustment")?) / 10.0,
            detection_info: b.u8("detection information")?,
            cleaning_info: b.i8("real time cleaning information")?,
            reflectivity_db: f64::from(b.i16("reflectivity")?) / 10.0,
        });
    }
    Ok(Xyz88 {
        header,
        heading_deg,
        sound_speed_m_s,
        tx_transducer_depth_m,
        num_valid_detections,
        sampling_frequency_hz,
        scanning_info,
        beams,
    })
}

fn decode_a(header: AllHeader, b: &mut Cursor<'_>) -> Result<Attitude, FormatError> {
    let n = b.u16("number of entries")? as usize;
    b.check_count(n, 12, "attitude entries")?;
    let t0 = header.time();
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let dt = f64::from(b.u16("time since record start")?) / 1000.0;
        samples.push(AttitudeSample {
            time: t0 + dt,
            status: b.u16("sensor status")?,
            roll_deg: f64::from(b.i16("roll")?) / 100.0,
            pitch_deg: f64::from(b.i16("pitch")?) / 100.0,
            heave_m: f64::from(b.i16("heave")?) / 100.0,
            heading_deg: f64::from(b.u16("heading")?) / 100.0,
        });
    }
    let sensor_descriptor = b.u8("sensor system descriptor")?;
    Ok(Attitude {
        header,
        sensor_descriptor,
        samples,
    })
}

fn decode_net(header: AllHeader, b: &mut Cursor<'_>) -> Result<NetworkAttitude, FormatError> {
    let n = b.u16("number of entries")? as usize;
    let sensor_descriptor = b.u8("sensor system descriptor")?;
    b.skip(1, "spare")?;
    b.check_count(n, 11, "network attitude entries")?;
    let t0 = header.time();
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let dt = f64::from(b.u16("time since record start")?) / 1000.0;
        let roll_deg = f64::from(b.i16("roll")?) / 100.0;
        let pitch_deg = f64::from(b.i16("pitch")?) / 100.0;
        let heave_m = f64::from(b.i16("heave")?) / 100.0;
        let heading_deg = f64::from(b.u16("heading")?) / 100.0;
        let raw_len = b.u8("number of bytes in input datagram")?;
        b.skip(usize::from(raw_len), "input datagram")?;
        samples.push(NetworkAttitudeSample {
            time: t0 + dt,
            roll_deg,
            pitch_deg,
            heave_m,
            heading_deg,
            raw_len,
        });
    }
    Ok(NetworkAttitude {
        header,
        sensor_descriptor,
        samples,
    })
}

fn opt_u16(v: u16, scale: f64) -> Option<f64> {
    (v != u16::MAX).then(|| f64::from(v) / scale)
}

fn decode_p(header: AllHeader, b: &mut Cursor<'_>) -> Result<Position, FormatError> {
    let latitude_deg = f64::from(b.i32("latitude")?) / 20_000_000.0;
    let longitude_deg = f64::from(b.i32("longitude")?) / 10_000_000.0;
    let fix_quality_m = f64::from(b.u16("measure of position fix quality")?) / 100.0;
    let speed_m_s = opt_u16(b.u16("speed over ground")?, 100.0);
    let course_deg = opt_u16(b.u16("course over ground")?, 100.0);
    let heading_deg = opt_u16(b.u16("heading")?, 100.0);
    let system_descriptor = b.u8("position system descriptor")?;
    let n = usize::from(b.u8("number of bytes in input datagram")?);
    let raw = b.bytes(n.min(b.remaining()), "input datagram")?;
    Ok(Position {
        header,
        latitude_deg,
        longitude_deg,
        fix_quality_m,
        speed_m_s,
        course_deg,
        heading_deg,
        system_descriptor,
        input: String::from_utf8_lossy(raw).trim_end_matches('\0').to_string(),
    })
}

fn decode_i(header: AllHeader, b: &mut Cursor<'_>) -> Result<Installation, FormatError> {
    let secondary_serial = b.u16("serial number of second sonar head")?;
    let raw = b.bytes(b.remaining(), "installation text")?;
    let text = String::from_utf8_lossy(raw).trim_end_matches(['\0', ' ']).to_string();
    let params = Installation::parse_text(&text);
    Ok(Installation {
        header,
        secondary_serial,
        text,
        params,
    })
}

fn decode_u(header: AllHeader, b: &mut Cursor<'_>) -> Result<SoundSpeedProfile, FormatError> {
    let pdate = b.u32("date when profile made")?;
    let ptime = b.u32("time when profile made")?;
    let n = b.u16("number of entries")? as usize;
    let res = f64::from(b.u16("depth resolution")?) / 100.0;
    b.check_count(n, 8, "profile entries")?;
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        points.push(SoundSpeedPoint {
            depth_m: f64::from(b.u32("depth")?) * res,
            sound_speed_m_s: f64::from(b.u32("sound speed")?) / 10.0,
        });
    }
    Ok(SoundSpeedProfile {
        header,
        profile_time: kongsberg_time(pdate, ptime.saturating_mul(1000)),
        depth_resolution_m: res,
        points,
    })
}

fn decode_r(header: AllHeader, b: &mut Cursor<'_>) -> Result<Runtime, FormatError> {
    let operator_station_status = b.u8("operator station status")?;
    let pu_status = b.u8("processing unit status")?;
    let bsp_status = b.u8("BSP status")?;
    let sonar_head_status = b.u8("sonar head or transceiver status")?;
    let mode = b.u8("mode")?;
    let filter_id = b.u8("filter identifier")?;
    let min_depth_m = f64::from(b.u16("minimum depth")?);
    let max_depth_m = f64::from(b.u16("maximum depth")?);
    let absorption_db_per_km = f64::from(b.u16("absorption coefficient")?) / 100.0;
    let tx_pulse_length_s = f64::from(b.u16("transmit pulse length")?) * 1e-6;
    let tx_beamwidth_deg = f64::from(b.u16("transmit beamwidth")?) / 10.0;
    let tx_power_db = b.i8("transmit power re maximum")?;
    let rx_beamwidth_deg = f64::from(b.u8("receive beamwidth")?) / 10.0;
    let rx_bandwidth_hz = f64::from(b.u8("receive bandwidth")?) * 50.0;
    let mode2 = b.u8("mode 2")?;
    let tvg_crossover_deg = b.u8("TVG law crossover angle")?;
    let sound_speed_source = b.u8("source of sound speed at transducer")?;
    let max_port_swath_m = b.u16("maximum port swath width")?;
    let beam_spacing = b.u8("beam spacing")?;
    let max_port_coverage_deg = b.u8("maximum port coverage")?;
    let stabilisation = b.u8("yaw and pitch stabilization mode")?;
    let max_starboard_coverage_deg = b.u8("maximum starboard coverage").ok();
    let max_starboard_swath_m = b.u16("maximum starboard swath width").ok();
    let tx_along_tilt_deg = b.i16("transmit along tilt").ok().map(|v| f64::from(v) / 10.0);
    let filter_id2 = b.u8("filter identifier 2").ok();
    Ok(Runtime {
        header,
        operator_station_status,
        pu_status,
        bsp_status,
        sonar_head_status,
        mode,
        filter_id,
        min_depth_m,
        max_depth_m,
        absorption_db_per_km,
        tx_pulse_length_s,
        tx_beamwidth_deg,
        tx_power_db,
        rx_beamwidth_deg,
        rx_bandwidth_hz,
        mode2,
        tvg_crossover_deg,
        sound_speed_source,
        max_port_swath_m,
        beam_spacing,
        max_port_coverage_deg,
        stabilisation,
        max_starboard_coverage_deg,
        max_starboard_swath_m,
        tx_along_tilt_deg,
        filter_id2,
    })
}

/// Streaming `.all` reader over any seekable byte source.
///
/// Datagrams are read one at a time into a reused buffer (no whole-file
/// buffering). Damaged datagrams are skipped with a [`Warning`]; a file
/// that ends mid-datagram ends the stream with a warning.
#[derive(Debug)]
pub struct AllReader<R> {
    frames: FrameReader<R, AllFraming>,
}

impl AllReader<BufReader<File>> {
    /// Opens a file with a 256 KiB buffered reader.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let f = File::open(path).map_err(|e| FormatError::io(path, 0, e))?;
        AllReader::new(BufReader::with_capacity(256 * 1024, f), path)
    }
}

impl<R: Read + Seek> AllReader<R> {
    /// Wraps a seekable source; `name` is used in errors. The byte order is
    /// detected from the first datagram (little-endian unless only the
    /// big-endian reading of its length makes sense).
    pub fn new(mut inner: R, name: impl AsRef<Path>) -> Result<Self, FormatError> {
        let name = name.as_ref();
        let mut head = [0u8; 8];
        let endian = match inner.read_exact(&mut head) {
            Ok(())
                if AllFraming::plausible(Endian::Little, &head).is_none()
                    && AllFraming::plausible(Endian::Big, &head).is_some() =>
            {
                Endian::Big
            }
            _ => Endian::Little,
        };
        let frames = FrameReader::new(inner, AllFraming { endian }, name)?;
        Ok(AllReader { frames })
    }

    /// True when the file is big-endian (old EM3000-era files).
    pub fn is_big_endian(&self) -> bool {
        self.frames.framing.endian == Endian::Big
    }

    /// The next framed and checksum-verified datagram as (offset, bytes from
    /// the length field to the checksum), or `None` at the end.
    pub fn next_raw(&mut self) -> Result<Option<(u64, &[u8])>, FormatError> {
        self.frames.next_datagram()
    }

    /// The next decoded datagram, or `None` at the end. A datagram whose body
    /// does not decode is skipped with a warning.
    pub fn next_datagram(&mut self) -> Result<Option<AllDatagram>, FormatError> {
        let endian = self.frames.framing.endian;
        loop {
            let res = match self.frames.next_datagram()? {
                None => return Ok(None),
                Some((offset, dgm)) => decode(dgm, offset, endian),
            };
            match res {
                Ok(d) => return Ok(Some(d)),
                Err(e) => {
                    let e = e.with_file(self.frames.file());
                    let off = e.offset().unwrap_or(0);
                    self.frames.warn(off, format!("{e}; datagram skipped"));
                }
            }
        }
    }

    /// Warnings collected so far (skipped bytes, bad checksums, truncation).
    pub fn warnings(&self) -> &[Warning] {
        self.frames.warnings()
    }

    /// Moves the collected warnings out.
    pub fn take_warnings(&mut self) -> Vec<Warning> {
        self.frames.take_warnings()
    }

    /// Size of the underlying stream in bytes.
    pub fn stream_len(&self) -> u64 {
        self.frames.len()
    }

    /// Largest buffer capacity used so far, bytes (never more than the stream size).
    pub fn buffer_capacity(&self) -> usize {
        self.frames.buffer_capacity()
    }

    /// File name given at construction.
    pub fn file(&self) -> &Path {
        self.frames.file()
    }
}

impl<R: Read + Seek> Iterator for AllReader<R> {
    type Item = Result<AllDatagram, FormatError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_datagram().transpose()
    }
}

/// Every decoded datagram of a `.all` file, grouped by type.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AllFile {
    /// File read.
    pub path: PathBuf,
    /// Raw range and angle 78 datagrams (one per RX head and ping).
    pub raw_range_angle: Vec<RawRangeAngle>,
    /// XYZ 88 datagrams.
    pub xyz: Vec<Xyz88>,
    /// Attitude datagrams, all sensors.
    pub attitude: Vec<Attitude>,
    /// Network attitude velocity datagrams.
    pub network_attitude: Vec<NetworkAttitude>,
    /// Positions.
    pub positions: Vec<Position>,
    /// Installation parameter datagrams (`I`, `i`, `r`).
    pub installation: Vec<Installation>,
    /// Sound speed profiles.
    pub sound_speed_profiles: Vec<SoundSpeedProfile>,
    /// Runtime parameters.
    pub runtime: Vec<Runtime>,
    /// Headers of the datagrams not decoded.
    pub other: Vec<AllHeader>,
    /// Datagram counts by type name (`"N"`, `"A"` …), sound datagrams only.
    pub counts: BTreeMap<String, u64>,
    /// What the reader skipped or recovered from.
    pub warnings: Vec<Warning>,
}

impl AllFile {
    /// Reads a whole file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let mut r = AllReader::open(path)?;
        let mut out = AllFile {
            path: path.to_path_buf(),
            ..AllFile::default()
        };
        while let Some(d) = r.next_datagram()? {
            out.push(d);
        }
        out.warnings = r.take_warnings();
        Ok(out)
    }

    /// Adds one datagram.
    pub fn push(&mut self, d: AllDatagram) {
        *self.counts.entry(d.header().type_name()).or_default() += 1;
        match d {
            AllDatagram::RawRangeAngle(x) => self.raw_range_angle.push(x),
            AllDatagram::Xyz(x) => self.xyz.push(x),
            AllDatagram::Attitude(x) => self.attitude.push(x),
            AllDatagram::NetworkAttitude(x) => self.network_attitude.push(x),
            AllDatagram::Position(x) => self.positions.push(x),
            AllDatagram::Installation(x) => self.installation.push(x),
            AllDatagram::SoundSpeedProfile(x) => self.sound_speed_profiles.push(x),
            AllDatagram::Runtime(x) => self.runtime.push(x),
            AllDatagram::Other(h) => self.other.push(h),
        }
    }

    /// The start-of-line installation parameters (`I`), else any.
    pub fn installation_parameters(&self) -> Option<&Installation> {
        self.installation
            .iter()
            .find(|i| i.header.datagram_type == types::INSTALLATION)
            .or_else(|| self.installation.first())
    }

    /// Sensor system descriptors of the `A` streams, in order of first appearance.
    pub fn attitude_descriptors(&self) -> Vec<u8> {
        let mut out = Vec::new();
        for a in &self.attitude {
            if !out.contains(&a.sensor_descriptor) {
                out.push(a.sensor_descriptor);
            }
        }
        out
    }

    /// The descriptor of the active motion sensor: the first stream whose
    /// descriptor says roll is used in real time, else the first stream.
    pub fn active_attitude_descriptor(&self) -> Option<u8> {
        let d = self.attitude_descriptors();
        d.iter()
            .copied()
            .find(|&x| SensorDescriptor(x).roll_active())
            .or_else(|| d.first().copied())
    }

    /// Time-sorted samples of the `A` stream with descriptor `descriptor`.
    pub fn attitude_stream(&self, descriptor: u8) -> Vec<AttitudeSample> {
        let mut v: Vec<AttitudeSample> = self
            .attitude
            .iter()
            .filter(|a| a.sensor_descriptor == descriptor)
            .flat_map(|a| a.samples.iter().copied())
            .collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }

    /// Time-sorted samples of the active motion sensor.
    pub fn active_attitude(&self) -> Vec<AttitudeSample> {
        self.active_attitude_descriptor()
            .map(|d| self.attitude_stream(d))
            .unwrap_or_default()
    }

    /// Time-sorted samples of the `n` (network attitude velocity) stream
    /// with sensor system descriptor `descriptor`.
    pub fn network_attitude_stream(&self, descriptor: u8) -> Vec<NetworkAttitudeSample> {
        let mut v: Vec<NetworkAttitudeSample> = self
            .network_attitude
            .iter()
            .filter(|a| a.sensor_descriptor == descriptor)
            .flat_map(|a| a.samples.iter().copied())
            .collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }

    /// `N` datagrams of ping `counter`, one per RX head.
    pub fn raw_range_angle_for_ping(&self, counter: u16) -> impl Iterator<Item = &RawRangeAngle> {
        self.raw_range_angle.iter().filter(move |n| n.header.counter == counter)
    }

    /// Distinct system serial numbers of the `N` datagrams (one per RX head).
    pub fn rx_serials(&self) -> Vec<u16> {
        let mut v: Vec<u16> = self.raw_range_angle.iter().map(|n| n.header.serial).collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_conversion() {
        assert_eq!(kongsberg_time(19700101, 0), 0.0);
        assert_eq!(kongsberg_time(20000301, 1500), 951_868_801.5);
        assert!(kongsberg_time(0, 0).is_nan());
    }

    #[test]
    fn installation_parsing() {
        let p = Installation::parse_text(
            "WLZ=-4.908,STC=3,S1X=0.377,S1Y=0.008,S1Z=0.426,S1H=180.52,R1S=2004,R2S=2031,junk,",
        );
        let i = Installation {
            header: AllHeader {
                offset: 0,
                length: 0,
                datagram_type: b'I',
                model: 2040,
                date: 0,
                time_ms: 0,
                counter: 0,
                serial: 0,
            },
            secondary_serial: 0,
            text: String::new(),
            params: p,
        };
        assert_eq!(i.waterline_m(), Some(-4.908));
        let s1 = i.array(1).expect("S1");
        assert_eq!(s1.heading_deg, 180.52);
        assert_eq!(s1.position_m.z, 0.426);
        assert_eq!(i.rx_array_for_serial(2031), Some(3));
        assert_eq!(i.rx_array_for_serial(2004), Some(2));
        assert_eq!(i.rx_array_for_serial(1), None);
    }

    /// A synthetic `A` datagram with two samples, framed and checksummed.
    fn synthetic_attitude() -> Vec<u8> {
        let mut body = Vec::new();
        body.push(STX);
        body.push(b'A');
        body.extend(2040u16.to_le_bytes());
        body.extend(20221109u32.to_le_bytes());
        body.extend(45_000_000u32.to_le_bytes());
        body.extend(7u16.to_le_bytes());
        body.extend(2004u16.to_le_bytes());
        body.extend(2u16.to_le_bytes());
        for (dt, roll) in [(0u16, 150i16), (10, -250)] {
            body.extend(dt.to_le_bytes());
            body.extend(0u16.to_le_bytes());
            body.extend(roll.to_le_bytes());
            body.extend((-30i16).to_le_bytes());
            body.extend(12i16.to_le_bytes());
            body.extend(18_052u16.to_le_bytes());
        }
        body.push(1); // sensor descriptor
        let sum = body[1..].iter().fold(0u16, |s, &b| s.wrapping_add(u16::from(b)));
        body.push(ETX);
        body.extend(sum.to_le_bytes());
        let mut out = (body.len() as u32).to_le_bytes().to_vec();
        out.extend(body);
        out
    }

    #[test]
    fn synthetic_attitude_roundtrip_and_damage() {
        let one = synthetic_attitude();
        let mut two = one.clone();
        two.extend(&one);
        let mut r = AllReader::new(std::io::Cursor::new(&two), "two").expect("reader");
        let d = r.next_datagram().expect("read").expect("datagram");
        let AllDatagram::Attitude(a) = d else {
            panic!("not attitude: {d:?}");
        };
        assert_eq!(a.samples.len(), 2);
        assert_eq!(a.samples[1].roll_deg, -2.5);
        assert_eq!(a.samples[0].heave_m, 0.12);
        assert_eq!(a.samples[0].heading_deg, 180.52);
        assert!((a.samples[1].time - a.samples[0].time - 0.01).abs() < 1e-6);
        assert_eq!(a.sensor_descriptor, 1);
        assert!(r.next_datagram().expect("read").is_some());
        assert!(r.next_datagram().expect("read").is_none());
        assert!(r.warnings().is_empty());

        // A damaged body byte: checksum mismatch, first datagram skipped.
        let mut bad = two.clone();
        bad[30] ^= 0x40;
        let mut r = AllReader::new(std::io::Cursor::new(&bad), "bad").expect("reader");
        let d = r.next_datagram().expect("read").expect("datagram");
        assert_eq!(d.header().offset, one.len() as u64);
        assert!(r.next_datagram().expect("read").is_none());
        assert_eq!(r.warnings().len(), 1);
        assert!(r.warnings()[0].message.contains("checksum"));

        // Cut mid-datagram: the first is kept, the stream ends with a warning.
        let cut = &two[..one.len() + 10];
        let mut r = AllReader::new(std::io::Cursor::new(cut), "cut").expect("reader");
        assert!(r.next_datagram().expect("read").is_some());
        assert!(r.next_datagram().expect("read").is_none());
        assert_eq!(r.warnings().len(), 1);
        assert!(r.warnings()[0].message.contains("mid-datagram"), "{:?}", r.warnings());
    }

    #[test]
    fn descriptor_bits() {
        assert!(SensorDescriptor(1).roll_active());
        assert!(!SensorDescriptor(30).roll_active());
        assert_eq!(SensorDescriptor(30).sensor_number(), 2);
    }
}
