//! A run's rows kept in memory instead of a CSV file, and [`Source`], where metrics and
//! identifications read a run's rows from (either; figures read CSVs).
//!
//! A sweep case whose CSVs nobody keeps records into a [`Table`]: its step thread then
//! formats no number, no CSV writer thread runs beside it (only a watchdog that sleeps
//! between polls, [`crate::guard::Watchdog`]), and the metrics parse no text back
//! (formatting and parsing were about half of a small case's time), so a case keeps
//! one core busy, not two. Each field keeps the value a CSV would give once read back:
//! a Real its exact value (the CSV holds its shortest round-trip form), an Integer, a
//! Boolean as 0 or 1, a String its bytes. Metrics and identifications therefore give
//! the same numbers, bit for bit, from either source.
//!
//! The table is reserved for every row of the run before the first step (and its
//! String fields' bytes after the first row, up to [`crate::record::MEMORY_LIMIT`]), so
//! the step loop does not allocate. What it costs is [`Table::bytes_for`], 16 bytes per
//! field, plus the bytes of its String fields.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::record::Cell;

/// Rows of one run, `time` first, in memory.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// What the table is called in messages (the CSV it stands for).
    label: String,
    /// `time`, then the recorded columns.
    columns: Vec<String>,
    /// Row after row, `columns.len()` cells each; no `Cell::End`.
    cells: Vec<Cell>,
    /// The bytes of the String fields.
    strings: Vec<u8>,
}

impl Table {
    /// An empty table of `time` and `columns`, with room for `rows` rows; `label` names
    /// it in messages.
    pub fn new(label: impl Into<String>, columns: &[String], rows: usize) -> Self {
        let columns: Vec<String> = std::iter::once("time".to_string())
            .chain(columns.iter().cloned())
            .collect();
        Self {
            label: label.into(),
            cells: Vec::with_capacity(rows.saturating_mul(columns.len())),
            columns,
            strings: Vec::new(),
        }
    }

    /// Bytes the fields of `rows` rows of `columns` recorded columns (plus `time`)
    /// take.
    pub fn bytes_for(rows: u64, columns: usize) -> u64 {
        let cell = std::mem::size_of::<Cell>() as u64;
        rows.saturating_mul(columns as u64 + 1).saturating_mul(cell)
    }

    /// Whether `rows` rows of `columns` recorded columns may be held in memory: their
    /// fields take at most [`crate::record::MEMORY_LIMIT`].
    pub fn fits(rows: u64, columns: usize) -> bool {
        Self::bytes_for(rows, columns) <= crate::record::MEMORY_LIMIT
    }

    /// The name the table has in messages.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// `time`, then the recorded columns.
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Complete rows.
    pub fn rows(&self) -> usize {
        self.cells
            .len()
            .checked_div(self.columns.len())
            .unwrap_or(0)
    }

    /// Appends a field; the caller appends whole rows, `columns().len()` fields each.
    #[inline]
    pub(crate) fn push(&mut self, cell: Cell) {
        self.cells.push(cell);
    }

