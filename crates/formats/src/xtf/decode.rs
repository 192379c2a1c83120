//! XTF bytes to structs: the file header, the packet framing rules (the
//! `0xFACE` magic, the sizes the description fixes) and the decoders of
//! the little-endian packets; the big-endian `BTH0` record is [`super::bth0`].

use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use super::bth0::decode_bth0;
use super::datagrams::*;
use super::{
    CHANINFO_LEN, CHANNELS_IN_HEADER, CHANNELS_PER_BLOCK, FILE_FORMAT, FILE_HEADER_LEN, MAGIC, PACKET_HEADER_LEN,
    PING_HEADER_LEN, header_type,
};
use crate::FormatError;
use crate::all::days_from_civil;
use crate::cursor::{Cursor, Endian};
use crate::framing::{self, Framing as _, Verdict};
use crate::reader::{Decode, Start};

/// Size the XTF description fixes for a packet type, if it fixes one.
fn fixed_size(t: u8) -> Option<u32> {
    match t {
        header_type::ATTITUDE
        | header_type::NAVIGATION
        | header_type::SOURCETIME_GYRO
        | header_type::POS_RAW_NAVIGATION => Some(64),
        header_type::NOTES => Some(256),
        _ => None,
    }
}

fn label(t: u8) -> &'static str {
    match t {
        header_type::ATTITUDE => "XTF attitude (3)",
        header_type::POS_RAW_NAVIGATION => "XTF raw position (107)",
        header_type::NAVIGATION => "XTF navigation (42)",
        header_type::SOURCETIME_GYRO => "XTF gyro (84)",
        header_type::QINSY_R2SONIC_BATHY => "XTF QINSy R2Sonic bathymetry (65)",
        header_type::R2SONIC_BATHY => "XTF R2Sonic bathymetry (68)",
        _ => "XTF packet",
    }
}

fn text(raw: &[u8]) -> String {
    let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
    String::from_utf8_lossy(raw.get(..end).unwrap_or(raw))
        .trim()
        .to_string()
}

fn channel_info(c: &mut Cursor<'_>) -> Result<ChannelInfo, FormatError> {
    let f = |c: &mut Cursor<'_>, field| c.f32(field).map(f64::from);
    let ch = ChannelInfo {
        type_of_channel: c.u8("TypeOfChannel")?,
        sub_channel_number: c.u8("SubChannelNumber")?,
        correction_flags: c.u16("CorrectionFlags")?,
        uni_polar: c.u16("UniPolar")?,
        bytes_per_sample: c.u16("BytesPerSample")?,
        reserved: c.u32("Reserved")?,
        channel_name: text(c.bytes(16, "ChannelName")?),
        volt_scale_v: f(c, "VoltScale")?,
        frequency: f(c, "Frequency")?,
        horiz_beam_angle_deg: f(c, "HorizBeamAngle")?,
        tilt_angle_deg: f(c, "TiltAngle")?,
        beam_width_deg: f(c, "BeamWidth")?,
        offset_x_m: f(c, "OffsetX")?,
        offset_y_m: f(c, "OffsetY")?,
        offset_z_m: f(c, "OffsetZ")?,
        offset_yaw_deg: f(c, "OffsetYaw")?,
        offset_pitch_deg: f(c, "OffsetPitch")?,
        offset_roll_deg: f(c, "OffsetRoll")?,
        beams_per_array: c.u16("BeamsPerArray")?,
        sample_format: c.u8("SampleFormat")?,
    };
    c.skip(CHANINFO_LEN - 75, "ReservedArea2")?;
    Ok(ch)
}

