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
use crate::table::Table;

/// The most bytes of rows ([`Table::bytes_for`]) a run may hold in memory: 64 MiB, 4.2
/// million fields (a 400 s run at 1 ms of nine columns). A sweep case holds one run's
/// table at a time (see [`crate::runner::run_runs`]).
pub const MEMORY_LIMIT: u64 = 64 << 20;

/// Chunks in the ring: one being filled, the others queued or being written.
pub const CHUNKS: usize = 4;
/// Fields (plus one row end each) a chunk holds before it is handed to the writer.
const CHUNK_CELLS: usize = 8192;
/// Longest text of a number field with its separator (`-2.2250738585072014e-308,`).
const MAX_NUMBER_TEXT: usize = 25;

/// One recorded field, unformatted (also what a [`crate::table::Table`] holds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Cell {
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
    /// Written chunks, ready to be filled again, oldest first. Taken in turn (not
    /// last-in first-out), so every chunk of the ring is filled early in a run and its
    /// string arena reaches its steady size then, not at the first time the writer
    /// falls behind.
    empty: VecDeque<Chunk>,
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
    /// The chunk being filled, complete rows only. The recording thread locks it once
    /// per row (to append the row) and never while it calls an FMU, so after a crash
    /// inside an FMU call the writer thread can take it and write its rows.
    current: Mutex<Chunk>,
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

    fn current(&self) -> MutexGuard<'_, Chunk> {
        // Rows are appended whole, so the chunk is consistent even after a panic.
        self.current.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// `try_lock` for up to half a second: in an emergency the holder may be a thread
/// frozen by a signal handler, and the process must end anyway.
fn try_lock_for<T>(m: &Mutex<T>) -> Option<MutexGuard<'_, T>> {
    for _ in 0..250 {
        match m.try_lock() {
            Ok(g) => return Some(g),
            Err(std::sync::TryLockError::Poisoned(e)) => return Some(e.into_inner()),
            Err(std::sync::TryLockError::WouldBlock) => {
                std::thread::sleep(std::time::Duration::from_millis(2))
            }
        }
    }
    None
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

/// A CSV file being written row by row: as `<name>.partial` until it is complete
/// (flushed or closed, also after a failed run or a crash), then renamed to its name.
pub struct Recorder {
    /// The row being recorded (its string fields in `row.strings`).
    row: Chunk,
    /// Cells in the shared current chunk.
    cells: usize,
    /// Capacity of a chunk in cells.
    capacity: usize,
    shared: Arc<Shared>,
    writer: Option<JoinHandle<()>>,
    path: PathBuf,
    partial: PathBuf,
    renamed: bool,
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
        // A FIFO or a device (not a regular file) is written as it is.
        let special = path.exists() && !path.is_file();
        let partial = if special {
            path.to_owned()
        } else {
            partial_path(path)
        };
        let file = File::create(&partial).map_err(|e| Error::io(&partial, e))?;
        // The writer writes the header first, so that an error writing it is reported
        // as any other.
        let mut header = Vec::new();
        put_string(&mut header, b"time");
        for c in columns {
            put_string(&mut header, c.as_bytes());
        }
        end_row(&mut header);

