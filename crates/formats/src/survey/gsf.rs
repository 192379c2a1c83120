//! GSF → survey, as far as the data allow.
//!
//! GSF holds no installation (the `PROCESSING_PARAMETERS` record may name
//! offsets, but it is not decoded, and in CARIS exports the offsets were
//! applied already). Assumed, and said in a warning on every read:
//!
//! * both arrays at the reference point (lever arms zero), level and
//!   aligned with the vessel (mounts zero); `ref_below_waterline_m` = the
//!   first ping's `depth_corrector` when it is a plausible draft (|d| < 99 m;
//!   CARIS writes 99.99 for "none"), else 0;
//! * sound speed at the arrays = the profile's first point, else 1500 m/s;
//! * rx steering = −`beam_angle` (GSF: degrees "from vertical", positive to
//!   port), tx steering = 90° − `beam_angle_forward` (angle from the bow
//!   axis). If the converter made `beam_angle` relative to the vertical
//!   (roll compensated, as CARIS's processing parameters say), georeferencing
//!   with the recorded roll applies roll twice: such a survey can be
//!   inspected but not calibrated;
//! * attitude from the `ATTITUDE` records (samples with a null field
//!   dropped), heave taken as recorded and assumed positive up (GSF does not
//!   define its sign);
//! * navigation = the ping positions, extended past the last ping by dead
//!   reckoning for at least the longest travel time (the last ping's
//!   echoes arrive after its position).

use std::path::Path;

use glam::DVec3;
use wobble_survey::{BeamRecord, Installation, Ping, Survey};

use super::common::{
    Fix, NavigationOptions, RawAttitude, attitude_series, keep_covered_pings, navigation, sound_speed_profile,
};
use super::{ReadOptions, SurveyRead, survey_error};
use crate::FormatError;
use crate::gsf;

pub(super) fn read(path: &Path, options: &ReadOptions) -> Result<SurveyRead, FormatError> {
    let file = gsf::File::read(path)?;
    convert(&file, options).map_err(|reason| survey_error(path, reason))
}

pub(crate) fn convert(file: &gsf::File, options: &ReadOptions) -> Result<SurveyRead, String> {
    let mut warnings: Vec<String> = file.warnings.iter().map(|w| w.to_string()).collect();
    warnings.push(
        "GSF carries no installation: arrays assumed level at the reference point, beam angles taken \
         relative to the arrays (wrong if the converter compensated roll)"
            .into(),
    );
    if file.pings.is_empty() {
        return Err("no SWATH_BATHYMETRY_PING records".into());
    }
    let raw: Vec<RawAttitude> = file
        .attitude_samples()
        .iter()
        .filter_map(|s| {
            Some(RawAttitude {
                time: s.time,
                roll_deg: s.roll_deg?,
                pitch_deg: s.pitch_deg?,
                heading_deg: s.heading_deg?,
                heave_up_m: s.heave_m?,
            })
        })
        .collect();
    let nulls = file.attitude_samples().iter().filter(|s| s.has_null()).count();
    if nulls > 0 {
        warnings.push(format!("{nulls} attitude samples with a null field dropped"));
    }
    let attitude = attitude_series(raw, "attitude (ATTITUDE)", &mut warnings)?;

    let mut pings_sorted: Vec<_> = file.pings.iter().filter(|p| p.ping_flags & 1 == 0).collect();
    pings_sorted.sort_by(|a, b| a.time.total_cmp(&b.time));
    let max_twtt = pings_sorted
        .iter()
        .filter_map(|p| p.travel_time())
        .flat_map(|t| t.iter().copied())
        .filter(|t| t.is_finite())
        .fold(0.0f64, f64::max);
    let fixes: Vec<Fix> = pings_sorted
        .iter()
        .map(|p| Fix {
            time: p.time,
            lat_deg: p.latitude_deg,
            lon_deg: p.longitude_deg,
            speed_m_s: Some(p.speed_knots * 1852.0 / 3600.0),
            course_deg: Some(p.course_deg),
        })
        .collect();
    let extension = options.nav_extrapolation_s.max(max_twtt + 0.5);
    let (nav, frame) = navigation(
        &fixes,
        DVec3::ZERO,
        &attitude,
        false,
        NavigationOptions {
            extrapolate_s: extension,
            origin_deg: options.origin_deg,
        },
        "ping positions",
        &mut warnings,
    )?;

    let svp = file
        .svp
        .first()
        .and_then(|s| sound_speed_profile(s.points.iter().copied(), &mut warnings));
    let sound_speed = svp.as_ref().map(|p| p.speeds_ms()[0]).unwrap_or(1500.0);
    let draft = pings_sorted
        .first()
        .map(|p| p.depth_corrector_m)
        .filter(|d| d.is_finite() && d.abs() < 99.0)
        .unwrap_or(0.0);

    let mut pings = Vec::with_capacity(pings_sorted.len());
    for (i, p) in pings_sorted.iter().enumerate() {
        let (Some(tt), Some(angle)) = (p.travel_time(), p.beam_angle()) else {
            continue;
        };
        let forward = p.beam_angle_forward();
        let sector = p.sector_number();
        let beams: Vec<BeamRecord> = (0..tt.len().min(angle.len()))
            .filter(|&b| p.is_unflagged(b) && tt[b] > 0.0 && angle[b].abs() < 89.0)
            .map(|b| {
                let tilt = forward
                    .and_then(|f| f.get(b))
                    .map(|f| 90.0 - f)
                    .filter(|t| t.is_finite() && t.abs() < 45.0)
                    .unwrap_or(0.0);
                BeamRecord {
                    beam: b as u32,
                    tx_time_s: p.time,
                    twtt_s: tt[b],
                    tx_steer_rad: tilt.to_radians(),
                    rx_steer_rad: -angle[b].to_radians(),
                    sector: sector.and_then(|s| s.get(b)).map(|&s| s as u16).unwrap_or(0),
                }
            })
            .collect();
        if beams.is_empty() {
            continue;
        }
        pings.push(Ping::from_records(i as u64, beams).map_err(|e| e.to_string())?);
    }
    let pings = keep_covered_pings(pings, attitude.span_s(), nav.span_s(), &mut warnings);
    let installation = Installation {
        lever_arm_tx_m: DVec3::ZERO,
        lever_arm_rx_m: DVec3::ZERO,
        mount_tx: Default::default(),
        mount_rx: Default::default(),
        ref_below_waterline_m: draft,
        sound_speed_ms: sound_speed,
        ray_origin: options.ray_origin,
        tx_sector_offsets: wobble_survey::TxSectorOffsets::NONE,
    };
    let survey = Survey::new(installation, attitude, nav, pings, svp)
        .map_err(|e| e.to_string())?
        .with_origin(frame);
    Ok(SurveyRead {
        survey,
        warnings,
        rx_head: 1,
        rx_serial: None,
        description: format!("GSF {}", file.version.as_deref().unwrap_or("")),
        origin_deg: frame.origin_deg(),
    })
}
