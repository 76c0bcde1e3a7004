//! The `elastic` layer: the energies of eqs M2–M4 / S6A–S6B and the constraint functionals on a
//! triangulated closed surface, each with value, exact gradient and exact sparse Hessian, for
//! Newton's method.
//!
//! # Conventions
//! * Positions are **flat** `&[f64]` of length `3 n` (`x[3v..3v+3]` = vertex `v`); gradients
//!   likewise. Facets `[u32; 3]` are counter-clockwise seen from outside.
//! * **Bending**: `(B/2)∫(2H)² dA` (eqs M2, M3), which is `8πB` on a sphere. The star_perp
//!   discretisation is Surface Evolver's `star_perp_sq_mean_curvature` (`h = ½ F·N/N·N`,
//!   `E_v = h² A_v/3`, tending to `4π` on a sphere) **times 2B**: our bending energy is twice
//!   the number Surface Evolver prints (with modulus 1), and twice eq S6A/S6B as printed.
//!   [`StarKind::Cotangent`] is a second discretisation (cotangent Laplacian, barycentric areas).
//! * **Strain** (eq S6A, Surface Evolver `linear_elastic`; eq S4 as printed swaps the traces):
//!   `Y A₀/(2(1+ν)) (Tr C² + ν (Tr C)²/(1−ν))` per solid facet, `C = (F Q − I)/2`, `A₀` the
//!   reference area. Reduced units: `R = 1` (`4πR²` the total area), `B = 1`, `Y = B/t²` with
//!   `t/R = 10⁻⁴` → `Y = 10⁸` ([`young_from_thickness`]); `ν = 0.4` ([`DEFAULT_POISSON`]).
//! * **Line**: `σ P` over the solid–fluid boundary edges (eq M4).
//!
//! # The trait
//! Every term and constraint is a [`Functional`]: `value(x)`, `add_gradient(x, scale, grad)`
//! (adds `scale · ∇E` into a caller's buffer and returns `E`), `stencils(out)` (declares, once per
//! topology, the vertex lists whose coordinates an element couples) and `add_hessian(x, sink)`
//! (adds the element Hessians). [`HessianPattern::new`]`(n, &[&energy, &c1, &c2, …])` merges the
//! stencils of several functionals into one upper-triangular CSC pattern over the `3n`
//! coordinates (`col_ptr()`, `row_idx()`; every diagonal present) and precomputes, per element,
//! the value slot of every local entry. Each iteration the caller zeroes the values and adds
//! `∇²E + Σ λ_i ∇²c_i` with `pattern.sink(group, λ_i, &mut values)`; nothing is allocated.
//! [`Total`] sums terms and keeps the parts (`parts(x)`, `term(name)`).
//!
//! ```
//! use elastic::{BendingEnergy, EnclosedVolume, Functional, HessianPattern, StarKind, Total};
//! // a regular octahedron
//! let facets = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
//! let x = [1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0];
//! let energy = Total::new(vec![std::sync::Arc::new(BendingEnergy::new(StarKind::StarPerp, 1.0, 6, &facets).unwrap())]).unwrap();
//! let volume = EnclosedVolume::new(6, &facets).unwrap();
//! assert!((volume.value(&x).unwrap() - 4.0 / 3.0).abs() < 1e-14);
//!
//! let mut grad = vec![0.0; 18];
//! let e = energy.value_gradient(&x, &mut grad).unwrap();
//! assert!(e > 0.0);
//!
//! // pattern once per topology; values refilled every Newton step
//! let pattern = HessianPattern::new(6, &[&energy, &volume]).unwrap();
//! let mut values = pattern.zeros();
//! let lambda = 0.5; // a Lagrange multiplier
//! energy.add_hessian(&x, &mut pattern.sink(0, 1.0, &mut values).unwrap()).unwrap();
//! volume.add_hessian(&x, &mut pattern.sink(1, lambda, &mut values).unwrap()).unwrap();
//! assert_eq!(pattern.col_ptr().len(), 19);
//! ```
//!
//! # Modules
//! * [`kernels`] — pure per-element functions (facet area/volume, strain, vertex stars, edges),
//!   generic over the scalar for exact dual-number derivatives;
//! * [`terms`] — [`BendingEnergy`], [`StrainEnergy`], [`LineEnergy`], [`FacetArea`],
//!   [`EnclosedVolume`], [`Total`];
//! * [`pattern`] — [`HessianPattern`], [`HessianSink`], [`Stencils`];
//! * [`model`] — [`Model`]: the composite-vesicle problem on a `mesh` surface (energy
//!   [`Total`] of bending, strain and line energy; constraints `A_solid`, `A_fluid`, `V`) and
//!   [`Parameters`] in reduced units;
//! * [`diagnostics`] — Gaussian curvature by vertex class, energy split (fluid bending, solid
//!   bending, strain, line), per-vertex densities for VTK;
//! * [`evolver`] — the Surface Evolver driver used by every comparison ([`evolver::Evolver`],
//!   [`evolver::parse`]) and the cross-check ([`evolver::compare()`],
//!   [`evolver::standard_report`] for `cargo xtask compare-evolver`).
//!
//! # Threads and exactness
//! Bending value and gradient run their facet and vertex sweeps on rayon's pool from
//! [`terms::bending::PARALLEL_MIN_FACETS`] facets (`BendingEnergy::with_parallel(false)` keeps
//! them on the caller's thread; the results are bitwise identical, every sum being sequential).
//! Everything else is sequential. Terms keep their scratch buffers behind a mutex, so concurrent
//! calls on one term are serialised, not wrong. Hessians are exact: hand-derived per-element
//! second derivatives (through the bilinear facet area vector and the Gram matrix), each tested
//! against forward-mode dual numbers (`num-dual`) of the generic kernels, and the assembled
//! Hessian-vector products against finite differences of the gradient.

// Index loops over small fixed-size blocks read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

pub mod diagnostics;
pub mod error;
pub mod evolver;
pub mod functional;
pub mod kernels;
pub mod model;
pub mod pattern;
pub mod terms;

pub use error::{ElasticError, Result};
pub use functional::Functional;
pub use kernels::star::StarKind;
pub use model::{flatten, region_facets, Model, Parameters};
pub use pattern::{HessianPattern, HessianSink, Stencils};
pub use terms::area::{EnclosedVolume, FacetArea};
pub use terms::bending::BendingEnergy;
pub use terms::line::LineEnergy;
pub use terms::strain::StrainEnergy;
pub use terms::total::Total;

/// Default Poisson ratio `ν = 0.4` (SI, "Elastic energy").
pub const DEFAULT_POISSON: f64 = 0.4;

/// Default dimensionless thickness `t/R = √(B/Y)/R = 10⁻⁴` (SI, "Elastic energy").
pub const DEFAULT_THICKNESS: f64 = 1e-4;

/// 2D Young's modulus from the dimensionless thickness: `Y = B / (t/R · R)²`.
///
/// ```
/// let y = elastic::young_from_thickness(1.0, 1.0, elastic::DEFAULT_THICKNESS).unwrap();
/// assert!((y - 1e8).abs() < 1e-6);
/// ```
pub fn young_from_thickness(bending_modulus: f64, radius: f64, thickness: f64) -> Result<f64> {
    for (name, v) in [
        ("bending_modulus", bending_modulus),
        ("radius", radius),
        ("thickness", thickness),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ElasticError::Parameter {
                name,
                value: v,
                valid: "finite and > 0",
            });
        }
    }
    let t = thickness * radius;
    Ok(bending_modulus / (t * t))
}
