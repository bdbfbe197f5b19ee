//! Errors: every failure says what was asked and, where it is known, what is achievable.

use std::fmt;

/// Why a synthesis or a check did not produce a usable result.
#[derive(Debug, Clone, PartialEq)]
pub enum LmiError {
    /// The problem data are malformed (dimensions, bounds, non-finite numbers...).
    InvalidInput(String),
    /// The LMIs have no solution for the requested specification.
    Infeasible {
        /// What was asked, in words (e.g. "controller decay rate 40 rad/s").
        asked: String,
        /// What the same problem achieves, in words (e.g. "largest feasible decay
        /// rate 31.2 rad/s"), when it could be determined.
        achievable: Option<String>,
    },
    /// The solver stopped without a trustworthy answer (iteration limit, numerical
    /// error), or returned gains that the independent verification rejects.
    Numerical {
        /// What was being solved.
        asked: String,
        /// Solver status or the verification that failed.
        detail: String,
    },
}

impl fmt::Display for LmiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LmiError::InvalidInput(msg) => write!(f, "invalid LMI problem: {msg}"),
            LmiError::Infeasible { asked, achievable } => {
                write!(f, "infeasible: {asked} cannot be met")?;
                if let Some(a) = achievable {
                    write!(f, "; {a}")?;
                }
                Ok(())
            }
            LmiError::Numerical { asked, detail } => {
                write!(f, "numerical failure while solving {asked}: {detail}")
            }
        }
    }
}

impl std::error::Error for LmiError {}

/// Reject non-finite entries with a message naming the offending matrix.
pub fn check_finite(name: &str, m: &nalgebra::DMatrix<f64>) -> Result<(), LmiError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(LmiError::InvalidInput(format!(
            "{name} has a non-finite entry"
        )))
    }
}
