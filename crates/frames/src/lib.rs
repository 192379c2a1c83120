//! # wobble-frames
//!
//! Rotations and frames for multibeam georeferencing: the elementary
//! rotations of Yun et al. (2022) Eq 6, the attitude composition of
//! `interchange.md` §1 (`R_att = R_z(h) · R_y(p) · R_x(r)`, vessel → local
//! level), mounting rotations (array → vessel), and vectors tagged with the
//! frame they are expressed in, so that a rotation can only be applied to a
//! vector of the frame it starts from, and composition order is checked by
//! the compiler.
//!
//! Frames: vessel (x bow, y starboard, z down), local level (x north, y east,
//! z down), and an array frame per transducer. Angles are radians inside.
//!
//! May depend on: `glam` (f64) and `serde`. Nothing else of wobble.
//!
//! ```
//! use wobble_frames::{Attitude, Level, Vessel, FrameVec};
//! let attitude = Attitude::from_degrees(2.0, -1.0, 45.0);
//! let r_level_from_vessel = attitude.r_level_from_vessel();
//! let bow: FrameVec<Vessel> = FrameVec::new(1.0, 0.0, 0.0);
//! let bow_level: FrameVec<Level> = r_level_from_vessel * bow;
//! assert!((bow_level.v.length() - 1.0).abs() < 1e-12);
//! ```

mod attitude;
mod rotation;

pub use attitude::{Attitude, Mount};
pub use glam::{DMat3, DVec3};
pub use rotation::{Array, FrameVec, Level, Rotation, Vessel, rot_x, rot_y, rot_z};
