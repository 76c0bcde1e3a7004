//! Sparse Hessian pattern: built once per topology, refilled in place every iteration.
//!
//! A [`Functional`] declares its *elements* (stencils: the list of vertices
//! a local Hessian couples, e.g. the 3 vertices of a facet or the closed star of a vertex) once.
//! [`HessianPattern::new`] merges the stencils of several functionals into one symmetric pattern
//! over the `3 n` coordinates (vertex `v` owns rows `3v, 3v+1, 3v+2`), stored as the **upper
//! triangle (row ≤ column) in compressed sparse columns** with sorted row indices, every diagonal
//! entry present. For every element it precomputes where each entry of the element's local dense
//! Hessian lands in the value array, so that refilling costs one add per local entry and no
//! search or allocation.
//!
//! The pattern is the same for the energy and for every constraint (they share the topology), so
//! an optimiser can assemble the Lagrangian Hessian `∇²E + Σ λ_i ∇²c_i` into one value array:
//!
//! ```
//! use elastic::{FacetArea, Functional, HessianPattern};
//! let facets = vec![[0, 1, 2]];
//! let area = FacetArea::new("area", 3, &facets).unwrap();
//! let pattern = HessianPattern::new(3, &[&area]).unwrap();
//! let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
//! let mut values = pattern.zeros();
//! area.add_hessian(&x, &mut pattern.sink(0, 2.0, &mut values).unwrap()).unwrap();
//! // y = H v for the symmetric matrix stored as its upper triangle
//! let mut y = [0.0; 9];
//! pattern.symmetric_matvec(&values, &[1.0; 9], &mut y);
//! assert!(y.iter().all(|v| v.abs() < 1e-12)); // translations are in the kernel of ∇²A
//! ```

use crate::error::{ElasticError, Result};
use crate::Functional;

/// A list of elements, each a list of distinct vertex indices (CSR).
#[derive(Debug, Clone, Default)]
pub struct Stencils {
    ptr: Vec<usize>,
    vertices: Vec<u32>,
}

impl Stencils {
    /// An empty list.
    pub fn new() -> Self {
        Self {
            ptr: vec![0],
            vertices: Vec::new(),
        }
    }
    /// Append one element with the given vertices (local dof `3a + k` is coordinate `k` of
    /// `vertices[a]`).
    pub fn push(&mut self, vertices: &[u32]) {
        if self.ptr.is_empty() {
            self.ptr.push(0);
        }
        self.vertices.extend_from_slice(vertices);
        self.ptr.push(self.vertices.len());
    }
    /// Number of elements.
    pub fn len(&self) -> usize {
        self.ptr.len().saturating_sub(1)
    }
    /// Whether there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Vertices of element `e`.
    pub fn get(&self, e: usize) -> &[u32] {
        &self.vertices[self.ptr[e]..self.ptr[e + 1]]
    }
}

/// Value slots of the elements of one functional.
#[derive(Debug, Clone)]
struct Group {
    /// `slots[ptr[e]..ptr[e+1]]`: slot of local entry `(r, c)`, `r ≤ c`, at `r + c(c+1)/2`.
    ptr: Vec<usize>,
    /// Local dimension (3 × number of vertices) of each element.
    dim: Vec<u16>,
    slots: Vec<u32>,
}

/// Symmetric sparsity pattern (upper triangle, CSC) with per-element scatter maps.
#[derive(Debug, Clone)]
pub struct HessianPattern {
    dim: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    groups: Vec<Group>,
}

