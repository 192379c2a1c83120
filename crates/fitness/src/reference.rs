//! The reference path: plain, per-beam georeferencing of a survey under
//! candidate error parameters, written for clarity, not speed. The fast
//! [`crate::FitnessEvaluator`] is tested against it.

use glam::DVec3;
use wobble_beam::{ArrayPose, BeamObservation, GeometryError, RayModel, acoustic_centre_m, sounding_position};
use wobble_motion::{ErrorParameters, MotionError};
use wobble_survey::{BeamRecord, Survey};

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
/// §3b boresight `R_bs · R_mount`, §4 geometry).
fn array_pose(survey: &Survey, params: &ErrorParameters, time_s: f64, transmit: bool) -> Result<ArrayPose, BeamError> {
    let inst = survey.installation();
    let att = params.corrected_sample(survey.attitude(), time_s)?;
    let (north, east) = survey
        .navigation()
        .position_at(time_s)
        .ok_or(BeamError::Navigation(time_s))?;
    let r = att.attitude().r_level_from_vessel();
    let (lever, mount, axis) = if transmit {
        (inst.lever_arm_tx_m, inst.mount_tx, DVec3::X)
    } else {
        (inst.lever_arm_rx_m, inst.mount_rx, DVec3::Y)
    };
    let lever = params.correct_lever_arm(lever);
    Ok(ArrayPose {
        centre_m: acoustic_centre_m(north, east, inst.ref_below_waterline_m, att.heave_m, &r, lever),
        axis: r.apply(params.boresight_matrix() * mount.r_vessel_from_array().apply(axis)),
    })
}

/// Georeferences one beam: (north, east, depth) in metres. The steering
/// angles are the true ones of §3b, `sin θ = sin θ_rec · (c_rec − Δc) / c_rec`.
pub fn georeference_beam(survey: &Survey, params: &ErrorParameters, beam: &BeamRecord) -> Result<DVec3, BeamError> {
    let tx = array_pose(survey, params, beam.tx_time_s, true)?;
    let rx = array_pose(survey, params, beam.rx_time_s(), false)?;
    let scale = params.steering_sine_scale(survey.installation().sound_speed_ms);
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
    soundings
        .iter()
        .map(|s| {
            let ping = &survey.pings()[s.ping as usize];
            georeference_beam(survey, params, &ping.record(&ping.beams[s.beam as usize]))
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
