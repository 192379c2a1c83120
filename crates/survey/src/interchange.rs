//! The plain-text interchange format (`interchange.md` §2): reader and
//! atomic writer of a survey directory.
//!
//! A survey directory holds `installation.json`, `attitude.csv`,
//! `navigation.csv`, `beams.csv`, optionally `svp.csv`, and for simulations
//! `truth.json` (read with [`crate::TruthDocument::read`]). Angles are
//! degrees in the files and radians in the model. Every error names the
//! file, and for tables the line (1-based, as in the file) and the column.
//!
//! Writing then reading gives back an equal survey, every `f64` bit for bit:
//! numbers are written with Rust's shortest round-trip formatting and read
//! with its correctly rounded parser, and angles are written as the degree
//! value whose `to_radians()` is the model's value (see
//! [`degrees_for_file`]; the one exception, angles with no exact degree
//! double, is documented there).

mod angle;
mod beams;
mod json;
mod table;

pub use angle::{degrees_for_file, representable_radians};

use crate::{
    AttitudeSample, AttitudeSeries, Installation, InstallationPatch, Navigation, NavigationSample, Ping, RayOrigin,
    SectorTable, SoundSpeedProfile, Survey, SurveyError, SurveyReader, TruthDocument, TxSectorOffsets,
};
use glam::DVec3;
use json::Json;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use table::{Record, Table};
use wobble_frames::Mount;

/// The format tag of `installation.json`.
pub const INTERCHANGE_FORMAT: &str = "wobble-interchange/1";
/// The installation file's name.
pub const INSTALLATION_FILE: &str = "installation.json";
/// The attitude table's name.
pub const ATTITUDE_FILE: &str = "attitude.csv";
/// The navigation table's name.
pub const NAVIGATION_FILE: &str = "navigation.csv";
/// The beams table's name.
pub const BEAMS_FILE: &str = "beams.csv";
/// The (optional) sound-speed profile table's name.
pub const SVP_FILE: &str = "svp.csv";
/// The (optional, simulations only) truth document's name.
pub const TRUTH_FILE: &str = "truth.json";
/// File name of the optional geodetic anchor of the local frame (a wobble
/// extension of interchange §2, described in the README: not part of the shared
/// contract, which leaves the origin arbitrary).
pub const ORIGIN_FILE: &str = "origin.json";
/// The format tag of [`ORIGIN_FILE`].
pub const ORIGIN_FORMAT: &str = "wobble-origin/1";

/// `origin.json`: where the local frame's origin is (WGS 84), and the map
/// from the frame to latitude and longitude ([`crate::LocalFrame`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct OriginFile<'a> {
    format: &'a str,
    latitude_deg: f64,
    longitude_deg: f64,
    /// Always [`ORIGIN_MAP`].
    map: &'a str,
}

/// The one map from the local frame to WGS 84 that `origin.json` names.
const ORIGIN_MAP: &str = "equirectangular about the origin, WGS 84 radii of curvature there";

fn read_origin(path: &Path) -> Result<crate::LocalFrame, SurveyError> {
    let text = read_text(path, "the origin")?;
    let file: OriginFile<'_> = serde_json::from_str(&text).map_err(|e| bad_document(path, e.to_string()))?;
    if file.format != ORIGIN_FORMAT {
        return Err(bad_document(
            path,
            format!("format is `{}`, expected `{ORIGIN_FORMAT}`", file.format),
        ));
    }
    if file.map != ORIGIN_MAP {
        return Err(bad_document(
            path,
            format!("map is `{}`, expected `{ORIGIN_MAP}`", file.map),
        ));
    }
    if !(file.latitude_deg.is_finite() && file.latitude_deg.abs() < 90.0) {
        return Err(bad_document(path, "latitude_deg must be a finite number within ±90°"));
    }
    if !(file.longitude_deg.is_finite() && file.longitude_deg.abs() <= 360.0) {
        return Err(bad_document(path, "longitude_deg must be a finite number of degrees"));
    }
    Ok(crate::LocalFrame::new(file.latitude_deg, file.longitude_deg))
}

