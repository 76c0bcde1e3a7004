//! The `mesh` layer: closed triangulated vesicles with a flat solid patch, their discrete
//! geometry and mesh I/O. Topology and geometry only: no energies, no physics parameters.
//!
//! # Public API
//! - [`Surface`]: positions (`positions()`, `positions_mut()`, `set_positions()`) plus a
//!   [`Topology`] built once: `triangles()` (`&[[u32; 3]]`, counter-clockwise seen from
//!   outside), per-facet [`Region`] (`Solid` / `Fluid`), per-vertex [`VertexClass`]
//!   (`SolidInterior` / `Boundary` / `Fluid`).
//! - [`Topology`] (flat CSR arrays): `edges()` (`[a, b]`, `a < b`), `edge_facets()`
//!   (`[left, right]`), `facet_edges()`, `ring(v)` (one-ring, counter-clockwise),
//!   `star(v)` (`star(v)[k]` = facet `(v, ring[k], ring[k+1])`), `ring_offsets()`,
//!   `boundary_edges()` (solid on the left), `boundary_loops()`, `euler_characteristic()`,
//!   `check_sphere()`.
//! - Generators: [`icosphere`]`(subdivisions)`, [`geodesic_sphere`]`(frequency)`.
//! - [`geometry`]: free functions `f(positions, topology, out)`: `facet_areas`,
//!   `facet_normals`, `vertex_star_areas`, `enclosed_volume`, `total_area`, `region_area`,
//!   `area_gradient`, `volume_gradient`, `vertex_area_volume_gradients`, `cotangent_weights`,
//!   `angle_deficits`, `total_angle_deficit`, `gaussian_curvature`,
//!   `mean_curvature_star_perp` (`h = ½ F·N/N·N`), `mixed_voronoi_areas`,
//!   `mean_curvature_cotangent`, `reduced_volume`, `boundary_length`.
//!   `form_factors` (Surface Evolver `linear_elastic` reference metric `[s11, s12, s22]`).
//! - [`composite_vesicle`]`(&`[`CompositeSpec`]`)` → [`CompositeMesh`] `{ surface,
//!   reference_positions (flat unstrained solid), outline, spec, disk_radius, cap_depth,
//!   outline_edge, background_edge, boundary_loop, symmetry: `[`WedgeSymmetry`]` }`;
//!   `CompositeSpec::new(alpha, phi_s, target_facets)`, `.with_boundary_layer(t_over_r)`,
//!   `.with_outline_edge(h0)`; `CompositeMesh::reference_form_factors(f)`, `solid_fraction()`.
//!   Units: R = 1 with 4πR² the discrete total area.
//! - [`outline`]: [`Outline`] (eq M1: `radius`, `area` exact, `perimeter`, `inner_radius`,
//!   `outer_radius`, `shape_class`), `a_from_alpha`, `alpha_from_a`, [`ShapeClass`].
//! - [`io`]: `write_vtk` (legacy VTK unstructured grid), `write_vtu` (VTK XML), `write_ply`
//!   (per-vertex / per-facet [`io::Field`]s; meshio and ParaView read all three), `read_ply`
//!   (ASCII and binary), `read_obj`, `write_fe` and `read_fe` (Surface Evolver datafile;
//!   [`io::FeOptions`] carries extra header text such as quantity declarations and per-facet
//!   method instance names).
//! - [`transfer`]: `transfer_state(source, source_state, target_points)` carries a state of one
//!   triangulation onto another of the same surface (central projection, barycentric
//!   interpolation; mesh continuation from a coarse relaxed state to a fine mesh).
//! - [`MeshError`]: the crate's error enum.
//!
//! # Known limitations (measured)
//! - Surface Evolver's `h = ½ F·N/N·N` normalises by the barycentric area; on icospheres its
//!   area-weighted mean and `Σ h² A/3` converge at O(h²), but its pointwise maximum error stays
//!   ≈ 0.146/R at the 12 valence-5 vertices. The cotangent form converges pointwise at O(h²).
//! - The facets touching the outline keep a minimum angle ≥ 30.2° (tests assert 25°) for
//!   α ∈ [1, 3.5], φs ∈ [0.01, 0.2], default spacing and t/R = 1e-3 … 1e-5; the whole mesh
//!   stays above 12° (property-test bound; 14.5° worst over 80 random specs).
//!   Resolving the notches of petaled outlines (radius of curvature 0.005 r0 at α = 3.5) and
//!   the creases between petals costs facets: at α = 3.5 a mesh has at least ≈ 1.1·10⁴
//!   facets whatever the target (≈ 1.9·10⁴ at target 5000; α = 2.1: 0.7·10⁴ and 1.4·10⁴),
//!   and t/R = 1e-5 meshes reach 10⁵-10⁶ facets (3.5·10⁶ at α = 3.5, φs = 0.2).

pub mod composite;
pub mod error;
pub mod geometry;
pub mod io;
pub mod outline;
mod planar;
pub mod sphere;
pub mod surface;
pub mod topology;
pub mod transfer;

pub use composite::{composite_vesicle, CompositeMesh, CompositeSpec, WedgeSymmetry};
pub use error::{MeshError, Result};
pub use outline::{Outline, ShapeClass};
pub use sphere::{geodesic_sphere, icosahedron, icosphere};
pub use surface::Surface;
pub use topology::{Region, Topology, VertexClass};
