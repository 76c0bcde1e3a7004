//! The vesicle problem of SI section 4, step 5: the `elastic` energies (bending on every
//! vertex, strain on the solid, line tension on the boundary) at fixed A\_solid, A\_fluid
//! and V, as a [`Problem`] for the [`crate::Minimizer`].
//!
//! - [`ElasticFunction`] adapts any [`elastic::Functional`] to [`SmoothFunction`] (its own
//!   Hessian pattern, computed once).
//! - [`VesicleProblem`] builds the problem on a [`mesh::Surface`]: the strain term is
//!   built with Y = 1 and weighted by Y, so stiffness continuation is a weight change
//!   ([`VesicleProblem::set_young_modulus`]); the rigid-body modes are gauge-fixed
//!   ([`crate::rigid_body_gauge`]); the inertia-control metric M is the lumped vertex
//!   area (star area / 3); a [`FoldGuard`] rejects trial configurations with a
//!   degenerate facet or a fold (adjacent facet normals more than 90° apart), which
//!   the line search then backs away from (typed error `Tangled` at the start).
//!
//! Tangential modes: in the fluid the energy barely changes when vertices slide along
//! the surface, and the discrete star_perp energy even decreases slightly by sliding
//! (negative tangential eigenvalues: the mesh distorts). [`StepMode::NormalFluid`]
//! removes them: fluid vertices step along their normal only (per-vertex frames,
//! [`crate::StepFrames`]; solid and boundary vertices keep all three directions), the
//! rigid motions are fixed by six linear constraints, and
//! [`VesicleProblem::tangential_average`] (Surface Evolver's `V`) re-spaces the fluid
//! vertices between runs. With it a fluid vesicle reaches the paper's 1e-9 step in a
//! handful of Newton iterations; the test `converged_energy_does_not_depend_on_the_tangential_treatment`
//! checks that averaging and full-coordinate steps change the energy by less than the
//! discretisation error. [`StepMode::FullCoordinates`] (all coordinates, six fixed
//! gauge coordinates) is kept for comparison and for solids: there the Newton steps
//! wander in the nearly flat tangential modes at the 1e-8 level.

use std::f64::consts::PI;
use std::sync::Arc;

use elastic::{
    flatten, region_facets, BendingEnergy, EnclosedVolume, FacetArea, Functional, HessianPattern,
    LineEnergy, Parameters, StrainEnergy,
};
use mesh::{Region, Surface, VertexClass};
use nalgebra::Vector3;

use crate::error::MinimizeError;
use crate::solver::function::{EvaluationError, FunctionError, SmoothFunction};
use crate::solver::gauge::{rigid_body_constraints, rigid_body_gauge};
use crate::solver::problem::{Problem, StepFrames};

pub mod embedding;
pub(crate) mod protocol;
pub mod tension_ensemble;
pub(crate) mod tension_protocol;

/// How Newton steps move the vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepMode {
    /// All coordinates move; rigid motions gauge-fixed by six fixed coordinates.
    FullCoordinates,
    /// Fluid vertices move along their normal only (tangential modes removed from the
    /// Newton system); solid and boundary vertices move freely; rigid motions fixed by
    /// six linear constraints. Combine with [`VesicleProblem::tangential_average`]
    /// between runs (Surface Evolver's `V`).
    NormalFluid,
    /// [`StepMode::NormalFluid`] restricted to shapes symmetric under the two mirror
    /// planes x = 0 and y = 0 ([`MirrorFrames`]; the composite mesh is built with
    /// them): every orbit of up to four vertices moves with one representative, a
    /// quarter of the unknowns. Symmetry fixes the rigid motions except the
    /// translation along z, which one linear constraint holds. It removes the soft
    /// mode that rotates a bent circular domain's bending direction (α = 1: the
    /// energy depends on that direction only through the mesh, measured lowest
    /// eigenvalue 10⁻³ at Y = 10⁴, and Newton creeps along the curved valley for
    /// hundreds of iterations); a minimum of the reduced problem is a critical point
    /// of the full one (symmetric criticality), and the full-space saddle check
    /// ([`VesicleProblem::full_space_lowest_eigenvalue`]) tells whether it is a
    /// minimum there too.
    NormalFluidMirrored,
    /// [`StepMode::NormalFluid`] with the rigid motion of the *solid* held instead of
    /// the whole vesicle's ([`crate::rigid_body_constraints_on`]): also removes the
    /// three relabelling modes (the solid sliding and spinning over the fluid mesh).
    /// The full-space saddle check and polish of mirror-reduced states use it.
    NormalFluidSolidGauge,
    /// [`StepMode::NormalFluidSolidGauge`] restricted to shapes symmetric under the half turn
    /// (x, y, z) → (−x, −y, z) about the z axis ([`HalfTurnFrames`]), a subgroup of the mirror
    /// symmetry: half the unknowns, and the soft bending-direction mode of a circular domain is
    /// free (a bent domain keeps the half turn at any bending direction). The half turn fixes the
    /// rigid motions except the translation along and the rotation about z, and the solid's
    /// relabelling modes except its spin about z; the solid's translation along z and spin about
    /// z are held. The first stage of the full-space polish of a mirror-reduced saddle.
    NormalFluidHalfTurn,
}

