//! Reading `beams.csv`: blocks of rows parsed in parallel, grouped into
//! pings in file order, duplicate beams found per ping at the end.
//!
//! The errors are those of checking the rows one by one in file order: a
//! row's ping and beam are checked for a duplicate right after they are
//! read, before its other fields. Duplicates are looked for once all rows
//! (or all rows before the first other error) are grouped, in each ping
//! (its beams are in file order); the rows' line numbers are kept only
//! where they do not follow from the previous row's, so that the earliest
//! duplicate in file order can still be named with both its lines.

use super::table::{Column, Header, Record, Table, bad_field};
use super::{ATTITUDE_FILE, NAVIGATION_FILE, ReadOptions};
use crate::{AttitudeSeries, Beam, BeamRecord, Navigation, Ping, SurveyError};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

const WHAT: &str = "beams: ping,beam,tx_time_s,twtt_s,tx_steer_deg,rx_steer_deg";

/// The columns of `beams.csv`.
#[derive(Debug, Clone, Copy)]
struct Columns {
    ping: Column,
    beam: Column,
    tx_time: Column,
    twtt: Column,
    tx_steer: Column,
    rx_steer: Column,
    sector: Option<Column>,
}

/// The spans every beam must be inside: (name, file, (start, end)).
type Spans = [(&'static str, &'static str, (f64, f64)); 2];

/// Reads `beams.csv` (see [`super::read_survey_dir`]).
pub(super) fn read_beams(
    path: &Path,
    attitude: &AttitudeSeries,
    navigation: &Navigation,
    options: &ReadOptions,
) -> Result<Vec<Ping>, SurveyError> {
    let mut table = Table::open(path, WHAT, options.block_bytes)?;
    let columns = table.select(|header| {
        Ok(Columns {
            ping: header.column("ping")?,
            beam: header.column("beam")?,
            tx_time: header.column("tx_time_s")?,
            twtt: header.column("twtt_s")?,
            tx_steer: header.column("tx_steer_deg")?,
            rx_steer: header.column("rx_steer_deg")?,
            sector: header.optional_column("sector")?,
        })
    })?;
    let spans: Spans = [
        ("attitude", ATTITUDE_FILE, attitude.span_s()),
        ("navigation", NAVIGATION_FILE, navigation.span_s()),
    ];
    let mut groups = Groups::default();
    table.read(
        |header, text, first_line| parse_block(&columns, &spans, header, text, first_line),
        |block| groups.merge(path, columns.beam, block),
    )?;
    groups.finish(path, columns.beam)
}

// ---------------------------------------------------------------------------
// One block

/// The rows of one block.
#[derive(Debug)]
struct BeamBlock {
    /// The beams in file order, up to the failing row.
    beams: Vec<BeamRecord>,
    /// Consecutive beams of one ping: its number and how many.
    runs: Vec<(u64, usize)>,
    /// `(row, line)` (row: index in `beams`) where a row's line is not the
    /// previous row's plus one; always holds the first row.
    breaks: Vec<(usize, usize)>,
    /// The error that ended the block.
    failure: Option<Failure>,
}

/// The first error of a block's rows.
#[derive(Debug)]
struct Failure {
    /// The row's ping, beam and line, if they were read before the error
    /// (then a duplicate of them comes first).
    key: Option<(u64, u32, usize)>,
    error: SurveyError,
}

fn parse_block(columns: &Columns, spans: &Spans, header: &Header, text: &str, first_line: usize) -> BeamBlock {
    let mut block = BeamBlock {
        beams: Vec::with_capacity(text.len() / 64 + 1),
        runs: Vec::new(),
        breaks: Vec::new(),
        failure: None,
    };
    let mut previous_line = None;
    for record in header.records(text, first_line) {
        let parsed = record
            .map_err(|error| Failure { key: None, error })
            .and_then(|record| parse_row(columns, spans, &record).map(|(ping, beam)| (ping, beam, record.line())));
        let (ping, beam, line) = match parsed {
            Ok(row) => row,
            Err(failure) => {
                block.failure = Some(failure);
                break;
            }
        };
        if previous_line.is_none_or(|previous: usize| line != previous + 1) {
            block.breaks.push((block.beams.len(), line));
        }
        previous_line = Some(line);
        match block.runs.last_mut() {
            Some((run_ping, len)) if *run_ping == ping => *len += 1,
            _ => block.runs.push((ping, 1)),
        }
        block.beams.push(beam);
    }
    block
}

/// One row: its ping and beam, in the order of the checks of a row read
/// alone, but for the duplicate check (the caller's, later).
fn parse_row(columns: &Columns, spans: &Spans, record: &Record) -> Result<(u64, BeamRecord), Failure> {
    let failure = |key| move |error| Failure { key, error };
    let ping: u64 = record.integer(columns.ping).map_err(failure(None))?;
    let number: u32 = record.integer(columns.beam).map_err(failure(None))?;
    let beam = parse_beam(columns, spans, record, number).map_err(failure(Some((ping, number, record.line()))))?;
    Ok((ping, beam))
}

