//! R2Sonic's `BTH0` bathymetry record (Sonic 2022/2024/2026 operation
//! manual, data formats appendix), as QINSy wraps it in XTF packet type 65.
//!
//! Every number is **big-endian**. The record is
//! `"BTH0" | u32 PacketSize | u32 DataStreamID` followed by sections, each
//! `u16 name ("H0", "R0", …) | u16 SectionSize | body`, the size counting
//! the four name and size bytes; arrays of 16-bit values are padded to a
//! 32-bit section size. [`decode_bth0`] walks the sections by their sizes
//! (unknown sections are named in [`Bth0::section_names`] and skipped).
//!
//! Units are R2Sonic's, named by suffix: seconds, radians, hertz, metres,
//! m/s. Per bathy point ("beam"): the two-way travel time is
//! `R0_Range × R0_ScalingFactor` s, the angle is measured from the receive
//! array's centreline (its normal, *not* the vertical), negative to port
//! and positive to starboard (`AngleFirst` is the port-most point and
//! `AngleFirst < AngleLast`).

use serde::Serialize;

use crate::FormatError;
use crate::cursor::{Cursor, Endian};

/// Name used for this record in errors.
const LABEL: &str = "BTH0";
/// Bytes of the record header (`"BTH0"`, size, stream id).
pub const BTH0_HEADER_LEN: usize = 12;
/// Bytes of an H0 section as the manual defines it (name and size included).
pub const H0_LEN: usize = 116;

/// Q0 quality nibble bit: the detection is a phase detection.
pub const QUALITY_PHASE_DETECT: u8 = 0x8;
/// Q0 quality nibble bit: the detection is a magnitude (amplitude) detection.
pub const QUALITY_MAGNITUDE_DETECT: u8 = 0x4;

/// Section H0: the ping header.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct H0 {
    /// `H0_ModelNumber`, e.g. `"2026"`.
    pub model_number: String,
    /// `H0_SerialNumber`, e.g. `"100996-2026"` (as the sonar writes it).
    pub serial_number: String,
    /// `H0_TimeSeconds`: ping time, whole seconds since 1970-01-01.
    pub time_seconds: u32,
    /// `H0_TimeNanoseconds`: fraction of the ping time, ns (below 10⁹).
    pub time_nanoseconds: u32,
    /// `H0_PingNumber`: pings since power-up or reboot.
    pub ping_number: u32,
    /// `H0_PingPeriod`: time between the two most recent pings, s.
    pub ping_period_s: f64,
    /// `H0_SoundSpeed`: sound speed the sonar used (at the array), m/s.
    pub sound_speed_mps: f64,
    /// `H0_Frequency`: centre frequency, Hz.
    pub frequency_hz: f64,
    /// `H0_TxPower`: source level, dB re 1 µPa at 1 m.
    pub tx_power_db: f64,
    /// `H0_TxPulseWidth`: pulse length, s.
    pub tx_pulse_width_s: f64,
    /// `H0_TxBeamwidthVert`: transmit beam width, rad.
    pub tx_beamwidth_vert_rad: f64,
    /// `H0_TxBeamwidthHoriz`: transmit beam width, rad.
    pub tx_beamwidth_horiz_rad: f64,
    /// `H0_TxSteeringVert`: transmit steering, rad.
    pub tx_steering_vert_rad: f64,
    /// `H0_TxSteeringHoriz`: transmit steering, rad.
    pub tx_steering_horiz_rad: f64,
    /// `H0_2026ProjTemp`: projector temperature, hundredths of a kelvin
    /// (see [`H0::projector_temperature_c`]).
    pub proj_temp_centikelvin: u16,
    /// `H0_VTX+Offset`: transmit voltage offset, hundredths of a dB.
    pub vtx_offset_centidb: i16,
    /// `H0_RxBandwidth`: receive bandwidth, Hz.
    pub rx_bandwidth_hz: f64,
    /// `H0_RxSampleRate`: sample rate of acquisition and processing, Hz.
    pub rx_sample_rate_hz: f64,
    /// `H0_RxRange`: range setting, m.
    pub rx_range_m: f64,
    /// `H0_RxGain`: receive gain as stored (twice this is relative dB).
    pub rx_gain: f64,
    /// `H0_RxSpreading`: spreading, dB (× log range in metres).
    pub rx_spreading_db: f64,
    /// `H0_RxAbsorption`: absorption, dB/km.
    pub rx_absorption_db_per_km: f64,
    /// `H0_RxMountTilt`: receive array mount tilt, rad.
    pub rx_mount_tilt_rad: f64,
    /// `H0_RxMiscInfo` (reserved).
    pub rx_misc_info: u32,
    /// `H0_reserved`.
    pub reserved: u16,
    /// `H0_Points`: number of bathy points (beams).
    pub points: u16,
}

