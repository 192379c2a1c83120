//! A whole `.all` file's datagrams, grouped by type.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::datagrams::*;
use super::{Reader, types};
use crate::{FormatError, Warning};

/// Every decoded datagram of a `.all` file, grouped by type.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct File {
    /// File read.
    pub path: PathBuf,
    /// Raw range and angle 78 datagrams (one per RX head and ping).
    pub raw_range_angle: Vec<RawRangeAngle>,
    /// XYZ 88 datagrams.
    pub xyz: Vec<Xyz88>,
    /// Attitude datagrams, all sensors.
    pub attitude: Vec<Attitude>,
    /// Network attitude velocity datagrams.
    pub network_attitude: Vec<NetworkAttitude>,
    /// Positions.
    pub positions: Vec<Position>,
    /// Installation parameter datagrams (`I`, `i`, `r`).
    pub installation: Vec<Installation>,
    /// Sound speed profiles.
    pub sound_speed_profiles: Vec<SoundSpeedProfile>,
    /// Runtime parameters.
    pub runtime: Vec<Runtime>,
    /// Headers of the datagrams not decoded.
    pub other: Vec<Header>,
    /// Datagram counts by type name (`"N"`, `"A"` …), sound datagrams only.
    pub counts: BTreeMap<String, u64>,
    /// What the reader skipped or recovered from.
    pub warnings: Vec<Warning>,
}

impl File {
    /// Reads a whole `.all` file, every datagram filed by [`File::push`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self, FormatError> {
        let path = path.as_ref();
        let (out, _, warnings) = Reader::read_file(path, File::push)?;
        Ok(File {
            path: path.to_path_buf(),
            warnings,
            ..out
        })
    }

    /// Files one datagram under its type and counts it by type name.
    pub fn push(&mut self, d: Datagram) {
        *self.counts.entry(d.header().type_name()).or_default() += 1;
        match d {
            Datagram::RawRangeAngle(x) => self.raw_range_angle.push(x),
            Datagram::Xyz(x) => self.xyz.push(x),
            Datagram::Attitude(x) => self.attitude.push(x),
            Datagram::NetworkAttitude(x) => self.network_attitude.push(x),
            Datagram::Position(x) => self.positions.push(x),
            Datagram::Installation(x) => self.installation.push(x),
            Datagram::SoundSpeedProfile(x) => self.sound_speed_profiles.push(x),
            Datagram::Runtime(x) => self.runtime.push(x),
            Datagram::Other(h) => self.other.push(h),
        }
    }

    /// The start-of-line installation parameters (`I`), else any.
    pub fn installation_parameters(&self) -> Option<&Installation> {
        self.installation
            .iter()
            .find(|i| i.header.datagram_type == types::INSTALLATION)
            .or_else(|| self.installation.first())
    }

    /// Sensor system descriptors of the `A` streams, in order of first appearance.
    pub fn attitude_descriptors(&self) -> Vec<u8> {
        let mut out = Vec::new();
        for a in &self.attitude {
            if !out.contains(&a.sensor_descriptor) {
                out.push(a.sensor_descriptor);
            }
        }
        out
    }

    /// The descriptor of the active motion sensor: the first stream whose
    /// descriptor says roll is used in real time, else the first stream.
    pub fn active_attitude_descriptor(&self) -> Option<u8> {
        let d = self.attitude_descriptors();
        d.iter()
            .copied()
            .find(|&x| SensorDescriptor(x).roll_active())
            .or_else(|| d.first().copied())
    }

    /// Time-sorted samples of the `A` stream with descriptor `descriptor`.
    pub fn attitude_stream(&self, descriptor: u8) -> Vec<AttitudeSample> {
        let mut v: Vec<AttitudeSample> = self
            .attitude
            .iter()
            .filter(|a| a.sensor_descriptor == descriptor)
            .flat_map(|a| a.samples.iter().copied())
            .collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }

    /// Time-sorted samples of the active motion sensor.
    pub fn active_attitude(&self) -> Vec<AttitudeSample> {
        self.active_attitude_descriptor()
            .map(|d| self.attitude_stream(d))
            .unwrap_or_default()
    }

    /// Time-sorted samples of the `n` (network attitude velocity) stream
    /// with sensor system descriptor `descriptor`.
    pub fn network_attitude_stream(&self, descriptor: u8) -> Vec<NetworkAttitudeSample> {
        let mut v: Vec<NetworkAttitudeSample> = self
            .network_attitude
            .iter()
            .filter(|a| a.sensor_descriptor == descriptor)
            .flat_map(|a| a.samples.iter().copied())
            .collect();
        v.sort_by(|a, b| a.time.total_cmp(&b.time));
        v
    }

    /// `N` datagrams of ping `counter`, one per RX head.
    pub fn raw_range_angle_for_ping(&self, counter: u16) -> impl Iterator<Item = &RawRangeAngle> {
        self.raw_range_angle.iter().filter(move |n| n.header.counter == counter)
    }

    /// Distinct system serial numbers of the `N` datagrams (one per RX head).
    pub fn rx_serials(&self) -> Vec<u16> {
        let mut v: Vec<u16> = self.raw_range_angle.iter().map(|n| n.header.serial).collect();
        v.sort_unstable();
        v.dedup();
        v
    }
}
