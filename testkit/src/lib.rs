//! What the workspace's tests and benchmarks share, written once:
//!
//! - [`alloc`]: a counting global allocator, for the "the step loop does not allocate"
//!   checks;
//! - [`log`]: a log recording every message an FMU sends, through the same logger shim
//!   the orchestrator uses.
#![warn(missing_docs)]

pub mod alloc;
pub mod log;

pub use log::{Log, Record};
