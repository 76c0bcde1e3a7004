//! Vertex-star bending kernels: Surface Evolver's `star_perp_sq_mean_curvature` and a
//! cotangent-Laplacian variant, both written in terms of three sums over the facets of a
//! vertex star.
//!
//! For vertex `v` with incident facets `f`:
//! * `F = Σ_f ∂A_f/∂x_v` — the area gradient (`½ n_f × (opposite edge)`; this is exactly the
//!   cotangent formula `½ Σ_j (cot α_j + cot β_j)(x_v − x_j)`),
//! * `N = Σ_f u_f / 6` with `u_f` the facet's area vector times two — on a closed star this is
//!   the volume gradient `∂V/∂x_v`,
//! * `A = Σ_f A_f` — the area of the star.
//!
//! Per unit bending modulus `B`, the vertex energies `e_v(F, N, A)` are
//! * star_perp: `h = ½ F·N / N·N`, `e_v = 2 h² A / 3` (Surface Evolver's value is `h² A/3`, so
//!   our energy is **twice** Surface Evolver's and tends to `8π` on a sphere, the continuum
//!   `(B/2)∫(2H)² dA`);
//! * cotangent Laplacian: `e_v = ½ |F|² / (A/3)`, i.e. `(B/2)|2H n|² A_v` with `2H n = F/A_v` and
//!   the barycentric dual area `A_v = A/3`.

use super::{cross, dot, sub, vertex, Real, V3};
use nalgebra::Vector3;

/// Which discretisation of `(B/2)∫(2H)² dA` a vertex star uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum StarKind {
    /// Surface Evolver's `star_perp_sq_mean_curvature`, times 2.
    StarPerp,
    /// Cotangent Laplacian with barycentric vertex areas.
    Cotangent,
}

/// Vertex energy per unit `B` as a function of the star sums `(F, N, A)`, generic over the scalar.
pub fn vertex_energy<T: Real>(kind: StarKind, f: V3<T>, n: V3<T>, a: T) -> T {
    match kind {
        StarKind::StarPerp => {
            let s = dot(f, n);
            let q = dot(n, n);
            s * s * a / (q * q * 6.0)
        }
        StarKind::Cotangent => dot(f, f) * 1.5 / a,
    }
}

/// Vertex energy and its partial derivatives `(∂e/∂F, ∂e/∂N, ∂e/∂A)`.
pub fn vertex_energy_gradient(
    kind: StarKind,
    f: &Vector3<f64>,
    n: &Vector3<f64>,
    a: f64,
) -> (f64, Vector3<f64>, Vector3<f64>, f64) {
    match kind {
        StarKind::StarPerp => {
            let s = f.dot(n);
            let q = n.norm_squared();
            let w = s * a / (3.0 * q * q);
            (
                s * s * a / (6.0 * q * q),
                w * n,
                w * f - (2.0 * s * s * a / (3.0 * q * q * q)) * n,
                s * s / (6.0 * q * q),
            )
        }
        StarKind::Cotangent => {
            let ff = f.norm_squared();
            (
                1.5 * ff / a,
                (3.0 / a) * f,
                Vector3::zeros(),
                -1.5 * ff / (a * a),
            )
        }
    }
}

/// Mean curvature `h = ½ F·N / N·N` of Surface Evolver's star_perp at a vertex.
pub fn star_perp_mean_curvature(f: &Vector3<f64>, n: &Vector3<f64>) -> f64 {
    0.5 * f.dot(n) / n.norm_squared()
}

/// The contributions of one facet to the star sums of its vertex in position `role` (0, 1, 2):
/// `[F (3), N (3), A]`, generic over the scalar.
pub fn facet_star_terms<T: Real>(p: &[T; 9], role: usize) -> [T; 7] {
    let (p0, p1, p2) = (vertex(p, 0), vertex(p, 1), vertex(p, 2));
    let u = cross(sub(p1, p0), sub(p2, p0));
    let norm = dot(u, u).sqrt();
    let e = match role {
        0 => sub(p2, p1),
        1 => sub(p0, p2),
        _ => sub(p1, p0),
    };
    let inv = norm.recip() * 0.5;
    let g = cross(u, e);
    let s6 = 1.0 / 6.0;
    [
        g[0] * inv,
        g[1] * inv,
        g[2] * inv,
        u[0] * s6,
        u[1] * s6,
        u[2] * s6,
        norm * 0.5,
    ]
}

/// The adjoint facet function `φ_f = Σ_r λ_r · F_f^{(r)} + μ · u_f/6 + α A_f`, whose gradient and
/// Hessian are the facet's share of the second-order terms of the bending Hessian. Generic over
/// the scalar; `lambda[r]` multiplies the area gradient at the vertex in position `r`.
pub fn facet_adjoint<T: Real>(p: &[T; 9], lambda: &[[f64; 3]; 3], mu: &[f64; 3], alpha: f64) -> T {
    let (p0, p1, p2) = (vertex(p, 0), vertex(p, 1), vertex(p, 2));
    let u = cross(sub(p1, p0), sub(p2, p0));
    let norm = dot(u, u).sqrt();
    let edges = [sub(p2, p1), sub(p0, p2), sub(p1, p0)];
    // λ·(u × e) = u · (e × λ)
    let mut w = [T::from(0.0); 3];
    for r in 0..3 {
        let l = lambda[r];
        let e = edges[r];
        w[0] += e[1] * l[2] - e[2] * l[1];
        w[1] += e[2] * l[0] - e[0] * l[2];
        w[2] += e[0] * l[1] - e[1] * l[0];
    }
    dot(u, w) * norm.recip() * 0.5
        + (u[0] * mu[0] + u[1] * mu[1] + u[2] * mu[2]) * (1.0 / 6.0)
        + norm * (0.5 * alpha)
}

