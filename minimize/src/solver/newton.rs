//! One Newton run as a state and a step (the shape of argmin's solvers): [`NewtonState`]
//! holds what one iteration hands to the next, [`NewtonState::step`] does one iteration
//! (evaluation, factorisation with inertia control, direction, convergence test, acceptance)
//! and [`Minimizer::run_newton`] is the driver loop.

use std::time::Instant;

use super::dense::{dot, norm_inf};
use super::kkt::StepInfo;
use super::minimizer::{Failure, Minimizer};
use super::problem::Problem;
use super::records::{IterationRecord, State, StepKind};
use super::settings::{FrameUpdates, HessianChoice};
use crate::error::MinimizeError;

/// What one Newton iteration hands to the next.
pub(crate) struct NewtonState {
    /// Projected gradient ∇E + Cᵀν (reduced coordinates).
    pg: Vec<f64>,
    /// Energy gradient (reduced coordinates).
    g: Vec<f64>,
    /// Step direction (reduced coordinates).
    d: Vec<f64>,
    /// E at the current iterate.
    energy: f64,
    /// The last accepted state (kept by the errors).
    last: State,
    /// Step fraction of the last projected-gradient step (0 after a failed one).
    gradient_alpha: f64,
    /// Consecutive iterations without an acceptable step.
    stalls: usize,
    /// Whether the next Hessian is the convexified one ([`HessianChoice`]).
    convexified: bool,
    /// Constraint slack of the projected CG: scale · constraint tolerance.
    c_slack: Vec<f64>,
}

/// How an iteration ended.
pub(crate) enum StepOutcome {
    /// A step was taken (or none found, once): iterate again.
    Continue,
    /// The convergence criterion holds at this state.
    Converged(State),
}

/// The factorisation and direction of one iteration.
struct Direction {
    kind: StepKind,
    info: Option<StepInfo>,
    shift: f64,
    factorizations: usize,
    /// Whether the factored Hessian was the convexified one.
    convexified: bool,
}

/// Where the iterations are reported.
pub(crate) struct Reporter<'a> {
    history: &'a mut Vec<IterationRecord>,
    start: Instant,
    observer: &'a mut dyn FnMut(&IterationRecord),
}

impl Reporter<'_> {
    fn report(&mut self, rec: IterationRecord) {
        (self.observer)(&rec);
        self.history.push(rec);
    }
}

impl Minimizer {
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
        let mut state = NewtonState::new(self, problem, x, *iteration)?;
        let mut out = Reporter {
            history,
            start,
            observer,
        };
        let result = loop {
            match state.step(self, problem, x, iteration, &mut out) {
                Ok(StepOutcome::Continue) => {}
                Ok(StepOutcome::Converged(s)) => break Ok(s),
                Err(e) => break Err(e),
            }
        };
        state.release(self);
        result
    }
}

impl NewtonState {
    /// The state at the feasible start `x`; borrows the solver's gradient and step buffers
    /// until [`Self::release`].
    pub(crate) fn new(
        solver: &mut Minimizer,
        problem: &Problem,
        x: &[f64],
        iteration: usize,
    ) -> Result<Self, MinimizeError> {
        let function_error = |source| MinimizeError::Function {
            source,
            iteration,
            last: None,
        };
        let pg = vec![0.0; solver.assembly.n()];
        let energy = solver.energy(problem, x).map_err(function_error)?;
        let last = solver
            .state(x, energy, iteration, f64::INFINITY, f64::INFINITY, problem)
            .map_err(function_error)?;
        if !energy.is_finite() {
            return Err(solver.fail(Failure::NonFinite("energy"), iteration, last));
        }
        let convexified = solver.settings.hessian == HessianChoice::ConvexifiedUntilUnshifted;
        let c_slack = problem
            .constraints()
            .iter()
            .map(|c| c.scale * solver.settings.constraint_tolerance)
            .collect();
        Ok(Self {
            pg,
            g: std::mem::take(&mut solver.g),
            d: std::mem::take(&mut solver.d),
            energy,
            last,
            gradient_alpha: 1.0,
            stalls: 0,
            convexified,
            c_slack,
        })
    }

    /// Gives the buffers back to the solver.
    pub(crate) fn release(self, solver: &mut Minimizer) {
        solver.g = self.g;
        solver.d = self.d;
    }

    /// The last accepted state, for an error that ends the run.
    fn take_last(&mut self) -> Box<State> {
        let empty = State {
            x: Vec::new(),
            energy: f64::NAN,
            multipliers: Vec::new(),
            iteration: 0,
            step: f64::NAN,
            gradient: f64::NAN,
            constraint_residual: f64::NAN,
        };
        Box::new(std::mem::replace(&mut self.last, empty))
    }

    /// The error of a failure at `iteration`, with the last accepted state.
    fn fail(&mut self, solver: &Minimizer, f: Failure, iteration: usize) -> MinimizeError {
        solver.fail(f, iteration, *self.take_last())
    }