fn origin_json(path: &Path, origin: &crate::LocalFrame) -> Result<String, SurveyError> {
    let (latitude_deg, longitude_deg) = origin.origin_deg();
    let file = OriginFile {
        format: ORIGIN_FORMAT,
        latitude_deg,
        longitude_deg,
        map: ORIGIN_MAP,
    };
    let mut text = serde_json::to_string_pretty(&file).map_err(|e| bad_document(path, e.to_string()))?;
    text.push('\n');
    Ok(text)
}

// ---------------------------------------------------------------------------
// Reading

/// The interchange format as a [`SurveyReader`]: recognises a directory
/// holding `beams.csv` and reads it with [`read_survey_dir`].
#[derive(Debug, Clone, Copy, Default)]
pub struct InterchangeReader;

impl SurveyReader for InterchangeReader {
    fn format_name(&self) -> &'static str {
        "interchange"
    }
    fn can_read(&self, path: &Path) -> bool {
        path.is_dir() && path.join(BEAMS_FILE).is_file()
    }
    fn read(&self, path: &Path) -> Result<Survey, SurveyError> {
        read_survey_dir(path)
    }
}

/// How [`read_survey_dir_with`] reads the CSV files. The options change
/// only speed and memory, never the survey read or the error reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReadOptions {
    /// Bytes read from a file at a time ([`ReadOptions::DEFAULT_BLOCK_BYTES`]
    /// by default). Each block is cut after its last line end (the rest
    /// starts the next block; a line longer than a block makes the block
    /// longer), and the blocks after the header are parsed in parallel.
    /// Smaller blocks hold less text at once; a few blocks per thread are
    /// in flight. Values below 1 count as 1.
    pub block_bytes: usize,
}

impl ReadOptions {
    /// The default block size, 256 KiB: large enough that the per-block
    /// costs vanish, small enough that the text in flight stays a few MiB.
    pub const DEFAULT_BLOCK_BYTES: usize = 256 << 10;
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            block_bytes: Self::DEFAULT_BLOCK_BYTES,
        }
    }
}

/// Reads the survey directory `dir` (interchange §2): `installation.json`,
/// `attitude.csv`, `navigation.csv`, `beams.csv` and, if present, `svp.csv`
/// and wobble's `origin.json` (the local frame's geodetic anchor).
///
/// Rows of `beams.csv` are grouped into pings by the `ping` column; pings
/// are sorted by number, beams keep their order in the file. An optional
/// `sector` column fills [`Beam::sector`](crate::Beam::sector) (default 0). Every beam must be
/// inside the attitude and the navigation spans (checked here, so that the
/// error names `beams.csv`, the line and the column).
///
/// The CSV files are streamed in blocks parsed in parallel (rayon's current
/// pool); the result and the error do not depend on the number of threads.
/// Of several errors in one file, the one reported is an I/O error, else
/// the first invalid UTF-8, else the first error in file order (a header
/// error before the rows').
pub fn read_survey_dir(dir: &Path) -> Result<Survey, SurveyError> {
    read_survey_dir_with(dir, &ReadOptions::default())
}

/// [`read_survey_dir`] with explicit [`ReadOptions`].
pub fn read_survey_dir_with(dir: &Path, options: &ReadOptions) -> Result<Survey, SurveyError> {
    let installation = read_installation(&dir.join(INSTALLATION_FILE))?;
    let attitude = read_attitude(&dir.join(ATTITUDE_FILE), options)?;
    let navigation = read_navigation(&dir.join(NAVIGATION_FILE), options)?;
    let pings = beams::read_beams(&dir.join(BEAMS_FILE), &attitude, &navigation, options)?;
    let svp_path = dir.join(SVP_FILE);
    let svp = if svp_path.exists() {
        Some(read_svp(&svp_path, options)?)
    } else {
        None
    };
    let survey = Survey::new(installation, attitude, navigation, pings, svp)?;
    let origin_path = dir.join(ORIGIN_FILE);
    Ok(if origin_path.exists() {
        survey.with_origin(read_origin(&origin_path)?)
    } else {
        survey
    })
}

/// The file's text; [`SurveyError::MissingFile`] when it does not exist.
fn read_text(path: &Path, what: &'static str) -> Result<String, SurveyError> {
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => SurveyError::MissingFile {
            path: path.into(),
            what,
        },
        _ => SurveyError::io(path, e),
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.as_bytes().get(..e.utf8_error().valid_up_to()).unwrap_or_default();
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        table::not_utf8(path, line)
    })
}

