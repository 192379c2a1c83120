//! `.all` bytes to datagrams: the framing rules (length, STX, ETX, 16-bit
//! checksum, byte order) and the decoders of the datagram bodies.

use std::io::{Read, Seek};
use std::path::Path;

use super::datagrams::*;
use super::{ETX, STX, types};
use crate::FormatError;
use crate::cursor::{Cursor, Endian};
use crate::framing::{self, Verdict};
use crate::reader::{Decode, Start};

/// `.all` framing rules.
#[derive(Debug, Clone, Copy)]
pub struct Framing {
    pub(crate) endian: Endian,
}

/// Smallest length field: header (16) + ETX + checksum.
const MIN_LENGTH: u32 = 19;

impl Framing {
    fn plausible(endian: Endian, head: &[u8]) -> Option<u64> {
        let (len, rest) = head.split_first_chunk::<4>()?;
        let len = match endian {
            Endian::Little => u32::from_le_bytes(*len),
            Endian::Big => u32::from_be_bytes(*len),
        };
        let [stx, t, m0, m1] = *rest.first_chunk::<4>()?;
        let model = match endian {
            Endian::Little => u16::from_le_bytes([m0, m1]),
            Endian::Big => u16::from_be_bytes([m0, m1]),
        };
        if stx != STX || !(0x30..=0x7a).contains(&t) || len < MIN_LENGTH || model == 0 || model > 9999 {
            return None;
        }
        Some(u64::from(len) + 4)
    }
}

impl framing::Framing for Framing {
    const HEAD: usize = 8;
    const UNIT: &'static str = "datagram";

    fn total_len(&self, head: &[u8]) -> Option<u64> {
        Self::plausible(self.endian, head)
    }

    fn verify(&self, dgm: &[u8], _offset: u64) -> Verdict {
        let n = dgm.len();
        if n < 4 + MIN_LENGTH as usize {
            return Verdict::Resync("datagram too short".into());
        }
        let t = type_name(dgm.get(5).copied().unwrap_or(0));
        if dgm.get(n - 3) != Some(&ETX) {
            return Verdict::Resync(format!("{t}: no ETX where the length field says"));
        }
        let stored = match (dgm.get(n - 2), dgm.get(n - 1)) {
            (Some(&a), Some(&b)) => match self.endian {
                Endian::Little => u16::from_le_bytes([a, b]),
                Endian::Big => u16::from_be_bytes([a, b]),
            },
            _ => return Verdict::Resync("datagram too short".into()),
        };
        let computed = dgm
            .get(5..n - 3)
            .unwrap_or(&[])
            .iter()
            .fold(0u16, |s, &b| s.wrapping_add(u16::from(b)));
        if stored != computed {
            return Verdict::Skip(format!("{t}: checksum {stored:#06x} stored, {computed:#06x} computed"));
        }
        Verdict::Ok
    }
}

/// Decodes one complete, framed datagram (`dgm` starts at its length field).
/// `offset` is its position in the file, used in errors.
pub fn decode_datagram(dgm: &[u8], offset: u64, big_endian: bool) -> Result<Datagram, FormatError> {
    let endian = if big_endian { Endian::Big } else { Endian::Little };
    decode(dgm, offset, endian)
}

fn datagram_label(t: u8) -> &'static str {
    match t {
        types::RAW_RANGE_ANGLE_78 => "N (raw range and angle 78)",
        types::XYZ_88 => "X (XYZ 88)",
        types::ATTITUDE => "A (attitude)",
        types::NETWORK_ATTITUDE => "n (network attitude velocity 110)",
        types::POSITION => "P (position)",
        types::INSTALLATION => "I (installation parameters)",
        types::INSTALLATION_STOP => "i (installation parameters, stop)",
        types::INSTALLATION_REMOTE => "r (remote information)",
        types::SOUND_SPEED_PROFILE => "U (sound speed profile)",
        types::RUNTIME => "R (runtime parameters)",
        _ => ".all datagram",
    }
}