        // Whole rows per chunk.
        let row = row_cells(columns.len());
        let cells = CHUNK_CELLS.max(row).div_ceil(row) * row;
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                full: VecDeque::with_capacity(CHUNKS),
                empty: {
                    let mut empty = VecDeque::with_capacity(CHUNKS);
                    empty.extend((1..CHUNKS).map(|_| Chunk::with_capacity(cells)));
                    empty
                },
                flush_asked: 0,
                flushed: 0,
                closing: false,
                error: None,
                stopped: false,
            }),
            current: Mutex::new(Chunk::with_capacity(cells)),
            to_writer: Condvar::new(),
            to_recorder: Condvar::new(),
        });
        let writer = {
            let shared = shared.clone();
            let names = (partial.clone(), path.to_owned());
            let poller = crate::guard::Poller::for_this_thread();
            crate::guard::writer_spawning();
            std::thread::Builder::new()
                .name("csv-writer".into())
                .spawn(move || write_chunks(shared, file, header, names, poller))
                .map_err(|e| {
                    crate::guard::writer_stopped();
                    Error::io(path, e)
                })?
        };
        let mut row = Chunk::default();
        row.cells.reserve(row_cells(columns.len()));
        Ok(Self {
            row,
            cells: 0,
            capacity: cells,
            shared,
            writer: Some(writer),
            path: path.to_owned(),
            partial,
            renamed: false,
            rows: 0,
            failed: false,
            fmt: RowFormatter::new(),
            formatted_here: 0,
        })
    }

    /// Appends a number field to the row being recorded.
    #[inline]
    fn push(&mut self, cell: Cell) {
        self.row.cells.push(cell);
    }

    /// Appends a Real field.
    #[inline]
    pub fn real(&mut self, x: f64) -> Result<()> {
        self.push(Cell::Real(x));
        Ok(())
    }

    /// Appends an Integer field.
    #[inline]
    pub fn integer(&mut self, i: i32) -> Result<()> {
        self.push(Cell::Integer(i));
        Ok(())
    }

    /// Appends a Boolean field, written as 0 or 1.
    #[inline]
    pub fn boolean(&mut self, b: bool) -> Result<()> {
        self.push(Cell::Boolean(b));
        Ok(())
    }

    /// Appends a String field, written quoted when it holds a comma, quote or line
    /// break.
    pub fn string(&mut self, s: &[u8]) -> Result<()> {
        let start = self.row.strings.len();
        let (Ok(start32), Ok(len)) = (u32::try_from(start), u32::try_from(s.len())) else {
            return Err(Error::io(
                &self.path,
                io::Error::other("string fields over 4 GiB in one chunk"),
            ));
        };
        self.row.strings.extend_from_slice(s);
        self.row.cells.push(Cell::Str {
            start: start32,
            len,
        });
        Ok(())
    }

    /// Ends the current row. When the chunk is full it goes to the writer; an error
    /// the writer met since the last call is reported here.
    #[inline]
    pub fn end_row(&mut self) -> Result<()> {
        self.row.cells.push(Cell::End);
        {
            let mut c = self.shared.current();
            if self.row.strings.is_empty() {
                c.cells.extend_from_slice(&self.row.cells);
            } else {
                append_rebased(&mut c, &self.row);
            }
            self.cells = c.cells.len();
        }
        self.row.cells.clear();
        self.row.strings.clear();
        self.rows += 1;
        if self.cells >= self.capacity {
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
        let r = self.wait_written();
        self.rename();
        r
    }

    /// Renames `<name>.partial` to its name, once.
    fn rename(&mut self) {
        if !self.renamed && self.partial != self.path {
            // A failure leaves the rows under the partial name, which says enough.
            self.renamed = std::fs::rename(&self.partial, &self.path).is_ok();
        }
    }

    fn wait_written(&mut self) -> Result<()> {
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
            self.shared.current().clear();
            self.cells = 0;
            return Err(self.writer_gone());
        }
        if self.cells == 0 {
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
        let Some(next) = st.empty.pop_front() else {
            drop(st);
            return Err(self.writer_gone());
        };
        let full = std::mem::replace(&mut *self.shared.current(), next);
        st.full.push_back(Queued::Raw(full));
        self.cells = 0;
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
        self.rename();
    }
}

/// Where a run's rows go: a CSV file streamed by a [`Recorder`], or a [`Table`] in
/// memory.
#[derive(Clone, Copy, Debug)]
pub enum Destination<'a> {
    /// The CSV file at this path.
    Csv(&'a Path),
    /// A table in memory, named in messages by this label.
    Memory(&'a str),
}

impl<'a> From<&'a Path> for Destination<'a> {
    fn from(p: &'a Path) -> Self {
        Destination::Csv(p)
    }
}

impl<'a> From<&'a PathBuf> for Destination<'a> {
    fn from(p: &'a PathBuf) -> Self {
        Destination::Csv(p)
    }
}

/// What records a run's rows, row by row, into its [`Destination`].
pub enum Sink {
    /// Into a CSV file.
    Csv(Recorder),
    /// Into a table; the watchdog polls in place of the CSV writer thread (see
    /// [`crate::guard`]).
    Memory(Table, crate::guard::Watchdog),
}

impl Sink {
    /// Opens `to` for rows of `time` and `columns`; a table gets room for `rows` rows.
    pub fn open(to: Destination<'_>, columns: &[String], rows: u64) -> Result<Self> {
        Ok(match to {
            Destination::Csv(path) => Sink::Csv(Recorder::create(path, columns)?),
            Destination::Memory(label) => {
                if !Table::fits(rows, columns.len()) {
                    return Err(Error::Invalid {
                        context: label.to_owned(),
                        message: format!(
                            "{rows} rows of {} columns take {} bytes, more than the {} \
                             a run may hold in memory: record it to CSV",
                            columns.len() + 1,
                            Table::bytes_for(rows, columns.len()),
                            MEMORY_LIMIT
                        ),
                    });
                }
                let watchdog = crate::guard::Watchdog::start().map_err(|e| Error::Invalid {
                    context: label.to_owned(),
                    message: format!("could not start the watchdog thread of the run: {e}"),
                })?;
                Sink::Memory(Table::new(label, columns, rows as usize), watchdog)
            }
        })
    }

    /// Appends a Real field.
    #[inline]
    pub fn real(&mut self, x: f64) -> Result<()> {
        self.push(Cell::Real(x))
    }

    /// Appends an Integer field.
    #[inline]
    pub fn integer(&mut self, i: i32) -> Result<()> {
        self.push(Cell::Integer(i))
    }

    /// Appends a Boolean field.
    #[inline]
    pub fn boolean(&mut self, b: bool) -> Result<()> {
        self.push(Cell::Boolean(b))
    }

