//! Constrained Newton minimisation of stiff composite vesicles (SI section 4, step 5,
//! "Energy minimization"): relax the total elastic energy at fixed solid area, fluid
//! area and enclosed volume until the Newton step is below 10⁻⁹, and tell a minimum
//! from a saddle.
//!
//! # Structure
//! - [`SmoothFunction`]: the abstraction every energy term and constraint is adapted
//!   to (value, gradient, Hessian values on a pattern fixed per topology).
//! - [`Problem`]: weighted energy terms, global equality constraints with targets,
//!   fixed coordinates ([`rigid_body_gauge`] removes the rigid-body zero modes).
//! - [`Minimizer`]: built once per problem structure (free-coordinate map, Hessian
//!   pattern, AMD ordering and symbolic Cholesky); `minimize` refills values and
//!   factorises numerically every iteration.
//! - [`relax_composite`] / [`Protocol`]: the whole composite-vesicle protocol (mesh,
//!   two-cap start at the target v̄ ([`embedding`]),
//!   adaptive v̄ ramp at Y = 10⁴, adaptive √10 stiffness ramp, final 10⁻⁹ run with
//!   the saddle check); [`Relaxation::stiffen`] continues to a thinner solid.
//!
//! # Algorithm (one iteration)
//! 1. Iterates are feasible: after every trial step the constraints are restored to
//!    [`Settings::constraint_tolerance`] (relative) by Gauss–Newton projection
//!    x ← x − Cᵀ(CCᵀ)⁺ r with fresh gradients (quadratic convergence;
//!    [`RestorationMetric`]). A start too far from the targets for projection is brought
//!    onto them by continuation in the targets ([`Settings::target_continuation`]).
//! 2. Least-squares multipliers ν = −(CM⁻¹Cᵀ)⁺CM⁻¹∇E; Hessian of the Lagrangian
//!    H = ∇²E + Σ ν\_k ∇²c\_k on the fixed sparse pattern.
//! 3. Inertia control by trial Cholesky: the smallest δ ∈ {0, δ\_last/4, ×10, …}
//!    such that H + δM factorises (M a diagonal metric, e.g. lumped vertex areas).
//! 4. Newton step from the bordered (Schur-complement) solve with that factor, the m
//!    global constraints handled by m extra solves and an m × m system, refined by
//!    projected CG on the *unshifted* H with the bordered solve as constraint
//!    preconditioner: the exact Newton step whenever the reduced Hessian is positive
//!    definite, even if H itself is indefinite or singular in the full space.
//! 5. Armijo line search on E over restored points; projected-gradient fallback when
//!    Newton gives no descent, returning to Newton at the next iteration.
//! 6. Converged when the full Newton step is below [`Settings::step_tolerance`] and
//!    the projected gradient below [`Settings::gradient_tolerance`].
//! 7. Saddle check: shift-invert Lanczos on the same factor gives the lowest
//!    eigenvalue of H on the constraint tangent space; if negative, step along its
//!    eigenvector and re-converge. [`Minimizer::jiggle`] is the perturbation test.
//!
//! Reporting is by an observer callback per iteration ([`IterationRecord`]); every
//! failure is a [`MinimizeError`] that keeps the last accepted [`State`].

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
pub mod vesicle;

pub use error::MinimizeError;
pub use factor::ShiftedCholesky;
pub use function::{LinearFunction, SmoothFunction};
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
pub use vesicle::{
    ElasticFunction, FoldGuard, NormalFrames, StepMode, VesicleProblem, VesicleReport,
};

pub use faer::Par;
