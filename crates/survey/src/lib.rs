//! # wobble-survey
//!
//! The in-memory survey model every reader produces and every algorithm
//! consumes: installation (lever arms, mounts, waterline offset, sound
//! speed), attitude series, navigation, pings with their beams and an
//! optional sound-speed profile, validated once at construction, SI units
//! inside. Also the plain-text interchange format of `interchange.md`
//! (reader and atomic writer), the `truth.json` and `calibration.json`
//! documents, a compact binary form (bincode, behind [`binary`]), the
//! format-agnostic [`SurveyReader`] contract that vendor readers implement,
//! and where a survey's local frame is on the earth ([`LocalFrame`]) with
//! the reference systems outputs are written in ([`Crs`]).
//!
//! May depend on: `wobble-frames`, `wobble-motion`, `wobble-beam` (for the
//! sound-speed profile and ray-origin types), `glam`, `serde`, `serde_json`, `bincode`,
//! `thiserror`, `rayon` (parsing the interchange tables in parallel),
//! `proj4rs` (UTM).
//!
//! ```
//! use wobble_survey::{Installation, Navigation, NavigationSample};
//! let nav = Navigation::new(vec![
//!     NavigationSample { time_s: 0.0, north_m: 0.0, east_m: 0.0 },
//!     NavigationSample { time_s: 1.0, north_m: 2.0, east_m: 0.0 },
//! ]).unwrap();
//! assert_eq!(nav.position_at(0.5).unwrap(), (1.0, 0.0));
//! let inst = Installation::default();
//! assert_eq!(inst.sound_speed_ms, 1500.0);
//! ```

mod atomic;
pub mod binary;
mod crs;
mod documents;
mod error;
mod installation_patch;
pub mod interchange;
mod local_frame;
mod model;
mod reader;
mod sectors;

pub use crs::{Crs, CrsError, CrsRequest, Projector, utm_zone};
pub use documents::{CALIBRATION_FORMAT, CalibrationDocument, ParameterUncertainties, ParameterValues, TruthDocument};
pub use error::SurveyError;
pub use installation_patch::{IncompleteInstallation, InstallationPatch};
pub use local_frame::LocalFrame;
pub use model::{Beam, BeamRecord, Installation, MAX_TX_TIMES_PER_PING, Navigation, NavigationSample, Ping, Survey};
pub use reader::SurveyReader;
pub use sectors::{SectorTable, TxSectorOffsets};
pub use wobble_beam::{RayOrigin, SoundSpeedProfile};
pub use wobble_motion::{AttitudeSample, AttitudeSeries, ErrorParameters};
