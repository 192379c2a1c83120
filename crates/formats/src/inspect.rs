//! A format-agnostic summary of a sonar file, for `wobble inspect` and for
//! checking readers against published counts.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Read;
use std::path::Path;

use serde::Serialize;

use crate::all::SensorDescriptor;
use crate::xtf::Packet;
use crate::{FormatError, Warning};
use crate::{all, gsf, kmall, xtf};

/// A supported file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Format {
    /// Kongsberg EM `.all`.
    All,
    /// Kongsberg `.kmall`.
    Kmall,
    /// Generic Sensor Format.
    Gsf,
    /// eXtended Triton Format (R2Sonic `BTH0` bathymetry as QINSy writes it).
    Xtf,
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Format::All => "Kongsberg .all",
            Format::Kmall => "Kongsberg .kmall",
            Format::Gsf => "GSF",
            Format::Xtf => "XTF",
        })
    }
}

/// Detects the format from the first bytes, falling back to the extension.
pub fn detect_format(path: impl AsRef<Path>) -> Result<Format, FormatError> {
    let path = path.as_ref();
    let mut head = [0u8; 16];
    let mut f = File::open(path).map_err(|e| FormatError::io(path, 0, e))?;
    let mut n = 0;
    while n < head.len() {
        match f.read(&mut head[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(FormatError::io(path, n as u64, e)),
        }
    }
    if let Some(fmt) = detect_bytes(head.get(..n).unwrap_or(&[])) {
        return Ok(fmt);
    }
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("all") => Ok(Format::All),
        Some("kmall") => Ok(Format::Kmall),
        Some("gsf") => Ok(Format::Gsf),
        Some("xtf") => Ok(Format::Xtf),
        _ => Err(FormatError::UnknownFormat {
            file: path.to_path_buf(),
            reason: "content matches no supported format and the extension is not .all, .kmall, .gsf or .xtf".into(),
        }),
    }
}

/// Detects the format from the first (up to 16) bytes of a file.
pub fn detect_bytes(head: &[u8]) -> Option<Format> {
    if head.len() >= 8 {
        if head[4] == b'#' && head[5..8].iter().all(|c| c.is_ascii_uppercase()) {
            return Some(Format::Kmall);
        }
        if head[4] == crate::all::STX && (0x30..=0x7a).contains(&head[5]) {
            return Some(Format::All);
        }
    }
    if head.len() >= 13 {
        let id = u32::from_be_bytes([head[4], head[5], head[6], head[7]]) & 0x003F_FFFF;
        if id == crate::gsf::record::HEADER && head[8..13] == *b"GSF-v" {
            return Some(Format::Gsf);
        }
    }
    if looks_like_xtf(head) {
        return Some(Format::Xtf);
    }
    None
}

/// An XTF file header: `FileFormat` 123, a `SystemType` byte that is not
/// printable text (the XTF description's values are 1 and 202; a JSON
/// document also starts with `{` = 123, followed by text), then the
/// NUL-padded ASCII recording program name (bytes 2–9, starting with a
/// letter) and version (bytes 10–17; the first 6 in a 16-byte head).
fn looks_like_xtf(head: &[u8]) -> bool {
    let text = |b: &[u8]| {
        let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
        let (t, pad) = b.split_at(end);
        t.iter().all(|c| c.is_ascii_graphic() || *c == b' ') && pad.iter().all(|&c| c == 0)
    };
    match head.get(..16) {
        Some(h) => {
            h[0] == crate::xtf::FILE_FORMAT
                && !(h[1].is_ascii_graphic() || h[1].is_ascii_whitespace())
                && h[2].is_ascii_alphabetic()
                && text(&h[2..10])
                && text(&h[10..16])
        }
        None => false,
    }
}

/// Smallest and largest value seen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range<T> {
    /// Smallest value.
    pub min: T,
    /// Largest value.
    pub max: T,
}

fn extend<T: PartialOrd + Copy>(r: &mut Option<Range<T>>, v: T) {
    match r {
        None => *r = Some(Range { min: v, max: v }),
        Some(r) => {
            if v < r.min {
                r.min = v;
            }
            if v > r.max {
                r.max = v;
            }
        }
    }
}

