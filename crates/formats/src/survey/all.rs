//! `.all` → survey.
//!
//! * Installation from the start-of-line `I` datagram: TX array = `S1`
//!   (`tx_array_for_serial`), RX array from the datagram serial
//!   (`rx_array_for_serial`: STC 3 `R1S` → S2, `R2S` → S3; a single-head
//!   system without an `S2` entry, e.g. the EM2040C, uses `S1` for both);
//!   mounts `S{n}R/P/H` (composed heading, pitch, roll like wobble's
//!   `Mount`); motion sensor `MS*` (or `NS*` when the active `A` stream is
//!   sensor 2); waterline `WLZ`; sound speed at the arrays = median `N`
//!   sound speed of the head. The `I` datagram holds no internal array
//!   offsets: EM2040 three-sector pings get Kongsberg's sector phase
//!   centres ([`super::sectors::for_all_model`]).
//! * Attitude from the active `A` stream (roll-in-use descriptor bit).
//! * Navigation from the active position system's `P` datagrams (system
//!   descriptor bit 7; else all), time = datagram time, moved from the
//!   antenna `P{n}X/Y/Z` to the motion sensor. With `P{n}M=1` the sonar
//!   motion-corrected the positions (they differ from the NMEA input; in
//!   the files here with `P1M=0` they equal it), so only the heading turns
//!   the antenna offset; otherwise the full attitude does. XYZ 88
//!   across/along distances are relative to this same point.
//! * Profile: the last `U` datagram taken into use before the first ping
//!   (else the first), depths below the water line.

use std::path::Path;

use wobble_frames::Mount;
use wobble_survey::{BeamRecord, Installation, Ping, Survey};

use super::common::{
    CounterUnwrap, Fix, NavigationOptions, RawAttitude, attitude_series, keep_covered_pings, median, navigation,
    profile_and_array_speed, sound_speed_profile,
};
use super::{ReadOptions, SurveyRead, survey_error};
use crate::FormatError;
use crate::all::{self, SensorDescriptor};

pub(super) fn read(path: &Path, options: &ReadOptions, head: Option<u8>) -> Result<Vec<SurveyRead>, FormatError> {
    let file = all::File::read(path)?;
    surveys(&file, options, head).map_err(|reason| survey_error(path, reason))
}

/// The RX heads of the file: (head number 1-based, serial), in head order.
pub(crate) fn rx_heads(file: &all::File) -> Vec<(u8, u16)> {
    let inst = file.installation_parameters();
    let mut heads: Vec<(u8, u16)> = file
        .rx_serials()
        .into_iter()
        .map(|s| {
            let array = inst.and_then(|i| i.rx_array_for_serial(s)).unwrap_or(2);
            (array, s)
        })
        .collect();
    heads.sort();
    heads
        .into_iter()
        .enumerate()
        .map(|(i, (_, s))| (i as u8 + 1, s))
        .collect()
}

/// Converts `file`: every RX head (`head` = `None`) or one.
pub(crate) fn surveys(file: &all::File, options: &ReadOptions, head: Option<u8>) -> Result<Vec<SurveyRead>, String> {
    let heads = rx_heads(file);
    if heads.is_empty() {
        return Err("no raw range and angle 78 (N) datagrams".into());
    }
    let selected: Vec<(u8, u16)> = match head {
        None => heads.clone(),
        Some(h) => {
            let one: Vec<(u8, u16)> = heads.iter().copied().filter(|&(n, _)| n == h).collect();
            if one.is_empty() {
                return Err(format!(
                    "RX head {h} requested, the file has {} RX head(s)",
                    heads.len()
                ));
            }
            one
        }
    };
    let mut out = Vec::new();
    for (number, serial) in selected {
        let mut warnings: Vec<String> = file.warnings.iter().map(|w| w.to_string()).collect();
        if head.is_some() && heads.len() > 1 {
            warnings.push(format!(
                "the file has {} RX heads with different mounts; read head {number} (serial {serial}) only \
                 (read_surveys gives one survey per head)",
                heads.len()
            ));
        }
        let (survey, description, origin_deg) = convert(file, options, number, serial, &mut warnings)?;
        out.push(SurveyRead {
            survey,
            warnings,
            rx_head: number,
            rx_serial: Some(u32::from(serial)),
            description,
            origin_deg,
        });
    }
    Ok(out)
}