fn bad_document(path: &Path, message: impl Into<String>) -> SurveyError {
    SurveyError::BadDocument {
        path: path.into(),
        message: message.into(),
    }
}

fn read_installation(path: &Path) -> Result<Installation, SurveyError> {
    let patch = read_installation_patch(path)?;
    if let Some(key) = patch.missing().first() {
        return Err(bad_document(path, format!("missing key `{key}`")));
    }
    let installation = patch.over(&Installation::default());
    installation.validate().map_err(|e| bad_document(path, e.to_string()))?;
    Ok(installation)
}

/// Reads an `installation.json` of which every key but `format` may be
/// missing: what a user gives to override or complete the installation a
/// vendor file holds (`--installation FILE.json`).
pub fn read_installation_patch(path: &Path) -> Result<InstallationPatch, SurveyError> {
    let text = read_text(path, "installation: lever arms, mounts, waterline, sound speed")?;
    let doc = json::parse(&text).map_err(|m| bad_document(path, m))?;
    if !matches!(doc, Json::Object(_)) {
        return Err(bad_document(
            path,
            format!("expected a JSON object, found {}", doc.kind()),
        ));
    }
    match doc.get("format") {
        Some(Json::String(format)) if format == INTERCHANGE_FORMAT => {}
        Some(Json::String(other)) => {
            return Err(bad_document(
                path,
                format!("key `format`: unknown format version `{other}` (expected `{INTERCHANGE_FORMAT}`)"),
            ));
        }
        Some(other) => {
            return Err(bad_document(
                path,
                format!(
                    "key `format`: expected the string `{INTERCHANGE_FORMAT}`, found {}",
                    other.kind()
                ),
            ));
        }
        None => {
            return Err(bad_document(
                path,
                format!("missing key `format` (expected `{INTERCHANGE_FORMAT}`)"),
            ));
        }
    }
    let number = |key: &str, value: &Json| -> Result<f64, SurveyError> {
        let v = value
            .as_f64()
            .ok_or_else(|| bad_document(path, format!("key `{key}`: expected a number, found {}", value.kind())))?;
        if !v.is_finite() {
            return Err(bad_document(path, format!("key `{key}`: the number is not finite")));
        }
        Ok(v)
    };
    let scalar = |key: &str| doc.get(key).map(|v| number(key, v)).transpose();
    let triple = |key: &str| -> Result<Option<[f64; 3]>, SurveyError> {
        match doc.get(key) {
            None => Ok(None),
            Some(Json::Array(items)) if items.len() == 3 => {
                let mut out = [0.0; 3];
                for (slot, item) in out.iter_mut().zip(items) {
                    *slot = number(key, item)?;
                }
                Ok(Some(out))
            }
            Some(other) => Err(bad_document(
                path,
                format!("key `{key}`: expected an array of 3 numbers, found {}", other.kind()),
            )),
        }
    };
    let mount =
        |key: &str| triple(key).map(|t| t.map(|[r, p, h]| Mount::new(r.to_radians(), p.to_radians(), h.to_radians())));
    let patch = InstallationPatch {
        lever_arm_tx_m: triple("lever_arm_tx_m")?.map(DVec3::from_array),
        lever_arm_rx_m: triple("lever_arm_rx_m")?.map(DVec3::from_array),
        mount_tx: mount("mount_tx_deg")?,
        mount_rx: mount("mount_rx_deg")?,
        ref_below_waterline_m: scalar("ref_below_waterline_m")?,
        sound_speed_ms: scalar("sound_speed_ms")?,
        tx_sector_offsets: doc
            .get(SECTOR_OFFSETS_KEY)
            .map(|v| sector_offsets(path, v, &number))
            .transpose()?,
    };
    if let Some(c) = patch.sound_speed_ms {
        if !(c > 1000.0 && c < 2000.0) {
            return Err(bad_document(
                path,
                format!("key `sound_speed_ms`: {c} m/s is not a sound speed in water"),
            ));
        }
    }
    Ok(patch)
}

