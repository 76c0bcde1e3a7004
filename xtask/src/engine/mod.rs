//! The composite-vesicle sweep engine: the point solver, its typed result and the result rows, on `morphology`'s
//! resumable sweep with `minimize::relax_composite` per point. Scenes and figures both consume it; it knows neither.
//!
//! # One sweep point
//! Every point (α, φs, v̄, F) is relaxed twice with the composite protocol (SI section 4, step 5): on the mesh of
//! a coarse target ([`PointSettings::coarse_facets`]) and on the mesh of target `F`. Both results go into one line
//! of the results file ([`PointResult`]), so a line is either complete (with its error estimate) or absent, and a
//! killed run loses only the points in flight. The sparse factorisations inside run sequentially
//! ([`minimize::Par::Seq`]); the parallelism is over points.
//!
//! # Warm starts and the order of the work
//! Along a chain (equal α, φs, F; increasing v̄) the coarse relaxation of each point starts from the previous
//! point's relaxed coarse state on the same mesh, at full stiffness ([`coarse_state`]); the first point of a chain
//! starts from the protocol's two-cap embedding. The fine relaxation starts from the point's own coarse state,
//! carried onto the fine mesh ([`finish_point`], mesh continuation), so the two levels of the error estimate are
//! one branch. A warm start that fails runs the protocol from its own start, and the row says so
//! (`coarse_start`, `fine_start`: [`Start`]). The coarse states are the sweep's continuation states
//! (`morphology::sweep::run_checkpointed`): the chains' coarse steps run in order and are written beside the
//! results file ([`CoarseState`]), and every fine relaxation runs as its own parallel task, so a resumed sweep
//! continues from the same states as an uninterrupted one and the cores stay busy until the last point.
//!
//! # Discretisation error (the Figure 3 error bars)
//! With edge length h ∝ N^{-1/2} (N facets) and a discretisation error of order p in h,
//! E(N) = E∞ + C N^{-p/2}. Two levels with r = N_f/N_c (measured facet counts) give
//!
//! E∞ = E_f + (E_f − E_c) / (r^{p/2} − 1),
//!
//! i.e. E∞ = E_f + (E_f − E_c)/3 for p = 2 and r = 4 (the Richardson value, kept in `fig3_mesh_convergence.csv`).
//! The error of the fine energy is |E_f − E∞| = |E_f − E_c| / (r^{p/2} − 1), which is at most |E_f − E_c|
//! whenever r^{p/2} ≥ 2: every order p ≥ 1 at r = 4, p = 2 from r = 2. So the fine energy E_f is reported with the
//! error estimate |E_f − E_c| · max(1, 1/(r − 1)) ([`minimize::richardson_two_level`]): |E_f − E_c| where r ≥ 2,
//! the p = 2 Richardson correction where the measured facet ratio is smaller (petaled outlines keep the coarse mesh
//! fine near the outline: α = 2.1 at targets 800/200 gives 7224/5820 facets).

mod point;
mod result;
mod rows;
mod settings;
mod state;
mod sweep;

pub use point::{
    coarse_state, fine_relaxation, finish_point, point_protocol, point_spec, relax_protocol,
    solve_point, PointError, PointSettings,
};
pub use result::{PointResult, RowError, Start, VALUE_COLUMNS};
pub use rows::{read_rows, selections, Row};
pub use settings::{protocol_fingerprint, SWEEP_PROTOCOL_VERSION};
pub use state::CoarseState;
pub use sweep::{run_sweep, sweep_options, value_columns};

/// Poisson ratio of the solid (paper: 0.4), the default of every sweep.
pub const POISSON_RATIO: f64 = 0.4;
