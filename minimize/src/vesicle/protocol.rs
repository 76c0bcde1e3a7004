//! The whole relaxation protocol of a composite vesicle (SI section 4, step 5):
//! build the mesh, start from a shape at the target reduced volume, ramp the
//! stiffness Y = B/t² up to the target by factors of √10, and converge the final
//! state to the paper's 10⁻⁹ step with the saddle check.
//!
//! Why this order:
//! - the paper starts from the mesh as generated (flat top on a spherical cap,
//!   v̄ ≈ 0.77) and ramps v̄ up. Its 90° crease and the large shape change fold facets
//!   at petaled outlines (measured: α = 2.1, φs = 0.08, 10⁴ facets, stuck at
//!   v̄ = 0.7696). [`Start::TwoCaps`] (the default) re-embeds the same mesh on two
//!   spherical caps whose discrete v̄ is already the target
//!   ([`crate::vesicle::embedding::two_cap_embedding`]: the solid keeps its area and is only
//!   sheared by the equal-area map), so the volume ramp is empty and the first stage
//!   converges in about 45 Newton iterations at Y = 10⁴ (same case: 7 s).
//!   [`Start::FlatTop`] keeps the paper's start;
//! - at Y = 10² the strain cannot hold the solid triangles against the star_perp
//!   bending energy, which decreases by collapsing them (min angle → 0°, projected
//!   gradient → 10⁸): no convergence. At Y = 10⁴ it converges. So the first stage
//!   runs at [`Protocol::initial_young_modulus`] (10⁴, or the target if smaller);
//! - a volume ramp, when there is one, moves v̄ in adaptive steps (halved on
//!   failure, grown after an easy success), each warm-started from the last converged
//!   state after a tangential re-averaging of the fluid
//!   ([`VesicleProblem::tangential_average`]);
//! - Y then grows by [`Protocol::young_factor`] per stage at the target v̄,
//!   adaptively (the factor's logarithm is halved on failure). Measured on the case
//!   above at t/R = 10⁻⁴: eight stages, 403 iterations, 70 s, final step 2e-13.
//!
//! Intermediate stages use loose tolerances ([`Protocol::stage_settings`]); the last
//! run uses the caller's [`Settings`] (10⁻⁹ step, saddle check).

use std::time::Instant;

use mesh::{CompositeMesh, CompositeSpec};
use nalgebra::Vector3;

use crate::error::MinimizeError;
use crate::solver::{FrameUpdates, HessianChoice, IterationRecord, Minimizer, Outcome, Settings};
use crate::vesicle::{StepMode, VesicleProblem, VesicleReport};

/// Which continuation a stage belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stage {
    /// Volume ramp at the initial stiffness, to this reduced volume.
    ReducedVolume(f64),
    /// Stiffness ramp at the target reduced volume, to this Young modulus.
    YoungModulus(f64),
    /// The final run at the target Y and v̄ with the caller's settings.
    Final,
}

/// One finished (or failed and retried) stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageRecord {
    /// The stage.
    pub stage: Stage,
    /// Whether it converged (a failed stage is retried with a smaller increment).
    pub converged: bool,
    /// Iterations of this stage.
    pub iterations: usize,
    /// Wall time of this stage.
    pub seconds: f64,
    /// Energy / (8πB) at its end (the last accepted state if it failed).
    pub energy_over_8pi_b: f64,
}

