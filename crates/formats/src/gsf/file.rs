//! A whole GSF file's records, grouped by type.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::Reader;
use super::datagrams::*;
use crate::{FormatError, Warning};

/// Every decoded record of a GSF file, grouped by type.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct File {
    /// File read.
    pub path: PathBuf,
    /// Version string from `HEADER`.
    pub version: Option<String>,
    /// Pings.
    pub pings: Vec<SwathPing>,
    /// Attitude records.
    pub attitude: Vec<Attitude>,
    /// Sound velocity profiles.
    pub svp: Vec<Svp>,
    /// Comments.
    pub comments: Vec<Comment>,
    /// Framing of the records not decoded.
    pub other: Vec<RecordHeader>,
    /// Record counts by name.
    pub counts: BTreeMap<String, u64>,
    /// What the reader skipped or recovered from.
    pub warnings: Vec<Warning>,
}

impl File {
    /// Reads a whole GSF file, every record filed by [`File::push`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let (out, _, warnings) = Reader::read_file(path, File::push)?;
        Ok(File {
            path: path.to_path_buf(),
            warnings,
            ..out
        })
    }

    /// Files one record under its type and counts it by record name.
    pub fn push(&mut self, r: Record) {
        *self.counts.entry(r.header().name()).or_default() += 1;
        match r {
            Record::Header(_, v) => self.version = Some(v),
            Record::Ping(p) => self.pings.push(*p),
            Record::Attitude(a) => self.attitude.push(a),
            Record::Svp(s) => self.svp.push(s),
            Record::Comment(c) => self.comments.push(c),
            Record::Other(h) => self.other.push(h),
        }
    }

    /// Time-sorted attitude samples of all records.
    pub fn attitude_samples(&self) -> Vec<AttitudeSample> {
        let mut v: Vec<AttitudeSample> = self.attitude.iter().flat_map(|a| a.samples.iter().copied()).collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }
}
