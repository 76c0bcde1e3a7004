//! RODAS4: an L-stable, stiffly accurate Rosenbrock method of order 4 with an embedded order-3
//! error estimate (Hairer & Wanner, Solving ODEs II, §VI.4; coefficients of RODAS, METH=1).
//!
//! Stage i solves (I/(hγ) − J) k_i = f(t + c_i h, y + Σ a_ij k_j) + Σ (C_ij/h) k_j + h d_i ∂f/∂t;
//! y₁ = y + Σ a_5j k_j + k_5 + k_6 and k_6 is the error estimate. J is exact (analytic); ∂f/∂t is a
//! one-sided second-order difference taken inside the step (the step never straddles a breakpoint).
//! The Jacobian of (u, ℓ) is upper triangular, so each linear solve is two divisions.

use crate::driver::{Attempt, Evaluator, Stepper, Tolerance};
use crate::error::TensionError;
use crate::problem::RhsEval;

const GAMMA: f64 = 0.25;
const A: [[f64; 4]; 4] = [
    [1.544, 0.0, 0.0, 0.0],
    [0.946_678_528_081_582_6, 0.255_701_169_898_328_4, 0.0, 0.0],
    [
        3.314_825_187_068_521,
        2.896_124_015_972_201,
        0.998_641_913_997_781_7,
        0.0,
    ],
    [
        1.221_224_509_226_641,
        6.019_134_481_288_629,
        12.537_083_329_320_87,
        -0.687_886_036_105_895,
    ],
];
const C: [[f64; 5]; 5] = [
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [
        -2.430_093_356_833_875,
        -0.206_359_915_709_191_5,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.107_352_905_815_137_5,
        -9.594_562_251_023_355,
        -20.470_286_148_096_16,
        0.0,
        0.0,
    ],
    [
        7.496_443_313_967_647,
        -10.246_804_314_643_52,
        -33.999_903_528_199_05,
        11.708_908_932_061_6,
        0.0,
    ],
    [
        8.083_246_795_921_522,
        -7.981_132_988_064_893,
        -31.521_594_328_743_71,
        16.319_305_431_231_36,
        -6.058_818_238_834_054,
    ],
];
const CT: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.036_2, 0.0, 0.0];

/// The RODAS4 stepper.
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct Rodas4;

impl Stepper for Rodas4 {
    fn name(&self) -> &'static str {
        "rodas4"
    }
    fn estimator_order(&self) -> f64 {
        3.0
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
        // ∂f/∂t at fixed y, one-sided into the step: (−3 f(t) + 4 f(t+δ) − f(t+2δ)) / (2δ);
        // δ = 1e-3 h: truncation O(δ²) is far below the method error, and a smaller δ lets
        // rounding in φs'(T) through (measured: rejection storms at rtol 1e-12 with δ = 1e-5 h)
        let dl = 1e-3 * h;
        let fa = ev.rhs(t + dl, y)?.f;
        let fb = ev.rhs(t + 2.0 * dl, y)?.f;
        let ft = [
            (-3.0 * f0.f[0] + 4.0 * fa[0] - fb[0]) / (2.0 * dl),
            (-3.0 * f0.f[1] + 4.0 * fa[1] - fb[1]) / (2.0 * dl),
        ];
        let inv_hg = 1.0 / (h * GAMMA);
        let w00 = inv_hg - f0.j_uu;
        let solve = |r: [f64; 2]| -> [f64; 2] {
            let k1 = r[1] / inv_hg;
            [(r[0] + f0.j_ul * k1) / w00, k1]
        };
        let mut k = [[0.0f64; 2]; 6];
        for s in 0..6 {
            let f = if s == 0 {
                f0.f
            } else {
                let mut ys = y;
                let row = &A[(s - 1).min(3)];
                for (j, aij) in row.iter().enumerate().take(s.min(4)) {
                    ys[0] += aij * k[j][0];
                    ys[1] += aij * k[j][1];
                }
                if s == 5 {
                    ys[0] += k[4][0];
                    ys[1] += k[4][1];
                }
                ev.rhs(t + CT[s] * h, ys)?.f
            };
            let mut r = [f[0] + h * D[s] * ft[0], f[1] + h * D[s] * ft[1]];
            if s > 0 {
                for (j, cij) in C[s - 1].iter().enumerate().take(s) {
                    r[0] += cij / h * k[j][0];
                    r[1] += cij / h * k[j][1];
                }
            }
            k[s] = solve(r);
        }
        let mut y1 = y;
        for (j, a5j) in A[3].iter().enumerate() {
            y1[0] += a5j * k[j][0];
            y1[1] += a5j * k[j][1];
        }
        for kk in &k[4..6] {
            y1[0] += kk[0];
            y1[1] += kk[1];
        }
        Ok(Attempt {
            y: y1,
            error: tol.norm(k[5], y, y1),
            f_end: None,
        })
    }
}
