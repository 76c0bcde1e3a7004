//! Step frames ([`StepFrames`]) of a vesicle: normal-only steps on the fluid vertices, and
//! their restriction to the mirror-symmetric and the half-turn-symmetric subspaces.

use mesh::{Surface, VertexClass};
use nalgebra::Vector3;

use crate::solver::problem::StepFrames;

use super::symmetry::MirrorSymmetry;

/// [`NormalFrames`] on the mirror-symmetric subspace (see
/// [`crate::StepMode::NormalFluidMirrored`]): representatives keep their directions
/// restricted to the mirror planes they lie on; every other vertex moves with its
/// representative, mirrored.
pub struct MirrorFrames {
    pub(crate) inner: NormalFrames,
    pub(crate) symmetry: MirrorSymmetry,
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

/// [`NormalFrames`] on the half-turn-symmetric subspace (see [`crate::StepMode::NormalFluidHalfTurn`]):
/// each pair {v, v'} with v' the image of v under (x, y, z) → (−x, −y, z) moves with its lower
/// index, the other member's directions rotated; a vertex on the z axis moves along z only.
pub struct HalfTurnFrames {
    inner: NormalFrames,
    owner: Vec<u32>,
    image: Vec<u32>,
}

impl HalfTurnFrames {
    pub(crate) fn new(inner: NormalFrames, image: Vec<u32>) -> Self {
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
    pub(crate) triangles: Vec<[u32; 3]>,
    pub(crate) fluid: Vec<bool>,
}

impl NormalFrames {
    /// Normal-only frames on the fluid vertices of `surface`.
    pub(crate) fn on(surface: &Surface) -> Self {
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
