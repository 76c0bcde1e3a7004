//! Runs of the tension ensemble ([`crate::vesicle::tension_ensemble`]) on a composite vesicle: the cold
//! protocol (the v̄ ensemble at the held volume, then a continuation in tension) and warm starts
//! from a relaxed state of either ensemble on the same mesh (mesh continuation in tension).
//!
//! - Cold ([`relax_tension`]): [`relax_composite`] at v̄₀ (the protocol's [`Protocol`]: its
//!   mesh, start, stiffness ramp and polish) gives a minimum at the reference area A₀ and the
//!   held volume, with its own tension τ₀ ([`Relaxation::reduced_tension`]); from there τ goes
//!   to the target at full stiffness.
//! - Warm ([`relax_tension_from`]): the state of a relaxation at τ₁ (or of the v̄ ensemble)
//!   starts the run at τ₂ at full stiffness, without a stiffness ramp. If that fails, the cold
//!   protocol runs instead ([`TensionRelaxation::warm_start_fallback`] says why).
//! - The continuation in tension first tries the whole step; a failed step is halved (in ln τ̃
//!   when both ends are positive, else linearly) down to [`TensionProtocol::min_step_fraction`]
//!   of the interval, and grows again after a success. Intermediate steps use
//!   [`TensionProtocol::step_settings`], the last one [`Protocol::settings`] (10⁻⁹ step, saddle
//!   check).
//! - A mirror-reduced minimum that is a full-space saddle is run again in the full space
//!   ([`StepMode::NormalFluidSolidGauge`], saddle escapes, [`Protocol::polish_iterations`]) and
//!   the result kept if its G is lower.

use std::time::Instant;

use mesh::CompositeMesh;

use crate::error::MinimizeError;
use crate::solver::{IterationRecord, Minimizer, Outcome, Settings};
use crate::vesicle::protocol::{relax_composite, Progress, Protocol, Relaxation};
use crate::vesicle::tension_ensemble::{TensionProblem, TensionReport};
use crate::vesicle::StepMode;

/// A tension-ensemble run: the composite vesicle of `volume` at reduced tension τ̃.
#[derive(Debug, Clone)]
pub struct TensionProtocol {
    /// The v̄-ensemble protocol of the cold start: mesh, t/R, ν, final settings and polish
    /// budget; its `reduced_volume` is v̄₀, which fixes the held volume
    /// V = v̄₀ A₀^{3/2}/√(36π) ([`crate::held_volume`]).
    pub volume: Protocol,
    /// τ̃ = τR²/B (units of [`crate::vesicle::tension_ensemble`]).
    pub reduced_tension: f64,
    /// Settings of the intermediate steps of the continuation in tension (loose step, no saddle
    /// check).
    pub step_settings: Settings,
    /// Smallest step of the continuation, as a fraction of the whole interval, before it gives
    /// up; default 1/64.
    pub min_step_fraction: f64,
}

impl TensionProtocol {
    /// The run at reduced tension τ̃ holding the volume of `volume`'s v̄ at the reference area.
    ///
    /// ```
    /// let p = minimize::Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 600), 1e-3, 0.4, 0.99);
    /// let t = minimize::TensionProtocol::new(p, 30.0);
    /// assert_eq!(t.reduced_tension, 30.0);
    /// ```
    pub fn new(volume: Protocol, reduced_tension: f64) -> Self {
        let step_settings = Settings {
            saddle_check: false,
            ..volume.stage_settings.clone()
        };
        Self {
            volume,
            reduced_tension,
            step_settings,
            min_step_fraction: 1.0 / 64.0,
        }
    }

    fn validate(&self) -> Result<(), MinimizeError> {
        if !self.reduced_tension.is_finite() {
            return Err(MinimizeError::InvalidInput {
                field: "reduced_tension",
                value: self.reduced_tension.to_string(),
                expected: "a finite τR²/B",
            });
        }
        if !(self.min_step_fraction > 0.0 && self.min_step_fraction <= 1.0) {
            return Err(MinimizeError::InvalidInput {
                field: "min_step_fraction",
                value: self.min_step_fraction.to_string(),
                expected: "in (0, 1]",
            });
        }
        Ok(())
    }
}

