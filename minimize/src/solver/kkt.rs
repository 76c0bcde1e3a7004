//! The Newton (KKT) step with the global constraints kept out of the sparse factor.
//!
//! The step d solves  min ½ dᵀHd + gᵀd  subject to  C d = −c, where H is the Hessian
//! of the Lagrangian and C the m × n matrix of (dense) constraint gradients. We never
//! factor the (n+m) × (n+m) KKT matrix: with a sparse Cholesky factor of
//! G = H + δM (δ ≥ 0 from inertia control), the bordered system
//! [G Cᵀ; C 0][u; v] = [r; s] is solved by one factor solve, m precomputed columns
//! Y = G⁻¹Cᵀ and the m × m Schur complement S = C G⁻¹ Cᵀ (u = G⁻¹r − Y v,
//! S v = C G⁻¹ r − s).
//!
//! That bordered solve is then used as a *constraint preconditioner* for projected
//! conjugate gradients on the exact system with H (Gould, Hribar & Nocedal 2001):
//! when δ = 0 the first iterate is already the Newton step and CG only refines it;
//! when a shift was needed (H indefinite or singular in the full space but possibly
//! positive definite on the constraint tangent space, as for a vesicle under
//! pressure, or singular along the dilation mode) CG recovers the exact Newton step
//! in a few iterations, and a direction of negative curvature stops it (a saddle
//! region), in which case the shifted (Levenberg-type) step is used.

use nalgebra::DMatrix;

use crate::solver::dense::{axpy, dot, SymPinv};
use crate::solver::factor::ShiftedCholesky;
use crate::solver::pattern::SymmetricPattern;

/// Relative cut-off for the Schur complement's pseudo-inverse.
const SCHUR_CUT: f64 = 1e-13;

/// The bordered solve with a factor of G = H + δM.
pub(crate) struct Bordered {
    y: Vec<Vec<f64>>,
    s_pinv: SymPinv,
    tmp_m: Vec<f64>,
    tmp_m2: Vec<f64>,
}

impl Bordered {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Self {
            y: vec![vec![0.0; n]; m],
            s_pinv: SymPinv::new(DMatrix::zeros(0, 0), SCHUR_CUT),
            tmp_m: vec![0.0; m],
            tmp_m2: vec![0.0; m],
        }
    }

    /// m extra solves and the Schur complement, after each factorisation.
    pub(crate) fn prepare(&mut self, factor: &mut ShiftedCholesky, c: &[Vec<f64>]) {
        let m = c.len();
        for (y, ck) in self.y.iter_mut().zip(c) {
            y.copy_from_slice(ck);
            factor.solve_in_place(y);
        }
        let mut s = DMatrix::zeros(m, m);
        for i in 0..m {
            for j in 0..m {
                s[(i, j)] = dot(&c[i], &self.y[j]);
            }
        }
        self.s_pinv = SymPinv::new(s, SCHUR_CUT);
    }

    /// Solves [G Cᵀ; C 0][u; v] = [r; s]; `u` holds the result, `v` the multiplier part.
    pub(crate) fn solve(
        &mut self,
        factor: &mut ShiftedCholesky,
        c: &[Vec<f64>],
        r: &[f64],
        s: &[f64],
        u: &mut [f64],
        v: &mut [f64],
    ) {
        u.copy_from_slice(r);
        factor.solve_in_place(u);
        for k in 0..c.len() {
            self.tmp_m[k] = dot(&c[k], u) - s[k];
        }
        self.s_pinv.solve(&self.tmp_m, &mut self.tmp_m2);
        v.copy_from_slice(&self.tmp_m2);
        for (y, &vk) in self.y.iter().zip(v.iter()) {
            axpy(u, -vk, y);
        }
    }
}

/// Result of one Newton-step computation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepInfo {
    pub(crate) cg_iterations: usize,
    /// False if the shifted bordered solve lost the linearised constraints
    /// (|C d₀ + c| not small relative to |C||d₀|): the factor is too close to singular.
    pub(crate) reliable: bool,
    pub(crate) negative_curvature: bool,
}

/// Scratch vectors for projected CG, allocated once.
pub(crate) struct Ppcg {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    hp: Vec<f64>,
    v: Vec<f64>,
    zero_m: Vec<f64>,
    neg_c: Vec<f64>,
}

