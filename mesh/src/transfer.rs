//! A state of one triangulation carried onto another triangulation of the same surface (mesh
//! continuation: start a fine mesh from the relaxed state of a coarse one).
//!
//! Both meshes are given in a common *reference* configuration (for composite vesicles the
//! generated positions: the same flat-top sphere, triangulated at two resolutions). Each target
//! point is projected centrally, along the ray from the source's vertex centroid, onto the
//! source surface; the facet it lands on and its barycentric coordinates there interpolate the
//! source's *state* (any per-vertex positions of the source, e.g. relaxed ones). The barycentric
//! map ([`transfer_state`], [`Interpolation::Linear`]) is piecewise linear: an affine function of
//! the source positions is carried exactly, and a target point on a source vertex gets that
//! vertex's state. [`Interpolation::Phong`] curves each facet toward the state's vertex tangent
//! planes, so that a fine mesh carried from a curved coarse state does not inherit its kinks.
//!
//! The projection needs a source that is star-shaped about its centroid (every ray from it
//! crosses the surface once): true of the convex flat-top sphere of SI section 4 and of any
//! sphere-like closed mesh. A point whose ray meets no facet is an error
//! ([`MeshError::TransferMiss`]), never a silent guess.
//!
//! Point location uses a cube map of ray directions (each facet listed in the cells its
//! projection covers), so a transfer costs about one ray-facet test per facet of a cell per
//! point.

use nalgebra::Vector3;

use crate::{MeshError, Result, Surface};

/// The source state interpolated at the central projections of `target_points` onto `source`.
///
/// `source` holds the source mesh in the reference configuration, `source_state` one position
/// per source vertex in any other configuration, `target_points` the target mesh's vertices in
/// the reference configuration. Returns one interpolated position per target point.
///
/// ```
/// use mesh::transfer::transfer_state;
/// let coarse = mesh::icosphere(2).unwrap();
/// let fine = mesh::icosphere(4).unwrap();
/// // A state of the coarse mesh: the sphere stretched to an ellipsoid (an affine map).
/// let stretched: Vec<_> = coarse
///     .positions()
///     .iter()
///     .map(|p| nalgebra::Vector3::new(p.x, p.y, 2.0 * p.z))
///     .collect();
/// let on_coarse = transfer_state(&coarse, coarse.positions(), fine.positions()).unwrap();
/// let moved = transfer_state(&coarse, &stretched, fine.positions()).unwrap();
/// // Affine maps are carried exactly: the image of the projection is the projection's image.
/// for (m, p) in moved.iter().zip(&on_coarse) {
///     assert!((m - nalgebra::Vector3::new(p.x, p.y, 2.0 * p.z)).norm() < 1e-12);
/// }
/// ```
pub fn transfer_state(
    source: &Surface,
    source_state: &[Vector3<f64>],
    target_points: &[Vector3<f64>],
) -> Result<Vec<Vector3<f64>>> {
    transfer(source, source_state, target_points, Interpolation::Linear)
}

/// How the source state is interpolated over a facet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Barycentric (piecewise linear): exact for affine maps, but a fine mesh carried from a
    /// curved coarse surface keeps the coarse facets' kinks, which its discrete bending energy
    /// sees as curvature concentrated along the coarse edges.
    Linear,
    /// Phong tessellation (Boubekeur & Alexa 2008, shape factor 3/4): the barycentric point
    /// moved toward the tangent planes of the facet's vertices (their area-weighted normals in
    /// the source state). A quadratic patch per facet, tangent to the vertex normals, that
    /// halves the linear patches' distance from a sphere (icosphere(2) onto icosphere(4): 7.3·10⁻³
    /// against 1.7·10⁻²) and keeps flat regions flat (all normals equal there).
    Phong,
}