fn decode(dgm: &[u8], offset: u64, endian: Endian) -> Result<Datagram, FormatError> {
    let t = dgm.get(5).copied().unwrap_or(0);
    let mut c = Cursor::new(dgm, offset, endian, datagram_label(t));
    let length = c.u32("length")?;
    let stx = c.u8("STX")?;
    if stx != STX {
        return Err(c.invalid("STX", format!("{stx:#04x} instead of 0x02")));
    }
    let datagram_type = c.u8("type")?;
    let header = Header {
        offset,
        length,
        datagram_type,
        model: c.u16("model")?,
        date: c.u32("date")?,
        time_ms: c.u32("time")?,
        counter: c.u16("counter")?,
        serial: c.u16("serial number")?,
    };
    // Body: from here to just before ETX.
    let body_len = dgm.len().saturating_sub(c.pos() + 3);
    let mut b = c.sub(body_len, "body")?;
    Ok(match datagram_type {
        types::RAW_RANGE_ANGLE_78 => Datagram::RawRangeAngle(decode_n(header, &mut b)?),
        types::XYZ_88 => Datagram::Xyz(decode_x(header, &mut b)?),
        types::ATTITUDE => Datagram::Attitude(decode_a(header, &mut b)?),
        types::NETWORK_ATTITUDE => Datagram::NetworkAttitude(decode_net(header, &mut b)?),
        types::POSITION => Datagram::Position(decode_p(header, &mut b)?),
        types::INSTALLATION | types::INSTALLATION_STOP | types::INSTALLATION_REMOTE => {
            Datagram::Installation(decode_i(header, &mut b)?)
        }
        types::SOUND_SPEED_PROFILE => Datagram::SoundSpeedProfile(decode_u(header, &mut b)?),
        types::RUNTIME => Datagram::Runtime(decode_r(header, &mut b)?),
        _ => Datagram::Other(header),
    })
}

fn decode_n(header: Header, b: &mut Cursor<'_>) -> Result<RawRangeAngle, FormatError> {
    let sound_speed_m_s = f64::from(b.u16("sound speed at transducer")?) / 10.0;
    let ntx = b.u16("number of transmit sectors")? as usize;
    let nrx = b.u16("number of receiver beams")? as usize;
    let num_valid_detections = b.u16("number of valid detections")?;
    let sampling_frequency_hz = f64::from(b.f32("sampling frequency")?);
    let doppler_scale = b.u32("Dscale")?;
    b.check_count(ntx, 24, "transmit sectors")?;
    let mut tx_sectors = Vec::with_capacity(ntx);
    for _ in 0..ntx {
        tx_sectors.push(TxSector {
            tilt_angle_deg: f64::from(b.i16("tilt angle")?) / 100.0,
            focus_range_m: f64::from(b.u16("focus range")?) / 10.0,
            signal_length_s: f64::from(b.f32("signal length")?),
            transmit_delay_s: f64::from(b.f32("sector transmit delay")?),
            centre_frequency_hz: f64::from(b.f32("centre frequency")?),
            mean_absorption_db_per_km: f64::from(b.u16("mean absorption coefficient")?) / 100.0,
            waveform: b.u8("signal waveform identifier")?,
            sector_number: b.u8("transmit sector number")?,
            bandwidth_hz: f64::from(b.f32("signal bandwidth")?),
        });
    }
    b.check_count(nrx, 16, "receiver beams")?;
    let mut beams = Vec::with_capacity(nrx);
    for _ in 0..nrx {
        let pointing_angle_deg = f64::from(b.i16("beam pointing angle")?) / 100.0;
        let sector_index = b.u8("transmit sector number")?;
        let detection_info = b.u8("detection info")?;
        let detection_window_samples = b.u16("detection window length")?;
        let quality_factor = b.u8("quality factor")?;
        let doppler_correction = b.i8("D corr")?;
        let two_way_travel_time_s = f64::from(b.f32("two way travel time")?);
        let reflectivity_db = f64::from(b.i16("reflectivity")?) / 10.0;
        let cleaning_info = b.i8("real time cleaning info")?;
        b.skip(1, "spare")?;
        beams.push(RxBeam {
            pointing_angle_deg,
            sector_index,
            detection_info,
            detection_window_samples,
            quality_factor,
            doppler_correction,
            two_way_travel_time_s,
            reflectivity_db,
            cleaning_info,
        });
    }
    Ok(RawRangeAngle {
        header,
        sound_speed_m_s,
        num_valid_detections,
        sampling_frequency_hz,
        doppler_scale,
        tx_sectors,
        beams,
    })
}

