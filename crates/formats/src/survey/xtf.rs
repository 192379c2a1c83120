//! XTF (R2Sonic `BTH0` bathymetry as QINSy logs it) → survey.
//!
//! * **Installation** from the file header, as far as it goes, with the
//!   user's [`ReadOptions::installation`] over it; a field neither gives is
//!   refused by name ([`InstallationPatch::complete`]), never taken as zero:
//!   - lever arms: the bathymetry channel's `OffsetX/Y/Z` (XTF: X
//!     starboard, Y forward, Z down → wobble x = Y, y = X, z = Z) minus the
//!     motion sensor's `MRUOffsetX/Y/Z`. The channel holds one offset for
//!     the sonar head, used for both arrays (an R2Sonic head's projector
//!     and receiver are a few centimetres apart; give `lever_arm_tx_m` and
//!     `lever_arm_rx_m` to be exact);
//!   - mounts: the channel's `OffsetRoll/Pitch/Yaw` for both arrays (XTF
//!     signs are wobble's: roll starboard down, pitch bow up, yaw
//!     clockwise);
//!   - a channel whose six offsets are all zero gives neither lever arms
//!     nor mounts: loggers write zeros when they were not told;
//!   - the waterline: XTF has no field for it (`ReferencePointHeight` is
//!     the reference point's height above the vertical datum, not below
//!     the static waterline), so `ref_below_waterline_m` must come from
//!     the user;
//!   - sound speed at the arrays: the median H0 `SoundSpeed` (the sonar's
//!     own value, which steered its beams) of the pings with one between
//!     1300 and 1800 m/s. The file has no profile: rays are straight.
//! * **Attitude**: attitude packets (type 3): roll, pitch, heading and
//!   heave, XTF signs = wobble's (heave positive up), at the packet time.
//! * **Navigation**: raw position packets (107), else navigation packets
//!   (42), else the ping headers' sensor positions; latitude and longitude
//!   (`NavUnits` 3; projected coordinates are refused), taken as the
//!   position of the point `NavOffsetX/Y/Z` from which the motion sensor's
//!   offset is subtracted.
//! * **Pings**: one per BTH0 record, numbered by H0 `PingNumber`, transmit
//!   time = H0 time. Beams: the points Q0 flags as a phase or magnitude
//!   detection (all points with a range when there is no Q0), two-way
//!   travel time `R0_Range × R0_ScalingFactor`, rx steering = the A0/A2
//!   angle (re the receive array's normal, positive to starboard: wobble's
//!   sign), tx steering = H0 `TxSteeringVert`. A non-zero H0
//!   `RxMountTilt` is reported, not applied: the mount is the installation's.

use std::path::Path;

use glam::DVec3;
use wobble_frames::Mount;
use wobble_survey::{BeamRecord, InstallationPatch, Ping, Survey};

use super::common::{Fix, NavigationOptions, RawAttitude, attitude_series, keep_covered_pings, median, navigation};
use super::{ReadOptions, SurveyRead, survey_error};
use crate::FormatError;
use crate::xtf::{self, FileHeader};

/// `NavUnits` of geographic coordinates (degrees).
const NAV_UNITS_LAT_LON: u16 = 3;

pub(super) fn read(path: &Path, options: &ReadOptions) -> Result<SurveyRead, FormatError> {
    let file = xtf::File::read(path)?;
    convert(&file, options).map_err(|reason| survey_error(path, reason))
}

/// Wobble vessel frame (x forward, y starboard, z down) from XTF's
/// (X starboard, Y forward, Z down).
fn vessel_from_xtf(x_starboard_m: f64, y_forward_m: f64, z_down_m: f64) -> DVec3 {
    DVec3::new(y_forward_m, x_starboard_m, z_down_m)
}

/// What the file header says of the installation (sound speed aside).
pub(crate) fn header_installation(header: Option<&FileHeader>) -> InstallationPatch {
    let Some(h) = header else {
        return InstallationPatch::default();
    };
    let Some(c) = h.bathymetry_channel() else {
        return InstallationPatch::default();
    };
    let offsets = [
        c.offset_x_m,
        c.offset_y_m,
        c.offset_z_m,
        c.offset_roll_deg,
        c.offset_pitch_deg,
        c.offset_yaw_deg,
    ];
    if offsets.iter().all(|v| *v == 0.0) || offsets.iter().any(|v| !v.is_finite()) {
        return InstallationPatch::default();
    }
    let mru = vessel_from_xtf(h.mru_offset_x_m, h.mru_offset_y_m, h.mru_offset_z_m);
    let arm = vessel_from_xtf(c.offset_x_m, c.offset_y_m, c.offset_z_m) - mru;
    let mount = Mount::from_degrees(c.offset_roll_deg, c.offset_pitch_deg, c.offset_yaw_deg);
    InstallationPatch {
        lever_arm_tx_m: Some(arm),
        lever_arm_rx_m: Some(arm),
        mount_tx: Some(mount),
        mount_rx: Some(mount),
        ..InstallationPatch::default()
    }
}

