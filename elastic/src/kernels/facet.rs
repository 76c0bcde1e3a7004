//! Facet area and enclosed-volume contributions of one triangle `(p0, p1, p2)`.
//!
//! Coordinates are a flat `[x0, y0, z0, x1, …, z2]` array; the outward normal is
//! `(p1 − p0) × (p2 − p0)` (counter-clockwise seen from outside).

use super::{cross, dot, sub, vertex, Real};
use nalgebra::Vector3;

/// Facet area `A = ½ |(p1 − p0) × (p2 − p0)|`.
///
/// ```
/// let a = elastic::kernels::facet::area(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
/// assert_eq!(a, 0.5);
/// ```
pub fn area<T: Real>(p: &[T; 9]) -> T {
    let u = cross(
        sub(vertex(p, 1), vertex(p, 0)),
        sub(vertex(p, 2), vertex(p, 0)),
    );
    dot(u, u).sqrt() * 0.5
}

/// Signed volume of the tetrahedron spanned by the origin and the facet, `p0 · (p1 × p2) / 6`.
/// Summed over a closed, outward-oriented surface this is the enclosed volume (divergence
/// theorem), independent of the origin.
///
/// ```
/// let v: f64 = elastic::kernels::facet::volume(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
/// assert!((v - 1.0 / 6.0).abs() < 1e-15);
/// ```
pub fn volume<T: Real>(p: &[T; 9]) -> T {
    dot(vertex(p, 0), cross(vertex(p, 1), vertex(p, 2))) * (1.0 / 6.0)
}

/// Load the three vertices of a facet from flat positions (`3 · n_vertices` coordinates).
#[inline]
pub fn gather(x: &[f64], f: [u32; 3]) -> [f64; 9] {
    let mut p = [0.0; 9];
    for (k, &v) in f.iter().enumerate() {
        let v = 3 * v as usize;
        p[3 * k..3 * k + 3].copy_from_slice(&x[v..v + 3]);
    }
    p
}

/// Add `s · g` (a facet-local 9-vector) into a flat gradient buffer.
#[inline]
pub fn scatter(grad: &mut [f64], f: [u32; 3], g: &[Vector3<f64>; 3], s: f64) {
    for (k, &v) in f.iter().enumerate() {
        let v = 3 * v as usize;
        grad[v] += s * g[k].x;
        grad[v + 1] += s * g[k].y;
        grad[v + 2] += s * g[k].z;
    }
}

#[inline]
fn v3(p: &[f64; 9], k: usize) -> Vector3<f64> {
    Vector3::new(p[3 * k], p[3 * k + 1], p[3 * k + 2])
}

/// Area and its gradient with respect to the three vertices: `∂A/∂p0 = ½ n × (p2 − p1)` and
/// cyclically, with `n` the unit normal.
pub fn area_gradient(p: &[f64; 9]) -> (f64, [Vector3<f64>; 3]) {
    let (p0, p1, p2) = (v3(p, 0), v3(p, 1), v3(p, 2));
    let u = (p1 - p0).cross(&(p2 - p0));
    let norm = u.norm();
    let n = u / norm;
    let h = 0.5;
    (
        h * norm,
        [
            h * n.cross(&(p2 - p1)),
            h * n.cross(&(p0 - p2)),
            h * n.cross(&(p1 - p0)),
        ],
    )
}

/// Volume contribution `p0 · (p1 × p2) / 6` and its gradient (`∂/∂p0 = p1 × p2 / 6`, cyclically).
pub fn volume_gradient(p: &[f64; 9]) -> (f64, [Vector3<f64>; 3]) {
    let (p0, p1, p2) = (v3(p, 0), v3(p, 1), v3(p, 2));
    let s = 1.0 / 6.0;
    (
        s * p0.dot(&p1.cross(&p2)),
        [s * p1.cross(&p2), s * p2.cross(&p0), s * p0.cross(&p1)],
    )
}

/// Interior angles of the facet at its three corners (for the Gaussian-curvature diagnostic).
pub fn corner_angles(p: &[f64; 9]) -> [f64; 3] {
    let (p0, p1, p2) = (v3(p, 0), v3(p, 1), v3(p, 2));
    let angle = |a: Vector3<f64>, b: Vector3<f64>| a.cross(&b).norm().atan2(a.dot(&b));
    [
        angle(p1 - p0, p2 - p0),
        angle(p2 - p1, p0 - p1),
        angle(p0 - p2, p1 - p2),
    ]
}