fn decode_x(header: Header, b: &mut Cursor<'_>) -> Result<Xyz88, FormatError> {
    let heading_deg = f64::from(b.u16("heading of vessel")?) / 100.0;
    let sound_speed_m_s = f64::from(b.u16("sound speed at transducer")?) / 10.0;
    let tx_transducer_depth_m = f64::from(b.f32("transmit transducer depth")?);
    let n = b.u16("number of beams")? as usize;
    let num_valid_detections = b.u16("number of valid detections")?;
    let sampling_frequency_hz = f64::from(b.f32("sampling frequency")?);
    let scanning_info = b.u8("scanning info")?;
    b.skip(3, "spare")?;
    b.check_count(n, 20, "beams")?;
    let mut beams = Vec::with_capacity(n);
    for _ in 0..n {
        beams.push(XyzBeam {
            depth_m: f64::from(b.f32("depth z")?),
            across_m: f64::from(b.f32("acrosstrack distance y")?),
            along_m: f64::from(b.f32("alongtrack distance x")?),
            detection_window_samples: b.u16("detection window length")?,
            quality_factor: b.u8("quality factor")?,
            incidence_angle_adjustment_deg: f64::from(b.i8("beam incidence angle adjustment")?) / 10.0,
            detection_info: b.u8("detection information")?,
            cleaning_info: b.i8("real time cleaning information")?,
            reflectivity_db: f64::from(b.i16("reflectivity")?) / 10.0,
        });
    }
    Ok(Xyz88 {
        header,
        heading_deg,
        sound_speed_m_s,
        tx_transducer_depth_m,
        num_valid_detections,
        sampling_frequency_hz,
        scanning_info,
        beams,
    })
}

fn decode_a(header: Header, b: &mut Cursor<'_>) -> Result<Attitude, FormatError> {
    let n = b.u16("number of entries")? as usize;
    b.check_count(n, 12, "attitude entries")?;
    let t0 = header.time();
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let dt = f64::from(b.u16("time since record start")?) / 1000.0;
        samples.push(AttitudeSample {
            time: t0 + dt,
            status: b.u16("sensor status")?,
            roll_deg: f64::from(b.i16("roll")?) / 100.0,
            pitch_deg: f64::from(b.i16("pitch")?) / 100.0,
            heave_m: f64::from(b.i16("heave")?) / 100.0,
            heading_deg: f64::from(b.u16("heading")?) / 100.0,
        });
    }
    let sensor_descriptor = b.u8("sensor system descriptor")?;
    Ok(Attitude {
        header,
        sensor_descriptor,
        samples,
    })
}

fn decode_net(header: Header, b: &mut Cursor<'_>) -> Result<NetworkAttitude, FormatError> {
    let n = b.u16("number of entries")? as usize;
    let sensor_descriptor = b.u8("sensor system descriptor")?;
    b.skip(1, "spare")?;
    b.check_count(n, 11, "network attitude entries")?;
    let t0 = header.time();
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let dt = f64::from(b.u16("time since record start")?) / 1000.0;
        let roll_deg = f64::from(b.i16("roll")?) / 100.0;
        let pitch_deg = f64::from(b.i16("pitch")?) / 100.0;
        let heave_m = f64::from(b.i16("heave")?) / 100.0;
        let heading_deg = f64::from(b.u16("heading")?) / 100.0;
        let raw_len = b.u8("number of bytes in input datagram")?;
        b.skip(usize::from(raw_len), "input datagram")?;
        samples.push(NetworkAttitudeSample {
            time: t0 + dt,
            roll_deg,
            pitch_deg,
            heave_m,
            heading_deg,
            raw_len,
        });
    }
    Ok(NetworkAttitude {
        header,
        sensor_descriptor,
        samples,
    })
}

fn opt_u16(v: u16, scale: f64) -> Option<f64> {
    (v != u16::MAX).then(|| f64::from(v) / scale)
}

fn decode_p(header: Header, b: &mut Cursor<'_>) -> Result<Position, FormatError> {
    let latitude_deg = f64::from(b.i32("latitude")?) / 20_000_000.0;
    let longitude_deg = f64::from(b.i32("longitude")?) / 10_000_000.0;
    let fix_quality_m = f64::from(b.u16("measure of position fix quality")?) / 100.0;
    let speed_m_s = opt_u16(b.u16("speed over ground")?, 100.0);
    let course_deg = opt_u16(b.u16("course over ground")?, 100.0);
    let heading_deg = opt_u16(b.u16("heading")?, 100.0);
    let system_descriptor = b.u8("position system descriptor")?;
    let n = usize::from(b.u8("number of bytes in input datagram")?);
    let raw = b.bytes(n.min(b.remaining()), "input datagram")?;
    Ok(Position {
        header,
        latitude_deg,
        longitude_deg,
        fix_quality_m,
        speed_m_s,
        course_deg,
        heading_deg,
        system_descriptor,
        input: String::from_utf8_lossy(raw).trim_end_matches('\0').to_string(),
    })
}

