//! The crate's error type.

use thiserror::Error;

/// What can go wrong in the morphology layer.
#[derive(Debug, Error)]
pub enum MorphologyError {
    /// A parameter is out of its valid range.
    #[error("{field} = {value} is out of range: {valid}")]
    OutOfRange {
        /// Name of the parameter.
        field: &'static str,
        /// The value given.
        value: String,
        /// The valid range.
        valid: String,
    },
    /// A results file could not be read, parsed or written.
    #[error("{path}: {message}")]
    ResultsFile {
        /// The file.
        path: String,
        /// What is wrong (line number where it applies).
        message: String,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, MorphologyError>;
