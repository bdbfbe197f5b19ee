//! The FMI call in progress: which instance, which function, at which simulation time.
//!
//! Every call an [`Instance`](crate::Instance) makes into its FMU is bracketed by
//! [`Holder::enter`] and [`InCall::leave`], a few plain atomic stores (the time is
//! stored once per step by the master, [`Holder::set_time`]). A master's signal handlers
//! and watchdog read it with [`current`] to say which call crashed or hung: reading needs
//! no lock and allocates nothing, so it is safe inside a signal handler
//! ([`Call::try_instance`] gives the instance's name there without blocking).
//!
//! One record per thread that calls FMUs: a sweep drives its cases' FMUs from a pool of
//! step threads, and each must be told apart (a crash names the faulting thread's call,
//! a watchdog the call of the step thread it watches: [`this_thread`]). Each record has
//! a cache line of its own, so the threads' stores do not contend. The stores are plain
//! (no read-modify-write) because only the record's thread writes it. A thread takes a
//! record at its first call and gives it back when it ends (one that ends inside a call,
//! by exit(), keeps it). A thread that finds none of the [`THREADS`] free shares one
//! record with any other such thread for the rest of its life (their calls may then be
//! misattributed).
//!
//! An instance, which never leaves the thread that created it (it is neither `Send` nor
//! `Sync`), [`hold`]s that thread's record for its life and brackets its calls with
//! [`Holder::enter`]: no thread-local lookup per call. A record still held when its
//! thread ends (an instance kept in a thread-local, or leaked) is not given back.

use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicU8, Ordering};
use std::sync::Mutex;

use fmi2_sys::COSIMULATION_FUNCTIONS;

/// The code of the FMI function `name` in the record: 1 + its index in
/// [`COSIMULATION_FUNCTIONS`] (0 is no call). A name not in the API is a mistake
/// caught at compile time where codes are `const`, as the instance's are.
pub const fn code(name: &str) -> u8 {
    let mut i = 0;
    while i < COSIMULATION_FUNCTIONS.len() {
        if const_eq(COSIMULATION_FUNCTIONS[i], name) {
            return (i + 1) as u8;
        }
        i += 1;
    }
    panic!("not an FMI 2.0 co-simulation function")
}

const fn const_eq(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// How many threads have a record of their own at once (64 bytes each).
pub const THREADS: usize = 256;

/// One thread's call in progress, on a cache line of its own.
#[repr(align(64))]
struct Record {
    /// The function of the call in progress ([`code`]; 0: none).
    function: AtomicU8,
    /// Its instance (slot in [`NAMES`]).
    instance: AtomicU32,
    /// Counts calls, so a watchdog tells a long call from two calls.
    seq: AtomicU64,
    /// The master's current simulation time (f64 bits).
    time: AtomicU64,
    /// How many [`Holder`]s its thread has (instances bound to it).
    holders: AtomicU32,
}

impl Record {
    const fn new() -> Self {
        Record {
            function: AtomicU8::new(0),
            instance: AtomicU32::new(0),
            seq: AtomicU64::new(0),
            time: AtomicU64::new(0),
            holders: AtomicU32::new(0),
        }
    }

    fn call(&self) -> Option<Call> {
        let f = self.function.load(Ordering::Acquire) as usize;
        if f == 0 {
            return None;
        }
        Some(Call {
            slot: self.instance.load(Ordering::Relaxed) as usize,
            function: COSIMULATION_FUNCTIONS
                .get(f - 1)
                .copied()
                .unwrap_or("an FMI function"),
            time: f64::from_bits(self.time.load(Ordering::Relaxed)),
            seq: self.seq.load(Ordering::Relaxed),
        })
    }
}

/// The records: one per thread, the last shared by the threads past [`THREADS`].
static RECORDS: [Record; THREADS + 1] = [const { Record::new() }; THREADS + 1];
/// Which of the first [`THREADS`] records a thread holds.
static TAKEN: [AtomicBool; THREADS] = [const { AtomicBool::new(false) }; THREADS];

thread_local! {
    /// This thread's record (`None`: none yet). Constant-initialized and without a
    /// destructor, so reading it is a plain load, safe in a signal handler.
    static MINE: Cell<Option<&'static Record>> = const { Cell::new(None) };
    /// Gives the record back when the thread ends (registered when it takes one).
    static GIVE_BACK: GiveBack = const { GiveBack };
}

struct GiveBack;

impl Drop for GiveBack {
    fn drop(&mut self) {
        let Some(r) = MINE.try_with(Cell::get).ok().flatten() else {
            return;
        };
        let i = index(r);
        // A thread that ends inside a call keeps its record: it is the one that called
        // exit() (glibc runs thread-local destructors before the atexit handler that
        // reads the record to name that call). So does one whose record is still held
        // by an instance, which may yet call.
        if i < THREADS
            && r.function.load(Ordering::Acquire) == 0
            && r.holders.load(Ordering::Acquire) == 0
        {
            let _ = MINE.try_with(|m| m.set(None));
            TAKEN[i].store(false, Ordering::Release);
        }
    }
}

/// The index of a record in [`RECORDS`].
fn index(r: &'static Record) -> usize {
    (r as *const Record as usize - RECORDS.as_ptr() as usize) / std::mem::size_of::<Record>()
}

/// This thread's record, taken at its first call.
#[inline(always)]
fn record() -> &'static Record {
    match MINE.with(Cell::get) {
        Some(r) => r,
        None => take(),
    }
}

