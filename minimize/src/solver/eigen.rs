//! Saddle check: the lowest eigenvalues of the Hessian of the Lagrangian restricted
//! to the constraint tangent space {d : C d = 0} (gauge coordinates removed).
//!
//! Shift-invert Lanczos on the factor already at hand: the bordered solve with
//! G = H + δM applies T = Z (Zᵀ G Z)⁻¹ Zᵀ (Z an orthonormal basis of the tangent
//! space), whose largest eigenvalues belong to the lowest eigenvalues of the reduced
//! Hessian. Lanczos with full reorthogonalisation gives Ritz vectors v; each reported
//! eigenvalue is the Rayleigh quotient vᵀHv / vᵀv with the *unshifted* H, so a
//! negative value is a certificate of a descent direction of negative curvature.

use nalgebra::DMatrix;

use crate::error::MinimizeError;
use crate::solver::dense::{axpy, dot};
use crate::solver::problem::Problem;
use crate::solver::Minimizer;

impl Minimizer {
    /// The `k` lowest eigenpairs (value, eigenvector in all coordinates, zero in the
    /// fixed ones) of the constrained Hessian of the Lagrangian
    /// ∇²E + Σ ν\_k ∇²c\_k at `x` with multipliers `multipliers`, ascending.
    /// Assembles and factorises at `x`.
    pub fn lowest_eigenpairs(
        &mut self,
        problem: &Problem,
        x: &[f64],
        multipliers: &[f64],
        k: usize,
    ) -> Result<Vec<(f64, Vec<f64>)>, MinimizeError> {
        self.check_shape(problem, x)?;
        if multipliers.len() != problem.constraints().len() {
            return Err(MinimizeError::InvalidInput {
                field: "multipliers length",
                value: multipliers.len().to_string(),
                expected: "equal to the number of constraints",
            });
        }
        self.assembly.update_frames(problem, x);
        let mut cons = std::mem::take(&mut self.cons);
        let gradients = self.assembly.constraint_gradients(problem, x, &mut cons);
        self.cons = cons;
        gradients?;
        let mut hv = std::mem::take(&mut self.h_values);
        let filled = self
            .assembly
            .lagrangian_hessian(problem, x, multipliers, false, &mut hv);
        self.h_values = hv;
        filled?;
        if let Err((shift, reason)) = self.factor_with_shift(0.0) {
            return Err(MinimizeError::Factorization {
                iteration: 0,
                shift,
                reason,
                last: Box::new(crate::solver::State {
                    x: x.to_vec(),
                    energy: problem.energy(x)?,
                    multipliers: multipliers.to_vec(),
                    iteration: 0,
                    step: f64::NAN,
                    gradient: f64::NAN,
                    constraint_residual: problem.constraint_residual(x)?,
                }),
            });
        }
        self.factor_x = x.to_vec();
        self.factor_convexified = false;
        self.bordered.prepare(&mut self.factor, &self.cons);
        let dim = problem.dim();
        Ok(self
            .lanczos(k)
            .into_iter()
            .map(|(l, v)| (l, self.assembly.to_full(&v, dim)))
            .collect())
    }

    /// As [`Self::lowest_eigenpairs`] but reusing the factor of the last Newton
    /// iteration (valid at the converged point to within one step below tolerance).
    pub(crate) fn lowest_eigenpairs_at_factor(
        &mut self,
        problem: &Problem,
        x: &[f64],
        multipliers: &[f64],
        k: usize,
    ) -> Result<Vec<(f64, Vec<f64>)>, MinimizeError> {
        // No factor, or one of the convexified Hessian (whose spectrum is not the exact one's):
        // factor the exact Hessian of the Lagrangian at x.
        if self.factor_x.is_empty() || self.factor_convexified {
            self.lowest_eigenpairs(problem, x, multipliers, k)?;
        }
        Ok(self.lanczos(k))
    }

    fn lanczos(&mut self, k: usize) -> Vec<(f64, Vec<f64>)> {
        let n = self.assembly.n();
        let m = self.cons.len();
        let steps = self.settings.lanczos_steps.min(n - m).max(1);
        let zero_m = vec![0.0; m];
        let mut v_m = vec![0.0; m];
        // Deterministic start vector, mapped into the tangent space by T.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let start: Vec<f64> = (0..n)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        let mut q = vec![0.0; n];
        self.bordered.solve(
            &mut self.factor,
            &self.cons,
            &start,
            &zero_m,
            &mut q,
            &mut v_m,
        );
        let norm = dot(&q, &q).sqrt();
        if !(norm > 0.0) || !norm.is_finite() {
            return Vec::new();
        }
        q.iter_mut().for_each(|v| *v /= norm);
        let mut basis: Vec<Vec<f64>> = vec![q];
        let mut alphas = Vec::new();
        let mut betas: Vec<f64> = Vec::new();
        let mut w = vec![0.0; n];
        for j in 0..steps {
            self.bordered.solve(
                &mut self.factor,
                &self.cons,
                &basis[j],
                &zero_m,
                &mut w,
                &mut v_m,
            );
            self.counts.solves += 1;
            let a = dot(&basis[j], &w);
            alphas.push(a);
            for _ in 0..2 {
                for b in &basis {
                    let c = dot(b, &w);
                    axpy(&mut w, -c, b);
                }
            }
            let beta = dot(&w, &w).sqrt();
            if j + 1 == steps || !(beta > 1e-12 * a.abs()) {
                break;
            }
            betas.push(beta);
            basis.push(w.iter().map(|v| v / beta).collect());
        }
        let s = alphas.len();
        let mut t = DMatrix::zeros(s, s);
        for i in 0..s {
            t[(i, i)] = alphas[i];
            if i + 1 < s {
                t[(i, i + 1)] = betas[i];
                t[(i + 1, i)] = betas[i];
            }
        }
        let eig = t.symmetric_eigen();
        let mut order: Vec<usize> = (0..s).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let mut hv = vec![0.0; n];
        let mut out: Vec<(f64, Vec<f64>)> = order
            .into_iter()
            .take(k.max(1).min(s))
            .map(|i| {
                let mut v = vec![0.0; n];
                for (b, c) in basis.iter().zip(eig.eigenvectors.column(i).iter()) {
                    axpy(&mut v, *c, b);
                }
                self.assembly
                    .pattern
                    .sym_matvec(&self.h_values, &v, &mut hv);
                let mu = dot(&v, &hv) / dot(&v, &v);
                (mu, v)
            })
            .collect();
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
        out.truncate(k);
        out
    }
}
