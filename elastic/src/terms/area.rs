//! Area of a set of facets and the enclosed volume: the constraint functionals
//! `A_solid`, `A_fluid`, `V` (SI "Energy minimization": they enter as constraints).

use crate::error::Result;
use crate::functional::{check_facets, check_len, finite, finite_block, Functional};
use crate::kernels::{facet, facet_hessians};
use crate::pattern::{HessianSink, Stencils};

/// `Σ_f A_f` over a fixed list of facets (e.g. all solid or all fluid facets).
///
/// ```
/// use elastic::{FacetArea, Functional};
/// let a = FacetArea::new("area", 3, &[[0, 1, 2]]).unwrap();
/// let x = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0];
/// assert_eq!(a.value(&x).unwrap(), 1.0);
/// ```
#[derive(Debug, Clone)]
pub struct FacetArea {
    name: String,
    n_vertices: usize,
    facets: Vec<[u32; 3]>,
}

impl FacetArea {
    /// Area of `facets` on a mesh of `n_vertices` vertices.
    pub fn new(name: &str, n_vertices: usize, facets: &[[u32; 3]]) -> Result<Self> {
        check_facets(facets, n_vertices)?;
        Ok(Self {
            name: name.to_string(),
            n_vertices,
            facets: facets.to_vec(),
        })
    }
    /// The facets summed over.
    pub fn facets(&self) -> &[[u32; 3]] {
        &self.facets
    }
}

impl Functional for FacetArea {
    fn name(&self) -> &str {
        &self.name
    }
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        let v = self
            .facets
            .iter()
            .map(|&f| facet::area(&facet::gather(x, f)))
            .sum();
        finite(&self.name, v)
    }
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        check_len("gradient", grad, self.n_vertices)?;
        let mut total = 0.0;
        for &f in &self.facets {
            let (a, g) = facet::area_gradient(&facet::gather(x, f));
            if a.is_nan() || a <= 0.0 {
                // a zero-area facet has no normal: the gradient is undefined
                return finite(&self.name, f64::NAN);
            }
            total += a;
            facet::scatter(grad, f, &g, scale);
        }
        finite(&self.name, total)
    }
    fn stencils(&self, out: &mut Stencils) {
        for f in &self.facets {
            out.push(f);
        }
    }
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        for (e, &f) in self.facets.iter().enumerate() {
            if !sink.wants(e) {
                continue;
            }
            let h = facet_hessians::area(&facet::gather(x, f));
            finite_block(&self.name, h.as_slice())?;
            sink.add(e, h.as_slice());
        }
        Ok(())
    }
}

/// Enclosed volume `V = Σ_f p0 · (p1 × p2) / 6` of a closed, outward-oriented surface.
///
/// ```
/// use elastic::{EnclosedVolume, Functional};
/// // a tetrahedron with outward facets
/// let facets = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
/// let v = EnclosedVolume::new(4, &facets).unwrap();
/// let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
/// assert!((v.value(&x).unwrap() - 1.0 / 6.0).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct EnclosedVolume {
    n_vertices: usize,
    facets: Vec<[u32; 3]>,
}

impl EnclosedVolume {
    /// Volume enclosed by `facets` (all facets of a closed surface).
    pub fn new(n_vertices: usize, facets: &[[u32; 3]]) -> Result<Self> {
        check_facets(facets, n_vertices)?;
        Ok(Self {
            n_vertices,
            facets: facets.to_vec(),
        })
    }
}

impl Functional for EnclosedVolume {
    fn name(&self) -> &str {
        "volume"
    }
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        let v = self
            .facets
            .iter()
            .map(|&f| facet::volume(&facet::gather(x, f)))
            .sum();
        finite("volume", v)
    }
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        check_len("gradient", grad, self.n_vertices)?;
        let mut total = 0.0;
        for &f in &self.facets {
            let (v, g) = facet::volume_gradient(&facet::gather(x, f));
            total += v;
            facet::scatter(grad, f, &g, scale);
        }
        finite("volume", total)
    }
    fn stencils(&self, out: &mut Stencils) {
        for f in &self.facets {
            out.push(f);
        }
    }
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        for (e, &f) in self.facets.iter().enumerate() {
            if !sink.wants(e) {
                continue;
            }
            let h = facet_hessians::volume(&facet::gather(x, f));
            finite_block("volume", h.as_slice())?;
            sink.add(e, h.as_slice());
        }
        Ok(())
    }
}
