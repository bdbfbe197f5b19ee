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
    /// `modelDescription.xml` is malformed or incomplete.
    #[error(transparent)]
    ModelDescription(#[from] fmi2_schema::Error),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The `.fmu` archive could not be unpacked.
    #[error("{path}: not a valid FMU archive: {message}")]
    Archive {
        /// The archive.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// An FMU named `ARCHIVE#ENTRY` could not be read from its archive.
    #[error("{archive}: cannot read the FMU {entry:?} inside it: {message}", archive = archive.display())]
    Entry {
        /// The archive holding the FMU.
        archive: PathBuf,
        /// The FMU's entry in it.
        entry: String,
        /// Why.
        message: String,
    },
    /// A file of the FMU is larger than this master reads.
    #[error("{path}: its {what} is larger than {} MiB, the most this master reads", limit >> 20)]
    TooLarge {
        /// The FMU.
        path: PathBuf,
        /// Which file.
        what: &'static str,
        /// The limit, bytes.
        limit: u64,
    },
    /// The FMU is not FMI 2.0.
    #[error("{path}: fmiVersion is {version:?}; this master runs FMI 2.0 FMUs only")]
    UnsupportedVersion {
        /// The FMU.
        path: PathBuf,
        /// Its fmiVersion.
        version: String,
    },
    /// The FMU has no `<CoSimulation>` element.
    #[error("{path}: the FMU does not support co-simulation (no <CoSimulation> element)")]
    NoCoSimulation {
        /// The FMU.
        path: PathBuf,
    },
    /// No binary for this platform.
    #[error("{path}: no binary for this platform: expected {expected}; the FMU has {}", if available.is_empty() { "no binaries at all".to_owned() } else { format!("binaries for {}", available.join(", ")) })]
    MissingBinary {
        /// The FMU.
        path: PathBuf,
        /// The path looked for, relative to the FMU root.
        expected: String,
        /// Platform folders found under `binaries/`.
        available: Vec<String>,
    },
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
