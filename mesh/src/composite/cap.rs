//! The vesicle's frame before the outline goes in (SI section 4, step 1): the flat top of radius
//! ρ, the spherical bottom over the same rim, the rim samples they share, and the bottom wedge
//! meshed in stereographic coordinates.

use super::spacing::{Sizing, WEDGE};
use super::wedge::{push_mirror_line, push_rim, snap_b, Pslg};
use super::CompositeSpec;
use crate::error::{MeshError, Result};
use crate::planar::{self, mesh_wedge, PlanarMesh, DIR_B, ON_A, ON_B, ORIGIN};
use nalgebra::Vector3;

/// Radii of the flat top and the spherical bottom.
pub(super) struct Layout {
    pub rho: f64,
    pub cap_depth: f64,
    sphere_radius: f64,
    center_z: f64,
}

/// The flat top's radius ρ and the bottom cap for an outline of outer radius `outer_radius`:
/// a hemisphere when the outline fits within 0.85 ρ, else a shallower cap over a wider rim,
/// with the analytic total area π(2ρ² + d²) = 4π (cap depth d).
pub(super) fn layout(outer_radius: f64, spec: &CompositeSpec) -> Result<Layout> {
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

/// The rim samples θ shared by top and bottom, spaced by the top's size field `size_top`, and
/// the smallest size along the rim.
pub(super) fn rim_samples(rho: f64, size_top: &dyn Fn([f64; 2]) -> f64) -> (Vec<f64>, f64) {
    let rim_theta: Vec<f64> = planar::sample_by_size(&|_| rho * WEDGE, &|u| {
        let t = u * WEDGE;
        size_top([rho * t.cos(), rho * t.sin()])
    })
    .into_iter()
    .map(|u| u * WEDGE)
    .collect();
    let h_rim = rim_theta
        .iter()
        .map(|t| size_top([rho * t.cos(), rho * t.sin()]))
        .fold(f64::INFINITY, f64::min);
    (rim_theta, h_rim)
}

/// The spherical bottom in stereographic coordinates q from its lowest point (conformal, so
/// the planar mesher's shapes are kept on the sphere).
pub(super) struct Cap {
    rc: f64,
    zc: f64,
    /// Stereographic radius of the rim.
    pub s_rim: f64,
    phi_rim: f64,
    h_rim: f64,
    h_bg: f64,
    gamma: f64,
}

impl Cap {
    pub fn new(lay: &Layout, sizing: &Sizing, h_rim: f64) -> Self {
        let (rc, zc) = (lay.sphere_radius, lay.center_z);
        let s_rim = 2.0 * rc * lay.rho / (rc + zc);
        Cap {
            rc,
            zc,
            s_rim,
            phi_rim: 2.0 * (s_rim / (2.0 * rc)).atan(),
            h_rim,
            h_bg: sizing.h_bg,
            gamma: sizing.gamma,
        }
    }

    /// The planar size at q: the sphere's size (growing by γ from the rim's, at most h_bg)
    /// divided by the stereographic scale factor.
    pub fn size(&self, q: [f64; 2]) -> f64 {
        let rc = self.rc;
        let s = q[0].hypot(q[1]);
        let phi = 2.0 * (s / (2.0 * rc)).atan();
        let h = self
            .h_bg
            .min(self.h_rim + self.gamma * rc * (self.phi_rim - phi).max(0.0));
        h * (1.0 + s * s / (4.0 * rc * rc))
    }

    /// The point of the sphere at stereographic coordinates q.
    pub fn lift(&self, q: [f64; 2]) -> Vector3<f64> {
        let rc = self.rc;
        let t2 = (q[0] * q[0] + q[1] * q[1]) / (4.0 * rc * rc);
        let k = 1.0 / (1.0 + t2);
        Vector3::new(q[0] * k, q[1] * k, self.zc - rc * (1.0 - t2) * k)
    }

    /// The bottom wedge: mirror lines from the lowest point to the rim, the rim samples, meshed
    /// at [`Cap::size`]; returns the mesh and the index of its first rim vertex.
    pub fn mesh(&self, rim_theta: &[f64], passes: usize) -> Result<(PlanarMesh, usize)> {
        let mut g = Pslg::new();
        g.push([0.0, 0.0], ORIGIN);
        let size = |q: [f64; 2]| self.size(q);
        let mut chain_a = vec![0usize];
        let mut chain_b = vec![0usize];
        for (dir, flag, chain) in [
            ([1.0, 0.0], ON_A, &mut chain_a),
            (DIR_B, ON_B, &mut chain_b),
        ] {
            push_mirror_line(&mut g, chain, dir, 0.0, self.s_rim, flag, self.s_rim, &size);
        }
        let rim_start = push_rim(&mut g, self.s_rim, rim_theta);
        chain_a.push(rim_start);
        chain_b.push(rim_start + rim_theta.len() - 1);
        g.chain(&chain_a);
        g.chain(&chain_b);
        g.cons
            .extend((rim_start..rim_start + rim_theta.len() - 1).map(|k| [k, k + 1]));
        let m = mesh_wedge(
            g.pts,
            g.fl,
            &g.cons,
            &size,
            passes,
            super::wedge::ANGLE_LIMIT_DEG,
            400_000,
            self.s_rim,
        )?;
        Ok((snap_b(m, None), rim_start))
    }

    /// The area of one wedge of the vesicle: the lifted bottom facets plus the rim polygon of
    /// the top (a fan from the centre).
    pub fn wedge_area(&self, bottom: &PlanarMesh, rim_theta: &[f64], rho: f64) -> f64 {
        let bottom_area_wedge: f64 = bottom
            .triangles
            .iter()
            .map(|t| {
                let p = t.map(|v| self.lift(bottom.points[v as usize]));
                0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm()
            })
            .sum();
        let top_area_wedge: f64 = rim_theta
            .windows(2)
            .map(|w| 0.5 * rho * rho * (w[1] - w[0]).sin())
            .sum();
        bottom_area_wedge + top_area_wedge
    }
}
