//! Errors of the task runner. Every message names the key, the value and the valid range.

use thiserror::Error;

/// What can go wrong when reading a scene or running a task.
#[derive(Debug, Error)]
pub enum XtaskError {
    /// The scene file is not valid TOML or does not match the schema (wrong type, unknown key, missing key).
    /// The message from the TOML parser carries the line and column.
    #[error("{file}: {message}")]
    Schema {
        /// The scene file.
        file: String,
        /// The parser's message (line, column, key).
        message: String,
    },
    /// A value has the right type but is out of its valid range, or keys contradict each other.
    #[error("{file}: `{key}` = {value} is invalid: {valid}")]
    Invalid {
        /// The scene file.
        file: String,
        /// Dotted key, e.g. `membrane.dppc_wt_percent`.
        key: String,
        /// The value given, as written.
        value: String,
        /// The valid range or the rule.
        valid: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// What happened.
        message: String,
    },
    /// The command line is wrong.
    #[error("{0}")]
    Usage(String),
    /// A computation failed (solver error).
    #[error("computation failed: {0}")]
    Compute(String),
    /// A computation in the phase layer failed.
    #[error(transparent)]
    Phase(#[from] phase::PhaseError),
    /// Surface Evolver could not be found, run or read.
    #[error("Surface Evolver: {0}")]
    Evolver(#[from] elastic::evolver::EvolverError),
    /// A sweep's results file: refused (another program's file, or one another run is writing) or unreadable.
    #[error(transparent)]
    Sweep(#[from] morphology::MorphologyError),
}

impl XtaskError {
    /// Process exit code: 2 for bad input (scene, usage), 1 for failures while computing or writing.
    pub fn exit_code(&self) -> i32 {
        match self {
            XtaskError::Schema { .. } | XtaskError::Invalid { .. } | XtaskError::Usage(_) => 2,
            XtaskError::Sweep(e) if e.is_refusal() => 2,
            XtaskError::Io { .. }
            | XtaskError::Phase(_)
            | XtaskError::Compute(_)
            | XtaskError::Evolver(_)
            | XtaskError::Sweep(_) => 1,
        }
    }
}
