//! The mirror symmetry of a composite mesh: each vertex's images under the two mirror planes
//! x = 0 and y = 0 and the half turn about the z axis.

use nalgebra::Vector3;

use crate::error::MinimizeError;

/// The D2 mirror symmetry (x → −x, y → −y) of a mesh: from the composite mesh's construction
/// ([`MirrorSymmetry::of_mesh`]), or found from the positions of any other mesh
/// ([`MirrorSymmetry::detect`]).
#[derive(Debug, Clone)]
pub struct MirrorSymmetry {
    pub(crate) owner: Vec<u32>,
    /// Images of each vertex under x → −x, y → −y and both.
    pub(crate) images: Vec<[u32; 3]>,
    pub(crate) signs: Vec<[f64; 2]>,
    pub(crate) on_x_plane: Vec<bool>,
    pub(crate) on_y_plane: Vec<bool>,
}

impl MirrorSymmetry {
    /// Finds each vertex's mirror images to within `tol`; an error if some vertex has
    /// none (the mesh is not mirror symmetric).
    ///
    /// ```
    /// let s = mesh::icosphere(2).unwrap();
    /// let m = minimize::vesicle::MirrorSymmetry::detect(s.positions(), 1e-9);
    /// // The icosphere's vertices are not symmetric under both coordinate mirrors.
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.4, 0.04, 600)).unwrap();
    /// let m = minimize::vesicle::MirrorSymmetry::detect(c.surface.positions(), 1e-9).unwrap();
    /// assert!(m.representatives() * 4 >= c.surface.n_vertices());
    /// ```
    pub fn detect(positions: &[Vector3<f64>], tol: f64) -> Result<Self, MinimizeError> {
        let grid = PointGrid::new(positions, tol);
        let find = |q| grid.find(q);
        let n = positions.len();
        let mut images = Vec::with_capacity(n);
        for (v, p) in positions.iter().enumerate() {
            let mx = find(Vector3::new(-p.x, p.y, p.z));
            let my = find(Vector3::new(p.x, -p.y, p.z));
            let mxy = find(Vector3::new(-p.x, -p.y, p.z));
            match (mx, my, mxy) {
                (Some(a), Some(b), Some(c)) => images.push([a, b, c]),
                _ => {
                    return Err(MinimizeError::InvalidInput {
                        field: "mirror symmetry",
                        value: format!(
                            "vertex {v} at ({:.6}, {:.6}, {:.6}) has no mirror image",
                            p.x, p.y, p.z
                        ),
                        expected: "a mesh symmetric under x -> -x and y -> -y",
                    })
                }
            }
        }
        Self::from_images(images)
    }

    /// The symmetry the composite mesh `mesh` was built with (its 12 wedge images,
    /// [`mesh::WedgeSymmetry::mirror_images`]); no positions are compared.
    ///
    /// ```
    /// use minimize::vesicle::MirrorSymmetry;
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.4, 0.04, 600)).unwrap();
    /// let m = MirrorSymmetry::of_mesh(&c).unwrap();
    /// assert!(m.representatives() * 4 >= c.surface.n_vertices());
    /// ```
    pub fn of_mesh(mesh: &mesh::CompositeMesh) -> Result<Self, MinimizeError> {
        let images = mesh.symmetry.mirror_images();
        let n = mesh.surface.n_vertices();
        if images.len() != n || images.iter().flatten().any(|&w| w as usize >= n) {
            return Err(MinimizeError::InvalidInput {
                field: "mesh symmetry",
                value: format!("{} images for {n} vertices", images.len()),
                expected: "one image triple per vertex, each a vertex of the mesh",
            });
        }
        Self::from_images(images)
    }

    /// The orbits, representatives and signs from each vertex's images under x → −x, y → −y
    /// and both; an error if they are not a group action.
    fn from_images(images: Vec<[u32; 3]>) -> Result<Self, MinimizeError> {
        let n = images.len();
        let mut owner = vec![0u32; n];
        let mut signs = vec![[1.0, 1.0]; n];
        for v in 0..n {
            let [a, b, c] = images[v];
            let r = (v as u32).min(a).min(b).min(c);
            owner[v] = r;
            let [ra, rb, rc] = images[r as usize];
            signs[v] = if v as u32 == r {
                [1.0, 1.0]
            } else if v as u32 == ra {
                [-1.0, 1.0]
            } else if v as u32 == rb {
                [1.0, -1.0]
            } else if v as u32 == rc {
                [-1.0, -1.0]
            } else {
                return Err(MinimizeError::InvalidInput {
                    field: "mirror symmetry",
                    value: format!("vertex {v}: images not closed under the group"),
                    expected: "a mesh symmetric under x -> -x and y -> -y",
                });
            };
        }
        let on_x_plane = (0..n).map(|v| images[v][0] == v as u32).collect();
        let on_y_plane = (0..n).map(|v| images[v][1] == v as u32).collect();
        Ok(Self {
            owner,
            images,
            signs,
            on_x_plane,
            on_y_plane,
        })
    }

    /// The image of every vertex under the half turn (x, y, z) → (−x, −y, z).
    pub(crate) fn half_turn_images(&self) -> Vec<u32> {
        self.images.iter().map(|i| i[2]).collect()
    }

    /// Makes `positions` exactly symmetric: each vertex becomes the average of its own
    /// position and its three images mapped back (x → −x, y → −y, both). Vertices on a mirror
    /// plane end on it. `positions` must have one entry per vertex of the detected mesh.
    ///
    /// ```
    /// use minimize::vesicle::MirrorSymmetry;
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.0, 0.08, 300)).unwrap();
    /// let m = MirrorSymmetry::detect(c.surface.positions(), 1e-9).unwrap();
    /// // A tilted copy is not symmetric; its symmetrisation is.
    /// let mut p: Vec<_> = c.surface.positions().iter().map(|q| q + nalgebra::Vector3::new(0.01 * q.z, 0.0, 0.0)).collect();
    /// m.symmetrize(&mut p);
    /// assert!(MirrorSymmetry::detect(&p, 1e-12).is_ok());
    /// ```
    pub fn symmetrize(&self, positions: &mut [Vector3<f64>]) {
        let old = positions.to_vec();
        for (v, p) in positions.iter_mut().enumerate() {
            let [a, b, c] = self.images[v].map(|i| old[i as usize]);
            *p = 0.25
                * (old[v]
                    + Vector3::new(-a.x, a.y, a.z)
                    + Vector3::new(b.x, -b.y, b.z)
                    + Vector3::new(-c.x, -c.y, c.z));
        }
    }

    /// Makes `positions` exactly symmetric under the half turn (x, y, z) → (−x, −y, z), the
    /// subgroup of the two mirrors: each vertex becomes the average of its own position and its
    /// half-turn image's turned back.
    ///
    /// ```
    /// use minimize::vesicle::MirrorSymmetry;
    /// let c = mesh::composite_vesicle(&mesh::CompositeSpec::new(1.0, 0.08, 300)).unwrap();
    /// let m = MirrorSymmetry::detect(c.surface.positions(), 1e-9).unwrap();
    /// let tilt = |q: &nalgebra::Vector3<f64>| q + nalgebra::Vector3::new(0.01 * q.z, 0.002, 0.0);
    /// let mut p: Vec<_> = c.surface.positions().iter().map(tilt).collect();
    /// m.symmetrize_half_turn(&mut p);
    /// // The half turn maps the result onto itself (vertex v onto its image), to rounding.
    /// let turned = |q: &nalgebra::Vector3<f64>| nalgebra::Vector3::new(-q.x, -q.y, q.z);
    /// let far = p.iter().map(|q| p.iter().map(|r| (turned(q) - r).norm()).fold(f64::INFINITY, f64::min));
    /// assert!(far.fold(0.0, f64::max) < 1e-12);
    /// ```
    pub fn symmetrize_half_turn(&self, positions: &mut [Vector3<f64>]) {
        let old = positions.to_vec();
        for (v, p) in positions.iter_mut().enumerate() {
            let c = old[self.images[v][2] as usize];
            *p = 0.5 * (old[v] + Vector3::new(-c.x, -c.y, c.z));
        }
    }

    /// Number of orbits (reduced vertices).
    pub fn representatives(&self) -> usize {
        self.owner
            .iter()
            .enumerate()
            .filter(|(v, r)| **r as usize == *v)
            .count()
    }
}

