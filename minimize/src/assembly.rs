//! The once-per-topology part of a solve (free-coordinate map, Hessian pattern,
//! scatter maps) and the per-iteration refills of gradients and Hessian values in
//! the reduced (free) coordinates.

use crate::error::MinimizeError;
use crate::pattern::{SymmetricPattern, DROPPED};
use crate::problem::Problem;

/// Structure of a problem as seen by a workspace; a run checks it has not changed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Shape {
    dim: usize,
    terms: usize,
    constraints: usize,
    fixed: Vec<bool>,
}

impl Shape {
    pub(crate) fn of(problem: &Problem) -> Self {
        Self {
            dim: problem.dim(),
            terms: problem.terms().len(),
            constraints: problem.constraints().len(),
            fixed: problem.fixed().to_vec(),
        }
    }
}

pub(crate) struct Assembly {
    pub(crate) shape: Shape,
    /// Reduced index → full index.
    pub(crate) free: Vec<usize>,
    /// Full index → reduced index, or `DROPPED`.
    reduced_of: Vec<usize>,
    pub(crate) pattern: SymmetricPattern,
    term_maps: Vec<Vec<usize>>,
    constraint_maps: Vec<Vec<usize>>,
    scratch_hessian: Vec<f64>,
    scratch_gradient: Vec<f64>,
    pub(crate) metric: Vec<f64>,
}

impl Assembly {
    pub(crate) fn new(problem: &Problem) -> Result<Self, MinimizeError> {
        let dim = problem.dim();
        let mut free = Vec::new();
        let mut reduced_of = vec![DROPPED; dim];
        for (i, f) in problem.fixed().iter().enumerate() {
            if !f {
                reduced_of[i] = free.len();
                free.push(i);
            }
        }
        let n = free.len();
        let mut patterns = Vec::new();
        let mut max_len = 0;
        let named = problem
            .terms()
            .iter()
            .map(|t| (&t.name, &t.function))
            .chain(problem.constraints().iter().map(|c| (&c.name, &c.function)));
        for (name, f) in named {
            let p = f.hessian_pattern();
            if let Some(&(i, j)) = p.iter().find(|(i, j)| *i >= dim || *j >= dim) {
                return Err(MinimizeError::BadFunction {
                    name: name.clone(),
                    reason: format!("Hessian entry ({i}, {j}) outside dimension {dim}"),
                });
            }
            max_len = max_len.max(p.len());
            patterns.push(p);
        }
        let entries = patterns.iter().flatten().filter_map(|&(i, j)| {
            let (ri, rj) = (reduced_of[i], reduced_of[j]);
            (ri != DROPPED && rj != DROPPED).then_some((ri, rj))
        });
        let pattern = SymmetricPattern::new(n, entries);
        let mut maps: Vec<Vec<usize>> = patterns
            .iter()
            .map(|p| {
                p.iter()
                    .map(|&(i, j)| {
                        let (ri, rj) = (reduced_of[i], reduced_of[j]);
                        if ri == DROPPED || rj == DROPPED {
                            DROPPED
                        } else {
                            pattern.slot(ri, rj).expect("entry is in the union pattern")
                        }
                    })
                    .collect()
            })
            .collect();
        let constraint_maps = maps.split_off(problem.terms().len());
        let metric = free.iter().map(|&i| problem.metric()[i]).collect();
        Ok(Self {
            shape: Shape::of(problem),
            free,
            reduced_of,
            pattern,
            term_maps: maps,
            constraint_maps,
            scratch_hessian: vec![0.0; max_len],
            scratch_gradient: vec![0.0; dim],
            metric,
        })
    }

    pub(crate) fn n(&self) -> usize {
        self.free.len()
    }

    /// Writes reduced `d` into the free coordinates of full `x` as x += alpha·d.
    pub(crate) fn axpy_full(&self, x: &mut [f64], alpha: f64, d: &[f64]) {
        for (k, &i) in self.free.iter().enumerate() {
            x[i] += alpha * d[k];
        }
    }

    /// Reduced → full vector with zeros in the fixed coordinates.
    pub(crate) fn to_full(&self, d: &[f64], dim: usize) -> Vec<f64> {
        let mut out = vec![0.0; dim];
        self.axpy_full(&mut out, 1.0, d);
        out
    }

    #[allow(dead_code)]
    pub(crate) fn reduced_index(&self, full: usize) -> Option<usize> {
        let r = self.reduced_of[full];
        (r != DROPPED).then_some(r)
    }

    /// Reduced gradient of the energy, ∇E, into `g` (length n).
    pub(crate) fn energy_gradient(&mut self, problem: &Problem, x: &[f64], g: &mut [f64]) {
        g.fill(0.0);
        for t in problem.terms() {
            t.function.gradient(x, &mut self.scratch_gradient);
            for (k, &i) in self.free.iter().enumerate() {
                g[k] += t.weight * self.scratch_gradient[i];
            }
        }
    }

    /// Constraint residuals c\_k − target\_k into `r`.
    pub(crate) fn constraint_residuals(&self, problem: &Problem, x: &[f64], r: &mut [f64]) {
        for (c, r) in problem.constraints().iter().zip(r.iter_mut()) {
            *r = c.function.value(x) - c.target;
        }
    }

    /// Reduced constraint gradients, one row per constraint.
    pub(crate) fn constraint_gradients(
        &mut self,
        problem: &Problem,
        x: &[f64],
        rows: &mut [Vec<f64>],
    ) {
        for (c, row) in problem.constraints().iter().zip(rows.iter_mut()) {
            c.function.gradient(x, &mut self.scratch_gradient);
            for (k, &i) in self.free.iter().enumerate() {
                row[k] = self.scratch_gradient[i];
            }
        }
    }

    /// Hessian of the Lagrangian ∇²E + Σ\_k ν\_k ∇²c\_k into `values` (pattern order).
    pub(crate) fn lagrangian_hessian(
        &mut self,
        problem: &Problem,
        x: &[f64],
        nu: &[f64],
        values: &mut [f64],
    ) {
        values.fill(0.0);
        let weighted = problem
            .terms()
            .iter()
            .map(|t| (t.weight, &t.function))
            .zip(&self.term_maps)
            .chain(
                problem
                    .constraints()
                    .iter()
                    .zip(nu)
                    .map(|(c, &n)| (n, &c.function))
                    .zip(&self.constraint_maps),
            );
        for ((w, f), map) in weighted {
            if w == 0.0 || map.is_empty() {
                continue;
            }
            let h = &mut self.scratch_hessian[..map.len()];
            f.hessian_values(x, h);
            for (&slot, &v) in map.iter().zip(h.iter()) {
                if slot != DROPPED {
                    values[slot] += w * v;
                }
            }
        }
    }
}
