//! Generic Sensor Format (GSF, Leidos/SAIC spec 98-16, versions 2.x–3.x).
//!
//! All numbers are big-endian. Every record is
//! `u32 data size | u32 id (bit 31: checksum present; bits 0–21: record type) |
//! [u32 checksum] | data`, the data padded to a multiple of four bytes.
//! [`Reader`] checks the size against the bytes left and the checksum when
//! present, skips damaged records with a [`Warning`](crate::Warning) and re-synchronises
//! after damaged framing.
//!
//! Swath bathymetry pings hold beam arrays as subrecords scaled by the
//! scale-factor subrecord (id 100); scale factors carry over from ping to
//! ping, so decoding is stateful ([`Decoder`]). Values are returned in
//! engineering units as GSF defines them: metres, seconds, degrees;
//! `value = raw / multiplier − offset`.
//!
//! Decoded: `HEADER`, `SWATH_BATHYMETRY_PING`, `SOUND_VELOCITY_PROFILE`,
//! `ATTITUDE`, `COMMENT`. Other records are framed, checked and counted.
//!
//! Layout: `datagrams.rs` holds the typed structs ([`RecordHeader`],
//! [`SwathPing`], [`Record`] …), `decode.rs` the framing rules and the
//! bytes-to-structs decoding ([`Decoder`]), `file.rs` a whole file grouped
//! by type ([`File`]). [`Reader`] is the crate's one [`DatagramReader`]
//! with the GSF [`Decoder`].

mod datagrams;
mod decode;
mod file;

use std::io::{Read, Seek};

use crate::FormatError;
use crate::reader::DatagramReader;

pub use datagrams::{
    Attitude, AttitudeSample, Comment, Record, RecordHeader, ScaleFactor, Svp, SwathPing, record_name, sensor_model,
};
pub use decode::Decoder;
pub use file::File;

/// GSF record type ids.
pub mod record {
    /// File header (version string).
    pub const HEADER: u32 = 1;
    /// Swath bathymetry ping.
    pub const SWATH_BATHYMETRY_PING: u32 = 2;
    /// Sound velocity profile.
    pub const SOUND_VELOCITY_PROFILE: u32 = 3;
    /// Processing parameters.
    pub const PROCESSING_PARAMETERS: u32 = 4;
    /// Sensor parameters.
    pub const SENSOR_PARAMETERS: u32 = 5;
    /// Comment.
    pub const COMMENT: u32 = 6;
    /// History.
    pub const HISTORY: u32 = 7;
    /// Navigation error (obsolete).
    pub const NAVIGATION_ERROR: u32 = 8;
    /// Swath bathymetry summary.
    pub const SWATH_BATHY_SUMMARY: u32 = 9;
    /// Single-beam ping.
    pub const SINGLE_BEAM_PING: u32 = 10;
    /// Horizontal/vertical navigation error.
    pub const HV_NAVIGATION_ERROR: u32 = 11;
    /// Attitude.
    pub const ATTITUDE: u32 = 12;
}

/// Swath bathymetry ping subrecord (beam array) ids.
pub mod subrecord {
    /// Depth, m.
    pub const DEPTH: u8 = 1;
    /// Across-track distance, m (positive starboard).
    pub const ACROSS_TRACK: u8 = 2;
    /// Along-track distance, m (positive forward).
    pub const ALONG_TRACK: u8 = 3;
    /// Two-way travel time, s.
    pub const TRAVEL_TIME: u8 = 4;
    /// Beam angle, degrees (across-track, re vertical).
    pub const BEAM_ANGLE: u8 = 5;
    /// Mean calibrated amplitude, dB.
    pub const MEAN_CAL_AMPLITUDE: u8 = 6;
    /// Mean relative amplitude.
    pub const MEAN_REL_AMPLITUDE: u8 = 7;
    /// Echo width.
    pub const ECHO_WIDTH: u8 = 8;
    /// Quality factor.
    pub const QUALITY_FACTOR: u8 = 9;
    /// Receive heave, m.
    pub const RECEIVE_HEAVE: u8 = 10;
    /// Nominal depth, m.
    pub const NOMINAL_DEPTH: u8 = 14;
    /// Quality flags (bit-packed, not decoded).
    pub const QUALITY_FLAGS: u8 = 15;
    /// Beam flags (one byte per beam, 0 = unflagged).
    pub const BEAM_FLAGS: u8 = 16;
    /// Signal to noise.
    pub const SIGNAL_TO_NOISE: u8 = 17;
    /// Beam angle forward, degrees.
    pub const BEAM_ANGLE_FORWARD: u8 = 18;
    /// Vertical error, m.
    pub const VERTICAL_ERROR: u8 = 19;
    /// Horizontal error, m.
    pub const HORIZONTAL_ERROR: u8 = 20;
    /// Intensity series (not decoded).
    pub const INTENSITY_SERIES: u8 = 21;
    /// Transmit sector number.
    pub const SECTOR_NUMBER: u8 = 22;
    /// Detection info.
    pub const DETECTION_INFO: u8 = 23;
    /// Incident beam adjustment, degrees.
    pub const INCIDENT_BEAM_ADJ: u8 = 24;
    /// System cleaning.
    pub const SYSTEM_CLEANING: u8 = 25;
    /// Doppler correction.
    pub const DOPPLER_CORRECTION: u8 = 26;
    /// Sonar vertical uncertainty.
    pub const SONAR_VERT_UNCERT: u8 = 27;
    /// Sonar horizontal uncertainty.
    pub const SONAR_HORZ_UNCERT: u8 = 28;
    /// Detection window.
    pub const DETECTION_WINDOW: u8 = 29;
    /// Mean absorption coefficient.
    pub const MEAN_ABS_COEF: u8 = 30;
    /// TVG, dB.
    pub const TVG: u8 = 31;
    /// Scale factors.
    pub const SCALE_FACTORS: u8 = 100;
}

/// Streaming GSF reader over any seekable byte source ([`DatagramReader`]
/// with the GSF [`Decoder`]).
pub type Reader<R> = DatagramReader<R, Decoder>;

impl<R: Read + Seek> Reader<R> {
    /// The next decoded record, or `None` at the end (GSF's name for
    /// [`DatagramReader::next_datagram`]). A record whose content does not
    /// decode is skipped with a warning.
    pub fn next_record(&mut self) -> Result<Option<Record>, FormatError> {
        self.next_datagram()
    }
}