fn convert(
    file: &all::File,
    options: &ReadOptions,
    head: u8,
    serial: u16,
    warnings: &mut Vec<String>,
) -> Result<(Survey, String, (f64, f64)), String> {
    let inst = file
        .installation_parameters()
        .ok_or("no installation parameters (I datagram)")?;
    // Attitude: the active motion sensor.
    let descriptor = file.active_attitude_descriptor().ok_or("no attitude (A datagrams)")?;
    if file.attitude_descriptors().len() > 1 {
        warnings.push(format!(
            "{} attitude streams; using the active one (sensor descriptor {descriptor})",
            file.attitude_descriptors().len()
        ));
    }
    let sensor = SensorDescriptor(descriptor).sensor_number();
    let ms = match inst.motion_sensor(sensor) {
        Some(m) => m,
        None => {
            warnings.push(format!(
                "no installation entry for motion sensor {sensor}: assumed at the vessel reference point"
            ));
            crate::all::ArrayInstallation {
                position_m: glam::DVec3::ZERO,
                roll_deg: 0.0,
                pitch_deg: 0.0,
                heading_deg: 0.0,
            }
        }
    };
    let (off_r, off_p, off_h) = if options.apply_motion_sensor_offsets {
        (ms.roll_deg, ms.pitch_deg, ms.heading_deg)
    } else {
        (0.0, 0.0, 0.0)
    };
    let raw: Vec<RawAttitude> = file
        .attitude_stream(descriptor)
        .iter()
        .map(|s| RawAttitude {
            time: s.time,
            roll_deg: s.roll_deg - off_r,
            pitch_deg: s.pitch_deg - off_p,
            heading_deg: s.heading_deg - off_h,
            heave_up_m: -s.heave_m,
        })
        .collect();
    let attitude = attitude_series(raw, "attitude (A)", warnings)?;

    // Navigation: the active position system, moved from its antenna.
    let active: Vec<_> = file
        .positions
        .iter()
        .filter(|p| p.system_descriptor & 0x80 != 0)
        .collect();
    let positions: Vec<_> = if active.is_empty() {
        file.positions.iter().collect()
    } else {
        active
    };
    let system = positions
        .first()
        .map(|p| (p.system_descriptor & 0x03).max(1))
        .unwrap_or(1);
    let antenna = inst.position_sensor(system).unwrap_or_else(|| {
        warnings.push(format!(
            "no installation entry for position system {system}: antenna assumed at the reference point"
        ));
        ms.position_m
    });
    let fixes: Vec<Fix> = positions
        .iter()
        .map(|p| Fix {
            time: p.header.time(),
            lat_deg: p.latitude_deg,
            lon_deg: p.longitude_deg,
            speed_m_s: p.speed_m_s,
            course_deg: p.course_deg,
        })
        .collect();
    // With P{n}M=1 the sonar motion-corrected the positions (roll and pitch)
    // to the antenna's footprint: only the heading turns the offset.
    let motion_corrected = inst.get_u32(&format!("P{system}M")) == Some(1);
    let (nav, frame) = navigation(
        &fixes,
        antenna - ms.position_m,
        &attitude,
        motion_corrected,
        NavigationOptions {
            extrapolate_s: options.nav_extrapolation_s,
            origin_deg: options.origin_deg,
        },
        "position (P)",
        warnings,
    )?;

    // Arrays.
    let tx_n = inst.tx_array_for_serial(serial);
    let rx_n = inst.rx_array_for_serial(serial).unwrap_or(2);
    let tx = inst
        .array(tx_n)
        .ok_or(format!("no installation entry for TX array S{tx_n}"))?;
    let (rx, rx_used) = match inst.array(rx_n) {
        Some(a) => (a, rx_n),
        None => {
            // EM2040C and other single-head systems list only S1.
            let a = inst
                .array(1)
                .ok_or(format!("no installation entry for RX array S{rx_n}"))?;
            warnings.push(format!(
                "no S{rx_n} installation entry: RX array taken as S1 (single head)"
            ));
            (a, 1)
        }
    };
    let waterline = inst.waterline_m().unwrap_or_else(|| {
        warnings.push("no water line (WLZ) in the installation: taken at the reference point".into());
        0.0
    });

    // Pings of this head, in time order.
    let mut raws: Vec<_> = file
        .raw_range_angle
        .iter()
        .filter(|n| n.header.serial == serial)
        .collect();
    raws.sort_by(|a, b| a.header.time().total_cmp(&b.header.time()));
    let sound_speed = median(raws.iter().map(|n| n.sound_speed_m_s)).ok_or("no N datagram")?;
    if let (Some(lo), Some(hi)) = (
        raws.iter().map(|n| n.sound_speed_m_s).reduce(f64::min),
        raws.iter().map(|n| n.sound_speed_m_s).reduce(f64::max),
    ) && hi - lo > 0.5
    {
        warnings.push(format!(
            "sound speed at the transducer varies {lo}–{hi} m/s; using the median {sound_speed} m/s"
        ));
    }
    let mut unwrap = CounterUnwrap::default();
    let mut pings: Vec<Ping> = Vec::with_capacity(raws.len());
    let (mut empty, mut repeated) = (0usize, 0usize);
    for n in &raws {
        let number = unwrap.next(n.header.counter);
        if pings.last().is_some_and(|p| p.ping >= number) {
            repeated += 1;
            continue;
        }
        let t0 = n.header.time();
        let beams: Vec<BeamRecord> = n
            .beams
            .iter()
            .enumerate()
            .filter(|(_, b)| b.is_valid() && (options.keep_cleaned_beams || b.cleaning_info >= 0))
            .filter(|(_, b)| b.two_way_travel_time_s > 0.0 && b.pointing_angle_deg.abs() < 89.0)
            .filter_map(|(i, b)| {
                let sector = n.tx_sectors.get(usize::from(b.sector_index))?;
                Some(BeamRecord {
                    beam: i as u32,
                    tx_time_s: t0 + sector.transmit_delay_s,
                    twtt_s: b.two_way_travel_time_s,
                    tx_steer_rad: sector.tilt_angle_deg.to_radians(),
                    // .all pointing angles are positive to port.
                    rx_steer_rad: -b.pointing_angle_deg.to_radians(),
                    sector: u16::from(b.sector_index),
                })
            })
            .filter(|b| b.tx_time_s.is_finite() && b.tx_steer_rad.abs() < 1.5)
            .collect();
        if beams.is_empty() {
            empty += 1;
            continue;
        }
        pings.push(Ping::from_records(number, beams).map_err(|e| e.to_string())?);
    }
    if empty > 0 {
        warnings.push(format!("{empty} pings without a valid detection dropped"));
    }
    if repeated > 0 {
        warnings.push(format!("{repeated} N datagrams repeating a ping counter dropped"));
    }
    let pings = keep_covered_pings(pings, attitude.span_s(), nav.span_s(), warnings);

    // Profile.
    let first_ping = raws.first().map(|n| n.header.time()).unwrap_or(f64::NEG_INFINITY);
    let profile = file
        .sound_speed_profiles
        .iter()
        .rfind(|u| u.header.time() <= first_ping)
        .or_else(|| file.sound_speed_profiles.first());
    if file.sound_speed_profiles.len() > 1 {
        warnings.push(format!(
            "{} sound speed profiles; using the one in use at the first ping",
            file.sound_speed_profiles.len()
        ));
    }
    let svp =
        profile.and_then(|u| sound_speed_profile(u.points.iter().map(|p| (p.depth_m, p.sound_speed_m_s)), warnings));
    let (svp, sound_speed) = profile_and_array_speed(
        options.array_sound_speed,
        svp,
        tx.position_m.z - waterline,
        sound_speed,
        warnings,
    );
    let model = raws.first().map(|n| n.header.model).unwrap_or(0);
    let installation = Installation {
        lever_arm_tx_m: tx.position_m - ms.position_m,
        lever_arm_rx_m: rx.position_m - ms.position_m,
        mount_tx: Mount::from_degrees(tx.roll_deg, tx.pitch_deg, tx.heading_deg),
        mount_rx: Mount::from_degrees(rx.roll_deg, rx.pitch_deg, rx.heading_deg),
        ref_below_waterline_m: ms.position_m.z - waterline,
        sound_speed_ms: sound_speed,
        ray_origin: options.ray_origin,
        tx_sector_offsets: super::sectors::for_all_model(model),
    };
    let description = format!("EM{model} .all, RX head {head} (serial {serial}, TX S{tx_n}, RX S{rx_used})");
    let survey = Survey::new(installation, attitude, nav, pings, svp)
        .map_err(|e| e.to_string())?
        .with_origin(frame);
    Ok((survey, description, frame.origin_deg()))
}
