//! The arm's step loop allocates nothing. Checked with a counting global allocator (this
//! test binary only).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use arm_model::{ArmFmu, ArmVars};
use fmi2_slave::{Context, Logger, Mode, Model};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn calculate_values_and_do_step_do_not_allocate() {
    let logger = Logger::silent("no_alloc");
    let mut vars = ArmVars::default();
    let mut model = ArmFmu::new(&vars);
    model
        .exit_initialization(&mut vars, &Context::new(0.0, Mode::Initialization, &logger))
        .unwrap();
    let h = 1e-3;
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..2000 {
        let t = k as f64 * h;
        let ctx = Context::new(t, Mode::Step, &logger);
        vars.tau_robot = 2.0 * (t * 0.7).sin();
        model.calculate_values(&mut vars, &ctx).unwrap();
        model.do_step(&mut vars, &ctx, h).unwrap();
    }
    let allocations = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert!(vars.theta.is_finite());
    assert_eq!(allocations, 0, "{allocations} allocations in 2000 steps");
}