/// Decodes a file header from `bytes`: the first 1024 bytes of the file,
/// optionally followed by the extra blocks of channel descriptions.
/// Channel descriptions beyond the bytes given are left out.
pub fn decode_file_header(bytes: &[u8]) -> Result<FileHeader, FormatError> {
    let mut c = Cursor::new(bytes, 0, Endian::Little, "XTF file header");
    c.check_count(FILE_HEADER_LEN, 1, "file header")?;
    let file_format = c.u8("FileFormat")?;
    if file_format != FILE_FORMAT {
        return Err(c.invalid("FileFormat", format!("{file_format} is not 123")));
    }
    let system_type = c.u8("SystemType")?;
    let recording_program_name = text(c.bytes(8, "RecordingProgramName")?);
    let recording_program_version = text(c.bytes(8, "RecordingProgramVersion")?);
    let sonar_name = text(c.bytes(16, "SonarName")?);
    let sonar_type = c.u16("SonarType")?;
    let note = text(c.bytes(64, "NoteString")?);
    let this_file_name = text(c.bytes(64, "ThisFileName")?);
    let nav_units = c.u16("NavUnits")?;
    let number_of_sonar_channels = c.u16("NumberOfSonarChannels")?;
    let number_of_bathymetry_channels = c.u16("NumberOfBathymetryChannels")?;
    let number_of_snippet_channels = c.u8("NumberOfSnippetChannels")?;
    let number_of_forward_look_arrays = c.u8("NumberOfForwardLookArrays")?;
    let number_of_echo_strength_channels = c.u16("NumberOfEchoStrengthChannels")?;
    let number_of_interferometry_channels = c.u8("NumberOfInterferometryChannels")?;
    c.skip(3, "Reserved1/2")?;
    let f = |c: &mut Cursor<'_>, field| c.f32(field).map(f64::from);
    let reference_point_height_m = f(&mut c, "ReferencePointHeight")?;
    let projection_type = text(c.bytes(12, "ProjectionType")?);
    let spheroid_type = text(c.bytes(10, "SpheriodType")?);
    let navigation_latency_ms = c.i32("NavigationLatency")?;
    let mut h = FileHeader {
        file_format,
        system_type,
        recording_program_name,
        recording_program_version,
        sonar_name,
        sonar_type,
        note,
        this_file_name,
        nav_units,
        number_of_sonar_channels,
        number_of_bathymetry_channels,
        number_of_snippet_channels,
        number_of_forward_look_arrays,
        number_of_echo_strength_channels,
        number_of_interferometry_channels,
        reference_point_height_m,
        projection_type,
        spheroid_type,
        navigation_latency_ms,
        origin_y: f(&mut c, "OriginY")?,
        origin_x: f(&mut c, "OriginX")?,
        nav_offset_y_m: f(&mut c, "NavOffsetY")?,
        nav_offset_x_m: f(&mut c, "NavOffsetX")?,
        nav_offset_z_m: f(&mut c, "NavOffsetZ")?,
        nav_offset_yaw_deg: f(&mut c, "NavOffsetYaw")?,
        mru_offset_y_m: f(&mut c, "MRUOffsetY")?,
        mru_offset_x_m: f(&mut c, "MRUOffsetX")?,
        mru_offset_z_m: f(&mut c, "MRUOffsetZ")?,
        mru_offset_yaw_deg: f(&mut c, "MRUOffsetYaw")?,
        mru_offset_pitch_deg: f(&mut c, "MRUOffsetPitch")?,
        mru_offset_roll_deg: f(&mut c, "MRUOffsetRoll")?,
        channels: Vec::new(),
        header_len: FILE_HEADER_LEN as u64,
    };
    let total = h.total_channels();
    // Descriptions present: six in the header, eight per extra block given
    // (and claimed).
    let claimed_blocks = (h.claimed_len() as usize / FILE_HEADER_LEN).saturating_sub(1);
    let extra_blocks = (bytes.len().saturating_sub(FILE_HEADER_LEN) / FILE_HEADER_LEN).min(claimed_blocks);
    let present = total.min(CHANNELS_IN_HEADER + CHANNELS_PER_BLOCK * extra_blocks);
    h.channels.reserve_exact(present);
    for i in 0..present {
        let at = if i < CHANNELS_IN_HEADER {
            256 + CHANINFO_LEN * i
        } else {
            let k = i - CHANNELS_IN_HEADER;
            FILE_HEADER_LEN * (1 + k / CHANNELS_PER_BLOCK) + CHANINFO_LEN * (k % CHANNELS_PER_BLOCK)
        };
        c.seek(at, "ChanInfo")?;
        h.channels.push(channel_info(&mut c)?);
    }
    h.header_len = (FILE_HEADER_LEN * (1 + extra_blocks)) as u64;
    Ok(h)
}