    /// Appends a String field.
    pub(crate) fn push_string(&mut self, s: &[u8]) -> std::result::Result<(), &'static str> {
        let start = self.strings.len();
        // start and len are at most the end, so they fit when it does
        if start
            .checked_add(s.len())
            .is_none_or(|end| u32::try_from(end).is_err())
        {
            return Err("string fields over 4 GiB in one run held in memory");
        }
        self.strings.extend_from_slice(s);
        self.cells.push(Cell::Str {
            start: start as u32,
            len: s.len() as u32,
        });
        Ok(())
    }

    /// After the fields of a row: once the first row is complete, room is reserved for
    /// as many bytes of String fields in every row the table was made for, so that
    /// strings of a steady length do not allocate in the step loop either.
    #[inline]
    pub(crate) fn end_row(&mut self) {
        if !self.strings.is_empty() && self.cells.len() == self.columns.len() {
            let rows = self.cells.capacity() / self.columns.len();
            let want = self.strings.len().saturating_mul(rows.saturating_sub(1));
            // long strings grow the arena as they come rather than reserve a guess
            self.strings
                .reserve(want.min(crate::record::MEMORY_LIMIT as usize));
        }
    }

    /// The field of `row` in column `col` as a number, as a CSV reader parses it: `Err`
    /// with its text when it is a String that is not one.
    ///
    /// Inlined into the metrics' pass over every row; a String field, rare there, is
    /// parsed out of line.
    #[inline]
    pub(crate) fn number(&self, row: usize, col: usize) -> std::result::Result<f64, String> {
        match self.cells[row * self.columns.len() + col] {
            Cell::Real(x) => Ok(x),
            Cell::Integer(i) => Ok(f64::from(i)),
            Cell::Boolean(b) => Ok(if b { 1.0 } else { 0.0 }),
            Cell::Str { start, len } => self.string_number(start, len),
            Cell::End => unreachable!("a table holds no row ends"),
        }
    }

    #[cold]
    #[inline(never)]
    fn string_number(&self, start: u32, len: u32) -> std::result::Result<f64, String> {
        parse_number(&self.strings[start as usize..(start + len) as usize])
    }
}

/// A field's text as a number, as `str::parse::<f64>` reads it (the exact value the
/// recorder wrote, in its shortest round-trip form); `Err` with the text otherwise.
pub(crate) fn parse_number(bytes: &[u8]) -> std::result::Result<f64, String> {
    std::str::from_utf8(bytes)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .ok_or_else(|| String::from_utf8_lossy(bytes).into_owned())
}

/// Where a run's rows are read from: the CSV the recorder wrote, or the table it kept.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A CSV written by the recorder.
    Csv(&'a Path),
    /// Rows kept in memory.
    Memory(&'a Table),
}

impl fmt::Display for Source<'_> {
    /// The CSV's path, or the table's label with "(in memory)".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Csv(p) => write!(f, "{}", p.display()),
            Source::Memory(t) => write!(f, "{} (in memory)", t.label),
        }
    }
}

impl<'a> From<&'a Path> for Source<'a> {
    fn from(p: &'a Path) -> Self {
        Source::Csv(p)
    }
}

impl<'a> From<&'a PathBuf> for Source<'a> {
    fn from(p: &'a PathBuf) -> Self {
        Source::Csv(p)
    }
}

impl<'a> From<&'a Table> for Source<'a> {
    fn from(t: &'a Table) -> Self {
        Source::Memory(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_read_back_as_a_csv_reader_parses_them() {
        let mut t = Table::new("r.csv", &["x".into(), "s".into()], 2);
        for (x, s) in [(0.1, "2.5"), (-0.0, "no")] {
            t.push(Cell::Real(x));
            t.push(Cell::Integer(-3));
            t.push_string(s.as_bytes()).unwrap();
        }
        assert_eq!(t.rows(), 2);
        assert_eq!(t.columns(), ["time", "x", "s"]);
        assert_eq!(t.number(0, 0), Ok(0.1));
        assert_eq!(t.number(0, 1), Ok(-3.0));
        assert_eq!(t.number(0, 2), Ok(2.5));
        assert!(t.number(1, 0).unwrap().is_sign_negative());
        assert_eq!(t.number(1, 2), Err("no".to_string()));
        assert_eq!(Source::from(&t).to_string(), "r.csv (in memory)");
        assert_eq!(Table::bytes_for(10, 2), 10 * 3 * 16);
    }

    #[test]
    fn runs_larger_than_the_memory_limit_do_not_fit() {
        // 16 bytes a field: 4 Mi fields of time and 9 columns is 419,430 rows.
        assert!(Table::fits(419_430, 9));
        assert!(!Table::fits(419_431, 9));
        assert!(!Table::fits(u64::MAX, 1));
    }
}