impl H0 {
    /// Ping time, s since 1970-01-01.
    pub fn time(&self) -> f64 {
        f64::from(self.time_seconds) + f64::from(self.time_nanoseconds) * 1e-9
    }

    /// Projector temperature, °C.
    pub fn projector_temperature_c(&self) -> f64 {
        f64::from(self.proj_temp_centikelvin) / 100.0 - 273.15
    }

    /// Transmit voltage offset, dB.
    pub fn vtx_offset_db(&self) -> f64 {
        f64::from(self.vtx_offset_centidb) / 100.0
    }

    /// Receive gain, relative dB (`2 × H0_RxGain`).
    pub fn rx_gain_db(&self) -> f64 {
        2.0 * self.rx_gain
    }
}

/// Section R0: 16-bit ranges.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct R0 {
    /// `R0_ScalingFactor`, s per count.
    pub scaling_factor: f64,
    /// `R0_Range`, one per point: two-way travel time in counts.
    pub range: Vec<u16>,
}

/// The angle section: A0 (equi-angle mode) or A2 (arbitrary spacing, e.g.
/// equi-distant mode).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum AngleSection {
    /// A0: points equally spaced from the first to the last angle.
    A0 {
        /// `A0_AngleFirst`: angle of the first (port-most) point, rad.
        angle_first_rad: f64,
        /// `A0_AngleLast`: angle of the last (starboard-most) point, rad.
        angle_last_rad: f64,
        /// `A0_MoreInfo[6]` as stored (see [`AngleSection::more_info`]).
        more_info: [f64; 6],
    },
    /// A2: `angle[n] = A2_AngleFirst + (Σ_{k=0..=n} A2_AngleStep[k]) ×
    /// A2_ScalingFactor` (the sum includes step `n`; step 0 is 0 in the
    /// sample file, so point 0 is at `AngleFirst`).
    A2 {
        /// `A2_AngleFirst`: angle of the first (port-most) point, rad.
        angle_first_rad: f64,
        /// `A2_ScalingFactor`, rad per count.
        scaling_factor: f64,
        /// `A2_MoreInfo[6]` as stored (see [`AngleSection::more_info`]).
        more_info: [f64; 6],
        /// `A2_AngleStep`, one per point, counts.
        angle_step: Vec<u16>,
    },
}

impl AngleSection {
    /// `MoreInfo[6]`. The manual calls them reserved; in the sample file
    /// (QINSy, R2Sonic 2026, A2) `more_info[0]` equals the vessel roll at
    /// ping time in radians (correlation 0.9994 with the XTF attitude
    /// packets, slope 1.000) and `more_info[1]` is a constant 0.119.
    pub fn more_info(&self) -> &[f64; 6] {
        match self {
            AngleSection::A0 { more_info, .. } | AngleSection::A2 { more_info, .. } => more_info,
        }
    }

    /// Section name, `"A0"` or `"A2"`.
    pub fn name(&self) -> &'static str {
        match self {
            AngleSection::A0 { .. } => "A0",
            AngleSection::A2 { .. } => "A2",
        }
    }

    /// The angle of every one of `points` points, rad (re the array
    /// centreline, positive to starboard).
    pub fn angles_rad(&self, points: usize) -> Vec<f64> {
        match self {
            AngleSection::A0 {
                angle_first_rad,
                angle_last_rad,
                ..
            } => {
                let step = if points > 1 {
                    (angle_last_rad - angle_first_rad) / (points - 1) as f64
                } else {
                    0.0
                };
                (0..points).map(|i| angle_first_rad + i as f64 * step).collect()
            }
            AngleSection::A2 {
                angle_first_rad,
                scaling_factor,
                angle_step,
                ..
            } => {
                let mut sum = 0u64;
                angle_step
                    .iter()
                    .take(points)
                    .map(|&s| {
                        sum += u64::from(s);
                        angle_first_rad + sum as f64 * scaling_factor
                    })
                    .collect()
            }
        }
    }
}

