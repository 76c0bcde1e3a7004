//! The convolution solver: eq 5 written as a linear ODE and integrated exactly against an
//! exponential kernel, immune to stiffness.
//!
//! With a = A/A_eq(T0) and e(t) = A_eq(T(t))/A_eq(T0), eq 5 with constant k'' is exactly
//! da/dt = k''(e − a) and τ = K_a (a/e − 1). Over one step [t_n, t_n + h],
//!
//! a_{n+1} = a_n e^{−z} + z ∫₀¹ e^{−zσ} e(t_{n+1} − hσ) dσ,   z = k'' h.
//!
//! e is interpolated by a polynomial on the 7 Chebyshev-Lobatto nodes of [0, 1] (degree 6) and the
//! kernel integrated exactly through the moments m_k(z) = z ∫₀¹ e^{−zσ} σ^k dσ; the nested 4-node
//! rule (degree 3) gives the error estimate. Written for the strain, u_{n+1} = (a_{n+1} − e_{n+1})/e_{n+1}
//! = [e^{−z}(e_n u_n + d_6) + Σ_j w_j d_j]/e_{n+1} with d_j = e(σ_j) − e(0), there is no
//! cancellation against 1. Steps never straddle a breakpoint, where e(t) is smooth, so the rule
//! keeps its order; its cost per step does not depend on z.

use crate::driver::{drive, Attempt, Evaluator, Stepper, Tolerance};
use crate::error::TensionError;
use crate::problem::{RhsEval, TensionProblem};
use crate::solution::{SolverOptions, TensionSolution};
use std::sync::OnceLock;

const NODES: usize = 7;

fn nodes() -> [f64; NODES] {
    let mut s = [0.0; NODES];
    for (j, x) in s.iter_mut().enumerate() {
        *x = 0.5 * (1.0 - (std::f64::consts::PI * j as f64 / 6.0).cos());
    }
    s[0] = 0.0;
    s[6] = 1.0;
    s[3] = 0.5;
    s
}

/// Inverse of the Vandermonde matrix V[j][k] = σ_j^k (Gauss-Jordan with partial pivoting).
fn vandermonde_inverse(sig: &[f64]) -> Vec<Vec<f64>> {
    let n = sig.len();
    let mut a: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let mut row: Vec<f64> = (0..n).map(|k| sig[j].powi(k as i32)).collect();
            row.extend((0..n).map(|k| if k == j { 1.0 } else { 0.0 }));
            row
        })
        .collect();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        let p = a[col][col];
        for v in a[col].iter_mut() {
            *v /= p;
        }
        let pivot_row = a[col].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col];
                if f != 0.0 {
                    for (x, p) in row.iter_mut().zip(&pivot_row) {
                        *x -= f * p;
                    }
                }
            }
        }
    }
    // rows of a hold V⁻¹: coefficient c_k = Σ_j inv[k][j] d_j
    a.into_iter().map(|r| r[n..].to_vec()).collect()
}

struct Rules {
    inv7: Vec<Vec<f64>>,
    inv4: Vec<Vec<f64>>,
}

fn rules() -> &'static Rules {
    static R: OnceLock<Rules> = OnceLock::new();
    R.get_or_init(|| {
        let s = nodes();
        Rules {
            inv7: vandermonde_inverse(&s),
            inv4: vandermonde_inverse(&[s[0], s[2], s[4], s[6]]),
        }
    })
}

/// m_k(z) = z ∫₀¹ e^{−zσ} σ^k dσ for k = 0..=6 (series for small z, stable forward recurrence
/// for z >= 3).
pub(crate) fn kernel_moments(z: f64) -> [f64; NODES] {
    let mut m = [0.0; NODES];
    if z < 3.0 {
        for (k, mk) in m.iter_mut().enumerate() {
            // M_k = Σ_j (−z)^j / (j! (k + j + 1))
            let mut term = 1.0;
            let mut sum = 1.0 / (k as f64 + 1.0);
            for j in 1..80 {
                term *= -z / j as f64;
                let add = term / (k + j + 1) as f64;
                sum += add;
                if add.abs() < 1e-18 * sum.abs() {
                    break;
                }
            }
            *mk = z * sum;
        }
    } else {
        let e = (-z).exp();
        m[0] = -(-z).exp_m1();
        for k in 1..NODES {
            m[k] = k as f64 / z * m[k - 1] - e;
        }
    }
    m
}