/// What the observer of a tension run is told.
#[derive(Debug, Clone, Copy)]
pub enum TensionProgress<'a> {
    /// The cold start's v̄-ensemble protocol.
    Volume(Progress<'a>),
    /// An iteration of the run at this reduced tension.
    Iteration(f64, &'a IterationRecord),
    /// A step of the continuation in tension ended.
    Step(&'a TensionStep),
}

/// One step of the continuation in tension.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionStep {
    /// τ̃ of the step.
    pub reduced_tension: f64,
    /// Whether it converged (a failed step is retried with a smaller one).
    pub converged: bool,
    /// Newton iterations.
    pub iterations: usize,
    /// Wall time.
    pub seconds: f64,
}

/// Where a warm run starts: a converged state on the protocol's mesh.
#[derive(Debug, Clone, Copy)]
pub enum TensionStart<'a> {
    /// A state of the v̄ ensemble.
    Volume(&'a Relaxation),
    /// A state of the tension ensemble at another τ̃.
    Tension(&'a TensionRelaxation),
}

/// The relaxed vesicle at the protocol's tension.
#[derive(Debug)]
pub struct TensionRelaxation {
    /// The mesh (topology, solid reference).
    pub mesh: CompositeMesh,
    /// The problem at the final τ̃, Y and V.
    pub problem: TensionProblem,
    /// The final run's outcome.
    pub outcome: Outcome,
    /// τ̃, G/(8πB), E/(8πB), reached v̄, Δp R³/B of the converged state.
    pub report: TensionReport,
    /// The lowest constrained eigenvalue of G in the full space, when the saddle check ran.
    pub full_space_lowest_eigenvalue: Option<f64>,
    /// The Young modulus.
    pub young_modulus: f64,
    /// τ̃ where the continuation started (the cold start's tension, or the warm start's).
    pub start_reduced_tension: f64,
    /// The steps of the continuation in tension.
    pub steps: Vec<TensionStep>,
    /// Why a full-space run of a mirror-reduced saddle was not kept (failed or ended higher);
    /// `None` if there was none or it was kept.
    pub polish_rejected: Option<String>,
    /// Iterations: the cold start's v̄ protocol (if it ran), the tension steps and the polish.
    pub iterations: usize,
    /// Wall time of all of it (a failed warm start included).
    pub seconds: f64,
    /// Why the warm start was left for the cold protocol (the warm run's error); `None` if it
    /// was not (or the run was cold).
    pub warm_start_fallback: Option<String>,
}

/// Most re-runs of [`Relaxation::settle`].
pub const SETTLE_RUNS: usize = 4;

impl Relaxation {
    /// Re-converges the state from itself with `settings` (the saddle check skipped: the state
    /// is a checked minimum), so that the fluid's step frames are the normals at the state:
    /// re-runs until a run's Newton step is below a tenth of the step tolerance, at most
    /// [`SETTLE_RUNS`] times (measured on the case below: two re-runs, steps 9·10⁻¹⁰ then
    /// 5·10⁻¹²).
    ///
    /// A run minimises over the frames where it started; its converged state is stationary in
    /// those and only nearly so in the normals at the state. That difference moves E by 10⁻¹⁵
    /// but the fluid-area multiplier by about 10⁻⁶ relative (the fluid's tangential forces seen
    /// through slightly rotated normals; measured: α = 1, φs = 0.02, v̄ = 0.99, t/R = 10⁻³:
    /// −5.4118328 before, −5.4118389 after, and unchanged by a second re-run), and the tension
    /// ensemble turns a tension error δτ into δv̄ = δτ/(∂τ/∂v̄). After it,
    /// [`Relaxation::reduced_tension`] is the tension at which the state is a stationary point
    /// of the tension ensemble (measured: a first Newton step of 3·10⁻¹² instead of 3·10⁻⁷).
    pub fn settle(&mut self, settings: &Settings) -> Result<(), MinimizeError> {
        let settings = Settings {
            saddle_check: false,
            ..settings.clone()
        };
        let tolerance = 0.1 * settings.step_tolerance;
        let mut solver = Minimizer::new(&self.problem.problem, settings)?;
        for _ in 0..SETTLE_RUNS {
            let outcome = solver.minimize(&self.problem.problem, &self.outcome.state.x)?;
            self.iterations += outcome.iterations;
            let lowest = self.outcome.lowest_eigenvalue;
            self.outcome = Outcome {
                lowest_eigenvalue: lowest,
                ..outcome
            };
            if self.outcome.state.step < tolerance {
                break;
            }
        }
        self.report = self.problem.report(&self.outcome.state.x)?;
        Ok(())
    }
}

/// The cold protocol: [`relax_composite`] at v̄₀, then the continuation in tension to τ̃.
///
/// ```no_run
/// use minimize::{relax_tension, Protocol, TensionProtocol};
/// let p = Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 600), 1e-3, 0.4, 0.99);
/// let r = relax_tension(&TensionProtocol::new(p, 30.0), &mut |_| {}).unwrap();
/// println!("v = {}, G/8πB = {}", r.report.vesicle.reduced_volume, r.report.grand_energy_over_8pi_b);
/// ```
pub fn relax_tension(
    protocol: &TensionProtocol,
    observer: &mut dyn FnMut(TensionProgress),
) -> Result<TensionRelaxation, MinimizeError> {
    protocol.validate()?;
    let start = Instant::now();
    let relaxed = relax_composite(&protocol.volume, &mut |p| {
        observer(TensionProgress::Volume(p))
    })?;
    let mut out = relax_from(protocol, TensionStart::Volume(&relaxed), observer)?;
    out.iterations += relaxed.iterations;
    out.seconds = start.elapsed().as_secs_f64();
    Ok(out)
}

/// A warm run from `from`, a converged state on the protocol's mesh (the same
/// [`mesh::CompositeSpec`]), at full stiffness; the cold protocol if it fails
/// ([`TensionRelaxation::warm_start_fallback`]).
///
/// ```no_run
/// use minimize::{relax_tension, relax_tension_from, Protocol, TensionProtocol, TensionStart};
/// let p = Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 600), 1e-3, 0.4, 0.99);
/// let first = relax_tension(&TensionProtocol::new(p.clone(), 30.0), &mut |_| {}).unwrap();
/// let next = TensionProtocol::new(p, 100.0);
/// let r = relax_tension_from(&next, TensionStart::Tension(&first), &mut |_| {}).unwrap();
/// assert!(r.warm_start_fallback.is_none());
/// ```
pub fn relax_tension_from(
    protocol: &TensionProtocol,
    from: TensionStart,
    observer: &mut dyn FnMut(TensionProgress),
) -> Result<TensionRelaxation, MinimizeError> {
    protocol.validate()?;
    let start = Instant::now();
    let spec = match from {
        TensionStart::Volume(r) => &r.mesh.spec,
        TensionStart::Tension(r) => &r.mesh.spec,
    };
    if *spec != protocol.volume.spec {
        return Err(MinimizeError::InvalidInput {
            field: "warm start",
            value: format!("a state on the mesh of {spec:?}"),
            expected: "a state on the protocol's mesh (the same CompositeSpec)",
        });
    }
    match relax_from(protocol, from, observer) {
        Err(e) if !matches!(e, MinimizeError::InvalidInput { .. }) => {
            let mut cold = relax_tension(protocol, observer)?;
            cold.warm_start_fallback = Some(e.to_string());
            cold.seconds = start.elapsed().as_secs_f64();
            Ok(cold)
        }
        result => result,
    }
}

/// The continuation in tension from a converged state to the protocol's τ̃, then the
/// full-space check (and run, for a mirror-reduced saddle).
fn relax_from(
    protocol: &TensionProtocol,
    from: TensionStart,
    observer: &mut dyn FnMut(TensionProgress),
) -> Result<TensionRelaxation, MinimizeError> {
    let start = Instant::now();
    let (mesh, x, mut problem) = match from {
        TensionStart::Volume(r) => {
            let x = &r.outcome.state.x;
            let p = TensionProblem::from_volume_problem(&r.problem, x, r.reduced_tension()?)?;
            (r.mesh.clone(), x.clone(), p)
        }
        TensionStart::Tension(r) => {
            let x = &r.outcome.state.x;
            let p = r.problem.in_space(x, r.problem.step_mode())?;
            (r.mesh.clone(), x.clone(), p)
        }
    };
    let start_tension = problem.reduced_tension();
    problem.set_reference_reduced_volume(protocol.volume.reduced_volume)?;
    let target_young =
        elastic::young_from_thickness(1.0, 1.0, protocol.volume.thickness_over_radius).map_err(
            |e| MinimizeError::InvalidInput {
                field: "thickness_over_radius",
                value: format!("{} ({e})", protocol.volume.thickness_over_radius),
                expected: "finite and > 0",
            },
        )?;
    problem.set_young_modulus(target_young)?;
    let mut steps = Vec::new();
    let outcome = continue_in_tension(
        protocol,
        &mut problem,
        x,
        start_tension,
        &mut steps,
        observer,
    )?;
    let mut iterations = steps.iter().map(|s| s.iterations).sum();
    let (problem, outcome, lowest, polish_rejected) =
        check_full_space(protocol, problem, outcome, observer, &mut iterations)?;
    let report = problem.report(&outcome.state)?;
    Ok(TensionRelaxation {
        mesh,
        problem,
        outcome,
        report,
        full_space_lowest_eigenvalue: lowest,
        young_modulus: target_young,
        start_reduced_tension: start_tension,
        steps,
        polish_rejected,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
        warm_start_fallback: None,
    })
}

/// The reduced tension a fraction `f` of the way from `from` to `to`: geometric when both are
/// positive (tensions span decades), linear otherwise.
fn interpolate(from: f64, to: f64, f: f64) -> f64 {
    if f >= 1.0 {
        to
    } else if from > 0.0 && to > 0.0 {
        from * (to / from).powf(f)
    } else {
        from + f * (to - from)
    }
}

/// Adaptive steps in τ̃ from `from` to the protocol's target, each warm-started from the last
/// converged state; the outcome of the last (with the final settings).
fn continue_in_tension(
    protocol: &TensionProtocol,
    problem: &mut TensionProblem,
    mut x: Vec<f64>,
    from: f64,
    steps: &mut Vec<TensionStep>,
    observer: &mut dyn FnMut(TensionProgress),
) -> Result<Outcome, MinimizeError> {
    let target = protocol.reduced_tension;
    let mut solver = Minimizer::new(problem.problem(), protocol.volume.settings.clone())?;
    let mut reached = from;
    let mut fraction = 1.0f64;
    loop {
        let next = interpolate(reached, target, fraction);
        let last = fraction >= 1.0;
        let settings = if last {
            &protocol.volume.settings
        } else {
            &protocol.step_settings
        };
        solver.set_settings(settings.clone())?;
        problem.set_reduced_tension(next)?;
        let t = Instant::now();
        let result = solver.minimize_with(problem.problem(), &x, &mut |r| {
            observer(TensionProgress::Iteration(next, r))
        });
        let step = TensionStep {
            reduced_tension: next,
            converged: result.is_ok(),
            iterations: match &result {
                Ok(o) => o.iterations,
                Err(e) => e.last_state().map_or(0, |s| s.iteration),
            },
            seconds: t.elapsed().as_secs_f64(),
        };
        observer(TensionProgress::Step(&step));
        steps.push(step);
        match result {
            Ok(outcome) if last => return Ok(outcome),
            Ok(outcome) => {
                x = outcome.state.x;
                reached = next;
                // The rest of the interval from here: the same step is a larger fraction.
                fraction = (2.0 * fraction).min(1.0);
            }
            Err(e) => {
                fraction *= 0.5;
                if fraction < protocol.min_step_fraction
                    || matches!(e, MinimizeError::InvalidInput { .. })
                {
                    problem.set_reduced_tension(reached)?;
                    return Err(MinimizeError::ContinuationFailed {
                        stage: "reduced tension",
                        reached,
                        attempted: next,
                        source: Box::new(e),
                    });
                }
            }
        }
    }
}

/// The full-space saddle check of a mirror-reduced (or half-turn) final state, and a full-space
/// run from it if it is a saddle there, kept if G ends lower. Returns the problem and outcome
/// kept, the full-space lowest eigenvalue and why a full-space run was not kept.
fn check_full_space(
    protocol: &TensionProtocol,
    problem: TensionProblem,
    outcome: Outcome,
    observer: &mut dyn FnMut(TensionProgress),
    iterations: &mut usize,
) -> Result<(TensionProblem, Outcome, Option<f64>, Option<String>), MinimizeError> {
    let settings = &protocol.volume.settings;
    if !settings.saddle_check {
        return Ok((problem, outcome, None, None));
    }
    let full_modes = [StepMode::NormalFluid, StepMode::NormalFluidSolidGauge];
    if full_modes.contains(&problem.step_mode()) {
        let lowest = outcome.lowest_eigenvalue;
        return Ok((problem, outcome, lowest, None));
    }
    let lowest = problem.full_space_lowest_eigenvalue(&outcome.state)?;
    if !lowest.is_some_and(|l| l < 0.0) {
        return Ok((problem, outcome, lowest, None));
    }
    let full = problem.in_space(&outcome.state.x, StepMode::NormalFluidSolidGauge)?;
    let polish = Settings {
        max_iterations: protocol.volume.polish_iterations,
        ..settings.clone()
    };
    let tension = problem.reduced_tension();
    let result = Minimizer::new(full.problem(), polish).and_then(|mut solver| {
        solver.minimize_with(full.problem(), &outcome.state.x, &mut |r| {
            observer(TensionProgress::Iteration(tension, r))
        })
    });
    *iterations += match &result {
        Ok(o) => o.iterations,
        Err(e) => e.last_state().map_or(0, |s| s.iteration),
    };
    match result {
        Ok(polished) if polished.state.energy <= outcome.state.energy => {
            let lowest = polished.lowest_eigenvalue;
            Ok((full, polished, lowest, None))
        }
        Ok(polished) => {
            let why = format!("ended higher (G − τA_solid = {})", polished.state.energy);
            Ok((problem, outcome, lowest, Some(why)))
        }
        Err(e) => Ok((problem, outcome, lowest, Some(e.to_string()))),
    }
}
