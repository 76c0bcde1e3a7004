//! The generic constrained Newton solver: a [`Problem`] of weighted energy terms and
//! equality constraints over plain coordinates, each a [`SmoothFunction`], minimised by the
//! [`Minimizer`] (feasible iterates, inertia-controlled Newton steps, saddle check). Nothing
//! here knows about meshes: the vesicle domain (`crate::vesicle`, behind the default feature
//! `vesicle`) builds its problems from these parts.

pub(crate) mod assembly;
pub(crate) mod continuation;
pub(crate) mod dense;
pub(crate) mod eigen;
pub(crate) mod factor;
pub(crate) mod function;
pub(crate) mod gauge;
pub(crate) mod jiggle;
pub(crate) mod kkt;
mod minimizer;
pub(crate) mod pattern;
pub(crate) mod problem;

pub use function::{EvaluationError, FunctionError, LinearFunction, SmoothFunction};
pub(crate) use minimizer::Failure;
pub use minimizer::{
    Counts, FrameUpdates, HessianChoice, IterationRecord, Minimizer, Outcome, RestorationMetric,
    Settings, State, StepKind,
};
pub use problem::{Constraint, Problem, StepFrames, Term};