/// Nearest-vertex lookup within a tolerance on a hash grid (symmetry detection).
struct PointGrid<'a> {
    positions: &'a [Vector3<f64>],
    cell: f64,
    tol: f64,
    grid: std::collections::HashMap<(i64, i64, i64), Vec<u32>>,
}

impl<'a> PointGrid<'a> {
    fn new(positions: &'a [Vector3<f64>], tol: f64) -> Self {
        let cell = (tol * 10.0).max(1e-12);
        let mut grid: std::collections::HashMap<(i64, i64, i64), Vec<u32>> =
            std::collections::HashMap::new();
        for (v, p) in positions.iter().enumerate() {
            grid.entry(Self::key(cell, p)).or_default().push(v as u32);
        }
        Self {
            positions,
            cell,
            tol,
            grid,
        }
    }
    fn key(cell: f64, p: &Vector3<f64>) -> (i64, i64, i64) {
        (
            (p.x / cell).round() as i64,
            (p.y / cell).round() as i64,
            (p.z / cell).round() as i64,
        )
    }
    /// The vertex nearest to `q` within the tolerance.
    fn find(&self, q: Vector3<f64>) -> Option<u32> {
        let (a, b, c) = Self::key(self.cell, &q);
        let mut best: Option<(f64, u32)> = None;
        for da in -1..=1 {
            for db in -1..=1 {
                for dc in -1..=1 {
                    if let Some(list) = self.grid.get(&(a + da, b + db, c + dc)) {
                        for &v in list {
                            let d = (self.positions[v as usize] - q).norm();
                            if d <= self.tol && best.is_none_or(|(bd, _)| d < bd) {
                                best = Some((d, v));
                            }
                        }
                    }
                }
            }
        }
        best.map(|(_, v)| v)
    }
}

