//! The typed XTF structs: the [`FileHeader`] with its [`ChannelInfo`]s,
//! the 14-byte [`PacketHeader`] every packet starts with, attitude (3),
//! raw position (107), navigation (42), gyro (84), the 256-byte ping header
//! (`XTFPINGHEADER`) in front of the R2Sonic bathymetry of types 65 and 68
//! ([`Bathy`]), and the [`Packet`] enum of them.
//!
//! Offsets and sign conventions follow the Triton "eXtended Triton Format
//! (XTF)" description, revision X41: pitch positive **nose up**, roll
//! positive **to starboard** (starboard down), heave positive **up**
//! (Isis reverses an MRU's down-positive heave before storing it), yaw
//! positive turning right, heading in degrees from north. Times are
//! seconds since 1970-01-01 from the packet's own date fields.

use serde::Serialize;

use super::bth0::Bth0;
use super::{CHANNELS_IN_HEADER, CHANNELS_PER_BLOCK, FILE_HEADER_LEN};

/// The XTF constant name of a header type without its `XTF_HEADER_`
/// prefix, e.g. `"ATTITUDE"`, or `"UNKNOWN"`.
pub fn header_type_name(t: u8) -> &'static str {
    match t {
        0 => "SONAR",
        1 => "NOTES",
        2 => "BATHY",
        3 => "ATTITUDE",
        4 => "FORWARD",
        5 => "ELAC",
        6 => "RAW_SERIAL",
        7 => "EMBED_HEAD",
        8 => "HIDDEN_SONAR",
        9 => "SEAVIEW_PROCESSED_BATHY",
        10 => "SEAVIEW_DEPTHS",
        11 => "RSVD_HIGHSPEED_SENSOR",
        12 => "ECHOSTRENGTH",
        13 => "GEOREC",
        14 => "KLEIN_RAW_BATHY",
        15 => "HIGHSPEED_SENSOR2",
        16 => "ELAC_XSE",
        17 => "BATHY_XYZA",
        18 => "K5000_BATHY_IQ",
        19 => "BATHY_SNIPPET",
        20 => "GPS",
        21 => "STAT",
        22 => "SINGLEBEAM",
        23 => "GYRO",
        24 => "TRACKPOINT",
        25 => "MULTIBEAM",
        26 => "Q_SINGLEBEAM",
        27 => "Q_MULTITX",
        28 => "Q_MULTIBEAM",
        42 => "NAVIGATION",
        50 => "TIME",
        60 => "BENTHOS_CAATI_SARA",
        61 => "7125",
        62 => "7125_SNIPPET",
        65 => "QINSY_R2SONIC_BATHY",
        66 => "QINSY_R2SONIC_FTS",
        68 => "R2SONIC_BATHY",
        69 => "R2SONIC_FTS",
        70 => "CODA_ECHOSCOPE_DATA",
        71 => "CODA_ECHOSCOPE_CONFIG",
        72 => "CODA_ECHOSCOPE_IMAGE",
        73 => "EDGETECH_4600",
        78 => "RESON_7018_WATERCOLUMN",
        84 => "SOURCETIME_GYRO",
        100 => "POSITION",
        102 => "BATHY_PROC",
        103 => "ATTITUDE_PROC",
        104 => "SINGLEBEAM_PROC",
        105 => "AUX_PROC",
        106 => "KLEIN3000_DATA_PAGE",
        107 => "POS_RAW_NAVIGATION",
        108 => "KLEINV4_DATA_PAGE",
        200 => "USERDEFINED",
        _ => "UNKNOWN",
    }
}

/// The 14-byte header of every XTF packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PacketHeader {
    /// Byte offset of the packet (of its magic number) in the file.
    pub offset: u64,
    /// `HeaderType` (see [`super::header_type`]).
    pub header_type: u8,
    /// `SubChannelNumber` (byte 3): for bathymetry the head; a serial port
    /// for raw serial packets; reserved in types 42 and 84.
    pub sub_channel_number: u8,
    /// `NumChansToFollow` (bytes 4–5).
    pub num_chans_to_follow: u16,
    /// `NumBytesThisRecord`: the whole packet, this header and any padding
    /// to a multiple of 64 bytes included.
    pub num_bytes_this_record: u32,
}

