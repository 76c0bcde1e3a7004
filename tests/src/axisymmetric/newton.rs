//! Newton's method on the bordered (KKT) system of the meridian problem.
//!
//! Each iteration solves `[H_L Jᵀ; J 0] (δx, δλ) = −(∇E + Jᵀλ, c − t)` with the exact
//! Hessian of the Lagrangian `L = E + λ·(c − t)` by a sparse LU factorisation (the system is
//! banded but for the two or three global constraints), and backtracks on the residual norm.

use super::error::{AxisymmetricError, Result};
use super::model::Meridian;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};

/// What one Newton run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonRun {
    /// Largest coordinate change of the last Newton step.
    pub step: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// Whether the step fell below the tolerance.
    pub converged: bool,
}

/// The largest coordinate change of one iteration (the step is scaled down to it).
const MAX_STEP: f64 = 0.05;

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// Solves `matrix · s = −residual` (entries `(row, col, value)`, duplicates summed).
fn solve(entries: &[(usize, usize, f64)], residual: &[f64], iteration: usize) -> Result<Vec<f64>> {
    let n = residual.len();
    let triplets: Vec<Triplet<usize, usize, f64>> = entries
        .iter()
        .map(|&(r, c, v)| Triplet::new(r, c, v))
        .collect();
    let singular = || AxisymmetricError::Singular { iteration };
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|_| singular())?;
    let lu = matrix.sp_lu().map_err(|_| singular())?;
    let mut rhs = faer::Mat::<f64>::from_fn(n, 1, |i, _| -residual[i]);
    lu.solve_in_place(rhs.as_mut());
    let step: Vec<f64> = (0..n).map(|i| rhs[(i, 0)]).collect();
    if step.iter().any(|s| !s.is_finite()) {
        return Err(singular());
    }
    Ok(step)
}

/// The Newton step `(δx, δλ)` at `(x, λ)` and the residual norm there.
fn newton_step(
    model: &Meridian,
    x: &[f64],
    lambda: &[f64],
    iteration: usize,
) -> Result<(Vec<f64>, f64)> {
    let kkt = model.assemble(x, lambda);
    let step = solve(&kkt.entries, &kkt.residual, iteration)?;
    Ok((step, norm(&kkt.residual)))
}

/// The least-squares multipliers at `x`, `λ = argmin ‖∇E + Jᵀλ‖` (from
/// `[I Jᵀ; J 0] (d, λ) = (−∇E, 0)`): the start of Newton's method from a new shape.
pub fn least_squares_multipliers(model: &Meridian, x: &[f64]) -> Result<Vec<f64>> {
    let nf = model.n_free();
    let kkt = model.assemble(x, &vec![0.0; model.n_constraints()]);
    let mut entries: Vec<(usize, usize, f64)> = kkt
        .entries
        .into_iter()
        .filter(|e| e.0 >= nf || e.1 >= nf)
        .collect();
    entries.extend((0..nf).map(|i| (i, i, 1.0)));
    let mut rhs = kkt.residual;
    rhs[nf..].iter_mut().for_each(|r| *r = 0.0);
    let s = solve(&entries, &rhs, 0)?;
    Ok(s[nf..].to_vec())
}

/// Newton iterations from `(x, lambda)` until the step is below `tolerance` (then one more
/// step is taken and reported), at most `max_iterations`. `x` holds every coordinate; on
/// failure `x` and `lambda` keep the last accepted iterate.
pub fn newton(
    model: &Meridian,
    x: &mut [f64],
    lambda: &mut [f64],
    tolerance: f64,
    max_iterations: usize,
) -> Result<NewtonRun> {
    let nf = model.n_free();
    let mut last = f64::INFINITY;
    for iteration in 0..max_iterations {
        let (step, r0) = newton_step(model, x, lambda, iteration)?;
        let size = step[..nf].iter().fold(0.0f64, |m, s| m.max(s.abs()));
        let mut alpha = (MAX_STEP / size).min(1.0);
        loop {
            let mut trial = x.to_vec();
            model.add_step(&mut trial, &step[..nf], alpha);
            let trial_lambda: Vec<f64> = lambda
                .iter()
                .zip(&step[nf..])
                .map(|(l, d)| l + alpha * d)
                .collect();
            let ok = trial.iter().all(|v| v.is_finite()) && {
                let r = norm(&model.assemble(&trial, &trial_lambda).residual);
                r.is_finite() && (r <= (1.0 - 1e-4 * alpha) * r0 || alpha * size < 1e-9)
            };
            if ok {
                x.copy_from_slice(&trial);
                lambda.copy_from_slice(&trial_lambda);
                break;
            }
            alpha *= 0.5;
            if alpha < 1e-3 {
                return Ok(NewtonRun {
                    step: size,
                    iterations: iteration + 1,
                    converged: false,
                });
            }
        }
        last = alpha * size;
        if size < tolerance {
            return Ok(NewtonRun {
                step: size,
                iterations: iteration + 1,
                converged: true,
            });
        }
    }
    Ok(NewtonRun {
        step: last,
        iterations: max_iterations,
        converged: false,
    })
}
