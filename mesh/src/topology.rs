//! Connectivity of a closed, oriented triangle mesh, built once and stored in flat arrays.
//!
//! Everything here depends only on the facet list and the facet labels, never on positions,
//! so it is computed once per mesh and shared by every geometry pass.

use crate::error::{MeshError, Result};

/// Phase of the membrane a facet belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Region {
    /// Fluid (L_alpha) membrane: bending energy only (eq M3).
    #[default]
    Fluid,
    /// Solid (gel) domain: bending plus in-plane strain energy (eq M2).
    Solid,
}

impl Region {
    /// Integer code used in the file formats: 0 = fluid, 1 = solid.
    pub fn code(self) -> u8 {
        match self {
            Region::Fluid => 0,
            Region::Solid => 1,
        }
    }

    /// Inverse of [`Region::code`]; any non-zero code is solid.
    pub fn from_code(code: i64) -> Region {
        if code == 0 {
            Region::Fluid
        } else {
            Region::Solid
        }
    }
}

/// Class of a vertex, derived from the regions of its incident facets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VertexClass {
    /// Every incident facet is solid.
    SolidInterior,
    /// Incident facets of both regions: the vertex lies on the fluid-solid boundary.
    Boundary,
    /// Every incident facet is fluid.
    Fluid,
}

impl VertexClass {
    /// Integer code used in the file formats: 0 = fluid, 1 = boundary, 2 = solid interior.
    pub fn code(self) -> u8 {
        match self {
            VertexClass::Fluid => 0,
            VertexClass::Boundary => 1,
            VertexClass::SolidInterior => 2,
        }
    }
}

/// Connectivity of a closed, consistently oriented 2-manifold triangle mesh.
///
/// Arrays (all flat, compressed-sparse-row where variable-length):
/// - `triangles[f] = [a, b, c]`, counter-clockwise seen from outside;
/// - `edges[e] = [a, b]` with `a < b`, and `edge_facets[e] = [left, right]`: `left` contains
///   the directed edge `a -> b`, `right` contains `b -> a`;
/// - `facet_edges[f][k]` is the edge between corners `k` and `k + 1` of facet `f`;
/// - the one-ring of vertex `v`: `ring(v)` lists its neighbours `x_0 .. x_{d-1}` counter-clockwise
///   seen from outside, and `star(v)[k]` is the facet `(v, x_k, x_{k+1 mod d})`;
///   both share the offsets `ring_offsets`;
/// - `boundary_edges`: edges whose two facets lie in different regions, oriented `[a, b]`
///   so that the solid facet contains `a -> b` (the solid lies on the left).
#[derive(Debug, Clone)]
pub struct Topology {
    n_vertices: usize,
    triangles: Vec<[u32; 3]>,
    regions: Vec<Region>,
    vertex_classes: Vec<VertexClass>,
    edges: Vec<[u32; 2]>,
    edge_facets: Vec<[u32; 2]>,
    facet_edges: Vec<[u32; 3]>,
    ring_offsets: Vec<u32>,
    ring: Vec<u32>,
    star: Vec<u32>,
    boundary_edges: Vec<[u32; 2]>,
}