/// Summary of one attitude stream (one sensor in one datagram type).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AttitudeStream {
    /// Datagram type: `"A"`, `"n"`, `"#SKM"` or `"ATTITUDE"`.
    pub source: String,
    /// Sensor key: `.all` sensor system descriptor byte, `.kmall`
    /// `sensorSystem`, 0 for GSF.
    pub sensor: u32,
    /// `.all` `A`: the descriptor says roll is used in real time.
    pub active: Option<bool>,
    /// Datagrams / records holding this stream.
    pub datagrams: u64,
    /// Samples.
    pub samples: u64,
    /// Samples holding a null value (GSF 99.0).
    pub null_samples: u64,
    /// Sample rate, Hz, from the median sample interval.
    pub rate_hz: Option<f64>,
    /// Time from first to last sample, s.
    pub span_s: Option<f64>,
    /// First and last sample time, s since epoch.
    pub time: Option<Range<f64>>,
}

/// What [`inspect`] found in a file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inspection {
    /// File inspected.
    pub path: String,
    /// Detected format.
    pub format: Format,
    /// File size, bytes.
    pub file_size: u64,
    /// Sonar model, e.g. `"EM2040"` (GSF: from the comments, if named
    /// there; XTF: `"R2Sonic "` and the BTH0 H0 model number, `"R2Sonic 2026"`).
    pub sonar_model: Option<String>,
    /// Sonar serial number where the file gives one (XTF: the BTH0 H0
    /// serial number as written, e.g. `"100996-2026"`).
    pub sonar_serial: Option<String>,
    /// Sound datagram/record counts by type: `.all` letters (`"N"`, `"A"`),
    /// `.kmall` type and version (`"#MRZ(v3)"`), GSF record names, XTF
    /// packet header type numbers (`"3"`, `"65"`, `"107"`).
    pub datagram_counts: BTreeMap<String, u64>,
    /// Ping cycles: distinct ping counters (`.all` `N`, else `X`; `.kmall`
    /// `#MRZ` `pingCnt`; XTF BTH0 H0 ping numbers), or GSF ping records.
    pub pings: u64,
    /// Ping datagrams (`N`, `#MRZ`, ping records); more than `pings` with two RX heads.
    pub ping_datagrams: u64,
    /// Distinct RX heads (`.all` serial numbers, `.kmall` `rxTransducerInd`).
    pub rx_heads: u64,
    /// Beams per ping datagram (`N` beams, `numSoundingsMaxMain`, `number_beams`).
    pub beams_per_ping: Option<Range<u32>>,
    /// Valid detections per ping datagram (`N` beams with detection bit 7
    /// clear, `.kmall` `numSoundingsValidMain`, GSF unflagged beams, XTF
    /// BTH0 points flagged phase or magnitude detection in Q0).
    pub valid_beams_per_ping: Option<Range<u32>>,
    /// `.kmall` extra detections per `#MRZ` (`numExtraDetections`).
    pub extra_detections_per_ping: Option<Range<u32>>,
    /// Total extra detections.
    pub extra_detections: u64,
    /// Transmit sectors per ping datagram.
    pub tx_sectors_per_ping: Option<Range<u32>>,
    /// Attitude streams, one per datagram type and sensor.
    pub attitude: Vec<AttitudeStream>,
    /// Sound speed profiles: points in each.
    pub sound_speed_profiles: Vec<u64>,
    /// First and last datagram time, s since epoch.
    pub time_span: Option<Range<f64>>,
    /// First and last ping time (`N`, `#MRZ`, ping records), s since epoch.
    pub ping_time_span: Option<Range<f64>>,
    /// Depth below the water line of valid detections, m: `.all` XYZ 88 `z` +
    /// transmit transducer depth; `.kmall` `z_reRefPoint_m −
    /// z_waterLevelReRefPoint_m`; GSF depth of unflagged beams. XTF: none
    /// (BTH0 holds ranges and angles, no depths; see `nadir_slant_range_m`).
    pub depth_range_m: Option<Range<f64>>,
    /// XTF: slant range at the array's nadir, m: two-way travel time × H0
    /// sound speed / 2 of the centre point(s) of every ping (points `n/2 − 1`
    /// and `n/2` of an even `n`, `n/2` of an odd one), valid points only.
    /// `None` for the other formats.
    pub nadir_slant_range_m: Option<Range<f64>>,
    /// Problems the reader recovered from.
    pub warnings: Vec<Warning>,
}

