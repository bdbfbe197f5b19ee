//! The FMI call in progress: which instance, which function, at which simulation time.
//!
//! Every call an [`Instance`](crate::Instance) makes into its FMU is bracketed by
//! [`enter`]/[`leave`], a few plain atomic stores (the time is stored once per step by
//! the master, [`set_time`]). A master's signal handlers and watchdog read it with
//! [`current`] to say which call crashed or hung: reading needs no lock and allocates
//! nothing, so it is safe inside a signal handler ([`Call::try_instance`] gives the
//! instance's name there without blocking).
//!
//! One record per process, as a master drives its FMUs from one step thread; the stores
//! are plain (no read-modify-write) because only that thread writes them.

use std::sync::atomic::{AtomicU32, AtomicU64, AtomicU8, Ordering};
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

/// The function of the call in progress ([`code`]; 0: none).
static CALL_FN: AtomicU8 = AtomicU8::new(0);
/// Its instance (slot in [`NAMES`]).
static CALL_INST: AtomicU32 = AtomicU32::new(0);
/// Counts calls, so a watchdog tells a long call from two calls.
static CALL_SEQ: AtomicU64 = AtomicU64::new(0);
/// The master's current simulation time (f64 bits).
static CALL_TIME: AtomicU64 = AtomicU64::new(0);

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

/// An FMI call begins (`function` from [`code`]).
#[inline(always)]
pub fn enter(slot: u32, function: u8) {
    CALL_INST.store(slot, Ordering::Relaxed);
    CALL_SEQ.store(
        CALL_SEQ.load(Ordering::Relaxed).wrapping_add(1),
        Ordering::Relaxed,
    );
    CALL_FN.store(function, Ordering::Release);
}

/// The FMI call returned.
#[inline(always)]
pub fn leave() {
    CALL_FN.store(0, Ordering::Release);
}

/// The simulation time of the calls that follow.
#[inline(always)]
pub fn set_time(t: f64) {
    CALL_TIME.store(t.to_bits(), Ordering::Relaxed);
}

/// The FMI call in progress, as read from the record.
#[derive(Clone, Copy, Debug)]
pub struct Call {
    /// Slot of the instance ([`register`]).
    pub slot: usize,
    /// The function's name.
    pub function: &'static str,
    /// The simulation time last given to [`set_time`].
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

/// The call in progress, if any (atomic loads only).
#[inline]
pub fn current() -> Option<Call> {
    let f = CALL_FN.load(Ordering::Acquire) as usize;
    if f == 0 {
        return None;
    }
    Some(Call {
        slot: CALL_INST.load(Ordering::Relaxed) as usize,
        function: COSIMULATION_FUNCTIONS
            .get(f - 1)
            .copied()
            .unwrap_or("an FMI function"),
        time: f64::from_bits(CALL_TIME.load(Ordering::Relaxed)),
        seq: CALL_SEQ.load(Ordering::Relaxed),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_function_has_its_own_code() {
        for (i, name) in COSIMULATION_FUNCTIONS.iter().enumerate() {
            assert_eq!(code(name) as usize, i + 1);
        }
    }

    #[test]
    fn the_record_names_the_call_in_progress() {
        let slot = register("probe");
        set_time(1.5);
        enter(slot, code("fmi2DoStep"));
        let c = current().expect("a call is in progress");
        leave();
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
}