/// The exponentially weighted convolution stepper (constant k'').
#[derive(Debug, Clone, Copy)]
pub(crate) struct ConvolutionStepper {
    k: f64,
}

impl Stepper for ConvolutionStepper {
    fn name(&self) -> &'static str {
        "convolution"
    }
    fn estimator_order(&self) -> f64 {
        4.0
    }
    fn attempt(
        &mut self,
        ev: &mut Evaluator,
        t: f64,
        y: [f64; 2],
        _f0: &RhsEval,
        h: f64,
        tol: &Tolerance,
    ) -> Result<Attempt, TensionError> {
        let s = nodes();
        let t1 = t + h;
        let mut ell = [0.0; NODES];
        for j in 0..NODES - 1 {
            ell[j] = ev.ln_e(t1 - h * s[j])?;
        }
        ell[NODES - 1] = y[1];
        let e1 = ell[0].exp();
        let mut d = [0.0; NODES];
        for j in 1..NODES {
            d[j] = e1 * (ell[j] - ell[0]).exp_m1();
        }
        let z = self.k * h;
        let m = kernel_moments(z);
        let r = rules();
        let mut hi = 0.0;
        for (k, mk) in m.iter().enumerate() {
            let ck: f64 = (1..NODES).map(|j| r.inv7[k][j] * d[j]).sum();
            hi += ck * mk;
        }
        let low_d = [d[0], d[2], d[4], d[6]];
        let mut lo = 0.0;
        for (k, mk) in m.iter().enumerate().take(4) {
            let ck: f64 = (1..4).map(|j| r.inv4[k][j] * low_d[j]).sum();
            lo += ck * mk;
        }
        let en = y[1].exp();
        let decay = (-z).exp();
        let u1 = (decay * (en * y[0] + d[NODES - 1]) + hi) / e1;
        let y1 = [u1, ell[0]];
        let err = (hi - lo) / e1;
        Ok(Attempt {
            y: y1,
            error: tol.norm([err, 0.0], y, y1),
            f_end: None,
        })
    }
}

/// Solve `problem` with the convolution solver. Requires a constant k'' (the default model);
/// lysis is supported.
///
/// ```
/// use std::sync::Arc;
/// use tension::*;
/// let m = Arc::new(LinearLiquidus::new(0.3, 0.95, 46.4 / 69.6, 30.0, 50.0).unwrap());
/// let p = TensionProblem::new(m, 30.0, CoolingProgram::linear_ramp(40.0, 22.0, 0.3).unwrap(),
///                             PhysicalProperties::default(), ModelOptions::default()).unwrap();
/// let sol = solve_convolution(&p, &SolverOptions::with_rtol(1e-8)).unwrap();
/// assert!(sol.final_strain() > 0.0);
/// ```
pub fn solve_convolution(
    problem: &TensionProblem,
    opts: &SolverOptions,
) -> Result<TensionSolution, TensionError> {
    if !problem.model().constant_relaxation() {
        return Err(TensionError::Unsupported {
            solver: "the convolution solver",
            feature: "a time-dependent k'' (current-area relaxation or mixed permeability)",
        });
    }
    let mut st = ConvolutionStepper {
        k: problem.k_double_prime_per_s(),
    };
    drive(problem, opts, &mut st)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moments_agree_across_the_switch() {
        // both branches at z = 3 (just below and at): m_k continuous
        let a = kernel_moments(3.0 - 1e-12);
        let b = kernel_moments(3.0);
        for k in 0..NODES {
            assert!((a[k] - b[k]).abs() < 1e-12, "{k}: {} {}", a[k], b[k]);
        }
        // m_0 = 1 − e^{−z}; m_1 = 1/z (1 − e^{−z}) − e^{−z}
        let z: f64 = 0.7;
        let m = kernel_moments(z);
        assert!((m[0] + (-z).exp_m1()).abs() < 1e-15);
        assert!((m[1] - ((1.0 - (-z).exp()) / z - (-z).exp())).abs() < 1e-15);
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn vandermonde_inverse_reproduces_identity() {
        let s = nodes();
        let inv = vandermonde_inverse(&s);
        for (j, sj) in s.iter().enumerate() {
            for i in 0..NODES {
                let v: f64 = (0..NODES).map(|k| sj.powi(k as i32) * inv[k][i]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-10, "{j} {i} {v}");
            }
        }
    }
}
