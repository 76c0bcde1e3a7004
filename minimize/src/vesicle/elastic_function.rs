//! The `elastic` energies as [`SmoothFunction`]s, and the guard that rejects folded meshes.

use std::sync::Arc;

use elastic::{Functional, HessianPattern};
use mesh::Surface;
use nalgebra::Vector3;

use crate::error::MinimizeError;
use crate::solver::function::{EvaluationError, FunctionError, SmoothFunction};

/// An `elastic` error of the term `name`, typed ([`MinimizeError::Function`]).
pub(crate) fn elastic_err(name: &str) -> impl FnOnce(elastic::ElasticError) -> MinimizeError + '_ {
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
    fn check(&self, x: &[f64]) -> Result<(), EvaluationError> {
        for (f, _) in self.triangles.iter().enumerate() {
            let n = self.normal(x, f);
            if !(n.norm() > 1e-300) {
                return Err(FoldError::Degenerate { facet: f }.into());
            }
        }
        for (e, &[l, r]) in self.edge_facets.iter().enumerate() {
            let (nl, nr) = (self.normal(x, l as usize), self.normal(x, r as usize));
            if nl.dot(&nr) < 0.0 {
                return Err(FoldError::Fold {
                    edge: e,
                    facets: [l, r],
                }
                .into());
            }
        }
        Ok(())
    }
}

/// Why [`FoldGuard`] rejects a configuration.
///
/// ```
/// use minimize::vesicle::FoldError;
/// let e = FoldError::Fold { edge: 3, facets: [1, 2] };
/// assert_eq!(e.to_string(), "fold at edge 3 (facets 1, 2 inverted)");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum FoldError {
    /// A facet has (numerically) zero area.
    #[error("facet {facet} is degenerate")]
    Degenerate {
        /// The facet.
        facet: usize,
    },
    /// The normals of the two facets of an edge are more than 90° apart.
    #[error("fold at edge {edge} (facets {}, {} inverted)", facets[0], facets[1])]
    Fold {
        /// The edge.
        edge: usize,
        /// Its two facets.
        facets: [u32; 2],
    },
}