impl Inspection {
    fn new(path: &Path, format: Format, file_size: u64) -> Self {
        Inspection {
            path: path.display().to_string(),
            format,
            file_size,
            sonar_model: None,
            sonar_serial: None,
            datagram_counts: BTreeMap::new(),
            pings: 0,
            ping_datagrams: 0,
            rx_heads: 0,
            beams_per_ping: None,
            valid_beams_per_ping: None,
            extra_detections_per_ping: None,
            extra_detections: 0,
            tx_sectors_per_ping: None,
            attitude: Vec::new(),
            sound_speed_profiles: Vec::new(),
            time_span: None,
            ping_time_span: None,
            depth_range_m: None,
            nadir_slant_range_m: None,
            warnings: Vec::new(),
        }
    }

    fn time(&mut self, t: f64) {
        if t.is_finite() && t > 0.0 {
            extend(&mut self.time_span, t);
        }
    }

    fn ping_time(&mut self, t: f64) {
        if t.is_finite() && t > 0.0 {
            extend(&mut self.ping_time_span, t);
        }
    }

    /// Time from the first to the last sample over all streams of `source`
    /// (e.g. both interleaved `A` sensors), s.
    pub fn attitude_span(&self, source: &str) -> Option<f64> {
        let mut r = None;
        for s in self.attitude.iter().filter(|s| s.source == source) {
            if let Some(t) = s.time {
                extend(&mut r, t.min);
                extend(&mut r, t.max);
            }
        }
        r.map(|r: Range<f64>| r.max - r.min)
    }

    /// Samples of all streams whose source is `source`.
    pub fn attitude_samples(&self, source: &str) -> u64 {
        self.attitude
            .iter()
            .filter(|s| s.source == source)
            .map(|s| s.samples)
            .sum()
    }
}

/// Attitude sample times per (source, sensor), collected while reading.
#[derive(Default)]
struct Streams {
    map: BTreeMap<(String, u32), StreamAcc>,
}

#[derive(Default)]
struct StreamAcc {
    active: Option<bool>,
    datagrams: u64,
    nulls: u64,
    times: Vec<f64>,
}

impl Streams {
    fn add(&mut self, source: &str, sensor: u32, active: Option<bool>, times: impl Iterator<Item = f64>, nulls: u64) {
        let acc = self.map.entry((source.to_string(), sensor)).or_default();
        acc.active = active;
        acc.datagrams += 1;
        acc.nulls += nulls;
        acc.times.extend(times);
    }

    fn finish(self) -> Vec<AttitudeStream> {
        self.map
            .into_iter()
            .map(|((source, sensor), mut acc)| {
                acc.times.retain(|t| t.is_finite());
                acc.times.sort_by(f64::total_cmp);
                let mut dts: Vec<f64> = acc
                    .times
                    .windows(2)
                    .filter_map(|w| match w {
                        [a, b] if b > a => Some(b - a),
                        _ => None,
                    })
                    .collect();
                dts.sort_by(f64::total_cmp);
                let rate_hz = dts.get(dts.len() / 2).map(|m| 1.0 / m);
                let time = match (acc.times.first(), acc.times.last()) {
                    (Some(&a), Some(&b)) => Some(Range { min: a, max: b }),
                    _ => None,
                };
                AttitudeStream {
                    source,
                    sensor,
                    active: acc.active,
                    datagrams: acc.datagrams,
                    samples: acc.times.len() as u64,
                    null_samples: acc.nulls,
                    rate_hz,
                    span_s: time.map(|r| r.max - r.min),
                    time,
                }
            })
            .collect()
    }
}