pub(crate) fn convert(file: &xtf::File, options: &ReadOptions) -> Result<SurveyRead, String> {
    let mut warnings: Vec<String> = file.warnings.iter().map(|w| w.to_string()).collect();
    if file.bathy.is_empty() {
        return Err("no R2Sonic bathymetry packets (XTF types 65 and 68)".into());
    }
    let header = file.file_header.as_ref();
    // The installation first: without it nothing else is worth converting.
    let sound_speed = median(
        file.bathy
            .iter()
            .map(|b| b.bth0.h0.sound_speed_mps)
            .filter(|c| c.is_finite() && (1300.0..1800.0).contains(c)),
    );
    let from_file = InstallationPatch {
        sound_speed_ms: sound_speed,
        ..header_installation(header)
    };
    let installation = options
        .installation
        .overlaid_on(&from_file)
        .complete("the XTF file", options.ray_origin)
        .map_err(|e| e.to_string())?;

    let raw: Vec<RawAttitude> = file
        .attitude
        .iter()
        .map(|a| RawAttitude {
            time: a.time,
            roll_deg: a.roll_deg,
            pitch_deg: a.pitch_deg,
            heading_deg: a.heading_deg,
            heave_up_m: a.heave_m,
        })
        .collect();
    if raw.is_empty() {
        return Err("no attitude packets (XTF type 3)".into());
    }
    let attitude = attitude_series(raw, "attitude (XTF type 3)", &mut warnings)?;

    if let Some(h) = header {
        if h.nav_units != NAV_UNITS_LAT_LON {
            return Err(format!(
                "file header NavUnits {} (projected coordinates): only latitude/longitude (3) is read",
                h.nav_units
            ));
        }
    }
    let (fixes, what): (Vec<Fix>, &str) = if !file.raw_positions.is_empty() {
        let f = file
            .raw_positions
            .iter()
            .map(|p| fix(p.time, p.raw_y, p.raw_x))
            .collect();
        (f, "raw positions (XTF type 107)")
    } else if !file.navigation.is_empty() {
        let f = file.navigation.iter().map(|p| fix(p.time, p.raw_y, p.raw_x)).collect();
        (f, "navigation (XTF type 42)")
    } else {
        let f = file
            .bathy
            .iter()
            .map(|b| fix(b.ping.time, b.ping.sensor_y, b.ping.sensor_x))
            .collect();
        (f, "ping header positions")
    };
    let antenna = header.map_or(DVec3::ZERO, |h| {
        vessel_from_xtf(h.nav_offset_x_m, h.nav_offset_y_m, h.nav_offset_z_m)
            - vessel_from_xtf(h.mru_offset_x_m, h.mru_offset_y_m, h.mru_offset_z_m)
    });
    let (nav, frame) = navigation(
        &fixes,
        antenna,
        &attitude,
        false,
        NavigationOptions {
            extrapolate_s: options.nav_extrapolation_s,
            origin_deg: options.origin_deg,
        },
        what,
        &mut warnings,
    )?;

    let tilted = file.bathy.iter().filter(|b| b.bth0.h0.rx_mount_tilt_rad != 0.0).count();
    if tilted > 0 {
        warnings.push(format!(
            "{tilted} pings give an H0 RxMountTilt: not applied, the receive mount is the installation's"
        ));
    }

    let mut pings = Vec::with_capacity(file.bathy.len());
    let mut seen = std::collections::BTreeSet::new();
    let mut repeated = 0usize;
    for b in &file.bathy {
        let bth0 = &b.bth0;
        if !seen.insert(bth0.h0.ping_number) {
            repeated += 1;
            continue;
        }
        let tx_time_s = bth0.time();
        let tx_steer_rad = bth0.h0.tx_steering_vert_rad;
        let n = bth0
            .points()
            .min(bth0.two_way_travel_time_s.len())
            .min(bth0.angle_rad.len());
        let beams: Vec<BeamRecord> = (0..n)
            .filter(|&i| bth0.is_valid(i))
            .filter_map(|i| {
                let (twtt_s, angle) = (bth0.two_way_travel_time_s[i], bth0.angle_rad[i]);
                let usable =
                    twtt_s > 0.0 && twtt_s.is_finite() && angle.is_finite() && angle.abs() < 89f64.to_radians();
                usable.then_some(BeamRecord {
                    beam: i as u32,
                    tx_time_s,
                    twtt_s,
                    tx_steer_rad,
                    rx_steer_rad: angle,
                    sector: 0,
                })
            })
            .collect();
        if beams.is_empty() {
            continue;
        }
        pings.push(Ping::from_records(u64::from(bth0.h0.ping_number), beams).map_err(|e| e.to_string())?);
    }
    if repeated > 0 {
        warnings.push(format!("{repeated} BTH0 records repeat a ping number and were skipped"));
    }
    pings.sort_by(|a, b| a.tx_time_s(&a.beams[0]).total_cmp(&b.tx_time_s(&b.beams[0])));
    let pings = keep_covered_pings(pings, attitude.span_s(), nav.span_s(), &mut warnings);

    let survey = Survey::new(installation, attitude, nav, pings, None)
        .map_err(|e| e.to_string())?
        .with_origin(frame);

    let model = file.bathy[0].bth0.h0.model_number.trim();
    let serial = file.bathy[0].bth0.h0.serial_number.trim();
    let program = header.map_or(String::new(), |h| {
        format!(
            " logged by {} {}",
            h.recording_program_name.trim(),
            h.recording_program_version.trim()
        )
    });
    Ok(SurveyRead {
        survey,
        warnings,
        rx_head: 1,
        rx_serial: serial.split('-').next().and_then(|s| s.parse().ok()),
        description: format!("R2Sonic {model} XTF{program}, serial {serial}"),
        origin_deg: frame.origin_deg(),
    })
}

