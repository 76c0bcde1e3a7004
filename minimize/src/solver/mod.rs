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
mod newton;
pub(crate) mod pattern;
pub(crate) mod problem;
mod records;
mod settings;

pub use function::{EvaluationError, FunctionError, LinearFunction, SmoothFunction};
pub(crate) use minimizer::Failure;
pub use minimizer::Minimizer;
pub use problem::{Constraint, Problem, StepFrames, Term};
pub use records::{Counts, IterationRecord, Outcome, State, StepKind};
pub use settings::{FrameUpdates, HessianChoice, RestorationMetric, Settings};
