#![doc = include_str!("../README.md")]
// `!(a > b)` is deliberate throughout: it is true for NaN, so a NaN fails every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// Two parts with a one-way dependency: the generic solver (`solver`, with the crate's error
// type and Richardson extrapolation) knows nothing of meshes; the composite-vesicle domain
// (`vesicle`, the default feature of the same name) builds its problems on it.
mod error;
mod richardson;
mod solver;
#[cfg(feature = "vesicle")]
pub mod vesicle;

pub use error::MinimizeError;
pub use richardson::{richardson, richardson_two_level, Richardson, TwoLevel};
pub use solver::factor::ShiftedCholesky;
pub use solver::gauge::{
    rigid_body_constraints, rigid_body_constraints_on, rigid_body_gauge, rigid_body_modes,
};
pub use solver::jiggle::{JiggleReport, SplitMix64};
pub use solver::pattern::SymmetricPattern;
pub use solver::{
    Constraint, Counts, EvaluationError, FrameUpdates, FunctionError, HessianChoice,
    IterationRecord, LinearFunction, Minimizer, Outcome, Problem, RestorationMetric, Settings,
    SmoothFunction, State, StepFrames, StepKind, Term,
};

#[cfg(feature = "vesicle")]
pub use vesicle::protocol::{
    relax_composite, relax_composite_carried, relax_composite_from, BranchTension, CarriedState,
    Polish, Progress, Protocol, Relaxation, Stage, StageRecord, Start,
};
#[cfg(feature = "vesicle")]
pub use vesicle::tension_ensemble::{held_volume, tension_weight, TensionProblem, TensionReport};
#[cfg(feature = "vesicle")]
pub use vesicle::tension_protocol::{
    relax_tension, relax_tension_from, TensionProgress, TensionProtocol, TensionRelaxation,
    TensionStart, TensionStep, SETTLE_RUNS,
};
#[cfg(feature = "vesicle")]
pub use vesicle::{
    embedding, tension_ensemble, ElasticFunction, FoldGuard, NormalFrames, StepMode,
    VesicleProblem, VesicleReport,
};

pub use faer::Par;