/// Section I1: 16-bit intensities.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct I1 {
    /// `I1_ScalingFactor`, µPa per count.
    pub scaling_factor: f64,
    /// `I1_Intensity`, one per point, counts.
    pub intensity: Vec<u16>,
}

impl I1 {
    /// Intensity of point `i`, µPa.
    pub fn intensity_upa(&self, i: usize) -> Option<f64> {
        self.intensity.get(i).map(|&v| f64::from(v) * self.scaling_factor)
    }
}

/// Section G0: straight-line depth gates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct G0 {
    /// `G0_DepthGateMin`, two-way s.
    pub depth_gate_min_s: f64,
    /// `G0_DepthGateMax`, two-way s.
    pub depth_gate_max_s: f64,
    /// `G0_DepthGateSlope`, rad.
    pub depth_gate_slope_rad: f64,
}

/// Section G1: 8-bit gates per point (verbose gate mode). Decoded as the
/// manual defines it (a `u8 RangeMin, u8 RangeMax` pair per point); the
/// sample file has no G1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct G1 {
    /// `G1_ScalingFactor`, two-way s per count.
    pub scaling_factor: f64,
    /// `RangeMin`, one per point, counts.
    pub range_min: Vec<u8>,
    /// `RangeMax`, one per point, counts.
    pub range_max: Vec<u8>,
}

/// Section Q0: four quality flag bits per point, eight points per
/// big-endian 32-bit word, packed left to right (point 0 in the most
/// significant nibble of the first word).
///
/// Within a nibble the manual lists the flags as (phase detect, magnitude
/// detect, reserved, reserved) from the left: bit 3 ([`QUALITY_PHASE_DETECT`])
/// and bit 2 ([`QUALITY_MAGNITUDE_DETECT`]). The sample file confirms this
/// order: its outer beams are `0b1011` (phase) and its nadir beams `0b0111`
/// (magnitude), never both; bits 1 and 0 are set on every point there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Q0 {
    /// The 4-bit flags of every point (0–15).
    pub flags: Vec<u8>,
}

impl Q0 {
    /// Point `i` is a phase detection.
    pub fn is_phase_detect(&self, i: usize) -> bool {
        self.flags.get(i).is_some_and(|f| f & QUALITY_PHASE_DETECT != 0)
    }

    /// Point `i` is a magnitude detection.
    pub fn is_magnitude_detect(&self, i: usize) -> bool {
        self.flags.get(i).is_some_and(|f| f & QUALITY_MAGNITUDE_DETECT != 0)
    }
}

/// A decoded `BTH0` record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bth0 {
    /// Absolute file offset of the `"BTH0"` bytes.
    pub offset: u64,
    /// `PacketSize`: bytes of the whole record.
    pub packet_size: u32,
    /// `DataStreamID` (reserved).
    pub data_stream_id: u32,
    /// Names of the sections in file order, e.g. `["H0", "R0", "A2", "I1", "G0", "Q0"]`.
    pub section_names: Vec<String>,
    /// H0 ping header.
    pub h0: H0,
    /// R0 ranges.
    pub r0: R0,
    /// A0 or A2 angles.
    pub angles: AngleSection,
    /// I1 intensities, if present.
    pub i1: Option<I1>,
    /// G0 depth gates, if present.
    pub g0: Option<G0>,
    /// G1 gates, if present.
    pub g1: Option<G1>,
    /// Q0 quality flags, if present.
    pub q0: Option<Q0>,
    /// Per point: two-way travel time `R0_Range × R0_ScalingFactor`, s.
    pub two_way_travel_time_s: Vec<f64>,
    /// Per point: receive angle re the array centreline, rad, negative to
    /// port, positive to starboard (from A0 or A2).
    pub angle_rad: Vec<f64>,
}

impl Bth0 {
    /// Number of bathy points (`H0_Points`).
    pub fn points(&self) -> usize {
        usize::from(self.h0.points)
    }

