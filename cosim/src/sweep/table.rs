//! A sweep's results: one [`Record`] per case, the append-only journal that makes a
//! killed sweep resumable, and the final tables `cases.csv` and `cases.jsonl`.
//!
//! `journal.jsonl`: a header line `{"journal": "exo-cosim sweep", "version": 1,
//! "fingerprint", "file", "cases", "shard": [i, n] | null, "metrics": [...]}`, then one
//! line per finished case, `{"index", "status", "error", "wall_time_s", "metrics"}`,
//! with every number written as the text of its shortest round-trip decimal (so a
//! resumed or merged table has the same bits as an uninterrupted one). Each line is
//! written whole with one `write` and `fsync`ed before the next case is counted done;
//! a last line without its newline (the process killed while writing it) is ignored
//! and cut off when the sweep resumes.
//!
//! `cases.csv`: `index`, each swept and derived value (by its name), each metric, then
//! `status` (`ok` or `failed`), `error` (the failure's message, empty when ok) and
//! `wall_time_s` (the case's wall time, the one column that measures the machine and
//! not the model). An undefined metric or a failed case's metrics are empty cells.
//! Rows are in index order. `cases.jsonl`: the same, one JSON object per line:
//! `{"index", "parameters": {name: value}, "metrics": {name: value | null}, "status",
//! "error", "wall_time_s"}`.

use std::io::{BufRead, Seek, Write};
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::spec::Sweep;
use crate::error::{Error, Result};

/// Name of the journal in the output folder.
pub const JOURNAL: &str = "journal.jsonl";

/// How one case ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Case index.
    pub index: u64,
    /// Metric values in the order of the journal's metrics (None: undefined or failed).
    pub metrics: Vec<Option<f64>>,
    /// None when the case ran; else its error message.
    pub error: Option<String>,
    /// Wall time of the case (s).
    pub wall_time_s: f64,
}

impl Record {
    /// The record as JSON, as a journal line holds it and an isolated case's process
    /// writes it.
    pub fn to_json(&self) -> Value {
        json!({
            "index": self.index,
            "status": if self.error.is_some() { "failed" } else { "ok" },
            "error": self.error.clone().unwrap_or_default(),
            "wall_time_s": num(self.wall_time_s),
            "metrics": self.metrics.iter().map(|m| m.map(num)).collect::<Vec<_>>(),
        })
    }

    /// Reads a record written by [`Self::to_json`], or says what it lacks.
    pub fn from_json(v: &Value) -> std::result::Result<Self, &'static str> {
        let index = v["index"].as_u64().ok_or("no index")?;
        let metrics = v["metrics"]
            .as_array()
            .ok_or("no metrics")?
            .iter()
            .map(parse_num)
            .collect();
        let error =
            (v["status"] != "ok").then(|| v["error"].as_str().unwrap_or_default().to_owned());
        Ok(Record {
            index,
            metrics,
            error,
            wall_time_s: parse_num(&v["wall_time_s"]).unwrap_or(f64::NAN),
        })
    }
}

/// What the journal's header holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Hash of the cases and the scenario (see [`fingerprint`]).
    pub fingerprint: String,
    /// Cases in the whole sweep.
    pub cases: u64,
    /// This folder's shard (i, n), 1-based, if any.
    pub shard: Option<(u64, u64)>,
    /// Metric columns.
    pub metrics: Vec<String>,
}

fn num(x: f64) -> String {
    ryu::Buffer::new().format(x).to_owned()
}

fn parse_num(v: &Value) -> Option<f64> {
    v.as_str().and_then(|s| s.parse().ok())
}

/// FNV-1a (64 bit) of the sweep's scenario table, every case's values and the metric
/// names: two folders with the same fingerprint hold cases of one sweep.
pub fn fingerprint(sweep: &Sweep, metrics: &[String]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |b: &[u8]| {
        for &x in b {
            h ^= u64::from(x);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        h ^= 0xff;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    };
    feed(
        toml::Value::Table(sweep.table.clone())
            .to_string()
            .as_bytes(),
    );
    for c in sweep.columns() {
        feed(c.as_bytes());
    }
    for case in &sweep.cases {
        for v in &case.values {
            feed(v.to_string().as_bytes());
        }
    }
    for m in metrics {
        feed(m.as_bytes());
    }
    format!("{h:016x}")
}

/// The append-only journal of one output folder.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: std::fs::File,
}