/// The D2 mirror symmetry (x → −x, y → −y) of a mesh, found from its positions.
#[derive(Debug, Clone)]
pub struct MirrorSymmetry {
    owner: Vec<u32>,
    /// Images of each vertex under x → −x, y → −y and both.
    images: Vec<[u32; 3]>,
    signs: Vec<[f64; 2]>,
    on_x_plane: Vec<bool>,
    on_y_plane: Vec<bool>,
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

/// The six linear constraints holding the solid's rigid motion at `x` (translations x, y, z,
/// then rotations about x, y, z), or the whole vesicle's when fewer than three vertices are
/// solid.
fn solid_gauge(
    x: &[f64],
    frames: &NormalFrames,
) -> Result<Vec<(crate::LinearFunction, f64, f64)>, MinimizeError> {
    let solid: Vec<bool> = frames.fluid.iter().map(|f| !f).collect();
    if solid.iter().filter(|s| **s).count() >= 3 {
        crate::solver::gauge::rigid_body_constraints_on(x, &solid)
    } else {
        rigid_body_constraints(x)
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
fn half_turn_images(positions: &[Vector3<f64>], tol: f64) -> Result<Vec<u32>, MinimizeError> {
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

/// [`NormalFrames`] on the mirror-symmetric subspace (see
/// [`StepMode::NormalFluidMirrored`]): representatives keep their directions
/// restricted to the mirror planes they lie on; every other vertex moves with its
/// representative, mirrored.
pub struct MirrorFrames {
    inner: NormalFrames,
    symmetry: MirrorSymmetry,
}

impl MirrorFrames {
    fn rep_columns(&self, v: usize, inner: &[f64; 9]) -> (usize, [f64; 9]) {
        let (ox, oy) = (self.symmetry.on_x_plane[v], self.symmetry.on_y_plane[v]);
        let mut out = [0.0; 9];
        if self.inner.fluid[v] {
            let mut n = Vector3::new(inner[0], inner[1], inner[2]);
            if ox {
                n.x = 0.0;
            }
            if oy {
                n.y = 0.0;
            }
            let n = n.normalize();
            out[..3].copy_from_slice(&[n.x, n.y, n.z]);
            return (1, out);
        }
        let mut k = 0;
        for (axis, skip) in [(0, ox), (1, oy), (2, false)] {
            if !skip {
                out[3 * k + axis] = 1.0;
                k += 1;
            }
        }
        (k, out)
    }
}

impl StepFrames for MirrorFrames {
    fn dims(&self) -> Vec<usize> {
        let id = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        (0..self.inner.fluid.len())
            .map(|v| self.rep_columns(self.symmetry.owner[v] as usize, &id).0)
            .collect()
    }
    fn frames(&self, x: &[f64], out: &mut [[f64; 9]]) {
        self.inner.frames(x, out);
        let n = out.len();
        for (v, o) in out.iter_mut().enumerate() {
            if self.symmetry.owner[v] as usize == v {
                *o = self.rep_columns(v, o).1;
            }
        }
        for v in 0..n {
            let r = self.symmetry.owner[v] as usize;
            if r != v {
                let [sx, sy] = self.symmetry.signs[v];
                let mut b = out[r];
                for p in 0..3 {
                    b[3 * p] *= sx;
                    b[3 * p + 1] *= sy;
                }
                out[v] = b;
            }
        }
    }
    fn owners(&self) -> Option<Vec<u32>> {
        Some(self.symmetry.owner.clone())
    }
    fn symmetry_images(&self) -> Option<Vec<Vec<u32>>> {
        let images = &self.symmetry.images;
        Some(
            (0..3)
                .map(|g| images.iter().map(|i| i[g]).collect())
                .collect(),
        )
    }
}

/// [`NormalFrames`] on the half-turn-symmetric subspace (see [`StepMode::NormalFluidHalfTurn`]):
/// each pair {v, v'} with v' the image of v under (x, y, z) → (−x, −y, z) moves with its lower
/// index, the other member's directions rotated; a vertex on the z axis moves along z only.
pub struct HalfTurnFrames {
    inner: NormalFrames,
    owner: Vec<u32>,
    image: Vec<u32>,
}

impl HalfTurnFrames {
    fn new(inner: NormalFrames, image: Vec<u32>) -> Self {
        let owner = image
            .iter()
            .enumerate()
            .map(|(v, &w)| (v as u32).min(w))
            .collect();
        Self {
            inner,
            owner,
            image,
        }
    }
    fn on_axis(&self, v: usize) -> bool {
        self.image[v] as usize == v
    }
}

impl StepFrames for HalfTurnFrames {
    fn dims(&self) -> Vec<usize> {
        (0..self.owner.len())
            .map(|v| {
                if self.inner.fluid[v] || self.on_axis(v) {
                    1
                } else {
                    3
                }
            })
            .collect()
    }
    fn frames(&self, x: &[f64], out: &mut [[f64; 9]]) {
        self.inner.frames(x, out);
        for (v, o) in out.iter_mut().enumerate() {
            if self.on_axis(v) {
                // The normal of a symmetric shape is along z on the axis; a solid vertex
                // there moves along z only.
                let z = if self.inner.fluid[v] && o[2] < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                *o = [0.0, 0.0, z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            }
        }
        for v in 0..out.len() {
            let r = self.owner[v] as usize;
            if r != v {
                let mut b = out[r];
                for p in 0..3 {
                    b[3 * p] = -b[3 * p];
                    b[3 * p + 1] = -b[3 * p + 1];
                }
                out[v] = b;
            }
        }
    }
    fn owners(&self) -> Option<Vec<u32>> {
        Some(self.owner.clone())
    }
    fn symmetry_images(&self) -> Option<Vec<Vec<u32>>> {
        Some(vec![self.image.clone()])
    }
}

/// Normal-only frames on fluid vertices (area-weighted vertex normal), full frames elsewhere.
pub struct NormalFrames {
    triangles: Vec<[u32; 3]>,
    fluid: Vec<bool>,
}

impl NormalFrames {
    /// Normal-only frames on the fluid vertices of `surface`.
    fn on(surface: &Surface) -> Self {
        Self {
            triangles: surface.triangles().to_vec(),
            fluid: surface
                .vertex_classes()
                .iter()
                .map(|c| *c == VertexClass::Fluid)
                .collect(),
        }
    }
}

impl StepFrames for NormalFrames {
    fn dims(&self) -> Vec<usize> {
        self.fluid.iter().map(|f| if *f { 1 } else { 3 }).collect()
    }
    fn frames(&self, x: &[f64], out: &mut [[f64; 9]]) {
        let mut normals = vec![Vector3::zeros(); self.fluid.len()];
        let p = |v: u32| {
            Vector3::new(
                x[3 * v as usize],
                x[3 * v as usize + 1],
                x[3 * v as usize + 2],
            )
        };
        for &[a, b, c] in &self.triangles {
            let n = (p(b) - p(a)).cross(&(p(c) - p(a)));
            for v in [a, b, c] {
                normals[v as usize] += n;
            }
        }
        for (v, o) in out.iter_mut().enumerate() {
            if self.fluid[v] {
                let n = normals[v].normalize();
                *o = [n.x, n.y, n.z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            } else {
                *o = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
            }
        }
    }
}

/// An `elastic` error of the term `name`, typed ([`MinimizeError::Function`]).
fn elastic_err(name: &str) -> impl FnOnce(elastic::ElasticError) -> MinimizeError + '_ {
    move |e| FunctionError::new(name, e).into()
}

/// An [`elastic::Functional`] seen as a [`SmoothFunction`] over the 3n coordinates.
pub struct ElasticFunction {
    inner: Arc<dyn Functional>,
    pattern: HessianPattern,
}

impl ElasticFunction {
    /// Wraps `inner`, computing its Hessian pattern once.
    pub fn new(inner: Arc<dyn Functional>) -> Result<Self, MinimizeError> {
        let pattern = HessianPattern::new(inner.n_vertices(), &[inner.as_ref()])
            .map_err(elastic_err(inner.name()))?;
        Ok(Self { inner, pattern })
    }
}

impl SmoothFunction for ElasticFunction {
    fn dim(&self) -> usize {
        3 * self.inner.n_vertices()
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let cp = self.pattern.col_ptr();
        let ri = self.pattern.row_idx();
        (0..cp.len() - 1)
            .flat_map(|c| ri[cp[c]..cp[c + 1]].iter().map(move |&r| (r, c)))
            .collect()
    }
    fn value(&self, x: &[f64]) -> Result<f64, EvaluationError> {
        Ok(self.inner.value(x)?)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.fill(0.0);
        self.inner.add_gradient(x, 1.0, g)?;
        Ok(())
    }
    fn hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        self.fill_hessian(x, None, false, h)
    }
    fn convexified_hessian_values(&self, x: &[f64], h: &mut [f64]) -> Result<(), EvaluationError> {
        self.fill_hessian(x, None, true, h)
    }
    fn hessian_elements(&self) -> Option<Vec<Vec<u32>>> {
        let mut stencils = elastic::Stencils::new();
        self.inner.stencils(&mut stencils);
        Some(
            (0..stencils.len())
                .map(|e| stencils.get(e).to_vec())
                .collect(),
        )
    }
    fn weighted_hessian_values(
        &self,
        x: &[f64],
        weights: &[f64],
        h: &mut [f64],
    ) -> Result<(), EvaluationError> {
        self.fill_hessian(x, Some(weights), false, h)
    }
    fn weighted_convexified_hessian_values(
        &self,
        x: &[f64],
        weights: &[f64],
        h: &mut [f64],
    ) -> Result<(), EvaluationError> {
        self.fill_hessian(x, Some(weights), true, h)
    }
}

impl ElasticFunction {
    /// The (weighted, convexified) Hessian values, or the functional's error.
    fn fill_hessian(
        &self,
        x: &[f64],
        weights: Option<&[f64]>,
        convexified: bool,
        h: &mut [f64],
    ) -> Result<(), EvaluationError> {
        h.fill(0.0);
        let mut sink = match weights {
            Some(w) => self.pattern.weighted_sink(0, 1.0, w, h)?,
            None => self.pattern.sink(0, 1.0, h)?,
        };
        if convexified {
            self.inner.add_convexified_hessian(x, &mut sink)?;
        } else {
            self.inner.add_hessian(x, &mut sink)?;
        }
        Ok(())
    }
}

/// A zero energy whose [`SmoothFunction::check`] rejects folded or degenerate meshes.
pub struct FoldGuard {
    dim: usize,
    triangles: Vec<[u32; 3]>,
    edge_facets: Vec<[u32; 2]>,
}

impl FoldGuard {
    /// Guard for `surface`'s topology.
    pub fn new(surface: &Surface) -> Self {
        Self {
            dim: 3 * surface.n_vertices(),
            triangles: surface.triangles().to_vec(),
            edge_facets: surface.topology().edge_facets().to_vec(),
        }
    }
    fn normal(&self, x: &[f64], f: usize) -> Vector3<f64> {
        let p = |v: u32| {
            Vector3::new(
                x[3 * v as usize],
                x[3 * v as usize + 1],
                x[3 * v as usize + 2],
            )
        };
        let [a, b, c] = self.triangles[f];
        (p(b) - p(a)).cross(&(p(c) - p(a)))
    }
}

impl SmoothFunction for FoldGuard {
    fn dim(&self) -> usize {
        self.dim
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    fn value(&self, _x: &[f64]) -> Result<f64, EvaluationError> {
        Ok(0.0)
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) -> Result<(), EvaluationError> {
        g.fill(0.0);
        Ok(())
    }
    fn hessian_values(&self, _x: &[f64], _h: &mut [f64]) -> Result<(), EvaluationError> {
        Ok(())
    }
    fn check(&self, x: &[f64]) -> Result<(), String> {
        for (f, _) in self.triangles.iter().enumerate() {
            let n = self.normal(x, f);
            if !(n.norm() > 1e-300) {
                return Err(format!("facet {f} is degenerate"));
            }
        }
        for (e, &[l, r]) in self.edge_facets.iter().enumerate() {
            let (nl, nr) = (self.normal(x, l as usize), self.normal(x, r as usize));
            if nl.dot(&nr) < 0.0 {
                return Err(format!("fold at edge {e} (facets {l}, {r} inverted)"));
            }
        }
        Ok(())
    }
}

/// Reported quantities of a vesicle state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VesicleReport {
    /// Total energy / (8πB).
    pub energy_over_8pi_b: f64,
    /// Bending energy of the fluid vertices (and half of the boundary vertices) / (8πB).
    pub bending_fluid_over_8pi_b: f64,
    /// Bending energy of the solid-interior vertices (and half the boundary) / (8πB).
    pub bending_solid_over_8pi_b: f64,
    /// Strain energy / (8πB).
    pub strain_over_8pi_b: f64,
    /// Reduced volume √(36π) V / A^{3/2}.
    pub reduced_volume: f64,
    /// A\_solid / A.
    pub solid_area_fraction: f64,
    /// Σ of angle deficits over solid-interior vertices (integrated Gaussian curvature).
    pub solid_gaussian_curvature: f64,
}

/// The energy problem of a (composite) vesicle on a fixed mesh.
pub struct VesicleProblem {
    /// The problem handed to the minimiser.
    pub problem: Problem,
    surface: Surface,
    bending: Arc<BendingEnergy>,
    bending_modulus: f64,
    strain: Option<(usize, Arc<StrainEnergy>)>,
    volume_index: usize,
    area_indices: Vec<usize>,
    total_area: f64,
    reference: Vec<Vector3<f64>>,
    parameters: Parameters,
    mode: StepMode,
    /// The term τ·A\_fluid of the tension ensemble, which replaces the fluid-area
    /// constraint ([`crate::TensionProblem`]); `None` in the v̄ ensemble.
    fluid_tension: Option<usize>,
}

impl std::fmt::Debug for VesicleProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VesicleProblem")
            .field("problem", &self.problem)
            .field("total_area", &self.total_area)
            .finish()
    }
}

impl VesicleProblem {
    /// The problem on `surface` with the solid's flat `reference` positions (one per
    /// vertex; fluid entries unused), parameters `p`, and targets A\_solid and A\_fluid
    /// equal to the reference solid area and the current fluid area, V set by
    /// `reduced_volume` v̄ = √(36π) V / A^{3/2}. Without solid facets the problem is a
    /// fluid vesicle (no strain term, no solid-area constraint).
    pub fn new(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
    ) -> Result<Self, MinimizeError> {
        Self::with_step_mode(
            surface,
            reference,
            p,
            reduced_volume,
            StepMode::FullCoordinates,
        )
    }

    /// As [`Self::new`] with a choice of [`StepMode`].
    pub fn with_step_mode(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
        mode: StepMode,
    ) -> Result<Self, MinimizeError> {
        Self::build(surface, reference, p, reduced_volume, mode, None)
    }

    /// As [`Self::with_step_mode`]; with `fluid_tension` = Some(τ) the fluid area is not held
    /// but enters the energy as the term τ·A\_fluid (the tension ensemble).
    pub(crate) fn build(
        surface: &Surface,
        reference: &[Vector3<f64>],
        p: &Parameters,
        reduced_volume: f64,
        mode: StepMode,
        fluid_tension: Option<f64>,
    ) -> Result<Self, MinimizeError> {
        if !(reduced_volume > 0.0 && reduced_volume <= 1.0) {
            return Err(MinimizeError::InvalidInput {
                field: "reduced_volume",
                value: reduced_volume.to_string(),
                expected: "in (0, 1]",
            });
        }
        if !(p.young_modulus >= 0.0 && p.young_modulus.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "young_modulus",
                value: p.young_modulus.to_string(),
                expected: "finite and >= 0",
            });
        }
        let n = surface.n_vertices();
        let dim = 3 * n;
        let x = flatten(surface.positions());
        let solid = region_facets(surface, Region::Solid);
        let fluid = region_facets(surface, Region::Fluid);
        let mut problem = Problem::new(dim)?;
        let bending = Arc::new(
            BendingEnergy::new(p.bending, p.bending_modulus, n, surface.triangles())
                .map_err(elastic_err("bending"))?,
        );
        problem.add_term(
            "bending",
            Box::new(ElasticFunction::new(bending.clone())?),
            1.0,
        )?;
        let mut strain = None;
        let mut area_indices = Vec::new();
        let solid_ref_area = if solid.is_empty() {
            0.0
        } else {
            let s = Arc::new(
                StrainEnergy::from_reference_positions(
                    1.0,
                    p.poisson_ratio,
                    n,
                    &solid,
                    &flatten(reference),
                )
                .map_err(elastic_err("strain"))?,
            );
            let idx = problem.add_term(
                "strain",
                Box::new(ElasticFunction::new(s.clone())?),
                p.young_modulus,
            )?;
            strain = Some((idx, s));
            let ref_flat = flatten(reference);
            let a = FacetArea::new("solid_area", n, &solid).map_err(elastic_err("solid_area"))?;
            let a_ref = a.value(&ref_flat).map_err(elastic_err("solid_area"))?;
            area_indices.push(problem.add_constraint(
                "solid_area",
                Box::new(ElasticFunction::new(Arc::new(a))?),
                a_ref,
            )?);
            if p.line_tension != 0.0 {
                let line = Arc::new(
                    LineEnergy::new(p.line_tension, n, surface.topology().boundary_edges())
                        .map_err(elastic_err("line"))?,
                );
                problem.add_term("line", Box::new(ElasticFunction::new(line)?), 1.0)?;
            }
            a_ref
        };
        let fa = FacetArea::new("fluid_area", n, &fluid).map_err(elastic_err("fluid_area"))?;
        let fluid_area = fa.value(&x).map_err(elastic_err("fluid_area"))?;
        let fa = Box::new(ElasticFunction::new(Arc::new(fa))?);
        let fluid_tension = match fluid_tension {
            Some(tension) => Some(problem.add_term("fluid tension", fa, tension)?),
            None => {
                area_indices.push(problem.add_constraint("fluid_area", fa, fluid_area)?);
                None
            }
        };
        let total_area = solid_ref_area + fluid_area;
        let volume = EnclosedVolume::new(n, surface.triangles()).map_err(elastic_err("volume"))?;
        let v_target = reduced_volume * total_area.powf(1.5) / (36.0 * PI).sqrt();
        let volume_index = problem.add_constraint(
            "volume",
            Box::new(ElasticFunction::new(Arc::new(volume))?),
            v_target,
        )?;
        problem.add_term("fold guard", Box::new(FoldGuard::new(surface)), 0.0)?;
        match mode {
            StepMode::FullCoordinates => problem.fix(&rigid_body_gauge(&x, 3)?)?,
            StepMode::NormalFluidMirrored => {
                let symmetry = MirrorSymmetry::detect(surface.positions(), 1e-9)?;
                // Symmetry leaves only the translation along z.
                let z: Vec<f64> = (0..3 * n)
                    .map(|i| if i % 3 == 2 { 1.0 } else { 0.0 })
                    .collect();
                let target: f64 = x.iter().skip(2).step_by(3).sum();
                let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
                problem.add_constraint_with_scale(
                    "z gauge",
                    Box::new(crate::LinearFunction(z)),
                    target,
                    n as f64 * xmax,
                )?;
                problem.set_step_frames(Box::new(MirrorFrames {
                    inner: NormalFrames::on(surface),
                    symmetry,
                }))?;
            }
            StepMode::NormalFluidHalfTurn => {
                let images = half_turn_images(surface.positions(), 1e-9)?;
                let frames = NormalFrames::on(surface);
                let mut gauge = solid_gauge(&x, &frames)?;
                // Translations x, y, z, then rotations about x, y, z: the half turn keeps the
                // translation along z and the rotation about z.
                for (f, t, scale) in [gauge.swap_remove(5), gauge.swap_remove(2)] {
                    problem.add_constraint_with_scale("rigid gauge", Box::new(f), t, scale)?;
                }
                problem.set_step_frames(Box::new(HalfTurnFrames::new(frames, images)))?;
            }
            StepMode::NormalFluid | StepMode::NormalFluidSolidGauge => {
                let frames = NormalFrames::on(surface);
                let gauge = if mode == StepMode::NormalFluidSolidGauge {
                    solid_gauge(&x, &frames)?
                } else {
                    rigid_body_constraints(&x)?
                };
                for (f, t, scale) in gauge {
                    problem.add_constraint_with_scale("rigid gauge", Box::new(f), t, scale)?;
                }
                problem.set_step_frames(Box::new(frames))?;
            }
        }
        let mut star = vec![0.0; n];
        mesh::geometry::vertex_star_areas(surface.positions(), surface.topology(), &mut star);
        let metric: Vec<f64> = star.iter().flat_map(|a| [a / 3.0; 3]).collect();
        problem.set_metric(metric)?;
        Ok(Self {
            problem,
            surface: surface.clone(),
            bending,
            bending_modulus: p.bending_modulus,
            strain,
            volume_index,
            area_indices,
            total_area,
            reference: reference.to_vec(),
            parameters: *p,
            mode,
            fluid_tension,
        })
    }

