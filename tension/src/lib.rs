#![doc = include_str!("../README.md")]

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
