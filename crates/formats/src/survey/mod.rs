//! Conversion of the vendor files into wobble's survey model
//! ([`wobble_survey::Survey`]): [`read_survey`] (one survey, any format),
//! [`read_surveys`] (one survey per RX head) and the [`SurveyReader`]
//! implementations [`AllSurveyReader`], [`KmallSurveyReader`] and
//! [`GsfSurveyReader`], [`XtfSurveyReader`].
//!
//! # What every conversion does
//!
//! * **Reference point** = the motion sensor (interchange §1). Lever arms are
//!   the installation's array positions minus the motion sensor's
//!   (vessel frame, x forward, y starboard, z down: Kongsberg's installation
//!   frame is the same, so no sign changes). `ref_below_waterline_m` is the
//!   motion sensor's z minus the water line's z (`MSZ − WLZ` for `.all`,
//!   `ATTI_n Z − EMXI:SWLZ` for `.kmall`).
//! * **Attitude**: the active sensor only. Kongsberg roll is positive port up
//!   (= starboard down, wobble's sign), pitch bow up (same); heave is
//!   positive **down** in `.all` `A` and `.kmall` KM binary samples and is
//!   negated (wobble's heave is positive up). Samples repeating a time are
//!   dropped.
//! * **Navigation**: latitude/longitude to a local north/east frame,
//!   equirectangular about the first fix ([`LocalFrame`]), moved to the
//!   reference point with the installation's offsets and the attitude at the
//!   fix time: `.all` `P` positions are the antenna's, moved by
//!   `P{n} − MS` (turned by the full attitude when `P{n}M=0` — the
//!   positions then equal the NMEA input — and by the heading only when
//!   `P{n}M=1`, the sonar's roll/pitch motion-corrected positions);
//!   `.kmall` `#SPO` corrected positions are the vessel reference point's,
//!   moved by `−ATTI_n`. Optional dead reckoning beyond the first and last
//!   fix ([`ReadOptions::nav_extrapolation_s`]; GSF always extends past the
//!   last ping by its longest travel time).
//! * **Pings**: one [`Ping`](wobble_survey::Ping) per ping counter and RX
//!   head, the counter unwrapped past 65535 (`.kmall`: one per `#MRZ`,
//!   ping number = `pingCnt` × the largest `rxFansPerPing` + `rxFanIndex`,
//!   so dual-swath fans stay apart). Beams: transmit
//!   time = ping time + the sector's transmit delay, two-way travel time,
//!   tx steering = sector tilt, rx steering = beam pointing angle re the RX
//!   array converted to **starboard positive** (both Kongsberg formats give
//!   it positive to port). Rx steering stays relative to the RX array: its
//!   mount (including heads tilted ±35° or turned 180°) is in
//!   `Installation::mount_rx`. Invalid detections are dropped (`.all`:
//!   detection info bit 7 or negative real-time cleaning; `.kmall`: not a
//!   valid main detection; extra detections are not used; GSF: flagged).
//!   Pings any of whose beams transmit or receive outside the attitude or
//!   navigation span are skipped, with a count in a warning.
//! * **Dual RX heads** (EM2040 STC=3 `.all`, `.kmall` `numRxTransducers` 2):
//!   the two RX arrays have different mounts, which one
//!   [`Installation`](wobble_survey::Installation) cannot hold. [`read_surveys`]
//!   returns one survey per head; [`read_survey`] and the `SurveyReader`s
//!   read [`ReadOptions::rx_head`] (head 1 by default) and say so in a
//!   warning.
//! * **Ray origin**: with a profile, rays start at the bistatic offset
//!   origin ([`RayOrigin::BistaticOffset`], [`ReadOptions::ray_origin`]), not
//!   at interchange §4's midpoint of the arrays: the sonar's arrays are
//!   apart, and the offset start agrees with the exact bistatic geometry to
//!   first order (see `docs/validation.md`).
//!
//! Format specifics are in the module docs of the conversions and in
//! `README.md`.

mod all;
mod common;
mod gsf;
mod kmall;
mod sectors;
mod xtf;

use std::path::Path;

pub use common::LocalFrame;
pub use wobble_survey::RayOrigin;
use wobble_survey::{InstallationPatch, Survey, SurveyError, SurveyReader};

use crate::{Format, FormatError, detect_format};

