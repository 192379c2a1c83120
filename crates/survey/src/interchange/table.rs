//! The CSV dialect of interchange §2: a header row naming the columns
//! (order free, extra columns ignored), `,` separated fields with the
//! surrounding whitespace trimmed, no quoting, `.` decimal; lines starting
//! with `#` and blank lines are ignored anywhere, also before the header.

use crate::SurveyError;
use std::path::Path;

/// A column found in the header.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Column {
    index: usize,
    name: &'static str,
}

impl Column {
    /// The column's name.
    pub(crate) fn name(&self) -> &'static str {
        self.name
    }
}

/// A parsed table borrowing the file's text.
#[derive(Debug)]
pub(crate) struct Table<'a> {
    path: &'a Path,
    header_line: usize,
    header: Vec<&'a str>,
    rows: Vec<(usize, &'a str)>,
}

/// One data row, split into fields.
#[derive(Debug)]
pub(crate) struct Record<'a> {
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
    pub(crate) fn parse(path: &'a Path, text: &'a str) -> Result<Self, SurveyError> {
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
    pub(crate) fn column(&self, name: &'static str) -> Result<Column, SurveyError> {
        self.optional_column(name)?.ok_or_else(|| SurveyError::MissingColumn {
            path: self.path.into(),
            line: self.header_line,
            column: name,
        })
    }

    /// The optional column `name`; a column named twice is an error.
    pub(crate) fn optional_column(&self, name: &'static str) -> Result<Option<Column>, SurveyError> {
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
    pub(crate) fn require_rows(&self) -> Result<(), SurveyError> {
        if self.rows.is_empty() {
            return Err(SurveyError::EmptyTable { path: self.path.into() });
        }
        Ok(())
    }

    /// The data rows in file order; a row with fewer fields than the header
    /// is an error naming the first missing column, one with more fields
    /// an error too.
    pub(crate) fn records(&self) -> impl Iterator<Item = Result<Record<'a>, SurveyError>> + '_ {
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
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// A [`SurveyError::BadField`] for this row.
    pub(crate) fn error(&self, column: &str, message: impl Into<String>) -> SurveyError {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_comments_and_fields() {
        let path = Path::new("t.csv");
        let text = "\u{feff}# comment\n\n  a , b ,c\r\n1, 2.5 ,3\n# x\n\n4,5,6\n";
        let table = Table::parse(path, text).expect("table");
        let (a, c) = (table.column("a").expect("a"), table.column("c").expect("c"));
        let records: Vec<_> = table.records().collect::<Result<_, _>>().expect("records");
        assert_eq!(records.len(), 2);
        assert_eq!(records[0].line(), 4);
        assert_eq!(records[1].line(), 7);
        assert_eq!(records[0].number(a).expect("number"), 1.0);
        assert_eq!(records[1].integer::<u16>(c).expect("integer"), 6);
        assert!(table.optional_column("z").expect("ok").is_none());
        assert!(matches!(
            table.column("z"),
            Err(SurveyError::MissingColumn { line: 3, .. })
        ));
    }

    #[test]
    fn bad_fields() {
        let path = Path::new("t.csv");
        let table = Table::parse(path, "a,b\n1,\nx,1\n-1,2.5\n1,2,3\n").expect("table");
        let (a, b) = (table.column("a").expect("a"), table.column("b").expect("b"));
        let records: Vec<_> = table.records().collect();
        let first = records[0].as_ref().expect("row");
        assert!(matches!(first.number(b), Err(SurveyError::BadField { line: 2, .. })));
        let second = records[1].as_ref().expect("row");
        assert!(second.number(a).is_err());
        let third = records[2].as_ref().expect("row");
        assert!(third.integer::<u32>(a).is_err());
        assert!(third.integer::<u32>(b).is_err());
        assert!(matches!(&records[3], Err(SurveyError::BadField { line: 5, .. })));
        assert!(matches!(
            Table::parse(path, "# only\n\n"),
            Err(SurveyError::EmptyTable { .. })
        ));
        let dup = Table::parse(path, "a,a\n1,2\n").expect("table");
        assert!(dup.column("a").is_err());
    }
}
