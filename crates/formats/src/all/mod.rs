//! Kongsberg EM `.all` datagrams (EM Series datagram formats, 850-160692).
//!
//! Every datagram is framed as
//! `u32 length | STX 0x02 | type | u16 model | u32 date | u32 time_ms |
//! u16 counter | u16 serial | body … | ETX 0x03 | u16 checksum`,
//! where `length` counts the bytes after itself and the checksum is the
//! 16-bit sum of the bytes between STX and ETX. [`Reader`] checks both,
//! skips damaged datagrams with a [`Warning`](crate::Warning), re-synchronises after damaged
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
//!
//! Layout: `datagrams.rs` holds the typed structs ([`Header`], [`Datagram`]
//! …), `decode.rs` the framing rules and the bytes-to-structs decoding
//! ([`decode_datagram`], [`Decoder`]), `file.rs` a whole file grouped by
//! type ([`File`]). [`Reader`] is the crate's one [`DatagramReader`] with
//! the `.all` [`Decoder`].

mod datagrams;
mod decode;
mod file;

use std::io::{Read, Seek};

use crate::cursor::Endian;
use crate::reader::DatagramReader;

pub(crate) use datagrams::days_from_civil;
pub use datagrams::{
    ArrayInstallation, Attitude, AttitudeSample, Datagram, Header, Installation, NetworkAttitude,
    NetworkAttitudeSample, Position, RawRangeAngle, Runtime, RxBeam, SensorDescriptor, SoundSpeedPoint,
    SoundSpeedProfile, TxSector, Xyz88, XyzBeam, kongsberg_time, type_name,
};
pub use decode::{Decoder, decode_datagram};
pub use file::File;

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

/// Streaming `.all` reader over any seekable byte source
/// ([`DatagramReader`] with the `.all` [`Decoder`]). [`Reader::new`] detects
/// the byte order from the first datagram (little-endian unless only the
/// big-endian reading of its length makes sense).
pub type Reader<R> = DatagramReader<R, Decoder>;

impl<R: Read + Seek> Reader<R> {
    /// True when the file is big-endian (old EM3000-era files).
    pub fn is_big_endian(&self) -> bool {
        self.framing().endian == Endian::Big
    }
}