/// Reads a whole file and summarises it. The format is detected from the
/// content (extension as fallback).
pub fn inspect(path: impl AsRef<Path>) -> Result<Inspection, FormatError> {
    let path = path.as_ref();
    match detect_format(path)? {
        Format::All => inspect_all(path),
        Format::Kmall => inspect_kmall(path),
        Format::Gsf => inspect_gsf(path),
        Format::Xtf => inspect_xtf(path),
    }
}

fn model_name(code: u16) -> String {
    match code {
        2045 => "EM2040C".to_string(),
        c => format!("EM{c}"),
    }
}

fn inspect_all(path: &Path) -> Result<Inspection, FormatError> {
    let mut r = all::Reader::open(path)?;
    let mut ins = Inspection::new(path, Format::All, r.stream_len());
    let mut streams = Streams::default();
    let mut n_pings = std::collections::BTreeSet::new();
    let mut x_pings = std::collections::BTreeSet::new();
    let mut serials = std::collections::BTreeSet::new();
    while let Some(d) = r.next_datagram()? {
        let h = *d.header();
        *ins.datagram_counts.entry(h.type_name()).or_default() += 1;
        ins.time(h.time());
        match d {
            all::Datagram::RawRangeAngle(n) => {
                ins.sonar_model.get_or_insert_with(|| model_name(h.model));
                n_pings.insert(h.counter);
                ins.ping_time(h.time());
                serials.insert(h.serial);
                ins.ping_datagrams += 1;
                extend(&mut ins.beams_per_ping, n.beams.len() as u32);
                extend(
                    &mut ins.valid_beams_per_ping,
                    n.beams.iter().filter(|b| b.is_valid()).count() as u32,
                );
                extend(&mut ins.tx_sectors_per_ping, n.tx_sectors.len() as u32);
            }
            all::Datagram::Xyz(x) => {
                ins.sonar_model.get_or_insert_with(|| model_name(h.model));
                x_pings.insert(h.counter);
                for b in x.beams.iter().filter(|b| b.is_valid()) {
                    extend(&mut ins.depth_range_m, b.depth_m + x.tx_transducer_depth_m);
                }
            }
            all::Datagram::Attitude(a) => {
                let desc = SensorDescriptor(a.sensor_descriptor);
                streams.add(
                    "A",
                    u32::from(a.sensor_descriptor),
                    Some(desc.roll_active()),
                    a.samples.iter().map(|s| s.time),
                    0,
                );
            }
            all::Datagram::NetworkAttitude(a) => {
                streams.add(
                    "n",
                    u32::from(a.sensor_descriptor),
                    None,
                    a.samples.iter().map(|s| s.time),
                    0,
                );
            }
            all::Datagram::SoundSpeedProfile(u) => ins.sound_speed_profiles.push(u.points.len() as u64),
            _ => {}
        }
    }
    ins.pings = if n_pings.is_empty() {
        x_pings.len()
    } else {
        n_pings.len()
    } as u64;
    ins.rx_heads = serials.len() as u64;
    ins.attitude = streams.finish();
    ins.warnings = r.take_warnings();
    Ok(ins)
}

