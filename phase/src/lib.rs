#![doc = include_str!("../README.md")]

pub mod composition;
pub mod data;
pub mod equilibrium_area;
pub mod error;
pub mod lever;
pub mod liquidus;
pub mod membrane;

pub use data::LiquidusTable;
pub use error::PhaseError;
pub use lever::LeverRule;
pub use membrane::{default_liquidus, Membrane, SolidFraction};
