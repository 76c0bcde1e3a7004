//! The composite-vesicle mesh of SI section 4 (workflow of Figure S5, steps 1-4).
//!
//! 1. *Hemispherical mesh with a flat top*: a closed surface made of a flat disk of radius ρ
//!    (the orthographic projection of the upper hemisphere onto the equatorial plane) and a
//!    spherical bottom. The bottom is the lower hemisphere when the outline fits comfortably on
//!    the disk (outer radius ≤ 0.85 ρ); for large domains (φs ≈ 0.2 with petals) it is a
//!    shallower spherical cap over the same rim, so that the disk is large enough. The analytic
//!    total area is 4π (R = 1), and after meshing every position is rescaled so that the
//!    *discrete* total area is exactly 4π R² with R = 1.
//! 2. *Boundary band*: the outline is sampled at `h0`, finer where eq M1 curves (edges at
//!    most 0.4 ρ, ρ the radius of curvature, so each edge turns by at most 0.4 rad) and in the
//!    narrow fluid crease between two petals (the crease is 2d wide at distance d from the
//!    notch's mirror line), graded along the outline by at most 25 % per edge. The band's
//!    first row is laid out explicitly on both sides: an offset chain through the apexes of
//!    equilateral triangles on the outline edges, ending on the mirror lines in isosceles right
//!    triangles on the end edges; the chains are constraint edges, so every facet touching the
//!    outline is one of these (measured minimum angle ≥ 30° for α ∈ [1, 3.5], φs ∈ [0.01, 0.2]).
//!    Beyond it the edge-length target is `h(d) = min(h_bg, h0 + γ d)` with `d` the
//!    distance to the outline, so the edges grow geometrically (by `1 + γ` per layer) from `h0`
//!    at the outline to the background length `h_bg` set by the target facet count (around
//!    samples finer than `h0` the size first grows back to `h0` at rate max(γ, 0.5)). With
//!    [`CompositeSpec::with_boundary_layer`], `h0 = 0.6 √(t R)/3` resolves the fluid boundary
//!    layer of width √(t R) into which the solid expels its Gaussian curvature.
//!    [`CompositeSpec::with_rim_layer`] (opt-in) lays out instead, on the fluid side, rows
//!    parallel to the outline at ℓ/5 through the layer ℓ = min(√(tR), √(B/τ)), finer across
//!    the rim than along it (the `rim` module; no band angle above [`MAX_BAND_ANGLE_DEG`]).
//! 3. *Solid perimeter*: the outline vertices lie exactly on eq M1 (`r0` fixed so the discrete
//!    solid area is exactly `φs` of the discrete total area) and the outline edges are
//!    constraint edges of the triangulation, so they become the fluid-solid boundary edges.
//! 4. *Solid faces*: facets inside the outline are solid. Vertex averaging (tangential
//!    smoothing in the plane, outline and rim vertices fixed, mirror-line vertices sliding on
//!    their line, Delaunay re-triangulation after each pass) makes the triangulation uniform
//!    before the flat reference metric is taken, so the solid is exactly flat.
//!
//! The mesh has exact D6 + mirror symmetry: one 1/12 wedge `0 ≤ θ ≤ π/6` is triangulated and
//! reflected/rotated, sharing the vertices on the mirror lines ([`WedgeSymmetry`]).

mod assemble;
mod banded;
mod cap;
mod rim;
mod spacing;
mod top;
mod wedge;

pub use rim::MAX_BAND_ANGLE_DEG;

use crate::error::{MeshError, Result};
use crate::geometry;
use crate::outline::Outline;
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use spacing::Sizing;
use std::f64::consts::PI;

