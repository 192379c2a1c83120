//! The CSV dialect of interchange §2: a header row naming the columns
//! (order free, extra columns ignored), `,` separated fields with the
//! surrounding whitespace trimmed, no quoting, `.` decimal; lines starting
//! with `#` and blank lines are ignored anywhere, also before the header.
//!
//! Tables are streamed: the file is read in blocks of about
//! [`ReadOptions::block_bytes`](super::ReadOptions) cut after a line end, so
//! the whole text is never held; the blocks after the header are parsed in
//! parallel (rayon) and handed to the caller in file order, so the result
//! does not depend on the number of threads.
//!
//! Errors are the ones of reading the whole file first and then parsing it
//! row by row: an I/O error anywhere wins, then the first invalid UTF-8 in
//! the file, then the first error of the header or the rows in file order.
//! To keep that order, a table that fails is still read to its end (only
//! checking that it is UTF-8) before the error is returned.

use crate::SurveyError;
use std::fs::File;
use std::io::Read as _;
use std::path::{Path, PathBuf};

/// How many columns a reader may select from a header; a row keeps only
/// those fields, in a fixed array on the stack.
pub(crate) const MAX_COLUMNS: usize = 8;

/// The slot of a header column that no reader selected.
const UNUSED: u8 = u8::MAX;

/// The UTF-8 byte order mark, ignored at the start of a file.
const BOM: &[u8] = b"\xef\xbb\xbf";

/// The error for invalid UTF-8 at `line` (1-based) of `path`.
pub(crate) fn not_utf8(path: &Path, line: usize) -> SurveyError {
    SurveyError::io(
        path,
        std::io::Error::new(std::io::ErrorKind::InvalidData, format!("line {line}: not valid UTF-8")),
    )
}

/// A [`SurveyError::BadField`].
pub(crate) fn bad_field(path: &Path, line: usize, column: &str, message: impl Into<String>) -> SurveyError {
    SurveyError::BadField {
        path: path.into(),
        line,
        column: column.into(),
        message: message.into(),
    }
}

/// The error of opening or reading `path`: [`SurveyError::MissingFile`]
/// when it does not exist.
fn open_error(path: &Path, what: &'static str, e: std::io::Error) -> SurveyError {
    match e.kind() {
        std::io::ErrorKind::NotFound => SurveyError::MissingFile {
            path: path.into(),
            what,
        },
        _ => SurveyError::io(path, e),
    }
}

fn is_ignored(line: &str) -> bool {
    let line = line.trim();
    line.is_empty() || line.starts_with('#')
}

/// The line without its line end, as [`str::lines`] gives it.
fn strip_line_end(line: &str) -> &str {
    match line.strip_suffix('\n') {
        Some(line) => line.strip_suffix('\r').unwrap_or(line),
        None => line,
    }
}

// ---------------------------------------------------------------------------
// Blocks

/// A piece of the file holding whole lines (the last block of a file
/// without a final newline ends with its last line).
#[derive(Debug)]
pub(crate) struct Block {
    bytes: Vec<u8>,
    /// Where the text starts in `bytes` (after a byte order mark, or after
    /// the header in the header's block).
    start: usize,
    /// The line number (1-based) of the line starting at `start`.
    first_line: usize,
}

impl Block {
    /// The block's text, or the invalid-UTF-8 error naming its line. Blocks
    /// end after a `\n`, which is never inside a UTF-8 sequence, so checking
    /// each block finds the same first error as checking the whole file.
    fn text(&self, path: &Path) -> Result<&str, SurveyError> {
        let bytes = self.bytes.get(self.start..).unwrap_or_default();
        std::str::from_utf8(bytes).map_err(|e| {
            let valid = bytes.get(..e.valid_up_to()).unwrap_or_default();
            not_utf8(path, self.first_line + count_newlines(valid))
        })
    }
}