/// wobble's own key of `installation.json` (not in interchange §2; other
/// readers ignore it): the transmit sector phase centres,
/// `[{"sectors": 3, "offsets_m": [[x, y, z], [x, y, z], [x, y, z]]}, …]`,
/// vessel frame, metres from `lever_arm_tx_m`.
pub const SECTOR_OFFSETS_KEY: &str = "tx_sector_offsets_m";

/// The value of [`SECTOR_OFFSETS_KEY`]; `number` reads one finite number.
fn sector_offsets(
    path: &Path,
    value: &Json,
    number: &dyn Fn(&str, &Json) -> Result<f64, SurveyError>,
) -> Result<TxSectorOffsets, SurveyError> {
    let key = SECTOR_OFFSETS_KEY;
    let Json::Array(tables) = value else {
        return Err(bad_document(
            path,
            format!(
                "key `{key}`: expected an array of sector tables, found {}",
                value.kind()
            ),
        ));
    };
    let mut out = Vec::with_capacity(tables.len());
    for (i, table) in tables.iter().enumerate() {
        let here = format!("{key}[{i}]");
        let sectors = match table.get("sectors") {
            Some(v) => number(&format!("{here}.sectors"), v)?,
            None => return Err(bad_document(path, format!("key `{here}`: missing key `sectors`"))),
        };
        if !(sectors >= 1.0 && sectors <= f64::from(u16::MAX) && sectors.fract() == 0.0) {
            return Err(bad_document(
                path,
                format!("key `{here}.sectors`: {sectors} is not a count of sectors"),
            ));
        }
        let Some(Json::Array(rows)) = table.get("offsets_m") else {
            return Err(bad_document(
                path,
                format!("key `{here}.offsets_m`: expected an array of [x, y, z] offsets"),
            ));
        };
        let mut offsets_m = Vec::with_capacity(rows.len());
        for (k, row) in rows.iter().enumerate() {
            let at = format!("{here}.offsets_m[{k}]");
            match row {
                Json::Array(xyz) if xyz.len() == 3 => offsets_m.push(DVec3::new(
                    number(&at, &xyz[0])?,
                    number(&at, &xyz[1])?,
                    number(&at, &xyz[2])?,
                )),
                other => {
                    return Err(bad_document(
                        path,
                        format!("key `{at}`: expected an array of 3 numbers, found {}", other.kind()),
                    ));
                }
            }
        }
        out.push(SectorTable {
            sectors: sectors as u16,
            offsets_m,
        });
    }
    TxSectorOffsets::new(out).map_err(|e| bad_document(path, format!("key `{key}`: {e}")))
}

/// A column whose values must increase down its table (times, depths).
#[derive(Debug, Clone, Copy)]
struct Increasing {
    column: &'static str,
    /// What it holds, for the error ("time").
    quantity: &'static str,
    unit: &'static str,
}

/// One block of a table with an [`Increasing`] column: each row's line,
/// its increasing value and the row; and the error that ended the block,
/// with the line and increasing value of its row if they were read before
/// the error (then the increase is checked first).
#[derive(Debug)]
struct OrderedBlock<R> {
    rows: Vec<(usize, f64, R)>,
    failure: Option<(Option<(usize, f64)>, SurveyError)>,
}

