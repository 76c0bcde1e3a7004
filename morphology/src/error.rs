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
    /// A held tension is outside the range a shape's energy curve reaches: that shape was not computed there (the
    /// fixed-tension comparison never clamps to the nearest computed state).
    #[error(
        "α = {alpha} at φs = {solid_area_fraction}: τR²/B = {reduced_tension} is not computed; its curve reaches \
         τR²/B in [{:.4e}, {:.4e}] on v̄ in [{}, {}] (compute states closer to the sphere, or at fixed tension)",
        reachable.0, reachable.1, reduced_volumes.0, reduced_volumes.1
    )]
    TensionNotComputed {
        /// Outline ratio α of the shape.
        alpha: f64,
        /// Solid area fraction φs.
        solid_area_fraction: f64,
        /// The held reduced tension τR²/B.
        reduced_tension: f64,
        /// The lowest and highest τR²/B of the shape's curve.
        reachable: (f64, f64),
        /// The v̄ range of the curve.
        reduced_volumes: (f64, f64),
    },
    /// A results file could not be read, parsed or written.
    #[error("{path}: {message}")]
    ResultsFile {
        /// The file.
        path: String,
        /// What is wrong (line number where it applies).
        message: String,
    },
    /// An output file exists and was not made by this sweep (its header is not ours): it is left untouched.
    #[error("{path}: {message}")]
    ForeignFile {
        /// The file.
        path: String,
        /// What was found and what to do.
        message: String,
    },
    /// Another process is writing the same results file.
    #[error(
        "{path}: another run is writing this file{} (lock `{lock}`); wait for it to end or choose another output file",
        holder.map_or(String::new(), |p| format!(" (process {p})"))
    )]
    Locked {
        /// The results file.
        path: String,
        /// The lock file.
        lock: String,
        /// The process id recorded by the holder, if it could be read.
        holder: Option<u32>,
    },
}

impl MorphologyError {
    /// Whether the error is a refusal to use an output file (another program's file, or one another run holds)
    /// rather than a failure while reading or computing.
    pub fn is_refusal(&self) -> bool {
        matches!(self, Self::ForeignFile { .. } | Self::Locked { .. })
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, MorphologyError>;
