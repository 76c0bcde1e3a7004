//! Small dense symmetric systems (the m × m Schur complements of the few global
//! constraints), solved by eigen-decomposition with a relative cut-off so that
//! nearly dependent constraint gradients (the sphere, where ∇A ∥ ∇V) do not blow up.

use nalgebra::{DMatrix, DVector};

/// Pseudo-inverse of a symmetric m × m matrix, discarding eigenvalues below
/// `rel_cut · max|λ|`.
#[derive(Debug, Clone)]
pub(crate) struct SymPinv {
    inv: DMatrix<f64>,
    /// Number of negative eigenvalues kept.
    #[allow(dead_code)]
    pub(crate) negative: usize,
}

impl SymPinv {
    pub(crate) fn new(a: DMatrix<f64>, rel_cut: f64) -> Self {
        let m = a.nrows();
        if m == 0 {
            return Self {
                inv: a,
                negative: 0,
            };
        }
        // Jacobi scaling, so that constraints of very different size (areas, volume,
        // gauge rows) are cut on the same relative footing.
        let d: Vec<f64> = (0..m)
            .map(|i| {
                let v = a[(i, i)].abs().sqrt();
                if v > 0.0 && v.is_finite() {
                    1.0 / v
                } else {
                    0.0
                }
            })
            .collect();
        let mut sym = (&a + a.transpose()) * 0.5;
        for i in 0..m {
            for j in 0..m {
                sym[(i, j)] *= d[i] * d[j];
            }
        }
        let eig = sym.symmetric_eigen();
        let max = eig.eigenvalues.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        let mut inv = DMatrix::zeros(m, m);
        let mut negative = 0;
        for (k, &lam) in eig.eigenvalues.iter().enumerate() {
            if !(lam.abs() > rel_cut * max) || !lam.is_finite() {
                continue;
            }
            if lam < 0.0 {
                negative += 1;
            }
            let v = eig.eigenvectors.column(k);
            inv += (v * v.transpose()) / lam;
        }
        for i in 0..m {
            for j in 0..m {
                inv[(i, j)] *= d[i] * d[j];
            }
        }
        Self { inv, negative }
    }

    pub(crate) fn solve(&self, b: &[f64], out: &mut [f64]) {
        let x = &self.inv * DVector::from_column_slice(b);
        out.copy_from_slice(x.as_slice());
    }
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(crate) fn norm_inf(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

pub(crate) fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += alpha * x;
    }
}
