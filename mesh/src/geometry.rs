//! Discrete differential geometry as pure functions of positions plus topology.
//!
//! Every function reads `positions` (one entry per vertex) and a [`Topology`], and the
//! per-element ones write into a caller-provided slice so that an optimiser can refill the
//! same buffers every iteration without allocating. Conventions:
//! - facet `(a, b, c)` is counter-clockwise seen from outside, its area vector is
//!   `n = ½ (b − a) × (c − a)` and points outward;
//! - the mean curvature is the average of the principal curvatures, positive on a sphere
//!   with outward normals (`H = 1/R`);
//! - the "star area" of a vertex is the total area of its incident facets (Surface Evolver's
//!   `A` in `E = h² A / 3`, eq S6).

use crate::topology::{Region, Topology};
use nalgebra::Vector3;
use std::f64::consts::PI;

#[inline]
fn p3(positions: &[Vector3<f64>], t: [u32; 3]) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    (
        positions[t[0] as usize],
        positions[t[1] as usize],
        positions[t[2] as usize],
    )
}

/// Neumaier-compensated sum, used where a total must hold to round-off (Gauss-Bonnet).
pub fn compensated_sum(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut sum = 0.0f64;
    let mut c = 0.0f64;
    for x in values {
        let t = sum + x;
        if sum.abs() >= x.abs() {
            c += (sum - t) + x;
        } else {
            c += (x - t) + sum;
        }
        sum = t;
    }
    sum + c
}

/// Twice the area vector of facet `t`: `(b − a) × (c − a)`.
#[inline]
pub fn facet_double_area_vector(positions: &[Vector3<f64>], t: [u32; 3]) -> Vector3<f64> {
    let (a, b, c) = p3(positions, t);
    (b - a).cross(&(c - a))
}

/// Facet areas `A_f = ½ |(b − a) × (c − a)|`.
pub fn facet_areas(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    for (o, &t) in out.iter_mut().zip(topo.triangles()) {
        *o = 0.5 * facet_double_area_vector(positions, t).norm();
    }
}

/// Unit outward facet normals `n̂_f = (b − a) × (c − a) / |…|`.
pub fn facet_normals(positions: &[Vector3<f64>], topo: &Topology, out: &mut [Vector3<f64>]) {
    for (o, &t) in out.iter_mut().zip(topo.triangles()) {
        *o = facet_double_area_vector(positions, t).normalize();
    }
}

/// Total area `Σ_f A_f`.
pub fn total_area(positions: &[Vector3<f64>], topo: &Topology) -> f64 {
    topo.triangles()
        .iter()
        .map(|&t| 0.5 * facet_double_area_vector(positions, t).norm())
        .sum()
}

/// Area of the facets in `region`.
pub fn region_area(positions: &[Vector3<f64>], topo: &Topology, region: Region) -> f64 {
    topo.triangles()
        .iter()
        .zip(topo.regions())
        .filter(|(_, &r)| r == region)
        .map(|(&t, _)| 0.5 * facet_double_area_vector(positions, t).norm())
        .sum()
}

/// Enclosed volume by the divergence theorem, `V = (1/6) Σ_f a · (b × c)`.
///
/// ```
/// let s = mesh::icosphere(3).unwrap();
/// let v = mesh::geometry::enclosed_volume(s.positions(), s.topology());
/// assert!((v - 4.0 / 3.0 * std::f64::consts::PI).abs() < 0.05);
/// ```
pub fn enclosed_volume(positions: &[Vector3<f64>], topo: &Topology) -> f64 {
    topo.triangles()
        .iter()
        .map(|&t| {
            let (a, b, c) = p3(positions, t);
            a.dot(&b.cross(&c))
        })
        .sum::<f64>()
        / 6.0
}

/// Reduced volume `v̄ = √(36π) V / A^{3/2}` (Methods), 1 for a sphere.
pub fn reduced_volume(positions: &[Vector3<f64>], topo: &Topology) -> f64 {
    let a = total_area(positions, topo);
    (36.0 * PI).sqrt() * enclosed_volume(positions, topo) / a.powf(1.5)
}

/// Star area of every vertex: the total area of its incident facets.
pub fn vertex_star_areas(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for &t in topo.triangles() {
        let a = 0.5 * facet_double_area_vector(positions, t).norm();
        for &v in &t {
            out[v as usize] += a;
        }
    }
}

