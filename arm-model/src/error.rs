//! Why the arm model refused a value or could not go on.

use std::fmt;

/// An error of the arm model; the message names the value at fault.
#[derive(Debug, Clone, PartialEq)]
pub enum ArmError {
    /// A parameter outside its domain.
    Parameter(String),
    /// An input outside its domain (an excitation outside [0, 1]).
    Input(String),
    /// A restored state that is not a state of this plant, or not physical.
    State(String),
    /// arm26 could not be built from its `.osim` file, or names other muscles.
    Model(String),
    /// The arm26 physics failed (no equilibrium of the fibres at the start).
    Physics(String),
}

impl fmt::Display for ArmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArmError::Parameter(m)
            | ArmError::Input(m)
            | ArmError::State(m)
            | ArmError::Model(m)
            | ArmError::Physics(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ArmError {}
