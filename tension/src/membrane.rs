//! The membrane's solid area fraction φs(T), from the `phase` crate (re-exported), and the
//! conversion of its errors.

use crate::error::TensionError;

pub use phase::{Membrane, PhaseError, SolidFraction};

impl From<PhaseError> for TensionError {
    fn from(e: PhaseError) -> Self {
        TensionError::Phase(e.to_string())
    }
}