impl PacketHeader {
    /// The XTF constant name of the packet type, e.g. `"ATTITUDE"`.
    pub fn type_name(&self) -> &'static str {
        header_type_name(self.header_type)
    }
}

/// An attitude packet (type 3, `XTFATTITUDEDATA`, 64 bytes): one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Attitude {
    /// Packet header.
    pub header: PacketHeader,
    /// Sample time from the date fields (`Year` … `Milliseconds`), s since
    /// 1970-01-01 (millisecond resolution).
    pub time: f64,
    /// `SourceEpoch + EpochMicroseconds × 10⁻⁶`, s since 1970-01-01, when
    /// `SourceEpoch` is not zero (QINSy leaves it zero).
    pub source_time: Option<f64>,
    /// `Pitch`, degrees, positive nose up.
    pub pitch_deg: f64,
    /// `Roll`, degrees, positive roll to starboard (starboard down).
    pub roll_deg: f64,
    /// `Heave`, m, positive up.
    pub heave_m: f64,
    /// `Yaw`, degrees, positive turning right (QINSy writes 0).
    pub yaw_deg: f64,
    /// `Heading`, degrees from north, as the MRU reports it.
    pub heading_deg: f64,
    /// `TimeTag`: system time reference, ms (matches the ping header's
    /// `AttitudeTimeTag`).
    pub time_tag_ms: u32,
}

/// A raw position packet (type 107, `XTFPOSRAWNAVIGATION`, 64 bytes).
///
/// Coordinates are as the navigation source gave them: with the file
/// header's `NavUnits` = 3 (the sample file) `raw_y` is latitude and
/// `raw_x` longitude in degrees; with `NavUnits` = 0 northing and easting
/// in metres. The datum is not recorded per packet (the file header names
/// a spheroid, e.g. `"GRS 1980"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RawPosition {
    /// Packet header.
    pub header: PacketHeader,
    /// Fix time from the date fields and `MicroSeconds` (which holds tenths
    /// of milliseconds, 0–9999), s since 1970-01-01.
    pub time: f64,
    /// `RawYcoordinate`: latitude, degrees (or northing, m).
    pub raw_y: f64,
    /// `RawXcoordinate`: longitude, degrees (or easting, m).
    pub raw_x: f64,
    /// `RawAltitude`, m (can hold an RTK altitude).
    pub raw_altitude_m: f64,
    /// `Pitch`, degrees, positive nose up.
    pub pitch_deg: f64,
    /// `Roll`, degrees, positive roll to starboard.
    pub roll_deg: f64,
    /// `Heave`, m, positive up.
    pub heave_m: f64,
    /// `Heading`, degrees.
    pub heading_deg: f64,
}

/// A navigation packet (type 42, `XTFHEADERNAVIGATION`, 64 bytes), decoded
/// as the XTF description defines it (no sample file holds one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Navigation {
    /// Packet header.
    pub header: PacketHeader,
    /// Source time from the date fields and `Microseconds`, s since 1970-01-01.
    pub time: f64,
    /// `SourceEpoch + Microseconds × 10⁻⁶` when `SourceEpoch` is not zero.
    pub source_time: Option<f64>,
    /// `TimeTag`: system reference time, ms.
    pub time_tag_ms: u32,
    /// `RawYCoordinate`: latitude, degrees (or northing, m; see `NavUnits`).
    pub raw_y: f64,
    /// `RawXCoordinate`: longitude, degrees (or easting, m).
    pub raw_x: f64,
    /// `RawAltitude`, m.
    pub raw_altitude_m: f64,
    /// `TimeFlag`: 0 only the receive time is valid, 1 only the source
    /// time, 3 both.
    pub time_flag: u8,
}

