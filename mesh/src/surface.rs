//! A closed oriented surface: positions (changed every iteration) plus topology (built once).

use crate::error::{MeshError, Result};
use crate::geometry;
use crate::topology::{Region, Topology, VertexClass};
use nalgebra::Vector3;

/// A closed, consistently oriented triangle mesh with per-facet regions.
///
/// Positions live in a flat `Vec<Vector3<f64>>`; the connectivity is a [`Topology`] built and
/// validated once in [`Surface::new`]. Geometry is computed on request by the free functions of
/// [`crate::geometry`] (allocation-free, writing into caller buffers) or by the allocating
/// convenience methods here.
///
/// ```
/// let s = mesh::icosphere(2).unwrap();
/// assert_eq!(s.n_facets(), 320);
/// assert!((s.area() - 4.0 * std::f64::consts::PI).abs() < 0.4);
/// ```
#[derive(Debug, Clone)]
pub struct Surface {
    positions: Vec<Vector3<f64>>,
    topology: Topology,
}

impl Surface {
    /// Builds a surface; validates topology (closed, oriented, manifold) and finite positions.
    pub fn new(
        positions: Vec<Vector3<f64>>,
        triangles: Vec<[u32; 3]>,
        regions: Vec<Region>,
    ) -> Result<Self> {
        check_finite(&positions)?;
        let topology = Topology::new(positions.len(), triangles, regions)?;
        Ok(Surface {
            positions,
            topology,
        })
    }

    /// Builds a surface from positions and an already built topology.
    pub fn from_topology(positions: Vec<Vector3<f64>>, topology: Topology) -> Result<Self> {
        if positions.len() != topology.n_vertices() {
            return Err(MeshError::LengthMismatch {
                field: "positions",
                got: positions.len(),
                expected: topology.n_vertices(),
            });
        }
        check_finite(&positions)?;
        Ok(Surface {
            positions,
            topology,
        })
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.positions
    }
    /// Mutable vertex positions (the topology is unchanged).
    pub fn positions_mut(&mut self) -> &mut [Vector3<f64>] {
        &mut self.positions
    }
    /// Replaces all positions; `positions` needs one entry per vertex.
    pub fn set_positions(&mut self, positions: &[Vector3<f64>]) -> Result<()> {
        if positions.len() != self.positions.len() {
            return Err(MeshError::LengthMismatch {
                field: "positions",
                got: positions.len(),
                expected: self.positions.len(),
            });
        }
        check_finite(positions)?;
        self.positions.copy_from_slice(positions);
        Ok(())
    }
    /// Connectivity.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }
    /// Facets, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        self.topology.triangles()
    }
    /// Region of every facet.
    pub fn regions(&self) -> &[Region] {
        self.topology.regions()
    }
    /// Class of every vertex.
    pub fn vertex_classes(&self) -> &[VertexClass] {
        self.topology.vertex_classes()
    }
    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.positions.len()
    }
    /// Number of facets.
    pub fn n_facets(&self) -> usize {
        self.topology.n_facets()
    }

    /// Total area.
    pub fn area(&self) -> f64 {
        geometry::total_area(&self.positions, &self.topology)
    }
    /// Area of the facets of one region.
    pub fn region_area(&self, region: Region) -> f64 {
        geometry::region_area(&self.positions, &self.topology, region)
    }
    /// Enclosed volume (divergence theorem).
    pub fn volume(&self) -> f64 {
        geometry::enclosed_volume(&self.positions, &self.topology)
    }
    /// Reduced volume `v̄ = √(36π) V / A^{3/2}`.
    pub fn reduced_volume(&self) -> f64 {
        geometry::reduced_volume(&self.positions, &self.topology)
    }
    /// Length of the fluid-solid boundary.
    pub fn boundary_length(&self) -> f64 {
        geometry::boundary_length(&self.positions, &self.topology)
    }
    /// Facet areas.
    pub fn facet_areas(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_facets()];
        geometry::facet_areas(&self.positions, &self.topology, &mut out);
        out
    }
    /// Unit outward facet normals.
    pub fn facet_normals(&self) -> Vec<Vector3<f64>> {
        let mut out = vec![Vector3::zeros(); self.n_facets()];
        geometry::facet_normals(&self.positions, &self.topology, &mut out);
        out
    }
    /// Angle deficits `2π − Σ angles` (integrated Gaussian curvature) per vertex.
    pub fn angle_deficits(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_vertices()];
        geometry::angle_deficits(&self.positions, &self.topology, &mut out);
        out
    }
    /// Surface Evolver `star_perp_sq_mean_curvature` mean curvature per vertex.
    pub fn mean_curvature_star_perp(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_vertices()];
        geometry::mean_curvature_star_perp(&self.positions, &self.topology, &mut out);
        out
    }
    /// Cotangent-Laplacian mean curvature per vertex.
    pub fn mean_curvature_cotangent(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n_vertices()];
        geometry::mean_curvature_cotangent(&self.positions, &self.topology, &mut out);
        out
    }
    /// Edge lengths.
    pub fn edge_lengths(&self) -> Vec<f64> {
        self.topology
            .edges()
            .iter()
            .map(|&[a, b]| (self.positions[a as usize] - self.positions[b as usize]).norm())
            .collect()
    }
    /// Smallest interior angle (radians) over the given facets.
    pub fn min_angle_of(&self, facets: impl IntoIterator<Item = usize>) -> f64 {
        facets
            .into_iter()
            .map(|f| geometry::facet_min_angle(&self.positions, self.triangles()[f]))
            .fold(f64::INFINITY, f64::min)
    }
    /// Smallest interior angle (radians) of the whole mesh.
    pub fn min_angle(&self) -> f64 {
        self.min_angle_of(0..self.n_facets())
    }
}

fn check_finite(positions: &[Vector3<f64>]) -> Result<()> {
    for (i, p) in positions.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(MeshError::NonFinitePosition {
                vertex: i,
                value: [p.x, p.y, p.z],
            });
        }
    }
    Ok(())
}