/// Area gradient `∂A/∂x_v`. For facet `(a, b, c)` with unit normal `n̂`,
/// `∂A_f/∂a = ½ n̂ × (c − b)` (and cyclically).
pub fn area_gradient(positions: &[Vector3<f64>], topo: &Topology, out: &mut [Vector3<f64>]) {
    out.iter_mut().for_each(|o| *o = Vector3::zeros());
    for &t in topo.triangles() {
        let (a, b, c) = p3(positions, t);
        let n = (b - a).cross(&(c - a));
        let nn = n.norm();
        if nn == 0.0 {
            continue;
        }
        let nh = n / (2.0 * nn);
        out[t[0] as usize] += nh.cross(&(c - b));
        out[t[1] as usize] += nh.cross(&(a - c));
        out[t[2] as usize] += nh.cross(&(b - a));
    }
}

/// Volume gradient `∂V/∂x_v = (1/6) Σ_{f ∋ v} (b − a) × (c − a)`: one third of the
/// area-weighted normal of the star (translation-invariant form of `(1/6) b × c`).
pub fn volume_gradient(positions: &[Vector3<f64>], topo: &Topology, out: &mut [Vector3<f64>]) {
    out.iter_mut().for_each(|o| *o = Vector3::zeros());
    for &t in topo.triangles() {
        let n = facet_double_area_vector(positions, t) / 6.0;
        for &v in &t {
            out[v as usize] += n;
        }
    }
}

#[inline]
fn cot(o: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let u = a - o;
    let w = b - o;
    u.dot(&w) / u.cross(&w).norm()
}

#[inline]
fn angle(o: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>) -> f64 {
    let u = a - o;
    let w = b - o;
    u.cross(&w).norm().atan2(u.dot(&w))
}

/// Smallest interior angle of one triangle (radians).
pub fn facet_min_angle(positions: &[Vector3<f64>], t: [u32; 3]) -> f64 {
    let (a, b, c) = p3(positions, t);
    angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b))
}

/// Cotangent weights `w_e = ½ (cot α_e + cot β_e)` per edge, with `α_e`, `β_e` the angles
/// opposite edge `e` in its two facets. With them `∂A/∂x_i = Σ_j w_ij (x_i − x_j)`.
pub fn cotangent_weights(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    for (e, o) in out.iter_mut().enumerate() {
        let [a, b] = topo.edges()[e];
        let mut w = 0.0;
        for &f in &topo.edge_facets()[e] {
            let t = topo.triangles()[f as usize];
            let c = t.iter().copied().find(|&v| v != a && v != b).unwrap();
            w += cot(
                positions[c as usize],
                positions[a as usize],
                positions[b as usize],
            );
        }
        *o = 0.5 * w;
    }
}

/// Angle deficits `K_v = 2π − Σ_{f ∋ v} θ_{f,v}`: the integrated Gaussian curvature at each
/// vertex. By Gauss-Bonnet their sum is `2π χ` (4π on a sphere).
pub fn angle_deficits(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for &t in topo.triangles() {
        let (a, b, c) = p3(positions, t);
        let ta = angle(a, b, c);
        let tb = angle(b, c, a);
        // The third angle closes the triangle exactly, so that every facet contributes π to
        // round-off and Gauss-Bonnet holds to 1e-12 even on 10⁵-facet meshes.
        let tc = (PI - ta) - tb;
        out[t[0] as usize] += ta;
        out[t[1] as usize] += tb;
        out[t[2] as usize] += tc;
    }
    out.iter_mut().for_each(|o| *o = 2.0 * PI - *o);
}

/// Sum of the angle deficits with compensated summation: `2π χ` to round-off (Gauss-Bonnet).
pub fn total_angle_deficit(positions: &[Vector3<f64>], topo: &Topology) -> f64 {
    let mut k = vec![0.0; topo.n_vertices()];
    angle_deficits(positions, topo, &mut k);
    compensated_sum(k)
}

/// Gaussian curvature per vertex, `K_v / (A_star / 3)` (angle deficit over the barycentric area).
pub fn gaussian_curvature(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    let mut star = vec![0.0; topo.n_vertices()];
    vertex_star_areas(positions, topo, &mut star);
    angle_deficits(positions, topo, out);
    for (o, s) in out.iter_mut().zip(star) {
        *o /= s / 3.0;
    }
}

/// Area gradient `F` and volume gradient `N` of one vertex from its one-ring.
#[inline]
pub fn vertex_area_volume_gradients(
    positions: &[Vector3<f64>],
    topo: &Topology,
    v: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let x = positions[v];
    let ring = topo.ring(v);
    let d = ring.len();
    let mut f = Vector3::zeros();
    let mut n = Vector3::zeros();
    for k in 0..d {
        let b = positions[ring[k] as usize];
        let c = positions[ring[(k + 1) % d] as usize];
        let m = (b - x).cross(&(c - x));
        let mm = m.norm();
        if mm > 0.0 {
            f += (m / (2.0 * mm)).cross(&(c - b));
        }
        n += m;
    }
    (f, n / 6.0)
}

