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

use crate::error::{MeshError, Result};
use crate::geometry;
use crate::outline::Outline;
use crate::planar::{self, b_point, mesh_wedge, DIR_B, LAYER, ON_A, ON_B, ORIGIN, OUTLINE, RIM};
use crate::surface::Surface;
use crate::topology::Region;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Parameters of the composite-vesicle mesh (all lengths in units of R, 4πR² = total area).
#[derive(Debug, Clone, PartialEq)]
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

struct Layout {
    rho: f64,
    cap_depth: f64,
    sphere_radius: f64,
    center_z: f64,
}

fn layout(outer_radius: f64, spec: &CompositeSpec) -> Result<Layout> {
    // Total analytic area π(2ρ² + d²) = 4π, with cap depth d (d = ρ: hemisphere).
    let kappa = 0.85;
    let rho_hemi = (4.0f64 / 3.0).sqrt();
    let (rho, d) = if outer_radius <= kappa * rho_hemi {
        (rho_hemi, rho_hemi)
    } else {
        let rho = outer_radius / kappa;
        if rho * rho > 1.98 {
            return Err(MeshError::OutlineDoesNotFit {
                outer_radius,
                disk_radius: 1.98f64.sqrt() * kappa,
                phi_s: spec.phi_s,
                alpha: spec.alpha,
            });
        }
        (rho, (4.0 - 2.0 * rho * rho).sqrt())
    };
    let rc = (rho * rho + d * d) / (2.0 * d);
    Ok(Layout {
        rho,
        cap_depth: d,
        sphere_radius: rc,
        center_z: rc - d,
    })
}

