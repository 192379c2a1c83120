//! GSF bytes to records: the framing rules (size, id, optional checksum,
//! the record's own counts) and the stateful [`Decoder`].

use std::collections::BTreeMap;
use std::io::{Read, Seek};
use std::path::Path;

use super::datagrams::*;
use super::{record, subrecord};
use crate::FormatError;
use crate::cursor::{Cursor, Endian};
use crate::framing::{self, Verdict};
use crate::reader::{Decode, Start};

/// Highest beam-array subrecord id.
const MAX_ARRAY_ID: u8 = 31;

fn label(id: u32) -> &'static str {
    match id {
        record::HEADER => "HEADER",
        record::SWATH_BATHYMETRY_PING => "SWATH_BATHYMETRY_PING",
        record::SOUND_VELOCITY_PROFILE => "SOUND_VELOCITY_PROFILE",
        record::COMMENT => "COMMENT",
        record::ATTITUDE => "ATTITUDE",
        _ => "GSF record",
    }
}

/// GSF framing rules.
#[derive(Debug, Clone, Copy)]
pub struct Framing;

impl framing::Framing for Framing {
    const HEAD: usize = 8;
    const UNIT: &'static str = "record";

    fn total_len(&self, head: &[u8]) -> Option<u64> {
        let size = u32::from_be_bytes(*head.first_chunk::<4>()?);
        let id = u32::from_be_bytes(*head.get(4..8)?.first_chunk::<4>()?);
        let rec = id & 0x003F_FFFF;
        let reserved = (id >> 22) & 0x1FF;
        if !(1..=12).contains(&rec) || reserved != 0 || size < 4 || size % 4 != 0 {
            return None;
        }
        let ck = if id & 0x8000_0000 != 0 { 4 } else { 0 };
        Some(8 + ck + u64::from(size))
    }

    fn verify(&self, dgm: &[u8], _offset: u64) -> Verdict {
        let id = dgm
            .get(4..8)
            .and_then(|b| b.first_chunk::<4>())
            .map(|b| u32::from_be_bytes(*b))
            .unwrap_or(0);
        let data = dgm.get(if id & 0x8000_0000 != 0 { 12 } else { 8 }..).unwrap_or(&[]);
        if let Err(why) = structure_fits(id & 0x003F_FFFF, data) {
            // Most GSF records carry no checksum, so a damaged size field is
            // only visible as a size that disagrees with the record's own
            // counts; trusting it would swallow the records behind it.
            return Verdict::Resync(format!("{}: {why}", record_name(id & 0x003F_FFFF)));
        }
        if id & 0x8000_0000 != 0 {
            let stored = dgm
                .get(8..12)
                .and_then(|b| b.first_chunk::<4>())
                .map(|b| u32::from_be_bytes(*b))
                .unwrap_or(0);
            let computed = dgm
                .get(12..)
                .unwrap_or(&[])
                .iter()
                .fold(0u32, |s, &b| s.wrapping_add(u32::from(b)));
            if stored != computed {
                return Verdict::Skip(format!(
                    "{}: checksum {stored:#x} stored, {computed:#x} computed",
                    record_name(id & 0x003F_FFFF)
                ));
            }
        }
        Verdict::Ok
    }
}

/// Bytes of a `SWATH_BATHYMETRY_PING`'s fixed part before its subrecords:
/// GSF 3.x (ellipsoid height, separation, GPS tide corrector and a spare
/// after the speed) and GSF 2.x.
const PING_FIXED_BYTES: [usize; 2] = [56, 42];

/// How far a ping's last subrecord may claim to run past the end of the
/// record. CARIS-written files (the EX1811 sample) declare the trailing
/// intensity series one byte longer than the record holds; GSF's own
/// library decodes that subrecord from its content and reads such pings.
const LAST_SUBRECORD_OVERRUN: usize = 3;

/// Padded length of `n` bytes of record data.
fn padded(n: usize) -> usize {
    n.div_ceil(4) * 4
}