/// A source-time gyro packet (type 84, `XTFHEADERGYRO`, 64 bytes), decoded
/// as the XTF description defines it (no sample file holds one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gyro {
    /// Packet header.
    pub header: PacketHeader,
    /// Source time from the date fields and `Microseconds`, s since 1970-01-01.
    pub time: f64,
    /// `SourceEpoch + Microseconds × 10⁻⁶` when `SourceEpoch` is not zero.
    pub source_time: Option<f64>,
    /// `TimeTag`: system reference time, ms.
    pub time_tag_ms: u32,
    /// `Gyro`: raw heading, degrees (0–360).
    pub gyro_deg: f64,
    /// `TimeFlag`: 0 only the receive time is valid, 1 only the source
    /// time, 3 both.
    pub time_flag: u8,
}

/// The fields of the 256-byte `XTFPINGHEADER` (a subset: time, counters,
/// sound velocity, navigation and the attitude closest to the ping). For
/// multibeam work prefer the attitude packets: these values are the ones
/// received closest in time to the ping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PingHeader {
    /// Ping time from the date fields and `HSeconds` (hundredths), s since
    /// 1970-01-01. In the sample file it is the BTH0 H0 time truncated to
    /// 10 ms (0–9.5 ms earlier).
    pub time: f64,
    /// `JulianDay`: day of the year.
    pub julian_day: u16,
    /// `EventNumber`.
    pub event_number: u32,
    /// `PingNumber` (equals the H0 ping number in the sample file).
    pub ping_number: u32,
    /// `SoundVelocity` as stored, m/s: XTF writers store **half** the sound
    /// speed (one-way, 757.5 in the sample file where H0 says 1515).
    pub sound_velocity_mps: f64,
    /// `OceanTide`, m.
    pub ocean_tide_m: f64,
    /// `ComputedSoundVelocity`, m/s.
    pub computed_sound_velocity_mps: f64,
    /// `WaterTemperature`, °C.
    pub water_temperature_c: f64,
    /// `ShipSpeed`, knots.
    pub ship_speed_knots: f64,
    /// `ShipGyro`, degrees.
    pub ship_gyro_deg: f64,
    /// `ShipYcoordinate`: latitude, degrees (or northing, m).
    pub ship_y: f64,
    /// `ShipXcoordinate`: longitude, degrees (or easting, m).
    pub ship_x: f64,
    /// `SensorYcoordinate`: latitude, degrees (or northing, m).
    pub sensor_y: f64,
    /// `SensorXcoordinate`: longitude, degrees (or easting, m).
    pub sensor_x: f64,
    /// `SensorDepth`, m below the surface (positive down).
    pub sensor_depth_m: f64,
    /// `SensorPrimaryAltitude`, m above the seabed.
    pub sensor_primary_altitude_m: f64,
    /// `SensorPitch`, degrees, positive nose up.
    pub sensor_pitch_deg: f64,
    /// `SensorRoll`, degrees, positive roll to starboard.
    pub sensor_roll_deg: f64,
    /// `SensorHeading`, degrees.
    pub sensor_heading_deg: f64,
    /// `Heave`, m, positive up.
    pub heave_m: f64,
    /// `Yaw`, degrees, positive turning right.
    pub yaw_deg: f64,
    /// `AttitudeTimeTag`, ms (the time tag of the attitude packets).
    pub attitude_time_tag_ms: u32,
    /// `NavFixMilliseconds`: millisecond clock when the fix arrived.
    pub nav_fix_milliseconds: u32,
}

