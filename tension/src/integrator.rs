//! The general integrators of eq 5: RODAS4 (L-stable Rosenbrock, the default) and Dormand-Prince
//! 5(4) (explicit). Both accept every model switch (current-area k'', mixed permeability, lysis).

use crate::convolution::solve_convolution;
use crate::dopri::DormandPrince;
use crate::driver::drive;
use crate::error::TensionError;
use crate::problem::TensionProblem;
use crate::rosenbrock::Rodas4;
use crate::solution::{SolverOptions, TensionSolution};

/// Solve with the L-stable Rosenbrock method RODAS4.
///
/// ```
/// use std::sync::Arc;
/// use tension::*;
/// let m = Arc::new(Membrane::from_wt_percent(70.0).unwrap());
/// let p = TensionProblem::new(m, 0.1, CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap(),
///                             PhysicalProperties::default(), ModelOptions::default()).unwrap();
/// // D = 0.1 µm: k'' ≈ 116 s⁻¹, stiff; the step count stays small
/// let sol = solve_rodas4(&p, &SolverOptions::with_rtol(1e-6)).unwrap();
/// assert!(sol.steps < 5_000);
/// ```
pub fn solve_rodas4(
    problem: &TensionProblem,
    opts: &SolverOptions,
) -> Result<TensionSolution, TensionError> {
    drive(problem, opts, &mut Rodas4)
}

/// Solve with the explicit Dormand-Prince 5(4) method (non-stiff problems only: its step count
/// grows like k'' × duration).
pub fn solve_dopri5(
    problem: &TensionProblem,
    opts: &SolverOptions,
) -> Result<TensionSolution, TensionError> {
    drive(problem, opts, &mut DormandPrince)
}

/// The solvers of this crate, for reports and scene files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Method {
    /// Exponentially weighted convolution (constant k'' only).
    Convolution,
    /// RODAS4 Rosenbrock (general).
    Rodas4,
    /// Dormand-Prince 5(4) (explicit).
    Dopri5,
}

impl Method {
    /// All methods.
    pub const ALL: [Method; 3] = [Method::Convolution, Method::Rodas4, Method::Dopri5];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Convolution => "convolution",
            Method::Rodas4 => "rodas4",
            Method::Dopri5 => "dopri5",
        }
    }

    /// Solve `problem` with this method.
    pub fn solve(
        self,
        problem: &TensionProblem,
        opts: &SolverOptions,
    ) -> Result<TensionSolution, TensionError> {
        match self {
            Method::Convolution => solve_convolution(problem, opts),
            Method::Rodas4 => solve_rodas4(problem, opts),
            Method::Dopri5 => solve_dopri5(problem, opts),
        }
    }
}