impl Journal {
    /// Opens `out/journal.jsonl`: a new one gets `header`; an existing one must have
    /// the same header (else an error naming what differs) and its complete records
    /// are returned (a torn last line is cut off).
    pub fn open(out: &Path, header: &Header, file_name: &Path) -> Result<(Self, Vec<Record>)> {
        let path = out.join(JOURNAL);
        if !path.exists() {
            let mut file = std::fs::OpenOptions::new()
                .create_new(true)
                .append(true)
                .open(&path)
                .map_err(|e| Error::io(&path, e))?;
            let line = json!({
                "journal": "exo-cosim sweep",
                "version": 1,
                "fingerprint": header.fingerprint,
                "file": file_name.display().to_string(),
                "cases": header.cases,
                "shard": header.shard.map(|(i, n)| vec![i, n]),
                "metrics": header.metrics,
            })
            .to_string()
                + "\n";
            file.write_all(line.as_bytes())
                .and_then(|()| file.sync_data())
                .map_err(|e| Error::io(&path, e))?;
            return Ok((Self { path, file }, Vec::new()));
        }
        let (found, records, good_len) = read(&path)?;
        let what = if found.fingerprint != header.fingerprint || found.metrics != header.metrics {
            Some("another sweep (other cases, scenario or metrics)".to_owned())
        } else if found.shard != header.shard {
            let s = |s: Option<(u64, u64)>| {
                s.map_or("the whole sweep".into(), |(i, n)| format!("shard {i}/{n}"))
            };
            Some(format!("{} (this is {})", s(found.shard), s(header.shard)))
        } else {
            None
        };
        if let Some(what) = what {
            return Err(Error::Invalid {
                context: path.display().to_string(),
                message: format!(
                    "the folder holds the journal of {what}; give another --out or remove it"
                ),
            });
        }
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        // Cut a torn last line so the next record starts on a line of its own.
        file.set_len(good_len)
            .and_then(|()| file.seek(std::io::SeekFrom::End(0)).map(|_| ()))
            .map_err(|e| Error::io(&path, e))?;
        Ok((Self { path, file }, records))
    }

    /// Appends one record, whole, and syncs it to disk.
    pub fn append(&mut self, r: &Record) -> Result<()> {
        let line = r.to_json().to_string() + "\n";
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.sync_data())
            .map_err(|e| Error::io(&self.path, e))
    }
}

/// Reads a journal: its header, its complete records, and the byte length up to the
/// end of the last complete line.
pub fn read(path: &Path) -> Result<(Header, Vec<Record>, u64)> {
    let bad = |line: usize, m: &str| Error::Invalid {
        context: format!("{}: line {line}", path.display()),
        message: m.to_owned(),
    };
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut reader = std::io::BufReader::new(f);
    let mut buf = Vec::new();
    let mut good_len = 0u64;
    let mut header = None;
    let mut records = Vec::new();
    let mut line_no = 0;
    loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| Error::io(path, e))?;
        if n == 0 || buf.last() != Some(&b'\n') {
            break; // the end, or a torn last line
        }
        line_no += 1;
        let v: Value = serde_json::from_slice(&buf)
            .map_err(|e| bad(line_no, &format!("not a journal line ({e})")))?;
        if header.is_none() {
            if v["journal"] != "exo-cosim sweep" || v["version"] != 1 {
                return Err(bad(line_no, "not the journal of an orchestrator sweep"));
            }
            let shard = v["shard"]
                .as_array()
                .and_then(|a| Some((a.first()?.as_u64()?, a.get(1)?.as_u64()?)));
            header = Some(Header {
                fingerprint: v["fingerprint"].as_str().unwrap_or_default().to_owned(),
                cases: v["cases"].as_u64().unwrap_or_default(),
                shard,
                metrics: v["metrics"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .filter_map(|m| m.as_str().map(str::to_owned))
                    .collect(),
            });
        } else {
            records.push(Record::from_json(&v).map_err(|m| bad(line_no, m))?);
        }
        good_len += n as u64;
    }
    let header = header.ok_or_else(|| bad(1, "the journal has no header line"))?;
    Ok((header, records, good_len))
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => num(*x),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn value_json(v: &toml::Value) -> Value {
    match v {
        toml::Value::Float(x) => json!(x),
        toml::Value::Integer(i) => json!(i),
        toml::Value::Boolean(b) => json!(b),
        toml::Value::String(s) => json!(s),
        other => json!(other.to_string()),
    }
}