/// Mean curvature as Surface Evolver's `star_perp_sq_mean_curvature` defines it:
/// `h = ½ F·N / N·N`, with `F` the area gradient and `N` the volume gradient at the vertex.
///
/// ```
/// let s = mesh::icosphere(3).unwrap();
/// let h = s.mean_curvature_star_perp();
/// // Pointwise within 15% on the unit sphere (worst at the 12 valence-5 vertices).
/// assert!(h.iter().all(|&h| (h - 1.0).abs() < 0.15));
/// ```
pub fn mean_curvature_star_perp(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    for (v, o) in out.iter_mut().enumerate() {
        let (f, n) = vertex_area_volume_gradients(positions, topo, v);
        *o = 0.5 * f.dot(&n) / n.dot(&n);
    }
}

/// Mixed Voronoi area of every vertex (Meyer, Desbrun, Schröder & Barr 2003): Voronoi area in
/// non-obtuse facets, half / quarter of the facet area at / beside an obtuse corner.
/// The areas sum to the total area.
pub fn mixed_voronoi_areas(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    out.iter_mut().for_each(|o| *o = 0.0);
    for &t in topo.triangles() {
        let p = [
            positions[t[0] as usize],
            positions[t[1] as usize],
            positions[t[2] as usize],
        ];
        let area = 0.5 * (p[1] - p[0]).cross(&(p[2] - p[0])).norm();
        let obtuse = (0..3).find(|&k| (p[(k + 1) % 3] - p[k]).dot(&(p[(k + 2) % 3] - p[k])) < 0.0);
        match obtuse {
            Some(k) => {
                for j in 0..3 {
                    out[t[j] as usize] += if j == k { area / 2.0 } else { area / 4.0 };
                }
            }
            None => {
                for k in 0..3 {
                    let (i, j, l) = (k, (k + 1) % 3, (k + 2) % 3);
                    // Voronoi part at corner i: (|ij|² cot l + |il|² cot j) / 8.
                    let a = (p[j] - p[i]).norm_squared() * cot(p[l], p[i], p[j])
                        + (p[l] - p[i]).norm_squared() * cot(p[j], p[l], p[i]);
                    out[t[i] as usize] += a / 8.0;
                }
            }
        }
    }
}

/// Mean curvature from the cotangent Laplacian: the mean-curvature normal
/// `2 H n̂ = (1 / (2 A_mixed)) Σ_j (cot α_ij + cot β_ij)(x_i − x_j)`, projected on the unit
/// normal `n̂ = N / |N|` (volume-gradient direction), with `A_mixed` the mixed Voronoi area.
pub fn mean_curvature_cotangent(positions: &[Vector3<f64>], topo: &Topology, out: &mut [f64]) {
    let mut amix = vec![0.0; topo.n_vertices()];
    mixed_voronoi_areas(positions, topo, &mut amix);
    for (v, o) in out.iter_mut().enumerate() {
        let x = positions[v];
        let ring = topo.ring(v);
        let d = ring.len();
        let mut lap = Vector3::zeros();
        let mut n = Vector3::zeros();
        for k in 0..d {
            let xp = positions[ring[(k + d - 1) % d] as usize];
            let xk = positions[ring[k] as usize];
            let xn = positions[ring[(k + 1) % d] as usize];
            lap += (cot(xp, x, xk) + cot(xn, x, xk)) * (x - xk);
            n += (xk - x).cross(&(xn - x));
        }
        *o = lap.dot(&n.normalize()) / (4.0 * amix[v]);
    }
}

/// Length of the fluid-solid boundary `Σ |x_b − x_a|` over the boundary edges.
pub fn boundary_length(positions: &[Vector3<f64>], topo: &Topology) -> f64 {
    topo.boundary_edges()
        .iter()
        .map(|&[a, b]| (positions[b as usize] - positions[a as usize]).norm())
        .sum()
}

/// Surface Evolver form factors `[s11, s12, s22]` of facet `t = (v1, v2, v3)`: the Gram matrix
/// of its sides, `s11 = |v2 − v1|²`, `s12 = (v2 − v1)·(v3 − v1)`, `s22 = |v3 − v1|²`
/// (the unstrained metric of method `linear_elastic`).
pub fn form_factors(positions: &[Vector3<f64>], t: [u32; 3]) -> [f64; 3] {
    let (a, b, c) = p3(positions, t);
    let (u, w) = (b - a, c - a);
    [u.dot(&u), u.dot(&w), w.dot(&w)]
}