    /// Ping time (H0), s since 1970-01-01.
    pub fn time(&self) -> f64 {
        self.h0.time()
    }

    /// Slant range of point `i`, m: `two-way travel time × H0_SoundSpeed / 2`
    /// (straight ray at the sonar's own sound speed).
    pub fn slant_range_m(&self, i: usize) -> Option<f64> {
        self.two_way_travel_time_s
            .get(i)
            .map(|t| t * self.h0.sound_speed_mps / 2.0)
    }

    /// Point `i` holds a detection: Q0 says phase or magnitude detection,
    /// or (without Q0) its range is not zero.
    pub fn is_valid(&self, i: usize) -> bool {
        match &self.q0 {
            Some(q) => q.is_phase_detect(i) || q.is_magnitude_detect(i),
            None => self.r0.range.get(i).is_some_and(|&r| r != 0),
        }
    }
}

fn text(raw: &[u8]) -> String {
    let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
    String::from_utf8_lossy(raw.get(..end).unwrap_or(raw))
        .trim()
        .to_string()
}

fn f(c: &mut Cursor<'_>, field: &'static str) -> Result<f64, FormatError> {
    c.f32(field).map(f64::from)
}

fn more_info(c: &mut Cursor<'_>) -> Result<[f64; 6], FormatError> {
    let mut m = [0.0; 6];
    for v in &mut m {
        *v = f(c, "MoreInfo")?;
    }
    Ok(m)
}

fn h0(c: &mut Cursor<'_>) -> Result<H0, FormatError> {
    let model_number = text(c.bytes(12, "H0_ModelNumber")?);
    let serial_number = text(c.bytes(12, "H0_SerialNumber")?);
    let time_seconds = c.u32("H0_TimeSeconds")?;
    let time_nanoseconds = c.u32("H0_TimeNanoseconds")?;
    if time_nanoseconds >= 1_000_000_000 {
        return Err(c.invalid(
            "H0_TimeNanoseconds",
            format!("{time_nanoseconds} ns is a second or more"),
        ));
    }
    Ok(H0 {
        model_number,
        serial_number,
        time_seconds,
        time_nanoseconds,
        ping_number: c.u32("H0_PingNumber")?,
        ping_period_s: f(c, "H0_PingPeriod")?,
        sound_speed_mps: f(c, "H0_SoundSpeed")?,
        frequency_hz: f(c, "H0_Frequency")?,
        tx_power_db: f(c, "H0_TxPower")?,
        tx_pulse_width_s: f(c, "H0_TxPulseWidth")?,
        tx_beamwidth_vert_rad: f(c, "H0_TxBeamwidthVert")?,
        tx_beamwidth_horiz_rad: f(c, "H0_TxBeamwidthHoriz")?,
        tx_steering_vert_rad: f(c, "H0_TxSteeringVert")?,
        tx_steering_horiz_rad: f(c, "H0_TxSteeringHoriz")?,
        proj_temp_centikelvin: c.u16("H0_2026ProjTemp")?,
        vtx_offset_centidb: c.i16("H0_VTX+Offset")?,
        rx_bandwidth_hz: f(c, "H0_RxBandwidth")?,
        rx_sample_rate_hz: f(c, "H0_RxSampleRate")?,
        rx_range_m: f(c, "H0_RxRange")?,
        rx_gain: f(c, "H0_RxGain")?,
        rx_spreading_db: f(c, "H0_RxSpreading")?,
        rx_absorption_db_per_km: f(c, "H0_RxAbsorption")?,
        rx_mount_tilt_rad: f(c, "H0_RxMountTilt")?,
        rx_misc_info: c.u32("H0_RxMiscInfo")?,
        reserved: c.u16("H0_reserved")?,
        points: c.u16("H0_Points")?,
    })
}

fn u16_array(c: &mut Cursor<'_>, n: usize, field: &'static str) -> Result<Vec<u16>, FormatError> {
    c.check_count(n, 2, field)?;
    let raw = c.bytes(2 * n, field)?;
    Ok(raw.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect())
}

