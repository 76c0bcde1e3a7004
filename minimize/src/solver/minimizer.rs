//! The constrained Newton minimiser: feasible iterates (restoration after every
//! step), trial-Cholesky inertia control, a projected-CG Newton step, an Armijo line
//! search on the energy, and a projected-gradient fallback with automatic return
//! to Newton.

use std::time::Instant;

use faer::Par;
use nalgebra::DMatrix;

use crate::error::MinimizeError;
use crate::solver::assembly::{Assembly, Shape};
use crate::solver::dense::{axpy, dot, norm_inf, SymPinv};
use crate::solver::factor::ShiftedCholesky;
use crate::solver::function::FunctionError;
use crate::solver::kkt::{Bordered, Ppcg};
use crate::solver::problem::Problem;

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
    fn validate(&self) -> Result<(), MinimizeError> {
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
    /// Whether the step used the convexified Hessian ([`HessianChoice`]).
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

/// A constrained Newton minimiser bound to one problem structure (dimension, terms,
/// constraints, fixed coordinates). Built once; `minimize` may be called repeatedly
/// (continuation in stiffness or targets reuses the symbolic factorisation).
///
/// ```
/// use minimize::{EvaluationError, Minimizer, Problem, Settings, SmoothFunction};
/// type R<T> = Result<T, EvaluationError>;
/// /// ½‖x − a‖²
/// struct Dist(Vec<f64>);
/// impl SmoothFunction for Dist {
///     fn dim(&self) -> usize { self.0.len() }
///     fn hessian_pattern(&self) -> Vec<(usize, usize)> { (0..self.0.len()).map(|i| (i, i)).collect() }
///     fn value(&self, x: &[f64]) -> R<f64> {
///         Ok(0.5 * x.iter().zip(&self.0).map(|(x, a)| (x - a).powi(2)).sum::<f64>())
///     }
///     fn gradient(&self, x: &[f64], g: &mut [f64]) -> R<()> {
///         for i in 0..x.len() { g[i] = x[i] - self.0[i] }
///         Ok(())
///     }
///     fn hessian_values(&self, _x: &[f64], h: &mut [f64]) -> R<()> { h.fill(1.0); Ok(()) }
/// }
/// /// Σ x_i
/// struct Sum(usize);
/// impl SmoothFunction for Sum {
///     fn dim(&self) -> usize { self.0 }
///     fn hessian_pattern(&self) -> Vec<(usize, usize)> { vec![] }
///     fn value(&self, x: &[f64]) -> R<f64> { Ok(x.iter().sum()) }
///     fn gradient(&self, _x: &[f64], g: &mut [f64]) -> R<()> { g.fill(1.0); Ok(()) }
///     fn hessian_values(&self, _x: &[f64], _h: &mut [f64]) -> R<()> { Ok(()) }
/// }
/// // Closest point to (1, 2) on the line x + y = 0 is (−½, ½).
/// let mut p = Problem::new(2).unwrap();
/// p.add_term("distance", Box::new(Dist(vec![1.0, 2.0])), 1.0).unwrap();
/// p.add_constraint("sum", Box::new(Sum(2)), 0.0).unwrap();
/// let mut solver = Minimizer::new(&p, Settings::default()).unwrap();
/// let out = solver.minimize(&p, &[0.0, 0.0]).unwrap();
/// assert!((out.state.x[0] + 0.5).abs() < 1e-12 && (out.state.x[1] - 0.5).abs() < 1e-12);
/// assert!(out.lowest_eigenvalue.unwrap() > 0.0);
/// ```
pub struct Minimizer {
    pub(crate) assembly: Assembly,
    pub(crate) factor: ShiftedCholesky,
    pub(crate) bordered: Bordered,
    ppcg: Ppcg,
    pub(crate) settings: Settings,
    pub(crate) h_values: Vec<f64>,
    pub(crate) cons: Vec<Vec<f64>>,
    g: Vec<f64>,
    d: Vec<f64>,
    residuals: Vec<f64>,
    nu: Vec<f64>,
    pub(crate) counts: Counts,
    last_shift: f64,
    pub(crate) factor_x: Vec<f64>,
    /// Whether the current factor is of the convexified Hessian.
    pub(crate) factor_convexified: bool,
    /// Offsets added to the constraint targets while they are approached by continuation
    /// (zero otherwise).
    pub(crate) target_offsets: Vec<f64>,
}

impl std::fmt::Debug for Minimizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Minimizer")
            .field("free", &self.assembly.n())
            .field("constraints", &self.cons.len())
            .field("hessian_nnz", &self.assembly.pattern.nnz())
            .field("factor", &self.factor)
            .finish()
    }
}