/// Parameters of the composite-vesicle mesh (all lengths in units of R, 4πR² = total area).
///
/// Its `Debug` form names the rim fields only for a rim-resolved spec, so that the form of every
/// other spec (which fingerprints of stored results hash) is the one it had before they existed.
#[derive(Clone, PartialEq)]
pub struct CompositeSpec {
    /// Diameter-to-core ratio α of eq M1, in `[1, 5]` (paper: 1.0 to 3.5).
    pub alpha: f64,
    /// Solid area fraction φs = A_solid / A, in `[0.001, 0.3]` (paper: 0.02, 0.04, 0.08).
    pub phi_s: f64,
    /// Background facet count (the whole vesicle at the background edge length), in
    /// `[200, 10⁶]`; the band adds facets near the outline.
    pub target_facets: usize,
    /// Edge length at the outline `h0` in units of R, in `(0, 0.5]`; `None` picks
    /// `min(h_bg/2, P/96)` with P the outline perimeter.
    pub outline_edge: Option<f64>,
    /// Grading γ: the edge-length target grows as `h0 + γ d` with the distance d from the
    /// outline, in `[0.05, 1]` (default 0.25).
    pub grading: f64,
    /// Vertex-averaging passes (default 3, at most 20).
    pub smoothing_passes: usize,
    /// Refinement s of the outline's geometric size bounds (the curvature, crease and rim
    /// limits and the growth rate of the outline spacing, which do not depend on h0), in
    /// `[1, 8]` (default 1); [`CompositeSpec::uniformly_refined`] sets it.
    pub refinement: f64,
    /// Width ℓ of the rim's boundary layer in units of R, in `[1e-4, 0.2]`; `Some` lays out
    /// the rim-resolved band of rows finer across the rim than along it (module `rim`,
    /// [`CompositeSpec::with_rim_layer`]); `None` (default) the isotropic graded band.
    pub rim_layer_width: Option<f64>,
    /// Largest ratio of the outline edge to the first row's spacing in the rim-resolved band,
    /// in `[1, 1000]` (default 6): the outline edge is capped at this many times ℓ/(5 s).
    pub rim_max_aspect: f64,
}

impl std::fmt::Debug for CompositeSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("CompositeSpec");
        d.field("alpha", &self.alpha)
            .field("phi_s", &self.phi_s)
            .field("target_facets", &self.target_facets)
            .field("outline_edge", &self.outline_edge)
            .field("grading", &self.grading)
            .field("smoothing_passes", &self.smoothing_passes)
            .field("refinement", &self.refinement);
        if self.rim_layer_width.is_some() {
            d.field("rim_layer_width", &self.rim_layer_width)
                .field("rim_max_aspect", &self.rim_max_aspect);
        }
        d.finish()
    }
}

impl CompositeSpec {
    /// Spec with the default band (`outline_edge = None`, γ = 0.25, 3 averaging passes).
    pub fn new(alpha: f64, phi_s: f64, target_facets: usize) -> Self {
        CompositeSpec {
            alpha,
            phi_s,
            target_facets,
            outline_edge: None,
            grading: 0.25,
            smoothing_passes: 3,
            refinement: 1.0,
            rim_layer_width: None,
            rim_max_aspect: 6.0,
        }
    }

    /// Sets the edge length at the outline (units of R).
    pub fn with_outline_edge(mut self, h0: f64) -> Self {
        self.outline_edge = Some(h0);
        self
    }

    /// Resolves the fluid boundary layer of width √(t R) for a dimensionless thickness
    /// `t/R = √(B/Y)/R`: edge length at the outline `0.6 √(t/R)/3`, so that the fluid edges
    /// leaving the outline (at most √2 times the outline edge, at the mirror lines) also stay
    /// below √(tR)/3.
    pub fn with_boundary_layer(self, t_over_r: f64) -> Self {
        self.with_outline_edge(0.6 * t_over_r.max(0.0).sqrt() / 3.0)
    }

    /// Background edge length h_bg of the target facet count (equilateral facets on 4πR²).
    fn background_edge(&self) -> f64 {
        (16.0 * PI / (3.0f64.sqrt() * self.target_facets as f64)).sqrt()
    }

    /// Outline edge h0: the explicit one, or `min(h_bg/2, P/96)` with P the perimeter of
    /// `outline`; never above h_bg.
    fn outline_edge_for(&self, outline: &Outline) -> f64 {
        let h_bg = self.background_edge();
        self.outline_edge
            .unwrap_or_else(|| (0.5 * h_bg).min(outline.perimeter() / 96.0))
            .min(h_bg)
            .min(rim::outline_edge_cap(self))
    }

