//! The membrane's solid area fraction φs(T), from the `phase` crate (re-exported); its errors
//! arrive as [`crate::TensionError::Phase`].

pub use phase::{Membrane, PhaseError, SolidFraction};
