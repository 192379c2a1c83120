//! The tables whose rows must increase down the file: `attitude.csv` and
//! `navigation.csv` in time, `svp.csv` in depth.

use super::ReadOptions;
use super::table::{self, Record, Table};
use crate::{AttitudeSample, AttitudeSeries, Navigation, NavigationSample, SoundSpeedProfile, SurveyError};
use std::path::Path;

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

pub(super) fn read_attitude(path: &Path, options: &ReadOptions) -> Result<AttitudeSeries, SurveyError> {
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

pub(super) fn read_navigation(path: &Path, options: &ReadOptions) -> Result<Navigation, SurveyError> {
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

pub(super) fn read_svp(path: &Path, options: &ReadOptions) -> Result<SoundSpeedProfile, SurveyError> {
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
