//! The one error type of the crate.

use crate::solver::FunctionError;
use crate::solver::State;

/// Everything that can go wrong when building or minimising a [`crate::Problem`].
///
/// Failures during a run keep the last accepted state ([`State`]), so a caller can
/// inspect, restart from or write out the configuration at which the run stopped.
#[derive(Debug, thiserror::Error)]
pub enum MinimizeError {
    /// An input is outside its valid range.
    #[error("invalid {field} = {value}: {expected}")]
    InvalidInput {
        /// The offending field, in the caller's terms.
        field: &'static str,
        /// The offending value, formatted.
        value: String,
        /// The valid range.
        expected: &'static str,
    },
    /// A function's dimension or Hessian pattern disagrees with the problem.
    #[error("function `{name}`: {reason}")]
    BadFunction {
        /// The name the function was registered with.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A function could not be evaluated (its error, typed, in `source`).
    #[error("evaluation failed at iteration {iteration}: {source}")]
    Function {
        /// The failing function's name and error.
        #[source]
        source: FunctionError,
        /// Iteration at which it failed (0: before the first).
        iteration: usize,
        /// Last accepted state, if the failure happened during a run.
        last: Option<Box<State>>,
    },
    /// Energy, gradient, Hessian or constraint became NaN or infinite.
    #[error("non-finite {what} at iteration {iteration}")]
    NonFinite {
        /// Which quantity was not finite.
        what: &'static str,
        /// Iteration at which it was seen.
        iteration: usize,
        /// Last accepted state.
        last: Box<State>,
    },
    /// The constraints could not be brought back to tolerance.
    #[error("constraint restoration failed: residual {residual:e} after {iterations} projections (tolerance {tolerance:e})")]
    RestorationFailed {
        /// Largest relative constraint residual reached.
        residual: f64,
        /// Projections tried.
        iterations: usize,
        /// Requested relative tolerance.
        tolerance: f64,
        /// Last accepted state.
        last: Box<State>,
    },
    /// The shifted Hessian could not be factorised even at the largest shift.
    #[error(
        "Hessian factorisation failed at iteration {iteration} with shift {shift:e}: {reason}"
    )]
    Factorization {
        /// Iteration at which it failed.
        iteration: usize,
        /// Largest shift tried.
        shift: f64,
        /// faer's message.
        reason: String,
        /// Last accepted state.
        last: Box<State>,
    },
    /// The configuration became invalid (for a mesh: an inverted facet).
    #[error("invalid configuration at iteration {iteration}: {source}")]
    Tangled {
        /// Iteration at which it was seen.
        iteration: usize,
        /// The function that rejected it and why (for a mesh: the fold guard, with the
        /// vesicle's `FoldError` naming the facet).
        #[source]
        source: FunctionError,
        /// Last accepted state.
        last: Box<State>,
    },
    /// No convergence within the iteration budget.
    #[error(
        "no convergence in {iterations} iterations: step {step:e}, projected gradient {gradient:e}"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// Last Newton step (infinity norm).
        step: f64,
        /// Last projected gradient (infinity norm).
        gradient: f64,
        /// Last accepted state.
        last: Box<State>,
    },
    /// The mesh could not be built, or take the given positions (`mesh`'s error).
    #[cfg(feature = "vesicle")]
    #[error("mesh: {0}")]
    Mesh(#[from] mesh::MeshError),
    /// A continuation stage (volume ramp or stiffness ramp) could not advance even
    /// with its smallest allowed increment.
    #[error("{stage} continuation stuck at {reached} (next {attempted}): {source}")]
    ContinuationFailed {
        /// `"reduced volume"` or `"Young modulus"`.
        stage: &'static str,
        /// The last value reached with a converged state.
        reached: f64,
        /// The value whose run failed with the smallest increment.
        attempted: f64,
        /// Why that run failed (keeps its last state).
        source: Box<MinimizeError>,
    },
}

impl MinimizeError {
    /// The last accepted state, if the error happened during a run.
    pub fn last_state(&self) -> Option<&State> {
        match self {
            Self::NonFinite { last, .. }
            | Self::RestorationFailed { last, .. }
            | Self::Factorization { last, .. }
            | Self::Tangled { last, .. }
            | Self::NotConverged { last, .. } => Some(last),
            Self::ContinuationFailed { source, .. } => source.last_state(),
            Self::Function { last, .. } => last.as_deref(),
            Self::InvalidInput { .. } | Self::BadFunction { .. } => None,
            #[cfg(feature = "vesicle")]
            Self::Mesh(_) => None,
        }
    }
}

impl From<FunctionError> for MinimizeError {
    /// A failed evaluation outside a run (no iteration, no last state).
    fn from(source: FunctionError) -> Self {
        Self::Function {
            source,
            iteration: 0,
            last: None,
        }
    }
}

impl MinimizeError {
    /// The failed evaluation behind this error (directly, or behind a failed
    /// continuation), if there is one.
    pub fn function_error(&self) -> Option<&FunctionError> {
        match self {
            Self::Function { source, .. } => Some(source),
            Self::ContinuationFailed { source, .. } => source.function_error(),
            _ => None,
        }
    }
}
