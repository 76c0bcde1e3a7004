#![doc = include_str!("../README.md")]
// `!(a > b)` is deliberate throughout: it is true for NaN, so a NaN fails every check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod assembly;
mod continuation;
mod dense;
mod eigen;
pub mod embedding;
mod error;
mod factor;
mod function;
mod gauge;
mod jiggle;
mod kkt;
mod pattern;
mod problem;
mod protocol;
mod richardson;
mod solver;
pub mod tension_ensemble;
mod tension_protocol;
pub mod vesicle;

pub use error::MinimizeError;
pub use factor::ShiftedCholesky;
pub use function::{EvaluationError, FunctionError, LinearFunction, SmoothFunction};
pub use gauge::{
    rigid_body_constraints, rigid_body_constraints_on, rigid_body_gauge, rigid_body_modes,
};
pub use jiggle::{JiggleReport, SplitMix64};
pub use pattern::SymmetricPattern;
pub use problem::{Constraint, Problem, StepFrames, Term};
pub use protocol::{
    relax_composite, relax_composite_from, BranchTension, Polish, Progress, Protocol, Relaxation,
    Stage, StageRecord, Start,
};
pub use richardson::{richardson, Richardson};
pub use solver::{
    Counts, FrameUpdates, HessianChoice, IterationRecord, Minimizer, Outcome, RestorationMetric,
    Settings, State, StepKind,
};
pub use tension_ensemble::{held_volume, tension_weight, TensionProblem, TensionReport};
pub use tension_protocol::{
    relax_tension, relax_tension_from, TensionProgress, TensionProtocol, TensionRelaxation,
    TensionStart, TensionStep, SETTLE_RUNS,
};
pub use vesicle::{
    ElasticFunction, FoldGuard, NormalFrames, StepMode, VesicleProblem, VesicleReport,
};

pub use faer::Par;