/// Writes `cases.csv` and `cases.jsonl` of `records` (sorted by index) into `out`,
/// each through a temporary file and a rename. Rows are written as they are made, so
/// the tables take no memory that grows with the number of cases.
pub fn write_tables(
    out: &Path,
    sweep: &Sweep,
    metrics: &[String],
    records: &[Record],
) -> Result<(PathBuf, PathBuf)> {
    let (c, j) = (out.join("cases.csv"), out.join("cases.jsonl"));
    let (c_tmp, j_tmp) = (out.join("cases.csv.tmp"), out.join("cases.jsonl.tmp"));
    let create = |p: &Path| {
        std::fs::File::create(p)
            .map(std::io::BufWriter::new)
            .map_err(|e| Error::io(p, e))
    };
    let mut csv = csv::Writer::from_writer(create(&c_tmp)?);
    let csv_err = |e: csv::Error| match e.into_kind() {
        csv::ErrorKind::Io(e) => Error::io(&c_tmp, e),
        other => Error::io(&c_tmp, std::io::Error::other(format!("{other:?}"))),
    };
    let mut jsonl = create(&j_tmp)?;
    let columns = sweep.columns();
    let mut header = vec!["index".to_owned()];
    header.extend(columns.iter().map(|c| (*c).to_owned()));
    header.extend(metrics.iter().cloned());
    header.extend(["status", "error", "wall_time_s"].map(String::from));
    csv.write_record(&header).map_err(csv_err)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for r in records {
        let case = &sweep.cases[r.index as usize];
        row.clear();
        row.push(r.index.to_string());
        row.extend(case.values.iter().map(value_text));
        row.extend(r.metrics.iter().map(|m| m.map(num).unwrap_or_default()));
        row.push(if r.error.is_some() { "failed" } else { "ok" }.into());
        row.push(r.error.clone().unwrap_or_default());
        row.push(num(r.wall_time_s));
        csv.write_record(&row).map_err(csv_err)?;
        let params: serde_json::Map<String, Value> = columns
            .iter()
            .zip(&case.values)
            .map(|(c, v)| ((*c).to_owned(), value_json(v)))
            .collect();
        let ms: serde_json::Map<String, Value> = metrics
            .iter()
            .zip(&r.metrics)
            .map(|(n, m)| (n.clone(), json!(m)))
            .collect();
        let line = json!({
            "index": r.index,
            "parameters": params,
            "metrics": ms,
            "status": if r.error.is_some() { "failed" } else { "ok" },
            "error": r.error.clone().unwrap_or_default(),
            "wall_time_s": r.wall_time_s,
        });
        serde_json::to_writer(&mut jsonl, &line)
            .map_err(std::io::Error::from)
            .and_then(|()| jsonl.write_all(b"\n"))
            .map_err(|e| Error::io(&j_tmp, e))?;
    }
    csv.flush().map_err(|e| Error::io(&c_tmp, e))?;
    jsonl.flush().map_err(|e| Error::io(&j_tmp, e))?;
    drop((csv, jsonl));
    std::fs::rename(&c_tmp, &c).map_err(|e| Error::io(&c, e))?;
    std::fs::rename(&j_tmp, &j).map_err(|e| Error::io(&j, e))?;
    Ok((c, j))
}