    /// One iteration from `x`: evaluation, direction, convergence test, acceptance.
    pub(crate) fn step(
        &mut self,
        solver: &mut Minimizer,
        problem: &Problem,
        x: &mut Vec<f64>,
        iteration: &mut usize,
        out: &mut Reporter<'_>,
    ) -> Result<StepOutcome, MinimizeError> {
        if *iteration >= solver.settings.max_iterations {
            return Err(MinimizeError::NotConverged {
                iterations: *iteration,
                step: self.last.step,
                gradient: self.last.gradient,
                last: self.take_last(),
            });
        }
        *iteration += 1;
        if solver.settings.frame_updates == FrameUpdates::EveryIteration {
            solver.assembly.update_frames(problem, x);
        }
        let gradient = self.evaluate(solver, problem, x, *iteration)?;
        let dir = self.direction(solver, x, *iteration)?;
        let newton_step = if dir.kind == StepKind::Newton && self.d.iter().all(|v| v.is_finite()) {
            norm_inf(&self.d)
        } else {
            f64::NAN
        };
        let converged = self.converged(
            solver,
            problem,
            x,
            *iteration,
            gradient,
            newton_step,
            &dir,
            out,
        )?;
        if let Some(state) = converged {
            return Ok(StepOutcome::Converged(state));
        }
        self.accept(
            solver,
            problem,
            x,
            *iteration,
            gradient,
            newton_step,
            dir,
            out,
        )
    }

    /// Gradient, constraint gradients, multipliers and projected gradient, then the Hessian of
    /// the Lagrangian; returns the projected gradient's infinity norm.
    fn evaluate(
        &mut self,
        solver: &mut Minimizer,
        problem: &Problem,
        x: &[f64],
        iteration: usize,
    ) -> Result<f64, MinimizeError> {
        solver.counts.gradients += 1;
        let evaluated = solver
            .assembly
            .energy_gradient(problem, x, &mut self.g)
            .and_then(|()| {
                solver
                    .assembly
                    .constraint_gradients(problem, x, &mut solver.cons)
            })
            .and_then(|()| solver.shifted_residuals(problem, x));
        if let Err(e) = evaluated {
            return Err(self.fail(solver, Failure::Function(e), iteration));
        }
        if self
            .g
            .iter()
            .chain(solver.cons.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(self.fail(solver, Failure::NonFinite("gradient"), iteration));
        }
        let mut nu = std::mem::take(&mut solver.nu);
        solver.multipliers(&self.g, &mut nu, &mut self.pg);
        solver.nu = nu;
        let gradient = norm_inf(&self.pg);
        // Hessian of the Lagrangian.
        solver.counts.hessians += 1;
        let nu = solver.nu.clone();
        let mut hv = std::mem::take(&mut solver.h_values);
        let filled = solver
            .assembly
            .lagrangian_hessian(problem, x, &nu, self.convexified, &mut hv);
        solver.h_values = hv;
        if let Err(e) = filled {
            return Err(self.fail(solver, Failure::Function(e), iteration));
        }
        if solver.h_values.iter().any(|v| !v.is_finite()) {
            return Err(self.fail(solver, Failure::NonFinite("Hessian"), iteration));
        }
        Ok(gradient)
    }

    /// Inertia control (the smallest shift with a Cholesky factor, raised while the bordered
    /// solve is unreliable) and the projected-CG Newton direction into `d`; a projected-gradient
    /// step where no shift factors.
    fn direction(
        &mut self,
        solver: &mut Minimizer,
        x: &[f64],
        iteration: usize,
    ) -> Result<Direction, MinimizeError> {
        let mut dir = Direction {
            kind: StepKind::Newton,
            info: None,
            shift: 0.0,
            factorizations: 0,
            convexified: self.convexified,
        };
        let mut above = 0.0;
        loop {
            match solver.factor_with_shift(above) {
                Ok((s, tries)) => {
                    dir.shift = s;
                    dir.factorizations += tries;
                    solver.factor_convexified = dir.convexified;
                }
                Err((s, reason)) => {
                    dir.kind = StepKind::Gradient;
                    if self.gradient_alpha == 0.0 {
                        return Err(MinimizeError::Factorization {
                            iteration,
                            shift: s,
                            reason,
                            last: self.take_last(),
                        });
                    }
                    break;
                }
            }
            solver.factor_x = x.to_vec();
            solver.bordered.prepare(&mut solver.factor, &solver.cons);
            solver.counts.solves += solver.cons.len();
            let s = solver.ppcg.step(
                &solver.assembly.pattern,
                &solver.h_values,
                &mut solver.factor,
                &mut solver.bordered,
                &solver.cons,
                &self.g,
                &solver.residuals,
                solver.settings.max_cg_iterations,
                solver.settings.cg_tolerance,
                1e-12 * (1.0 + norm_inf(x)),
                &self.c_slack,
                &mut self.d,
            );
            solver.counts.solves += 2 + s.cg_iterations;
            dir.info = Some(s);
            if s.reliable {
                break;
            }
            // The factor was too close to singular along a constraint direction
            // for the bordered solve (cancellation): raise the shift.
            above = dir.shift.max(f64::MIN_POSITIVE);
        }
        // Convex enough for the exact Hessian from the next iteration on.
        if dir.convexified && dir.kind == StepKind::Newton && dir.shift == 0.0 {
            self.convexified = false;
        }
        Ok(dir)
    }