    /// Appends a number field.
    #[inline]
    fn push(&mut self, cell: Cell) -> Result<()> {
        match self {
            Sink::Csv(r) => r.push(cell),
            Sink::Memory(t, _) => t.push(cell),
        }
        Ok(())
    }

    /// Appends a String field.
    pub fn string(&mut self, s: &[u8]) -> Result<()> {
        match self {
            Sink::Csv(r) => r.string(s),
            Sink::Memory(t, _) => t.push_string(s).map_err(|message| Error::Invalid {
                context: t.label().to_owned(),
                message: message.into(),
            }),
        }
    }

    /// Ends the current row.
    #[inline]
    pub fn end_row(&mut self) -> Result<()> {
        match self {
            Sink::Csv(r) => r.end_row(),
            Sink::Memory(t, _) => {
                t.end_row();
                Ok(())
            }
        }
    }

    /// Complete rows recorded.
    pub fn rows(&self) -> u64 {
        match self {
            Sink::Csv(r) => r.rows(),
            Sink::Memory(t, _) => t.rows() as u64,
        }
    }

    /// The table, taken out (an empty one stays), if the rows went to memory.
    pub fn take_table(&mut self) -> Option<Table> {
        match self {
            Sink::Csv(_) => None,
            Sink::Memory(t, _) => Some(std::mem::take(t)),
        }
    }

    /// Writes every complete row (a table has nothing to write).
    pub fn flush(&mut self) -> Result<()> {
        match self {
            Sink::Csv(r) => r.flush(),
            Sink::Memory(..) => Ok(()),
        }
    }
}

/// Cells of a row of `columns` columns: `time`, the columns, and its end.
fn row_cells(columns: usize) -> usize {
    columns + 2
}

/// `<path>.partial`, the name of a CSV while it is written.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".partial");
    PathBuf::from(p)
}

/// Appends a row with string fields, moving their offsets into the chunk's arena.
fn append_rebased(c: &mut Chunk, row: &Chunk) {
    let base = c.strings.len() as u32;
    c.strings.extend_from_slice(&row.strings);
    c.cells.extend(row.cells.iter().map(|&cell| match cell {
        Cell::Str { start, len } => Cell::Str {
            start: start + base,
            len,
        },
        other => other,
    }));
}

/// The writer thread: writes `header`, then formats and writes chunks in order until
/// the recorder closes; `poller` watches the step thread's calls.
fn write_chunks(
    shared: Arc<Shared>,
    mut file: File,
    header: Vec<u8>,
    names: (PathBuf, PathBuf),
    mut poller: crate::guard::Poller,
) {
    let _stop = StopGuard(shared.clone());
    crate::guard::writer_started();
    let _count = crate::guard::WriterCount;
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
        if let crate::guard::Action::Drain = poller.poll() {
            drop(st);
            emergency_drain(&shared, &mut file, &mut fmt, failed, &names);
            poller.drained();
        }
        let next = match st.full.pop_front() {
            Some(Queued::Raw(c)) => Some((c, false)),
            Some(Queued::Text(c)) => Some((c, true)),
            Some(Queued::Formatting) => {
                // The recording thread is formatting the oldest chunk: wait for it.
                st.full.push_front(Queued::Formatting);
                st = wait(&shared, st);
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
            st.empty.push_back(chunk);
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
            st = wait(&shared, st);
        }
    }
}

fn wait<'a>(shared: &'a Shared, st: MutexGuard<'a, State>) -> MutexGuard<'a, State> {
    shared
        .to_writer
        .wait_timeout(st, crate::guard::POLL)
        .map(|(g, _)| g)
        .unwrap_or_else(|e| e.into_inner().0)
}

/// The process is about to end (a crash, a hung call): writes every queued chunk and
/// the complete rows of the chunk being filled, in order, and renames the file.
fn emergency_drain(
    shared: &Shared,
    file: &mut File,
    fmt: &mut RowFormatter,
    failed: bool,
    (partial, path): &(PathBuf, PathBuf),
) {
    if failed {
        return;
    }
    if let Some(mut st) = try_lock_for(&shared.state) {
        while let Some(q) = st.full.pop_front() {
            match q {
                Queued::Raw(mut c) => {
                    fmt.chunk(&mut c);
                    let _ = file.write_all(&c.text);
                }
                Queued::Text(c) => {
                    let _ = file.write_all(&c.text);
                }
                // Being formatted by a thread that is frozen: those rows cannot be had.
                Queued::Formatting => {}
            }
        }
    }
    if let Some(mut c) = try_lock_for(&shared.current) {
        let mut chunk = std::mem::take(&mut *c);
        chunk.text.clear();
        fmt.chunk(&mut chunk);
        let _ = file.write_all(&chunk.text);
    }
    let _ = file.flush();
    if partial != path {
        let _ = std::fs::rename(partial, path);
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