fn count_newlines(bytes: &[u8]) -> usize {
    // In chunks whose count fits a byte: the compiler vectorises this.
    let mut chunks = bytes.chunks_exact(128);
    let mut count = 0;
    for chunk in &mut chunks {
        count += usize::from(chunk.iter().map(|&b| u8::from(b == b'\n')).sum::<u8>());
    }
    count + chunks.remainder().iter().filter(|&&b| b == b'\n').count()
}

/// Reads a file as [`Block`]s of about `block_bytes`, cut after the last
/// line end in each read (a line longer than a block makes the block
/// longer).
#[derive(Debug)]
struct Blocks {
    path: PathBuf,
    file: File,
    block_bytes: usize,
    /// The start of a line read after the last complete line of the
    /// previous block.
    carry: Vec<u8>,
    /// The line number of the next block's first line.
    next_line: usize,
    /// Whether the file's end was reached.
    at_end: bool,
    /// Whether no block was returned yet (the byte order mark is only
    /// skipped in the first).
    first: bool,
}

impl Blocks {
    fn open(path: &Path, what: &'static str, block_bytes: usize) -> Result<Self, SurveyError> {
        let file = File::open(path).map_err(|e| open_error(path, what, e))?;
        Ok(Self {
            path: path.into(),
            file,
            block_bytes: block_bytes.max(1),
            carry: Vec::new(),
            next_line: 1,
            at_end: false,
            first: true,
        })
    }

    /// Whether every block has been returned.
    fn is_done(&self) -> bool {
        self.at_end && self.carry.is_empty()
    }

    /// The next block, `None` at the end of the file.
    fn next_block(&mut self) -> Result<Option<Block>, SurveyError> {
        if self.is_done() {
            return Ok(None);
        }
        let mut bytes = Vec::with_capacity(self.block_bytes + self.carry.len());
        bytes.append(&mut self.carry);
        // Bytes before `searched` hold no line end.
        let mut searched = 0;
        let cut = loop {
            if !self.at_end {
                let want = self.block_bytes as u64;
                let read = (&self.file)
                    .take(want)
                    .read_to_end(&mut bytes)
                    .map_err(|e| SurveyError::io(&self.path, e))?;
                if (read as u64) < want {
                    self.at_end = true;
                }
            }
            let fresh = bytes.get(searched..).unwrap_or_default();
            if let Some(i) = fresh.iter().rposition(|&b| b == b'\n') {
                break searched + i + 1;
            }
            if self.at_end {
                break bytes.len();
            }
            searched = bytes.len();
        };
        if let Some(tail) = bytes.get(cut..) {
            self.carry.extend_from_slice(tail);
        }
        bytes.truncate(cut);
        let start = if std::mem::take(&mut self.first) && bytes.starts_with(BOM) {
            BOM.len()
        } else {
            0
        };
        let first_line = self.next_line;
        self.next_line += count_newlines(&bytes);
        Ok(Some(Block {
            bytes,
            start,
            first_line,
        }))
    }

    /// Up to `n` further blocks.
    fn next_batch(&mut self, n: usize) -> Result<Vec<Block>, SurveyError> {
        let mut batch = Vec::with_capacity(n);
        while batch.len() < n {
            match self.next_block()? {
                Some(block) => batch.push(block),
                None => break,
            }
        }
        Ok(batch)
    }

    /// The error to report once `failure` was found: reads the rest of the
    /// file, since an I/O error anywhere wins, then the first invalid UTF-8,
    /// then any other error.
    fn finish(&mut self, mut failure: Failure) -> SurveyError {
        loop {
            match self.next_block() {
                Err(io) => return io,
                Ok(None) => return failure.into_error(),
                Ok(Some(block)) => {
                    if let Failure::Other(_) = failure {
                        failure = failure.or_utf8(block.text(&self.path).err());
                    }
                }
            }
        }
    }
}

/// Why reading a table stops, before the rest of the file is read.
#[derive(Debug)]
enum Failure {
    /// The first invalid UTF-8 in the file: only an I/O error wins over it.
    Utf8(SurveyError),
    /// An error of the header or of a row: invalid UTF-8 later in the file
    /// still wins over it.
    Other(SurveyError),
}