fn fix(time: f64, lat_deg: f64, lon_deg: f64) -> Fix {
    Fix {
        time,
        lat_deg,
        lon_deg,
        speed_m_s: None,
        course_deg: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::xtf::tests::{attitude_packet, bathy_packet, file_header, position_packet};
    use crate::xtf::{decode_file_header, decode_packet};

    fn file(header: &[u8]) -> xtf::File {
        let mut f = xtf::File {
            file_header: Some(decode_file_header(header).expect("header")),
            ..xtf::File::default()
        };
        for p in [
            attitude_packet(908, 0.2),
            position_packet(),
            bathy_packet(),
            attitude_packet(948, -0.16),
        ] {
            f.push(decode_packet(&p, 0).expect("packet"));
        }
        f
    }

    #[test]
    fn the_channel_offsets_are_the_lever_arms_from_the_motion_sensor() {
        let h = decode_file_header(&file_header(1)).expect("header");
        let patch = header_installation(Some(&h));
        // Channel X 5.341 starboard, Y 1.219 forward, Z 3.38 down; the
        // motion sensor 0.25 m to starboard (MRUOffsetX).
        let arm = patch.lever_arm_rx_m.expect("lever arm");
        assert!(
            (arm - DVec3::new(1.219, 5.341 - 0.25, 3.38)).abs().max_element() < 1e-6,
            "{arm}"
        );
        assert_eq!(patch.lever_arm_tx_m, patch.lever_arm_rx_m);
        let mount = patch.mount_tx.expect("mount").to_degrees();
        for (got, want) in mount.iter().zip([1.77, 2.81, 1.19]) {
            assert!((got - want).abs() < 1e-5, "{mount:?}");
        }
        assert_eq!(patch.ref_below_waterline_m, None);
        assert_eq!(header_installation(None), InstallationPatch::default());
    }

    #[test]
    fn zero_offsets_are_not_an_installation_and_are_refused_by_name() {
        let mut bytes = file_header(1);
        bytes[256 + 48..256 + 72].fill(0);
        let h = decode_file_header(&bytes).expect("header");
        assert_eq!(header_installation(Some(&h)), InstallationPatch::default());
        let e = convert(&file(&bytes), &ReadOptions::default()).expect_err("no installation");
        for key in [
            "lever_arm_tx_m",
            "lever_arm_rx_m",
            "mount_tx_deg",
            "mount_rx_deg",
            "ref_below_waterline_m",
        ] {
            assert!(e.contains(key), "{key}: {e}");
        }
        assert!(!e.contains("sound_speed_ms"), "the sonar gives its sound speed: {e}");
        assert!(e.contains("--installation"), "{e}");
    }
}