fn inspect_kmall(path: &Path) -> Result<Inspection, FormatError> {
    let mut r = kmall::Reader::open(path)?;
    let mut ins = Inspection::new(path, Format::Kmall, r.stream_len());
    let mut streams = Streams::default();
    let mut pings = std::collections::BTreeSet::new();
    let mut heads = std::collections::BTreeSet::new();
    while let Some(d) = r.next_datagram()? {
        let h = *d.header();
        *ins.datagram_counts.entry(h.versioned_name()).or_default() += 1;
        ins.time(h.time());
        match d {
            kmall::Datagram::Mrz(m) => {
                ins.sonar_model
                    .get_or_insert_with(|| format!("EM{}", h.echo_sounder_id));
                pings.insert(m.common.ping_cnt);
                ins.ping_time(h.time());
                heads.insert(m.common.rx_transducer_ind);
                ins.ping_datagrams += 1;
                extend(&mut ins.beams_per_ping, u32::from(m.rx_info.num_soundings_max_main));
                extend(
                    &mut ins.valid_beams_per_ping,
                    u32::from(m.rx_info.num_soundings_valid_main),
                );
                extend(
                    &mut ins.extra_detections_per_ping,
                    u32::from(m.rx_info.num_extra_detections),
                );
                ins.extra_detections += m.num_extra_detections() as u64;
                extend(&mut ins.tx_sectors_per_ping, m.tx_sectors.len() as u32);
                for s in m.soundings.iter().filter(|s| s.is_valid_main()) {
                    extend(&mut ins.depth_range_m, m.depth_below_waterline(s));
                }
            }
            kmall::Datagram::Skm(s) => streams.add(
                "#SKM",
                u32::from(s.sensor_system),
                None,
                s.samples.iter().map(|x| x.time),
                0,
            ),
            kmall::Datagram::Svp(s) => ins.sound_speed_profiles.push(s.points.len() as u64),
            kmall::Datagram::Iip(i) => {
                if let Some(m) = i.model() {
                    ins.sonar_model = Some(m.to_string());
                }
            }
            _ => {}
        }
    }
    ins.pings = pings.len() as u64;
    ins.rx_heads = heads.len() as u64;
    ins.attitude = streams.finish();
    ins.warnings = r.take_warnings();
    Ok(ins)
}

/// First `EM` followed by digits in `text`, e.g. `"EM302"`.
fn em_model_in(text: &str) -> Option<String> {
    let b = text.as_bytes();
    let mut i = 0;
    while i + 2 < b.len() {
        if b[i] == b'E' && b[i + 1] == b'M' && b[i + 2].is_ascii_digit() {
            let digits: String = text[i + 2..].chars().take_while(char::is_ascii_digit).collect();
            let before_ok = i == 0 || !b[i - 1].is_ascii_alphanumeric();
            if before_ok && (2..=4).contains(&digits.len()) {
                return Some(format!("EM{digits}"));
            }
        }
        i += 1;
    }
    None
}

fn inspect_gsf(path: &Path) -> Result<Inspection, FormatError> {
    let mut r = gsf::Reader::open(path)?;
    let mut ins = Inspection::new(path, Format::Gsf, r.stream_len());
    let mut streams = Streams::default();
    let mut sensor_model = None;
    while let Some(rec) = r.next_record()? {
        *ins.datagram_counts.entry(rec.header().name()).or_default() += 1;
        match rec {
            gsf::Record::Ping(p) => {
                sensor_model = sensor_model.or(p.sensor_id.and_then(crate::gsf::sensor_model));
                ins.time(p.time);
                ins.ping_time(p.time);
                ins.pings += 1;
                ins.ping_datagrams += 1;
                extend(&mut ins.beams_per_ping, u32::from(p.number_beams));
                if let Some(depth) = p.depth() {
                    let mut valid = 0u32;
                    for (i, &z) in depth.iter().enumerate() {
                        if p.is_unflagged(i) {
                            valid += 1;
                            extend(&mut ins.depth_range_m, z);
                        }
                    }
                    extend(&mut ins.valid_beams_per_ping, valid);
                }
            }
            gsf::Record::Attitude(a) => {
                for s in &a.samples {
                    ins.time(s.time);
                }
                let nulls = a.samples.iter().filter(|s| s.has_null()).count() as u64;
                streams.add("ATTITUDE", 0, None, a.samples.iter().map(|s| s.time), nulls);
            }
            gsf::Record::Svp(s) => ins.sound_speed_profiles.push(s.points.len() as u64),
            gsf::Record::Comment(c) if ins.sonar_model.is_none() => {
                ins.sonar_model = em_model_in(&c.text);
            }
            _ => {}
        }
    }
    ins.rx_heads = u64::from(ins.pings > 0);
    // The source file named in a comment is the better witness: CARIS
    // writes an all-zero sensor subrecord with an unrelated id in some files.
    if ins.sonar_model.is_none() {
        ins.sonar_model = sensor_model.map(str::to_string);
    }
    ins.attitude = streams.finish();
    ins.warnings = r.take_warnings();
    Ok(ins)
}