impl Topology {
    /// Builds and validates the connectivity.
    ///
    /// Fails when an index is out of range, a facet is degenerate, an edge is shared by
    /// facets of the same orientation or by more than two facets, an edge is open, a vertex
    /// is isolated or its facets form more than one fan. `regions` needs one entry per facet.
    ///
    /// ```
    /// use mesh::{Region, Topology};
    /// // A tetrahedron, outward counter-clockwise.
    /// let tris = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    /// let topo = Topology::new(4, tris, vec![Region::Fluid; 4]).unwrap();
    /// assert_eq!(topo.n_edges(), 6);
    /// assert_eq!(topo.euler_characteristic(), 2);
    /// ```
    pub fn new(n_vertices: usize, triangles: Vec<[u32; 3]>, regions: Vec<Region>) -> Result<Self> {
        check_facets(n_vertices, &triangles, &regions)?;
        let half = HalfEdges::new(n_vertices, &triangles)?;
        half.check_twins()?;
        let (ring, star) = half.one_rings()?;
        let ring_offsets = half.offsets.clone();
        let EdgeTables {
            edges,
            edge_facets,
            facet_edges,
        } = half.undirected_edges();
        let vertex_classes = vertex_classes(&ring_offsets, &star, &regions);
        let boundary_edges = boundary_edges(&edges, &edge_facets, &regions);
        Ok(Topology {
            n_vertices,
            triangles,
            regions,
            vertex_classes,
            edges,
            edge_facets,
            facet_edges,
            ring_offsets,
            ring,
            star,
            boundary_edges,
        })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    /// Number of facets.
    pub fn n_facets(&self) -> usize {
        self.triangles.len()
    }
    /// Number of edges.
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }
    /// Facets, counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }
    /// Region of every facet.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }
    /// Class of every vertex (derived from the facet regions).
    pub fn vertex_classes(&self) -> &[VertexClass] {
        &self.vertex_classes
    }
    /// Edges `[a, b]` with `a < b`.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }
    /// `[left, right]` facets of every edge: `left` holds `a -> b`, `right` holds `b -> a`.
    pub fn edge_facets(&self) -> &[[u32; 2]] {
        &self.edge_facets
    }
    /// Edge between corners `k` and `k + 1` of every facet.
    pub fn facet_edges(&self) -> &[[u32; 3]] {
        &self.facet_edges
    }
    /// CSR offsets shared by [`Topology::ring`] and [`Topology::star`] (length `n_vertices + 1`).
    pub fn ring_offsets(&self) -> &[u32] {
        &self.ring_offsets
    }
    /// Neighbours of `v` in counter-clockwise order seen from outside.
    pub fn ring(&self, v: usize) -> &[u32] {
        &self.ring[self.ring_offsets[v] as usize..self.ring_offsets[v + 1] as usize]
    }
    /// Facets around `v`: `star(v)[k]` is the facet `(v, ring(v)[k], ring(v)[k + 1])`.
    pub fn star(&self, v: usize) -> &[u32] {
        &self.star[self.ring_offsets[v] as usize..self.ring_offsets[v + 1] as usize]
    }
    /// Degree (valence) of `v`.
    pub fn degree(&self, v: usize) -> usize {
        (self.ring_offsets[v + 1] - self.ring_offsets[v]) as usize
    }
    /// Fluid-solid boundary edges `[a, b]`, oriented with the solid facet on the left.
    pub fn boundary_edges(&self) -> &[[u32; 2]] {
        &self.boundary_edges
    }
    /// Number of facets in `region`.
    pub fn count_region(&self, region: Region) -> usize {
        self.regions.iter().filter(|&&r| r == region).count()
    }

    /// Euler characteristic `V - E + F` (2 for a sphere).
    pub fn euler_characteristic(&self) -> i64 {
        self.n_vertices as i64 - self.edges.len() as i64 + self.triangles.len() as i64
    }

    /// Number of connected components (through edges).
    pub fn n_components(&self) -> usize {
        let mut seen = vec![false; self.n_vertices];
        let mut stack = Vec::new();
        let mut count = 0;
        for s in 0..self.n_vertices {
            if seen[s] {
                continue;
            }
            count += 1;
            seen[s] = true;
            stack.push(s as u32);
            while let Some(v) = stack.pop() {
                for &w in self.ring(v as usize) {
                    if !seen[w as usize] {
                        seen[w as usize] = true;
                        stack.push(w);
                    }
                }
            }
        }
        count
    }

    /// Checks that the mesh is a connected genus-0 surface (Euler characteristic 2).
    pub fn check_sphere(&self) -> Result<()> {
        let chi = self.euler_characteristic();
        let components = self.n_components();
        if chi != 2 || components != 1 {
            return Err(MeshError::NotASphere {
                euler_characteristic: chi,
                components,
            });
        }
        Ok(())
    }

