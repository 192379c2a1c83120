//! `.kmall` → survey.
//!
//! * Installation from `#IIP`: TX = `TRAI_TX{txTransducerInd+1}`, RX =
//!   `TRAI_RX{rxTransducerInd+1}`, or `TRAI_HD1` for single-head systems
//!   (EM2040P). Lever arm = `X/Y/Z` plus the array's internal acoustic-centre
//!   offset rotated by its mount (`ICX/ICY/ICZ` of a TX array or head, the
//!   centre sector; `IX/IY/IZ` of an RX array; `IRX/IRY/IRZ` of a head), minus
//!   the active motion sensor `ATTI_n X/Y/Z`. The port and starboard TX
//!   sectors of three-sector pings leave from their own phase centres
//!   (`IPX…`, `ISX…` relative to `ICX…`, vessel frame:
//!   [`super::sectors::from_iip_fields`]). Water line `EMXI:SWLZ`; sound
//!   speed at the arrays = median `soundSpeedAtTxDepth` of the `#MRZ`.
//! * Attitude from the active `#SKM` sensor (status bit 0, else the first),
//!   KM binary samples; heave is positive down in KM binary and negated.
//! * Navigation from `#SPO` corrected positions (vessel reference point,
//!   time from the sensor), moved to the motion sensor.
//! * One ping per `#MRZ` of the selected RX transducer: ping number =
//!   `pingCnt` (unwrapped) × max `rxFansPerPing` + `rxFanIndex`; beam =
//!   `soundingIndex`; only valid main detections (`detectionType` 0 with a
//!   detection method), beam angle re RX converted to starboard positive.
//! * Profile: the first `#SVP`.

use std::path::Path;

use glam::DVec3;
use wobble_frames::Mount;
use wobble_survey::{BeamRecord, Installation, Ping, Survey};

use super::common::{
    CounterUnwrap, Fix, NavigationOptions, RawAttitude, attitude_series, keep_covered_pings, median, navigation,
    profile_and_array_speed, sound_speed_profile,
};
use super::{ReadOptions, SurveyRead, survey_error};
use crate::FormatError;
use crate::kmall::{self, Iip};

pub(super) fn read(path: &Path, options: &ReadOptions, head: Option<u8>) -> Result<Vec<SurveyRead>, FormatError> {
    let file = kmall::File::read(path)?;
    surveys(&file, options, head).map_err(|reason| survey_error(path, reason))
}

/// An installation entry: lever arm (with internal offset) and mount.
struct Array {
    name: String,
    serial: Option<u32>,
    lever_m: DVec3,
    mount: Mount,
}

fn field(iip: &Iip, entry: &str, key: &str) -> Option<f64> {
    iip.fields(entry)
        .iter()
        .find(|(k, _)| k == key)
        .and_then(|(_, v)| v.parse::<f64>().ok())
}

fn array(iip: &Iip, names: &[String], internal: [&str; 3]) -> Option<Array> {
    let name = names.iter().find(|n| iip.transducer(n).is_some())?;
    let t = iip.transducer(name)?;
    let mount = Mount::from_degrees(t.roll_deg, t.pitch_deg, t.heading_deg);
    let offset = DVec3::new(
        field(iip, name, internal[0]).unwrap_or(0.0),
        field(iip, name, internal[1]).unwrap_or(0.0),
        field(iip, name, internal[2]).unwrap_or(0.0),
    );
    Some(Array {
        name: name.clone(),
        serial: t.serial,
        lever_m: t.position_m + mount.r_vessel_from_array().apply(offset),
        mount,
    })
}

/// The active `ATTI_n` entry: position and roll/pitch/heading offsets.
fn motion_sensor(iip: &Iip) -> (DVec3, [f64; 3]) {
    for n in 1..=2 {
        let name = format!("ATTI_{n}");
        let f = iip.fields(&name);
        if f.iter().any(|(k, v)| k == "U" && v == "ACTIVE") {
            let g = |k: &str| field(iip, &name, k).unwrap_or(0.0);
            return (DVec3::new(g("X"), g("Y"), g("Z")), [g("R"), g("P"), g("H")]);
        }
    }
    (DVec3::ZERO, [0.0; 3])
}

