//! Errors of the axisymmetric reference.

/// What can go wrong when the meridian problem is set up or solved.
#[derive(Debug, thiserror::Error)]
pub enum AxisymmetricError {
    /// An input outside its valid range.
    #[error("invalid {field} = {value}: expected {expected}")]
    InvalidInput {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// The bordered (KKT) Newton matrix could not be factorised.
    #[error("the Newton (KKT) matrix is singular at iteration {iteration}")]
    Singular {
        /// Newton iteration of the failure.
        iteration: usize,
    },
    /// The continuation could not reach the target.
    #[error("no convergence: {what} (last Newton step {step:e})")]
    NoConvergence {
        /// The stage that failed.
        what: String,
        /// The last Newton step.
        step: f64,
    },
    /// The refinement ladder could not be extrapolated.
    #[error(transparent)]
    Richardson(#[from] minimize::MinimizeError),
}

/// Result alias of the module.
pub type Result<T> = std::result::Result<T, AxisymmetricError>;