    /// The fluid-solid boundary as closed loops of vertices, each traversed with the solid on
    /// the left (counter-clockwise around the solid seen from outside).
    ///
    /// Returns an error if a boundary vertex has more than one outgoing boundary edge
    /// (a pinched boundary).
    pub fn boundary_loops(&self) -> Result<Vec<Vec<u32>>> {
        let mut next = vec![u32::MAX; self.n_vertices];
        for &[a, b] in &self.boundary_edges {
            if next[a as usize] != u32::MAX {
                return Err(MeshError::NonManifoldVertex {
                    vertex: a,
                    n_facets: self.degree(a as usize),
                });
            }
            next[a as usize] = b;
        }
        let mut used = vec![false; self.n_vertices];
        let mut loops = Vec::new();
        for &[a, _] in &self.boundary_edges {
            if used[a as usize] {
                continue;
            }
            let mut lp = Vec::new();
            let mut v = a;
            while !used[v as usize] {
                used[v as usize] = true;
                lp.push(v);
                v = next[v as usize];
                if v == u32::MAX {
                    return Err(MeshError::Generation(
                        "boundary loop is not closed".to_string(),
                    ));
                }
            }
            loops.push(lp);
        }
        Ok(loops)
    }
}

/// Checks the facet list against `n_vertices` and the region list: one region per facet, every
/// index in range, no facet with a repeated vertex.
fn check_facets(n_vertices: usize, triangles: &[[u32; 3]], regions: &[Region]) -> Result<()> {
    let nf = triangles.len();
    if regions.len() != nf {
        return Err(MeshError::LengthMismatch {
            field: "regions",
            got: regions.len(),
            expected: nf,
        });
    }
    for (f, t) in triangles.iter().enumerate() {
        for &v in t {
            if v as usize >= n_vertices {
                return Err(MeshError::VertexOutOfRange {
                    facet: f,
                    vertex: v,
                    n_vertices,
                });
            }
        }
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return Err(MeshError::DegenerateFacet {
                facet: f,
                vertices: *t,
            });
        }
    }
    Ok(())
}

/// Outgoing half-edges per vertex (CSR by source vertex); a half-edge is `3 * facet + corner`,
/// running from that corner to the next one.
struct HalfEdges<'a> {
    triangles: &'a [[u32; 3]],
    offsets: Vec<u32>,
    out_half: Vec<u32>,
}

impl<'a> HalfEdges<'a> {
    /// Sorts the half-edges by source vertex; fails on a vertex with no facet.
    fn new(n_vertices: usize, triangles: &'a [[u32; 3]]) -> Result<Self> {
        let mut offsets = vec![0u32; n_vertices + 1];
        for t in triangles {
            for &v in t {
                offsets[v as usize + 1] += 1;
            }
        }
        for v in 0..n_vertices {
            offsets[v + 1] += offsets[v];
        }
        for v in 0..n_vertices {
            if offsets[v + 1] == offsets[v] {
                return Err(MeshError::IsolatedVertex { vertex: v as u32 });
            }
        }
        let mut fill = offsets[..n_vertices].to_vec();
        let mut out_half = vec![0u32; 3 * triangles.len()];
        for (f, t) in triangles.iter().enumerate() {
            for (k, &v) in t.iter().enumerate() {
                out_half[fill[v as usize] as usize] = (3 * f + k) as u32;
                fill[v as usize] += 1;
            }
        }
        Ok(HalfEdges {
            triangles,
            offsets,
            out_half,
        })
    }

    fn n_vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Head (target vertex) of half-edge `h`.
    fn head(&self, h: u32) -> u32 {
        let f = (h / 3) as usize;
        let k = (h % 3) as usize;
        self.triangles[f][(k + 1) % 3]
    }

    /// The half-edges leaving `v`.
    fn out_of(&self, v: u32) -> &[u32] {
        &self.out_half[self.offsets[v as usize] as usize..self.offsets[v as usize + 1] as usize]
    }

    /// The half-edge a -> b, if any.
    fn find(&self, a: u32, b: u32) -> Option<u32> {
        self.out_of(a).iter().copied().find(|&h| self.head(h) == b)
    }

    /// Validates that directed edges are unique and that every half-edge has a twin.
    fn check_twins(&self) -> Result<()> {
        for v in 0..self.n_vertices() as u32 {
            let outs = self.out_of(v);
            for (i, &h) in outs.iter().enumerate() {
                let b = self.head(h);
                if let Some(&h2) = outs[i + 1..].iter().find(|&&h2| self.head(h2) == b) {
                    return Err(MeshError::DuplicateDirectedEdge {
                        from: v,
                        to: b,
                        first: (h / 3) as usize,
                        second: (h2 / 3) as usize,
                    });
                }
                if self.find(b, v).is_none() {
                    return Err(MeshError::OpenEdge {
                        from: v,
                        to: b,
                        facet: (h / 3) as usize,
                    });
                }
            }
        }
        Ok(())
    }

