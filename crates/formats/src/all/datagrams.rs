//! The typed `.all` datagrams: the common [`Header`], one struct per
//! decoded type and the [`Datagram`] enum of them.

use glam::DVec3;
use serde::Serialize;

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
pub struct Header {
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

impl Header {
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
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
    /// Sensor system descriptor byte.
    pub sensor_descriptor: u8,
    /// Samples.
    pub samples: Vec<NetworkAttitudeSample>,
}

/// Position (`P`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Position {
    /// Common header.
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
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
    pub header: Header,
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
pub enum Datagram {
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
    Other(Header),
}

impl Datagram {
    /// The common header.
    pub fn header(&self) -> &Header {
        match self {
            Datagram::RawRangeAngle(d) => &d.header,
            Datagram::Xyz(d) => &d.header,
            Datagram::Attitude(d) => &d.header,
            Datagram::NetworkAttitude(d) => &d.header,
            Datagram::Position(d) => &d.header,
            Datagram::Installation(d) => &d.header,
            Datagram::SoundSpeedProfile(d) => &d.header,
            Datagram::Runtime(d) => &d.header,
            Datagram::Other(h) => h,
        }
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
            header: Header {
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

    #[test]
    fn descriptor_bits() {
        assert!(SensorDescriptor(1).roll_active());
        assert!(!SensorDescriptor(30).roll_active());
        assert_eq!(SensorDescriptor(30).sensor_number(), 2);
    }
}