fn packet_header(c: &mut Cursor<'_>, offset: u64) -> Result<PacketHeader, FormatError> {
    let magic = c.u16("MagicNumber")?;
    if magic != MAGIC {
        return Err(c.invalid("MagicNumber", format!("{magic:#06x} is not 0xFACE")));
    }
    let header_type = c.u8("HeaderType")?;
    let sub_channel_number = c.u8("SubChannelNumber")?;
    let num_chans_to_follow = c.u16("NumChansToFollow")?;
    c.skip(4, "Reserved1")?;
    let num_bytes_this_record = c.u32("NumBytesThisRecord")?;
    Ok(PacketHeader {
        offset,
        header_type,
        sub_channel_number,
        num_chans_to_follow,
        num_bytes_this_record,
    })
}

/// Seconds since 1970-01-01 of a calendar date and time of day, or an
/// error naming `field` when it is not one.
fn date_time(
    c: &Cursor<'_>,
    field: &'static str,
    ymd: (u16, u8, u8),
    hms: (u8, u8, u8),
    fraction_s: f64,
) -> Result<f64, FormatError> {
    let (y, mo, d) = ymd;
    let (h, mi, s) = hms;
    if !(1900..=2200).contains(&y) || !(1..=12).contains(&mo) || !(1..=31).contains(&d) || h > 23 || mi > 59 || s > 60 {
        return Err(c.invalid(
            field,
            format!("{y:04}-{mo:02}-{d:02} {h:02}:{mi:02}:{s:02} is not a date and time"),
        ));
    }
    let days = days_from_civil(i64::from(y), i64::from(mo), i64::from(d));
    Ok(days as f64 * 86_400.0 + f64::from(h) * 3600.0 + f64::from(mi) * 60.0 + f64::from(s) + fraction_s)
}

/// A calendar date and a time of day as stored: `(year, month, day)`,
/// `(hour, minute, second)`.
type YmdHms = ((u16, u8, u8), (u8, u8, u8));

/// Reads `u16 year, u8 month, u8 day, u8 hour, u8 minute, u8 second`.
fn ymdhms(c: &mut Cursor<'_>) -> Result<YmdHms, FormatError> {
    let y = c.u16("Year")?;
    let mo = c.u8("Month")?;
    let d = c.u8("Day")?;
    let h = c.u8("Hour")?;
    let mi = c.u8("Minute")?;
    let s = c.u8("Second")?;
    Ok(((y, mo, d), (h, mi, s)))
}

fn f(c: &mut Cursor<'_>, field: &'static str) -> Result<f64, FormatError> {
    c.f32(field).map(f64::from)
}

fn attitude(c: &mut Cursor<'_>, header: PacketHeader) -> Result<Attitude, FormatError> {
    c.skip(8, "Reserved2")?;
    let epoch_us = c.u32("EpochMicroseconds")?;
    let source_epoch = c.u32("SourceEpoch")?;
    let pitch_deg = f(c, "Pitch")?;
    let roll_deg = f(c, "Roll")?;
    let heave_m = f(c, "Heave")?;
    let yaw_deg = f(c, "Yaw")?;
    let time_tag_ms = c.u32("TimeTag")?;
    let heading_deg = f(c, "Heading")?;
    let (ymd, hms) = ymdhms(c)?;
    let ms = c.u16("Milliseconds")?;
    if ms > 999 {
        return Err(c.invalid("Milliseconds", format!("{ms} is not 0–999")));
    }
    c.skip(1, "Reserved3")?;
    let time = date_time(c, "attitude date", ymd, hms, f64::from(ms) / 1000.0)?;
    let source_time = (source_epoch != 0).then(|| f64::from(source_epoch) + f64::from(epoch_us) * 1e-6);
    Ok(Attitude {
        header,
        time,
        source_time,
        pitch_deg,
        roll_deg,
        heave_m,
        yaw_deg,
        heading_deg,
        time_tag_ms,
    })
}

