//! A generic FMI 2.0 co-simulation library: it knows FMUs and scenarios, no paper.
//!
//! The split follows fmpy: the `fmi2_host` crate is the thin, safe layer over one
//! FMU (unpacking it, its model description, the library, one method per C function,
//! all its `unsafe`), and [`master`] is the co-simulation algorithm written on top of
//! it; the one `unsafe` module here is [`guard`], the signal handlers that report
//! crashes and keep the recorded rows. Around them: [`scenario`]
//! reads scenario files, [`plan`] checks a scenario against the FMUs, [`signal`]
//! evaluates sources, [`record`] streams the CSV (or [`table`] keeps the rows in memory), [`metrics`] and [`plot`] turn results
//! into numbers and figures, [`identification`] runs the fits a program registers on
//! recorded runs and hands their results to later runs, [`output`] keeps the output folder's lock and status, [`runner`]
//! ties a whole scenario together, [`sweep`] runs a scenario over a population of
//! cases, and [`ssp`] reads and writes SSP 1.0 archives for other tools.
//!
//! What is specific to the paper's elbow experiment (the rigid-pendulum fit of the
//! forearm, building the project's FMUs before the paper's run) is the
//! `elbow-experiment` crate beside this one; the `orchestrator` binary composes the two.
#![warn(missing_docs)]

pub mod error;
pub mod guard;
pub mod identification;
pub mod info;
pub mod log;
pub mod master;
pub mod metrics;
pub mod output;
pub mod plan;
pub mod plot;
pub mod record;
pub mod runner;
pub mod scenario;
pub mod signal;
pub mod ssp;
pub mod sweep;
pub mod table;

pub use error::{Error, Result};