/// The fields of a row after its ping and beam.
fn parse_beam(columns: &Columns, spans: &Spans, record: &Record, number: u32) -> Result<BeamRecord, SurveyError> {
    let beam = BeamRecord {
        beam: number,
        tx_time_s: record.number(columns.tx_time)?,
        twtt_s: record.number(columns.twtt)?,
        tx_steer_rad: record.number(columns.tx_steer)?.to_radians(),
        rx_steer_rad: record.number(columns.rx_steer)?.to_radians(),
        sector: match columns.sector {
            Some(column) => record.integer(column)?,
            None => 0,
        },
    };
    if beam.twtt_s <= 0.0 {
        // (Finite: `number` rejects NaN.)
        return Err(record.error(
            columns.twtt.name(),
            format!("two-way travel time {} s is not positive", beam.twtt_s),
        ));
    }
    for (column, value) in [
        (columns.tx_steer, beam.tx_steer_rad),
        (columns.rx_steer, beam.rx_steer_rad),
    ] {
        if value.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(record.error(
                column.name(),
                format!("steering angle {}° is not within ±90°", value.to_degrees()),
            ));
        }
    }
    let (t0, t1) = (beam.tx_time_s, beam.rx_time_s());
    for (name, file, (start, end)) in spans {
        if t0 >= *start && t0 <= *end && t1 <= *end {
            continue;
        }
        let span = format!("the {name} span {start}..{end} s ({file})");
        if t0 < *start {
            return Err(record.error(columns.tx_time.name(), format!("transmit time {t0} s is before {span}")));
        }
        if t0 > *end {
            return Err(record.error(columns.tx_time.name(), format!("transmit time {t0} s is after {span}")));
        }
        if t1 > *end {
            return Err(record.error(
                columns.twtt.name(),
                format!("receive time tx_time_s + twtt_s = {t1} s is after {span}"),
            ));
        }
    }
    Ok(beam)
}

// ---------------------------------------------------------------------------
// All blocks

/// Consecutive rows of the file (from `row`, counting data rows from 0)
/// that are beams of one ping.
#[derive(Debug, Clone, Copy)]
struct Run {
    row: usize,
    len: usize,
}

/// One ping's beams in file order, and where they are in the file.
#[derive(Debug, Default)]
struct Group {
    ping: Ping,
    runs: Vec<Run>,
}

impl Group {
    /// The file row of the beam at `position`.
    fn row_of(&self, position: usize) -> usize {
        let mut before = 0;
        for run in &self.runs {
            if position < before + run.len {
                return run.row + (position - before);
            }
            before += run.len;
        }
        // Not reached: every beam is in a run.
        usize::MAX
    }
}

/// The pings read so far.
#[derive(Debug, Default)]
struct Groups {
    pings: BTreeMap<u64, Group>,
    /// Data rows merged.
    rows: usize,
    /// `(row, line)` where a row's line is not the previous row's plus one.
    breaks: Vec<(usize, usize)>,
}

/// Where a ping's beam number repeats: the earliest such row in file
/// order.
#[derive(Debug, Clone, Copy)]
struct Duplicate {
    row: usize,
    first_row: usize,
    ping: u64,
    beam: u32,
}

impl Groups {
    /// Adds one block's rows (the next in file order); its error, or a
    /// duplicate before it, ends the reading.
    fn merge(&mut self, path: &Path, beam: Column, block: BeamBlock) -> Result<(), SurveyError> {
        for (row, line) in block.breaks {
            let row = self.rows + row;
            if self.line_of(row) != line {
                self.breaks.push((row, line));
            }
        }
        let mut start = 0;
        for (ping, len) in block.runs {
            let beams = block.beams.get(start..start + len).unwrap_or_default();
            let row = self.rows + start;
            let group = self.pings.entry(ping).or_insert_with(|| Group {
                ping: Ping::new(ping),
                runs: Vec::new(),
            });
            match group.runs.last_mut() {
                Some(run) if run.row + run.len == row => run.len += len,
                _ => group.runs.push(Run { row, len }),
            }
            group.ping.beams.reserve(beams.len());
            let pushed = beams.iter().enumerate().try_for_each(|(k, b)| {
                group.ping.push(*b).map_err(|e| {
                    let message = match e {
                        SurveyError::Invalid(m) => m,
                        e => e.to_string(),
                    };
                    (row + k, message)
                })
            });
            if let Err((row, message)) = pushed {
                return Err(SurveyError::BadField {
                    path: path.into(),
                    line: self.line_of(row),
                    column: "tx_time_s".into(),
                    message,
                });
            }
            start += len;
        }
        self.rows += block.beams.len();
        let Some(failure) = block.failure else {
            return Ok(());
        };
        if let Some(duplicate) = self.first_duplicate() {
            return Err(self.duplicate_error(path, beam, duplicate, None));
        }
        if let Some((ping, number, line)) = failure.key {
            let first = self
                .pings
                .get(&ping)
                .and_then(|group| Some(group.row_of(group.ping.beams.iter().position(|b| b.beam == number)?)));
            if let Some(first_row) = first {
                let duplicate = Duplicate {
                    row: self.rows,
                    first_row,
                    ping,
                    beam: number,
                };
                return Err(self.duplicate_error(path, beam, duplicate, Some(line)));
            }
        }
        Err(failure.error)
    }

