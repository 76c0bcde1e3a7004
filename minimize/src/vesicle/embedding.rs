//! A starting shape for the composite vesicle at the requested reduced volume.
//!
//! The mesh of SI section 4 is a flat disk on a spherical cap (v̄ ≈ 0.77), with a 90°
//! crease at the rim. Ramping v̄ from there to the paper's 0.98–0.995 takes the fluid
//! through large shape changes, and at strongly petaled outlines (α ≥ 2.1) the first
//! steps already fold facets at the crease (measured: α = 2.1, φs = 0.08, 10⁴ facets,
//! the ramp stuck at v̄ = 0.7696). The minimum does not depend on where the
//! minimisation starts, so [`two_cap_embedding`] re-embeds the same mesh (same
//! topology, same flat reference of the solid) as two spherical caps glued along a
//! rim circle of radius ρ₀ ≥ 1.05 × the outline's outer radius:
//!
//! - the upper cap (height h₁, curvature κ₁ = 2h₁/(ρ₀² + h₁²), flat when h₁ = 0)
//!   carries the solid, mapped by the azimuthal equal-area projection (the solid's
//!   area is exact; its strain is a pure shear of order (κ₁ r)²/8, zero when flat) and
//!   the fluid between the outline and the rim;
//! - the lower cap (height h₂, from the total area 4π) carries the rest of the fluid,
//!   placed by its meridional arclength from the outline, rescaled per azimuth, so
//!   the graded band along the outline keeps its spacing.
//!
//! h₁ runs from the sliced sphere (h₁ = 0, lowest v̄ of the family) to the round
//! sphere (v̄ = 1); it is chosen by bisection so that the *discrete* v̄ of the
//! embedded mesh is the requested one. Below the sliced sphere's v̄ the rim widens
//! at h₁ = 0.

use std::f64::consts::PI;

use mesh::{CompositeMesh, VertexClass};
use nalgebra::Vector3;

/// The two-cap shape: rim radius ρ₀, upper cap height h₁ ≥ 0, lower cap height h₂.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoCaps {
    /// Rim radius ρ₀.
    pub rim_radius: f64,
    /// Height of the upper (solid-carrying) cap above the rim plane; 0 is flat.
    pub upper_height: f64,
    /// Depth of the lower cap below the rim plane.
    pub lower_height: f64,
}

impl TwoCaps {
    /// The shape with rim ρ₀ and upper height h₁ whose total area is 4π, if any.
    ///
    /// ```
    /// // ρ₀ = 1 with h₁ = 1 is the unit sphere cut at its equator.
    /// let c = minimize::embedding::TwoCaps::with_unit_radius_area(1.0, 1.0).unwrap();
    /// assert!((c.lower_height - 1.0).abs() < 1e-12 && (c.reduced_volume() - 1.0).abs() < 1e-12);
    /// ```
    pub fn with_unit_radius_area(rim_radius: f64, upper_height: f64) -> Option<Self> {
        let h2sq = 4.0 - 2.0 * rim_radius * rim_radius - upper_height * upper_height;
        (h2sq > 0.0).then(|| Self {
            rim_radius,
            upper_height,
            lower_height: h2sq.sqrt(),
        })
    }

    /// Total area π(2ρ₀² + h₁² + h₂²) (cap area π(ρ² + h²)).
    pub fn area(&self) -> f64 {
        let r2 = self.rim_radius * self.rim_radius;
        PI * (2.0 * r2 + self.upper_height.powi(2) + self.lower_height.powi(2))
    }

    /// Enclosed volume Σ πh(3ρ₀² + h²)/6 over both caps.
    pub fn volume(&self) -> f64 {
        let r2 = self.rim_radius * self.rim_radius;
        let cap = |h: f64| PI * h * (3.0 * r2 + h * h) / 6.0;
        cap(self.upper_height) + cap(self.lower_height)
    }

    /// Reduced volume √(36π) V / A^{3/2}.
    pub fn reduced_volume(&self) -> f64 {
        (36.0 * PI).sqrt() * self.volume() / self.area().powf(1.5)
    }
}

/// Curvature 2h/(ρ² + h²) and meridian length (pole to rim) of a cap.
fn cap_curvature_length(rho: f64, h: f64) -> (f64, f64) {
    let kappa = 2.0 * h / (rho * rho + h * h);
    let half_angle = 2.0 * h.atan2(rho);
    let length = if kappa * rho < 1e-8 {
        rho
    } else {
        half_angle / kappa
    };
    (kappa, length)
}

/// Radius and drop below the pole of the point at meridian arclength σ on a cap of
/// curvature κ.
fn cap_point(kappa: f64, sigma: f64) -> (f64, f64) {
    let phi = kappa * sigma;
    if phi.abs() < 1e-6 {
        (sigma * (1.0 - phi * phi / 6.0), 0.5 * sigma * phi)
    } else {
        (phi.sin() / kappa, (1.0 - phi.cos()) / kappa)
    }
}

