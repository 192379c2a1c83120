//! The typed GSF records: the [`RecordHeader`] framing every record, one
//! struct per decoded type and the [`Record`] enum of them.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{record, subrecord};

/// The sonar model a ping's sensor-specific subrecord id names, for the
/// Kongsberg ids of GSF's `gsf.h` (`GSF_SWATH_BATHY_SUBRECORD_EM710_SPECIFIC`
/// = 133 and its neighbours); `None` for the others.
pub fn sensor_model(sensor_id: u8) -> Option<&'static str> {
    match sensor_id {
        133 => Some("EM710"),
        134 => Some("EM302"),
        135 => Some("EM122"),
        149 => Some("EM2040"),
        _ => None,
    }
}

/// Name of a record type as in the GSF specification, e.g. `"ATTITUDE"`.
pub fn record_name(id: u32) -> String {
    match id {
        record::HEADER => "HEADER".into(),
        record::SWATH_BATHYMETRY_PING => "SWATH_BATHYMETRY_PING".into(),
        record::SOUND_VELOCITY_PROFILE => "SOUND_VELOCITY_PROFILE".into(),
        record::PROCESSING_PARAMETERS => "PROCESSING_PARAMETERS".into(),
        record::SENSOR_PARAMETERS => "SENSOR_PARAMETERS".into(),
        record::COMMENT => "COMMENT".into(),
        record::HISTORY => "HISTORY".into(),
        record::NAVIGATION_ERROR => "NAVIGATION_ERROR".into(),
        record::SWATH_BATHY_SUMMARY => "SWATH_BATHY_SUMMARY".into(),
        record::SINGLE_BEAM_PING => "SINGLE_BEAM_PING".into(),
        record::HV_NAVIGATION_ERROR => "HV_NAVIGATION_ERROR".into(),
        record::ATTITUDE => "ATTITUDE".into(),
        other => format!("RECORD_{other}"),
    }
}

/// The framing of one GSF record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RecordHeader {
    /// Byte offset of the record in the file.
    pub offset: u64,
    /// Data size in bytes (padding included, checksum excluded).
    pub data_size: u32,
    /// Record type id (see [`record`]).
    pub record_id: u32,
    /// A checksum was stored.
    pub has_checksum: bool,
}

impl RecordHeader {
    /// Record type name, e.g. `"SWATH_BATHYMETRY_PING"`.
    pub fn name(&self) -> String {
        record_name(self.record_id)
    }
}

/// Scale factor of one beam array.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScaleFactor {
    /// Compression flag byte (high nibble field size, low nibble compression).
    pub compression_flag: u8,
    /// Multiplier.
    pub multiplier: f64,
    /// Offset.
    pub offset: f64,
}

/// A swath bathymetry ping.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SwathPing {
    /// Record framing.
    pub record: RecordHeader,
    /// Ping time, s since epoch.
    pub time: f64,
    /// Latitude, degrees.
    pub latitude_deg: f64,
    /// Longitude, degrees.
    pub longitude_deg: f64,
    /// Number of beams.
    pub number_beams: u16,
    /// Centre beam index.
    pub center_beam: u16,
    /// Ping flags (bit 0: ignore ping).
    pub ping_flags: u16,
    /// Tide corrector, m.
    pub tide_corrector_m: f64,
    /// Depth corrector, m.
    pub depth_corrector_m: f64,
    /// Heading, degrees.
    pub heading_deg: f64,
    /// Pitch, degrees.
    pub pitch_deg: f64,
    /// Roll, degrees.
    pub roll_deg: f64,
    /// Heave, m.
    pub heave_m: f64,
    /// Course, degrees.
    pub course_deg: f64,
    /// Speed, knots.
    pub speed_knots: f64,
    /// Ellipsoid height, m (GSF 3.x).
    pub height_m: Option<f64>,
    /// Ellipsoid/datum separation, m (GSF 3.x).
    pub sep_m: Option<f64>,
    /// GPS tide corrector, m (GSF 3.x).
    pub gps_tide_corrector_m: Option<f64>,
    /// Scaled beam arrays by subrecord id (see [`subrecord`]), one value per beam.
    pub arrays: BTreeMap<u8, Vec<f64>>,
    /// Beam flags, one per beam (0 = unflagged).
    pub beam_flags: Option<Vec<u8>>,
    /// Sensor-specific subrecord id, if any (content not decoded).
    pub sensor_id: Option<u8>,
}

