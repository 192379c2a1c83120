//! Binary readers for multibeam sonar files: Kongsberg EM `.all`
//! ([`all`]), Kongsberg `.kmall` ([`kmall`]), the Generic Sensor Format
//! ([`gsf`]) and XTF with R2Sonic `BTH0` bathymetry ([`xtf`]; decoded and
//! inspected, not yet converted into a survey), plus a format-agnostic
//! summary ([`inspect()`]).
//!
//! # Purpose
//!
//! wobble calibrates multibeam wobble errors from motion-sensor integration
//! errors. This crate gets the raw ingredients out of the files: per beam
//! the transmit time of its sector, two-way travel time, transmit steering
//! (sector tilt) and receive steering (beam pointing angle), plus the
//! attitude time series, positions, lever arms and mount angles per array,
//! the waterline and the sound speed profile. It exposes them as plain typed
//! structs close to the file (field names follow the format documents),
//! and [`survey`] converts them into wobble's survey model
//! ([`read_survey`], [`read_surveys`], the [`wobble_survey::SurveyReader`]s
//! [`AllSurveyReader`], [`KmallSurveyReader`], [`GsfSurveyReader`],
//! [`XtfSurveyReader`]).
//!
//! # Conventions
//!
//! * Times are `f64` seconds since 1970-01-01 (UTC, leap seconds ignored as
//!   the sonars do).
//! * Angles are in degrees with the sign convention *of the file*: `.all`
//!   beam pointing angles are **positive to port**, `.kmall`
//!   `beamAngleReRx_deg` as Kongsberg defines it, GSF beam angles as GSF
//!   defines them; XTF in degrees, its R2Sonic `BTH0` records in radians
//!   (`…_deg` / `…_rad` field names). Distances are metres, sound speeds m/s.
//! * Vessel frame of the lever arms: x forward, y starboard, z down.
//!
//! # Robustness
//!
//! Every read goes through a bounds-checked cursor that returns
//! [`FormatError`] instead of panicking, and counts read from a file are
//! checked against the bytes actually present before anything is allocated.
//! The streaming readers ([`all::Reader`], [`kmall::Reader`],
//! [`gsf::Reader`], [`xtf::Reader`]) are one [`DatagramReader`] over each
//! format's framing and [`Decode`]r. They read one datagram at a time into a
//! reused buffer; damaged datagrams are skipped, damaged framing is
//! re-synchronised, and a file ending mid-datagram ends the stream — each
//! with a [`Warning`] — keeping everything read before.
//!
//! # Naming
//!
//! Types are named by their module, without a format prefix:
//! [`all::Header`], [`all::Datagram`], [`all::Reader`], [`all::File`],
//! [`kmall::Datagram`], [`gsf::Record`], [`gsf::Attitude`],
//! [`xtf::Packet`] …; each format module is laid out the same way
//! (`datagrams.rs` the typed structs, `decode.rs` the framing and decoding,
//! `file.rs` the whole-file grouping).
//!
//! # Dependencies
//!
//! `std`, `thiserror` (errors), `glam` (lever arms as `DVec3`), `serde`
//! (serialisable results; `serde_json` for the CLI's `--json`), and for the
//! conversion wobble's `wobble-survey`, `wobble-motion`, `wobble-frames` and
//! `wobble-beam` (nothing else of wobble).
//!
//! ```
//! use wobble_formats::inspect::detect_bytes;
//! // Bytes that are no sonar file are recognised as none.
//! assert_eq!(detect_bytes(b"definitely not multibeam data"), None);
//! ```

mod any;
mod cursor;
mod error;
mod framing;
mod reader;

pub mod all;
pub mod gsf;
pub mod inspect;
pub mod kmall;
pub mod survey;
pub mod xtf;

pub use any::{HeadRead, Heads, InputError, read_any, read_any_heads, read_any_heads_in, read_any_heads_with};
pub use error::{FormatError, Warning};
pub use inspect::{AttitudeStream, Format, Inspection, Range, detect_format, inspect};
pub use reader::{DatagramReader, Decode};
pub use survey::{
    AllSurveyReader, ArraySoundSpeed, GsfSurveyReader, KmallSurveyReader, RayOrigin, ReadOptions, SurveyRead,
    XtfSurveyReader, read_survey, read_survey_head, read_survey_with, read_surveys,
};

/// [`Inspection`] as pretty-printed JSON (for `--json` output).
pub fn inspection_json(ins: &Inspection) -> String {
    serde_json::to_string_pretty(ins).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}