impl HessianPattern {
    /// Build the pattern for `functionals` on a mesh of `n_vertices` vertices. Group `g` of the
    /// pattern (see [`sink`](Self::sink)) belongs to `functionals[g]`.
    pub fn new(n_vertices: usize, functionals: &[&dyn Functional]) -> Result<Self> {
        let all: Vec<Stencils> = functionals
            .iter()
            .map(|f| {
                let mut s = Stencils::new();
                f.stencils(&mut s);
                s
            })
            .collect();
        // validate, collect block pairs (i <= j) per block column j
        let mut cols: Vec<Vec<u32>> = (0..n_vertices as u32).map(|j| vec![j]).collect();
        for s in &all {
            for e in 0..s.len() {
                let v = s.get(e);
                for (a, &va) in v.iter().enumerate() {
                    if va as usize >= n_vertices {
                        return Err(ElasticError::Topology {
                            element: "stencil",
                            index: e,
                            reason: format!("vertex {va} >= number of vertices {n_vertices}"),
                        });
                    }
                    if v[..a].contains(&va) {
                        return Err(ElasticError::Topology {
                            element: "stencil",
                            index: e,
                            reason: format!("vertex {va} repeated"),
                        });
                    }
                    for &vb in v {
                        if va < vb {
                            cols[vb as usize].push(va);
                        }
                    }
                }
            }
        }
        for c in &mut cols {
            c.sort_unstable();
            c.dedup();
        }
        let dim = 3 * n_vertices;
        let mut col_ptr = Vec::with_capacity(dim + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for (j, c) in cols.iter().enumerate() {
            for q in 0..3 {
                for &i in c {
                    let i = i as usize;
                    let rows = if i == j { q + 1 } else { 3 };
                    for p in 0..rows {
                        row_idx.push(3 * i + p);
                    }
                }
                col_ptr.push(row_idx.len());
            }
        }
        let pos = |r: usize, c: usize| -> u32 {
            let (r, c) = if r <= c { (r, c) } else { (c, r) };
            let (i, p) = (r / 3, r % 3);
            let j = c / 3;
            let k = cols[j].binary_search(&(i as u32)).expect("block present");
            (col_ptr[c] + 3 * k + p) as u32
        };
        let groups = all
            .iter()
            .map(|s| {
                let mut g = Group {
                    ptr: vec![0],
                    dim: Vec::with_capacity(s.len()),
                    slots: Vec::new(),
                };
                for e in 0..s.len() {
                    let v = s.get(e);
                    let d = 3 * v.len();
                    for c in 0..d {
                        for r in 0..=c {
                            let gr = 3 * v[r / 3] as usize + r % 3;
                            let gc = 3 * v[c / 3] as usize + c % 3;
                            g.slots.push(pos(gr, gc));
                        }
                    }
                    g.dim.push(d as u16);
                    g.ptr.push(g.slots.len());
                }
                g
            })
            .collect();
        Ok(Self {
            dim,
            col_ptr,
            row_idx,
            groups,
        })
    }

    /// Matrix dimension `3 n`.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Number of stored entries (upper triangle).
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }
    /// Column pointers (length `dim + 1`).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// Row indices, sorted within each column, all `≤` the column index.
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// A zeroed value array.
    pub fn zeros(&self) -> Vec<f64> {
        vec![0.0; self.nnz()]
    }
    /// A sink that adds `scale ×` the Hessian of functional `group` into `values`.
    pub fn sink<'a>(
        &'a self,
        group: usize,
        scale: f64,
        values: &'a mut [f64],
    ) -> Result<HessianSink<'a>> {
        let g = self.groups.get(group).ok_or(ElasticError::Group {
            group,
            groups: self.groups.len(),
        })?;
        if values.len() != self.nnz() {
            return Err(ElasticError::Length {
                name: "hessian values",
                len: values.len(),
                expected: self.nnz(),
            });
        }
        Ok(HessianSink {
            group: g,
            values,
            scale,
            offset: 0,
            weights: None,
        })
    }

    /// A sink like [`sink`](Self::sink) whose element `e` is added `weights[e]` times (one weight
    /// per element of functional `group`, in [`Functional::stencils`] order). Functionals skip the
    /// elements of weight 0 ([`HessianSink::wants`]). With the orbit sizes of a symmetry on one
    /// element per orbit and 0 elsewhere, this assembles a Hessian that equals the whole one on
    /// the symmetric subspace at a fraction of the cost.
    ///
    /// ```
    /// use elastic::{FacetArea, Functional, HessianPattern};
    /// let facets = vec![[0, 1, 2], [0, 2, 3]];
    /// let area = FacetArea::new("area", 4, &facets).unwrap();
    /// let pattern = HessianPattern::new(4, &[&area]).unwrap();
    /// let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0];
    /// let (mut whole, mut second) = (pattern.zeros(), pattern.zeros());
    /// area.add_hessian(&x, &mut pattern.sink(0, 1.0, &mut whole).unwrap()).unwrap();
    /// let mut sink = pattern.weighted_sink(0, 1.0, &[0.0, 2.0], &mut second).unwrap();
    /// assert!(!sink.wants(0) && sink.wants(1));
    /// area.add_hessian(&x, &mut sink).unwrap();
    /// assert!(pattern.weighted_sink(0, 1.0, &[1.0], &mut second).is_err()); // one weight per facet
    /// ```
    pub fn weighted_sink<'a>(
        &'a self,
        group: usize,
        scale: f64,
        weights: &'a [f64],
        values: &'a mut [f64],
    ) -> Result<HessianSink<'a>> {
        let mut sink = self.sink(group, scale, values)?;
        let elements = sink.group.dim.len();
        if weights.len() != elements {
            return Err(ElasticError::Length {
                name: "element weights",
                len: weights.len(),
                expected: elements,
            });
        }
        if let Some(bad) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(ElasticError::Parameter {
                name: "element weight",
                value: *bad,
                valid: "finite and >= 0",
            });
        }
        sink.weights = Some(weights);
        Ok(sink)
    }

    /// `y = H x` for the symmetric matrix whose upper triangle is `values`.
    pub fn symmetric_matvec(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.dim {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                y[r] += values[k] * x[c];
                if r != c {
                    y[c] += values[k] * x[r];
                }
            }
        }
    }

    /// Dense symmetric copy (for tests and small problems), row-major `dim × dim`.
    pub fn to_dense(&self, values: &[f64]) -> Vec<f64> {
        let n = self.dim;
        let mut d = vec![0.0; n * n];
        for c in 0..n {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                d[r * n + c] = values[k];
                d[c * n + r] = values[k];
            }
        }
        d
    }
}