impl Failure {
    /// `self`, or the invalid UTF-8 `utf8` found after it.
    fn or_utf8(self, utf8: Option<SurveyError>) -> Self {
        match (self, utf8) {
            (Self::Other(_), Some(utf8)) => Self::Utf8(utf8),
            (failure, _) => failure,
        }
    }

    fn into_error(self) -> SurveyError {
        match self {
            Self::Utf8(error) | Self::Other(error) => error,
        }
    }
}

// ---------------------------------------------------------------------------
// Header and records

/// A column found in the header.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Column {
    index: usize,
    slot: usize,
    name: &'static str,
}

impl Column {
    /// The column's name.
    pub(crate) fn name(&self) -> &'static str {
        self.name
    }
}

/// A table's header row, and the columns a reader selected from it.
#[derive(Debug)]
pub(crate) struct Header {
    path: PathBuf,
    line: usize,
    names: Vec<String>,
    /// For each header column, its slot in [`Record`]'s fields, or
    /// [`UNUSED`].
    slots: Vec<u8>,
    selected: usize,
}

impl Header {
    fn new(path: &Path, line: usize, text: &str) -> Self {
        let names: Vec<String> = text.split(',').map(|name| name.trim().to_owned()).collect();
        Self {
            path: path.into(),
            line,
            slots: vec![UNUSED; names.len()],
            names,
            selected: 0,
        }
    }

    /// The required column `name`.
    pub(crate) fn column(&mut self, name: &'static str) -> Result<Column, SurveyError> {
        self.optional_column(name)?.ok_or_else(|| SurveyError::MissingColumn {
            path: self.path.clone(),
            line: self.line,
            column: name,
        })
    }

    /// The optional column `name`; a column named twice is an error.
    pub(crate) fn optional_column(&mut self, name: &'static str) -> Result<Option<Column>, SurveyError> {
        let mut found = self
            .names
            .iter()
            .enumerate()
            .filter(|(_, h)| *h == name)
            .map(|(i, _)| i);
        let index = match (found.next(), found.next()) {
            (Some(index), None) => index,
            (None, _) => return Ok(None),
            (Some(_), Some(_)) => {
                return Err(bad_field(
                    &self.path,
                    self.line,
                    name,
                    "the column appears more than once in the header",
                ));
            }
        };
        let Some(slot) = self.slots.get_mut(index) else {
            return Ok(None);
        };
        if *slot == UNUSED {
            if self.selected >= MAX_COLUMNS {
                // A reader selecting too many columns: not the file's fault.
                return Err(SurveyError::Invalid(format!(
                    "{}: a table reader may select at most {MAX_COLUMNS} columns",
                    self.path.display()
                )));
            }
            // (< MAX_COLUMNS ≤ 255)
            *slot = self.selected as u8;
            self.selected += 1;
        }
        Ok(Some(Column {
            index,
            slot: usize::from(*slot),
            name,
        }))
    }

    /// The data rows of `text` (whose first line is line `first_line`) in
    /// order, skipping comments and blank lines; a row with fewer fields
    /// than the header is an error naming the first missing column, one
    /// with more fields an error too.
    pub(crate) fn records<'a>(&'a self, text: &'a str, first_line: usize) -> Records<'a> {
        Records {
            header: self,
            text,
            at: 0,
            line: first_line,
        }
    }

    /// The record of a row with `found` fields.
    fn record<'a>(
        &'a self,
        line: usize,
        found: usize,
        fields: [&'a str; MAX_COLUMNS],
    ) -> Result<Record<'a>, SurveyError> {
        let expected = self.names.len();
        if let Some(missing) = self.names.get(found) {
            return Err(bad_field(
                &self.path,
                line,
                missing,
                format!("the row has {found} fields but the header has {expected}: this column is missing"),
            ));
        }
        if found > expected {
            return Err(bad_field(
                &self.path,
                line,
                &format!("field {}", expected + 1),
                format!("the row has {found} fields but the header has only {expected}"),
            ));
        }
        Ok(Record {
            path: &self.path,
            line,
            found,
            fields,
        })
    }
}

