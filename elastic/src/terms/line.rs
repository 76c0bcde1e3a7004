//! Line energy `E = σ P` on the polygonal solid–fluid boundary (eq M4).

use crate::error::{ElasticError, Result};
use crate::functional::{check_len, finite, finite_block, Functional};
use crate::kernels::edge;
use crate::pattern::{HessianSink, Stencils};
use nalgebra::Vector3;

/// `σ × Σ_e |x_a − x_b|` over the boundary edges.
///
/// ```
/// use elastic::{Functional, LineEnergy};
/// let l = LineEnergy::new(2.0, 3, &[[0, 1], [1, 2]]).unwrap();
/// let x = [0.0, 0.0, 0.0, 3.0, 4.0, 0.0, 3.0, 4.0, 1.0];
/// assert_eq!(l.value(&x).unwrap(), 12.0);
/// ```
#[derive(Debug, Clone)]
pub struct LineEnergy {
    sigma: f64,
    n_vertices: usize,
    edges: Vec<[u32; 2]>,
}

impl LineEnergy {
    /// Line tension `sigma` (≥ 0) on `edges`.
    pub fn new(sigma: f64, n_vertices: usize, edges: &[[u32; 2]]) -> Result<Self> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(ElasticError::Parameter {
                name: "line_tension",
                value: sigma,
                valid: "finite and >= 0",
            });
        }
        for (i, e) in edges.iter().enumerate() {
            if e[0] == e[1] || e.iter().any(|&v| v as usize >= n_vertices) {
                return Err(ElasticError::Topology {
                    element: "edge",
                    index: i,
                    reason: format!(
                        "{e:?} is not an edge between two distinct vertices < {n_vertices}"
                    ),
                });
            }
        }
        Ok(Self {
            sigma,
            n_vertices,
            edges: edges.to_vec(),
        })
    }
    /// Polygonal boundary length `P` (without σ).
    pub fn perimeter(&self, x: &[f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        Ok(self
            .edges
            .iter()
            .map(|&[a, b]| (p(x, a) - p(x, b)).norm())
            .sum())
    }
}

fn p(x: &[f64], v: u32) -> Vector3<f64> {
    let v = 3 * v as usize;
    Vector3::new(x[v], x[v + 1], x[v + 2])
}

impl Functional for LineEnergy {
    fn name(&self) -> &str {
        "line"
    }
    fn n_vertices(&self) -> usize {
        self.n_vertices
    }
    fn value(&self, x: &[f64]) -> Result<f64> {
        finite("line", self.sigma * self.perimeter(x)?)
    }
    fn add_gradient(&self, x: &[f64], scale: f64, grad: &mut [f64]) -> Result<f64> {
        check_len("positions", x, self.n_vertices)?;
        check_len("gradient", grad, self.n_vertices)?;
        let s = scale * self.sigma;
        let mut total = 0.0;
        for &[a, b] in &self.edges {
            let (l, g, _) = edge::length(&p(x, a), &p(x, b));
            if l.is_nan() || l <= 0.0 {
                // a zero-length edge has no direction: the gradient is undefined
                return finite("line", f64::NAN);
            }
            total += l;
            for k in 0..3 {
                grad[3 * a as usize + k] += s * g[k];
                grad[3 * b as usize + k] -= s * g[k];
            }
        }
        finite("line", self.sigma * total)
    }
    fn stencils(&self, out: &mut Stencils) {
        for e in &self.edges {
            out.push(e);
        }
    }
    fn add_hessian(&self, x: &[f64], sink: &mut HessianSink<'_>) -> Result<()> {
        check_len("positions", x, self.n_vertices)?;
        for (i, &[a, b]) in self.edges.iter().enumerate() {
            if !sink.wants(i) {
                continue;
            }
            let (_, _, k) = edge::length(&p(x, a), &p(x, b));
            let mut h = [0.0; 36];
            for c in 0..3 {
                for r in 0..3 {
                    let v = self.sigma * k[(r, c)];
                    h[c * 6 + r] = v;
                    h[(c + 3) * 6 + r + 3] = v;
                    h[(c + 3) * 6 + r] = -v;
                    h[c * 6 + r + 3] = -v;
                }
            }
            finite_block("line", &h)?;
            sink.add(i, &h);
        }
        Ok(())
    }
}
