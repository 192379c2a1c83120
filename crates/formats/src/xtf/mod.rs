//! eXtended Triton Format (XTF, Triton Imaging, description revision X41)
//! with the R2Sonic bathymetry QINSy records in it.
//!
//! An XTF file is a 1024-byte file header ([`FileHeader`]: program,
//! sonar type, navigation units, installation offsets and up to six
//! channel descriptions; it grows by 1024-byte blocks of eight more channel
//! descriptions when the file has more than six channels) followed by
//! packets. Every packet starts with the little-endian header
//! `u16 0xFACE | u8 HeaderType | u8 SubChannelNumber | u16 NumChansToFollow |
//! u16 Reserved[2] | u32 NumBytesThisRecord`, the length counting the whole
//! packet. [`XtfReader`] decodes the file header once, then frames the
//! packets after it, skips damaged packets with a [`Warning`] and
//! re-synchronises on the magic number after damaged framing.
//!
//! Decoded: attitude (3, [`Attitude`]), raw position (107,
//! [`RawPosition`]), navigation (42, [`Navigation`]), source-time gyro (84,
//! [`Gyro`]) and the R2Sonic bathymetry of QINSy (65) and Triton (68): a
//! 256-byte ping header ([`PingHeader`]) and R2Sonic's big-endian `BTH0`
//! record ([`bth0::Bth0`]). Other packets are framed and counted.
//!
//! Units are those of the file, named by suffix: XTF degrees and metres
//! (little-endian), R2Sonic seconds and radians (big-endian `BTH0`).
//!
//! # Conventions (XTF description)
//!
//! * Attitude: pitch positive nose up, roll positive to starboard
//!   (starboard down), heave positive up, yaw positive turning right,
//!   heading in degrees.
//! * Installation offsets ([`FileHeader`], [`ChannelInfo`]): **X positive
//!   to starboard, Y positive forward, Z positive down**, metres; yaw
//!   positive turning right, pitch positive nose up, roll positive to
//!   starboard, degrees. (wobble's vessel frame is x forward, y starboard:
//!   swap X and Y.)
//! * BTH0 angles: radians from the receive array's centreline, negative to
//!   port, positive to starboard; two-way travel times in seconds.

pub mod bth0;
mod packets;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::cursor::{Cursor, Endian};
use crate::framing::{FrameReader, Framing, Verdict};
use crate::{FormatError, Warning};

pub use bth0::{Bth0, decode_bth0};
pub use packets::{
    Attitude, Gyro, Navigation, PACKET_HEADER_LEN, PING_HEADER_LEN, PacketHeader, PingHeader, RawPosition,
};

/// The packet magic number `0xFACE` (stored little-endian: `CE FA`).
pub const MAGIC: u16 = 0xFACE;
/// The file header's first byte, `FileFormat` = 123.
pub const FILE_FORMAT: u8 = 0x7B;
/// Bytes of the file header (and of each extra block of channel descriptions).
pub const FILE_HEADER_LEN: usize = 1024;
/// Bytes of one channel description (`CHANINFO`).
pub const CHANINFO_LEN: usize = 128;
/// Channel descriptions in the first 1024 bytes.
const CHANNELS_IN_HEADER: usize = 6;
/// Channel descriptions per extra 1024-byte block.
const CHANNELS_PER_BLOCK: usize = 8;

/// XTF `HeaderType` values (the XTF description's `XTF_HEADER_…` names).
pub mod header_type {
    /// Sidescan sonar ping.
    pub const SONAR: u8 = 0;
    /// Annotation (notes), 256 bytes.
    pub const NOTES: u8 = 1;
    /// Bathymetry ping.
    pub const BATHY: u8 = 2;
    /// Attitude, 64 bytes.
    pub const ATTITUDE: u8 = 3;
    /// Raw serial data.
    pub const RAW_SERIAL: u8 = 6;
    /// Source time-stamped navigation, 64 bytes.
    pub const NAVIGATION: u8 = 42;
    /// QINSy R2Sonic bathymetry (ping header + `BTH0`).
    pub const QINSY_R2SONIC_BATHY: u8 = 65;
    /// QINSy R2Sonic footprint time series (snippets).
    pub const QINSY_R2SONIC_FTS: u8 = 66;
    /// Triton R2Sonic bathymetry (ping header + `BTH0`).
    pub const R2SONIC_BATHY: u8 = 68;
    /// Triton R2Sonic footprint time series.
    pub const R2SONIC_FTS: u8 = 69;
    /// Source time-stamped gyro, 64 bytes.
    pub const SOURCETIME_GYRO: u8 = 84;
    /// Raw position (`XTFPOSRAWNAVIGATION`), 64 bytes.
    pub const POS_RAW_NAVIGATION: u8 = 107;
}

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