/// One channel description (`CHANINFO`, 128 bytes) of the file header.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// `TypeOfChannel`: 0 subbottom, 1 port, 2 starboard, 3 bathymetry.
    pub type_of_channel: u8,
    /// `SubChannelNumber`.
    pub sub_channel_number: u8,
    /// `CorrectionFlags`: 1 slant range, 2 ground range.
    pub correction_flags: u16,
    /// `UniPolar`: 0 polar, 1 unipolar.
    pub uni_polar: u16,
    /// `BytesPerSample`.
    pub bytes_per_sample: u16,
    /// `Reserved` (formerly samples per channel).
    pub reserved: u32,
    /// `ChannelName`, e.g. `"BATHY"`.
    pub channel_name: String,
    /// `VoltScale`, V.
    pub volt_scale_v: f64,
    /// `Frequency`: centre transmit frequency.
    pub frequency: f64,
    /// `HorizBeamAngle`, degrees.
    pub horiz_beam_angle_deg: f64,
    /// `TiltAngle`, degrees.
    pub tilt_angle_deg: f64,
    /// `BeamWidth`: 3 dB beam width, degrees.
    pub beam_width_deg: f64,
    /// `OffsetX`, m, positive to starboard.
    pub offset_x_m: f64,
    /// `OffsetY`, m, positive forward.
    pub offset_y_m: f64,
    /// `OffsetZ`, m, positive down.
    pub offset_z_m: f64,
    /// `OffsetYaw`, degrees, positive turning right (about 180 when the
    /// sensor is mounted facing backwards).
    pub offset_yaw_deg: f64,
    /// `OffsetPitch`, degrees, positive nose up.
    pub offset_pitch_deg: f64,
    /// `OffsetRoll`, degrees, positive leaning to starboard.
    pub offset_roll_deg: f64,
    /// `BeamsPerArray` (forward look only).
    pub beams_per_array: u16,
    /// `SampleFormat`.
    pub sample_format: u8,
}

/// The XTF file header (`XTFFILEHEADER`).
///
/// Offsets: X positive to starboard, Y positive forward, Z positive down
/// (m); yaw positive turning right, pitch positive nose up, roll positive
/// leaning to starboard (degrees). In the sample QINSy file the
/// navigation and MRU offsets are all zero and the sonar's offsets and
/// mount angles are in the bathymetry [`ChannelInfo`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FileHeader {
    /// `FileFormat`: 123 (0x7B).
    pub file_format: u8,
    /// `SystemType` (the description says 1; QINSy writes 202).
    pub system_type: u8,
    /// `RecordingProgramName`, e.g. `"QINSy"`.
    pub recording_program_name: String,
    /// `RecordingProgramVersion`, e.g. `"223"`.
    pub recording_program_version: String,
    /// `SonarName`.
    pub sonar_name: String,
    /// `SonarType`, e.g. 53 = R2Sonic QINSy (see [`FileHeader::sonar_type_name`]).
    pub sonar_type: u16,
    /// `NoteString`.
    pub note: String,
    /// `ThisFileName`.
    pub this_file_name: String,
    /// `NavUnits`: 0 metres (e.g. UTM), 3 latitude/longitude in degrees.
    pub nav_units: u16,
    /// `NumberOfSonarChannels`.
    pub number_of_sonar_channels: u16,
    /// `NumberOfBathymetryChannels`.
    pub number_of_bathymetry_channels: u16,
    /// `NumberOfSnippetChannels`.
    pub number_of_snippet_channels: u8,
    /// `NumberOfForwardLookArrays`.
    pub number_of_forward_look_arrays: u8,
    /// `NumberOfEchoStrengthChannels`.
    pub number_of_echo_strength_channels: u16,
    /// `NumberOfInterferometryChannels`.
    pub number_of_interferometry_channels: u8,
    /// `ReferencePointHeight`: height of the reference point above the
    /// water line, m.
    pub reference_point_height_m: f64,
    /// `ProjectionType` (unused by the description; QINSy writes e.g. `"Lambert 2"`).
    pub projection_type: String,
    /// `SpheriodType` (unused by the description; QINSy writes e.g. `"GRS 1980"`).
    pub spheroid_type: String,
    /// `NavigationLatency`, ms (subtracted from navigation times).
    pub navigation_latency_ms: i32,
    /// `OriginY` (unused).
    pub origin_y: f64,
    /// `OriginX` (unused).
    pub origin_x: f64,
    /// `NavOffsetY`, m, positive forward.
    pub nav_offset_y_m: f64,
    /// `NavOffsetX`, m, positive to starboard.
    pub nav_offset_x_m: f64,
    /// `NavOffsetZ`, m, positive down.
    pub nav_offset_z_m: f64,
    /// `NavOffsetYaw`, degrees, positive turning right.
    pub nav_offset_yaw_deg: f64,
    /// `MRUOffsetY`, m, positive forward.
    pub mru_offset_y_m: f64,
    /// `MRUOffsetX`, m, positive to starboard.
    pub mru_offset_x_m: f64,
    /// `MRUOffsetZ`, m, positive down.
    pub mru_offset_z_m: f64,
    /// `MRUOffsetYaw`, degrees, positive turning right.
    pub mru_offset_yaw_deg: f64,
    /// `MRUOffsetPitch`, degrees, positive nose up.
    pub mru_offset_pitch_deg: f64,
    /// `MRUOffsetRoll`, degrees, positive leaning to starboard.
    pub mru_offset_roll_deg: f64,
    /// The channel descriptions the header holds, one per channel (at most
    /// the bytes present).
    pub channels: Vec<ChannelInfo>,
    /// Bytes of the header: 1024, plus 1024 per extra block of channel
    /// descriptions.
    pub header_len: u64,
}

