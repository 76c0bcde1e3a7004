//! The `morphology` layer: which crystal shape a vesicle selects.
//!
//! - [`sweep`]: resumable, parallel, shardable sweeps of minimisations over (α, φs, v̄), with continuation along v̄.
//! - [`line_energy`]: σP/(8πB) of the eq M1 outline (eq M4) and the reduced size R/(B/σ).
//! - [`selection`]: preferred shape at each (φs, v̄) with its distinguishability and a continuous optimum α*.
//! - [`legendre`]: tension from the energy curves, τ = −∂E/∂A_fluid.
//! - [`processing`]: the predicted processing space (Figure 2): the shape a membrane tension selects.

pub mod error;
pub mod legendre;
pub mod line_energy;
pub mod processing;
pub mod selection;
pub mod sweep;

pub use error::{MorphologyError, Result};
pub use line_energy::LineEnergyScale;
