//! The patient's motor control of the elbow, as plain Rust physics, and its FMI 2.0
//! model glue: what a human does with the six arm26 muscles given the movement asked
//! of them and what the senses report.
//!
//! - [`voluntary`]: internal-model feedforward, delayed feedback, and the sharing of
//!   the torque among flexors and extensors with co-contraction;
//! - [`reflex`]: the stretch reflex (Feldman's lambda model), raised by spasticity;
//! - [`fatigue`]: the three-compartment fatigue model of Xia and Frey Law (2008);
//! - [`delay`]: the transport delays, as a history of the sensed signals;
//! - [`patient`]: the whole patient over a communication step (weakness, effort
//!   adaptation or "slacking", and the parts above);
//! - [`fmu`]: its FMI 2.0 variable table and model hooks ([`PatientFmu`]), exported by
//!   the `fmu-patient` cdylib.
#![warn(missing_docs)]

pub mod delay;
pub mod fatigue;
pub mod fmu;
pub mod patient;
pub mod reflex;
pub mod voluntary;

pub use fmu::{PatientFmu, PatientVars};
pub use patient::PatientError;

/// Muscle names in arm26's file order, the order of every per-muscle array and of the
/// FMU's `excitation.<m>`, `fiber_length.<m>`, ... variables (the arm FMU's order).
pub use arm26::MUSCLES;