    /// The convergence test: the paper's step criterion, and a small projected gradient, or
    /// one whose first-order decrease along the step is below the energy's rounding noise (the
    /// gradient of a stiff solid can stay above an absolute tolerance at a point where no step
    /// can lower the energy measurably; the stiff cases at t/R = 1e-3). When it holds, the
    /// (tiny) final step is taken and the state returned.
    #[allow(clippy::too_many_arguments)]
    fn converged(
        &mut self,
        solver: &mut Minimizer,
        problem: &Problem,
        x: &mut Vec<f64>,
        iteration: usize,
        gradient: f64,
        newton_step: f64,
        dir: &Direction,
        out: &mut Reporter<'_>,
    ) -> Result<Option<State>, MinimizeError> {
        let noise = if newton_step.is_finite() {
            match Minimizer::energy_noise(problem, x) {
                Ok(noise) => noise,
                Err(e) => return Err(self.fail(solver, Failure::Function(e), iteration)),
            }
        } else {
            f64::NAN
        };
        let at_rounding_floor = newton_step.is_finite() && dot(&self.pg, &self.d).abs() <= noise;
        let settings = &solver.settings;
        if !(newton_step <= settings.step_tolerance
            && (gradient <= settings.gradient_tolerance || at_rounding_floor))
        {
            return Ok(None);
        }
        let mut xt = x.clone();
        solver.assembly.axpy_full(&mut xt, 1.0, &self.d);
        if solver.restore(problem, &mut xt).is_ok() && problem.check(&xt).is_ok() {
            // Not taken where some function cannot be evaluated.
            if let Ok(et) = solver.energy(problem, &xt) {
                if et.is_finite() && et <= self.energy + noise {
                    *x = xt;
                    self.energy = et;
                }
            }
        }
        let state = solver.state(x, self.energy, iteration, newton_step, gradient, problem)?;
        let rec = solver.record(&state, newton_step, newton_step, 1.0, dir, out.start);
        out.report(rec);
        Ok(Some(state))
    }

    /// The step: an Armijo line search along the Newton direction, else along the projected
    /// gradient; two iterations in a row without an acceptable step end the run.
    #[allow(clippy::too_many_arguments)]
    fn accept(
        &mut self,
        solver: &mut Minimizer,
        problem: &Problem,
        x: &mut Vec<f64>,
        iteration: usize,
        gradient: f64,
        newton_step: f64,
        mut dir: Direction,
        out: &mut Reporter<'_>,
    ) -> Result<StepOutcome, MinimizeError> {
        // The energy's slope along d on the constraint manifold is the
        // Lagrangian's, pgᵀd (the constraint-correction part of d is restoration).
        if dir.kind == StepKind::Newton && !(dot(&self.pg, &self.d) < 0.0) {
            dir.kind = StepKind::Gradient;
        }
        let mut accepted = None;
        if dir.kind == StepKind::Newton {
            accepted = solver.line_search(problem, x, self.energy, &self.pg, &self.d, 1.0, true)?;
            if accepted.is_none() {
                dir.kind = StepKind::Gradient;
            }
        }
        if dir.kind == StepKind::Gradient {
            for (di, pgi) in self.d.iter_mut().zip(&self.pg) {
                *di = -pgi;
            }
            for (di, w) in self.d.iter_mut().zip(&solver.assembly.metric) {
                *di /= w;
            }
            // After a failed gradient search, start the next one afresh (a zero start would
            // "accept" a zero step forever).
            let alpha0 = if self.gradient_alpha > 0.0 {
                (self.gradient_alpha * 4.0).min(1e6)
            } else {
                1.0
            };
            accepted =
                solver.line_search(problem, x, self.energy, &self.pg, &self.d, alpha0, false)?;
            self.gradient_alpha = accepted.as_ref().map_or(0.0, |a| a.0);
        }
        let Some((alpha, xt, et)) = accepted else {
            self.stalls += 1;
            if self.stalls >= 2 {
                return Err(MinimizeError::NotConverged {
                    iterations: iteration,
                    step: newton_step,
                    gradient,
                    last: self.take_last(),
                });
            }
            return Ok(StepOutcome::Continue);
        };
        self.stalls = 0;
        let step = alpha * norm_inf(&self.d);
        *x = xt;
        self.energy = et;
        let state = solver.state(x, self.energy, iteration, newton_step, gradient, problem)?;
        let rec = solver.record(&state, newton_step, step, alpha, &dir, out.start);
        out.report(rec);
        self.last = state;
        Ok(StepOutcome::Continue)
    }
}

impl Minimizer {
    fn record(
        &self,
        state: &State,
        newton_step: f64,
        step: f64,
        alpha: f64,
        dir: &Direction,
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
            shift: dir.shift,
            factorizations: dir.factorizations,
            cg_iterations: dir.info.map_or(0, |i| i.cg_iterations),
            negative_curvature: dir.info.is_some_and(|i| i.negative_curvature),
            kind: dir.kind,
            convexified: dir.convexified,
            seconds: start.elapsed().as_secs_f64(),
        }
    }
}
