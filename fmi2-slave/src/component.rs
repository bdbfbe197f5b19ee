//! What an `fmi2Component` is: a checked handle into a registry of instances, never the
//! address of an instance.
//!
//! FMI 2.0 says nothing about a component used after `fmi2FreeInstance` (or freed twice):
//! with a plain `Box` address, either is a use-after-free (a double free aborts the
//! process in glibc). Here the pointer the master holds encodes a slot index and that
//! slot's generation; the slots live in chunks that are allocated once and never freed, so
//! decoding any pointer value and reading its slot is always defined. A slot is live
//! while its generation is odd and equal to the handle's; freeing bumps the generation,
//! so every later use of the old handle is refused with fmi2Error, before anything of the
//! instance is touched.
//!
//! What this guarantees, and what not:
//! - Any call with a component that was freed (a double `fmi2FreeInstance` included) is
//!   refused without a crash. The freed slot keeps the instance's logger as a tombstone,
//!   and slots are reused first-in first-out only after [`QUARANTINE`] more have been
//!   freed, so for at least the next [`QUARANTINE`] instantiations the refusal is also
//!   logged through the master's callback (with the instance's own
//!   `componentEnvironment`, which the master must still accept). After that the call is
//!   still refused (the generation differs) but silently: the logger of the old
//!   instance is gone.
//! - A pointer that was never a component of this library (`(void*)1`, garbage, a
//!   component of the other FMU or of another loaded copy of this one, whose handles are
//!   mixed with a per-copy key) decodes to a slot that is out of range, not allocated or
//!   of another generation, and is refused silently (there is no logger to tell). A
//!   random value matches a live slot only if it hits its index and its 32-bit
//!   generation, about one chance in 2^31 per live instance.
//! - The generation is 32 bits: a handle freed and then followed by 2^31 reuses of the
//!   same slot would match again. With the quarantine that needs billions of
//!   instantiations; it is a limit, not a realistic case.
//! - Concurrent use of one component from two threads (one of them freeing it) remains
//!   the caller's error, as the standard says; instances used on different threads are
//!   independent (the lookup is lock-free; only instantiate and free take a lock).
//! - At most [`CAPACITY`] instances can be alive at once in one process per FMU; the
//!   chunks of slots (24 bytes of atomics plus a tombstone logger per slot) are kept
//!   until the library is unloaded. Handles need 64-bit pointers.
//!
//! Cost on the step path: a few shifts and an xor to decode, two atomic loads (plain
//! loads on x86-64) and a type-identity compare, about 45 instructions per call (figure
//! in [`crate::ffi`]).

use std::any::TypeId;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicPtr, AtomicU32, Ordering};
use std::sync::Mutex;

use crate::logging::Logger;

#[cfg(not(target_pointer_width = "64"))]
compile_error!("fmi2-slave's component handles need 64-bit pointers");

/// Slots per chunk.
const CHUNK: usize = 256;
/// Number of chunks.
const CHUNKS: usize = 1024;
/// Most instances alive at once (per loaded copy of an FMU).
pub const CAPACITY: usize = CHUNK * CHUNKS;
/// Freed slots kept as tombstones before one is reused.
pub const QUARANTINE: usize = 64;

/// One slot: a generation (odd while live) and the boxed [`Entry`] of the live instance.
#[derive(Default)]
struct Slot {
    generation: AtomicU32,
    entry: AtomicPtr<()>,
    /// The logger of the last instance freed from this slot, to tell a master that
    /// calls it again.
    tombstone: Mutex<Option<Logger>>,
}

/// What a slot points to: the model's type first, so that a component of another model
/// compiled into the same binary (tests do that) is refused, not misread.
#[repr(C)]
pub(crate) struct Entry<T> {
    type_id: TypeId,
    /// The instance.
    pub(crate) value: T,
}

