//! Streaming CSV output: one row per communication point, written as it is computed,
//! so memory stays flat however long the run. Reals are written in their shortest
//! round-trip form (ryu), so reading the CSV back gives the exact values.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// A CSV file being written row by row.
pub struct Recorder {
    out: BufWriter<File>,
    /// The row being built; written with one call at its end (capacity reused).
    row: Vec<u8>,
    path: PathBuf,
    rows: u64,
    first_in_row: bool,
    ryu: ryu::Buffer,
}

impl Recorder {
    /// Creates the file and writes the header `time,<columns...>`.
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let f = File::create(path).map_err(|e| Error::io(path, e))?;
        let mut r = Self {
            out: BufWriter::with_capacity(1 << 16, f),
            row: Vec::with_capacity(256),
            path: path.to_owned(),
            rows: 0,
            first_in_row: true,
            ryu: ryu::Buffer::new(),
        };
        r.string(b"time")?;
        for c in columns {
            r.string(c.as_bytes())?;
        }
        r.end_row()?;
        r.rows = 0;
        Ok(r)
    }

    fn sep(&mut self) {
        if !self.first_in_row {
            self.row.push(b',');
        }
        self.first_in_row = false;
    }

    /// Appends a Real field.
    #[inline]
    pub fn real(&mut self, x: f64) -> Result<()> {
        self.sep();
        let s = self.ryu.format(x);
        self.row.extend_from_slice(s.as_bytes());
        Ok(())
    }

    /// Appends an Integer field.
    #[inline]
    pub fn integer(&mut self, i: i32) -> Result<()> {
        self.sep();
        // Writing into a Vec cannot fail.
        let _ = write!(self.row, "{i}");
        Ok(())
    }

    /// Appends a Boolean field as 0 or 1.
    #[inline]
    pub fn boolean(&mut self, b: bool) -> Result<()> {
        self.sep();
        self.row.push(if b { b'1' } else { b'0' });
        Ok(())
    }

    /// Appends a String field, quoted when it holds a comma, quote or line break.
    pub fn string(&mut self, s: &[u8]) -> Result<()> {
        self.sep();
        if s.iter().any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r')) {
            self.row.push(b'"');
            for &b in s {
                if b == b'"' {
                    self.row.extend_from_slice(b"\"\"");
                } else {
                    self.row.push(b);
                }
            }
            self.row.push(b'"');
        } else {
            self.row.extend_from_slice(s);
        }
        Ok(())
    }

    fn wrap<T>(&self, r: std::io::Result<T>) -> Result<T> {
        r.map_err(|e| Error::io(&self.path, e))
    }

    /// Ends the current row.
    pub fn end_row(&mut self) -> Result<()> {
        self.row.push(b'\n');
        let r = self.out.write_all(&self.row);
        self.row.clear();
        self.first_in_row = true;
        self.rows += 1;
        self.wrap(r)
    }

    /// Number of complete data rows written.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Writes buffered rows to the file.
    pub fn flush(&mut self) -> Result<()> {
        let r = self.out.flush();
        self.wrap(r)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
