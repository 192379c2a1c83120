//! The little-endian XTF packets: the 14-byte packet header every packet
//! starts with, attitude (3), raw position (107), navigation (42), gyro
//! (84) and the 256-byte ping header (`XTFPINGHEADER`) in front of the
//! R2Sonic bathymetry of types 65 and 68.
//!
//! Offsets and sign conventions follow the Triton "eXtended Triton Format
//! (XTF)" description, revision X41: pitch positive **nose up**, roll
//! positive **to starboard** (starboard down), heave positive **up**
//! (Isis reverses an MRU's down-positive heave before storing it), yaw
//! positive turning right, heading in degrees from north. Times are
//! seconds since 1970-01-01 from the packet's own date fields.

use serde::Serialize;

use crate::FormatError;
use crate::all::days_from_civil;
use crate::cursor::Cursor;

/// Bytes of the header every XTF packet starts with.
pub const PACKET_HEADER_LEN: usize = 14;
/// Bytes of the `XTFPINGHEADER` in front of a ping's data.
pub const PING_HEADER_LEN: usize = 256;

/// The 14-byte header of every XTF packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct PacketHeader {
    /// Byte offset of the packet (of its magic number) in the file.
    pub offset: u64,
    /// `HeaderType` (see [`super::header_type`]).
    pub header_type: u8,
    /// `SubChannelNumber` (byte 3): for bathymetry the head; a serial port
    /// for raw serial packets; reserved in types 42 and 84.
    pub sub_channel_number: u8,
    /// `NumChansToFollow` (bytes 4–5).
    pub num_chans_to_follow: u16,
    /// `NumBytesThisRecord`: the whole packet, this header and any padding
    /// to a multiple of 64 bytes included.
    pub num_bytes_this_record: u32,
}

impl PacketHeader {
    /// The XTF constant name of the packet type, e.g. `"ATTITUDE"`.
    pub fn type_name(&self) -> &'static str {
        super::header_type_name(self.header_type)
    }
}

