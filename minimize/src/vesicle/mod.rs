//! The vesicle problem of SI section 4, step 5: the `elastic` energies (bending on every
//! vertex, strain on the solid, line tension on the boundary) at fixed A\_solid, A\_fluid
//! and V, as a [`crate::Problem`] for the [`crate::Minimizer`].
//!
//! - [`ElasticFunction`] adapts any [`elastic::Functional`] to [`crate::SmoothFunction`] (its own
//!   Hessian pattern, computed once).
//! - [`VesicleProblem`] builds the problem on a [`mesh::Surface`]: the strain term is
//!   built with Y = 1 and weighted by Y, so stiffness continuation is a weight change
//!   ([`VesicleProblem::set_young_modulus`]); the rigid-body modes are gauge-fixed
//!   ([`crate::rigid_body_gauge`]); the inertia-control metric M is the lumped vertex
//!   area (star area / 3); a [`FoldGuard`] rejects trial configurations with a
//!   degenerate facet or a fold (adjacent facet normals more than 90° apart), which
//!   the line search then backs away from (at the start, `MinimizeError::Tangled` with a
//!   [`FoldError`] naming the facet or edge).
//!
//! Tangential modes: in the fluid the energy barely changes when vertices slide along
//! the surface, and the discrete star_perp energy even decreases slightly by sliding
//! (negative tangential eigenvalues: the mesh distorts). [`StepMode::NormalFluid`]
//! removes them: fluid vertices step along their normal only (per-vertex frames,
//! [`crate::StepFrames`]; solid and boundary vertices keep all three directions), the
//! rigid motions are fixed by six linear constraints, and
//! [`VesicleProblem::tangential_average`] (Surface Evolver's `V`) re-spaces the fluid
//! vertices between runs. With it a fluid vesicle reaches the paper's 1e-9 step in a
//! handful of Newton iterations; the test `converged_energy_does_not_depend_on_the_tangential_treatment`
//! checks that averaging and full-coordinate steps change the energy by less than the
//! discretisation error. [`StepMode::FullCoordinates`] (all coordinates, six fixed
//! gauge coordinates) is kept for comparison and for solids: there the Newton steps
//! wander in the nearly flat tangential modes at the 1e-8 level.

mod elastic_function;
pub mod embedding;
mod frames;
mod problem;
pub(crate) mod protocol;
mod symmetry;
pub mod tension_ensemble;
pub(crate) mod tension_protocol;

pub use elastic_function::{ElasticFunction, FoldError, FoldGuard};
pub use frames::{HalfTurnFrames, MirrorFrames, NormalFrames};
pub use problem::{StepMode, VesicleProblem, VesicleReport};
pub use symmetry::MirrorSymmetry;
