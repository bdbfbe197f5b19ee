//! Streaming CSV output: one row per communication point, so memory stays flat
//! however long the run. Reals are written in their shortest round-trip form (zmij),
//! so reading the CSV back gives the exact values.
//!
//! Formatting numbers costs more than the rest of a master step on small FMUs, so it
//! is done off the step thread. The step thread only copies each field's raw value
//! into the chunk being filled ([`Recorder::real`] and friends); a chunk holding
//! complete rows goes to a writer thread, which formats it and writes it to the file,
//! then hands the emptied chunk back. A fixed ring of [`CHUNKS`] chunks is allocated
//! up front and recycled, so a steady run does not allocate (string fields and the
//! text reuse their chunk's byte buffers, which grow to their steady size the first
//! time each chunk is used). When all chunks are in flight, the writer is the slower
//! thread: rather than wait for it, the step thread formats the newest queued chunk
//! itself (the writer then only writes it), so on small FMUs the two threads share the
//! formatting; it waits only when every queued chunk is formatted or being formatted.
//! Memory stays bounded whatever the relative speeds, and chunks reach the file in
//! the order recorded (only the writer writes, from the front of the queue).
//!
//! Nothing recorded is lost: [`Recorder::flush`] (also called when the recorder is
//! dropped, e.g. after an FMU failed mid-run) hands over every complete row and waits
//! until the writer has written them. A write error (a full disk) is reported by the
//! next [`Recorder::end_row`] or [`Recorder::flush`] as an error naming the file.

use std::collections::VecDeque;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

use crate::error::{Error, Result};

/// Chunks in the ring: one being filled, the others queued or being written.
pub const CHUNKS: usize = 4;
/// Fields (plus one row end each) a chunk holds before it is handed to the writer.
const CHUNK_CELLS: usize = 8192;
/// Longest text of a number field with its separator (`-2.2250738585072014e-308,`).
const MAX_NUMBER_TEXT: usize = 25;

/// One recorded field, unformatted.
#[derive(Clone, Copy, Debug)]
enum Cell {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    /// Bytes `start..start + len` of the chunk's string arena.
    Str {
        start: u32,
        len: u32,
    },
    /// The end of a row.
    End,
}

/// Complete rows of fields, as the step thread recorded them, and once formatted
/// their text.
#[derive(Debug, Default)]
struct Chunk {
    cells: Vec<Cell>,
    strings: Vec<u8>,
    text: Vec<u8>,
}

impl Chunk {
    fn with_capacity(cells: usize) -> Self {
        Self {
            cells: Vec::with_capacity(cells),
            strings: Vec::new(),
            // room for the longest number of each cell, so only string fields can
            // make the text grow
            text: Vec::with_capacity(cells * MAX_NUMBER_TEXT),
        }
    }

    fn clear(&mut self) {
        self.cells.clear();
        self.strings.clear();
        self.text.clear();
    }
}

/// A chunk in the writer's queue.
#[derive(Debug)]
enum Queued {
    /// Recorded, not formatted yet.
    Raw(Chunk),
    /// Being formatted by the recording thread (at most one chunk at a time).
    Formatting,
    /// Formatted: its `text` is ready to be written.
    Text(Chunk),
}

impl Queued {
    /// Takes a raw chunk out, leaving the placeholder; anything else stays as it is.
    fn take_raw(&mut self) -> Option<Chunk> {
        match std::mem::replace(self, Queued::Formatting) {
            Queued::Raw(c) => Some(c),
            other => {
                *self = other;
                None
            }
        }
    }
}

/// What the step thread and the writer share, under one lock.
#[derive(Debug)]
struct State {
    /// Chunks to write, oldest first.
    full: VecDeque<Queued>,
    /// Written chunks, ready to be filled again.
    empty: Vec<Chunk>,
    /// Flushes asked for; the writer has done `flushed` of them.
    flush_asked: u64,
    flushed: u64,
    /// The recorder is dropped: write what is queued, then stop.
    closing: bool,
    /// The first write error; later chunks are dropped unwritten.
    error: Option<io::Error>,
    /// Set when the writer thread has stopped, normally or by a panic.
    stopped: bool,
}