/// Size the XTF description fixes for a packet type, if it fixes one.
fn fixed_size(t: u8) -> Option<u32> {
    match t {
        header_type::ATTITUDE
        | header_type::NAVIGATION
        | header_type::SOURCETIME_GYRO
        | header_type::POS_RAW_NAVIGATION => Some(64),
        header_type::NOTES => Some(256),
        _ => None,
    }
}

fn label(t: u8) -> &'static str {
    match t {
        header_type::ATTITUDE => "XTF attitude (3)",
        header_type::POS_RAW_NAVIGATION => "XTF raw position (107)",
        header_type::NAVIGATION => "XTF navigation (42)",
        header_type::SOURCETIME_GYRO => "XTF gyro (84)",
        header_type::QINSY_R2SONIC_BATHY => "XTF QINSy R2Sonic bathymetry (65)",
        header_type::R2SONIC_BATHY => "XTF R2Sonic bathymetry (68)",
        _ => "XTF packet",
    }
}

fn text(raw: &[u8]) -> String {
    let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
    String::from_utf8_lossy(raw.get(..end).unwrap_or(raw))
        .trim()
        .to_string()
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

fn channel_info(c: &mut Cursor<'_>) -> Result<ChannelInfo, FormatError> {
    let f = |c: &mut Cursor<'_>, field| c.f32(field).map(f64::from);
    let ch = ChannelInfo {
        type_of_channel: c.u8("TypeOfChannel")?,
        sub_channel_number: c.u8("SubChannelNumber")?,
        correction_flags: c.u16("CorrectionFlags")?,
        uni_polar: c.u16("UniPolar")?,
        bytes_per_sample: c.u16("BytesPerSample")?,
        reserved: c.u32("Reserved")?,
        channel_name: text(c.bytes(16, "ChannelName")?),
        volt_scale_v: f(c, "VoltScale")?,
        frequency: f(c, "Frequency")?,
        horiz_beam_angle_deg: f(c, "HorizBeamAngle")?,
        tilt_angle_deg: f(c, "TiltAngle")?,
        beam_width_deg: f(c, "BeamWidth")?,
        offset_x_m: f(c, "OffsetX")?,
        offset_y_m: f(c, "OffsetY")?,
        offset_z_m: f(c, "OffsetZ")?,
        offset_yaw_deg: f(c, "OffsetYaw")?,
        offset_pitch_deg: f(c, "OffsetPitch")?,
        offset_roll_deg: f(c, "OffsetRoll")?,
        beams_per_array: c.u16("BeamsPerArray")?,
        sample_format: c.u8("SampleFormat")?,
    };
    c.skip(CHANINFO_LEN - 75, "ReservedArea2")?;
    Ok(ch)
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

/// Decodes a file header from `bytes`: the first 1024 bytes of the file,
/// optionally followed by the extra blocks of channel descriptions.
/// Channel descriptions beyond the bytes given are left out.
pub fn decode_file_header(bytes: &[u8]) -> Result<FileHeader, FormatError> {
    let mut c = Cursor::new(bytes, 0, Endian::Little, "XTF file header");
    c.check_count(FILE_HEADER_LEN, 1, "file header")?;
    let file_format = c.u8("FileFormat")?;
    if file_format != FILE_FORMAT {
        return Err(c.invalid("FileFormat", format!("{file_format} is not 123")));
    }
    let system_type = c.u8("SystemType")?;
    let recording_program_name = text(c.bytes(8, "RecordingProgramName")?);
    let recording_program_version = text(c.bytes(8, "RecordingProgramVersion")?);
    let sonar_name = text(c.bytes(16, "SonarName")?);
    let sonar_type = c.u16("SonarType")?;
    let note = text(c.bytes(64, "NoteString")?);
    let this_file_name = text(c.bytes(64, "ThisFileName")?);
    let nav_units = c.u16("NavUnits")?;
    let number_of_sonar_channels = c.u16("NumberOfSonarChannels")?;
    let number_of_bathymetry_channels = c.u16("NumberOfBathymetryChannels")?;
    let number_of_snippet_channels = c.u8("NumberOfSnippetChannels")?;
    let number_of_forward_look_arrays = c.u8("NumberOfForwardLookArrays")?;
    let number_of_echo_strength_channels = c.u16("NumberOfEchoStrengthChannels")?;
    let number_of_interferometry_channels = c.u8("NumberOfInterferometryChannels")?;
    c.skip(3, "Reserved1/2")?;
    let f = |c: &mut Cursor<'_>, field| c.f32(field).map(f64::from);
    let reference_point_height_m = f(&mut c, "ReferencePointHeight")?;
    let projection_type = text(c.bytes(12, "ProjectionType")?);
    let spheroid_type = text(c.bytes(10, "SpheriodType")?);
    let navigation_latency_ms = c.i32("NavigationLatency")?;
    let mut h = FileHeader {
        file_format,
        system_type,
        recording_program_name,
        recording_program_version,
        sonar_name,
        sonar_type,
        note,
        this_file_name,
        nav_units,
        number_of_sonar_channels,
        number_of_bathymetry_channels,
        number_of_snippet_channels,
        number_of_forward_look_arrays,
        number_of_echo_strength_channels,
        number_of_interferometry_channels,
        reference_point_height_m,
        projection_type,
        spheroid_type,
        navigation_latency_ms,
        origin_y: f(&mut c, "OriginY")?,
        origin_x: f(&mut c, "OriginX")?,
        nav_offset_y_m: f(&mut c, "NavOffsetY")?,
        nav_offset_x_m: f(&mut c, "NavOffsetX")?,
        nav_offset_z_m: f(&mut c, "NavOffsetZ")?,
        nav_offset_yaw_deg: f(&mut c, "NavOffsetYaw")?,
        mru_offset_y_m: f(&mut c, "MRUOffsetY")?,
        mru_offset_x_m: f(&mut c, "MRUOffsetX")?,
        mru_offset_z_m: f(&mut c, "MRUOffsetZ")?,
        mru_offset_yaw_deg: f(&mut c, "MRUOffsetYaw")?,
        mru_offset_pitch_deg: f(&mut c, "MRUOffsetPitch")?,
        mru_offset_roll_deg: f(&mut c, "MRUOffsetRoll")?,
        channels: Vec::new(),
        header_len: FILE_HEADER_LEN as u64,
    };
    let total = h.total_channels();
    // Descriptions present: six in the header, eight per extra block given
    // (and claimed).
    let claimed_blocks = (h.claimed_len() as usize / FILE_HEADER_LEN).saturating_sub(1);
    let extra_blocks = (bytes.len().saturating_sub(FILE_HEADER_LEN) / FILE_HEADER_LEN).min(claimed_blocks);
    let present = total.min(CHANNELS_IN_HEADER + CHANNELS_PER_BLOCK * extra_blocks);
    h.channels.reserve_exact(present);
    for i in 0..present {
        let at = if i < CHANNELS_IN_HEADER {
            256 + CHANINFO_LEN * i
        } else {
            let k = i - CHANNELS_IN_HEADER;
            FILE_HEADER_LEN * (1 + k / CHANNELS_PER_BLOCK) + CHANINFO_LEN * (k % CHANNELS_PER_BLOCK)
        };
        c.seek(at, "ChanInfo")?;
        h.channels.push(channel_info(&mut c)?);
    }
    h.header_len = (FILE_HEADER_LEN * (1 + extra_blocks)) as u64;
    Ok(h)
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

/// Decodes one complete, framed packet (`pkt` starts at its magic number
/// and is `NumBytesThisRecord` long; `offset` is its file offset).
pub fn decode_packet(pkt: &[u8], offset: u64) -> Result<Packet, FormatError> {
    let t = pkt.get(2).copied().unwrap_or(0);
    let mut c = Cursor::new(pkt, offset, Endian::Little, label(t));
    let header = packets::packet_header(&mut c, offset)?;
    let n = header.num_bytes_this_record as usize;
    if n < PACKET_HEADER_LEN || n > pkt.len() {
        return Err(c.invalid(
            "NumBytesThisRecord",
            format!("{n} bytes claimed, {} in the packet", pkt.len()),
        ));
    }
    let mut c = Cursor::new(pkt.get(..n).unwrap_or(pkt), offset, Endian::Little, label(t));
    c.seek(PACKET_HEADER_LEN, "packet header")?;
    Ok(match header.header_type {
        header_type::ATTITUDE => Packet::Attitude(packets::attitude(&mut c, header)?),
        header_type::POS_RAW_NAVIGATION => Packet::RawPosition(packets::raw_position(&mut c, header)?),
        header_type::NAVIGATION => Packet::Navigation(packets::navigation(&mut c, header)?),
        header_type::SOURCETIME_GYRO => Packet::Gyro(packets::gyro(&mut c, header)?),
        header_type::QINSY_R2SONIC_BATHY | header_type::R2SONIC_BATHY => {
            let ping = packets::ping_header(&mut c)?;
            let rest = c.bytes(c.remaining(), "BTH0")?;
            let bth0 = decode_bth0(rest, offset + PING_HEADER_LEN as u64)?;
            Packet::Bathy(Box::new(Bathy { header, ping, bth0 }))
        }
        _ => Packet::Other(header),
    })
}

/// XTF packet framing rules.
#[derive(Debug, Clone, Copy)]
pub(crate) struct XtfFraming;

impl Framing for XtfFraming {
    const HEAD: usize = PACKET_HEADER_LEN;
    const UNIT: &'static str = "packet";

    fn total_len(&self, head: &[u8]) -> Option<u64> {
        if head.get(..2)? != MAGIC.to_le_bytes() {
            return None;
        }
        let t = *head.get(2)?;
        let n = u32::from_le_bytes(*head.get(10..14)?.first_chunk::<4>()?);
        if (n as usize) < PACKET_HEADER_LEN || fixed_size(t).is_some_and(|s| s != n) {
            return None;
        }
        Some(u64::from(n))
    }

    fn verify(&self, pkt: &[u8], _offset: u64) -> Verdict {
        let t = pkt.get(2).copied().unwrap_or(0);
        if matches!(t, header_type::QINSY_R2SONIC_BATHY | header_type::R2SONIC_BATHY)
            && pkt.get(PING_HEADER_LEN..PING_HEADER_LEN + 4) != Some(b"BTH0")
        {
            return Verdict::Skip(format!("{}: no BTH0 record after the ping header", label(t)));
        }
        Verdict::Ok
    }
}

/// Streaming XTF reader over any seekable byte source. The file header is
/// decoded when the reader is made ([`XtfReader::file_header`]); packets
/// are read one at a time after it.
#[derive(Debug)]
pub struct XtfReader<R> {
    frames: FrameReader<R, XtfFraming>,
    file_header: Option<FileHeader>,
}

impl XtfReader<BufReader<File>> {
    /// Opens a file with a 256 KiB buffered reader.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let f = File::open(path).map_err(|e| FormatError::io(path, 0, e))?;
        XtfReader::new(BufReader::with_capacity(256 * 1024, f), path)
    }
}

/// Reads up to `n` bytes at `at` (fewer at the end of the stream).
fn read_upto<R: Read + Seek>(inner: &mut R, at: u64, n: usize, file: &Path) -> Result<Vec<u8>, FormatError> {
    inner
        .seek(SeekFrom::Start(at))
        .map_err(|e| FormatError::io(file, at, e))?;
    let mut out = Vec::new();
    inner
        .take(n as u64)
        .read_to_end(&mut out)
        .map_err(|e| FormatError::io(file, at, e))?;
    Ok(out)
}

impl<R: Read + Seek> XtfReader<R> {
    /// Wraps a seekable source; `name` is used in errors. A missing or
    /// damaged file header is a warning (packets are then looked for from
    /// byte 1024), not an error.
    pub fn new(mut inner: R, name: impl AsRef<Path>) -> Result<Self, FormatError> {
        let file = name.as_ref();
        let len = inner.seek(SeekFrom::End(0)).map_err(|e| FormatError::io(file, 0, e))?;
        let want = (FILE_HEADER_LEN + PACKET_HEADER_LEN).min(usize::try_from(len).unwrap_or(usize::MAX));
        let mut head = read_upto(&mut inner, 0, want, file)?;
        let mut notes: Vec<(u64, String)> = Vec::new();
        let mut start = FILE_HEADER_LEN as u64;
        let mut file_header = None;
        if head.len() < FILE_HEADER_LEN {
            notes.push((
                0,
                format!(
                    "file ends inside the {FILE_HEADER_LEN}-byte XTF file header ({} bytes); no packets",
                    head.len()
                ),
            ));
            start = len;
        } else {
            let packet_at_1024 = head
                .get(FILE_HEADER_LEN..)
                .is_some_and(|h| XtfFraming.total_len(h).is_some());
            head.truncate(FILE_HEADER_LEN);
            match decode_file_header(&head) {
                Err(e) => notes.push((
                    0,
                    format!(
                        "{}; no file header, looking for packets from byte {FILE_HEADER_LEN}",
                        e.with_file(file)
                    ),
                )),
                Ok(h) => {
                    let claimed = h.claimed_len();
                    if claimed > FILE_HEADER_LEN as u64 {
                        let why = if packet_at_1024 {
                            Some("a packet starts at byte 1024")
                        } else if claimed > len {
                            Some("the file is shorter")
                        } else {
                            None
                        };
                        match why {
                            Some(why) => notes.push((
                                0,
                                format!(
                                    "file header claims {} channels ({claimed} header bytes) but {why}; \
                                     reading packets from byte {FILE_HEADER_LEN}",
                                    h.total_channels()
                                ),
                            )),
                            None => {
                                let extra = read_upto(
                                    &mut inner,
                                    FILE_HEADER_LEN as u64,
                                    (claimed - FILE_HEADER_LEN as u64) as usize,
                                    file,
                                )?;
                                head.extend_from_slice(&extra);
                                start = claimed;
                            }
                        }
                    }
                    // With the extra blocks read, decode again for their channels.
                    file_header = Some(if start > FILE_HEADER_LEN as u64 {
                        decode_file_header(&head).ok().unwrap_or(h)
                    } else {
                        h
                    });
                }
            }
        }
        let mut frames = FrameReader::new(inner, XtfFraming, file)?;
        frames.start_at(start);
        for (off, msg) in notes {
            frames.warn(off, msg);
        }
        Ok(XtfReader { frames, file_header })
    }

    /// The file header, if the file starts with a sound one.
    pub fn file_header(&self) -> Option<&FileHeader> {
        self.file_header.as_ref()
    }

    /// The next framed packet as (offset, bytes), or `None` at the end.
    pub fn next_raw(&mut self) -> Result<Option<(u64, &[u8])>, FormatError> {
        self.frames.next_datagram()
    }

    /// The next decoded packet, or `None` at the end. A packet whose
    /// content does not decode is skipped with a warning.
    pub fn next_packet(&mut self) -> Result<Option<Packet>, FormatError> {
        loop {
            let res = match self.frames.next_datagram()? {
                None => return Ok(None),
                Some((offset, pkt)) => decode_packet(pkt, offset),
            };
            match res {
                Ok(p) => return Ok(Some(p)),
                Err(e) => {
                    let e = e.with_file(self.frames.file());
                    let off = e.offset().unwrap_or(0);
                    self.frames.warn(off, format!("{e}; packet skipped"));
                }
            }
        }
    }

    /// Warnings collected so far.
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

impl<R: Read + Seek> Iterator for XtfReader<R> {
    type Item = Result<Packet, FormatError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_packet().transpose()
    }
}

/// Every decoded packet of an XTF file, grouped by type, in file order.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct XtfFile {
    /// File read.
    pub path: PathBuf,
    /// The file header, if sound.
    pub file_header: Option<FileHeader>,
    /// Attitude samples (type 3).
    pub attitude: Vec<Attitude>,
    /// Raw positions (type 107).
    pub raw_positions: Vec<RawPosition>,
    /// Navigation (type 42).
    pub navigation: Vec<Navigation>,
    /// Gyro (type 84).
    pub gyro: Vec<Gyro>,
    /// R2Sonic bathymetry pings (types 65, 68).
    pub bathy: Vec<Bathy>,
    /// Headers of the packets not decoded.
    pub other: Vec<PacketHeader>,
    /// Packet counts by header type.
    pub counts: BTreeMap<u8, u64>,
    /// What the reader skipped or recovered from.
    pub warnings: Vec<Warning>,
}

impl XtfFile {
    /// Reads a whole file.
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let mut r = XtfReader::open(path)?;
        let mut out = XtfFile {
            path: path.to_path_buf(),
            file_header: r.file_header().cloned(),
            ..XtfFile::default()
        };
        while let Some(p) = r.next_packet()? {
            out.push(p);
        }
        out.warnings = r.take_warnings();
        Ok(out)
    }

    /// Adds one packet.
    pub fn push(&mut self, p: Packet) {
        *self.counts.entry(p.header().header_type).or_default() += 1;
        match p {
            Packet::Attitude(a) => self.attitude.push(a),
            Packet::RawPosition(r) => self.raw_positions.push(r),
            Packet::Navigation(n) => self.navigation.push(n),
            Packet::Gyro(g) => self.gyro.push(g),
            Packet::Bathy(b) => self.bathy.push(*b),
            Packet::Other(h) => self.other.push(h),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests;