/// Where a functional writes its element Hessians; see [`HessianPattern::sink`].
pub struct HessianSink<'a> {
    group: &'a Group,
    values: &'a mut [f64],
    scale: f64,
    offset: usize,
    weights: Option<&'a [f64]>,
}

impl HessianSink<'_> {
    /// Whether element `element` (counted within the functional) contributes: false only for an
    /// element of weight 0 in a [`HessianPattern::weighted_sink`], whose Hessian need not be
    /// computed.
    #[inline]
    pub fn wants(&self, element: usize) -> bool {
        self.weights.is_none_or(|w| w[element + self.offset] != 0.0)
    }

    /// Add `scale × local` for element `element` (counted within the functional). `local` is the
    /// element's dense symmetric Hessian, `d × d` with `d = 3 × (number of stencil vertices)`,
    /// stored column-major; only its upper triangle is read.
    #[inline]
    pub fn add(&mut self, element: usize, local: &[f64]) {
        let e = element + self.offset;
        let scale = match self.weights {
            Some(w) if w[e] == 0.0 => return,
            Some(w) => self.scale * w[e],
            None => self.scale,
        };
        let d = self.group.dim[e] as usize;
        let slots = &self.group.slots[self.group.ptr[e]..self.group.ptr[e + 1]];
        let mut k = 0;
        for c in 0..d {
            let col = &local[c * d..c * d + c + 1];
            for &l in col {
                self.values[slots[k] as usize] += scale * l;
                k += 1;
            }
        }
    }
    /// Shift element numbering (used by [`Total`](crate::Total) to give each part its own range).
    pub fn set_offset(&mut self, offset: usize) {
        self.offset = offset;
    }
    /// The current element offset.
    pub fn offset(&self) -> usize {
        self.offset
    }
    /// The scale factor applied to everything added.
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// Change the scale factor.
    pub fn set_scale(&mut self, scale: f64) {
        self.scale = scale;
    }
}