#[cold]
fn take() -> &'static Record {
    let i = (0..THREADS)
        .find(|&i| {
            TAKEN[i]
                .compare_exchange(false, true, Ordering::AcqRel, Ordering::Relaxed)
                .is_ok()
        })
        .map_or(THREADS, |i| {
            let _ = GIVE_BACK.try_with(|_| ());
            i
        });
    MINE.with(|m| m.set(Some(&RECORDS[i])));
    &RECORDS[i]
}

/// The record of one thread, for a watchdog in another ([`this_thread`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Thread(usize);

/// The calling thread's record (taken now if it has none yet).
pub fn this_thread() -> Thread {
    Thread(index(record()))
}

impl Thread {
    /// That thread's call in progress, if any (atomic loads only). Once the thread has
    /// ended, its record may be another thread's.
    pub fn current(self) -> Option<Call> {
        RECORDS[self.0].call()
    }
}

/// Instance names by slot, for messages (`None`: a free slot).
static NAMES: Mutex<Vec<Option<String>>> = Mutex::new(Vec::new());

/// Registers an instance name for messages; returns its slot.
pub fn register(name: &str) -> u32 {
    let mut v = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    let slot = match v.iter().position(Option::is_none) {
        Some(i) => {
            v[i] = Some(name.to_owned());
            i
        }
        None => {
            v.push(Some(name.to_owned()));
            v.len() - 1
        }
    };
    slot as u32
}

/// Frees a slot of [`register`].
pub fn unregister(slot: u32) {
    let mut v = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(s) = v.get_mut(slot as usize) {
        *s = None;
    }
}

/// This thread's record, held (not given back when the thread ends) until the holder
/// is dropped: for an instance, which makes every call on the thread that created it,
/// and for the master that steps them there.
#[must_use = "the record is held only while the Holder lives"]
pub fn hold() -> Holder {
    let r = record();
    r.holders.fetch_add(1, Ordering::AcqRel);
    Holder(r, std::marker::PhantomData)
}

/// A thread's record held by [`hold`]. Not `Send`: it brackets calls on that thread.
pub struct Holder(&'static Record, std::marker::PhantomData<*const ()>);

impl std::fmt::Debug for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Holder").field(&index(self.0)).finish()
    }
}

impl Holder {
    /// An FMI call begins (`function` from [`code`]); it ends with [`InCall::leave`] on
    /// the same thread.
    #[inline(always)]
    pub fn enter(&self, slot: u32, function: u8) -> InCall {
        let r = self.0;
        r.instance.store(slot, Ordering::Relaxed);
        r.seq.store(
            r.seq.load(Ordering::Relaxed).wrapping_add(1),
            Ordering::Relaxed,
        );
        r.function.store(function, Ordering::Release);
        InCall(r, std::marker::PhantomData)
    }

    /// The simulation time of the calls that follow.
    #[inline(always)]
    pub fn set_time(&self, t: f64) {
        self.0.time.store(t.to_bits(), Ordering::Relaxed);
    }
}

impl Drop for Holder {
    fn drop(&mut self) {
        self.0.holders.fetch_sub(1, Ordering::AcqRel);
    }
}

