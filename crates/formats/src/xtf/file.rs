//! A whole XTF file's packets, grouped by type.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::Reader;
use super::datagrams::*;
use crate::{FormatError, Warning};

/// Every decoded packet of an XTF file, grouped by type, in file order.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct File {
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

impl File {
    /// Reads a whole XTF file, every packet filed by [`File::push`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let (out, decoder, warnings) = Reader::read_file(path, File::push)?;
        Ok(File {
            path: path.to_path_buf(),
            file_header: decoder.file_header,
            warnings,
            ..out
        })
    }

    /// Files one packet under its type and counts it by header type.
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