    /// One-rings and stars in cyclic (counter-clockwise) order, on the offsets of the half-edges.
    /// For the half-edge v -> x in facet (v, x, y), the next facet counter-clockwise around v
    /// holds the half-edge v -> y. Fails where the facets around a vertex form several fans.
    fn one_rings(&self) -> Result<(Vec<u32>, Vec<u32>)> {
        let mut ring = vec![0u32; self.out_half.len()];
        let mut star = vec![0u32; self.out_half.len()];
        for v in 0..self.n_vertices() as u32 {
            let outs = self.out_of(v);
            let base = self.offsets[v as usize] as usize;
            let d = outs.len();
            let mut h = outs[0];
            for k in 0..d {
                let f = (h / 3) as usize;
                let c = (h % 3) as usize;
                ring[base + k] = self.triangles[f][(c + 1) % 3];
                star[base + k] = f as u32;
                let y = self.triangles[f][(c + 2) % 3];
                h = self.find(v, y).expect("twin existence checked above");
                if k + 1 < d && h == outs[0] {
                    return Err(MeshError::NonManifoldVertex {
                        vertex: v,
                        n_facets: d,
                    });
                }
            }
            if h != outs[0] {
                return Err(MeshError::NonManifoldVertex {
                    vertex: v,
                    n_facets: d,
                });
            }
        }
        Ok((ring, star))
    }

    /// Undirected edges, one per half-edge a -> b with a < b.
    fn undirected_edges(&self) -> EdgeTables {
        let nf = self.triangles.len();
        let mut edges = Vec::with_capacity(3 * nf / 2);
        let mut edge_facets = Vec::with_capacity(3 * nf / 2);
        let mut facet_edges = vec![[u32::MAX; 3]; nf];
        for (f, t) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a < b {
                    let twin = self.find(b, a).expect("twin existence checked above");
                    let e = edges.len() as u32;
                    edges.push([a, b]);
                    edge_facets.push([f as u32, twin / 3]);
                    facet_edges[f][k] = e;
                    facet_edges[(twin / 3) as usize][(twin % 3) as usize] = e;
                }
            }
        }
        EdgeTables {
            edges,
            edge_facets,
            facet_edges,
        }
    }
}

/// The undirected edges `[a, b]` (a < b), their `[left, right]` facets and the edge of every
/// facet side (the fields of [`Topology`] of the same names).
struct EdgeTables {
    edges: Vec<[u32; 2]>,
    edge_facets: Vec<[u32; 2]>,
    facet_edges: Vec<[u32; 3]>,
}

/// Class of every vertex from the regions of the facets of its star.
fn vertex_classes(ring_offsets: &[u32], star: &[u32], regions: &[Region]) -> Vec<VertexClass> {
    (0..ring_offsets.len() - 1)
        .map(|v| {
            let s = &star[ring_offsets[v] as usize..ring_offsets[v + 1] as usize];
            let solid = s
                .iter()
                .filter(|&&f| regions[f as usize] == Region::Solid)
                .count();
            if solid == 0 {
                VertexClass::Fluid
            } else if solid == s.len() {
                VertexClass::SolidInterior
            } else {
                VertexClass::Boundary
            }
        })
        .collect()
}

/// Edges between facets of different regions, oriented with the solid facet on the left.
fn boundary_edges(
    edges: &[[u32; 2]],
    edge_facets: &[[u32; 2]],
    regions: &[Region],
) -> Vec<[u32; 2]> {
    edges
        .iter()
        .zip(edge_facets)
        .filter_map(
            |(&[a, b], &[l, r])| match (regions[l as usize], regions[r as usize]) {
                (Region::Solid, Region::Fluid) => Some([a, b]),
                (Region::Fluid, Region::Solid) => Some([b, a]),
                _ => None,
            },
        )
        .collect()
}