    /// The step mode the problem was built with.
    pub fn step_mode(&self) -> StepMode {
        self.mode
    }

    /// The lowest eigenvalue of the constrained Hessian of the Lagrangian at `x` in
    /// the *full* space of normal-only fluid steps (no symmetry), the solid's rigid
    /// motion and with it the relabelling modes held ([`VesicleProblem::full_space`]):
    /// the saddle check of a state found in a symmetry-reduced space
    /// ([`StepMode::NormalFluidMirrored`]). `multipliers` are that run's; their
    /// area and volume entries are reused (the gauge multipliers vanish at a critical
    /// point).
    pub fn full_space_lowest_eigenvalue(
        &self,
        x: &[f64],
        multipliers: &[f64],
    ) -> Result<Option<f64>, MinimizeError> {
        let full = self.full_space(x)?;
        let mut nu = vec![0.0; full.problem.constraints().len()];
        for &i in self.area_indices.iter().chain([&self.volume_index]) {
            nu[i] = multipliers.get(i).copied().unwrap_or(0.0);
        }
        let mut solver = crate::Minimizer::new(&full.problem, crate::Settings::default())?;
        let pairs = solver.lowest_eigenpairs(&full.problem, x, &nu, 1)?;
        Ok(pairs.first().map(|p| p.0))
    }

