//! What a run reports: the accepted [`State`], the per-iteration [`IterationRecord`], the
//! [`Outcome`] of a successful run and the evaluation [`Counts`].

/// A configuration with its energy, multipliers and residuals.
#[derive(Debug, Clone)]
pub struct State {
    /// All coordinates.
    pub x: Vec<f64>,
    /// E(x).
    pub energy: f64,
    /// Lagrange multipliers ν of L = E + Σ ν\_k (c\_k − target\_k).
    pub multipliers: Vec<f64>,
    /// Iterations done when this state was accepted.
    pub iteration: usize,
    /// Last full Newton step (infinity norm).
    pub step: f64,
    /// Projected gradient ‖∇E + Cᵀν‖∞.
    pub gradient: f64,
    /// Largest relative constraint residual.
    pub constraint_residual: f64,
}

/// What kind of step an iteration took.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// Newton step (exact, or shifted if negative curvature was met).
    Newton,
    /// Projected-gradient fallback.
    Gradient,
    /// Step along a negative eigenvector of the constrained Hessian.
    SaddleEscape,
}

/// One line of the per-iteration report passed to the observer.
#[derive(Debug, Clone)]
pub struct IterationRecord {
    /// Iteration number (1-based).
    pub iteration: usize,
    /// Energy after the step.
    pub energy: f64,
    /// Full Newton step length (infinity norm) computed at this iteration.
    pub newton_step: f64,
    /// Accepted step length (infinity norm).
    pub step: f64,
    /// Line-search fraction of the step taken.
    pub alpha: f64,
    /// Projected gradient before the step (infinity norm).
    pub gradient: f64,
    /// Largest relative constraint residual after restoration.
    pub constraint_residual: f64,
    /// Inertia-control shift δ of H + δM.
    pub shift: f64,
    /// Factorisations tried (one per shift).
    pub factorizations: usize,
    /// Projected-CG iterations.
    pub cg_iterations: usize,
    /// Whether CG met negative curvature (the reduced Hessian is not positive definite).
    pub negative_curvature: bool,
    /// The kind of step.
    pub kind: StepKind,
    /// Whether the step used the convexified Hessian ([`crate::HessianChoice`]).
    pub convexified: bool,
    /// Seconds since the start of the run.
    pub seconds: f64,
}

/// Result of a successful run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The converged state.
    pub state: State,
    /// Total iterations.
    pub iterations: usize,
    /// Lowest eigenvalue of the Hessian of the Lagrangian on the constraint tangent
    /// space (gauge removed), if the saddle check ran.
    pub lowest_eigenvalue: Option<f64>,
    /// Saddle escapes done.
    pub saddle_escapes: usize,
    /// Wall time in seconds.
    pub seconds: f64,
    /// Every iteration.
    pub history: Vec<IterationRecord>,
    /// Evaluation counts (energy values, gradients, Hessians, factorisations).
    pub counts: Counts,
    /// Nonzeros of the Cholesky factor (memory measure).
    pub factor_nnz: usize,
}

/// Evaluation counters, for honest work-precision reports.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counts {
    /// Energy evaluations.
    pub energies: usize,
    /// Gradient evaluations.
    pub gradients: usize,
    /// Hessian assemblies.
    pub hessians: usize,
    /// Numeric Cholesky factorisations (successful or not).
    pub factorizations: usize,
    /// Triangular solves.
    pub solves: usize,
}
