//! The `tension` layer: equilibrium area and membrane tension of a vesicle during cooling, from
//! the section "Modeling Tension Evolution" of the paper (eqs 1A-9, Table 1, Figure 5).
//!
//! - [`PhysicalProperties`]: Table 1 with units in the field names.
//! - [`EquilibriumArea`]: A_eq(T) of eq 1B (closed form for κ_F = κ_S, quadrature otherwise).
//! - [`relaxation_rate_per_s`]: k'' of eq 6.
//! - [`CoolingProgram`]: ramp, ramp-hold, ramp with exponential tail, table.
//! - [`TensionProblem`]: eq 5 as one value; solved by [`solve_convolution`] (the stiffness-immune
//!   reference), [`solve_rodas4`] (L-stable Rosenbrock) or [`solve_dopri5`] (explicit).
//!
//! ```
//! use std::sync::Arc;
//! use tension::*;
//! let m = Arc::new(LinearLiquidus::new(0.517, 0.95, 46.4 / 69.6, 36.0, 30.0).unwrap());
//! let p = TensionProblem::new(m, 30.0, CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap(),
//!                             PhysicalProperties::default(), ModelOptions::default()).unwrap();
//! let sol = solve_rodas4(&p, &SolverOptions::default()).unwrap();
//! let tau_end = sol.history.last().unwrap().tension_mn_per_m;
//! assert!(tau_end > 0.0 && tau_end < 237.0);
//! ```

pub mod closed_form;
pub mod convolution;
pub mod cooling;
mod dopri;
mod driver;
pub mod equilibrium;
pub mod error;
pub mod integrator;
pub mod linear_liquidus;
pub mod membrane;
pub mod problem;
pub mod products;
pub mod properties;
mod quadrature;
pub mod relaxation;
mod rosenbrock;
pub mod solution;
pub mod summary;
pub mod thermal_only;
pub mod work_precision;

pub use closed_form::{delta_t_max_eq7_k, tau_max_eq9_mn_per_m, ThermalRamp};
pub use convolution::solve_convolution;
pub use cooling::CoolingProgram;
pub use equilibrium::EquilibriumArea;
pub use error::TensionError;
pub use integrator::{solve_dopri5, solve_rodas4, Method};
pub use linear_liquidus::LinearLiquidus;
pub use membrane::{Membrane, PhaseError, SolidFraction};
pub use problem::{
    LiquidusData, LysisModel, ModelOptions, PermeabilityModel, RelaxationArea, TensionProblem,
};
pub use properties::PhysicalProperties;
pub use relaxation::relaxation_rate_per_s;
pub use solution::{HistoryRow, LysisEvent, SolverOptions, TensionSolution};
pub use summary::TensionSummary;
pub use thermal_only::ThermalOnly;
pub use work_precision::{work_precision_report, WorkPrecisionConfig, WorkPrecisionReport};
