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
mod json;
mod table;

pub use angle::{degrees_for_file, representable_radians};

use crate::{
    AttitudeSample, AttitudeSeries, Beam, Installation, Navigation, NavigationSample, Ping, RayOrigin,
    SoundSpeedProfile, Survey, SurveyError, SurveyReader, TruthDocument,
};
use glam::DVec3;
use json::Json;
use std::collections::{BTreeMap, HashMap};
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

/// Reads the survey directory `dir` (interchange §2): `installation.json`,
/// `attitude.csv`, `navigation.csv`, `beams.csv` and, if present, `svp.csv`.
///
/// Rows of `beams.csv` are grouped into pings by the `ping` column; pings
/// are sorted by number, beams keep their order in the file. An optional
/// `sector` column fills [`Beam::sector`] (default 0). Every beam must be
/// inside the attitude and the navigation spans (checked here, so that the
/// error names `beams.csv`, the line and the column).
pub fn read_survey_dir(dir: &Path) -> Result<Survey, SurveyError> {
    let installation = read_installation(&dir.join(INSTALLATION_FILE))?;
    let attitude = read_attitude(&dir.join(ATTITUDE_FILE))?;
    let navigation = read_navigation(&dir.join(NAVIGATION_FILE))?;
    let pings = read_beams(&dir.join(BEAMS_FILE), &attitude, &navigation)?;
    let svp_path = dir.join(SVP_FILE);
    let svp = if svp_path.exists() {
        Some(read_svp(&svp_path)?)
    } else {
        None
    };
    Survey::new(installation, attitude, navigation, pings, svp)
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
        SurveyError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidData, format!("line {line}: not valid UTF-8")),
        )
    })
}

fn bad_document(path: &Path, message: impl Into<String>) -> SurveyError {
    SurveyError::BadDocument {
        path: path.into(),
        message: message.into(),
    }
}

fn read_installation(path: &Path) -> Result<Installation, SurveyError> {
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
    let get = |key: &str| {
        doc.get(key)
            .ok_or_else(|| bad_document(path, format!("missing key `{key}`")))
    };
    let scalar = |key: &str| get(key).and_then(|v| number(key, v));
    let triple = |key: &str| -> Result<[f64; 3], SurveyError> {
        match get(key)? {
            Json::Array(items) if items.len() == 3 => {
                let mut out = [0.0; 3];
                for (slot, item) in out.iter_mut().zip(items) {
                    *slot = number(key, item)?;
                }
                Ok(out)
            }
            other => Err(bad_document(
                path,
                format!("key `{key}`: expected an array of 3 numbers, found {}", other.kind()),
            )),
        }
    };
    let mount = |key: &str| triple(key).map(|[r, p, h]| Mount::new(r.to_radians(), p.to_radians(), h.to_radians()));
    let installation = Installation {
        lever_arm_tx_m: DVec3::from_array(triple("lever_arm_tx_m")?),
        lever_arm_rx_m: DVec3::from_array(triple("lever_arm_rx_m")?),
        mount_tx: mount("mount_tx_deg")?,
        mount_rx: mount("mount_rx_deg")?,
        ref_below_waterline_m: scalar("ref_below_waterline_m")?,
        sound_speed_ms: scalar("sound_speed_ms")?,
        // interchange §4: the virtual concentric array starts at the midpoint.
        ray_origin: RayOrigin::Midpoint,
    };
    let c = installation.sound_speed_ms;
    if !(c > 1000.0 && c < 2000.0) {
        return Err(bad_document(
            path,
            format!("key `sound_speed_ms`: {c} m/s is not a sound speed in water"),
        ));
    }
    installation.validate().map_err(|e| bad_document(path, e.to_string()))?;
    Ok(installation)
}

/// Checks that `time` increases on the previous row's `(time, line)`.
fn check_increasing(
    record: &Record,
    column: &str,
    time: f64,
    previous: Option<(f64, usize)>,
) -> Result<(), SurveyError> {
    match previous {
        Some((before, line)) if time <= before => Err(record.error(
            column,
            format!("time {time} s does not increase (previous {before} s at line {line})"),
        )),
        _ => Ok(()),
    }
}