/// Graded size over the outline samples `(P_k, h_k)`: `min_k min(h_k + γ_f d_k, max(h_k, h0) + γ d_k)`
/// with `d_k = |p − P_k|`. The band grows by γ per unit distance from the outline spacing `h0`;
/// where the outline is sampled finer than `h0` (notches, creases, curved tips) the size first
/// returns to `h0` at the faster rate `γ_f = max(γ, FAST_GRADING)`, so that resolving a notch
/// does not refine a wide disk around it.
fn graded_size(p: [f64; 2], samples: &[([f64; 2], f64)], gamma: f64, h0: f64) -> f64 {
    let fast = gamma.max(FAST_GRADING);
    samples
        .iter()
        .map(|(q, h)| {
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            (h + fast * d).min(h.max(h0) + gamma * d)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Spacing of the flat top's mirror-line vertices relative to the size field. The mirror-line
/// edges are constraint edges that the angle refinement may not split; sampled at the full
/// size, interior triangles next to them keep circumcenters inside their diametral circles
/// and stay skinny (measured 10.8° at α 2.77, φs 0.195; 14.5° worst over 80 random specs at
/// 0.7).
const MIRROR_SPACING: f64 = 0.7;

/// Growth rate of the size field away from outline samples finer than the band spacing.
const FAST_GRADING: f64 = 0.5;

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
    let a_total = 4.0 * PI;
    let guess = Outline::with_area(spec.alpha, spec.phi_s * a_total)?;
    let lay = layout(guess.outer_radius(), spec)?;
    let rho = lay.rho;
    let h_bg = spec.background_edge();
    let h0 = spec.outline_edge_for(&guess);
    let gamma = spec.grading;
    let wedge = PI / 6.0;

    // Outline samples (θ_k), spaced by the curvature-aware size h(θ) ≤ h0 (see
    // `OutlineSpacing`): the notches of strongly petaled outlines (radius of curvature
    // 0.005 r0 at α = 3.5) and the narrow fluid creases between petals are resolved.
    let spacing = OutlineSpacing::new(&guess, h0, rho, spec.refinement);
    let h_out = |t: f64| spacing.at(t);
    let thetas: Vec<f64> =
        planar::sample_by_size(&|u| guess.speed(u * wedge) * wedge, &|u| h_out(u * wedge))
            .into_iter()
            .map(|u| u * wedge)
            .collect();
    let guess_line: Vec<([f64; 2], f64)> =
        thetas.iter().map(|&t| (guess.point(t), h_out(t))).collect();
    let size_top = |p: [f64; 2]| h_bg.min(graded_size(p, &guess_line, gamma, h0));

    // Rim samples shared by top and bottom.
    let rim_theta: Vec<f64> = planar::sample_by_size(&|_| rho * wedge, &|u| {
        let t = u * wedge;
        size_top([rho * t.cos(), rho * t.sin()])
    })
    .into_iter()
    .map(|u| u * wedge)
    .collect();
    let h_rim = rim_theta
        .iter()
        .map(|t| size_top([rho * t.cos(), rho * t.sin()]))
        .fold(f64::INFINITY, f64::min);

    // ---- Bottom wedge, in stereographic coordinates (conformal, so shapes are kept). ----
    let (rc, zc) = (lay.sphere_radius, lay.center_z);
    let s_rim = 2.0 * rc * rho / (rc + zc);
    let phi_rim = 2.0 * (s_rim / (2.0 * rc)).atan();
    let size_bottom = |q: [f64; 2]| {
        let s = q[0].hypot(q[1]);
        let phi = 2.0 * (s / (2.0 * rc)).atan();
        let h = h_bg.min(h_rim + gamma * rc * (phi_rim - phi).max(0.0));
        h * (1.0 + s * s / (4.0 * rc * rc))
    };
    let lift = |q: [f64; 2]| -> Vector3<f64> {
        let t2 = (q[0] * q[0] + q[1] * q[1]) / (4.0 * rc * rc);
        let k = 1.0 / (1.0 + t2);
        Vector3::new(q[0] * k, q[1] * k, zc - rc * (1.0 - t2) * k)
    };
    let (bottom, bottom_rim) = {
        let mut pts = vec![[0.0, 0.0]];
        let mut fl = vec![ORIGIN];
        let mut cons = Vec::new();
        let mut chain_a = vec![0usize];
        let mut chain_b = vec![0usize];
        for (dir, flag, chain) in [
            ([1.0, 0.0], ON_A, &mut chain_a),
            (DIR_B, ON_B, &mut chain_b),
        ] {
            let us = planar::sample_by_size(&|_| s_rim, &|u| {
                size_bottom([u * s_rim * dir[0], u * s_rim * dir[1]])
            });
            for &u in &us[1..us.len() - 1] {
                pts.push(if flag == ON_B {
                    b_point(u * s_rim, s_rim)
                } else {
                    [u * s_rim * dir[0], u * s_rim * dir[1]]
                });
                fl.push(flag);
                chain.push(pts.len() - 1);
            }
        }
        let rim_start = pts.len();
        for (k, &t) in rim_theta.iter().enumerate() {
            pts.push([s_rim * t.cos(), s_rim * t.sin()]);
            let mut f = RIM;
            if k == 0 {
                f |= ON_A;
                pts.last_mut().unwrap()[1] = 0.0;
            }
            if k + 1 == rim_theta.len() {
                f |= ON_B;
                *pts.last_mut().unwrap() = [s_rim * DIR_B[0], s_rim * DIR_B[1]];
            }
            fl.push(f);
        }
        chain_a.push(rim_start);
        chain_b.push(rim_start + rim_theta.len() - 1);
        for c in [&chain_a, &chain_b] {
            cons.extend(c.windows(2).map(|w| [w[0], w[1]]));
        }
        cons.extend((rim_start..rim_start + rim_theta.len() - 1).map(|k| [k, k + 1]));
        let m = mesh_wedge(
            pts,
            fl,
            &cons,
            &size_bottom,
            spec.smoothing_passes,
            angle_limit(),
            400_000,
            s_rim,
        )?;
        let m = snap_b(m, None);
        (m, rim_start)
    };
    let bottom_area_wedge: f64 = bottom
        .triangles
        .iter()
        .map(|t| {
            let p = t.map(|v| lift(bottom.points[v as usize]));
            0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm()
        })
        .sum();
    // Top disk area: the rim polygon (fan from the centre).
    let top_area_wedge: f64 = rim_theta
        .windows(2)
        .map(|w| 0.5 * rho * rho * (w[1] - w[0]).sin())
        .sum();
    let area_total = 12.0 * (bottom_area_wedge + top_area_wedge);

    // ---- Final r0: the outline polygon encloses exactly φs of the discrete total area. ----
    let unit = Outline {
        a: guess.a,
        r0: 1.0,
    };
    let unit_poly_wedge: f64 = thetas
        .windows(2)
        .map(|w| 0.5 * unit.radius(w[0]) * unit.radius(w[1]) * (w[1] - w[0]).sin())
        .sum();
    let r0 = (spec.phi_s * area_total / (12.0 * unit_poly_wedge)).sqrt();
    let outline = Outline { a: guess.a, r0 };
    let line: Vec<[f64; 2]> = thetas
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            if k + 1 == thetas.len() {
                let r = outline.radius(t);
                [r * DIR_B[0], r * DIR_B[1]]
            } else {
                outline.point(t)
            }
        })
        .collect();
    if outline.outer_radius() > 0.97 * rho {
        return Err(MeshError::OutlineDoesNotFit {
            outer_radius: outline.outer_radius(),
            disk_radius: rho,
            phi_s: spec.phi_s,
            alpha: spec.alpha,
        });
    }
    let sized_line: Vec<([f64; 2], f64)> = line
        .iter()
        .zip(&thetas)
        .map(|(p, &t)| (*p, h_out(t)))
        .collect();
    let size_top = |p: [f64; 2]| h_bg.min(graded_size(p, &sized_line, gamma, h0));

    // ---- Top wedge (flat). ----
    let (top, top_rim) = {
        let mut pts = vec![[0.0, 0.0]];
        let mut fl = vec![ORIGIN];
        let mut cons = Vec::new();
        let (r_a, r_b) = (outline.outer_radius(), outline.inner_radius());
        let mut chain_a = vec![0usize];
        let mut chain_b = vec![0usize];
        let mut chain_a_out = Vec::new();
        let mut chain_b_out = Vec::new();
        let push_line = |pts: &mut Vec<[f64; 2]>,
                         fl: &mut Vec<u8>,
                         chain: &mut Vec<usize>,
                         dir: [f64; 2],
                         from: f64,
                         to: f64,
                         flag: u8| {
            let us = planar::sample_by_size(&|_| to - from, &|u| {
                let s = from + u * (to - from);
                MIRROR_SPACING * size_top([s * dir[0], s * dir[1]])
            });
            for &u in &us[1..us.len() - 1] {
                let s = from + u * (to - from);
                pts.push(if flag == ON_B {
                    b_point(s, rho)
                } else {
                    [s * dir[0], s * dir[1]]
                });
                fl.push(flag);
                chain.push(pts.len() - 1);
            }
        };
        // First row of the band: on each side of the outline an offset chain through the
        // apexes of equilateral triangles on the inner outline edges. The end edges (which
        // meet a mirror line at a right angle) get instead an isosceles right triangle whose
        // apex is the chain's end point on the mirror line, one edge length from the outline:
        // its angles stay near 90° and 45° however much the outline turns there.
        let n_line = line.len();
        let e_a = dist(line[0], line[1]);
        let e_b = dist(line[n_line - 2], line[n_line - 1]);
        push_line(
            &mut pts,
            &mut fl,
            &mut chain_a,
            [1.0, 0.0],
            0.0,
            r_a - e_a,
            ON_A,
        );
        pts.push([r_a - e_a, 0.0]);
        fl.push(ON_A | LAYER);
        chain_a.push(pts.len() - 1);
        push_line(&mut pts, &mut fl, &mut chain_b, DIR_B, 0.0, r_b - e_b, ON_B);
        pts.push(b_point(r_b - e_b, rho));
        fl.push(ON_B | LAYER);
        chain_b.push(pts.len() - 1);
        let (solid_end_a, solid_end_b) = (chain_a[chain_a.len() - 1], chain_b[chain_b.len() - 1]);
        let out_start = pts.len();
        for (k, p) in line.iter().enumerate() {
            if k + 1 == line.len() {
                pts.push(b_point(outline.inner_radius(), rho));
            } else {
                pts.push(*p);
            }
            let mut f = OUTLINE;
            if k == 0 {
                f |= ON_A;
            }
            if k + 1 == line.len() {
                f |= ON_B;
            }
            fl.push(f);
        }
        let out_end = pts.len() - 1;
        chain_a.push(out_start);
        chain_b.push(out_end);
        chain_a_out.push(out_start);
        chain_b_out.push(out_end);
        pts.push([r_a + e_a, 0.0]);
        fl.push(ON_A | LAYER);
        chain_a_out.push(pts.len() - 1);
        pts.push(b_point(r_b + e_b, rho));
        fl.push(ON_B | LAYER);
        chain_b_out.push(pts.len() - 1);
        let (fluid_end_a, fluid_end_b) = (pts.len() - 2, pts.len() - 1);
        push_line(
            &mut pts,
            &mut fl,
            &mut chain_a_out,
            [1.0, 0.0],
            r_a + e_a,
            rho,
            ON_A,
        );
        push_line(
            &mut pts,
            &mut fl,
            &mut chain_b_out,
            DIR_B,
            r_b + e_b,
            rho,
            ON_B,
        );
        // The offset chains (solid side on the left of the counter-clockwise outline).
        for (side, start, end) in [
            (1.0, solid_end_a, solid_end_b),
            (-1.0, fluid_end_a, fluid_end_b),
        ] {
            let mut chain = vec![start];
            for k in 1..n_line - 2 {
                let (p, q) = (line[k], line[k + 1]);
                let h = 0.5 * 3f64.sqrt() * side;
                pts.push([
                    0.5 * (p[0] + q[0]) - h * (q[1] - p[1]),
                    0.5 * (p[1] + q[1]) + h * (q[0] - p[0]),
                ]);
                fl.push(LAYER);
                chain.push(pts.len() - 1);
            }
            chain.push(end);
            cons.extend(chain.windows(2).map(|w| [w[0], w[1]]));
        }
        let rim_start = pts.len();
        for (k, &t) in rim_theta.iter().enumerate() {
            let mut p = [rho * t.cos(), rho * t.sin()];
            let mut f = RIM;
            if k == 0 {
                f |= ON_A;
                p[1] = 0.0;
            }
            if k + 1 == rim_theta.len() {
                f |= ON_B;
                p = [rho * DIR_B[0], rho * DIR_B[1]];
            }
            pts.push(p);
            fl.push(f);
        }
        chain_a_out.push(rim_start);
        chain_b_out.push(rim_start + rim_theta.len() - 1);
        for c in [&chain_a, &chain_b, &chain_a_out, &chain_b_out] {
            cons.extend(c.windows(2).map(|w| [w[0], w[1]]));
        }
        cons.extend((out_start..out_end).map(|k| [k, k + 1]));
        cons.extend((rim_start..rim_start + rim_theta.len() - 1).map(|k| [k, k + 1]));
        let m = mesh_wedge(
            pts,
            fl,
            &cons,
            &size_top,
            spec.smoothing_passes,
            angle_limit(),
            400_000,
            rho,
        )?;
        let m = snap_b(m, Some(line[line.len() - 1]));
        (m, rim_start)
    };

    // ---- Assemble the wedge in 3D: top vertices, then bottom vertices off the rim. ----
    let nt = top.points.len();
    let mut wpos: Vec<[f64; 3]> = top.points.iter().map(|p| [p[0], p[1], 0.0]).collect();
    let mut wflags = top.flags.clone();
    let mut bmap = vec![u32::MAX; bottom.points.len()];
    for (i, p) in bottom.points.iter().enumerate() {
        if bottom.flags[i] & RIM != 0 {
            bmap[i] = (top_rim + (i - bottom_rim)) as u32;
        } else {
            let q = lift(*p);
            bmap[i] = wpos.len() as u32;
            wpos.push([q.x, q.y, q.z]);
            wflags.push(bottom.flags[i]);
        }
    }
    let seg_of = |theta: f64| -> usize {
        match thetas.binary_search_by(|t| t.partial_cmp(&theta).unwrap()) {
            Ok(k) => k.min(thetas.len() - 2),
            Err(k) => k.clamp(1, thetas.len() - 1) - 1,
        }
    };
    let mut wtris: Vec<([u32; 3], Region, bool)> = Vec::new();
    for t in &top.triangles {
        let p = t.map(|v| top.points[v as usize]);
        let c = [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ];
        let k = seg_of(c[1].atan2(c[0]).clamp(0.0, wedge));
        let (a, b) = (line[k], line[k + 1]);
        let inside = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0.0;
        let region = if inside { Region::Solid } else { Region::Fluid };
        wtris.push((*t, region, true));
    }
    for t in &bottom.triangles {
        wtris.push((t.map(|v| bmap[v as usize]), Region::Fluid, false));
    }
    let nw = wpos.len();
    debug_assert!(nw >= nt);

    // ---- Replicate to the 12 sectors, merging mirror-line vertices. ----
    let mut global = vec![u32::MAX; 12 * nw];
    let mut sector_ids = vec![u32::MAX; 12 * nw];
    let mut positions: Vec<Vector3<f64>> = Vec::with_capacity(12 * nw);
    let mut wedge_vertex = Vec::with_capacity(12 * nw);
    let mut vertex_sector = Vec::with_capacity(12 * nw);
    for j in 0..12 {
        for i in 0..nw {
            let f = wflags[i];
            let key = if f == ORIGIN {
                i
            } else if f & ON_A != 0 {
                let l = if j % 2 == 0 { j } else { (j + 1) % 12 };
                l * nw + i
            } else if f & ON_B != 0 {
                let l = if j % 2 == 0 { j + 1 } else { j };
                l * nw + i
            } else {
                usize::MAX
            };
            let id = if key != usize::MAX && global[key] != u32::MAX {
                global[key]
            } else {
                let (x, y) = sector_map(j, wpos[i][0], wpos[i][1]);
                positions.push(Vector3::new(x, y, wpos[i][2]));
                wedge_vertex.push(i as u32);
                vertex_sector.push(j as u8);
                let id = (positions.len() - 1) as u32;
                if key != usize::MAX {
                    global[key] = id;
                }
                id
            };
            sector_ids[j * nw + i] = id;
        }
    }
    let mut triangles = Vec::with_capacity(12 * wtris.len());
    let mut regions = Vec::with_capacity(12 * wtris.len());
    let mut wedge_facet = Vec::with_capacity(12 * wtris.len());
    let mut facet_sector = Vec::with_capacity(12 * wtris.len());
    for j in 0..12 {
        for (fi, (t, region, is_top)) in wtris.iter().enumerate() {
            let g = t.map(|v| sector_ids[j * nw + v as usize]);
            // Top facets are counter-clockwise seen from +z (outward); bottom ones reversed;
            // mirror images flip orientation.
            let flip = (!*is_top) ^ (j % 2 == 1);
            triangles.push(if flip { [g[0], g[2], g[1]] } else { g });
            regions.push(*region);
            wedge_facet.push(fi as u32);
            facet_sector.push(j as u8);
        }
    }

    // ---- Rescale to a discrete total area of exactly 4π (R = 1). ----
    let surface0 = Surface::new(positions, triangles, regions)?;
    let scale = (4.0 * PI / surface0.area()).sqrt();
    let positions: Vec<Vector3<f64>> = surface0.positions().iter().map(|p| p * scale).collect();
    let surface = Surface::from_topology(positions, surface0.topology().clone())?;
    surface.topology().check_sphere()?;
    let loops = surface.topology().boundary_loops()?;
    if loops.len() != 1 {
        return Err(MeshError::Generation(format!(
            "expected one fluid-solid boundary loop, found {}",
            loops.len()
        )));
    }
    let outline = Outline {
        a: outline.a,
        r0: outline.r0 * scale,
    };
    let symmetry = WedgeSymmetry {
        n_wedge_vertices: nw,
        wedge_vertex,
        vertex_sector,
        wedge_facet,
        facet_sector,
        on_mirror_a: wflags.iter().map(|f| f & ON_A != 0).collect(),
        on_mirror_b: wflags.iter().map(|f| f & ON_B != 0).collect(),
    };
    Ok(CompositeMesh {
        reference_positions: surface.positions().to_vec(),
        surface,
        outline,
        spec: spec.clone(),
        disk_radius: rho * scale,
        cap_depth: lay.cap_depth * scale,
        outline_edge: h0 * scale,
        background_edge: h_bg * scale,
        boundary_loop: loops.into_iter().next().unwrap(),
        symmetry,
    })
}

fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
    (p[0] - q[0]).hypot(p[1] - q[1])
}

/// Curvature-aware spacing of the outline samples over the wedge `0 ≤ θ ≤ π/6`.
///
/// The raw size at θ is the smallest of `h0`, `C_CURV ρ(θ)` (ρ the radius of curvature of
/// eq M1, so each outline edge turns by at most `C_CURV` radians), `C_CREASE √(d² + ρ_n²)`
/// (d the distance to the mirror line θ = π/6 and ρ_n the notch radius: the fluid crease
/// between two petals is 2d wide, and the band's offset row must fit inside it) and half the
/// gap to the rim, and at most a quarter of the wedge's arc. It is then limited to grow by at most `GROWTH` per unit arc length, so that
/// adjacent outline edges differ by a ratio of at most about `1 + GROWTH`.
struct OutlineSpacing {
    theta: Vec<f64>,
    h: Vec<f64>,
}

const C_CURV: f64 = 0.4;
const C_CREASE: f64 = 0.5;
const GROWTH: f64 = 0.25;

impl OutlineSpacing {
    /// The spacing for outline edge `h0` with every geometric bound and the growth rate
    /// divided by `refinement` (the table of `h0 · refinement`, divided by `refinement`: all
    /// bounds are sizes and the growth limit is homogeneous, so this scales the whole spacing).
    fn new(outline: &Outline, h0: f64, rho: f64, refinement: f64) -> Self {
        let mut spacing = Self::unrefined(outline, h0 * refinement, rho);
        spacing.h.iter_mut().for_each(|h| *h /= refinement);
        spacing
    }

