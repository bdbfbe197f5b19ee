//! What the master does when the process is about to die: an FMU crashes (SIGSEGV,
//! SIGBUS, SIGFPE, SIGILL, SIGABRT), calls `exit()`, hangs, or the user sends SIGINT or
//! SIGTERM. The one module of the orchestrator with signal handlers, and its only `unsafe`
//! (the FMI calls themselves are made by `fmi2_host`).
//!
//! - **The current call.** Every FMI call is recorded by `fmi2_host::current_call`
//!   (the instance, the function, the simulation time the master last set), one record
//!   per step thread; a crash handler reads the faulting thread's, a CSV writer or
//!   watchdog that of the step thread it serves, to say which call failed.
//! - **Crash.** The handler writes, with `write(2)` only, `FMU instance "b" crashed
//!   (SIGSEGV, ...) in fmi2DoStep at t = 1.46`, then asks every CSV writer thread to
//!   write what it holds (an emergency, `EMERGENCY`) and waits for them (at most a few seconds),
//!   and re-raises the signal with its default action: the process ends as it would
//!   have, with every recorded row on disk and the folder's status saying how.
//! - **exit() in an FMU.** An `atexit` hook does the same when the process exits while
//!   an FMI call is in progress; the exit status stays the FMU's.
//! - **SIGINT/SIGTERM.** The first one asks the step loop to stop ([`stop_signal`]): the
//!   run ends at the next step like any failed run. If it does not within
//!   [`STOP_GRACE`] (a hung FMU call), the CSV writer ends the process as for a crash;
//!   a second signal ends it at once.
//! - **Watchdog.** With `--call-timeout`, an FMI call that does not return in time is
//!   reported by the CSV writer thread (which polls the current call), and the process
//!   ends with [`EXIT_TIMEOUT`] after the rows are written.
//!
//! The CSV writer threads are the "normal context" that does the real work (formatting,
//! locks, files), so the handlers themselves only store atomics, `write(2)` and sleep.
//! A run whose rows stay in memory has no writer: a [`Watchdog`] thread polls in its
//! place (the watchdog and the stop grace), a writer with nothing to write.

use std::ffi::c_int;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU32, AtomicU64, Ordering};
use std::sync::Mutex;

use fmi2_host::current_call;
use std::time::Duration;

/// How long the step loop may take to notice a SIGINT/SIGTERM before the process is
/// ended from the writer thread (an FMU call that does not return).
pub const STOP_GRACE: Duration = Duration::from_secs(2);
/// How often a writer (or a [`Watchdog`]) that has nothing else to do polls for an
/// emergency, a hung FMU call or an unheeded stop signal.
pub const POLL: Duration = Duration::from_millis(20);
/// How long a signal handler waits for the writers to write what they hold.
const DRAIN_WAIT: Duration = Duration::from_secs(5);
/// Exit status when `--call-timeout` ended the process (as timeout(1)).
pub const EXIT_TIMEOUT: i32 = 124;
/// [`EMERGENCY`] value for an `exit()` during an FMI call (not a signal number).
const EXIT_MARK: i32 = -1;

/// Set by a handler (signal number, or [`EXIT_MARK`]): the writers must write
/// everything they hold now.
static EMERGENCY: AtomicI32 = AtomicI32::new(0);
/// Live CSV writer threads, and how many have written everything for the emergency.
static WRITERS: AtomicU32 = AtomicU32::new(0);
static DRAINED: AtomicU32 = AtomicU32::new(0);
/// The first SIGINT/SIGTERM received (0: none).
static STOP: AtomicI32 = AtomicI32::new(0);
/// `--call-timeout` in milliseconds (0: none).
static CALL_TIMEOUT_MS: AtomicU64 = AtomicU64::new(0);
static INSTALLED: AtomicBool = AtomicBool::new(false);

type StatusHook = Box<dyn Fn(&str, &str) + Send>;
/// Writes the output folder's status when the process ends abnormally: (state,
/// message). Set by the runner.
static STATUS_HOOK: Mutex<Option<StatusHook>> = Mutex::new(None);