impl SwathPing {
    /// Beam array `id`.
    pub fn array(&self, id: u8) -> Option<&[f64]> {
        self.arrays.get(&id).map(Vec::as_slice)
    }
    /// Depths, m.
    pub fn depth(&self) -> Option<&[f64]> {
        self.array(subrecord::DEPTH)
    }
    /// Across-track distances, m.
    pub fn across_track(&self) -> Option<&[f64]> {
        self.array(subrecord::ACROSS_TRACK)
    }
    /// Along-track distances, m.
    pub fn along_track(&self) -> Option<&[f64]> {
        self.array(subrecord::ALONG_TRACK)
    }
    /// Two-way travel times, s.
    pub fn travel_time(&self) -> Option<&[f64]> {
        self.array(subrecord::TRAVEL_TIME)
    }
    /// Across-track beam angles, degrees.
    pub fn beam_angle(&self) -> Option<&[f64]> {
        self.array(subrecord::BEAM_ANGLE)
    }
    /// Forward beam angles, degrees.
    pub fn beam_angle_forward(&self) -> Option<&[f64]> {
        self.array(subrecord::BEAM_ANGLE_FORWARD)
    }
    /// Transmit sector numbers.
    pub fn sector_number(&self) -> Option<&[f64]> {
        self.array(subrecord::SECTOR_NUMBER)
    }
    /// Beam `i` is unflagged (no beam flags, or flag 0).
    pub fn is_unflagged(&self, i: usize) -> bool {
        self.beam_flags.as_ref().is_none_or(|f| f.get(i).copied() == Some(0))
    }
}

/// One attitude sample; `None` where the file holds the null value
/// (99.0 for pitch, roll and heave; 361.0 and above for heading).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AttitudeSample {
    /// Sample time, s since epoch.
    pub time: f64,
    /// Pitch, degrees.
    pub pitch_deg: Option<f64>,
    /// Roll, degrees.
    pub roll_deg: Option<f64>,
    /// Heave, m.
    pub heave_m: Option<f64>,
    /// Heading, degrees.
    pub heading_deg: Option<f64>,
}

impl AttitudeSample {
    /// Any field holds the null value.
    pub fn has_null(&self) -> bool {
        self.pitch_deg.is_none() || self.roll_deg.is_none() || self.heave_m.is_none() || self.heading_deg.is_none()
    }
}

/// An `ATTITUDE` record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attitude {
    /// Record framing.
    pub record: RecordHeader,
    /// Base time, s since epoch.
    pub base_time: f64,
    /// Samples.
    pub samples: Vec<AttitudeSample>,
}

/// A `SOUND_VELOCITY_PROFILE` record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Svp {
    /// Record framing.
    pub record: RecordHeader,
    /// Observation time, s since epoch.
    pub observation_time: f64,
    /// Time the profile was applied, s since epoch.
    pub application_time: f64,
    /// Latitude, degrees.
    pub latitude_deg: f64,
    /// Longitude, degrees.
    pub longitude_deg: f64,
    /// (depth m, sound speed m/s) pairs.
    pub points: Vec<(f64, f64)>,
}

/// A `COMMENT` record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comment {
    /// Record framing.
    pub record: RecordHeader,
    /// Comment time, s since epoch.
    pub time: f64,
    /// Text.
    pub text: String,
}

/// A decoded GSF record.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub enum Record {
    /// `HEADER`: the version string, e.g. `"GSF-v03.06"`.
    Header(RecordHeader, String),
    /// `SWATH_BATHYMETRY_PING`.
    Ping(Box<SwathPing>),
    /// `ATTITUDE`.
    Attitude(Attitude),
    /// `SOUND_VELOCITY_PROFILE`.
    Svp(Svp),
    /// `COMMENT`.
    Comment(Comment),
    /// Any other record: framed and checked, not decoded.
    Other(RecordHeader),
}

impl Record {
    /// The record framing.
    pub fn header(&self) -> &RecordHeader {
        match self {
            Record::Header(h, _) => h,
            Record::Ping(p) => &p.record,
            Record::Attitude(a) => &a.record,
            Record::Svp(s) => &s.record,
            Record::Comment(c) => &c.record,
            Record::Other(h) => h,
        }
    }
}