/// Reads a table whose rows must increase in `increasing`: `select` picks
/// the columns, `parse` reads one row into its increasing value and the
/// row, or fails (with the increasing value if it was read before the
/// error). The increase is checked in file order, right after the value is
/// read, as if the rows were read one by one. [`SurveyError::EmptyTable`]
/// when there are no data rows.
fn read_ordered<C, R>(
    path: &Path,
    what: &'static str,
    options: &ReadOptions,
    increasing: Increasing,
    select: impl FnOnce(&mut table::Header) -> Result<C, SurveyError>,
    parse: impl Fn(&C, &Record) -> Result<(f64, R), (Option<f64>, SurveyError)> + Sync,
) -> Result<Vec<R>, SurveyError>
where
    C: Sync,
    R: Send,
{
    let mut table = Table::open(path, what, options.block_bytes)?;
    let columns = table.select(select)?;
    let check = |line: usize, value: f64, previous: Option<(f64, usize)>| match previous {
        Some((before, at)) if value <= before => {
            let Increasing { quantity, unit, .. } = increasing;
            Err(table::bad_field(
                path,
                line,
                increasing.column,
                format!("{quantity} {value} {unit} does not increase (previous {before} {unit} at line {at})"),
            ))
        }
        _ => Ok(()),
    };
    let mut rows = Vec::new();
    let mut previous = None;
    table.read(
        |header, text, first_line| {
            let mut block = OrderedBlock {
                rows: Vec::new(),
                failure: None,
            };
            for record in header.records(text, first_line) {
                let parsed = record.map_err(|e| (None, e)).and_then(|record| {
                    parse(&columns, &record)
                        .map(|(value, row)| (record.line(), value, row))
                        .map_err(|(value, e)| (value.map(|v| (record.line(), v)), e))
                });
                match parsed {
                    Ok(row) => block.rows.push(row),
                    Err(failure) => {
                        block.failure = Some(failure);
                        break;
                    }
                }
            }
            block
        },
        |block: OrderedBlock<R>| {
            for (line, value, row) in block.rows {
                check(line, value, previous)?;
                previous = Some((value, line));
                rows.push(row);
            }
            match block.failure {
                Some((read, error)) => {
                    if let Some((line, value)) = read {
                        check(line, value, previous)?;
                    }
                    Err(error)
                }
                None => Ok(()),
            }
        },
    )?;
    if rows.is_empty() {
        return Err(SurveyError::EmptyTable { path: path.into() });
    }
    Ok(rows)
}

const TIME: Increasing = Increasing {
    column: "time_s",
    quantity: "time",
    unit: "s",
};

fn too_few_samples(path: &Path, found: usize) -> SurveyError {
    SurveyError::Invalid(format!("{}: needs at least 2 data rows, found {found}", path.display()))
}

fn read_attitude(path: &Path, options: &ReadOptions) -> Result<AttitudeSeries, SurveyError> {
    let samples = read_ordered(
        path,
        "attitude: time_s,roll_deg,pitch_deg,heading_deg,heave_m",
        options,
        TIME,
        |header| {
            Ok([
                header.column(TIME.column)?,
                header.column("roll_deg")?,
                header.column("pitch_deg")?,
                header.column("heading_deg")?,
                header.column("heave_m")?,
            ])
        },
        |&[time, roll, pitch, heading, heave], record| {
            let t = record.number(time).map_err(|e| (None, e))?;
            let sample = || -> Result<AttitudeSample, SurveyError> {
                Ok(AttitudeSample::new(
                    t,
                    record.number(roll)?.to_radians(),
                    record.number(pitch)?.to_radians(),
                    // In file order: `AttitudeSeries::new` unwraps it.
                    record.number(heading)?.to_radians(),
                    record.number(heave)?,
                ))
            };
            sample().map(|s| (t, s)).map_err(|e| (Some(t), e))
        },
    )?;
    if samples.len() < 2 {
        return Err(too_few_samples(path, samples.len()));
    }
    AttitudeSeries::new(samples).map_err(|e| SurveyError::Invalid(format!("{}: {e}", path.display())))
}

fn read_navigation(path: &Path, options: &ReadOptions) -> Result<Navigation, SurveyError> {
    let samples = read_ordered(
        path,
        "navigation: time_s,north_m,east_m",
        options,
        TIME,
        |header| {
            Ok([
                header.column(TIME.column)?,
                header.column("north_m")?,
                header.column("east_m")?,
            ])
        },
        |&[time, north, east], record| {
            let t = record.number(time).map_err(|e| (None, e))?;
            let sample = || -> Result<NavigationSample, SurveyError> {
                Ok(NavigationSample {
                    time_s: t,
                    north_m: record.number(north)?,
                    east_m: record.number(east)?,
                })
            };
            sample().map(|s| (t, s)).map_err(|e| (Some(t), e))
        },
    )?;
    if samples.len() < 2 {
        return Err(too_few_samples(path, samples.len()));
    }
    Navigation::new(samples).map_err(|e| SurveyError::Invalid(format!("{}: {e}", path.display())))
}