/// The chunks: null until first needed, then leaked (never freed, so a slot read
/// through any handle is always valid memory).
static CHUNK_TABLE: [AtomicPtr<Slot>; CHUNKS] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; CHUNKS];

/// Slots handed out so far (fresh ones) and freed slots waiting for reuse.
struct Allocator {
    fresh: usize,
    freed: VecDeque<usize>,
}

static ALLOCATOR: Mutex<Allocator> = Mutex::new(Allocator {
    fresh: 0,
    freed: VecDeque::new(),
});

/// Mixed into the generation bits of every handle: the address of this copy's chunk
/// table, so two loaded copies of one FMU (same code, other addresses) disagree.
fn key() -> u64 {
    let a = &CHUNK_TABLE as *const _ as u64;
    (a ^ (a >> 29)).wrapping_mul(0x9e37_79b9_7f4a_7c15) & 0xffff_ffff_0000_0000
}

fn encode(index: usize, generation: u32) -> usize {
    // The low half is index + 1, never 0: a handle is never null.
    ((u64::from(generation) << 32 | (index as u64 + 1)) ^ key()) as usize
}

fn decode(handle: usize) -> Option<(usize, u32)> {
    let raw = handle as u64 ^ key();
    let index = usize::try_from((raw & 0xffff_ffff).checked_sub(1)?).ok()?;
    (index < CAPACITY).then_some((index, (raw >> 32) as u32))
}

fn slot(index: usize) -> Option<&'static Slot> {
    let chunk = CHUNK_TABLE[index / CHUNK].load(Ordering::Acquire);
    // SAFETY: a non-null chunk pointer was made by `Box::leak` of CHUNK slots in
    // `new_slot` and is never freed, so the slot is valid for 'static.
    (!chunk.is_null()).then(|| unsafe { &*chunk.add(index % CHUNK) })
}

/// A never-used slot. Its first generation is scrambled from the index, so that a
/// handle off by a few slots (or a component of another FMU with a nearby index) does
/// not meet the same generation there.
fn fresh_slot(index: usize) -> Slot {
    let g = (index as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 32;
    Slot {
        generation: AtomicU32::new(g as u32 & !1),
        ..Slot::default()
    }
}

/// Why a component was refused.
pub enum Refused {
    /// It was an instance of this library that has been freed; the logger of that
    /// instance, while its tombstone is kept.
    Freed(Option<Logger>),
    /// Never a live component of this model in this library.
    Unknown,
}

/// Registers a new instance and returns its component handle (`None` when
/// [`CAPACITY`] instances are alive).
pub(crate) fn insert<T: 'static>(value: T) -> Option<usize> {
    let mut alloc = ALLOCATOR.lock().unwrap_or_else(|e| e.into_inner());
    let index = if alloc.freed.len() > QUARANTINE {
        alloc.freed.pop_front()?
    } else if alloc.fresh < CAPACITY {
        let i = alloc.fresh;
        if i.is_multiple_of(CHUNK) {
            let chunk: Box<[Slot]> = (i..i + CHUNK).map(fresh_slot).collect();
            let p = Box::leak(chunk).as_mut_ptr();
            CHUNK_TABLE[i / CHUNK].store(p, Ordering::Release);
        }
        alloc.fresh += 1;
        i
    } else {
        alloc.freed.pop_front()?
    };
    let s = slot(index)?;
    let entry = Box::new(Entry {
        type_id: TypeId::of::<T>(),
        value,
    });
    s.entry
        .store(Box::into_raw(entry) as *mut (), Ordering::Release);
    // Even (free) to odd (live); 0 is never a live generation.
    let generation = s.generation.load(Ordering::Relaxed).wrapping_add(1) | 1;
    s.generation.store(generation, Ordering::Release);
    Some(encode(index, generation))
}