/// How to convert a file into a survey.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// RX head to read with [`read_survey_with`] (1 or 2; 1 = the `.all`
    /// `R1S` head / `.kmall` RX transducer index 0).
    pub rx_head: u8,
    /// Extend the navigation this many seconds beyond the first and last
    /// position fix by dead reckoning (0: never; pings outside the fixes
    /// are skipped). Short files with 1–2 fixes need this; on real survey
    /// lines it only recovers the pings of the first and last second.
    pub nav_extrapolation_s: f64,
    /// Subtract the motion sensor's roll/pitch/heading offsets (`.all`
    /// `MSR/MSP/MSG`, `.kmall` `ATTI_n R/P/H`) from the recorded attitude.
    /// Off by default: Kongsberg logs attitude as received, and whether the
    /// sonar applies these offsets is not settled by the sample files (see
    /// `docs/validation.md`).
    pub apply_motion_sensor_offsets: bool,
    /// Keep `.all` beams that the real-time cleaning flagged (negative
    /// cleaning info) as long as the detection itself is valid.
    pub keep_cleaned_beams: bool,
    /// Where rays traced through the file's profile start
    /// ([`Installation::ray_origin`](wobble_survey::Installation::ray_origin)).
    /// Default [`RayOrigin::BistaticOffset`]: the vendor's arrays are apart
    /// (0.3–1.6 m on the sample files), and the interchange midpoint start
    /// then misplaces soundings by about half the separation across the
    /// beam; the offset start is consistent with the exact bistatic
    /// geometry to first order and reproduces the sonar's own soundings
    /// 4–19 times better in depth on the EM2040s (`docs/validation.md`).
    /// [`RayOrigin::Midpoint`] gives the interchange contract's geometry.
    pub ray_origin: RayOrigin,
    /// Which sound speed steered the beams and starts the ray trace when
    /// the sonar's own value at the transducer (`.all` `N`, `.kmall`
    /// `#MRZ` `soundSpeedAtTxDepth`) and the file's profile disagree
    /// (default [`ArraySoundSpeed::Recorded`], as before this option
    /// existed; see its variants for what the sample files say).
    pub array_sound_speed: ArraySoundSpeed,
    /// The user's installation (`--installation FILE.json`): every field it
    /// gives replaces the file's; a file that lacks a field georeferencing
    /// needs, and gets none here, is refused naming the field. Empty by
    /// default.
    pub installation: InstallationPatch,
    /// The origin (latitude, longitude, degrees) of the local (north, east)
    /// frame the positions are given in (`None`: the file's first valid
    /// fix). Files read with one origin share one frame, so lines of a
    /// calibration site over one seabed overlap in it.
    pub origin_deg: Option<(f64, f64)>,
}

/// Which sound speed the arrays saw, for [`ReadOptions::array_sound_speed`].
///
/// Without a profile all three are the same (straight rays at the sonar's
/// recorded speed). With one, they differ only where the profile's speed at
/// the transmitter's depth differs from the sonar's own value; on the
/// sample files (`docs/validation.md` §4) that is `em710_g` (7.5 m/s),
/// `em2042_OS01` (28.8 m/s) and `em2040p_eg` (48.4 m/s), and the sonar's
/// soundings agree with [`SplicedIntoProfile`](Self::SplicedIntoProfile) on
/// the first two (`OS01`: 0 → 91 % of beams within target) but with
/// [`Profile`](Self::Profile) on the third: no one rule fits every file,
/// so the default stays the recorded speed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum ArraySoundSpeed {
    /// The sonar's recorded speed at the transducer is the speed at the
    /// arrays (Snell's constant, interchange §4); the profile is traced as
    /// the file holds it, so a ray refracts from the recorded speed to the
    /// profile's at the transmitter's depth.
    #[default]
    Recorded,
    /// As `Recorded`, and the recorded speed also replaces the profile
    /// above the transmitter's depth: the profile starts with a point (the
    /// transmitter's depth, the recorded speed) and keeps only its deeper
    /// points, so the speed changes linearly from the measured value at the
    /// arrays to the next profile point below them.
    SplicedIntoProfile,
    /// The profile's speed at the transmitter's depth is the speed at the
    /// arrays; the sonar's recorded value is not used.
    Profile,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            rx_head: 1,
            nav_extrapolation_s: 0.0,
            apply_motion_sensor_offsets: false,
            keep_cleaned_beams: false,
            ray_origin: RayOrigin::BistaticOffset,
            array_sound_speed: ArraySoundSpeed::Recorded,
            installation: InstallationPatch::default(),
            origin_deg: None,
        }
    }
}

/// One survey converted from a file, with what the conversion had to say.
#[derive(Debug, Clone)]
pub struct SurveyRead {
    /// The survey.
    pub survey: Survey,
    /// Everything skipped, assumed or recovered from (reader warnings first).
    pub warnings: Vec<String>,
    /// RX head (1-based).
    pub rx_head: u8,
    /// System serial number of the RX head, where the file gives one.
    pub rx_serial: Option<u32>,
    /// A one-line description ("EM2040 .all, RX head 2 (serial 2031, array S3)").
    pub description: String,
    /// The origin (latitude, longitude, degrees) of the survey's local
    /// frame ([`ReadOptions::origin_deg`], or the file's first fix).
    pub origin_deg: (f64, f64),
}

/// Reads any supported file into one survey with the default options
/// (head 1 of a dual-RX system, no navigation extrapolation).
pub fn read_survey(path: impl AsRef<Path>) -> Result<(Survey, Vec<String>), FormatError> {
    read_survey_with(path, &ReadOptions::default())
}