pub(crate) fn surveys(file: &kmall::File, options: &ReadOptions, head: Option<u8>) -> Result<Vec<SurveyRead>, String> {
    if file.mrz.is_empty() {
        return Err("no #MRZ datagrams".into());
    }
    let mut heads: Vec<u8> = file.mrz.iter().map(|m| m.common.rx_transducer_ind).collect();
    heads.sort_unstable();
    heads.dedup();
    let selected: Vec<u8> = match head {
        None => heads.clone(),
        Some(h) => {
            let idx = h.saturating_sub(1);
            if !heads.contains(&idx) {
                return Err(format!(
                    "RX head {h} requested, the file has {} RX head(s)",
                    heads.len()
                ));
            }
            vec![idx]
        }
    };
    let mut out = Vec::new();
    for rx_ind in selected {
        let mut warnings: Vec<String> = file.warnings.iter().map(|w| w.to_string()).collect();
        if head.is_some() && heads.len() > 1 {
            warnings.push(format!(
                "the file has {} RX transducers; read RX transducer {} only (read_surveys gives one survey per head)",
                heads.len(),
                rx_ind + 1
            ));
        }
        let one = convert(file, options, rx_ind, &mut warnings)?;
        out.push(SurveyRead {
            survey: one.survey,
            warnings,
            rx_head: rx_ind + 1,
            rx_serial: one.serial,
            description: one.description,
            origin_deg: one.origin_deg,
        });
    }
    Ok(out)
}

/// One RX transducer's survey and what [`SurveyRead`] says of it.
struct Converted {
    survey: Survey,
    description: String,
    serial: Option<u32>,
    origin_deg: (f64, f64),
}

