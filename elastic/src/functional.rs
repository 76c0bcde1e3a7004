//! The one trait every energy term and constraint implements.

use crate::error::{ElasticError, Result};
use crate::pattern::{HessianSink, Stencils};

/// A scalar function of the vertex positions with exact gradient and sparse Hessian.
///
/// Positions `x` are flat, `3 · n_vertices` long (`x[3v..3v+3]` is vertex `v`); so are gradients.
/// The topology (which facets, which stars) is fixed when the functional is built; every method
/// here only refills numbers and does not allocate.
///
/// * [`value`](Self::value) — `E(x)`;
/// * [`add_gradient`](Self::add_gradient) — adds `scale · ∇E(x)` into `grad` and returns `E(x)`;
/// * [`stencils`](Self::stencils) — declares once the elements of the Hessian (lists of coupled
///   vertices); [`HessianPattern::new`](crate::HessianPattern::new) merges them;
/// * [`add_hessian`](Self::add_hessian) — adds `sink.scale() · ∇²E(x)` element by element, in the
///   order of [`stencils`](Self::stencils).
///
/// All values are checked: a non-finite energy (a degenerate facet or star) is an
/// [`ElasticError::NonFinite`], not a silent NaN.
pub trait Functional: Send + Sync {
    /// Short name, used in tables and error messages (e.g. `bending`, `strain`, `volume`).
    fn name(&self) -> &str;
    /// Number of vertices of the mesh this functional was built for.
    fn n_vertices(&self) -> usize;
    /// The value `E(x)`.
    fn value(&self, x: &[f64]) -> Result<f64>;
    /// Add `scale · ∇E(x)` into `grad` (same layout as `x`) and return `E(x)`.
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64>;
    /// Append this functional's Hessian elements to `out` (once per topology).
    fn stencils(&self, out: &mut Stencils);
    /// Add the element Hessians at `x` into `sink`, numbered as in [`stencils`](Self::stencils).
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()>;
    /// Like [`add_hessian`](Self::add_hessian), with the negative curvature of the functional's
    /// own nonconvex element parts removed (a projected-Newton Hessian, positive semidefinite
    /// where the functional provides one). The default is the exact Hessian; [`BendingEnergy`]
    /// projects its vertex-energy and facet-adjoint Hessians onto the positive semidefinite cone.
    ///
    /// [`BendingEnergy`]: crate::BendingEnergy
    fn add_convexified_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        self.add_hessian(x, sink)
    }

    /// Value and gradient into a zeroed `grad` (convenience).
    fn value_gradient(&self, x: &[f64], grad: &mut [f64]) -> Result<f64> {
        grad.iter_mut().for_each(|g| *g = 0.0);
        self.add_gradient(x, 1.0, grad)
    }
}

/// Check the length of a position buffer.
pub(crate) fn check_len(name: &'static str, buf: &[f64], n_vertices: usize) -> Result<()> {
    if buf.len() != 3 * n_vertices {
        return Err(ElasticError::Length {
            name,
            len: buf.len(),
            expected: 3 * n_vertices,
        });
    }
    Ok(())
}

/// Turn a non-finite result into an error.
pub(crate) fn finite(term: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ElasticError::NonFinite {
            term: term.to_string(),
            value,
        })
    }
}

/// Turn a non-finite element Hessian into an error (degenerate facet, zero-length edge).
#[inline]
pub(crate) fn finite_block(term: &str, local: &[f64]) -> Result<()> {
    match local.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(ElasticError::NonFinite {
            term: format!("{term} (Hessian)"),
            value,
        }),
    }
}

/// Check that facets only name existing vertices and have three distinct corners.
pub(crate) fn check_facets(facets: &[[u32; 3]], n_vertices: usize) -> Result<()> {
    for (i, f) in facets.iter().enumerate() {
        if f.iter().any(|&v| v as usize >= n_vertices) {
            return Err(ElasticError::Topology {
                element: "facet",
                index: i,
                reason: format!("{f:?} names a vertex >= number of vertices {n_vertices}"),
            });
        }
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            return Err(ElasticError::Topology {
                element: "facet",
                index: i,
                reason: format!("{f:?} repeats a vertex"),
            });
        }
    }
    Ok(())
}