    /// The pings, once every row is merged.
    fn finish(mut self, path: &Path, beam: Column) -> Result<Vec<Ping>, SurveyError> {
        if self.rows == 0 {
            return Err(SurveyError::EmptyTable { path: path.into() });
        }
        if let Some(duplicate) = self.first_duplicate() {
            return Err(self.duplicate_error(path, beam, duplicate, None));
        }
        let pings = std::mem::take(&mut self.pings);
        Ok(pings
            .into_values()
            .map(|mut group| {
                // A ping continued in a later block may have grown its
                // vector by doubling.
                let beams = &mut group.ping.beams;
                if beams.capacity() > beams.len() + beams.len() / 8 {
                    beams.shrink_to_fit();
                }
                group.ping.tx_times_s.shrink_to_fit();
                group.ping
            })
            .collect())
    }

    /// The line of data row `row`.
    fn line_of(&self, row: usize) -> usize {
        let after = self.breaks.partition_point(|&(r, _)| r <= row);
        match after.checked_sub(1).and_then(|i| self.breaks.get(i)) {
            Some(&(r, line)) => line + (row - r),
            None => 0,
        }
    }

    /// The earliest row (in file order) whose ping and beam appeared before.
    fn first_duplicate(&self) -> Option<Duplicate> {
        self.pings
            .par_iter()
            .map_init(Vec::new, |scratch, (&ping, group)| {
                let (first, second) = first_repeat(&group.ping.beams, scratch)?;
                Some(Duplicate {
                    row: group.row_of(second),
                    first_row: group.row_of(first),
                    ping,
                    beam: group.ping.beams.get(second)?.beam,
                })
            })
            .flatten()
            .min_by_key(|duplicate| duplicate.row)
    }

    /// The error for `duplicate` (at `line` if given, else at its row's).
    fn duplicate_error(&self, path: &Path, beam: Column, duplicate: Duplicate, line: Option<usize>) -> SurveyError {
        let Duplicate {
            row,
            first_row,
            ping,
            beam: number,
        } = duplicate;
        let first = self.line_of(first_row);
        bad_field(
            path,
            line.unwrap_or_else(|| self.line_of(row)),
            beam.name(),
            format!("ping {ping} beam {number} appears twice (first at line {first})"),
        )
    }
}

/// The positions `(first, second)` of the earliest repeated beam number
/// among `beams`: `second` is the smallest position whose number appeared
/// before, `first` where it did. `scratch` is reused between calls.
fn first_repeat(beams: &[Beam], scratch: &mut Vec<usize>) -> Option<(usize, usize)> {
    let largest = beams.iter().map(|b| b.beam as usize).max()?;
    if largest <= 4 * beams.len() + 4096 {
        // Beam numbers are small: a table indexed by number.
        scratch.clear();
        scratch.resize(largest + 1, usize::MAX);
        for (position, beam) in beams.iter().enumerate() {
            let slot = scratch.get_mut(beam.beam as usize)?;
            if *slot != usize::MAX {
                return Some((*slot, position));
            }
            *slot = position;
        }
        return None;
    }
    let mut order: Vec<(u32, usize)> = beams.iter().enumerate().map(|(p, b)| (b.beam, p)).collect();
    order.sort_unstable();
    order
        .windows(2)
        .filter_map(|pair| match pair {
            [(a, first), (b, second)] if a == b => Some((*first, *second)),
            _ => None,
        })
        .min_by_key(|&(_, second)| second)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beams(numbers: &[u32]) -> Vec<Beam> {
        numbers
            .iter()
            .map(|&beam| Beam {
                beam,
                twtt_s: 1.0,
                tx_steer_rad: 0.0,
                rx_steer_rad: 0.0,
                sector: 0,
                tx_event: 0,
            })
            .collect()
    }

    #[test]
    fn first_repeat_finds_the_earliest_second_occurrence() {
        let mut scratch = Vec::new();
        for offset in [0, 4_000_000_000] {
            let numbers = |n: &[u32]| beams(&n.iter().map(|b| b + offset).collect::<Vec<_>>());
            assert_eq!(first_repeat(&numbers(&[0, 1, 2, 3]), &mut scratch), None);
            assert_eq!(first_repeat(&numbers(&[5, 1, 2, 1, 5]), &mut scratch), Some((1, 3)));
            assert_eq!(first_repeat(&numbers(&[7, 3, 7, 3, 7]), &mut scratch), Some((0, 2)));
            assert_eq!(first_repeat(&numbers(&[2, 2]), &mut scratch), Some((0, 1)));
        }
        assert_eq!(first_repeat(&[], &mut scratch), None);
    }

    #[test]
    fn line_numbers_are_kept_compactly() {
        let groups = Groups {
            breaks: vec![(0, 3), (4, 10), (5, 20)],
            ..Groups::default()
        };
        let lines: Vec<usize> = (0..8).map(|row| groups.line_of(row)).collect();
        assert_eq!(lines, [3, 4, 5, 6, 10, 20, 21, 22]);
    }
}
