//! The `phase` layer: the DOPC/DPPC phase diagram as the paper uses it.
//!
//! - [`composition`]: weight percent ↔ mole fraction (DPPC 734.04 g/mol, DOPC 786.11 g/mol).
//! - [`LiquidusTable`]: liquidus data (CSV), validated; an embedded default table that is a *reconstruction* from
//!   the paper's published anchor values, not the measured Figure S1 data.
//! - [`liquidus`]: liquidus models behind [`liquidus::LiquidusModel`]: the paper's sixth-order polynomial
//!   ([`liquidus::PaperPolynomial`], with diagnostics of where it is valid) and a monotone cubic
//!   ([`liquidus::MonotoneCubic`], the default).
//! - [`LeverRule`]: eq S1, φs from the tie line, with y_A = 0.95 and c = 46.4/69.6 by default.
//! - [`Membrane`] and [`SolidFraction`]: φs(T) and dφs/dT of one composition, the interface of the `tension` layer.
//!
//! ```
//! use phase::{Membrane, SolidFraction};
//! let m = Membrane::from_wt_percent(50.0).unwrap();
//! assert!((m.liquidus_temperature_c() - 36.3).abs() < 0.05);
//! assert_eq!(m.solid_area_fraction(38.0).unwrap(), 0.0);   // above the liquidus: all fluid
//! assert!(m.solid_area_fraction(30.0).unwrap() > 0.2);
//! ```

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
