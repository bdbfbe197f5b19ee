//! Why the controller refused a value or could not be designed.

use std::fmt;

/// An error of the controller model; the message names the value at fault.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerError {
    /// A parameter outside its domain, or parameters that do not go together.
    Parameter(String),
    /// The LMI design failed: infeasible, numerically unusable, or gains the checker
    /// does not certify.
    Design(String),
}

impl fmt::Display for ControllerError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ControllerError::Parameter(m) | ControllerError::Design(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ControllerError {}
