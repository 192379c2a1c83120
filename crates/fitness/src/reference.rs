//! The reference path: plain, per-beam georeferencing of a survey under
//! candidate error parameters, written for clarity, not speed. The fast
//! [`crate::FitnessEvaluator`] is tested against it.

use glam::DVec3;
use wobble_beam::{ArrayPose, BeamObservation, GeometryError, RayModel, acoustic_centre_m, sounding_position};
use wobble_motion::{ErrorParameters, MotionError};
use wobble_survey::{Beam, BeamRecord, Ping, Survey};

/// Why one beam could not be georeferenced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BeamError {
    /// Attitude lookup failed.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// Geometry failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Navigation does not cover the time.
    #[error("time {0} s outside the navigation")]
    Navigation(f64),
}

/// The ray model of a survey as recorded: its profile if it has one (traced
/// from the survey's [`wobble_beam::RayOrigin`]), else straight rays.
pub fn ray_model(survey: &Survey) -> RayModel<'_> {
    ray_model_with(survey, &ErrorParameters::NONE)
}

/// [`ray_model`] under candidate parameters: rays start with the true
/// surface sound speed `c_rec − Δc` (interchange §3b; a profile is not
/// changed).
pub fn ray_model_with<'a>(survey: &'a Survey, params: &ErrorParameters) -> RayModel<'a> {
    let c = params.true_sound_speed_ms(survey.installation().sound_speed_ms);
    match survey.svp() {
        Some(profile) => RayModel::Profile {
            profile,
            sound_speed_at_arrays_ms: c,
            origin: survey.ray_origin(),
        },
        None => RayModel::Straight { sound_speed_ms: c },
    }
}

/// Pose of one array at `time_s` under `params` (interchange §3 inverse,
/// §3b boresight `R_bs · R_mount`, §4 geometry); `recorded_lever_m` is the
/// array's lever arm as recorded (for the transmitter, its sector's).
fn array_pose(
    survey: &Survey,
    params: &ErrorParameters,
    time_s: f64,
    transmit: bool,
    recorded_lever_m: DVec3,
) -> Result<ArrayPose, BeamError> {
    let inst = survey.installation();
    let att = params.corrected_sample(survey.attitude(), time_s)?;
    let (north, east) = survey
        .navigation()
        .position_at(time_s)
        .ok_or(BeamError::Navigation(time_s))?;
    let r = att.attitude().r_level_from_vessel();
    let (mount, axis) = if transmit {
        (inst.mount_tx, DVec3::X)
    } else {
        (inst.mount_rx, DVec3::Y)
    };
    let lever = params.correct_lever_arm(recorded_lever_m);
    Ok(ArrayPose {
        centre_m: acoustic_centre_m(north, east, inst.ref_below_waterline_m, att.heave_m, &r, lever),
        axis: r.apply(params.boresight_matrix() * mount.r_vessel_from_array().apply(axis)),
    })
}

/// Georeferences beam `beam` of `ping` (one of the survey's): (north, east,
/// depth) in metres. Counts the ping's sectors on every call: over many
/// beams of one ping, count once and call [`georeference_record`].
pub fn georeference_beam(
    survey: &Survey,
    params: &ErrorParameters,
    ping: &Ping,
    beam: &Beam,
) -> Result<DVec3, BeamError> {
    georeference_record(survey, params, &ping.record(beam), ping.sector_count())
}

/// Georeferences one beam given as a record of a ping with
/// `sectors_in_ping` transmit sectors ([`Ping::sector_count`], which picks
/// the sector's phase centre). The steering angles are the true ones of
/// §3b, `sin θ = sin θ_rec · (c_rec − Δc) / c_rec`.
pub fn georeference_record(
    survey: &Survey,
    params: &ErrorParameters,
    beam: &BeamRecord,
    sectors_in_ping: u16,
) -> Result<DVec3, BeamError> {
    let inst = survey.installation();
    let tx_lever = inst.tx_sector_lever_arm_m(sectors_in_ping, beam.sector);
    let tx = array_pose(survey, params, beam.tx_time_s, true, tx_lever)?;
    let rx = array_pose(survey, params, beam.rx_time_s(), false, inst.lever_arm_rx_m)?;
    let scale = params.steering_sine_scale(inst.sound_speed_ms);
    let steer = |recorded: f64| {
        if scale == 1.0 {
            recorded
        } else {
            (recorded.sin() * scale).clamp(-1.0, 1.0).asin()
        }
    };
    let obs = BeamObservation {
        tx_steer_rad: steer(beam.tx_steer_rad),
        rx_steer_rad: steer(beam.rx_steer_rad),
        twtt_s: beam.twtt_s,
    };
    Ok(sounding_position(&tx, &rx, &obs, &ray_model_with(survey, params))?)
}

/// Georeferences the soundings `(ping index, beam index)` listed.
pub fn georeference(
    survey: &Survey,
    params: &ErrorParameters,
    soundings: &[crate::SoundingIndex],
) -> Vec<Result<DVec3, BeamError>> {
    let sector_counts: Vec<u16> = survey.pings().iter().map(Ping::sector_count).collect();
    soundings
        .iter()
        .map(|s| {
            let ping = &survey.pings()[s.ping as usize];
            let record = ping.record(&ping.beams[s.beam as usize]);
            georeference_record(survey, params, &record, sector_counts[s.ping as usize])
        })
        .collect()
}

/// Residuals about a least-squares surface and their RMS, the plain way:
/// georeference, then fit with [`crate::fit_surface`] (two passes).
pub fn residuals(
    survey: &Survey,
    params: &ErrorParameters,
    soundings: &[crate::SoundingIndex],
    surface: crate::SurfaceKind,
) -> Result<crate::SurfaceFit, BeamError> {
    let points: Vec<DVec3> = georeference(survey, params, soundings)
        .into_iter()
        .collect::<Result<_, _>>()?;
    Ok(crate::fit_surface(&points, surface))
}
