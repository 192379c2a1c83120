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
//! packet. [`Reader`] decodes the file header once, then frames the
//! packets after it, skips damaged packets with a [`Warning`](crate::Warning) and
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
//!
//! Layout: `datagrams.rs` holds the typed structs ([`FileHeader`],
//! [`PacketHeader`], [`Packet`] …), `decode.rs` the framing rules and the
//! bytes-to-structs decoding ([`decode_file_header`], [`decode_packet`],
//! [`Decoder`]), `file.rs` a whole file grouped by type ([`File`]),
//! [`bth0`] R2Sonic's record. [`Reader`] is the crate's one
//! [`DatagramReader`] with the XTF [`Decoder`].

pub mod bth0;
mod datagrams;
mod decode;
mod file;

use std::io::{Read, Seek};

use crate::FormatError;
use crate::reader::DatagramReader;

pub use bth0::{Bth0, decode_bth0};
pub use datagrams::{
    Attitude, Bathy, ChannelInfo, FileHeader, Gyro, Navigation, Packet, PacketHeader, PingHeader, RawPosition,
    header_type_name,
};
pub use decode::{Decoder, decode_file_header, decode_packet};
pub use file::File;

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
/// Bytes of the header every XTF packet starts with.
pub const PACKET_HEADER_LEN: usize = 14;
/// Bytes of the `XTFPINGHEADER` in front of a ping's data.
pub const PING_HEADER_LEN: usize = 256;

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

/// Streaming XTF reader over any seekable byte source ([`DatagramReader`]
/// with the XTF [`Decoder`]). The file header is decoded when the reader is
/// made ([`Reader::file_header`]; a missing or damaged one is a warning,
/// and packets are then looked for from byte 1024); packets are read one at
/// a time after it.
pub type Reader<R> = DatagramReader<R, Decoder>;

impl<R: Read + Seek> Reader<R> {
    /// The file header, if the file starts with a sound one.
    pub fn file_header(&self) -> Option<&FileHeader> {
        self.decoder().file_header.as_ref()
    }

    /// The next decoded packet, or `None` at the end (XTF's name for
    /// [`DatagramReader::next_datagram`]). A packet whose content does not
    /// decode is skipped with a warning.
    pub fn next_packet(&mut self) -> Result<Option<Packet>, FormatError> {
        self.next_datagram()
    }
}

#[cfg(test)]
pub(crate) mod tests;