fn decode_i(header: Header, b: &mut Cursor<'_>) -> Result<Installation, FormatError> {
    let secondary_serial = b.u16("serial number of second sonar head")?;
    let raw = b.bytes(b.remaining(), "installation text")?;
    let text = String::from_utf8_lossy(raw).trim_end_matches(['\0', ' ']).to_string();
    let params = Installation::parse_text(&text);
    Ok(Installation {
        header,
        secondary_serial,
        text,
        params,
    })
}

fn decode_u(header: Header, b: &mut Cursor<'_>) -> Result<SoundSpeedProfile, FormatError> {
    let pdate = b.u32("date when profile made")?;
    let ptime = b.u32("time when profile made")?;
    let n = b.u16("number of entries")? as usize;
    let res = f64::from(b.u16("depth resolution")?) / 100.0;
    b.check_count(n, 8, "profile entries")?;
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        points.push(SoundSpeedPoint {
            depth_m: f64::from(b.u32("depth")?) * res,
            sound_speed_m_s: f64::from(b.u32("sound speed")?) / 10.0,
        });
    }
    Ok(SoundSpeedProfile {
        header,
        profile_time: kongsberg_time(pdate, ptime.saturating_mul(1000)),
        depth_resolution_m: res,
        points,
    })
}

fn decode_r(header: Header, b: &mut Cursor<'_>) -> Result<Runtime, FormatError> {
    let operator_station_status = b.u8("operator station status")?;
    let pu_status = b.u8("processing unit status")?;
    let bsp_status = b.u8("BSP status")?;
    let sonar_head_status = b.u8("sonar head or transceiver status")?;
    let mode = b.u8("mode")?;
    let filter_id = b.u8("filter identifier")?;
    let min_depth_m = f64::from(b.u16("minimum depth")?);
    let max_depth_m = f64::from(b.u16("maximum depth")?);
    let absorption_db_per_km = f64::from(b.u16("absorption coefficient")?) / 100.0;
    let tx_pulse_length_s = f64::from(b.u16("transmit pulse length")?) * 1e-6;
    let tx_beamwidth_deg = f64::from(b.u16("transmit beamwidth")?) / 10.0;
    let tx_power_db = b.i8("transmit power re maximum")?;
    let rx_beamwidth_deg = f64::from(b.u8("receive beamwidth")?) / 10.0;
    let rx_bandwidth_hz = f64::from(b.u8("receive bandwidth")?) * 50.0;
    let mode2 = b.u8("mode 2")?;
    let tvg_crossover_deg = b.u8("TVG law crossover angle")?;
    let sound_speed_source = b.u8("source of sound speed at transducer")?;
    let max_port_swath_m = b.u16("maximum port swath width")?;
    let beam_spacing = b.u8("beam spacing")?;
    let max_port_coverage_deg = b.u8("maximum port coverage")?;
    let stabilisation = b.u8("yaw and pitch stabilization mode")?;
    let max_starboard_coverage_deg = b.u8("maximum starboard coverage").ok();
    let max_starboard_swath_m = b.u16("maximum starboard swath width").ok();
    let tx_along_tilt_deg = b.i16("transmit along tilt").ok().map(|v| f64::from(v) / 10.0);
    let filter_id2 = b.u8("filter identifier 2").ok();
    Ok(Runtime {
        header,
        operator_station_status,
        pu_status,
        bsp_status,
        sonar_head_status,
        mode,
        filter_id,
        min_depth_m,
        max_depth_m,
        absorption_db_per_km,
        tx_pulse_length_s,
        tx_beamwidth_deg,
        tx_power_db,
        rx_beamwidth_deg,
        rx_bandwidth_hz,
        mode2,
        tvg_crossover_deg,
        sound_speed_source,
        max_port_swath_m,
        beam_spacing,
        max_port_coverage_deg,
        stabilisation,
        max_starboard_coverage_deg,
        max_starboard_swath_m,
        tx_along_tilt_deg,
        filter_id2,
    })
}