impl Ppcg {
    pub(crate) fn new(m: usize, n: usize) -> Self {
        Self {
            r: vec![0.0; n],
            z: vec![0.0; n],
            p: vec![0.0; n],
            hp: vec![0.0; n],
            v: vec![0.0; m],
            zero_m: vec![0.0; m],
            neg_c: vec![0.0; m],
        }
    }

    /// Computes the Newton step `d` for gradient `g`, constraint residuals `c`
    /// and Hessian `h_values` on `pattern`.
    ///
    /// The first (bordered) solve is accepted as reliable when it meets the
    /// linearised constraints C d₀ = −c to 1e-7 relative, up to an absolute error of
    /// `step_slack` (1e-12 of the coordinates' size) in d₀ and `c_slack[k]` in constraint k: a factor nearly singular
    /// along a constraint direction loses that through cancellation in
    /// d₀ = G⁻¹(−g) − Y v, and the caller then raises the shift.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step(
        &mut self,
        pattern: &SymmetricPattern,
        h_values: &[f64],
        factor: &mut ShiftedCholesky,
        bordered: &mut Bordered,
        cons: &[Vec<f64>],
        g: &[f64],
        c: &[f64],
        max_iterations: usize,
        rel_tol: f64,
        step_slack: f64,
        c_slack: &[f64],
        d: &mut [f64],
    ) -> StepInfo {
        // Initial (shifted) step: [G Cᵀ; C 0][d; ·] = [−g; −c].
        for (r, gi) in self.r.iter_mut().zip(g) {
            *r = -gi;
        }
        for (n, ci) in self.neg_c.iter_mut().zip(c) {
            *n = -ci;
        }
        bordered.solve(factor, cons, &self.r, &self.neg_c, d, &mut self.v);
        let dnorm = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let reliable = d.iter().all(|v| v.is_finite())
            && cons.iter().zip(c).zip(c_slack).all(|((ck, &cv), &slack)| {
                let lin = dot(ck, d) + cv;
                let norm1 = ck.iter().map(|v| v.abs()).sum::<f64>();
                lin.abs() <= 1e-7 * (norm1 * dnorm + cv.abs()) + norm1 * step_slack + slack
            });
        if !reliable {
            return StepInfo {
                cg_iterations: 0,
                reliable,
                negative_curvature: false,
            };
        }
        // r = H d + g, projected and preconditioned.
        pattern.sym_matvec(h_values, d, &mut self.r);
        axpy(&mut self.r, 1.0, g);
        bordered.solve(
            factor,
            cons,
            &self.r,
            &self.zero_m,
            &mut self.z,
            &mut self.v,
        );
        for (ck, &vk) in cons.iter().zip(self.v.iter()) {
            axpy(&mut self.r, -vk, ck);
        }
        // Reference size: the (shifted) Newton decrement |gᵀd₀| = gᵀ P g.
        let mut rho = dot(&self.r, &self.z);
        let reference = dot(g, d).abs().max(f64::MIN_POSITIVE);
        let mut info = StepInfo {
            cg_iterations: 0,
            reliable: true,
            negative_curvature: false,
        };
        if !(rho.abs() > (rel_tol * rel_tol) * reference) {
            return info;
        }
        for (p, z) in self.p.iter_mut().zip(&self.z) {
            *p = -z;
        }
        for _ in 0..max_iterations {
            pattern.sym_matvec(h_values, &self.p, &mut self.hp);
            let kappa = dot(&self.p, &self.hp);
            let pp = dot(&self.p, &self.p);
            if !(kappa > 1e-14 * pp * factor.shift().max(0.0)) || !kappa.is_finite() {
                info.negative_curvature = true;
                return info;
            }
            let alpha = rho / kappa;
            axpy(d, alpha, &self.p);
            axpy(&mut self.r, alpha, &self.hp);
            bordered.solve(
                factor,
                cons,
                &self.r,
                &self.zero_m,
                &mut self.z,
                &mut self.v,
            );
            for (ck, &vk) in cons.iter().zip(self.v.iter()) {
                axpy(&mut self.r, -vk, ck);
            }
            info.cg_iterations += 1;
            let rho_new = dot(&self.r, &self.z);
            if !(rho_new.abs() > (rel_tol * rel_tol) * reference) {
                return info;
            }
            let beta = rho_new / rho;
            rho = rho_new;
            for (p, z) in self.p.iter_mut().zip(&self.z) {
                *p = -z + beta * *p;
            }
        }
        info
    }
}
