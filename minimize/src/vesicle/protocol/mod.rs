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

use mesh::{CompositeMesh, CompositeSpec};

use crate::error::MinimizeError;
use crate::solver::{FrameUpdates, HessianChoice, IterationRecord, Minimizer, Outcome, Settings};
use crate::vesicle::{StepMode, VesicleProblem, VesicleReport};

mod branch;
mod carried;
mod relax;
mod stages;

pub use branch::BranchTension;
pub use carried::CarriedState;
pub use relax::{relax_composite, relax_composite_carried, relax_composite_from};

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