fn raw_position(c: &mut Cursor<'_>, header: PacketHeader) -> Result<RawPosition, FormatError> {
    let (ymd, hms) = ymdhms(c)?;
    let tenths_ms = c.u16("MicroSeconds")?;
    if tenths_ms > 9999 {
        return Err(c.invalid("MicroSeconds", format!("{tenths_ms} tenths of ms is not 0–9999")));
    }
    let time = date_time(c, "fix date", ymd, hms, f64::from(tenths_ms) * 1e-4)?;
    let p = RawPosition {
        header,
        time,
        raw_y: c.f64("RawYcoordinate")?,
        raw_x: c.f64("RawXcoordinate")?,
        raw_altitude_m: c.f64("RawAltitude")?,
        pitch_deg: f(c, "Pitch")?,
        roll_deg: f(c, "Roll")?,
        heave_m: f(c, "Heave")?,
        heading_deg: f(c, "Heading")?,
    };
    c.skip(1, "Reserved2")?;
    Ok(p)
}

/// The time fields of types 42 and 84: (date time, source time, time tag).
fn times(c: &mut Cursor<'_>) -> Result<(f64, Option<f64>, u32), FormatError> {
    let (ymd, hms) = ymdhms(c)?;
    let us = c.u32("Microseconds")?;
    if us > 999_999 {
        return Err(c.invalid("Microseconds", format!("{us} is not 0–999999")));
    }
    let source_epoch = c.u32("SourceEpoch")?;
    let time_tag_ms = c.u32("TimeTag")?;
    let time = date_time(c, "source date", ymd, hms, f64::from(us) * 1e-6)?;
    let source_time = (source_epoch != 0).then(|| f64::from(source_epoch) + f64::from(us) * 1e-6);
    Ok((time, source_time, time_tag_ms))
}

fn navigation(c: &mut Cursor<'_>, header: PacketHeader) -> Result<Navigation, FormatError> {
    let (time, source_time, time_tag_ms) = times(c)?;
    let n = Navigation {
        header,
        time,
        source_time,
        time_tag_ms,
        raw_y: c.f64("RawYCoordinate")?,
        raw_x: c.f64("RawXCoordinate")?,
        raw_altitude_m: c.f64("RawAltitude")?,
        time_flag: c.u8("TimeFlag")?,
    };
    c.skip(6, "Reserved1")?;
    Ok(n)
}

fn gyro(c: &mut Cursor<'_>, header: PacketHeader) -> Result<Gyro, FormatError> {
    let (time, source_time, time_tag_ms) = times(c)?;
    let g = Gyro {
        header,
        time,
        source_time,
        time_tag_ms,
        gyro_deg: f(c, "Gyro")?,
        time_flag: c.u8("TimeFlag")?,
    };
    c.skip(26, "Reserved1")?;
    Ok(g)
}