/// [`transfer_state`] with the given [`Interpolation`].
///
/// ```
/// use mesh::transfer::{transfer, Interpolation};
/// let coarse = mesh::icosphere(2).unwrap();
/// let fine = mesh::icosphere(4).unwrap();
/// let err = |how| {
///     let p = transfer(&coarse, coarse.positions(), fine.positions(), how).unwrap();
///     p.iter().map(|q| (q.norm() - 1.0).abs()).fold(0.0, f64::max)
/// };
/// // Phong tessellation follows the sphere far closer than the coarse facets.
/// assert!(err(Interpolation::Phong) < 0.5 * err(Interpolation::Linear));
/// ```
pub fn transfer(
    source: &Surface,
    source_state: &[Vector3<f64>],
    target_points: &[Vector3<f64>],
    interpolation: Interpolation,
) -> Result<Vec<Vector3<f64>>> {
    let positions = source.positions();
    if source_state.len() != positions.len() {
        return Err(MeshError::LengthMismatch {
            field: "source_state",
            got: source_state.len(),
            expected: positions.len(),
        });
    }
    let normals = match interpolation {
        Interpolation::Linear => Vec::new(),
        Interpolation::Phong => vertex_normals(source, source_state),
    };
    let locator = Locator::new(source);
    target_points
        .iter()
        .enumerate()
        .map(|(k, q)| {
            let (facet, w) = locator.locate(q).ok_or(MeshError::TransferMiss {
                point: k,
                x: q.x,
                y: q.y,
                z: q.z,
            })?;
            let t = source.triangles()[facet];
            let p = t.map(|v| source_state[v as usize]);
            let linear = p[0] * w[0] + p[1] * w[1] + p[2] * w[2];
            Ok(match interpolation {
                Interpolation::Linear => linear,
                Interpolation::Phong => {
                    // Σ w_i π_i(linear), π_i the projection onto vertex i's tangent plane.
                    let projected: Vector3<f64> = (0..3)
                        .map(|i| {
                            let n = normals[t[i] as usize];
                            w[i] * (linear - n * (linear - p[i]).dot(&n))
                        })
                        .sum();
                    0.25 * linear + 0.75 * projected
                }
            })
        })
        .collect()
}

/// Unit area-weighted vertex normals of `source`'s triangles at `state` (zero where undefined).
fn vertex_normals(source: &Surface, state: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let mut n = vec![Vector3::zeros(); state.len()];
    for t in source.triangles() {
        let [a, b, c] = t.map(|v| state[v as usize]);
        let an = (b - a).cross(&(c - a));
        for &v in t {
            n[v as usize] += an;
        }
    }
    n.into_iter()
        .map(|v| v.try_normalize(0.0).unwrap_or_else(Vector3::zeros))
        .collect()
}

/// Barycentric slack of a hit: a ray through an edge or a vertex hits its facets within it.
const SLACK: f64 = 1e-10;

/// Central projection onto a star-shaped closed surface, with a cube map of facet directions.
struct Locator<'a> {
    surface: &'a Surface,
    centre: Vector3<f64>,
    /// Cells per cube-face side.
    k: usize,
    /// `cells[c]`: facets whose projection covers cell c (6 k² cells).
    cells: Vec<Vec<u32>>,
}

impl<'a> Locator<'a> {
    fn new(surface: &'a Surface) -> Self {
        let p = surface.positions();
        let centre = p.iter().sum::<Vector3<f64>>() / p.len().max(1) as f64;
        let dir = |v: u32| p[v as usize] - centre;
        // About a few facets per cell on average; the covering below is exact whatever k.
        let k = ((surface.n_facets() as f64 / 24.0).sqrt().floor() as usize).clamp(1, 256);
        let mut cells = vec![Vec::new(); 6 * k * k];
        for (f, t) in surface.triangles().iter().enumerate() {
            let d = [dir(t[0]), dir(t[1]), dir(t[2])];
            // Every face some vertex (or the centroid) projects to: the gnomonic projections of
            // the three directions onto that face bound the facet's image there (a triangle maps
            // to a triangle under a central projection), unless a vertex lies behind the face.
            let centroid = d[0] + d[1] + d[2];
            let mut faces: Vec<usize> = d.iter().chain([&centroid]).map(face_of).collect();
            faces.sort_unstable();
            faces.dedup();
            for face in faces {
                let (lo, hi) = match d
                    .iter()
                    .map(|v| gnomonic(face, v))
                    .collect::<Option<Vec<(f64, f64)>>>()
                {
                    Some(uv) => {
                        let (mut lo, mut hi) = (
                            (f64::INFINITY, f64::INFINITY),
                            (f64::NEG_INFINITY, f64::NEG_INFINITY),
                        );
                        for (a, b) in uv {
                            lo = (lo.0.min(a), lo.1.min(b));
                            hi = (hi.0.max(a), hi.1.max(b));
                        }
                        (lo, hi)
                    }
                    None => ((-1.0, -1.0), (1.0, 1.0)),
                };
                let (i0, j0) = (index(lo.0, k), index(lo.1, k));
                let (i1, j1) = (index(hi.0, k), index(hi.1, k));
                for i in i0..=i1 {
                    for j in j0..=j1 {
                        cells[(face * k + i) * k + j].push(f as u32);
                    }
                }
            }
        }
        Self {
            surface,
            centre,
            k,
            cells,
        }
    }

