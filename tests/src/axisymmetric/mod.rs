//! An axisymmetric reference for the circular solid domain (α = 1): the composite vesicle
//! with its solid disk centred on the axis, as a one-dimensional problem on the meridian.
//!
//! The functional is the 3D minimiser's (`elastic`, `minimize`), in the paper's reduced units
//! (R = 1 with total area 4πR², B = 1):
//! * bending `(B/2)∫(2H)² dA` over the whole surface (eqs M2, M3; `8πB` on a sphere), with
//!   `2H = c₁ + c₂` the meridional and azimuthal curvatures;
//! * the solid's strain energy (eq S6A, Surface Evolver `linear_elastic`) over its flat
//!   reference disk of radius `ρ₀ = 2√φs`: `Y/(2(1+ν)) (Tr C² + ν (Tr C)²/(1−ν))` per unit
//!   reference area, `C = diag(λ_s² − 1, λ_φ² − 1)/2`, `λ_s = ds/dS`, `λ_φ = r/S`, `Y = B/t²`;
//! * the constraints of the v̄ ensemble: the solid's area at its reference area `4πφs`, the
//!   fluid's at `4π(1 − φs)`, the volume at `v̄ 4π/3`; no line energy.
//!
//! The meridian is a polygon of `N` segments (conical frusta), graded towards the rim
//! ([`grid`]); its elements ([`elements`]) are differentiated exactly by second-order dual
//! numbers, and the constrained minimum is found by Newton's method on the KKT system
//! ([`newton`]), continued from a Legendre-mode start ([`solve`](mod@solve)) to a step below 10⁻¹². The
//! discretisation error is second order in `1/N`; [`ladder`](fn@ladder) extrapolates it away.
//!
//! ```
//! use tests::axisymmetric::{solve, Point};
//! // a fluid vesicle just below full inflation: e = 1 + 2(1 − v̄) to first order in 1 − v̄
//! let s = solve(&Point::new(1e-2, 0.0, 0.999), 200).unwrap();
//! assert!(s.step < 1e-12);
//! assert!(((s.energy_over_8pi_b - 1.0) / 0.001 - 2.0).abs() < 0.2);
//! ```

pub mod compare;
pub mod elements;
pub mod error;
pub mod grid;
pub mod ladder;
pub mod model;
pub mod newton;
pub mod solve;

pub use error::{AxisymmetricError, Result};
pub use ladder::{ladder, ladder_from, Ladder, Level};
pub use solve::{solve, solve_from, solve_on, Point, Solution, Start};
