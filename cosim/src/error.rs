//! Every way a co-simulation can fail, each with a message that names the problem.

use std::path::PathBuf;

/// Formats a list of suggestions as ` (did you mean a, b?)`, or nothing.
fn did_you_mean(s: &[String]) -> String {
    if s.is_empty() {
        String::new()
    } else {
        format!(" (did you mean {}?)", s.join(", "))
    }
}

/// Errors of the orchestrator.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// `modelDescription.xml` is malformed or incomplete.
    #[error(transparent)]
    ModelDescription(#[from] fmi2_schema::Error),
    /// Loading a binary, instantiating (the host layer).
    #[error(transparent)]
    Host(#[from] fmi2_host::Error),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// An archive (an SSP, an FMU inside one) could not be read.
    #[error("{path}: not a valid FMU archive: {message}")]
    Archive {
        /// The archive.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// The scenario pins a GUID the FMU does not have.
    #[error("instance {instance:?}: GUID mismatch: the scenario expects {expected}, the FMU {path} has {found}")]
    GuidMismatch {
        /// The instance.
        instance: String,
        /// The FMU file.
        path: PathBuf,
        /// GUID in the scenario.
        expected: String,
        /// GUID in the modelDescription.
        found: String,
    },
    /// The scenario file is malformed (TOML syntax or schema); the message has line and column.
    #[error("{path}: {message}")]
    Scenario {
        /// The scenario file.
        path: PathBuf,
        /// Why, with position when known.
        message: String,
    },
    /// The scenario names an instance that does not exist.
    #[error("{context}: unknown instance {name:?}{}", did_you_mean(suggestions))]
    UnknownInstance {
        /// Where it was named.
        context: String,
        /// The name.
        name: String,
        /// Closest names.
        suggestions: Vec<String>,
    },
    /// The scenario names a variable the FMU does not have.
    #[error(
        "{context}: instance {instance:?} has no variable {name:?}{}",
        did_you_mean(suggestions)
    )]
    UnknownVariable {
        /// Where it was named.
        context: String,
        /// The instance.
        instance: String,
        /// The name.
        name: String,
        /// Closest names.
        suggestions: Vec<String>,
    },
    /// A value or connection with a type that does not fit the variable.
    #[error("{context}: wrong type: {message}")]
    WrongType {
        /// Where.
        context: String,
        /// What was expected and found.
        message: String,
    },
    /// Setting an output, a constant, or connecting to something that is not an input.
    #[error("{context}: {message}")]
    Causality {
        /// Where.
        context: String,
        /// What is wrong.
        message: String,
    },
    /// Connected variables with different units that do not convert.
    #[error("{context}: unit mismatch: {from}, {to}, which cannot be converted: {reason}")]
    UnitMismatch {
        /// The connection.
        context: String,
        /// Source variable and its unit: `arm.theta has unit "rad"`.
        from: String,
        /// Destination variable and its unit.
        to: String,
        /// Why no conversion applies (see [`fmi2_schema::units::conversion`]).
        reason: String,
    },
    /// Something else is inconsistent in the scenario.
    #[error("{context}: {message}")]
    Invalid {
        /// Where.
        context: String,
        /// What is wrong.
        message: String,
    },
    /// An FMI call answered fmi2Discard, fmi2Error or fmi2Fatal.
    #[error(
        "instance {instance:?}: {function} answered {status} at t = {time}{}",
        logged(log)
    )]
    FmuStatus {
        /// The instance.
        instance: String,
        /// The FMI function.
        function: &'static str,
        /// Communication time of the failing call.
        time: f64,
        /// The status name.
        status: String,
        /// What the FMU logged.
        log: Vec<String>,
    },
    /// fmi2DoStep answered fmi2Discard without asking to end the simulation.
    #[error(
        "instance {instance:?}: fmi2DoStep answered fmi2Discard for the step from t = {from} to t = {to} \
         (it could not take the step and did not ask to end the simulation: fmi2Terminated is false){}",
        logged(log)
    )]
    StepDiscarded {
        /// The instance.
        instance: String,
        /// Start of the step.
        from: f64,
        /// Its end.
        to: f64,
        /// What the FMU logged.
        log: Vec<String>,
    },
    /// Another run holds the output folder.
    #[error("{} is in use by another orchestrator run ({holder}); wait for it to end or choose another --out", out.display())]
    OutputLocked {
        /// The output folder.
        out: PathBuf,
        /// Who holds it.
        holder: String,
    },
    /// SIGINT or SIGTERM stopped the run.
    #[error("stopped by {} at t = {time}; the rows recorded so far are kept", signal_name(*signal))]
    Interrupted {
        /// The signal number.
        signal: i32,
        /// Time of the last recorded row.
        time: f64,
    },
    /// A NaN appeared in an exchanged value.
    #[error("instance {instance:?}: {variable} is NaN at t = {time} (exchanged on a connection)")]
    NotANumber {
        /// The instance that produced it.
        instance: String,
        /// The variable.
        variable: String,
        /// When.
        time: f64,
    },
    /// The initialization fixed point did not converge.
    #[error("initialization: the exchange of connected values did not converge in {iterations} iterations; still changing: {changing}")]
    InitNotConverged {
        /// Iterations made.
        iterations: usize,
        /// Variables still changing.
        changing: String,
    },
    /// Writing a figure failed.
    #[error("figure {name}: {message}")]
    Plot {
        /// The figure.
        name: String,
        /// Why.
        message: String,
    },
}

fn signal_name(s: i32) -> &'static str {
    match s {
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

/// At most [`ECHO_MAX`] characters of `s` (for echoing input in messages), with how
/// much was left out.
pub fn shorten(s: &str) -> String {
    match s.char_indices().nth(ECHO_MAX) {
        None => s.to_owned(),
        Some((i, _)) => format!("{}... ({} more bytes)", &s[..i], s.len() - i),
    }
}

pub use fmi2_host::error::logged;
pub use fmi2_schema::error::{quoted, ECHO_MAX};

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