    fn unrefined(outline: &Outline, h0: f64, rho: f64) -> Self {
        let n = 4000;
        let wedge = PI / 6.0;
        let theta: Vec<f64> = (0..=n).map(|i| wedge * i as f64 / n as f64).collect();
        let s: Vec<f64> = std::iter::once(0.0)
            .chain(theta.windows(2).scan(0.0, |acc, w| {
                *acc += outline.speed(0.5 * (w[0] + w[1])) * (w[1] - w[0]);
                Some(*acc)
            }))
            .collect();
        let arc = s[n];
        let rho_notch = 1.0 / outline.curvature(wedge);
        // Pointwise bounds.
        let raw: Vec<f64> = theta
            .iter()
            .map(|&t| {
                let r = outline.radius(t);
                let d = r * (wedge - t).sin();
                let curv = outline.curvature(t);
                let mut v = h0
                    .min(C_CREASE * d.hypot(rho_notch))
                    .min(0.5 * (rho - r))
                    .min(arc / 4.0);
                if curv > 0.0 {
                    v = v.min(C_CURV / curv);
                }
                v
            })
            .collect();
        // The curvature of eq M1 varies faster than the spacing near the notches (×14 over
        // the last 5% of the wedge at α = 3.5): bound each edge by the smallest raw size
        // within one edge length on either side, so no edge spans a sharper stretch.
        let mut h = window_min(&s, &raw, &raw);
        let grade = |h: &mut Vec<f64>| {
            for i in 1..=n {
                h[i] = h[i].min(h[i - 1] + GROWTH * (s[i] - s[i - 1]));
            }
            for i in (0..n).rev() {
                h[i] = h[i].min(h[i + 1] + GROWTH * (s[i + 1] - s[i]));
            }
        };
        grade(&mut h);
        // Uniform spacing over the two edges next to each mirror line, where the band ends in
        // an isosceles right triangle whose neighbour needs equal edges.
        for end in [0, n] {
            let reach = 2.5 * h[end];
            let near: Vec<usize> = (0..=n)
                .filter(|&i| (s[i] - s[end]).abs() <= reach)
                .collect();
            let m = near.iter().map(|&i| h[i]).fold(f64::INFINITY, f64::min);
            for i in near {
                h[i] = m;
            }
        }
        grade(&mut h);
        OutlineSpacing { theta, h }
    }