/// The data rows of a block: see [`Header::records`]. Each line is scanned
/// once, for its commas and its end; only the selected fields are kept.
#[derive(Debug)]
pub(crate) struct Records<'a> {
    header: &'a Header,
    text: &'a str,
    /// Where the next line starts in `text`.
    at: usize,
    /// Its line number.
    line: usize,
}

impl<'a> Iterator for Records<'a> {
    type Item = Result<Record<'a>, SurveyError>;

    fn next(&mut self) -> Option<Self::Item> {
        let (text, bytes) = (self.text, self.text.as_bytes());
        while self.at < bytes.len() {
            let (start, line) = (self.at, self.line);
            self.line += 1;
            let mut fields = [""; MAX_COLUMNS];
            let mut found = 0;
            let mut keep = |found: usize, from: usize, to: usize| {
                if let Some(&slot) = self.header.slots.get(found) {
                    if let Some(place) = fields.get_mut(usize::from(slot)) {
                        // At ASCII bytes: always on character boundaries.
                        *place = trim(text.get(from..to).unwrap_or_default());
                    }
                }
            };
            let mut from = start;
            let mut end = start;
            loop {
                end = next_separator(bytes, end);
                match bytes.get(end) {
                    Some(b',') => {
                        keep(found, from, end);
                        found += 1;
                        end += 1;
                        from = end;
                    }
                    // A line end, or the end of the text.
                    _ => break,
                }
            }
            self.at = end + 1;
            // As `str::lines`: a `\r` before the `\n` is part of the line end.
            let stop = if bytes.get(end) == Some(&b'\n') && end > from && bytes.get(end - 1) == Some(&b'\r') {
                end - 1
            } else {
                end
            };
            keep(found, from, stop);
            found += 1;
            let certainly_data = bytes.get(start).is_some_and(|&b| b > b' ' && b < 0x80 && b != b'#');
            if !certainly_data && is_ignored(text.get(start..stop).unwrap_or_default()) {
                continue;
            }
            return Some(self.header.record(line, found, fields));
        }
        None
    }
}

/// The position of the first `,` or `\n` in `bytes` from `at`, or the
/// length of `bytes`. Looks at eight bytes at a time: in a word, the bytes
/// equal to `,` or `\n` are those for which the word XOR the repeated byte
/// has a zero byte, and the lowest set bit of the classic zero-byte test
/// marks the first of them exactly.
fn next_separator(bytes: &[u8], mut at: usize) -> usize {
    const ONES: u64 = u64::from_ne_bytes([0x01; 8]);
    const HIGHS: u64 = u64::from_ne_bytes([0x80; 8]);
    const COMMAS: u64 = u64::from_ne_bytes([b','; 8]);
    const NEWLINES: u64 = u64::from_ne_bytes([b'\n'; 8]);
    let zero_bytes = |x: u64| x.wrapping_sub(ONES) & !x & HIGHS;
    while let Some(chunk) = bytes.get(at..at + 8) {
        let mut word = [0; 8];
        word.copy_from_slice(chunk);
        let word = u64::from_le_bytes(word);
        let found = zero_bytes(word ^ COMMAS) | zero_bytes(word ^ NEWLINES);
        if found != 0 {
            return at + (found.trailing_zeros() / 8) as usize;
        }
        at += 8;
    }
    while let Some(&byte) = bytes.get(at) {
        if byte == b',' || byte == b'\n' {
            return at;
        }
        at += 1;
    }
    at
}

/// [`str::trim`], quicker when the ends are visible ASCII (the common case).
fn trim(field: &str) -> &str {
    let visible = |b: Option<&u8>| b.is_some_and(|&b| b > b' ' && b < 0x80);
    if visible(field.as_bytes().first()) && visible(field.as_bytes().last()) {
        field
    } else {
        field.trim()
    }
}