fn read_svp(path: &Path, options: &ReadOptions) -> Result<SoundSpeedProfile, SurveyError> {
    let depth = Increasing {
        column: "depth_m",
        quantity: "depth",
        unit: "m",
    };
    let rows = read_ordered(
        path,
        "sound-speed profile: depth_m,sound_speed_ms",
        options,
        depth,
        |header| Ok([header.column(depth.column)?, header.column("sound_speed_ms")?]),
        |&[depth, speed], record| {
            let number = |column| record.number(column).map_err(|e| (None, e));
            let (d, c) = (number(depth)?, number(speed)?);
            // After the depth's increase.
            if !(c > 0.0 && c < 10_000.0) {
                return Err((
                    Some(d),
                    record.error(speed.name(), format!("{c} m/s is not a sound speed")),
                ));
            }
            Ok((d, (d, c)))
        },
    )?;
    let (depths, speeds) = rows.into_iter().unzip();
    SoundSpeedProfile::new(depths, speeds).map_err(|e| SurveyError::Invalid(format!("{}: {e}", path.display())))
}

// ---------------------------------------------------------------------------
// Writing

/// Writes `survey` (and `truth`, if given, as `truth.json`) into the
/// directory `dir`, creating it if needed. Angles are written in degrees,
/// chosen so that reading the directory back with [`read_survey_dir`] gives
/// a survey equal to `survey`, every `f64` bit for bit (see
/// [`degrees_for_file`] for the rare angle that cannot be).
///
/// Every file is first written to a temporary name in `dir` and flushed;
/// only when all are written are they renamed over the old files, so a
/// failure while writing leaves the old survey in place and no temporary
/// behind. A stale `svp.csv` (or `truth.json`) of a previous survey is
/// removed when `survey` has no profile (or `truth` is `None`), so that the
/// directory describes exactly the new survey.
///
/// `beams.csv` has one row per beam, so a ping without beams is not
/// written (and absent after reading back); a survey without any beam is
/// refused ([`SurveyError::Invalid`]) since the reader rejects an empty
/// `beams.csv`.
///
/// The interchange format traces rays through `svp.csv` from the midpoint
/// of the arrays (§4) and has no place for another origin: a survey with a
/// profile and a [`RayOrigin`] other than [`RayOrigin::Midpoint`] (a vendor
/// file's) is refused rather than written with a geometry it did not have
/// (write it as `.wbs`, or choose the midpoint with
/// [`Survey::with_ray_origin`]). Without a profile the origin plays no part
/// and such a survey is written (and reads back as a midpoint survey).
pub fn write_survey_dir(dir: &Path, survey: &Survey, truth: Option<&TruthDocument>) -> Result<(), SurveyError> {
    if survey.beam_count() == 0 {
        // beams.csv would have no data rows, which the reader rejects.
        return Err(SurveyError::Invalid(format!(
            "{}: a survey without beams cannot be written in the interchange format",
            dir.display()
        )));
    }
    if survey.svp().is_some() && survey.ray_origin() != RayOrigin::Midpoint {
        return Err(SurveyError::Invalid(format!(
            "{}: the survey traces its rays through the profile from an origin other than the midpoint of the \
             arrays ({:?}), which the interchange format cannot express (interchange §4); write it as .wbs",
            dir.display(),
            survey.ray_origin()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| SurveyError::io(dir, e))?;
    let mut files: Vec<(&str, Vec<u8>)> = vec![
        (
            INSTALLATION_FILE,
            installation_json(&dir.join(INSTALLATION_FILE), survey.installation())?.into_bytes(),
        ),
        (ATTITUDE_FILE, attitude_csv(survey.attitude()).into_bytes()),
        (NAVIGATION_FILE, navigation_csv(survey.navigation()).into_bytes()),
        (BEAMS_FILE, beams_csv(survey.pings()).into_bytes()),
    ];
    if let Some(svp) = survey.svp() {
        files.push((SVP_FILE, svp_csv(svp).into_bytes()));
    }
    if let Some(origin) = survey.origin() {
        files.push((ORIGIN_FILE, origin_json(&dir.join(ORIGIN_FILE), origin)?.into_bytes()));
    }
    if let Some(truth) = truth {
        let path = dir.join(TRUTH_FILE);
        let text = serde_json::to_string_pretty(truth).map_err(|e| bad_document(&path, e.to_string()))?;
        files.push((TRUTH_FILE, text.into_bytes()));
    }
    // Phase 1: all temporaries (dropping the vector on an error removes them).
    let staged = files
        .iter()
        .map(|(name, bytes)| Staged::new(&dir.join(name), bytes))
        .collect::<Result<Vec<_>, _>>()?;
    // Phase 2: the renames.
    commit_all(staged)?;
    let stale = [
        (SVP_FILE, survey.svp().is_none()),
        (TRUTH_FILE, truth.is_none()),
        (ORIGIN_FILE, survey.origin().is_none()),
    ];
    for (name, is_stale) in stale {
        let path = dir.join(name);
        if is_stale && path.is_file() {
            std::fs::remove_file(&path).map_err(|e| SurveyError::io(&path, e))?;
        }
    }
    // Make the renames durable (best effort: not every platform can sync a
    // directory).
    if let Ok(handle) = std::fs::File::open(dir) {
        let _ = handle.sync_all();
    }
    Ok(())
}

#[derive(serde::Serialize)]
struct InstallationFile {
    format: &'static str,
    lever_arm_tx_m: [f64; 3],
    lever_arm_rx_m: [f64; 3],
    mount_tx_deg: [f64; 3],
    mount_rx_deg: [f64; 3],
    ref_below_waterline_m: f64,
    sound_speed_ms: f64,
    #[serde(rename = "tx_sector_offsets_m", skip_serializing_if = "Vec::is_empty")]
    tx_sector_offsets: Vec<SectorTableFile>,
}

#[derive(serde::Serialize)]
struct SectorTableFile {
    sectors: u16,
    offsets_m: Vec<[f64; 3]>,
}

fn mount_degrees(mount: &Mount) -> [f64; 3] {
    [mount.roll_rad, mount.pitch_rad, mount.heading_rad].map(degrees_for_file)
}

/// Writes `installation` as an interchange `installation.json` at `path`
/// (through a temporary file, so nothing half-written is left). Its ray
/// origin is not written: the file expresses only the midpoint (§4).
pub fn write_installation(path: &Path, installation: &Installation) -> Result<(), SurveyError> {
    write_atomically(path, installation_json(path, installation)?.as_bytes())
}

/// The text of `installation.json` (`path` names it in errors).
fn installation_json(path: &Path, installation: &Installation) -> Result<String, SurveyError> {
    let file = InstallationFile {
        format: INTERCHANGE_FORMAT,
        lever_arm_tx_m: installation.lever_arm_tx_m.to_array(),
        lever_arm_rx_m: installation.lever_arm_rx_m.to_array(),
        mount_tx_deg: mount_degrees(&installation.mount_tx),
        mount_rx_deg: mount_degrees(&installation.mount_rx),
        ref_below_waterline_m: installation.ref_below_waterline_m,
        sound_speed_ms: installation.sound_speed_ms,
        tx_sector_offsets: installation
            .tx_sector_offsets
            .tables()
            .iter()
            .map(|t| SectorTableFile {
                sectors: t.sectors,
                offsets_m: t.offsets_m.iter().map(|o| o.to_array()).collect(),
            })
            .collect(),
    };
    // serde_json writes the shortest string that parses back to each f64.
    let mut text = serde_json::to_string_pretty(&file).map_err(|e| bad_document(path, e.to_string()))?;
    text.push('\n');
    Ok(text)
}

// `{}` on f64 prints the shortest decimal string that parses back to the
// same value. Writing into a String cannot fail, hence the ignored results.

fn attitude_csv(attitude: &AttitudeSeries) -> String {
    let mut out = String::with_capacity(64 * (attitude.len() + 1));
    out.push_str("time_s,roll_deg,pitch_deg,heading_deg,heave_m\n");
    for s in attitude.samples() {
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            s.time_s,
            degrees_for_file(s.roll_rad),
            degrees_for_file(s.pitch_rad),
            // Unwrapped: the reader's unwrapping leaves it unchanged.
            degrees_for_file(s.heading_rad),
            s.heave_m
        );
    }
    out
}

fn navigation_csv(navigation: &Navigation) -> String {
    let mut out = String::with_capacity(48 * (navigation.samples().len() + 1));
    out.push_str("time_s,north_m,east_m\n");
    for s in navigation.samples() {
        let _ = writeln!(out, "{},{},{}", s.time_s, s.north_m, s.east_m);
    }
    out
}

fn beams_csv(pings: &[Ping]) -> String {
    let beams: usize = pings.iter().map(|p| p.beams.len()).sum();
    let mut out = String::with_capacity(80 * (beams + 1));
    out.push_str("ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg,sector\n");
    for ping in pings {
        for b in &ping.beams {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{}",
                ping.ping,
                b.beam,
                ping.tx_time_s(b),
                b.twtt_s,
                degrees_for_file(b.tx_steer_rad),
                degrees_for_file(b.rx_steer_rad),
                b.sector
            );
        }
    }
    out
}

fn svp_csv(svp: &SoundSpeedProfile) -> String {
    let mut out = String::from("depth_m,sound_speed_ms\n");
    for (d, c) in svp.depths_m().iter().zip(svp.speeds_ms()) {
        let _ = writeln!(out, "{d},{c}");
    }
    out
}

// ---------------------------------------------------------------------------
// Atomic files

/// Distinguishes temporaries of one process (threads may write at once).
static TEMPORARY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A file written under a temporary name beside its target, not yet
/// renamed. Dropping it without [`Staged::commit`] removes the temporary.
#[derive(Debug)]
struct Staged {
    temporary: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl Staged {
    /// Writes `bytes` to a new temporary file beside `target` and flushes
    /// it to disk. Fails early (creating nothing) when `target` is a
    /// directory, which the rename could not replace.
    fn new(target: &Path, bytes: &[u8]) -> Result<Self, SurveyError> {
        if std::fs::symlink_metadata(target).is_ok_and(|m| m.is_dir()) {
            return Err(SurveyError::io(
                target,
                std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "is a directory, cannot replace it with a file",
                ),
            ));
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let count = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temporary = dir.join(format!(".{name}.tmp-{}-{count}", std::process::id()));
        // `create_new`: never truncate (or later remove) a file this call did
        // not create.
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temporary)
            .map_err(|e| SurveyError::io(target, e))?;
        let staged = Self {
            temporary,
            target: target.to_path_buf(),
            committed: false,
        };
        // On an error `staged` is dropped, which removes the temporary.
        file.write_all(bytes)
            .and_then(|()| file.sync_all())
            .map_err(|e| SurveyError::io(target, e))?;
        Ok(staged)
    }

    /// Renames the temporary over the target.
    fn commit(mut self) -> Result<(), SurveyError> {
        std::fs::rename(&self.temporary, &self.target).map_err(|e| SurveyError::io(&self.target, e))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Renames every staged file in order; on the first failure the remaining
/// temporaries are removed and the error returned.
fn commit_all(staged: Vec<Staged>) -> Result<(), SurveyError> {
    for file in staged {
        file.commit()?;
    }
    Ok(())
}

/// Writes `bytes` to `path` without ever leaving a half-written file: the
/// data go to a temporary file in the same directory, are flushed to disk,
/// then renamed over `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SurveyError> {
    Staged::new(path, bytes)?.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temporaries(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .expect("read_dir")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }

    #[test]
    fn a_failed_rename_removes_the_remaining_temporaries() {
        let dir = tempfile::tempdir().expect("tempdir");
        let a = Staged::new(&dir.path().join("a.txt"), b"a").expect("stage a");
        let b = Staged::new(&dir.path().join("b.txt"), b"b").expect("stage b");
        let c = Staged::new(&dir.path().join("c.txt"), b"c").expect("stage c");
        assert_eq!(temporaries(dir.path()).len(), 3);
        // Make the second rename fail: its temporary disappears.
        std::fs::remove_file(&b.temporary).expect("remove");
        let error = commit_all(vec![a, b, c]).expect_err("rename must fail");
        assert!(
            matches!(error, SurveyError::Io { ref path, .. } if path.ends_with("b.txt")),
            "{error}"
        );
        assert!(temporaries(dir.path()).is_empty());
        assert_eq!(std::fs::read(dir.path().join("a.txt")).expect("a"), b"a");
        assert!(!dir.path().join("c.txt").exists());
    }

    #[test]
    fn write_atomically_replaces_and_refuses_directories() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("x.json");
        write_atomically(&path, b"one").expect("first");
        write_atomically(&path, b"two").expect("second");
        assert_eq!(std::fs::read(&path).expect("read"), b"two");
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).expect("mkdir");
        assert!(write_atomically(&sub, b"x").is_err());
        assert!(temporaries(dir.path()).is_empty());
    }
}
