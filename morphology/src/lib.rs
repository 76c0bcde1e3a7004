#![doc = include_str!("../README.md")]

pub mod error;
pub mod fixed_tension;
pub mod legendre;
pub mod line_energy;
pub mod processing;
pub mod selection;
pub mod sweep;

pub use error::{MorphologyError, Result};
pub use line_energy::LineEnergyScale;