/// Geodesic radius on a cap of curvature κ enclosing the area of a flat disk of
/// radius r (azimuthal equal-area projection).
fn equal_area_radius(kappa: f64, r: f64) -> f64 {
    let u = kappa * r;
    if u < 1e-6 {
        r * (1.0 + u * u / 24.0)
    } else {
        (1.0 - 0.5 * u * u).clamp(-1.0, 1.0).acos() / kappa
    }
}

/// The two-cap family member with analytic v̄ equal to `reduced_volume` (h₁ by
/// bisection at ρ₀ = 1.05 r\_max, or ρ₀ widened at h₁ = 0 below that family).
///
/// ```
/// let m = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.0, 0.08, 1000)).unwrap();
/// let c = minimize::embedding::two_caps(&m, 0.99);
/// assert!((c.reduced_volume() - 0.99).abs() < 1e-9);
/// assert!(c.rim_radius > m.outline.outer_radius());
/// ```
pub fn two_caps(mesh: &CompositeMesh, reduced_volume: f64) -> TwoCaps {
    let rho_min = 1.05 * mesh.outline.outer_radius();
    let at = |rho: f64, h1: f64| TwoCaps::with_unit_radius_area(rho, h1);
    let flat = at(rho_min, 0.0).unwrap_or(TwoCaps {
        rim_radius: rho_min,
        upper_height: 0.0,
        lower_height: 0.0,
    });
    if flat.lower_height > 0.0 && flat.reduced_volume() <= reduced_volume {
        // Raise the upper cap up to the round sphere (v̄ = 1, where v̄ peaks), or for
        // a rim wider than the sphere up to the symmetric lens (h₁ = h₂).
        let h_max = if rho_min < 1.0 {
            1.0 - (1.0 - rho_min * rho_min).sqrt()
        } else {
            (2.0 - rho_min * rho_min).max(0.0).sqrt()
        };
        let (mut lo, mut hi) = (0.0, h_max);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            match at(rho_min, mid) {
                Some(c) if c.reduced_volume() < reduced_volume => lo = mid,
                _ => hi = mid,
            }
        }
        return at(rho_min, 0.5 * (lo + hi)).unwrap_or(flat);
    }
    // Widen the flat slice (v̄ → 0 as ρ₀ → √2).
    let (mut lo, mut hi) = (rho_min.min(2f64.sqrt()), 2f64.sqrt());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        match at(mid, 0.0) {
            Some(c) if c.reduced_volume() > reduced_volume => lo = mid,
            _ => hi = mid,
        }
    }
    at(lo, 0.0).unwrap_or(flat)
}

/// Positions of `mesh` on the shape `caps` (see the module docs).
pub fn embed(mesh: &CompositeMesh, caps: &TwoCaps) -> Vec<Vector3<f64>> {
    let rho0 = caps.rim_radius;
    let (k1, l1) = cap_curvature_length(rho0, caps.upper_height);
    let (k2, l2) = cap_curvature_length(rho0, caps.lower_height);
    let (h1, h2) = (caps.upper_height, caps.lower_height);
    // Source layout: flat top z = 0 of radius ρ, spherical cap of depth d below.
    let rho = mesh.disk_radius;
    let d = mesh.cap_depth;
    let rc = (rho * rho + d * d) / (2.0 * d);
    let zc = rc - d;
    // Polar angle of the rim seen from the source cap's centre, measured from −z.
    let psi_rim = (zc / rc).clamp(-1.0, 1.0).acos();
    let outline = &mesh.outline;
    let classes = mesh.surface.vertex_classes();
    let upper = |sigma: f64, ct: f64, st: f64| {
        let (r, drop) = cap_point(k1, sigma);
        Vector3::new(r * ct, r * st, h1 - drop)
    };
    mesh.surface
        .positions()
        .iter()
        .zip(&mesh.reference_positions)
        .zip(classes)
        .map(|((p, q), c)| {
            if *c != VertexClass::Fluid {
                let r = q.x.hypot(q.y);
                let (ct, st) = if r > 0.0 {
                    (q.x / r, q.y / r)
                } else {
                    (1.0, 0.0)
                };
                return upper(equal_area_radius(k1, r), ct, st);
            }
            let theta = p.y.atan2(p.x);
            let (ct, st) = (theta.cos(), theta.sin());
            let rb = outline.radius(theta);
            let s_top = rho - rb;
            let s_total = s_top + rc * psi_rim;
            let s = if p.z.abs() < 1e-12 * rho {
                (p.x.hypot(p.y) - rb).max(0.0)
            } else {
                let q = p - Vector3::new(0.0, 0.0, zc);
                let from_south = (-q.z / q.norm()).clamp(-1.0, 1.0).acos();
                s_top + rc * (psi_rim - from_south).max(0.0)
            };
            let sigma_b = equal_area_radius(k1, rb);
            let t_upper = (l1 - sigma_b).max(0.0);
            let t = s / s_total * (t_upper + l2);
            if t <= t_upper {
                upper(sigma_b + t, ct, st)
            } else {
                let tau = (l2 - (t - t_upper)).max(0.0);
                let (r, rise) = cap_point(k2, tau);
                Vector3::new(r * ct, r * st, -h2 + rise)
            }
        })
        .collect()
}