    /// The facet hit by the ray from the centre through `q` and its barycentric weights.
    fn locate(&self, q: &Vector3<f64>) -> Option<(usize, [f64; 3])> {
        let d = q - self.centre;
        if !(d.norm() > 0.0 && d.iter().all(|v| v.is_finite())) {
            return None;
        }
        let face = face_of(&d);
        let (a, b) = gnomonic(face, &d)?;
        let cell = (face * self.k + index(a, self.k)) * self.k + index(b, self.k);
        self.best_hit(self.cells[cell].iter().map(|&f| f as usize), &d)
            // Not expected (the cell lists cover every facet's image); a full search keeps the
            // transfer correct if a degenerate facet slipped through.
            .or_else(|| self.best_hit(0..self.surface.n_facets(), &d))
    }

    /// Among `facets`, the hit whose smallest barycentric weight is largest.
    fn best_hit(
        &self,
        facets: impl Iterator<Item = usize>,
        d: &Vector3<f64>,
    ) -> Option<(usize, [f64; 3])> {
        let p = self.surface.positions();
        let mut best: Option<(usize, [f64; 3], f64)> = None;
        for f in facets {
            let t = self.surface.triangles()[f];
            let (a, b, c) = (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);
            if let Some(w) = ray_triangle(&self.centre, d, &a, &b, &c) {
                let inner = w[0].min(w[1]).min(w[2]);
                if best.as_ref().is_none_or(|b| inner > b.2) {
                    best = Some((f, w, inner));
                }
            }
        }
        best.map(|(f, w, _)| {
            // Clamp the slack and renormalise: weights in [0, 1] summing to 1.
            let w = w.map(|v| v.max(0.0));
            let s = w[0] + w[1] + w[2];
            (f, w.map(|v| v / s))
        })
    }
}

/// Cube face of direction `d`: 0-2 for +x, +y, +z, 3-5 for −x, −y, −z.
fn face_of(d: &Vector3<f64>) -> usize {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    let (axis, v) = if ax >= ay && ax >= az {
        (0, d.x)
    } else if ay >= az {
        (1, d.y)
    } else {
        (2, d.z)
    };
    if v >= 0.0 {
        axis
    } else {
        axis + 3
    }
}

/// Gnomonic coordinates of `d` on cube face `face`, `None` if `d` points away from it.
fn gnomonic(face: usize, d: &Vector3<f64>) -> Option<(f64, f64)> {
    let (axis, sign) = (face % 3, if face < 3 { 1.0 } else { -1.0 });
    let n = sign * d[axis];
    // A NaN component fails this test too.
    if n.is_nan() || n <= 0.0 {
        return None;
    }
    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
    Some((d[a] / n, d[b] / n))
}

/// Cell index of gnomonic coordinate `u` (clamped to the face, [−1, 1]) among `k` cells.
fn index(u: f64, k: usize) -> usize {
    let t = ((u.clamp(-1.0, 1.0) + 1.0) * 0.5 * k as f64).floor();
    (t.max(0.0) as usize).min(k - 1)
}

