//! The continuation stages of the protocol: the volume ramp, the stiffness ramp and the final
//! run, each a warm-started minimisation with retry rounds.

use std::time::Instant;

use crate::error::MinimizeError;
use crate::solver::{Minimizer, Outcome, Settings};
use crate::vesicle::{StepMode, VesicleProblem};

use super::{Progress, Protocol, Stage, StageRecord};

/// Continuation state shared by the stages.
pub(super) struct Continuation<'a> {
    pub(super) protocol: &'a Protocol,
    pub(super) problem: &'a mut VesicleProblem,
    pub(super) solver: &'a mut Minimizer,
    pub(super) x: Vec<f64>,
    pub(super) stages: Vec<StageRecord>,
    pub(super) iterations: usize,
    pub(super) converged_once: bool,
    /// Give up after this many stiffness stages that did not converge, instead of halving the
    /// increment until it is 1/64 of the full one (the first attempt of [`relax_composite`] with
    /// a convexified volume stage, which then runs again with the exact one).
    pub(super) failed_stage_budget: Option<usize>,
}

/// Failed stiffness stages after which the first attempt of [`relax_composite`] with a
/// convexified volume stage gives up (measured: on α = 3.5, φs = 0.02, v̄ = 0.995 the stuck ramp
/// fails ten stages; where one stage fails and its halved increment passes, as at α = 3.26,
/// φs = 0.034, v̄ = 0.995 at Y = 10⁶, giving up at the first failure would rerun the whole protocol).
pub(super) const CONVEXIFIED_FAILED_STAGE_BUDGET: usize = 2;

