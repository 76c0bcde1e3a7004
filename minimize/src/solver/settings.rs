//! The settings of the [`crate::Minimizer`]: tolerances, budgets, the line search, projected
//! CG, inertia control, the saddle check, restoration, step frames and the Hessian choice.

use faer::Par;

use crate::error::MinimizeError;

/// Solver settings. Defaults follow the paper's criterion (Newton step below 1e-9).
#[derive(Debug, Clone)]
pub struct Settings {
    /// Maximum number of iterations (Newton or gradient steps).
    pub max_iterations: usize,
    /// Converged when the full Newton step is below this (infinity norm, in the
    /// coordinates' units; SI section 4: 1e-9 with R = 1).
    pub step_tolerance: f64,
    /// ... and the projected gradient ‖∇E + Cᵀν‖∞ is below this, or the energy decrease it
    /// predicts along the Newton step, |pgᵀd|, is below the energy's rounding noise (no step
    /// could lower the energy measurably).
    pub gradient_tolerance: f64,
    /// Constraints are restored to this relative residual after every step.
    pub constraint_tolerance: f64,
    /// Maximum restoration projections per restoration.
    pub max_restorations: usize,
    /// Largest step in any coordinate (infinity norm); longer steps are scaled down.
    pub max_step: f64,
    /// Projected-CG iterations per Newton step.
    pub max_cg_iterations: usize,
    /// Relative tolerance of projected CG (on the square root of the Newton decrement).
    pub cg_tolerance: f64,
    /// Armijo sufficient-decrease constant.
    pub armijo: f64,
    /// Maximum halvings of the step in one line search.
    pub max_backtracks: usize,
    /// Smallest nonzero inertia-control shift, relative to max\_i H\_ii / M\_ii.
    pub min_relative_shift: f64,
    /// Parallelism of the sparse factorisation (use `Par::Seq` inside rayon sweeps).
    pub par: Par,
    /// Compute the lowest constrained eigenvalue at the end (saddle check).
    pub saddle_check: bool,
    /// Eigenvalues below `-saddle_tolerance` count as a saddle.
    pub saddle_tolerance: f64,
    /// Length (infinity norm) of the step along a negative eigenvector.
    pub saddle_step: f64,
    /// Maximum number of saddle escapes per run.
    pub max_saddle_escapes: usize,
    /// Lanczos iterations for the saddle check.
    pub lanczos_steps: usize,
    /// Norm of the minimum-norm restoration correction.
    pub restoration_metric: RestorationMetric,
    /// When step frames ([`crate::StepFrames`]) are recomputed.
    pub frame_updates: FrameUpdates,
    /// Which Hessian of the energy the Newton steps factor.
    pub hessian: HessianChoice,
    /// When the start is too far from the constraint targets for the first restoration,
    /// approach them by continuation (minimise at targets moved stepwise from the start's
    /// constraint values; `Minimizer::approach_targets`) instead of failing.
    pub target_continuation: bool,
}

/// Which Hessian of the energy the Newton iterations use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HessianChoice {
    /// The exact Hessian of the Lagrangian (the default): quadratic convergence near a minimum.
    Exact,
    /// The convexified Hessian of the energy terms
    /// ([`crate::SmoothFunction::convexified_hessian_values`]; the constraints' Hessians stay
    /// exact) until the first iteration whose factorisation needs no inertia-control shift, then
    /// the exact one for the rest of the run.
    ///
    /// Far from equilibrium the exact bending Hessian of a graded mesh has negative curvature at
    /// its finest vertices, the shift that makes H + δM positive definite grows like 1/h⁴, and
    /// the shifted steps degrade to short gradient steps. The convexified Hessian needs shifts
    /// of a few 10³ instead; once no shift is needed the region is convex enough for the exact
    /// Hessian, which then converges quadratically (the convexified one only linearly).
    /// Measured on the first stage of the composite-vesicle protocol (the shape relaxing from
    /// the two-cap start at Y = 10⁴) at α = 3.5, φs = 0.02, v̄ = 0.985 (15036 facets): 239
    /// iterations instead of 752; the whole point 325 iterations and 23 CPU s instead of 840
    /// and 75 s.
    ConvexifiedUntilUnshifted,
}

/// When the step frames of a problem are recomputed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameUpdates {
    /// Once per run, at its start: the run minimises over the fixed linear
    /// parametrisation x₀ + T t, a smooth problem on which Newton converges
    /// quadratically (the default).
    PerRun,
    /// At every iteration: the parametrisation follows the iterate. With normal-only
    /// fluid frames the problem then changes under the iteration wherever the
    /// tangential gradient is not zero, and convergence is at best linear (measured:
    /// α = 1, φs = 0.02, v̄ = 0.995 at Y = 3·10⁶ creeps by 10⁻¹⁰ per iteration with
    /// inertia shifts of 1–30 for 200 iterations).
    EveryIteration,
}

/// Which norm the constraint restoration minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RestorationMetric {
    /// Plain Euclidean norm of the coordinate change (Surface Evolver's projection;
    /// the default). The correction at a vertex scales with its constraint gradient,
    /// i.e. with its local area, so fine facets move little.
    Euclidean,
    /// The inertia-control metric M (lumped vertex areas): the correction scales like
    /// 1/h and concentrates on the finest facets (measured: on a 10⁴-facet α = 2.1
    /// composite it crumples the graded band along the outline, solid bending ×70).
    Metric,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            step_tolerance: 1e-9,
            gradient_tolerance: 1e-6,
            constraint_tolerance: 1e-12,
            max_restorations: 30,
            max_step: f64::INFINITY,
            max_cg_iterations: 200,
            cg_tolerance: 1e-10,
            armijo: 1e-4,
            max_backtracks: 40,
            min_relative_shift: 1e-12,
            par: Par::Seq,
            saddle_check: true,
            saddle_tolerance: 1e-8,
            saddle_step: 1e-2,
            max_saddle_escapes: 5,
            lanczos_steps: 60,
            restoration_metric: RestorationMetric::Euclidean,
            frame_updates: FrameUpdates::PerRun,
            hessian: HessianChoice::Exact,
            target_continuation: true,
        }
    }
}

impl Settings {
    pub(crate) fn validate(&self) -> Result<(), MinimizeError> {
        let positive = [
            ("step_tolerance", self.step_tolerance),
            ("gradient_tolerance", self.gradient_tolerance),
            ("constraint_tolerance", self.constraint_tolerance),
            ("max_step", self.max_step),
            ("cg_tolerance", self.cg_tolerance),
            ("min_relative_shift", self.min_relative_shift),
            ("saddle_step", self.saddle_step),
        ];
        for (field, value) in positive {
            if !(value > 0.0) {
                return Err(MinimizeError::InvalidInput {
                    field,
                    value: value.to_string(),
                    expected: "> 0",
                });
            }
        }
        if !(self.armijo > 0.0 && self.armijo < 0.5) {
            return Err(MinimizeError::InvalidInput {
                field: "armijo",
                value: self.armijo.to_string(),
                expected: "in (0, 0.5)",
            });
        }
        if self.max_iterations == 0 {
            return Err(MinimizeError::InvalidInput {
                field: "max_iterations",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        Ok(())
    }
}