/// Decodes the ping header; `c` is positioned just after the packet header.
fn ping_header(c: &mut Cursor<'_>) -> Result<PingHeader, FormatError> {
    let start = c.pos() - PACKET_HEADER_LEN;
    let (ymd, hms) = ymdhms(c)?;
    let hs = c.u8("HSeconds")?;
    if hs > 99 {
        return Err(c.invalid("HSeconds", format!("{hs} is not 0–99")));
    }
    let time = date_time(c, "ping date", ymd, hms, f64::from(hs) / 100.0)?;
    let julian_day = c.u16("JulianDay")?;
    let event_number = c.u32("EventNumber")?;
    let ping_number = c.u32("PingNumber")?;
    let sound_velocity_mps = f(c, "SoundVelocity")?;
    let ocean_tide_m = f(c, "OceanTide")?;
    let at = |c: &mut Cursor<'_>, off: usize| c.seek(start + off, "ping header");
    at(c, 64)?;
    let water_temperature_c = f(c, "WaterTemperature")?;
    at(c, 72)?;
    let computed_sound_velocity_mps = f(c, "ComputedSoundVelocity")?;
    at(c, 120)?;
    let ship_speed_knots = f(c, "ShipSpeed")?;
    let ship_gyro_deg = f(c, "ShipGyro")?;
    let ship_y = c.f64("ShipYcoordinate")?;
    let ship_x = c.f64("ShipXcoordinate")?;
    at(c, 160)?;
    let sensor_y = c.f64("SensorYcoordinate")?;
    let sensor_x = c.f64("SensorXcoordinate")?;
    at(c, 192)?;
    let sensor_depth_m = f(c, "SensorDepth")?;
    let sensor_primary_altitude_m = f(c, "SensorPrimaryAltitude")?;
    f(c, "SensorAuxAltitude")?;
    let sensor_pitch_deg = f(c, "SensorPitch")?;
    let sensor_roll_deg = f(c, "SensorRoll")?;
    let sensor_heading_deg = f(c, "SensorHeading")?;
    let heave_m = f(c, "Heave")?;
    let yaw_deg = f(c, "Yaw")?;
    let attitude_time_tag_ms = c.u32("AttitudeTimeTag")?;
    f(c, "DOT")?;
    let nav_fix_milliseconds = c.u32("NavFixMilliseconds")?;
    at(c, PING_HEADER_LEN)?;
    Ok(PingHeader {
        time,
        julian_day,
        event_number,
        ping_number,
        sound_velocity_mps,
        ocean_tide_m,
        computed_sound_velocity_mps,
        water_temperature_c,
        ship_speed_knots,
        ship_gyro_deg,
        ship_y,
        ship_x,
        sensor_y,
        sensor_x,
        sensor_depth_m,
        sensor_primary_altitude_m,
        sensor_pitch_deg,
        sensor_roll_deg,
        sensor_heading_deg,
        heave_m,
        yaw_deg,
        attitude_time_tag_ms,
        nav_fix_milliseconds,
    })
}

/// Decodes one complete, framed packet (`pkt` starts at its magic number
/// and is `NumBytesThisRecord` long; `offset` is its file offset).
pub fn decode_packet(pkt: &[u8], offset: u64) -> Result<Packet, FormatError> {
    let t = pkt.get(2).copied().unwrap_or(0);
    let mut c = Cursor::new(pkt, offset, Endian::Little, label(t));
    let header = packet_header(&mut c, offset)?;
    let n = header.num_bytes_this_record as usize;
    if n < PACKET_HEADER_LEN || n > pkt.len() {
        return Err(c.invalid(
            "NumBytesThisRecord",
            format!("{n} bytes claimed, {} in the packet", pkt.len()),
        ));
    }
    let mut c = Cursor::new(pkt.get(..n).unwrap_or(pkt), offset, Endian::Little, label(t));
    c.seek(PACKET_HEADER_LEN, "packet header")?;
    Ok(match header.header_type {
        header_type::ATTITUDE => Packet::Attitude(attitude(&mut c, header)?),
        header_type::POS_RAW_NAVIGATION => Packet::RawPosition(raw_position(&mut c, header)?),
        header_type::NAVIGATION => Packet::Navigation(navigation(&mut c, header)?),
        header_type::SOURCETIME_GYRO => Packet::Gyro(gyro(&mut c, header)?),
        header_type::QINSY_R2SONIC_BATHY | header_type::R2SONIC_BATHY => {
            let ping = ping_header(&mut c)?;
            let rest = c.bytes(c.remaining(), "BTH0")?;
            let bth0 = decode_bth0(rest, offset + PING_HEADER_LEN as u64)?;
            Packet::Bathy(Box::new(Bathy { header, ping, bth0 }))
        }
        _ => Packet::Other(header),
    })
}

/// XTF packet framing rules.
#[derive(Debug, Clone, Copy)]
pub struct Framing;

impl framing::Framing for Framing {
    const HEAD: usize = PACKET_HEADER_LEN;
    const UNIT: &'static str = "packet";

    fn total_len(&self, head: &[u8]) -> Option<u64> {
        if head.get(..2)? != MAGIC.to_le_bytes() {
            return None;
        }
        let t = *head.get(2)?;
        let n = u32::from_le_bytes(*head.get(10..14)?.first_chunk::<4>()?);
        if (n as usize) < PACKET_HEADER_LEN || fixed_size(t).is_some_and(|s| s != n) {
            return None;
        }
        Some(u64::from(n))
    }

