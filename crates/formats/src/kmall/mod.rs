//! Kongsberg `.kmall` datagrams (KMALL format, Kongsberg document 410224,
//! revisions F–J).
//!
//! Every datagram starts with the 20-byte header `u32 numBytesDgm |
//! "#XXX" | u8 dgmVersion | u8 systemID | u16 echoSounderID | u32 time_sec |
//! u32 time_nanosec` and ends with a repeat of `numBytesDgm`; [`Reader`]
//! checks that the two lengths agree, skips damaged datagrams with a
//! [`Warning`](crate::Warning) and re-synchronises after damaged framing.
//!
//! `#MRZ` is walked with the byte counts recorded in the datagram
//! (`numBytesCmnPart`, `numBytesInfoData`, `numBytesPerTxSector`,
//! `numBytesRxInfo`, `numBytesPerClass`, `numBytesPerSounding`), never with
//! fixed offsets, so datagram versions 0 (Rev F), 1–2 (Rev G/H) and 3
//! (Rev I/J) all decode; fields a version lacks are `None`.
//!
//! Units as in the file and named by field suffix: degrees, metres,
//! seconds; times are `f64` seconds since 1970-01-01 (header time, leap
//! seconds ignored as Kongsberg does).
//!
//! Decoded: `#MRZ`, `#SKM`, `#IIP`, `#SPO`, `#SVP`. Other types are framed,
//! checked and counted.
//!
//! Layout: `datagrams.rs` holds the typed structs ([`Header`], [`Mrz`],
//! [`Datagram`] …), `decode.rs` the framing rules and the bytes-to-structs
//! decoding ([`decode_datagram`], [`Decoder`]), `file.rs` a whole file
//! grouped by type ([`File`]). [`Reader`] is the crate's one
//! [`DatagramReader`] with the `.kmall` [`Decoder`].

mod datagrams;
mod decode;
mod file;

use crate::reader::DatagramReader;

pub use datagrams::{
    Datagram, Header, Iip, IipTransducer, Mrz, MrzCommon, MrzExtraDetClass, MrzPingInfo, MrzRxInfo, MrzSounding,
    MrzTxSector, Skm, SkmSample, Spo, Svp, SvpPoint,
};
pub use decode::{Decoder, decode_datagram};
pub use file::File;

/// Size of the datagram header.
pub const HEADER_LEN: usize = 20;

/// Streaming `.kmall` reader over any seekable byte source
/// ([`DatagramReader`] with the `.kmall` [`Decoder`]).
pub type Reader<R> = DatagramReader<R, Decoder>;