/// What the observer is told.
#[derive(Debug, Clone, Copy)]
pub enum Progress<'a> {
    /// An iteration inside a stage.
    Iteration(Stage, &'a IterationRecord),
    /// A stage ended.
    Stage(&'a StageRecord),
    /// A setup step before the first iteration is starting (on a fine mesh each takes
    /// seconds to minutes: meshing, the start shape, the Hessian pattern and symbolic
    /// factorisation); what it does.
    Setup(&'static str),
}

/// Where the minimisation starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// The mesh as generated: flat top on a spherical cap (SI section 4, v̄ ≈ 0.77).
    FlatTop,
    /// The same mesh re-embedded on two spherical caps whose discrete v̄ is the target
    /// ([`crate::vesicle::embedding::two_cap_embedding`]); the default.
    TwoCaps,
}

/// The relaxation protocol for one composite vesicle.
#[derive(Debug, Clone)]
pub struct Protocol {
    /// The mesh to build (outline α, solid fraction φs, facets).
    pub spec: CompositeSpec,
    /// Reduced thickness t/R; Y = B/t² with B = R = 1 (paper: 10⁻⁴).
    pub thickness_over_radius: f64,
    /// Poisson ratio ν of the solid (paper: 0.4).
    pub poisson_ratio: f64,
    /// Target reduced volume v̄.
    pub reduced_volume: f64,
    /// Settings of the final run (the paper's 10⁻⁹ step by default).
    pub settings: Settings,
    /// Young modulus of the volume ramp (capped at the target); default 10⁴.
    pub initial_young_modulus: f64,
    /// Stiffness growth per stage; default √10.
    pub young_factor: f64,
    /// First v̄ increment of the volume ramp; default 0.02.
    pub volume_step: f64,
    /// Smallest v̄ increment before giving up; default 10⁻⁴.
    pub min_volume_step: f64,
    /// Largest v̄ increment; default 0.05.
    pub max_volume_step: f64,
    /// Fraction of tangential re-averaging of the fluid before each stage; default 0.5.
    pub averaging: f64,
    /// Settings of the intermediate stages (loose step, no saddle check; its
    /// `max_iterations` is the budget of one round).
    pub stage_settings: Settings,
    /// Rounds (re-average, restart) per stage before the increment is halved; default 5.
    pub rounds: usize,
    /// Starting shape; default [`Start::TwoCaps`].
    pub start: Start,
    /// Step mode: [`StepMode::NormalFluidMirrored`] by default (the composite mesh is
    /// mirror symmetric; a quarter of the unknowns, and no soft bending-direction
    /// mode at α = 1), [`StepMode::NormalFluid`] for the full space.
    pub step_mode: StepMode,
    /// Iteration budget of the full-space polish, which runs when a mirror-reduced minimum
    /// is a saddle of the full problem; default 1000. Measured on the timing row
    /// (α = 1, φs = 0.08, v̄ = 0.985, 2568 facets, t/R = 10⁻⁴): the polish descends along the
    /// soft bending-direction mode of the circular domain for 351 iterations, 1.8·10⁻⁴ below
    /// the symmetric state, to a full-space minimum; the final run's budget of 200 stopped it
    /// half way and kept the symmetric saddle.
    pub polish_iterations: usize,
    /// The Hessian of the volume stages (the shape relaxing at the lowest stiffness, from the
    /// start far from equilibrium); default [`HessianChoice::ConvexifiedUntilUnshifted`]. The
    /// stiffness stages and the final run use their settings' choice (exact by default). If the
    /// protocol fails with the convexified choice (it then gives up at the second stiffness stage
    /// that does not converge), [`relax_composite`] runs it again with the exact one
    /// ([`Relaxation::exact_fallback`]). Measured on the acceptance grid (16 points,
    /// t/R = 10⁻⁴, README): the same minima to 2.1·10⁻⁵ (one point reaches a minimum 8.7·10⁻⁵
    /// lower); α = 3.5, φs = 0.02, v̄ = 0.985 in 325 iterations instead of 840, α = 2.1,
    /// φs = 0.02, v̄ = 0.985 in 239 instead of 319; one point (α = 3.5, φs = 0.02, v̄ = 0.995)
    /// needs the fallback.
    pub volume_hessian: HessianChoice,
}

impl Protocol {
    /// The protocol with the defaults above for `spec`, t/R, ν and target v̄.
    pub fn new(
        spec: CompositeSpec,
        thickness_over_radius: f64,
        poisson_ratio: f64,
        reduced_volume: f64,
    ) -> Self {
        Self {
            spec,
            thickness_over_radius,
            poisson_ratio,
            reduced_volume,
            // The volume ramp is the protocol's own continuation in the targets.
            settings: Settings {
                target_continuation: false,
                ..Settings::default()
            },
            initial_young_modulus: 1e4,
            young_factor: 10f64.sqrt(),
            volume_step: 0.02,
            min_volume_step: 1e-4,
            max_volume_step: 0.05,
            averaging: 0.5,
            stage_settings: Settings {
                step_tolerance: 1e-6,
                gradient_tolerance: 1e-4,
                constraint_tolerance: 1e-12,
                saddle_check: false,
                max_iterations: 40,
                target_continuation: false,
                ..Settings::default()
            },
            rounds: 5,
            start: Start::TwoCaps,
            step_mode: StepMode::NormalFluidMirrored,
            polish_iterations: 1000,
            volume_hessian: HessianChoice::ConvexifiedUntilUnshifted,
        }
    }

    /// The same protocol from another start, with the frame updates that start needs:
    /// [`FrameUpdates::PerRun`] for [`Start::TwoCaps`] (the default: small shape
    /// changes, quadratic Newton on a fixed parametrisation) and
    /// [`FrameUpdates::EveryIteration`] for [`Start::FlatTop`] (the volume ramp carries
    /// the fluid normals through large rotations; measured: with per-run frames the
    /// flat-top ramp of `CompositeSpec::new(1.0, 0.08, 600)` sticks at v̄ = 0.768).
    ///
    /// ```
    /// use minimize::{FrameUpdates, Protocol, Start};
    /// let p = Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 600), 1e-3, 0.4, 0.79)
    ///     .with_start(Start::FlatTop);
    /// assert_eq!(p.settings.frame_updates, FrameUpdates::EveryIteration);
    /// ```
    pub fn with_start(mut self, start: Start) -> Self {
        let updates = match start {
            Start::FlatTop => FrameUpdates::EveryIteration,
            Start::TwoCaps => FrameUpdates::PerRun,
        };
        self.start = start;
        self.settings.frame_updates = updates;
        self.stage_settings.frame_updates = updates;
        self
    }

    fn validate(&self) -> Result<(), MinimizeError> {
        let checks: [(&'static str, f64, bool, &'static str); 8] = [
            (
                "thickness_over_radius",
                self.thickness_over_radius,
                self.thickness_over_radius > 0.0 && self.thickness_over_radius.is_finite(),
                "finite and > 0",
            ),
            (
                "poisson_ratio",
                self.poisson_ratio,
                self.poisson_ratio > -1.0 && self.poisson_ratio < 1.0,
                "in (-1, 1)",
            ),
            (
                "reduced_volume",
                self.reduced_volume,
                self.reduced_volume > 0.0 && self.reduced_volume <= 1.0,
                "in (0, 1]",
            ),
            (
                "initial_young_modulus",
                self.initial_young_modulus,
                self.initial_young_modulus > 0.0 && self.initial_young_modulus.is_finite(),
                "finite and > 0",
            ),
            (
                "young_factor",
                self.young_factor,
                self.young_factor > 1.0 && self.young_factor.is_finite(),
                "finite and > 1",
            ),
            (
                "volume_step",
                self.volume_step,
                self.volume_step >= self.min_volume_step
                    && self.volume_step <= self.max_volume_step,
                "in [min_volume_step, max_volume_step]",
            ),
            (
                "min_volume_step",
                self.min_volume_step,
                self.min_volume_step > 0.0,
                "> 0",
            ),
            (
                "averaging",
                self.averaging,
                (0.0..=1.0).contains(&self.averaging),
                "in [0, 1]",
            ),
        ];
        for (field, value, ok, expected) in checks {
            if !ok {
                return Err(MinimizeError::InvalidInput {
                    field,
                    value: value.to_string(),
                    expected,
                });
            }
        }
        if self.polish_iterations == 0 {
            return Err(MinimizeError::InvalidInput {
                field: "polish_iterations",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        Ok(())
    }
}

/// The relaxed vesicle.
#[derive(Debug)]
pub struct Relaxation {
    /// The mesh (topology, flat reference of the solid, outline).
    pub mesh: CompositeMesh,
    /// The problem at the current Y and v̄ (for reports, saddle checks, jiggles).
    pub problem: VesicleProblem,
    /// The final run's outcome (converged state, lowest eigenvalue in the step mode's
    /// space, history).
    pub outcome: Outcome,
    /// The lowest constrained eigenvalue in the full (unsymmetrised) space, when the
    /// saddle check ran. Negative only if the full-space polish of a mirror-reduced
    /// state failed or ended higher (then the state is a symmetric saddle).
    pub full_space_lowest_eigenvalue: Option<f64>,
    /// The full-space polish, if the mirror-reduced minimum was a full-space saddle.
    pub polish: Option<Polish>,
    /// Energies and geometry of the converged state.
    pub report: VesicleReport,
    /// The Young modulus of the converged state.
    pub young_modulus: f64,
    /// Every stage, in order.
    pub stages: Vec<StageRecord>,
    /// Iterations over all stages and the full-space polish.
    pub iterations: usize,
    /// Wall time over all stages and the polish (mesh included), and the failed first attempt if
    /// [`Self::exact_fallback`] is set.
    pub seconds: f64,
    /// Why the protocol was run a second time with the exact Hessian in the volume stages: the
    /// error of the first attempt, with [`Protocol::volume_hessian`] convexified (its stages went
    /// to the observer; [`Self::stages`] and [`Self::iterations`] are the second attempt's).
    /// `None` if the first attempt succeeded.
    pub exact_fallback: Option<Box<MinimizeError>>,
    /// Why a run of [`relax_composite_from`] left the carried coarse state and ran the protocol
    /// from its own start instead (the error of the continued run); `None` otherwise.
    pub continuation_fallback: Option<Box<MinimizeError>>,
    /// The run's workspace (factorisation, scatter maps) while it is kept; dropped
    /// before the full-space check so the two factorisations never coexist (peak
    /// memory), and rebuilt by [`Relaxation::stiffen`] if needed (every run starts
    /// afresh, so a rebuilt workspace gives the same result).
    solver: Option<Minimizer>,
}

/// What the full-space polish of a mirror-reduced state did ([`relax_composite`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Polish {
    /// E/(8πB) of the mirror-reduced state (a full-space saddle).
    pub mirrored_energy_over_8pi_b: f64,
    /// Its coordinates: the start of the polish, and what [`relax_composite_from`] carries to a
    /// finer mesh in the mirror-symmetric step mode (the polished state is not symmetric).
    pub mirrored_state: Vec<f64>,
    /// Its lowest eigenvalues: in the mirror-symmetric subspace (positive: a minimum there)
    /// and in the full space (negative: the saddle).
    pub mirrored_lowest_eigenvalues: (Option<f64>, f64),
    /// E/(8πB) where the polish converged, if it did.
    pub polished_energy_over_8pi_b: Option<f64>,
    /// Iterations of the polish (of a failed one: up to the failure).
    pub iterations: usize,
    /// Whether the half-turn-symmetric run ended at a full-space minimum, so that no
    /// full-space run was needed ([`StepMode::NormalFluidHalfTurn`]).
    pub half_turn: bool,
    /// Wall time of the polish (the full-space problem's setup included).
    pub seconds: f64,
    /// Why the polished state was not kept (the polish failed, or ended higher); `None` when
    /// it was.
    pub rejected: Option<String>,
}

/// Continuation state shared by the stages.
struct Continuation<'a> {
    protocol: &'a Protocol,
    problem: &'a mut VesicleProblem,
    solver: &'a mut Minimizer,
    x: Vec<f64>,
    stages: Vec<StageRecord>,
    iterations: usize,
    converged_once: bool,
    /// Give up after this many stiffness stages that did not converge, instead of halving the
    /// increment until it is 1/64 of the full one (the first attempt of [`relax_composite`] with
    /// a convexified volume stage, which then runs again with the exact one).
    failed_stage_budget: Option<usize>,
}

/// Failed stiffness stages after which the first attempt of [`relax_composite`] with a
/// convexified volume stage gives up (measured: on α = 3.5, φs = 0.02, v̄ = 0.995 the stuck ramp
/// fails ten stages; where one stage fails and its halved increment passes, as at α = 3.26,
/// φs = 0.034, v̄ = 0.995 at Y = 10⁶, giving up at the first failure would rerun the whole protocol).
const CONVEXIFIED_FAILED_STAGE_BUDGET: usize = 2;

impl Continuation<'_> {
    /// One stage: set the value, warm start from `x` (re-averaged), keep x on success.
    ///
    /// A stage that does not converge within the round budget is re-averaged
    /// tangentially and restarted from its last state (Surface Evolver's `g n; V`
    /// cycle): this undoes the slow fluid-facet distortion that normal-only steps
    /// cannot repair.
    fn stage(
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
    fn ramp_volume(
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
    fn ramp_young(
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
    fn finish(&mut self, observer: &mut dyn FnMut(Progress)) -> Result<Outcome, MinimizeError> {
        let stage_settings = self.solver.settings().clone();
        self.solver.set_settings(self.protocol.settings.clone())?;
        let out = self.stage(Stage::Final, observer);
        self.solver.set_settings(stage_settings)?;
        out
    }
}

/// The full-space saddle check of a final state (the run's own for a full-space
/// step mode; None without a saddle check).
fn full_space_check(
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

fn young_of(thickness_over_radius: f64) -> Result<f64, MinimizeError> {
    elastic::young_from_thickness(1.0, 1.0, thickness_over_radius).map_err(|e| {
        MinimizeError::InvalidInput {
            field: "thickness_over_radius",
            value: format!("{thickness_over_radius} ({e})"),
            expected: "finite and > 0",
        }
    })
}

/// Runs [`Protocol`]: mesh, volume ramp, stiffness ramp, final converged run.
///
/// ```no_run
/// use minimize::{relax_composite, Progress, Protocol};
/// let protocol = Protocol::new(mesh::CompositeSpec::new(1.0, 0.08, 600), 1e-3, 0.4, 0.99);
/// let r = relax_composite(&protocol, &mut |p| {
///     if let Progress::Stage(s) = p {
///         println!("{s:?}");
///     }
/// })
/// .unwrap();
/// assert!(r.outcome.state.step < 1e-9);
/// ```
pub fn relax_composite(
    protocol: &Protocol,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    protocol.validate()?;
    let start = Instant::now();
    observer(Progress::Setup("meshing"));
    let mesh = mesh::composite_vesicle(&protocol.spec).map_err(|e| MinimizeError::Mesh {
        reason: e.to_string(),
    })?;
    relax_mesh(protocol, mesh, None, None, start, observer)
}

/// Runs [`Protocol`] on its mesh from the relaxed state of another resolution of the same
/// vesicle (mesh continuation), instead of from [`Protocol::start`].
///
/// The coarse state is carried onto the new mesh by central projection of the generated
/// (flat-top) meshes onto each other and Phong-tessellated interpolation over the coarse facets
/// ([`mesh::transfer::transfer`] with [`mesh::transfer::Interpolation::Phong`]), made exactly
/// mirror symmetric (the average over the
/// mirror images, for the mirror-reduced [`StepMode::NormalFluidMirrored`]; the coarse
/// mirror-symmetric state is used where the coarse run was polished), and the protocol runs
/// from there: a volume stage at the target v̄ at the coarse relaxation's Young modulus
/// (capped at the protocol's target; [`Protocol::initial_young_modulus`] is not used), the
/// stiffness ramp if the target is stiffer, the final run, the full-space check and polish
/// (which, where the coarse state was itself polished in the half-turn subspace, also starts
/// from that polished minimum carried over and keeps the lower full-space minimum).
/// The far-from-equilibrium first stage of a fine mesh (the shape relaxing from the two-cap
/// start at its finest resolution) and the stiffness ramp are replaced by the coarse mesh's.
/// If the continued run fails, the protocol runs again from its own start
/// ([`Relaxation::continuation_fallback`] says why).
///
/// Measured (t/R = 10⁻⁴, `CompositeSpec` target 2500 refined by s = 2): α = 1, φs = 0.08,
/// v̄ = 0.985 (27456 facets) in 52 iterations and 9 s after the 5 s coarse run, against 2345
/// iterations and 548 s from the two-cap start (a mirror-symmetric saddle whose polish crept for
/// 2000 iterations); α = 3.5, φs = 0.02, v̄ = 0.985 (48792 facets) in 60 iterations and 51 s
/// after the 28 s coarse run, against 1185 and 585 s (332 and 207 s when the continued run
/// started at Y = 10⁴ and ramped the stiffness again).
///
/// The coarse relaxation must be of the same outline and solid fraction (the two generated
/// meshes then triangulate the same flat-top sphere); an error otherwise.
///
/// ```no_run
/// use minimize::{relax_composite, relax_composite_from, Protocol};
/// let spec = mesh::CompositeSpec::new(1.0, 0.08, 600);
/// let coarse = relax_composite(&Protocol::new(spec.clone(), 1e-3, 0.4, 0.99), &mut |_| {}).unwrap();
/// let fine = Protocol::new(spec.uniformly_refined(2.0).unwrap(), 1e-3, 0.4, 0.99);
/// let r = relax_composite_from(&fine, &coarse, &mut |_| {}).unwrap();
/// assert!(r.outcome.state.step < 1e-9);
/// ```
pub fn relax_composite_from(
    protocol: &Protocol,
    coarse: &Relaxation,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    protocol.validate()?;
    let (a, b) = (&protocol.spec, &coarse.mesh.spec);
    if a.alpha != b.alpha || a.phi_s != b.phi_s {
        return Err(MinimizeError::InvalidInput {
            field: "coarse relaxation",
            value: format!(
                "alpha = {}, phi_s = {} (the protocol's: alpha = {}, phi_s = {})",
                b.alpha, b.phi_s, a.alpha, a.phi_s
            ),
            expected: "a relaxation of the same outline and solid fraction",
        });
    }
    let start = Instant::now();
    observer(Progress::Setup("meshing"));
    let mesh = mesh::composite_vesicle(&protocol.spec).map_err(|e| MinimizeError::Mesh {
        reason: e.to_string(),
    })?;
    observer(Progress::Setup("carrying the coarse state onto the mesh"));
    // The mirror-symmetric state where the fine run is mirror-reduced: a polished coarse state
    // breaks the symmetry, and its average over the mirror images is no relaxed shape (measured:
    // α = 1.4, φs = 0.08, v̄ = 0.99, 3648 → 7464 facets, t/R = 1e-3: first iterate at E/8πB 1.34
    // from the polished state's average, against a minimum of 1.043).
    let mirrored = protocol.step_mode == StepMode::NormalFluidMirrored;
    let coarse_x = match &coarse.polish {
        Some(p) if mirrored => &p.mirrored_state,
        _ => &coarse.outcome.state.x,
    };
    // A coarse state (flat coordinates) carried onto this mesh's generated positions.
    let carry = |x: &[f64]| {
        let state: Vec<Vector3<f64>> = x
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect();
        mesh::transfer::transfer(
            &coarse.mesh.surface,
            &state,
            mesh.surface.positions(),
            mesh::transfer::Interpolation::Phong,
        )
        .map_err(|e| MinimizeError::Mesh {
            reason: e.to_string(),
        })
    };
    let mut positions = carry(coarse_x)?;
    // Where the coarse mirror-symmetric state was polished to a lower full-space minimum, the
    // fine run's polish also starts from that minimum carried over (half-turn symmetric, like
    // the polished state) and keeps the lower of the two ([`polish_saddle`]).
    let mut carried_polish = None;
    if mirrored {
        let symmetry =
            crate::vesicle::MirrorSymmetry::detect(mesh.surface.positions(), MIRROR_TOLERANCE)?;
        symmetry.symmetrize(&mut positions);
        let polished_half_turn = coarse
            .polish
            .as_ref()
            .is_some_and(|p| p.rejected.is_none() && p.half_turn);
        if polished_half_turn {
            let mut carried = carry(&coarse.outcome.state.x)?;
            symmetry.symmetrize_half_turn(&mut carried);
            carried_polish = Some(
                carried
                    .iter()
                    .flat_map(|v| [v.x, v.y, v.z])
                    .collect::<Vec<f64>>(),
            );
        }
    }
    // The coarse state is relaxed at its Young modulus: start there (capped at the target), not
    // at the soft start of a fresh run, whose volume stage would first unbend the solid.
    let continued = Protocol {
        initial_young_modulus: coarse.young_modulus,
        ..protocol.clone()
    };
    match relax_mesh(
        &continued,
        mesh.clone(),
        Some(&positions),
        carried_polish.as_deref(),
        start,
        observer,
    ) {
        Err(e)
            if !matches!(
                e,
                MinimizeError::InvalidInput { .. } | MinimizeError::Mesh { .. }
            ) =>
        {
            let mut fresh = relax_mesh(protocol, mesh, None, None, start, observer)?;
            fresh.continuation_fallback = Some(Box::new(e));
            Ok(fresh)
        }
        result => result,
    }
}

/// Distance within which generated vertices are each other's mirror images.
const MIRROR_TOLERANCE: f64 = 1e-9;

/// [`relax_composite`] on a generated mesh, from `positions` if given (else
/// [`Protocol::start`]); `start` is when the caller began (the reported wall time).
fn relax_mesh(
    protocol: &Protocol,
    mesh: CompositeMesh,
    positions: Option<&[Vector3<f64>]>,
    carried_polish: Option<&[f64]>,
    start: Instant,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    let mut best = match relax_on(protocol, mesh.clone(), positions, observer) {
        // The convexified volume stage ends in a slightly different state than the exact one
        // (a nearby minimum of the stage); where the stiffness ramp cannot advance from it
        // (measured: one point of the acceptance grid, α = 3.5, φs = 0.02, v̄ = 0.995, whose ramp then
        // sticks at Y ≈ 4.5·10⁷), the first attempt gives up at its second stiffness stage that
        // does not converge and the protocol runs again with the exact volume stage, which halves
        // its stiffness increments on failure as before.
        Err(e)
            if protocol.volume_hessian != HessianChoice::Exact
                && !matches!(
                    e,
                    MinimizeError::InvalidInput { .. } | MinimizeError::Mesh { .. }
                ) =>
        {
            let exact = Protocol {
                volume_hessian: HessianChoice::Exact,
                ..protocol.clone()
            };
            let mut second = relax_on(&exact, mesh, positions, observer)?;
            second.exact_fallback = Some(Box::new(e));
            second
        }
        result => result?,
    };
    // A mirror-reduced minimum is a critical point of the full problem. When the
    // full-space check finds a negative direction (the minimum breaks the mirror
    // symmetry), the state is polished in the full space with saddle escapes and
    // kept if that converges lower.
    if let Some(saddle) = best.full_space_lowest_eigenvalue.filter(|l| *l < 0.0) {
        let t0 = Instant::now();
        let mut polish = Polish {
            mirrored_energy_over_8pi_b: best.report.energy_over_8pi_b,
            mirrored_state: best.outcome.state.x.clone(),
            mirrored_lowest_eigenvalues: (best.outcome.lowest_eigenvalue, saddle),
            polished_energy_over_8pi_b: None,
            iterations: 0,
            seconds: 0.0,
            half_turn: false,
            rejected: None,
        };
        let mut iterations = 0;
        let result = polish_saddle(protocol, &best, carried_polish, observer, &mut iterations);
        polish.iterations = iterations;
        best.iterations += iterations;
        match result {
            Ok((problem, outcome, lowest, half_turn)) => {
                let report = problem.report(&outcome.state.x)?;
                polish.polished_energy_over_8pi_b = Some(report.energy_over_8pi_b);
                polish.half_turn = half_turn;
                if outcome.state.energy <= best.outcome.state.energy {
                    best.full_space_lowest_eigenvalue = lowest;
                    best.report = report;
                    best.problem = problem;
                    best.outcome = outcome;
                } else {
                    polish.rejected = Some(format!(
                        "ended higher, at E/8πB = {}",
                        report.energy_over_8pi_b
                    ));
                }
            }
            Err(e) => polish.rejected = Some(e.to_string()),
        }
        polish.seconds = t0.elapsed().as_secs_f64();
        best.polish = Some(polish);
    }
    best.seconds = start.elapsed().as_secs_f64();
    Ok(best)
}

/// The final run again from a mirror-reduced state that is a full-space saddle, with the
/// caller's settings (saddle escapes included) and the polish budget: first in the half-turn
/// subspace ([`StepMode::NormalFluidHalfTurn`], half the unknowns of the full space); if that
/// ends at a full-space saddle too, or fails, in the full space (normal-only fluid steps, no
/// symmetry). Returns the problem, the outcome, its full-space lowest eigenvalue and whether
/// the half-turn run sufficed; `iterations` counts every polish iteration, of failed runs
/// too. The workspaces are dropped on return (peak memory; `Relaxation::stiffen` rebuilds
/// one).
fn polish_saddle(
    protocol: &Protocol,
    relaxed: &Relaxation,
    carried: Option<&[f64]>,
    observer: &mut dyn FnMut(Progress),
    iterations: &mut usize,
) -> Result<(VesicleProblem, Outcome, Option<f64>, bool), MinimizeError> {
    let mut run = |problem: &VesicleProblem, x: &[f64], iterations: &mut usize| {
        let settings = Settings {
            max_iterations: protocol.polish_iterations,
            ..protocol.settings.clone()
        };
        let mut solver = Minimizer::new(&problem.problem, settings)?;
        let result = solver.minimize_with(&problem.problem, x, &mut |r| {
            observer(Progress::Iteration(Stage::Final, r))
        });
        *iterations += match &result {
            Ok(o) => o.iterations,
            Err(e) => e.last_state().map_or(0, |s| s.iteration),
        };
        result
    };
    // One problem besides the mirror-reduced one at a time (peak memory): the half-turn problem
    // is dropped before the full-space check, and rebuilt (cheap) if its state is kept.
    let full_space_lowest = |s: &crate::State| {
        if protocol.settings.saddle_check {
            relaxed
                .problem
                .full_space_lowest_eigenvalue(&s.x, &s.multipliers)
        } else {
            Ok(None)
        }
    };
    // A polished coarse minimum carried to this mesh (mesh continuation): the half-turn run from
    // it, if it ends at a full-space minimum below the symmetric state, is a candidate beside
    // the polish of the symmetric state below; the lower full-space minimum is kept (measured:
    // on a rugged landscape, α = 1, φs = 0.08, v̄ = 0.995, either can be the lower one).
    let mut candidate = None;
    if let Some(c) = carried {
        let result = relaxed
            .problem
            .half_turn_space(c)
            .and_then(|half| run(&half, c, iterations));
        if let Ok(outcome) = result {
            if outcome.state.energy <= relaxed.outcome.state.energy {
                let lowest = full_space_lowest(&outcome.state)?;
                if !lowest.is_some_and(|l| l < 0.0) {
                    candidate = Some((outcome, lowest));
                }
            }
        }
    }
    let standard = (|| {
        let x = &relaxed.outcome.state.x;
        // A mesh without the half turn goes to the full space directly.
        let result = relaxed
            .problem
            .half_turn_space(x)
            .and_then(|half| run(&half, x, iterations));
        let mut start = None;
        if let Ok(outcome) = result {
            if outcome.state.energy <= relaxed.outcome.state.energy {
                let s = &outcome.state;
                let lowest = full_space_lowest(s)?;
                if !lowest.is_some_and(|l| l < 0.0) {
                    let half = relaxed.problem.half_turn_space(&s.x)?;
                    return Ok((half, outcome, lowest, true));
                }
                start = Some(outcome.state.x);
            }
        }
        let x = start.unwrap_or_else(|| x.clone());
        let full = relaxed.problem.full_space(&x)?;
        let outcome = run(&full, &x, iterations)?;
        let lowest = outcome.lowest_eigenvalue;
        Ok((full, outcome, lowest, false))
    })();
    match (candidate, standard) {
        (Some((outcome, lowest)), standard) => {
            let better = standard.as_ref().is_ok_and(|(_, o, l, _)| {
                o.state.energy < outcome.state.energy && !l.is_some_and(|l| l < 0.0)
            });
            if better {
                standard
            } else {
                let half = relaxed.problem.half_turn_space(&outcome.state.x)?;
                Ok((half, outcome, lowest, true))
            }
        }
        (None, standard) => standard,
    }
}

/// One run of the protocol on `mesh` (mirror planes of the symmetric step mode: x = 0
/// and y = 0).
fn relax_on(
    protocol: &Protocol,
    mesh: CompositeMesh,
    positions: Option<&[Vector3<f64>]>,
    observer: &mut dyn FnMut(Progress),
) -> Result<Relaxation, MinimizeError> {
    let start = Instant::now();
    let young = young_of(protocol.thickness_over_radius)?;
    let y0 = protocol.initial_young_modulus.min(young);
    let params = elastic::Parameters {
        young_modulus: y0,
        poisson_ratio: protocol.poisson_ratio,
        ..elastic::Parameters::default()
    };
    observer(Progress::Setup("start shape"));
    let positions = match (positions, protocol.start) {
        (Some(p), _) => p.to_vec(),
        (None, Start::FlatTop) => mesh.surface.positions().to_vec(),
        (None, Start::TwoCaps) => {
            crate::vesicle::embedding::two_cap_embedding(&mesh, protocol.reduced_volume)
        }
    };
    let mut surface = mesh.surface.clone();
    surface
        .set_positions(&positions)
        .map_err(|e| MinimizeError::Mesh {
            reason: e.to_string(),
        })?;
    let v0 = surface.reduced_volume();
    observer(Progress::Setup("energy terms and constraints"));
    let mut problem = VesicleProblem::with_step_mode(
        &surface,
        &mesh.reference_positions,
        &params,
        v0.min(1.0),
        protocol.step_mode,
    )?;
    // The areas of the generated mesh define the problem (φs exact, A = 4π).
    let fluid_area = mesh.surface.region_area(mesh::Region::Fluid);
    problem.set_fluid_area(fluid_area, v0.min(1.0))?;
    observer(Progress::Setup(
        "Hessian pattern and symbolic factorisation",
    ));
    let mut solver = Minimizer::new(&problem.problem, protocol.stage_settings.clone())?;
    let x = problem.initial_coordinates();
    let mut c = Continuation {
        protocol,
        problem: &mut problem,
        solver: &mut solver,
        x,
        stages: Vec::new(),
        iterations: 0,
        converged_once: false,
        failed_stage_budget: (protocol.volume_hessian != HessianChoice::Exact)
            .then_some(CONVEXIFIED_FAILED_STAGE_BUDGET),
    };
    c.ramp_volume(v0, observer)?;
    c.ramp_young(y0, young, observer)?;
    let outcome = c.finish(observer)?;
    let (stages, iterations) = (c.stages, c.iterations);
    let report = problem.report(&outcome.state.x)?;
    // Free the mirror-reduced factorisation before the full-space one is built.
    drop(solver);
    let full_space_lowest_eigenvalue = full_space_check(&problem, &protocol.settings, &outcome)?;
    Ok(Relaxation {
        mesh,
        problem,
        outcome,
        full_space_lowest_eigenvalue,
        polish: None,
        report,
        young_modulus: young,
        stages,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
        exact_fallback: None,
        continuation_fallback: None,
        solver: None,
    })
}

/// The fluid tension of a converged state as the Legendre transform of its own branch
/// of minima: τ = −∂E/∂A\_fluid at fixed V and A\_solid by central differences of
/// re-converged energies at A\_fluid (1 ± h) and (1 ± 2h), each warm-started from the
/// state (so on its branch), Richardson-extrapolated. By the envelope theorem it equals
/// the fluid-area multiplier ν of L = E + Σ ν (c − c₀) on the same mesh, so the two
/// agree to the truncation of the difference and the convergence of the minima; a
/// sweep's energy curve E(v̄) gives the same tension only where its neighbouring points
/// lie on one branch (the paper: "tension is the reduced-volume derivative of the
/// energies of Figure 3").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchTension {
    /// τ R²/B (B = R = 1): −(4 D(h) − D(2h))/3 with D(s) the central difference of E
    /// over A\_fluid (1 ± s).
    pub tension: f64,
    /// |D(h) − D(2h)|/3 (the leading truncation of D(h), a bound for the extrapolated
    /// value) plus the rounding of the energies over the step.
    pub error_estimate: f64,
    /// The fluid-area multiplier of the state re-converged at the unperturbed area in
    /// the same parametrisation as the differences (normal-only fluid steps in the
    /// frames of the converged state): the envelope theorem holds exactly for it.
    pub multiplier: f64,
    /// The fluid-area multiplier of the relaxation's own converged state. It differs
    /// from `multiplier` by the tangential part of the stationarity that normal-only
    /// fluid steps leave (measured: 1.5·10⁻⁵ relative at α = 1.4, φs = 0.04, v̄ = 0.99,
    /// 600 target facets), far below the discretisation error.
    pub state_multiplier: f64,
    /// The relative step h of the fluid area.
    pub relative_step: f64,
    /// Newton iterations of the five re-convergences.
    pub iterations: usize,
    /// Their wall time.
    pub seconds: f64,
}

impl Relaxation {
    /// The reduced tension τR²/B of the converged state from its fluid-area multiplier ν
    /// (L = E + Σ ν (c − c₀), so τ = −∂E/∂A\_fluid = ν at fixed V and A\_solid by the envelope
    /// theorem), with R² = A/4π the radius of the total area held and B the bending modulus:
    /// τR²/B = ν A/(4πB), equal to 3v̄ ∂e/∂v̄ + 2φs ∂e/∂φs with e = E/(8πB)
    /// (`morphology::legendre`). ν is fitted to the fluid's normal forces at the state
    /// (`tension_ensemble::fluid_area_multiplier`; within about 10⁻⁶ of the solver's
    /// [`crate::State::multipliers`], and free of the stiff solid's residual forces), so that the
    /// tension ensemble ([`crate::TensionProtocol`]) at this reduced tension and the same volume
    /// has this state as its stationary point, exactly once the state is settled in its own
    /// step frames ([`Relaxation::settle`]).
    pub fn reduced_tension(&self) -> Result<f64, MinimizeError> {
        let nu = crate::vesicle::tension_ensemble::fluid_area_multiplier(
            &self.problem,
            &self.outcome.state.x,
        )?;
        let area = self.problem.total_area_target();
        Ok(nu * area / (4.0 * std::f64::consts::PI * self.problem.bending_modulus()))
    }

    /// The fluid tension of the converged state along its branch ([`BranchTension`]):
    /// five re-convergences with `settings` (its saddle check is skipped: the states are
    /// continuations of a checked minimum) at relative fluid-area steps 0, ±h, ±2h with the
    /// volume held. The problem's targets are restored afterwards; the converged state
    /// is not changed.
    ///
    /// ```no_run
    /// use minimize::{relax_composite, Protocol};
    /// let protocol = Protocol::new(mesh::CompositeSpec::new(1.4, 0.04, 600), 1e-3, 0.4, 0.99);
    /// let mut r = relax_composite(&protocol, &mut |_| {}).unwrap();
    /// let t = r.fluid_tension_along_branch(&protocol.settings, 5e-5).unwrap();
    /// assert!((t.tension - t.multiplier).abs() < 1e-3 * t.multiplier.abs());
    /// ```
    pub fn fluid_tension_along_branch(
        &mut self,
        settings: &Settings,
        relative_step: f64,
    ) -> Result<BranchTension, MinimizeError> {
        if !(relative_step > 0.0 && relative_step <= 1e-2) {
            return Err(MinimizeError::InvalidInput {
                field: "relative_step",
                value: relative_step.to_string(),
                expected: "in (0, 0.01] (a small relative change of the fluid area)",
            });
        }
        let start = Instant::now();
        let a0 = self.problem.fluid_area_target();
        let k_fluid = self.problem.fluid_area_index();
        let multiplier = self.outcome.state.multipliers.get(k_fluid).copied().ok_or(
            MinimizeError::InvalidInput {
                field: "outcome.state.multipliers",
                value: format!("{} multipliers", self.outcome.state.multipliers.len()),
                expected: "one per constraint of the problem",
            },
        )?;
        let mut settings = settings.clone();
        settings.saddle_check = false;
        let mut solver = Minimizer::new(&self.problem.problem, settings)?;
        let mut energies = [0.0; 5];
        let mut multiplier_resolved = f64::NAN;
        let mut iterations = 0;
        let mut result = Ok(());
        for (k, f) in [-2.0, -1.0, 0.0, 1.0, 2.0].into_iter().enumerate() {
            result = self
                .problem
                .set_fluid_area_at_fixed_volume(a0 * (1.0 + f * relative_step))
                .and_then(|()| solver.minimize(&self.problem.problem, &self.outcome.state.x))
                .map(|out| {
                    iterations += out.iterations;
                    energies[k] = out.state.energy;
                    if f == 0.0 {
                        multiplier_resolved = out
                            .state
                            .multipliers
                            .get(k_fluid)
                            .copied()
                            .unwrap_or(f64::NAN);
                    }
                });
            if result.is_err() {
                break;
            }
        }
        self.problem.set_fluid_area_at_fixed_volume(a0)?;
        result?;
        if !multiplier_resolved.is_finite() {
            return Err(MinimizeError::InvalidInput {
                field: "re-converged multipliers",
                value: multiplier_resolved.to_string(),
                expected: "a finite fluid-area multiplier",
            });
        }
        let d1 = (energies[3] - energies[1]) / (2.0 * relative_step * a0);
        let d2 = (energies[4] - energies[0]) / (4.0 * relative_step * a0);
        // The minima are converged to a 10⁻⁹ step, far below the energies' rounding.
        let rounding =
            64.0 * f64::EPSILON * self.outcome.state.energy.abs().max(1.0) / (relative_step * a0);
        Ok(BranchTension {
            tension: -(4.0 * d1 - d2) / 3.0,
            error_estimate: (d1 - d2).abs() / 3.0 + rounding,
            multiplier: multiplier_resolved,
            state_multiplier: multiplier,
            relative_step,
            iterations,
            seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// Continues a converged relaxation to a thinner solid (smaller t/R, larger
    /// Y = B/t²) at the same v̄ with the stiffness ramp of `protocol` and its final
    /// settings; on success `self` holds the new converged state (on failure the
    /// problem's Y is left at the last stage tried, and `outcome` at the old state).
    pub fn stiffen(
        &mut self,
        protocol: &Protocol,
        thickness_over_radius: f64,
        observer: &mut dyn FnMut(Progress),
    ) -> Result<(), MinimizeError> {
        protocol.validate()?;
        let start = Instant::now();
        let young = young_of(thickness_over_radius)?;
        if !(young >= self.young_modulus) {
            return Err(MinimizeError::InvalidInput {
                field: "thickness_over_radius",
                value: thickness_over_radius.to_string(),
                expected: "at most the current t/R (stiffness continuation goes up)",
            });
        }
        let solver = match self.solver.take() {
            Some(solver) => solver,
            None => Minimizer::new(&self.problem.problem, protocol.stage_settings.clone())?,
        };
        let solver = self.solver.insert(solver);
        let mut c = Continuation {
            protocol,
            problem: &mut self.problem,
            solver,
            x: self.outcome.state.x.clone(),
            stages: Vec::new(),
            iterations: 0,
            converged_once: true,
            failed_stage_budget: None,
        };
        c.solver.set_settings(protocol.stage_settings.clone())?;
        let result = c
            .ramp_young(self.young_modulus, young, observer)
            .and_then(|()| c.finish(observer));
        let (mut stages, iterations) = (c.stages, c.iterations);
        self.stages.append(&mut stages);
        self.iterations += iterations;
        self.seconds += start.elapsed().as_secs_f64();
        let outcome = result?;
        self.report = self.problem.report(&outcome.state.x)?;
        self.solver = None;
        self.full_space_lowest_eigenvalue =
            full_space_check(&self.problem, &protocol.settings, &outcome)?;
        self.outcome = outcome;
        self.young_modulus = young;
        Ok(())
    }
}