/// The `.all` decoder of [`super::Reader`]: decodes each datagram with the
/// byte order the framing detected.
#[derive(Debug, Clone, Copy, Default)]
pub struct Decoder;

impl Decode for Decoder {
    type Datagram = Datagram;
    type Framing = Framing;

    /// The byte order from the first datagram: little-endian unless only the
    /// big-endian reading of its length makes sense.
    fn start<R: Read + Seek>(inner: &mut R, _file: &Path) -> Result<Start<Self>, FormatError> {
        let mut head = [0u8; 8];
        let endian = match inner.read_exact(&mut head) {
            Ok(())
                if Framing::plausible(Endian::Little, &head).is_none()
                    && Framing::plausible(Endian::Big, &head).is_some() =>
            {
                Endian::Big
            }
            _ => Endian::Little,
        };
        Ok(Start::new(Framing { endian }, Decoder))
    }

    fn decode(&mut self, dgm: &[u8], offset: u64, framing: &Framing) -> Result<Datagram, FormatError> {
        decode(dgm, offset, framing.endian)
    }
}

#[cfg(test)]
mod tests {
    use super::super::Reader;
    use super::*;

    /// A synthetic `A` datagram with two samples, framed and checksummed.
    fn synthetic_attitude() -> Vec<u8> {
        let mut body = Vec::new();
        body.push(STX);
        body.push(b'A');
        body.extend(2040u16.to_le_bytes());
        body.extend(20221109u32.to_le_bytes());
        body.extend(45_000_000u32.to_le_bytes());
        body.extend(7u16.to_le_bytes());
        body.extend(2004u16.to_le_bytes());
        body.extend(2u16.to_le_bytes());
        for (dt, roll) in [(0u16, 150i16), (10, -250)] {
            body.extend(dt.to_le_bytes());
            body.extend(0u16.to_le_bytes());
            body.extend(roll.to_le_bytes());
            body.extend((-30i16).to_le_bytes());
            body.extend(12i16.to_le_bytes());
            body.extend(18_052u16.to_le_bytes());
        }
        body.push(1); // sensor descriptor
        let sum = body[1..].iter().fold(0u16, |s, &b| s.wrapping_add(u16::from(b)));
        body.push(ETX);
        body.extend(sum.to_le_bytes());
        let mut out = (body.len() as u32).to_le_bytes().to_vec();
        out.extend(body);
        out
    }

    #[test]
    fn synthetic_attitude_roundtrip_and_damage() {
        let one = synthetic_attitude();
        let mut two = one.clone();
        two.extend(&one);
        let mut r = Reader::new(std::io::Cursor::new(&two), "two").expect("reader");
        let d = r.next_datagram().expect("read").expect("datagram");
        let Datagram::Attitude(a) = d else {
            panic!("not attitude: {d:?}");
        };
        assert_eq!(a.samples.len(), 2);
        assert_eq!(a.samples[1].roll_deg, -2.5);
        assert_eq!(a.samples[0].heave_m, 0.12);
        assert_eq!(a.samples[0].heading_deg, 180.52);
        assert!((a.samples[1].time - a.samples[0].time - 0.01).abs() < 1e-6);
        assert_eq!(a.sensor_descriptor, 1);
        assert!(r.next_datagram().expect("read").is_some());
        assert!(r.next_datagram().expect("read").is_none());
        assert!(r.warnings().is_empty());

        // A damaged body byte: checksum mismatch, first datagram skipped.
        let mut bad = two.clone();
        bad[30] ^= 0x40;
        let mut r = Reader::new(std::io::Cursor::new(&bad), "bad").expect("reader");
        let d = r.next_datagram().expect("read").expect("datagram");
        assert_eq!(d.header().offset, one.len() as u64);
        assert!(r.next_datagram().expect("read").is_none());
        assert_eq!(r.warnings().len(), 1);
        assert!(r.warnings()[0].message.contains("checksum"));

        // Cut mid-datagram: the first is kept, the stream ends with a warning.
        let cut = &two[..one.len() + 10];
        let mut r = Reader::new(std::io::Cursor::new(cut), "cut").expect("reader");
        assert!(r.next_datagram().expect("read").is_some());
        assert!(r.next_datagram().expect("read").is_none());
        assert_eq!(r.warnings().len(), 1);
        assert!(r.warnings()[0].message.contains("mid-datagram"), "{:?}", r.warnings());
    }
}
