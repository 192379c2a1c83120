//! A whole `.kmall` file's datagrams, grouped by type.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::Reader;
use super::datagrams::*;
use crate::{FormatError, Warning};

/// Every decoded datagram of a `.kmall` file, grouped by type.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct File {
    /// File read.
    pub path: PathBuf,
    /// `#MRZ` datagrams.
    pub mrz: Vec<Mrz>,
    /// `#SKM` datagrams.
    pub skm: Vec<Skm>,
    /// `#SPO` datagrams.
    pub spo: Vec<Spo>,
    /// `#SVP` datagrams.
    pub svp: Vec<Svp>,
    /// `#IIP` datagrams.
    pub iip: Vec<Iip>,
    /// Headers of the datagrams not decoded.
    pub other: Vec<Header>,
    /// Counts by versioned type name, e.g. `"#MRZ(v3)"`.
    pub counts: BTreeMap<String, u64>,
    /// What the reader skipped or recovered from.
    pub warnings: Vec<Warning>,
}

impl File {
    /// Reads a whole `.kmall` file, every datagram filed by [`File::push`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let (out, _, warnings) = Reader::read_file(path, File::push)?;
        Ok(File {
            path: path.to_path_buf(),
            warnings,
            ..out
        })
    }

    /// Files one datagram under its type and counts it by versioned type name.
    pub fn push(&mut self, d: Datagram) {
        *self.counts.entry(d.header().versioned_name()).or_default() += 1;
        match d {
            Datagram::Mrz(x) => self.mrz.push(*x),
            Datagram::Skm(x) => self.skm.push(x),
            Datagram::Spo(x) => self.spo.push(x),
            Datagram::Svp(x) => self.svp.push(x),
            Datagram::Iip(x) => self.iip.push(x),
            Datagram::Other(h) => self.other.push(h),
        }
    }

    /// Time-sorted attitude samples of sensor system `sensor_system`.
    pub fn attitude_stream(&self, sensor_system: u8) -> Vec<SkmSample> {
        let mut v: Vec<SkmSample> = self
            .skm
            .iter()
            .filter(|s| s.sensor_system == sensor_system)
            .flat_map(|s| s.samples.iter().copied())
            .collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }
}
