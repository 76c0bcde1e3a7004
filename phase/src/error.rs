//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in the `phase` layer. Each message names the quantity, the value given and the
/// range that would have been valid.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PhaseError {
    /// A scalar input lies outside its physically valid range (or is not finite).
    #[error("{field} = {value} is out of range: {valid}")]
    OutOfRange {
        /// Name of the quantity, as a user would write it (e.g. `dppc_mole_fraction`).
        field: &'static str,
        /// The value given.
        value: f64,
        /// A description of the valid range, e.g. `must be in (0, 0.95)`.
        valid: String,
    },
    /// A liquidus model was evaluated at a temperature where it is not valid (outside the data, or where the fit
    /// leaves 0..1 or stops being monotone).
    #[error(
        "liquidus model `{model}` is not valid at {temperature_c} °C: valid from {valid_min_c:.3} to {valid_max_c:.3} °C{reason}"
    )]
    TemperatureOutsideModel {
        /// Model name.
        model: String,
        /// The requested temperature.
        temperature_c: f64,
        /// Lowest valid temperature.
        valid_min_c: f64,
        /// Highest valid temperature.
        valid_max_c: f64,
        /// Extra explanation (may be empty), starting with a separator.
        reason: String,
    },
    /// A composition is not reached by the liquidus model (no temperature in its valid range gives it).
    #[error("liquidus model `{model}` does not reach fluid composition x_A = {composition}: it covers x_A from {min:.4} to {max:.4}")]
    CompositionOutsideModel {
        /// Model name.
        model: String,
        /// The composition asked for.
        composition: f64,
        /// Lowest composition the model reaches in its valid range.
        min: f64,
        /// Highest composition the model reaches in its valid range.
        max: f64,
    },
    /// The liquidus table could not be read or is invalid.
    #[error("liquidus table{source_name}: {message}")]
    Table {
        /// Where the table came from (file name), starting with a separator, or empty.
        source_name: String,
        /// What is wrong, naming the row and column.
        message: String,
    },
    /// A least-squares fit could not be computed.
    #[error("liquidus fit `{model}` failed: {message}")]
    Fit {
        /// Model name.
        model: String,
        /// What went wrong.
        message: String,
    },
}

/// Checks that `value` is finite and lies in the open interval (`lo`, `hi`).
pub(crate) fn check_open(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
) -> Result<f64, PhaseError> {
    if value.is_finite() && value > lo && value < hi {
        Ok(value)
    } else {
        Err(PhaseError::OutOfRange {
            field,
            value,
            valid: format!("must be a finite number in ({lo}, {hi})"),
        })
    }
}