/// Barycentric weights of the hit of the ray o + s d (s > 0) with triangle (a, b, c), within
/// [`SLACK`] (Möller-Trumbore).
fn ray_triangle(
    o: &Vector3<f64>,
    d: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    c: &Vector3<f64>,
) -> Option<[f64; 3]> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() <= 1e-300 {
        return None;
    }
    let s = o - a;
    let u = s.dot(&p) / det;
    let qv = s.cross(&e1);
    let v = d.dot(&qv) / det;
    let t = e2.dot(&qv) / det;
    let w = [1.0 - u - v, u, v];
    (t > 0.0 && w.iter().all(|&x| x >= -SLACK)).then_some(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{composite_vesicle, icosphere, CompositeSpec};

    #[test]
    fn a_mesh_onto_itself_is_the_identity() {
        let s = icosphere(3).unwrap();
        let state: Vec<Vector3<f64>> = s
            .positions()
            .iter()
            .map(|p| p * 1.7 + Vector3::new(0.1, -0.2, 0.3))
            .collect();
        let out = transfer_state(&s, &state, s.positions()).unwrap();
        for (o, e) in out.iter().zip(&state) {
            assert!((o - e).norm() < 1e-12, "{o} vs {e}");
        }
    }

    #[test]
    fn the_projection_lies_on_the_ray_and_on_the_source() {
        let coarse = icosphere(2).unwrap();
        let fine = icosphere(5).unwrap();
        let proj = transfer_state(&coarse, coarse.positions(), fine.positions()).unwrap();
        let centre = coarse.positions().iter().sum::<Vector3<f64>>() / coarse.n_vertices() as f64;
        let max_edge = coarse.edge_lengths().into_iter().fold(0.0, f64::max);
        for (p, q) in proj.iter().zip(fine.positions()) {
            // Along the ray from the centre through q ...
            let (dp, dq) = (p - centre, q - centre);
            assert!(dp.cross(&dq).norm() < 1e-12 * dq.norm() * dp.norm().max(1.0));
            assert!(dp.dot(&dq) > 0.0);
            // ... and inside the unit sphere by less than the coarse chord sagitta.
            assert!(p.norm() <= 1.0 + 1e-12 && p.norm() > 1.0 - max_edge * max_edge);
        }
    }

    #[test]
    fn composite_meshes_of_two_resolutions_carry_a_state() {
        // The generated flat-top meshes at two resolutions: the coarse reference carried onto
        // the fine reference stays on the flat top and the sphere within the coarse chords.
        let coarse = composite_vesicle(&CompositeSpec::new(2.1, 0.04, 600)).unwrap();
        let fine = composite_vesicle(
            &CompositeSpec::new(2.1, 0.04, 600)
                .uniformly_refined(2.0)
                .unwrap(),
        )
        .unwrap();
        assert!(fine.surface.n_vertices() > 2 * coarse.surface.n_vertices());
        let out = transfer_state(
            &coarse.surface,
            coarse.surface.positions(),
            fine.surface.positions(),
        )
        .unwrap();
        let max_edge = coarse
            .surface
            .edge_lengths()
            .into_iter()
            .fold(0.0, f64::max);
        let worst = out
            .iter()
            .zip(fine.surface.positions())
            .map(|(o, q)| (o - q).norm())
            .fold(0.0, f64::max);
        assert!(
            worst < max_edge * max_edge,
            "largest distance {worst} (coarse edge {max_edge})"
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        let s = icosphere(1).unwrap();
        let short = vec![Vector3::zeros(); 3];
        assert!(matches!(
            transfer_state(&s, &short, s.positions()),
            Err(MeshError::LengthMismatch {
                field: "source_state",
                ..
            })
        ));
        // The centre itself and a NaN have no ray.
        let centre = s.positions().iter().sum::<Vector3<f64>>() / s.n_vertices() as f64;
        for q in [centre, Vector3::new(f64::NAN, 0.0, 0.0)] {
            let e = transfer_state(&s, s.positions(), &[q]).unwrap_err();
            assert!(matches!(e, MeshError::TransferMiss { point: 0, .. }), "{e}");
        }
    }
}
