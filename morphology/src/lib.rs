//! The `morphology` layer: which crystal shape a vesicle selects.
//!
//! - [`sweep`]: resumable, parallel, shardable sweeps of minimisations over (α, φs, v̄), with continuation along v̄.

pub mod error;
pub mod sweep;

pub use error::{MorphologyError, Result};
