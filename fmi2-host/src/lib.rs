//! The importer side of FMI 2.0 co-simulation, for a master and for tests that call FMUs
//! as a master would.
//!
//! What a master knows of an FMU before loading it, its `modelDescription.xml`, is the
//! `fmi2-schema` crate, shared with the slave side. Here:
//!
//! - [`fmu`]: an FMU on disk (an archive unpacked by [`archive`], or a folder), its
//!   model description read and checked, its binary found and loaded;
//! - [`library`]: an FMU's shared library loaded and its functions resolved (the raw
//!   [`Api`] for calls a safe wrapper would refuse);
//! - [`instance`]: one safe [`Instance`] per component, one method per C function;
//! - [`logger`]: the callbacks given at instantiation, with the variadic logger (a C
//!   shim) forwarding formatted messages to a [`Logger`];
//! - [`current_call`]: which FMI call is in progress, for crash reports and watchdogs.
//!
//! All `unsafe` of the crate is in [`library`], [`instance`] and [`logger`], each block
//! with the reason it is sound.
#![warn(missing_docs)]

pub mod archive;
pub mod current_call;
pub mod error;
pub mod fmu;
pub mod instance;
pub mod library;
pub mod logger;

pub use error::{Error, Result};
pub use fmu::{Fmu, ReuseUnpacked};
pub use instance::{FmuState, Instance, StringScratch};
pub use library::{Api, Library};
pub use logger::{Callbacks, Logger};
