//! The crate's error type: every failure names the field, the value and the valid range.

use thiserror::Error;

/// Everything that can go wrong when building or solving a tension problem.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TensionError {
    /// A user-supplied number is outside the physically meaningful range.
    #[error("invalid {field} = {value}: must be {valid}")]
    InvalidParameter {
        /// Name of the offending field, with its unit (e.g. `diameter_um`).
        field: &'static str,
        /// The value that was supplied.
        value: f64,
        /// Human-readable valid range (e.g. `finite and > 0`).
        valid: &'static str,
    },
    /// A cooling table or option list is malformed (not strictly increasing, too short, ...).
    #[error("invalid {field}: {reason}")]
    InvalidInput {
        /// Name of the offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The phase model refused an evaluation (temperature outside its valid range, ...).
    #[error("phase model: {0}")]
    Phase(#[from] phase::PhaseError),
    /// One row of a table (the cooling program's `(time_s, temperature_c)` rows) is invalid.
    #[error("invalid {table}[{row}].{column} = {value}: must be {valid}")]
    TableRow {
        /// Name of the table.
        table: &'static str,
        /// Index of the offending row, from 0.
        row: usize,
        /// Column of the offending value.
        column: &'static str,
        /// The value that was supplied.
        value: f64,
        /// What the value must be.
        valid: String,
    },
    /// The requested combination of model switches is not supported by this solver.
    #[error("{solver} does not support {feature}; use the general integrator")]
    Unsupported {
        /// Which solver refused.
        solver: &'static str,
        /// Which model feature it cannot handle.
        feature: &'static str,
    },
    /// The step limit was reached before the end of the cooling program.
    #[error("step limit {max_steps} reached at t = {time_s} s (of {end_s} s)")]
    StepLimit {
        /// The configured limit.
        max_steps: usize,
        /// Time reached.
        time_s: f64,
        /// Intended end time.
        end_s: f64,
    },
    /// The step size fell below the resolution of floating point arithmetic.
    #[error("step size {step_s} s underflowed at t = {time_s} s")]
    StepSizeUnderflow {
        /// Time reached.
        time_s: f64,
        /// Attempted step.
        step_s: f64,
    },
    /// A non-finite value appeared in the solution (never returned silently).
    #[error("non-finite {quantity} at t = {time_s} s")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
        /// Where.
        time_s: f64,
    },
}

/// Check that `value` is finite and strictly positive.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, TensionError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TensionError::InvalidParameter {
            field,
            value,
            valid: "finite and > 0",
        })
    }
}

/// Check that `value` is finite and non-negative.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, TensionError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(TensionError::InvalidParameter {
            field,
            value,
            valid: "finite and >= 0",
        })
    }
}

/// Check that `value` is finite.
pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, TensionError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TensionError::InvalidParameter {
            field,
            value,
            valid: "finite",
        })
    }
}