pub(crate) enum Failure {
    Restoration(f64, usize),
    Function(FunctionError),
    Tangled(String),
    NonFinite(&'static str),
}

impl Minimizer {
    /// Builds the workspace: free-coordinate map, Hessian pattern, symbolic factorisation.
    pub fn new(problem: &Problem, settings: Settings) -> Result<Self, MinimizeError> {
        settings.validate()?;
        let assembly = Assembly::new(problem)?;
        let n = assembly.n();
        let m = problem.constraints().len();
        if m >= n {
            return Err(MinimizeError::InvalidInput {
                field: "constraints",
                value: m.to_string(),
                expected: "fewer than the free coordinates",
            });
        }
        let factor =
            ShiftedCholesky::new(assembly.pattern.clone(), settings.par).map_err(|reason| {
                MinimizeError::BadFunction {
                    name: "Hessian pattern".into(),
                    reason,
                }
            })?;
        let nnz = assembly.pattern.nnz();
        Ok(Self {
            assembly,
            factor,
            bordered: Bordered::new(m, n),
            ppcg: Ppcg::new(m, n),
            settings,
            h_values: vec![0.0; nnz],
            cons: vec![vec![0.0; n]; m],
            g: vec![0.0; n],
            d: vec![0.0; n],
            residuals: vec![0.0; m],
            nu: vec![0.0; m],
            counts: Counts::default(),
            last_shift: 0.0,
            factor_x: Vec::new(),
            factor_convexified: false,
            target_offsets: vec![0.0; m],
        })
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Changes the settings (tolerances, budgets) between runs.
    pub fn set_settings(&mut self, settings: Settings) -> Result<(), MinimizeError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// Number of free coordinates.
    pub fn free_dim(&self) -> usize {
        self.assembly.n()
    }

    pub(crate) fn check_shape(&self, problem: &Problem, x: &[f64]) -> Result<(), MinimizeError> {
        if Shape::of(problem) != self.assembly.shape {
            return Err(MinimizeError::InvalidInput {
                field: "problem",
                value: format!("{problem:?}"),
                expected: "the structure this Minimizer was built for",
            });
        }
        if x.len() != problem.dim() {
            return Err(MinimizeError::InvalidInput {
                field: "x0 length",
                value: x.len().to_string(),
                expected: "equal to the problem dimension",
            });
        }
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "x0",
                value: v.to_string(),
                expected: "finite coordinates",
            });
        }
        Ok(())
    }

    fn energy(&mut self, problem: &Problem, x: &[f64]) -> Result<f64, FunctionError> {
        self.counts.energies += 1;
        problem.energy(x)
    }

    /// Energy noise level: a few ulps of the sum of |term|.
    fn energy_noise(problem: &Problem, x: &[f64]) -> Result<f64, FunctionError> {
        let s: f64 = problem
            .terms()
            .iter()
            .map(|t| Ok((t.weight * t.value(x)?).abs()))
            .sum::<Result<f64, FunctionError>>()?;
        Ok(100.0 * f64::EPSILON * s.max(f64::MIN_POSITIVE))
    }

    /// Projects `x` back onto the constraint set: x ← x − M⁻¹Cᵀ(C M⁻¹ Cᵀ)⁺ r, with
    /// fresh gradients each projection (Gauss–Newton, quadratically convergent),
    /// until every relative residual is below the tolerance.
    /// Projects `x` onto the constraints (the restoration of every iteration: Gauss–Newton
    /// steps x ← x − M⁻¹Cᵀ(CM⁻¹Cᵀ)⁺r in the step frames at `x`), returning the number of
    /// projections; on failure `x` holds the last projection.
    pub fn project_onto_constraints(
        &mut self,
        problem: &Problem,
        x: &mut [f64],
    ) -> Result<usize, MinimizeError> {
        self.check_shape(problem, x)?;
        self.assembly.update_frames(problem, x);
        let before = x.to_vec();
        match self.restore(problem, x) {
            Ok(projections) => Ok(projections),
            Err(f) => {
                let energy = problem.energy(&before)?;
                let last = self.state(&before, energy, 0, f64::INFINITY, f64::INFINITY, problem)?;
                Err(self.fail(f, 0, last))
            }
        }
    }

    /// c(x) − target − offset into `self.residuals` (the offsets of a continuation).
    fn shifted_residuals(&mut self, problem: &Problem, x: &[f64]) -> Result<(), FunctionError> {
        self.assembly
            .constraint_residuals(problem, x, &mut self.residuals)?;
        for (r, o) in self.residuals.iter_mut().zip(&self.target_offsets) {
            *r -= o;
        }
        Ok(())
    }

    pub(crate) fn restore(&mut self, problem: &Problem, x: &mut [f64]) -> Result<usize, Failure> {
        let m = problem.constraints().len();
        if m == 0 {
            return Ok(0);
        }
        let tol = self.settings.constraint_tolerance;
        let mut best = f64::INFINITY;
        for it in 0..=self.settings.max_restorations {
            self.shifted_residuals(problem, x)
                .map_err(Failure::Function)?;
            let rel = problem
                .constraints()
                .iter()
                .zip(&self.residuals)
                .map(|(c, r)| r.abs() / c.scale)
                .fold(0.0, f64::max);
            if !rel.is_finite() {
                return Err(Failure::NonFinite("constraint value"));
            }
            best = best.min(rel);
            if rel <= tol {
                return Ok(it);
            }
            if it == self.settings.max_restorations {
                break;
            }
            self.counts.gradients += 1;
            self.assembly
                .constraint_gradients(problem, x, &mut self.cons)
                .map_err(Failure::Function)?;
            // Minimum-norm correction in the norm of `restoration_metric` (see there).
            let ones;
            let metric: &[f64] = match self.settings.restoration_metric {
                RestorationMetric::Metric => &self.assembly.metric,
                RestorationMetric::Euclidean => {
                    ones = vec![1.0; self.assembly.n()];
                    &ones
                }
            };
            let mut a = DMatrix::zeros(m, m);
            for i in 0..m {
                for j in 0..=i {
                    let v: f64 = self.cons[i]
                        .iter()
                        .zip(&self.cons[j])
                        .zip(metric)
                        .map(|((a, b), w)| a * b / w)
                        .sum();
                    a[(i, j)] = v;
                    a[(j, i)] = v;
                }
            }
            let pinv = SymPinv::new(a, 1e-12);
            let mut mu = vec![0.0; m];
            pinv.solve(&self.residuals, &mut mu);
            let mut corr = vec![0.0; self.assembly.n()];
            for (k, c) in corr.iter_mut().enumerate() {
                let mut s = 0.0;
                for (row, mk) in self.cons.iter().zip(&mu) {
                    s += row[k] * mk;
                }
                *c = -s / metric[k];
            }
            self.assembly.axpy_full(x, 1.0, &corr);
        }
        Err(Failure::Restoration(best, self.settings.max_restorations))
    }

    /// Least-squares multipliers ν = −(C M⁻¹ Cᵀ)⁺ C M⁻¹ g and the projected gradient
    /// g + Cᵀν (written into `pg`).
    pub(crate) fn multipliers(&self, g: &[f64], nu: &mut [f64], pg: &mut [f64]) {
        let m = self.cons.len();
        let metric = &self.assembly.metric;
        let mut a = DMatrix::zeros(m, m);
        let mut b = vec![0.0; m];
        for i in 0..m {
            for j in 0..=i {
                let v: f64 = self.cons[i]
                    .iter()
                    .zip(&self.cons[j])
                    .zip(metric)
                    .map(|((a, b), w)| a * b / w)
                    .sum();
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
            b[i] = -self.cons[i]
                .iter()
                .zip(g)
                .zip(metric)
                .map(|((c, g), w)| c * g / w)
                .sum::<f64>();
        }
        SymPinv::new(a, 1e-12).solve(&b, nu);
        pg.copy_from_slice(g);
        for (row, &v) in self.cons.iter().zip(nu.iter()) {
            axpy(pg, v, row);
        }
    }

    /// Inertia control: the first shift δ of the sequence
    /// {δ\_last/4 (or 0), then ×10, …} — or, when `above` > 0 (the factor at shift
    /// `above` was numerically unreliable), of {max(10·above, floor), ×10, …} — for
    /// which H + δM has a Cholesky factor. Returns (δ, factorisations tried).
    pub(crate) fn factor_with_shift(&mut self, above: f64) -> Result<(f64, usize), (f64, String)> {
        let metric = &self.assembly.metric;
        let scale = (0..self.assembly.n())
            .map(|i| self.h_values[self.assembly.pattern.diag_slot(i)].abs() / metric[i])
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let floor = self.settings.min_relative_shift * scale;
        let mut shift = if above > 0.0 {
            (10.0 * above).max(floor)
        } else if self.last_shift / 4.0 >= floor {
            self.last_shift / 4.0
        } else {
            0.0
        };
        let mut tries = 0;
        let mut last_err = String::new();
        while tries < 40 {
            tries += 1;
            self.counts.factorizations += 1;
            match self.factor.factor(&self.h_values, metric, shift) {
                Ok(()) => {
                    self.last_shift = shift;
                    return Ok((shift, tries));
                }
                Err(e) => last_err = e,
            }
            shift = if shift == 0.0 { floor } else { shift * 10.0 };
            if shift > 1e8 * scale {
                break;
            }
        }
        Err((shift, last_err))
    }

    pub(crate) fn state(
        &self,
        x: &[f64],
        energy: f64,
        iteration: usize,
        step: f64,
        gradient: f64,
        problem: &Problem,
    ) -> Result<State, FunctionError> {
        Ok(State {
            x: x.to_vec(),
            energy,
            multipliers: self.nu.clone(),
            iteration,
            step,
            gradient,
            constraint_residual: problem.constraint_residual(x)?,
        })
    }

    pub(crate) fn fail(&self, f: Failure, iteration: usize, last: State) -> MinimizeError {
        let last = Box::new(last);
        match f {
            Failure::Restoration(residual, iterations) => MinimizeError::RestorationFailed {
                residual,
                iterations,
                tolerance: self.settings.constraint_tolerance,
                last,
            },
            Failure::Function(source) => MinimizeError::Function {
                source,
                iteration,
                last: Some(last),
            },
            Failure::Tangled(reason) => MinimizeError::Tangled {
                iteration,
                reason,
                last,
            },
            Failure::NonFinite(what) => MinimizeError::NonFinite {
                what,
                iteration,
                last,
            },
        }
    }

    /// Minimises from `x0` without reporting.
    pub fn minimize(&mut self, problem: &Problem, x0: &[f64]) -> Result<Outcome, MinimizeError> {
        self.minimize_with(problem, x0, &mut |_| {})
    }

    /// Minimises from `x0`, calling `observer` after every iteration.
    pub fn minimize_with(
        &mut self,
        problem: &Problem,
        x0: &[f64],
        observer: &mut dyn FnMut(&IterationRecord),
    ) -> Result<Outcome, MinimizeError> {
        self.check_shape(problem, x0)?;
        let start = Instant::now();
        // Every run starts afresh, so that the same input gives the same result.
        self.counts = Counts::default();
        self.last_shift = 0.0;
        self.factor_x.clear();
        let mut x = x0.to_vec();
        let initial = State {
            x: x.clone(),
            energy: problem.energy(&x)?,
            multipliers: vec![0.0; self.cons.len()],
            iteration: 0,
            step: f64::INFINITY,
            gradient: f64::INFINITY,
            constraint_residual: problem.constraint_residual(&x)?,
        };
        self.assembly.update_frames(problem, &x);
        // A projection that does not converge, or converges to a folded configuration.
        let projected = match self.restore(problem, &mut x) {
            Ok(_) => problem.check(&x).map_err(Failure::Tangled),
            Err(f) => Err(f),
        };
        if let Err(f) = projected {
            if !self.settings.target_continuation {
                return Err(self.fail(f, 0, initial));
            }
            x.copy_from_slice(x0);
            return self.minimize_by_continuation(problem, x, start, observer);
        }
        self.converge(problem, x, 0, Vec::new(), start, observer)
    }

    /// Newton runs from a feasible `x` with the saddle check and escapes.
    pub(crate) fn converge(
        &mut self,
        problem: &Problem,
        mut x: Vec<f64>,
        mut iteration: usize,
        mut history: Vec<IterationRecord>,
        start: Instant,
        observer: &mut dyn FnMut(&IterationRecord),
    ) -> Result<Outcome, MinimizeError> {
        let mut escapes = 0;
        loop {
            let state = self.run_newton(
                problem,
                &mut x,
                &mut iteration,
                &mut history,
                start,
                observer,
            )?;
            if !self.settings.saddle_check {
                return Ok(self.outcome(state, None, escapes, start, history));
            }
            let pairs =
                self.lowest_eigenpairs_at_factor(problem, &state.x, &state.multipliers, 1)?;
            let (lowest, vector) = pairs
                .into_iter()
                .next()
                .map(|(l, v)| (l, Some(v)))
                .unwrap_or((f64::INFINITY, None));
            let scale = state.multipliers.iter().fold(1.0f64, |s, v| s.max(v.abs()));
            if lowest >= -self.settings.saddle_tolerance * scale
                || escapes >= self.settings.max_saddle_escapes
                || vector.is_none()
            {
                let lowest = lowest.is_finite().then_some(lowest);
                return Ok(self.outcome(state, lowest, escapes, start, history));
            }
            // Saddle: step along the negative eigenvector (both signs), keep the lower.
            escapes += 1;
            let v = vector.expect("checked above");
            let vmax = norm_inf(&v).max(f64::MIN_POSITIVE);
            let mut best: Option<(f64, Vec<f64>)> = None;
            for sign in [1.0, -1.0] {
                let mut xt = state.x.clone();
                self.assembly
                    .axpy_full(&mut xt, sign * self.settings.saddle_step / vmax, &v);
                if self.restore(problem, &mut xt).is_err() || problem.check(&xt).is_err() {
                    continue;
                }
                // A point where some function cannot be evaluated is no escape.
                let Ok(e) = self.energy(problem, &xt) else {
                    continue;
                };
                if e.is_finite() && best.as_ref().is_none_or(|(b, _)| e < *b) {
                    best = Some((e, xt));
                }
            }
            let Some((e, xt)) = best else {
                let lowest = Some(lowest);
                return Ok(self.outcome(state, lowest, escapes, start, history));
            };
            x = xt;
            iteration += 1;
            let rec = IterationRecord {
                iteration,
                energy: e,
                newton_step: 0.0,
                step: self.settings.saddle_step,
                alpha: 1.0,
                gradient: state.gradient,
                constraint_residual: problem.constraint_residual(&x)?,
                shift: self.last_shift,
                factorizations: 0,
                cg_iterations: 0,
                negative_curvature: true,
                kind: StepKind::SaddleEscape,
                convexified: false,
                seconds: start.elapsed().as_secs_f64(),
            };
            observer(&rec);
            history.push(rec);
        }
    }

    fn outcome(
        &self,
        state: State,
        lowest: Option<f64>,
        escapes: usize,
        start: Instant,
        history: Vec<IterationRecord>,
    ) -> Outcome {
        Outcome {
            iterations: state.iteration,
            state,
            lowest_eigenvalue: lowest,
            saddle_escapes: escapes,
            seconds: start.elapsed().as_secs_f64(),
            history,
            counts: self.counts,
            factor_nnz: self.factor.factor_nnz(),
        }
    }

    /// Newton iterations from a feasible `x` until the step criterion holds.
    pub(crate) fn run_newton(
        &mut self,
        problem: &Problem,
        x: &mut Vec<f64>,
        iteration: &mut usize,
        history: &mut Vec<IterationRecord>,
        start: Instant,
        observer: &mut dyn FnMut(&IterationRecord),
    ) -> Result<State, MinimizeError> {
        let n = self.assembly.n();
        let mut pg = vec![0.0; n];
        let function_error = |source, iteration, last: Option<State>| MinimizeError::Function {
            source,
            iteration,
            last: last.map(Box::new),
        };
        let mut energy = self
            .energy(problem, x)
            .map_err(|e| function_error(e, *iteration, None))?;
        let mut last = self
            .state(x, energy, *iteration, f64::INFINITY, f64::INFINITY, problem)
            .map_err(|e| function_error(e, *iteration, None))?;
        if !energy.is_finite() {
            return Err(self.fail(Failure::NonFinite("energy"), *iteration, last));
        }
        let mut gradient_alpha: f64 = 1.0;
        let mut stalls = 0;
        let mut convexified = self.settings.hessian == HessianChoice::ConvexifiedUntilUnshifted;
        let c_slack: Vec<f64> = problem
            .constraints()
            .iter()
            .map(|c| c.scale * self.settings.constraint_tolerance)
            .collect();
        let mut g = std::mem::take(&mut self.g);
        let mut d = std::mem::take(&mut self.d);
        let newton = || -> Result<State, MinimizeError> {
            loop {
                if *iteration >= self.settings.max_iterations {
                    return Err(MinimizeError::NotConverged {
                        iterations: *iteration,
                        step: last.step,
                        gradient: last.gradient,
                        last: Box::new(last),
                    });
                }
                *iteration += 1;
                if self.settings.frame_updates == FrameUpdates::EveryIteration {
                    self.assembly.update_frames(problem, x);
                }
                // Gradient, constraint gradients, multipliers, projected gradient.
                self.counts.gradients += 1;
                let evaluated = self
                    .assembly
                    .energy_gradient(problem, x, &mut g)
                    .and_then(|()| {
                        self.assembly
                            .constraint_gradients(problem, x, &mut self.cons)
                    })
                    .and_then(|()| self.shifted_residuals(problem, x));
                if let Err(e) = evaluated {
                    return Err(self.fail(Failure::Function(e), *iteration, last));
                }
                if g.iter()
                    .chain(self.cons.iter().flatten())
                    .any(|v| !v.is_finite())
                {
                    return Err(self.fail(Failure::NonFinite("gradient"), *iteration, last));
                }
                let mut nu = std::mem::take(&mut self.nu);
                self.multipliers(&g, &mut nu, &mut pg);
                self.nu = nu;
                let gradient = norm_inf(&pg);
                // Hessian of the Lagrangian and inertia control.
                self.counts.hessians += 1;
                let nu = self.nu.clone();
                let mut hv = std::mem::take(&mut self.h_values);
                let filled =
                    self.assembly
                        .lagrangian_hessian(problem, x, &nu, convexified, &mut hv);
                self.h_values = hv;
                if let Err(e) = filled {
                    return Err(self.fail(Failure::Function(e), *iteration, last));
                }
                let step_convexified = convexified;
                if self.h_values.iter().any(|v| !v.is_finite()) {
                    return Err(self.fail(Failure::NonFinite("Hessian"), *iteration, last));
                }
                let mut kind = StepKind::Newton;
                let mut info = None;
                let mut shift = 0.0;
                let mut factorizations = 0;
                let mut above = 0.0;
                loop {
                    match self.factor_with_shift(above) {
                        Ok((s, tries)) => {
                            shift = s;
                            factorizations += tries;
                            self.factor_convexified = step_convexified;
                        }
                        Err((s, reason)) => {
                            kind = StepKind::Gradient;
                            if gradient_alpha == 0.0 {
                                return Err(MinimizeError::Factorization {
                                    iteration: *iteration,
                                    shift: s,
                                    reason,
                                    last: Box::new(last),
                                });
                            }
                            break;
                        }
                    }
                    self.factor_x = x.clone();
                    self.bordered.prepare(&mut self.factor, &self.cons);
                    self.counts.solves += self.cons.len();
                    let s = self.ppcg.step(
                        &self.assembly.pattern,
                        &self.h_values,
                        &mut self.factor,
                        &mut self.bordered,
                        &self.cons,
                        &g,
                        &self.residuals,
                        self.settings.max_cg_iterations,
                        self.settings.cg_tolerance,
                        1e-12 * (1.0 + norm_inf(x)),
                        &c_slack,
                        &mut d,
                    );
                    self.counts.solves += 2 + s.cg_iterations;
                    info = Some(s);
                    if s.reliable {
                        break;
                    }
                    // The factor was too close to singular along a constraint direction
                    // for the bordered solve (cancellation): raise the shift.
                    above = shift.max(f64::MIN_POSITIVE);
                }
                // Convex enough for the exact Hessian from the next iteration on.
                if step_convexified && kind == StepKind::Newton && shift == 0.0 {
                    convexified = false;
                }
                let newton_step = if kind == StepKind::Newton && d.iter().all(|v| v.is_finite()) {
                    norm_inf(&d)
                } else {
                    f64::NAN
                };
                // Converged: the paper's step criterion, and a small projected gradient, or one whose
                // first-order decrease along the step is below the energy's rounding noise (the
                // gradient of a stiff solid can stay above an absolute tolerance at a point where no
                // step can lower the energy measurably; the stiff cases at t/R = 1e-3).
                let noise = if newton_step.is_finite() {
                    match Self::energy_noise(problem, x) {
                        Ok(noise) => noise,
                        Err(e) => return Err(self.fail(Failure::Function(e), *iteration, last)),
                    }
                } else {
                    f64::NAN
                };
                let at_rounding_floor = newton_step.is_finite() && dot(&pg, &d).abs() <= noise;
                if newton_step <= self.settings.step_tolerance
                    && (gradient <= self.settings.gradient_tolerance || at_rounding_floor)
                {
                    // Converged: take the (tiny) final step and stop.
                    let mut xt = x.clone();
                    self.assembly.axpy_full(&mut xt, 1.0, &d);
                    if self.restore(problem, &mut xt).is_ok() && problem.check(&xt).is_ok() {
                        // Not taken where some function cannot be evaluated.
                        if let Ok(et) = self.energy(problem, &xt) {
                            if et.is_finite() && et <= energy + noise {
                                *x = xt;
                                energy = et;
                            }
                        }
                    }
                    let state =
                        self.state(x, energy, *iteration, newton_step, gradient, problem)?;
                    let rec = self.record(
                        &state,
                        newton_step,
                        newton_step,
                        1.0,
                        shift,
                        factorizations,
                        info,
                        kind,
                        step_convexified,
                        start,
                    );
                    observer(&rec);
                    history.push(rec);
                    return Ok(state);
                }
                // The energy's slope along d on the constraint manifold is the
                // Lagrangian's, pgᵀd (the constraint-correction part of d is restoration).
                if kind == StepKind::Newton && !(dot(&pg, &d) < 0.0) {
                    kind = StepKind::Gradient;
                }
                // Line search (Newton, else projected gradient).
                let mut accepted = None;
                if kind == StepKind::Newton {
                    accepted = self.line_search(problem, x, energy, &pg, &d, 1.0, true)?;
                    if accepted.is_none() {
                        kind = StepKind::Gradient;
                    }
                }
                if kind == StepKind::Gradient {
                    for (di, pgi) in d.iter_mut().zip(&pg) {
                        *di = -pgi;
                    }
                    for (di, w) in d.iter_mut().zip(&self.assembly.metric) {
                        *di /= w;
                    }
                    // After a failed gradient search, start the next one afresh (a zero start would
                    // "accept" a zero step forever).
                    let alpha0 = if gradient_alpha > 0.0 {
                        (gradient_alpha * 4.0).min(1e6)
                    } else {
                        1.0
                    };
                    accepted = self.line_search(problem, x, energy, &pg, &d, alpha0, false)?;
                    gradient_alpha = accepted
                        .as_ref()
                        .map_or(0.0, |a: &(f64, Vec<f64>, f64)| a.0);
                }
                let Some((alpha, xt, et)) = accepted else {
                    stalls += 1;
                    if stalls >= 2 {
                        return Err(MinimizeError::NotConverged {
                            iterations: *iteration,
                            step: newton_step,
                            gradient,
                            last: Box::new(last),
                        });
                    }
                    continue;
                };
                stalls = 0;
                let step = alpha * norm_inf(&d);
                *x = xt;
                energy = et;
                let state = self.state(x, energy, *iteration, newton_step, gradient, problem)?;
                let rec = self.record(
                    &state,
                    newton_step,
                    step,
                    alpha,
                    shift,
                    factorizations,
                    info,
                    kind,
                    step_convexified,
                    start,
                );
                observer(&rec);
                history.push(rec);
                last = state;
            }
        };
        let result = newton();
        self.g = g;
        self.d = d;
        result
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        state: &State,
        newton_step: f64,
        step: f64,
        alpha: f64,
        shift: f64,
        factorizations: usize,
        info: Option<crate::solver::kkt::StepInfo>,
        kind: StepKind,
        convexified: bool,
        start: Instant,
    ) -> IterationRecord {
        IterationRecord {
            iteration: state.iteration,
            energy: state.energy,
            newton_step,
            step,
            alpha,
            gradient: state.gradient,
            constraint_residual: state.constraint_residual,
            shift,
            factorizations,
            cg_iterations: info.map_or(0, |i| i.cg_iterations),
            negative_curvature: info.is_some_and(|i| i.negative_curvature),
            kind,
            convexified,
            seconds: start.elapsed().as_secs_f64(),
        }
    }

    /// Backtracking Armijo search on E over restored trial points x(α) = R(x + αd),
    /// with slope pgᵀd (projected gradient). With `tolerate_noise`, a decrease lost
    /// in the rounding noise of E is accepted (Newton steps at the noise floor).
    /// `Ok(None)` if no acceptable step was found.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn line_search(
        &mut self,
        problem: &Problem,
        x: &[f64],
        energy: f64,
        pg: &[f64],
        d: &[f64],
        alpha0: f64,
        tolerate_noise: bool,
    ) -> Result<Option<(f64, Vec<f64>, f64)>, MinimizeError> {
        let slope = dot(pg, d);
        if !(slope < 0.0 && alpha0 > 0.0) {
            return Ok(None);
        }
        let dmax = norm_inf(d);
        let mut alpha = alpha0.min(self.settings.max_step / dmax.max(f64::MIN_POSITIVE));
        let noise = if tolerate_noise {
            Self::energy_noise(problem, x)?
        } else {
            0.0
        };
        for _ in 0..=self.settings.max_backtracks {
            let mut xt = x.to_vec();
            self.assembly.axpy_full(&mut xt, alpha, d);
            let ok = self.restore(problem, &mut xt).is_ok() && problem.check(&xt).is_ok();
            if ok {
                // A trial point where some function cannot be evaluated is rejected.
                if let Ok(et) = self.energy(problem, &xt) {
                    if et.is_finite() && et <= energy + self.settings.armijo * alpha * slope + noise
                    {
                        return Ok(Some((alpha, xt, et)));
                    }
                }
            }
            alpha *= 0.5;
            if alpha * dmax < f64::EPSILON * norm_inf(x).max(1.0) {
                break;
            }
        }
        Ok(None)
    }
}