    /// The edge length at the outline, h0, that [`composite_vesicle`] builds this spec with
    /// (the generated mesh's [`CompositeMesh::outline_edge`] is h0 times the final rescaling
    /// of the area to 4πR², a fraction of a percent).
    ///
    /// ```
    /// let spec = mesh::CompositeSpec::new(1.0, 0.02, 2500);
    /// let h0 = spec.resolved_outline_edge().unwrap();
    /// let meshed = mesh::composite_vesicle(&spec).unwrap().outline_edge;
    /// assert!((meshed / h0 - 1.0).abs() < 1e-2);
    /// ```
    pub fn resolved_outline_edge(&self) -> Result<f64> {
        self.validate()?;
        let guess = Outline::with_area(self.alpha, self.phi_s * 4.0 * PI)?;
        Ok(self.outline_edge_for(&guess))
    }

    /// The spec refined uniformly by `s ≥ 1`: every edge-length target divided by s
    /// (outline edge h0/s with h0 this spec's [`resolved_outline_edge`](Self::resolved_outline_edge),
    /// the outline spacing's geometric bounds and growth by s through
    /// [`refinement`](Self::refinement), grading γ/s, background target facets × s²). Facet
    /// counts grow by about s², and h0/s is a true mesh size for a convergence study;
    /// refining the background alone leaves the graded band along the outline as it is, which
    /// sets a floor.
    ///
    /// ```
    /// let spec = mesh::CompositeSpec::new(1.4, 0.02, 800);
    /// let fine = spec.uniformly_refined(2.0).unwrap();
    /// assert_eq!(fine.target_facets, 3200);
    /// assert!((fine.grading - spec.grading / 2.0).abs() < 1e-15);
    /// // γ/s leaves the valid range [0.05, 1] beyond s = 5 at the default γ = 0.25
    /// assert!(spec.uniformly_refined(8.0).is_err());
    /// assert!(spec.uniformly_refined(0.5).is_err());
    /// ```
    pub fn uniformly_refined(&self, s: f64) -> Result<Self> {
        if !(s.is_finite() && s >= 1.0) {
            return Err(MeshError::OutOfRange {
                field: "refinement factor",
                value: s,
                range: "[1, inf)",
            });
        }
        let h0 = self.resolved_outline_edge()?;
        let refined = Self {
            target_facets: (self.target_facets as f64 * s * s).round() as usize,
            outline_edge: Some(h0 / s),
            grading: self.grading / s,
            refinement: self.refinement * s,
            ..self.clone()
        };
        refined.validate()?;
        Ok(refined)
    }

    /// Checks every field against its valid range.
    pub fn validate(&self) -> Result<()> {
        let check = |ok: bool, field: &'static str, value: f64, range: &'static str| {
            if ok {
                Ok(())
            } else {
                Err(MeshError::OutOfRange {
                    field,
                    value,
                    range,
                })
            }
        };
        check(
            (1.0..=5.0).contains(&self.alpha),
            "alpha",
            self.alpha,
            "[1, 5]",
        )?;
        check(
            (0.001..=0.3).contains(&self.phi_s),
            "phi_s",
            self.phi_s,
            "[0.001, 0.3]",
        )?;
        check(
            (200..=1_000_000).contains(&self.target_facets),
            "target_facets",
            self.target_facets as f64,
            "[200, 1e6]",
        )?;
        if let Some(h0) = self.outline_edge {
            check(h0 > 0.0 && h0 <= 0.5, "outline_edge", h0, "(0, 0.5]")?;
        }
        check(
            (0.05..=1.0).contains(&self.grading),
            "grading",
            self.grading,
            "[0.05, 1]",
        )?;
        check(
            (1.0..=8.0).contains(&self.refinement),
            "refinement",
            self.refinement,
            "[1, 8]",
        )?;
        rim::validate_layer(self.rim_layer_width)?;
        check(
            (1.0..=1000.0).contains(&self.rim_max_aspect),
            "rim_max_aspect",
            self.rim_max_aspect,
            "[1, 1000]",
        )?;
        check(
            self.smoothing_passes <= 20,
            "smoothing_passes",
            self.smoothing_passes as f64,
            "[0, 20]",
        )
    }
}