/// Reads any supported file into one survey (RX head `options.rx_head`).
pub fn read_survey_with(path: impl AsRef<Path>, options: &ReadOptions) -> Result<(Survey, Vec<String>), FormatError> {
    let one = read_survey_head(path, options)?;
    Ok((one.survey, one.warnings))
}

/// [`read_survey_with`], with the origin of the survey's local frame and the
/// head's description ([`SurveyRead`]).
pub fn read_survey_head(path: impl AsRef<Path>, options: &ReadOptions) -> Result<SurveyRead, FormatError> {
    let path = path.as_ref();
    let format = detect_format(path)?;
    if matches!(format, Format::Gsf | Format::Xtf) && options.rx_head != 1 {
        return Err(survey_error(
            path,
            format!(
                "RX head {} requested, {} file is read as one head",
                options.rx_head,
                if format == Format::Xtf { "an XTF" } else { "a GSF" }
            ),
        ));
    }
    match convert(path, options, Some(options.rx_head))?.into_iter().next() {
        Some(one) => Ok(one),
        None => Err(survey_error(path, format!("no RX head {}", options.rx_head))),
    }
}

/// Reads any supported file into one survey per RX head.
pub fn read_surveys(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Vec<SurveyRead>, FormatError> {
    convert(path.as_ref(), options, None)
}

/// The conversion of `path` (head `head`, or every head), with the user's
/// installation ([`ReadOptions::installation`]) over the file's.
fn convert(path: &Path, options: &ReadOptions, head: Option<u8>) -> Result<Vec<SurveyRead>, FormatError> {
    let reads = match detect_format(path)? {
        Format::All => all::read(path, options, head)?,
        Format::Kmall => kmall::read(path, options, head)?,
        Format::Gsf => vec![gsf::read(path, options)?],
        Format::Xtf => vec![xtf::read(path, options)?],
    };
    if options.installation.is_empty() {
        return Ok(reads);
    }
    reads
        .into_iter()
        .map(|mut read| {
            let installation = options.installation.over(read.survey.installation());
            read.survey = read
                .survey
                .with_installation(installation)
                .map_err(|e| survey_error(path, format!("the given installation: {e}")))?;
            read.warnings.push(format!(
                "installation: {} from the given installation file, the rest from the file",
                given_fields(&options.installation)
            ));
            Ok(read)
        })
        .collect()
}

/// The `installation.json` keys a patch gives, for messages.
pub(crate) fn given_fields(patch: &InstallationPatch) -> String {
    let missing = patch.missing();
    let all = InstallationPatch::default().missing();
    let given: Vec<&str> = all.into_iter().filter(|k| !missing.contains(k)).collect();
    given.join(", ")
}

pub(crate) fn survey_error(path: &Path, reason: impl Into<String>) -> FormatError {
    FormatError::Survey {
        file: path.to_path_buf(),
        reason: reason.into(),
    }
}

fn to_survey_error(path: &Path, e: FormatError) -> SurveyError {
    match e {
        FormatError::Io { cause, .. } => SurveyError::io(path, cause),
        other => SurveyError::BadDocument {
            path: path.to_path_buf(),
            message: other.to_string(),
        },
    }
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

fn detected(path: &Path, format: Format) -> bool {
    path.is_file() && detect_format(path).is_ok_and(|f| f == format)
}

macro_rules! survey_reader {
    ($(#[$doc:meta])* $name:ident, $format:expr, $label:literal, $ext:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct $name {
            /// Conversion options.
            pub options: ReadOptions,
        }

        impl SurveyReader for $name {
            fn format_name(&self) -> &'static str {
                $label
            }
            fn can_read(&self, path: &Path) -> bool {
                (has_extension(path, $ext) && path.is_file()) || detected(path, $format)
            }
            /// Reads RX head `options.rx_head`; the conversion warnings are
            /// dropped (use [`read_survey_with`] to get them).
            fn read(&self, path: &Path) -> Result<Survey, SurveyError> {
                if !detected(path, $format) {
                    return Err(SurveyError::BadDocument {
                        path: path.to_path_buf(),
                        message: format!("not a {} file", $label),
                    });
                }
                read_survey_with(path, &self.options)
                    .map(|(s, _)| s)
                    .map_err(|e| to_survey_error(path, e))
            }
        }
    };
}

survey_reader!(
    /// Kongsberg EM `.all` files (see the [`survey`](self) module docs).
    AllSurveyReader,
    Format::All,
    "kongsberg-all",
    "all"
);
survey_reader!(
    /// Kongsberg `.kmall` files (see the [`survey`](self) module docs).
    KmallSurveyReader,
    Format::Kmall,
    "kongsberg-kmall",
    "kmall"
);
survey_reader!(
    /// XTF files with R2Sonic bathymetry (see the [`survey`](self) module
    /// docs); the file gives no waterline, so the options' installation
    /// must.
    XtfSurveyReader,
    Format::Xtf,
    "xtf-r2sonic",
    "xtf"
);
survey_reader!(
    /// GSF files; GSF carries no installation, see [`read_survey`] and `README.md`.
    GsfSurveyReader,
    Format::Gsf,
    "gsf",
    "gsf"
);