/// The live entry of a handle, or why not.
#[inline]
fn live<T: 'static>(handle: usize) -> Result<(&'static Slot, *mut Entry<T>), Refused> {
    let (index, generation) = decode(handle).ok_or(Refused::Unknown)?;
    let s = slot(index).ok_or(Refused::Unknown)?;
    let current = s.generation.load(Ordering::Acquire);
    if current != generation || generation & 1 == 0 {
        return Err(not_live(s, current, generation));
    }
    let p = s.entry.load(Ordering::Acquire);
    if p.is_null() {
        return Err(Refused::Unknown);
    }
    // SAFETY: a live slot's entry is a `Box<Entry<_>>` made in `insert`, freed only in
    // `remove` after the generation changed; `Entry` is repr(C) with `type_id` first, so
    // it is read without knowing the value's type.
    let type_id = unsafe { *(p as *const TypeId) };
    if type_id != TypeId::of::<T>() {
        return Err(Refused::Unknown);
    }
    Ok((s, p as *mut Entry<T>))
}

/// Why the handle of `generation` in slot `s` (now at `current`) is not live: freed
/// (the generation after it, its logger kept in the tombstone) or never this one's.
/// Out of line: every call looks its component up, and this is the rare case.
#[cold]
#[inline(never)]
fn not_live(s: &Slot, current: u32, generation: u32) -> Refused {
    if current == generation.wrapping_add(1) && generation & 1 == 1 {
        Refused::Freed(s.tombstone.lock().ok().and_then(|t| t.clone()))
    } else {
        Refused::Unknown
    }
}

/// The instance behind a handle.
///
/// # Safety
/// No other reference to that instance is alive for `'a` (the standard's one call at a
/// time per instance); the handle itself may be anything.
pub(crate) unsafe fn get<'a, T: 'static>(handle: usize) -> Result<&'a mut T, Refused> {
    let (_, p) = live::<T>(handle)?;
    // SAFETY: live entry of type T (checked above); exclusive by the caller's guarantee.
    Ok(unsafe { &mut (*p).value })
}

/// Unregisters a live instance and gives it back, keeping `tombstone` (its logger) in
/// the slot for later refusals.
///
/// # Safety
/// As [`get`].
pub(crate) unsafe fn remove<T: 'static>(
    handle: usize,
    tombstone: impl FnOnce(&T) -> Logger,
) -> Result<Box<Entry<T>>, Refused> {
    let mut alloc = ALLOCATOR.lock().unwrap_or_else(|e| e.into_inner());
    let (s, p) = live::<T>(handle)?;
    // SAFETY: live entry of type T, exclusive by the caller's guarantee.
    let logger = tombstone(unsafe { &(*p).value });
    if let Ok(mut t) = s.tombstone.lock() {
        *t = Some(logger);
    }
    s.entry.store(std::ptr::null_mut(), Ordering::Release);
    s.generation.fetch_add(1, Ordering::AcqRel);
    let (index, _) = decode(handle).ok_or(Refused::Unknown)?;
    alloc.freed.push_back(index);
    // SAFETY: made by Box::into_raw in `insert`; the slot no longer refers to it, so it
    // is owned here alone.
    Ok(unsafe { Box::from_raw(p) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn handles_round_trip_and_refuse_after_free() {
        let h = insert(5u32).unwrap();
        assert_ne!(h, 0);
        // SAFETY: single-threaded test, no other reference.
        unsafe {
            assert_eq!(*get::<u32>(h).ok().unwrap(), 5);
            assert!(matches!(get::<u64>(h), Err(Refused::Unknown)));
            let b = remove::<u32>(h, |_| Logger::silent("x")).ok().unwrap();
            assert_eq!(b.value, 5);
            assert!(matches!(get::<u32>(h), Err(Refused::Freed(Some(_)))));
            assert!(matches!(
                remove::<u32>(h, |_| Logger::silent("y")),
                Err(Refused::Freed(_))
            ));
            for junk in [1usize, 8, usize::MAX, h ^ (1 << 40), h + 1] {
                assert!(get::<u32>(junk).is_err(), "{junk:#x}");
            }
        }
    }
}