/// One data row: its selected fields.
#[derive(Debug)]
pub(crate) struct Record<'a> {
    path: &'a Path,
    line: usize,
    /// How many fields the row has.
    found: usize,
    fields: [&'a str; MAX_COLUMNS],
}

impl Record<'_> {
    /// The row's line number in the file (1-based).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// A [`SurveyError::BadField`] for this row.
    pub(crate) fn error(&self, column: &str, message: impl Into<String>) -> SurveyError {
        bad_field(self.path, self.line, column, message)
    }

    fn text(&self, column: Column) -> Result<&str, SurveyError> {
        match self.fields.get(column.slot) {
            _ if column.index >= self.found => Err(self.error(column.name, "missing field")),
            Some(text) if !text.is_empty() => Ok(text),
            Some(_) => Err(self.error(column.name, "empty field")),
            None => Err(self.error(column.name, "missing field")),
        }
    }

    /// A finite number (Rust's correctly rounded `f64` parser).
    pub(crate) fn number(&self, column: Column) -> Result<f64, SurveyError> {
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
    pub(crate) fn integer<T: TryFrom<u64>>(&self, column: Column) -> Result<T, SurveyError> {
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

// ---------------------------------------------------------------------------
// Tables

/// A table being streamed: its header has been read, its data rows not yet.
#[derive(Debug)]
pub(crate) struct Table {
    blocks: Blocks,
    header: Header,
    /// The rest of the header's block.
    rest: Option<Block>,
}

impl Table {
    /// Opens the table at `path` and reads up to its header;
    /// [`SurveyError::MissingFile`] (telling `what` it should hold) when
    /// there is no such file, [`SurveyError::EmptyTable`] when there is not
    /// even a header.
    pub(crate) fn open(path: &Path, what: &'static str, block_bytes: usize) -> Result<Self, SurveyError> {
        let mut blocks = Blocks::open(path, what, block_bytes)?;
        loop {
            let Some(block) = blocks.next_block()? else {
                return Err(SurveyError::EmptyTable { path: path.into() });
            };
            let text = match block.text(path) {
                Ok(text) => text,
                Err(utf8) => return Err(blocks.finish(Failure::Utf8(utf8))),
            };
            let mut offset = 0;
            let mut header = None;
            for (i, piece) in text.split_inclusive('\n').enumerate() {
                offset += piece.len();
                let line = strip_line_end(piece);
                if !is_ignored(line) {
                    header = Some(Header::new(path, block.first_line + i, line));
                    break;
                }
            }
            if let Some(header) = header {
                let rest = Block {
                    start: block.start + offset,
                    first_line: header.line + 1,
                    bytes: block.bytes,
                };
                let rest = (rest.start < rest.bytes.len()).then_some(rest);
                return Ok(Self { blocks, header, rest });
            }
        }
    }

    /// Lets `select` pick the columns from the header; its error is
    /// returned once the rest of the file has been checked for the errors
    /// that come first (I/O, invalid UTF-8).
    pub(crate) fn select<C>(
        &mut self,
        select: impl FnOnce(&mut Header) -> Result<C, SurveyError>,
    ) -> Result<C, SurveyError> {
        // (The header's block, `rest` included, is already known to be UTF-8.)
        select(&mut self.header).map_err(|error| self.blocks.finish(Failure::Other(error)))
    }

    /// Parses the data rows: `parse` gets the text of one block and the
    /// line number of its first line, and runs in parallel on several
    /// blocks; `merge` gets each block's result in file order. When `merge`
    /// returns an error, no further block is merged and that error is
    /// returned (once the rest of the file has been checked for I/O errors
    /// and invalid UTF-8, which come first).
    pub(crate) fn read<T, P, M>(self, parse: P, mut merge: M) -> Result<(), SurveyError>
    where
        T: Send,
        P: Fn(&Header, &str, usize) -> T + Sync,
        M: FnMut(T) -> Result<(), SurveyError> + Send,
    {
        let Self {
            mut blocks,
            header,
            rest,
        } = self;
        let batch = 2 * rayon::current_num_threads().clamp(1, 32);
        let mut pending: Vec<Block> = rest.into_iter().collect();
        pending.extend(blocks.next_batch(batch.saturating_sub(pending.len()))?);
        let parse_block = |block: Block| -> Result<T, SurveyError> {
            let text = block.text(&header.path)?;
            Ok(parse(&header, text, block.first_line))
        };
        if blocks.is_done() && pending.len() <= 1 {
            // A small table: no threads.
            let Some(block) = pending.pop() else {
                return Ok(());
            };
            return parse_block(block).and_then(merge);
        }
        // Three stages at once: merge batch k, parse batch k + 1, read k + 2.
        let mut parsed: Vec<Result<T, SurveyError>> = Vec::new();
        while !(pending.is_empty() && parsed.is_empty()) {
            let ((merged, next), newly) = rayon::join(
                || {
                    rayon::join(
                        || merge_in_order(&mut merge, std::mem::take(&mut parsed)),
                        || blocks.next_batch(batch),
                    )
                },
                || {
                    use rayon::prelude::*;
                    std::mem::take(&mut pending)
                        .into_par_iter()
                        .map(parse_block)
                        .collect::<Vec<_>>()
                },
            );
            let next = next?;
            if let Err(failure) = merged {
                let failure = failure
                    .or_utf8(newly.into_iter().find_map(Result::err))
                    .or_utf8(next.iter().find_map(|block| block.text(&header.path).err()));
                return Err(blocks.finish(failure));
            }
            parsed = newly;
            pending = next;
        }
        Ok(())
    }
}

/// Merges parsed blocks in order, up to the first invalid UTF-8 or the
/// first error of `merge` (then also looking for invalid UTF-8 in the
/// blocks after it).
fn merge_in_order<T>(
    merge: &mut impl FnMut(T) -> Result<(), SurveyError>,
    parsed: Vec<Result<T, SurveyError>>,
) -> Result<(), Failure> {
    let mut parsed = parsed.into_iter();
    while let Some(block) = parsed.next() {
        match block {
            Ok(block) => {
                if let Err(error) = merge(block) {
                    return Err(Failure::Other(error).or_utf8(parsed.find_map(Result::err)));
                }
            }
            Err(utf8) => return Err(Failure::Utf8(utf8)),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str, block_bytes: usize) -> (tempfile::TempDir, Result<Table, SurveyError>) {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("t.csv");
        std::fs::write(&path, text).expect("write");
        let table = Table::open(&path, "test table", block_bytes);
        (dir, table)
    }

    /// Every record's line and the numbers in `columns`, or the first error.
    fn rows(mut table: Table, columns: &[&'static str]) -> Result<Vec<(usize, Vec<f64>)>, SurveyError> {
        let columns = table.select(|h| columns.iter().map(|c| h.column(c)).collect::<Result<Vec<_>, _>>())?;
        let mut out = Vec::new();
        table.read(
            |header, text, first_line| {
                header
                    .records(text, first_line)
                    .map(|r| {
                        let r = r?;
                        let values = columns.iter().map(|&c| r.number(c)).collect::<Result<_, _>>()?;
                        Ok((r.line(), values))
                    })
                    .collect::<Result<Vec<_>, SurveyError>>()
            },
            |block| {
                out.extend(block?);
                Ok(())
            },
        )?;
        Ok(out)
    }

    #[test]
    fn header_comments_and_fields() {
        let text = "\u{feff}# comment\n\n  a , b ,c\r\n1, 2.5 ,3\n# x\n\n4,5,6\n";
        for block_bytes in [1, 2, 3, 5, 8, 13, 1 << 20] {
            let (_dir, table) = table(text, block_bytes);
            let mut table = table.expect("table");
            let (a, c) = table.select(|h| Ok((h.column("a")?, h.column("c")?))).expect("columns");
            assert!(table.header.optional_column("z").expect("ok").is_none());
            assert!(matches!(
                table.header.column("z"),
                Err(SurveyError::MissingColumn { line: 3, .. })
            ));
            let mut records = Vec::new();
            table
                .read(
                    |header, text, first| {
                        header
                            .records(text, first)
                            .map(|r| {
                                let r = r?;
                                Ok((r.line(), r.number(a)?, r.integer::<u16>(c)?))
                            })
                            .collect::<Result<Vec<_>, SurveyError>>()
                    },
                    |block| {
                        records.extend(block?);
                        Ok(())
                    },
                )
                .expect("records");
            assert_eq!(records, [(4, 1.0, 3), (7, 4.0, 6)], "block {block_bytes}");
        }
    }

    #[test]
    fn bad_fields() {
        let (_dir, t) = table("a,b\n1,\nx,1\n-1,2.5\n1,2,3\n", 4);
        let mut t = t.expect("table");
        let (a, b) = t.select(|h| Ok((h.column("a")?, h.column("b")?))).expect("columns");
        let mut results = Vec::new();
        t.read(
            |header, text, first| {
                header
                    .records(text, first)
                    .map(|r| {
                        r.map(|r| {
                            (
                                r.line(),
                                r.number(a).is_ok(),
                                r.number(b).is_ok(),
                                r.integer::<u32>(a).is_ok(),
                                r.integer::<u32>(b).is_ok(),
                            )
                        })
                    })
                    .collect::<Vec<_>>()
            },
            |block| {
                results.extend(block);
                Ok(())
            },
        )
        .expect("read");
        assert!(matches!(results[0], Ok((2, true, false, true, false))));
        assert!(matches!(results[1], Ok((3, false, true, false, true))));
        assert!(matches!(results[2], Ok((4, true, true, false, false))));
        assert!(matches!(&results[3], Err(SurveyError::BadField { line: 5, .. })));
        let (_dir, empty) = table("# only\n\n", 3);
        assert!(matches!(empty, Err(SurveyError::EmptyTable { .. })));
        let (_dir, dup) = table("a,a\n1,2\n", 3);
        assert!(dup.expect("table").select(|h| h.column("a")).is_err());
    }

    #[test]
    fn blocks_are_cut_after_line_ends() {
        let text = "h\r\n0123456789\r\n\r\nx\ny";
        for block_bytes in 1..=text.len() + 1 {
            let (dir, _) = table("", 1);
            let path = dir.path().join("b.csv");
            std::fs::write(&path, text).expect("write");
            let mut blocks = Blocks::open(&path, "test", block_bytes).expect("open");
            let mut joined = String::new();
            let mut line = 1;
            while let Some(block) = blocks.next_block().expect("read") {
                assert_eq!(block.first_line, line);
                let piece = block.text(&path).expect("utf8");
                assert!(piece.ends_with('\n') || blocks.is_done(), "{block_bytes}: {piece:?}");
                line += count_newlines(piece.as_bytes());
                joined += piece;
            }
            assert_eq!(joined, text, "block {block_bytes}");
        }
    }

    #[test]
    fn first_invalid_utf8_wins_over_an_earlier_bad_row() {
        let mut text = b"a\n1\nx\n".to_vec();
        for i in 0..50 {
            text.extend_from_slice(format!("{i}\n").as_bytes());
        }
        text.extend_from_slice(b"\xff\n1\n\xfe\n");
        for block_bytes in [1, 7, 64, 1 << 20] {
            let dir = tempfile::tempdir().expect("tempdir");
            let path = dir.path().join("t.csv");
            std::fs::write(&path, &text).expect("write");
            // (With large blocks, already while looking for the header.)
            let read = |column| Table::open(&path, "t", block_bytes).and_then(|table| rows(table, &[column]));
            let error = read("a").expect_err("must fail");
            assert_eq!(error.to_string(), not_utf8(&path, 54).to_string(), "{block_bytes}");
            // And over a missing column.
            let error = read("b").expect_err("must fail");
            assert_eq!(error.to_string(), not_utf8(&path, 54).to_string(), "{block_bytes}");
        }
    }
}
