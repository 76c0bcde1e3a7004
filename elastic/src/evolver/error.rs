//! What can go wrong when finding, running or reading Surface Evolver.

use std::path::PathBuf;

use thiserror::Error;

use super::driver::Finished;

/// A failure of the Surface Evolver driver ([`super::Evolver`]) or of reading its output
/// ([`super::parse`]). Each variant says what was looked for and what was found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum EvolverError {
    /// No executable: `$EVOLVER` names no file, or `evolver-nox-d` is not on `PATH`.
    #[error("Surface Evolver not found: {looked_for} (install `evolver-nox` or set EVOLVER=/path/to/evolver)")]
    NotFound {
        /// Where it was looked for (`EVOLVER = /x is not a file`, `evolver-nox-d on PATH`).
        looked_for: String,
    },
    /// A file of the work directory could not be created, written or read.
    #[error("{}: {message}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// The datafile could not be written from the mesh.
    #[error("writing the datafile: {0}")]
    Datafile(String),
    /// The process could not be started.
    #[error("cannot run {}: {message}", exe.display())]
    Spawn {
        /// The executable.
        exe: PathBuf,
        /// What the operating system said.
        message: String,
    },
    /// The run used more CPU time than its budget (or ten times the budget of wall time) and was
    /// stopped; what it printed until then is in `partial`.
    #[error("timeout after {cpu_seconds:.0} s of CPU time (budget {budget_seconds:.0} s)")]
    Timeout {
        /// CPU seconds (user + system) the process had used when it was stopped.
        cpu_seconds: f64,
        /// The budget, in CPU seconds.
        budget_seconds: f64,
        /// The output captured until the process was stopped.
        partial: Box<Finished>,
    },
    /// A number Surface Evolver printed is NaN or infinite.
    #[error("non-finite {what} = {value} in `{line}`")]
    NonFinite {
        /// What the number is (`VALUE bend`, `vertex 12 x`).
        what: String,
        /// The number as parsed.
        value: f64,
        /// The output line.
        line: String,
    },
    /// The output does not have the line or field expected.
    #[error("expected {expected}, found {found}")]
    Parse {
        /// What was expected (`a VALUE line for \`bend\``, `a vertex id ≥ 1`).
        expected: String,
        /// What was found (the line, or the tail of the output).
        found: String,
    },
}