/// Whether a record's data (`data`, padding included) has the size its
/// own counts imply: the attitude, profile and comment counts, and the
/// chain of ping subrecords, must end with the data (up to padding).
fn structure_fits(record_id: u32, data: &[u8]) -> Result<(), String> {
    let be16 = |at: usize| {
        data.get(at..at + 2)
            .map(|b| usize::from(u16::from_be_bytes([b[0], b[1]])))
    };
    let be32 = |at: usize| {
        data.get(at..at + 4)
            .map(|b| u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    let expect = |need: Option<usize>, what: &str| match need {
        Some(n) if padded(n) == data.len() => Ok(()),
        Some(n) => Err(format!("{what} need {n} bytes but the record holds {}", data.len())),
        None => Err(format!("record of {} bytes is too short for its {what}", data.len())),
    };
    match record_id {
        record::ATTITUDE => expect(be16(8).map(|n| 10 + 10 * n), "attitude measurements"),
        record::SOUND_VELOCITY_PROFILE => expect(be32(24).map(|n| 28 + 8 * n), "profile points"),
        record::COMMENT => expect(be32(8).map(|n| 12 + n), "comment characters"),
        record::SWATH_BATHYMETRY_PING => {
            let chain_end = |start: usize| {
                let mut at = start;
                while at + 4 <= data.len() {
                    at += 4 + (be32(at)? & 0x00FF_FFFF);
                }
                Some(at)
            };
            let fits = PING_FIXED_BYTES.iter().any(|&start| {
                chain_end(start).is_some_and(|end| end + 3 >= data.len() && end <= data.len() + LAST_SUBRECORD_OVERRUN)
            });
            if fits {
                Ok(())
            } else {
                Err(format!("subrecords do not end with the record's {} bytes", data.len()))
            }
        }
        _ => Ok(()),
    }
}

/// Stateful GSF record decoder (scale factors and the file version carry
/// over between records).
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    major_version: Option<u32>,
    scales: BTreeMap<u8, ScaleFactor>,
}

fn time(c: &mut Cursor<'_>, what: &'static str) -> Result<f64, FormatError> {
    let s = c.u32(what)?;
    let ns = c.u32(what)?;
    Ok(f64::from(s) + f64::from(ns) * 1e-9)
}

fn signed_array(id: u8) -> bool {
    matches!(
        id,
        subrecord::ACROSS_TRACK
            | subrecord::ALONG_TRACK
            | subrecord::BEAM_ANGLE
            | subrecord::MEAN_CAL_AMPLITUDE
            | subrecord::RECEIVE_HEAVE
            | subrecord::SIGNAL_TO_NOISE
            | subrecord::INCIDENT_BEAM_ADJ
            | subrecord::DOPPLER_CORRECTION
    )
}

impl Decoder {
    /// A decoder for a new file.
    pub fn new() -> Self {
        Self::default()
    }

    /// Major version from the `HEADER` record, once seen.
    pub fn major_version(&self) -> Option<u32> {
        self.major_version
    }

    /// Decodes one complete, framed record (`rec` starts at its size field).
    pub fn decode(&mut self, rec: &[u8], offset: u64) -> Result<Record, FormatError> {
        let id = rec
            .get(4..8)
            .and_then(|b| b.first_chunk::<4>())
            .map(|b| u32::from_be_bytes(*b))
            .unwrap_or(0);
        let record_id = id & 0x003F_FFFF;
        let mut c = Cursor::new(rec, offset, Endian::Big, label(record_id));
        let data_size = c.u32("data size")?;
        c.skip(4, "record id")?;
        let has_checksum = id & 0x8000_0000 != 0;
        if has_checksum {
            c.skip(4, "checksum")?;
        }
        let header = RecordHeader {
            offset,
            data_size,
            record_id,
            has_checksum,
        };
        let mut d = c.sub(data_size as usize, "record data")?;
        Ok(match record_id {
            record::HEADER => {
                let raw = d.bytes(d.remaining(), "version")?;
                let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
                let v = String::from_utf8_lossy(raw.get(..end).unwrap_or(raw)).to_string();
                self.major_version = v
                    .strip_prefix("GSF-v")
                    .and_then(|s| s.split('.').next())
                    .and_then(|s| s.parse().ok());
                Record::Header(header, v)
            }
            record::SWATH_BATHYMETRY_PING => Record::Ping(Box::new(self.ping(header, &mut d)?)),
            record::ATTITUDE => Record::Attitude(attitude(header, &mut d)?),
            record::SOUND_VELOCITY_PROFILE => Record::Svp(svp(header, &mut d)?),
            record::COMMENT => {
                let t = time(&mut d, "comment time")?;
                let n = d.u32("comment length")? as usize;
                let raw = d.bytes(n.min(d.remaining()), "comment")?;
                let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
                Record::Comment(Comment {
                    record: header,
                    time: t,
                    text: String::from_utf8_lossy(raw.get(..end).unwrap_or(raw)).to_string(),
                })
            }
            _ => Record::Other(header),
        })
    }

    fn ping(&mut self, record: RecordHeader, d: &mut Cursor<'_>) -> Result<SwathPing, FormatError> {
        let t = time(d, "ping time")?;
        let longitude_deg = f64::from(d.i32("longitude")?) / 1e7;
        let latitude_deg = f64::from(d.i32("latitude")?) / 1e7;
        let number_beams = d.u16("number of beams")?;
        if number_beams == 0 {
            return Err(d.invalid("number of beams", "zero beams"));
        }
        let center_beam = d.u16("centre beam")?;
        let ping_flags = d.u16("ping flags")?;
        d.skip(2, "reserved")?;
        let tide_corrector_m = f64::from(d.i16("tide corrector")?) / 100.0;
        let depth_corrector_m = f64::from(d.i32("depth corrector")?) / 100.0;
        let heading_deg = f64::from(d.u16("heading")?) / 100.0;
        let pitch_deg = f64::from(d.i16("pitch")?) / 100.0;
        let roll_deg = f64::from(d.i16("roll")?) / 100.0;
        let heave_m = f64::from(d.i16("heave")?) / 100.0;
        let course_deg = f64::from(d.u16("course")?) / 100.0;
        let speed_knots = f64::from(d.u16("speed")?) / 100.0;
        let (height_m, sep_m, gps_tide_corrector_m) = if self.major_version.unwrap_or(3) > 2 {
            let h = f64::from(d.i32("height")?) / 1000.0;
            let s = f64::from(d.i32("separation")?) / 1000.0;
            let g = f64::from(d.i32("GPS tide corrector")?) / 1000.0;
            d.skip(2, "spare")?;
            (Some(h), Some(s), Some(g))
        } else {
            (None, None, None)
        };
        let nb = usize::from(number_beams);
        let mut arrays = BTreeMap::new();
        let mut beam_flags = None;
        let mut sensor_id = None;
        while d.remaining() > 4 {
            let w = d.u32("subrecord id and size")?;
            let id = (w >> 24) as u8;
            let declared = (w & 0x00FF_FFFF) as usize;
            let undecoded = matches!(id, subrecord::QUALITY_FLAGS | subrecord::INTENSITY_SERIES | 0) || id > 100;
            // An undecoded last subrecord may overrun by a few bytes (see
            // `LAST_SUBRECORD_OVERRUN`): it is skipped either way.
            let size = if undecoded && declared > d.remaining() && declared - d.remaining() <= LAST_SUBRECORD_OVERRUN {
                d.remaining()
            } else {
                declared
            };
            let mut s = d.sub(size, "subrecord")?;
            match id {
                subrecord::SCALE_FACTORS => self.scale_factors(&mut s)?,
                subrecord::BEAM_FLAGS => {
                    s.check_count(nb, 1, "beam flags")?;
                    beam_flags = Some(s.bytes(nb, "beam flags")?.to_vec());
                }
                subrecord::QUALITY_FLAGS | subrecord::INTENSITY_SERIES | 0 => {}
                1..=MAX_ARRAY_ID => {
                    let sf =
                        self.scales.get(&id).copied().ok_or_else(|| {
                            s.invalid("scale factors", format!("beam array {id} has no scale factor"))
                        })?;
                    if sf.compression_flag & 0x0F != 0 {
                        return Err(s.invalid("compression flag", "compressed beam arrays are not supported"));
                    }
                    if sf.multiplier < 1e-6 {
                        return Err(s.invalid("multiplier", "scale factor multiplier is zero"));
                    }
                    let bpv = size / nb;
                    if !matches!(bpv, 1 | 2 | 4) || bpv * nb > size {
                        return Err(s.invalid(
                            "subrecord size",
                            format!("{size} bytes do not hold {nb} values of 1, 2 or 4 bytes"),
                        ));
                    }
                    let signed = signed_array(id);
                    let mut v = Vec::with_capacity(nb);
                    for _ in 0..nb {
                        let raw = match (bpv, signed) {
                            (1, false) => f64::from(s.u8("beam value")?),
                            (1, true) => f64::from(s.i8("beam value")?),
                            (2, false) => f64::from(s.u16("beam value")?),
                            (2, true) => f64::from(s.i16("beam value")?),
                            (_, false) => f64::from(s.u32("beam value")?),
                            (_, true) => f64::from(s.i32("beam value")?),
                        };
                        v.push(raw / sf.multiplier - sf.offset);
                    }
                    arrays.insert(id, v);
                }
                _ => sensor_id = Some(id),
            }
        }
        Ok(SwathPing {
            record,
            time: t,
            latitude_deg,
            longitude_deg,
            number_beams,
            center_beam,
            ping_flags,
            tide_corrector_m,
            depth_corrector_m,
            heading_deg,
            pitch_deg,
            roll_deg,
            heave_m,
            course_deg,
            speed_knots,
            height_m,
            sep_m,
            gps_tide_corrector_m,
            arrays,
            beam_flags,
            sensor_id,
        })
    }

    fn scale_factors(&mut self, s: &mut Cursor<'_>) -> Result<(), FormatError> {
        let n = s.u32("number of scale factors")? as usize;
        if !(1..=usize::from(MAX_ARRAY_ID)).contains(&n) {
            return Err(s.invalid("number of scale factors", format!("{n} is not in 1..=31")));
        }
        s.check_count(n, 12, "scale factors")?;
        for _ in 0..n {
            let w = s.u32("scale factor id")?;
            let id = (w >> 24) as u8;
            if !(1..=MAX_ARRAY_ID).contains(&id) {
                return Err(s.invalid("scale factor id", format!("{id} is not a beam array")));
            }
            let compression_flag = ((w >> 16) & 0xFF) as u8;
            let multiplier = f64::from(s.u32("multiplier")?);
            let offset = f64::from(s.i32("offset")?);
            self.scales.insert(
                id,
                ScaleFactor {
                    compression_flag,
                    multiplier,
                    offset,
                },
            );
        }
        Ok(())
    }
}

fn null_or(v: f64, null: f64) -> Option<f64> {
    (v < null - 1e-9).then_some(v)
}

fn attitude(record: RecordHeader, d: &mut Cursor<'_>) -> Result<Attitude, FormatError> {
    let base_time = time(d, "base time")?;
    let n = usize::from(d.u16("number of measurements")?);
    d.check_count(n, 10, "attitude measurements")?;
    let mut samples = Vec::with_capacity(n);
    for _ in 0..n {
        let dt = f64::from(d.u16("time offset")?) / 1000.0;
        let pitch = f64::from(d.i16("pitch")?) / 100.0;
        let roll = f64::from(d.i16("roll")?) / 100.0;
        let heave = f64::from(d.i16("heave")?) / 100.0;
        let heading = f64::from(d.u16("heading")?) / 100.0;
        samples.push(AttitudeSample {
            time: base_time + dt,
            pitch_deg: null_or(pitch, 99.0),
            roll_deg: null_or(roll, 99.0),
            heave_m: null_or(heave, 99.0),
            heading_deg: null_or(heading, 361.0),
        });
    }
    Ok(Attitude {
        record,
        base_time,
        samples,
    })
}

fn svp(record: RecordHeader, d: &mut Cursor<'_>) -> Result<Svp, FormatError> {
    let observation_time = time(d, "observation time")?;
    let application_time = time(d, "application time")?;
    let longitude_deg = f64::from(d.i32("longitude")?) / 1e7;
    let latitude_deg = f64::from(d.i32("latitude")?) / 1e7;
    let n = d.u32("number of points")? as usize;
    d.check_count(n, 8, "profile points")?;
    let mut points = Vec::with_capacity(n);
    for _ in 0..n {
        let depth = f64::from(d.u32("depth")?) / 100.0;
        let ss = f64::from(d.u32("sound speed")?) / 100.0;
        points.push((depth, ss));
    }
    Ok(Svp {
        record,
        observation_time,
        application_time,
        latitude_deg,
        longitude_deg,
        points,
    })
}

impl Decode for Decoder {
    type Datagram = Record;
    type Framing = Framing;

    fn start<R: Read + Seek>(_inner: &mut R, _file: &Path) -> Result<Start<Self>, FormatError> {
        Ok(Start::new(Framing, Decoder::new()))
    }

    fn decode(&mut self, dgm: &[u8], offset: u64, _framing: &Framing) -> Result<Record, FormatError> {
        // The inherent `Decoder::decode` (public, for records framed elsewhere).
        Decoder::decode(self, dgm, offset)
    }
}

#[cfg(test)]
mod tests {
    use super::super::Reader;
    use super::*;
    use crate::Warning;
    use std::io::Cursor as Bytes;

    /// One GSF record: size, id (no checksum), data padded to four bytes.
    fn record(id: u32, data: &[u8]) -> Vec<u8> {
        let mut data = data.to_vec();
        data.resize(padded(data.len()), 0);
        let mut out = (data.len() as u32).to_be_bytes().to_vec();
        out.extend(id.to_be_bytes());
        out.extend(data);
        out
    }

    fn attitude_record(base_s: u32, samples: u16) -> Vec<u8> {
        let mut d = base_s.to_be_bytes().to_vec();
        d.extend(0u32.to_be_bytes());
        d.extend(samples.to_be_bytes());
        for k in 0..samples {
            // offset ms, pitch, roll, heave, heading (0.01 units)
            for v in [k * 10, 100, 200, 5, 9000] {
                d.extend(v.to_be_bytes());
            }
        }
        record(record::ATTITUDE, &d)
    }

    fn records(data: Vec<u8>) -> (Vec<Record>, Vec<Warning>) {
        let mut r = Reader::new(Bytes::new(data), "test.gsf").expect("in memory");
        let mut out = Vec::new();
        while let Some(rec) = r.next_record().expect("memory reads") {
            out.push(rec);
        }
        (out, r.take_warnings())
    }

    #[test]
    fn a_damaged_size_costs_one_record_not_the_ones_behind_it() {
        let mut file = Vec::new();
        for k in 0..200 {
            file.extend(attitude_record(1_000 + k, 1));
        }
        let (clean, warnings) = records(file.clone());
        assert_eq!(clean.len(), 200);
        assert!(warnings.is_empty(), "{warnings:?}");
        // Record 10's size grows by 4096: still a multiple of four and
        // within the file, so only its own sample count can tell.
        let at = 10 * 28;
        let size = u32::from_be_bytes([file[at], file[at + 1], file[at + 2], file[at + 3]]) + 4096;
        file[at..at + 4].copy_from_slice(&size.to_be_bytes());
        let (damaged, warnings) = records(file);
        assert_eq!(damaged.len(), 199, "{warnings:?}");
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].message.contains("attitude measurements"), "{warnings:?}");
    }

    #[test]
    fn sizes_must_match_the_records_own_counts() {
        let att = attitude_record(5, 3);
        assert!(structure_fits(record::ATTITUDE, &att[8..]).is_ok());
        assert!(structure_fits(record::ATTITUDE, &att[8..att.len() - 4]).is_err());
        assert!(structure_fits(record::ATTITUDE, &[0; 4]).is_err());
        // A ping of the GSF 3 fixed part and one 8-byte subrecord.
        let mut ping = vec![0u8; 56];
        ping.extend((u32::from(subrecord::QUALITY_FLAGS) << 24 | 8).to_be_bytes());
        ping.extend([0u8; 8]);
        assert!(structure_fits(record::SWATH_BATHYMETRY_PING, &ping).is_ok());
        // The last subrecord may claim up to three bytes the record lacks...
        let mut overrun = ping.clone();
        overrun[56..60].copy_from_slice(&(u32::from(subrecord::QUALITY_FLAGS) << 24 | 11).to_be_bytes());
        assert!(structure_fits(record::SWATH_BATHYMETRY_PING, &overrun).is_ok());
        // ...but not more.
        overrun[56..60].copy_from_slice(&(u32::from(subrecord::QUALITY_FLAGS) << 24 | 40).to_be_bytes());
        assert!(structure_fits(record::SWATH_BATHYMETRY_PING, &overrun).is_err());
    }
}