/// Discrete reduced volume of `mesh` with positions `x`.
fn discrete_reduced_volume(mesh: &CompositeMesh, x: &[Vector3<f64>]) -> f64 {
    mesh::geometry::reduced_volume(x, mesh.surface.topology())
}

/// The two-cap positions of `mesh` whose discrete v̄ is `reduced_volume` (to about
/// 10⁻⁶, by up to eight fixed-point corrections of the analytic target; clamped to the family).
///
/// Solid and boundary vertices are placed by the equal-area map of their flat
/// reference positions; the topology and orientation are those of `mesh`.
///
/// ```
/// let m = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.4, 0.04, 1000)).unwrap();
/// let x = minimize::embedding::two_cap_embedding(&m, 0.99);
/// let v = mesh::geometry::reduced_volume(&x, m.surface.topology());
/// assert!((v - 0.99).abs() < 1e-5);
/// ```
pub fn two_cap_embedding(mesh: &CompositeMesh, reduced_volume: f64) -> Vec<Vector3<f64>> {
    let mut aim = reduced_volume;
    let mut x = embed(mesh, &two_caps(mesh, aim));
    for _ in 0..8 {
        let got = discrete_reduced_volume(mesh, &x);
        if (got - reduced_volume).abs() < 1e-9 {
            break;
        }
        aim = (aim + reduced_volume - got).min(1.0);
        x = embed(mesh, &two_caps(mesh, aim));
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_forms_of_the_caps() {
        // A unit sphere cut anywhere: v̄ = 1, area 4π.
        for rho in [0.2, 0.7, 1.0] {
            let h1 = 1.0 - (1.0f64 - rho * rho).sqrt();
            let c = TwoCaps::with_unit_radius_area(rho, h1).unwrap();
            assert!((c.lower_height - (2.0 - h1)).abs() < 1e-12);
            assert!((c.volume() - 4.0 / 3.0 * PI).abs() < 1e-12);
            assert!((c.reduced_volume() - 1.0).abs() < 1e-12);
        }
        // Flat top on a hemisphere: area 3π scaled; v̄ of the SI mesh shape.
        let c = TwoCaps::with_unit_radius_area((4.0f64 / 3.0).sqrt(), 0.0).unwrap();
        assert!((c.area() - 4.0 * PI).abs() < 1e-12);
        assert!((c.lower_height - c.rim_radius).abs() < 1e-12);
    }

    #[test]
    fn cap_maps_are_consistent() {
        // Equal-area radius: cap area 2π(1 − cos κσ)/κ² = πr².
        let (k, r) = (0.8, 0.6);
        let s = equal_area_radius(k, r);
        assert!((2.0 * PI * (1.0 - (k * s).cos()) / (k * k) - PI * r * r).abs() < 1e-12);
        // Series branches agree with the closed forms at the switch.
        let (a, b) = cap_point(1e-6 / 0.5 * 0.999, 0.5);
        let (c, d) = (
            (0.5f64 * 2e-6).sin() / 2e-6,
            (1.0 - (0.5f64 * 2e-6).cos()) / 2e-6,
        );
        assert!((a - c).abs() < 1e-9 && (b - d).abs() < 1e-9);
    }

    #[test]
    fn embedding_hits_the_reduced_volume_keeps_solid_area_and_never_folds() {
        for (alpha, phi, v) in [
            (1.0, 0.08, 0.995),
            (2.1, 0.08, 0.985),
            (3.5, 0.02, 0.99),
            (3.5, 0.08, 0.9),
        ] {
            let m = mesh::composite_vesicle(&mesh::CompositeSpec::new(alpha, phi, 2000)).unwrap();
            let x = two_cap_embedding(&m, v);
            let mut s = m.surface.clone();
            s.set_positions(&x).unwrap();
            assert!(
                (s.reduced_volume() - v).abs() < 1e-6,
                "α {alpha}: v̄ {}",
                s.reduced_volume()
            );
            let solid = s.region_area(mesh::Region::Solid);
            let reference = m.surface.region_area(mesh::Region::Solid);
            assert!(
                (solid / reference - 1.0).abs() < 5e-3,
                "solid area {solid} vs {reference}"
            );
            assert!(
                (s.area() / (4.0 * PI) - 1.0).abs() < 0.02,
                "area {}",
                s.area()
            );
            let normals = s.facet_normals();
            for &[l, r] in s.topology().edge_facets() {
                assert!(normals[l as usize].dot(&normals[r as usize]) > 0.0);
            }
        }
    }
}
