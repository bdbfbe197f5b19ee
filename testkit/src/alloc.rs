//! A global allocator that forwards to the system allocator and counts the calls that
//! allocate (`alloc`, `realloc`), in total and per thread.
//!
//! A test binary installs it with
//! `#[global_allocator] static GLOBAL: testkit::alloc::Counting = testkit::alloc::Counting;`
//! and then asks [`total`] (every thread of the process: for code that allocates on
//! threads of its own, such as the orchestrator's writer) or [`on_this_thread`] (one
//! thread: tests running in parallel in one binary do not mix).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The counting allocator.
#[derive(Debug)]
pub struct Counting;

/// Allocations of the process so far.
static TOTAL: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Allocations of this thread so far. `const` initialised, so reading it never
    /// allocates (which would recurse into the allocator).
    static THREAD: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    TOTAL.fetch_add(1, Ordering::Relaxed);
    // During thread teardown the slot may be gone: that allocation counts in TOTAL only.
    let _ = THREAD.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: forwards every call to the system allocator unchanged, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations made by every thread of the process since it started (0 forever if
/// [`Counting`] is not the global allocator).
pub fn total() -> usize {
    TOTAL.load(Ordering::SeqCst)
}

/// Allocations made on this thread while `f` ran.
pub fn on_this_thread(f: impl FnOnce()) -> usize {
    let before = THREAD.with(Cell::get);
    f();
    THREAD.with(Cell::get) - before
}