impl Continuation<'_> {
    /// One stage: set the value, warm start from `x` (re-averaged), keep x on success.
    ///
    /// A stage that does not converge within the round budget is re-averaged
    /// tangentially and restarted from its last state (Surface Evolver's `g n; V`
    /// cycle): this undoes the slow fluid-facet distortion that normal-only steps
    /// cannot repair.
    pub(super) fn stage(
        &mut self,
        stage: Stage,
        observer: &mut dyn FnMut(Progress),
    ) -> Result<Outcome, MinimizeError> {
        match stage {
            Stage::ReducedVolume(v) => self.problem.set_reduced_volume(v)?,
            Stage::YoungModulus(y) => self.problem.set_young_modulus(y)?,
            Stage::Final => {}
        }
        let t = Instant::now();
        let (rounds, averaging) = match stage {
            Stage::Final => (1, 0.0),
            _ => (self.protocol.rounds.max(1), self.protocol.averaging),
        };
        let mut x0 = self.x.clone();
        let mut its = 0;
        let mut round = 0;
        let settings = self.solver.settings().clone();
        if matches!(stage, Stage::ReducedVolume(_)) {
            self.solver.set_settings(Settings {
                hessian: self.protocol.volume_hessian,
                ..settings.clone()
            })?;
        }
        let result = loop {
            // Stiffness stages start from the converged mesh as it is (averaging
            // would change the discretisation and cost a full re-convergence); only
            // their retry rounds re-average.
            let first_young = round == 0 && matches!(stage, Stage::YoungModulus(_));
            if averaging > 0.0 && !first_young {
                self.problem.tangential_average(&mut x0, averaging);
            }
            let result = self
                .solver
                .minimize_with(&self.problem.problem, &x0, &mut |r| {
                    observer(Progress::Iteration(stage, r))
                });
            round += 1;
            match &result {
                Ok(out) => {
                    its += out.iterations;
                    break result;
                }
                Err(e) => {
                    let Some(last) = e.last_state() else {
                        break result;
                    };
                    its += last.iteration;
                    if round >= rounds || !matches!(e, MinimizeError::NotConverged { .. }) {
                        break result;
                    }
                    x0.clone_from(&last.x);
                }
            }
        };
        self.solver.set_settings(settings)?;
        let energy = match &result {
            Ok(out) => out.state.energy,
            Err(e) => e.last_state().map_or(f64::NAN, |s| s.energy),
        };
        self.iterations += its;
        let rec = StageRecord {
            stage,
            converged: result.is_ok(),
            iterations: its,
            seconds: t.elapsed().as_secs_f64(),
            energy_over_8pi_b: energy / (8.0 * std::f64::consts::PI),
        };
        observer(Progress::Stage(&rec));
        self.stages.push(rec);
        match &result {
            Ok(out) => {
                self.x.clone_from(&out.state.x);
                self.converged_once = true;
            }
            // Before any stage has converged there is no better warm start than the
            // last accepted state of this one: the retry continues from it instead of
            // from the start (measured: α = 3.5, φs = 0.08, v̄ = 0.985 descends from
            // E/8πB 1.27 to 1.03 in the first 200 iterations, and every retry from the
            // start threw that away).
            Err(e @ MinimizeError::NotConverged { .. }) if !self.converged_once => {
                if let Some(last) = e.last_state() {
                    self.x.clone_from(&last.x);
                }
            }
            Err(_) => {}
        }
        result
    }

    /// Adaptive ramp of v̄ from `from` to the protocol's target.
    pub(super) fn ramp_volume(
        &mut self,
        from: f64,
        observer: &mut dyn FnMut(Progress),
    ) -> Result<(), MinimizeError> {
        let target = self.protocol.reduced_volume;
        let mut reached = from;
        let mut dv = self.protocol.volume_step;
        while (reached - target).abs() > 1e-12 {
            let next = if target > reached {
                (reached + dv).min(target)
            } else {
                (reached - dv).max(target)
            };
            match self.stage(Stage::ReducedVolume(next), observer) {
                Ok(out) => {
                    reached = next;
                    if out.iterations <= 20 {
                        dv = (dv * 1.5).min(self.protocol.max_volume_step);
                    }
                }
                Err(e) => {
                    dv *= 0.5;
                    if dv < self.protocol.min_volume_step {
                        return Err(MinimizeError::ContinuationFailed {
                            stage: "reduced volume",
                            reached,
                            attempted: next,
                            source: Box::new(e),
                        });
                    }
                }
            }
        }
        self.problem.set_reduced_volume(target)
    }

    /// Adaptive ramp of Y from `from` to `to` in log-steps of ln(young_factor),
    /// halved on failure and grown by 1.5 after a success.
    pub(super) fn ramp_young(
        &mut self,
        from: f64,
        to: f64,
        observer: &mut dyn FnMut(Progress),
    ) -> Result<(), MinimizeError> {
        let full = self.protocol.young_factor.ln();
        let mut y = from;
        let mut log_step = full;
        let mut failed = 0;
        while y < to * (1.0 - 1e-12) {
            let next = (y * log_step.exp()).min(to);
            match self.stage(Stage::YoungModulus(next), observer) {
                Ok(_) => {
                    y = next;
                    log_step = (log_step * 1.5).min(full);
                }
                Err(e) => {
                    log_step *= 0.5;
                    failed += 1;
                    let out_of_budget = self.failed_stage_budget.is_some_and(|b| failed >= b);
                    if out_of_budget || log_step < full / 64.0 {
                        return Err(MinimizeError::ContinuationFailed {
                            stage: "Young modulus",
                            reached: y,
                            attempted: next,
                            source: Box::new(e),
                        });
                    }
                }
            }
        }
        self.problem.set_young_modulus(to)
    }

    /// The final run with the caller's settings (saddle check, 10⁻⁹ step).
    pub(super) fn finish(
        &mut self,
        observer: &mut dyn FnMut(Progress),
    ) -> Result<Outcome, MinimizeError> {
        let stage_settings = self.solver.settings().clone();
        self.solver.set_settings(self.protocol.settings.clone())?;
        let out = self.stage(Stage::Final, observer);
        self.solver.set_settings(stage_settings)?;
        out
    }
}

/// The full-space saddle check of a final state (the run's own for a full-space
/// step mode; None without a saddle check).
pub(super) fn full_space_check(
    problem: &VesicleProblem,
    settings: &Settings,
    outcome: &Outcome,
) -> Result<Option<f64>, MinimizeError> {
    if !settings.saddle_check {
        return Ok(None);
    }
    if problem.step_mode() == StepMode::NormalFluid {
        return Ok(outcome.lowest_eigenvalue);
    }
    problem.full_space_lowest_eigenvalue(&outcome.state.x, &outcome.state.multipliers)
}

pub(super) fn young_of(thickness_over_radius: f64) -> Result<f64, MinimizeError> {
    elastic::young_from_thickness(1.0, 1.0, thickness_over_radius).map_err(|e| {
        MinimizeError::InvalidInput {
            field: "thickness_over_radius",
            value: format!("{thickness_over_radius} ({e})"),
            expected: "finite and > 0",
        }
    })
}
