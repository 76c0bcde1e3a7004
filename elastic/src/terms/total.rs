//! The sum of several terms, with the parts kept inspectable.

use crate::error::{ElasticError, Result};
use crate::functional::Functional;
use crate::pattern::{HessianSink, Stencils};
use std::sync::Arc;

/// `E = Σ_i E_i`: a [`Functional`] made of named parts.
///
/// ```
/// use elastic::{FacetArea, Functional, LineEnergy, Total};
/// use std::sync::Arc;
/// let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
/// let total = Total::new(vec![
///     Arc::new(FacetArea::new("tension", 3, &[[0, 1, 2]]).unwrap()),
///     Arc::new(LineEnergy::new(1.0, 3, &[[0, 1]]).unwrap()),
/// ]).unwrap();
/// assert_eq!(total.value(&x).unwrap(), 1.5);
/// let parts = total.parts(&x).unwrap();
/// assert_eq!(parts[1], ("line".to_string(), 1.0));
/// ```
pub struct Total {
    terms: Vec<Arc<dyn Functional>>,
    n_vertices: usize,
    element_counts: Vec<usize>,
}

impl Total {
    /// Sum of `terms`, which must all be built for the same number of vertices.
    pub fn new(terms: Vec<Arc<dyn Functional>>) -> Result<Self> {
        let n_vertices = terms.first().map_or(0, |t| t.n_vertices());
        for (i, t) in terms.iter().enumerate() {
            if t.n_vertices() != n_vertices {
                return Err(ElasticError::Topology {
                    element: "term",
                    index: i,
                    reason: format!(
                        "`{}` is built for {} vertices, the first term for {n_vertices}",
                        t.name(),
                        t.n_vertices()
                    ),
                });
            }
        }
        let element_counts = terms
            .iter()
            .map(|t| {
                let mut s = Stencils::new();
                t.stencils(&mut s);
                s.len()
            })
            .collect();
        Ok(Self {
            terms,
            n_vertices,
            element_counts,
        })
    }
    /// The parts.
    pub fn terms(&self) -> &[Arc<dyn Functional>] {
        &self.terms
    }
    /// The part called `name`, if any.
    pub fn term(&self, name: &str) -> Option<&dyn Functional> {
        self.terms
            .iter()
            .find(|t| t.name() == name)
            .map(|t| t.as_ref())
    }
    /// `(name, value)` of every part.
    pub fn parts(&self, x: &[f64]) -> Result<Vec<(String, f64)>> {
        self.terms
            .iter()
            .map(|t| Ok((t.name().to_string(), t.value(x)?)))
            .collect()
    }
}

impl Functional for Total {
    fn name(&self) -> &str {
        "total"
    }
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        self.terms.iter().map(|t| t.value(x)).sum()
    }
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64> {
        self.terms
            .iter()
            .map(|t| t.add_gradient(x, scale, grad))
            .sum()
    }
    fn stencils(&self, out: &mut Stencils) {
        for t in &self.terms {
            t.stencils(out);
        }
    }
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        self.add_parts(x, sink, false)
    }
    fn add_convexified_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        self.add_parts(x, sink, true)
    }
}

impl Total {
    fn add_parts(&self, x: &[f64], sink: &mut HessianSink<'_>, convexified: bool) -> Result<()> {
        let base = sink.offset();
        let mut offset = base;
        for (t, n) in self.terms.iter().zip(&self.element_counts) {
            sink.set_offset(offset);
            if convexified {
                t.add_convexified_hessian(x, sink)?;
            } else {
                t.add_hessian(x, sink)?;
            }
            offset += n;
        }
        sink.set_offset(base);
        Ok(())
    }
}