/// The image of every vertex under the half turn (x, y, z) → (−x, −y, z), found to within
/// `tol`; an error if some vertex has none.
pub(crate) fn half_turn_images(
    positions: &[Vector3<f64>],
    tol: f64,
) -> Result<Vec<u32>, MinimizeError> {
    let grid = PointGrid::new(positions, tol);
    positions
        .iter()
        .enumerate()
        .map(|(v, p)| {
            grid.find(Vector3::new(-p.x, -p.y, p.z))
                .ok_or_else(|| MinimizeError::InvalidInput {
                    field: "half-turn symmetry",
                    value: format!(
                        "vertex {v} at ({:.6}, {:.6}, {:.6}) has no image",
                        p.x, p.y, p.z
                    ),
                    expected: "a mesh symmetric under (x, y, z) -> (-x, -y, z)",
                })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::MirrorSymmetry;

    #[test]
    fn the_construction_gives_the_images_found_from_the_positions() {
        for (alpha, phi_s, facets) in [(1.0, 0.08, 300), (2.1, 0.02, 600), (3.5, 0.08, 1200)] {
            let spec = mesh::CompositeSpec::new(alpha, phi_s, facets);
            let c = mesh::composite_vesicle(&spec).unwrap();
            let built = MirrorSymmetry::of_mesh(&c).unwrap();
            let found = MirrorSymmetry::detect(c.surface.positions(), 1e-9).unwrap();
            assert_eq!(built.images, found.images, "alpha {alpha}, phi_s {phi_s}");
            assert_eq!(built.owner, found.owner);
            assert_eq!(built.signs, found.signs);
            assert_eq!(built.on_x_plane, found.on_x_plane);
            assert_eq!(built.on_y_plane, found.on_y_plane);
            assert_eq!(
                built.half_turn_images(),
                super::half_turn_images(c.surface.positions(), 1e-9).unwrap()
            );
        }
    }
}