/// Symmetry bookkeeping of a mesh built from one 1/12 wedge.
///
/// Sector `j` (`0 ≤ j < 12`, covering `jπ/6 ≤ θ ≤ (j+1)π/6`) is the wedge rotated by
/// `⌊j/2⌋ π/3`, reflected first across the line θ = π/6 when `j` is odd.
#[derive(Debug, Clone)]
pub struct WedgeSymmetry {
    /// Number of vertices of the fundamental wedge (top and bottom).
    pub n_wedge_vertices: usize,
    /// Wedge vertex each global vertex is an image of.
    pub wedge_vertex: Vec<u32>,
    /// Sector of the first copy of each global vertex.
    pub vertex_sector: Vec<u8>,
    /// Wedge facet each global facet is an image of.
    pub wedge_facet: Vec<u32>,
    /// Sector of each global facet.
    pub facet_sector: Vec<u8>,
    /// Per wedge vertex: lies on the mirror line θ = 0.
    pub on_mirror_a: Vec<bool>,
    /// Per wedge vertex: lies on the mirror line θ = π/6.
    pub on_mirror_b: Vec<bool>,
    /// The global vertex of wedge vertex `i` in sector `j`, at `j * n_wedge_vertices + i` (a
    /// vertex on a mirror line or at the origin is the same in every sector that shares it).
    pub sector_vertices: Vec<u32>,
}

impl WedgeSymmetry {
    /// The images of every global vertex under the mirrors x → −x and y → −y and under both
    /// (the half turn about the z axis), from the construction: a vertex of sector `j` maps to
    /// the same wedge vertex in sector 5 − j, 11 − j and j + 6 (mod 12).
    ///
    /// ```
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.4, 0.04, 600)).unwrap();
    /// let images = c.symmetry.mirror_images();
    /// let p = c.surface.positions();
    /// for (v, [a, b, ab]) in images.iter().enumerate() {
    ///     let (q, ra, rb, rab) = (p[v], p[*a as usize], p[*b as usize], p[*ab as usize]);
    ///     assert!((ra - nalgebra::Vector3::new(-q.x, q.y, q.z)).norm() < 1e-12);
    ///     assert!((rb - nalgebra::Vector3::new(q.x, -q.y, q.z)).norm() < 1e-12);
    ///     assert!((rab - nalgebra::Vector3::new(-q.x, -q.y, q.z)).norm() < 1e-12);
    /// }
    /// ```
    pub fn mirror_images(&self) -> Vec<[u32; 3]> {
        let nw = self.n_wedge_vertices;
        let image = |i: u32, j: usize| self.sector_vertices[j * nw + i as usize];
        self.wedge_vertex
            .iter()
            .zip(&self.vertex_sector)
            .map(|(&i, &j)| {
                let j = j as usize;
                [
                    image(i, (17 - j) % 12),
                    image(i, 11 - j),
                    image(i, (j + 6) % 12),
                ]
            })
            .collect()
    }
}

/// Maps a point of the fundamental wedge to sector `j`.
pub fn sector_map(j: usize, x: f64, y: f64) -> (f64, f64) {
    let (mut px, mut py) = (x, y);
    if j % 2 == 1 {
        // Reflection across θ = π/6: θ → π/3 − θ.
        let (c, s) = (0.5, 0.866_025_403_784_438_6);
        let (rx, ry) = (c * px + s * py, s * px - c * py);
        px = rx;
        py = ry;
    }
    let m = (j / 2) as f64;
    let (s, c) = (m * PI / 3.0).sin_cos();
    (c * px - s * py, s * px + c * py)
}

/// The generated composite vesicle.
#[derive(Debug, Clone)]
pub struct CompositeMesh {
    /// The closed surface, solid facets labelled [`Region::Solid`].
    pub surface: Surface,
    /// Positions at generation: the solid facets here are flat and unstrained, the reference
    /// state of the strain energy (eqs M2, S6A).
    pub reference_positions: Vec<Vector3<f64>>,
    /// The outline actually meshed (eq M1, final `r0` in units of R).
    pub outline: Outline,
    /// The spec it was built from.
    pub spec: CompositeSpec,
    /// Radius ρ of the flat top.
    pub disk_radius: f64,
    /// Depth of the spherical bottom below the flat top (= ρ for a hemisphere).
    pub cap_depth: f64,
    /// Target edge length at the outline, h0.
    pub outline_edge: f64,
    /// Background edge length, h_bg.
    pub background_edge: f64,
    /// The fluid-solid boundary loop (solid on the left, counter-clockwise seen from +z).
    pub boundary_loop: Vec<u32>,
    /// D6 + mirror bookkeeping.
    pub symmetry: WedgeSymmetry,
}

