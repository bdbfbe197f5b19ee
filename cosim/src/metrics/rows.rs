//! A run's recorded rows read one by one, from its CSV (in memory that does not depend
//! on its length) or from the table it kept in memory.

use std::fs::File;

use crate::error::{Error, Result};
use crate::table::{parse_number, Source, Table};

/// A run's rows, open for one pass over the `time` column and some named columns.
pub struct Rows<'a> {
    from: Reader<'a>,
    /// Field index of `time`, then of each named column.
    fields: Vec<usize>,
    context: String,
}

/// What the rows come from.
enum Reader<'a> {
    Csv {
        rd: csv::Reader<File>,
        record: csv::ByteRecord,
    },
    Memory {
        table: &'a Table,
        next: usize,
    },
}

impl<'a> Rows<'a> {
    /// Opens `source` and finds `time` and `names` in its header (an unknown name is an
    /// error suggesting the closest columns).
    pub fn open(source: impl Into<Source<'a>>, names: &[&str]) -> Result<Self> {
        let source = source.into();
        let context = source.to_string();
        let bad = |message: String| Error::Invalid {
            context: context.clone(),
            message,
        };
        let (from, headers): (Reader<'a>, Vec<String>) = match source {
            Source::Csv(path) => {
                let mut rd = csv::Reader::from_path(path).map_err(|e| bad(e.to_string()))?;
                let headers = rd.headers().map_err(|e| bad(e.to_string()))?;
                let headers = headers.iter().map(str::to_owned).collect();
                let record = csv::ByteRecord::new();
                (Reader::Csv { rd, record }, headers)
            }
            Source::Memory(table) => (Reader::Memory { table, next: 0 }, table.columns().to_vec()),
        };
        let idx = |n: &str| {
            headers.iter().position(|h| h == n).ok_or_else(|| {
                let near =
                    fmi2_schema::model_description::closest(n, headers.iter().map(String::as_str));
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
            from,
            fields,
            context,
        })
    }

    /// Reads the next row into `time` and `values` (one per name, in order); false at
    /// the end.
    pub fn next_row(&mut self, time: &mut f64, values: &mut [f64]) -> Result<bool> {
        let parsed = match &mut self.from {
            Reader::Csv { rd, record } => {
                let more = rd.read_byte_record(record).map_err(|e| Error::Invalid {
                    context: self.context.clone(),
                    message: e.to_string(),
                })?;
                if !more {
                    return Ok(false);
                }
                let record = &*record;
                fill(&self.fields, time, values, |f| csv_number(record, f))
            }
            Reader::Memory { table, next } => {
                if *next >= table.rows() {
                    return Ok(false);
                }
                let row = *next;
                *next += 1;
                fill(&self.fields, time, values, |f| table.number(row, f))
            }
        };
        parsed.map(|()| true).map_err(|text| Error::Invalid {
            context: self.context.clone(),
            message: format!("value {} is not a number", crate::error::quoted(&text)),
        })
    }
}

/// Puts the `time` field and the named fields of a row, read by `number`, into `time`
/// and `values`; `Err` with the text of the first field that is not a number.
fn fill(
    fields: &[usize],
    time: &mut f64,
    values: &mut [f64],
    number: impl Fn(usize) -> std::result::Result<f64, String>,
) -> std::result::Result<(), String> {
    *time = number(fields[0])?;
    for (v, &f) in values.iter_mut().zip(&fields[1..]) {
        *v = number(f)?;
    }
    Ok(())
}

/// The field of a CSV record as a number ([`parse_number`]).
fn csv_number(record: &csv::ByteRecord, field: usize) -> std::result::Result<f64, String> {
    parse_number(record.get(field).unwrap_or(b""))
}
