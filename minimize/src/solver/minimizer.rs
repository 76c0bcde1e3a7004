//! The constrained Newton minimiser: feasible iterates (restoration after every
//! step), trial-Cholesky inertia control, a projected-CG Newton step, an Armijo line
//! search on the energy, and a projected-gradient fallback with automatic return
//! to Newton.

use std::time::Instant;

use nalgebra::DMatrix;

use super::records::{Counts, IterationRecord, Outcome, State, StepKind};
use super::settings::{RestorationMetric, Settings};
use crate::error::MinimizeError;
use crate::solver::assembly::{Assembly, Shape};
use crate::solver::dense::{axpy, dot, norm_inf, SymPinv};
use crate::solver::factor::ShiftedCholesky;
use crate::solver::function::FunctionError;
use crate::solver::kkt::{Bordered, Ppcg};
use crate::solver::problem::Problem;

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
    pub(crate) ppcg: Ppcg,
    pub(crate) settings: Settings,
    pub(crate) h_values: Vec<f64>,
    pub(crate) cons: Vec<Vec<f64>>,
    pub(crate) g: Vec<f64>,
    pub(crate) d: Vec<f64>,
    pub(crate) residuals: Vec<f64>,
    pub(crate) nu: Vec<f64>,
    pub(crate) counts: Counts,
    pub(crate) last_shift: f64,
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
    Tangled(FunctionError),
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

    pub(crate) fn energy(&mut self, problem: &Problem, x: &[f64]) -> Result<f64, FunctionError> {
        self.counts.energies += 1;
        problem.energy(x)
    }

    /// Energy noise level: a few ulps of the sum of |term|.
    pub(crate) fn energy_noise(problem: &Problem, x: &[f64]) -> Result<f64, FunctionError> {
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
    pub(crate) fn shifted_residuals(
        &mut self,
        problem: &Problem,
        x: &[f64],
    ) -> Result<(), FunctionError> {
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
            Failure::Tangled(source) => MinimizeError::Tangled {
                iteration,
                source,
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

    pub(crate) fn outcome(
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

    /// Backtracking Armijo search on E over restored trial points x(α) = R(x + αd),
    /// with slope pgᵀd (projected gradient). With `tolerate_noise`, a decrease lost
    /// in the rounding noise of E is accepted (Newton steps at the noise floor).
    /// `Ok(None)` if no acceptable step was found.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    pub(crate) fn line_search(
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