fn convert(
    file: &kmall::File,
    options: &ReadOptions,
    rx_ind: u8,
    warnings: &mut Vec<String>,
) -> Result<Converted, String> {
    let iip = file.iip.first().ok_or("no installation parameters (#IIP)")?;
    let mrz: Vec<_> = {
        let mut v: Vec<_> = file
            .mrz
            .iter()
            .filter(|m| m.common.rx_transducer_ind == rx_ind)
            .collect();
        v.sort_by(|a, b| a.header.time().total_cmp(&b.header.time()));
        v
    };
    let tx_ind = mrz.first().map(|m| m.common.tx_transducer_ind).unwrap_or(0);
    let tx = array(
        iip,
        &[format!("TRAI_TX{}", tx_ind + 1), "TRAI_HD1".to_string()],
        ["ICX", "ICY", "ICZ"],
    )
    .ok_or("no TX transducer (TRAI_TX / TRAI_HD) in #IIP")?;
    let rx_names = [format!("TRAI_RX{}", rx_ind + 1), format!("TRAI_HD{}", rx_ind + 1)];
    let rx = if iip.transducer(&rx_names[0]).is_some() {
        array(iip, &rx_names[..1], ["IX", "IY", "IZ"])
    } else {
        array(iip, &rx_names[1..], ["IRX", "IRY", "IRZ"])
    }
    .ok_or("no RX transducer (TRAI_RX / TRAI_HD) in #IIP")?;
    let (ms, ms_offsets) = motion_sensor(iip);
    let waterline = iip.waterline_m().unwrap_or_else(|| {
        warnings.push("no water line (EMXI:SWLZ) in #IIP: taken at the reference point".into());
        0.0
    });

    // Attitude.
    let mut systems: Vec<u8> = file.skm.iter().map(|s| s.sensor_system).collect();
    systems.sort_unstable();
    systems.dedup();
    let system = file
        .skm
        .iter()
        .find(|s| s.sensor_status & 1 != 0)
        .or_else(|| file.skm.first())
        .map(|s| s.sensor_system)
        .ok_or("no attitude (#SKM datagrams)")?;
    if systems.len() > 1 {
        warnings.push(format!("several #SKM sensors; using sensor system {system}"));
    }
    let off = if options.apply_motion_sensor_offsets {
        ms_offsets
    } else {
        [0.0; 3]
    };
    let raw: Vec<RawAttitude> = file
        .attitude_stream(system)
        .iter()
        .map(|s| RawAttitude {
            time: s.time,
            roll_deg: s.roll_deg - off[0],
            pitch_deg: s.pitch_deg - off[1],
            heading_deg: s.heading_deg - off[2],
            heave_up_m: -s.heave_m,
        })
        .collect();
    let attitude = attitude_series(raw, "attitude (#SKM)", warnings)?;

    // Navigation: #SPO is at the vessel reference point.
    let fixes: Vec<Fix> = file
        .spo
        .iter()
        .map(|p| {
            let t = if (p.time_from_sensor - p.header.time()).abs() < 2.0 {
                p.time_from_sensor
            } else {
                p.header.time()
            };
            Fix {
                time: t,
                lat_deg: p.corrected_lat_deg,
                lon_deg: p.corrected_long_deg,
                speed_m_s: Some(p.speed_over_ground_m_per_sec),
                course_deg: Some(p.course_over_ground_deg),
            }
        })
        .collect();
    let (nav, frame) = navigation(
        &fixes,
        -ms,
        &attitude,
        false,
        NavigationOptions {
            extrapolate_s: options.nav_extrapolation_s,
            origin_deg: options.origin_deg,
        },
        "position (#SPO)",
        warnings,
    )?;

    let sound_speed = median(mrz.iter().map(|m| m.ping_info.sound_speed_at_tx_depth_m_per_sec)).ok_or("no #MRZ")?;
    let fans = file
        .mrz
        .iter()
        .map(|m| u64::from(m.common.rx_fans_per_ping.max(1)))
        .max()
        .unwrap_or(1);
    let mut unwrap = CounterUnwrap::default();
    let mut pings: Vec<Ping> = Vec::with_capacity(mrz.len());
    let (mut empty, mut repeated, mut partial) = (0usize, 0usize, 0usize);
    for m in &mrz {
        if m.common.num_of_dgms > 1 {
            partial += 1;
        }
        let number = unwrap.next(m.common.ping_cnt) * fans + u64::from(m.common.rx_fan_index) % fans;
        if pings.last().is_some_and(|p| p.ping >= number) {
            repeated += 1;
            continue;
        }
        let t0 = m.header.time();
        let beams: Vec<BeamRecord> = m
            .main_soundings()
            .iter()
            .filter(|s| s.is_valid_main() && s.two_way_travel_time_sec > 0.0 && s.beam_angle_re_rx_deg.abs() < 89.0)
            .filter_map(|s| {
                let sector = m
                    .tx_sectors
                    .iter()
                    .find(|x| x.tx_sector_numb == s.tx_sector_numb)
                    .or_else(|| m.tx_sectors.get(usize::from(s.tx_sector_numb)))?;
                Some(BeamRecord {
                    beam: u32::from(s.sounding_index),
                    tx_time_s: t0 + sector.sector_transmit_delay_sec,
                    twtt_s: s.two_way_travel_time_sec,
                    tx_steer_rad: sector.tilt_angle_re_tx_deg.to_radians(),
                    // beamAngleReRx_deg is positive to port.
                    rx_steer_rad: -s.beam_angle_re_rx_deg.to_radians(),
                    sector: u16::from(s.tx_sector_numb),
                })
            })
            .filter(|b| b.tx_time_s.is_finite() && b.twtt_s.is_finite() && b.tx_steer_rad.abs() < 1.5)
            .collect();
        if beams.is_empty() {
            empty += 1;
            continue;
        }
        let mut beams = beams;
        beams.sort_by_key(|b| b.beam);
        beams.dedup_by_key(|b| b.beam);
        pings.push(Ping::from_records(number, beams).map_err(|e| e.to_string())?);
    }
    if empty > 0 {
        warnings.push(format!("{empty} #MRZ without a valid detection dropped"));
    }
    if repeated > 0 {
        warnings.push(format!("{repeated} #MRZ repeating a ping dropped"));
    }
    if partial > 0 {
        warnings.push(format!("{partial} partitioned #MRZ read part by part (not joined)"));
    }
    let pings = keep_covered_pings(pings, attitude.span_s(), nav.span_s(), warnings);

    if file.svp.len() > 1 {
        warnings.push(format!("{} #SVP profiles; using the first", file.svp.len()));
    }
    let svp = file.svp.first().and_then(|p| {
        sound_speed_profile(
            p.points.iter().map(|x| (x.depth_m, x.sound_velocity_m_per_sec)),
            warnings,
        )
    });
    let (svp, sound_speed) = profile_and_array_speed(
        options.array_sound_speed,
        svp,
        tx.lever_m.z - waterline,
        sound_speed,
        warnings,
    );
    let installation = Installation {
        lever_arm_tx_m: tx.lever_m - ms,
        lever_arm_rx_m: rx.lever_m - ms,
        mount_tx: tx.mount,
        mount_rx: rx.mount,
        ref_below_waterline_m: ms.z - waterline,
        sound_speed_ms: sound_speed,
        ray_origin: options.ray_origin,
        tx_sector_offsets: super::sectors::from_iip_fields(|key| field(iip, &tx.name, key)),
    };
    let model = iip.model().unwrap_or("Kongsberg");
    let description = format!(
        "{model} .kmall, RX transducer {} ({}, TX {})",
        rx_ind + 1,
        rx.name,
        tx.name
    );
    let survey = Survey::new(installation, attitude, nav, pings, svp)
        .map_err(|e| e.to_string())?
        .with_origin(frame);
    Ok(Converted {
        survey,
        description,
        serial: rx.serial,
        origin_deg: frame.origin_deg(),
    })
}