/// A call in progress on the record of the thread that began it ([`Holder::enter`]), so
/// that ending it needs no thread-local lookup. Not `Send`: it ends where it began.
#[must_use = "a call in progress ends with InCall::leave"]
pub struct InCall(&'static Record, std::marker::PhantomData<*const ()>);

impl InCall {
    /// The FMI call returned.
    #[inline(always)]
    pub fn leave(self) {
        self.0.function.store(0, Ordering::Release);
    }
}

/// The FMI call in progress, as read from the record.
#[derive(Clone, Copy, Debug)]
pub struct Call {
    /// Slot of the instance ([`register`]).
    pub slot: usize,
    /// The function's name.
    pub function: &'static str,
    /// The simulation time last given to [`Holder::set_time`].
    pub time: f64,
    /// How many calls began before this one ended (tells one long call from two).
    pub seq: u64,
}

impl Call {
    /// The instance's name ("?" if its slot was freed); takes a lock, so not for
    /// signal handlers.
    pub fn instance(&self) -> String {
        NAMES
            .lock()
            .ok()
            .and_then(|v| v.get(self.slot).cloned().flatten())
            .unwrap_or_else(|| "?".into())
    }

    /// Calls `f` with the instance's name, or `None` when the names are locked at this
    /// moment or the slot is free: never blocks and allocates nothing, for signal
    /// handlers.
    pub fn try_instance<R>(&self, f: impl FnOnce(Option<&str>) -> R) -> R {
        match NAMES.try_lock() {
            Ok(v) => f(v.get(self.slot).and_then(|n| n.as_deref())),
            Err(_) => f(None),
        }
    }
}

/// The calling thread's call in progress, if any (atomic loads only; takes no
/// record, so it is safe in a signal handler).
#[inline]
pub fn current() -> Option<Call> {
    MINE.with(Cell::get).and_then(Record::call)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tests that take and give back records run one at a time: a record given back
    /// by mistake could otherwise be taken again at once by another test's thread and
    /// look held.
    static SERIAL: Mutex<()> = Mutex::new(());

    fn serial() -> std::sync::MutexGuard<'static, ()> {
        SERIAL.lock().unwrap_or_else(|e| e.into_inner())
    }

    #[test]
    fn every_function_has_its_own_code() {
        for (i, name) in COSIMULATION_FUNCTIONS.iter().enumerate() {
            assert_eq!(code(name) as usize, i + 1);
        }
    }

    #[test]
    fn the_record_names_the_call_in_progress() {
        let _serial = serial();
        let slot = register("probe");
        let holder = hold();
        holder.set_time(1.5);
        let call = holder.enter(slot, code("fmi2DoStep"));
        let c = current().expect("a call is in progress");
        call.leave();
        assert!(current().is_none());
        assert_eq!((c.function, c.time), ("fmi2DoStep", 1.5));
        assert_eq!(c.instance(), "probe");
        assert_eq!(
            c.try_instance(|n| n.map(str::to_owned)),
            Some("probe".into())
        );
        unregister(slot);
        assert_eq!(c.instance(), "?");
    }

    #[test]
    fn each_thread_has_its_own_record_read_from_another() {
        let _serial = serial();
        let slot = register("worker");
        let (inside, release) = (std::sync::Barrier::new(2), std::sync::Barrier::new(2));
        let handle = std::sync::Mutex::new(None);
        std::thread::scope(|sc| {
            let worker = sc.spawn(|| {
                *handle.lock().unwrap() = Some(this_thread());
                let holder = hold();
                holder.set_time(2.5);
                let call = holder.enter(slot, code("fmi2GetReal"));
                inside.wait();
                release.wait();
                call.leave();
            });
            inside.wait();
            // This thread makes no call; the worker's is read through its handle.
            assert!(current().is_none());
            let theirs = handle.lock().unwrap().expect("the worker's record");
            let c = theirs.current().expect("the worker is in a call");
            assert_eq!(
                (c.function, c.time, c.slot),
                ("fmi2GetReal", 2.5, slot as usize)
            );
            assert_ne!(theirs, this_thread());
            release.wait();
            worker.join().unwrap();
            assert!(theirs.current().is_none());
        });
        unregister(slot);
    }

    #[test]
    fn a_thread_gives_its_record_back_when_it_ends() {
        let _serial = serial();
        // Twice as many threads, one after the other, as there are records: each gets
        // one of its own only if those before gave theirs back.
        for _ in 0..2 * THREADS {
            let r = std::thread::spawn(this_thread).join().unwrap();
            assert!(r.0 < THREADS, "thread got the shared record");
        }
    }

    #[test]
    fn a_held_record_brackets_calls_and_outlives_its_thread() {
        let _serial = serial();
        let slot = register("held");
        // A holder's calls land in its thread's record.
        let holder = hold();
        assert_eq!(holder.0 as *const Record, record() as *const Record);
        holder.set_time(0.25);
        let call = holder.enter(slot, code("fmi2SetReal"));
        assert_eq!(current().map(|c| c.function), Some("fmi2SetReal"));
        call.leave();
        assert!(current().is_none());
        drop(holder);
        // A thread that ends while its record is held does not give it back: no other
        // thread may take it while an instance can still call through it. (This leaks
        // one of the THREADS records for the rest of the test process.)
        let kept = std::thread::spawn(|| {
            let t = this_thread();
            std::mem::forget(hold());
            t
        })
        .join()
        .unwrap();
        assert!(kept.0 < THREADS);
        assert!(
            TAKEN[kept.0].load(Ordering::Acquire),
            "a held record was given back"
        );
        assert_eq!(RECORDS[kept.0].holders.load(Ordering::Acquire), 1);
        unregister(slot);
    }
}