#[derive(Debug)]
struct Shared {
    state: Mutex<State>,
    /// Signalled when the writer has work (a chunk, a formatted chunk, a flush or the
    /// close).
    to_writer: Condvar,
    /// Signalled when the writer has returned a chunk or finished a flush.
    to_recorder: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        // The state stays consistent even if a holder panicked: every change is a
        // single push, pop or assignment.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// Tells the recorder the writer stopped, also when it unwinds from a panic, so the
/// step thread never waits for a writer that is gone.
struct StopGuard(Arc<Shared>);

impl Drop for StopGuard {
    fn drop(&mut self) {
        self.0.lock().stopped = true;
        self.0.to_recorder.notify_all();
    }
}

/// A CSV file being written row by row.
pub struct Recorder {
    /// The chunk being filled with the current and the last complete rows.
    chunk: Chunk,
    /// Cells in `chunk` that belong to complete rows.
    complete: usize,
    shared: Arc<Shared>,
    writer: Option<JoinHandle<()>>,
    path: PathBuf,
    rows: u64,
    /// A write error was already reported; later calls report that it happened.
    failed: bool,
    /// Formats queued chunks while the writer is behind (see [`Recorder::end_row`]).
    fmt: RowFormatter,
    /// Chunks formatted on the recording thread so far.
    formatted_here: u64,
}

impl Recorder {
    /// Creates the file, writes the header `time,<columns...>` and starts the writer
    /// thread.
    pub fn create(path: &Path, columns: &[String]) -> Result<Self> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        // The writer writes the header first, so that an error writing it is reported
        // as any other.
        let mut header = Vec::new();
        put_string(&mut header, b"time");
        for c in columns {
            put_string(&mut header, c.as_bytes());
        }
        end_row(&mut header);