    /// Spacing at θ (linear interpolation in the table).
    fn at(&self, t: f64) -> f64 {
        let n = self.theta.len() - 1;
        let x = (t / self.theta[n]).clamp(0.0, 1.0) * n as f64;
        let i = (x.floor() as usize).min(n - 1);
        let f = x - i as f64;
        self.h[i] * (1.0 - f) + self.h[i + 1] * f
    }
}

/// `out[i] = min { v[j] : |s[j] − s[i]| ≤ radius[i] }` on the increasing grid `s`.
fn window_min(s: &[f64], v: &[f64], radius: &[f64]) -> Vec<f64> {
    (0..s.len())
        .map(|i| {
            let lo = s.partition_point(|&x| x < s[i] - radius[i]);
            let hi = s.partition_point(|&x| x <= s[i] + radius[i]);
            v[lo..hi].iter().copied().fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Minimum-angle target of the Delaunay refinement (degrees).
fn angle_limit() -> f64 {
    28.0
}

/// Snaps the (bulged) θ = π/6 mirror-line vertices back onto the exact line; the outline end
/// point returns to its exact place on eq M1.
fn snap_b(mut m: planar::PlanarMesh, outline_end: Option<[f64; 2]>) -> planar::PlanarMesh {
    for (p, &f) in m.points.iter_mut().zip(&m.flags) {
        if f & ON_B != 0 && f != ORIGIN {
            match outline_end {
                Some(q) if f & OUTLINE != 0 => *p = q,
                _ => {
                    let s = p[0] * DIR_B[0] + p[1] * DIR_B[1];
                    *p = [s * DIR_B[0], s * DIR_B[1]];
                }
            }
        }
    }
    m
}
