//! # wobble-beam
//!
//! Beam-vector geometry of a multibeam echosounder: the paper's beam
//! incidence vector (Yun et al. 2022 Eqs 7–10), the exact tx/rx cone
//! intersection and bistatic sounding position of `interchange.md` §4 (the
//! refinement of Eq 11), acoustic-centre positions from lever arms, heave and
//! waterline offset, and ray tracing through a sound-speed profile
//! (constant-gradient layers, Snell's law) from the midpoint of the arrays
//! or from the bistatic offset start ([`RayOrigin`]), with the exact
//! derivatives of the trace end in its start depth and Snell constant
//! ([`trace_constant_gradient_with_sensitivity`]) and of a profile sounding
//! along motions of the array poses ([`profile_sounding_with_tangents`]).
//!
//! All vectors are in the local level frame (x north, y east, z down, depth
//! below the static waterline) unless named otherwise; SI units.
//!
//! May depend on: `wobble-frames`, `glam`, `serde`, `thiserror`. It knows
//! nothing of error models, surveys or optimisation.
//!
//! ```
//! use wobble_beam::{ArrayPose, BeamObservation, RayModel, sounding_position};
//! use glam::DVec3;
//! // Level arrays, tx along x and rx along y, both at the origin.
//! let tx = ArrayPose { centre_m: DVec3::ZERO, axis: DVec3::X };
//! let rx = ArrayPose { centre_m: DVec3::ZERO, axis: DVec3::Y };
//! let beam = BeamObservation { tx_steer_rad: 0.0, rx_steer_rad: 0.0, twtt_s: 0.04 };
//! let p = sounding_position(&tx, &rx, &beam, &RayModel::Straight { sound_speed_ms: 1500.0 }).unwrap();
//! assert!((p.z - 30.0).abs() < 1e-9); // 1500 m/s × 0.04 s / 2
//! ```

mod cone;
mod incidence;
mod position;
mod raytrace;

pub use cone::{bistatic_straight, single_apex_direction};
pub use incidence::{BeamIncidence, beam_incidence_eq7_10, depth_row_closed_form, depth_row_matrix};
pub use position::{
    ArrayPose, BeamObservation, PoseTangent, RayModel, RayOrigin, acoustic_centre_m, profile_sounding_with_tangents,
    sounding_position, sounding_position_from_sines,
};
pub use raytrace::{
    RayEnd, RaySensitivity, SoundSpeedProfile, trace_constant_gradient, trace_constant_gradient_with_sensitivity,
    trace_straight,
};

use thiserror::Error;

/// Errors of the geometry layer.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GeometryError {
    /// The tx and rx cones have no common direction (|steering| too large
    /// for the angle between the array axes).
    #[error("tx cone (sin {sin_tx:.6}) and rx cone (sin {sin_rx:.6}) do not intersect (axes cosine {axes_cos:.6})")]
    ConesDoNotIntersect {
        /// sin of the tx steering angle.
        sin_tx: f64,
        /// sin of the rx steering angle.
        sin_rx: f64,
        /// Cosine of the angle between the array axes.
        axes_cos: f64,
    },
    /// Both cone intersections point up (no downward beam).
    #[error("no downward beam direction (best u_z = {u_z:.6})")]
    NoDownwardDirection {
        /// The larger vertical component found.
        u_z: f64,
    },
    /// Newton's method for the bistatic sounding did not converge.
    #[error("bistatic sounding did not converge (last step {last_step_m:e} m)")]
    NoConvergence {
        /// Size of the last Newton step, m.
        last_step_m: f64,
    },
    /// The ray turns back before the travel time is used up (total internal refraction).
    #[error("ray turns horizontal at {depth_m:.2} m (Snell constant × speed ≥ 1)")]
    RayTurned {
        /// Depth where the ray turned, m.
        depth_m: f64,
    },
    /// A sound-speed profile was invalid.
    #[error("invalid sound-speed profile: {0}")]
    InvalidProfile(String),
    /// An input was not finite or out of its domain.
    #[error("invalid beam input: {0}")]
    InvalidInput(&'static str),
}