        // Whole rows per chunk: a row of `time` plus the columns has one more cell,
        // its end.
        let row = columns.len() + 2;
        let cells = CHUNK_CELLS.max(row).div_ceil(row) * row;
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                full: VecDeque::with_capacity(CHUNKS),
                empty: (1..CHUNKS).map(|_| Chunk::with_capacity(cells)).collect(),
                flush_asked: 0,
                flushed: 0,
                closing: false,
                error: None,
                stopped: false,
            }),
            to_writer: Condvar::new(),
            to_recorder: Condvar::new(),
        });
        let writer = {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("csv-writer".into())
                .spawn(move || write_chunks(shared, file, header))
                .map_err(|e| Error::io(path, e))?
        };
        Ok(Self {
            chunk: Chunk::with_capacity(cells),
            complete: 0,
            shared,
            writer: Some(writer),
            path: path.to_owned(),
            rows: 0,
            failed: false,
            fmt: RowFormatter::new(),
            formatted_here: 0,
        })
    }

    /// Appends a Real field.
    #[inline]
    pub fn real(&mut self, x: f64) -> Result<()> {
        self.chunk.cells.push(Cell::Real(x));
        Ok(())
    }

    /// Appends an Integer field.
    #[inline]
    pub fn integer(&mut self, i: i32) -> Result<()> {
        self.chunk.cells.push(Cell::Integer(i));
        Ok(())
    }

    /// Appends a Boolean field, written as 0 or 1.
    #[inline]
    pub fn boolean(&mut self, b: bool) -> Result<()> {
        self.chunk.cells.push(Cell::Boolean(b));
        Ok(())
    }

    /// Appends a String field, written quoted when it holds a comma, quote or line
    /// break.
    pub fn string(&mut self, s: &[u8]) -> Result<()> {
        let start = self.chunk.strings.len();
        let (Ok(start32), Ok(len)) = (u32::try_from(start), u32::try_from(s.len())) else {
            return Err(Error::io(
                &self.path,
                io::Error::other("string fields over 4 GiB in one chunk"),
            ));
        };
        self.chunk.strings.extend_from_slice(s);
        self.chunk.cells.push(Cell::Str {
            start: start32,
            len,
        });
        Ok(())
    }

    /// Ends the current row. When the chunk is full it goes to the writer; an error
    /// the writer met since the last call is reported here.
    #[inline]
    pub fn end_row(&mut self) -> Result<()> {
        self.chunk.cells.push(Cell::End);
        self.complete = self.chunk.cells.len();
        self.rows += 1;
        if self.chunk.cells.len() >= self.chunk.cells.capacity() {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Number of complete data rows recorded (all written once [`Recorder::flush`]
    /// returns).
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Hands every complete row to the writer and waits until they are in the file.
    pub fn flush(&mut self) -> Result<()> {
        self.hand_over()?;
        let mut st = self.shared.lock();
        st.flush_asked += 1;
        let asked = st.flush_asked;
        self.shared.to_writer.notify_one();
        while st.flushed < asked && !st.stopped {
            st = self
                .shared
                .to_recorder
                .wait(st)
                .unwrap_or_else(|e| e.into_inner());
        }
        let done = st.flushed >= asked;
        let error = st.error.take();
        drop(st);
        self.report(error)?;
        if !done {
            return Err(self.writer_gone());
        }
        Ok(())
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Chunks of rows this (the recording) thread formatted itself because the writer
    /// thread was behind, instead of waiting for it; a diagnostic.
    pub fn chunks_formatted_here(&self) -> u64 {
        self.formatted_here
    }

    /// Sends the complete rows of the current chunk to the writer (keeping a row in
    /// progress) and takes an empty chunk; if all are in flight, formats queued chunks
    /// meanwhile, and waits only when none is left to format.
    #[cold]
    #[inline(never)]
    fn hand_over(&mut self) -> Result<()> {
        if self.failed {
            // The rows cannot be written any more; keep memory flat.
            self.chunk.clear();
            self.complete = 0;
            return Err(self.writer_gone());
        }
        if self.complete == 0 {
            return Ok(());
        }
        let mut st = self.shared.lock();
        let error = st.error.take();
        let stopped = st.stopped;
        if error.is_some() || stopped {
            drop(st);
            self.report(error)?;
            return Err(self.writer_gone());
        }
        while st.empty.is_empty() && !st.stopped {
            // The writer is behind: rather than wait, format the newest queued chunk
            // (the last the writer will reach), outside the lock.
            if let Some(mut c) = st.full.iter_mut().rev().find_map(Queued::take_raw) {
                drop(st);
                self.fmt.chunk(&mut c);
                self.formatted_here += 1;
                st = self.shared.lock();
                // The writer only pops from the front, so the placeholder moved, but it
                // is the only one.
                if let Some(slot) = st.full.iter_mut().find(|q| matches!(q, Queued::Formatting)) {
                    *slot = Queued::Text(c);
                }
                self.shared.to_writer.notify_one();
                continue;
            }
            st = self
                .shared
                .to_recorder
                .wait(st)
                .unwrap_or_else(|e| e.into_inner());
        }
        let Some(mut next) = st.empty.pop() else {
            drop(st);
            return Err(self.writer_gone());
        };
        // A row in progress (only when flushing mid-row) moves to the new chunk.
        let first_open = self.complete;
        if first_open < self.chunk.cells.len() {
            let strings_from = self.chunk.cells[first_open..]
                .iter()
                .find_map(|c| match *c {
                    Cell::Str { start, .. } => Some(start as usize),
                    _ => None,
                })
                .unwrap_or(self.chunk.strings.len());
            next.strings
                .extend_from_slice(&self.chunk.strings[strings_from..]);
            for &c in &self.chunk.cells[first_open..] {
                next.cells.push(match c {
                    Cell::Str { start, len } => Cell::Str {
                        start: start - strings_from as u32,
                        len,
                    },
                    other => other,
                });
            }
            self.chunk.cells.truncate(first_open);
            self.chunk.strings.truncate(strings_from);
        }
        st.full
            .push_back(Queued::Raw(std::mem::replace(&mut self.chunk, next)));
        self.complete = 0;
        drop(st);
        self.shared.to_writer.notify_one();
        Ok(())
    }

    /// Turns a write error into the error for the caller, once; after that every
    /// call says that writing had failed.
    fn report(&mut self, error: Option<io::Error>) -> Result<()> {
        match error {
            Some(e) => {
                self.failed = true;
                Err(Error::io(&self.path, e))
            }
            None => Ok(()),
        }
    }

    #[cold]
    fn writer_gone(&self) -> Error {
        let why = if self.failed {
            "writing had failed earlier; rows after the failure are lost"
        } else {
            "the CSV writer thread stopped"
        };
        Error::io(&self.path, io::Error::other(why))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // Best effort: an error here has no one left to hear it (callers that care
        // call `flush` first, which reports it).
        let _ = self.hand_over();
        let mut st = self.shared.lock();
        // A placeholder left here means formatting it unwound (a panic on this
        // thread): its rows are lost, but the writer must not wait for them.
        st.full.retain(|q| !matches!(q, Queued::Formatting));
        st.closing = true;
        drop(st);
        self.shared.to_writer.notify_one();
        if let Some(w) = self.writer.take() {
            let _ = w.join();
        }
    }
}

/// The writer thread: writes `header`, then formats and writes chunks in order until
/// the recorder closes.
fn write_chunks(shared: Arc<Shared>, mut file: File, header: Vec<u8>) {
    let _stop = StopGuard(shared.clone());
    let mut fmt = RowFormatter::new();
    let mut failed = false;
    let header_written = file.write_all(&header);
    let mut st = shared.lock();
    // An error writing the header is reported as any other.
    if let Err(e) = header_written {
        failed = true;
        st.error.get_or_insert(e);
    }
    loop {
        let next = match st.full.pop_front() {
            Some(Queued::Raw(c)) => Some((c, false)),
            Some(Queued::Text(c)) => Some((c, true)),
            Some(Queued::Formatting) => {
                // The recording thread is formatting the oldest chunk: wait for it.
                st.full.push_front(Queued::Formatting);
                st = shared.to_writer.wait(st).unwrap_or_else(|e| e.into_inner());
                continue;
            }
            None => None,
        };
        if let Some((mut chunk, formatted)) = next {
            drop(st);
            let r = if failed {
                Ok(())
            } else {
                if !formatted {
                    fmt.chunk(&mut chunk);
                }
                file.write_all(&chunk.text)
            };
            chunk.clear();
            st = shared.lock();
            if let Err(e) = r {
                failed = true;
                st.error.get_or_insert(e);
            }
            st.empty.push(chunk);
            shared.to_recorder.notify_one();
        } else if st.flushed < st.flush_asked {
            let asked = st.flush_asked;
            drop(st);
            let r = if failed { Ok(()) } else { file.flush() };
            st = shared.lock();
            if let Err(e) = r {
                failed = true;
                st.error.get_or_insert(e);
            }
            st.flushed = asked;
            shared.to_recorder.notify_one();
        } else if st.closing {
            drop(st);
            if !failed {
                let _ = file.flush();
            }
            return;
        } else {
            st = shared.to_writer.wait(st).unwrap_or_else(|e| e.into_inner());
        }
    }
}

/// Formatting state: number buffers, one per thread that formats.
struct RowFormatter {
    real: zmij::Buffer,
    int: itoa::Buffer,
}

impl RowFormatter {
    fn new() -> Self {
        Self {
            real: zmij::Buffer::new(),
            int: itoa::Buffer::new(),
        }
    }

    /// Formats the rows of `c` into its (empty) `text`.
    fn chunk(&mut self, c: &mut Chunk) {
        let text = &mut c.text;
        for cell in &c.cells {
            match *cell {
                Cell::Real(x) => {
                    text.extend_from_slice(self.real.format(x).as_bytes());
                    text.push(b',');
                }
                Cell::Integer(i) => {
                    text.extend_from_slice(self.int.format(i).as_bytes());
                    text.push(b',');
                }
                Cell::Boolean(b) => {
                    text.extend_from_slice(if b { b"1," } else { b"0," });
                }
                Cell::Str { start, len } => {
                    let s = &c.strings[start as usize..(start + len) as usize];
                    put_string(text, s);
                }
                Cell::End => end_row(text),
            }
        }
    }
}

/// Appends a field and its separator, quoting it when it holds a comma, quote or
/// line break.
fn put_string(out: &mut Vec<u8>, s: &[u8]) {
    if s.iter().any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r')) {
        out.push(b'"');
        for &b in s {
            if b == b'"' {
                out.extend_from_slice(b"\"\"");
            } else {
                out.push(b);
            }
        }
        out.push(b'"');
    } else {
        out.extend_from_slice(s);
    }
    out.push(b',');
}

/// Ends a row: every field was followed by a comma; the last one becomes the line
/// break.
fn end_row(out: &mut Vec<u8>) {
    match out.last_mut() {
        Some(b @ b',') => *b = b'\n',
        _ => out.push(b'\n'),
    }
}
