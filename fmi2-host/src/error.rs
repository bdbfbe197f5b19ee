//! What can go wrong on the host side, each with a message that names the problem.

use std::path::PathBuf;

/// Formats messages an FMU logged before failing, or says it logged nothing (for the
/// end of an error message).
pub fn logged(log: &[String]) -> String {
    if log.is_empty() {
        " (the FMU logged nothing)".to_owned()
    } else {
        format!("; the FMU logged:\n  {}", log.join("\n  "))
    }
}

/// Errors of the host layer.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `dlopen` failed.
    #[error("{path}: cannot load the shared library: {message}")]
    LoadLibrary {
        /// The library.
        path: PathBuf,
        /// The loader's message.
        message: String,
    },
    /// A required FMI function is not exported by the binary.
    #[error("{path}: the binary does not export the FMI 2.0 function {function}")]
    MissingFunction {
        /// The library.
        path: PathBuf,
        /// The function.
        function: String,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error("instance {instance:?}: fmi2Instantiate returned NULL{}", logged(log))]
    Instantiate {
        /// The instance.
        instance: String,
        /// What the FMU logged.
        log: Vec<String>,
    },
    /// A string passed to the FMU holds a NUL character, which C cannot carry.
    #[error("{what}: {value:?} contains a NUL character")]
    Nul {
        /// What the string is (an instance name, a GUID...).
        what: String,
        /// The string.
        value: String,
    },
}

/// Result with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
