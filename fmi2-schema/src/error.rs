//! A malformed or incomplete `modelDescription.xml`, and how values read from it are
//! echoed in messages.

/// `modelDescription.xml` is malformed or incomplete.
#[derive(Debug, thiserror::Error)]
#[error("{path}: invalid modelDescription.xml: {message}")]
pub struct Error {
    /// The file (or a name for where the text came from).
    pub path: String,
    /// Why, naming the element, attribute or variable.
    pub message: String,
}

/// `s` quoted as Rust's `{:?}` does, at most [`ECHO_MAX`] characters of it, followed by
/// how much was left out: for echoing a value read from a file (an XML attribute, a
/// CSV cell) whose length the file decides.
pub fn quoted(s: &str) -> String {
    match s.char_indices().nth(ECHO_MAX) {
        None => format!("{s:?}"),
        Some((i, _)) => format!("{:?}... ({} more bytes)", &s[..i], s.len() - i),
    }
}

/// Longest piece of input echoed in a message.
pub const ECHO_MAX: usize = 200;