fn too_few_samples(path: &Path, found: usize) -> SurveyError {
    SurveyError::Invalid(format!("{}: needs at least 2 data rows, found {found}", path.display()))
}

fn read_attitude(path: &Path) -> Result<AttitudeSeries, SurveyError> {
    let text = read_text(path, "attitude: time_s,roll_deg,pitch_deg,heading_deg,heave_m")?;
    let table = Table::parse(path, &text)?;
    let time = table.column("time_s")?;
    let roll = table.column("roll_deg")?;
    let pitch = table.column("pitch_deg")?;
    let heading = table.column("heading_deg")?;
    let heave = table.column("heave_m")?;
    table.require_rows()?;
    let mut samples = Vec::new();
    let mut previous = None;
    for record in table.records() {
        let record = record?;
        let t = record.number(time)?;
        check_increasing(&record, time.name(), t, previous)?;
        previous = Some((t, record.line()));
        samples.push(AttitudeSample::new(
            t,
            record.number(roll)?.to_radians(),
            record.number(pitch)?.to_radians(),
            // In file order: `AttitudeSeries::new` unwraps it.
            record.number(heading)?.to_radians(),
            record.number(heave)?,
        ));
    }
    if samples.len() < 2 {
        return Err(too_few_samples(path, samples.len()));
    }
    AttitudeSeries::new(samples).map_err(|e| SurveyError::Invalid(format!("{}: {e}", path.display())))
}

fn read_navigation(path: &Path) -> Result<Navigation, SurveyError> {
    let text = read_text(path, "navigation: time_s,north_m,east_m")?;
    let table = Table::parse(path, &text)?;
    let time = table.column("time_s")?;
    let north = table.column("north_m")?;
    let east = table.column("east_m")?;
    table.require_rows()?;
    let mut samples = Vec::new();
    let mut previous = None;
    for record in table.records() {
        let record = record?;
        let t = record.number(time)?;
        check_increasing(&record, time.name(), t, previous)?;
        previous = Some((t, record.line()));
        samples.push(NavigationSample {
            time_s: t,
            north_m: record.number(north)?,
            east_m: record.number(east)?,
        });
    }
    if samples.len() < 2 {
        return Err(too_few_samples(path, samples.len()));
    }
    Navigation::new(samples).map_err(|e| SurveyError::Invalid(format!("{}: {e}", path.display())))
}

fn read_beams(path: &Path, attitude: &AttitudeSeries, navigation: &Navigation) -> Result<Vec<Ping>, SurveyError> {
    let text = read_text(path, "beams: ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg")?;
    let table = Table::parse(path, &text)?;
    let ping_col = table.column("ping")?;
    let beam_col = table.column("beam")?;
    let tx_time = table.column("tx_time_s")?;
    let twtt = table.column("twtt_s")?;
    let tx_steer = table.column("tx_steer_deg")?;
    let rx_steer = table.column("rx_steer_deg")?;
    let sector = table.optional_column("sector")?;
    table.require_rows()?;
    let spans = [
        ("attitude", ATTITUDE_FILE, attitude.span_s()),
        ("navigation", NAVIGATION_FILE, navigation.span_s()),
    ];
    let mut pings: BTreeMap<u64, Vec<Beam>> = BTreeMap::new();
    let mut seen: HashMap<(u64, u32), usize> = HashMap::new();
    for record in table.records() {
        let record = record?;
        let ping: u64 = record.integer(ping_col)?;
        let number: u32 = record.integer(beam_col)?;
        if let Some(first) = seen.insert((ping, number), record.line()) {
            return Err(record.error(
                beam_col.name(),
                format!("ping {ping} beam {number} appears twice (first at line {first})"),
            ));
        }
        let beam = Beam {
            beam: number,
            tx_time_s: record.number(tx_time)?,
            twtt_s: record.number(twtt)?,
            tx_steer_rad: record.number(tx_steer)?.to_radians(),
            rx_steer_rad: record.number(rx_steer)?.to_radians(),
            sector: match sector {
                Some(column) => record.integer(column)?,
                None => 0,
            },
        };
        if beam.twtt_s <= 0.0 {
            // (Finite: `number` rejects NaN.)
            return Err(record.error(
                twtt.name(),
                format!("two-way travel time {} s is not positive", beam.twtt_s),
            ));
        }
        for (column, value) in [(tx_steer, beam.tx_steer_rad), (rx_steer, beam.rx_steer_rad)] {
            if value.abs() >= std::f64::consts::FRAC_PI_2 {
                return Err(record.error(
                    column.name(),
                    format!("steering angle {}° is not within ±90°", value.to_degrees()),
                ));
            }
        }
        let (t0, t1) = (beam.tx_time_s, beam.rx_time_s());
        for (name, file, (start, end)) in spans {
            if t0 >= start && t0 <= end && t1 <= end {
                continue;
            }
            let span = format!("the {name} span {start}..{end} s ({file})");
            if t0 < start {
                return Err(record.error(tx_time.name(), format!("transmit time {t0} s is before {span}")));
            }
            if t0 > end {
                return Err(record.error(tx_time.name(), format!("transmit time {t0} s is after {span}")));
            }
            if t1 > end {
                return Err(record.error(
                    twtt.name(),
                    format!("receive time tx_time_s + twtt_s = {t1} s is after {span}"),
                ));
            }
        }
        pings.entry(ping).or_default().push(beam);
    }
    Ok(pings.into_iter().map(|(ping, beams)| Ping { ping, beams }).collect())
}