/// The centre point(s) of `n` points: `n/2 − 1` and `n/2` for even `n`,
/// `n/2` for odd `n`.
fn centre_points(n: usize) -> std::ops::Range<usize> {
    if n.is_multiple_of(2) {
        (n / 2).saturating_sub(1)..n / 2 + usize::from(n > 0)
    } else {
        n / 2..n / 2 + 1
    }
}

fn inspect_xtf(path: &Path) -> Result<Inspection, FormatError> {
    let mut r = xtf::Reader::open(path)?;
    let mut ins = Inspection::new(path, Format::Xtf, r.stream_len());
    let mut streams = Streams::default();
    let mut pings = std::collections::BTreeSet::new();
    let mut heads = std::collections::BTreeSet::new();
    while let Some(p) = r.next_packet()? {
        *ins.datagram_counts
            .entry(p.header().header_type.to_string())
            .or_default() += 1;
        match p {
            Packet::Attitude(a) => {
                ins.time(a.time);
                streams.add("3", 0, None, std::iter::once(a.time), 0);
            }
            Packet::RawPosition(x) => ins.time(x.time),
            Packet::Navigation(x) => ins.time(x.time),
            Packet::Gyro(x) => ins.time(x.time),
            Packet::Bathy(b) => {
                let h = &b.bth0.h0;
                ins.sonar_model
                    .get_or_insert_with(|| format!("R2Sonic {}", h.model_number));
                ins.sonar_serial.get_or_insert_with(|| h.serial_number.clone());
                let t = b.bth0.time();
                ins.time(t);
                ins.ping_time(t);
                pings.insert(h.ping_number);
                heads.insert(b.header.sub_channel_number);
                ins.ping_datagrams += 1;
                let n = b.bth0.points();
                extend(&mut ins.beams_per_ping, n as u32);
                extend(
                    &mut ins.valid_beams_per_ping,
                    (0..n).filter(|&i| b.bth0.is_valid(i)).count() as u32,
                );
                extend(&mut ins.tx_sectors_per_ping, 1);
                for i in centre_points(n).filter(|&i| b.bth0.is_valid(i)) {
                    if let Some(r) = b.bth0.slant_range_m(i) {
                        extend(&mut ins.nadir_slant_range_m, r);
                    }
                }
            }
            _ => {}
        }
    }
    ins.pings = pings.len() as u64;
    ins.rx_heads = heads.len() as u64;
    ins.attitude = streams.finish();
    ins.warnings = r.take_warnings();
    Ok(ins)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre() {
        assert_eq!(centre_points(256), 127..129);
        assert_eq!(centre_points(5), 2..3);
        assert_eq!(centre_points(1), 0..1);
        assert_eq!(centre_points(0), 0..0);
    }

    #[test]
    fn model_from_comment() {
        assert_eq!(
            em_model_in(r"Source: D:\EX1604\EM302_MB\0001_EX1604_MB.all").as_deref(),
            Some("EM302")
        );
        assert_eq!(em_model_in("SYSTEM1234"), None);
    }

    #[test]
    fn detect() {
        assert_eq!(detect_bytes(&[0, 0, 0, 0, b'#', b'M', b'R', b'Z']), Some(Format::Kmall));
        assert_eq!(detect_bytes(&[0, 0, 0, 0, 2, b'N', 0, 0]), Some(Format::All));
        assert_eq!(detect_bytes(b"\0\0\0\x0c\0\0\0\x01GSF-v03.06"), Some(Format::Gsf));
        assert_eq!(detect_bytes(b"hello"), None);
        let mut xtf = [0u8; 16];
        xtf[0] = 0x7B;
        xtf[1] = 202;
        xtf[2..7].copy_from_slice(b"QINSy");
        xtf[10..13].copy_from_slice(b"223");
        assert_eq!(detect_bytes(&xtf), Some(Format::Xtf));
        xtf[4] = 0x01; // a control character in the program name
        assert_eq!(detect_bytes(&xtf), None);
        xtf[4] = b'N';
        xtf[8] = b'x'; // text after the NUL padding
        assert_eq!(detect_bytes(&xtf), None);
        assert_eq!(detect_bytes(&xtf[..15]), None);
        assert_eq!(detect_bytes(b"{\"json\": true, \"x\": 1}"), None);
    }
}