    /// The same problem (mesh, reference, targets, Y) with normal-only fluid steps in
    /// the full space, the solid's rigid motion held at its value at `x`
    /// ([`StepMode::NormalFluidSolidGauge`]).
    pub fn full_space(&self, x: &[f64]) -> Result<VesicleProblem, MinimizeError> {
        self.in_space(x, StepMode::NormalFluidSolidGauge)
    }

    /// The same problem at `x` in the half-turn-symmetric subspace
    /// ([`StepMode::NormalFluidHalfTurn`]); `x` must be half-turn symmetric (a mirror-reduced
    /// state is).
    pub fn half_turn_space(&self, x: &[f64]) -> Result<VesicleProblem, MinimizeError> {
        self.in_space(x, StepMode::NormalFluidHalfTurn)
    }

    fn in_space(&self, x: &[f64], mode: StepMode) -> Result<VesicleProblem, MinimizeError> {
        let tension = self.fluid_tension.map(|k| self.problem.terms()[k].weight);
        self.in_space_with(x, mode, tension)
    }

    /// The same mesh, reference, Y, A\_solid and V targets at `x` in step mode `mode`, the fluid
    /// area held at this problem's target (`fluid_tension` None; a v̄-ensemble problem) or
    /// free under the tension term τ·A\_fluid (Some(τ)).
    pub(crate) fn in_space_with(
        &self,
        x: &[f64],
        mode: StepMode,
        fluid_tension: Option<f64>,
    ) -> Result<VesicleProblem, MinimizeError> {
        let mut surface = self.surface.clone();
        let positions: Vec<Vector3<f64>> = x
            .chunks(3)
            .map(|p| Vector3::new(p[0], p[1], p[2]))
            .collect();
        surface
            .set_positions(&positions)
            .map_err(|e| MinimizeError::Mesh {
                reason: e.to_string(),
            })?;
        let p = &self.parameters;
        let mut out = Self::build(&surface, &self.reference, p, 0.5, mode, fluid_tension)?;
        let held = self.problem.constraints();
        if self.strain.is_some() {
            out.problem
                .set_target(out.area_indices[0], held[self.area_indices[0]].target)?;
        }
        // A fluid area not held in one of the two stays at its value at `x`.
        if self.fluid_tension.is_none() && fluid_tension.is_none() {
            let target = held[self.fluid_area_index()].target;
            out.problem.set_target(out.fluid_area_index(), target)?;
        }
        out.problem
            .set_target(out.volume_index, held[self.volume_index].target)?;
        out.total_area = self.total_area;
        if let Some((idx, _)) = self.strain {
            out.set_young_modulus(self.problem.terms()[idx].weight)?;
        }
        Ok(out)
    }