/// The first SIGINT/SIGTERM received, if any: the step loop ends the run.
#[inline(always)]
pub fn stop_signal() -> Option<i32> {
    match STOP.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// Sets `--call-timeout`.
pub fn set_call_timeout(t: Option<Duration>) {
    CALL_TIMEOUT_MS.store(
        t.map_or(0, |d| d.as_millis().max(1) as u64),
        Ordering::Relaxed,
    );
}

/// Sets what writes the output folder's status when the process ends abnormally.
pub fn set_status_hook(hook: Option<StatusHook>) {
    *STATUS_HOOK.lock().unwrap_or_else(|e| e.into_inner()) = hook;
}

/// A CSV writer thread is about to be started (called before spawning it, so a
/// crash right after waits for it): it will poll [`Poller::poll`].
pub fn writer_spawning() {
    WRITERS.fetch_add(1, Ordering::SeqCst);
}

/// Called first in a CSV writer thread.
pub fn writer_started() {
    block_stop_signals();
}

/// A CSV writer thread stops (or could not be spawned).
pub fn writer_stopped() {
    WRITERS.fetch_sub(1, Ordering::SeqCst);
}

/// What a writer thread must do, from [`Poller::poll`].
#[derive(Debug)]
pub enum Action {
    /// Nothing.
    None,
    /// Write every row held now, then call [`Poller::drained`] (and wait to be ended).
    Drain,
}

/// State a writer keeps between polls (for the watchdog and the stop grace).
#[derive(Debug)]
pub struct Poller {
    /// The record of the step thread whose calls it watches.
    step: current_call::Thread,
    /// The poller of a run whose rows are held in memory ([`Watchdog`]): nothing is
    /// kept when it ends the process, and its messages say so.
    rows_in_memory: bool,
    seen_call: Option<(u64, std::time::Instant)>,
    seen_stop: Option<std::time::Instant>,
    /// Set when this writer itself decided to end the process: (signal or exit
    /// status, message, state for the status file).
    ending: Option<(Ending, String, &'static str)>,
}

/// How a writer ends the process after draining.
#[derive(Clone, Copy, Debug)]
enum Ending {
    Signal(i32),
    Exit(i32),
}

impl Poller {
    /// The poller of the calling thread's FMI calls: made on the step thread, before
    /// the writer (or watchdog) thread that polls it is spawned.
    pub fn for_this_thread() -> Self {
        Poller {
            step: current_call::this_thread(),
            rows_in_memory: false,
            seen_call: None,
            seen_stop: None,
            ending: None,
        }
    }

    /// Checks for an emergency (a handler asked), a hung call (`--call-timeout`) and a
    /// SIGINT/SIGTERM the step loop did not pick up in [`STOP_GRACE`].
    pub fn poll(&mut self) -> Action {
        if EMERGENCY.load(Ordering::Acquire) != 0 {
            return Action::Drain;
        }
        let now = std::time::Instant::now();
        let call = self.step.current();
        if let Some(sig) = stop_signal() {
            let since = *self.seen_stop.get_or_insert(now);
            if now - since > STOP_GRACE {
                let msg = match &call {
                    Some(c) => format!(
                        "{}: FMU instance {:?} did not return from {} at t = {} within {} s; ending the process",
                        signal_name(sig).0,
                        c.instance(),
                        c.function,
                        c.time,
                        STOP_GRACE.as_secs()
                    ),
                    None => format!("{}: ending the process", signal_name(sig).0),
                };
                self.ending = Some((Ending::Signal(sig), msg, "interrupted"));
                return Action::Drain;
            }
        }
        let timeout = CALL_TIMEOUT_MS.load(Ordering::Relaxed);
        match call {
            Some(c) if timeout > 0 => {
                let since = match self.seen_call {
                    Some((s, at)) if s == c.seq => at,
                    _ => {
                        self.seen_call = Some((c.seq, now));
                        now
                    }
                };
                if now - since >= Duration::from_millis(timeout) {
                    let msg = format!(
                        "FMU instance {:?}: {} at t = {} did not return within {} s \
                         (--call-timeout); the run is ended, {}",
                        c.instance(),
                        c.function,
                        c.time,
                        timeout as f64 / 1000.0,
                        if self.rows_in_memory {
                            "its rows (held in memory) with it"
                        } else {
                            "the rows recorded so far are kept"
                        }
                    );
                    self.ending = Some((Ending::Exit(EXIT_TIMEOUT), msg, "timed out"));
                    return Action::Drain;
                }
            }
            _ => self.seen_call = None,
        }
        Action::None
    }

    /// The writer has written everything: tells the waiting handler, or, when this
    /// writer decided the ending itself, reports it and ends the process.
    pub fn drained(&mut self) -> ! {
        match self.ending.take() {
            Some((ending, msg, state)) => {
                eprintln!("error: {msg}");
                write_status(state, &msg);
                match ending {
                    Ending::Exit(code) => {
                        // SAFETY: _exit ends the process without running atexit hooks
                        // or destructors, which might wait for the hung call.
                        unsafe { libc::_exit(code) }
                    }
                    Ending::Signal(sig) => {
                        // SAFETY: restoring the default action, unblocking the signal
                        // in this thread (writers block SIGINT/SIGTERM) and raising it
                        // ends the process by that signal, as the user asked.
                        unsafe {
                            libc::signal(sig, libc::SIG_DFL);
                            let mut set: libc::sigset_t = std::mem::zeroed();
                            libc::sigemptyset(&mut set);
                            libc::sigaddset(&mut set, sig);
                            libc::pthread_sigmask(libc::SIG_UNBLOCK, &set, std::ptr::null_mut());
                            libc::raise(sig);
                            libc::_exit(128 + sig)
                        }
                    }
                }
            }
            None => {
                let sig = EMERGENCY.load(Ordering::Acquire);
                let msg = crash_message(sig, self.step.current());
                write_status("crashed", &msg);
                DRAINED.fetch_add(1, Ordering::SeqCst);
                // The handler ends the process; this thread writes nothing more.
                loop {
                    std::thread::park();
                }
            }
        }
    }
}

/// The poller of a run that has no CSV writer (its rows are kept in memory): a thread
/// that polls [`Poller::poll`] every [`POLL`], counted as a writer with nothing to
/// write, so that `--call-timeout` and the stop grace hold for it as for a run written
/// to CSV. Stopped and joined when dropped.
pub struct Watchdog {
    stop: std::sync::Arc<(Mutex<bool>, std::sync::Condvar)>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Watchdog {
    /// Starts the thread, which watches the calling (step) thread's FMI calls.
    pub fn start() -> std::io::Result<Self> {
        let stop = std::sync::Arc::new((Mutex::new(false), std::sync::Condvar::new()));
        let theirs = stop.clone();
        let mut poller = Poller {
            rows_in_memory: true,
            ..Poller::for_this_thread()
        };
        writer_spawning();
        let thread = std::thread::Builder::new()
            .name("watchdog".into())
            .spawn(move || {
                writer_started();
                let _count = WriterCount;
                let (lock, wake) = &*theirs;
                let mut stopped = lock.lock().unwrap_or_else(|e| e.into_inner());
                while !*stopped {
                    stopped = wake
                        .wait_timeout(stopped, POLL)
                        .map(|(g, _)| g)
                        .unwrap_or_else(|e| e.into_inner().0);
                    if let Action::Drain = poller.poll() {
                        drop(stopped);
                        // Nothing to write: report (or tell the handler) and end.
                        poller.drained();
                    }
                }
            })
            .inspect_err(|_| writer_stopped())?;
        Ok(Self {
            stop,
            thread: Some(thread),
        })
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        let (lock, wake) = &*self.stop;
        *lock.lock().unwrap_or_else(|e| e.into_inner()) = true;
        wake.notify_one();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Counts a writer (or a watchdog) out when its thread ends, also by a panic.
pub struct WriterCount;

impl Drop for WriterCount {
    fn drop(&mut self) {
        writer_stopped();
    }
}

fn write_status(state: &str, msg: &str) {
    if let Ok(h) = STATUS_HOOK.try_lock() {
        if let Some(h) = h.as_ref() {
            h(state, msg);
        }
    }
}

/// The message of a crash (for the status file; the handler prints its own).
fn crash_message(sig: i32, call: Option<current_call::Call>) -> String {
    let what = if sig == EXIT_MARK {
        "called exit()".to_owned()
    } else {
        format!("crashed ({})", signal_name(sig).0)
    };
    match call {
        Some(c) => format!(
            "FMU instance {:?} {what} in {} at t = {}",
            c.instance(),
            c.function,
            c.time
        ),
        None => format!("the orchestrator {what} outside any FMU call"),
    }
}

/// Name and description of a signal (`("SIGSEGV", "segmentation fault")`).
pub fn signal_name(sig: i32) -> (&'static str, &'static str) {
    match sig {
        libc::SIGSEGV => ("SIGSEGV", "segmentation fault"),
        libc::SIGBUS => ("SIGBUS", "bus error"),
        libc::SIGFPE => ("SIGFPE", "arithmetic exception"),
        libc::SIGILL => ("SIGILL", "illegal instruction"),
        libc::SIGABRT => ("SIGABRT", "abort"),
        libc::SIGINT => ("SIGINT", "interrupt"),
        libc::SIGTERM => ("SIGTERM", "terminate"),
        _ => ("signal", "signal"),
    }
}

/// A fixed buffer for messages formatted inside a signal handler (no allocation).
struct SigBuf {
    buf: [u8; 512],
    len: usize,
}

impl SigBuf {
    fn push(&mut self, s: &[u8]) {
        let n = s.len().min(self.buf.len() - self.len);
        self.buf[self.len..self.len + n].copy_from_slice(&s[..n]);
        self.len += n;
    }

    fn write_stderr(&self) {
        // SAFETY: write(2) is async-signal-safe; the buffer holds `len` bytes.
        unsafe { libc::write(2, self.buf.as_ptr().cast(), self.len) };
    }
}

/// Writes the crash message from a handler: only stack buffers and `write(2)`. The
/// instance name is read with `try_lock` (never blocks); a held lock gives "?".
fn report_from_handler(sig: i32) {
    let mut b = SigBuf {
        buf: [0; 512],
        len: 0,
    };
    let call = current_call::current();
    b.push(b"error: ");
    match &call {
        None => b.push(b"the orchestrator"),
        Some(c) => {
            b.push(b"FMU instance \"");
            c.try_instance(|n| b.push(n.unwrap_or("?").as_bytes()));
            b.push(b"\"");
        }
    }
    if sig == EXIT_MARK {
        b.push(b" called exit()");
    } else {
        let (name, what) = signal_name(sig);
        b.push(b" crashed (");
        b.push(name.as_bytes());
        b.push(b", ");
        b.push(what.as_bytes());
        b.push(b")");
    }
    match &call {
        None => b.push(b" outside any FMU call\n"),
        Some(c) => {
            b.push(b" in ");
            b.push(c.function.as_bytes());
            b.push(b" at t = ");
            let mut r = ryu::Buffer::new();
            b.push(r.format(c.time).as_bytes());
            b.push(b"; writing the CSV rows recorded so far\n");
        }
    }
    b.write_stderr();
}

/// Asks the writers to write what they hold and waits for them (bounded).
fn drain_from_handler(sig: i32) {
    if EMERGENCY
        .compare_exchange(0, sig, Ordering::AcqRel, Ordering::Acquire)
        .is_err()
    {
        // Another thread is already draining: wait like it.
    }
    let step = Duration::from_millis(2);
    let mut waited = Duration::ZERO;
    while DRAINED.load(Ordering::SeqCst) < WRITERS.load(Ordering::SeqCst) && waited < DRAIN_WAIT {
        let ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: step.as_nanos() as _,
        };
        // SAFETY: nanosleep is async-signal-safe; `ts` is a valid timespec.
        unsafe { libc::nanosleep(&ts, std::ptr::null_mut()) };
        waited += step;
    }
}

extern "C" fn on_fatal(sig: c_int) {
    report_from_handler(sig);
    drain_from_handler(sig);
    // The action was reset to the default on entry (SA_RESETHAND) and the signal is
    // not blocked (SA_NODEFER): this ends the process by `sig`, with its core dump.
    // SAFETY: raise is async-signal-safe.
    unsafe { libc::raise(sig) };
}

extern "C" fn on_stop(sig: c_int) {
    if STOP
        .compare_exchange(0, sig, Ordering::AcqRel, Ordering::Acquire)
        .is_err()
    {
        // The second signal: end now, keeping the rows.
        report_from_handler(sig);
        drain_from_handler(sig);
        // SAFETY: restoring the default action and raising are async-signal-safe.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }
}

extern "C" fn at_exit() {
    if current_call::current().is_some() && EMERGENCY.load(Ordering::Acquire) == 0 {
        report_from_handler(EXIT_MARK);
        drain_from_handler(EXIT_MARK);
    }
}

/// Installs the handlers (once per process): crash signals, SIGINT/SIGTERM, atexit.
pub fn install() {
    if INSTALLED.swap(true, Ordering::SeqCst) {
        return;
    }
    // SAFETY: sigaction with a zeroed, then filled struct and handlers that only use
    // async-signal-safe operations (atomics, write, nanosleep, raise). SA_ONSTACK uses
    // the alternate stack Rust's runtime sets up for each thread, so a stack overflow
    // in an FMU is reported too.
    unsafe {
        for (sig, handler, flags) in [
            (libc::SIGSEGV, on_fatal as extern "C" fn(c_int), true),
            (libc::SIGBUS, on_fatal, true),
            (libc::SIGFPE, on_fatal, true),
            (libc::SIGILL, on_fatal, true),
            (libc::SIGABRT, on_fatal, true),
            (libc::SIGINT, on_stop, false),
            (libc::SIGTERM, on_stop, false),
        ] {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = handler as usize;
            sa.sa_flags = libc::SA_ONSTACK
                | if flags {
                    libc::SA_RESETHAND | libc::SA_NODEFER
                } else {
                    libc::SA_RESTART
                };
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
        libc::atexit(at_exit);
    }
}

/// Blocks SIGINT/SIGTERM in the calling thread, so they reach the step thread.
fn block_stop_signals() {
    // SAFETY: a zeroed sigset filled by sigemptyset/sigaddset, applied to this thread.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
    }
}

/// Ends the process by the SIGINT/SIGTERM that stopped the run (after the caller has
/// reported it and written everything), as a well-behaved command-line tool does.
pub fn reraise_stop() {
    if let Some(sig) = stop_signal() {
        // SAFETY: restoring the default action and raising the signal ends the process.
        unsafe {
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }
}
