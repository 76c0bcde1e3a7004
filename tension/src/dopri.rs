//! Dormand-Prince 5(4): the explicit high-order reference method (FSAL, error estimate of order 4).
//! Not stiff-capable: its step is bounded by ~3.3/k'', so it is meant for D >= 1 µm.

use crate::driver::{Attempt, Evaluator, Stepper, Tolerance};
use crate::error::TensionError;
use crate::problem::RhsEval;

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 6] = [
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// b − b̂ (5th minus 4th order weights).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The Dormand-Prince 5(4) stepper.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct DormandPrince;

impl Stepper for DormandPrince {
    fn name(&self) -> &'static str {
        "dopri5"
    }
    fn estimator_order(&self) -> f64 {
        4.0
    }
    fn attempt(
        &mut self,
        ev: &mut Evaluator,
        t: f64,
        y: [f64; 2],
        f0: &RhsEval,
        h: f64,
        tol: &Tolerance,
    ) -> Result<Attempt, TensionError> {
        let mut k = [[0.0f64; 2]; 7];
        k[0] = f0.f;
        let mut last = *f0;
        let mut ys = y;
        for s in 1..7 {
            ys = y;
            for j in 0..s {
                ys[0] += h * A[s - 1][j] * k[j][0];
                ys[1] += h * A[s - 1][j] * k[j][1];
            }
            last = ev.rhs(t + C[s] * h, ys)?;
            k[s] = last.f;
        }
        let mut err = [0.0; 2];
        for (e, kk) in E.iter().zip(&k) {
            err[0] += h * e * kk[0];
            err[1] += h * e * kk[1];
        }
        Ok(Attempt {
            y: ys,
            error: tol.norm(err, y, ys),
            f_end: Some(last),
        })
    }
}