    fn verify(&self, pkt: &[u8], _offset: u64) -> Verdict {
        let t = pkt.get(2).copied().unwrap_or(0);
        if matches!(t, header_type::QINSY_R2SONIC_BATHY | header_type::R2SONIC_BATHY)
            && pkt.get(PING_HEADER_LEN..PING_HEADER_LEN + 4) != Some(b"BTH0")
        {
            return Verdict::Skip(format!("{}: no BTH0 record after the ping header", label(t)));
        }
        Verdict::Ok
    }
}

/// Reads up to `n` bytes at `at` (fewer at the end of the stream).
fn read_upto<R: Read + Seek>(inner: &mut R, at: u64, n: usize, file: &Path) -> Result<Vec<u8>, FormatError> {
    inner
        .seek(SeekFrom::Start(at))
        .map_err(|e| FormatError::io(file, at, e))?;
    let mut out = Vec::new();
    inner
        .take(n as u64)
        .read_to_end(&mut out)
        .map_err(|e| FormatError::io(file, at, e))?;
    Ok(out)
}

/// The XTF decoder of [`super::Reader`]: holds the file header read before
/// the packets.
#[derive(Debug, Clone, Default)]
pub struct Decoder {
    /// The file header, if the file starts with a sound one.
    pub(crate) file_header: Option<FileHeader>,
}

impl Decode for Decoder {
    type Datagram = Packet;
    type Framing = Framing;

    /// Decodes the file header; a missing or damaged one is a warning
    /// (packets are then looked for from byte 1024), not an error.
    fn start<R: Read + Seek>(inner: &mut R, file: &Path) -> Result<Start<Self>, FormatError> {
        let len = inner.seek(SeekFrom::End(0)).map_err(|e| FormatError::io(file, 0, e))?;
        let want = (FILE_HEADER_LEN + PACKET_HEADER_LEN).min(usize::try_from(len).unwrap_or(usize::MAX));
        let mut head = read_upto(inner, 0, want, file)?;
        let mut notes: Vec<(u64, String)> = Vec::new();
        let mut start = FILE_HEADER_LEN as u64;
        let mut file_header = None;
        if head.len() < FILE_HEADER_LEN {
            notes.push((
                0,
                format!(
                    "file ends inside the {FILE_HEADER_LEN}-byte XTF file header ({} bytes); no packets",
                    head.len()
                ),
            ));
            start = len;
        } else {
            let packet_at_1024 = head
                .get(FILE_HEADER_LEN..)
                .is_some_and(|h| Framing.total_len(h).is_some());
            head.truncate(FILE_HEADER_LEN);
            match decode_file_header(&head) {
                Err(e) => notes.push((
                    0,
                    format!(
                        "{}; no file header, looking for packets from byte {FILE_HEADER_LEN}",
                        e.with_file(file)
                    ),
                )),
                Ok(h) => {
                    let claimed = h.claimed_len();
                    if claimed > FILE_HEADER_LEN as u64 {
                        let why = if packet_at_1024 {
                            Some("a packet starts at byte 1024")
                        } else if claimed > len {
                            Some("the file is shorter")
                        } else {
                            None
                        };
                        match why {
                            Some(why) => notes.push((
                                0,
                                format!(
                                    "file header claims {} channels ({claimed} header bytes) but {why}; \
                                     reading packets from byte {FILE_HEADER_LEN}",
                                    h.total_channels()
                                ),
                            )),
                            None => {
                                let extra = read_upto(
                                    inner,
                                    FILE_HEADER_LEN as u64,
                                    (claimed - FILE_HEADER_LEN as u64) as usize,
                                    file,
                                )?;
                                head.extend_from_slice(&extra);
                                start = claimed;
                            }
                        }
                    }
                    // With the extra blocks read, decode again for their channels.
                    file_header = Some(if start > FILE_HEADER_LEN as u64 {
                        decode_file_header(&head).ok().unwrap_or(h)
                    } else {
                        h
                    });
                }
            }
        }
        Ok(Start {
            framing: Framing,
            decoder: Decoder { file_header },
            at: start,
            notes,
        })
    }

    fn decode(&mut self, pkt: &[u8], offset: u64, _framing: &Framing) -> Result<Packet, FormatError> {
        decode_packet(pkt, offset)
    }
}