fn read_svp(path: &Path) -> Result<SoundSpeedProfile, SurveyError> {
    let text = read_text(path, "sound-speed profile: depth_m,sound_speed_ms")?;
    let table = Table::parse(path, &text)?;
    let depth = table.column("depth_m")?;
    let speed = table.column("sound_speed_ms")?;
    table.require_rows()?;
    let (mut depths, mut speeds) = (Vec::new(), Vec::new());
    let mut previous: Option<(f64, usize)> = None;
    for record in table.records() {
        let record = record?;
        let (d, c) = (record.number(depth)?, record.number(speed)?);
        if let Some((before, line)) = previous.filter(|(before, _)| d <= *before) {
            return Err(record.error(
                depth.name(),
                format!("depth {d} m does not increase (previous {before} m at line {line})"),
            ));
        }
        if !(c > 0.0 && c < 10_000.0) {
            return Err(record.error(speed.name(), format!("{c} m/s is not a sound speed")));
        }
        previous = Some((d, record.line()));
        depths.push(d);
        speeds.push(c);
    }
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
            installation_json(dir, survey.installation())?.into_bytes(),
        ),
        (ATTITUDE_FILE, attitude_csv(survey.attitude()).into_bytes()),
        (NAVIGATION_FILE, navigation_csv(survey.navigation()).into_bytes()),
        (BEAMS_FILE, beams_csv(survey.pings()).into_bytes()),
    ];
    if let Some(svp) = survey.svp() {
        files.push((SVP_FILE, svp_csv(svp).into_bytes()));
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
    let stale = [(SVP_FILE, survey.svp().is_none()), (TRUTH_FILE, truth.is_none())];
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
}

fn mount_degrees(mount: &Mount) -> [f64; 3] {
    [mount.roll_rad, mount.pitch_rad, mount.heading_rad].map(degrees_for_file)
}

fn installation_json(dir: &Path, installation: &Installation) -> Result<String, SurveyError> {
    let file = InstallationFile {
        format: INTERCHANGE_FORMAT,
        lever_arm_tx_m: installation.lever_arm_tx_m.to_array(),
        lever_arm_rx_m: installation.lever_arm_rx_m.to_array(),
        mount_tx_deg: mount_degrees(&installation.mount_tx),
        mount_rx_deg: mount_degrees(&installation.mount_rx),
        ref_below_waterline_m: installation.ref_below_waterline_m,
        sound_speed_ms: installation.sound_speed_ms,
    };
    // serde_json writes the shortest string that parses back to each f64.
    let mut text =
        serde_json::to_string_pretty(&file).map_err(|e| bad_document(&dir.join(INSTALLATION_FILE), e.to_string()))?;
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
                b.tx_time_s,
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