impl FileHeader {
    /// Channels the counts add up to (sonar, bathymetry, snippet, echo
    /// strength and interferometry): the number of channel descriptions.
    pub fn total_channels(&self) -> usize {
        usize::from(self.number_of_sonar_channels)
            + usize::from(self.number_of_bathymetry_channels)
            + usize::from(self.number_of_snippet_channels)
            + usize::from(self.number_of_echo_strength_channels)
            + usize::from(self.number_of_interferometry_channels)
    }

    /// Bytes the header takes for [`FileHeader::total_channels`] channels.
    pub fn claimed_len(&self) -> u64 {
        let extra = self.total_channels().saturating_sub(CHANNELS_IN_HEADER);
        (FILE_HEADER_LEN * (1 + extra.div_ceil(CHANNELS_PER_BLOCK))) as u64
    }

    /// The first bathymetry channel description (`TypeOfChannel` = 3).
    pub fn bathymetry_channel(&self) -> Option<&ChannelInfo> {
        self.channels.iter().find(|c| c.type_of_channel == 3)
    }

    /// The name of [`FileHeader::sonar_type`] in the XTF description, e.g.
    /// `"R2Sonic QINSy"`, where it names one.
    pub fn sonar_type_name(&self) -> Option<&'static str> {
        Some(match self.sonar_type {
            0 => "none",
            15 => "Reson SeaBat 8101",
            31 => "Simrad EM2000/EM3000",
            45 => "none (multibeam)",
            46 => "Reson 7125",
            49 => "QINSy",
            52 => "SwathPlus bathy",
            53 => "R2Sonic QINSy",
            54 => "converted SwathPlus bathy",
            55 => "R2Sonic Triton",
            59 => "EM2040",
            _ => return None,
        })
    }
}

/// A decoded bathymetry packet (types 65 and 68): ping header and `BTH0`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bathy {
    /// Packet header (`sub_channel_number`: the head).
    pub header: PacketHeader,
    /// The 256-byte XTF ping header.
    pub ping: PingHeader,
    /// The R2Sonic record.
    pub bth0: Bth0,
}

/// A decoded XTF packet.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub enum Packet {
    /// Type 3.
    Attitude(Attitude),
    /// Type 107.
    RawPosition(RawPosition),
    /// Type 42.
    Navigation(Navigation),
    /// Type 84.
    Gyro(Gyro),
    /// Types 65 (QINSy) and 68 (Triton): R2Sonic `BTH0` bathymetry.
    Bathy(Box<Bathy>),
    /// Any other packet: framed, not decoded.
    Other(PacketHeader),
}

impl Packet {
    /// The packet header.
    pub fn header(&self) -> &PacketHeader {
        match self {
            Packet::Attitude(a) => &a.header,
            Packet::RawPosition(p) => &p.header,
            Packet::Navigation(n) => &n.header,
            Packet::Gyro(g) => &g.header,
            Packet::Bathy(b) => &b.header,
            Packet::Other(h) => h,
        }
    }
}
