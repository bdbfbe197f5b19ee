//! Support for the integration tests: finding the built FMU binaries, loading them with
//! `fmi2_host` exactly as the orchestrator does, and capturing what they log
//! (with `testkit::Log`).
//!
//! - [`binaries`]: where `cargo fmu` / `cargo build --release` put the shared libraries;
//! - [`hostile`]: values a hostile master would set;
//! - [`coupled`]: a minimal fixed-step loop coupling controller and arm;
//! - [`slave`]: one instance of a loaded FMU with typed helpers for the tests;
//! - [`state_bytes`]: corrupting serialized FMU states with the checksum fixed up;
//! - [`target`]: what the tests need to know of each FMU, from its model crate.
#![warn(missing_docs)]

pub mod binaries;
pub mod coupled;
pub mod hostile;
pub mod slave;
pub mod state_bytes;
pub mod target;
