//! Typed errors of the model crate.

use thiserror::Error;

/// An error reading or validating robot parameters.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read {origin}: {message}")]
    Io {
        /// The file that was read.
        origin: String,
        /// The operating system's message.
        message: String,
    },
    /// The JSON text is malformed, or a field is missing, unknown or of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// The file or source that was parsed.
        origin: String,
        /// The parser's message (names the field and the line).
        message: String,
    },
    /// A field has a value that is not physically meaningful.
    #[error("invalid value of `{field}`: {reason}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `links.shin.mass`.
        field: String,
        /// Why the value is rejected.
        reason: String,
    },
}

impl ModelError {
    /// Shorthand for [`ModelError::Invalid`].
    pub fn invalid(field: &str, reason: String) -> ModelError {
        ModelError::Invalid {
            field: field.to_string(),
            reason,
        }
    }
}