fn q0(c: &mut Cursor<'_>, n: usize) -> Result<Q0, FormatError> {
    let words = n.div_ceil(8);
    c.check_count(words, 4, "Q0_Quality")?;
    let raw = c.bytes(4 * words, "Q0_Quality")?;
    let mut flags = Vec::with_capacity(n);
    for w in raw.chunks_exact(4) {
        let w = u32::from_be_bytes([w[0], w[1], w[2], w[3]]);
        for k in 0..8 {
            if flags.len() < n {
                flags.push(((w >> (28 - 4 * k)) & 0xF) as u8);
            }
        }
    }
    Ok(Q0 { flags })
}

fn g1(c: &mut Cursor<'_>, n: usize) -> Result<G1, FormatError> {
    let scaling_factor = f(c, "G1_ScalingFactor")?;
    c.check_count(n, 2, "G1_Gate")?;
    let raw = c.bytes(2 * n, "G1_Gate")?;
    let (mut range_min, mut range_max) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for p in raw.chunks_exact(2) {
        range_min.push(p[0]);
        range_max.push(p[1]);
    }
    Ok(G1 {
        scaling_factor,
        range_min,
        range_max,
    })
}

/// Decodes one `BTH0` record. `buf` starts at the `"BTH0"` bytes (and may
/// run on past the record, e.g. into XTF padding); `offset` is its
/// absolute file offset. H0, R0 and one of A0/A2 are required.
pub fn decode_bth0(buf: &[u8], offset: u64) -> Result<Bth0, FormatError> {
    let mut c = Cursor::new(buf, offset, Endian::Big, LABEL);
    let name = c.bytes(4, "PacketName")?;
    if name != b"BTH0" {
        return Err(c.invalid(
            "PacketName",
            format!("{:?} is not \"BTH0\"", String::from_utf8_lossy(name)),
        ));
    }
    let packet_size = c.u32("PacketSize")?;
    let data_stream_id = c.u32("DataStreamID")?;
    let body_len = (packet_size as usize).checked_sub(BTH0_HEADER_LEN).ok_or_else(|| {
        c.invalid(
            "PacketSize",
            format!("{packet_size} bytes is less than the record header"),
        )
    })?;
    let mut body = c.sub(body_len, "BTH0 sections")?;

    let mut section_names = Vec::new();
    let mut h0_sec: Option<H0> = None;
    let mut r0: Option<R0> = None;
    let mut angles: Option<AngleSection> = None;
    let (mut i1, mut g0, mut g1s, mut q0s) = (None, None, None, None);
    while body.remaining() >= 4 {
        let name = body.bytes(2, "SectionName")?;
        let name = [name[0], name[1]];
        let size = usize::from(body.u16("SectionSize")?);
        if size < 4 {
            return Err(body.invalid("SectionSize", format!("{size} bytes is less than the section header")));
        }
        let mut s = body.sub(size - 4, "section")?;
        let label = String::from_utf8_lossy(&name).into_owned();
        let n = h0_sec.as_ref().map(|h| usize::from(h.points));
        let need_points =
            |s: &Cursor<'_>| n.ok_or_else(|| s.invalid("SectionName", format!("section {label} before H0")));
        let duplicate = |s: &Cursor<'_>| s.invalid("SectionName", format!("second {label} section"));
        match &name {
            b"H0" => {
                if h0_sec.is_some() {
                    return Err(duplicate(&s));
                }
                h0_sec = Some(h0(&mut s)?);
            }
            b"R0" => {
                let n = need_points(&s)?;
                if r0.is_some() {
                    return Err(duplicate(&s));
                }
                let scaling_factor = f(&mut s, "R0_ScalingFactor")?;
                r0 = Some(R0 {
                    scaling_factor,
                    range: u16_array(&mut s, n, "R0_Range")?,
                });
            }
            b"A0" | b"A2" => {
                let n = need_points(&s)?;
                if angles.is_some() {
                    return Err(s.invalid("SectionName", format!("{label} after another angle section")));
                }
                let angle_first_rad = f(&mut s, "AngleFirst")?;
                angles = Some(if &name == b"A0" {
                    let angle_last_rad = f(&mut s, "A0_AngleLast")?;
                    AngleSection::A0 {
                        angle_first_rad,
                        angle_last_rad,
                        more_info: more_info(&mut s)?,
                    }
                } else {
                    let scaling_factor = f(&mut s, "A2_ScalingFactor")?;
                    let more_info = more_info(&mut s)?;
                    AngleSection::A2 {
                        angle_first_rad,
                        scaling_factor,
                        more_info,
                        angle_step: u16_array(&mut s, n, "A2_AngleStep")?,
                    }
                });
            }
            b"I1" => {
                let n = need_points(&s)?;
                if i1.is_some() {
                    return Err(duplicate(&s));
                }
                let scaling_factor = f(&mut s, "I1_ScalingFactor")?;
                i1 = Some(I1 {
                    scaling_factor,
                    intensity: u16_array(&mut s, n, "I1_Intensity")?,
                });
            }
            b"G0" => {
                if g0.is_some() {
                    return Err(duplicate(&s));
                }
                g0 = Some(G0 {
                    depth_gate_min_s: f(&mut s, "G0_DepthGateMin")?,
                    depth_gate_max_s: f(&mut s, "G0_DepthGateMax")?,
                    depth_gate_slope_rad: f(&mut s, "G0_DepthGateSlope")?,
                });
            }
            b"G1" => {
                let n = need_points(&s)?;
                if g1s.is_some() {
                    return Err(duplicate(&s));
                }
                g1s = Some(g1(&mut s, n)?);
            }
            b"Q0" => {
                let n = need_points(&s)?;
                if q0s.is_some() {
                    return Err(duplicate(&s));
                }
                q0s = Some(q0(&mut s, n)?);
            }
            _ => {}
        }
        section_names.push(label);
    }
    let h0 = h0_sec.ok_or_else(|| body.invalid("H0", "record has no H0 section"))?;
    let r0 = r0.ok_or_else(|| body.invalid("R0", "record has no R0 section"))?;
    let angles = angles.ok_or_else(|| body.invalid("A0/A2", "record has no angle section"))?;
    let n = usize::from(h0.points);
    let two_way_travel_time_s = r0.range.iter().map(|&r| f64::from(r) * r0.scaling_factor).collect();
    let angle_rad = angles.angles_rad(n);
    Ok(Bth0 {
        offset,
        packet_size,
        data_stream_id,
        section_names,
        h0,
        r0,
        angles,
        i1,
        g0,
        g1: g1s,
        q0: q0s,
        two_way_travel_time_s,
        angle_rad,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Appends a section `name` with `body` (size field filled in).
    fn section(out: &mut Vec<u8>, name: &[u8; 2], body: &[u8]) {
        out.extend_from_slice(name);
        out.extend_from_slice(&((body.len() + 4) as u16).to_be_bytes());
        out.extend_from_slice(body);
    }

    fn h0_body(points: u16) -> Vec<u8> {
        let mut b = Vec::new();
        let mut model = [0u8; 12];
        model[..4].copy_from_slice(b"2026");
        b.extend_from_slice(&model);
        let mut serial = [0u8; 12];
        serial[..6].copy_from_slice(b"100996");
        b.extend_from_slice(&serial);
        b.extend_from_slice(&1_436_399_535u32.to_be_bytes());
        b.extend_from_slice(&500_000_000u32.to_be_bytes());
        b.extend_from_slice(&151_989u32.to_be_bytes());
        for v in [0.052f32, 1500.0, 400_000.0, 206.0, 35e-6, 0.0175, 0.0087, 0.01, -0.02] {
            b.extend_from_slice(&v.to_be_bytes());
        }
        b.extend_from_slice(&29_176u16.to_be_bytes());
        b.extend_from_slice(&(-13i16).to_be_bytes());
        for v in [30_000.0f32, 65_280.0, 32.0, 11.0, 15.0, 81.0, 0.0] {
            b.extend_from_slice(&v.to_be_bytes());
        }
        b.extend_from_slice(&3u32.to_be_bytes());
        b.extend_from_slice(&0u16.to_be_bytes());
        b.extend_from_slice(&points.to_be_bytes());
        b
    }

    /// A hand-built BTH0 of `points` points with H0, R0, A2, I1, G0, Q0.
    pub(crate) fn sample(points: u16) -> Vec<u8> {
        let n = usize::from(points);
        let mut s = Vec::new();
        let h = h0_body(points);
        assert_eq!(h.len() + 4, H0_LEN);
        section(&mut s, b"H0", &h);
        let mut r = 1e-5f32.to_be_bytes().to_vec();
        for i in 0..n {
            r.extend_from_slice(&(1000 + i as u16).to_be_bytes());
        }
        if n % 2 == 1 {
            r.extend_from_slice(&[0, 0]);
        }
        section(&mut s, b"R0", &r);
        let mut a = (-1.0f32).to_be_bytes().to_vec();
        a.extend_from_slice(&0.001f32.to_be_bytes());
        for v in [0.05f32, 0.119, 0.0, 0.0, 0.0, 0.0] {
            a.extend_from_slice(&v.to_be_bytes());
        }
        for i in 0..n {
            a.extend_from_slice(&(if i == 0 { 0u16 } else { 100 }).to_be_bytes());
        }
        if n % 2 == 1 {
            a.extend_from_slice(&[0, 0]);
        }
        section(&mut s, b"A2", &a);
        let mut i1 = 0.5f32.to_be_bytes().to_vec();
        for i in 0..n {
            i1.extend_from_slice(&(i as u16).to_be_bytes());
        }
        if n % 2 == 1 {
            i1.extend_from_slice(&[0, 0]);
        }
        section(&mut s, b"I1", &i1);
        let mut g = Vec::new();
        for v in [0.01f32, 0.02, -0.03] {
            g.extend_from_slice(&v.to_be_bytes());
        }
        section(&mut s, b"G0", &g);
        let mut q = Vec::new();
        for w in 0..n.div_ceil(8) {
            // Points alternate 0xB (phase) and 0x7 (magnitude) by word.
            q.extend_from_slice(&(if w % 2 == 0 { 0xBBBB_BBBBu32 } else { 0x7777_7777 }).to_be_bytes());
        }
        section(&mut s, b"Q0", &q);
        let mut out = b"BTH0".to_vec();
        out.extend_from_slice(&((s.len() + BTH0_HEADER_LEN) as u32).to_be_bytes());
        out.extend_from_slice(&0u32.to_be_bytes());
        out.extend_from_slice(&s);
        out
    }

    #[test]
    fn decodes_a_hand_built_record() {
        let b = decode_bth0(&sample(10), 1000).expect("decode");
        assert_eq!(b.section_names, ["H0", "R0", "A2", "I1", "G0", "Q0"]);
        assert_eq!(b.h0.model_number, "2026");
        assert_eq!(b.h0.serial_number, "100996");
        assert_eq!(b.h0.points, 10);
        assert!((b.time() - 1_436_399_535.5).abs() < 1e-9);
        assert_eq!(b.h0.ping_number, 151_989);
        assert!((b.h0.sound_speed_mps - 1500.0).abs() < 1e-9);
        assert!((b.h0.tx_steering_horiz_rad + 0.02).abs() < 1e-7);
        assert!((b.h0.projector_temperature_c() - 18.61).abs() < 1e-9);
        assert!((b.h0.vtx_offset_db() + 0.13).abs() < 1e-12);
        assert!((b.h0.rx_gain_db() - 22.0).abs() < 1e-12);
        assert_eq!(b.two_way_travel_time_s.len(), 10);
        assert!((b.two_way_travel_time_s[3] - 1003.0 * f64::from(1e-5f32)).abs() < 1e-15);
        assert!((b.slant_range_m(3).unwrap_or(0.0) - 1003.0 * f64::from(1e-5f32) * 750.0).abs() < 1e-9);
        assert_eq!(b.i1.as_ref().and_then(|i| i.intensity_upa(4)), Some(2.0));
        assert_eq!(
            b.g0,
            Some(G0 {
                depth_gate_min_s: f64::from(0.01f32),
                depth_gate_max_s: f64::from(0.02f32),
                depth_gate_slope_rad: f64::from(-0.03f32),
            })
        );
        assert!((b.angles.more_info()[0] - f64::from(0.05f32)).abs() < 1e-12);
        assert!(b.is_valid(0) && b.is_valid(9));
    }

    #[test]
    fn a2_angles_cumulate_including_the_point_itself() {
        let b = decode_bth0(&sample(10), 0).expect("decode");
        let first = f64::from(-1.0f32);
        let scale = f64::from(0.001f32);
        // Step 0 is 0, every other step 100 counts: angle[n] = first + 100 n × scale.
        for (i, a) in b.angle_rad.iter().enumerate() {
            assert!((a - (first + 100.0 * i as f64 * scale)).abs() < 1e-12, "point {i}: {a}");
        }
        let a0 = AngleSection::A0 {
            angle_first_rad: -1.0,
            angle_last_rad: 1.0,
            more_info: [0.0; 6],
        };
        assert_eq!(a0.angles_rad(5), vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(a0.angles_rad(1), vec![-1.0]);
        assert_eq!(a0.name(), "A0");
    }

    #[test]
    fn q0_unpacks_left_to_right() {
        let b = decode_bth0(&sample(10), 0).expect("decode");
        let q = b.q0.expect("Q0");
        assert_eq!(q.flags, [0xB, 0xB, 0xB, 0xB, 0xB, 0xB, 0xB, 0xB, 0x7, 0x7]);
        assert!(q.is_phase_detect(0) && !q.is_magnitude_detect(0));
        assert!(q.is_magnitude_detect(8) && !q.is_phase_detect(8));
        assert!(!q.is_phase_detect(10));
        // One nibble per position within a word.
        let mut c = Cursor::new(&[0x12, 0x34, 0x56, 0x78, 0x9A, 0, 0, 0], 0, Endian::Big, "t");
        let q = q0(&mut c, 9).expect("q0");
        assert_eq!(q.flags, [1, 2, 3, 4, 5, 6, 7, 8, 9]);
    }

    #[test]
    fn g1_pairs() {
        let data = [0x3f, 0x80, 0, 0, 1, 2, 3, 4, 0, 0];
        let mut c = Cursor::new(&data, 0, Endian::Big, "t");
        let g = g1(&mut c, 2).expect("g1");
        assert_eq!(
            (g.scaling_factor, g.range_min, g.range_max),
            (1.0, vec![1, 3], vec![2, 4])
        );
    }

    #[test]
    fn truncated_or_damaged_records_are_errors() {
        let good = sample(9);
        for cut in [0, 3, 11, 12, 20, 100, good.len() - 1] {
            // The size field still claims the whole record.
            assert!(decode_bth0(&good[..cut], 0).is_err(), "cut at {cut}");
        }
        // A section size pointing past the record.
        let mut bad = good.clone();
        bad[BTH0_HEADER_LEN + 2..BTH0_HEADER_LEN + 4].copy_from_slice(&0xFFFFu16.to_be_bytes());
        assert!(matches!(decode_bth0(&bad, 0), Err(FormatError::Truncated { .. })));
        // A point count larger than the arrays: no allocation, an error.
        let mut bad = good.clone();
        let at = BTH0_HEADER_LEN + H0_LEN - 2;
        bad[at..at + 2].copy_from_slice(&u16::MAX.to_be_bytes());
        assert!(matches!(decode_bth0(&bad, 0), Err(FormatError::Truncated { .. })));
        // A zero section size.
        let mut bad = good.clone();
        bad[BTH0_HEADER_LEN + 2..BTH0_HEADER_LEN + 4].copy_from_slice(&0u16.to_be_bytes());
        assert!(decode_bth0(&bad, 0).is_err());
        // Wrong magic, tiny size.
        let mut bad = good.clone();
        bad[0] = b'X';
        assert!(decode_bth0(&bad, 0).is_err());
        let mut bad = good.clone();
        bad[4..8].copy_from_slice(&4u32.to_be_bytes());
        assert!(decode_bth0(&bad, 0).is_err());
        // Only H0: no ranges.
        let mut only_h0 = b"BTH0".to_vec();
        only_h0.extend_from_slice(&((BTH0_HEADER_LEN + H0_LEN) as u32).to_be_bytes());
        only_h0.extend_from_slice(&[0; 4]);
        only_h0.extend_from_slice(&good[BTH0_HEADER_LEN..BTH0_HEADER_LEN + H0_LEN]);
        assert!(decode_bth0(&only_h0, 0).is_err());
        // R0 before H0.
        let mut swapped = b"BTH0".to_vec();
        swapped.extend_from_slice(&((BTH0_HEADER_LEN + 8) as u32).to_be_bytes());
        swapped.extend_from_slice(&[0; 4]);
        swapped.extend_from_slice(b"R0\0\x08\0\0\0\0");
        assert!(decode_bth0(&swapped, 0).is_err());
    }
}