/// Gradient of [`facet_adjoint`] with respect to the three vertices, by hand:
/// with `w = Σ_r e_r × λ_r`, `z = (w − n (n·w)) / (2|u|) + α n / 2 + μ / 6`,
/// `∂/∂p1 += d2 × z`, `∂/∂p2 += z × d1`, `∂/∂p0 −= both`, plus `t_r = ½ λ_r × n` on the ends of
/// the opposite edge `e_r`.
pub fn facet_adjoint_gradient(
    p: &[f64; 9],
    lambda: &[Vector3<f64>; 3],
    mu: &Vector3<f64>,
    alpha: f64,
) -> [Vector3<f64>; 3] {
    let p0 = Vector3::new(p[0], p[1], p[2]);
    let p1 = Vector3::new(p[3], p[4], p[5]);
    let p2 = Vector3::new(p[6], p[7], p[8]);
    let d1 = p1 - p0;
    let d2 = p2 - p0;
    let u = d1.cross(&d2);
    let norm = u.norm();
    let n = u / norm;
    let e = [p2 - p1, p0 - p2, d1];
    let w = e[0].cross(&lambda[0]) + e[1].cross(&lambda[1]) + e[2].cross(&lambda[2]);
    let z = (w - n * n.dot(&w)) / (2.0 * norm) + (0.5 * alpha) * n + mu / 6.0;
    let g1 = d2.cross(&z);
    let g2 = z.cross(&d1);
    let t0 = 0.5 * lambda[0].cross(&n);
    let t1 = 0.5 * lambda[1].cross(&n);
    let t2 = 0.5 * lambda[2].cross(&n);
    [-(g1 + g2) + t1 - t2, g1 - t0 + t2, g2 + t0 - t1]
}

/// Hessian of [`vertex_energy`] with respect to `(F, N, A)` (7×7, order `F₀..₂, N₀..₂, A`), by
/// hand; tested against dual numbers.
pub fn vertex_energy_hessian(
    kind: StarKind,
    f: &Vector3<f64>,
    n: &Vector3<f64>,
    a: f64,
) -> nalgebra::SMatrix<f64, 7, 7> {
    use nalgebra::{Matrix3, SMatrix};
    let mut h = SMatrix::<f64, 7, 7>::zeros();
    match kind {
        StarKind::StarPerp => {
            let s = f.dot(n);
            let q = n.norm_squared();
            let (q2, q3, q4) = (q * q, q * q * q, q * q * q * q);
            let i = Matrix3::identity();
            let ff = (a / (3.0 * q2)) * n * n.transpose();
            let fnn = (s * a / (3.0 * q2)) * i
                + n * (f * (a / (3.0 * q2)) - n * (4.0 * s * a / (3.0 * q3))).transpose();
            let nn = (a / 3.0)
                * (f * f.transpose() / q2
                    - (f * n.transpose() + n * f.transpose()) * (4.0 * s / q3)
                    + n * n.transpose() * (12.0 * s * s / q4)
                    - i * (2.0 * s * s / q3));
            let fa = n * (s / (3.0 * q2));
            let na = f * (s / (3.0 * q2)) - n * (2.0 * s * s / (3.0 * q3));
            h.fixed_view_mut::<3, 3>(0, 0).copy_from(&ff);
            h.fixed_view_mut::<3, 3>(0, 3).copy_from(&fnn);
            h.fixed_view_mut::<3, 3>(3, 0).copy_from(&fnn.transpose());
            h.fixed_view_mut::<3, 3>(3, 3).copy_from(&nn);
            h.fixed_view_mut::<3, 1>(0, 6).copy_from(&fa);
            h.fixed_view_mut::<1, 3>(6, 0).copy_from(&fa.transpose());
            h.fixed_view_mut::<3, 1>(3, 6).copy_from(&na);
            h.fixed_view_mut::<1, 3>(6, 3).copy_from(&na.transpose());
        }
        StarKind::Cotangent => {
            let ff = Matrix3::identity() * (3.0 / a);
            let fa = f * (-3.0 / (a * a));
            h.fixed_view_mut::<3, 3>(0, 0).copy_from(&ff);
            h.fixed_view_mut::<3, 1>(0, 6).copy_from(&fa);
            h.fixed_view_mut::<1, 3>(6, 0).copy_from(&fa.transpose());
            h[(6, 6)] = 3.0 * f.norm_squared() / (a * a * a);
        }
    }
    h
}
