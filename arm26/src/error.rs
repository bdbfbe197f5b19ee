//! Errors of the arm26 crate: every failure names the problem (file element, muscle,
//! quantity) so a caller (an FMU's logger, a test) can show it as is.

use std::fmt;

/// Everything that can go wrong while reading a model or advancing it.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The `.osim` text is not well-formed XML.
    Xml(String),
    /// A required element or property is missing or unreadable; the message names it.
    Model(String),
    /// The model uses an OpenSim feature this crate does not implement (named).
    Unsupported(String),
    /// A caller-supplied value is invalid (non-finite input, bad step size, ...).
    Input(String),
    /// Reading a file failed.
    Io(String),
    /// The integrator could not meet its tolerance (step size underflow, non-finite
    /// state); the message carries the time and the reason.
    Integration(String),
    /// Muscle equilibrium could not be solved at initialization.
    Equilibrium(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Xml(m) => write!(f, "arm26: malformed osim XML: {m}"),
            Error::Model(m) => write!(f, "arm26: model error: {m}"),
            Error::Unsupported(m) => write!(f, "arm26: unsupported OpenSim feature: {m}"),
            Error::Input(m) => write!(f, "arm26: invalid input: {m}"),
            Error::Io(m) => write!(f, "arm26: I/O error: {m}"),
            Error::Integration(m) => write!(f, "arm26: integration failed: {m}"),
            Error::Equilibrium(m) => write!(f, "arm26: muscle equilibrium failed: {m}"),
        }
    }
}

impl std::error::Error for Error {}
