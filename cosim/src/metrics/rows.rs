//! The recorded CSV read row by row, in memory that does not depend on its length.

use std::fs::File;
use std::path::Path;

use crate::error::{Error, Result};

/// A CSV written by the recorder, open for one pass over the `time` column and some
/// named columns.
pub struct Rows {
    rd: csv::Reader<File>,
    /// Field index of `time`, then of each named column.
    fields: Vec<usize>,
    record: csv::ByteRecord,
    context: String,
}

impl Rows {
    /// Opens `csv_path` and finds `time` and `names` in its header (an unknown name
    /// is an error suggesting the closest columns).
    pub fn open(csv_path: &Path, names: &[&str]) -> Result<Self> {
        let context = csv_path.display().to_string();
        let bad = |message: String| Error::Invalid {
            context: context.clone(),
            message,
        };
        let mut rd = csv::Reader::from_path(csv_path).map_err(|e| bad(e.to_string()))?;
        let headers = rd.headers().map_err(|e| bad(e.to_string()))?.clone();
        let idx = |n: &str| {
            headers.iter().position(|h| h == n).ok_or_else(|| {
                let near = fmi2_schema::model_description::closest(n, headers.iter());
                let hint = if near.is_empty() {
                    String::new()
                } else {
                    format!(" (did you mean {}?)", near.join(", "))
                };
                bad(format!("no column {n:?}{hint}"))
            })
        };
        let fields = std::iter::once("time")
            .chain(names.iter().copied())
            .map(idx)
            .collect::<Result<_>>()?;
        Ok(Self {
            rd,
            fields,
            record: csv::ByteRecord::new(),
            context,
        })
    }

    /// Reads the next row into `time` and `values` (one per name, in order); false at
    /// the end of the file.
    pub fn next_row(&mut self, time: &mut f64, values: &mut [f64]) -> Result<bool> {
        let more = self
            .rd
            .read_byte_record(&mut self.record)
            .map_err(|e| self.bad(e.to_string()))?;
        if !more {
            return Ok(false);
        }
        *time = self.number(self.fields[0])?;
        for (v, k) in values.iter_mut().zip(1..) {
            *v = self.number(self.fields[k])?;
        }
        Ok(true)
    }

    /// The field parsed as `str::parse::<f64>` does: the exact value the recorder wrote
    /// (its shortest round-trip form).
    fn number(&self, field: usize) -> Result<f64> {
        let bytes = self.record.get(field).unwrap_or(b"");
        std::str::from_utf8(bytes)
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .ok_or_else(|| {
                let s = String::from_utf8_lossy(bytes);
                self.bad(format!(
                    "value {} is not a number",
                    crate::error::quoted(&s)
                ))
            })
    }

    fn bad(&self, message: String) -> Error {
        Error::Invalid {
            context: self.context.clone(),
            message,
        }
    }
}