    /// Sets Y (stiffness continuation); no effect on a fluid vesicle.
    pub fn set_young_modulus(&mut self, young: f64) -> Result<(), MinimizeError> {
        if let Some((idx, _)) = self.strain {
            self.problem.set_weight(idx, young)?;
        }
        Ok(())
    }

    /// Sets the target reduced volume (continuation in v̄).
    pub fn set_reduced_volume(&mut self, reduced_volume: f64) -> Result<(), MinimizeError> {
        if !(reduced_volume > 0.0 && reduced_volume <= 1.0) {
            return Err(MinimizeError::InvalidInput {
                field: "reduced_volume",
                value: reduced_volume.to_string(),
                expected: "in (0, 1]",
            });
        }
        let v = reduced_volume * self.total_area.powf(1.5) / (36.0 * PI).sqrt();
        self.problem.set_target(self.volume_index, v)
    }

    /// Sets the fluid-area target (and with it the total area that v̄ refers to),
    /// keeping the target reduced volume: used when a run starts from another
    /// embedding of the mesh than the one whose areas define the problem.
    pub fn set_fluid_area(
        &mut self,
        fluid_area: f64,
        reduced_volume: f64,
    ) -> Result<(), MinimizeError> {
        if !(fluid_area > 0.0 && fluid_area.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "fluid_area",
                value: fluid_area.to_string(),
                expected: "finite and > 0",
            });
        }
        self.set_fluid_area_at_fixed_volume(fluid_area)?;
        self.set_reduced_volume(reduced_volume)
    }

    /// Index of the fluid-area constraint among the problem's constraints (its multiplier
    /// is the fluid tension τ = −∂E/∂A\_fluid at fixed V and A\_solid).
    pub fn fluid_area_index(&self) -> usize {
        *self
            .area_indices
            .last()
            .expect("every vesicle has a fluid area")
    }

    /// The current fluid-area target.
    pub fn fluid_area_target(&self) -> f64 {
        self.problem.constraints()[self.fluid_area_index()].target
    }

    /// Sets the fluid-area target and leaves the volume target where it is (so v̄ changes
    /// with the total area): the perturbation whose energy change defines the fluid
    /// tension τ = −∂E/∂A\_fluid at fixed V and A\_solid.
    pub fn set_fluid_area_at_fixed_volume(&mut self, fluid_area: f64) -> Result<(), MinimizeError> {
        if !(fluid_area > 0.0 && fluid_area.is_finite()) {
            return Err(MinimizeError::InvalidInput {
                field: "fluid_area",
                value: fluid_area.to_string(),
                expected: "finite and > 0",
            });
        }
        let idx = self.fluid_area_index();
        let old = self.problem.constraints()[idx].target;
        self.problem.set_target(idx, fluid_area)?;
        self.total_area += fluid_area - old;
        Ok(())
    }

    /// The bending modulus B (the energy unit of the reports, 8πB).
    pub fn bending_modulus(&self) -> f64 {
        self.bending_modulus
    }

    /// The total area A\_solid + A\_fluid that v̄ refers to (the targets, in the v̄ ensemble).
    pub fn total_area_target(&self) -> f64 {
        self.total_area
    }

    /// The mesh the problem was built on (topology and vertex classes).
    pub(crate) fn surface(&self) -> &Surface {
        &self.surface
    }

    /// Index of the volume constraint (its multiplier ν\_V is minus the pressure difference).
    pub(crate) fn volume_index(&self) -> usize {
        self.volume_index
    }

    /// Index of the tension term τ·A\_fluid of a tension-ensemble problem.
    pub(crate) fn fluid_tension_term(&self) -> Option<usize> {
        self.fluid_tension
    }

    /// Number of area constraints (1 for a fluid vesicle, 2 with a solid).
    pub fn area_constraints(&self) -> usize {
        self.area_indices.len()
    }

    /// The flat coordinates of the mesh's current positions.
    pub fn initial_coordinates(&self) -> Vec<f64> {
        flatten(self.surface.positions())
    }

    /// Tangential vertex averaging of the fluid vertices (Surface Evolver's `V`): each
    /// fluid vertex moves by `fraction` of the way to its ring centroid, projected onto
    /// its tangent plane. Changes the energy only at the level of the discretisation
    /// error; re-minimise (and restore the constraints) afterwards.
    pub fn tangential_average(&self, x: &mut [f64], fraction: f64) {
        let topo = self.surface.topology();
        let classes = self.surface.vertex_classes();
        let old = x.to_vec();
        let frames = NormalFrames {
            triangles: self.surface.triangles().to_vec(),
            fluid: vec![true; classes.len()],
        };
        let mut b = vec![[0.0; 9]; classes.len()];
        frames.frames(&old, &mut b);
        for (v, c) in classes.iter().enumerate() {
            if *c != VertexClass::Fluid {
                continue;
            }
            let ring = topo.ring(v);
            if ring.is_empty() {
                continue;
            }
            let mut centroid = Vector3::zeros();
            for &u in ring {
                let u = u as usize;
                centroid += Vector3::new(old[3 * u], old[3 * u + 1], old[3 * u + 2]);
            }
            centroid /= ring.len() as f64;
            let here = Vector3::new(old[3 * v], old[3 * v + 1], old[3 * v + 2]);
            let n = Vector3::new(b[v][0], b[v][1], b[v][2]);
            let mut d = centroid - here;
            d -= n * n.dot(&d);
            for a in 0..3 {
                x[3 * v + a] += fraction * d[a];
            }
        }
    }

    /// Energies and geometry of the state `x`.
    pub fn report(&self, x: &[f64]) -> Result<VesicleReport, MinimizeError> {
        let eight_pi_b = 8.0 * PI * self.bending_modulus;
        let n = self.surface.n_vertices();
        let mut per_vertex = vec![0.0; n];
        self.bending
            .vertex_energies(x, &mut per_vertex)
            .map_err(elastic_err("bending"))?;
        let classes = self.surface.vertex_classes();
        let (mut fluid, mut solid) = (0.0, 0.0);
        for (e, c) in per_vertex.iter().zip(classes) {
            match c {
                VertexClass::Fluid => fluid += e,
                VertexClass::SolidInterior => solid += e,
                VertexClass::Boundary => {
                    fluid += 0.5 * e;
                    solid += 0.5 * e;
                }
            }
        }
        let strain = match &self.strain {
            Some((idx, s)) => {
                self.problem.terms()[*idx].weight * s.value(x).map_err(elastic_err("strain"))?
            }
            None => 0.0,
        };
        let positions: Vec<Vector3<f64>> = x
            .chunks(3)
            .map(|p| Vector3::new(p[0], p[1], p[2]))
            .collect();
        let topo = self.surface.topology();
        let area = mesh::geometry::total_area(&positions, topo);
        let solid_area = mesh::geometry::region_area(&positions, topo, Region::Solid);
        let mut deficits = vec![0.0; n];
        mesh::geometry::angle_deficits(&positions, topo, &mut deficits);
        let solid_gaussian_curvature = deficits
            .iter()
            .zip(classes)
            .filter(|(_, c)| **c == VertexClass::SolidInterior)
            .map(|(d, _)| d)
            .sum();
        // The elastic energy E: in the tension ensemble, all terms but τ·A_fluid.
        let energy = match self.fluid_tension {
            None => self.problem.energy(x)?,
            Some(k) => (self.problem.terms().iter().enumerate())
                .filter(|(i, _)| *i != k)
                .map(|(_, t)| Ok(t.weight * t.value(x)?))
                .sum::<Result<f64, FunctionError>>()?,
        };
        Ok(VesicleReport {
            energy_over_8pi_b: energy / eight_pi_b,
            bending_fluid_over_8pi_b: fluid / eight_pi_b,
            bending_solid_over_8pi_b: solid / eight_pi_b,
            strain_over_8pi_b: strain / eight_pi_b,
            reduced_volume: mesh::geometry::reduced_volume(&positions, topo),
            solid_area_fraction: solid_area / area,
            solid_gaussian_curvature,
        })
    }
}