pub(crate) fn packet_header(c: &mut Cursor<'_>, offset: u64) -> Result<PacketHeader, FormatError> {
    let magic = c.u16("MagicNumber")?;
    if magic != super::MAGIC {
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
pub(crate) fn date_time(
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

/// An attitude packet (type 3, `XTFATTITUDEDATA`, 64 bytes): one sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Attitude {
    /// Packet header.
    pub header: PacketHeader,
    /// Sample time from the date fields (`Year` … `Milliseconds`), s since
    /// 1970-01-01 (millisecond resolution).
    pub time: f64,
    /// `SourceEpoch + EpochMicroseconds × 10⁻⁶`, s since 1970-01-01, when
    /// `SourceEpoch` is not zero (QINSy leaves it zero).
    pub source_time: Option<f64>,
    /// `Pitch`, degrees, positive nose up.
    pub pitch_deg: f64,
    /// `Roll`, degrees, positive roll to starboard (starboard down).
    pub roll_deg: f64,
    /// `Heave`, m, positive up.
    pub heave_m: f64,
    /// `Yaw`, degrees, positive turning right (QINSy writes 0).
    pub yaw_deg: f64,
    /// `Heading`, degrees from north, as the MRU reports it.
    pub heading_deg: f64,
    /// `TimeTag`: system time reference, ms (matches the ping header's
    /// `AttitudeTimeTag`).
    pub time_tag_ms: u32,
}

pub(crate) fn attitude(c: &mut Cursor<'_>, header: PacketHeader) -> Result<Attitude, FormatError> {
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

/// A raw position packet (type 107, `XTFPOSRAWNAVIGATION`, 64 bytes).
///
/// Coordinates are as the navigation source gave them: with the file
/// header's `NavUnits` = 3 (the sample file) `raw_y` is latitude and
/// `raw_x` longitude in degrees; with `NavUnits` = 0 northing and easting
/// in metres. The datum is not recorded per packet (the file header names
/// a spheroid, e.g. `"GRS 1980"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RawPosition {
    /// Packet header.
    pub header: PacketHeader,
    /// Fix time from the date fields and `MicroSeconds` (which holds tenths
    /// of milliseconds, 0–9999), s since 1970-01-01.
    pub time: f64,
    /// `RawYcoordinate`: latitude, degrees (or northing, m).
    pub raw_y: f64,
    /// `RawXcoordinate`: longitude, degrees (or easting, m).
    pub raw_x: f64,
    /// `RawAltitude`, m (can hold an RTK altitude).
    pub raw_altitude_m: f64,
    /// `Pitch`, degrees, positive nose up.
    pub pitch_deg: f64,
    /// `Roll`, degrees, positive roll to starboard.
    pub roll_deg: f64,
    /// `Heave`, m, positive up.
    pub heave_m: f64,
    /// `Heading`, degrees.
    pub heading_deg: f64,
}

pub(crate) fn raw_position(c: &mut Cursor<'_>, header: PacketHeader) -> Result<RawPosition, FormatError> {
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

/// A navigation packet (type 42, `XTFHEADERNAVIGATION`, 64 bytes), decoded
/// as the XTF description defines it (no sample file holds one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Navigation {
    /// Packet header.
    pub header: PacketHeader,
    /// Source time from the date fields and `Microseconds`, s since 1970-01-01.
    pub time: f64,
    /// `SourceEpoch + Microseconds × 10⁻⁶` when `SourceEpoch` is not zero.
    pub source_time: Option<f64>,
    /// `TimeTag`: system reference time, ms.
    pub time_tag_ms: u32,
    /// `RawYCoordinate`: latitude, degrees (or northing, m; see `NavUnits`).
    pub raw_y: f64,
    /// `RawXCoordinate`: longitude, degrees (or easting, m).
    pub raw_x: f64,
    /// `RawAltitude`, m.
    pub raw_altitude_m: f64,
    /// `TimeFlag`: 0 only the receive time is valid, 1 only the source
    /// time, 3 both.
    pub time_flag: u8,
}

pub(crate) fn navigation(c: &mut Cursor<'_>, header: PacketHeader) -> Result<Navigation, FormatError> {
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

/// A source-time gyro packet (type 84, `XTFHEADERGYRO`, 64 bytes), decoded
/// as the XTF description defines it (no sample file holds one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Gyro {
    /// Packet header.
    pub header: PacketHeader,
    /// Source time from the date fields and `Microseconds`, s since 1970-01-01.
    pub time: f64,
    /// `SourceEpoch + Microseconds × 10⁻⁶` when `SourceEpoch` is not zero.
    pub source_time: Option<f64>,
    /// `TimeTag`: system reference time, ms.
    pub time_tag_ms: u32,
    /// `Gyro`: raw heading, degrees (0–360).
    pub gyro_deg: f64,
    /// `TimeFlag`: 0 only the receive time is valid, 1 only the source
    /// time, 3 both.
    pub time_flag: u8,
}

pub(crate) fn gyro(c: &mut Cursor<'_>, header: PacketHeader) -> Result<Gyro, FormatError> {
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

/// The fields of the 256-byte `XTFPINGHEADER` (a subset: time, counters,
/// sound velocity, navigation and the attitude closest to the ping). For
/// multibeam work prefer the attitude packets: these values are the ones
/// received closest in time to the ping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PingHeader {
    /// Ping time from the date fields and `HSeconds` (hundredths), s since
    /// 1970-01-01. In the sample file it is the BTH0 H0 time truncated to
    /// 10 ms (0–9.5 ms earlier).
    pub time: f64,
    /// `JulianDay`: day of the year.
    pub julian_day: u16,
    /// `EventNumber`.
    pub event_number: u32,
    /// `PingNumber` (equals the H0 ping number in the sample file).
    pub ping_number: u32,
    /// `SoundVelocity` as stored, m/s: XTF writers store **half** the sound
    /// speed (one-way, 757.5 in the sample file where H0 says 1515).
    pub sound_velocity_mps: f64,
    /// `OceanTide`, m.
    pub ocean_tide_m: f64,
    /// `ComputedSoundVelocity`, m/s.
    pub computed_sound_velocity_mps: f64,
    /// `WaterTemperature`, °C.
    pub water_temperature_c: f64,
    /// `ShipSpeed`, knots.
    pub ship_speed_knots: f64,
    /// `ShipGyro`, degrees.
    pub ship_gyro_deg: f64,
    /// `ShipYcoordinate`: latitude, degrees (or northing, m).
    pub ship_y: f64,
    /// `ShipXcoordinate`: longitude, degrees (or easting, m).
    pub ship_x: f64,
    /// `SensorYcoordinate`: latitude, degrees (or northing, m).
    pub sensor_y: f64,
    /// `SensorXcoordinate`: longitude, degrees (or easting, m).
    pub sensor_x: f64,
    /// `SensorDepth`, m below the surface (positive down).
    pub sensor_depth_m: f64,
    /// `SensorPrimaryAltitude`, m above the seabed.
    pub sensor_primary_altitude_m: f64,
    /// `SensorPitch`, degrees, positive nose up.
    pub sensor_pitch_deg: f64,
    /// `SensorRoll`, degrees, positive roll to starboard.
    pub sensor_roll_deg: f64,
    /// `SensorHeading`, degrees.
    pub sensor_heading_deg: f64,
    /// `Heave`, m, positive up.
    pub heave_m: f64,
    /// `Yaw`, degrees, positive turning right.
    pub yaw_deg: f64,
    /// `AttitudeTimeTag`, ms (the time tag of the attitude packets).
    pub attitude_time_tag_ms: u32,
    /// `NavFixMilliseconds`: millisecond clock when the fix arrived.
    pub nav_fix_milliseconds: u32,
}

/// Decodes the ping header; `c` is positioned just after the packet header.
pub(crate) fn ping_header(c: &mut Cursor<'_>) -> Result<PingHeader, FormatError> {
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