impl CompositeMesh {
    /// Surface Evolver form factors `[s11, s12, s22]` of the reference (flat) shape of facet
    /// `f`: dot products of its reference sides `v2 − v1`, `v3 − v1` (method `linear_elastic`).
    pub fn reference_form_factors(&self, f: usize) -> [f64; 3] {
        geometry::form_factors(&self.reference_positions, self.surface.triangles()[f])
    }

    /// Solid area fraction of the current surface.
    pub fn solid_fraction(&self) -> f64 {
        self.surface.region_area(Region::Solid) / self.surface.area()
    }
}

/// Builds the composite-vesicle mesh (SI section 4, steps 1-4).
///
/// ```
/// let spec = mesh::CompositeSpec::new(2.1, 0.04, 2000);
/// let m = mesh::composite_vesicle(&spec).unwrap();
/// assert!((m.solid_fraction() - 0.04).abs() < 1e-12);
/// assert!((m.surface.area() - 4.0 * std::f64::consts::PI).abs() < 1e-12);
/// ```
pub fn composite_vesicle(spec: &CompositeSpec) -> Result<CompositeMesh> {
    spec.validate()?;
    // Step 1: the flat top and the bottom cap, sized around a first guess of the outline
    // (eq M1 at the analytic solid area); the bottom wedge and the discrete total area.
    let guess = Outline::with_area(spec.alpha, spec.phi_s * 4.0 * PI)?;
    let lay = cap::layout(guess.outer_radius(), spec)?;
    let rho = lay.rho;
    let sizing = Sizing::new(spec, &guess, rho);
    let guess_line = sizing.sized(sizing.thetas.iter().map(|&t| guess.point(t)));
    let (rim_theta, h_rim) = cap::rim_samples(rho, &|p| sizing.top(p, &guess_line));
    let bottom_cap = cap::Cap::new(&lay, &sizing, h_rim);
    let (bottom, bottom_rim) = bottom_cap.mesh(&rim_theta, spec.smoothing_passes)?;
    let area_total = 12.0 * bottom_cap.wedge_area(&bottom, &rim_theta, rho);
    // Steps 2-3: the outline enclosing exactly φs of the discrete area, its band, the top wedge.
    let (outline, line) = top::fitted_outline(spec, &guess, &sizing.thetas, area_total, rho)?;
    let sized_line = sizing.sized(line.iter().copied());
    let size_top = |p: [f64; 2]| sizing.top(p, &sized_line);
    let (top, top_rim) = match spec.rim_layer_width {
        None => top::mesh_top(spec, &outline, &line, &rim_theta, rho, &size_top)?,
        Some(l) => {
            banded::mesh_top_banded(spec, &line, l, sizing.h0, h_rim, &rim_theta, rho, &size_top)?
        }
    };
    // Step 4: the facets inside the outline are solid; the 12 sectors; the area 4πR².
    let w = assemble::wedge(
        &top,
        top_rim,
        &bottom,
        bottom_rim,
        &bottom_cap,
        &sizing.thetas,
        &line,
    );
    let (surface, scale, boundary_loop, symmetry) =
        assemble::rescaled_surface(assemble::replicate(&w))?;
    Ok(CompositeMesh {
        reference_positions: surface.positions().to_vec(),
        surface,
        outline: Outline {
            a: outline.a,
            r0: outline.r0 * scale,
        },
        spec: spec.clone(),
        disk_radius: rho * scale,
        cap_depth: lay.cap_depth * scale,
        outline_edge: sizing.h0 * scale,
        background_edge: sizing.h_bg * scale,
        boundary_loop,
        symmetry,
    })
}
