//! The reader of `beams.csv`, `attitude.csv`, `navigation.csv` and
//! `svp.csv` as it was before streaming (commit 5327587): the whole text
//! read first, then parsed row by row with a hash map for duplicates. Kept
//! verbatim (but for the imports and visibility) as the oracle of
//! `tests/streaming.rs`: the streaming reader must give the same surveys
//! and the same errors.

#![allow(dead_code, clippy::unwrap_used)]

use std::collections::{BTreeMap, HashMap};
use std::path::Path;
use wobble_survey::interchange::{ATTITUDE_FILE, BEAMS_FILE, NAVIGATION_FILE, SVP_FILE};
use wobble_survey::{
    AttitudeSample, AttitudeSeries, BeamRecord, Installation, Navigation, NavigationSample, Ping, SoundSpeedProfile,
    Survey, SurveyError,
};

/// The old `read_survey_dir` but for `installation.json`, which is given.
pub fn read_survey_dir(dir: &Path, installation: Installation) -> Result<Survey, SurveyError> {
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
    let mut pings: BTreeMap<u64, Vec<BeamRecord>> = BTreeMap::new();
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
        let beam = BeamRecord {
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
    pings
        .into_iter()
        .map(|(ping, beams)| Ping::from_records(ping, beams))
        .collect()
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
// The old table.rs

/// A column found in the header.
#[derive(Debug, Clone, Copy)]
pub struct Column {
    index: usize,
    name: &'static str,
}

impl Column {
    /// The column's name.
    pub fn name(&self) -> &'static str {
        self.name
    }
}

/// A parsed table borrowing the file's text.
#[derive(Debug)]
pub struct Table<'a> {
    path: &'a Path,
    header_line: usize,
    header: Vec<&'a str>,
    rows: Vec<(usize, &'a str)>,
}

/// One data row, split into fields.
#[derive(Debug)]
pub struct Record<'a> {
    path: &'a Path,
    line: usize,
    fields: Vec<&'a str>,
}

fn is_ignored(line: &str) -> bool {
    let line = line.trim();
    line.is_empty() || line.starts_with('#')
}

fn split(line: &str) -> Vec<&str> {
    line.split(',').map(str::trim).collect()
}

impl<'a> Table<'a> {
    /// Splits `text` (the contents of `path`) into header and data rows;
    /// [`SurveyError::EmptyTable`] when there is not even a header.
    pub fn parse(path: &'a Path, text: &'a str) -> Result<Self, SurveyError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !is_ignored(l));
        let Some((header_line, header)) = lines.next() else {
            return Err(SurveyError::EmptyTable { path: path.into() });
        };
        Ok(Self {
            path,
            header_line,
            header: split(header),
            rows: lines.collect(),
        })
    }

    /// The required column `name`.
    pub fn column(&self, name: &'static str) -> Result<Column, SurveyError> {
        self.optional_column(name)?.ok_or_else(|| SurveyError::MissingColumn {
            path: self.path.into(),
            line: self.header_line,
            column: name,
        })
    }

    /// The optional column `name`; a column named twice is an error.
    pub fn optional_column(&self, name: &'static str) -> Result<Option<Column>, SurveyError> {
        let mut found = self
            .header
            .iter()
            .enumerate()
            .filter(|(_, h)| **h == name)
            .map(|(i, _)| i);
        match (found.next(), found.next()) {
            (Some(index), None) => Ok(Some(Column { index, name })),
            (None, _) => Ok(None),
            (Some(_), Some(_)) => Err(SurveyError::BadField {
                path: self.path.into(),
                line: self.header_line,
                column: name.into(),
                message: "the column appears more than once in the header".into(),
            }),
        }
    }

    /// [`SurveyError::EmptyTable`] when there are no data rows.
    pub fn require_rows(&self) -> Result<(), SurveyError> {
        if self.rows.is_empty() {
            return Err(SurveyError::EmptyTable { path: self.path.into() });
        }
        Ok(())
    }

    /// The data rows in file order; a row with fewer fields than the header
    /// is an error naming the first missing column, one with more fields
    /// an error too.
    pub fn records(&self) -> impl Iterator<Item = Result<Record<'a>, SurveyError>> + '_ {
        self.rows.iter().map(|&(line, text)| {
            let fields = split(text);
            let record = Record {
                path: self.path,
                line,
                fields,
            };
            let (found, expected) = (record.fields.len(), self.header.len());
            if let Some(missing) = self.header.get(found) {
                return Err(record.error(
                    missing,
                    format!("the row has {found} fields but the header has {expected}: this column is missing"),
                ));
            }
            if found > expected {
                return Err(record.error(
                    &format!("field {}", expected + 1),
                    format!("the row has {found} fields but the header has only {expected}"),
                ));
            }
            Ok(record)
        })
    }
}

impl Record<'_> {
    /// The row's line number in the file (1-based).
    pub fn line(&self) -> usize {
        self.line
    }

    /// A [`SurveyError::BadField`] for this row.
    pub fn error(&self, column: &str, message: impl Into<String>) -> SurveyError {
        SurveyError::BadField {
            path: self.path.into(),
            line: self.line,
            column: column.into(),
            message: message.into(),
        }
    }

    fn text(&self, column: Column) -> Result<&str, SurveyError> {
        match self.fields.get(column.index) {
            Some(text) if !text.is_empty() => Ok(text),
            Some(_) => Err(self.error(column.name, "empty field")),
            None => Err(self.error(column.name, "missing field")),
        }
    }

    /// A finite number (Rust's correctly rounded `f64` parser).
    pub fn number(&self, column: Column) -> Result<f64, SurveyError> {
        let text = self.text(column)?;
        let value: f64 = text
            .parse()
            .map_err(|_| self.error(column.name, format!("`{text}` is not a number")))?;
        if !value.is_finite() {
            return Err(self.error(column.name, format!("`{text}` is not a finite number")));
        }
        Ok(value)
    }

    /// A non-negative integer fitting `T` (an integral decimal like `12.0`
    /// is accepted too).
    pub fn integer<T: TryFrom<u64>>(&self, column: Column) -> Result<T, SurveyError> {
        let text = self.text(column)?;
        let value = match text.parse::<u64>() {
            Ok(v) => Some(v),
            Err(_) => text
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && v.fract() == 0.0 && *v >= 0.0 && *v < 18_446_744_073_709_551_616.0)
                // In range and integral: the conversion is exact.
                .map(|v| v as u64),
        };
        value
            .and_then(|v| T::try_from(v).ok())
            .ok_or_else(|| self.error(column.name, format!("`{text}` is not a non-negative integer in range")))
    }
}
