//! Continuation in the constraint targets: the start of a run that projection alone cannot
//! bring onto the constraints.
//!
//! Gauss–Newton restoration converges when the start is near the constraint set. A fluid
//! vesicle started as a v̄ ≈ 0.98 ellipsoid at a target v̄ = 0.8 is not: the minimum-norm
//! correction that lowers the volume at fixed area is a normal displacement a·H + b (the
//! area gradient is the mean curvature H), and repeated, it amplifies the mesh's
//! high-frequency curvature noise instead of converging (measured at 5120 facets: residual
//! 1.9·10⁻³ after 30 projections). Its energy, the bending energy, is what keeps a shape
//! smooth, so the targets are approached through minima: at targets
//! t(s) = c(x₀) + s (t − c(x₀)), s from 0 to 1, each step a restoration from the last
//! minimum (a small change, where projection converges) and a loosely converged Newton run,
//! the step in s doubled after a success and halved after a failure.

use std::time::Instant;

use crate::error::MinimizeError;
use crate::solver::dense::norm_inf;
use crate::solver::problem::Problem;
use crate::solver::{Failure, IterationRecord, Minimizer, Outcome, Settings};

/// Smallest continuation step in s before the approach gives up.
const MIN_STEP: f64 = 1.0 / 1024.0;
/// Newton iterations per continuation step.
const STEP_ITERATIONS: usize = 30;

impl Minimizer {
    /// The run from a start `x0` that projection could not bring onto the constraints: the
    /// approach ([`Self::approach_targets`]), then the usual converged run, which has the whole
    /// iteration budget after the approach's iterations.
    pub(crate) fn minimize_by_continuation(
        &mut self,
        problem: &Problem,
        mut x: Vec<f64>,
        start: Instant,
        observer: &mut dyn FnMut(&IterationRecord),
    ) -> Result<Outcome, MinimizeError> {
        let (mut iteration, mut history) = (0, Vec::new());
        self.approach_targets(
            problem,
            &mut x,
            &mut iteration,
            &mut history,
            start,
            observer,
        )?;
        let saved = self.settings.clone();
        self.settings.max_iterations = saved.max_iterations.saturating_add(iteration);
        let result = self.converge(problem, x, iteration, history, start, observer);
        self.settings = saved;
        result
    }

    /// Brings `x` (the start, infeasible) onto the constraints by continuation in the targets
    /// (module docs), reporting every Newton iteration to `observer`. On success `x` is
    /// feasible at the problem's own targets, the offsets are zero and the step frames are
    /// those of `x`. On failure the error is the last step's (a restoration that did not
    /// converge, or the Newton run's error) and `x` the last intermediate minimum.
    pub(crate) fn approach_targets(
        &mut self,
        problem: &Problem,
        x: &mut Vec<f64>,
        iteration: &mut usize,
        history: &mut Vec<IterationRecord>,
        start: Instant,
        observer: &mut dyn FnMut(&IterationRecord),
    ) -> Result<(), MinimizeError> {
        let gap = problem
            .constraints()
            .iter()
            .map(|c| Ok(c.value(x)? - c.target))
            .collect::<Result<Vec<f64>, crate::FunctionError>>()?;
        let outer = self.settings.clone();
        let result = self.approach(problem, x, &gap, iteration, history, start, observer);
        self.target_offsets.fill(0.0);
        self.settings = outer;
        self.assembly.update_frames(problem, x);
        result
    }

    /// The continuation of [`Self::approach_targets`] from targets offset by `gap`.
    #[allow(clippy::too_many_arguments)]
    fn approach(
        &mut self,
        problem: &Problem,
        x: &mut Vec<f64>,
        gap: &[f64],
        iteration: &mut usize,
        history: &mut Vec<IterationRecord>,
        start: Instant,
        observer: &mut dyn FnMut(&IterationRecord),
    ) -> Result<(), MinimizeError> {
        if gap.iter().any(|g| !g.is_finite()) {
            return Err(self.fail(
                Failure::NonFinite("constraint value"),
                0,
                self.at(problem, x, 0)?,
            ));
        }
        // A folded start stays folded whatever the targets.
        if let Err(source) = problem.check(x) {
            return Err(self.fail(Failure::Tangled(source), 0, self.at(problem, x, 0)?));
        }
        let outer = self.settings.clone();
        // Loose intermediate minima: the shape only has to stay smooth on the way.
        let stage = Settings {
            step_tolerance: outer.step_tolerance.max(1e-4 * norm_inf(x).max(1.0)),
            gradient_tolerance: f64::INFINITY,
            saddle_check: false,
            ..outer.clone()
        };
        let (mut s, mut ds) = (0.0f64, 0.5f64);
        let mut failure = None;
        while s < 1.0 {
            if ds < MIN_STEP {
                let failure = failure.unwrap_or(Failure::Restoration(f64::INFINITY, 0));
                return Err(self.fail(failure, *iteration, self.at(problem, x, *iteration)?));
            }
            let next = (s + ds).min(1.0);
            for (o, g) in self.target_offsets.iter_mut().zip(gap) {
                *o = (1.0 - next) * g;
            }
            let mut xt = x.clone();
            self.assembly.update_frames(problem, &xt);
            let restored = match self.restore(problem, &mut xt) {
                Ok(_) => problem.check(&xt).map_err(Failure::Tangled),
                Err(f) => Err(f),
            };
            if let Err(f) = restored {
                failure = Some(f);
                ds *= 0.5;
                continue;
            }
            self.settings = Settings {
                max_iterations: *iteration + STEP_ITERATIONS,
                ..stage.clone()
            };
            match self.run_newton(problem, &mut xt, iteration, history, start, observer) {
                Ok(state) => xt = state.x,
                Err(MinimizeError::NotConverged { last, .. }) => xt = last.x,
                Err(e) => {
                    if ds / 2.0 < MIN_STEP {
                        return Err(e);
                    }
                    // The next try restarts from `x` (the failed iterations stay in the history).
                    ds *= 0.5;
                    continue;
                }
            }
            *x = xt;
            s = next;
            ds = (2.0 * ds).min(1.0);
        }
        Ok(())
    }

    /// The state at `x` for an error report.
    fn at(
        &self,
        problem: &Problem,
        x: &[f64],
        iteration: usize,
    ) -> Result<crate::State, crate::FunctionError> {
        let energy = problem.energy(x)?;
        self.state(x, energy, iteration, f64::INFINITY, f64::INFINITY, problem)
    }
}
